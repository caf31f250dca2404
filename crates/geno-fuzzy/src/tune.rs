//! GA tuning (§4.4, Fig. 14): the Pittsburgh rule base (Case III), the scaling gains (Case IV),
//! both together and a PID baseline, each maximising −q (eq. 23) over the training motions.

use crate::controller::{Controller, Feedforward, FuzzyController, Gains, Pid, RuleTable};
use crate::paper::Variables;
use crate::scenario::{Motion, Scenario};
use crate::simulate::{score, Prepared, Score};
use crate::Error;
use genetic::{
    Crossover, GaConfig, Gene, Generation, GenerationRecord, GenomeLayout, Mutation, Problem,
    Selection,
};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;
use std::sync::Arc;

/// What the GA tunes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Case {
    /// Case III: the 28 BIOFAM consequents (Pittsburgh approach, Fig. 15).
    Rules,
    /// Case IV: the three scaling gains (database adaptation, §4.4).
    Gains,
    /// Beyond the paper: an odd-symmetric rule base (12 consequents) and the three gains in one
    /// chromosome, on [`Fitness::QAndMaxError`].
    Both,
    /// Beyond the paper: a PID with velocity feed-forward, four 16-bit gains.
    Pid,
    /// Beyond the paper: the predictive fuzzy controller ([`tune_predictive`]) — the Error
    /// sets, an odd-symmetric rule base, the gains and a camera-model feed-forward
    /// ([`Feedforward`]) in one chromosome, on [`Fitness::QMaxAndSettling`].
    Predictive,
}

impl Case {
    /// The name the CLI and Python use.
    pub fn name(self) -> &'static str {
        match self {
            Case::Rules => "rules",
            Case::Gains => "gains",
            Case::Both => "both",
            Case::Pid => "pid",
            Case::Predictive => "predictive",
        }
    }
}

impl std::str::FromStr for Case {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s.trim().to_ascii_lowercase().as_str() {
            "rules" => Ok(Case::Rules),
            "gains" => Ok(Case::Gains),
            "both" => Ok(Case::Both),
            "pid" => Ok(Case::Pid),
            "predictive" => Ok(Case::Predictive),
            _ => Err(Error::invalid(
                "case",
                format!("unknown case '{s}': expected rules, gains, both, pid or predictive"),
            )),
        }
    }
}

/// What the GA minimises over the training motions (the fitness is its negation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fitness {
    /// q of eq. 23, √(Σ_motions Σ_t |e(t)|²): the paper's figure of merit.
    Q,
    /// √(Σ_motions (q² + N · max_t |e(t)|²)), N the periods of a run: q with each motion's worst
    /// sample weighted as if it lasted the whole run. The paper suggests "a fitness function that
    /// takes into account several parameters at the same time" (§4.4): q alone rewards a fast
    /// first period paid for by overshoot, and Table 3's first column is the overshoot.
    QAndMaxError,
    /// √(Σ_motions (q² + N · max_t |e(t)|² + N · (b · k_s)²)), b the settling band and k_s the
    /// settling sample (settling time / Δt; N + 1 if the run never settles): [`Fitness::QAndMaxError`]
    /// with each period spent outside the band charged as an error that grows by one band per
    /// period, held for the whole run. It rewards settling inside the band, which q and the
    /// maximum error do not see (a motion that never leaves the band adds nothing).
    QMaxAndSettling,
}

impl Fitness {
    /// The name the JSON and the CLI use: `q`, `q_and_max_error`.
    pub fn name(self) -> &'static str {
        match self {
            Fitness::Q => "q",
            Fitness::QAndMaxError => "q_and_max_error",
            Fitness::QMaxAndSettling => "q_max_and_settling",
        }
    }

    /// The figure of `scores` (one per training motion).
    fn figure(self, scores: impl IntoIterator<Item = Score>) -> f64 {
        scores
            .into_iter()
            .map(|s| match self {
                Fitness::Q => s.q_squared,
                Fitness::QAndMaxError => s.q_squared + s.periods as f64 * s.max_error_squared,
                Fitness::QMaxAndSettling => {
                    let n = s.periods as f64;
                    let late = s.band_px * s.settling_samples as f64;
                    s.q_squared + n * s.max_error_squared + n * late * late + s.late_excess_squared
                }
            })
            .sum::<f64>()
            .sqrt()
    }
}

impl Case {
    /// The figure each case minimises unless [`TuneConfig::fitness`] says otherwise: q (eq. 23)
    /// for the paper's cases and the PID, [`Fitness::QAndMaxError`] for `both`,
    /// [`Fitness::QMaxAndSettling`] for `predictive`.
    pub fn default_fitness(self) -> Fitness {
        match self {
            Case::Both => Fitness::QAndMaxError,
            Case::Predictive => Fitness::QMaxAndSettling,
            Case::Rules | Case::Gains | Case::Pid => Fitness::Q,
        }
    }

    /// The measurement noise of the robustness term unless [`TuneConfig::training_noise_px`]
    /// says otherwise: 0 (no term) for every case. `predictive` reads a positive value as its
    /// second, noise-robust stage ([`tune_predictive`]); it is not the default because that
    /// stage does not reach Case IV's q on every noisy check while keeping the noise-free win
    /// (the crate README's trade-off table), so the default row stays the noise-free winner.
    pub fn default_training_noise_px(self) -> f64 {
        match self {
            Case::Predictive | Case::Rules | Case::Gains | Case::Both | Case::Pid => 0.0,
        }
    }
}

