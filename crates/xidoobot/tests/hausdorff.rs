//! The matcher: exact against a brute-force Hausdorff distance, robust to missing edges and
//! clutter, and the Monte Carlo search agreeing with the exhaustive one.

use image::{GrayImage, Luma};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use xidoobot::hausdorff::{
    directed_hausdorff, edge_scene, landmark_model, partial_hausdorff, DistanceImage, EdgeModel,
    EdgeSceneConfig, HausdorffMatcher, MatcherConfig,
};

#[test]
fn distance_transform_hausdorff_equals_brute_force_on_integer_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let mut edges = GrayImage::new(64, 48);
        let mut b = Vec::new();
        for _ in 0..rng.random_range(1..40) {
            let (x, y) = (rng.random_range(0..64u32), rng.random_range(0..48u32));
            edges.put_pixel(x, y, Luma([255]));
            b.push([f64::from(x), f64::from(y)]);
        }
        let a: Vec<[f32; 2]> = (0..50)
            .map(|_| {
                [
                    rng.random_range(-10..10) as f32,
                    rng.random_range(-8..8) as f32,
                ]
            })
            .collect();
        let model = EdgeModel::new(a.clone()).unwrap();
        let dt = DistanceImage::from_edges(&edges).unwrap();
        let (tx, ty) = (30, 22);
        let placed: Vec<[f64; 2]> = a
            .iter()
            .map(|p| [f64::from(p[0]) + 30.0, f64::from(p[1]) + 22.0])
            .collect();
        let want = directed_hausdorff(&placed, &b);
        let got = partial_hausdorff(&model, &dt, tx, ty, 1.0, 1.0).unwrap();
        assert!((f64::from(got) - want).abs() < 1e-4, "{got} vs {want}");
    }
}

#[test]
fn directed_hausdorff_edge_cases() {
    assert_eq!(directed_hausdorff(&[], &[[0.0, 0.0]]), 0.0);
    assert_eq!(directed_hausdorff(&[[0.0, 0.0]], &[]), f64::INFINITY);
    assert_eq!(
        directed_hausdorff(&[[0.0, 0.0], [3.0, 4.0]], &[[0.0, 0.0]]),
        5.0
    );
    // Directed: from the far set's side it is small.
    assert_eq!(
        directed_hausdorff(&[[0.0, 0.0]], &[[0.0, 0.0], [3.0, 4.0]]),
        0.0
    );
}

fn agreement(config: &EdgeSceneConfig, frames: u64) -> (u64, u64) {
    let model = landmark_model();
    let mut mc = HausdorffMatcher::new(model.clone(), MatcherConfig::default()).unwrap();
    let (mut same, mut right, mut exhaustive_right) = (0, 0, 0);
    for seed in 0..frames {
        let (edges, truth) = edge_scene(&model, config, seed);
        let dt = DistanceImage::from_edges(&edges).unwrap();
        let a = mc.locate_in(&dt);
        let b = mc.locate_exhaustive_in(&dt);
        assert!(b.found, "seed {seed}: exhaustive lost the model");
        exhaustive_right += u64::from(
            (b.center_x - truth.0 as f32).abs() <= 1.0
                && (b.center_y - truth.1 as f32).abs() <= 1.0,
        );
        same +=
            u64::from(a.center_x == b.center_x && a.center_y == b.center_y && a.scale == b.scale);
        right += u64::from(
            (a.center_x - truth.0 as f32).abs() <= 1.0
                && (a.center_y - truth.1 as f32).abs() <= 1.0,
        );
    }
    eprintln!(
        "same {same}, monte carlo right {right}, exhaustive right {exhaustive_right} of {frames}"
    );
    (same, right)
}

#[test]
fn monte_carlo_matches_exhaustive_with_30_percent_missing_and_clutter() {
    let (same, right) = agreement(&EdgeSceneConfig::default(), 200);
    assert!(same >= 198, "same placement as exhaustive on {same}/200");
    // The exhaustive search itself is within 1 px on 198/200 of these scenes (measured).
    assert!(right >= 194, "within 1 px of the truth on {right}/200");
}

#[test]
fn the_scene_discriminates_a_sampled_search_without_rescoring() {
    // A peer that trusts its sample (one candidate, no full-model re-scoring) is
    // often wrong on the same scenes: the test above is not passed by sampling alone.
    let model = landmark_model();
    let config = MatcherConfig {
        candidates: 1,
        ..MatcherConfig::default()
    };
    let mut naive = HausdorffMatcher::new(model.clone(), config).unwrap();
    let mut wrong = 0;
    for seed in 0..100 {
        let (edges, truth) = edge_scene(&model, &EdgeSceneConfig::default(), seed);
        let dt = DistanceImage::from_edges(&edges).unwrap();
        let m = naive.locate_in(&dt);
        wrong += u32::from(
            (m.center_x - truth.0 as f32).abs() > 1.0 || (m.center_y - truth.1 as f32).abs() > 1.0,
        );
    }
    assert!(
        wrong >= 5,
        "the naive sampled search was wrong on only {wrong}/100"
    );
}

#[test]
fn finds_the_scale_the_model_was_drawn_at() {
    let model = landmark_model();
    let scene = EdgeSceneConfig {
        scale: 1.1,
        ..EdgeSceneConfig::default()
    };
    let mut mc = HausdorffMatcher::new(model.clone(), MatcherConfig::default()).unwrap();
    for seed in 0..20 {
        let (edges, truth) = edge_scene(&model, &scene, seed);
        let m = mc.locate_in(&DistanceImage::from_edges(&edges).unwrap());
        assert_eq!(m.scale, 1.1, "seed {seed}");
        // Rounded offsets at 1.1 make neighbouring placements nearly equal: ±1 px.
        assert!(
            (m.center_x - truth.0 as f32).abs() <= 1.0
                && (m.center_y - truth.1 as f32).abs() <= 1.0,
            "seed {seed}"
        );
        assert!(
            m.inlier_fraction > 0.6 && m.inlier_fraction < 0.95,
            "seed {seed}: {}",
            m.inlier_fraction
        );
    }
}

