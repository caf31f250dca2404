//! GA tuning (§4.4, Fig. 14): the Pittsburgh rule base (Case III), the scaling gains (Case IV),
//! both together and a PID baseline, each maximising −q (eq. 23) over the training motions.

use crate::controller::{Controller, FuzzyController, Gains, Pid, RuleTable};
use crate::paper::Variables;
use crate::scenario::{Motion, Scenario};
use crate::simulate::{q_squared, Prepared};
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
    /// Beyond the paper: the 28 consequents and the three gains in one chromosome.
    Both,
    /// Beyond the paper: a PID with velocity feed-forward, four 16-bit gains.
    Pid,
}

impl Case {
    /// The name the CLI and Python use.
    pub fn name(self) -> &'static str {
        match self {
            Case::Rules => "rules",
            Case::Gains => "gains",
            Case::Both => "both",
            Case::Pid => "pid",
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
            _ => Err(Error::invalid(
                "case",
                format!("unknown case '{s}': expected rules, gains, both or pid"),
            )),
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
    /// Extra known starting points for generation 0, besides the hand-tuned controller
    /// (Table 2, unit gains) that always comes first: the rule part is used by `rules`, the gain
    /// part by `gains`, both by `both`; ignored by `pid`.
    pub starts: Vec<(RuleTable, Gains)>,
}

impl Default for TuneConfig {
    fn default() -> Self {
        Self {
            population: 50,
            generations: 100,
            seed: 0,
            motions: vec![Motion::Step, Motion::Ramp],
            parallel: true,
            starts: Vec::new(),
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
    /// Best q of each generation.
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
/// every training motion, return −q.
struct ServoProblem<'a, B> {
    layout: GenomeLayout,
    scenario: &'a Scenario,
    motions: Vec<Prepared>,
    build: B,
}

impl<B> std::fmt::Debug for ServoProblem<'_, B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServoProblem")
            .field("layout", &self.layout)
            .finish_non_exhaustive()
    }
}

impl<B, C> ServoProblem<'_, B>
where
    B: Fn(&[u32]) -> Option<C> + Sync,
    C: Controller,
{
    fn q(&self, genome: &[u32]) -> f64 {
        let Some(mut c) = (self.build)(genome) else {
            return f64::INFINITY;
        };
        self.motions
            .iter()
            .map(|m| q_squared(&mut c, m, self.scenario))
            .sum::<f64>()
            .sqrt()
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
        -self.q(genome)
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
    Ok(config
        .motions
        .iter()
        .map(|&m| Prepared::new(scenario, m))
        .collect())
}

/// What one GA run hands back: the best genome, its fitness q, the initial best q, the
/// per-generation record and the number of fitness evaluations.
type GaRun = (Vec<u32>, f64, f64, Vec<GenerationRecord>, u64);

fn run_ga<B, C>(
    problem: &ServoProblem<'_, B>,
    config: &TuneConfig,
    ga: GaConfig,
    known: Vec<Vec<u32>>,
    on_generation: &mut dyn FnMut(&Generation<'_>),
) -> Result<GaRun, Error>
where
    B: Fn(&[u32]) -> Option<C> + Sync,
    C: Controller,
{
    let mut known = known;
    known.truncate(config.population);
    let initial_q = problem.q(&known[0]);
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
    Ok((
        outcome.best_genome,
        -outcome.best_fitness,
        initial_q,
        outcome.history,
        outcome.evaluations,
    ))
}

fn finish<C>(controller: C, (genome, q, initial_q, history, evaluations): GaRun) -> Tuned<C> {
    Tuned {
        controller,
        genome,
        q,
        initial_q,
        best_q_per_generation: history.iter().map(|r| -r.best).collect(),
        history,
        evaluations,
    }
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
    let motions = check(scenario, config)?;
    let vars = Variables::new(scenario)?;
    let build = |g: &[u32]| -> Option<FuzzyController> {
        let rules = RuleTable::from_genes(g).ok()?;
        let engine = vars.engine(&rules).ok()?;
        Some(FuzzyController::from_parts(
            Arc::new(engine),
            Gains::UNIT,
            rules,
        ))
    };
    let problem = ServoProblem {
        layout: GenomeLayout::bounded_integers(RuleTable::GENES, 7)?,
        scenario,
        motions,
        build,
    };
    let mut known = vec![RuleTable::paper().genes().to_vec()];
    known.extend(config.starts.iter().map(|(r, _)| r.genes().to_vec()));
    let ga = GaConfig::default()
        .crossover(Crossover::Uniform)
        .mutation(Mutation::RandomReset)
        .mutation_rate(1.0 / 28.0);
    let out = run_ga(&problem, config, ga, known, &mut on_generation)?;
    let rules = RuleTable::from_genes(&out.0)?;
    let controller = FuzzyController::with_rules(scenario, &rules, Gains::UNIT)?;
    Ok(finish(controller, out))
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
    let motions = check(scenario, config)?;
    let base = FuzzyController::paper(scenario)?;
    let build = |g: &[u32]| base.with_gains(gains_from_genes(g)).ok();
    let problem = ServoProblem {
        layout: GenomeLayout::binary_fields(3, 16)?,
        scenario,
        motions,
        build,
    };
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
    let out = run_ga(&problem, config, ga, known, &mut on_generation)?;
    let controller = base.with_gains(gains_from_genes(&out.0))?;
    Ok(finish(controller, out))
}

/// Beyond the paper: the 28 consequents and the 3 gains in one chromosome (31 genes), generation
/// 0 holding Table 2 with unit gains (and `config.starts`). Uniform crossover; bit-flip mutation
/// at 1/76 per locus (a gain's bits, a consequent reset).
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario or budget.
pub fn tune_both(
    scenario: &Scenario,
    config: &TuneConfig,
    mut on_generation: impl FnMut(&Generation<'_>),
) -> Result<Tuned<FuzzyController>, Error> {
    let motions = check(scenario, config)?;
    let vars = Variables::new(scenario)?;
    let build = |g: &[u32]| -> Option<FuzzyController> {
        let rules = RuleTable::from_genes(&g[..28]).ok()?;
        let engine = vars.engine(&rules).ok()?;
        Some(FuzzyController::from_parts(
            Arc::new(engine),
            gains_from_genes(&g[28..]),
            rules,
        ))
    };
    let mut genes = vec![Gene::Integer { count: 7 }; RuleTable::GENES];
    genes.extend([Gene::Bits { width: 16 }; 3]);
    let problem = ServoProblem {
        layout: GenomeLayout::new(genes)?,
        scenario,
        motions,
        build,
    };
    let genome = |r: &RuleTable, g: Gains| -> Vec<u32> {
        let mut v = r.genes().to_vec();
        v.extend(genes_from_gains(g));
        v
    };
    let mut known = vec![genome(&RuleTable::paper(), Gains::UNIT)];
    known.extend(config.starts.iter().map(|(r, g)| genome(r, *g)));
    let ga = GaConfig::default()
        .crossover(Crossover::Uniform)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 76.0);
    let out = run_ga(&problem, config, ga, known, &mut on_generation)?;
    let rules = RuleTable::from_genes(&out.0[..28])?;
    let controller = FuzzyController::with_rules(scenario, &rules, gains_from_genes(&out.0[28..]))?;
    Ok(finish(controller, out))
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
    let motions = check(scenario, config)?;
    let decode = |g: &[u32]| {
        Pid::new(
            gain_from_gene(g[0]),
            gain_from_gene(g[1]),
            gain_from_gene(g[2]),
            gain_from_gene(g[3]),
        )
    };
    let build = |g: &[u32]| decode(g).ok();
    let problem = ServoProblem {
        layout: GenomeLayout::binary_fields(4, 16)?,
        scenario,
        motions,
        build,
    };
    let k = gene_from_gain(crate::Proportional::PAPER_K);
    let known = vec![vec![k, 0, 0, 0], vec![k, 0, 0, gene_from_gain(1.0)]];
    let ga = GaConfig::default()
        .crossover(Crossover::TwoPoint)
        .mutation(Mutation::BitFlip)
        .mutation_rate(1.0 / 64.0);
    let out = run_ga(&problem, config, ga, known, &mut on_generation)?;
    let controller = decode(&out.0)?;
    Ok(finish(controller, out))
}

/// Tunes `case` (rules, gains or both: the cases whose result is a fuzzy controller that saves
/// as FLL).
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
        for case in [Case::Rules, Case::Gains, Case::Both] {
            let a = tune(case, &s, &small(), |_| {}).unwrap();
            assert!(a.q <= a.initial_q, "{case:?}: {} > {}", a.q, a.initial_q);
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
        assert!("fast".parse::<Case>().is_err());
    }
}