/// The GA budget and training set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuneConfig {
    /// Individuals per generation (the speed goals use 50).
    pub population: usize,
    /// Generations, the initial one included (the speed goals use 100).
    pub generations: usize,
    /// Seed of the GA.
    pub seed: u64,
    /// The motions q is summed over (eq. 23's sum extended over the training inputs).
    pub motions: Vec<Motion>,
    /// Evaluate fitness on the rayon pool (results are identical either way).
    pub parallel: bool,
    /// The figure to minimise; `None`: the case's [`Case::default_fitness`].
    pub fitness: Option<Fitness>,
    /// Extra known starting points for generation 0, besides the hand-tuned controller
    /// (Table 2, unit gains) that always comes first: the rule part is used by `rules`, the gain
    /// part by `gains`, both by `both` (the rule part made odd-symmetric: its rows NL NM NS
    /// mirrored); ignored by `pid`.
    pub starts: Vec<(RuleTable, Gains)>,
    /// Measurement noise (σ per axis, pixels) of the robustness term: each training motion,
    /// and a random walk, is run again with this much noise on three fixed seeds (the
    /// scenario's seed + 1, + 2, + 3: other noise streams and other walks than the scenario's
    /// own, which the generalisation check runs), each run's q weighed against a reference
    /// (the case's starts without feed-forward; see `tune_predictive`). The walk is there
    /// because the step and the ramp are slow: without it nothing tells the GA what a lead
    /// does to a target whose velocity is white. `None`: the case's
    /// [`Case::default_training_noise_px`]; 0: no term.
    pub training_noise_px: Option<f64>,
}

impl Default for TuneConfig {
    fn default() -> Self {
        Self {
            population: 50,
            generations: 100,
            seed: 0,
            motions: vec![Motion::Step, Motion::Ramp],
            parallel: true,
            fitness: None,
            starts: Vec::new(),
            training_noise_px: None,
        }
    }
}

/// A tuned controller and how the GA got there.
#[derive(Debug, Clone)]
pub struct Tuned<C> {
    /// The best controller found.
    pub controller: C,
    /// Its genome.
    pub genome: Vec<u32>,
    /// Its q (eq. 23) over the training motions, pixels.
    pub q: f64,
    /// q of the first known starting point (the hand-tuned controller, or Case I for the PID).
    pub initial_q: f64,
    /// What the GA minimised.
    pub fitness: Fitness,
    /// The minimised figure of the best controller, pixels (= `q` for [`Fitness::Q`]).
    pub figure: f64,
    /// The minimised figure of the first known starting point.
    pub initial_figure: f64,
    /// Best minimised figure of each generation (q for [`Fitness::Q`]).
    pub best_q_per_generation: Vec<f64>,
    /// The GA's record of each generation (fitness = −q).
    pub history: Vec<GenerationRecord>,
    /// Fitness evaluations (= simulated runs × motions⁻¹).
    pub evaluations: u64,
}

/// The gain a 16-bit gene encodes: the paper's mapping of [−32768, 32767] onto [0, 2] with
/// precision 3.0517578 × 10⁻⁵ = 2/65536, i.e. level ℓ = gene ∈ [0, 65535] ↦ ℓ · 2/65536. The
/// step is 2/65536 (not 2/65535) so that 1.0 is a level (ℓ = 32768) and unit gains — the
/// hand-tuned controller — are a genome; the top level is 2 − 2/65536.
pub fn gain_from_gene(gene: u32) -> f64 {
    f64::from(gene.min(65535)) * (2.0 / 65536.0)
}

/// The gene of the level nearest `gain` (clamped to [0, 2 − 2/65536]).
pub fn gene_from_gain(gain: f64) -> u32 {
    if gain.is_nan() {
        return 0;
    }
    (gain * 32768.0).round().clamp(0.0, 65535.0) as u32
}

/// The controller's gains for a genome. Level 0 (gain 0) is read as the lowest positive level,
/// 2/65536: a zero gain ignores its input (or silences the output) and cannot be folded into FLL
/// terms, so a tuned controller could not be saved; one level above zero scales its variable by
/// 3 × 10⁻⁵ instead, nearly the same controller, and one that can be written.
fn gains_from_genes(g: &[u32]) -> Gains {
    Gains {
        error: gain_from_gene(g[0].max(1)),
        velocity: gain_from_gene(g[1].max(1)),
        output: gain_from_gene(g[2].max(1)),
    }
}

fn genes_from_gains(g: Gains) -> [u32; 3] {
    [
        gene_from_gain(g.error),
        gene_from_gain(g.velocity),
        gene_from_gain(g.output),
    ]
}

/// The fitness problem shared by every case: decode a genome into a controller, run it on
/// every training motion, return minus the figure.
struct ServoProblem<'a, B> {
    layout: GenomeLayout,
    scenario: &'a Scenario,
    motions: Vec<Prepared>,
    fitness: Fitness,
    /// Per training motion, the steady-state error a run may have and still count as settled
    /// (∞: no cap). Read by [`Fitness::QMaxAndSettling`] only.
    steady_state_cap: Vec<f64>,
    /// The robustness runs: the training motions and a random walk, with measurement noise,
    /// on [`ROBUSTNESS_SEEDS`] seeds (empty: no robustness term).
    noisy: Vec<Prepared>,
    /// Per robustness run, the q it is measured against (set before the GA runs).
    noisy_reference: Vec<f64>,
    build: B,
}

impl<B> std::fmt::Debug for ServoProblem<'_, B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServoProblem")
            .field("layout", &self.layout)
            .field("fitness", &self.fitness)
            .finish_non_exhaustive()
    }
}

