"""The Hausdorff matcher against SciPy's exact directed_hausdorff, and its search."""

import numpy as np
import pytest
from scipy.spatial.distance import directed_hausdorff as scipy_directed

from pysoftvision.xidoobot import (
    directed_hausdorff,
    hausdorff_edge_scene,
    hausdorff_locate,
    partial_hausdorff,
)


@pytest.mark.parametrize("seed", range(10))
def test_directed_hausdorff_equals_scipy_on_seeded_float_points(seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-50, 50, size=(rng.integers(1, 300), 2))
    b = rng.uniform(-50, 50, size=(rng.integers(1, 300), 2))
    want = scipy_directed(a, b)[0]
    got = directed_hausdorff([tuple(p) for p in a], [tuple(p) for p in b])
    assert got == pytest.approx(want, abs=1e-9)


@pytest.mark.parametrize("seed", range(10))
def test_distance_transform_hausdorff_equals_scipy_on_integer_points(seed):
    rng = np.random.default_rng(100 + seed)
    edges = np.zeros((60, 80), np.uint8)
    ys = rng.integers(0, 60, 40)
    xs = rng.integers(0, 80, 40)
    edges[ys, xs] = 255
    model = rng.integers(-12, 12, size=(50, 2)).astype(np.float32)
    x, y = 40, 30
    placed = model.astype(np.float64) + [x, y]
    b = np.stack([xs, ys], axis=1).astype(np.float64)
    want = scipy_directed(placed, b)[0]
    got = partial_hausdorff(edges, [tuple(p) for p in model], x, y)
    assert got == pytest.approx(want, abs=1e-4)


def test_monte_carlo_finds_the_model_like_the_exhaustive_search():
    same = 0
    for seed in range(20):
        edges, truth, model = hausdorff_edge_scene(seed)
        mc = hausdorff_locate(edges, model, seed=seed)
        ex = hausdorff_locate(edges, model, exhaustive=True)
        assert ex["found"]
        same += (mc["center_x"], mc["center_y"]) == (ex["center_x"], ex["center_y"])
        assert abs(ex["center_x"] - truth[0]) <= 1 and abs(ex["center_y"] - truth[1]) <= 1
    assert same >= 19


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError):
        hausdorff_locate(np.zeros((10, 10), np.uint8), [])
    # float edge images in [0, 1] are read like uint8 ones; values outside are an error
    with pytest.raises((TypeError, ValueError)):
        hausdorff_locate(np.full((10, 10), 5.0, np.float32), [(0.0, 0.0)])
