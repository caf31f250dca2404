"""pysoftvision.FuzzyEngine: the Python interface, its errors, FIS round trips, and scikit-fuzzy."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pysoftvision
from pysoftvision import FuzzyEngine, ParseError

TIPPER = """Engine: tipper
InputVariable: service
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: poor Gaussian 0.000 1.500
  term: good Gaussian 5.000 1.500
  term: excellent Gaussian 10.000 1.500
InputVariable: food
  enabled: true
  range: 0.000 10.000
  lock-range: false
  term: rancid Trapezoid 0.000 0.000 1.000 3.000
  term: delicious Trapezoid 7.000 9.000 10.000 10.000
OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: average Triangle 10.000 15.000 20.000
  term: generous Triangle 20.000 25.000 30.000
RuleBlock: mamdani
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if service is poor or food is rancid then tip is cheap
  rule: if service is good then tip is average
  rule: if service is excellent or food is delicious then tip is generous
"""


def test_exported_from_the_package() -> None:
    assert "FuzzyEngine" in pysoftvision.__all__


def test_paper_controller_evaluates() -> None:
    c = FuzzyEngine.paper_servo_controller()
    assert c.input_names == ["Error", "Velocity"]
    assert c.output_names == ["Correction"]
    out = c.evaluate({"Error": -12.0, "Velocity": 3.0})
    assert set(out) == {"Correction"}
    assert -13.4 < out["Correction"] < 0.0
    acts = c.rule_activations()
    assert len(acts) == 28 and max(acts) > 0.5
    # the batch path gives the single-call answers
    xs = np.array([[-12.0, 3.0], [100.0, 25.0], [0.0, 0.0]])
    batch = c.evaluate_many(xs)
    assert batch.shape == (3, 1) and batch.dtype == np.float64
    for row, b in zip(xs, batch):
        assert b[0] == c.evaluate({"Error": row[0], "Velocity": row[1]})["Correction"]
    # integer arrays are converted
    assert c.evaluate_many(np.array([[0, 0]])).shape == (1, 1)


def test_biofam_builds_table_2() -> None:
    labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"]
    step = 160 / 3
    error = ("Error", -160.0, 160.0, {l: ("Triangle", -160 + (k - 1) * step, -160 + k * step, -160 + (k + 1) * step) for k, l in enumerate(labels)})
    velocity = ("Velocity", 0.0, 30.0, {l: ("Triangle", 10 * k - 10, 10 * k, 10 * k + 10) for k, l in enumerate(["ZE", "SM", "ME", "LA"])})
    correction = ("Correction", -40.0, 40.0, {l: ("Constant", -40 + k * 80 / 6) for k, l in enumerate(labels)})
    table = [
        ["NS", "NL", "NL", "NL"],
        ["NS", "NS", "NS", "NL"],
        ["NS", "NS", "NL", "NL"],
        ["ZE", "ZE", "ZE", "ZE"],
        ["PS", "PS", "PL", "PL"],
        ["PS", "PS", "PS", "PL"],
        ["PS", "PL", "PL", "PL"],
    ]
    e = FuzzyEngine.biofam(error, velocity, correction, table)
    paper = FuzzyEngine.paper_servo_controller()
    for x in [[-150.0, 2.0], [-12.0, 3.0], [70.0, 17.0]]:
        a = e.evaluate({"Error": x[0], "Velocity": x[1]})["Correction"]
        b = paper.evaluate({"Error": x[0], "Velocity": x[1]})["Correction"]
        assert a == pytest.approx(b, abs=1e-12)
    with pytest.raises(ValueError, match="BIOFAM"):
        FuzzyEngine.biofam(error, velocity, correction, table[:-1])
    with pytest.raises(ValueError, match="XX"):
        FuzzyEngine.biofam(error, velocity, correction, [["XX"] * 4] * 7)


def test_bad_input_names_the_culprit() -> None:
    e = FuzzyEngine.from_fll(TIPPER)
    with pytest.raises(ValueError, match="food"):
        e.evaluate({"service": 1.0})
    with pytest.raises(ValueError, match="sevice"):
        e.evaluate({"service": 1.0, "food": 2.0, "sevice": 3.0})
    with pytest.raises(ValueError, match="service.*NaN|NaN.*service"):
        e.evaluate({"service": math.nan, "food": 2.0})
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        e.evaluate_many(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        e.evaluate_many(np.zeros(4))
    with pytest.raises(ValueError, match="food"):
        e.evaluate_many(np.array([[1.0, math.nan]]))


@pytest.mark.parametrize(
    ("old", "new", "line", "needle"),
    [
        ("then tip is average", "then tip is avrage", 33, "avrage"),
        ("if service is good", "if servce is good", 33, "servce"),
        ("term: average Triangle", "term: cheap Triangle", 24, "duplicate"),
        ("InputVariable: food", "InputVariable: service", 9, "duplicate"),
        ("range: 0.000 30.000", "range: 0.000 3.000", 24, "outside"),
        ("Triangle 10.000 15.000 20.000", "Triangle 10.000 25.000 20.000", 24, "left <= top <= right"),
        ("Gaussian 5.000 1.500", "Gaussian 5.000 oops", 7, "oops"),
    ],
)
def test_parse_errors_carry_line_and_column(old: str, new: str, line: int, needle: str) -> None:
    text = TIPPER.replace(old, new)
    assert text != TIPPER
    with pytest.raises(ParseError, match=needle) as info:
        FuzzyEngine.from_fll(text)
    assert info.value.line == line
    assert info.value.column >= 1
    assert isinstance(info.value, ValueError)


def test_lock_previous_and_reset() -> None:
    text = TIPPER.replace("lock-previous: false", "lock-previous: true").replace(
        "term: rancid Trapezoid 0.000 0.000 1.000 3.000", "term: rancid Trapezoid 0.000 0.000 1.000 2.000"
    )
    text = text.replace("Gaussian 0.000 1.500", "Triangle 0 0 1").replace("Gaussian 5.000 1.500", "Triangle 4 5 6").replace(
        "Gaussian 10.000 1.500", "Triangle 9 10 10"
    )
    e = FuzzyEngine.from_fll(text)
    first = e.evaluate({"service": 5.0, "food": 5.0})["tip"]
    assert math.isfinite(first)
    # no rule fires at (3, 5): the previous value is kept
    assert e.evaluate({"service": 3.0, "food": 5.0})["tip"] == first
    e.reset()
    assert math.isnan(e.evaluate({"service": 3.0, "food": 5.0})["tip"])
    cov = e.coverage(11)
    assert cov["covered_fraction"] < 1.0 and cov["uncovered"]
    assert "no rule fires" in cov["report"]


def test_fll_and_fis_round_trip() -> None:
    for e in [FuzzyEngine.from_fll(TIPPER), FuzzyEngine.paper_servo_controller()]:
        fll = e.to_fll()
        assert FuzzyEngine.from_fll(fll).to_fll() == fll
        fis = e.to_fis()
        back = FuzzyEngine.from_fis(fis)
        assert back.to_fis() == fis
        xs = np.random.default_rng(7).uniform(0, 10, size=(50, 2))
        np.testing.assert_array_equal(back.evaluate_many(xs), e.evaluate_many(xs))
    with pytest.raises(ParseError) as info:
        FuzzyEngine.from_fis(FuzzyEngine.from_fll(TIPPER).to_fis().replace("'trimf'", "'nomf'"))
    assert info.value.line > 1


# scikit-fuzzy 0.5 calls np.fmax with three positional arguments, deprecated in numpy 2
@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_scikit_fuzzy_agrees_on_mamdani_centroid() -> None:
    """Mamdani systems built in both libraries, min/max, centroid: skfuzzy samples the output
    universe on a grid and takes the trapezoid-rule centroid; we build our output range and
    resolution so the sample points coincide and compare to the tolerance that leaves."""
    ctrl = pytest.importorskip("skfuzzy.control")
    skfuzzy = pytest.importorskip("skfuzzy")
    # tipper with triangles: universe 0..10 step 0.1, tip 0..30 step 0.1 (301 points)
    service = ctrl.Antecedent(np.arange(0, 10.01, 0.1), "service")
    food = ctrl.Antecedent(np.arange(0, 10.01, 0.1), "food")
    tip = ctrl.Consequent(np.arange(0, 30.01, 0.1), "tip")
    service["poor"] = skfuzzy.trimf(service.universe, [0, 0, 5])
    service["good"] = skfuzzy.trimf(service.universe, [0, 5, 10])
    service["excellent"] = skfuzzy.trimf(service.universe, [5, 10, 10])
    food["rancid"] = skfuzzy.trimf(food.universe, [0, 0, 5])
    food["delicious"] = skfuzzy.trimf(food.universe, [5, 10, 10])
    tip["cheap"] = skfuzzy.trimf(tip.universe, [0, 5, 10])
    tip["average"] = skfuzzy.trimf(tip.universe, [10, 15, 20])
    tip["generous"] = skfuzzy.trimf(tip.universe, [20, 25, 30])
    rules = [
        ctrl.Rule(service["poor"] | food["rancid"], tip["cheap"]),
        ctrl.Rule(service["good"], tip["average"]),
        ctrl.Rule(service["excellent"] & food["delicious"], tip["generous"]),
    ]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    ours = FuzzyEngine.from_fll(
        """Engine: tipper
