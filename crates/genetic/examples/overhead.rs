//! Engine overhead in CPU time, for a machine shared with other jobs (wall-clock benches inflate
//! with the load; CPU time does not):
//!
//! ```text
//! cargo run --release -p softvision-genetic --example overhead -- integers3 2000
//! ```
//! runs `evolve` 2000 times (population 100, 100 generations, trivial fitness) and prints the
//! process CPU time (from /proc/self/stat, Linux) per individual per generation.
use genetic::{evolve, Crossover, FnProblem, GaConfig, GenomeLayout, Mutation, Selection};
use std::hint::black_box;

fn cpu_seconds() -> f64 {
    // Fields 14 and 15 of /proc/self/stat: user and system time in clock ticks (100 Hz).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, s)| s).unwrap_or("");
    // After the ")" the fields start at field 3 (the state letter), so utime is index 11.
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok());
    if let (Some(user), Some(system)) = (tick(11), tick(12)) {
        (user + system) / 100.0
    } else {
        f64::NAN
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("integers3");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let base = GaConfig::default()
        .population_size(100)
        .max_generations(100)
        .parallel(false);
    let run = |f: &dyn Fn(u64)| {
        let t0 = cpu_seconds();
        for seed in 0..reps as u64 {
            f(seed);
        }
        let ns = (cpu_seconds() - t0) * 1e9 / (reps as f64 * 100.0 * 100.0);
        println!("{which}: {ns:.1} ns CPU per individual per generation ({reps} runs)");
    };
    match which {
        "bits3x16" => {
            let p = FnProblem::new(
                GenomeLayout::binary_fields(3, 16).unwrap(),
                |g: &[u32]| f64::from(g[0] + g[1] + g[2]),
            );
            let cfg = base
                .crossover(Crossover::TwoPoint)
                .mutation(Mutation::BitFlip)
                .mutation_rate(1.0 / 48.0);
            run(&|s| {
                black_box(evolve(&p, &cfg.clone().seed(s)).unwrap());
            });
        }
        "roulette" => {
            let p = FnProblem::new(
                GenomeLayout::binary_fields(3, 16).unwrap(),
                |g: &[u32]| f64::from(g[0] + g[1] + g[2]),
            );
            let cfg = base
                .selection(Selection::Roulette)
                .crossover(Crossover::OnePoint)
                .mutation(Mutation::BitFlip)
                .mutation_rate(1.0 / 48.0);
            run(&|s| {
                black_box(evolve(&p, &cfg.clone().seed(s)).unwrap());
            });
        }
        "rulebase49x7" => {
            let p = FnProblem::new(
                GenomeLayout::bounded_integers(49, 7).unwrap(),
                |g: &[u32]| g.iter().map(|&v| f64::from(v)).sum(),
            );
            let cfg = base.mutation_rate(1.0 / 49.0);
            run(&|s| {
                black_box(evolve(&p, &cfg.clone().seed(s)).unwrap());
            });
        }
        _ => {
            let p = FnProblem::new(
                GenomeLayout::bounded_integers(3, 5000).unwrap(),
                |g: &[u32]| f64::from(g[0] ^ g[1] ^ g[2]),
            );
            run(&|s| {
                black_box(evolve(&p, &base.clone().seed(s)).unwrap());
            });
        }
    }
}
