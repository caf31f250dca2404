"""Real-scene tracking sequences: a shaded ball composited onto photographs that ship with
scikit-image, with ground truth per frame.

Each sequence is chosen so that its photograph holds colours near its target's (the lesson of
issue 12: a benchmark must discriminate). What happens in every one of them:

- **Target**: a Lambertian ball lit from one side (light from the upper left, about 60° off the
  view axis) with 20 % ambient, anti-aliased edge; it moves on a smooth Lissajous-like path.
- **Light** (scene-wide, on the photograph too): intensity dims to 50 %, comes back and
  brightens to 115 %; its colour warms to (1, 0.85, 0.62) while dim and turns cool
  (0.88, 0.95, 1.1) at the end. Light multiplies linear RGB.
- **Partial occlusion**: a grey pole crosses the ball's path, covering up to a fifth of it.
- **Leaving and returning**: the ball leaves through one edge of the frame, stays out for a few
  frames and comes back.
- **Sensor noise**: Gaussian, sigma 2 levels, seeded.

Ground truth (pixel centres at integer coordinates, as everywhere in softvision): the ball's
centre and radius, how much of it can be seen (``visible_fraction``: in the frame and not behind
the pole); ``visible``: the whole ball is in the frame and at least 60 % of it can be seen — the
frames where a tracker must report ``found`` within 4 px of the centre (a ball cut by the frame's
edge has its visible centroid away from its centre, so those frames are not scored); ``gone``:
none of it can be seen, the frames where it must report ``found=False``.

>>> frames, truth = real_scene_sequence("red-coffee", frames=8)
>>> frames.shape[0], frames.dtype.name, bool(truth["visible"][0])
(8, 'uint8', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Tuple

import numpy as np

__all__ = ["HELD_OUT", "SEQUENCES", "SceneSpec", "real_scene_sequence", "roi_of", "score"]


@dataclass(frozen=True)
class SceneSpec:
    """One sequence: which photograph, which ball, and why they make a hard pair."""

    background: str
    """Name of the ``skimage.data`` photograph."""
    albedo: Tuple[int, int, int]
    """The ball's sRGB colour under full white light."""
    radius: float
    """Ball radius, px."""
    why: str
    """Which colours of the photograph are near the ball's."""
    exit_edge: str = "right"
    """The edge the ball leaves through: "right", "left", "top" or "bottom"."""


SEQUENCES: Dict[str, SceneSpec] = {
    "red-coffee": SceneSpec(
        "coffee", (200, 35, 75), 24.0,
        "the red saucer and cup, the red-brown wood of the table", "right"),
    "orange-chelsea": SceneSpec(
        "chelsea", (215, 120, 50), 22.0,
        "the cat's ginger fur in light and shade", "left"),
    "blue-astronaut": SceneSpec(
        "astronaut", (45, 70, 170), 22.0,
        "the flag's blue, the suit's shaded blue-grey and the dark background", "top"),
    "green-rocket": SceneSpec(
        "rocket", (60, 140, 60), 20.0,
        "the trees' greens in sun and shade", "bottom"),
}

HELD_OUT: Dict[str, SceneSpec] = {
    "yellow-coffee": SceneSpec(
        "coffee", (225, 180, 50), 22.0, "the cream and the light wood", "left"),
    "skin-astronaut": SceneSpec(
        "astronaut", (225, 170, 140), 22.0, "the face and hands", "right"),
    "red-astronaut": SceneSpec(
        "astronaut", (190, 40, 40), 20.0, "the flag's red stripes", "bottom"),
    "brown-chelsea": SceneSpec(
        "chelsea", (150, 100, 70), 22.0, "the cat's brown fur and the dark wall", "top"),
    "green-chelsea": SceneSpec(
        "chelsea", (90, 140, 60), 22.0, "few greens: a control", "right"),
    "blue-rocket": SceneSpec(
        "rocket", (70, 110, 190), 20.0, "the evening sky's blue, which the ball leaves into", "top"),
    "white-rocket": SceneSpec(
        "rocket", (220, 220, 215), 20.0, "the rocket's white body and the lights", "left"),
    "purple-coffee": SceneSpec(
        "coffee", (120, 60, 150), 22.0, "few purples: a control", "bottom"),
}
"""A second set, made after the tracker's defaults were settled on :data:`SEQUENCES` and never
used to choose them: other targets on the same photographs, the same light, pole and exit. It
tells whether the defaults generalise; ``benches/compare_tracking.py --set held-out`` runs it."""

_WARM = np.array([1.0, 0.85, 0.62])
_COOL = np.array([0.88, 0.95, 1.1])
_AMBIENT = 0.2


