#!/usr/bin/env python3
"""GA circle detection side by side: pysoftvision (defaults) vs OpenCV HoughCircles, best-tuned.

Every detector sees the same images in one run: the benchmark subsets of BENCHMARKS.md
(ga_circle::synthetic::Benchmark via pysoftvision._native._circle_benchmark_case: 256x256,
real-valued centres and radii, disc 208 on 48; noise, straight-edged occluders, clutter, low
contrast, four discs per image) and scikit-image's `coins` photograph against the hand-checked
truth in crates/pysoftvision/tests/test_circles.py. Single thread (cv2.setNumThreads(1),
RAYON_NUM_THREADS=1). A circle is found when |e_x|, |e_y| and |e_r| are all <= 1 px (coins: centre
<= 5 px, radius <= 4 px); mean error = mean of the three over the found; false = returned circles
matching none.

    python benches/compare_circles.py                  # every subset (30 images each) and coins
    python benches/compare_circles.py --n 10 --sets noise40 occlusion60 --no-skimage

Parameters:
  ours          detect_circles(img, max_circles=k, min_radius, max_radius, seed=i): the defaults,
                only the subset's radius range and circle count given
  OpenCV        per subset and mode, the best of a sweep on that subset's own images (most found,
                then fewest false): 5x5 Gaussian blur or none x param1 x param2 (HG_GRID, HGA_GRID
                below), dp 1 (HOUGH_GRADIENT) or 1.5 (ALT), minDist = min_radius; the first k
                circles it returns
  scikit-image  canny(sigma=2) -> hough_circle (1-px radius steps) -> hough_circle_peaks(k)
Timing: median per image of the call (blur and edges included).
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("RAYON_NUM_THREADS", "1")
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import skimage  # noqa: E402
import skimage.data  # noqa: E402
import skimage.feature  # noqa: E402
import skimage.transform  # noqa: E402

import pysoftvision as sv  # noqa: E402

cv2.setNumThreads(1)

# The benchmark subsets of BENCHMARKS.md (ga_circle::synthetic::Benchmark; 256x256, real-valued
# truth): each case is (image, truth, (r_min, r_max), circles per image).
SUBSETS = ["clean", "noise10", "noise20", "noise40", "occlusion20", "occlusion40", "occlusion60",
           "clutter20", "contrast80", "contrast40", "multi4", "brick", "gravel"]

# The OpenCV sweep, per subset and mode, scored on the subset's own images (so OpenCV gets the
# parameters that suit each subset best, which a user would not know in advance): a 5x5
# Gaussian blur (sigma 1) or none, then every (param1, param2) below; minDist = r_min.
HG_GRID = [(p1, p2) for p1 in (50, 100, 200, 300) for p2 in (15, 20, 30, 40, 60)]
HGA_GRID = [(p1, p2) for p1 in (50, 100, 200, 300) for p2 in (0.3, 0.5, 0.7, 0.8, 0.9)]


def ours(img, rr, k, seed):
    found = sv.detect_circles(img, max_circles=k, min_radius=rr[0], max_radius=rr[1], seed=seed)
    return [(c.center_x, c.center_y, c.radius) for c in found]


def opencv(method, p1, p2, blur):
    def run(img, rr, k, seed):
        src = cv2.GaussianBlur(img, (5, 5), 1.0) if blur else img
        dp = 1 if method == cv2.HOUGH_GRADIENT else 1.5
        found = cv2.HoughCircles(src, method, dp=dp, minDist=rr[0], param1=p1, param2=p2,
                                 minRadius=int(rr[0]), maxRadius=int(np.ceil(rr[1])))
        if found is None:
            return []
        return [tuple(map(float, c)) for c in found[0][:k]]
    return run


def skimage_hough(img, rr, k, seed):
    edges = skimage.feature.canny(img, sigma=2.0)
    radii = np.arange(int(rr[0]), int(np.ceil(rr[1])) + 1)
    acc = skimage.transform.hough_circle(edges, radii)
    _, cx, cy, r = skimage.transform.hough_circle_peaks(acc, radii, min_xdistance=int(rr[0]),
                                                        min_ydistance=int(rr[0]), total_num_peaks=k)
    return [(float(a), float(b), float(c)) for a, b, c in zip(cx, cy, r)]


def score(found, truth, tol=1.0):
    """(true circles within tol on x, y and r; their |e|; false circles), greedy one-to-one."""
    used, errs = set(), []
    for x, y, r in truth:
        best = None
        for j, c in enumerate(found):
            e = (abs(c[0] - x), abs(c[1] - y), abs(c[2] - r))
            if j not in used and max(e) <= tol and (best is None or sum(e) < sum(best[1])):
                best = (j, e)
        if best:
            used.add(best[0])
            errs.append(best[1])
    return len(errs), errs, len(found) - len(used)


def run(fn, cases):
    hits, errs, false, times = 0, [], 0, []
    for i, (img, truth, rr, k) in enumerate(cases):
        t0 = time.perf_counter()
        found = fn(img, rr, k, i)
        times.append((time.perf_counter() - t0) * 1e3)
        h, e, f = score(found, truth)
        hits, false = hits + h, false + f
        errs += e
    n = sum(len(c[1]) for c in cases)
    mean = float(np.mean(errs)) if errs else float("nan")
    return dict(hits=hits, n=n, mean=mean, false=false / len(cases), ms=statistics.median(times))


def sweep(method, grid, cases):
    """The best (blur, param1, param2) on these cases: most found, then fewest false. A setting
    that takes over 0.2 s on the first image (HOUGH_GRADIENT drowning in noise) is skipped."""
    best = None
    for blur in (False, True):
        for p1, p2 in grid:
            fn = opencv(method, p1, p2, blur)
            img, _, rr, k = cases[0]
            t0 = time.perf_counter()
            fn(img, rr, k, 0)
            if time.perf_counter() - t0 > 0.2:
                continue
            r = run(fn, cases)
            key = (r["hits"], -r["false"], -r["mean"] if r["mean"] == r["mean"] else -9)
            if best is None or key > best[0]:
                best = (key, (blur, p1, p2), r)
    return best[1], best[2]


def evaluate(name, n, with_skimage):
    cases = [sv._native._circle_benchmark_case(name, i) for i in range(n)]
    rows = [("pysoftvision (defaults)", "", run(ours, cases))]
    for label, method, grid in (("OpenCV HOUGH_GRADIENT", cv2.HOUGH_GRADIENT, HG_GRID),
                                ("OpenCV HOUGH_GRADIENT_ALT", cv2.HOUGH_GRADIENT_ALT, HGA_GRID)):
        (blur, p1, p2), r = sweep(method, grid, cases)
        rows.append((label, f"{'blur, ' if blur else ''}param1={p1}, param2={p2}", r))
    if with_skimage:
        rows.append(("scikit-image canny(2) + hough_circle", "", run(skimage_hough, cases)))
    return rows


# The coins' hand-checked truth lives in the tests; the user's call: the radius range and a
# generous circle count, nothing else.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "crates/pysoftvision/tests"))
from test_circles import COINS, match as _match  # noqa: E402

COINS_OPTIONS = dict(max_circles=30, min_radius=15, max_radius=40)


def match_coins(found, truth=COINS):
    return _match([sv.Circle(*c) for c in found], truth)


def coins(out: Path):
    """The 24 coins against the truth of tests/test_circles.py (centre within 5 px, radius 4 px)."""
    img = skimage.data.coins()
    lines = [f"\n### coins ({img.shape[1]}x{img.shape[0]}, 24 coins, radius range 15-40)\n",
             "| detector | parameters | coins found (of 24) | false circles | median ms |", "|---|---|---|---|---|"]
    per_seed, times = [], []
    for seed in range(10):
        t0 = time.perf_counter()
        f = sv.detect_circles(img, seed=seed, **COINS_OPTIONS)
        times.append((time.perf_counter() - t0) * 1e3)
        per_seed.append(match_coins([(c.center_x, c.center_y, c.radius) for c in f]))
        if seed == 0:
            overlay = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
            for c in f:
                cv2.circle(overlay, (round(c.center_x), round(c.center_y)), round(c.radius), (0, 0, 255), 1)
            cv2.imwrite(str(out / "coins_overlay.png"), overlay)
    lines.append(f"| pysoftvision, seeds 0-9 | defaults, max_circles=30 | {min(t for t, _ in per_seed)}-"
                 f"{max(t for t, _ in per_seed)} | {min(f for _, f in per_seed)}-{max(f for _, f in per_seed)} | "
                 f"{statistics.median(times):.1f} |")
    for name, method, grid in (("HOUGH_GRADIENT", cv2.HOUGH_GRADIENT, HG_GRID),
                               ("HOUGH_GRADIENT_ALT", cv2.HOUGH_GRADIENT_ALT, HGA_GRID)):
        results = []
        for blur in (False, True):
            for p1, p2 in grid:
                fn = opencv(method, p1, p2, blur)
                t0 = time.perf_counter()
                c = fn(img, (15, 40), 30, 0)
                dt = (time.perf_counter() - t0) * 1e3
                tp, fp = match_coins(c)
                results.append((tp - fp, tp, -fp, dt, blur, p1, p2))
        _, tp, nfp, dt, blur, p1, p2 = max(results)
        lines.append(f"| OpenCV {name}, best of {len(results)} | {'blur, ' if blur else ''}param1={p1}, "
                     f"param2={p2} | {tp} | {-nfp} | {dt:.1f} |")
    t0 = time.perf_counter()
    c = skimage_hough(img, (15, 40), 24, 0)
    dt = (time.perf_counter() - t0) * 1e3
    tp, fp = match_coins(c)
    lines.append(f"| scikit-image canny(2) + hough_circle_peaks(24) | | {tp} | {fp} | {dt:.1f} |")
    print("\n".join(lines))
    return lines


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=30, help="images per subset (default 30)")
    p.add_argument("--sets", nargs="*", default=SUBSETS + ["coins"])
    p.add_argument("--no-skimage", action="store_true", help="skip scikit-image (~0.3 s per image)")
    p.add_argument("--out", type=Path, default=Path("out/compare_circles"))
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"# circles: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"OpenCV {cv2.__version__}, scikit-image {skimage.__version__}, pysoftvision {sv.__version__}; "
          "single thread\n")
    lines = ["| subset | detector | parameters (best of the sweep) | within 1 px | mean error px | "
             "false / image | median ms |", "|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    for s in args.sets:
        if s == "coins":
            continue
        for label, params, r in evaluate(s, args.n, not args.no_skimage):
            lines.append(f"| {s} | {label} | {params} | {r['hits']}/{r['n']} ({100 * r['hits'] / r['n']:.0f} %) | "
                         f"{r['mean']:.3f} | {r['false']:.2f} | {r['ms']:.3f} |")
            print(lines[-1], flush=True)
    if "coins" in args.sets:
        lines += coins(args.out)
    (args.out / "compare_circles.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
