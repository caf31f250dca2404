"""pysoftvision.FuzzyEngine against pyfuzzylite 8.0.x on every example FLL file it ships.

The files are read from the installed ``fuzzylite`` package at test time (they are not copied
into this repository). Each engine is evaluated on a grid over its input ranges by both
libraries, in the same order and with one state each (so ``lock-previous`` and formulas that read
output values see the same history), and every output must agree to 1e-6 (relative for values
above 1 in magnitude). Grid points where pyfuzzylite itself raises (e.g. Python's
``ZeroDivisionError`` for ``sin(x)/x`` at 0, or a centroid over an empty area) are skipped and
counted; the summary test prints the tally.

The files are read with ``strict=False``: one of them (``takagi_sugeno/matlab/juggler.fll``)
repeats a term name, which pyfuzzylite accepts (its rules then mean the last such term) and the
strict reader refuses as a duplicate.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

fl = pytest.importorskip("fuzzylite", minversion="8.0")

import pysoftvision  # noqa: E402

EXAMPLES = Path(fl.__file__).parent / "examples"
FILES = sorted(EXAMPLES.rglob("*.fll"))
# points per file: enough to cross every term, few enough that pyfuzzylite (≈ 100 evaluations/s
# for the centroid files) keeps the suite fast
POINTS = 60


def grid(engine) -> list[list[float]]:
    ranges = []
    for v in engine.input_variables:
        lo, hi = v.minimum, v.maximum
        if not (math.isfinite(lo) and math.isfinite(hi)):
            lo, hi = -1.0, 1.0
        ranges.append((lo, hi))
    n = len(ranges)
    per = max(2, int(round(POINTS ** (1.0 / n)))) if n else 1
    axes = [np.linspace(lo, hi, per) for lo, hi in ranges]
    return [list(p) for p in itertools.product(*axes)]


def agree(a: float, b: float) -> bool:
    if math.isnan(a) and math.isnan(b):
        return True
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= 1e-6 * max(1.0, abs(b))


def compare(path: Path) -> tuple[int, int, list[str]]:
    """(points compared, points pyfuzzylite raised on, mismatch descriptions)."""
    text = path.read_text()
    ref = fl.FllImporter().from_string(text)
    ours = pysoftvision.FuzzyEngine.from_fll(text, strict=False)
    names = [v.name for v in ref.input_variables]
    assert ours.input_names == names
    assert ours.output_names == [v.name for v in ref.output_variables]
    compared = raised = 0
    mismatches: list[str] = []
    for point in grid(ref):
        for v, x in zip(ref.input_variables, point):
            v.value = float(x)
        try:
            ref.process()
        except (ZeroDivisionError, ValueError, OverflowError, NotImplementedError):
            raised += 1
            # pyfuzzylite's state is now half-updated; evaluate ours too to keep histories equal
            ours.evaluate(dict(zip(names, map(float, point))))
            continue
        # pyfuzzylite 8 holds values as numpy arrays (one element here)
        expected = {v.name: float(np.ravel(v.value)[0]) for v in ref.output_variables}
        got = ours.evaluate(dict(zip(names, map(float, point))))
        compared += 1
        for k, e in expected.items():
            if not agree(got[k], e):
                mismatches.append(f"{dict(zip(names, point))}: {k} = {got[k]!r}, pyfuzzylite {e!r}")
    return compared, raised, mismatches


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(EXAMPLES)) for p in FILES])
def test_agrees_with_pyfuzzylite(path: Path) -> None:
    compared, _raised, mismatches = compare(path)
    assert compared > 0, "pyfuzzylite raised on every grid point"
    assert not mismatches, f"{len(mismatches)} mismatches, first: {mismatches[:3]}"


def test_every_example_file_is_found() -> None:
    # pyfuzzylite 8.0.x ships 61 example engines; a packaging change must not shrink the suite
    assert len(FILES) == 61


def test_strict_reading_refuses_only_the_repeated_term_names() -> None:
    refused = []
    for path in FILES:
        try:
            pysoftvision.FuzzyEngine.from_fll(path.read_text())
        except pysoftvision.ParseError as e:
            refused.append((path.name, str(e)))
    assert [name for name, _ in refused] == ["juggler.fll"], refused
    assert "duplicate term" in refused[0][1]


def test_round_trip_of_every_example_is_stable() -> None:
    for path in FILES:
        e = pysoftvision.FuzzyEngine.from_fll(path.read_text(), strict=False)
        once = e.to_fll()
        again = pysoftvision.FuzzyEngine.from_fll(once)
        assert again.to_fll() == once, path
        # and pyfuzzylite reads what we write
        fl.FllImporter().from_string(once)


def test_fis_round_trip_of_every_expressible_example() -> None:
    """Every example that `.fis` can express survives FLL -> .fis -> engine with the same
    answers on its grid; the others are refused with a message naming what `.fis` lacks."""
    written, refused = 0, {}
    for path in FILES:
        e = pysoftvision.FuzzyEngine.from_fll(path.read_text(), strict=False)
        try:
            fis = e.to_fis()
        except ValueError as err:
            assert "cannot write .fis" in str(err)
            refused[path.name] = str(err)
            continue
        back = pysoftvision.FuzzyEngine.from_fis(fis)
        assert back.to_fis() == fis, path
        grid_points = np.array(grid(fl.FllImporter().from_string(path.read_text())), dtype=float)
        np.testing.assert_array_equal(back.evaluate_many(grid_points), e.evaluate_many(grid_points), err_msg=str(path))
        written += 1
    print(f"\n.fis round trip: {written} written and re-read identically, {len(refused)} refused")
    for name, why in sorted(refused.items()):
        print(f"  {name}: {why}")
    assert written >= 40, (written, refused)


VARIANT_FILES = ["mamdani/matlab/tipper1.fll", "mamdani/octave/mamdani_tip_calculator.fll", "takagi_sugeno/octave/linear_tip_calculator.fll"]
VARIANTS = [
    ("activation: General", "activation: First 2 0.1"),
    ("activation: General", "activation: Last 2 0.1"),
    ("activation: General", "activation: Highest 2"),
    ("activation: General", "activation: Lowest 2"),
    ("activation: General", "activation: Proportional"),
    ("activation: General", "activation: Threshold > 0.3"),
    ("conjunction: Minimum", "conjunction: EinsteinProduct"),
    ("conjunction: Minimum", "conjunction: HamacherProduct"),
    ("conjunction: Minimum", "conjunction: NilpotentMinimum"),
    ("conjunction: Minimum", "conjunction: DrasticProduct"),
    ("disjunction: Maximum", "disjunction: HamacherSum"),
    ("disjunction: Maximum", "disjunction: NilpotentMaximum"),
    ("aggregation: Maximum", "aggregation: NormalizedSum"),
    ("aggregation: Maximum", "aggregation: BoundedSum"),
    ("implication: Minimum", "implication: AlgebraicProduct"),
    ("Centroid", "Bisector"),
    ("Centroid", "SmallestOfMaximum"),
    ("Centroid", "LargestOfMaximum"),
    ("Centroid", "MeanOfMaximum"),
    ("WeightedAverage", "WeightedSum"),
    (" is ", " is somewhat "),  # hedges in antecedents and consequents
    (" is ", " is not extremely "),
    (" is ", " is seldom "),
]


# Where pyfuzzylite 8 departs from C++ fuzzylite, this engine follows C++ fuzzylite:
# crates/fuzzy/tests/fis_conformance.rs (`where_pyfuzzylite_departs_from_cpp_fuzzylite_...`) runs
# these variants through C++ fuzzylite's command line tool and agrees with it to 1e-9.
# - Bisector: pyfuzzylite 8 takes the sample midpoint where the cumulative area is nearest one
#   half; C++ fuzzylite walks in from both ends and interpolates (~0.015 apart here).
# - "not extremely" in consequents: pyfuzzylite 8's General activation modifies the consequent of
#   every rule, so `not` turns a rule of degree 0 into a full activation (a value where C++
#   fuzzylite, triggering only rules of positive degree, has none: NaN).
# Checked here to still differ, so a pyfuzzylite that changes shows up.
PYFUZZYLITE_DEPARTS = {
    ("mamdani/matlab/tipper1.fll", "Bisector"),
    ("mamdani/matlab/tipper1.fll", " is not extremely "),
    ("mamdani/octave/mamdani_tip_calculator.fll", "Bisector"),
    ("mamdani/octave/mamdani_tip_calculator.fll", " is not extremely "),
    ("takagi_sugeno/octave/linear_tip_calculator.fll", " is not extremely "),
}


@pytest.mark.parametrize("name", VARIANT_FILES)
def test_variants_agree_with_pyfuzzylite(name: str, tmp_path: Path) -> None:
    """The example files only use General activation and a few operators; rewriting them
    exercises every activation method, more norms, every integral defuzzifier and the hedges."""
    text = (EXAMPLES / name).read_text()
    tried = 0
    for old, new in VARIANTS:
        if old not in text:
            continue
        variant = text.replace(old, new)
        if old == " is ":
            # only inside rules (not in 'rule: if X is Y' keyword positions of other lines)
            variant = "\n".join(l.replace(old, new) if l.strip().startswith("rule:") else l for l in text.split("\n"))
        path = tmp_path / f"variant{tried}.fll"
        path.write_text(variant)
        compared, _raised, mismatches = compare(path)
        if (name, new) in PYFUZZYLITE_DEPARTS:
            assert mismatches, f"pyfuzzylite now agrees on {new!r}: drop it from PYFUZZYLITE_DEPARTS"
        else:
            assert not mismatches, (new, mismatches[:3])
        tried += 1
    assert tried >= 10
