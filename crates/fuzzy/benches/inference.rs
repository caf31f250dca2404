//! Inference speed: the paper's 7×4 controller (centre-of-average) and a 5×5×5 Mamdani engine
//! (centroid, resolution 100), one evaluation at a time and batched.
//!
//! `cargo bench -p softvision-fuzzy --bench inference`; figures in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fuzzy::examples::{mamdani_5x5x5, paper_servo_controller};
use fuzzy::Engine;
use std::hint::black_box;

/// `n` rows of inputs spread over each input's range (a fixed low-discrepancy sequence, so every
/// run sees the same inputs).
fn inputs(engine: &Engine, n: usize) -> Vec<f64> {
    let d = engine.inputs().len();
    let mut out = Vec::with_capacity(n * d);
    for i in 0..n {
        for (k, v) in engine.inputs().iter().enumerate() {
            // additive recurrence with a different irrational per input
            let alpha = [
                0.618_033_988_749_895,
                0.414_213_562_373_095,
                0.732_050_807_568_877,
            ][k % 3];
            let u = ((i as f64 + 0.5) * alpha).fract();
            out.push(v.minimum + u * (v.maximum - v.minimum));
        }
    }
    out
}

fn bench_engine(c: &mut Criterion, group_name: &str, engine: &Engine) {
    const N: usize = 4096;
    let d = engine.inputs().len();
    let no = engine.outputs().len();
    let xs = inputs(engine, N);
    let mut group = c.benchmark_group(group_name);
    group.throughput(Throughput::Elements(N as u64));
    group.bench_function("single", |b| {
        let mut state = engine.state();
        b.iter(|| {
            let mut acc = 0.0;
            for row in xs.chunks_exact(d) {
                acc += engine
                    .evaluate(black_box(row), &mut state)
                    .map_or(0.0, |e| e.outputs[0]);
            }
            black_box(acc)
        })
    });
    group.bench_function("batch_1_thread", |b| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("a one-thread pool");
        let mut out = vec![0.0; N * no];
        b.iter(|| pool.install(|| engine.evaluate_many(black_box(&xs), &mut out)))
    });
    group.bench_function("batch_all_threads", |b| {
        let mut out = vec![0.0; N * no];
        b.iter(|| engine.evaluate_many(black_box(&xs), &mut out))
    });
    group.finish();
}

/// What a Pittsburgh GA pays to try one genome: a new BIOFAM's consequents or new gains on an
/// already-built controller, against rebuilding it from rule text.
fn bench_rebuild(c: &mut Criterion, engine: &Engine) {
    let labels = ["NL", "NM", "NS", "ZE", "PS", "PM", "PL"];
    let genome: Vec<usize> = (0..28).map(|k| (k * 5 + 3) % 7).collect();
    let table: Vec<Vec<&str>> = genome
        .chunks(4)
        .map(|r| r.iter().map(|&t| labels[t]).collect())
        .collect();
    let (v, o) = (engine.inputs(), &engine.outputs()[0]);
    let mut group = c.benchmark_group("fuzzy/paper_7x4_rebuild");
    group.bench_function("with_consequents", |b| {
        b.iter(|| engine.with_consequents(black_box(&genome)))
    });
    group.bench_function("with_gains", |b| {
        b.iter(|| engine.with_gains(black_box(&[1.3, 0.7]), black_box(&[1.1])))
    });
    group.bench_function("biofam_from_text", |b| {
        b.iter(|| {
            fuzzy::biofam::biofam(
                "paper_servo",
                v[0].clone(),
                v[1].clone(),
                o.clone(),
                black_box(&table),
                fuzzy::TNorm::Minimum,
            )
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let paper = paper_servo_controller().expect("the paper's controller builds");
    bench_engine(c, "fuzzy/paper_7x4_center_of_average", &paper);
    bench_rebuild(c, &paper);
    let mamdani = mamdani_5x5x5(100).expect("the 5x5x5 engine builds");
    bench_engine(c, "fuzzy/mamdani_5x5x5_centroid_100", &mamdani);
}

criterion_group!(inference, benches);
criterion_main!(inference);
