"""Speed-up of batch circle detection on a two-worker Dask LocalCluster against the serial run.

    python benches/dask_sweep.py [--images 256] [--repeats 3]

Two jobs, each timed serially and on the cluster in one run (medians of ``--repeats``), results
checked equal to the serial run's:

* **folder**: ``distributed.detect_circles_in_folder`` over PNG files (640x480, three circles,
  noise): each worker reads its own files, so only paths and circles cross the wire. This is
  the job the module is for.
* **in memory**: ``distributed.detect_circles_many`` over the same images as arrays, scattered
  to the workers first (about 0.3 MB each).
* **GA tuning**: ``distributed.servo_tune_sweep`` over ``--jobs`` seeds of Case IV (50 x 100 on
  step + ramp): tens of milliseconds of work per job and a few bytes each way.

The workers are separate processes with one thread each (set ``RAYON_NUM_THREADS=1`` so the
serial run uses one core too). On a 2-core machine the client and scheduler share the cores
with the two workers, so the speed-up stays below 2x.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from pysoftvision import distributed, synthetic


def timed(fn, repeats):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def key(results):
    return [[(c.center_x, c.center_y, c.radius) for c in r] for r in results]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=16)
    args = ap.parse_args()
    from PIL import Image

    images = [
        synthetic.circle_image(
            [(160.0 + i % 7, 170.5, 38.0 + i % 11), (450.3, 240.0, 60.0), (300.0, 380.2, 45.5)],
            size=(640, 480),
            noise_sigma=20.0,
            seed=i,
        )
        for i in range(args.images)
    ]
    options = dict(max_circles=3, min_radius=20, max_radius=80, seed=0)
    with tempfile.TemporaryDirectory() as folder:
        for i, image in enumerate(images):
            Image.fromarray(image).save(Path(folder) / f"img{i:04d}.png")
        serial_folder_t, serial_folder = timed(
            lambda: distributed.detect_circles_in_folder(folder, **options), args.repeats
        )
        serial_t, serial = timed(lambda: distributed.detect_circles_many(images, **options), args.repeats)
        jobs = [{"case": "gains", "seed": seed} for seed in range(args.jobs)]
        serial_tune_t, serial_tune = timed(lambda: distributed.servo_tune_sweep(jobs), args.repeats)
        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, Client(cluster) as client:
            distributed.detect_circles_many(images[:2], client=client, **options)  # warm the workers
            folder_t, clustered_folder = timed(
                lambda: distributed.detect_circles_in_folder(folder, client=client, **options),
                args.repeats,
            )
            dask_t, clustered = timed(
                lambda: distributed.detect_circles_many(images, client=client, **options),
                args.repeats,
            )
            tune_t, clustered_tune = timed(
                lambda: distributed.servo_tune_sweep(jobs, client=client), args.repeats
            )
    same_tune = [t.q for t in serial_tune] == [t.q for t in clustered_tune]
    same_folder = key(serial_folder.values()) == key(clustered_folder.values())
    same = key(serial) == key(clustered)
    print(f"{args.images} images 640x480, 3 circles, noise 20, median of {args.repeats}")
    print("| job | serial | dask, 2 workers | speed-up | results identical |")
    print("|---|---:|---:|---:|---|")
    print(
        f"| folder of PNG files | {serial_folder_t * 1e3:.0f} ms | {folder_t * 1e3:.0f} ms | "
        f"{serial_folder_t / folder_t:.2f}x | {same_folder} |"
    )
    print(
        f"| arrays in memory | {serial_t * 1e3:.0f} ms | {dask_t * 1e3:.0f} ms | "
        f"{serial_t / dask_t:.2f}x | {same} |"
    )
    print(
        f"| GA tuning, {args.jobs} seeds of Case IV | {serial_tune_t * 1e3:.0f} ms | {tune_t * 1e3:.0f} ms | "
        f"{serial_tune_t / tune_t:.2f}x | {same_tune} |"
    )


if __name__ == "__main__":
    main()