impl<B, C> ServoProblem<'_, B>
where
    B: Fn(&[u32]) -> Option<C> + Sync,
    C: Controller,
{
    /// The scores of `c` on the training motions, a run above its motion's steady-state cap
    /// counted as one that never settles.
    fn scores(&self, c: &mut C) -> Vec<Score> {
        self.motions
            .iter()
            .zip(&self.steady_state_cap)
            .map(|(m, &cap)| {
                let mut s = score(c, m, self.scenario);
                if s.steady_state_px.is_nan() || s.steady_state_px > cap {
                    s.settling_samples = s.periods + 1;
                }
                s
            })
            .collect()
    }

    /// The minimised figure of `c`: the fitness figure over the training motions, with the
    /// robustness term added under its square root: per robustness run of q against its
    /// reference q₀, N·b²·((q/q₀)² + W·max(0, q/q₀ − 1)²) (N the run's periods, b the settling
    /// band, W = [`EXCESS_WEIGHT`]) — a run at its reference weighs as one band-wide error
    /// every period, and an excess over it W times as much per unit of ratio. Relative to the
    /// reference, so the random walk's large q does not outweigh the noisy step's small one.
    fn figure(&self, c: &mut C, scores: Vec<Score>) -> f64 {
        let f = self.fitness.figure(scores);
        if self.noisy.is_empty() {
            return f;
        }
        let band = self.scenario.settling_band_px;
        let term: f64 = self
            .noisy
            .iter()
            .zip(&self.noisy_reference)
            .map(|(m, &q0)| {
                let s = score(c, m, self.scenario);
                let q = s.q_squared.sqrt();
                let n = s.periods as f64;
                let ratio = q / q0.max(1e-9);
                let excess = (ratio - 1.0).max(0.0);
                n * band * band * (ratio * ratio + EXCESS_WEIGHT * excess * excess)
            })
            .sum();
        (f * f + term).sqrt()
    }

    /// Sets each robustness run's reference to the smallest q any of `controllers` reaches on
    /// it.
    fn set_noisy_reference(&mut self, mut controllers: Vec<C>) {
        self.noisy_reference = self
            .noisy
            .iter()
            .map(|m| {
                controllers
                    .iter_mut()
                    .map(|c| score(c, m, self.scenario).q_squared.sqrt())
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
    }

    /// (q, figure) of `genome`; infinite for a genome that decodes to no controller.
    fn figures(&self, genome: &[u32]) -> (f64, f64) {
        let Some(mut c) = (self.build)(genome) else {
            return (f64::INFINITY, f64::INFINITY);
        };
        let scores: Vec<Score> = self.scores(&mut c);
        let q = Fitness::Q.figure(scores.iter().copied());
        (q, self.figure(&mut c, scores))
    }
}

impl<B, C> Problem for ServoProblem<'_, B>
where
    B: Fn(&[u32]) -> Option<C> + Sync,
    C: Controller,
{
    fn layout(&self) -> &GenomeLayout {
        &self.layout
    }
    fn fitness(&self, genome: &[u32]) -> f64 {
        let Some(mut c) = (self.build)(genome) else {
            return f64::NEG_INFINITY;
        };
        let scores = self.scores(&mut c);
        -self.figure(&mut c, scores)
    }
}

fn check(scenario: &Scenario, config: &TuneConfig) -> Result<Vec<Prepared>, Error> {
    scenario.validate()?;
    if config.motions.is_empty() {
        return Err(Error::invalid("motions", "train on at least one motion"));
    }
    if config.population < 2 {
        return Err(Error::invalid(
            "population",
            format!("must be >= 2, got {}", config.population),
        ));
    }
    if config.generations < 1 {
        return Err(Error::invalid("generations", "must be >= 1, got 0"));
    }
    for (_, g) in &config.starts {
        g.validate()?;
    }
    if let Some(n) = config.training_noise_px {
        if !(n.is_finite() && n >= 0.0) {
            return Err(Error::invalid(
                "training_noise_px",
                format!("must be finite and >= 0, got {n}"),
            ));
        }
    }
    Ok(config
        .motions
        .iter()
        .map(|&m| Prepared::new(scenario, m))
        .collect())
}

impl<'a, B> ServoProblem<'a, B> {
    /// The problem of `case` over `layout`, after checking the scenario and the budget.
    fn new(
        scenario: &'a Scenario,
        config: &TuneConfig,
        case: Case,
        layout: Result<GenomeLayout, genetic::Error>,
        build: B,
    ) -> Result<Self, Error> {
        let motions = check(scenario, config)?;
        let noise = config
            .training_noise_px
            .unwrap_or(case.default_training_noise_px());
        let noisy = if noise > 0.0 {
            // The same seeds every evaluation (a deterministic fitness), other than the
            // scenario's own, so a check run on the scenario's noise stream is not a training
            // run; several, so the GA does not fit one noise realisation.
            let mut motions = config.motions.clone();
            if !motions.contains(&Motion::RandomWalk) {
                motions.push(Motion::RandomWalk);
            }
            (1..=ROBUSTNESS_SEEDS)
                .flat_map(|k| {
                    let s = Scenario {
                        noise_px: noise,
                        seed: scenario.seed.wrapping_add(k),
                        ..scenario.clone()
                    };
                    motions
                        .iter()
                        .map(|&m| Prepared::new(&s, m))
                        .collect::<Vec<_>>()
                })
                .collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            steady_state_cap: vec![f64::INFINITY; motions.len()],
            noisy_reference: vec![f64::INFINITY; noisy.len()],
            noisy,
            motions,
            layout: layout?,
            scenario,
            fitness: config.fitness.unwrap_or(case.default_fitness()),
            build,
        })
    }
}

/// Runs the GA on `problem` from the `known` genomes (the first is the reference start) and
/// decodes the winner with `decode`.
fn run_ga<B, C, T>(
    problem: ServoProblem<'_, B>,
    config: &TuneConfig,
    ga: GaConfig,
    known: Vec<Vec<u32>>,
    on_generation: &mut dyn FnMut(&Generation<'_>),
    decode: impl FnOnce(&[u32]) -> Result<T, Error>,
) -> Result<Tuned<T>, Error>
where
    B: Fn(&[u32]) -> Option<C> + Sync,
    C: Controller,
{
    let mut known = known;
    known.truncate(config.population);
    let mut problem = problem;
    if problem.noisy_reference.iter().any(|q| q.is_infinite()) {
        // no reference set by the case: the reference start's
        let first = known
            .iter()
            .take(1)
            .filter_map(|g| (problem.build)(g))
            .collect();
        problem.set_noisy_reference(first);
    }
    let problem = &problem;
    let (initial_q, initial_figure) = problem.figures(&known[0]);
    let ga = ga
        .population_size(config.population)
        .max_generations(config.generations)
        .seed(config.seed)
        .parallel(config.parallel)
        .elitism(2)
        .selection(Selection::Tournament { size: 2 })
        .initial_genomes(known);
    let outcome = genetic::evolve_observed(problem, &ga, |g| {
        on_generation(g);
        ControlFlow::Continue(())
    })?;
    let (q, figure) = problem.figures(&outcome.best_genome);
    Ok(Tuned {
        controller: decode(&outcome.best_genome)?,
        q,
        initial_q,
        fitness: problem.fitness,
        figure,
        initial_figure,
        best_q_per_generation: outcome.history.iter().map(|r| -r.best).collect(),
        genome: outcome.best_genome,
        history: outcome.history,
        evaluations: outcome.evaluations,
    })
}

/// A fuzzy controller over the paper's variables, concluding `rules` (the tuners' fast path:
/// a consequent swap of the shared base engine, no checks).
fn fuzzy_from(vars: &Variables, rules: RuleTable, gains: Gains) -> Option<FuzzyController> {
    let engine = vars.engine(&rules).ok()?;
    Some(FuzzyController::from_parts(Arc::new(engine), gains, rules))
}

/// Case III: the BIOFAM's 28 consequents as one chromosome of integers in [0, 6] (Fig. 15),
/// generation 0 holding Table 2 (and `config.starts`' tables), unit gains throughout.
/// Uniform crossover, random-reset mutation at 1/28 per gene.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_rules(
    scenario: &Scenario,
    config: &TuneConfig,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    scenario.validate()?;
    let vars = Variables::new(scenario)?;
    let problem = ServoProblem::new(
        scenario,
        config,
        Case::Rules,
        GenomeLayout::bounded_integers(RuleTable::GENES, 7),
        |g: &[u32]| fuzzy_from(&vars, RuleTable::from_genes(g).ok()?, Gains::UNIT),
    )?;
    let mut known = vec![RuleTable::paper().genes().to_vec()];
    known.extend(config.starts.iter().map(|(r, _)| r.genes().to_vec()));
    let ga = GaConfig::default()
        .crossover(Crossover::Uniform)
        .mutation(Mutation::RandomReset)
        .mutation_rate(1.0 / 28.0);
    run_ga(problem, config, ga, known, &mut on_generation, |g| {
        FuzzyController::with_rules(scenario, &RuleTable::from_genes(g)?, Gains::UNIT)
    })
}

/// Case IV: the three scaling gains (error, velocity, output) as 16-bit genes on [0, 2]
/// ([`gain_from_gene`]), generation 0 holding unit gains (and `config.starts`' gains), Table 2
/// throughout. Two-point crossover, bit-flip mutation at 1/48 per bit.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_gains(
    scenario: &Scenario,
    config: &TuneConfig,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    scenario.validate()?;
    let base = FuzzyController::paper(scenario)?;
    let problem = ServoProblem::new(
        scenario,
        config,
        Case::Gains,
        GenomeLayout::binary_fields(3, 16),
        |g: &[u32]| base.with_gains(gains_from_genes(g)).ok(),
    )?;
    let mut known = vec![genes_from_gains(Gains::UNIT).to_vec()];
    known.extend(
        config
            .starts
            .iter()
            .map(|(_, g)| genes_from_gains(*g).to_vec()),
    );
    let ga = GaConfig::default()
        .crossover(Crossover::TwoPoint)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 48.0);
    run_ga(problem, config, ga, known, &mut on_generation, |g| {
        base.with_gains(gains_from_genes(g))
    })
}

