//! The generational loop: evaluate, record, stop or breed.

use crate::genome::GenomeLayout;
use crate::operators::{self, Chance, CrossoverPlan, MutationPlan, Selection};
use crate::operators::{Crossover, Mutation};
use crate::Error;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::ops::{ControlFlow, Range};
use std::time::Instant;

/// What the GA optimises: a genome layout and a fitness to **maximise**.
///
/// `fitness` must be a pure function of the genome (the engine caches it per individual and may
/// call it from several threads). Return `f64::NEG_INFINITY` (or any very low value) for an
/// infeasible genome; NaN is treated as `-∞`.
pub trait Problem: Sync {
    /// The genes of every genome.
    fn layout(&self) -> &GenomeLayout;

    /// The fitness of `genome` (higher is better).
    fn fitness(&self, genome: &[u32]) -> f64;

    /// Fill `genome` with a member of the initial population. The default draws every gene
    /// uniformly; override it to seed the population with feasible or informed genomes (the
    /// circle detector draws three edge points near one another).
    fn initialize(&self, rng: &mut ChaCha8Rng, genome: &mut [u32]) {
        self.layout().randomize(rng, genome);
    }
}

/// A [`Problem`] from a layout and a closure.
///
/// ```
/// use genetic::{evolve, FnProblem, GaConfig, GenomeLayout};
/// // Maximise the number of ones in 32 bits.
/// let problem = FnProblem::new(GenomeLayout::binary_fields(1, 32)?, |g: &[u32]| {
///     f64::from(g[0].count_ones())
/// });
/// let outcome = evolve(&problem, &GaConfig::default().seed(7).target_fitness(32.0))?;
/// assert_eq!(outcome.best_fitness, 32.0);
/// # Ok::<(), genetic::Error>(())
/// ```
pub struct FnProblem<F> {
    layout: GenomeLayout,
    fitness: F,
}

impl<F: Fn(&[u32]) -> f64 + Sync> FnProblem<F> {
    /// Wrap `fitness` over genomes of `layout`.
    pub fn new(layout: GenomeLayout, fitness: F) -> Self {
        Self { layout, fitness }
    }
}

impl<F> std::fmt::Debug for FnProblem<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnProblem")
            .field("layout", &self.layout)
            .finish_non_exhaustive()
    }
}

impl<F: Fn(&[u32]) -> f64 + Sync> Problem for FnProblem<F> {
    fn layout(&self) -> &GenomeLayout {
        &self.layout
    }
    fn fitness(&self, genome: &[u32]) -> f64 {
        (self.fitness)(genome)
    }
}

/// The GA's parameters. Build with [`GaConfig::default`] and the by-value setters.
#[derive(Debug, Clone, PartialEq)]
pub struct GaConfig {
    /// Individuals per generation, ≥ 2. The default is 64.
    pub population_size: usize,
    /// Stop after this many generations (the initial population is generation 0), ≥ 1.
    /// The default is 100.
    pub max_generations: usize,
    /// The best `elitism` individuals are copied unchanged into the next generation
    /// (0 ..= population_size). The default is 2.
    pub elitism: usize,
    /// Parent selection. The default is a tournament of 2.
    pub selection: Selection,
    /// Recombination. The default is [`Crossover::Uniform`].
    pub crossover: Crossover,
    /// Probability a pair of parents is recombined rather than copied, in [0, 1].
    /// The default is 0.9.
    pub crossover_rate: f64,
    /// Mutation operator. The default is [`Mutation::RandomReset`].
    pub mutation: Mutation,
    /// Per-locus mutation probability (per bit for [`Mutation::BitFlip`] on binary fields, per
    /// gene otherwise), in [0, 1]. The default is 0.05.
    pub mutation_rate: f64,
    /// Stop as soon as an individual's fitness is ≥ this. With a target, each generation is
    /// made and evaluated in waves of [`TARGET_WAVE`] individuals, in index order, and the run
    /// stops after the wave that reaches it: the individuals after that wave are never
    /// evaluated (nor, in generation 0, drawn), and the last generation's record covers the
    /// evaluated ones. The waves are the same on one thread or many. The default is `None`.
    pub target_fitness: Option<f64>,
    /// Stop when the best fitness has not improved (by more than `stall_tolerance`) for this many
    /// generations. The default is `None`.
    pub stall_generations: Option<usize>,
    /// An improvement of the best fitness by at most this much counts as no improvement for
    /// `stall_generations` (≥ 0). The default is `1e-12`.
    pub stall_tolerance: f64,
    /// Evaluate fitness on the rayon thread pool when a generation is worth it: the engine times
    /// the first fitness call of each generation and stays sequential when the generation would
    /// take less than about 50 µs (fork-join costs more than it saves there). Results are
    /// identical either way. The default is `true`.
    pub parallel: bool,
    /// Seed of every random draw. The default is 0.
    pub seed: u64,
    /// Known genomes placed first in generation 0 (a hand-tuned design, unit gains), in order;
    /// the rest of generation 0 comes from [`Problem::initialize`] as usual. At most
    /// `population_size`, each valid for the problem's layout. The default is none.
    pub initial_genomes: Vec<Vec<u32>>,
}