def _decode(srgb: np.ndarray) -> np.ndarray:
    c = srgb / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _encode(lin: np.ndarray) -> np.ndarray:
    lin = np.clip(lin, 0.0, 1.0)
    return np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055) * 255.0


def _light(s: float) -> Tuple[float, np.ndarray]:
    """Intensity and colour gain at time ``s`` in [0, 1]."""
    ease = lambda t: 0.5 - 0.5 * math.cos(math.pi * min(max(t, 0.0), 1.0))  # noqa: E731
    if s < 0.35:
        intensity = 1.0 - 0.5 * ease(s / 0.35)
    elif s < 0.75:
        intensity = 0.5 + 0.65 * ease((s - 0.35) / 0.4)
    else:
        intensity = 1.15
    if s < 0.4:
        color = np.ones(3) + (_WARM - 1.0) * ease(s / 0.4)
    elif s < 0.7:
        color = _WARM + (np.ones(3) - _WARM) * ease((s - 0.4) / 0.3)
    else:
        color = np.ones(3) + (_COOL - 1.0) * ease((s - 0.7) / 0.3)
    return intensity, color


def _path(spec: SceneSpec, w: int, h: int, n: int) -> List[Tuple[float, float]]:
    """The ball's centre per frame: a smooth loop about the frame centre, with an excursion out
    of one edge and back during s in [0.55, 0.75]."""
    cx, cy = (w - 1) / 2, (h - 1) / 2
    ax, ay = 0.28 * w, 0.26 * h
    out = []
    for i in range(n):
        s = i / max(n - 1, 1)
        t = 2 * math.pi * s
        x = cx + ax * math.sin(t)
        y = cy + ay * math.sin(2 * t + 0.6)
        # The excursion: a bump that carries the ball 2.5 radii beyond the edge and back.
        bump = max(0.0, math.sin(math.pi * (s - 0.55) / 0.2)) if 0.55 <= s <= 0.75 else 0.0
        if spec.exit_edge == "right":
            x += bump * (w - 1 + 2.5 * spec.radius - x)
        elif spec.exit_edge == "left":
            x -= bump * (x + 2.5 * spec.radius)
        elif spec.exit_edge == "top":
            y -= bump * (y + 2.5 * spec.radius)
        else:
            y += bump * (h - 1 + 2.5 * spec.radius - y)
        out.append((x, y))
    return out


def _background(name: str) -> np.ndarray:
    from skimage import data

    img = getattr(data, name)()
    if img.ndim != 3 or img.shape[2] < 3:
        raise ValueError(f"skimage.data.{name} is not a colour photograph")
    return np.ascontiguousarray(img[..., :3]).astype(np.uint8)


def roi_of(truth: Dict[str, np.ndarray], i: int = 0, shrink: float = 0.7) -> Tuple[int, int, int, int]:
    """A user's ROI on frame ``i``: a square inside the ball, ``shrink`` times its diameter,
    as integers ``(x, y, w, h)``."""
    r = float(truth["radius"][i]) * shrink
    x, y = float(truth["center_x"][i]), float(truth["center_y"][i])
    side = int(round(2 * r))
    return (int(round(x - r)), int(round(y - r)), side, side)