/// Beyond the paper: an odd-symmetric rule base and the three gains in one chromosome — 12
/// consequents (rows NL NM NS, [`RuleTable::from_odd_genes`]) then three 16-bit gains — on
/// [`Fitness::QAndMaxError`] unless `config.fitness` says otherwise. Generation 0 holds Table 2
/// with unit gains (and `config.starts`, their tables' negative rows mirrored). Uniform
/// crossover; bit-flip mutation at 1/60 per locus (a gain's bits, a consequent reset).
///
/// Why odd-symmetric: the training motions all move toward +x, +y and Velocity is a speed, so
/// a free 28-cell table can learn a push in that direction (ZE-row cells that are not ZE): it
/// lowers the ramp's first-period error on the training ramp, leaves a steady-state error, and
/// pushes the wrong way on a mirrored motion. A pan–tilt controller has no preferred direction;
/// the symmetric chromosome states it and is less than half as long.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_both(
    scenario: &Scenario,
    config: &TuneConfig,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    scenario.validate()?;
    let vars = Variables::new(scenario)?;
    let odd = RuleTable::ODD_GENES;
    let decode = |g: &[u32]| -> Result<(RuleTable, Gains), Error> {
        Ok((
            RuleTable::from_odd_genes(&g[..odd])?,
            gains_from_genes(&g[odd..]),
        ))
    };
    let mut genes = vec![Gene::Integer { count: 7 }; odd];
    genes.extend([Gene::Bits { width: 16 }; 3]);
    let problem = ServoProblem::new(
        scenario,
        config,
        Case::Both,
        GenomeLayout::new(genes),
        |g: &[u32]| {
            let (rules, gains) = decode(g).ok()?;
            fuzzy_from(&vars, rules, gains)
        },
    )?;
    let genome = |r: &RuleTable, g: Gains| -> Vec<u32> {
        let mut v = r.odd_genes().to_vec();
        v.extend(genes_from_gains(g));
        v
    };
    let mut known = vec![genome(&RuleTable::paper(), Gains::UNIT)];
    known.extend(config.starts.iter().map(|(r, g)| genome(r, *g)));
    let ga = GaConfig::default()
        .crossover(Crossover::Uniform)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 60.0);
    run_ga(problem, config, ga, known, &mut on_generation, |g| {
        let (rules, gains) = decode(g)?;
        FuzzyController::with_rules(scenario, &rules, gains)
    })
}

/// The weight of a robustness run's excess over its reference ([`TuneConfig::training_noise_px`]):
/// 10 % above the reference costs as much as the run at its reference.
const EXCESS_WEIGHT: f64 = 100.0;

/// How many noise realisations (scenario seeds + 1 … + this) each robustness run is made on.
const ROBUSTNESS_SEEDS: u64 = 3;

/// The velocity smoothing σ (or error integral ι) a 16-bit gene encodes: gene / 65536, in
/// [0, 1) (step 2⁻¹⁶).
fn smoothing_from_gene(gene: u32) -> f64 {
    f64::from(gene.min(65535)) / 65536.0
}