impl Default for GaConfig {
    fn default() -> Self {
        Self {
            population_size: 64,
            max_generations: 100,
            elitism: 2,
            selection: Selection::Tournament { size: 2 },
            crossover: Crossover::Uniform,
            crossover_rate: 0.9,
            mutation: Mutation::RandomReset,
            mutation_rate: 0.05,
            target_fitness: None,
            stall_generations: None,
            stall_tolerance: 1e-12,
            parallel: true,
            seed: 0,
            initial_genomes: Vec::new(),
        }
    }
}

macro_rules! setter {
    ($(#[$doc:meta])* $name:ident: $ty:ty) => {
        $(#[$doc])*
        #[must_use]
        pub fn $name(mut self, $name: $ty) -> Self {
            self.$name = $name;
            self
        }
    };
}

impl GaConfig {
    setter!(/// Set [`GaConfig::population_size`].
        population_size: usize);
    setter!(/// Set [`GaConfig::max_generations`].
        max_generations: usize);
    setter!(/// Set [`GaConfig::elitism`].
        elitism: usize);
    setter!(/// Set [`GaConfig::selection`].
        selection: Selection);
    setter!(/// Set [`GaConfig::crossover`].
        crossover: Crossover);
    setter!(/// Set [`GaConfig::crossover_rate`].
        crossover_rate: f64);
    setter!(/// Set [`GaConfig::mutation`].
        mutation: Mutation);
    setter!(/// Set [`GaConfig::mutation_rate`].
        mutation_rate: f64);
    setter!(/// Set [`GaConfig::stall_tolerance`].
        stall_tolerance: f64);
    setter!(/// Set [`GaConfig::parallel`].
        parallel: bool);
    setter!(/// Set [`GaConfig::seed`].
        seed: u64);
    setter!(/// Set [`GaConfig::initial_genomes`].
        initial_genomes: Vec<Vec<u32>>);

    /// Set [`GaConfig::target_fitness`].
    #[must_use]
    pub fn target_fitness(mut self, target: f64) -> Self {
        self.target_fitness = Some(target);
        self
    }

    /// Set [`GaConfig::stall_generations`].
    #[must_use]
    pub fn stall_generations(mut self, generations: usize) -> Self {
        self.stall_generations = Some(generations);
        self
    }

    /// Check every field against its documented range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), Error> {
        if self.population_size < 2 {
            return Err(Error::invalid(
                "population_size",
                format!("must be >= 2, got {}", self.population_size),
            ));
        }
        if self.max_generations < 1 {
            return Err(Error::invalid("max_generations", "must be >= 1, got 0"));
        }
        if self.elitism > self.population_size {
            return Err(Error::invalid(
                "elitism",
                format!(
                    "must be <= population_size ({}), got {}",
                    self.population_size, self.elitism
                ),
            ));
        }
        if let Selection::Tournament { size: 0 } = self.selection {
            return Err(Error::invalid("selection", "a tournament needs size >= 1"));
        }
        for (name, p) in [
            ("crossover_rate", self.crossover_rate),
            ("mutation_rate", self.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(Error::invalid(
                    name,
                    format!("must be a probability in [0, 1], got {p}"),
                ));
            }
        }
        if self.stall_tolerance.is_nan() || self.stall_tolerance < 0.0 {
            return Err(Error::invalid(
                "stall_tolerance",
                format!("must be >= 0, got {}", self.stall_tolerance),
            ));
        }
        if self.target_fitness.is_some_and(f64::is_nan) {
            return Err(Error::invalid("target_fitness", "must not be NaN"));
        }
        if self.initial_genomes.len() > self.population_size {
            return Err(Error::invalid(
                "initial_genomes",
                format!(
                    "at most population_size ({}) known genomes, got {}",
                    self.population_size,
                    self.initial_genomes.len()
                ),
            ));
        }
        Ok(())
    }
}

/// Statistics of one generation, after its fitness evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationRecord {
    /// Generation number; 0 is the initial population.
    pub generation: usize,
    /// Best fitness in this generation.
    pub best: f64,
    /// Mean fitness over the individuals with finite fitness (NaN if none).
    pub mean: f64,
    /// Standard deviation of the finite fitnesses (0 if fewer than two).
    pub std: f64,
    /// Genotypic diversity in [0, 1]: the mean fraction of genes in which an individual differs
    /// from this generation's best. 0 means the population has converged to one genome. (Chosen
    /// over pairwise distances because it costs O(population · genes), within the overhead budget.)
    pub diversity: f64,
    /// Fitness evaluations so far, all generations (cached individuals are not re-evaluated).
    pub evaluations: u64,
}

