//! Loop detection over the Table 1 images (for `perf`): `cargo run --release --example profile_table1 -- [set] [reps]`.
use ga_circle::synthetic::{experiment_case, ExperimentSet};
use ga_circle::{detect_circles, CircleOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let set = match args.get(1).map(String::as_str) {
        Some("noise40") => ExperimentSet::Noise(40.0),
        Some("occlusion") => ExperimentSet::Occlusion(0.4),
        Some("subpixel") => ExperimentSet::Subpixel,
        _ => ExperimentSet::Table1,
    };
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let opts = CircleOptions::default().presmooth(matches!(set, ExperimentSet::Noise(_)));
    let cases: Vec<_> = (0..10).map(|i| experiment_case(set, i)).collect();
    let mut times = Vec::new();
    let mut evals = 0usize;
    for r in 0..reps {
        for (i, c) in cases.iter().enumerate() {
            let t = std::time::Instant::now();
            let found = detect_circles(&c.image, &opts.clone().seed((r * 10 + i) as u64)).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            evals += found.len();
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "median {:.3} ms, p90 {:.3} ms ({evals} circles)",
        times[times.len() / 2],
        times[times.len() * 9 / 10]
    );
}
