//! Hostile inputs never panic: every call below returns `Ok` or an `Err`, whatever it is given —
//! tiny frames, regions at and beyond the edges, NaN and out-of-range parameters, frames that
//! change size, and saved trackers whose numbers are absurd.

use fuzzy_color::{
    ColorTracker, FitOptions, FuzzyColorModel, ModelOptions, Rect, Selection, TrackerConfig,
};
use image::{GrayImage, Rgb, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random pixels, with a red patch so most models have something to find.
fn frame(w: u32, h: u32, rng: &mut ChaCha8Rng) -> RgbImage {
    let mut f = RgbImage::from_fn(w, h, |_, _| Rgb([rng.random(), rng.random(), rng.random()]));
    for y in 0..h / 2 {
        for x in 0..w / 2 {
            f.put_pixel(x, y, Rgb([200, 30, 40]));
        }
    }
    f
}

/// Regions at every corner and edge, partly and wholly outside, empty and enormous.
fn regions(w: u32, h: u32) -> Vec<Rect> {
    let mut r = vec![
        Rect::new(0, 0, 1, 1),
        Rect::new(w - 1, h - 1, 1, 1),
        Rect::new(0, h - 1, w, 1),
        Rect::new(w - 1, 0, 1, h),
        Rect::frame(w, h),
        Rect::new(w / 2, h / 2, w, h),
        Rect::new(w, h, 3, 3),
        Rect::new(0, 0, 0, 3),
        Rect::new(u32::MAX - 1, u32::MAX - 1, 5, 5),
        Rect::new(0, 0, u32::MAX, u32::MAX),
    ];
    r.push(Rect::new(0, 0, w.min(3), h.min(3)));
    r
}

const SIZES: [(u32, u32); 6] = [(1, 1), (1, 7), (7, 1), (2, 2), (17, 3), (40, 33)];

#[test]
fn tiny_frames_and_regions_at_the_edges() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let options = ModelOptions::default();
    for (w, h) in SIZES {
        let f = frame(w, h, &mut rng);
        let mask = GrayImage::from_fn(w, h, |x, _| image::Luma([(x % 2) as u8]));
        let _ = FuzzyColorModel::fit(&f, Selection::Mask(&mask), &options);
        let _ = FuzzyColorModel::fit_multicolor(&f, Selection::Mask(&mask), &options);
        for roi in regions(w, h) {
            let _ = FuzzyColorModel::fit_multicolor(&f, Selection::Roi(roi), &options);
            let Ok(model) = FuzzyColorModel::fit(&f, Selection::Roi(roi), &options) else {
                continue;
            };
            for alpha in [f32::NAN, -1.0, 0.0, 1e-9, 0.2, 1.0, 2.0, f32::INFINITY] {
                let _ = model.alpha_cut(&f, alpha);
            }
            let _ = model.membership(&f);
            for start in regions(w, h) {
                let Ok(t) = ColorTracker::new(model.clone(), TrackerConfig::default()) else {
                    continue;
                };
                let Ok(mut t) = t.with_start(start) else {
                    continue;
                };
                for _ in 0..3 {
                    let next = frame(w, h, &mut rng);
                    let track = t.update(&next).expect("same-size frames are accepted");
                    assert!(track.center_x.is_finite() && track.center_y.is_finite());
                }
                // A frame of another size is an error; after `reset` any size is accepted.
                assert!(t.update(&frame(w + 1, h, &mut rng)).is_err());
                assert!(t.update_raw(&[], 0, 0, 3).is_err());
                assert!(t.update_raw(&[0; 4], 2, 2, 1).is_err());
                t.reset();
                assert!(t.update(&frame(h, w + 2, &mut rng)).is_ok());
            }
        }
    }
}

