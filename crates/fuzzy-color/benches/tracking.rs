//! Fuzzy colour tracking speed, single thread, on frames of the generated ball sequence.
//!
//! - `fuzzy-color/alpha_cut/640x480`: the whole frame classified (fused Lab + membership + α-cut)
//!   and the region's centroid, pixel count and box measured — what a re-acquisition costs.
//! - `fuzzy-color/track_cycle/60px`: one `ColorTracker::update` in its search window around the
//!   60-px ball (prediction, classification, blob, adaptation): `update` on the 100 frames in
//!   turn (each fresh from memory, as a camera's would be), `update_same_frame` on one frame
//!   again and again (its window in cache, the model converged).
//! - `fuzzy-color/membership/640x480`: `C_p` of every pixel with the reference Lab conversion (the
//!   unfused path, for comparison).
//!
//! The first two run twice: by wall clock, and (Linux) by the benchmark thread's CPU time
//! (`fuzzy-color/cpu-time/...`, from `/proc/thread-self/schedstat`), which other jobs on a shared
//! machine cannot inflate by taking the core away.

#[path = "support/cpu_time.rs"]
mod cpu_time;

use cpu_time::{thread_cpu_ns, ThreadCpuTime};
use criterion::measurement::Measurement;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, FuzzyColorModel, ModelOptions, Selection,
    TrackerConfig,
};
use image::RgbImage;
use std::hint::black_box;

struct Setup {
    first: RgbImage,
    roi: fuzzy_color::Rect,
    frames: Vec<RgbImage>,
    model: FuzzyColorModel,
    tracker: ColorTracker,
    alpha: f32,
}

fn setup() -> Setup {
    let scene = BallScene::new(BallSceneConfig::default()).expect("default scene is valid");
    let (first, truth) = scene.render(0);
    let roi = truth.roi(640, 480);
    let model = FuzzyColorModel::fit(&first, Selection::Roi(roi), &ModelOptions::default())
        .expect("the ROI is inside the frame");
    // The tracker runs through the whole generated sequence, frame after frame (the path is a
    // closed circle, so frame 0 follows frame 99 without a jump in position).
    let frames: Vec<_> = (0..scene.len()).map(|i| scene.render(i).0).collect();
    let tracker = ColorTracker::from_selection(
        &first,
        Selection::Roi(roi),
        &ModelOptions::default(),
        TrackerConfig::default(),
    )
    .expect("the ROI is inside the frame");
    Setup {
        first,
        roi,
        frames,
        model,
        tracker,
        alpha: TrackerConfig::default().alpha,
    }
}

/// The full-frame α-cut and the tracking cycle, under measurement `M` in groups `prefix/...`.
fn cut_and_cycle<M: Measurement>(c: &mut Criterion<M>, prefix: &str) {
    let Setup {
        first,
        roi,
        frames,
        model,
        mut tracker,
        alpha,
    } = setup();
    let mut g = c.benchmark_group(format!("{prefix}/alpha_cut/640x480"));
    g.throughput(Throughput::Elements(640 * 480));
    g.bench_function("fused", |b| {
        b.iter(|| black_box(model.alpha_cut(black_box(&first), alpha).map(|r| r.blob)))
    });
    g.finish();

    let mut g = c.benchmark_group(format!("{prefix}/track_cycle/60px"));
    let mut next = 0;
    g.bench_function("update", |b| {
        b.iter(|| {
            let t = tracker.update(&frames[next]).expect("same-size frames");
            next = (next + 1) % frames.len();
            black_box(t)
        })
    });
    // The same cycle on one frame over and over: its window stays in cache and the model
    // converges, so the difference to `update` is reading fresh frames plus the adaptation a
    // changing light causes (cell-flag rebuilds, re-classification).
    let mut warm = ColorTracker::from_selection(
        &first,
        Selection::Roi(roi),
        &ModelOptions::default(),
        TrackerConfig::default(),
    )
    .expect("the ROI is inside the frame");
    g.bench_function("update_same_frame", |b| {
        b.iter(|| black_box(warm.update(&first).expect("same-size frames")))
    });
    g.finish();
}

fn wall_clock(c: &mut Criterion) {
    cut_and_cycle(c, "fuzzy-color");
    let Setup { first, model, .. } = setup();
    let mut g = c.benchmark_group("fuzzy-color/membership/640x480");
    g.throughput(Throughput::Elements(640 * 480));
    g.sample_size(20);
    g.bench_function("reference", |b| {
        b.iter(|| black_box(model.membership(black_box(&first))))
    });
    g.finish();
}

fn cpu_time(c: &mut Criterion<ThreadCpuTime>) {
    if thread_cpu_ns().is_none() {
        println!("no /proc/thread-self/schedstat: skipping fuzzy-color/cpu-time");
        return;
    }
    cut_and_cycle(c, "fuzzy-color/cpu-time");
}

criterion_group!(wall, wall_clock);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = cpu_time
}
criterion_main!(wall, cpu);
