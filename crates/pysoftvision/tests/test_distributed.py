"""The batch helpers give the same results on a two-worker Dask cluster as serially."""

import pickle

import numpy as np
import pytest

import pysoftvision as sv
from pysoftvision import distributed, synthetic

distributed_mod = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed_mod.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed_mod.Client(cluster) as c:
        yield c
    cluster.close()


def _images():
    truth = [(40.3, 30.6, 12.2), (60.0, 50.5, 20.7), (35.5, 40.0, 9.4), (70.2, 44.8, 25.1)]
    return [
        synthetic.circle_image([t], size=(100, 110), noise_sigma=8.0, seed=i)
        for i, t in enumerate(truth)
    ], truth


def _circle_tuples(result):
    return [[(c.center_x, c.center_y, c.radius, c.score) for c in circles] for circles in result]


def test_circles_on_the_cluster_equal_the_serial_run(client):
    images, truth = _images()
    serial = distributed.detect_circles_many(images, min_radius=5, max_radius=40, seed=3)
    clustered = distributed.detect_circles_many(
        images, client=client, min_radius=5, max_radius=40, seed=3
    )
    assert _circle_tuples(clustered) == _circle_tuples(serial)
    # and the answer is right, so equality is not two empty lists
    for circles, (x, y, r) in zip(serial, truth):
        assert circles and abs(circles[0].center_x - x) < 1 and abs(circles[0].radius - r) < 1


def test_circles_in_a_folder_on_the_cluster(client, tmp_path):
    Image = pytest.importorskip("PIL.Image")
    images, _ = _images()
    for i, img in enumerate(images):
        Image.fromarray(img).save(tmp_path / f"disc{i}.png")
    (tmp_path / "notes.txt").write_text("not an image")
    serial = distributed.detect_circles_in_folder(tmp_path, min_radius=5, max_radius=40)
    clustered = distributed.detect_circles_in_folder(
        tmp_path, client=client, min_radius=5, max_radius=40
    )
    assert sorted(serial) == [f"disc{i}.png" for i in range(4)]
    assert {k: _circle_tuples([v]) for k, v in clustered.items()} == {
        k: _circle_tuples([v]) for k, v in serial.items()
    }


def test_tracking_sequences_on_the_cluster_equal_the_serial_run(client):
    sequences = []
    for seed in (0, 1):
        frames, truth = synthetic.ball_sequence(frames=30, width=320, height=240, seed=seed)
        cx, cy, r = truth["center_x"][0], truth["center_y"][0], truth["radius"][0]
        sequences.append((frames, (int(cx - r), int(cy - r), int(2 * r), int(2 * r))))
    serial = distributed.track_sequences(sequences)
    clustered = distributed.track_sequences(sequences, client=client)
    key = lambda tracks: [(t.found, t.center_x, t.center_y, t.pixels) for t in tracks]  # noqa: E731
    assert [key(s) for s in clustered] == [key(s) for s in serial]
    assert all(t.found for s in serial for t in s)


def test_sweep_without_a_client_is_a_plain_map():
    assert distributed.sweep(abs, [-1, 2, -3]) == [1, 2, 3]


def test_a_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such folder"):
        distributed.detect_circles_in_folder(tmp_path / "missing")


def test_results_pickle():
    images, _ = _images()
    circles = sv.detect_circles(images[0], min_radius=5, max_radius=40)
    assert _circle_tuples([pickle.loads(pickle.dumps(circles))]) == _circle_tuples([circles])


@pytest.mark.parametrize("batch_size", [None, 1, 3, 10])
def test_batching_keeps_the_order_and_the_results(client, batch_size):
    # 7 items over 2 worker threads: the default makes batches of 1, 3 splits them unevenly,
    # 10 puts all in one batch; the results must be the serial map's, in order, every time.
    items = [-3, 1, -4, 1, -5, 9, -2]
    assert distributed.sweep(abs, items, client=client, batch_size=batch_size) == [abs(i) for i in items]
    assert distributed.sweep(abs, [], client=client, batch_size=batch_size) == []


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "4"])
def test_a_bad_batch_size_is_a_clear_error(bad):
    with pytest.raises(ValueError, match="batch_size must be a positive integer"):
        distributed.sweep(abs, [1, 2], batch_size=bad)


def test_ga_tuning_sweep_on_the_cluster_equals_the_serial_run(client):
    jobs = [{"case": "gains", "seed": s} for s in range(3)] + [{"case": "rules", "seed": 0}]
    options = dict(generations=4, population=10)
    serial = distributed.servo_tune_sweep(jobs, **options)
    clustered = distributed.servo_tune_sweep(jobs, client=client, **options)
    assert [(t.q, t.best_q_per_generation, t.controller.to_fll()) for t in clustered] == [
        (t.q, t.best_q_per_generation, t.controller.to_fll()) for t in serial
    ]
    assert all(t.q <= t.initial_q for t in serial)
