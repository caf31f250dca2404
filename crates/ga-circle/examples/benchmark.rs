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

/// Table 1 as `softvision circles-experiment table1` runs it ([`ga_circle::experiments::table1`]):
/// `... --example benchmark -- table1 RUNS`.
fn table1(runs: u64) -> Result<(), ga_circle::Error> {
    let r = ga_circle::experiments::table1(runs)?;
    let (a, p) = (&r.all, &r.without_refinement);
    println!(
        "table1: {}/{} within 0.5 px, mean {:.4}/{:.4}/{:.4}, max {:.4}/{:.4}/{:.4}, median {:.3} ms; \
         without refinement {}/{} within 1 px, mean {:.3}/{:.3}/{:.3}",
        a.detected,
        a.runs,
        a.mean_error[0],
        a.mean_error[1],
        a.mean_error[2],
        a.max_error[0],
        a.max_error[1],
        a.max_error[2],
        a.median_ms,
        p.detected,
        p.runs,
        p.mean_error[0],
        p.mean_error[1],
        p.mean_error[2],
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
