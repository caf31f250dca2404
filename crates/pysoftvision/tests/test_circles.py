"""GA circle detection from Python: accuracy on seeded images, both image layouts, bad input."""

import numpy as np
import pytest

import pysoftvision as sv
from pysoftvision.synthetic import circle_experiment_case, circle_image


def test_finds_a_subpixel_circle():
    img = circle_image([(101.3, 77.8, 23.6)], size=(160, 200), seed=3)
    (c,) = sv.detect_circles(img, min_radius=10, max_radius=40)
    assert isinstance(c, sv.Circle)
    assert abs(c.center_x - 101.3) < 0.1 and abs(c.center_y - 77.8) < 0.1
    assert abs(c.radius - 23.6) < 0.1 and 0.9 < c.score <= 1.0
    assert repr(c).startswith("Circle(center_x=101.")


def test_rgb_and_gray_give_the_same_circles():
    gray = circle_image([(60, 50, 20), (140, 100, 30)], size=(160, 200))
    rgb = np.repeat(gray[:, :, None], 3, axis=2)
    a = sv.detect_circles(gray, max_circles=2, min_radius=10, max_radius=40, seed=4)
    b = sv.detect_circles(rgb, max_circles=2, min_radius=10, max_radius=40, seed=4)
    assert a == b and len(a) == 2
    assert a[0].score >= a[1].score
    assert sorted(round(c.radius) for c in a) == [20, 30]


def test_non_contiguous_views_work():
    img = circle_image([(50, 40, 15)], size=(100, 120))
    view = np.asfortranarray(img)
    assert sv.detect_circles(view, min_radius=8, max_radius=30) == sv.detect_circles(
        np.ascontiguousarray(img), min_radius=8, max_radius=30
    )


def test_same_seed_same_result():
    img, _ = circle_experiment_case("multi", 2)
    kw = dict(max_circles=5, min_radius=8, max_radius=48, seed=11)
    assert sv.detect_circles(img, **kw) == sv.detect_circles(img, **kw)


@pytest.mark.parametrize("set_, parameter", [("noise", 40), ("occlusion", 0.4)])
def test_hard_sets_within_one_pixel(set_, parameter):
    for i in range(4):
        img, truth = circle_experiment_case(set_, i, parameter)
        (x, y, r) = truth[0]
        (c,) = sv.detect_circles(img, min_radius=8, max_radius=80, seed=i)
        assert max(abs(c.center_x - x), abs(c.center_y - y), abs(c.radius - r)) <= 1.0, (i, c)


def test_table1_case_matches_the_paper_truth():
    img, truth = circle_experiment_case("table1", 8)
    assert img.shape == (256, 256) and truth == [(120.0, 126.0, 69.0)]


def test_empty_edges_give_an_empty_list():
    assert sv.detect_circles(np.zeros((32, 32), np.uint8)) == []


def test_sobel_edges():
    img = np.zeros((6, 8), np.uint8)
    img[:, 4:] = 100
    mag = sv.sobel_edges(img)
    assert mag.dtype == np.float32 and mag.shape == (6, 8)
    assert mag[2, 3] == 400 and mag[2, 4] == 400 and mag[2, 0] == 0
    np.testing.assert_array_equal(sv.sobel_edges(np.dstack([img] * 3)), mag)


def test_bad_input_raises_clear_errors():
    img = np.zeros((16, 16), np.uint8)
    with pytest.raises(sv.InvalidParameterError, match="min_radius"):
        sv.detect_circles(img, min_radius=10, max_radius=5)
    with pytest.raises(ValueError, match="max_circles"):
        sv.detect_circles(img, max_circles=0)
    with pytest.raises(sv.InvalidImageError, match="empty"):
        sv.detect_circles(np.zeros((0, 4), np.uint8))
    with pytest.raises(TypeError, match="uint8"):
        sv.detect_circles(np.zeros((8, 8), np.int64))
    with pytest.raises(sv.InvalidImageError, match=r"\[0, 1\].*astype\(np.uint8\)"):
        sv.detect_circles(np.full((8, 8), 200.0))
    with pytest.raises(sv.InvalidParameterError, match=r"min_radius.*\(0, 250\].*200x150"):
        sv.detect_circles(np.zeros((150, 200), np.uint8), min_radius=500)
    with pytest.raises(ValueError, match=r"\(H, W\) or \(H, W, 3\)"):
        sv.detect_circles(np.zeros((2, 2, 2, 2), np.uint8))
    with pytest.raises(ValueError, match="occlusion"):
        circle_image([(5, 5, 3)], size=(10, 10), occlusion=1.5)
    with pytest.raises(ValueError, match="unknown experiment set"):
        circle_experiment_case("nope", 0)


