//! A fixed tracking workload for profilers (`valgrind --tool=callgrind`, `perf record`), and a
//! quick per-update report: the search windows' sizes, the rows converted whole, the time.
//!
//! ```text
//! cargo run --release -p fuzzy-color --example workload -- [updates] [alpha_cuts]
//! ```
//!
//! Runs `updates` tracker updates through the generated ball sequence (default 200), then
//! `alpha_cuts` full-frame α-cuts of frame 0 (default 20), and prints the mean wall time of each.

use fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, FuzzyColorModel, ModelOptions, Selection,
    TrackerConfig,
};
use std::hint::black_box;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let updates: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(200);
    let cuts: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(20);
    let scene = BallScene::new(BallSceneConfig::default())?;
    let frames: Vec<_> = (0..scene.len()).map(|i| scene.render(i).0).collect();
    let roi = scene.truth(0).roi(640, 480);
    let options = ModelOptions::default();
    let mut tracker = ColorTracker::from_selection(
        &frames[0],
        Selection::Roi(roi),
        &options,
        TrackerConfig::default(),
    )?;
    let model = FuzzyColorModel::fit(&frames[0], Selection::Roi(roi), &options)?;

    let t0 = Instant::now();
    let mut window_pixels = 0u64;
    for i in 0..updates {
        let t = tracker.update(&frames[i % frames.len()])?;
        window_pixels += u64::from(t.search_window.width) * u64::from(t.search_window.height);
        black_box(t);
    }
    let per_update = t0.elapsed().as_secs_f64() / updates.max(1) as f64;
    let t1 = Instant::now();
    for _ in 0..cuts {
        black_box(
            model
                .alpha_cut(&frames[0], TrackerConfig::default().alpha)?
                .blob,
        );
    }
    let per_cut = t1.elapsed().as_secs_f64() / cuts.max(1) as f64;
    println!(
        "{updates} updates: {:.1} µs each, mean search window {} px; {cuts} full-frame α-cuts: {:.3} ms each",
        per_update * 1e6,
        window_pixels / updates.max(1) as u64,
        per_cut * 1e3
    );
    Ok(())
}
