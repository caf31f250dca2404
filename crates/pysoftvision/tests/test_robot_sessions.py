"""pysoftvision.robot, issue 14/16 items: options either work or say their range, the pose
convention, emulator clock and truth, configuration objects that pickle and deep-copy, and
signatures whose defaults are real values."""

import copy
import inspect
import pickle
import time

import pytest

from pysoftvision.errors import InvalidParameterError
from pysoftvision.robot import EVID30, EVID30Emulator, P3AT, P3ATEmulator

pytestmark = pytest.mark.timeout(60)


def wait_until(predicate, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


def test_velocities_beyond_the_robot_are_value_errors_naming_the_limit():
    with P3ATEmulator().serve_tcp("127.0.0.1:0") as emu, P3AT.connect(emu.address) as robot:
        assert robot.velocity_limits == (1200.0, 300.0)
        for v in (1e9, 99999, -1201, float("nan")):
            with pytest.raises(InvalidParameterError, match=r"±1200 mm/s"):
                robot.set_velocity(v)
        with pytest.raises(ValueError, match=r"±300"):
            robot.set_rotational_velocity(1e9)
        robot.enable_motors()
        robot.set_velocity(1200)  # the limit itself is fine
        robot.stop()


def test_camera_speed_out_of_range_is_an_error_and_a_tilt_clamp_warns():
    with EVID30Emulator().serve_tcp() as emu, EVID30.open(emu.address) as cam:
        for s in (1000.0, 0.0, -5.0, float("inf")):
            with pytest.raises(ValueError, match="at most 80"):
                cam.pan_tilt_absolute(10, 0, speed=s)
        with pytest.warns(RuntimeWarning, match="tilt runs at 50.0 deg/s, the EVI-D30's maximum"):
            cam.pan_tilt_absolute(10, 5, speed=60)
        assert cam.position() == pytest.approx((10.0, 5.0), abs=0.15)
        with pytest.raises(ValueError, match="1023"):
            cam.zoom_to(5000)


def test_pose_is_session_relative_and_raw_pose_is_the_robots():
    with P3ATEmulator().serve_pty() as emu:
        with P3AT.connect(emu.address) as robot:
            robot.enable_motors()
            robot.set_heading(45)
            assert wait_until(lambda: abs(emu.truth()["theta_deg"] - 45) < 1
                              and emu.truth()["rotational_velocity_deg_s"] == 0)
        with P3AT.connect(emu.address) as robot:
            robot.wait_for_sip(2.0)
            assert robot.pose == (0.0, 0.0, 0.0)
            assert robot.raw_pose[2] == pytest.approx(45, abs=1)
            assert robot.state["raw_theta_deg"] == pytest.approx(45, abs=1)


def test_emulator_clock_and_truth():
    with P3ATEmulator(watchdog_ms=0).serve_tcp("127.0.0.1:0") as emu:
        emu.set_time_scale(0.0)
        time.sleep(0.05)
        t0 = emu.clock_s
        time.sleep(0.2)
        assert emu.clock_s == t0
        emu.step_clock(1.5)
        assert emu.clock_s == pytest.approx(t0 + 1.5)
        assert wait_until(lambda: emu.truth()["time_s"] >= t0 + 1.5 - 1e-9, 1.0)
        with pytest.raises(ValueError):
            emu.set_time_scale(-1)
    with EVID30Emulator().serve_tcp() as emu:
        emu.set_time_scale(4.0)
        with EVID30.open(emu.address) as cam:
            real0, emu0 = time.monotonic(), emu.clock_s
            cam.pan_tilt_absolute(80, 0)  # 1 s at 80 °/s of emulated time
            real, emulated = time.monotonic() - real0, emu.clock_s - emu0
            assert emulated >= 1.0
            assert emulated / real == pytest.approx(4.0, rel=0.05)
        truth = emu.truth()
        assert truth["pan_deg"] == pytest.approx(80, abs=0.2)
        assert truth["busy_sockets"] == [] and truth["power"] is True


def test_emulator_configurations_pickle_and_deep_copy():
    emu = P3ATEmulator(subtype="p3at-sh", name="lab", watchdog_ms=500, room_mm=None,
                       battery_volts=13.0)
    for clone in (pickle.loads(pickle.dumps(emu)), copy.deepcopy(emu), copy.copy(emu)):
        assert repr(clone) == repr(emu)
        assert clone.address is None
    with emu.serve_tcp("127.0.0.1:0"):
        clone = pickle.loads(pickle.dumps(emu))
        assert clone.address is None  # the configuration, not the socket
        with clone.serve_tcp("127.0.0.1:0"), P3AT.connect(clone.address) as robot:
            assert robot.identity == ("lab", "Pioneer", "p3at-sh")
    cam = EVID30Emulator(ntsc=False, zoom_full_range_s=3.0)
    assert repr(pickle.loads(pickle.dumps(cam))) == repr(cam) == repr(copy.deepcopy(cam))
    # A live connection is not a configuration: pickling it is a clear TypeError.
    with EVID30Emulator().serve_tcp() as served, EVID30.open(served.address) as live:
        with pytest.raises(TypeError):
            pickle.dumps(live)


def test_signatures_show_real_defaults():
    sig = inspect.signature(P3AT.connect)
    assert sig.parameters["command_watchdog"].default == 2.0
    sig = inspect.signature(P3ATEmulator)
    assert sig.parameters["room_mm"].default == (10000.0, 10000.0)
    for p in sig.parameters.values():
        assert p.default is not Ellipsis, p
