"""Side by side, in one run: pysoftvision.FuzzyEngine vs pyfuzzylite and scikit-fuzzy.

Same systems, same inputs (seeded):

* ``paper_7x4_coa``      the paper's 7x4 servo controller, centre-of-average (weighted average of
                         singletons); scikit-fuzzy has no weighted average, so it sits this one out
* ``paper_7x4_centroid`` the same BIOFAM with triangle output sets, Mamdani, centroid, 100 samples
* ``mamdani_5x5x5``      three inputs x five triangles, 125 rules, Mamdani, centroid, 100 samples

For each: pysoftvision single calls (``evaluate(dict)``) and batch (``evaluate_many``, all cores),
pyfuzzylite single calls, scikit-fuzzy single calls (``ControlSystemSimulation.compute``), as
evaluations per second of wall time, plus single-call rates per second of this thread's CPU
time (``time.thread_time``), which a busy machine distorts less. Outputs are cross-checked: the
largest difference to pyfuzzylite is printed (it should be ~1e-15), and to scikit-fuzzy (which
interpolates input memberships on its universe grid and integrates with the trapezoid rule).

    python benches/compare_fuzzy.py [--quick]
"""

from __future__ import annotations

import argparse
import platform
import time
import warnings

import numpy as np

import fuzzylite as fl
import pysoftvision as ps

warnings.filterwarnings("ignore", category=DeprecationWarning)  # skfuzzy + numpy 2
import skfuzzy  # noqa: E402
from skfuzzy import control as ctrl  # noqa: E402

LABELS7 = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"]
STEP = 160 / 3
TABLE2 = [
    ["NS", "NL", "NL", "NL"],
    ["NS", "NS", "NS", "NL"],
    ["NS", "NS", "NL", "NL"],
    ["ZE", "ZE", "ZE", "ZE"],
    ["PS", "PS", "PL", "PL"],
    ["PS", "PS", "PS", "PL"],
    ["PS", "PL", "PL", "PL"],
]


def paper_centroid() -> ps.FuzzyEngine:
    error = ("Error", -160.0, 160.0, {l: ("Triangle", -160 + (k - 1) * STEP, -160 + k * STEP, -160 + (k + 1) * STEP) for k, l in enumerate(LABELS7)})
    velocity = ("Velocity", 0.0, 30.0, {l: ("Triangle", 10.0 * k - 10, 10.0 * k, 10.0 * k + 10) for k, l in enumerate(["ZE", "SM", "ME", "LA"])})
    w = 80 / 6
    correction = ("Correction", -40.0, 40.0, {l: ("Triangle", -40 + (k - 1) * w, -40 + k * w, -40 + (k + 1) * w) for k, l in enumerate(LABELS7)})
    return ps.FuzzyEngine.biofam(error, velocity, correction, TABLE2, name="paper_centroid", resolution=100)


def mamdani_5x5x5() -> ps.FuzzyEngine:
    labels = ["NL", "NS", "ZE", "PS", "PL"]
    tri = "\n".join(f"  term: {l} Triangle {-1 + k * 0.5 - 0.5} {-1 + k * 0.5} {-1 + k * 0.5 + 0.5}" for k, l in enumerate(labels))
    text = "Engine: mamdani_5x5x5\n"
    for v in "abc":
        text += f"InputVariable: {v}\n  range: -1 1\n{tri}\n"
    text += f"OutputVariable: y\n  range: -1 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n{tri}\n"
    text += "RuleBlock: rules\n  conjunction: Minimum\n  disjunction: Maximum\n  implication: Minimum\n  activation: General\n"
    for i, a in enumerate(labels):
        for j, b in enumerate(labels):
            for k, c in enumerate(labels):
                y = labels[min(4, round((i + j + k) / 3 + 1e-9))]
                text += f"  rule: if a is {a} and b is {b} and c is {c} then y is {y}\n"
    return ps.FuzzyEngine.from_fll(text)


def to_skfuzzy(fll: str):
    """A scikit-fuzzy simulation of a triangle-only, min/max Mamdani engine (read via pyfuzzylite)."""
    e = fl.FllImporter().from_string(fll)
    variables = {}
    for v in e.input_variables:
        a = ctrl.Antecedent(np.linspace(v.minimum, v.maximum, 641), v.name)
        for t in v.terms:
            a[t.name] = skfuzzy.trimf(a.universe, [t.left, t.top, t.right])
        variables[v.name] = a
    for v in e.output_variables:
        # 100 samples at fuzzylite's midpoints, so the output grids coincide
        dx = (v.maximum - v.minimum) / 100
        c = ctrl.Consequent(v.minimum + (np.arange(100) + 0.5) * dx, v.name)
        for t in v.terms:
            c[t.name] = skfuzzy.trimf(c.universe, [t.left, t.top, t.right])
        variables[v.name] = c

    def expr(node):
        if isinstance(node, fl.Proposition):
            return variables[node.variable.name][node.term.name]
        left, right = expr(node.left), expr(node.right)
        return left & right if node.name == "and" else left | right

    rules = []
    for rule in e.rule_blocks[0].rules:
        (concl,) = rule.consequent.conclusions
        rules.append(ctrl.Rule(expr(rule.antecedent.expression), variables[concl.variable.name][concl.term.name]))
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))


