"""Speed-up of a batch circle-detection sweep on a two-worker Dask LocalCluster vs serial.

    python benches/dask_sweep.py [--images 64] [--repeats 3]

Prints the median wall time of each and their ratio (same machine, same run). The workers are
separate processes with one thread each, so on 2 cores the ideal speed-up is 2x minus the
scheduler's overhead; the results are checked equal to the serial run's.
"""

import argparse
import statistics
import time

from dask.distributed import Client, LocalCluster

from pysoftvision import distributed, synthetic


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    images = [
        synthetic.circle_image(
            [(60.0 + i % 7, 70.5, 18.0 + i % 11), (150.3, 140.0, 30.0)],
            size=(256, 256),
            noise_sigma=20.0,
            seed=i,
        )
        for i in range(args.images)
    ]
    options = dict(max_circles=2, min_radius=8, max_radius=60, seed=0)

    def timed(fn):
        times, result = [], None
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            result = fn()
            times.append(time.perf_counter() - t0)
        return statistics.median(times), result

    serial_t, serial = timed(lambda: distributed.detect_circles_many(images, **options))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        distributed.detect_circles_many(images[:2], client=client, **options)  # warm the workers
        dask_t, clustered = timed(
            lambda: distributed.detect_circles_many(images, client=client, **options)
        )
    same = [[(c.center_x, c.center_y, c.radius) for c in r] for r in serial] == [
        [(c.center_x, c.center_y, c.radius) for c in r] for r in clustered
    ]
    print(f"{args.images} images 256x256, 2 circles, noise 20, median of {args.repeats}")
    print(f"serial              {serial_t * 1e3:8.1f} ms")
    print(f"dask, 2 workers     {dask_t * 1e3:8.1f} ms")
    print(f"speed-up            {serial_t / dask_t:8.2f}x   results identical: {same}")


if __name__ == "__main__":
    main()