InputVariable: service
  range: 0 10
  term: poor Triangle 0 0 5
  term: good Triangle 0 5 10
  term: excellent Triangle 5 10 10
InputVariable: food
  range: 0 10
  term: rancid Triangle 0 0 5
  term: delicious Triangle 5 10 10
OutputVariable: tip
  range: -0.05 30.05
  aggregation: Maximum
  defuzzifier: Centroid 301
  term: cheap Triangle 0 5 10
  term: average Triangle 10 15 20
  term: generous Triangle 20 25 30
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if service is poor or food is rancid then tip is cheap
  rule: if service is good then tip is average
  rule: if service is excellent and food is delicious then tip is generous
"""
    )
    worst = 0.0
    for s in np.linspace(0.5, 9.5, 7):
        for f in np.linspace(0.5, 9.5, 7):
            sim.input["service"] = s
            sim.input["food"] = f
            sim.compute()
            expected = sim.output["tip"]
            got = ours.evaluate({"service": s, "food": f})["tip"]
            worst = max(worst, abs(got - expected))
    # midpoint (ours, at the same 301 x) vs trapezoid (skfuzzy) sums differ only by the two
    # half-weighted end samples, which are 0 here except where a term reaches the range ends
    # measured: 7e-14 (both reduce to the same sums on these piecewise-linear sets)
    assert worst < 1e-6, worst


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_scikit_fuzzy_agrees_with_smooth_terms() -> None:
    """Gaussian inputs, Gaussian and trapezoid outputs, product `and`: skfuzzy interpolates
    input memberships on its universe grid (step 0.001 here) and integrates the piecewise-linear
    output with the trapezoid rule, which half-weights the end samples; ``small`` is 0.41 at
    y = 0, so the two centroids differ by O(h) with h = 0.01 the output step: measured 0.0027,
    asserted below h."""
    ctrl = pytest.importorskip("skfuzzy.control")
    skfuzzy = pytest.importorskip("skfuzzy")
    a = ctrl.Antecedent(np.linspace(-1, 1, 2001), "a")
    b = ctrl.Antecedent(np.linspace(-1, 1, 2001), "b")
    y = ctrl.Consequent(np.linspace(0, 10, 1001), "y")
    a["lo"] = skfuzzy.gaussmf(a.universe, -1, 0.5)
    a["hi"] = skfuzzy.gaussmf(a.universe, 1, 0.5)
    b["lo"] = skfuzzy.gaussmf(b.universe, -1, 0.7)
    b["hi"] = skfuzzy.gaussmf(b.universe, 1, 0.7)
    y["small"] = skfuzzy.gaussmf(y.universe, 2, 1.5)
    y["big"] = skfuzzy.trapmf(y.universe, [5, 7, 9, 10])
    rules = [
        ctrl.Rule(a["lo"] & b["lo"], y["small"]),
        ctrl.Rule(a["hi"] | b["hi"], y["big"]),
    ]
    system = ctrl.ControlSystem(rules)
    sim = ctrl.ControlSystemSimulation(system)
    ours = FuzzyEngine.from_fll(
        """Engine: smooth
InputVariable: a
  range: -1 1
  term: lo Gaussian -1 0.5
  term: hi Gaussian 1 0.5
InputVariable: b
  range: -1 1
  term: lo Gaussian -1 0.7
  term: hi Gaussian 1 0.7
OutputVariable: y
  range: -0.005 10.005
  aggregation: Maximum
  defuzzifier: Centroid 1001
  term: small Gaussian 2 1.5
  term: big Trapezoid 5 7 9 10
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if a is lo and b is lo then y is small
  rule: if a is hi or b is hi then y is big
"""
    )
    worst = 0.0
    for av in np.linspace(-0.9, 0.9, 5):
        for bv in np.linspace(-0.9, 0.9, 5):
            sim.input["a"] = av
            sim.input["b"] = bv
            sim.compute()
            got = ours.evaluate({"a": av, "b": bv})["y"]
            worst = max(worst, abs(got - sim.output["y"]))
    assert worst < 0.01, worst
