//! Per-image thread CPU time of `detect` on benchmark subsets, split into the edge stage and
//! the GA stage (for `perf` and before/after comparisons):
//! `cargo run --release -p ga-circle --example profile_subsets -- [IMAGES] [REPS] [SUBSET...]`
//! (default 100 images, 3 repetitions, clean noise10 noise20 noise40).
//!
//! Times are the thread's CPU time (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`), so they count
//! only the work of this thread, not the time other processes held the core; the median over
//! every (image, repetition) is printed.

use ga_circle::experiments::benchmark_options;
use ga_circle::synthetic::Benchmark;
use ga_circle::{binomial_blur, detect_in_edges, edge_gradients, estimate_noise, sobel_edges};

fn main() -> Result<(), ga_circle::Error> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    let reps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let mut names: Vec<String> = args.collect();
    if names.is_empty() {
        names = ["clean", "noise10", "noise20", "noise40"]
            .map(String::from)
            .to_vec();
    }
    println!("| subset | total ms | edges ms | GA ms | circles |");
    for name in names {
        let Some(set) = Benchmark::from_name(&name) else {
            eprintln!("unknown subset {name}");
            continue;
        };
        let cases: Vec<_> = (0..n).map(|i| set.case(i)).collect();
        let options = benchmark_options(set);
        if std::env::var_os("STAGES").is_some() {
            stages(&name, &cases, reps);
            continue;
        }
        let (mut total, mut edge, mut ga) = (Vec::new(), Vec::new(), Vec::new());
        let mut circles = 0usize;
        for _ in 0..reps {
            for (i, case) in cases.iter().enumerate() {
                let o = options.clone().seed(i as u64);
                let (w, h) = case.image.dimensions();
                let radii = o.radius_range(w, h)?;
                let t0 = cpu_ns();
                let (gradients, choice) = edge_gradients(&case.image, &o)?;
                let mut edges = gradients.threshold(choice.edge_threshold);
                let t1 = cpu_ns();
                let found = detect_in_edges(&mut edges, &gradients, radii, &o)?;
                let t2 = cpu_ns();
                circles += found.len();
                total.push((t2 - t0) as f64 * 1e-6);
                edge.push((t1 - t0) as f64 * 1e-6);
                ga.push((t2 - t1) as f64 * 1e-6);
            }
        }
        println!(
            "| {name} | {:.3} | {:.3} | {:.3} | {circles} |",
            median(total),
            median(edge),
            median(ga)
        );
    }
    Ok(())
}

/// `STAGES=1`: the median time of each step of the edge stage alone, as the automatic mode
/// takes them (the blur only when the noise estimate asks for it: its time is 0 otherwise; the
/// threshold at `edge_gradients`' choice).
fn stages(name: &str, cases: &[ga_circle::synthetic::Case], reps: usize) {
    let mut t = [const { Vec::new() }; 6];
    let mut keep = 0f32;
    let options = ga_circle::CircleOptions::default();
    for _ in 0..reps {
        for case in cases {
            let im = &case.image;
            let Ok((_, choice)) = edge_gradients(im, &options) else {
                return;
            };
            let t0 = cpu_ns();
            let noise = estimate_noise(im);
            keep += noise;
            let t1 = cpu_ns();
            let blurred = choice.presmooth.then(|| binomial_blur(im));
            let t2 = cpu_ns();
            let Ok(g) = sobel_edges(blurred.as_ref().unwrap_or(im)) else {
                return;
            };
            let t3 = cpu_ns();
            keep += g.magnitude_quantile(0.999);
            let t4 = cpu_ns();
            let e = g.threshold(choice.edge_threshold);
            let t5 = cpu_ns();
            let r = e.ridge(&g);
            let t6 = cpu_ns();
            keep += r.len() as f32;
            for (k, (a, b)) in [(t0, t1), (t1, t2), (t2, t3), (t3, t4), (t4, t5), (t5, t6)]
                .into_iter()
                .enumerate()
            {
                t[k].push((b - a) as f64 * 1e-6);
            }
        }
    }
    let [noise, blur, sobel, quantile, threshold, ridge] = t.map(median);
    println!(
        "{name}: noise {noise:.4} blur {blur:.4} sobel {sobel:.4} quantile {quantile:.4} \
         threshold {threshold:.4} ridge {ridge:.4} ms ({keep})"
    );
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, out: *mut Timespec) -> i32;
}

/// This thread's CPU time, ns (Linux x86-64/aarch64: `CLOCK_THREAD_CPUTIME_ID` is 3).
fn cpu_ns() -> u64 {
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec of the C layout on 64-bit Linux.
    let ok = unsafe { clock_gettime(3, &mut t) } == 0;
    if ok {
        t.sec as u64 * 1_000_000_000 + t.nsec as u64
    } else {
        0
    }
}
