//! Fuzzy colour tracking speed, single thread, on frames of the generated ball sequence.
//!
//! - `fuzzy-color/alpha_cut/640x480`: the whole frame classified (fused Lab + membership + α-cut)
//!   and the region's centroid, pixel count and box measured — what a re-acquisition costs.
//! - `fuzzy-color/track_cycle/60px`: one `ColorTracker::update` in its search window around the
//!   60-px ball (prediction, classification, blob, adaptation).
//! - `fuzzy-color/membership/640x480`: `C_p` of every pixel with the reference Lab conversion (the
//!   unfused path, for comparison).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, FuzzyColorModel, ModelOptions, Selection,
    TrackerConfig,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let scene = BallScene::new(BallSceneConfig::default()).expect("default scene is valid");
    let (first, truth) = scene.render(0);
    let roi = truth.roi(640, 480);
    let model = FuzzyColorModel::fit(&first, Selection::Roi(roi), &ModelOptions::default())
        .expect("the ROI is inside the frame");
    let alpha = TrackerConfig::default().alpha;

    let mut g = c.benchmark_group("fuzzy-color/alpha_cut/640x480");
    g.throughput(Throughput::Elements(640 * 480));
    g.bench_function("fused", |b| {
        b.iter(|| black_box(model.alpha_cut(black_box(&first), alpha).map(|r| r.blob)))
    });
    g.finish();

    // A tracking cycle: the tracker runs through the whole generated sequence, frame after frame
    // (the path is a closed circle, so frame 0 follows frame 99 without a jump in position).
    let frames: Vec<_> = (0..scene.len()).map(|i| scene.render(i).0).collect();
    let mut tracker = ColorTracker::from_selection(
        &first,
        Selection::Roi(roi),
        &ModelOptions::default(),
        TrackerConfig::default(),
    )
    .expect("the ROI is inside the frame");
    let mut g = c.benchmark_group("fuzzy-color/track_cycle/60px");
    let mut next = 0;
    g.bench_function("update", |b| {
        b.iter(|| {
            let t = tracker.update(&frames[next]).expect("same-size frames");
            next = (next + 1) % frames.len();
            black_box(t)
        })
    });
    g.finish();

    let mut g = c.benchmark_group("fuzzy-color/membership/640x480");
    g.throughput(Throughput::Elements(640 * 480));
    g.sample_size(20);
    g.bench_function("reference", |b| {
        b.iter(|| black_box(model.membership(black_box(&first))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
