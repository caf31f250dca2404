//! The paper's Table 3, reproduced in the documented scenario, with the beyond-paper rows and the
//! generalisation check. The CLI (`softvision servo table`) and Python (`servo.table3`) only
//! format what [`table3`] returns.

use crate::controller::{
    Controller, Feedforward, FuzzyController, Gains, Pid, Proportional, RuleTable,
};
use crate::scenario::{Motion, Scenario};
use crate::simulate::{metrics, simulate, Metrics, Response};
use crate::tune::{
    tune_both, tune_gains, tune_pid, tune_predictive, tune_rules, Fitness, TuneConfig, Tuned,
};
use crate::Error;
use serde::Serialize;
use std::collections::BTreeMap;

/// One row of Table 3 (the four published columns) plus q on each input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Row {
    /// Step input: maximum error after the first period, pixels.
    pub step_max_error_px: f64,
    /// Step input: settling time into the band, s (`null`: never settles).
    pub step_settling_time_s: Option<f64>,
    /// Ramp input: maximum error after the first period, pixels.
    pub ramp_max_error_px: f64,
    /// Ramp input: steady-state static error, pixels.
    pub ramp_steady_state_error_px: f64,
    /// q (eq. 23) of the step run, pixels.
    pub step_q: f64,
    /// q (eq. 23) of the ramp run, pixels.
    pub ramp_q: f64,
}

impl Row {
    fn new(step: &Metrics, ramp: &Metrics) -> Self {
        Self {
            step_max_error_px: step.max_error_px,
            step_settling_time_s: step.settling_time_s,
            ramp_max_error_px: ramp.max_error_px,
            ramp_steady_state_error_px: ramp.steady_state_error_px,
            step_q: step.q,
            ramp_q: ramp.q,
        }
    }
}

/// The paper's published row (Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperRow {
    /// Step maximum error, pixels.
    pub step_max_error_px: f64,
    /// Step settling time, s.
    pub step_settling_time_s: f64,
    /// Ramp maximum error, pixels.
    pub ramp_max_error_px: f64,
    /// Ramp steady-state error, pixels.
    pub ramp_steady_state_error_px: f64,
}

/// Table 3 as printed in the paper: (key, row) for Cases I–IV.
pub const PAPER_TABLE_3: [(&str, PaperRow); 4] = [
    (
        "proportional",
        PaperRow {
            step_max_error_px: 16.40,
            step_settling_time_s: 5.25,
            ramp_max_error_px: 11.12,
            ramp_steady_state_error_px: 11.12,
        },
    ),
    (
        "fuzzy",
        PaperRow {
            step_max_error_px: 12.00,
            step_settling_time_s: 1.50,
            ramp_max_error_px: 0.18,
            ramp_steady_state_error_px: 0.17,
        },
    ),
    (
        "ga_rules",
        PaperRow {
            step_max_error_px: 4.48,
            step_settling_time_s: 2.00,
            ramp_max_error_px: 0.22,
            ramp_steady_state_error_px: 0.01,
        },
    ),
    (
        "ga_gains",
        PaperRow {
            step_max_error_px: 3.31,
            step_settling_time_s: 1.50,
            ramp_max_error_px: 0.16,
            ramp_steady_state_error_px: 0.00,
        },
    ),
];

/// How one controller fares on one motion of the generalisation check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Generalisation {
    /// q (eq. 23), pixels.
    pub q: f64,
    /// Maximum error after the first period, pixels.
    pub max_error_px: f64,
    /// RMS error, pixels.
    pub rms_error_px: f64,
    /// Whether the controller was tuned on this motion.
    pub trained: bool,
}

/// What a GA run produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Training {
    /// q over the training motions of the best controller, pixels.
    pub q: f64,
    /// q of the starting point (the hand-tuned controller; Case I for the PID).
    pub initial_q: f64,
    /// What the GA minimised (`q`, or `q_and_max_error` for `ga_both`).
    pub fitness: Fitness,
    /// The minimised figure of the best controller (= `q` for fitness `q`), pixels.
    pub figure: f64,
    /// Population size (the budget is population × generations).
    pub population: usize,
    /// Generations run.
    pub generations: usize,
    /// Fitness evaluations.
    pub evaluations: u64,
    /// The motions trained on.
    pub motions: Vec<Motion>,
    /// Best minimised figure per generation (q for fitness `q`).
    pub best_q_per_generation: Vec<f64>,
    /// The tuned BIOFAM, rows Error NL…PL (fuzzy cases).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rules: Option<Vec<Vec<String>>>,
    /// The tuned gains (fuzzy cases).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gains: Option<Gains>,
    /// The tuned PID gains (kp, ki, kd, kff).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pid: Option<[f64; 4]>,
    /// The tuned feed-forward (the predictive row).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedforward: Option<Feedforward>,
}

