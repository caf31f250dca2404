//! Integration tests: accuracy targets on small seeded subsets, bad input, determinism.

use ga_circle::experiments::{
    benchmark, benchmark_options, experiment_options as options, fig9, table1,
};
use ga_circle::synthetic::{experiment_case, Benchmark, ExperimentSet, Scene, Texture, TABLE1};
use ga_circle::{detect, detect_circles, edge_gradients, sobel_edges, CircleOptions, Error};
use image::GrayImage;

/// Mean and max of |e_x|, |e_y|, |e_r| over `cases` (each its own seed), and the number detected
/// within `tolerance` px.
fn run(
    set: ExperimentSet,
    cases: std::ops::Range<usize>,
    tolerance: f32,
) -> ([f32; 3], [f32; 3], usize, usize) {
    let (mut sum, mut max, mut ok, mut n) = ([0f32; 3], [0f32; 3], 0, 0);
    for i in cases {
        let case = experiment_case(set, i);
        let found = detect_circles(&case.image, &options(set).seed(i as u64)).unwrap();
        for &(x, y, r) in &case.truth {
            n += 1;
            let best = found
                .iter()
                .map(|c| {
                    [
                        (c.center_x - x).abs(),
                        (c.center_y - y).abs(),
                        (c.radius - r).abs(),
                    ]
                })
                .min_by(|a, b| (a[0] + a[1]).total_cmp(&(b[0] + b[1])));
            if let Some(e) = best.filter(|e| e.iter().all(|&v| v <= tolerance)) {
                ok += 1;
                for k in 0..3 {
                    sum[k] += e[k];
                    max[k] = max[k].max(e[k]);
                }
            }
        }
    }
    let mean = sum.map(|s| s / ok.max(1) as f32);
    (mean, max, ok, n)
}

#[test]
fn table1_subset_meets_the_accuracy_targets() {
    // The experiment itself, each of the ten images with two seeds.
    let report = table1(2).unwrap();
    assert_eq!((report.runs.len(), report.images.len()), (20, 10));
    assert_eq!(
        report.all.detected, 20,
        "every Table 1 circle within 0.5 px"
    );
    assert!(report
        .runs
        .iter()
        .all(|r| r.error.unwrap().iter().all(|&e| e <= 0.2)));
    assert!(
        report.all.mean_error.iter().all(|&m| m <= 0.05),
        "{:?}",
        report.all
    );
    assert!(report.within_paper_bound());
    for (image, &(x, y, r)) in report.images.iter().zip(&TABLE1) {
        assert_eq!(image.truth, [x, y, r]);
        assert!(
            (image.mean_detected[2] - f64::from(r)).abs() < 0.1,
            "{image:?}"
        );
    }
    // The paper's three-point circles: within a pixel, and coarser than the refined ones.
    let plain = &report.without_refinement;
    assert_eq!(plain.detected, 20, "{plain:?}");
    assert!(plain.mean_error.iter().sum::<f64>() > 3.0 * report.all.mean_error.iter().sum::<f64>());
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(json["images"][7]["paper"]["max_error"][0], 0.194);
    assert_eq!(json["all"]["detected"], 20);
}

#[test]
fn fig9_covers_the_radii_and_finds_every_disc() {
    let report = fig9(1).unwrap();
    let radii: Vec<f32> = report.points.iter().map(|p| p.radius).collect();
    assert_eq!(radii, (1..=15).map(|k| 8.0 * k as f32).collect::<Vec<_>>());
    assert!(report
        .points
        .iter()
        .all(|p| p.found == 1 && p.median_ms > 0.0));
    assert!(report.growth_exponent.is_finite());
}

#[test]
fn subpixel_subset_mean_error_below_a_tenth_of_a_pixel() {
    let (mean, max, ok, n) = run(ExperimentSet::Subpixel, 0..12, 1.0);
    assert_eq!(ok, n);
    assert!(mean.iter().all(|&m| m <= 0.1), "mean {mean:?} max {max:?}");
}

#[test]
fn noise_sigma_40_subset_within_one_pixel() {
    let (_, _, ok, n) = run(ExperimentSet::Noise(40.0), 0..10, 1.0);
    assert_eq!(ok, n);
}

#[test]
fn occlusion_40_percent_subset_within_one_pixel() {
    let (_, _, ok, n) = run(ExperimentSet::Occlusion(0.4), 0..10, 1.0);
    assert_eq!(ok, n);
}

