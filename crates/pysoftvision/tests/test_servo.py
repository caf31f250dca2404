"""pysoftvision.servo: the simulated visual servo, its plant against python-control, GA tuning and
Table 3."""

import json
import pathlib
import subprocess
import shutil

import numpy as np
import pytest

import pysoftvision
from pysoftvision import servo


def test_the_plant_matches_python_control_zoh_discretisation():
    control = pytest.importorskip("control")
    s = servo.Scenario(plant_time_constant_s=0.2, plant_inertia=1.7)
    t_const, a, dt = s.plant_time_constant_s, s.plant_inertia, 1.0 / s.loop_rate_hz
    # eq. 24 with the camera's angle as output: x = (angle, speed), speed' = (u - a speed) / T
    plant = control.ss([[0.0, 1.0], [0.0, -a / t_const]], [[0.0], [1.0 / t_const]], [[1.0, 0.0]], [[0.0]])
    discrete = control.c2d(plant, dt, method="zoh")
    rng = np.random.default_rng(0)
    u = rng.uniform(-20.0, 20.0, 40)  # inside the pan speed limit; stays inside ±100°
    ours = servo.plant_response(u, s)
    # forced_response reports the state before each input: append a sample to see the last one
    _, theirs = control.forced_response(discrete, T=np.arange(41) * dt, U=np.append(u, 0.0))
    np.testing.assert_allclose(ours, np.asarray(theirs).ravel(), rtol=1e-9, atol=1e-9)
    # a transport delay of d periods shifts the response by d samples
    delayed = servo.plant_response(np.append(u, [0.0, 0.0]), servo.Scenario(**{**s.to_dict(), "delay_periods": 2}))
    np.testing.assert_allclose(delayed[2:], ours, atol=1e-12)
    assert list(delayed[:3]) == [0.0, 0.0, 0.0]


def test_speed_and_range_limits_come_from_the_evi_d30():
    angles = servo.plant_response([1000.0] * 20, servo.Scenario(), axis="tilt")
    assert max(angles) == pytest.approx(25.0)  # tilt end stop
    step = servo.plant_response([1000.0] * 200, servo.Scenario(plant_time_constant_s=1e-6))
    # pan at most 80 °/s, so at most 20° per 0.25 s period; end stop at 100°
    assert np.max(np.diff(step)) <= 20.0 + 1e-9
    assert step[-1] == pytest.approx(100.0)


def test_simulate_returns_numpy_arrays():
    r = servo.simulate(servo.FuzzyController.paper(), "step")
    n = int(round(servo.Scenario().duration_s * servo.Scenario().loop_rate_hz)) + 1
    assert r.time.shape == (n,) and r.error.shape == (n, 2) and r.command.shape == (n, 2)
    assert r.error.dtype == np.float64
    # the step's first image shows the step itself; the fuzzy controller then recenters it
    assert r.error[0] == pytest.approx([16.0, 12.0])
    assert np.hypot(*r.error[-1]) < 1.0
    m = r.metrics()
    assert set(m) >= {"max_error_px", "settling_time_s", "steady_state_error_px", "q"}
    assert r.lost_at is None and r.motion == "step"


def test_case_one_lags_a_ramp_by_v_dt_over_k():
    s = servo.Scenario()
    r = servo.simulate(servo.Proportional(0.15), servo.Motion.RAMP, s)
    v = np.hypot(*s.ramp_px_per_s)
    assert r.metrics()["steady_state_error_px"] == pytest.approx(v / s.loop_rate_hz / 0.15, rel=0.03)


def test_fuzzy_controller_rules_gains_and_fll():
    table2 = [
        ["NS", "NL", "NL", "NL"],
        ["NS", "NS", "NS", "NL"],
        ["NS", "NS", "NL", "NL"],
        ["ZE", "ZE", "ZE", "ZE"],
        ["PS", "PS", "PL", "PL"],
        ["PS", "PS", "PS", "PL"],
        ["PS", "PL", "PL", "PL"],
    ]
    c = servo.FuzzyController.paper()
    assert c.rules == table2 and c.gains == (1.0, 1.0, 1.0)
    tuned = servo.FuzzyController(rules=table2, gains=(1.5, 0.5, 1.25))
    back = servo.FuzzyController.from_fll(tuned.to_fll())
    for motion in servo.Motion:
        a = servo.simulate(tuned, motion).error
        b = servo.simulate(back, motion).error
        np.testing.assert_allclose(a, b, atol=1e-9)