/// The qualitative claims of Table 3 (and of the beyond-paper row), checked in our numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Checks {
    /// Case II beats Case I on all four metrics.
    pub fuzzy_beats_proportional_on_every_metric: bool,
    /// Case III beats Case II on step maximum error.
    pub ga_rules_beats_fuzzy_on_step_max_error: bool,
    /// Case IV beats Case II on step maximum error.
    pub ga_gains_beats_fuzzy_on_step_max_error: bool,
    /// Case IV's ramp steady-state error is below 0.05 px.
    pub ga_gains_ramp_steady_state_error_near_zero: bool,
    /// The rules+gains row against Case IV, per metric: "better", "equal" (within 1e-3 px or
    /// the same sample) or "worse".
    pub ga_both_vs_ga_gains: BTreeMap<String, String>,
    /// The rules+gains row is "better" than Case IV on all four metrics (the issue's goal; in
    /// the default scenario three of them are ties the notes explain).
    pub ga_both_beats_ga_gains_on_every_metric: bool,
    /// The rules+gains row is nowhere "worse" than Case IV.
    pub ga_both_never_worse_than_ga_gains: bool,
    /// The predictive row against Case IV, per metric, as `ga_both_vs_ga_gains`.
    pub ga_predictive_vs_ga_gains: BTreeMap<String, String>,
    /// The predictive row is "better" than Case IV on all four metrics.
    pub ga_predictive_beats_ga_gains_on_every_metric: bool,
    /// The predictive row's q is at most Case IV's on the generalisation check's noisy step,
    /// noisy ramp and random walk (`step_noisy`, `ramp_noisy`, `random`; the noisy rows exist
    /// when the scenario itself is noise-free, otherwise only `random` is compared).
    pub ga_predictive_no_worse_than_ga_gains_under_noise: bool,
    /// Case III trained on the step alone is worse on the ramp than Case III trained on both
    /// (the paper: the rule set "degrades its performance when a different type of input
    /// signal is used").
    pub ga_rules_step_only_degrades_on_ramp: bool,
}

/// Everything `softvision servo table --json` prints. The Table 3 rows sit under their own keys
/// (`proportional`, `fuzzy`, `ga_rules`, `ga_gains`, then `ga_both`, `pid`,
/// `ga_rules_step_only`, `ga_predictive`).
#[derive(Debug, Clone, Serialize)]
pub struct Table3Report {
    /// Case I.
    pub proportional: Row,
    /// Case II.
    pub fuzzy: Row,
    /// Case III.
    pub ga_rules: Row,
    /// Case IV.
    pub ga_gains: Row,
    /// Beyond the paper: rules and gains tuned together.
    pub ga_both: Row,
    /// Beyond the paper: a PID with feed-forward, tuned with the same budget.
    pub pid: Row,
    /// Beyond the paper: Error sets, rules, gains and a camera-model feed-forward tuned together.
    pub ga_predictive: Row,
    /// Case III tuned on the step alone (the paper's remark on other inputs).
    pub ga_rules_step_only: Row,
    /// The paper's Table 3.
    pub paper: BTreeMap<String, PaperRow>,
    /// Every controller on every motion (trained or not), on the training motions mirrored (the
    /// training inputs all move toward +x, +y), on them with a camera twice as slow (T
    /// doubled: `step_slow_camera`, `ramp_slow_camera`) as the one tuned for, and, when the
    /// scenario has no measurement noise, on them with 0.5 px of it (`step_noisy`,
    /// `ramp_noisy`).
    pub generalisation: BTreeMap<String, BTreeMap<String, Generalisation>>,
    /// The GA runs.
    pub training: BTreeMap<String, Training>,
    /// The qualitative result.
    pub checks: Checks,
    /// Why our figures differ from the paper's.
    pub notes: Vec<String>,
    /// The scenario.
    pub scenario: Scenario,
    /// The GA budget (its seed included).
    pub tune_config: TuneConfig,
    /// The step and ramp runs of each row, for plots (not serialised).
    #[serde(skip)]
    pub runs: Vec<(String, Response, Response)>,
    /// The tuned fuzzy controllers (`ga_rules`, `ga_gains`, `ga_both`), to save as FLL.
    #[serde(skip)]
    pub tuned: Vec<(String, FuzzyController)>,
}

