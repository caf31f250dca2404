"""Fuzzy colour tracking against what people use today, on the same frames, in one run.

Three sets: ``--set real`` and ``--set paper`` (both run by default, ``--set all``), and
``--set held-out``:

**real**: the real-scene sequences of ``pysoftvision.scenes`` (a shaded ball on scikit-image's
photographs, each chosen to hold colours near its ball's; light that dims, warms, brightens and
turns cool; a pole occluding part of the ball; the ball leaving the frame and returning). Every
tracker starts from the same ROI on frame 0, a square inside the ball (``scenes.roi_of``), with its
default options — for softvision ``ColorTracker(FuzzyColorModel.fit(frame0, roi=roi), roi=roi)``:

- ``OpenCV CamShift``: as below.
- ``OpenCV CSRT`` / ``OpenCV KCF``: ``cv2.TrackerCSRT.create()`` / ``cv2.TrackerKCF.create()``
  (opencv-contrib), ``init`` on the ROI, ``update`` per frame; the box centre is the position and
  ``ok`` is ``found``.

Per sequence: frames within 4 px of the true centre among the frames where the ball is visible
(whole in the frame, at least 60 % unoccluded), mean and max error over those frames (a visible
frame reported lost counts as a miss, not an error), frames where ``found`` was wrong (visible but
not found, or gone but found), the frames it took to report ``found=False`` after the ball left
and ``True`` after it came back, and the median time per frame.

**held-out**: the same table over ``scenes.HELD_OUT``: eight other balls on the same photographs,
under the same light, pole and exit, that were never used to choose the tracker's defaults.

**paper**: the frames are the generated paper sequence (``pysoftvision.synthetic.ball_sequence``): a shaded red
ball on a circle over texture, distractors and a brick wall of the ball's hue at half its saturation,
under a light that dims, brightens, shifts colour and drops suddenly. Every tracker starts from the
same ROI on frame 0 (the ball's bounding square).

- ``softvision adaptive`` / ``fixed``: ``pysoftvision.ColorTracker`` (gamma 0.5 / 0).
- ``softvision alpha_cut (full frame)``: ``FuzzyColorModel.alpha_cut`` on every whole frame with the
  first frame's model — the like-for-like of the OpenCV box pipeline (returns a bool mask).
- ``OpenCV Lab box``: ``cvtColor(RGB2Lab)`` -> ``inRange`` on a fixed box -> ``moments``, whole frame.
  The box is the same size rule as our fixed model's cut: the 2-98 % quantiles of the ROI's inscribed
  ellipse shrunk to 90 % (so the ball's anti-aliased rim and the background beyond it, which our fit
  drops as outliers, do not widen it), widened 1.6x about the median (our triangle at alpha 0.2
  reaches 1.6x the robust range).
- ``OpenCV CamShift``: the OpenCV tutorial pipeline: hue histogram (180 bins) of the ROI with the mask
  ``inRange(hsv, (0, 60, 32), (180, 255, 255))``, ``calcBackProject`` -> ``CamShift`` with
  ``(EPS | COUNT, 10, 1)``; a collapsed window counts as lost and restarts from the whole frame.

Errors are Euclidean distances to the true centre over frames where the tracker reported the target;
"lost" counts frames where it did not. Times are medians per frame, single thread
(``cv2.setNumThreads(1)``; softvision's tracker is single-threaded), wall clock in this process.

    python benches/compare_tracking.py [--set all|paper|real|held-out] [--frames 100] [--real-frames 120]
                                       [--seed 0] [--json]
"""

import argparse
import json
import time

import cv2
import numpy as np

import pysoftvision as sv
from pysoftvision import scenes
from pysoftvision.synthetic import ball_sequence


def roi_of(truth):
    r = float(truth["radius"][0])
    x, y = float(truth["center_x"][0]), float(truth["center_y"][0])
    return (round(x - r), round(y - r), round(2 * r), round(2 * r))


def ellipse_mask(shape, roi, shrink=1.0):
    x, y, w, h = roi
    w, h = w * shrink, h * shrink
    yy, xx = np.mgrid[0 : shape[0], 0 : shape[1]]
    cx, cy = roi[0] + roi[2] / 2, roi[1] + roi[3] / 2
    return (((xx + 0.5 - cx) / (w / 2)) ** 2 + ((yy + 0.5 - cy) / (h / 2)) ** 2) <= 1.0


def run_softvision(frames, truth, gamma):
    roi = roi_of(truth)
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi)
    tracker = sv.ColorTracker(model, alpha=0.2, gamma=gamma, roi=roi)
    out, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        t = tracker.update(f)
        times.append(time.perf_counter() - t0)
        out.append((t.found, t.center_x, t.center_y))
    return out, times