@pytest.mark.parametrize(
    "make",
    [
        lambda: servo.FuzzyController(rules=[["ZE"] * 4] * 6),
        lambda: servo.FuzzyController(rules=[["ZE"] * 3] * 7),
        lambda: servo.FuzzyController(rules=[["ZE"] * 4] * 6 + [["ZE", "ZE", "XX", "ZE"]]),
        lambda: servo.FuzzyController(gains=(1.0, float("nan"), 1.0)),
        lambda: servo.FuzzyController(gains=(-1.0, 1.0, 1.0)),
        lambda: servo.Proportional(-0.1),
        lambda: servo.Pid(0.1, float("inf")),
        lambda: servo.Scenario(plant_time_constant_s=0.0),
        lambda: servo.Scenario(loop_rate_hz=-4.0),
        lambda: servo.Scenario(duration_s=0.0),
        lambda: servo.Scenario(no_such_field=1),
        lambda: servo.simulate(servo.Proportional(), "jump"),
        lambda: servo.tune("fast", generations=2),
        lambda: servo.tune("gains", generations=0),
        lambda: servo.FuzzyController.from_fll("Engine: x\n"),
        lambda: servo.FuzzyController.from_fll("not fll"),
    ],
)
def test_bad_input_raises_value_error(make):
    with pytest.raises(ValueError):
        make()


def test_simulate_rejects_a_non_controller():
    with pytest.raises(TypeError):
        servo.simulate(object(), "step")


def test_tune_is_seeded_and_improves_on_the_hand_tuned_controller():
    a = servo.tune(case="gains", generations=10, seed=4, population=20)
    b = servo.tune(case="gains", generations=10, seed=4, population=20)
    assert a.controller.gains == b.controller.gains and a.q == b.q
    assert a.q < a.initial_q
    assert len(a.best_q_per_generation) == 10
    assert all(x >= y for x, y in zip(a.best_q_per_generation, a.best_q_per_generation[1:]))
    r = servo.tune(case="rules", generations=4, population=12)
    assert len(r.controller.rules) == 7 and r.q <= r.initial_q
    both = servo.tune(case="both", generations=4, population=12)
    assert both.fitness == "q_and_max_error" and a.fitness == "q" and a.figure == a.q
    assert all(x >= y for x, y in zip(both.best_q_per_generation, both.best_q_per_generation[1:]))
    # the rule base of "both" is odd-symmetric: PL mirrors NL, PM NM, PS NS; ZE concludes ZE
    mirror = {"NL": "PL", "NM": "PM", "NS": "PS", "ZE": "ZE", "PS": "NS", "PM": "NM", "PL": "NL"}
    rules = both.controller.rules
    assert rules[3] == ["ZE"] * 4
    assert all([mirror[c] for c in rules[i]] == rules[6 - i] for i in range(3))


def test_table3_reproduces_the_qualitative_result_and_matches_the_cli():
    t = servo.table3(seed=0)
    cols = ["step_max_error_px", "step_settling_time_s", "ramp_max_error_px", "ramp_steady_state_error_px"]
    for col in cols:
        assert t["fuzzy"][col] < t["proportional"][col], col
    assert t["ga_rules"]["step_max_error_px"] < t["fuzzy"]["step_max_error_px"]
    assert t["ga_gains"]["step_max_error_px"] < t["fuzzy"]["step_max_error_px"]
    assert t["ga_gains"]["ramp_steady_state_error_px"] < 0.05
    assert t["paper"]["fuzzy"]["step_max_error_px"] == 12.0
    assert "pid" in t and "ga_both" in t and "generalisation" in t
    assert t["ga_both"]["step_max_error_px"] < t["ga_gains"]["step_max_error_px"]
    assert t["checks"]["ga_both_never_worse_than_ga_gains"]


def test_table3_has_the_predictive_row_and_it_beats_case_iv_on_all_four():
    t = servo.table3(seed=0)
    cols = ["step_max_error_px", "step_settling_time_s", "ramp_max_error_px", "ramp_steady_state_error_px"]
    for col in cols:
        assert t["ga_predictive"][col] < t["ga_gains"][col], col
    assert t["checks"]["ga_predictive_beats_ga_gains_on_every_metric"]
    assert set(t["checks"]["ga_predictive_vs_ga_gains"].values()) == {"better"}
    ff = t["training"]["ga_predictive"]["feedforward"]
    assert ff["plant_compensation"] > 0 and ff["velocity_lead"] >= 0
    # the camera-model row is evaluated where its model is wrong too
    assert "step_slow_camera" in t["generalisation"]["ga_predictive"]
    assert "ramp_noisy" in t["generalisation"]["ga_gains"]
    # the rows without a feed-forward keep their figures and keys
    assert "feedforward" not in t["training"]["ga_gains"]


