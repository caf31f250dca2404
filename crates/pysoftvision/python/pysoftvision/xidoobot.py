"""XidooBot (paper section 4.5): the closed loop, and its Monte Carlo Hausdorff matcher.

``run(seconds, motion, controller, detector)`` runs camera -> tracker -> geno-fuzzy servo ->
VISCA/ARCOS on the emulated EVI-D30 and P3-AT and the rendered room, in simulated time, and
returns ``{"summary": {...}, "steps": {column: numpy array}}`` (the same loop as
``softvision xidoobot``).

``directed_hausdorff(a, b)`` is the exact directed distance (SciPy's value);
``partial_hausdorff(edges, model, x, y, scale=1, fraction=1)`` evaluates a placed model on an
edge image through its distance transform; ``hausdorff_locate(edges, model, exhaustive=False,
seed=0, ...)`` finds the model; ``hausdorff_edge_scene(seed)`` draws the seeded test scenes.
Pixel centres are at integer coordinates.
"""

from ._native import (  # noqa: F401
    _xidoobot_run,
    directed_hausdorff,
    hausdorff_edge_scene,
    hausdorff_locate,
    partial_hausdorff,
)

__all__ = ["run", "directed_hausdorff", "partial_hausdorff", "hausdorff_locate", "hausdorff_edge_scene"]


def run(
    seconds: float = 20.0,
    motion: str = "sine",
    controller: str = "fuzzy",
    detector: str = "color",
    *,
    loop_rate_hz: float = 4.0,
    seed: int = 0,
    settle_s: float = 5.0,
) -> dict:
    """Run the XidooBot loop for ``seconds`` of simulated time.

    ``motion`` is ``step``, ``ramp``, ``sine`` or ``random``; ``controller`` is ``proportional``,
    ``fuzzy`` (Case II) or the path of a tuned FLL file; ``detector`` is ``color`` (the fuzzy
    colour tracker) or ``hausdorff``. The summary's errors are measured after ``settle_s``.
    Raises ``InvalidParameterError`` (a ``ValueError``) for a bad argument.
    """
    return _xidoobot_run(
        float(seconds), str(motion), str(controller), str(detector), float(loop_rate_hz), int(seed), float(settle_s)
    )
