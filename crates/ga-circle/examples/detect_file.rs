//! Detect circles in an image file with the defaults:
//! `cargo run --release -p ga-circle --example detect_file -- IMAGE MIN_R MAX_R MAX_CIRCLES [SEEDS]`.
use ga_circle::{detect, CircleOptions};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img = image::open(&a[1]).unwrap().to_luma8();
    let seeds: u64 = a.get(5).map_or(1, |s| s.parse().unwrap());
    for seed in 0..seeds {
        let opts = CircleOptions::default()
            .min_radius(a[2].parse().unwrap())
            .max_radius(a[3].parse().unwrap())
            .max_circles(a[4].parse().unwrap())
            .seed(seed);
        let t = std::time::Instant::now();
        let d = detect(&img, &opts).unwrap();
        println!(
            "seed {seed}: {} circles, {:.2} ms, {:?}",
            d.circles.len(),
            t.elapsed().as_secs_f64() * 1e3,
            d.edges
        );
        if seeds == 1 {
            for c in &d.circles {
                println!(
                    "  ({:.1}, {:.1}, {:.1}) {:.3}",
                    c.center_x, c.center_y, c.radius, c.score
                );
            }
        }
    }
}