impl Table3Report {
    /// The report as JSON (the CLI's `--json`, Python's `table3()` dict).
    pub fn to_json(&self) -> String {
        // Only numbers, strings, bools, options and maps: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The rows in table order: (key, label, row).
    pub fn rows(&self) -> [(&'static str, &'static str, &Row); 8] {
        [
            ("proportional", "Case I: Proportional", &self.proportional),
            ("fuzzy", "Case II: Fuzzy", &self.fuzzy),
            (
                "ga_rules",
                "Case III: Geno-fuzzy, rule base",
                &self.ga_rules,
            ),
            ("ga_gains", "Case IV: Geno-fuzzy, data base", &self.ga_gains),
            ("ga_both", "Beyond: rules + gains", &self.ga_both),
            ("pid", "Beyond: GA-tuned PID + feed-forward", &self.pid),
            (
                "ga_rules_step_only",
                "Case III trained on step only",
                &self.ga_rules_step_only,
            ),
            (
                "ga_predictive",
                "Beyond: predictive, camera-model FF",
                &self.ga_predictive,
            ),
        ]
    }
}

/// Table 3 in the default scenario with the default GA budget (50 × 100) and GA seed `seed`.
///
/// # Errors
/// As [`table3_with`].
pub fn table3(seed: u64) -> Result<Table3Report, Error> {
    table3_with(
        &Scenario::default(),
        &TuneConfig {
            seed,
            ..TuneConfig::default()
        },
    )
}

fn evaluate<C: Controller + ?Sized>(
    c: &mut C,
    scenario: &Scenario,
) -> Result<(Row, Response, Response), Error> {
    let step = simulate(c, Motion::Step, scenario)?;
    let ramp = simulate(c, Motion::Ramp, scenario)?;
    let row = Row::new(&metrics(&step, scenario), &metrics(&ramp, scenario));
    Ok((row, step, ramp))
}

fn training<C>(t: &Tuned<C>, config: &TuneConfig, motions: &[Motion]) -> Training {
    Training {
        q: t.q,
        initial_q: t.initial_q,
        fitness: t.fitness,
        figure: t.figure,
        population: config.population,
        generations: t.history.len(),
        evaluations: t.evaluations,
        motions: motions.to_vec(),
        best_q_per_generation: t.best_q_per_generation.clone(),
        rules: None,
        gains: None,
        pid: None,
        feedforward: None,
    }
}

fn fuzzy_training(t: &Tuned<FuzzyController>, config: &TuneConfig, motions: &[Motion]) -> Training {
    let mut tr = training(t, config, motions);
    tr.rules = t.controller.rules().map(|r| {
        r.labels()
            .iter()
            .map(|row| row.iter().map(|s| s.to_string()).collect())
            .collect()
    });
    tr.gains = Some(t.controller.gains());
    let ff = t.controller.feedforward();
    tr.feedforward = (ff != Feedforward::NONE).then_some(ff);
    tr
}

/// Compares `a` with `b` (lower is better): "better", "equal" within `tol`, or "worse".
fn compare(a: f64, b: f64, tol: f64) -> String {
    if (a - b).abs() <= tol {
        "equal"
    } else if a < b {
        "better"
    } else {
        "worse"
    }
    .to_string()
}

/// `a` against `b` on Table 3's four columns: "better", "equal" (within 1e-3 px, or settling
/// within half a period) or "worse", per column key.
fn versus(a: &Row, b: &Row, period: f64) -> BTreeMap<String, String> {
    let settle = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
    let mut vs = BTreeMap::new();
    vs.insert(
        "step_max_error_px".into(),
        compare(a.step_max_error_px, b.step_max_error_px, 1e-3),
    );
    vs.insert(
        "step_settling_time_s".into(),
        compare(
            settle(a.step_settling_time_s),
            settle(b.step_settling_time_s),
            period / 2.0,
        ),
    );
    vs.insert(
        "ramp_max_error_px".into(),
        compare(a.ramp_max_error_px, b.ramp_max_error_px, 1e-3),
    );
    vs.insert(
        "ramp_steady_state_error_px".into(),
        compare(
            a.ramp_steady_state_error_px,
            b.ramp_steady_state_error_px,
            1e-3,
        ),
    );
    vs
}

/// Table 3 in `scenario`: Cases I and II as designed, Cases III and IV and the beyond-paper
/// rows tuned by the GA with `config` (Case III also on the step alone), then every controller
/// on every motion.
///
/// The rules+gains run starts from the hand-tuned controller and from Case III's and Case IV's
/// winners (known genomes in generation 0), so it is a refinement of both; the predictive run
/// ([`tune_predictive`]) starts from the same points, each with and without the camera model's
/// feed-forward.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn table3_with(scenario: &Scenario, config: &TuneConfig) -> Result<Table3Report, Error> {
    scenario.validate()?;
    let motions = config.motions.clone();
    let rules = tune_rules(scenario, config, |_| {})?;
    let gains = tune_gains(scenario, config, |_| {})?;
    let rules_table = rules
        .controller
        .rules()
        .copied()
        .unwrap_or(RuleTable::paper());
    let both_config = TuneConfig {
        starts: vec![
            (rules_table, gains.controller.gains()),
            (rules_table, Gains::UNIT),
            (RuleTable::paper(), gains.controller.gains()),
        ],
        ..config.clone()
    };
    let both = tune_both(scenario, &both_config, |_| {})?;
    let predictive = tune_predictive(scenario, &both_config, |_| {})?;
    let pid = tune_pid(scenario, config, |_| {})?;
    let step_only_config = TuneConfig {
        motions: vec![Motion::Step],
        ..config.clone()
    };
    let step_only = tune_rules(scenario, &step_only_config, |_| {})?;

