//! Engine overhead in CPU time, for a machine shared with other jobs (wall-clock benches inflate
//! with the load; CPU time much less):
//!
//! ```text
//! cargo run --release -p softvision-genetic --example overhead -- integers3 2000
//! ```
//! runs `evolve` 2000 times (population 100, 100 generations, trivial fitness, one thread) and
//! prints the thread CPU time (`/proc/thread-self/schedstat`, nanoseconds; the process's
//! `/proc/self/stat` ticks where that is missing) per individual per generation. A second line
//! times the same number of fitness calls alone, so the engine's own share can be told from the
//! "trivial" fitness (which is not free for 49 genes: 49 dependent float additions).
//!
//! Layouts: `integers3` (the circle detector's), `bits3x16`, `roulette`, `rulebase49x7`.
use genetic::{evolve, Crossover, FnProblem, GaConfig, GenomeLayout, Mutation, Problem, Selection};
use std::hint::black_box;

/// CPU nanoseconds of this thread, or of the process in 10 ms ticks without schedstat.
fn cpu_ns() -> f64 {
    std::thread::yield_now();
    if let Some(ns) = std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse::<f64>().ok())
    {
        return ns;
    }
    // Fields 14 and 15 of /proc/self/stat: user and system time in clock ticks (100 Hz).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, s)| s).unwrap_or("");
    // After the ")" the fields start at field 3 (the state letter), so utime is index 11.
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok());
    if let (Some(user), Some(system)) = (tick(11), tick(12)) {
        (user + system) * 1e7
    } else {
        f64::NAN
    }
}

const POPULATION: usize = 100;
const GENERATIONS: usize = 100;

fn measure<P: Problem>(which: &str, reps: usize, problem: &P, config: &GaConfig) {
    let per = |ns: f64| ns / (reps * POPULATION * GENERATIONS) as f64;
    let t0 = cpu_ns();
    let mut evaluations = 0u64;
    for seed in 0..reps as u64 {
        let out = evolve(problem, &config.clone().seed(seed)).expect("a valid configuration");
        evaluations += black_box(out).evaluations;
    }
    let total = per(cpu_ns() - t0);
    println!("{which}: {total:.1} ns CPU per individual per generation ({reps} runs)");

    // The fitness alone, as many calls, over a fixed set of genomes.
    let layout = problem.layout();
    let mut rng = <genetic::ChaCha8Rng as genetic::rand::SeedableRng>::seed_from_u64(1);
    let genomes: Vec<Vec<u32>> = (0..POPULATION)
        .map(|_| {
            let mut g = vec![0u32; layout.len()];
            layout.randomize(&mut rng, &mut g);
            g
        })
        .collect();
    let t0 = cpu_ns();
    let mut sum = 0.0;
    for i in 0..evaluations as usize {
        sum += problem.fitness(black_box(&genomes[i % POPULATION]));
    }
    black_box(sum);
    let fitness = per(cpu_ns() - t0);
    println!(
        "{which}: of which fitness calls {fitness:.1} ns ({:.0} % of individuals evaluated), engine {:.1} ns",
        100.0 * evaluations as f64 / (reps * POPULATION * GENERATIONS) as f64,
        total - fitness
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("integers3");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let base = GaConfig::default()
        .population_size(POPULATION)
        .max_generations(GENERATIONS)
        .parallel(false);
    let gains = || {
        FnProblem::new(
            GenomeLayout::binary_fields(3, 16).expect("a valid layout"),
            |g: &[u32]| f64::from(g[0] + g[1] + g[2]),
        )
    };
    match which {
        "bits3x16" => {
            let cfg = base
                .crossover(Crossover::TwoPoint)
                .mutation(Mutation::BitFlip)
                .mutation_rate(1.0 / 48.0);
            measure(which, reps, &gains(), &cfg);
        }
        "roulette" => {
            let cfg = base
                .selection(Selection::Roulette)
                .crossover(Crossover::OnePoint)
                .mutation(Mutation::BitFlip)
                .mutation_rate(1.0 / 48.0);
            measure(which, reps, &gains(), &cfg);
        }
        "rulebase49x7" => {
            let p = FnProblem::new(
                GenomeLayout::bounded_integers(49, 7).expect("a valid layout"),
                |g: &[u32]| g.iter().map(|&v| f64::from(v)).sum(),
            );
            measure(which, reps, &p, &base.mutation_rate(1.0 / 49.0));
        }
        _ => {
            let p = FnProblem::new(
                GenomeLayout::bounded_integers(3, 5000).expect("a valid layout"),
                |g: &[u32]| f64::from(g[0] ^ g[1] ^ g[2]),
            );
            measure("integers3", reps, &p, &base);
        }
    }
}
