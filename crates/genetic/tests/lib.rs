//! Integration tests of the GA engine.

use genetic::{
    evolve, evolve_observed, evolve_with, Crossover, Error, FnProblem, GaConfig, Gene,
    GenomeLayout, Mutation, Selection, StopReason,
};
use std::ops::ControlFlow;

fn onemax() -> FnProblem<impl Fn(&[u32]) -> f64 + Sync> {
    FnProblem::new(
        GenomeLayout::binary_fields(4, 16).unwrap(),
        |g: &[u32]| g.iter().map(|v| f64::from(v.count_ones())).sum(),
    )
}

/// Sixteen integers in [0, 8): how many equal 5.
fn match_five() -> FnProblem<impl Fn(&[u32]) -> f64 + Sync> {
    FnProblem::new(
        GenomeLayout::bounded_integers(16, 8).unwrap(),
        |g: &[u32]| g.iter().filter(|&&v| v == 5).count() as f64,
    )
}

fn normalized<P: genetic::Problem>(p: P, max: f64) -> impl genetic::Problem {
    struct Scaled<P>(P, f64);
    impl<P: genetic::Problem> genetic::Problem for Scaled<P> {
        fn layout(&self) -> &GenomeLayout {
            self.0.layout()
        }
        fn fitness(&self, g: &[u32]) -> f64 {
            self.0.fitness(g) / self.1
        }
    }
    Scaled(p, max)
}

#[test]
fn every_operator_combination_solves_onemax() {
    for selection in [Selection::Tournament { size: 3 }, Selection::Roulette] {
        for crossover in [Crossover::OnePoint, Crossover::TwoPoint, Crossover::Uniform] {
            for mutation in [Mutation::BitFlip, Mutation::RandomReset] {
                let cfg = GaConfig::default()
                    .population_size(60)
                    .max_generations(400)
                    .selection(selection)
                    .crossover(crossover)
                    .mutation(mutation)
                    .mutation_rate(if mutation == Mutation::BitFlip {
                        1.0 / 64.0
                    } else {
                        0.05
                    })
                    .target_fitness(match selection {
                        // Roulette's selection pressure fades as fitnesses converge.
                        Selection::Roulette => 0.875,
                        _ => 1.0,
                    })
                    .parallel(false)
                    .seed(3);
                // Bit flips suit binary fields; random reset suits integer genes.
                let out = if mutation == Mutation::BitFlip {
                    evolve(&normalized(onemax(), 64.0), &cfg).unwrap()
                } else {
                    evolve(&normalized(match_five(), 16.0), &cfg).unwrap()
                };
                assert_eq!(
                    out.stop_reason,
                    StopReason::TargetFitness,
                    "{selection:?} {crossover:?} {mutation:?}: best {}",
                    out.best_fitness
                );
            }
        }
    }
}

#[test]
fn same_seed_same_outcome_on_one_or_four_threads() {
    let cfg = GaConfig::default()
        .population_size(50)
        .max_generations(40)
        .seed(11);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evolve(&onemax(), &cfg).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(4));
    assert_eq!(
        one,
        evolve(&onemax(), &cfg.clone().parallel(false)).unwrap()
    );
    // And a different seed gives a different run.
    assert_ne!(
        one.history,
        evolve(&onemax(), &cfg.clone().seed(12)).unwrap().history
    );
}

#[test]
fn fitness_is_cached_and_counted() {
    use std::sync::atomic::{AtomicU64, Ordering};
    let calls = AtomicU64::new(0);
    let problem = FnProblem::new(
        GenomeLayout::bounded_integers(2, 10).unwrap(),
        |g: &[u32]| {
            calls.fetch_add(1, Ordering::Relaxed);
            f64::from(g[0] + g[1])
        },
    );
    let cfg = GaConfig::default()
        .population_size(20)
        .max_generations(30)
        .crossover_rate(0.5)
        .elitism(4)
        .parallel(false);
    let out = evolve(&problem, &cfg).unwrap();
    assert_eq!(out.evaluations, calls.load(Ordering::Relaxed));
    assert!(
        out.evaluations < 20 * 30,
        "{} evaluations: nothing was cached",
        out.evaluations
    );
    assert_eq!(out.history.last().unwrap().evaluations, out.evaluations);
    assert_eq!(out.best_fitness, 18.0);
}

