"""Feature extraction of the assembly module (Tuci et al. 2006, Appendix A.1): (N1, N2).

The camera's detections are reduced to two binary inputs of the assembly perceptron. The
paper's rule tables (Figs. 16 and 17) are pictures missing from the text; the rules below
are reconstructed from the prose of Appendix A.1 and Sec. 4.2.1 (a documented hole that
this project fills, see docs/CHOICES.md).

Which objects count:
- red objects only within the perceptual range of +-`FEATURE_RED_FIELD` (45 deg, [paper])
  of the heading (the turret yaw) and within camera range (the camera reports rings only
  up to `CAMERA_RANGE`);
- blue objects anywhere in view.

Rules, with d_r and alpha the distance (m) and bearing (rad, + left) of the nearest red
object in the field, d_b the distance of a blue object and beta the angle between the
blue object's bearing and the red one's:

1. (Fig. 16 and the cases listed before it) (N1, N2) = (0, 0) when
   (a) no red or blue object is seen, (b) only blue objects are seen, or
   (c) a blue object is closer than the nearest red one (d_b < d_r) AND it matters: it
       lies roughly in the red object's direction (|beta| <= `FEATURE_BLUE_ANGLE`, 45 deg,
       [choice]), or it is near (d_b < D) and in the perceptual field ahead (|bearing| <=
       45 deg), a collision risk. Fig. 16's table uses d_b, d_r, beta and D; this is the
       simplest rule that uses all four. A blue s-bot beside or behind the robot, or far
       to the side of the red object, does not hide it: s-bots crowding around the prey
       can still grip it.
2. (Fig. 17) otherwise, a red object is the nearest coloured object:
   alpha_ahead = `FEATURE_AHEAD_FAR` (10 deg) when d_r >= D and `FEATURE_AHEAD_NEAR`
   (30 deg) when d_r < D, D = `FEATURE_COLLISION_DISTANCE` (0.25 m) [choice];
   (1, 1) if |alpha| <= alpha_ahead (red ahead),
   (1, 0) if alpha > alpha_ahead (red to the left),
   (0, 1) if alpha < -alpha_ahead (red to the right).
   The wider "ahead" cone near the ring reflects the gripper's large acceptance area
   (Sec. 3): close to the target a coarse alignment suffices to grasp.

The rules run in the compiled kernel kernels/vision.features (over arrays of robots);
`extract_features` and the `FeatureExtraction` system call it with one robot.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from sbot_drake.kernels import vision
from sbot_drake.sensors.camera import Detection


def extract_features(detections: list[Detection]) -> tuple[int, int]:
    """(N1, N2) in {0, 1}^2 from one camera's detections (any order; see module docstring),
    by the compiled kernel (kernels/vision.features)."""
    n = len(detections)
    ranges = np.array([d.range for d in detections], dtype=float).reshape(1, n)
    bearings = np.array([d.bearing for d in detections], dtype=float).reshape(1, n)
    codes = np.array([int(d.colour) for d in detections], dtype=np.int64).reshape(1, n)
    out = np.zeros((1, 2), dtype=np.int64)
    vision.features(ranges, bearings, codes, np.array([n], dtype=np.int64), out)
    return int(out[0, 0]), int(out[0, 1])


class FeatureExtraction(LeafSystem):
    """Feature extraction of s-bot `robot_index`.

    Input "detections" (abstract list of `Detection`, the camera's output); output
    "features" (2: N1, N2 in {0, 1}).
    """

    def __init__(self, robot_index: int):
        super().__init__()
        self.robot_index = robot_index
        self.set_name(f"sbot{robot_index}/features")
        self._detections_port = self.DeclareAbstractInputPort("detections", AbstractValue.Make([]))
        self.DeclareVectorOutputPort(
            "features", 2, self._CalcFeatures,
            prerequisites_of_calc={self.input_port_ticket(self._detections_port.get_index())},
        )

    def _CalcFeatures(self, context: Context, output: BasicVector):
        output.SetFromVector(list(extract_features(self._detections_port.Eval(context))))