def real_scene_sequence(
    name: str, frames: int = 120, seed: int = 0, noise_sigma: float = 2.0
) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """The sequence ``name`` (a key of :data:`SEQUENCES` or :data:`HELD_OUT`): ``(frames, truth)``, frames an
    ``(N, H, W, 3)`` uint8 array, truth a dict of per-frame arrays (see the module docs).

    Deterministic: the same ``name``, ``frames`` and ``seed`` give the same pixels. A shorter
    sequence is the same motion and light, sampled more coarsely.
    """
    spec = SEQUENCES.get(name) or HELD_OUT.get(name)
    if spec is None:
        raise KeyError(
            f"unknown sequence {name!r}; known: {', '.join(SEQUENCES)}, "
            f"and held out: {', '.join(HELD_OUT)}")
    if frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames}")
    bg = _decode(_background(spec.background).astype(np.float64)).astype(np.float32)
    h, w = bg.shape[:2]
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    albedo = _decode(np.array(spec.albedo, np.float64))
    light_dir = np.array([-0.75, -0.45, 0.5])
    light_dir /= np.linalg.norm(light_dir)
    r = spec.radius
    path = _path(spec, w, h, frames)
    # The pole: a vertical grey bar 0.3 r wide where the ball is at s = 0.3, off its centre:
    # it hides up to a fifth of the ball, whose visible centroid then moves by up to 0.1 r.
    pole_x = path[int(round(0.3 * (frames - 1)))][0] + 0.45 * r
    pole_half = 0.15 * r
    pole_lin = _decode(np.array([120.0, 120.0, 118.0]))
    pole = np.abs(xx - pole_x) <= pole_half
    out = np.empty((frames, h, w, 3), np.uint8)
    truth: Dict[str, list] = {k: [] for k in (
        "center_x", "center_y", "radius", "visible_fraction", "visible", "gone",
        "light_intensity")}
    full_area = math.pi * r * r
    # Encoding through a table of 4096 linear steps: within 1 level of the exact curve, and the
    # sensor noise is 2.
    lut = _encode(np.linspace(0.0, 1.0, 4097)).astype(np.float32)
    for i, (cx, cy) in enumerate(path):
        s = i / (frames - 1)
        intensity, color = _light(s)
        gain = intensity * color
        lin = bg * gain.astype(np.float32)
        # The ball, in the patch it can touch.
        x0, x1 = max(int(cx - r - 2), 0), min(int(cx + r + 3), w)
        y0, y1 = max(int(cy - r - 2), 0), min(int(cy + r + 3), h)
        seen = 0.0
        if x0 < x1 and y0 < y1:
            dx, dy = xx[y0:y1, x0:x1] - cx, yy[y0:y1, x0:x1] - cy
            d = np.sqrt(dx * dx + dy * dy)
            coverage = np.clip(r + 0.5 - d, 0.0, 1.0)
            on = coverage > 0
            nx, ny = dx[on] / r, dy[on] / r
            nz = np.sqrt(np.clip(1.0 - nx * nx - ny * ny, 0.0, 1.0))
            lambert = np.clip(nx * light_dir[0] + ny * light_dir[1] + nz * light_dir[2], 0.0, None)
            shade = _AMBIENT + (1.0 - _AMBIENT) * lambert
            ball = albedo[None, :] * gain[None, :] * shade[:, None]
            c = coverage[on][:, None]
            patch = lin[y0:y1, x0:x1]
            patch[on] = patch[on] * (1 - c) + ball * c
            seen = float(np.count_nonzero((d <= r) & ~pole[y0:y1, x0:x1]))
        lin[pole] = pole_lin * gain
        idx = np.clip(lin * 4096.0, 0, 4096).astype(np.int32)
        noisy = lut[idx] + rng.normal(0.0, noise_sigma, lin.shape).astype(np.float32)
        out[i] = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
        fraction = seen / full_area
        inside = r <= cx <= w - 1 - r and r <= cy <= h - 1 - r
        truth["center_x"].append(cx)
        truth["center_y"].append(cy)
        truth["radius"].append(r)
        truth["visible_fraction"].append(fraction)
        truth["visible"].append(inside and fraction >= 0.6)
        truth["gone"].append(seen == 0)
        truth["light_intensity"].append(intensity)
    arrays = {k: np.asarray(v) for k, v in truth.items()}
    return out, arrays



def score(out, truth: Dict[str, np.ndarray]) -> Dict[str, object]:
    """How a tracker did on a sequence, from its per-frame ``(found, center_x, center_y)``:

    - ``frames_within_4px``: visible frames where it reported the ball within 4 px;
    - ``mean_error_px`` / ``max_error_px``: over the visible frames it reported found (a visible
      frame reported lost is a miss, counted in ``frames_found_wrong``, not an error);
    - ``frames_found_wrong``: visible frames reported lost plus gone frames reported found;
    - ``frames_to_lost_after_leaving``: frames from the first gone frame to the first
      ``found=False`` (None: never);
    - ``frames_to_found_after_return``: frames from the first visible frame after the gone
      stretch to the first ``found=True`` (None: never).
    """
    tx, ty = truth["center_x"], truth["center_y"]
    visible, gone = truth["visible"], truth["gone"]
    errs, within, wrong = [], 0, 0
    for i, (found, x, y) in enumerate(out):
        if visible[i]:
            if found:
                e = float(np.hypot(x - tx[i], y - ty[i]))
                errs.append(e)
                within += e <= 4.0
            else:
                wrong += 1
        elif gone[i] and found:
            wrong += 1
    n = len(out)
    first_gone = next((i for i in range(n) if gone[i]), None)
    leave = back = None
    if first_gone is not None:
        leave = next((i - first_gone for i in range(first_gone, n) if not out[i][0]), None)
        last_gone = max(i for i in range(n) if gone[i])
        first_back = next((i for i in range(last_gone + 1, n) if visible[i]), None)
        if first_back is not None:
            back = next((i - first_back for i in range(first_back, n) if out[i][0]), None)
    return {
        "visible_frames": int(np.sum(visible)),
        "frames_within_4px": int(within),
        "mean_error_px": float(np.mean(errs)) if errs else float("nan"),
        "max_error_px": float(np.max(errs)) if errs else float("nan"),
        "frames_found_wrong": int(wrong),
        "frames_to_lost_after_leaving": leave,
        "frames_to_found_after_return": back,
    }