#[test]
fn stops_on_stall_generations_and_callback() {
    let flat = FnProblem::new(
        GenomeLayout::bounded_integers(3, 4).unwrap(),
        |_: &[u32]| 1.0,
    );
    let out = evolve(&flat, &GaConfig::default().stall_generations(5)).unwrap();
    assert_eq!(out.stop_reason, StopReason::Stalled);
    assert_eq!(out.generations, 6);

    let out = evolve(&flat, &GaConfig::default().max_generations(7)).unwrap();
    assert_eq!(
        (out.stop_reason, out.generations),
        (StopReason::MaxGenerations, 7)
    );

    let mut seen = Vec::new();
    let out = evolve_with(&onemax(), &GaConfig::default(), |r| {
        seen.push(r.generation);
        if r.generation == 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap();
    assert_eq!(out.stop_reason, StopReason::Callback);
    assert_eq!(seen, vec![0, 1, 2, 3]);
}

#[test]
fn records_are_consistent() {
    let out = evolve(&onemax(), &GaConfig::default().max_generations(50).seed(5)).unwrap();
    let mut best = f64::NEG_INFINITY;
    for (g, r) in out.history.iter().enumerate() {
        assert_eq!(r.generation, g);
        assert!(r.mean <= r.best && r.std >= 0.0);
        assert!((0.0..=1.0).contains(&r.diversity));
        // Elitism (2 by default) never loses the best.
        assert!(r.best >= best);
        best = r.best;
    }
    assert!(out.history[0].diversity > out.history[49].diversity);
    assert_eq!(out.best_fitness, best);
}

#[test]
fn genes_stay_valid_under_every_operator() {
    let layout = GenomeLayout::new(vec![
        Gene::Integer { count: 3 },
        Gene::Bits { width: 5 },
        Gene::Integer { count: 1000 },
        Gene::Bits { width: 32 },
    ])
    .unwrap();
    let check = layout.clone();
    let problem = FnProblem::new(layout, move |g: &[u32]| {
        assert!(check.is_valid(g), "invalid genome {g:?}");
        f64::from(g[0])
    });
    for crossover in [Crossover::OnePoint, Crossover::TwoPoint, Crossover::Uniform] {
        for mutation in [Mutation::BitFlip, Mutation::RandomReset] {
            let cfg = GaConfig::default()
                .max_generations(20)
                .crossover(crossover)
                .mutation(mutation)
                .mutation_rate(0.3);
            evolve(&problem, &cfg).unwrap();
        }
    }
}

#[test]
fn bad_parameters_are_errors() {
    let p = onemax();
    for cfg in [
        GaConfig::default().population_size(1),
        GaConfig::default().max_generations(0),
        GaConfig::default().elitism(65),
        GaConfig::default().mutation_rate(1.5),
        GaConfig::default().crossover_rate(-0.1),
        GaConfig::default().selection(Selection::Tournament { size: 0 }),
    ] {
        let err = evolve(&p, &cfg).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{err}");
    }
    assert!(GenomeLayout::new(vec![]).is_err());
    assert!(GenomeLayout::binary_fields(2, 33).is_err());
    assert!(GenomeLayout::bounded_integers(2, 0).is_err());
}

/// Seeded outcomes recorded from the engine before its speed work (commit 5f0a071): the
/// specialised operators, integer mutation thresholds and cache shortcuts draw exactly what the
/// general code drew, so the circle detector's and the tuner's seeded results do not move.
#[test]
fn seeded_outcomes_match_the_recorded_ones() {
    let mix = |g: &[u32]| {
        let mut h = 0u64;
        for &v in g {
            h = h
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(u64::from(v));
        }
        (h % 100_000) as f64
    };
    let base = GaConfig::default().population_size(100);
    let bit_flip = |c: GaConfig| c.mutation(Mutation::BitFlip).mutation_rate(1.0 / 48.0);
    let cases: Vec<(GenomeLayout, GaConfig)> = vec![
        (
            GenomeLayout::bounded_integers(3, 5000).unwrap(),
            base.clone(),
        ),
        (
            GenomeLayout::binary_fields(3, 16).unwrap(),
            bit_flip(base.clone().crossover(Crossover::TwoPoint)),
        ),
        (
            GenomeLayout::binary_fields(3, 16).unwrap(),
            bit_flip(
                base.clone()
                    .population_size(101)
                    .selection(Selection::Roulette)
                    .crossover(Crossover::OnePoint),
            ),
        ),
        (
            GenomeLayout::bounded_integers(49, 7).unwrap(),
            base.clone().mutation_rate(1.0 / 49.0),
        ),
        (
            GenomeLayout::new(vec![
                Gene::Integer { count: 3 },
                Gene::Bits { width: 5 },
                Gene::Integer { count: 1000 },
                Gene::Bits { width: 32 },
            ])
            .unwrap(),
            base.clone()
                .population_size(33)
                .selection(Selection::Tournament { size: 3 })
                .mutation_rate(0.2)
                .elitism(3),
        ),
    ];
    #[rustfmt::skip]
    let expected: [(&[u32], f64, u64, f64, f64); 5] = [
        (&[2030, 1695, 4884], 99997.0, 989, 92451.92, 0.07666666666666666),
        (&[4545, 43053, 16151], 99969.0, 2723, 53905.05, 0.9633333333333334),
        (&[33280, 40957, 61872], 99985.0, 2785, 54281.41584158416, 0.9273927392739274),
        (&[5, 5, 0, 1, 2, 0, 5, 1, 2, 1, 1, 5, 5, 6, 1, 5, 1, 1, 2, 2, 5, 0, 1, 3, 6, 2, 3, 3, 0,
           3, 0, 1, 6, 3, 5, 4, 4, 5, 6, 3, 6, 6, 1, 1, 1, 5, 5, 5, 0],
         99956.0, 2820, 49271.49, 0.6863265306122449),
        (&[2, 12, 901, 3463352606], 99981.0, 790, 62091.90909090909, 0.6742424242424242),
    ];
    for ((layout, cfg), (genome, best, evaluations, mean, diversity)) in
        cases.into_iter().zip(expected)
    {
        let p = FnProblem::new(layout, mix);
        let out = evolve(&p, &cfg.max_generations(30).seed(7)).unwrap();
        let last = out.history.last().unwrap();
        assert_eq!(
            (&out.best_genome[..], out.best_fitness, out.evaluations),
            (genome, best, evaluations)
        );
        assert_eq!((last.mean, last.diversity), (mean, diversity));
    }
}

/// A fitness slow enough that the engine hands evaluation to the thread pool (cheap ones stay
/// sequential): the outcome must not depend on it.
#[test]
fn slow_fitness_runs_in_parallel_with_the_same_outcome() {
    let slow = FnProblem::new(
        GenomeLayout::bounded_integers(4, 1000).unwrap(),
        |g: &[u32]| {
            // About 20 µs of dependent arithmetic, opaque to the optimiser.
            let mut h = u64::from(g[0]) | (u64::from(g[1]) << 16);
            for i in 0..20_000u64 {
                h = std::hint::black_box(h.rotate_left(7) ^ i.wrapping_mul(0x9E37_79B9));
            }
            f64::from(g[2] + g[3]) + (h % 7) as f64 * 1e-3
        },
    );
    let cfg = GaConfig::default()
        .population_size(24)
        .max_generations(6)
        .seed(3);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evolve(&slow, &cfg).unwrap())
    };
    let four = run(4);
    assert_eq!(four, run(1));
    assert_eq!(four, evolve(&slow, &cfg.clone().parallel(false)).unwrap());
}

