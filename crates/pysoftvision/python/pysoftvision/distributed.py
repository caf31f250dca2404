"""Batch jobs that outgrow one machine: the same call runs serially or on a Dask cluster.

Every function here takes ``client=None``. Without a client the work runs in this process, in
order; with a :class:`dask.distributed.Client` the items are cut into batches (``batch_size``
items each; by default about four batches per worker thread, so a millisecond-sized item does
not pay a task's scheduling overhead alone), each batch is one task on the cluster, and the
results come back in the order of the inputs. The tasks are module-level functions of this module
and their arguments and results pickle (numpy arrays, :class:`~pysoftvision.Circle`,
:class:`~pysoftvision.Track`, plain dicts), so the cluster's workers need only
``pip install pysoftvision``. Each call into the Rust core releases the GIL, so a worker with
several threads runs them in parallel too; the algorithms are seeded, so the results are the
same as the serial run's, bit for bit.

Point the same code at an existing cluster by passing its client::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")          # or LocalCluster() for one machine
    results = detect_circles_in_folder("photos/", client=client, max_circles=5, min_radius=8)

>>> import numpy as np
>>> from pysoftvision import distributed, synthetic
>>> images = [synthetic.circle_image([(40.0, 30.0, 12.0)], size=(64, 80))]
>>> [round(c.radius) for c in distributed.detect_circles_many(images, min_radius=5)[0]]
[12]
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

__all__ = [
    "sweep",
    "detect_circles_many",
    "detect_circles_in_folder",
    "track_sequences",
    "servo_tune_sweep",
]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


BATCHES_PER_THREAD = 4
"""Default batches per worker thread: enough for the scheduler to balance uneven items, few
enough that a task's overhead (about a millisecond on the distributed scheduler) stays small
beside the work of its batch."""


def _run_batch(function: Callable[..., Any], batch: list[Any], kwargs: dict[str, Any]) -> list[Any]:
    return [function(item, **kwargs) for item in batch]


def sweep(
    function: Callable[..., Any],
    items: Iterable[Any],
    *,
    client: Any = None,
    batch_size: int | None = None,
    **kwargs: Any,
) -> list[Any]:
    """``[function(item, **kwargs) for item in items]``, on ``client``'s cluster when given.

    ``function`` must be importable by the workers (a module-level function) and ``items`` and
    the results must pickle. With a client the items go to the cluster in batches of
    ``batch_size`` (default: the items spread over :data:`BATCHES_PER_THREAD` batches per worker
    thread), one task each, scattered first so each large array crosses the network once; the
    tasks are pure (every function here is deterministic), so Dask computes identical batches
    once. Results keep the order of ``items`` whatever the batching.
    """
    items = list(items)
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ValueError(f"batch_size must be a positive integer or None, got {batch_size!r}")
    if client is None:
        return [function(item, **kwargs) for item in items]
    if not items:
        return []
    if batch_size is None:
        threads = max(1, sum(client.nthreads().values()))
        batch_size = max(1, -(-len(items) // (BATCHES_PER_THREAD * threads)))
    batches = [items[i : i + batch_size] for i in range(0, len(items), batch_size)]
    task = functools.partial(_run_batch, function, kwargs=kwargs)
    futures = client.map(task, client.scatter(batches))
    return [result for batch in client.gather(futures) for result in batch]


# ---- circle detection over many images -------------------------------------------------------


def _detect_circles_task(image: np.ndarray, **options: Any) -> list:
    from . import detect_circles

    return detect_circles(image, **options)


def detect_circles_many(
    images: Sequence[np.ndarray], *, client: Any = None, **options: Any
) -> list[list]:
    """:func:`pysoftvision.detect_circles` on every image (same keyword options for all; with a
    ``client``, ``batch_size`` as in :func:`sweep`)."""
    return sweep(_detect_circles_task, images, client=client, **options)


def _read_image(path: str) -> np.ndarray:
    try:
        from PIL import Image
    except ImportError as exc:  # pragma: no cover - Pillow ships with scikit-image and imageio
        raise ImportError(
            "reading image files needs Pillow (pip install pillow); or load the images yourself "
            "and call detect_circles_many"
        ) from exc
    with Image.open(path) as img:
        return np.asarray(img.convert("RGB") if img.mode not in ("L", "RGB") else img)


def _detect_circles_file_task(path: str, **options: Any) -> list:
    return _detect_circles_task(_read_image(path), **options)


def detect_circles_in_folder(
    folder: str | os.PathLike[str],
    *,
    client: Any = None,
    **options: Any,
) -> dict[str, list]:
    """Circles in every image of ``folder`` (PNG, JPEG, BMP, TIFF), keyed by file name.

    Each worker reads its own file, so only paths cross the network: the folder must be visible
    to the workers at the same path (a shared file system), as it is on a ``LocalCluster``.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"no such folder: {folder}")
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    results = sweep(_detect_circles_file_task, [str(p) for p in paths], client=client, **options)
    return {p.name: r for p, r in zip(paths, results)}


# ---- tracking over many sequences ------------------------------------------------------------


def _track_task(sequence: tuple, **options: Any) -> list:
    from . import ColorTracker, FuzzyColorModel

    frames, roi = sequence
    box = (int(roi[0]), int(roi[1]), int(roi[2]), int(roi[3]))
    model = FuzzyColorModel.fit(frames[0], roi=box)
    tracker = ColorTracker(model, roi=box, **options)
    return [tracker.update(frame) for frame in frames]


def track_sequences(
    sequences: Sequence[tuple[Any, tuple[int, int, int, int]]],
    *,
    client: Any = None,
    **options: Any,
) -> list[list]:
    """Track every ``(frames, roi)`` sequence: fit a model on the first frame's ``roi``, start a
    :class:`~pysoftvision.ColorTracker` there (keyword ``options`` passed on), and return one
    list of :class:`~pysoftvision.Track` per sequence, one track per frame."""
    return sweep(_track_task, sequences, client=client, **options)


# ---- GA tuning sweeps ------------------------------------------------------------------------


def _servo_tune_task(job: dict, **options: Any) -> Any:
    from . import servo

    return servo.tune(**{**options, **job})


def servo_tune_sweep(
    jobs: Iterable[dict[str, Any]],
    *,
    client: Any = None,
    **options: Any,
) -> list[Any]:
    """:func:`pysoftvision.servo.tune` once per job; a job is a dict of keyword arguments (for
    example ``{"case": "gains", "seed": 3}``) laid over the shared ``options``."""
    return sweep(_servo_tune_task, list(jobs), client=client, **options)
