use super::*;

/// Max |Δ| per component (L, a, b) of one path against the f64 reference.
type MaxError = [f64; 3];

fn worse(a: MaxError, b: MaxError) -> MaxError {
    [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])]
}

/// All 2²⁴ colours through `kernels`, against the f64 reference, in 256 slabs of one red value
/// each (run over rayon's threads: a few seconds at the test profile's opt-level 1).
///
/// Also checks that every output is finite and L lies in [0, 100].
fn exhaustive_max_errors(kernels: &[LabKernel]) -> Vec<MaxError> {
    // `srgb_decode` of the 256 channel values, so the reference below is exactly
    // `srgb_pixel_to_lab_f64` without recomputing `powf` 50 million times.
    let decoded: Vec<f64> = (0..256).map(|v| srgb_decode(v as f64 / 255.0)).collect();
    assert_eq!(
        lab_from_linear_f64([decoded[200], decoded[30], decoded[7]]),
        srgb_pixel_to_lab_f64([200, 30, 7])
    );
    (0..256usize)
        .into_par_iter()
        .map(|r| {
            let rgb: Vec<u8> = (0..65536usize)
                .flat_map(|gb| [r as u8, (gb >> 8) as u8, gb as u8])
                .collect();
            let reference: Vec<[f64; 3]> = rgb
                .chunks_exact(3)
                .map(|p| {
                    lab_from_linear_f64([
                        decoded[p[0] as usize],
                        decoded[p[1] as usize],
                        decoded[p[2] as usize],
                    ])
                })
                .collect();
            let mut lab = vec![0f32; rgb.len()];
            kernels
                .iter()
                .map(|k| {
                    k.srgb_to_lab_slice(&rgb, &mut lab).unwrap();
                    let mut max = [0f64; 3];
                    for (ours, want) in lab.chunks_exact(3).zip(&reference) {
                        assert!(
                            (0.0..=100.0).contains(&ours[0]) && ours.iter().all(|v| v.is_finite()),
                            "{:?}: {ours:?}",
                            k.instruction_set()
                        );
                        for c in 0..3 {
                            max[c] = max[c].max((f64::from(ours[c]) - want[c]).abs());
                        }
                    }
                    max
                })
                .collect::<Vec<_>>()
        })
        .reduce(
            || vec![[0.0; 3]; kernels.len()],
            |a, b| a.into_iter().zip(b).map(|(a, b)| worse(a, b)).collect(),
        )
}

#[test]
fn every_path_is_within_1e_3_of_the_f64_reference_on_all_2_24_colours() {
    let kernels = LabKernel::available();
    // Each path the CPU has is tested on its own, not only the one `detect` picks.
    assert!(kernels.contains(&LabKernel::new(InstructionSet::Portable).unwrap()));
    let errors = exhaustive_max_errors(&kernels);
    for (k, e) in kernels.iter().zip(&errors) {
        println!(
            "{:>8}: max |dL| {:.2e}, |da| {:.2e}, |db| {:.2e} over 2^24 colours",
            k.instruction_set().name(),
            e[0],
            e[1],
            e[2]
        );
    }
    for (k, e) in kernels.iter().zip(&errors) {
        assert!(e.iter().all(|&e| e <= 1e-3), "{k:?}: {e:?}");
    }
}

/// 2²⁰ colours spread over the cube (a multiplicative hash of the index), deterministic.
fn sample_colours(n: u32) -> Vec<u8> {
    (0..n)
        .flat_map(|i| {
            let c = i.wrapping_mul(2_654_435_761) >> 8;
            [(c >> 16) as u8, (c >> 8) as u8, c as u8]
        })
        .collect()
}

