//! The benchmark subsets with the detector's defaults (only the radius range given):
//! `cargo run --release -p ga-circle --example benchmark -- [IMAGES] [SUBSET...]`.

use ga_circle::experiments::{benchmark, benchmark_options};
use ga_circle::synthetic::Benchmark;

fn main() -> Result<(), ga_circle::Error> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let names: Vec<String> = args.collect();
    println!(
        "| subset | found | mean e_x/e_y/e_r | false | median ms | smoothed | median threshold |"
    );
    for set in Benchmark::ALL {
        if !names.is_empty() && !names.contains(&set.name()) {
            continue;
        }
        let mut o = benchmark_options(set);
        if std::env::var_os("THICK").is_some() {
            o = o.thin_edges(false);
        }
        if let Ok(t) = std::env::var("TARGET") {
            o = o.target_fitness(t.parse().unwrap());
        }
        let r = benchmark(set, 0..n, &o)?;
        let m = r.mean_error();
        println!(
            "| {} | {}/{} ({:.1} %) | {:.3}/{:.3}/{:.3} | {} | {:.3} | {} | {:.0} |",
            r.name,
            r.found(),
            r.circles(),
            100.0 * r.found_fraction(),
            m[0],
            m[1],
            m[2],
            r.false_circles(),
            r.median_ms(),
            r.presmoothed(),
            r.median_threshold()
        );
        if std::env::var_os("MISSES").is_some() {
            for (i, im) in r.images.iter().enumerate() {
                if im.errors.iter().any(Option::is_none) || im.false_circles > 0 {
                    println!(
                        "   miss {i}: truth {:?} found {:?} edges {:?}",
                        im.truth, im.found, im.edges
                    );
                }
            }
        }
    }
    Ok(())
}