def test_predictive_tuning_saves_its_feedforward_to_fll_and_pickle():
    import pickle

    tuned = servo.tune(case="predictive", generations=4, population=12, seed=2)
    c = tuned.controller
    assert tuned.fitness == "q_max_and_settling"
    kappa, lead, smoothing, integral = c.feedforward
    assert kappa >= 0 and lead >= 0 and (kappa, lead) != (0.0, 0.0)
    assert (smoothing, integral) == (0.0, 0.0)  # only the noise stage tunes those
    text = c.to_fll()
    assert "# geno-fuzzy feedforward:" in text
    back = servo.FuzzyController.from_fll(text)
    assert back.feedforward == c.feedforward
    for motion in ("step", "ramp", "sine", "random"):
        np.testing.assert_allclose(servo.simulate(back, motion).error, servo.simulate(c, motion).error, atol=1e-6)
    unpickled = pickle.loads(pickle.dumps(c))
    assert unpickled.feedforward == c.feedforward
    _same_run(servo.simulate(unpickled, "ramp"), servo.simulate(c, "ramp"))
    assert repr(unpickled) == repr(c) and "feedforward=" in repr(c)
    assert servo.FuzzyController.paper().feedforward == (0.0, 0.0, 0.0, 0.0)
    assert "feedforward" not in repr(servo.FuzzyController.paper())


def _softvision_binary():
    """This checkout's newest built CLI (else one on PATH): the one built from the same source."""
    root = pathlib.Path(__file__).resolve().parents[3]
    built = [root / "target" / p / "softvision" for p in ("release", "debug")]
    built = [b for b in built if b.is_file()]
    if built:
        return str(max(built, key=lambda b: b.stat().st_mtime))
    return shutil.which("softvision")


def test_table3_is_the_dict_the_cli_prints(tmp_path):
    exe = _softvision_binary()
    if exe is None:
        pytest.skip("no softvision binary built (cargo build -p softvision)")
    out = subprocess.run([exe, "servo", "table", "--json", "--out", str(tmp_path)], capture_output=True, check=True)
    cli = json.loads(out.stdout)
    # the whole report: rows, paper figures, generalisation, training, checks, notes, scenario
    assert cli == servo.table3(seed=0)
    assert json.loads((tmp_path / "table3.json").read_text()) == cli


def test_servo_is_in_the_package():
    assert pysoftvision.servo is servo
    assert "servo" in pysoftvision.__all__


def _same_run(a, b):
    for name in ("time", "error", "measured_error", "command", "camera", "target"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.motion == b.motion and a.lost_at == b.lost_at and a.metrics() == b.metrics()


def test_controllers_runs_and_tuned_results_pickle_and_deep_copy():
    import copy
    import pickle

    tuned = servo.tune(case="both", generations=3, population=8, seed=1)
    controllers = [
        servo.Proportional(0.2),
        servo.Pid(kp=0.1, ki=0.01, kd=0.02, kff=0.5),
        servo.FuzzyController(gains=(0.8, 1.3, 1.1)),
        tuned.controller,
    ]
    for c in controllers:
        for back in (pickle.loads(pickle.dumps(c)), copy.deepcopy(c)):
            assert type(back) is type(c) and repr(back) == repr(c)
            # the same controller: the same closed-loop run, bit for bit, on a motion with noise
            _same_run(servo.simulate(back, "random"), servo.simulate(c, "random"))
    fuzzy = controllers[2]
    back = pickle.loads(pickle.dumps(fuzzy))
    assert back.gains == fuzzy.gains and back.rules == fuzzy.rules
    run = servo.simulate(fuzzy, "sine")
    _same_run(pickle.loads(pickle.dumps(run)), run)
    back = pickle.loads(pickle.dumps(tuned))
    assert (back.q, back.initial_q, back.fitness, back.figure, back.evaluations) == (
        tuned.q,
        tuned.initial_q,
        tuned.fitness,
        tuned.figure,
        tuned.evaluations,
    )
    assert back.best_q_per_generation == tuned.best_q_per_generation
    assert back.controller.to_fll() == tuned.controller.to_fll()


def test_a_corrupt_pickle_is_a_clear_error():
    with pytest.raises(ValueError):
        servo.FuzzyController._from_pickle("Engine: x\nnot fll at all ::", (1.0, 1.0, 1.0))
    with pytest.raises(ValueError):
        servo.FuzzyController._from_pickle(servo.FuzzyController().to_fll(), (float("nan"), 1.0, 1.0))
    with pytest.raises(ValueError, match="pickled Response"):
        servo.Response._from_pickle("{", "{}")


def test_predictive_tuning_under_training_noise_smooths_and_round_trips():
    plain = servo.tune(case="predictive", generations=3, population=10, seed=1)
    robust = servo.tune(case="predictive", generations=3, population=10, seed=1,
                        training_noise_px=0.5)
    assert robust.controller.feedforward != plain.controller.feedforward
    back = servo.FuzzyController.from_fll(robust.controller.to_fll())
    assert back.feedforward == robust.controller.feedforward
    with pytest.raises(ValueError, match="training_noise_px"):
        servo.tune(case="predictive", generations=2, population=6, training_noise_px=-1.0)