    let mut controllers: Vec<(&str, Box<dyn Controller>)> = vec![
        ("proportional", Box::new(Proportional::paper())),
        ("fuzzy", Box::new(FuzzyController::paper(scenario)?)),
        ("ga_rules", Box::new(rules.controller.clone())),
        ("ga_gains", Box::new(gains.controller.clone())),
        ("ga_both", Box::new(both.controller.clone())),
        ("pid", Box::new(pid.controller.clone())),
        ("ga_rules_step_only", Box::new(step_only.controller.clone())),
        ("ga_predictive", Box::new(predictive.controller.clone())),
    ];
    let mut rows = BTreeMap::new();
    let mut runs = Vec::new();
    for (key, c) in &mut controllers {
        let (row, step, ramp) = evaluate(c.as_mut(), scenario)?;
        rows.insert(key.to_string(), row);
        runs.push((key.to_string(), step, ramp));
    }

    // Generalisation: every motion, and the training motions mirrored.
    let mirrored = Scenario {
        step_px: scenario.step_px.map(|x| -x),
        ramp_px_per_s: scenario.ramp_px_per_s.map(|x| -x),
        ..scenario.clone()
    };
    let mut cases: Vec<(String, &Scenario, Motion)> = Motion::ALL
        .iter()
        .map(|&m| (m.name().to_string(), scenario, m))
        .collect();
    cases.push(("step_mirrored".into(), &mirrored, Motion::Step));
    cases.push(("ramp_mirrored".into(), &mirrored, Motion::Ramp));
    // A camera twice as slow as the one every controller was tuned (and the predictive row's
    // model was built) for: what a wrong plant model costs.
    let slow = Scenario {
        plant_time_constant_s: 2.0 * scenario.plant_time_constant_s,
        ..scenario.clone()
    };
    cases.push(("step_slow_camera".into(), &slow, Motion::Step));
    cases.push(("ramp_slow_camera".into(), &slow, Motion::Ramp));
    // Measurement noise the training runs did not have (σ = 0.5 px per axis, the scenario's
    // seeded stream): what a steep, velocity-extrapolating loop pays for it.
    let noisy = Scenario {
        noise_px: 0.5,
        ..scenario.clone()
    };
    if scenario.noise_px == 0.0 {
        cases.push(("step_noisy".into(), &noisy, Motion::Step));
        cases.push(("ramp_noisy".into(), &noisy, Motion::Ramp));
    }
    let mut generalisation = BTreeMap::new();
    for (key, c) in &mut controllers {
        let mut per = BTreeMap::new();
        for (name, s, m) in &cases {
            let r = simulate(c.as_mut(), *m, s)?;
            let mt = metrics(&r, s);
            let trained_on = if *key == "ga_rules_step_only" {
                step_only_config.motions.as_slice()
            } else {
                motions.as_slice()
            };
            per.insert(
                name.clone(),
                Generalisation {
                    q: mt.q,
                    max_error_px: mt.max_error_px,
                    rms_error_px: mt.rms_error_px,
                    trained: std::ptr::eq(*s, scenario)
                        && trained_on.contains(m)
                        && !matches!(*key, "proportional" | "fuzzy"),
                },
            );
        }
        generalisation.insert(key.to_string(), per);
    }

    let row = |k: &str| rows[k];
    let (p, f, r, g, b) = (
        row("proportional"),
        row("fuzzy"),
        row("ga_rules"),
        row("ga_gains"),
        row("ga_both"),
    );
    let settle = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
    let fuzzy_beats_p = f.step_max_error_px < p.step_max_error_px
        && settle(f.step_settling_time_s) < settle(p.step_settling_time_s)
        && f.ramp_max_error_px < p.ramp_max_error_px
        && f.ramp_steady_state_error_px < p.ramp_steady_state_error_px;
    let period = scenario.period_s();
    let vs = versus(&b, &g, period);
    let pv = versus(&row("ga_predictive"), &g, period);
    let step_only_row = row("ga_rules_step_only");
    let ga_both_beats_ga_gains_on_every_metric = vs.values().all(|v| v == "better");
    let ga_both_never_worse_than_ga_gains = vs.values().all(|v| v != "worse");
    let ga_predictive_beats_ga_gains_on_every_metric = pv.values().all(|v| v == "better");
    let noisy_q = |k: &str, m: &str| generalisation[k].get(m).map(|g: &Generalisation| g.q);
    let ga_predictive_no_worse_than_ga_gains_under_noise =
        ["step_noisy", "ramp_noisy", "random"].iter().all(|m| {
            match (noisy_q("ga_predictive", m), noisy_q("ga_gains", m)) {
                (Some(a), Some(b)) => a <= b,
                _ => true,
            }
        });
    let checks = Checks {
        fuzzy_beats_proportional_on_every_metric: fuzzy_beats_p,
        ga_rules_beats_fuzzy_on_step_max_error: r.step_max_error_px < f.step_max_error_px,
        ga_gains_beats_fuzzy_on_step_max_error: g.step_max_error_px < f.step_max_error_px,
        ga_gains_ramp_steady_state_error_near_zero: g.ramp_steady_state_error_px < 0.05,
        ga_both_vs_ga_gains: vs,
        ga_both_beats_ga_gains_on_every_metric,
        ga_both_never_worse_than_ga_gains,
        ga_predictive_vs_ga_gains: pv,
        ga_predictive_beats_ga_gains_on_every_metric,
        ga_predictive_no_worse_than_ga_gains_under_noise,
        ga_rules_step_only_degrades_on_ramp: step_only_row.ramp_q > r.ramp_q,
    };