#[test]
fn known_genomes_start_generation_zero() {
    // The all-ones genome is the optimum: placed in generation 0, it is found at once, and
    // a random start does not find it in one generation.
    let ones = vec![0xFFFF; 4];
    let config = GaConfig::default().max_generations(1).seed(3);
    let plain = evolve(&onemax(), &config).unwrap();
    assert!(plain.best_fitness < 64.0);
    let seeded = evolve(
        &onemax(),
        &config
            .clone()
            .initial_genomes(vec![vec![0, 0, 0, 0], ones.clone()]),
    )
    .unwrap();
    assert_eq!(seeded.best_fitness, 64.0);
    assert_eq!(seeded.best_genome, ones);
    // Known genomes take their slots without consuming draws: with none, the run is unchanged,
    // and known genomes change only the individuals they replace in generation 0.
    let empty = evolve(&onemax(), &config.clone().initial_genomes(vec![])).unwrap();
    assert_eq!(empty, plain);
    let mut first = Vec::new();
    evolve_observed(
        &onemax(),
        &GaConfig::default()
            .max_generations(1)
            .population_size(4)
            .initial_genomes(vec![ones.clone()]),
        |g| {
            first.push(g.best_genome.to_vec());
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert_eq!(first, vec![ones]);
}

#[test]
fn known_genomes_are_checked() {
    let bad_len = GaConfig::default().initial_genomes(vec![vec![1, 2, 3]]);
    assert!(matches!(
        evolve(&onemax(), &bad_len),
        Err(Error::InvalidParameter {
            name: "initial_genomes",
            ..
        })
    ));
    let out_of_range = GaConfig::default().initial_genomes(vec![vec![9; 16]]);
    assert!(evolve(&match_five(), &out_of_range).is_err());
    let too_many = GaConfig::default()
        .population_size(2)
        .initial_genomes(vec![vec![0; 4]; 3]);
    assert!(too_many.validate().is_err());
}

#[test]
fn the_callback_sees_each_generations_best_genome() {
    let problem = onemax();
    let mut checked = 0;
    let out = evolve_observed(
        &problem,
        &GaConfig::default().max_generations(20).seed(9),
        |g| {
            use genetic::Problem;
            assert_eq!(problem.fitness(g.best_genome), g.record.best);
            assert_eq!(problem.fitness(g.run_best_genome), g.run_best_fitness);
            assert!(g.run_best_fitness >= g.record.best);
            checked += 1;
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert_eq!(checked, out.generations);
    // the same run as without observing it
    assert_eq!(
        out,
        evolve(&problem, &GaConfig::default().max_generations(20).seed(9)).unwrap()
    );
}

/// With a target, a generation is evaluated in waves of `TARGET_WAVE` and the run ends with the
/// wave that reaches it: the individuals after it are never drawn nor evaluated, the last record
/// covers the evaluated ones, and the same individuals are evaluated on one thread or many.
#[test]
fn a_target_ends_the_generation_after_the_wave_that_reaches_it() {
    use std::sync::Mutex;
    let wave = genetic::TARGET_WAVE;
    // Fitness = the gene, logged in evaluation order (sequential runs).
    let seen = Mutex::new(Vec::new());
    let problem = FnProblem::new(
        GenomeLayout::bounded_integers(1, 1000).unwrap(),
        |g: &[u32]| {
            seen.lock().unwrap().push(g[0]);
            f64::from(g[0])
        },
    );
    let take = || std::mem::take(&mut *seen.lock().unwrap());
    let cfg = GaConfig::default()
        .population_size(64)
        .seed(11)
        .parallel(false);
    // Generation 0 in full, without a target.
    evolve(&problem, &cfg.clone().max_generations(1)).unwrap();
    let population = take();
    assert_eq!(population.len(), 64);
    // A target about one individual in ten reaches, first reached in an early wave (seed 11).
    let target = 900;
    let first = population.iter().position(|&v| v >= target).unwrap();
    let stop = (first / wave + 1) * wave;
    assert!(
        stop < 64,
        "the first individual reaching the target is {first}"
    );

    let out = evolve(&problem, &cfg.clone().target_fitness(f64::from(target))).unwrap();
    assert_eq!(out.stop_reason, StopReason::TargetFitness);
    assert_eq!(out.evaluations, stop as u64);
    assert_eq!(take(), population[..stop]);
    let best = *population[..stop].iter().max().unwrap();
    let mean = population[..stop]
        .iter()
        .map(|&v| f64::from(v))
        .sum::<f64>()
        / stop as f64;
    let [record] = &out.history[..] else {
        panic!("one generation, got {}", out.history.len());
    };
    assert_eq!(
        (out.best_fitness, record.best),
        (f64::from(best), f64::from(best))
    );
    assert!((record.mean - mean).abs() < 1e-9);

    // The same individuals, and the same outcome, with the thread pool.
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evolve(&problem, &cfg.clone().parallel(true).target_fitness(900.0)))
            .unwrap()
    };
    for threads in [1, 4] {
        assert_eq!(run(threads), out);
        let mut evaluated = take();
        evaluated.sort_unstable();
        let mut expected = population[..stop].to_vec();
        expected.sort_unstable();
        assert_eq!(evaluated, expected);
    }
}
