//! Evaluations per second of the benchmark engines, single-threaded, on CPU time as well as wall
//! time (the CPU-time figure is the one that survives a busy machine), for `evaluate` one row at
//! a time and for `evaluate_many` on 4096-row batches.
//!
//! `cargo run --release -p softvision-fuzzy --example throughput [seconds]`

use fuzzy::examples::{mamdani_5x5x5, paper_servo_controller};
use fuzzy::Engine;
use std::time::Instant;

/// This thread's user + system CPU time in seconds (Linux `/proc/thread-self/stat`, 100 Hz).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let after = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

fn run(name: &str, engine: &Engine, seconds: f64) {
    let d = engine.inputs().len();
    let n = 4096;
    let mut xs = Vec::with_capacity(n * d);
    for i in 0..n {
        for (k, v) in engine.inputs().iter().enumerate() {
            let u = ((i as f64 + 0.5) * [0.618_034, 0.414_214, 0.732_051][k % 3]).fract();
            xs.push(v.minimum + u * (v.maximum - v.minimum));
        }
    }
    let mut state = engine.state();
    let mut acc = 0.0;
    let (t0, c0) = (Instant::now(), cpu_seconds());
    let mut count = 0u64;
    while t0.elapsed().as_secs_f64() < seconds {
        for row in xs.chunks_exact(d) {
            acc += engine
                .evaluate(row, &mut state)
                .map_or(0.0, |e| e.outputs[0]);
        }
        count += n as u64;
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = match (c0, cpu_seconds()) {
        (Some(a), Some(b)) if b > a => {
            format!("{:.2} M/s per CPU second", count as f64 / (b - a) / 1e6)
        }
        _ => "cpu time unavailable".into(),
    };
    println!(
        "{name}, evaluate: {:.2} M/s wall, {cpu} (checksum {acc:.3})",
        count as f64 / wall / 1e6
    );
    // batches of 4096 rows run on the calling thread (below evaluate_many's parallel size)
    let mut out = vec![0.0; n * engine.outputs().len()];
    let (t0, c0) = (Instant::now(), cpu_seconds());
    let mut count = 0u64;
    let mut acc = 0.0;
    while t0.elapsed().as_secs_f64() < seconds {
        if engine.evaluate_many(&xs, &mut out).is_ok() {
            acc += out[0];
        }
        count += n as u64;
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = match (c0, cpu_seconds()) {
        (Some(a), Some(b)) if b > a => {
            format!("{:.2} M/s per CPU second", count as f64 / (b - a) / 1e6)
        }
        _ => "cpu time unavailable".into(),
    };
    println!(
        "{name}, evaluate_many (4096 rows): {:.2} M/s wall, {cpu} (checksum {acc:.3})",
        count as f64 / wall / 1e6
    );
}

fn main() {
    let seconds = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    run(
        "paper 7x4 centre-of-average",
        &paper_servo_controller().expect("builds"),
        seconds,
    );
    run(
        "mamdani 5x5x5 centroid 100",
        &mamdani_5x5x5(100).expect("builds"),
        seconds,
    );
}
