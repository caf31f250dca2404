"""The conversions every binding shares: float images, integer and ROI parameters."""

import numpy as np
import pytest
from skimage.util import img_as_ubyte

import pysoftvision as sv


def rgb_floats(dtype):
    rng = np.random.default_rng(7)
    image = rng.random((6, 9, 3)).astype(dtype)
    # Values on the rounding boundaries of v * 255 (x.5) and the ends of the range.
    image[0, 0] = [0.0, 1.0, 0.5]
    image[0, 1] = [127.5 / 255, 0.5 / 255, 254.5 / 255]
    return image


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_float_image_in_0_1_is_read_as_img_as_ubyte_reads_it(dtype):
    image = rgb_floats(dtype)
    expected = sv.srgb_to_lab(img_as_ubyte(image))
    np.testing.assert_array_equal(sv.srgb_to_lab(image), expected)
    # A strided view converts the same way.
    np.testing.assert_array_equal(
        sv.srgb_to_lab(image[:, ::-1]), sv.srgb_to_lab(img_as_ubyte(image[:, ::-1]))
    )


def test_a_float_grey_image_detects_the_same_circle_as_its_uint8_image():
    grey = sv.synthetic.circle_image([(40.3, 30.6, 12.2)], size=(64, 80))
    floats = grey.astype(np.float64) / 255.0
    assert sv.detect_circles(floats, seed=3) == sv.detect_circles(grey, seed=3)


def test_a_0_255_float_image_is_refused_with_how_to_convert():
    image = np.full((4, 4, 3), 200.0)
    with pytest.raises(sv.InvalidImageError, match=r"\[0, 1\].*image\.astype\(numpy\.uint8\)"):
        sv.srgb_to_lab(image)


def test_a_nan_or_negative_float_image_is_refused():
    image = np.zeros((4, 4, 3))
    image[1, 2, 0] = np.nan
    with pytest.raises(sv.InvalidImageError, match="NaN"):
        sv.srgb_to_lab(image)
    image[1, 2, 0] = -0.25
    with pytest.raises(sv.InvalidImageError, match=r"-0\.25.*rescale"):
        sv.srgb_to_lab(image)


def test_other_dtypes_are_a_type_error_that_says_how_to_convert():
    with pytest.raises(TypeError, match=r"uint8 \(0-255\) or float32/float64 \(0-1\).*int64"):
        sv.srgb_to_lab(np.zeros((4, 4, 3), np.int64))


def test_a_float_roi_or_integer_parameter_names_the_parameter():
    frame = np.zeros((32, 32, 3), np.uint8)
    frame[8:16, 8:16] = (200, 30, 30)
    # fit reports a float ROI as InvalidParameterError (a ValueError) naming `roi`
    with pytest.raises((TypeError, ValueError), match="roi"):
        sv.FuzzyColorModel.fit(frame, roi=(np.float64(8), 8.0, 8, 8))
    with pytest.raises((TypeError, ValueError), match="roi"):
        sv.FuzzyColorModel.fit(frame, roi=np.array([8.0, 8.0, 8.0, 8.0]))
    grey = sv.synthetic.circle_image([(40.0, 30.0, 12.0)], size=(64, 80))
    with pytest.raises(TypeError, match="max_circles"):
        sv.detect_circles(grey, max_circles=np.float64(2))
    # numpy integers are integers.
    assert sv.detect_circles(grey, max_circles=np.int64(1), seed=np.int32(0))
