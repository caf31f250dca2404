"""XidooBot's Monte Carlo Hausdorff matcher (paper section 4.5).

``directed_hausdorff(a, b)`` is the exact directed distance (SciPy's value);
``partial_hausdorff(edges, model, x, y, scale=1, fraction=1)`` evaluates a placed model on an
edge image through its distance transform; ``hausdorff_locate(edges, model, exhaustive=False,
seed=0, ...)`` finds the model; ``hausdorff_edge_scene(seed)`` draws the seeded test scenes.
Pixel centres are at integer coordinates.
"""

from ._native import (  # noqa: F401
    directed_hausdorff,
    hausdorff_edge_scene,
    hausdorff_locate,
    partial_hausdorff,
)

__all__ = ["directed_hausdorff", "partial_hausdorff", "hausdorff_locate", "hausdorff_edge_scene"]
