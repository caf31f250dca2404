"""Deterministic synthetic scenes for the paper's experiments (same seed, same pixels)."""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy
import numpy.typing as npt

__all__: list[str] = []

# ---- circles (paper section 3) -------------------------------------------------------------
from ._native import _circle_image, _circle_experiment_case


def circle_image(
    circles: Sequence[Sequence[float]],
    size: Tuple[int, int] = (256, 256),
    *,
    background: int = 64,
    foreground: int = 192,
    noise_sigma: float = 0.0,
    occlusion: float = 0.0,
    clutter: int = 0,
    ring_width: Optional[float] = None,
    seed: int = 0,
) -> npt.NDArray[numpy.uint8]:
    """A grey ``(H, W)`` uint8 image of anti-aliased circles.

    ``circles`` is a list of ``(x, y, r)`` (x = column, y = row, pixel centres at integers; any
    real values), or ``(x, y, r, ring_width)``; ``size`` is ``(height, width)``. Disks are filled
    with ``foreground`` over ``background``; with ``ring_width`` (per circle or for all) they are
    rings of that width inside ``r``. Boundary pixels take their 8 x 8 sub-sampled coverage.
    ``occlusion`` in [0, 1) hides that fraction of each circumference (a background wedge at a
    seeded angle); ``clutter`` draws that many random rectangles and thick segments underneath;
    ``noise_sigma`` adds Gaussian noise (0-255 scale). Same arguments, same pixels.

    >>> img = circle_image([(40.5, 30.25, 12.0)], size=(64, 80), noise_sigma=5, seed=1)
    >>> img.shape, img.dtype.name
    ((64, 80), 'uint8')
    """
    height, width = size
    spec: list[tuple[float, float, float, Optional[float]]] = []
    for c in circles:
        if len(c) == 3:
            spec.append((float(c[0]), float(c[1]), float(c[2]), ring_width))
        elif len(c) == 4:
            spec.append((float(c[0]), float(c[1]), float(c[2]), c[3]))
        else:
            raise ValueError(f"each circle must be (x, y, r) or (x, y, r, ring_width), got {c!r}")
    return _circle_image(
        spec, int(width), int(height), int(background), int(foreground),
        float(noise_sigma), float(occlusion), int(clutter), int(seed),
    )


def circle_experiment_case(
    set: str, index: int, parameter: Optional[float] = None
) -> Tuple[npt.NDArray[numpy.uint8], list[tuple[float, float, float]]]:
    """Image ``index`` of an experiment set of BENCHMARKS.md and its truth ``[(x, y, r), ...]``.

    ``set`` is ``"table1"``, ``"subpixel"``, ``"noise"`` (``parameter`` = sigma, default 40),
    ``"occlusion"`` (fraction, default 0.4), ``"multi"`` (circles, default 5) or ``"clutter"``
    (shapes, default 20): the very images ``softvision circles-experiment`` uses.
    """
    return _circle_experiment_case(set, int(index), None if parameter is None else float(parameter))


__all__ += ["circle_image", "circle_experiment_case"]

# ---- tracking (paper section 2) ------------------------------------------------------------
from ._native import _ball_sequence


def ball_sequence(
    frames: int = 100,
    width: int = 640,
    height: int = 480,
    *,
    seed: int = 0,
    noise_sigma: float = 2.5,
    light_changes: bool = True,
) -> Tuple[npt.NDArray[numpy.uint8], dict[str, npt.NDArray[numpy.generic]]]:
    """The paper's fuzzy-colour-tracking test sequence (section 2.3), generated deterministically.

    A shaded red ball goes once round a circular path over a textured background with distractor
    colours and a brick wall of the ball's hue at half its saturation, under a light that dims,
    brightens, shifts colour and drops suddenly (a cloud); sensor noise of ``noise_sigma`` 8-bit
    levels, seeded by ``seed``. Ball and path scale with ``height`` (radius 30 px and 150 px at 480).

    Returns ``(frames, truth)``: ``frames`` is an ``(N, H, W, 3)`` uint8 array, ``truth`` a dict of
    length-N arrays ``center_x``, ``center_y`` (pixel centres at integer + 0.5), ``radius``,
    ``visible_pixels``, ``light_intensity`` and an ``(N, 3)`` ``light_color``.

    >>> frames, truth = ball_sequence(frames=3, width=160, height=120)
    >>> frames.shape, sorted(truth)[:2]
    ((3, 120, 160, 3), ['center_x', 'center_y'])
    """
    return _ball_sequence(
        int(frames), int(width), int(height), int(seed), float(noise_sigma), bool(light_changes)
    )


__all__ += ["ball_sequence"]
