"""Circles on textured photographs: discs composited on scikit-image's grey textures, ours with defaults.

Each image: three discs (r 10–45, grey level 30 or 225, anti-aliased, non-integer centre and
radius) on a 256x256 resize of one of scikit-image's photographs, Gaussian noise sigma 5; ten
images per background, seeded. A disc is found when |centre error| + |radius error| <= 2 px.
softvision: `detect_circles(img, max_circles=3, min_radius=8, max_radius=50)`, nothing else.
OpenCV: HOUGH_GRADIENT after a 5x5 Gaussian blur (sigma 1.5), param1=100, param2=30, the first
three circles (one setting for all backgrounds: a user's first try, not a per-set sweep).
The set was first made as a held-out check; the dense-map retry's constants were then chosen on
it, so it is no longer held out (the procedural `brick` and `gravel` subsets are the second check).

    python benches/circles_on_textures.py
"""

import time

import cv2
import numpy as np
from skimage import color, data, transform

import pysoftvision as sv

BACKGROUNDS = ["camera", "brick", "grass", "gravel", "text", "moon", "page"]
IMAGES = 10
DISCS = 3


def scene(background, rng):
    """One image: the background resized to 256x256 (values 0..255) with DISCS discs on it."""
    img = transform.resize(background, (256, 256), anti_aliasing=True) * 255.0
    yy, xx = np.mgrid[0:256, 0:256]
    truth = []
    while len(truth) < DISCS:
        r = rng.uniform(10, 45)
        x, y = rng.uniform(r + 2, 254 - r), rng.uniform(r + 2, 254 - r)
        if all(np.hypot(x - a, y - b) >= r + c + 4 for a, b, c in truth):
            truth.append((x, y, r))
    for x, y, r in truth:
        coverage = np.clip(r + 0.5 - np.hypot(xx - x, yy - y), 0.0, 1.0)
        img = img * (1 - coverage) + rng.choice([30.0, 225.0]) * coverage
    noisy = img + rng.normal(0.0, 5.0, img.shape)
    return np.clip(noisy, 0, 255).astype(np.uint8), truth


def score(found, truth):
    """(discs found, false circles): each true disc takes the nearest unused circle within 2 px."""
    hits, used = 0, set()
    for x, y, r in truth:
        best = min(
            ((np.hypot(cx - x, cy - y) + abs(cr - r), k)
             for k, (cx, cy, cr) in enumerate(found) if k not in used),
            default=(np.inf, None),
        )
        if best[0] <= 2.0:
            hits += 1
            used.add(best[1])
    return hits, len(found) - len(used)


def main():
    cv2.setNumThreads(1)
    rng = np.random.default_rng(7)
    print(f"{IMAGES} images x {DISCS} discs per background; OpenCV {cv2.__version__}, 1 thread")
    print("| background | softvision found | false | median ms | OpenCV found | false | median ms |")
    print("|---|---|---|---|---|---|---|")
    for name in BACKGROUNDS:
        background = getattr(data, name)()
        if background.ndim == 3:
            background = color.rgb2gray(background)
        else:
            background = background / 255.0
        ours, theirs, t_ours, t_theirs = [0, 0], [0, 0], [], []
        for _ in range(IMAGES):
            img, truth = scene(background, rng)
            t0 = time.perf_counter()
            circles = sv.detect_circles(img, max_circles=3, min_radius=8, max_radius=50)
            t_ours.append(time.perf_counter() - t0)
            found = [(c.center_x, c.center_y, c.radius) for c in circles]
            ours = [a + b for a, b in zip(ours, score(found, truth))]
            t0 = time.perf_counter()
            cv = cv2.HoughCircles(cv2.GaussianBlur(img, (5, 5), 1.5), cv2.HOUGH_GRADIENT, 1, 20,
                                  param1=100, param2=30, minRadius=8, maxRadius=50)
            t_theirs.append(time.perf_counter() - t0)
            found = [] if cv is None else [tuple(c) for c in cv[0][:3]]
            theirs = [a + b for a, b in zip(theirs, score(found, truth))]
        n = IMAGES * DISCS
        print(f"| {name} | {ours[0]}/{n} | {ours[1]} | {1e3 * np.median(t_ours):.2f} | "
              f"{theirs[0]}/{n} | {theirs[1]} | {1e3 * np.median(t_theirs):.2f} |")


if __name__ == "__main__":
    main()
