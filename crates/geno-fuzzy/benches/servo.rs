//! The servo's speed goals: one simulated control step (pan + tilt, fuzzy controller, plant,
//! geometry) ≤ 1 µs; tuning Case IV with 50 individuals × 100 generations on step + ramp ≤ 1 s
//! wall on 2 cores; Case III with the same budget ≤ 2 s; the predictive tuner (sets, rules,
//! gains, camera-model feed-forward) with the same budget ≤ 2 s.
//!
//! `servo/step`: a whole 10 s run at 4 Hz is 41 samples; the reported throughput is per control
//! step (both axes). The tuning benches use the default rayon pool (all cores).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geno_fuzzy::{
    simulate, tune_gains, tune_predictive, tune_rules, Feedforward, FuzzyController, Motion,
    Proportional, Scenario, TuneConfig,
};
use std::hint::black_box;
use std::time::Duration;

fn step(c: &mut Criterion) {
    let s = Scenario::default();
    let samples = s.samples() as u64 + 1;
    let mut group = c.benchmark_group("servo/step");
    group.throughput(Throughput::Elements(samples));
    let mut fuzzy = FuzzyController::paper(&s).unwrap();
    group.bench_function("fuzzy_pan_tilt", |b| {
        b.iter(|| simulate(black_box(&mut fuzzy), Motion::Ramp, &s).unwrap())
    });
    let mut p = Proportional::paper();
    group.bench_function("proportional_pan_tilt", |b| {
        b.iter(|| simulate(black_box(&mut p), Motion::Ramp, &s).unwrap())
    });
    let mut predictive = FuzzyController::paper(&s)
        .unwrap()
        .with_feedforward(&s, Feedforward::MODEL)
        .unwrap();
    group.bench_function("predictive_pan_tilt", |b| {
        b.iter(|| simulate(black_box(&mut predictive), Motion::Ramp, &s).unwrap())
    });
    group.finish();
}

fn tuning(c: &mut Criterion) {
    let s = Scenario::default();
    let config = TuneConfig::default();
    let mut group = c.benchmark_group("servo/tune_50x100_step_ramp");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    group.bench_function("case_iv_gains", |b| {
        b.iter(|| tune_gains(&s, black_box(&config), |_| {}).unwrap())
    });
    group.bench_function("case_iii_rules", |b| {
        b.iter(|| tune_rules(&s, black_box(&config), |_| {}).unwrap())
    });
    group.bench_function("predictive", |b| {
        b.iter(|| tune_predictive(&s, black_box(&config), |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, step, tuning);
criterion_main!(benches);
