"""The fuzzy colour model and the adaptive tracker (paper section 2) from Python."""

import json

import numpy as np
import pytest

import pysoftvision as sv
from pysoftvision.synthetic import ball_sequence


@pytest.fixture(scope="module")
def sequence():
    # Short, small and seeded: the same frames every run.
    return ball_sequence(frames=24, width=320, height=240, seed=3)


def roi_of(truth, i=0):
    r = float(truth["radius"][i])
    x, y = float(truth["center_x"][i]), float(truth["center_y"][i])
    return (round(x - r), round(y - r), round(2 * r), round(2 * r))


def test_ball_sequence_is_deterministic_and_has_ground_truth(sequence):
    frames, truth = sequence
    assert frames.shape == (24, 240, 320, 3) and frames.dtype == np.uint8
    again, _ = ball_sequence(frames=24, width=320, height=240, seed=3)
    np.testing.assert_array_equal(frames, again)
    other, _ = ball_sequence(frames=2, width=320, height=240, seed=4)
    assert not np.array_equal(frames[1], other[1])
    assert set(truth) >= {"center_x", "center_y", "radius", "visible_pixels", "light_intensity"}
    assert truth["light_color"].shape == (24, 3)
    x, y = int(truth["center_x"][0]), int(truth["center_y"][0])
    assert frames[0, y, x, 0] > 120 and frames[0, y, x, 1] < 60  # the ball is red


def test_adaptive_tracker_stays_within_the_papers_error(sequence):
    frames, truth = sequence
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    tracker = sv.ColorTracker(model, alpha=0.2, gamma=0.5, roi=roi_of(truth))
    errors = []
    for i, frame in enumerate(frames):
        t = tracker.update(frame)
        assert isinstance(t, sv.Track) and t.found, (i, t)
        errors.append(np.hypot(t.center_x - truth["center_x"][i], t.center_y - truth["center_y"][i]))
        x, y, w, h = t.bbox
        assert x <= t.center_x <= x + w and y <= t.center_y <= y + h
        assert 0.2 <= t.confidence <= 1.0
        assert 0.7 * truth["visible_pixels"][i] <= t.pixels <= 1.1 * truth["visible_pixels"][i]
    assert max(errors) <= 4.0 and np.mean(errors) <= 1.0, errors


def test_membership_and_alpha_cut(sequence):
    frames, truth = sequence
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth), shape="gaussian")
    c = model.membership(frames[0])
    assert c.shape == (240, 320) and c.dtype == np.float32
    assert 0.0 <= c.min() and c.max() <= 1.0
    x, y = int(truth["center_x"][0]), int(truth["center_y"][0])
    assert c[y, x] > 0.5 and c[5, 5] < 0.01  # a Gaussian set is never exactly 0
    mask, blob = model.alpha_cut(frames[0], alpha=0.2)
    assert mask.dtype == np.bool_ and mask.shape == (240, 320)
    assert blob["pixels"] == int(mask.sum())
    assert abs(blob["center_x"] - truth["center_x"][0]) < 2.0
    # The fused cut agrees with thresholding membership() except within Lab rounding of the edge.
    assert np.mean(mask != (c >= 0.2)) < 1e-3


def test_mask_selection_and_multicolour():
    img = np.zeros((40, 60, 3), np.uint8)
    img[:, :30] = (200, 30, 40)
    img[:, 30:] = (230, 210, 40)
    mask = np.zeros((40, 60), bool)
    mask[5:35, 10:50] = True
    one = sv.FuzzyColorModel.fit(img, mask=mask[:, :, ] & (np.arange(60) < 30))
    assert one.n_colors == 1
    two = sv.FuzzyColorModel.fit(img, mask=mask, colors="auto", bandwidth=10.0)
    assert two.n_colors == 2
    c = two.membership(img)
    assert c[20, 5] == pytest.approx(1.0) and c[20, 55] == pytest.approx(1.0)


