//! The paper's §2.3 experiment (Figs. 6 and 7) as a function that returns its report: the CLI
//! (`softvision track --synthetic`, `softvision reproduce`), Python and the tests all call
//! [`paper_sequence`] and only format what it returns.
//!
//! The adaptive tracker and the fixed model (γ = 0) run side by side on the generated ball
//! sequence ([`crate::synthetic`]), both fitted on frame 0's ROI (the ball's bounding square) and
//! started there.
//!
//! ```
//! use fuzzy_color::experiments::{paper_sequence, PaperOptions};
//! use fuzzy_color::BallSceneConfig;
//! let report = paper_sequence(&PaperOptions {
//!     scene: BallSceneConfig { frames: 24, ..BallSceneConfig::scaled(320, 240) },
//!     ..PaperOptions::default()
//! })?;
//! assert_eq!(report.frames.len(), 24);
//! assert!(report.adaptive.max_error_px <= report.paper_max_error_px);
//! # Ok::<(), fuzzy_color::Error>(())
//! ```

use crate::synthetic::{BallScene, BallSceneConfig, GroundTruth};
use crate::{ColorTracker, Error, FuzzyColorModel, ModelOptions, Selection, Track, TrackerConfig};
use image::RgbImage;
use serde::Serialize;
use std::time::Instant;

/// The largest position error the paper reports for its tracker (Fig. 6: "between 4 pixels").
pub const PAPER_MAX_ERROR_PX: f64 = 4.0;

/// What [`paper_sequence`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperOptions {
    /// The generated sequence; the default is the paper-sized 640×480, 100 frames.
    pub scene: BallSceneConfig,
    /// The adaptive tracker's configuration (the fixed one is the same with γ = 0).
    pub tracker: TrackerConfig,
    /// How the model is fitted on frame 0.
    pub model: ModelOptions,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            scene: BallSceneConfig::default(),
            tracker: TrackerConfig::default(),
            model: ModelOptions::default(),
        }
    }
}

impl PaperOptions {
    /// The `--quick` size of `softvision reproduce`: 30 frames at 320×240.
    pub fn quick() -> Self {
        Self {
            scene: BallSceneConfig {
                frames: 30,
                ..BallSceneConfig::scaled(320, 240)
            },
            ..Self::default()
        }
    }
}

/// One frame of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameRecord {
    /// The scene's ground truth.
    pub truth: GroundTruth,
    /// The adaptive tracker's answer.
    pub adaptive: Track,
    /// Its distance to the true centre, px.
    pub adaptive_error_px: f32,
    /// The fixed model's answer.
    pub fixed: Track,
    /// Its distance to the true centre, px.
    pub fixed_error_px: f32,
}

/// One tracker's summary over the sequence (errors over the frames where it found the target).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Mean distance to the true centre, px.
    pub mean_error_px: f64,
    /// Largest distance to the true centre, px.
    pub max_error_px: f64,
    /// Frames within [`PAPER_MAX_ERROR_PX`] of the truth.
    pub frames_within_4px: usize,
    /// Frames where the target was not found.
    pub frames_lost: usize,
    /// Mean wall time of an update, ms (measured; the only field that varies run to run).
    pub ms_per_frame: f64,
}

/// The report of [`paper_sequence`]: every frame, and each tracker's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperReport {
    /// The sequence that was run.
    pub width: u32,
    /// Its height.
    pub height: u32,
    /// Its sensor-noise seed.
    pub seed: u64,
    /// The paper's bound, for the reader: [`PAPER_MAX_ERROR_PX`].
    pub paper_max_error_px: f64,
    /// The adaptive tracker (γ of [`PaperOptions::tracker`]).
    pub adaptive: Summary,
    /// The fixed model (γ = 0).
    pub fixed: Summary,
    /// Every frame, in order.
    pub frames: Vec<FrameRecord>,
    /// The adaptive tracker's model after the last frame.
    pub adapted_model: FuzzyColorModel,
}

