#!/usr/bin/env python3
"""GA circle detection side by side: pysoftvision vs OpenCV HoughCircles and scikit-image Hough.

Every detector sees the same images in one run — the experiment sets of `softvision
circles-experiment` (pysoftvision.synthetic.circle_experiment_case: 256x256, anti-aliased disks,
level 192 on 64) — plus scikit-image's bundled `coins` photograph. Single thread
(cv2.setNumThreads(1), RAYON_NUM_THREADS=1, BLAS threads 1). A circle counts as detected when
|e_x|, |e_y| and |e_r| are all <= 1 px; errors are averaged over the detected.

    python benches/compare_circles.py                 # all sets, writes out/compare_circles/
    python benches/compare_circles.py --n 10          # fewer images per harder set
    python benches/compare_circles.py --sets table1 noise40

Parameters (fixed before the run, the same for every set; radius range per set as the CLI's):
  ours        detect_circles(img, min_radius, max_radius, seed=i), presmooth=True on noisy sets
  HOUGH_GRADIENT      dp=1, minDist=20, param1=100, param2=20 (OpenCV docs' typical values)
  HOUGH_GRADIENT_ALT  dp=1.5, minDist=20, param1=300, param2=0.85
  scikit-image        canny(sigma=2) -> hough_circle(radii 1-px steps) -> best peak, by argmax
                      ("argmax") and by hough_circle_peaks ("peaks", Table 1 only: ~0.5 s/image)
  On the noisy sets every Hough variant gets a 5x5 Gaussian blur first (timed), as ours
  gets its 5-tap binomial.
Timing: median per image of the call(s), blur and edge detection included.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("RAYON_NUM_THREADS", "1")
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import skimage  # noqa: E402
import skimage.data  # noqa: E402
import skimage.feature  # noqa: E402
import skimage.transform  # noqa: E402

import pysoftvision as sv  # noqa: E402
from pysoftvision.synthetic import circle_experiment_case  # noqa: E402

cv2.setNumThreads(1)

# name -> (set, parameter, (r_min, r_max), noisy, images)
SETS = {
    "table1": ("table1", None, (8, 80), False, 10),
    "subpixel": ("subpixel", None, (8, 70), False, None),
    "noise20": ("noise", 20.0, (8, 80), True, None),
    "noise40": ("noise", 40.0, (8, 80), True, None),
    "occlusion40": ("occlusion", 0.4, (8, 80), False, None),
}


def ours(img, rr, noisy, seed):
    (c,) = sv.detect_circles(img, min_radius=rr[0], max_radius=rr[1], seed=seed, presmooth=noisy) or [None]
    return None if c is None else (c.center_x, c.center_y, c.radius)


def opencv(method):
    def run(img, rr, noisy, seed):
        src = cv2.GaussianBlur(img, (5, 5), 1.0) if noisy else img
        if method == cv2.HOUGH_GRADIENT:
            found = cv2.HoughCircles(src, method, dp=1, minDist=20, param1=100, param2=20,
                                     minRadius=rr[0], maxRadius=rr[1])
        else:
            found = cv2.HoughCircles(src, method, dp=1.5, minDist=20, param1=300, param2=0.85,
                                     minRadius=rr[0], maxRadius=rr[1])
        if found is None:
            return None
        x, y, r = found[0][0]
        return float(x), float(y), float(r)
    return run


def skimage_hough(peaks):
    def run(img, rr, noisy, seed):
        src = cv2.GaussianBlur(img, (5, 5), 1.0) if noisy else img
        edges = skimage.feature.canny(src, sigma=2.0)
        radii = np.arange(rr[0], rr[1] + 1)
        acc = skimage.transform.hough_circle(edges, radii)
        if peaks:
            _, cx, cy, r = skimage.transform.hough_circle_peaks(acc, radii, total_num_peaks=1)
            if len(cx) == 0:
                return None
            return float(cx[0]), float(cy[0]), float(r[0])
        k, y, x = np.unravel_index(np.argmax(acc), acc.shape)
        return float(x), float(y), float(radii[k])
    return run


DETECTORS = {
    "pysoftvision (GA)": ours,
    "OpenCV HOUGH_GRADIENT": opencv(cv2.HOUGH_GRADIENT),
    "OpenCV HOUGH_GRADIENT_ALT": opencv(cv2.HOUGH_GRADIENT_ALT),
    "scikit-image (argmax)": skimage_hough(False),
    "scikit-image (peaks)": skimage_hough(True),
}


def evaluate(set_name, n):
    kind, param, rr, noisy, fixed = SETS[set_name]
    count = fixed or n
    cases = [circle_experiment_case(kind, i, param) for i in range(count)]
    rows = []
    for name, fn in DETECTORS.items():
        if name == "scikit-image (peaks)" and set_name != "table1":
            continue
        times, errs, hits = [], [], 0
        for i, (img, truth) in enumerate(cases):
            t0 = time.perf_counter()
            c = fn(img, rr, noisy, i)
            times.append((time.perf_counter() - t0) * 1e3)
            if c is None:
                continue
            x, y, r = truth[0]
            e = (abs(c[0] - x), abs(c[1] - y), abs(c[2] - r))
            if max(e) <= 1.0:
                hits += 1
                errs.append(e)
        e = np.array(errs) if errs else np.full((1, 3), np.nan)
        rows.append((name, hits, count, e.mean(axis=0), e.max(axis=0), statistics.median(times)))
    return rows


COINS_OPTIONS = dict(max_circles=40, min_radius=14, max_radius=36, presmooth=True, edge_threshold=100)


def match_coins(found, truth, tol_c=5.0, tol_r=4.0):
    """(true positives, false circles): greedy one-to-one matching by centre distance."""
    used, tp = set(), 0
    for c in found:
        best = min(((np.hypot(c[0] - t[0], c[1] - t[1]), j) for j, t in enumerate(truth) if j not in used),
                   default=(np.inf, None))
        if best[0] <= tol_c and abs(c[2] - truth[best[1]][2]) <= tol_r:
            used.add(best[1])
            tp += 1
    return tp, len(found) - tp


def coins(out: Path):
    """The 24 coins. The reference circles are our seed-0 detection, checked by eye on the overlay
    (every coin outlined, nothing else); other seeds and the Hough detectors are scored against
    it (centre within 5 px, radius within 4 px)."""
    img = skimage.data.coins()
    t0 = time.perf_counter()
    found = sv.detect_circles(img, seed=0, **COINS_OPTIONS)
    ms = (time.perf_counter() - t0) * 1e3
    truth = [(c.center_x, c.center_y, c.radius) for c in found]
    overlay = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    for c in found:
        cv2.circle(overlay, (round(c.center_x), round(c.center_y)), round(c.radius), (0, 0, 255), 1)
        cv2.circle(overlay, (round(c.center_x), round(c.center_y)), 1, (0, 0, 255), -1)
    cv2.imwrite(str(out / "coins_overlay.png"), overlay)
    lines = [f"\n### coins ({img.shape[1]}x{img.shape[0]}, 24 coins)\n",
             f"pysoftvision seed 0: {len(found)} circles in {ms:.1f} ms -> {out / 'coins_overlay.png'}\n",
             "| detector | coins found (of 24) | false circles | median ms |", "|---|---|---|---|"]
    per_seed, times = [], []
    for seed in range(10):
        t0 = time.perf_counter()
        f = sv.detect_circles(img, seed=seed, **COINS_OPTIONS)
        times.append((time.perf_counter() - t0) * 1e3)
        per_seed.append(match_coins([(c.center_x, c.center_y, c.radius) for c in f], truth))
    lines.append(f"| pysoftvision, seeds 0-9 | {min(t for t, _ in per_seed)}-{max(t for t, _ in per_seed)} | "
                 f"{min(f for _, f in per_seed)}-{max(f for _, f in per_seed)} | {statistics.median(times):.1f} |")
    best = None
    for method in (cv2.HOUGH_GRADIENT, cv2.HOUGH_GRADIENT_ALT):
        grid = ([(p1, p2) for p1 in (50, 100, 150, 200) for p2 in (15, 20, 25, 30, 40, 50)]
                if method == cv2.HOUGH_GRADIENT else
                [(p1, p2) for p1 in (100, 200, 300) for p2 in (0.5, 0.6, 0.7, 0.8, 0.9)])
        results = []
        for p1, p2 in grid:
            t0 = time.perf_counter()
            c = cv2.HoughCircles(img, method, dp=1 if method == cv2.HOUGH_GRADIENT else 1.5, minDist=20,
                                 param1=p1, param2=p2, minRadius=14, maxRadius=36)
            dt = (time.perf_counter() - t0) * 1e3
            c = [] if c is None else [tuple(map(float, x)) for x in c[0]]
            tp, fp = match_coins(c, truth)
            results.append((tp - fp, tp, fp, dt, p1, p2))
        score, tp, fp, dt, p1, p2 = max(results)
        name = "HOUGH_GRADIENT" if method == cv2.HOUGH_GRADIENT else "HOUGH_GRADIENT_ALT"
        lines.append(f"| OpenCV {name}, best of a {len(grid)}-point grid (param1={p1}, param2={p2}) | {tp} | {fp} | {dt:.1f} |")
    t0 = time.perf_counter()
    radii = np.arange(14, 37)
    acc = skimage.transform.hough_circle(skimage.feature.canny(img, sigma=2.0), radii)
    _, cx, cy, rr = skimage.transform.hough_circle_peaks(acc, radii, min_xdistance=20, min_ydistance=20,
                                                         total_num_peaks=24)
    dt = (time.perf_counter() - t0) * 1e3
    tp, fp = match_coins(list(zip(cx.astype(float), cy.astype(float), rr.astype(float))), truth)
    lines.append(f"| scikit-image canny(2) + hough_circle_peaks(total_num_peaks=24) | {tp} | {fp} | {dt:.1f} |")
    print("\n".join(lines))
    for c in sorted(found, key=lambda c: (round(c.center_y / 40), c.center_x)):
        print(f"  {c!r}")
    return lines


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=30, help="images per harder set (default 30)")
    p.add_argument("--sets", nargs="*", default=list(SETS) + ["coins"])
    p.add_argument("--out", type=Path, default=Path("out/compare_circles"))
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"# circles: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"OpenCV {cv2.__version__}, scikit-image {skimage.__version__}, pysoftvision {sv.__version__}; "
          "single thread\n")
    lines = []
    for s in args.sets:
        if s == "coins":
            continue
        rows = evaluate(s, args.n)
        base = rows[0][5]
        lines.append(f"\n### {s}\n")
        lines.append("| detector | within 1 px | mean \\|e_x\\| | mean \\|e_y\\| | mean \\|e_r\\| | max \\|e_x\\| | max \\|e_y\\| | max \\|e_r\\| | median ms | time / ours |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for name, hits, count, mean, mx, med in rows:
            lines.append(f"| {name} | {hits}/{count} | {mean[0]:.3f} | {mean[1]:.3f} | {mean[2]:.3f} | "
                         f"{mx[0]:.3f} | {mx[1]:.3f} | {mx[2]:.3f} | {med:.3f} | {med / base:.1f}x |")
        print("\n".join(lines[-(len(rows) + 3):]), flush=True)
    if "coins" in args.sets:
        lines += coins(args.out)
    (args.out / "compare_circles.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
