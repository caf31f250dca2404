//! `softvision/lab/640x480`: sRGB → CIELab (f32 out) on one VGA frame.
//!
//! * `single` / `parallel` — the public functions (the widest instruction set the CPU has);
//! * `portable`, `avx2`, `avx512` — each path run explicitly, single-threaded (a path the CPU
//!   lacks is skipped);
//! * `palette` — palette 0.7.7's `Srgb<u8>` → `Lab<D65, f32>`, the well-kept Rust reference.
//!
//! `cargo bench --bench lab`; figures in BENCHMARKS.md (`## sRGB → CIELab`).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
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

fn bench(c: &mut Criterion) {
    let rgb = frame();
    let mut lab = vec![0f32; rgb.len()];
    let mut g = c.benchmark_group("softvision/lab/640x480");
    g.throughput(Throughput::Elements((WIDTH * HEIGHT) as u64));
    println!(
        "dispatched instruction set: {}",
        InstructionSet::detect().name()
    );
    g.bench_function("single", |b| {
        b.iter(|| srgb_to_lab_slice(black_box(&rgb), &mut lab).unwrap())
    });
    g.bench_function("parallel", |b| {
        b.iter(|| srgb_to_lab_slice_parallel(black_box(&rgb), &mut lab).unwrap())
    });
    for kernel in LabKernel::available() {
        g.bench_function(kernel.instruction_set().name(), |b| {
            b.iter(|| kernel.srgb_to_lab_slice(black_box(&rgb), &mut lab).unwrap())
        });
    }
    g.bench_function("palette", |b| {
        use palette::{white_point::D65, FromColor, Lab, Srgb};
        b.iter(|| {
            for (p, o) in black_box(&rgb).chunks_exact(3).zip(lab.chunks_exact_mut(3)) {
                let lin = Srgb::new(p[0], p[1], p[2]).into_linear::<f32>();
                let l: Lab<D65, f32> = Lab::from_color(lin);
                o.copy_from_slice(&[l.l, l.a, l.b]);
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
