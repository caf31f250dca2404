"""Monte Carlo Hausdorff search vs the exhaustive one vs OpenCV's matchTemplate on the distance
transform, on the same seeded 320x240 edge scenes, in one run.

    python benches/compare_hausdorff.py [--n 50]

Times are the thread's CPU time (time.thread_time): the shared machine's load inflates wall time.

OpenCV's peer: the distance transform of the edge image (cv2.distanceTransform, L2, exact)
correlated with the model's point mask by cv2.matchTemplate(TM_CCORR) -- a chamfer score
(sum of distances under the model points) at every placement, one scale.
"""

import argparse
import statistics
import time

import cv2
import numpy as np

from pysoftvision.xidoobot import hausdorff_edge_scene, hausdorff_locate


def opencv_chamfer(edges, model):
    dt = cv2.distanceTransform((edges == 0).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    pts = np.round(np.asarray(model)).astype(int)
    lo = pts.min(axis=0)
    size = pts.max(axis=0) - lo + 1
    tmpl = np.zeros((size[1], size[0]), np.float32)
    tmpl[pts[:, 1] - lo[1], pts[:, 0] - lo[0]] = 1.0
    score = cv2.matchTemplate(np.minimum(dt, 3.0).astype(np.float32), tmpl, cv2.TM_CCORR)
    _, _, loc, _ = cv2.minMaxLoc(score)
    return loc[0] - lo[0], loc[1] - lo[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=50)
    args = ap.parse_args()
    times = {"monte carlo": [], "exhaustive": [], "opencv chamfer": []}
    right = {k: 0 for k in times}
    same = 0
    for seed in range(args.n):
        edges, truth, model = hausdorff_edge_scene(seed)
        t = time.thread_time()
        mc = hausdorff_locate(edges, model, seed=seed, scales=[1.0])
        times["monte carlo"].append(time.thread_time() - t)
        t = time.thread_time()
        ex = hausdorff_locate(edges, model, exhaustive=True, scales=[1.0])
        times["exhaustive"].append(time.thread_time() - t)
        t = time.thread_time()
        cv = opencv_chamfer(edges, model)
        times["opencv chamfer"].append(time.thread_time() - t)
        same += (mc["center_x"], mc["center_y"]) == (ex["center_x"], ex["center_y"])
        for k, (x, y) in [("monte carlo", (mc["center_x"], mc["center_y"])),
                          ("exhaustive", (ex["center_x"], ex["center_y"])), ("opencv chamfer", cv)]:
            right[k] += abs(x - truth[0]) <= 1 and abs(y - truth[1]) <= 1
    print(f"{args.n} scenes, 320x240, 200-point model, one scale (ours from the edges, OpenCV with its distance transform)")
    for k, v in times.items():
        print(f"  {k:15s} median {statistics.median(v) * 1e3:7.2f} ms  within 1 px: {right[k]}/{args.n}")
    print(f"  monte carlo == exhaustive: {same}/{args.n}")
    ex, mc = statistics.median(times["exhaustive"]), statistics.median(times["monte carlo"])
    print(f"  speed-up over exhaustive: {ex / mc:.1f}x")


if __name__ == "__main__":
    main()