#[test]
fn several_circles_are_all_found_sorted_and_in_range() {
    let set = ExperimentSet::Multi(5);
    let (_, _, ok, n) = run(set, 0..3, 1.0);
    assert_eq!(ok, n);
    let case = experiment_case(set, 0);
    let found = detect_circles(&case.image, &options(set)).unwrap();
    assert_eq!(found.len(), 5);
    assert!(found.windows(2).all(|w| w[0].score >= w[1].score));
    assert!(found.iter().all(|c| (8.0..=48.0).contains(&c.radius)));
}

#[test]
fn refinement_is_what_makes_the_circles_sub_pixel() {
    // The paper's plain three-point circle is within a pixel or so; the refinement is better.
    let set = ExperimentSet::Subpixel;
    let err = |refine: bool| {
        (0..6)
            .map(|i| {
                let case = experiment_case(set, i);
                let c = detect_circles(&case.image, &options(set).refine(refine).seed(i as u64))
                    .unwrap()[0];
                let (x, y, r) = case.truth[0];
                (c.center_x - x).abs() + (c.center_y - y).abs() + (c.radius - r).abs()
            })
            .sum::<f32>()
            / 6.0
    };
    let (plain, refined) = (err(false), err(true));
    assert!(
        plain < 3.0,
        "three-point circles: mean summed error {plain}"
    );
    assert!(
        refined < 0.1 && refined < plain / 3.0,
        "{refined} vs {plain}"
    );
}

#[test]
fn radii_stay_in_range_even_when_the_circle_does_not() {
    let image = Scene::new(128, 128).disk(64.0, 64.0, 30.0).render();
    for (lo, hi) in [(10.0, 20.0), (35.0, 50.0)] {
        let opts = CircleOptions::default()
            .min_radius(lo)
            .max_radius(hi)
            .max_circles(3);
        for c in detect_circles(&image, &opts).unwrap() {
            assert!((lo..=hi).contains(&c.radius), "{c:?} outside [{lo}, {hi}]");
        }
    }
}

#[test]
fn same_seed_same_circles_and_threads_do_not_matter() {
    let case = experiment_case(ExperimentSet::Multi(5), 1);
    let opts = options(ExperimentSet::Multi(5)).seed(9);
    let a = detect_circles(&case.image, &opts).unwrap();
    assert_eq!(a, detect_circles(&case.image, &opts).unwrap());
    assert_eq!(
        a,
        detect_circles(&case.image, &opts.clone().parallel(true)).unwrap()
    );
}