def test_json_round_trip_and_parse_errors(sequence):
    frames, truth = sequence
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    text = model.to_json()
    assert sv.FuzzyColorModel.from_json(text) == model
    assert json.loads(text)["format"] == "softvision-fuzzy-color-model"
    with pytest.raises(sv.ParseError) as e:
        sv.FuzzyColorModel.from_json('{"format": ')
    assert e.value.line == 1 and isinstance(e.value, ValueError)
    bad = json.loads(text)
    bad["colors"][0]["l"]["left"] = 1e6
    with pytest.raises(sv.ParseError, match="colour 0"):
        sv.FuzzyColorModel.from_json(json.dumps(bad))


def test_lost_target_is_reported_without_nan(sequence):
    frames, truth = sequence
    tracker = sv.ColorTracker(sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth)))
    assert tracker.update(frames[0]).found
    blank = np.full_like(frames[0], 90)
    t = tracker.update(blank)
    assert not t.found and t.pixels == 0 and t.confidence == 0.0
    assert np.isfinite(t.center_x) and np.isfinite(t.center_y)
    assert t.search_window == (0, 0, 320, 240)
    back = tracker.update(frames[5])
    assert back.found and back.reacquired
    assert np.hypot(back.center_x - truth["center_x"][5], back.center_y - truth["center_y"][5]) < 4


def test_bad_input_is_a_clear_error_and_loses_nothing(sequence):
    frames, truth = sequence
    with pytest.raises(sv.InvalidParameterError, match="empty region"):
        sv.FuzzyColorModel.fit(frames[0], roi=(10, 10, 0, 5))
    with pytest.raises(sv.InvalidParameterError, match="not inside"):
        sv.FuzzyColorModel.fit(frames[0], roi=(300, 10, 50, 5))
    with pytest.raises(sv.InvalidParameterError, match="non-negative"):
        sv.FuzzyColorModel.fit(frames[0], roi=(-1, 10, 5, 5))
    with pytest.raises(sv.InvalidParameterError, match="selects no pixels"):
        sv.FuzzyColorModel.fit(frames[0], mask=np.zeros((240, 320), np.uint8))
    with pytest.raises(sv.InvalidImageError, match="mask is 10x10"):
        sv.FuzzyColorModel.fit(frames[0], mask=np.ones((10, 10), np.uint8))
    with pytest.raises(sv.InvalidParameterError, match="roi=.*or mask"):
        sv.FuzzyColorModel.fit(frames[0])
    with pytest.raises(sv.InvalidParameterError, match="unknown shape"):
        sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth), shape="round")
    with pytest.raises(sv.InvalidParameterError, match="colors"):
        sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth), colors=3)
    with pytest.raises(sv.InvalidImageError, match="grayscale"):
        sv.FuzzyColorModel.fit(frames[0][..., 0], roi=roi_of(truth))
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    with pytest.raises(sv.InvalidParameterError, match="alpha"):
        sv.ColorTracker(model, alpha=0.0)
    with pytest.raises(sv.InvalidParameterError, match="gamma"):
        sv.ColorTracker(model, gamma=2.0)
    with pytest.raises(TypeError, match="FuzzyColorModel"):
        sv.ColorTracker("model")

    tracker = sv.ColorTracker(model, roi=roi_of(truth))
    first = tracker.update(frames[0])
    before = tracker.model
    with pytest.raises(sv.InvalidImageError, match="size changed"):
        tracker.update(frames[1][:100])
    with pytest.raises(sv.InvalidImageError, match="grayscale"):
        tracker.update(frames[1][..., 0])
    with pytest.raises(TypeError, match="uint8"):
        tracker.update(frames[1].astype(np.int64))
    with pytest.raises(sv.InvalidImageError, match=r"astype\(numpy.uint8\)"):
        tracker.update(frames[1].astype(np.float32))
    assert tracker.model == before
    second = tracker.update(frames[1])
    assert second.found and second.frame == first.frame + 1


def test_fixed_model_is_measured_beside_the_adaptive_one(sequence):
    frames, truth = sequence
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    fixed = sv.ColorTracker(model, gamma=0.0, roi=roi_of(truth))
    for frame in frames:
        fixed.update(frame)
    assert fixed.model == model  # gamma = 0 never moves the centres
