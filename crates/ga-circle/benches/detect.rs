//! Sobel (ours vs imageproc 0.27) and whole detections on the experiment sets, 256 × 256,
//! single thread.

use criterion::{criterion_group, criterion_main, Criterion};
use ga_circle::synthetic::{experiment_case, ExperimentSet};
use ga_circle::{detect_circles, sobel_edges, CircleOptions};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let case = experiment_case(ExperimentSet::Table1, 8);
    let mut g = c.benchmark_group("ga-circle/sobel/256x256");
    g.bench_function("ours", |b| {
        b.iter(|| sobel_edges(black_box(&case.image)).unwrap())
    });
    g.bench_function("imageproc", |b| {
        b.iter(|| imageproc::gradients::sobel_gradients(black_box(&case.image)))
    });
    g.finish();

    let mut g = c.benchmark_group("ga-circle/detect/256x256");
    let sets = [
        (
            "table1",
            ExperimentSet::Table1,
            CircleOptions::default().min_radius(8.0).max_radius(80.0),
        ),
        (
            "noise40",
            ExperimentSet::Noise(40.0),
            CircleOptions::default()
                .min_radius(8.0)
                .max_radius(80.0)
                .presmooth(true),
        ),
        (
            "occlusion40",
            ExperimentSet::Occlusion(0.4),
            CircleOptions::default().min_radius(8.0).max_radius(80.0),
        ),
    ];
    for (name, set, opts) in sets {
        let cases: Vec<_> = (0..10).map(|i| experiment_case(set, i)).collect();
        // One iteration = the ten images once; divide by 10 for per-image time.
        g.bench_function(format!("{name}/10-images"), |b| {
            b.iter(|| {
                for (i, case) in cases.iter().enumerate() {
                    black_box(detect_circles(&case.image, &opts.clone().seed(i as u64)).unwrap());
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
