"""Robot I/O: the Pioneer P3-AT (ARCOS) and the Sony EVI-D30 (VISCA), and emulators of both.

>>> from pysoftvision.robot import P3ATEmulator, P3AT
>>> emu = P3ATEmulator().serve_tcp("127.0.0.1:0")
>>> robot = P3AT.connect(emu.address)
>>> robot.identity[2]
'p3at'
>>> robot.close(); emu.shutdown()

Cameras open on a serial/pty path, ``"tcp://host:port"`` or ``"udp://host:port"`` (Sony's VISCA
over IP; ``EVID30Emulator().serve_udp(...)`` serves it). Emulators run on a clock that
``set_time_scale`` speeds up or pauses and ``step_clock`` moves on; ``truth()`` reads the
device's true state. A client that goes away leaves its emulated robot halted.

Errors: ``DeviceTimeoutError`` (a ``TimeoutError``) when a device falls silent past its deadline,
``ProtocolError`` / ``DeviceError`` (``OSError``) for bad bytes and device failures,
``InvalidParameterError`` (``ValueError``) for arguments out of range. Blocking calls release
the GIL.
"""

from ._native import P3AT, EVID30, P3ATEmulator, EVID30Emulator

__all__ = ["P3AT", "EVID30", "P3ATEmulator", "EVID30Emulator"]
