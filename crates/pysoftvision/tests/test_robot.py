"""pysoftvision.robot: P3-AT and EVI-D30 clients against their emulators (TCP and pty)."""

import subprocess
import sys
import time

import pytest

import pysoftvision
from pysoftvision.robot import EVID30, EVID30Emulator, P3AT, P3ATEmulator

pytestmark = pytest.mark.timeout(60)


def wait_until(predicate, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


@pytest.fixture
def p3at_emulator():
    emu = P3ATEmulator().serve_tcp("127.0.0.1:0")
    yield emu
    emu.shutdown()


@pytest.mark.parametrize("transport", ["tcp", "pty"])
def test_p3at_drives_and_reports_state(transport):
    emu = P3ATEmulator()
    emu = emu.serve_tcp("127.0.0.1:0") if transport == "tcp" else emu.serve_pty()
    with emu, P3AT.connect(emu.address) as robot:
        assert robot.identity == ("softvision", "Pioneer", "p3at")
        robot.wait_for_sip(2.0)
        assert robot.battery == pytest.approx(12.5)
        assert len(robot.sonar) == 16 and all(0 < r <= 5000 for r in robot.sonar)
        assert robot.motors_enabled is False
        robot.enable_motors()
        robot.set_velocity(400)
        assert wait_until(lambda: robot.pose[0] > 150), robot.pose
        robot.stop()
        assert wait_until(lambda: emu.truth()["velocity_mm_s"] == 0.0)
        robot.wait_for_sip(2.0)
        x, y, theta = robot.pose
        assert x == pytest.approx(emu.truth()["x_mm"], abs=1.0)
        robot.set_rotational_velocity(30)
        assert wait_until(lambda: robot.pose[2] > 5)
        robot.stop()


def test_velocity_with_motors_off_warns(p3at_emulator):
    with P3AT.connect(p3at_emulator.address) as robot:
        with pytest.warns(RuntimeWarning, match="enable_motors"):
            robot.set_velocity(100)
        robot.enable_motors()
        robot.set_velocity(100)  # no warning now (filterwarnings=error would fail the test)


def test_errors_are_typed(p3at_emulator):
    with P3AT.connect(p3at_emulator.address, silence_timeout=0.5) as robot:
        with pytest.raises(pysoftvision.InvalidParameterError):
            robot.set_velocity(float("nan"))
        with pytest.raises(ValueError):
            robot.wait_for_sip(-1)
        p3at_emulator.set_silent(True)
        assert wait_until(lambda: _raises_timeout(robot), timeout=5.0)
        with pytest.raises(TimeoutError):
            robot.pose
        with pytest.raises(pysoftvision.DeviceTimeoutError):
            robot.battery
    with pytest.raises(OSError):
        P3AT.connect("tcp://127.0.0.1:1", connect_timeout=1.0)
    with pytest.raises(pysoftvision.InvalidParameterError):
        P3ATEmulator(subtype="p2dx")


def _raises_timeout(robot):
    try:
        robot.pose
    except TimeoutError:
        return True
    return False


def test_reconnect_after_emulator_restart():
    emu = P3ATEmulator().serve_tcp("127.0.0.1:0")
    address = emu.address
    robot = P3AT.connect(address, silence_timeout=0.5)
    emu.shutdown()
    assert wait_until(lambda: _raises_device_error(robot), timeout=5.0)
    emu2 = P3ATEmulator().serve_tcp(address.removeprefix("tcp://"))
    robot.reconnect()
    robot.wait_for_sip(2.0)
    assert robot.pose == (0.0, 0.0, 0.0)
    robot.close()
    emu2.shutdown()


def _raises_device_error(robot):
    try:
        robot.pose
    except (OSError, TimeoutError):
        return True
    return False


@pytest.mark.parametrize("transport", ["tcp", "pty"])
def test_robot_stops_after_client_process_is_killed(transport):
    emu = P3ATEmulator(watchdog_ms=1000)
    emu = emu.serve_tcp("127.0.0.1:0") if transport == "tcp" else emu.serve_pty()
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import time, sys\n"
            "from pysoftvision.robot import P3AT\n"
            "r = P3AT.connect(sys.argv[1], command_watchdog=None)\n"
            "r.enable_motors()\n"
            "while True:\n"
            "    r.set_velocity(300); time.sleep(0.1)\n",
            emu.address,
        ]
    )
    try:
        assert wait_until(lambda: emu.truth()["velocity_mm_s"] > 250, timeout=30), emu.truth()
    finally:
        child.kill()
        child.wait(timeout=10)
    killed = time.monotonic()
    assert wait_until(lambda: emu.truth()["velocity_mm_s"] == 0.0, timeout=10)
    stopped_after = time.monotonic() - killed
    truth = emu.truth()
    assert truth["motors_enabled"] is False or transport == "pty"
    if transport == "tcp":
        # The dead process's socket closes: halted at once, no watchdog needed.
        assert truth["watchdog_trips"] == 0
        assert stopped_after < 1.0  # generous for a loaded machine; measured ~0.002 s
    else:
        # A pty cannot tell its client died: the 1 s watchdog stops the robot.
        assert truth["watchdog_trips"] == 1
        assert stopped_after < 1.0 + 2.0
    emu.shutdown()


@pytest.mark.parametrize("transport", ["pty", "tcp"])
def test_evid30_moves_and_reports(transport):
    emu = EVID30Emulator()
    emu = emu.serve_pty() if transport == "pty" else emu.serve_tcp()
    with emu, EVID30.open(emu.address) as cam:
        assert cam.power is True
        cam.pan_tilt_absolute(-45.0, 10.0, speed=50)
        pan, tilt = cam.position()
        assert pan == pytest.approx(-45.0, abs=0.12) and tilt == pytest.approx(10.0, abs=0.09)
        assert emu.position_units() == (-396, 120)
        cam.pan_tilt_relative(10.0, 0.0)
        assert cam.position()[0] == pytest.approx(-35.0, abs=0.12)
        cam.home()
        assert cam.position() == (0.0, 0.0)
        cam.zoom_to(512)
        assert cam.zoom_position() == 512
        cam.stop()
        with pytest.raises(pysoftvision.InvalidParameterError):
            cam.pan_tilt_absolute(150.0, 0.0)
        with pytest.raises(ValueError):
            cam.pan_tilt_absolute(0.0, 0.0, speed=-1)


def test_evid30_standby_is_not_executable():
    with EVID30Emulator().serve_tcp() as emu, EVID30.open(emu.address) as cam:
        cam.set_power(False)
        with pytest.raises(pysoftvision.DeviceError, match="not executable"):
            cam.home()
        cam.set_power(True)
        cam.home()


def test_evid30_silent_port_times_out():
    # A pty with no camera behind it: nothing ever answers the Address Set.
    import pty, os

    master, slave = pty.openpty()
    try:
        path = os.ttyname(slave)
        t0 = time.monotonic()
        with pytest.raises(pysoftvision.DeviceTimeoutError):
            EVID30.open(path, reply_timeout=0.3)
        assert time.monotonic() - t0 < 5.0
    finally:
        os.close(master)
        os.close(slave)