/// What the per-generation callback of [`evolve_observed`] sees.
#[derive(Debug, Clone, Copy)]
pub struct Generation<'a> {
    /// The generation's statistics.
    pub record: &'a GenerationRecord,
    /// The fittest genome of this generation (fitness `record.best`; ties: the first).
    pub best_genome: &'a [u32],
    /// The fittest genome of the run so far.
    pub run_best_genome: &'a [u32],
    /// Its fitness.
    pub run_best_fitness: f64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// `max_generations` generations were evaluated.
    MaxGenerations,
    /// The best fitness reached `target_fitness`.
    TargetFitness,
    /// The best fitness did not improve for `stall_generations` generations.
    Stalled,
    /// The callback returned [`ControlFlow::Break`].
    Callback,
}

/// The result of [`evolve`].
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The fittest genome seen in the whole run.
    pub best_genome: Vec<u32>,
    /// Its fitness.
    pub best_fitness: f64,
    /// Number of generations evaluated (≥ 1).
    pub generations: usize,
    /// Fitness evaluations in total.
    pub evaluations: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// One record per generation.
    pub history: Vec<GenerationRecord>,
}

/// Run the GA on `problem` with `config`.
///
/// # Errors
/// [`Error::InvalidParameter`] when `config` fails [`GaConfig::validate`].
pub fn evolve<P: Problem>(problem: &P, config: &GaConfig) -> Result<Outcome, Error> {
    evolve_with(problem, config, |_| ControlFlow::Continue(()))
}

/// Run the GA, calling `callback` after every generation's evaluation (for progress bars and
/// convergence plots); returning [`ControlFlow::Break`] stops the run. [`evolve_observed`] also
/// shows the callback the generation's best genome.
///
/// # Errors
/// As [`evolve_observed`].
pub fn evolve_with<P, C>(problem: &P, config: &GaConfig, mut callback: C) -> Result<Outcome, Error>
where
    P: Problem,
    C: FnMut(&GenerationRecord) -> ControlFlow<()>,
{
    evolve_observed(problem, config, |g| callback(g.record))
}

