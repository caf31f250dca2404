"""softvision: soft-computing robot vision.

Fuzzy colour tracking, genetic-algorithm circle detection, geno-fuzzy visual servoing and robot
I/O (Pioneer P3-AT over ARCOS, Sony EVI-D30 over VISCA), implemented in Rust. Images are numpy
arrays: ``(H, W, 3)`` uint8 sRGB in, float32 out where the result is real-valued.

>>> import numpy as np, pysoftvision
>>> lab = pysoftvision.srgb_to_lab(np.full((2, 2, 3), 255, np.uint8))
>>> round(float(lab[0, 0, 0]), 3)
100.0
"""

from ._native import __version__
from .errors import (
    SoftvisionError,
    InvalidImageError,
    InvalidParameterError,
    ParseError,
    DeviceError,
    ProtocolError,
    DeviceTimeoutError,
)
from ._native import srgb_to_lab, lab_to_srgb

# fuzzy colour tracking (paper section 2)
from ._native import FuzzyColorModel, ColorTracker, Track, paper_tracking_experiment
from . import scenes

# GA circle detection (paper section 3)
from ._native import Circle, CircleList, detect_circles, sobel_edges
from . import synthetic
from . import circles  # the section 3 experiments: circles.table1(), circles.fig9()

# fuzzy inference engine (paper section 4)
from ._native import FuzzyEngine

# robot I/O (P3-AT over ARCOS, EVI-D30 over VISCA): the `pysoftvision.robot` namespace
from . import robot

# geno-fuzzy visual servoing (paper section 4): the `pysoftvision.servo` namespace
from . import servo

__all__ = [
    "__version__",
    # errors
    "SoftvisionError",
    "InvalidImageError",
    "InvalidParameterError",
    "ParseError",
    "DeviceError",
    "ProtocolError",
    "DeviceTimeoutError",
    # colour (paper section 2)
    "srgb_to_lab",
    "lab_to_srgb",
    # fuzzy colour tracking (paper section 2)
    "FuzzyColorModel",
    "ColorTracker",
    "Track",
    "paper_tracking_experiment",
    "scenes",
    # GA circle detection (paper section 3)
    "Circle",
    "CircleList",
    "detect_circles",
    "sobel_edges",
    "synthetic",
    "circles",
    # fuzzy inference engine (paper section 4)
    "FuzzyEngine",
    # robot I/O
    "robot",
    # geno-fuzzy visual servoing (paper section 4)
    "servo",
]
