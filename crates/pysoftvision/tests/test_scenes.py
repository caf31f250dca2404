"""The real-scene generator's surface: the goal set and the held-out set share one generator."""

import numpy as np
import pytest

pytest.importorskip("skimage")
from pysoftvision import scenes  # noqa: E402


def test_the_held_out_set_is_disjoint_and_generates():
    assert not set(scenes.HELD_OUT) & set(scenes.SEQUENCES)
    for name in ("blue-rocket", "green-chelsea"):
        frames, truth = scenes.real_scene_sequence(name, frames=4, seed=2)
        assert frames.shape[0] == 4 and frames.dtype == np.uint8
        spec = scenes.HELD_OUT[name]
        assert truth["radius"][0] == spec.radius
        x, y, w, h = scenes.roi_of(truth)
        patch = frames[0, y:y + h, x:x + w].reshape(-1, 3).mean(axis=0)
        # The ball is lit from one side with 20 % ambient: its mean is a shaded albedo, never a
        # background that happens to sit there.
        ratio = patch / np.maximum(np.array(spec.albedo, float), 1.0)
        assert np.all(ratio < 1.1) and np.ptp(ratio) < 0.35, (name, patch, spec.albedo)


def test_an_unknown_name_lists_both_sets():
    with pytest.raises(KeyError, match="held out: yellow-coffee"):
        scenes.real_scene_sequence("no-such-scene", frames=2)
