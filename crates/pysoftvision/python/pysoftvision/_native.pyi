"""Type stubs for the native extension. The public API is re-exported by ``pysoftvision``."""

import numpy
import numpy.typing as npt

__version__: str

# ---- colour (paper section 2) ---------------------------------------------------------------
def srgb_to_lab(image: npt.NDArray[numpy.uint8], /) -> npt.NDArray[numpy.float32]:
    """Convert an ``(H, W, 3)`` uint8 sRGB image (any strides) to ``(H, W, 3)`` float32 CIELab.

    D65 white, 2-degree observer; L in [0, 100], a and b roughly in [-128, 127].
    Raises ``TypeError`` for a non-uint8 array and ``ValueError`` for a wrong shape.
    """

def lab_to_srgb(image: npt.NDArray[numpy.float32], /) -> npt.NDArray[numpy.uint8]:
    """Convert an ``(H, W, 3)`` float32 CIELab image back to uint8 sRGB (rounded, clamped)."""
