"""Issue 12's goals on a short version of every real-scene sequence (``pysoftvision.scenes``):
a shaded ball on a scikit-image photograph with colours near its own, light that dims, warms,
brightens and turns cool, a pole occluding part of it, and an exit from the frame and back.

The tracker is used as a new user would: the model fitted on a square inside the ball on frame
0, ``ColorTracker(model, roi=roi)`` with every other option at its default. OpenCV's CamShift,
CSRT and KCF (opencv-contrib) start from the same ROI, with their defaults, in the same run
(``benches/compare_tracking.py`` holds their pipelines).
"""

import importlib.util
import pathlib

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
from pysoftvision import scenes  # noqa: E402

FRAMES = 60  # the short version: the full sequence's motion, light and events, sampled at half

# Issue 12's goals this tracker does not meet yet, per test and sequence (measured with
# benches/compare_tracking.py; BENCHMARKS.md has the figures). Each is a strict xfail: the day a
# goal is met the test reports XPASS as a failure, and its entry here must go.
GAPS = {
    "accuracy": {},
    "leave_return": {},
    "peers": {},
}


def expect_gap(request, run, test):
    reason = GAPS[test].get(run["name"])
    if reason:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"issue 12 not met: {reason}"))

_BENCH = pathlib.Path(__file__).resolve().parents[3] / "benches" / "compare_tracking.py"
_spec = importlib.util.spec_from_file_location("compare_tracking", _BENCH)
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


@pytest.fixture(scope="module", params=list(scenes.SEQUENCES))
def run(request):
    frames, truth = scenes.real_scene_sequence(request.param, frames=FRAMES, seed=1)
    frames = [np.ascontiguousarray(f) for f in frames]
    roi = scenes.roi_of(truth)
    cv2.setNumThreads(1)
    ours, our_times = bench.run_softvision_default(frames, roi)
    peers = {
        "CamShift": bench.run_camshift(frames, truth, roi),
        "CSRT": bench.run_opencv_tracker(frames, roi, cv2.TrackerCSRT.create),
        "KCF": bench.run_opencv_tracker(frames, roi, cv2.TrackerKCF.create),
    }
    return {
        "name": request.param,
        "truth": truth,
        "ours": scenes.score(ours, truth),
        "our_ms": 1e3 * float(np.median(our_times)),
        "peers": {k: scenes.score(v[0], truth) for k, v in peers.items()},
        "peer_ms": {k: 1e3 * float(np.median(v[1])) for k, v in peers.items()},
    }


def test_the_sequences_are_what_they_claim():
    frames, truth = scenes.real_scene_sequence("orange-chelsea", frames=FRAMES, seed=1)
    again, _ = scenes.real_scene_sequence("orange-chelsea", frames=FRAMES, seed=1)
    np.testing.assert_array_equal(frames, again)
    assert frames.dtype == np.uint8 and frames.shape[0] == FRAMES
    assert truth["gone"].any() and truth["visible"].sum() > FRAMES // 2
    assert truth["visible_fraction"].min() == 0.0  # it leaves the frame
    assert 0.75 <= truth["visible_fraction"][truth["visible"]].min() < 0.95  # the pole hides part
    assert truth["light_intensity"].min() == pytest.approx(0.5, abs=0.02)


def test_within_4px_on_every_visible_frame_with_mean_under_1px(run, request):
    expect_gap(request, run, "accuracy")
    s = run["ours"]
    assert s["frames_within_4px"] == s["visible_frames"], (run["name"], s)
    assert s["mean_error_px"] <= 1.0, (run["name"], s)


def test_found_is_right_when_the_ball_leaves_and_returns(run, request):
    expect_gap(request, run, "leave_return")
    s = run["ours"]
    assert s["frames_to_lost_after_leaving"] is not None, (run["name"], s)
    assert s["frames_to_lost_after_leaving"] <= 2, (run["name"], s)
    assert s["frames_to_found_after_return"] is not None, (run["name"], s)
    assert s["frames_to_found_after_return"] <= 3, (run["name"], s)


def test_better_than_camshift_csrt_and_kcf(run, request):
    expect_gap(request, run, "peers")
    ours = run["ours"]["frames_within_4px"]
    for peer, s in run["peers"].items():
        assert ours > s["frames_within_4px"], (run["name"], peer, run["ours"], s)


def test_the_held_out_comparison_runs():
    # A smoke test of ``compare_tracking.py --set held-out``: the held-out set is never a goal
    # of these tests (it checks that the defaults generalise), so only that the comparison
    # runs over it and returns one row per tracker with the scores of the visible frames.
    name = next(iter(scenes.HELD_OUT))
    results = bench.real_set(12, 1, {name: scenes.HELD_OUT[name]})
    rows = results[name]
    assert [r["tracker"] for r in rows][0].startswith("softvision")
    assert len(rows) == 4
    for r in rows:
        assert 0 <= r["frames_within_4px"] <= r["visible_frames"] <= 12
        assert r["time_ratio_to_csrt"] > 0
