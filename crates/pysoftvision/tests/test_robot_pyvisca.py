"""Interop: pyvisca (a VISCA client no one here wrote) drives our EVI-D30 emulator over a pty.

pyvisca's quirks (VISCA.md §9 and its source): every call is a bare write, ``inq`` clears the
input and then *busy-waits* for an ``FF`` with no timeout, ``get_pan``/``get_tilt`` return the
raw 16-bit pattern unsigned, ``set_pan`` uses one speed byte for both axes and encodes a
negative target as ``65535 + val`` (one unit off). So every call into it runs in a worker
thread with a deadline, plus a SIGALRM backstop, and we wait for motions to finish before
inquiring (a late Completion would otherwise be taken for the inquiry answer).
"""

import signal
import threading
import time

import pytest

pyvisca = pytest.importorskip("pyvisca.visca")
from pysoftvision.robot import EVID30Emulator  # noqa: E402

pytestmark = pytest.mark.timeout(60)


def call(fn, *args, timeout=5.0):
    """Run ``fn(*args)`` in a thread; fail the test if it does not return in ``timeout`` s."""
    result = {}

    def run():
        try:
            result["value"] = fn(*args)
        except BaseException as e:  # re-raised below, in the test thread
            result["error"] = e

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        pytest.fail(f"pyvisca call {fn.__name__}{args} did not return within {timeout} s")
    if "error" in result:
        raise result["error"]
    return result.get("value")


def signed(v):
    return v - 0x10000 if v >= 0x8000 else v


@pytest.fixture
def camera():
    def alarm(*_):
        raise TimeoutError("pyvisca interop test hung")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(50)
    emu = EVID30Emulator().serve_pty()
    ptz = call(pyvisca.PTZ, emu.address)
    try:
        yield emu, ptz
    finally:
        call(ptz.close)
        emu.shutdown()
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def settle(emu, timeout=10.0):
    """Wait until the head stops moving (pyvisca has no Completion handling)."""
    end = time.monotonic() + timeout
    last = emu.position_units()
    while time.monotonic() < end:
        time.sleep(0.15)
        now = emu.position_units()
        if now == last:
            return now
        last = now
    pytest.fail("camera did not settle")


def test_pyvisca_absolute_pan_and_inquiries(camera):
    emu, ptz = camera
    assert call(ptz.get_power) == 1
    # set_pan keeps the current tilt (it inquires first) and moves pan at speed 0x14.
    call(ptz.set_pan, 440, 0x14)
    assert settle(emu) == (440, 0)
    assert call(ptz.get_pan) == 440
    assert call(ptz.get_tilt) == 0
    # Negative target: pyvisca sends 65535 - 300 = 0xFED3, i.e. -301 (its off-by-one).
    call(ptz.set_pan, -300, 0x14)
    assert settle(emu) == (-301, 0)
    assert signed(call(ptz.get_pan)) == -301


def test_pyvisca_relative_drive_home_and_zoom(camera):
    emu, ptz = camera
    # +10° pan, +10° tilt. pyvisca writes the speeds as decimal text into hex digits, so 12
    # goes out as 0x12 (18); 20 would be 0x20, beyond the D30's 0x18 and a syntax error.
    call(ptz.relative_position, 12, 12, 88, 120)
    assert settle(emu) == (88, 120)
    assert (signed(call(ptz.get_pan)), signed(call(ptz.get_tilt))) == (88, 120)
    # Continuous drive right (pyvisca puts 0x15 in the unused tilt-speed byte), then stop.
    call(ptz.right, 10)
    time.sleep(0.3)
    call(ptz.comm, "8101060118140303FF")
    pan, tilt = settle(emu)
    assert pan > 88 and tilt == 120
    call(ptz.home)
    assert settle(emu) == (0, 0)
    call(ptz.comm, "8101044700020000FF")  # zoom direct 0x200
    time.sleep(1.5)
    assert call(ptz.get_zoom) == 0x200
