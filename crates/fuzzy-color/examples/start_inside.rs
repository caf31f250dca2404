//! The issue's own use on the generated paper ball: the model fitted on a square inside the
//! ball (or around it) on frame 0 and the tracker started there, defaults otherwise.
//!
//! ```text
//! cargo run --release -p fuzzy-color --example start_inside -- [width height] [sides...]
//! ```
//!
//! For each side (in ball radii; the default list is 0.5 0.8 1 1.4 2.07, the last the ball's
//! bounding box) prints the mean and max centre error over the 100 frames (seed 0) and the
//! frames reported lost.

use fuzzy_color::{
    BallScene, BallSceneConfig, ColorTracker, FuzzyColorModel, ModelOptions, Rect, Selection,
    TrackerConfig,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (w, h) = match (args.first(), args.get(1)) {
        (Some(w), Some(h)) => (w.parse()?, h.parse()?),
        _ => (320, 240),
    };
    let mut sides: Vec<f32> = args
        .iter()
        .skip(2)
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    if sides.is_empty() {
        sides = vec![0.5, 0.8, 1.0, 1.4, 2.07];
    }
    let scene = BallScene::new(BallSceneConfig::scaled(w, h))?;
    let (f0, t0) = scene.render(0);
    for side in sides {
        let half = side * t0.radius / 2.0;
        let roi = Rect::around(t0.center_x, t0.center_y, half, half, w, h);
        let model = FuzzyColorModel::fit(&f0, Selection::Roi(roi), &ModelOptions::default())?;
        let cfg = TrackerConfig::default();
        let mut tracker = ColorTracker::new(model, cfg)?.with_start(roi)?;
        let (mut frame, mut sum, mut max, mut lost) = (f0.clone(), 0f32, 0f32, 0);
        for i in 0..scene.len() {
            let truth = scene.render_into(i, &mut frame);
            let t = tracker.update(&frame)?;
            if t.found {
                let err = (t.center_x - truth.center_x).hypot(t.center_y - truth.center_y);
                sum += err;
                max = max.max(err);
            } else {
                lost += 1;
            }
        }
        let found = (scene.len() - lost).max(1) as f32;
        println!(
            "{w}x{h}, side {side} r, roi {roi}: mean {:.3} px, max {max:.2} px, lost {lost} of {}",
            sum / found,
            scene.len()
        );
    }
    Ok(())
}
