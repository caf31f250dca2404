//! Engine overhead: a full generation (selection, crossover, mutation, caching, statistics) with a
//! trivial fitness, population 100. Divide the reported time by 100 × 100 (individuals ×
//! generations) for the per-individual, per-generation overhead.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use genetic::{evolve, Crossover, FnProblem, GaConfig, GenomeLayout, Mutation, Selection};
use std::hint::black_box;

fn config() -> GaConfig {
    GaConfig::default()
        .population_size(100)
        .max_generations(100)
        .parallel(false)
        .seed(1)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("genetic/engine/pop100x100gen");
    group.throughput(Throughput::Elements(100 * 100));
    let triple = FnProblem::new(
        GenomeLayout::bounded_integers(3, 5000).unwrap(),
        |g: &[u32]| f64::from(g[0] ^ g[1] ^ g[2]),
    );
    group.bench_function("integers3/tournament/uniform/reset", |b| {
        b.iter(|| evolve(black_box(&triple), &config()).unwrap())
    });
    let gains = FnProblem::new(
        GenomeLayout::binary_fields(3, 16).unwrap(),
        |g: &[u32]| f64::from(g[0] + g[1] + g[2]),
    );
    group.bench_function("bits3x16/tournament/two-point/bit-flip", |b| {
        let cfg = config()
            .crossover(Crossover::TwoPoint)
            .mutation(Mutation::BitFlip)
            .mutation_rate(1.0 / 48.0);
        b.iter(|| evolve(black_box(&gains), &cfg).unwrap())
    });
    group.bench_function("bits3x16/roulette/one-point/bit-flip", |b| {
        let cfg = config()
            .selection(Selection::Roulette)
            .crossover(Crossover::OnePoint)
            .mutation(Mutation::BitFlip)
            .mutation_rate(1.0 / 48.0);
        b.iter(|| evolve(black_box(&gains), &cfg).unwrap())
    });
    let rules = FnProblem::new(
        GenomeLayout::bounded_integers(49, 7).unwrap(),
        |g: &[u32]| g.iter().map(|&v| f64::from(v)).sum(),
    );
    group.bench_function("rulebase49x7/tournament/uniform/reset", |b| {
        let cfg = config().mutation_rate(1.0 / 49.0);
        b.iter(|| evolve(black_box(&rules), &cfg).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
