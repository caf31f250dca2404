//! `softvision/lab/640x480`: sRGB → CIELab (f32 out) on one VGA frame.
//!
//! * `single` / `parallel` — the public functions (the widest instruction set the CPU has);
//! * `portable`, `avx2`, `avx512` — each path run explicitly, single-threaded (a path the CPU
//!   lacks is skipped);
//! * `palette` — palette 0.7.7's `Srgb<u8>` → `Lab<D65, f32>`, the well-kept Rust reference.
//!
//! The group runs twice: by wall clock (`softvision/lab/640x480`) and, for the single-threaded
//! entries, by the benchmark thread's CPU time (`softvision/lab-cpu-time/640x480`, Linux only),
//! which other jobs on a shared machine cannot inflate by taking the core away.
//!
//! `cargo bench --bench lab`; figures in BENCHMARKS.md (`## sRGB → CIELab`).

#[path = "../crates/fuzzy-color/benches/support/cpu_time.rs"]
mod cpu_time;

use cpu_time::{thread_cpu_ns, ThreadCpuTime};
use criterion::measurement::Measurement;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use softvision::fuzzy_color::lab::{InstructionSet, LabKernel};
use softvision::fuzzy_color::{srgb_to_lab_slice, srgb_to_lab_slice_parallel};
use std::hint::black_box;

const WIDTH: usize = 640;
const HEIGHT: usize = 480;

fn frame() -> Vec<u8> {
    // A deterministic, non-constant frame: every byte value appears in every channel, in no
    // order a branch predictor or cache could exploit.
    (0..(WIDTH * HEIGHT * 3) as u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8)
        .collect()
}

/// The single-threaded entries, for any measurement.
fn single_threaded<M: Measurement>(g: &mut BenchmarkGroup<'_, M>, rgb: &[u8], lab: &mut [f32]) {
    g.throughput(Throughput::Elements((WIDTH * HEIGHT) as u64));
    g.bench_function("single", |b| {
        b.iter(|| srgb_to_lab_slice(black_box(rgb), lab).unwrap())
    });
    for kernel in LabKernel::available() {
        g.bench_function(kernel.instruction_set().name(), |b| {
            b.iter(|| kernel.srgb_to_lab_slice(black_box(rgb), lab).unwrap())
        });
    }
    g.bench_function("palette", |b| {
        use palette::{white_point::D65, FromColor, Lab, Srgb};
        b.iter(|| {
            for (p, o) in black_box(rgb).chunks_exact(3).zip(lab.chunks_exact_mut(3)) {
                let lin = Srgb::new(p[0], p[1], p[2]).into_linear::<f32>();
                let l: Lab<D65, f32> = Lab::from_color(lin);
                o.copy_from_slice(&[l.l, l.a, l.b]);
            }
        })
    });
}

fn wall_clock(c: &mut Criterion) {
    let rgb = frame();
    let mut lab = vec![0f32; rgb.len()];
    println!(
        "dispatched instruction set: {}",
        InstructionSet::detect().name()
    );
    let mut g = c.benchmark_group("softvision/lab/640x480");
    single_threaded(&mut g, &rgb, &mut lab);
    g.bench_function("parallel", |b| {
        b.iter(|| srgb_to_lab_slice_parallel(black_box(&rgb), &mut lab).unwrap())
    });
    g.finish();
}

fn cpu_time(c: &mut Criterion<ThreadCpuTime>) {
    if thread_cpu_ns().is_none() {
        println!("no /proc/thread-self/schedstat: skipping softvision/lab-cpu-time");
        return;
    }
    let rgb = frame();
    let mut lab = vec![0f32; rgb.len()];
    let mut g = c.benchmark_group("softvision/lab-cpu-time/640x480");
    single_threaded(&mut g, &rgb, &mut lab);
    g.finish();
}

criterion_group!(wall, wall_clock);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = cpu_time
}
criterion_main!(wall, cpu);