def rate(fn, n: int) -> tuple[float, float]:
    """(calls per wall second, calls per CPU second of this thread)."""
    t0, c0 = time.perf_counter(), time.thread_time()
    for i in range(n):
        fn(i)
    t1, c1 = time.perf_counter(), time.thread_time()
    return n / (t1 - t0), n / max(c1 - c0, 1e-9)


def bench(name: str, ours: ps.FuzzyEngine, xs: np.ndarray, with_skfuzzy: bool, quick: bool) -> list[str]:
    names = ours.input_names
    out_name = ours.output_names[0]
    dicts = [dict(zip(names, map(float, row))) for row in xs]
    n = len(xs)
    # pysoftvision
    ours.reset()
    ps_single = rate(lambda i: ours.evaluate(dicts[i % n]), 20_000 if quick else 200_000)
    big = np.tile(xs, (max(1, (2_000_000 if quick else 10_000_000) // n), 1))
    ours.evaluate_many(big[:1000])
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        ours.evaluate_many(big)
        best = max(best, len(big) / (time.perf_counter() - t0))
    ours_values = ours.evaluate_many(xs)[:, 0]
    # pyfuzzylite
    ref = fl.FllImporter().from_string(ours.to_fll())
    inputs = ref.input_variables
    out = ref.output_variable(out_name)
    ref_values = np.empty(n)

    def fl_eval(i: int) -> None:
        row = xs[i % n]
        for v, x in zip(inputs, row):
            v.value = float(x)
        ref.process()
        # pyfuzzylite 8 holds values as numpy arrays (one element here); 7 as floats
        ref_values[i % n] = float(np.asarray(out.value).reshape(-1)[0])

    fl_rate = rate(fl_eval, min(n, 100 if quick else 400))
    m = min(n, 100 if quick else 400)
    fl_diff = float(np.nanmax(np.abs(ref_values[:m] - ours_values[:m])))
    # pyfuzzylite 8 also evaluates whole arrays in one process() (numpy); its batch rate is the
    # fairer peer for evaluate_many. State carries from call to call, as in the single calls.
    fl_batch = None
    if int(fl.__version__.split(".")[0]) >= 8:
        for v, col in zip(inputs, xs.T):
            v.value = np.asarray(col, dtype=float)
        t0 = time.perf_counter()
        ref.process()
        fl_batch = n / (time.perf_counter() - t0)
    rows = [
        f"| {name} | pysoftvision single | {ps_single[0]:,.0f} | {ps_single[1]:,.0f} | 1 |",
        f"| {name} | pysoftvision batch ({platform.machine()}, all cores) | {best:,.0f} | – | {best / ps_single[0]:.1f}× single |",
        f"| {name} | pyfuzzylite {fl.__version__} single | {fl_rate[0]:,.1f} | {fl_rate[1]:,.1f} | ours {ps_single[0] / fl_rate[0]:,.0f}× single, {best / fl_rate[0]:,.0f}× batch; max diff {fl_diff:.1e} |",
    ]
    if fl_batch is not None:
        rows.append(
            f"| {name} | pyfuzzylite {fl.__version__} batch (arrays, one process) | {fl_batch:,.0f} | – | ours {best / fl_batch:,.0f}× batch |"
        )
    if with_skfuzzy:
        sim = to_skfuzzy(ours.to_fll())
        k = min(n, 10 if quick else 40)
        sk_values = np.empty(k)

        def sk_eval(i: int) -> None:
            for v, x in zip(names, xs[i]):
                sim.input[v] = float(x)
            sim.compute()
            sk_values[i] = sim.output[out_name]

        sk_rate = rate(sk_eval, k)
        sk_diff = float(np.max(np.abs(sk_values - ours_values[:k])))
        rows.append(
            f"| {name} | scikit-fuzzy 0.5 single | {sk_rate[0]:,.1f} | {sk_rate[1]:,.1f} | ours {ps_single[0] / sk_rate[0]:,.0f}× single, {best / sk_rate[0]:,.0f}× batch; max diff {sk_diff:.1e} |"
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer calls (a smoke run)")
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    paper_x = np.column_stack([rng.uniform(-160, 160, 4096), rng.uniform(0, 30, 4096)])
    cube_x = rng.uniform(-1, 1, size=(4096, 3))
    print("| system | implementation | evaluations/s (wall) | evaluations/s (thread CPU) | ratio |")
    print("|---|---|---:|---:|---|")
    for line in bench("paper_7x4_coa", ps.FuzzyEngine.paper_servo_controller(), paper_x, False, args.quick):
        print(line)
    for line in bench("paper_7x4_centroid_100", paper_centroid(), paper_x, True, args.quick):
        print(line)
    for line in bench("mamdani_5x5x5_centroid_100", mamdani_5x5x5(), cube_x, True, args.quick):
        print(line)


if __name__ == "__main__":
    main()