/// Run the GA, calling `callback` with each [`Generation`] (its record and best genome) after
/// its evaluation; returning [`ControlFlow::Break`] stops the run.
///
/// Determinism: generation `g` draws every selection, crossover and mutation from one
/// `ChaCha8Rng` seeded with `config.seed` on stream `g`, in individual order, and fitness is a pure
/// function evaluated into per-individual slots. So the outcome depends on the seed only — not on
/// the number of threads nor on rayon's scheduling. (One stream per generation rather than one per
/// individual: seeding a ChaCha8 generator and filling its first block costs about as much as the
/// whole per-individual budget of 50 ns, and breeding is sequential anyway.)
///
/// Known genomes ([`GaConfig::initial_genomes`]) fill the first slots of generation 0 without
/// consuming random draws, so a run without them is unchanged.
///
/// # Errors
/// [`Error::InvalidParameter`] when `config` fails [`GaConfig::validate`] or a known genome does
/// not fit the problem's layout.
pub fn evolve_observed<P, C>(
    problem: &P,
    config: &GaConfig,
    mut callback: C,
) -> Result<Outcome, Error>
where
    P: Problem,
    C: FnMut(&Generation<'_>) -> ControlFlow<()>,
{
    config.validate()?;
    let layout = problem.layout();
    let len = layout.len();
    if let Some((i, g)) = config
        .initial_genomes
        .iter()
        .enumerate()
        .find(|(_, g)| !layout.is_valid(g))
    {
        return Err(Error::invalid(
            "initial_genomes",
            format!(
                "known genome {i} does not fit the layout ({} genes, each within its range): {g:?}",
                len
            ),
        ));
    }
    let pop = config.population_size;
    let breeder = Breeder {
        config,
        crossover: CrossoverPlan::new(layout, config.crossover),
        crossover_chance: Chance::new(config.crossover_rate),
        mutation: MutationPlan::new(layout, config.mutation, config.mutation_rate),
    };
    let mut current = Population::new(pop, len);
    let mut next = Population::new(pop, len);
    let mut scratch = Scratch {
        wheel: Vec::with_capacity(pop),
        elites: Vec::with_capacity(config.elitism),
        spare: vec![0u32; len],
    };

    // Generation 0 is drawn wave by wave, as it is evaluated: a wave draws the same genomes
    // whether or not the waves after it are drawn, so the population is that of one pass.
    let mut init_rng = generation_rng(config.seed, 0);
    let mut initialize = |genes: &mut [u32], from: usize| {
        for (k, genome) in genes.chunks_exact_mut(len).enumerate() {
            match config.initial_genomes.get(from + k) {
                Some(known) => genome.copy_from_slice(known),
                None => problem.initialize(&mut init_rng, genome),
            }
        }
    };
    let wave = if config.target_fitness.is_some() {
        TARGET_WAVE
    } else {
        pop
    };

    let mut evaluations = 0u64;
    let mut history = Vec::new();
    let mut best_genome = vec![0u32; len];
    let mut best_fitness = f64::NEG_INFINITY;
    let mut since_improvement = 0usize;
    // The best fitness when the stall counter last restarted.
    let mut stall_reference = f64::NEG_INFINITY;
    let mut generation = 0usize;
    let stop_reason = loop {
        // 1. Evaluate the individuals that are not cached, wave by wave (one wave of the
        // whole population without a target); `made` individuals were evaluated.
        let mut made = 0;
        while made < pop {
            let end = (made + wave).min(pop);
            if generation == 0 {
                initialize(&mut current.genes[made * len..end * len], made);
            }
            evaluations += evaluate(problem, &mut current, len, made..end, config.parallel);
            made = end;
            let reached = config
                .target_fitness
                .is_some_and(|t| current.fitness[..end].iter().any(|&f| f >= t));
            if reached {
                break;
            }
        }

        // 2. Record.
        let (record, best_i) = statistics(generation, &current, len, made, evaluations);
        let gen_best = record.best;
        if generation == 0 || gen_best > best_fitness {
            if gen_best > stall_reference + config.stall_tolerance || generation == 0 {
                stall_reference = gen_best;
                since_improvement = 0;
            } else {
                since_improvement += 1;
            }
            best_fitness = gen_best;
            best_genome.copy_from_slice(&current.genes[best_i * len..(best_i + 1) * len]);
        } else {
            since_improvement += 1;
        }
        history.push(record);
        generation += 1;

        // 3. Stop?
        let view = Generation {
            record: &record,
            best_genome: &current.genes[best_i * len..(best_i + 1) * len],
            run_best_genome: &best_genome,
            run_best_fitness: best_fitness,
        };
        if callback(&view).is_break() {
            break StopReason::Callback;
        }
        if config.target_fitness.is_some_and(|t| best_fitness >= t) {
            break StopReason::TargetFitness;
        }
        if config
            .stall_generations
            .is_some_and(|s| since_improvement >= s)
        {
            break StopReason::Stalled;
        }
        if generation >= config.max_generations {
            break StopReason::MaxGenerations;
        }

        // 4. Breed the next generation. The usual short genomes get a copy of the loop with
        // their length fixed at compile time, so copies, comparisons and crossover unroll.
        let mut rng = generation_rng(config.seed, generation as u64);
        let (cur, nxt, scr) = (&current, &mut next, &mut scratch);
        match len {
            1 => breeder.breed(Fixed::<1>, cur, nxt, scr, &mut rng),
            2 => breeder.breed(Fixed::<2>, cur, nxt, scr, &mut rng),
            3 => breeder.breed(Fixed::<3>, cur, nxt, scr, &mut rng),
            4 => breeder.breed(Fixed::<4>, cur, nxt, scr, &mut rng),
            _ => breeder.breed(Dynamic(len), cur, nxt, scr, &mut rng),
        }
        std::mem::swap(&mut current, &mut next);
    };

    Ok(Outcome {
        best_genome,
        best_fitness,
        generations: generation,
        evaluations,
        stop_reason,
        history,
    })
}

/// One generation's genomes (`len` genes each, back to back) and their cached fitness.
struct Population {
    genes: Vec<u32>,
    fitness: Vec<f64>,
    /// Whether `fitness[i]` holds the fitness of genome `i` (false: evaluate it).
    evaluated: Vec<bool>,
    /// Scratch for evaluation: the indices of the individuals to evaluate.
    pending: Vec<usize>,
}

impl Population {
    fn new(pop: usize, len: usize) -> Self {
        Self {
            genes: vec![0u32; pop * len],
            fitness: vec![f64::NEG_INFINITY; pop],
            evaluated: vec![false; pop],
            pending: Vec::with_capacity(pop),
        }
    }
}

/// Buffers reused by every generation's breeding, so a run allocates only at its start.
struct Scratch {
    wheel: Vec<f64>,
    elites: Vec<usize>,
    /// The second child of an odd last pair is bred (its draws keep the stream aligned) and
    /// dropped here.
    spare: Vec<u32>,
}

/// A genome length, either a compile-time constant (so the breeding loop unrolls) or a value.
trait GenomeLen: Copy {
    fn get(self) -> usize;
}

#[derive(Clone, Copy)]
struct Fixed<const N: usize>;

impl<const N: usize> GenomeLen for Fixed<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

#[derive(Clone, Copy)]
struct Dynamic(usize);

impl GenomeLen for Dynamic {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }
}