#[test]
fn agrees_with_palette() {
    use palette::{white_point::D65, FromColor, Lab, Srgb};
    let rgb = sample_colours(1 << 20);
    let palette_lab = |p: &[u8]| -> [f64; 3] {
        let lin = Srgb::new(p[0], p[1], p[2])
            .into_format::<f64>()
            .into_linear::<f64>();
        let lab: Lab<D65, f64> = Lab::from_color(lin);
        [lab.l, lab.a, lab.b]
    };
    // palette 0.7.7 uses the same IEC 61966-2-1 matrix (`rgb_to_xyz_matrix` in its
    // `encoding/srgb.rs`), the same D65 white (0.95047, 1, 1.08883), the same piecewise transfer
    // function and the same ε and κ as our reference, so in f64 the two agree to rounding:
    // measured max |Δ| = 1.7e-13 on this sample (printed below).
    let mut reference_vs_palette = 0f64;
    let mut max = vec![[0f64; 3]; 0];
    let kernels = LabKernel::available();
    let mut outputs = vec![vec![0f32; rgb.len()]; kernels.len()];
    for (k, out) in kernels.iter().zip(outputs.iter_mut()) {
        k.srgb_to_lab_slice(&rgb, out).unwrap();
        max.push([0.0; 3]);
    }
    for (i, p) in rgb.chunks_exact(3).enumerate() {
        let want = palette_lab(p);
        let ours_f64 = srgb_pixel_to_lab_f64([p[0], p[1], p[2]]);
        for c in 0..3 {
            reference_vs_palette = reference_vs_palette.max((ours_f64[c] - want[c]).abs());
        }
        for (m, out) in max.iter_mut().zip(&outputs) {
            for c in 0..3 {
                m[c] = m[c].max((f64::from(out[3 * i + c]) - want[c]).abs());
            }
        }
    }
    println!("f64 reference vs palette f64: max |d| {reference_vs_palette:.1e}");
    for (k, m) in kernels.iter().zip(&max) {
        println!(
            "{:>8} vs palette f64: max |dL| {:.2e}, |da| {:.2e}, |db| {:.2e}",
            k.instruction_set().name(),
            m[0],
            m[1],
            m[2]
        );
    }
    assert!(reference_vs_palette < 1e-9, "{reference_vs_palette}");
    // Since palette's f64 conversion equals our reference to 1e-9, the fast paths must meet the
    // same 1e-3 bound against palette as against the reference (plus nothing measurable).
    for (k, m) in kernels.iter().zip(&max) {
        assert!(m.iter().all(|&e| e <= 1e-3), "{k:?}: {m:?}");
    }
}