#[test]
fn too_few_edge_points_is_an_empty_result() {
    let flat = GrayImage::new(32, 32);
    assert!(detect_circles(&flat, &CircleOptions::default())
        .unwrap()
        .is_empty());
    let tiny = GrayImage::from_raw(2, 1, vec![0, 255]).unwrap();
    assert!(
        detect_circles(&tiny, &CircleOptions::default().min_radius(0.5))
            .unwrap()
            .is_empty()
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    let img = GrayImage::new(16, 16);
    let err = detect_circles(
        &img,
        &CircleOptions::default().min_radius(10.0).max_radius(5.0),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "max_radius",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("min_radius"));
    let err = detect_circles(&GrayImage::new(0, 5), &CircleOptions::default()).unwrap_err();
    assert!(matches!(err, Error::EmptyImage { .. }), "{err}");
    for opts in [
        CircleOptions::default().min_radius(0.0),
        CircleOptions::default().min_radius(f32::NAN),
        CircleOptions::default().max_circles(0),
        CircleOptions::default().edge_threshold(-1.0),
        CircleOptions::default().population_size(1),
        CircleOptions::default().min_score(2.0),
        CircleOptions::default().population_size(usize::MAX),
        CircleOptions::default().max_radius(f32::NAN),
    ] {
        assert!(
            matches!(
                detect_circles(&img, &opts),
                Err(Error::InvalidParameter { .. })
            ),
            "{opts:?}"
        );
    }
}

#[test]
fn an_unbounded_max_radius_is_clamped_not_a_panic() {
    let image = Scene::new(64, 64).disk(30.0, 33.0, 12.0).render();
    let found =
        detect_circles(&image, &CircleOptions::default().max_radius(f32::INFINITY)).unwrap();
    assert!((found[0].radius - 12.0).abs() < 0.2, "{found:?}");
    let gradients = sobel_edges(&image).unwrap();
    let mut edges = gradients.threshold(128.0);
    let err = ga_circle::detect_in_edges(
        &mut edges,
        &gradients,
        (10.0, 5.0),
        &CircleOptions::default(),
    );
    assert!(matches!(err, Err(Error::InvalidParameter { .. })));
}

#[test]
fn our_sobel_matches_imageproc() {
    let case = experiment_case(ExperimentSet::Noise(20.0), 3);
    let ours = sobel_edges(&case.image).unwrap();
    // imageproc 0.27 returns the magnitude as u16 (√(gx² + gy²), rounded down by its cast).
    let reference = imageproc::gradients::sobel_gradients(&case.image);
    let mag = ours.magnitude_image();
    let mut worst = 0f32;
    for (a, b) in mag.pixels().zip(reference.pixels()) {
        worst = worst.max((a.0[0] - f32::from(b.0[0])).abs());
    }
    assert!(worst <= 1.0, "largest difference {worst}");
}

#[test]
fn rgb_images_work_through_the_dynamic_entry_point() {
    let gray = Scene::new(96, 96).disk(40.5, 50.25, 18.0).render();
    let rgb = image::DynamicImage::ImageLuma8(gray).to_rgb8();
    let found = ga_circle::detect_circles_dynamic(
        &image::DynamicImage::ImageRgb8(rgb),
        &CircleOptions::default(),
    )
    .unwrap();
    assert!(
        (found[0].center_x - 40.5).abs() < 0.2 && (found[0].radius - 18.0).abs() < 0.2,
        "{found:?}"
    );
}

#[test]
fn random_images_and_options_never_panic() {
    use genetic::rand::{Rng, SeedableRng};
    let mut rng = genetic::ChaCha8Rng::seed_from_u64(77);
    for _ in 0..150 {
        let (w, h) = (rng.random_range(1..40u32), rng.random_range(1..40u32));
        let data = (0..w * h).map(|_| rng.random::<u8>()).collect();
        let image = GrayImage::from_raw(w, h, data).unwrap();
        let options = CircleOptions {
            min_radius: rng.random_range(0.1..20.0),
            max_radius: if rng.random::<bool>() {
                None
            } else {
                Some(rng.random_range(0.1..100.0))
            },
            max_circles: rng.random_range(1..4),
            edge_threshold: rng.random::<bool>().then(|| rng.random_range(0.0..1443.0)),
            presmooth: rng.random::<bool>().then(|| rng.random()),
            center_margin: rng.random_range(0.0..50.0),
            completeness_weight: rng.random(),
            preferred_radius: rng.random::<bool>().then(|| rng.random_range(1.0..30.0)),
            population_size: rng.random_range(2..20),
            max_generations: rng.random_range(1..5),
            seed: rng.random(),
            ..CircleOptions::default()
        };
        let (lo, hi) = (options.min_radius, options.max_radius);
        match detect_circles(&image, &options) {
            Ok(found) => {
                let hi = options.radius_range(w, h).unwrap().1;
                assert!(
                    found.iter().all(|c| c.radius >= lo && c.radius <= hi),
                    "{found:?}"
                );
            }
            Err(e) => {
                let m = options.center_margin;
                let largest = (w as f32 + m).hypot(h as f32 + m);
                assert!(
                    hi.is_some_and(|hi| hi < lo) || lo > largest,
                    "unexpected error {e}"
                );
            }
        }
    }
}

/// A short run of a benchmark subset with the defaults (only the radius range and circle count
/// given): found fraction, mean errors, false circles.
fn short(set: Benchmark, n: usize) -> (f64, [f64; 3], usize) {
    let r = benchmark(set, 0..n, &benchmark_options(set)).unwrap();
    (r.found_fraction(), r.mean_error(), r.false_circles())
}

#[test]
fn defaults_clean_subset_mean_error_within_five_hundredths() {
    let (found, mean, false_circles) = short(Benchmark::Clean, 12);
    assert_eq!(found, 1.0);
    assert!(mean.iter().all(|&m| m <= 0.05), "{mean:?}");
    assert_eq!(false_circles, 0);
}

#[test]
fn defaults_find_every_noisy_disc_up_to_sigma_40() {
    for sigma in [10.0, 20.0, 40.0] {
        let (found, mean, false_circles) = short(Benchmark::Noise(sigma), 8);
        assert_eq!((found, false_circles), (1.0, 0), "sigma {sigma}: {mean:?}");
        assert!(mean.iter().all(|&m| m <= 0.15), "sigma {sigma}: {mean:?}");
    }
}

#[test]
fn defaults_find_discs_behind_a_straight_occluder() {
    for cut in [0.2, 0.4] {
        let (found, mean, false_circles) = short(Benchmark::Occlusion(cut), 10);
        assert_eq!((found, false_circles), (1.0, 0), "cut {cut}: {mean:?}");
        assert!(mean.iter().all(|&m| m <= 0.1), "cut {cut}: {mean:?}");
    }
    // 60 % hidden (the goal: 95 % within 1 px), and no circle inscribed in the occluder.
    let (found, mean, false_circles) = short(Benchmark::Occlusion(0.6), 40);
    assert!(found >= 0.95, "{found}: {mean:?}");
    assert_eq!(false_circles, 0);
}

#[test]
fn defaults_handle_clutter_low_contrast_and_several_discs() {
    for (set, n) in [
        (Benchmark::Clutter(20), 10),
        (Benchmark::Contrast(40), 8),
        (Benchmark::Contrast(80), 4),
        (Benchmark::Multi(4), 4),
    ] {
        let (found, mean, false_circles) = short(set, n);
        assert_eq!((found, false_circles), (1.0, 0), "{set:?}: {mean:?}");
    }
}

#[test]
fn defaults_find_discs_on_textured_backgrounds() {
    for (texture, least) in [(Texture::Brick, 0.95), (Texture::Gravel, 0.85)] {
        let set = Benchmark::Texture(texture);
        // The subset is what it claims: the automatic threshold keeps a dense edge map.
        let case = set.case(0);
        let opts = benchmark_options(set);
        let (gradients, choice) = edge_gradients(&case.image, &opts).unwrap();
        let edges = gradients.threshold(choice.edge_threshold).len();
        assert!(edges * 5 >= 256 * 256, "{set:?}: {edges} edge points");
        let (found, mean, false_circles) = short(set, 10);
        assert!(
            found >= least && false_circles <= 1,
            "{set:?}: {found} found, {false_circles} false, {mean:?}"
        );
        assert!(mean.iter().all(|&m| m <= 0.2), "{set:?}: {mean:?}");
        // A retried round is as deterministic as any: the same circles on the rayon pool.
        assert_eq!(
            detect_circles(&case.image, &opts).unwrap(),
            detect_circles(&case.image, &opts.clone().parallel(true)).unwrap()
        );
    }
}

#[test]
fn the_automatic_choice_is_reported_and_follows_the_noise() {
    let opts = benchmark_options(Benchmark::Clean);
    let clean = detect(&Benchmark::Clean.case(0).image, &opts)
        .unwrap()
        .edges;
    assert!(clean.automatic && !clean.presmooth, "{clean:?}");
    assert!(clean.noise_sigma.unwrap() < 0.5, "{clean:?}");
    let noisy = detect(&Benchmark::Noise(40.0).case(0).image, &opts)
        .unwrap()
        .edges;
    assert!(
        noisy.presmooth && (noisy.noise_sigma.unwrap() - 40.0).abs() < 6.0,
        "{noisy:?}"
    );
    // Heavier noise, higher threshold; a faint disc, lower threshold.
    assert!(
        noisy.edge_threshold > clean.edge_threshold,
        "{noisy:?} {clean:?}"
    );
    let faint = detect(&Benchmark::Contrast(40).case(0).image, &opts)
        .unwrap()
        .edges;
    assert!(faint.edge_threshold < clean.edge_threshold, "{faint:?}");
    // Given options are used as given, and no noise estimate is made.
    let fixed = detect(
        &Benchmark::Noise(40.0).case(0).image,
        &opts.clone().presmooth(false).edge_threshold(200.0),
    )
    .unwrap()
    .edges;
    assert_eq!(
        (
            fixed.automatic,
            fixed.noise_sigma,
            fixed.presmooth,
            fixed.edge_threshold
        ),
        (false, None, false, 200.0)
    );
}

#[test]
fn the_noise_estimate_is_close_to_the_truth() {
    for sigma in [5.0f32, 10.0, 20.0, 40.0] {
        let image = Scene::new(256, 256)
            .disk(100.3, 120.7, 40.0)
            .noise(sigma)
            .render();
        let est = ga_circle::estimate_noise(&image);
        assert!((est - sigma).abs() <= 0.15 * sigma, "sigma {sigma}: {est}");
    }
}

#[test]
fn a_min_radius_larger_than_the_image_is_an_error_naming_the_range() {
    let image = GrayImage::new(200, 150);
    let err = detect_circles(&image, &CircleOptions::default().min_radius(500.0)).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "min_radius",
                ..
            }
        ),
        "{text}"
    );
    assert!(
        text.contains("(0, 250]") && text.contains("200x150"),
        "{text}"
    );
    // Within the image's reach, a large min_radius searches up to that reach.
    assert_eq!(
        CircleOptions::default()
            .min_radius(100.0)
            .radius_range(200, 150)
            .unwrap(),
        (100.0, 250.0)
    );
}

