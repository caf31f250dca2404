"""The sRGB -> CIELab kernel from Python, checked against scikit-image."""

import numpy as np
import pytest
import skimage.color
import skimage.data

import pysoftvision as sv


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


def test_any_strides(rng):
    img = rng.integers(0, 256, size=(30, 40, 3), dtype=np.uint8)
    for view in (img[::2, 1::3], img[..., ::-1], np.asfortranarray(img), img[5:9]):
        np.testing.assert_array_equal(sv.srgb_to_lab(view), sv.srgb_to_lab(np.ascontiguousarray(view)))


def test_round_trip(rng):
    img = rng.integers(0, 256, size=(32, 32, 3), dtype=np.uint8)
    np.testing.assert_array_equal(sv.lab_to_srgb(sv.srgb_to_lab(img)), img)


def test_wrong_dtype_is_type_error():
    with pytest.raises(TypeError, match="uint8.*float64"):
        sv.srgb_to_lab(np.zeros((4, 4, 3)))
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
