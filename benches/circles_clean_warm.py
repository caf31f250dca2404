"""Clean-image time, ours against OpenCV HOUGH_GRADIENT, each image's fastest of five calls.

`benches/compare_circles.py` times one call per image; this times the same 100 clean images
(`ga_circle::synthetic::Benchmark::Clean`, seeds 0..99) five times each and keeps each image's
fastest call, so a cold first call (buffers, caches) and the host's jitter drop out. Each round
runs every image through one detector, then the other; ORDER says which goes first ("oc": ours
first, "co": OpenCV first), since on a shared host the first pass of a process is not always
the faster. OpenCV: a 5x5 Gaussian blur (sigma 1), then HOUGH_GRADIENT with compare_circles.py's
best clean parameters (param1=50, param2=15, minDist = r_min).

    python benches/circles_clean_warm.py [ORDER]
"""

import sys
import time

import cv2
import numpy as np

import pysoftvision as sv
from pysoftvision import _native

cv2.setNumThreads(1)
CASES = [_native._circle_benchmark_case("clean", i) for i in range(100)]


def ours(img, r0, r1, k):
    return sv.detect_circles(img, max_circles=k, min_radius=r0, max_radius=r1)


def hough_gradient(img, r0, r1, k):
    blurred = cv2.GaussianBlur(img, (5, 5), 1.0)
    return cv2.HoughCircles(blurred, cv2.HOUGH_GRADIENT, dp=1, minDist=r0, param1=50, param2=15,
                            minRadius=int(r0), maxRadius=int(np.ceil(r1)))


def median_of_fastest(detect):
    fastest = []
    for img, _truth, (r0, r1), k in CASES:
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            detect(img, r0, r1, k)
            best = min(best, time.perf_counter() - t0)
        fastest.append(best)
    return float(np.median(fastest))


def main():
    order = sys.argv[1] if len(sys.argv) > 1 else "oc"
    for rnd in range(3):
        t = {name: median_of_fastest(ours if name == "o" else hough_gradient) for name in order}
        print(f"round {rnd}: ours {1e3 * t['o']:.3f} ms, HOUGH_GRADIENT {1e3 * t['c']:.3f} ms, "
              f"ratio {t['o'] / t['c']:.3f}")


if __name__ == "__main__":
    main()