/// The operators of a run, prepared once.
struct Breeder<'a> {
    config: &'a GaConfig,
    crossover: CrossoverPlan,
    crossover_chance: Chance,
    mutation: MutationPlan,
}

impl Breeder<'_> {
    /// Fill `next` from `cur`: elites first, then children pair by pair, every draw from `rng`
    /// in individual order.
    #[inline(always)]
    fn breed<L: GenomeLen>(
        &self,
        len: L,
        cur: &Population,
        next: &mut Population,
        scratch: &mut Scratch,
        rng: &mut ChaCha8Rng,
    ) {
        let config = self.config;
        let len = len.get();
        let pop = config.population_size;
        let (fitness, evaluated) = (&cur.fitness[..], &cur.evaluated[..]);
        let genome = |i: usize| &cur.genes[i * len..(i + 1) * len];
        if config.selection == Selection::Roulette {
            operators::roulette_wheel(fitness, &mut scratch.wheel);
        }
        let wheel = &scratch.wheel;
        let selection = config.selection;
        select_elites(fitness, config.elitism, &mut scratch.elites);
        let mut filled = 0;
        for &e in &scratch.elites {
            next.genes[filled * len..(filled + 1) * len].copy_from_slice(genome(e));
            next.fitness[filled] = fitness[e];
            next.evaluated[filled] = evaluated[e];
            filled += 1;
        }
        while filled < pop {
            let pa = select(selection, fitness, wheel, rng);
            let pb = select(selection, fitness, wheel, rng);
            let (a, b) = (genome(pa), genome(pb));
            let two = filled + 1 < pop;
            let (c1, tail) = next.genes[filled * len..].split_at_mut(len);
            let c2: &mut [u32] = if two {
                &mut tail[..len]
            } else {
                &mut scratch.spare[..len]
            };
            let crossed = self.crossover_chance.hit(rng);
            if crossed {
                self.crossover.apply(a, b, c1, c2, rng);
            } else {
                c1.copy_from_slice(a);
                c2.copy_from_slice(b);
            }
            self.mutation.apply(c1, rng);
            let parents = ((a, pa), (b, pb));
            let (slot_f, slot_e) = (&mut next.fitness[filled], &mut next.evaluated[filled]);
            inherit(c1, parents, fitness, slot_f, slot_e);
            if two {
                self.mutation.apply(c2, rng);
                let (slot_f, slot_e) = (
                    &mut next.fitness[filled + 1],
                    &mut next.evaluated[filled + 1],
                );
                inherit(c2, parents, fitness, slot_f, slot_e);
            }
            filled += if two { 2 } else { 1 };
        }
    }
}

