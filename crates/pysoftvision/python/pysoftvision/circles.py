"""The paper's section 3 experiments on GA circle detection, run by the Rust crate ``ga_circle``.

``table1`` reproduces Table 1 (ten synthetic images, ``runs`` GA seeds each) and ``fig9`` Fig. 9
(time against radius); ``benchmark`` runs one of the harder benchmark subsets with the
detector's defaults. Each returns the same dict the command line writes as JSON
(``softvision circles-experiment table1`` writes ``table1.json`` and ``fig9.json``), computed
by the same functions (``ga_circle::experiments``). The GIL is released while they run.

>>> from pysoftvision import circles
>>> t = circles.table1(runs=1)
>>> t["all"]["detected"], len(t["images"])
(10, 10)
>>> t["images"][7]["paper"]["max_error"]   # the paper's worst image: 0.194 px
[0.194, 0.16, 0.194]
"""

import json

from . import _native

#: The benchmark subsets ``benchmark`` accepts, in BENCHMARKS.md's order.
SUBSETS = (
    "clean", "noise10", "noise20", "noise40", "occlusion20", "occlusion40", "occlusion60",
    "clutter20", "contrast80", "contrast40", "multi4", "brick", "gravel",
)


def table1(runs=100):
    """Table 1: the paper's ten circles on 256x256 synthetic images, ``runs`` seeds each (the
    paper ran 100), radius range [8, 80], the detector's defaults otherwise.

    Keys: ``images`` (per image ``truth``, ``mean_detected``, ``mean_error``, ``max_error`` as
    ``[x, y, r]`` in px, ``median_ms``, ``detected``, and the paper's row under ``paper``),
    ``runs`` (every run), ``all`` and ``without_refinement`` (the paper's three-point circles)
    summaries, ``options``, ``paper_max_error_px`` (0.194) and ``paper_time_ms`` (5)."""
    return json.loads(_native._circle_table1(_count("runs", runs)))


def fig9(seeds=20):
    """Fig. 9: the median time to find one centred disc of radius 8, 16, ..., 120 px, ``seeds``
    seeds each. Keys: ``points`` (``radius``, ``median_ms``, ``found``), ``growth_exponent``
    (the slope of log time against log radius; the paper saw about 2) and ``options``."""
    return json.loads(_native._circle_fig9(_count("seeds", seeds)))


def benchmark(subset, n=30):
    """Images ``0..n`` of a benchmark subset (one of ``SUBSETS``) with the defaults and only the
    subset's radius range (and circle count) given. Keys: ``found``, ``circles``,
    ``found_fraction``, ``mean_error`` (``[x, y, r]``, px), ``false_circles``, ``median_ms``,
    and ``images`` (each with ``truth``, ``found``, ``errors``, ``edges``, ``time_ms``).
    An unknown subset raises ``InvalidParameterError`` (a ``ValueError``)."""
    return json.loads(_native._circle_benchmark(str(subset), _count("n", n)))


def _count(name, value):
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        from .errors import InvalidParameterError

        raise InvalidParameterError(f"{name} must be a positive int, got {value!r}")
    return value


__all__ = ["SUBSETS", "table1", "fig9", "benchmark"]