/// The gene of the level nearest `s` (clamped to [0, 1 − 2⁻¹⁶]).
fn gene_from_smoothing(s: f64) -> u32 {
    if s.is_nan() {
        return 0;
    }
    (s * 65536.0).round().clamp(0.0, 65535.0) as u32
}

/// A start of the predictive search that trades the lead for noise robustness: the camera
/// model (κ = 1), no lead, the velocity estimate low-passed (σ = 1/2) and a quarter-rate
/// integral on the clamped error (ι = 1/4) to take back the steady state the lead bought.
const SMOOTHED_MODEL: Feedforward = Feedforward {
    plant_compensation: 1.0,
    velocity_lead: 0.0,
    velocity_smoothing: 0.5,
    error_integral: 0.25,
};

/// The Error peaks (p₁, p₂, p₃) of three 16-bit genes, nested so that any genome is ordered:
/// p₃ = E·(g₃ + 1)/65536 (E reachable), p₂ = p₃·(g₂ + 1)/65537, p₁ = p₂·(g₁ + 1)/65537, so
/// 0 < p₁ < p₂ < p₃ ≤ E and p₁ can come within a fraction of a pixel of 0.
fn peaks_from_genes(e: f64, g: &[u32]) -> [f64; 3] {
    let f = |x: u32, d: f64| (f64::from(x.min(65535)) + 1.0) / d;
    let p3 = e * f(g[2], 65536.0);
    let p2 = p3 * f(g[1], 65537.0);
    [p2 * f(g[0], 65537.0), p2, p3]
}

/// The genes whose peaks are nearest `peaks` (the inverse of [`peaks_from_genes`] up to the
/// genes' resolution).
fn genes_from_peaks(e: f64, peaks: [f64; 3]) -> [u32; 3] {
    let gene = |ratio: f64, d: f64| (ratio * d - 1.0).round().clamp(0.0, 65535.0) as u32;
    let g3 = gene(peaks[2] / e, 65536.0);
    let p3 = e * (f64::from(g3) + 1.0) / 65536.0;
    let g2 = gene(peaks[1] / p3, 65537.0);
    let p2 = p3 * (f64::from(g2) + 1.0) / 65537.0;
    [gene(peaks[0] / p2, 65537.0), g2, g3]
}

/// Beyond the paper: the membership functions tuned with the rules and the gains — the
/// odd-symmetric rule base of [`tune_both`] (12 consequents), its three gains, then the peaks of
/// the Error sets PS PM PL (NS NM NL mirrored; three 16-bit genes, nested so every genome is an
/// ordered partition: each set a triangle between its neighbours' peaks, NL and PL shoulders). On
/// [`Fitness::QMaxAndSettling`] unless `config.fitness` says otherwise. Generation 0 holds
/// Table 2 with unit gains and evenly spaced sets (and `config.starts` on those sets).
/// Uniform crossover; bit-flip mutation at 1/66 per locus.
///
/// Why the sets: on the step the velocity estimate is 0, so only the Velocity = ZE column
/// fires and the correction is the piecewise-linear interpolation of its consequents between
/// the Error peaks. With the evenly spaced sets (peaks every E/3 = 53 px, gains below 2) a
/// 20-px step never leaves the first segment: every rules + gains controller is a linear law
/// u = K·e on the step, and K trades the maximum error against settling (the tests show it).
/// Moving the peaks in bends the map.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_membership(
    scenario: &Scenario,
    config: &TuneConfig,
    on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    tune_sets(scenario, config, false, on_generation)
}

/// Beyond the paper: the predictive fuzzy controller — [`tune_membership`]'s chromosome (12
/// odd consequents, three gains, three Error peaks) followed by a [`Feedforward`]'s two
/// parameters (plant compensation κ, velocity lead ℓ) as 16-bit genes on [0, 2)
/// ([`gain_from_gene`]), on [`Fitness::QMaxAndSettling`] unless `config.fitness` says
/// otherwise, with the same steady-state cap. Generation 0 holds every start of
/// [`tune_membership`] twice, in turn without feed-forward and with the camera model's own
/// [`Feedforward::MODEL`] (κ = 1, ℓ = 1); the first, Table 2 with unit gains and no
/// feed-forward, is Case II. Uniform crossover; bit-flip mutation at 1/84 per locus (as many flips per genome, on
/// average, as [`tune_membership`]'s 1/66 over its shorter chromosome).
///
/// Why a feed-forward: every fuzzy row's command is v̂ + correction, and at zero error the
/// correction is zero, so in the ramp's first period the camera lags by the plant's
/// v·(Δt − t_u) whatever the rules and sets are (the `floor` tests), and on the step the camera
/// coasts on after its first push (the step's maximum error and settling trade along one
/// curve). The camera model removes both lags; the lead removes the velocity estimate's lag
/// behind a target whose angular speed changes, the ramp's steady-state error.
///
/// That is the first of two stages, and noise-free. A second stage (when the training noise,
/// [`TuneConfig::training_noise_px`], is above 0; by default it is 0) keeps the fuzzy part and
/// tunes the whole [`Feedforward`] again, the velocity smoothing σ and the error integral ι
/// included, on the noise-free figure plus the robustness term (noisy step, ramp and random
/// walk on other seeds than the scenario's; see `tune_robust` in the source): the lead that
/// wins noise-free is a second difference of measured positions and amplifies measurement
/// noise, and the GA trades it for the low-pass and the integral. Training noise 0 (the
/// default) gives the first stage's controller.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_predictive(
    scenario: &Scenario,
    config: &TuneConfig,
    on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    check(scenario, config)?;
    let noise = config
        .training_noise_px
        .unwrap_or(Case::Predictive.default_training_noise_px());
    let first = tune_sets(
        scenario,
        &TuneConfig {
            training_noise_px: Some(0.0),
            ..config.clone()
        },
        true,
        on_generation,
    )?;
    if noise == 0.0 {
        return Ok(first);
    }
    tune_robust(scenario, config, first)
}

