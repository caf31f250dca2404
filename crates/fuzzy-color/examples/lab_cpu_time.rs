//! sRGB → Lab per pixel on a 640×480 generated frame, by this thread's CPU time (Linux), for
//! every path the CPU has: a quick check that needs no criterion build, and is not inflated by
//! other jobs taking the core away.
//!
//! ```text
//! cargo run --release -p fuzzy-color --example lab_cpu_time
//! ```
//!
//! Prints seven measurements of 50 conversions per path and their minimum.

use fuzzy_color::{BallScene, BallSceneConfig, LabKernel};

/// This thread's CPU time in nanoseconds, from `/proc/thread-self/schedstat`.
fn cpu_ns() -> Result<u64, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat")?;
    let first = text.split_whitespace().next().ok_or("empty schedstat")?;
    Ok(first.parse()?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (frame, _) = BallScene::new(BallSceneConfig::default())?.render(0);
    let rgb = frame.as_raw();
    let pixels = (rgb.len() / 3) as f64;
    let mut lab = vec![0f32; rgb.len()];
    for kernel in LabKernel::available() {
        let mut runs = Vec::new();
        for _ in 0..7 {
            let start = cpu_ns()?;
            for _ in 0..50 {
                kernel.srgb_to_lab_slice(rgb, &mut lab)?;
            }
            runs.push((cpu_ns()? - start) as f64 / 50.0 / pixels);
        }
        let min = runs.iter().copied().fold(f64::INFINITY, f64::min);
        let list: Vec<String> = runs.iter().map(|r| format!("{r:.2}")).collect();
        println!(
            "{:>8}: {} ns/pixel CPU (min {min:.2})",
            kernel.instruction_set().name(),
            list.join(" ")
        );
    }
    Ok(())
}
