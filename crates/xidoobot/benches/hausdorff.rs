//! The Monte Carlo Hausdorff search against the exhaustive one on the same 320×240 frames
//! (a 200-point model, three scales, 30 % of it occluded, clutter and distractors), and the
//! whole per-frame cost of both (Sobel edges, costs straight from the edges, search); the
//! distance transform (imageproc's, exact) that the frame path does without.

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{criterion_group, criterion_main, Criterion};
use image::{GrayImage, Luma};
use xidoobot::hausdorff::{
    edge_scene, landmark_model, DistanceImage, EdgeSceneConfig, HausdorffMatcher, MatcherConfig,
};

/// The benchmark thread's CPU time, ns (`CLOCK_THREAD_CPUTIME_ID`): on a loaded machine the
/// wall clock also counts the time other processes hold the core.
struct ThreadCpuTime;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec for the call to write; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

static WALL: WallTime = WallTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Nanoseconds, as the wall clock's.
        WALL.formatter()
    }
}

fn bench(c: &mut Criterion<ThreadCpuTime>) {
    let model = landmark_model();
    let (edges, _) = edge_scene(&model, &EdgeSceneConfig::default(), 1);
    let distance = DistanceImage::from_edges(&edges).unwrap();
    // A grey frame whose Sobel edges are the scene's edge pixels' neighbourhoods.
    let frame = GrayImage::from_fn(edges.width(), edges.height(), |x, y| {
        Luma([if edges.get_pixel(x, y)[0] != 0 {
            220
        } else {
            40
        }])
    });
    let mut mc = HausdorffMatcher::new(model.clone(), MatcherConfig::default()).unwrap();
    let mut g = c.benchmark_group("hausdorff_320x240_200pt_3scales");
    g.bench_function("search_monte_carlo", |b| b.iter(|| mc.locate_in(&distance)));
    g.bench_function("search_exhaustive", |b| {
        b.iter(|| mc.locate_exhaustive_in(&distance))
    });
    g.bench_function("distance_transform", |b| {
        b.iter(|| DistanceImage::from_edges(&edges).unwrap())
    });
    g.bench_function("search_monte_carlo_on_edges", |b| {
        b.iter(|| mc.locate_edges(&edges))
    });
    g.bench_function("edge_image", |b| {
        b.iter(|| xidoobot::hausdorff::edge_image(&frame, 120.0).unwrap())
    });
    g.bench_function("frame_monte_carlo", |b| {
        b.iter(|| mc.locate(&frame).unwrap())
    });
    g.bench_function("frame_exhaustive", |b| {
        b.iter(|| mc.locate_exhaustive(&frame).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = bench
}
criterion_main!(benches);