def run_alpha_cut(frames, truth):
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    out, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        _, blob = model.alpha_cut(f, alpha=0.2)
        times.append(time.perf_counter() - t0)
        out.append((blob is not None, blob["center_x"] if blob else 0.0, blob["center_y"] if blob else 0.0))
    return out, times


def run_lab_box(frames, truth):
    roi = roi_of(truth)
    lab0 = cv2.cvtColor(frames[0], cv2.COLOR_RGB2Lab)
    pixels = lab0[ellipse_mask(lab0.shape, roi, shrink=0.9)].astype(np.float64)
    lo, hi = np.percentile(pixels, 2, axis=0), np.percentile(pixels, 98, axis=0)
    med = np.median(pixels, axis=0)
    lower = np.clip(med - 1.6 * (med - lo), 0, 255).astype(np.uint8)
    upper = np.clip(med + 1.6 * (hi - med), 0, 255).astype(np.uint8)
    out, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        lab = cv2.cvtColor(f, cv2.COLOR_RGB2Lab)
        mask = cv2.inRange(lab, lower, upper)
        m = cv2.moments(mask, binaryImage=True)
        times.append(time.perf_counter() - t0)
        if m["m00"] > 0:
            # moments of pixel indices: pixel centres at integers, as the truth
            out.append((True, m["m10"] / m["m00"], m["m01"] / m["m00"]))
        else:
            out.append((False, 0.0, 0.0))
    return out, times


def run_camshift(frames, truth, roi=None):
    x, y, w, h = roi if roi is not None else roi_of(truth)
    hsv0 = cv2.cvtColor(frames[0], cv2.COLOR_RGB2HSV)
    roi_hsv = hsv0[y : y + h, x : x + w]
    mask = cv2.inRange(roi_hsv, (0, 60, 32), (180, 255, 255))
    hist = cv2.calcHist([roi_hsv], [0], mask, [180], [0, 180])
    cv2.normalize(hist, hist, 0, 255, cv2.NORM_MINMAX)
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 1)
    window = (x, y, w, h)
    H, W = frames[0].shape[:2]
    out, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        hsv = cv2.cvtColor(f, cv2.COLOR_RGB2HSV)
        back = cv2.calcBackProject([hsv], [0], hist, [0, 180], 1)
        box, window = cv2.CamShift(back, window, crit)
        times.append(time.perf_counter() - t0)
        (cx, cy), (bw, bh), _ = box
        if window[2] * window[3] == 0 or bw * bh == 0:
            out.append((False, 0.0, 0.0))
            window = (0, 0, W, H)
        else:
            out.append((True, cx, cy))
    return out, times


def run_opencv_tracker(frames, roi, create):
    tracker = create()
    out, times = [], []
    for i, f in enumerate(frames):
        bgr = cv2.cvtColor(f, cv2.COLOR_RGB2BGR)
        t0 = time.perf_counter()
        if i == 0:
            tracker.init(bgr, tuple(int(v) for v in roi))
            ok, box = True, roi
        else:
            ok, box = tracker.update(bgr)
        times.append(time.perf_counter() - t0)
        x, y, w, h = box
        out.append((bool(ok), x + (w - 1) / 2, y + (h - 1) / 2))
    return out, times


def run_softvision_default(frames, roi):
    """What a new user writes: the model fitted on the ROI, the tracker started there, defaults."""
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi)
    tracker = sv.ColorTracker(model, roi=roi)
    out, times = [], []
    for f in frames:
        t0 = time.perf_counter()
        t = tracker.update(f)
        times.append(time.perf_counter() - t0)
        out.append((t.found, t.center_x, t.center_y))
    return out, times


def score_real(name, out, times, truth):
    """The real-scene figures of one tracker on one sequence (see the module docs)."""
    row = {"tracker": name}
    row.update(scenes.score(out, truth))
    row["ms_per_frame_median"] = 1e3 * float(np.median(times))
    return row


def real_set(n_frames, seed, specs=None):
    """The comparison over the sequences named by ``specs`` (default ``scenes.SEQUENCES``)."""
    specs = scenes.SEQUENCES if specs is None else specs
    results = {}
    for name in specs:
        frames, truth = scenes.real_scene_sequence(name, frames=n_frames, seed=seed)
        frames = [np.ascontiguousarray(f) for f in frames]
        roi = scenes.roi_of(truth)
        rows = [
            score_real("softvision ColorTracker (defaults)", *run_softvision_default(frames, roi), truth),
            score_real("OpenCV CamShift", *run_camshift(frames, truth, roi), truth),
            score_real("OpenCV CSRT", *run_opencv_tracker(frames, roi, cv2.TrackerCSRT.create), truth),
            score_real("OpenCV KCF", *run_opencv_tracker(frames, roi, cv2.TrackerKCF.create), truth),
        ]
        csrt = rows[2]["ms_per_frame_median"]
        for r in rows:
            r["time_ratio_to_csrt"] = r["ms_per_frame_median"] / csrt
        results[name] = rows
    return results


