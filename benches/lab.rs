//! `softvision/lab/640x480`: sRGB → CIELab on one VGA frame.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softvision::fuzzy_color::{srgb_to_lab_slice, srgb_to_lab_slice_parallel};

fn frame() -> Vec<u8> {
    // A deterministic, non-constant frame: every byte value appears in every channel.
    (0..640 * 480 * 3)
        .map(|i: u32| (i.wrapping_mul(2_654_435_761) >> 24) as u8)
        .collect()
}

fn bench(c: &mut Criterion) {
    let rgb = frame();
    let mut lab = vec![0f32; rgb.len()];
    let mut g = c.benchmark_group("softvision/lab/640x480");
    g.throughput(Throughput::Elements(640 * 480));
    g.bench_function("single", |b| {
        b.iter(|| srgb_to_lab_slice(&rgb, &mut lab).unwrap())
    });
    g.bench_function("parallel", |b| {
        b.iter(|| srgb_to_lab_slice_parallel(&rgb, &mut lab).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