#[test]
fn concentric_duplicates_are_dropped_unless_asked_for() {
    // A ring: its outer and inner edges are two concentric circles of opposite polarity.
    let image = Scene::new(128, 128).ring(64.3, 60.6, 30.0, 8.0).render();
    let opts = CircleOptions::default()
        .min_radius(10.0)
        .max_radius(40.0)
        .max_circles(2);
    assert_eq!(detect_circles(&image, &opts).unwrap().len(), 1);
    let both = detect_circles(&image, &opts.min_distance(0.0)).unwrap();
    let mut radii: Vec<f32> = both.iter().map(|c| c.radius).collect();
    radii.sort_by(f32::total_cmp);
    assert!(
        radii.len() == 2 && (radii[0] - 22.0).abs() < 0.3 && (radii[1] - 30.0).abs() < 0.3,
        "{both:?}"
    );
}

#[test]
fn an_oriented_edge_map_draws_as_a_zero_or_255_image() {
    // Oriented masks hold 1 + an orientation bin (up to 16): drawing them must not overflow.
    let image = ga_circle::synthetic::Scene::new(64, 64)
        .disk(31.5, 30.2, 17.3)
        .render();
    let gradients = sobel_edges(&image).unwrap();
    for map in [gradients.threshold(64.0), gradients.threshold_thin(64.0)] {
        let drawn = map.to_image();
        assert!(drawn.pixels().all(|p| p[0] == 0 || p[0] == 255));
        assert!(drawn.pixels().filter(|p| p[0] == 255).count() > 40);
    }
}

