//! The benchmark subsets with the detector's defaults (only the radius range given):
//! `cargo run --release -p ga-circle --example benchmark -- [IMAGES] [SUBSET...]`.

use ga_circle::experiments::{benchmark, benchmark_options};
use ga_circle::synthetic::Benchmark;

fn main() -> Result<(), ga_circle::Error> {
    if std::env::args().nth(1).as_deref() == Some("table1") {
        let runs = std::env::args()
            .nth(2)
            .and_then(|a| a.parse().ok())
            .unwrap_or(100);
        return table1(runs);
    }
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(50);
    let names: Vec<String> = args.collect();
    println!(
        "| subset | found | mean e_x/e_y/e_r | false | median ms | smoothed | median threshold | CPU ms per image, mean, synthesis included |"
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
        let cpu0 = thread_cpu_seconds();
        let r = benchmark(set, 0..n, &o)?;
        let cpu_ms = (thread_cpu_seconds() - cpu0) * 1e3 / n as f64;
        let m = r.mean_error();
        println!(
            "| {} | {}/{} ({:.1} %) | {:.3}/{:.3}/{:.3} | {} | {:.3} | {} | {:.0} | {cpu_ms:.2} |",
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

/// Table 1 as `softvision circles-experiment table1` runs it (ten images × `runs` seeds, radius
/// range [8, 80], defaults otherwise): `... --example benchmark -- table1 RUNS`.
fn table1(runs: u64) -> Result<(), ga_circle::Error> {
    use ga_circle::experiments::{median, run_image};
    use ga_circle::synthetic::{experiment_case, ExperimentSet, TABLE1};
    let (mut sum, mut max, mut ok, mut times) = ([0f64; 3], [0f32; 3], 0, Vec::new());
    for i in 0..TABLE1.len() {
        let case = experiment_case(ExperimentSet::Table1, i);
        for seed in 0..runs {
            let opts = ga_circle::CircleOptions::default()
                .min_radius(8.0)
                .max_radius(80.0)
                .seed(seed);
            let r = run_image(&case.image, &case.truth, &opts, 0.5)?;
            times.push(r.time_ms);
            if let Some(e) = r.errors[0] {
                ok += 1;
                for k in 0..3 {
                    sum[k] += f64::from(e[k]);
                    max[k] = max[k].max(e[k]);
                }
            }
        }
    }
    let n = ok.max(1) as f64;
    println!(
        "table1: {ok}/{} within 0.5 px, mean {:.4}/{:.4}/{:.4}, max {:.4}/{:.4}/{:.4}, median {:.3} ms",
        10 * runs,
        sum[0] / n,
        sum[1] / n,
        sum[2] / n,
        max[0],
        max[1],
        max[2],
        median(times)
    );
    Ok(())
}

/// This thread's CPU time (user + system), s, from /proc (10 ms ticks; 0 where unavailable):
/// unlike wall time, it does not grow with the load other processes put on the machine.
fn thread_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/thread-self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}