/// The predictive search's second stage: the fuzzy part of `first` kept, the whole
/// [`Feedforward`] (κ, ℓ as [`gain_from_gene`], σ and ι as [`smoothing_from_gene`], 16-bit
/// genes) tuned again on the noise-free figure plus the robustness term
/// ([`TuneConfig::training_noise_px`]), for half the generations (rounded up). Generation 0
/// holds `first`'s feed-forward, [`SMOOTHED_MODEL`] and `first`'s κ, ℓ with SMOOTHED_MODEL's
/// σ, ι. The robustness references and the steady-state cap come from the starts without
/// feed-forward (Table 2 with unit gains and `config.starts`, evenly spaced sets): the
/// reference is the lowest q any of them reaches on each robustness run, the cap 0.4 of the
/// lowest steady-state error — below Case IV's 0.0017 px by more than Table 3's comparison
/// tolerance (1e-3 px) when Case IV is a start. Two-point crossover, bit-flip mutation at 1/64.
/// The result's history, per-generation bests and evaluations are both stages'; its initial q
/// and figure are the first stage's (Case II's).
fn tune_robust(
    scenario: &Scenario,
    config: &TuneConfig,
    first: Tuned<FuzzyController>,
) -> Result<Tuned<FuzzyController>, Error> {
    let ff_of = |g: &[u32]| Feedforward {
        plant_compensation: gain_from_gene(g[0]),
        velocity_lead: gain_from_gene(g[1]),
        velocity_smoothing: smoothing_from_gene(g[2]),
        error_integral: smoothing_from_gene(g[3]),
    };
    let base = &first.controller;
    let build = |g: &[u32]| base.with_feedforward(scenario, ff_of(g));
    let stage = TuneConfig {
        generations: config.generations.div_ceil(2),
        fitness: Some(config.fitness.unwrap_or(Fitness::QMaxAndSettling)),
        ..config.clone()
    };
    let mut problem = ServoProblem::new(
        scenario,
        &stage,
        Case::Predictive,
        GenomeLayout::binary_fields(4, 16),
        |g: &[u32]| build(g).ok(),
    )?;
    let references: Vec<FuzzyController> = std::iter::once((RuleTable::paper(), Gains::UNIT))
        .chain(config.starts.iter().copied())
        .filter_map(|(r, g)| FuzzyController::with_rules(scenario, &r, g).ok())
        .collect();
    for (k, m) in problem.motions.iter().enumerate() {
        let best = references
            .iter()
            .map(|c| score(&mut c.clone(), m, scenario).steady_state_px)
            .fold(f64::INFINITY, f64::min);
        problem.steady_state_cap[k] = (0.4 * best).max(1e-6);
    }
    problem.set_noisy_reference(references);
    let genome = |f: Feedforward| {
        vec![
            gene_from_gain(f.plant_compensation),
            gene_from_gain(f.velocity_lead),
            gene_from_smoothing(f.velocity_smoothing),
            gene_from_smoothing(f.error_integral),
        ]
    };
    let tuned = base.feedforward();
    let known = vec![
        genome(tuned),
        genome(SMOOTHED_MODEL),
        genome(Feedforward {
            velocity_smoothing: SMOOTHED_MODEL.velocity_smoothing,
            error_integral: SMOOTHED_MODEL.error_integral,
            ..tuned
        }),
    ];
    let ga = GaConfig::default()
        .crossover(Crossover::TwoPoint)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 64.0);
    let second = run_ga(problem, &stage, ga, known, &mut |_| {}, |g| build(g))?;
    let odd = RuleTable::ODD_GENES;
    let mut genome = first.genome[..odd + 6].to_vec();
    genome.extend(&second.genome);
    let mut history = first.history;
    history.extend(second.history);
    let mut best = first.best_q_per_generation;
    best.extend(second.best_q_per_generation);
    Ok(Tuned {
        controller: second.controller,
        genome,
        q: second.q,
        initial_q: first.initial_q,
        fitness: second.fitness,
        figure: second.figure,
        initial_figure: first.initial_figure,
        best_q_per_generation: best,
        history,
        evaluations: first.evaluations + second.evaluations,
    })
}

/// [`tune_membership`] (`feedforward` false) or [`tune_predictive`] (true).
fn tune_sets(
    scenario: &Scenario,
    config: &TuneConfig,
    feedforward: bool,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    scenario.validate()?;
    let vars = Variables::new(scenario)?;
    let e = vars.error_range_px();
    let odd = RuleTable::ODD_GENES;
    let decode = |g: &[u32]| -> Result<(RuleTable, Gains, [f64; 3], Feedforward), Error> {
        let ff = if feedforward {
            Feedforward {
                plant_compensation: gain_from_gene(g[odd + 6]),
                velocity_lead: gain_from_gene(g[odd + 7]),
                ..Feedforward::NONE
            }
        } else {
            Feedforward::NONE
        };
        Ok((
            RuleTable::from_odd_genes(&g[..odd])?,
            gains_from_genes(&g[odd..odd + 3]),
            peaks_from_genes(e, &g[odd + 3..odd + 6]),
            ff,
        ))
    };
    let build = |g: &[u32]| -> Result<FuzzyController, Error> {
        let (rules, gains, peaks, ff) = decode(g)?;
        let engine = vars.engine_with_error_peaks(&rules, peaks)?;
        let c = FuzzyController::from_parts(Arc::new(engine), gains, rules);
        if ff == Feedforward::NONE {
            Ok(c)
        } else {
            c.with_feedforward(scenario, ff)
        }
    };
    let mut genes = vec![Gene::Integer { count: 7 }; odd];
    genes.extend([Gene::Bits { width: 16 }; 6]);
    if feedforward {
        genes.extend([Gene::Bits { width: 16 }; 2]);
    }
    let case = if feedforward {
        Case::Predictive
    } else {
        Case::Both
    };
    let mut problem = ServoProblem::new(
        scenario,
        &TuneConfig {
            fitness: Some(config.fitness.unwrap_or(Fitness::QMaxAndSettling)),
            ..config.clone()
        },
        case,
        GenomeLayout::new(genes),
        |g: &[u32]| build(g).ok(),
    )?;
    let even = genes_from_peaks(e, [e / 3.0, 2.0 * e / 3.0, e]);
    let genome = |r: &RuleTable, g: Gains, ff: Option<Feedforward>| -> Vec<u32> {
        let mut v = r.odd_genes().to_vec();
        v.extend(genes_from_gains(g));
        v.extend(even);
        if let Some(ff) = ff {
            v.extend([
                gene_from_gain(ff.plant_compensation),
                gene_from_gain(ff.velocity_lead),
            ]);
        }
        v
    };
    let mut bases = vec![(RuleTable::paper(), Gains::UNIT)];
    bases.extend(config.starts.iter().copied());
    let known: Vec<Vec<u32>> = if feedforward {
        bases
            .iter()
            .flat_map(|(r, g)| {
                [Feedforward::NONE, Feedforward::MODEL].map(|ff| genome(r, *g, Some(ff)))
            })
            .collect()
    } else {
        bases.iter().map(|(r, g)| genome(r, *g, None)).collect()
    };
    // The steady-state cap: the best start's error on each motion (never below 1e-6 px, where
    // every stable row sits on a step), so the search trades nothing of it for settling.
    for (k, m) in problem.motions.iter().enumerate() {
        let best = known
            .iter()
            .filter_map(|g| build(g).ok())
            .map(|mut c| score(&mut c, m, scenario).steady_state_px)
            .fold(f64::INFINITY, f64::min);
        problem.steady_state_cap[k] = best.max(1e-6);
    }
    let rate = if feedforward { 1.0 / 84.0 } else { 1.0 / 66.0 };
    let ga = GaConfig::default()
        .crossover(Crossover::Uniform)
        .mutation(Mutation::BitFlip)
        .mutation_rate(rate);
    run_ga(problem, config, ga, known, &mut on_generation, build)
}

