#!/usr/bin/env python3
"""sRGB -> CIELab side by side: pysoftvision, OpenCV (u8 and float32) and scikit-image.

All libraries convert the same 640x480 frames in one process, in interleaved rounds (every
round times each library once, so machine noise hits all of them alike); the script prints the
median ns/pixel of each and its ratio to pysoftvision, by wall clock and by the calling thread's
CPU time (`time.thread_time_ns`). Single-threaded, every library works on the calling thread, so
the CPU time is the figure that a machine shared with other jobs does not inflate.

    python benches/compare_lab.py                # single thread (the issue's comparison)
    python benches/compare_lab.py --threads 2    # let every library use 2 threads

Thread count: OpenCV via cv2.setNumThreads; pysoftvision's rayon pool via RAYON_NUM_THREADS,
which must be set before pysoftvision is first used (this script sets it before importing);
scikit-image is numpy code (its matrix product may use BLAS threads: OPENBLAS_NUM_THREADS and
OMP_NUM_THREADS are set to the same count).

What is timed is the Python call, input array in, new output array out: for pysoftvision that
includes copying the input to a contiguous buffer and allocating the float32 result, which the
Rust criterion bench (`cargo bench --bench lab`) leaves out.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=1, help="threads for every library (default 1)")
    p.add_argument("--rounds", type=int, default=101, help="timed rounds (default 101)")
    p.add_argument(
        "--skimage-every",
        type=int,
        default=8,
        help="time scikit-image only every Nth round (it is ~100x slower; default 8)",
    )
    return p.parse_args()


args = parse_args()
# Before any import that starts a thread pool: rayon (pysoftvision) and numpy's BLAS, whose idle
# threads otherwise spin and take CPU from whichever library is being timed.
for var in ("RAYON_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = str(args.threads)

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import skimage  # noqa: E402
import skimage.color  # noqa: E402
import skimage.data  # noqa: E402

import pysoftvision as sv  # noqa: E402

WIDTH, HEIGHT = 640, 480


def frames() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    natural = cv2.resize(skimage.data.astronaut(), (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
    return {
        "noise": rng.integers(0, 256, size=(HEIGHT, WIDTH, 3), dtype=np.uint8),
        "astronaut": np.ascontiguousarray(natural),
    }


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def main() -> int:
    cv2.setNumThreads(args.threads)
    flags = cpu_flags()
    print(f"CPU: {cpu_model()}; AVX2 {'avx2' in flags}, AVX-512F {'avx512f' in flags}, "
          f"AVX-512BW {'avx512bw' in flags}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, opencv {cv2.__version__}, "
          f"scikit-image {skimage.__version__}, threads {args.threads}, rounds {args.rounds}")

    imgs = frames()
    pixels = WIDTH * HEIGHT
    for name, img in imgs.items():
        img_f32 = img.astype(np.float32) / 255.0  # OpenCV's float path wants RGB in [0, 1]
        contenders = {
            "pysoftvision (f32 out)": lambda: sv.srgb_to_lab(img),
            "OpenCV u8 (u8 out)": lambda: cv2.cvtColor(img, cv2.COLOR_RGB2Lab),
            "OpenCV float32": lambda: cv2.cvtColor(img_f32, cv2.COLOR_RGB2Lab),
            "scikit-image rgb2lab (f64)": lambda: skimage.color.rgb2lab(img),
        }
        # Agreement with scikit-image (float64), to show what each result is worth.
        ref = skimage.color.rgb2lab(img)
        ours = sv.srgb_to_lab(img)
        cv_f = cv2.cvtColor(img_f32, cv2.COLOR_RGB2Lab)
        cv_u = cv2.cvtColor(img, cv2.COLOR_RGB2Lab).astype(np.float64)
        cv_u = np.stack([cv_u[..., 0] * 100 / 255, cv_u[..., 1] - 128, cv_u[..., 2] - 128], axis=-1)

        for f in contenders.values():  # warm up: pools, caches, lazy tables
            f()
        wall: dict[str, list[float]] = {k: [] for k in contenders}
        cpu: dict[str, list[float]] = {k: [] for k in contenders}
        for r in range(args.rounds):
            for label, f in contenders.items():
                if label.startswith("scikit") and r % args.skimage_every:
                    continue
                t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
                f()
                c1, t1 = time.thread_time_ns(), time.perf_counter_ns()
                wall[label].append((t1 - t0) / pixels)
                cpu[label].append((c1 - c0) / pixels)

        print(f"\n{name} {WIDTH}x{HEIGHT}: median ns/pixel (ms/frame), ratio to pysoftvision")
        # With several threads the work leaves the calling thread: only wall clock means anything.
        show_cpu = args.threads == 1
        print(f"  {'':<28} {'wall clock':>27} {'calling thread CPU time' if show_cpu else '':>29}")
        wall_base = statistics.median(wall["pysoftvision (f32 out)"])
        cpu_base = statistics.median(cpu["pysoftvision (f32 out)"])
        for label in contenders:
            w, c = statistics.median(wall[label]), statistics.median(cpu[label])
            cpu_text = f"{c:8.2f} ns/px x{c / cpu_base:6.2f}" if show_cpu else ""
            print(f"  {label:<28} {w:8.2f} ns/px ({w * pixels / 1e6:7.3f} ms) x{w / wall_base:6.2f}"
                  f"   {cpu_text:>22}   [{len(wall[label])} runs]")
        print("  max |d| vs scikit-image (L, a, b):")
        for label, arr in (("pysoftvision", ours), ("OpenCV float32", cv_f), ("OpenCV u8", cv_u)):
            d = np.abs(arr.astype(np.float64) - ref).reshape(-1, 3).max(axis=0)
            print(f"    {label:<15} {d[0]:.2e} {d[1]:.2e} {d[2]:.2e}")
    inverse(imgs["astronaut"])
    return 0


def inverse(img: np.ndarray) -> None:
    """Lab -> sRGB (not a target; shown so its cost is known), by calling-thread CPU time."""
    lab = sv.srgb_to_lab(img)
    lab_cv = cv2.cvtColor(img.astype(np.float32) / 255.0, cv2.COLOR_RGB2Lab)
    contenders = {
        "pysoftvision lab_to_srgb (u8 out)": lambda: sv.lab_to_srgb(lab),
        "OpenCV float32 Lab2RGB": lambda: cv2.cvtColor(lab_cv, cv2.COLOR_Lab2RGB),
        "scikit-image lab2rgb (f64)": lambda: skimage.color.lab2rgb(lab),
    }
    assert np.array_equal(sv.lab_to_srgb(lab), img)  # exact round trip
    cpu: dict[str, list[float]] = {k: [] for k in contenders}
    for r in range(max(args.rounds // 4, 3)):
        for label, f in contenders.items():
            if label.startswith("scikit") and r % args.skimage_every:
                continue
            c0 = time.thread_time_ns()
            f()
            cpu[label].append((time.thread_time_ns() - c0) / (WIDTH * HEIGHT))
    base = statistics.median(cpu["pysoftvision lab_to_srgb (u8 out)"])
    print(f"\ninverse, astronaut {WIDTH}x{HEIGHT}: median ns/pixel by calling-thread CPU time"
          f"{'' if args.threads == 1 else ' (only meaningful with --threads 1)'}")
    for label, ts in cpu.items():
        med = statistics.median(ts)
        print(f"  {label:<34} {med:8.2f} ns/px x{med / base:6.2f}   [{len(ts)} runs]")


if __name__ == "__main__":
    sys.exit(main())