/// Runs the experiment; see the [module docs](self).
pub fn paper_sequence(options: &PaperOptions) -> Result<PaperReport, Error> {
    paper_sequence_with(options, |_, _| {})
}

/// [`paper_sequence`], calling `on_frame` with each frame's record and pixels as it goes (for
/// overlays, per-frame output or a progress bar).
pub fn paper_sequence_with(
    options: &PaperOptions,
    mut on_frame: impl FnMut(&FrameRecord, &RgbImage),
) -> Result<PaperReport, Error> {
    let config = options.scene;
    let scene = BallScene::new(config)?;
    let (first, t0) = scene.render(0);
    let roi = t0.roi(config.width, config.height);
    let make = |gamma: f32| {
        ColorTracker::from_selection(
            &first,
            Selection::Roi(roi),
            &options.model,
            TrackerConfig {
                gamma,
                ..options.tracker
            },
        )
    };
    let mut adaptive = make(options.tracker.gamma)?;
    let mut fixed = make(0.0)?;
    let mut seconds = [0f64; 2];
    let mut frames = Vec::with_capacity(scene.len());
    let mut frame = first;
    let error =
        |t: &Track, g: &GroundTruth| (t.center_x - g.center_x).hypot(t.center_y - g.center_y);
    for i in 0..scene.len() {
        let truth = scene.render_into(i, &mut frame);
        let start = Instant::now();
        let a = adaptive.update(&frame)?;
        seconds[0] += start.elapsed().as_secs_f64();
        let start = Instant::now();
        let f = fixed.update(&frame)?;
        seconds[1] += start.elapsed().as_secs_f64();
        let record = FrameRecord {
            truth,
            adaptive: a,
            adaptive_error_px: error(&a, &truth),
            fixed: f,
            fixed_error_px: error(&f, &truth),
        };
        on_frame(&record, &frame);
        frames.push(record);
    }
    let n = frames.len().max(1) as f64;
    let summary = |pick: fn(&FrameRecord) -> (bool, f32), secs: f64| {
        let errors: Vec<f64> = frames
            .iter()
            .map(pick)
            .filter(|p| p.0)
            .map(|p| f64::from(p.1))
            .collect();
        Summary {
            mean_error_px: errors.iter().sum::<f64>() / errors.len().max(1) as f64,
            max_error_px: errors.iter().copied().fold(0.0, f64::max),
            frames_within_4px: errors.iter().filter(|&&e| e <= PAPER_MAX_ERROR_PX).count(),
            frames_lost: frames.len() - errors.len(),
            ms_per_frame: secs / n * 1e3,
        }
    };
    Ok(PaperReport {
        width: config.width,
        height: config.height,
        seed: config.seed,
        paper_max_error_px: PAPER_MAX_ERROR_PX,
        adaptive: summary(|r| (r.adaptive.found, r.adaptive_error_px), seconds[0]),
        fixed: summary(|r| (r.fixed.found, r.fixed_error_px), seconds[1]),
        frames,
        adapted_model: adaptive.model().clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's claim on a short, small sequence: the adaptive tracker within 4 px on every
    /// frame with a mean under 1 px, never lost; the fixed model measured beside it.
    #[test]
    fn the_adaptive_tracker_keeps_the_papers_bound() {
        let report = paper_sequence(&PaperOptions {
            scene: BallSceneConfig {
                frames: 24,
                ..BallSceneConfig::scaled(320, 240)
            },
            ..PaperOptions::default()
        })
        .unwrap();
        assert_eq!(report.frames.len(), 24);
        let a = report.adaptive;
        assert!(a.max_error_px <= PAPER_MAX_ERROR_PX, "{a:?}");
        assert!(a.mean_error_px <= 1.0, "{a:?}");
        assert_eq!((a.frames_lost, a.frames_within_4px), (0, 24), "{a:?}");
        for r in &report.frames {
            assert!(r.adaptive.found && r.adaptive_error_px <= 4.0, "{r:?}");
        }
    }
}