def test_circle_image_is_deterministic_and_antialiased():
    a = circle_image([(30.5, 20.25, 10.0)], size=(48, 64), noise_sigma=10, clutter=3, seed=5)
    b = circle_image([(30.5, 20.25, 10.0)], size=(48, 64), noise_sigma=10, clutter=3, seed=5)
    np.testing.assert_array_equal(a, b)
    clean = circle_image([(30.5, 20.25, 10.0)], size=(48, 64))
    levels = np.unique(clean)
    assert levels.min() == 64 and levels.max() == 192 and len(levels) > 10  # boundary coverage


def test_float_images_in_0_1_are_accepted():
    img = circle_image([(60.4, 50.2, 20.3)], size=(100, 120), seed=1)
    as_uint8 = sv.detect_circles(img, min_radius=10, max_radius=30)
    for dtype in (np.float32, np.float64):
        assert sv.detect_circles((img / 255.0).astype(dtype), min_radius=10, max_radius=30) == as_uint8


def test_the_automatic_choice_is_readable_and_follows_the_noise():
    clean, _ = circle_experiment_case("noise", 0, 0.0)
    noisy, truth = circle_experiment_case("noise", 0, 40.0)
    a = sv.detect_circles(clean, min_radius=8, max_radius=80)
    b = sv.detect_circles(noisy, min_radius=8, max_radius=80)
    assert isinstance(b, list) and isinstance(b, sv.CircleList)
    assert a.automatic and b.automatic
    assert not a.presmooth and b.presmooth
    assert abs(b.noise_sigma - 40) < 6 and a.noise_sigma < 0.5
    assert b.edge_threshold > a.edge_threshold
    (x, y, r) = truth[0]
    assert max(abs(b[0].center_x - x), abs(b[0].center_y - y), abs(b[0].radius - r)) <= 1.0
    fixed = sv.detect_circles(noisy, min_radius=8, max_radius=80, presmooth=False, edge_threshold=300)
    assert (fixed.automatic, fixed.noise_sigma, fixed.presmooth, fixed.edge_threshold) == (
        False, None, False, 300.0)
    assert "edge_threshold=" in repr(b)


def test_circles_and_results_pickle_and_copy():
    import copy
    import pickle

    c = sv.Circle(10.5, 20.25, 7.0, 0.75)
    for clone in (pickle.loads(pickle.dumps(c)), copy.copy(c), copy.deepcopy(c)):
        assert clone == c and isinstance(clone, sv.Circle)
    img, _ = circle_experiment_case("multi", 1)
    found = sv.detect_circles(img, max_circles=5, min_radius=8, max_radius=48)
    for clone in (pickle.loads(pickle.dumps(found)), copy.deepcopy(found)):
        assert clone == found and clone.edge_threshold == found.edge_threshold
        assert clone.presmooth == found.presmooth and type(clone) is type(found)


# scikit-image's `coins` (303 x 384): the 24 coins, centre (column, row) and radius in pixels,
# read off a 4x overlay of the photograph by hand (each rim traced where the coin meets the
# background; the relief inside the coins is not a circle). Centres to ~1 px, radii to ~1.5 px.
COINS = [
    (44, 54, 21), (100, 56, 18), (155, 51, 23), (215, 51, 23), (276, 52, 20), (335, 43, 28),
    (45, 124, 20), (102, 126, 19), (153, 127, 19), (205, 124, 20), (270, 119, 25), (336, 124, 19),
    (43, 197, 19), (101, 195, 22), (154, 198, 19), (212, 193, 24), (273, 194, 22), (347, 187, 32),
    (46, 260, 28), (114, 266, 21), (173, 261, 27), (244, 263, 24), (300, 264, 25), (358, 268, 22),
]


def match(found, truth, centre=5.0, radius=4.0):
    """(true circles found, false circles): greedy one-to-one by centre distance."""
    used, tp = set(), 0
    for c in found:
        best = min(((np.hypot(c.center_x - t[0], c.center_y - t[1]), j) for j, t in enumerate(truth)
                    if j not in used), default=(np.inf, None))
        if best[0] <= centre and abs(c.radius - truth[best[1]][2]) <= radius:
            used.add(best[1])
            tp += 1
    return tp, len(found) - tp


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_coins_with_the_defaults(seed):
    import skimage.data

    found = sv.detect_circles(skimage.data.coins(), max_circles=30, min_radius=15, max_radius=40,
                              seed=seed)
    assert match(found, COINS) == (24, 0), found