    let mut training_map = BTreeMap::new();
    training_map.insert("ga_rules".into(), fuzzy_training(&rules, config, &motions));
    training_map.insert("ga_gains".into(), fuzzy_training(&gains, config, &motions));
    training_map.insert("ga_both".into(), fuzzy_training(&both, config, &motions));
    training_map.insert(
        "ga_predictive".into(),
        fuzzy_training(&predictive, config, &motions),
    );
    let mut pt = training(&pid, config, &motions);
    let c: &Pid = &pid.controller;
    pt.pid = Some([c.kp, c.ki, c.kd, c.kff]);
    training_map.insert("pid".into(), pt);
    training_map.insert(
        "ga_rules_step_only".into(),
        fuzzy_training(&step_only, config, &step_only_config.motions),
    );

    Ok(Table3Report {
        proportional: p,
        fuzzy: f,
        ga_rules: r,
        ga_gains: g,
        ga_both: b,
        pid: row("pid"),
        ga_predictive: row("ga_predictive"),
        ga_rules_step_only: step_only_row,
        paper: PAPER_TABLE_3
            .iter()
            .map(|(k, r)| (k.to_string(), *r))
            .collect(),
        generalisation,
        training: training_map,
        checks,
        notes: notes(scenario),
        scenario: scenario.clone(),
        tune_config: config.clone(),
        runs,
        tuned: vec![
            ("ga_rules".into(), rules.controller),
            ("ga_gains".into(), gains.controller),
            ("ga_both".into(), both.controller),
            ("ga_predictive".into(), predictive.controller),
        ],
    })
}

