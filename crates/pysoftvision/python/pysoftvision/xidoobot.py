"""XidooBot (paper section 4.5): the closed loop, and its Monte Carlo Hausdorff matcher.

``run(seconds, motion, controller, detector)`` runs camera -> tracker -> geno-fuzzy servo ->
VISCA/ARCOS on the emulated EVI-D30 and P3-AT and the rendered room, in simulated time, and
returns ``{"summary": {...}, "steps": {column: numpy array}}`` (the same loop as
``softvision xidoobot``).

With ``frames=`` (any iterable of ``(H, W, 3)`` uint8 frames), ``camera=`` and ``robot=``
(serial ports or ``tcp://host:port``) the same loop drives real devices — or emulators served
over TCP — in real time, on your camera's frames, e.g. OpenCV's::

    cap = cv2.VideoCapture(0)
    def frames():
        while (ok := cap.read())[0]:
            yield ok[1]
    run(30, frames=frames(), bgr=True, camera="/dev/ttyUSB0", robot="tcp://pioneer:8101")

The run ends after ``seconds`` or when the frames run out; the head and the base are stopped
however it ends (an exception from the iterator, Ctrl-C included, is raised after that).
``room_frames(count, motion)`` renders the software room from the rest pose, frames to feed it.

``directed_hausdorff(a, b)`` is the exact directed distance (SciPy's value);
``partial_hausdorff(edges, model, x, y, scale=1, fraction=1)`` evaluates a placed model on an
edge image through its distance transform; ``hausdorff_locate(edges, model, exhaustive=False,
seed=0, ...)`` finds the model; ``hausdorff_edge_scene(seed)`` draws the seeded test scenes.
Pixel centres are at integer coordinates.
"""

from ._native import (  # noqa: F401
    _xidoobot_run,
    _xidoobot_run_devices,
    directed_hausdorff,
    hausdorff_edge_scene,
    hausdorff_locate,
    partial_hausdorff,
    room_frames,
)

__all__ = [
    "run",
    "room_frames",
    "directed_hausdorff",
    "partial_hausdorff",
    "hausdorff_locate",
    "hausdorff_edge_scene",
]


def run(
    seconds: float = 20.0,
    motion: str = "sine",
    controller: str = "fuzzy",
    detector: str = "color",
    *,
    loop_rate_hz: float = 4.0,
    seed: int = 0,
    settle_s: float = 5.0,
    frames=None,
    camera: str | None = None,
    robot: str | None = None,
    bgr: bool = False,
) -> dict:
    """Run the XidooBot loop for ``seconds``.

    ``motion`` is ``step``, ``ramp``, ``sine`` or ``random`` (the emulated ball's path; with
    your own frames it only names the run); ``controller`` is ``proportional``, ``fuzzy`` (Case
    II) or the path of a tuned FLL file; ``detector`` is ``color`` (the fuzzy colour tracker) or
    ``hausdorff``. The summary's errors are measured after ``settle_s``.

    Without ``frames``: the emulators and the rendered room, in simulated time (``seed`` seeds
    the scene). With ``frames``, ``camera`` and ``robot``: those devices, in real time; ``bgr``
    says the frames are BGR (OpenCV). Raises ``InvalidParameterError`` (a ``ValueError``) for a
    bad argument, ``InvalidImageError`` for a bad frame, ``DeviceError`` (an ``OSError``) when a
    device does not answer.
    """
    if frames is None:
        if camera is not None or robot is not None:
            raise ValueError("camera= and robot= need frames= (the emulated run renders its own)")
        return _xidoobot_run(
            float(seconds), str(motion), str(controller), str(detector), float(loop_rate_hz), int(seed),
            float(settle_s),
        )
    if camera is None or robot is None:
        raise ValueError("frames= needs camera= and robot= (serial ports or tcp://host:port)")
    return _xidoobot_run_devices(
        str(camera), str(robot), frames, bool(bgr), float(seconds), str(motion), str(controller), str(detector),
        float(loop_rate_hz), float(settle_s),
    )
