//! A fixed tracking workload for profilers (`valgrind --tool=callgrind`, `perf record`), and a
//! quick per-update report: the search windows' sizes, the rows converted whole, the time.
//!
//! ```text
//! cargo run --release -p fuzzy-color --example workload -- [updates] [alpha_cuts] [same|warm|copies]
//! ```
//!
//! Runs `updates` tracker updates through the generated ball sequence (default 200), then
//! `alpha_cuts` full-frame α-cuts of frame 0 (default 20), and prints the mean wall time of
//! each (of the updates alone). The third argument separates what a fresh frame costs:
//! `same` runs on frame 0 every time; `warm` reads each frame before its (timed) update, so it
//! is in cache; `copies` runs on 100 copies of frame 0 (fresh memory, the same pixels).
//! The updates' median and 10 % / 90 % quantiles are printed too, and with `PER_FRAME=1` in the
//! environment the mean update time of each frame of the sequence: the frames where the ball
//! crosses the brick wall of its own hue, and the cloud's, cost well above the median.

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
    let mode = args.next().unwrap_or_default();
    let same = mode == "same";
    let warm = mode == "warm";
    let copies = mode == "copies";
    let scene = BallScene::new(BallSceneConfig::default())?;
    let mut frames: Vec<_> = (0..scene.len()).map(|i| scene.render(i).0).collect();
    if copies {
        let f0 = frames[0].clone();
        for f in frames.iter_mut() {
            *f = f0.clone();
        }
    }
    let roi = scene.truth(0).roi(640, 480);
    let options = ModelOptions::default();
    let mut tracker = ColorTracker::from_selection(
        &frames[0],
        Selection::Roi(roi),
        &options,
        TrackerConfig::default(),
    )?;
    let model = FuzzyColorModel::fit(&frames[0], Selection::Roi(roi), &options)?;

    let mut elapsed = std::time::Duration::ZERO;
    let mut each = Vec::with_capacity(updates);
    let mut window_pixels = 0u64;
    for i in 0..updates {
        let f = &frames[if same { 0 } else { i % frames.len() }];
        if warm {
            black_box(
                f.as_raw()
                    .iter()
                    .step_by(64)
                    .map(|&x| x as u64)
                    .sum::<u64>(),
            );
        }
        let t0 = Instant::now();
        let t = tracker.update(f)?;
        let took = t0.elapsed();
        elapsed += took;
        each.push(took.as_secs_f64() * 1e6);
        window_pixels += u64::from(t.search_window.width) * u64::from(t.search_window.height);
        black_box(t);
    }

    let per_update = elapsed.as_secs_f64() / updates.max(1) as f64;
    let t1 = Instant::now();
    for _ in 0..cuts {
        black_box(
            model
                .alpha_cut(&frames[0], TrackerConfig::default().alpha)?
                .blob,
        );
    }
    let per_cut = t1.elapsed().as_secs_f64() / cuts.max(1) as f64;
    if std::env::var_os("PER_FRAME").is_some() {
        let mut per = vec![(0f64, 0u32); frames.len()];
        for (i, t) in each.iter().enumerate() {
            per[i % frames.len()].0 += t;
            per[i % frames.len()].1 += 1;
        }
        for (i, (t, n)) in per.iter().enumerate() {
            print!("{i}:{:.0} ", t / f64::from((*n).max(1)));
        }
        println!();
    }
    each.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        each.get(((each.len() as f64 - 1.0) * q).round() as usize)
            .copied()
    };
    if let (Some(p10), Some(median), Some(p90)) = (quantile(0.1), quantile(0.5), quantile(0.9)) {
        println!("updates, µs: median {median:.1}, 10 % {p10:.1}, 90 % {p90:.1}");
    }
    println!(
        "{updates} updates: {:.1} µs each, mean search window {} px; {cuts} full-frame α-cuts: {:.3} ms each",
        per_update * 1e6,
        window_pixels / updates.max(1) as u64,
        per_cut * 1e3
    );
    // The planar Lab conversion alone, on the whole frame and in the 64-pixel calls the fused
    // cut makes.
    let kernel = fuzzy_color::LabKernel::best();
    let rgb = frames[0].as_raw();
    let n = rgb.len() / 3;
    let (mut l, mut a, mut b) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    let t2 = Instant::now();
    for _ in 0..20 {
        kernel.srgb_to_lab_planar(rgb, &mut l, &mut a, &mut b)?;
    }
    let whole = t2.elapsed().as_secs_f64() / (20 * n) as f64;
    let t3 = Instant::now();
    for _ in 0..20 {
        for (i, px) in rgb.chunks(3 * 64).enumerate() {
            let k = px.len() / 3;
            let r = 64 * i..64 * i + k;
            kernel.srgb_to_lab_planar(px, &mut l[r.clone()], &mut a[r.clone()], &mut b[r])?;
        }
    }
    let blocks = t3.elapsed().as_secs_f64() / (20 * n) as f64;
    println!(
        "planar Lab ({:?}): {:.2} ns/pixel whole frame, {:.2} ns/pixel in 64-pixel calls",
        kernel.instruction_set(),
        whole * 1e9,
        blocks * 1e9
    );
    let mut lab = vec![0f32; rgb.len()];
    let t4 = Instant::now();
    for _ in 0..20 {
        kernel.srgb_to_lab_slice(rgb, &mut lab)?;
    }
    println!(
        "interleaved Lab ({:?}): {:.2} ns/pixel whole frame",
        kernel.instruction_set(),
        t4.elapsed().as_secs_f64() / (20 * n) as f64 * 1e9
    );
    Ok(())
}
