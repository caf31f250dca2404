"""The XidooBot loop from Python on a user's frame iterator, driving the camera and robot
emulators over TCP in real time."""

import time

import numpy as np
import pytest

from pysoftvision.robot import EVID30Emulator, P3ATEmulator
from pysoftvision.xidoobot import room_frames, run


@pytest.fixture
def devices():
    camera = EVID30Emulator().serve_tcp("127.0.0.1:0")
    robot = P3ATEmulator().serve_tcp("127.0.0.1:0")
    yield camera, robot
    camera.shutdown()
    robot.shutdown()


def tcp(address):
    return address if address.startswith("tcp://") else f"tcp://{address}"


def still(camera, seconds=0.3):
    a = camera.truth()
    time.sleep(seconds)
    b = camera.truth()
    return a["pan_deg"] == b["pan_deg"] and a["tilt_deg"] == b["tilt_deg"]


def test_rendered_frames_through_the_iterator_command_the_camera_emulator(devices):
    camera, robot = devices
    frames = room_frames(12, "step", loop_rate_hz=10.0)
    assert len(frames) == 12 and frames[0].shape == (240, 320, 3) and frames[0].dtype == np.uint8
    # The step puts the ball off centre; these frames come from a fixed pose, so the error
    # stays and the servo keeps panning toward it.
    out = run(5.0, "step", frames=iter(frames), camera=tcp(camera.address), robot=tcp(robot.address),
              loop_rate_hz=10.0, settle_s=0.0)
    s = out["summary"]
    assert s["steps"] == 12 and s["found"] == 12
    ex = out["steps"]["error_x_px"]
    side = np.sign(ex[-1])
    assert np.all(side * ex[2:] > 5), ex
    assert np.all(side * out["steps"]["pan_command_deg_s"][2:] > 0)
    assert side * camera.truth()["pan_deg"] > 0.5
    # Stopped when the frames ran out: the head holds still, the base does not move.
    assert still(camera)
    assert robot.truth()["velocity_mm_s"] == 0 and robot.truth()["rotational_velocity_deg_s"] == 0


def test_bgr_frames_are_swapped_and_a_generator_works(devices):
    camera, robot = devices

    def frames():
        for f in room_frames(6, "step", loop_rate_hz=10.0):
            yield np.ascontiguousarray(f[:, :, ::-1])

    out = run(5.0, frames=frames(), bgr=True, camera=tcp(camera.address), robot=tcp(robot.address),
              loop_rate_hz=10.0, settle_s=0.0)
    assert out["summary"]["found"] == 6


def test_the_iterators_exception_is_raised_after_the_devices_stop(devices):
    camera, robot = devices

    class Boom(Exception):
        pass

    def frames():
        yield from room_frames(4, "step", loop_rate_hz=10.0)
        raise Boom("camera unplugged")

    with pytest.raises(Boom, match="unplugged"):
        run(5.0, frames=frames(), camera=tcp(camera.address), robot=tcp(robot.address), loop_rate_hz=10.0)
    assert still(camera)
    assert robot.truth()["velocity_mm_s"] == 0


def test_bad_frames_and_arguments_are_clear_errors(devices):
    camera, robot = devices
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        run(5.0, frames=iter([np.zeros((10, 10), np.uint8)]), camera=tcp(camera.address),
            robot=tcp(robot.address), loop_rate_hz=10.0)
    assert still(camera)
    with pytest.raises(ValueError, match="needs camera= and robot="):
        run(5.0, frames=iter([]))
    with pytest.raises(ValueError, match="need frames="):
        run(5.0, camera=tcp(camera.address), robot=tcp(robot.address))
    with pytest.raises(OSError):
        run(1.0, frames=iter(room_frames(2)), camera="tcp://127.0.0.1:1", robot=tcp(robot.address))
    # An empty iterator is a run of no steps, not an error.
    out = run(5.0, frames=iter([]), camera=tcp(camera.address), robot=tcp(robot.address), loop_rate_hz=10.0)
    assert out["summary"]["steps"] == 0
