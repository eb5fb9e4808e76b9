"""Compiled kernels: every per-step sensor and controller computation of both experiments
as a pure function over arrays of robots (robot index first), compiled with numba.

- sensors.py: Experiment 2's traction (4 directions), microphones, light, temperature;
- vision.py: Experiment 1's camera (occlusion), IR proximity, feature extraction (A.1);
- modular.py: the assembly perceptron (Fig. 7) and Algorithm II's alignment arithmetic;
- ctrnn.py: the 14-neuron CTRNN step (Sec. 5.1.2);
- gripper.py: the gripper's acceptance test, swarm-bot sizes;
- turret.py: the turret motor's set-point (the commanded angle, the short way);
- noise.py: counter-based sensor noise.

They are the one implementation: the per-s-bot systems of a cluster (`sbot_drake.sensors`,
`sbot_drake.controllers`) call them for a whole scene or one robot, the batched evaluation
engine (`sbot_drake.experiment2.fleet`) with every robot of every scene at once.

Why numba: the pip `drake` wheel ships no C++ headers (no C++ LeafSystems), and the
measured cost of one LeafSystem calling a numba kernel for all robots is 13 us for 3 robots
and 26 us for 48 (numpy in one system: 58 and 77 us; measured in a study of the code before this engine existed; README, "Evaluation at scale", has today's figures).
numba compiles plain numpy-style loops, caches the machine code on disk (`cache=True`) so
worker processes do not recompile, and stays readable Python.
"""
import hashlib
import os
import re
import shutil
import time
from pathlib import Path

import numba
from numba import njit

PACKAGE = Path(__file__).resolve().parent.parent  # sbot_drake/


def source_digest(root: Path = PACKAGE) -> str:
    """First 16 hex digits of the SHA-256 of every .py file under `root` (paths and
    contents, in sorted order)."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


# numba keys a cached kernel on its own file's time stamp only: not on the kernels it calls
# from other modules, nor on the module constants it compiles in (params, signals, ...). An
# edit to kernels/turret.py alone once left experiment2/fleet.py's cached kernel running the
# old turret formula. So the cache lives in a directory named by the digest of the whole
# package's source: any change to it compiles afresh (about 14 s for Experiment 2's
# kernels), and every process of one code version shares one cache. NUMBA_CACHE_DIR, if
# set, is the parent instead of sbot_drake/__pycache__. Other versions' caches are removed
# once untouched for STALE_CACHE_DAYS (prune_stale_caches, at import).
CACHE_DIR = os.path.join(os.environ.get("NUMBA_CACHE_DIR") or str(PACKAGE / "__pycache__"), f"numba-{source_digest()}")
numba.config.CACHE_DIR = CACHE_DIR
STALE_CACHE_DAYS = 7  # other versions' caches untouched this long are removed


def prune_stale_caches(cache_dir: str = CACHE_DIR, max_age_days: float = STALE_CACHE_DAYS) -> list[str]:
    """Remove the sibling `numba-<digest>` directories of `cache_dir` (other source
    versions' caches, about 1-2 MB each) not modified for `max_age_days`; `cache_dir`
    itself is kept. Returns the removed paths. A process of another version that still
    uses a removed cache only compiles again."""
    parent, keep = Path(cache_dir).parent, Path(cache_dir).name
    if not parent.is_dir():
        return []
    cutoff = time.time() - max_age_days * 86400
    removed = []
    for path in parent.iterdir():
        if path.name != keep and re.fullmatch(r"numba-[0-9a-f]{16}", path.name) and path.is_dir():
            try:
                if path.stat().st_mtime < cutoff:
                    shutil.rmtree(path)
                    removed.append(str(path))
            except OSError:  # another process removed it first, or it is not ours to remove
                pass
    return removed


prune_stale_caches()

# Compile once, cache on disk, no Python objects inside, no fast-math: results must equal,
# bit for bit, whatever the number of robots passed (each robot's arithmetic is the same).
kernel = njit(cache=True, nogil=True)