#[test]
fn nothing_to_match_is_not_found_and_no_panic() {
    let model = landmark_model();
    let mut mc = HausdorffMatcher::new(model, MatcherConfig::default()).unwrap();
    let blank = GrayImage::new(40, 30);
    let m = mc.locate(&blank).unwrap();
    assert!(!m.found);
    assert_eq!(m.inlier_fraction, 0.0);
    assert!(mc.locate(&GrayImage::new(0, 0)).is_err());
    // A frame smaller than the model: still an answer, not a panic.
    let tiny = GrayImage::from_pixel(3, 2, Luma([200]));
    assert!(!mc.locate(&tiny).unwrap().found);
}

#[test]
fn same_seed_same_answers() {
    let model = landmark_model();
    let run = || {
        let mut mc = HausdorffMatcher::new(
            model.clone(),
            MatcherConfig {
                seed: 9,
                ..MatcherConfig::default()
            },
        )
        .unwrap();
        (0..10)
            .map(|s| {
                let (e, _) = edge_scene(
                    &model,
                    &EdgeSceneConfig {
                        missing: 0.5,
                        ..EdgeSceneConfig::default()
                    },
                    s,
                );
                mc.locate_in(&DistanceImage::from_edges(&e).unwrap())
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn bad_parameters_are_errors() {
    assert!(EdgeModel::new(vec![]).is_err());
    assert!(EdgeModel::new(vec![[f32::NAN, 0.0]]).is_err());
    assert!(EdgeModel::circle(0.0, 10).is_err());
    assert!(EdgeModel::from_edges(&GrayImage::new(4, 4)).is_err());
    let model = landmark_model();
    for bad in [
        MatcherConfig {
            tau: 0.0,
            ..MatcherConfig::default()
        },
        MatcherConfig {
            fraction: 1.5,
            ..MatcherConfig::default()
        },
        MatcherConfig {
            sample_size: 0,
            ..MatcherConfig::default()
        },
        MatcherConfig {
            candidates: 0,
            ..MatcherConfig::default()
        },
        MatcherConfig {
            scales: vec![],
            ..MatcherConfig::default()
        },
        MatcherConfig {
            scales: vec![-1.0],
            ..MatcherConfig::default()
        },
    ] {
        assert!(HausdorffMatcher::new(model.clone(), bad).is_err());
    }
    let dt = DistanceImage::from_edges(&GrayImage::from_pixel(4, 4, Luma([255]))).unwrap();
    assert!(partial_hausdorff(&model, &dt, 0, 0, 1.0, 0.0).is_err());
}

#[test]
fn edge_image_search_equals_distance_transform_search() {
    // The frame path builds its costs from the edges (no distance transform) and reads the
    // report's distances by a ring search: the same matches, partial distances included.
    let model = landmark_model();
    let mut on_edges = HausdorffMatcher::new(model.clone(), MatcherConfig::default()).unwrap();
    let mut on_dt = HausdorffMatcher::new(model.clone(), MatcherConfig::default()).unwrap();
    for seed in 0..30 {
        let scene = EdgeSceneConfig {
            missing: [0.0, 0.3, 0.6][seed as usize % 3],
            ..EdgeSceneConfig::default()
        };
        let (edges, _) = edge_scene(&model, &scene, seed);
        let dt = DistanceImage::from_edges(&edges).unwrap();
        assert_eq!(
            on_edges.locate_edges(&edges),
            on_dt.locate_in(&dt),
            "seed {seed}"
        );
        assert_eq!(
            on_edges.locate_edges_in_window(&edges, [40, 30, 200, 150]),
            on_dt.locate_in_window(&dt, [40, 30, 200, 150]),
            "seed {seed}"
        );
    }
    // tau = 2.5 reaches more offsets; a sparse frame sends the report's distances past the
    // ring search.
    let config = MatcherConfig {
        tau: 2.5,
        ..MatcherConfig::default()
    };
    let mut on_edges = HausdorffMatcher::new(model.clone(), config.clone()).unwrap();
    let mut on_dt = HausdorffMatcher::new(model.clone(), config).unwrap();
    let mut sparse = GrayImage::new(120, 90);
    for (x, y) in [(3, 4), (100, 80), (60, 45), (61, 45)] {
        sparse.put_pixel(x, y, Luma([255]));
    }
    for edges in [edge_scene(&model, &EdgeSceneConfig::default(), 7).0, sparse] {
        let dt = DistanceImage::from_edges(&edges).unwrap();
        let (a, b) = (on_edges.locate_edges(&edges), on_dt.locate_in(&dt));
        assert_eq!(a, b);
    }
}

#[test]
fn distance_transform_matches_brute_force_everywhere() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut edges = GrayImage::new(50, 40);
    let mut pts = Vec::new();
    for _ in 0..12 {
        let (x, y) = (rng.random_range(0..50u32), rng.random_range(0..40u32));
        edges.put_pixel(x, y, Luma([255]));
        pts.push([f64::from(x), f64::from(y)]);
    }
    let dt = DistanceImage::from_edges(&edges).unwrap();
    for y in 0..40 {
        for x in 0..50 {
            let want = directed_hausdorff(&[[f64::from(x), f64::from(y)]], &pts);
            assert!((f64::from(dt.get(x, y)) - want).abs() < 1e-4);
        }
    }
}