/// The generator of generation `g`: the run's seed, stream `g`.
fn generation_rng(seed: u64, generation: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(generation);
    rng
}

/// One parent. (A function rather than a closure so it can be forced inline: called twice per
/// pair, a call costs as much as the tournament itself.)
#[inline(always)]
fn select(selection: Selection, fitness: &[f64], wheel: &[f64], rng: &mut ChaCha8Rng) -> usize {
    match selection {
        Selection::Tournament { size } => operators::tournament(fitness, size, rng),
        Selection::Roulette => operators::spin(wheel, rng),
    }
}

/// A parent's genome and index.
type Parent<'a> = (&'a [u32], usize);

/// The fitness cache: a child identical to a parent (first `a`, then `b`) takes that parent's
/// fitness; any other child is marked for evaluation.
///
/// Whether a child equals a parent is close to a coin flip, so this runs without branches: both
/// comparisons in one pass without early exits (an OR of XORs that unrolls for short genomes and
/// vectorises for long ones) and the outcome by selects. A child marked for evaluation gets a
/// placeholder fitness that evaluation overwrites.
#[inline(always)]
fn inherit(
    child: &[u32],
    ((a, pa), (b, pb)): (Parent<'_>, Parent<'_>),
    fitness: &[f64],
    slot_fitness: &mut f64,
    slot_evaluated: &mut bool,
) {
    let (mut diff_a, mut diff_b) = (0u32, 0u32);
    for ((&c, &x), &y) in child.iter().zip(a).zip(b) {
        diff_a |= c ^ x;
        diff_b |= c ^ y;
    }
    // Breeding follows evaluation, so every parent has its fitness: no `evaluated` check.
    let (from_a, from_b) = (diff_a == 0, diff_b == 0);
    *slot_fitness = std::hint::select_unpredictable(from_a, fitness[pa], fitness[pb]);
    *slot_evaluated = from_a | from_b;
}

fn evaluate<P: Problem>(
    problem: &P,
    population: &mut Population,
    len: usize,
    range: Range<usize>,
    parallel: bool,
) -> u64 {
    let Population {
        genes,
        fitness,
        evaluated,
        pending,
    } = population;
    let (genes, fitness, evaluated) = (
        &genes[range.start * len..range.end * len],
        &mut fitness[range.clone()],
        &mut evaluated[range],
    );
    let eval = |(genome, (f, done)): (&[u32], (&mut f64, &mut bool))| {
        if !*done {
            let v = problem.fitness(genome);
            *f = if v.is_nan() { f64::NEG_INFINITY } else { v };
            *done = true;
            1u64
        } else {
            0
        }
    };
    // Sequentially: list the pending individuals first (branch-free), then evaluate the list.
    // Which individuals are cached is close to random, so a test per individual in the loop
    // that calls the fitness would be a coin flip to the branch predictor.
    let mut sequential = |genes: &[u32], fitness: &mut [f64], evaluated: &mut [bool]| -> u64 {
        pending.clear();
        pending.resize(evaluated.len(), 0);
        let mut n = 0;
        for (i, &done) in evaluated.iter().enumerate() {
            pending[n] = i;
            n += usize::from(!done);
        }
        for &i in &pending[..n] {
            let v = problem.fitness(&genes[i * len..(i + 1) * len]);
            fitness[i] = if v.is_nan() { f64::NEG_INFINITY } else { v };
            evaluated[i] = true;
        }
        n as u64
    };
    if !parallel || rayon::current_num_threads() < 2 {
        return sequential(genes, fitness, evaluated);
    }
    let Some(first) = evaluated.iter().position(|done| !done) else {
        return 0;
    };
    // Time the first pending evaluation to decide whether the rest is worth the thread pool:
    // fork-join costs microseconds, far more than a generation of cheap fitness calls. Which
    // way it goes changes only the speed, never a result (fitness goes to per-individual slots).
    let start = Instant::now();
    let one = eval((
        &genes[first * len..(first + 1) * len],
        (&mut fitness[first], &mut evaluated[first]),
    ));
    let rest = first + 1;
    let pending = evaluated[rest..].iter().filter(|done| !**done).count();
    let estimate = start.elapsed().as_nanos() as f64 * pending as f64;
    let (genes, fitness, evaluated) = (
        &genes[rest * len..],
        &mut fitness[rest..],
        &mut evaluated[rest..],
    );
    if estimate < PARALLEL_MIN_NANOS {
        return one + sequential(genes, fitness, evaluated);
    }
    // Tasks of a few individuals at least keep rayon's splitting off the cheap end.
    one + genes
        .par_chunks_exact(len)
        .zip(fitness.par_iter_mut().zip(evaluated.par_iter_mut()))
        .with_min_len(PARALLEL_MIN_CHUNK)
        .map(eval)
        .sum::<u64>()
}

