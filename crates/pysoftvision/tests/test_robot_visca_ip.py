"""The EVI-D30 emulator's VISCA over IP, driven by a client nobody here wrote: the
``visca-over-ip`` package (what IP-camera software uses), and our own ``udp://`` client."""

import socket
import time

import pytest

from pysoftvision.robot import EVID30, EVID30Emulator

visca_over_ip = pytest.importorskip("visca_over_ip")

pytestmark = pytest.mark.timeout(60)


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def ip_camera():
    # visca_over_ip binds the camera's port number on its own side (0.0.0.0:PORT) for
    # inquiries, so the emulator listens on another loopback address with the same port.
    port = free_udp_port()
    emu = EVID30Emulator().serve_udp(f"127.0.0.2:{port}")
    yield emu, port
    emu.shutdown()


def test_visca_over_ip_package_drives_the_emulator(ip_camera):
    emu, port = ip_camera
    cam = visca_over_ip.Camera("127.0.0.2", port=port)
    try:
        cam.pantilt_home()
        assert cam.get_pantilt_position() == (0, 0)
        # Absolute move in raw units: −440 pan (−50°), +120 tilt (+10°), speeds 0x18 / 0x14.
        cam.pantilt(24, 20, -440, 120)  # 0.63 s at 80 °/s
        deadline = time.monotonic() + 5
        while cam.get_pantilt_position() != (-440, 120) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert cam.get_pantilt_position() == (-440, 120)
        assert emu.truth()["pan_deg"] == pytest.approx(-50.0, abs=0.01)
        # Continuous drive, then stop: the head stops where it is.
        cam.pantilt(10, 0)
        time.sleep(0.2)
        cam.pantilt(0, 0)
        stopped = cam.get_pantilt_position()
        assert cam.get_pantilt_position() == stopped
        cam.zoom(7)
        time.sleep(0.2)
        cam.zoom(0)
        assert 0 < cam.get_zoom_position() <= 1023
        # A tilt speed beyond the D30's 0x14 is refused with a syntax error.
        with pytest.raises(visca_over_ip.exceptions.ViscaException, match="Syntax"):
            cam.pantilt(24, 24, 0, 0)
        assert cam.get_focus_mode() == "auto"
    finally:
        cam.close_connection()


def test_our_udp_client_and_a_second_client(ip_camera):
    emu, port = ip_camera
    with EVID30.open(f"udp://127.0.0.2:{port}") as cam:
        cam.pan_tilt_absolute(30, -10)
        assert cam.position() == pytest.approx((30.0, -10.0), abs=0.15)
        cam.zoom_to(512)
        assert cam.zoom_position() == 512
    # A restarting client: RESET and IF_Clear put it in step again.
    with EVID30.open(f"udp://127.0.0.2:{port}") as cam:
        cam.home()
        assert cam.position() == (0.0, 0.0)
    assert emu.truth()["busy_sockets"] == []