#[test]
fn straight_edges_tangent_to_a_circle_do_not_support_it() {
    // A bright square and, apart, a disc of the same radius as the square's inscribed circle.
    let mut image = Scene::new(160, 80).disk(120.4, 40.3, 20.0).render();
    for y in 20..=60 {
        for x in 10..=50 {
            image.put_pixel(x, y, image::Luma([192]));
        }
    }
    let gradients = sobel_edges(&image).unwrap();
    let ridge = gradients.threshold_thin(64.0);
    let loose = |c: (f32, f32, f32)| {
        ga_circle::circumference_fitness_within(&ridge, c.0, c.1, c.2, 0, Some(12)).0
    };
    let curved =
        |c: (f32, f32, f32)| ga_circle::curved_fitness(&ridge, &gradients, c, 0, Some(12)).0;
    let inscribed = (30.0, 40.0, 20.5);
    let disc = (120.4, 40.3, 20.0);
    // Four tangents give the inscribed circle half the score of a rim 40 % visible ...
    assert!(loose(inscribed) > 0.15, "{}", loose(inscribed));
    // ... which goes when runs along straight edges are dropped; the disc keeps its own.
    assert!(curved(inscribed) < 0.05, "{}", curved(inscribed));
    assert!(
        curved(disc) > 0.95 && loose(disc) > 0.95,
        "{} {}",
        curved(disc),
        loose(disc)
    );
}

#[test]
fn the_binomial_blur_matches_a_direct_clamped_convolution() {
    // [1 4 6 4 1] / 16 along rows then columns, borders replicated, rounded once at the end.
    let reference = |img: &GrayImage| {
        let (w, h) = (img.width() as i64, img.height() as i64);
        let at = |x: i64, y: i64| {
            u32::from(img.get_pixel(x.clamp(0, w - 1) as u32, y.clamp(0, h - 1) as u32)[0])
        };
        let k = [1u32, 4, 6, 4, 1];
        GrayImage::from_fn(w as u32, h as u32, |x, y| {
            let mut s = 0;
            for (j, kj) in k.iter().enumerate() {
                for (i, ki) in k.iter().enumerate() {
                    s += kj * ki * at(i64::from(x) + i as i64 - 2, i64::from(y) + j as i64 - 2);
                }
            }
            image::Luma([((s + 128) >> 8) as u8])
        })
    };
    for (w, h, seed) in [(1, 1, 0), (1, 7, 1), (7, 1, 2), (5, 3, 3), (64, 48, 4)] {
        let img = Scene::new(w, h)
            .disk(w as f32 / 2.0, h as f32 / 2.0, 2.5)
            .noise(60.0)
            .seed(seed)
            .render();
        assert_eq!(ga_circle::binomial_blur(&img), reference(&img), "{w}x{h}");
    }
}