def test_table1_and_fig9_are_the_library_experiments():
    from pysoftvision import circles

    t = circles.table1(runs=2)
    assert len(t["images"]) == 10 and len(t["runs"]) == 20
    assert t["all"]["detected"] == 20 and max(t["all"]["max_error"]) <= t["paper_max_error_px"]
    assert t["images"][0]["truth"] == [90.0, 198.0, 10.0]
    assert t["images"][7]["paper"]["max_error"] == [0.194, 0.16, 0.194]
    assert t["options"]["min_radius"] == 8.0 and t["options"]["max_radius"] == 80.0
    # The paper's three-point circles: within a pixel but coarser than the refined ones.
    assert t["without_refinement"]["detected"] == 20
    assert sum(t["without_refinement"]["mean_error"]) > 3 * sum(t["all"]["mean_error"])
    f = circles.fig9(seeds=1)
    assert [p["radius"] for p in f["points"]] == [8.0 * k for k in range(1, 16)]
    assert all(p["found"] == 1 for p in f["points"]) and f["growth_exponent"] == f["growth_exponent"]


def test_benchmark_subset_sixty_percent_occluded():
    from pysoftvision import circles

    r = circles.benchmark("occlusion60", 20)
    assert r["circles"] == 20 and r["found_fraction"] >= 0.95 and r["false_circles"] == 0
    assert len(r["images"]) == 20 and all(e < 0.2 for e in r["mean_error"])
    with pytest.raises(sv.InvalidParameterError, match="occlusion60"):
        circles.benchmark("occlusion70", 1)
    with pytest.raises(ValueError, match="positive"):
        circles.table1(runs=0)


def test_confirm_options_reach_the_ga_and_are_validated():
    # With the raw GA circle returned (no refinement, no rescoring on the ridge), when a run
    # stops shows in the circles: the defaults given explicitly change nothing, an immediate
    # confirmation (any fitness, one generation) changes some of ten images of a disc 40 %
    # hidden (whose rim never scores the target fitness that ends a run before any
    # confirmation).
    changed = 0
    for i in range(10):
        img, _, (lo, hi), k = sv._native._circle_benchmark_case("occlusion40", i)
        o = dict(max_circles=k, min_radius=lo, max_radius=hi, seed=i, refine=False,
                 thin_edges=False)
        default = sv.detect_circles(img, **o)
        assert sv.detect_circles(img, confirm_fitness=0.8, confirm_generations=3, **o) == default
        changed += sv.detect_circles(img, confirm_fitness=0.0, confirm_generations=1, **o) != default
    assert changed > 0
    img = np.zeros((16, 16), np.uint8)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(sv.InvalidParameterError, match=r"confirm_fitness.*\[0, 1\]"):
            sv.detect_circles(img, confirm_fitness=bad)
    for bad in (0, -2):
        with pytest.raises(ValueError, match=rf"confirm_generations.*>= 1, got {bad}"):
            sv.detect_circles(img, confirm_generations=bad)


def test_target_fitness_reaches_the_ga_and_is_validated():
    # Without refinement the GA's own circle is returned: waiting for a perfect score (1.0)
    # instead of the default 0.95 changes some of ten clean images' circles, and gives them
    # no larger an error.
    changed, errors = 0, {0.95: [], 1.0: []}
    for i in range(10):
        img, truth, (lo, hi), k = sv._native._circle_benchmark_case("clean", i)
        o = dict(max_circles=k, min_radius=lo, max_radius=hi, seed=i, refine=False)
        default = sv.detect_circles(img, **o)
        assert sv.detect_circles(img, target_fitness=0.95, **o) == default
        perfect = sv.detect_circles(img, target_fitness=1.0, **o)
        changed += perfect != default
        for target, found in ((0.95, default), (1.0, perfect)):
            (x, y, r), c = truth[0], found[0]
            errors[target].append(max(abs(c.center_x - x), abs(c.center_y - y), abs(c.radius - r)))
    assert changed > 0
    assert np.mean(errors[1.0]) <= np.mean(errors[0.95])
    with pytest.raises(sv.InvalidParameterError, match="target_fitness"):
        sv.detect_circles(np.zeros((16, 16), np.uint8), target_fitness=float("nan"))