#[test]
fn nan_and_out_of_range_parameters_are_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let f = frame(40, 30, &mut rng);
    let roi = Selection::Roi(Rect::new(2, 2, 12, 10));
    let d = ModelOptions::default();
    for bad in [f32::NAN, f32::INFINITY, -1.0] {
        for o in [
            ModelOptions {
                min_half_width: bad,
                ..d
            },
            ModelOptions {
                bandwidth: bad,
                ..d
            },
            ModelOptions {
                min_share: bad,
                ..d
            },
            ModelOptions { max_leak: bad, ..d },
            ModelOptions {
                leak_alpha: bad,
                ..d
            },
            ModelOptions {
                fit: FitOptions { tail: bad, ..d.fit },
                ..d
            },
            ModelOptions {
                fit: FitOptions {
                    edge_membership: bad,
                    ..d.fit
                },
                ..d
            },
        ] {
            // The fit options' own checks may accept a value the fit then clamps; what matters
            // is that nothing panics and a model that comes out is usable.
            if let Ok(m) = FuzzyColorModel::fit(&f, roi, &o) {
                let _ = m.alpha_cut(&f, 0.2);
            }
            let _ = FuzzyColorModel::fit_multicolor(&f, roi, &o);
        }
    }
    for slices in [0, 5, usize::MAX] {
        let o = ModelOptions {
            max_slices: slices,
            ..d
        };
        assert!(FuzzyColorModel::fit(&f, roi, &o).is_err());
    }
    let model = FuzzyColorModel::fit(&f, roi, &d).unwrap();
    let c = TrackerConfig::default();
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1.0] {
        for cfg in [
            TrackerConfig { alpha: bad, ..c },
            TrackerConfig { gamma: bad, ..c },
            TrackerConfig { max_step: bad, ..c },
            TrackerConfig {
                refine_step: bad,
                ..c
            },
            TrackerConfig {
                window_scale: bad,
                ..c
            },
            TrackerConfig {
                max_growth: bad,
                ..c
            },
            TrackerConfig {
                min_presence: bad,
                ..c
            },
            TrackerConfig {
                min_confidence: bad,
                ..c
            },
        ] {
            assert!(ColorTracker::new(model.clone(), cfg).is_err(), "{cfg:?}");
        }
    }
    // Extreme but valid integers run.
    let cfg = TrackerConfig {
        window_pad: u32::MAX,
        max_refinements: 1000,
        min_pixels: usize::MAX,
        min_adapt_pixels: usize::MAX,
        ..c
    };
    let mut t = ColorTracker::new(model, cfg).unwrap();
    assert!(!t.update(&f).unwrap().found);
}

#[test]
fn saved_trackers_with_absurd_numbers_are_refused_or_run() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let f = frame(40, 30, &mut rng);
    let mut t = ColorTracker::from_selection(
        &f,
        Selection::Roi(Rect::new(2, 2, 12, 10)),
        &ModelOptions::default(),
        TrackerConfig::default(),
    )
    .unwrap();
    t.update(&f).unwrap();
    let saved: serde_json::Value = serde_json::to_value(&t).unwrap();
    let huge = serde_json::json!(1e38);
    let edits: Vec<(&[&str], serde_json::Value)> = vec![
        (&["state", "frame"], serde_json::json!(u64::MAX)),
        (&["state", "typical_sigma"], huge.clone()),
        (&["state", "typical_pixels"], huge.clone()),
        (&["state", "velocity"], serde_json::json!([1e38, -1e38])),
        (
            &["state", "last"],
            serde_json::json!({"center": [1e38, 5.0], "sigma": 1e38}),
        ),
        (&["state", "sigma"], huge.clone()),
        (&["state", "typical_texture"], huge.clone()),
        (&["state", "typical_texture"], serde_json::json!(-5.0)),
        // A typical size so small that every region is swollen: the solid-disc path runs.
        (&["state", "typical_pixels"], serde_json::json!(1.0)),
        (&["state", "known"], serde_json::json!([-1e38, 1e38])),
        (
            &["state", "start"],
            serde_json::json!({"x": 4294967295u32, "y": 0, "width": 4294967295u32, "height": 1}),
        ),
        (&["size"], serde_json::json!([40, 30])),
        (&["size"], serde_json::json!([4294967295u32, 4294967295u32])),
        (&["size"], serde_json::json!([0, 30])),
    ];
    for (path, value) in edits {
        let mut v = saved.clone();
        let mut slot = &mut v;
        for key in path {
            slot = &mut slot[*key];
        }
        *slot = value;
        let Ok(mut back) = serde_json::from_value::<ColorTracker>(v) else {
            continue;
        };
        for _ in 0..3 {
            if let Ok(track) = back.update(&f) {
                assert!(
                    track.center_x.is_finite() && track.center_y.is_finite(),
                    "{path:?}"
                );
            }
        }
    }
}