#[test]
fn parallel_is_bit_identical_and_position_does_not_matter() {
    // An odd pixel count, so every path has a tail, and enough for several rayon chunks.
    let rgb = sample_colours(3 * 8192 + 1001);
    for k in LabKernel::available() {
        let mut seq = vec![0f32; rgb.len()];
        let mut par = vec![1f32; rgb.len()];
        k.srgb_to_lab_slice(&rgb, &mut seq).unwrap();
        k.srgb_to_lab_slice_parallel(&rgb, &mut par).unwrap();
        assert!(
            seq.iter()
                .zip(&par)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{k:?}"
        );
        // The allocating variants write the same bits into a buffer that was never zeroed.
        for v in [
            k.srgb_to_lab_vec(&rgb).unwrap(),
            k.srgb_to_lab_vec_parallel(&rgb).unwrap(),
        ] {
            assert!(
                v.iter().zip(&seq).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{k:?}"
            );
        }
        assert!(k.srgb_to_lab_vec(&rgb[..4]).is_err());
        // Shift by 1..=17 pixels: the same pixels now sit in different vector lanes and tails.
        for shift in 1..=17 {
            let mut shifted = vec![0f32; rgb.len() - 3 * shift];
            k.srgb_to_lab_slice(&rgb[3 * shift..], &mut shifted)
                .unwrap();
            assert!(
                shifted
                    .iter()
                    .zip(&seq[3 * shift..])
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{k:?} shift {shift}"
            );
        }
    }
    let image = RgbImage::from_raw(111, 77, rgb[..111 * 77 * 3].to_vec()).unwrap();
    // An image whose buffer is longer than its pixels: only the pixels are converted.
    let mut long = image.as_raw().clone();
    long.extend_from_slice(&[1, 2, 3, 4]);
    let long = RgbImage::from_raw(111, 77, long).unwrap();
    let (a, b) = (srgb_to_lab(&long), srgb_to_lab(&image));
    assert_eq!(
        (a.as_raw().len(), a.dimensions()),
        (b.as_raw().len(), b.dimensions())
    );
    assert!(a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .all(|(x, y)| x.to_bits() == y.to_bits()));
    let seq = srgb_to_lab(&image);
    let par = srgb_to_lab_parallel(&image);
    assert!(seq
        .as_raw()
        .iter()
        .zip(par.as_raw())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn white_black_and_primaries_on_every_path() {
    let rgb = [255, 255, 255, 0, 0, 0, 255, 0, 0];
    for k in LabKernel::available() {
        let mut lab = [0f32; 9];
        k.srgb_to_lab_slice(&rgb, &mut lab).unwrap();
        let (w, black, r) = (&lab[0..3], &lab[3..6], &lab[6..9]);
        assert!(
            (w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-2 && w[2].abs() < 1e-2,
            "{w:?}"
        );
        assert!(black.iter().all(|v| v.abs() < 1e-5), "{black:?}");
        // Red: the textbook value L 53.24, a 80.09, b 67.20.
        assert!(
            (r[0] - 53.24).abs() < 0.01 && (r[1] - 80.09).abs() < 0.02,
            "{r:?}"
        );
    }
    assert_eq!(srgb_pixel_to_lab([0, 0, 0]), [0.0, 0.0, 0.0]);
}

#[test]
fn wrong_lengths_are_errors_and_write_nothing() {
    for k in LabKernel::available() {
        let mut lab = [7.0f32; 4];
        assert!(k.srgb_to_lab_slice(&[0; 4], &mut lab).is_err());
        assert!(k.srgb_to_lab_slice_parallel(&[0; 3], &mut lab).is_err());
        assert_eq!(lab, [7.0; 4]);
    }
    assert!(srgb_to_lab_slice(&[0; 3], &mut [0.0; 6]).is_err());
    assert!(lab_to_srgb_slice(&[0.0; 3], &mut [0; 2]).is_err());
    assert!(srgb_to_lab_slice(&[], &mut []).is_ok());
}

#[test]
fn round_trip_is_exact_on_a_sample_for_every_path() {
    let rgb = sample_colours(1 << 16);
    for k in LabKernel::available() {
        let mut lab = vec![0f32; rgb.len()];
        k.srgb_to_lab_slice(&rgb, &mut lab).unwrap();
        let mut back = vec![0u8; rgb.len()];
        lab_to_srgb_slice(&lab, &mut back).unwrap();
        assert_eq!(back, rgb, "{k:?}");
    }
}

#[test]
fn inverse_encoding_matches_the_formula() {
    // The threshold search against round(255 · encode(lin)) straight from the formula, on a
    // dense grid of linear values (ties, where the formula's own rounding decides, excepted).
    for i in 0..=200_000 {
        let lin = i as f64 / 200_000.0;
        let exact = srgb_encode(lin) * 255.0;
        if (exact - exact.floor() - 0.5).abs() > 1e-9 {
            assert_eq!(srgb_encode_u8(lin), exact.round() as u8, "{lin}");
        }
    }
    assert_eq!(srgb_encode_u8(-0.5), 0);
    assert_eq!(srgb_encode_u8(1.5), 255);
    assert_eq!(srgb_encode_u8(f64::NAN), 0);
    // Each 8-bit code's own decoded value encodes back to it.
    for v in 0..=255u8 {
        assert_eq!(srgb_encode_u8(srgb_decode(f64::from(v) / 255.0)), v);
    }
}

#[test]
fn lab_to_srgb_never_panics_on_odd_floats() {
    for v in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1e30, 1e30, 0.0] {
        let _ = lab_pixel_to_srgb([v, v, v]);
        let _ = lab_pixel_to_srgb([50.0, v, -v]);
    }
    assert_eq!(lab_pixel_to_srgb([200.0, 0.0, 0.0]), [255, 255, 255]);
    assert_eq!(lab_pixel_to_srgb([-5.0, 0.0, 0.0]), [0, 0, 0]);
}

#[test]
fn instruction_sets_are_consistent() {
    let best = InstructionSet::detect();
    assert!(best.is_available());
    assert_eq!(LabKernel::best().instruction_set(), best);
    assert!(LabKernel::new(InstructionSet::Portable).is_some());
    for isa in InstructionSet::ALL {
        assert_eq!(LabKernel::new(isa).is_some(), isa.is_available());
    }
    #[cfg(target_arch = "x86_64")]
    if std::env::var_os("SOFTVISION_EXPECT_AVX512").is_some() {
        assert_eq!(best, InstructionSet::Avx512);
    }
}

#[test]
fn planar_output_equals_interleaved_on_every_path() {
    // Every 7th colour of a sweep, at lengths that exercise whole steps and padded tails.
    let rgb: Vec<u8> = (0..3 * 4099u32).map(|i| (i * 37 % 251) as u8).collect();
    for kernel in LabKernel::available() {
        for n in [0usize, 1, 5, 8, 15, 16, 17, 64, 4099] {
            let rgb = &rgb[..3 * n];
            let mut lab = vec![0f32; 3 * n];
            kernel.srgb_to_lab_slice(rgb, &mut lab).unwrap();
            let (mut l, mut a, mut b) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
            kernel
                .srgb_to_lab_planar(rgb, &mut l, &mut a, &mut b)
                .unwrap();
            for i in 0..n {
                assert_eq!(
                    [l[i], a[i], b[i]],
                    [lab[3 * i], lab[3 * i + 1], lab[3 * i + 2]],
                    "{:?} pixel {i} of {n}",
                    kernel.instruction_set()
                );
            }
        }
    }
}

#[test]
fn planar_output_checks_every_length() {
    let k = LabKernel::best();
    let (mut l, mut a, mut b) = ([0f32; 2], [0f32; 2], [0f32; 1]);
    let err = k.srgb_to_lab_planar(&[1, 2, 3, 4, 5, 6], &mut l, &mut a, &mut b);
    assert!(err.unwrap_err().to_string().contains("b plane"));
    let err = k.srgb_to_lab_planar(&[1, 2, 3, 4], &mut l, &mut a, &mut b);
    assert!(err.is_err());
    assert_eq!(l, [0.0; 2], "nothing written on error");
}