/// Beyond the paper: the PID baseline (kp, ki, kd, kff as 16-bit genes on [0, 2], as Case IV's
/// gains), generation 0 holding Case I (kp = 0.15) and Case I with unit feed-forward.
/// Two-point crossover, bit-flip mutation at 1/64 per bit.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_pid(
    scenario: &Scenario,
    config: &TuneConfig,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<Pid>, Error> {
    let decode = |g: &[u32]| {
        Pid::new(
            gain_from_gene(g[0]),
            gain_from_gene(g[1]),
            gain_from_gene(g[2]),
            gain_from_gene(g[3]),
        )
    };
    let problem = ServoProblem::new(
        scenario,
        config,
        Case::Pid,
        GenomeLayout::binary_fields(4, 16),
        |g: &[u32]| decode(g).ok(),
    )?;
    let k = gene_from_gain(crate::Proportional::PAPER_K);
    let known = vec![vec![k, 0, 0, 0], vec![k, 0, 0, gene_from_gain(1.0)]];
    let ga = GaConfig::default()
        .crossover(Crossover::TwoPoint)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 64.0);
    run_ga(problem, config, ga, known, &mut on_generation, decode)
}

/// Tunes `case` (rules, gains, both or predictive: the cases whose result is a fuzzy controller
/// that saves as FLL).
///
/// # Errors
/// [`Error::InvalidParameter`] for `Case::Pid` (use [`tune_pid`]), an invalid scenario or budget.
pub fn tune(
    case: Case,
    scenario: &Scenario,
    config: &TuneConfig,
    on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    match case {
        Case::Rules => tune_rules(scenario, config, on_generation),
        Case::Gains => tune_gains(scenario, config, on_generation),
        Case::Both => tune_both(scenario, config, on_generation),
        Case::Predictive => tune_predictive(scenario, config, on_generation),
        Case::Pid => Err(Error::invalid(
            "case",
            "a PID is not a fuzzy controller: use tune_pid",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> TuneConfig {
        TuneConfig {
            population: 16,
            generations: 8,
            ..TuneConfig::default()
        }
    }

    #[test]
    fn gain_genes_follow_the_paper_step() {
        assert_eq!(gain_from_gene(32768), 1.0);
        assert_eq!(gain_from_gene(0), 0.0);
        assert_eq!(gain_from_gene(65535), 2.0 - 2.0 / 65536.0);
        assert!((gain_from_gene(1) - 3.0517578e-5).abs() < 1e-12);
        for g in [0u32, 1, 4915, 32768, 65535] {
            assert_eq!(gene_from_gain(gain_from_gene(g)), g);
        }
    }

    #[test]
    fn tuning_never_loses_the_starting_point_and_is_thread_count_independent() {
        let s = Scenario::default();
        for case in [Case::Rules, Case::Gains, Case::Both, Case::Predictive] {
            let a = tune(case, &s, &small(), |_| {}).unwrap();
            assert_eq!(a.fitness, case.default_fitness());
            assert!(
                a.figure <= a.initial_figure,
                "{case:?}: {} > {}",
                a.figure,
                a.initial_figure
            );
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap()
                .install(|| tune(case, &s, &small(), |_| {}).unwrap());
            assert_eq!(a.genome, one.genome, "{case:?}");
            assert_eq!(a.q, one.q);
            assert_eq!(a.best_q_per_generation.len(), 8);
        }
        let p = tune_pid(&s, &small(), |_| {}).unwrap();
        assert!(p.q <= p.initial_q);
        let both = tune_both(&s, &small(), |_| {}).unwrap();
        assert!(both.controller.rules().is_some_and(RuleTable::is_odd));
    }

    #[test]
    fn on_q_alone_the_symmetric_rules_and_gains_return_case_iv() {
        // The claim of the notes: with the paper's figure the odd-symmetric search finds nothing
        // better than Case IV's gains (the step reads one column, where the best map is linear);
        // the max-error figure is what moves it.
        let s = Scenario::default();
        let config = TuneConfig::default();
        let gains = tune_gains(&s, &config, |_| {}).unwrap();
        let on_q = TuneConfig {
            fitness: Some(Fitness::Q),
            starts: vec![(RuleTable::paper(), gains.controller.gains())],
            ..config.clone()
        };
        let both = tune_both(&s, &on_q, |_| {}).unwrap();
        assert!(
            (both.q - gains.q).abs() < 0.01 * gains.q,
            "{} vs {}",
            both.q,
            gains.q
        );
        let step = |c: &mut FuzzyController| {
            let r = crate::simulate(c, Motion::Step, &s).unwrap();
            crate::metrics(&r, &s).max_error_px
        };
        let mut on_q_controller = both.controller;
        let on_max = tune_both(
            &s,
            &TuneConfig {
                fitness: None,
                ..on_q
            },
            |_| {},
        )
        .unwrap();
        let mut on_max_controller = on_max.controller;
        let mut case_iv = gains.controller;
        assert!(step(&mut on_q_controller) > step(&mut on_max_controller) + 0.5);
        assert!(step(&mut case_iv) > step(&mut on_max_controller) + 0.5);
    }

    #[test]
    fn membership_tuning_keeps_ordered_sets_and_is_thread_count_independent() {
        let s = Scenario::default();
        let e = 160.0;
        for g in [[0u32, 0, 0], [65535, 65535, 65535], [1, 40000, 7]] {
            let [p1, p2, p3] = peaks_from_genes(e, &g);
            assert!(0.0 < p1 && p1 < p2 && p2 < p3 && p3 <= e, "{g:?}");
        }
        let even = peaks_from_genes(e, &genes_from_peaks(e, [e / 3.0, 2.0 * e / 3.0, e]));
        for (p, q) in even.iter().zip([e / 3.0, 2.0 * e / 3.0, e]) {
            assert!((p - q).abs() < 0.01, "{even:?}");
        }
        let a = tune_membership(&s, &small(), |_| {}).unwrap();
        assert_eq!(a.fitness, Fitness::QMaxAndSettling);
        assert!(a.figure <= a.initial_figure);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| tune_membership(&s, &small(), |_| {}).unwrap());
        assert_eq!(a.genome, one.genome);
        assert!(a.controller.rules().is_some_and(RuleTable::is_odd));
        let fll = a.controller.to_fll().unwrap();
        let mut back = FuzzyController::from_fll(&fll).unwrap();
        let mut c = a.controller.clone();
        let r = |c: &mut FuzzyController| crate::simulate(c, Motion::Step, &s).unwrap().error_px;
        let (x, y) = (r(&mut c), r(&mut back));
        assert!(x.iter().zip(&y).all(|(p, q)| (p[0] - q[0]).abs() < 1e-6));
    }

    #[test]
    fn predictive_tuning_saves_and_loads_with_identical_responses() {
        let s = Scenario::default();
        let t = tune_predictive(&s, &small(), |_| {}).unwrap();
        assert_eq!(t.fitness, Fitness::QMaxAndSettling);
        assert!(t.figure <= t.initial_figure);
        assert!(t.controller.rules().is_some_and(RuleTable::is_odd));
        let mut c = t.controller.clone();
        let mut back = FuzzyController::from_fll(&c.to_fll().unwrap()).unwrap();
        assert_eq!(back.feedforward(), c.feedforward());
        for m in Motion::ALL {
            let x = crate::simulate(&mut c, m, &s).unwrap().error_px;
            let y = crate::simulate(&mut back, m, &s).unwrap().error_px;
            assert_eq!(x.len(), y.len());
            for (p, q) in x.iter().zip(&y) {
                assert!(
                    (p[0] - q[0]).abs() < 1e-6 && (p[1] - q[1]).abs() < 1e-6,
                    "{m}"
                );
            }
        }
    }

    #[test]
    fn the_robust_stage_is_quieter_under_noise_and_thread_count_independent() {
        let s = Scenario::default();
        let plain = tune_predictive(&s, &small(), |_| {}).unwrap();
        let robust_config = TuneConfig {
            training_noise_px: Some(0.5),
            ..small()
        };
        let robust = tune_predictive(&s, &robust_config, |_| {}).unwrap();
        let serial = tune_predictive(
            &s,
            &TuneConfig {
                parallel: false,
                ..robust_config.clone()
            },
            |_| {},
        )
        .unwrap();
        assert_eq!(robust.genome, serial.genome);
        assert_eq!(robust.figure, serial.figure);
        // the fuzzy part is the first stage's; only the feed-forward moved
        let odd = RuleTable::ODD_GENES;
        assert_eq!(robust.genome[..odd + 6], plain.genome[..odd + 6]);
        assert_eq!(robust.genome.len(), odd + 10);
        assert_eq!(
            robust.history.len(),
            plain.history.len() + small().generations.div_ceil(2)
        );
        // on the scenario's own noise stream (not a training realisation)
        let noisy = Scenario {
            noise_px: 0.5,
            ..s.clone()
        };
        let q = |c: &FuzzyController, m: Motion| {
            crate::metrics(&crate::simulate(&mut c.clone(), m, &noisy).unwrap(), &noisy).q
        };
        for m in [Motion::Step, Motion::Ramp] {
            assert!(
                q(&robust.controller, m) < q(&plain.controller, m),
                "{m}: {} vs {}",
                q(&robust.controller, m),
                q(&plain.controller, m)
            );
        }
        let f = robust.controller.feedforward();
        assert!(
            f.velocity_smoothing > 0.0 || f.error_integral > 0.0,
            "{f:?}"
        );
        assert!(tune_predictive(
            &s,
            &TuneConfig {
                training_noise_px: Some(f64::NAN),
                ..small()
            },
            |_| {}
        )
        .is_err());
    }

    #[test]
    fn bad_budgets_are_errors() {
        let s = Scenario::default();
        let c = TuneConfig {
            motions: vec![],
            ..small()
        };
        assert!(tune_gains(&s, &c, |_| {}).is_err());
        let c = TuneConfig {
            population: 1,
            ..small()
        };
        assert!(tune_rules(&s, &c, |_| {}).is_err());
        assert!(tune(Case::Pid, &s, &small(), |_| {}).is_err());
        assert!(tune_predictive(
            &s,
            &TuneConfig {
                generations: 0,
                ..small()
            },
            |_| {}
        )
        .is_err());
        assert_eq!("predictive".parse::<Case>().unwrap(), Case::Predictive);
        assert!("fast".parse::<Case>().is_err());
    }
}
