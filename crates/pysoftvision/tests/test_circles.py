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
        (c,) = sv.detect_circles(
            img, min_radius=8, max_radius=80, seed=i, presmooth=(set_ == "noise")
        )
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
