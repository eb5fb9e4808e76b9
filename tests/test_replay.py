"""The HTML replay (replay.py): one self-contained page, with the LED, loudspeaker and
connection animation written into Meshcat's recording."""
import base64
import re

import pytest

from conftest import scenario
from sbot_drake.replay import connection_path, led_path, speaker_path, write_replay
from sbot_drake.scene import Colour

# sbot0 drives into sbot1 (ring edge 34 mm ahead: touching after ~0.5 s), closes its
# gripper at 1 s and turns its LED red and its loudspeaker on.
TWO_ROBOTS = """
    profile: planar
    duration: 2
    noise: false
    robots:
      - x: 0
        y: 0
        controller:
          schedule:
            - {t: 0, left: 3, right: 3, led: blue}
            - {t: 1.0, gripper: close, led: red, speaker: true}
      - {x: 0.15, y: 0, controller: {schedule: [{t: 0, led: green}]}}
"""


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    record = write_replay(scenario(TWO_ROBOTS), path)
    return path, record


def _meshcat_messages(page: str) -> bytes:
    """The Meshcat commands StaticHtml embeds as base64 data URIs (msgpack), concatenated."""
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)', page)
    return b"".join(base64.b64decode(blob) for blob in blobs)


def test_replay_is_one_offline_page(replay):
    path, _ = replay
    assert path.stat().st_size > 100_000
    page = path.read_text()
    assert page.lstrip().lower().startswith("<!doctype html") or "<html" in page[:200].lower()
    assert not re.search(r"<script[^>]*\bsrc\s*=", page, re.IGNORECASE), "scripts must be inlined"
    assert not re.search(r"""\bsrc\s*=\s*["']https?://""", page, re.IGNORECASE)
    assert not re.search(r"""<link[^>]*href\s*=\s*["']https?://""", page, re.IGNORECASE)


def test_replay_animates_leds_speaker_and_connection(replay):
    path, record = replay
    messages = _meshcat_messages(path.read_text())
    for robot in (0, 1):
        for colour in (Colour.RED, Colour.GREEN, Colour.BLUE):
            assert led_path(robot, colour).encode() in messages
        assert speaker_path(robot).encode() in messages
        assert connection_path(robot).encode() in messages
    assert b"set_animation" in messages and b".visible" in messages and b".scale" in messages


def test_replay_returns_the_record_of_the_same_run(replay):
    path, record = replay
    assert record.ok, record.failure
    assert record.times[-1] == pytest.approx(2.0)
    assert [(i, kind, target) for _, i, kind, target in record.events] == [(0, "connect", 1)]
    page = path.read_text()
    assert "sbot0 connect sbot1" in page  # the legend