def print_real(results, n_frames, seed, specs=None, title="real-scene set"):
    specs = scenes.SEQUENCES if specs is None else specs
    print(f"{title}: {n_frames} frames a sequence, seed {seed}, OpenCV {cv2.__version__}, 1 thread")
    for name, rows in results.items():
        spec = specs[name]
        print(f"\n{name} (skimage.data.{spec.background}, ball {spec.albedo}: {spec.why}); "
              f"{rows[0]['visible_frames']} visible frames")
        print("| tracker | frames ≤ 4 px | mean error (px) | max error (px) | found wrong | "
              "frames to lost / found | ms/frame (median) | time / CSRT |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            print(f"| {r['tracker']} | {r['frames_within_4px']} | {r['mean_error_px']:.2f} | "
                  f"{r['max_error_px']:.2f} | {r['frames_found_wrong']} | "
                  f"{r['frames_to_lost_after_leaving']} / {r['frames_to_found_after_return']} | "
                  f"{r['ms_per_frame_median']:.3f} | {r['time_ratio_to_csrt']:.3f} |")


def summarize(name, out, times, truth):
    tx, ty = truth["center_x"], truth["center_y"]
    errs = [np.hypot(x - tx[i], y - ty[i]) for i, (found, x, y) in enumerate(out) if found]
    lost = sum(1 for found, _, _ in out if not found)
    return {
        "tracker": name,
        "mean_error_px": float(np.mean(errs)) if errs else float("nan"),
        "max_error_px": float(np.max(errs)) if errs else float("nan"),
        "frames_within_4px": int(sum(e <= 4.0 for e in errs)),
        "frames_lost": lost,
        "ms_per_frame_median": 1e3 * float(np.median(times)),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", choices=["all", "paper", "real", "held-out"], default="all")
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--real-frames", type=int, default=120)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    real = None
    if args.set == "held-out":
        held = real_set(args.real_frames, args.seed, scenes.HELD_OUT)
        if args.json:
            print(json.dumps({"held_out": held, "opencv": cv2.__version__}, indent=2))
        else:
            print_real(held, args.real_frames, args.seed, scenes.HELD_OUT, "held-out real-scene set")
        return
    if args.set in ("all", "real"):
        real = real_set(args.real_frames, args.seed)
        if not args.json:
            print_real(real, args.real_frames, args.seed)
            print()
    if args.set == "real":
        if args.json:
            print(json.dumps({"real": real, "opencv": cv2.__version__}, indent=2))
        return
    frames, truth = ball_sequence(frames=args.frames, width=args.width, height=args.height, seed=args.seed)
    frames = [np.ascontiguousarray(f) for f in frames]
    rows = [
        summarize("softvision adaptive (gamma 0.5)", *run_softvision(frames, truth, 0.5), truth),
        summarize("softvision fixed (gamma 0)", *run_softvision(frames, truth, 0.0), truth),
        summarize("softvision alpha_cut, full frame", *run_alpha_cut(frames, truth), truth),
        summarize("OpenCV Lab box (inRange + moments)", *run_lab_box(frames, truth), truth),
        summarize("OpenCV HSV back-projection + CamShift", *run_camshift(frames, truth), truth),
    ]
    box_ms = rows[3]["ms_per_frame_median"]
    for r in rows:
        r["time_ratio_to_opencv_lab_box"] = r["ms_per_frame_median"] / box_ms
    if args.json:
        print(json.dumps({"frames": args.frames, "size": [args.width, args.height], "seed": args.seed,
                          "opencv": cv2.__version__, "results": rows, "real": real}, indent=2))
        return
    print(f"{args.frames} frames, {args.width}x{args.height}, seed {args.seed}, OpenCV {cv2.__version__}, 1 thread")
    print("| tracker | mean error (px) | max error (px) | frames ≤ 4 px | frames lost | ms/frame (median) | time / OpenCV Lab box |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tracker']} | {r['mean_error_px']:.2f} | {r['max_error_px']:.2f} | "
              f"{r['frames_within_4px']} | {r['frames_lost']} | {r['ms_per_frame_median']:.3f} | "
              f"{r['time_ratio_to_opencv_lab_box']:.2f} |")


if __name__ == "__main__":
    main()
