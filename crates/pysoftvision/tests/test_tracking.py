"""The fuzzy colour model and the adaptive tracker (paper section 2) from Python."""

import copy
import json
import pickle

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


def test_a_roi_well_inside_the_ball_tracks_the_whole_ball():
    """The issue's own use: the model fitted on a square inside the ball (side r, a quarter of
    its diameter squared) and the tracker started there, defaults otherwise. The tracker learns
    the ball's size from the cut around the square, so it follows the whole ball."""
    frames, truth = ball_sequence(frames=100, width=320, height=240, seed=0)
    r = float(truth["radius"][0])
    x, y = float(truth["center_x"][0]), float(truth["center_y"][0])
    side = int(round(r))
    roi = (int(round(x - side / 2)), int(round(y - side / 2)), side, side)
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi)
    tracker = sv.ColorTracker(model, roi=roi)
    errors = []
    for i, frame in enumerate(frames):
        t = tracker.update(frame)
        assert t.found, (i, t)
        errors.append(np.hypot(t.center_x - truth["center_x"][i], t.center_y - truth["center_y"][i]))
    assert max(errors) <= 4.0 and np.mean(errors) <= 1.0, (max(errors), np.mean(errors))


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
    with pytest.raises(sv.InvalidImageError, match=r"outside \[0, 1\].*img_as_ubyte"):
        tracker.update(frames[1].astype(np.float32))  # 0..255 as floats: not a float image
    with pytest.raises(TypeError, match="uint8"):
        tracker.update(frames[1].astype(np.int16))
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


def test_pixel_centres_are_at_integer_coordinates():
    # A disc drawn centred on pixel (40, 60) is reported at (40, 60), as OpenCV, scikit-image
    # and the circle detector put it (not at 40.5, 60.5).
    yy, xx = np.mgrid[0:100, 0:100]
    img = np.zeros((100, 100, 3), np.uint8)
    img[:] = (40, 120, 60)
    img[(xx - 40) ** 2 + (yy - 60) ** 2 <= 100] = (220, 30, 40)
    model = sv.FuzzyColorModel.fit(img, roi=(30, 50, 20, 20))
    t = sv.ColorTracker(model, roi=(30, 50, 20, 20)).update(img)
    assert t.found and abs(t.center_x - 40) < 0.01 and abs(t.center_y - 60) < 0.01, t
    _, blob = model.alpha_cut(img)
    assert abs(blob["center_x"] - 40) < 0.01 and abs(blob["center_y"] - 60) < 0.01


def test_models_trackers_and_tracks_pickle_and_deep_copy(sequence):
    frames, truth = sequence
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi_of(truth))
    for clone in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model), copy.copy(model)):
        assert isinstance(clone, sv.FuzzyColorModel) and clone == model
    tracker = sv.ColorTracker(model, roi=roi_of(truth))
    for f in frames[:5]:
        track = tracker.update(f)
    assert pickle.loads(pickle.dumps(track)) == track == copy.deepcopy(track)
    # A tracker restored mid-sequence carries on exactly as the original; a deep copy too, and
    # neither shares state with the original.
    restored = pickle.loads(pickle.dumps(tracker))
    copied = copy.deepcopy(tracker)
    for f in frames[5:10]:
        a, b, c = tracker.update(f), restored.update(f), copied.update(f)
        assert a == b == c, (a, b, c)
    assert restored.model == tracker.model
    copied.reset()
    assert tracker.update(frames[10]).frame == 10


def test_float_images_in_0_1_are_accepted(sequence):
    frames, truth = sequence
    roi = roi_of(truth)
    as_float = frames[:4].astype(np.float64) / 255.0
    model = sv.FuzzyColorModel.fit(frames[0], roi=roi)
    assert sv.FuzzyColorModel.fit(as_float[0], roi=roi) == model
    np.testing.assert_array_equal(model.membership(as_float[1].astype(np.float32)),
                                  model.membership(frames[1]))
    a, b = sv.ColorTracker(model, roi=roi), sv.ColorTracker(model, roi=roi)
    for u, f in zip(frames[:4], as_float):
        assert a.update(u) == b.update(f)
    with pytest.raises(sv.InvalidImageError, match="outside"):
        model.membership(as_float[0] * 2)
    with pytest.raises(sv.InvalidImageError, match="outside"):
        model.membership(np.full((4, 4, 3), np.nan))


def test_a_float_roi_is_an_error_that_names_roi(sequence):
    frames, truth = sequence
    x, y, w, h = roi_of(truth)
    as_numpy_float = tuple(np.float64(v) for v in (x, y, w, h))
    with pytest.raises(sv.InvalidParameterError, match="roi.*int"):
        sv.FuzzyColorModel.fit(frames[0], roi=as_numpy_float)
    with pytest.raises(sv.InvalidParameterError, match="roi"):
        sv.FuzzyColorModel.fit(frames[0], roi=np.array([x, y, w, h], float))
    model = sv.FuzzyColorModel.fit(frames[0], roi=(x, y, w, h))
    with pytest.raises(sv.InvalidParameterError, match="roi"):
        sv.ColorTracker(model, roi=(x + 0.5, y, w, h))
    with pytest.raises(sv.InvalidParameterError, match="roi"):
        sv.ColorTracker(model, roi=(x, y, w))
    # numpy integers are integers.
    as_numpy_int = tuple(np.int64(v) for v in (x, y, w, h))
    assert sv.FuzzyColorModel.fit(frames[0], roi=as_numpy_int) == model
    assert sv.ColorTracker(model, roi=np.array([x, y, w, h])).update(frames[0]).found


def test_the_papers_experiment_is_the_librarys():
    # The same function the CLI (`track --synthetic`, `reproduce`) formats: fuzzy_color::experiments.
    r = sv.paper_tracking_experiment(frames=24, width=320, height=240, seed=0)
    assert len(r["frames"]) == 24 and r["paper_max_error_px"] == 4.0
    a = r["adaptive"]
    assert a["max_error_px"] <= 4.0 and a["mean_error_px"] <= 1.0 and a["frames_lost"] == 0, a
    assert r["fixed"]["mean_error_px"] > a["mean_error_px"]
    assert isinstance(r["adapted_model"], sv.FuzzyColorModel)
    f = r["frames"][3]
    assert f["adaptive"]["found"] and abs(f["adaptive_error_px"]) <= 4.0
