//! One pixel convention across the workspace: pixel centres at integer coordinates (as OpenCV and
//! scikit-image), so pixel `(x, y)` covers `[x − ½, x + ½] × [y − ½, y + ½]`.
//!
//! One disc is drawn and every component that reports an image position must agree on its
//! centre to 0.01 px: the colour tracker (`fuzzy_color`), the circle detector (`ga_circle`) and
//! the servo's image error (`geno_fuzzy`, target minus the frame's centre ((W − 1)/2, (H − 1)/2)).
//! A component using "centres at integer + ½" would be off by 0.5 px here.

use softvision::fuzzy_color::{ColorTracker, ModelOptions, Rect, Selection, TrackerConfig};
use softvision::ga_circle::{detect_circles, CircleOptions};
use softvision::image::{Rgb, RgbImage};

const DISC: [u8; 3] = [220, 30, 40];
const BACKGROUND: [u8; 3] = [200, 200, 200];

/// A hard-edged disc of radius `r` about `(cx, cy)`: a pixel is on it when its centre `(x, y)`
/// is within `r`. With the centre on a pixel centre or a pixel corner the drawn disc is
/// symmetric about it, so its true centre is exactly `(cx, cy)`.
fn disc(cx: f32, cy: f32, r: f32) -> RgbImage {
    RgbImage::from_fn(120, 100, |x, y| {
        let (dx, dy) = (x as f32 - cx, y as f32 - cy);
        Rgb(if dx * dx + dy * dy <= r * r {
            DISC
        } else {
            BACKGROUND
        })
    })
}

fn tracker_centre(img: &RgbImage, roi: Rect) -> (f32, f32) {
    let mut tracker = ColorTracker::from_selection(
        img,
        Selection::Roi(roi),
        &ModelOptions::default(),
        TrackerConfig::default(),
    )
    .unwrap();
    let t = tracker.update(img).unwrap();
    assert!(t.found, "{t:?}");
    (t.center_x, t.center_y)
}

fn detector_centre(img: &RgbImage) -> (f32, f32) {
    let gray = softvision::image::DynamicImage::ImageRgb8(img.clone()).to_luma8();
    let found = detect_circles(&gray, &CircleOptions::default().max_radius(30.0)).unwrap();
    let c = found.first().expect("the detector finds the disc");
    (c.center_x, c.center_y)
}

#[test]
fn tracker_and_circle_detector_agree_on_a_discs_centre() {
    // Centred on pixel (40, 60) — the example — and on the corner between four pixels.
    for (cx, cy) in [(40.0, 60.0), (70.5, 45.5)] {
        let img = disc(cx, cy, 12.0);
        // The ROI the issue used: the disc's bounding square, roughly.
        let roi = Rect::around(cx, cy, 8.0, 8.0, 120, 100);
        let tracked = tracker_centre(&img, roi);
        let detected = detector_centre(&img);
        for (name, (x, y)) in [("tracker", tracked), ("circle detector", detected)] {
            assert!(
                (x - cx).abs() <= 0.01 && (y - cy).abs() <= 0.01,
                "{name} puts the disc drawn at ({cx}, {cy}) at ({x}, {y})"
            );
        }
        assert!(
            (tracked.0 - detected.0).abs() <= 0.01 && (tracked.1 - detected.1).abs() <= 0.01,
            "tracker {tracked:?} vs circle detector {detected:?}"
        );
    }
}

#[test]
fn the_servos_image_error_agrees_with_what_tracker_and_detector_report() {
    let scenario = softvision::geno_fuzzy::Scenario {
        image_width: 120,
        image_height: 100,
        ..Default::default()
    };
    // (59.5, 49.5) is the 120 × 100 frame's centre: a disc drawn there must give zero error.
    for (cx, cy) in [(59.5f32, 49.5f32), (40.0, 60.0), (70.5, 45.5)] {
        let img = disc(cx, cy, 12.0);
        let roi = Rect::around(cx, cy, 8.0, 8.0, 120, 100);
        let want = [f64::from(cx) - 59.5, f64::from(cy) - 49.5];
        for (name, (x, y)) in [
            ("tracker", tracker_centre(&img, roi)),
            ("circle detector", detector_centre(&img)),
        ] {
            let e = scenario.image_error(f64::from(x), f64::from(y));
            assert!(
                (e[0] - want[0]).abs() <= 0.01 && (e[1] - want[1]).abs() <= 0.01,
                "servo error from the {name}'s ({x}, {y}) is {e:?}, want {want:?}"
            );
        }
    }
}