/// Individuals per wave of a run with a target fitness (see [`GaConfig::target_fitness`]): a
/// constant, so that which individuals are evaluated does not depend on the threads.
pub const TARGET_WAVE: usize = 8;

/// Below this estimated sequential evaluation time of a generation, evaluate sequentially.
const PARALLEL_MIN_NANOS: f64 = 50_000.0;
/// Fewest individuals per rayon task.
const PARALLEL_MIN_CHUNK: usize = 4;

/// Indices of the `k` fittest, best first (ties: lower index first). O(population · k): `k` is small.
fn select_elites(fitness: &[f64], k: usize, out: &mut Vec<usize>) {
    out.clear();
    if k == 0 {
        return;
    }
    // Once `k` are held, most individuals are no better than the last of them: one compare.
    let mut last_kept = f64::NEG_INFINITY;
    for (i, &f) in fitness.iter().enumerate() {
        let full = out.len() == k;
        if full && f <= last_kept {
            continue;
        }
        let pos = out.partition_point(|&j| fitness[j] >= f);
        if pos < k {
            if full {
                out.pop();
            }
            out.insert(pos, i);
            if let Some(&j) = out.last() {
                last_kept = fitness[j];
            }
        }
    }
}

/// The generation's record and the index of its best individual.
fn statistics(
    generation: usize,
    population: &Population,
    len: usize,
    made: usize,
    evaluations: u64,
) -> (GenerationRecord, usize) {
    let (genes, fitness) = (&population.genes[..made * len], &population.fitness[..made]);
    // One pass for the best, the count and the sum; the variance needs the mean, so a second.
    let (mut best_i, mut best, mut n, mut sum) = (0usize, f64::NEG_INFINITY, 0usize, 0.0);
    for (i, &f) in fitness.iter().enumerate() {
        if f > best {
            (best_i, best) = (i, f);
        }
        if f.is_finite() {
            n += 1;
            sum += f;
        }
    }
    let mean = if n > 0 { sum / n as f64 } else { f64::NAN };
    let mut sum_sq = 0.0;
    for &f in fitness {
        if f.is_finite() {
            sum_sq += (f - mean) * (f - mean);
        }
    }
    let std = if n > 1 {
        (sum_sq / n as f64).sqrt()
    } else {
        0.0
    };
    let best = &genes[best_i * len..(best_i + 1) * len];
    let differing = differing_genes(genes, best);
    let record = GenerationRecord {
        generation,
        best: fitness[best_i],
        mean,
        std,
        diversity: differing as f64 / genes.len() as f64,
        evaluations,
    };
    (record, best_i)
}

/// Genes (over all genomes) differing from the same gene of `best`.
fn differing_genes(genes: &[u32], best: &[u32]) -> usize {
    let len = best.len();
    let count = |g: &[u32], b: &[u32]| -> usize {
        // A sum of 0/1 rather than `filter().count()`: it vectorises.
        g.iter()
            .zip(b)
            .map(|(x, y)| u32::from(x != y) as usize)
            .sum()
    };
    if len > 16 {
        return genes.chunks_exact(len).map(|g| count(g, best)).sum();
    }
    // Short genomes: compare four genomes at a time against `best` repeated four times, so the
    // comparison runs over vector-friendly blocks instead of a loop of `len` per genome.
    let mut pattern = [0u32; 64];
    for (p, &b) in pattern[..4 * len].iter_mut().zip(best.iter().cycle()) {
        *p = b;
    }
    let pattern = &pattern[..4 * len];
    let blocks = genes.chunks_exact(4 * len);
    let rest = blocks.remainder();
    blocks.map(|g| count(g, pattern)).sum::<usize>() + count(rest, pattern)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elites_are_the_best_in_order() {
        let mut out = Vec::new();
        select_elites(&[1.0, 5.0, 3.0, 5.0, 0.0], 3, &mut out);
        assert_eq!(out, vec![1, 3, 2]);
        select_elites(&[1.0, 2.0], 0, &mut out);
        assert!(out.is_empty());
    }
}