/// Why our figures differ from the paper's (also in the crate docs).
fn notes(s: &Scenario) -> Vec<String> {
    vec![
        format!(
            "The paper does not give its step height, ramp slope, plant constants or settling band. \
             Ours: step {:?} px (|step| = {:.1} px), ramp {:?} px/s, T = {} s, a = {}, delay {} periods, \
             band {} px, {} s at {} Hz. The ramp slope makes Case I's steady-state error v·Δt/K = 11.1 px, \
             the paper's 11.12; the step height makes Case I's first-period error near the paper's 16.40.",
            s.step_px,
            (s.step_px[0].hypot(s.step_px[1])),
            s.ramp_px_per_s,
            s.plant_time_constant_s,
            s.plant_inertia,
            s.delay_periods,
            s.settling_band_px,
            s.duration_s,
            s.loop_rate_hz
        ),
        "Maximum errors are taken from t = Δt on (eq. 23's range): at t = 0 the error is the input itself. \
         The paper does not say where it starts, so its step maxima need not be comparable."
            .to_string(),
        "Settling times are whole loop periods (0.25 s at 4 Hz), as the paper's are: ties between \
         controllers are common."
            .to_string(),
        "The fuzzy controllers' output is a velocity correction added to the estimated target velocity \
         (the paper's 'prediction step'): every fuzzy row tracks a ramp with near-zero steady-state error, \
         and the ramp's maximum error is the plant's lag in the first period, nearly the same for every \
         fuzzy row."
            .to_string(),
        "The training inputs all move toward +x, +y; the Velocity input is a speed (no sign), so a tuned \
         rule base can learn a push in that direction: the mirrored rows of the generalisation check show \
         what that costs."
            .to_string(),
        "Beyond the paper, rules + gains (ga_both): an odd-symmetric rule base (rows NL NM NS mirrored, ZE \
         concluding ZE: no learnt push) and the three gains, tuned on q² + N·max² per training motion (the \
         paper's 'fitness function that takes into account several parameters', §4.4), from Table 2, Case \
         III's rows and Case IV's gains. On q alone the symmetric search returns Case IV's controller: the \
         step only reads the Velocity=ZE column and q prefers a fast first period paid for in overshoot, \
         which is Table 3's first column."
            .to_string(),
        "ga_both against Case IV: it lowers the step's maximum error; the other three columns tie, and not \
         for want of search. The ramp's maximum is the camera's lag in the first period, v·T(1 − e^(−Δt/T)) \
         (a = 1) ≈ 0.61 px at the documented ramp: at t = 0 the error is 0 and the speed is known, and a \
         controller that commands at most that speed cannot do better (a camera-model controller can; \
         see the crate docs). The ramp's steady-state error is the velocity \
         estimate's lag behind a target whose angular speed changes (≈ 0.002 px), bounded by how steep a \
         stable loop can be. Settling is whole periods; on the step every rules + gains controller is a \
         proportional law (the Error sets peak every 53 px, beyond a 20-px step), and a proportional law \
         that settles by 1.25 s has a step maximum above 8 px."
            .to_string(),
        "Beyond the paper, predictive (ga_predictive): the Error sets, the odd rule base and the gains as \
         in tune_membership, plus a feed-forward the fuzzy rows lack — a camera-model compensation (the \
         command that turns the camera by the wanted angle under eq. 24's plant, which the controller \
         simulates from its own commands) and a velocity lead (the velocity estimate extrapolated by one \
         period) — tuned together from the same starts, each with and without the model's feed-forward. \
         The model removes the camera's lag (the ramp's first period, the coast after the step's first \
         push: it is what beats the ramp floor and the step frontier), the lead the estimate's lag (the \
         ramp's steady state). It needs the plant's T and a: the *_slow_camera rows show it with a camera \
         twice as slow as its model. Tuned noise-free, it is steep and extrapolates a noisy velocity \
         estimate (the lead is a second difference of measured positions): under 0.5 px of measurement \
         noise (*_noisy, not in training) and on the random walk it is far worse than Case IV \
         (checks.ga_predictive_no_worse_than_ga_gains_under_noise). tune_predictive has a second, \
         noise-robust stage (TuneConfig::training_noise_px > 0: the feed-forward re-tuned with a \
         low-pass of the velocity estimate and a clamped error integral, on noisy step, ramp and random \
         walk runs of other seeds): at GA seed 0 it keeps the four-metric win and beats Case IV on the noisy step \
         and the random walk, but not on the noisy ramp, and it tracks the sine worse. Since it does not \
         reach both goals the row is the noise-free winner; the crate README gives the trade-off table."
            .to_string(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_table_has_every_row_and_serialises_with_the_issues_keys() {
        let config = TuneConfig {
            population: 12,
            generations: 4,
            ..TuneConfig::default()
        };
        let t = table3_with(&Scenario::default(), &config).unwrap();
        let v: serde_json::Value = serde_json::from_str(&t.to_json()).unwrap();
        for key in ["proportional", "fuzzy", "ga_rules", "ga_gains"] {
            for col in [
                "step_max_error_px",
                "step_settling_time_s",
                "ramp_max_error_px",
                "ramp_steady_state_error_px",
            ] {
                assert!(v[key][col].is_number(), "{key}.{col}");
            }
        }
        assert_eq!(v["paper"]["ga_gains"]["step_max_error_px"], 3.31);
        assert!(v["generalisation"]["ga_rules"]["sine"]["trained"] == false);
        assert!(v["generalisation"]["ga_rules"]["step"]["trained"] == true);
        assert_eq!(t.runs.len(), 8);
        assert!(v["ga_predictive"]["ramp_max_error_px"].is_number());
        assert!(v["checks"]["ga_predictive_beats_ga_gains_on_every_metric"].is_boolean());
        assert!(v["training"]["ga_predictive"]["feedforward"]["velocity_lead"].is_number());
        assert!(t.checks.fuzzy_beats_proportional_on_every_metric);
    }
}

#[cfg(test)]
mod floor {
    //! The ramp's first-period floor: what it bounds, and what beats it.
    use super::*;
    use crate::controller::Observation;
    use crate::scenario::Axis;

    /// The ramp error at t = Δt of a loop that, at t = 0 (zero error, the target's speed known
    /// from the sighting at −Δt), commands `c` times the estimated target speed on each axis,
    /// from rest: f·tan(atan(vΔt/f) − t_u·c·atan(vΔt/f)/Δt) per axis, t_u the plant's
    /// angle-per-command over one held period. c = 1 is the unit feed-forward's lag.
    fn first_period_error(s: &Scenario, c: f64) -> f64 {
        let dt = s.period_s();
        let (t, a) = (s.plant_time_constant_s, s.plant_inertia);
        let alpha = a / t;
        let t_u = (dt - (-(-alpha * dt).exp_m1()) / alpha) / a;
        let f = s.focal_px();
        let axis = |v: f64| {
            let ahead = (v * dt / f).atan(); // the target's angle at Δt, rad
            f * (ahead - t_u * c * ahead / dt).tan()
        };
        axis(s.ramp_px_per_s[0]).hypot(axis(s.ramp_px_per_s[1]))
    }

    fn ramp_max(c: &mut dyn Controller, s: &Scenario) -> f64 {
        metrics(&simulate(c, Motion::Ramp, s).unwrap(), s).max_error_px
    }

    #[test]
    fn the_floor_is_the_unit_feed_forwards_lag_in_the_first_period() {
        let s = Scenario::default();
        let floor = first_period_error(&s, 1.0);
        // a = 1: v·T(1 − e^(−Δt/T)) in the small-angle limit
        let v = s.ramp_px_per_s[0].hypot(s.ramp_px_per_s[1]);
        let lag =
            v * s.plant_time_constant_s * (-(-s.period_s() / s.plant_time_constant_s).exp_m1());
        assert!((floor - lag).abs() < 1e-4 * lag, "{floor} vs {lag}");
        // the error at Δt falls as the first command grows from 0 to the target's speed
        for k in 0..10 {
            let (lo, hi) = (k as f64 / 10.0, (k + 1) as f64 / 10.0);
            assert!(first_period_error(&s, lo) > first_period_error(&s, hi));
        }
    }

    #[test]
    fn no_controller_that_commands_at_most_the_target_speed_at_zero_error_beats_the_floor() {
        let s = Scenario::default();
        let floor = first_period_error(&s, 1.0);
        // proportional laws, however steep: zero error commands nothing
        for k in [0.15, 1.0, 1.9, 10.0] {
            let m = ramp_max(&mut Proportional::new(k).unwrap(), &s);
            assert!(m >= first_period_error(&s, 0.0) - 1e-9, "k = {k}: {m}");
        }
        // PIDs whose feed-forward is at most 1 (the GA's PID ranges over [0, 2))
        for (kp, ki, kd, kff) in [
            (0.15, 0.0, 0.0, 1.0),
            (1.9, 1.9, 1.9, 1.0),
            (0.5, 0.1, 0.0, 0.5),
        ] {
            let m = ramp_max(&mut Pid::new(kp, ki, kd, kff).unwrap(), &s);
            assert!(m >= floor - 1e-9, "{kp} {ki} {kd} {kff}: {m}");
        }
        // the fuzzy rows: a velocity feed-forward of 1 and no correction at zero error (odd
        // tables conclude ZE on the ZE row) — the Table 3 rows sit on the floor
        let config = TuneConfig {
            population: 12,
            generations: 4,
            ..TuneConfig::default()
        };
        let t = table3_with(&s, &config).unwrap();
        for key in ["fuzzy", "ga_gains", "ga_both"] {
            let (_, _, row) = t.rows().into_iter().find(|r| r.0 == key).unwrap();
            assert!(
                (row.ramp_max_error_px - floor).abs() < 1e-6,
                "{key}: {} vs floor {floor}",
                row.ramp_max_error_px
            );
        }
        for (key, _, row) in t.rows() {
            if key == "ga_predictive" {
                // the camera-model feed-forward commands more than the target's speed at t = 0
                assert!(row.ramp_max_error_px < floor - 0.1, "{key}: {row:?}");
            } else {
                assert!(row.ramp_max_error_px >= floor - 1e-6, "{key}: {row:?}");
            }
        }
        let mut m = crate::tune_membership(&s, &config, |_| {})
            .unwrap()
            .controller;
        assert!((ramp_max(&mut m, &s) - floor).abs() < 1e-6);
    }

    /// A causal controller that beats the floor: it keeps a model of the camera's speed (the
    /// plant of eq. 24 driven by its own past commands) and commands, each period, the speed
    /// that brings the camera onto the target's predicted position at the next sample.
    struct Deadbeat {
        phi: f64,
        w_u: f64,
        t_w: f64,
        t_u: f64,
        speed: [f64; 2],
    }

    impl Controller for Deadbeat {
        fn reset(&mut self) {
            self.speed = [0.0; 2];
        }
        fn command(&mut self, axis: Axis, o: &Observation) -> f64 {
            let i = axis.index();
            let off = o.error_px * o.deg_per_px;
            let ahead = o.velocity_px_per_s * o.deg_per_px * o.period_s;
            let u = (off + ahead - self.t_w * self.speed[i]) / self.t_u;
            self.speed[i] = self.phi * self.speed[i] + self.w_u * u;
            u
        }
    }

    #[test]
    fn a_causal_model_based_controller_beats_the_floor() {
        let s = Scenario::default();
        let dt = s.period_s();
        let (t, a) = (s.plant_time_constant_s, s.plant_inertia);
        let alpha = a / t;
        let one_minus_phi = -(-alpha * dt).exp_m1();
        let mut c = Deadbeat {
            phi: 1.0 - one_minus_phi,
            w_u: one_minus_phi / a,
            t_w: one_minus_phi / alpha,
            t_u: (dt - one_minus_phi / alpha) / a,
            speed: [0.0; 2],
        };
        let floor = first_period_error(&s, 1.0);
        let m = ramp_max(&mut c, &s);
        assert!(m < 0.1 * floor, "{m} vs {floor}");
        // and a first command above the target's speed is all it takes at t = Δt
        assert!(first_period_error(&s, 1.5) < 0.2 * floor);
    }
}

#[cfg(test)]
mod step_frontier {
    //! With the paper's evenly spaced Error sets every rules + gains controller is a linear law
    //! on the step, so its maximum error and settling time lie on one curve.
    use super::*;
    use crate::controller::Observation;
    use crate::scenario::Axis;

    fn step(c: &mut dyn Controller, s: &Scenario) -> (f64, f64) {
        let m = metrics(&simulate(c, Motion::Step, s).unwrap(), s);
        (m.max_error_px, m.settling_time_s.unwrap_or(f64::INFINITY))
    }

    #[test]
    fn rules_and_gains_are_a_proportional_law_on_the_step() {
        let s = Scenario::default();
        let config = TuneConfig {
            population: 12,
            generations: 4,
            ..TuneConfig::default()
        };
        let t = table3_with(&s, &config).unwrap();
        let o = |e: f64| Observation {
            error_px: e,
            velocity_px_per_s: 0.0,
            deg_per_px: s.deg_per_px(),
            period_s: s.period_s(),
        };
        for (key, c) in t.tuned.iter().filter(|(k, _)| k != "ga_predictive") {
            let mut c = c.clone();
            // the equivalent proportional gain: the fraction of the error turned per period
            let k = c.command(Axis::Pan, &o(1.0)) * s.period_s() / s.deg_per_px();
            for e in [0.5, 4.0, 12.0, 16.0] {
                let u = c.command(Axis::Pan, &o(e)) * s.period_s() / s.deg_per_px();
                assert!((u - k * e).abs() < 1e-9 * e, "{key}: {u} vs {}", k * e);
            }
            let (a, b) = (
                step(&mut c, &s),
                step(&mut Proportional::new(k).unwrap(), &s),
            );
            assert!(
                (a.0 - b.0).abs() < 1e-6 && a.1 == b.1,
                "{key}: {a:?} vs {b:?}"
            );
        }
        // the linear laws' frontier: settling by 1.25 s costs a maximum error of 8 px or more
        let mut best = f64::INFINITY;
        for i in 1..4000 {
            let (max, settle) = step(&mut Proportional::new(i as f64 * 1e-3).unwrap(), &s);
            if settle <= 1.25 + 1e-9 {
                best = best.min(max);
            }
        }
        assert!(best > 8.0 && best.is_finite(), "{best}");
    }
}

#[cfg(test)]
mod predictive {
    //! The predictive row against Case IV: which part of the feed-forward does what, and how
    //! reliably the tuner beats Case IV.
    use super::*;

    fn row(c: &mut FuzzyController, s: &Scenario) -> Row {
        evaluate(c, s).unwrap().0
    }

    #[test]
    fn the_plant_compensation_beats_the_ramp_floor_and_the_lead_the_steady_state() {
        let s = Scenario::default();
        let gains = tune_gains(&s, &TuneConfig::default(), |_| {}).unwrap();
        let iv = gains.controller;
        let base = row(&mut iv.clone(), &s);
        let with = |kappa: f64, lead: f64| {
            let ff = Feedforward {
                plant_compensation: kappa,
                velocity_lead: lead,
                velocity_smoothing: 0.0,
                error_integral: 0.0,
            };
            row(&mut iv.with_feedforward(&s, ff).unwrap(), &s)
        };
        // the lead alone: nothing on the first period (it is 0 on a run's first sample), a
        // smaller steady state (it extrapolates the velocity estimate)
        let lead = with(0.0, 1.0);
        assert!((lead.ramp_max_error_px - base.ramp_max_error_px).abs() < 1e-9);
        assert!(lead.ramp_steady_state_error_px < 0.5 * base.ramp_steady_state_error_px);
        assert_eq!(lead.step_max_error_px, base.step_max_error_px);
        // the camera model alone: the first period's lag gone, the steady state as good or better
        let model = with(1.0, 0.0);
        assert!(
            model.ramp_max_error_px < 0.1 * base.ramp_max_error_px,
            "{model:?}"
        );
        assert!(model.ramp_steady_state_error_px <= base.ramp_steady_state_error_px);
        // both: below Case IV on every column, by more than the comparison's tolerance
        let both = with(1.0, 1.0);
        let vs = versus(&both, &base, s.period_s());
        assert!(vs.values().all(|v| v == "better"), "{vs:?} {both:?}");
    }

    #[test]
    fn the_predictive_row_beats_case_iv_on_all_four_metrics_on_most_seeds() {
        // Seed 0 must win (the documented table); of seeds 0..=5 at least 4 (measured: 6).
        let mut wins = Vec::new();
        for seed in 0..=5 {
            let t = table3(seed).unwrap();
            if seed == 0 {
                assert!(
                    t.checks.ga_predictive_beats_ga_gains_on_every_metric,
                    "{:?} vs {:?}",
                    t.ga_predictive, t.ga_gains
                );
            }
            if t.checks.ga_predictive_beats_ga_gains_on_every_metric {
                wins.push(seed);
            }
            // the check is the comparison it names
            let strictly = t.ga_predictive.step_max_error_px < t.ga_gains.step_max_error_px
                && t.ga_predictive.ramp_max_error_px < t.ga_gains.ramp_max_error_px
                && t.ga_predictive.ramp_steady_state_error_px
                    < t.ga_gains.ramp_steady_state_error_px
                && t.ga_predictive
                    .step_settling_time_s
                    .unwrap_or(f64::INFINITY)
                    < t.ga_gains.step_settling_time_s.unwrap_or(f64::INFINITY);
            assert!(strictly || !t.checks.ga_predictive_beats_ga_gains_on_every_metric);
        }
        assert!(wins.len() >= 4, "wins on seeds {wins:?}");
    }
}
