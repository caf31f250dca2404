"""The sRGB -> CIELab kernel from Python, checked against scikit-image and an exact f64 reference."""

import os
import subprocess
import sys

import numpy as np
import pytest
import skimage.color
import skimage.data

import pysoftvision as sv

# IEC 61966-2-1 sRGB -> XYZ (D65) and the D65 white, 2-degree observer: the definitions the Rust
# kernel is specified against (scikit-image uses a slightly different matrix, hence its 0.02).
SRGB_TO_XYZ = np.array(
    [
        [0.4124564, 0.3575761, 0.1804375],
        [0.2126729, 0.7151522, 0.0721750],
        [0.0193339, 0.1191920, 0.9503041],
    ]
)
WHITE_D65 = np.array([0.95047, 1.0, 1.08883])


def exact_lab(image):
    """The f64 definition, straight from the formulas (mirrors `srgb_pixel_to_lab_f64`)."""
    v = image.astype(np.float64) / 255.0
    lin = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    t = lin @ SRGB_TO_XYZ.T / WHITE_D65
    eps = 216.0 / 24389.0
    f = np.where(t > eps, np.cbrt(t), 841.0 / 108.0 * t + 4.0 / 29.0)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], -1)


def reference(image):
    return skimage.color.rgb2lab(image, illuminant="D65", channel_axis=-1)


def test_random_image_matches_scikit_image(rng):
    img = rng.integers(0, 256, size=(64, 80, 3), dtype=np.uint8)
    lab = sv.srgb_to_lab(img)
    assert lab.dtype == np.float32 and lab.shape == img.shape
    # scikit-image uses a slightly different sRGB matrix and white point; 0.02 covers it.
    np.testing.assert_allclose(lab, reference(img), atol=0.02)


@pytest.mark.parametrize("name", ["astronaut", "coffee", "chelsea"])
def test_natural_images_match_scikit_image(name):
    img = getattr(skimage.data, name)()
    np.testing.assert_allclose(sv.srgb_to_lab(img), reference(img), atol=0.02)


@pytest.mark.parametrize("name", ["random", "astronaut", "coffee", "chelsea"])
def test_within_1e_3_of_the_exact_f64_definition(name, rng):
    if name == "random":
        img = rng.integers(0, 256, size=(200, 300, 3), dtype=np.uint8)
    else:
        img = getattr(skimage.data, name)()
    lab = sv.srgb_to_lab(img)
    assert np.abs(lab - exact_lab(img)).max() <= 1e-3
    assert lab[..., 0].min() >= 0.0 and lab[..., 0].max() <= 100.0


def test_dark_colours_use_the_linear_segment():
    # Below epsilon = (6/29)^3 CIE's f(t) is linear; values near black exercise that branch.
    colours = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [3, 3, 3], [10, 12, 9], [255, 255, 255]]
    img = np.array([colours], np.uint8)
    lab = sv.srgb_to_lab(img)
    np.testing.assert_allclose(lab, exact_lab(img), atol=1e-3)
    assert lab[0, 0].tolist() == [0.0, 0.0, 0.0]
    assert abs(lab[0, -1, 0] - 100.0) < 1e-3


def test_result_does_not_depend_on_how_the_frame_is_split(rng):
    # A frame big enough for several parallel chunks, against its rows converted one at a time:
    # the parallel kernel is bit-identical to the sequential one.
    img = rng.integers(0, 256, size=(240, 321, 3), dtype=np.uint8)
    whole = sv.srgb_to_lab(img)
    rows = np.stack([sv.srgb_to_lab(img[i : i + 1])[0] for i in range(img.shape[0])])
    np.testing.assert_array_equal(whole.view(np.uint32), rows.view(np.uint32))


def test_single_thread_gives_the_same_bits(rng, tmp_path):
    img = rng.integers(0, 256, size=(200, 300, 3), dtype=np.uint8)
    np.save(tmp_path / "in.npy", img)
    code = (
        "import numpy as np, pysoftvision as sv, sys; "
        "np.save(sys.argv[2], sv.srgb_to_lab(np.load(sys.argv[1])))"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    args = [sys.executable, "-c", code, tmp_path / "in.npy", tmp_path / "out.npy"]
    subprocess.run(args, check=True, env=env)
    single = np.load(tmp_path / "out.npy")
    np.testing.assert_array_equal(single.view(np.uint32), sv.srgb_to_lab(img).view(np.uint32))


def test_any_strides(rng):
    img = rng.integers(0, 256, size=(30, 40, 3), dtype=np.uint8)
    for view in (img[::2, 1::3], img[..., ::-1], np.asfortranarray(img), img[5:9]):
        np.testing.assert_array_equal(sv.srgb_to_lab(view), sv.srgb_to_lab(np.ascontiguousarray(view)))


def test_round_trip(rng):
    img = rng.integers(0, 256, size=(32, 32, 3), dtype=np.uint8)
    np.testing.assert_array_equal(sv.lab_to_srgb(sv.srgb_to_lab(img)), img)


def test_wrong_dtype_is_type_error():
    with pytest.raises(TypeError, match="uint8.*int64"):
        sv.srgb_to_lab(np.zeros((4, 4, 3), np.int64))
    with pytest.raises(TypeError, match="numpy.ndarray"):
        sv.srgb_to_lab([[1, 2, 3]])


def test_wrong_shape_is_value_error():
    with pytest.raises(ValueError, match=r"\(H, W, 3\).*\(4, 4\)"):
        sv.srgb_to_lab(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match=r"\(4, 4, 4\)"):
        sv.srgb_to_lab(np.zeros((4, 4, 4), np.uint8))


def test_empty_image():
    assert sv.srgb_to_lab(np.zeros((0, 5, 3), np.uint8)).shape == (0, 5, 3)


def test_exceptions_subclass_builtins():
    assert issubclass(sv.InvalidImageError, ValueError)
    assert issubclass(sv.DeviceTimeoutError, TimeoutError)
    assert issubclass(sv.ProtocolError, OSError)
