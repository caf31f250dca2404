//! sRGB (u8, D65) ⇄ CIELab (f32, D65, 2° observer).
//!
//! The forward path avoids per-pixel transcendental work on the input side: each 8-bit channel
//! value is looked up in a 256-entry table holding its linear-light contribution to X/Xn, Y/Yn
//! and Z/Zn (the sRGB matrix and the white point folded in), so a pixel costs three table rows,
//! six additions and three cube roots.

use crate::Error;
use image::{ImageBuffer, Rgb, RgbImage};
use rayon::prelude::*;
use std::sync::OnceLock;

/// An image of f32 CIELab pixels: channel 0 is L in [0, 100], channels 1 and 2 are a and b.
pub type LabImage = ImageBuffer<Rgb<f32>, Vec<f32>>;

/// The sRGB → XYZ matrix of IEC 61966-2-1 (D65).
pub(crate) const SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.412_456_4, 0.357_576_1, 0.180_437_5],
    [0.212_672_9, 0.715_152_2, 0.072_175_0],
    [0.019_333_9, 0.119_192_0, 0.950_304_1],
];
/// Its inverse, for Lab → sRGB.
pub(crate) const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.240_454_2, -1.537_138_5, -0.498_531_4],
    [-0.969_266_0, 1.876_010_8, 0.041_556_0],
    [0.055_643_4, -0.204_025_9, 1.057_225_2],
];
/// D65 reference white, 2° observer (X, Y, Z) with Y = 1.
pub(crate) const WHITE_D65: [f64; 3] = [0.950_47, 1.0, 1.088_83];

/// CIE ε = (6/29)³ and the slope of the linear segment, κ/116 = 1 / (3 (6/29)²).
const EPSILON: f64 = 216.0 / 24389.0;
const LINEAR_SLOPE: f64 = 841.0 / 108.0;

/// The exact piecewise sRGB decoding function.
pub(crate) fn srgb_decode(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn srgb_encode(v: f64) -> f64 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The f64 reference conversion every fast path is tested against.
pub fn srgb_pixel_to_lab_f64(rgb: [u8; 3]) -> [f64; 3] {
    let lin = rgb.map(|c| srgb_decode(f64::from(c) / 255.0));
    let mut t = [0.0; 3];
    for (i, row) in SRGB_TO_XYZ.iter().enumerate() {
        t[i] = (row[0] * lin[0] + row[1] * lin[1] + row[2] * lin[2]) / WHITE_D65[i];
    }
    let f = t.map(|t| {
        if t > EPSILON {
            t.cbrt()
        } else {
            LINEAR_SLOPE * t + 4.0 / 29.0
        }
    });
    [
        116.0 * f[1] - 16.0,
        500.0 * (f[0] - f[1]),
        200.0 * (f[1] - f[2]),
    ]
}

/// Per-channel tables: `TABLES[c][v]` is channel `c` at value `v`'s contribution to
/// (X/Xn, Y/Yn, Z/Zn).
fn tables() -> &'static [[[f32; 3]; 256]; 3] {
    static TABLES: OnceLock<[[[f32; 3]; 256]; 3]> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut t = [[[0.0f32; 3]; 256]; 3];
        for (c, table) in t.iter_mut().enumerate() {
            for (v, entry) in table.iter_mut().enumerate() {
                let lin = srgb_decode(v as f64 / 255.0);
                for (i, e) in entry.iter_mut().enumerate() {
                    *e = (SRGB_TO_XYZ[i][c] * lin / WHITE_D65[i]) as f32;
                }
            }
        }
        t
    })
}

#[inline]
fn lab_f(t: f32) -> f32 {
    if t > EPSILON as f32 {
        t.cbrt()
    } else {
        LINEAR_SLOPE as f32 * t + 4.0 / 29.0
    }
}

#[inline]
fn convert_pixel(tables: &[[[f32; 3]; 256]; 3], r: u8, g: u8, b: u8) -> [f32; 3] {
    let (tr, tg, tb) = (
        &tables[0][r as usize],
        &tables[1][g as usize],
        &tables[2][b as usize],
    );
    let fx = lab_f(tr[0] + tg[0] + tb[0]);
    let fy = lab_f(tr[1] + tg[1] + tb[1]);
    let fz = lab_f(tr[2] + tg[2] + tb[2]);
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// Converts one sRGB pixel to Lab.
pub fn srgb_pixel_to_lab(rgb: [u8; 3]) -> [f32; 3] {
    convert_pixel(tables(), rgb[0], rgb[1], rgb[2])
}

/// Converts interleaved sRGB bytes (`R G B R G B …`) into interleaved Lab floats.
///
/// `rgb.len()` must be a multiple of 3 and `lab.len()` must equal it.
pub fn srgb_to_lab_slice(rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
    check_lengths(rgb.len(), lab.len())?;
    let t = tables();
    for (p, o) in rgb.chunks_exact(3).zip(lab.chunks_exact_mut(3)) {
        o.copy_from_slice(&convert_pixel(t, p[0], p[1], p[2]));
    }
    Ok(())
}

/// [`srgb_to_lab_slice`] split over rayon's threads in chunks of whole pixels; the result is
/// bit-identical to the sequential one because every pixel is converted by the same code.
pub fn srgb_to_lab_slice_parallel(rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
    check_lengths(rgb.len(), lab.len())?;
    const CHUNK: usize = 3 * 4096;
    rgb.par_chunks(CHUNK)
        .zip(lab.par_chunks_mut(CHUNK))
        .try_for_each(|(i, o)| srgb_to_lab_slice(i, o))
}

fn check_lengths(rgb: usize, lab: usize) -> Result<(), Error> {
    if rgb % 3 != 0 {
        return Err(Error::BufferSize {
            what: "sRGB input (must be whole pixels)",
            expected: rgb - rgb % 3,
            got: rgb,
        });
    }
    if lab != rgb {
        return Err(Error::BufferSize {
            what: "Lab output",
            expected: rgb,
            got: lab,
        });
    }
    Ok(())
}

/// Converts an sRGB image to a Lab image of the same size.
pub fn srgb_to_lab(image: &RgbImage) -> LabImage {
    let mut out = vec![0.0f32; image.as_raw().len()];
    // Lengths agree by construction, so this cannot fail.
    let _ = srgb_to_lab_slice(image.as_raw(), &mut out);
    to_lab_image(image, out)
}

/// [`srgb_to_lab`] over rayon's threads; bit-identical to it.
pub fn srgb_to_lab_parallel(image: &RgbImage) -> LabImage {
    let mut out = vec![0.0f32; image.as_raw().len()];
    let _ = srgb_to_lab_slice_parallel(image.as_raw(), &mut out);
    to_lab_image(image, out)
}

fn to_lab_image(image: &RgbImage, data: Vec<f32>) -> LabImage {
    let (w, h) = image.dimensions();
    ImageBuffer::from_raw(w, h, data).unwrap_or_else(|| ImageBuffer::new(w, h))
}

/// Converts one Lab pixel back to sRGB, rounding and clamping out-of-gamut colours.
pub fn lab_pixel_to_srgb(lab: [f32; 3]) -> [u8; 3] {
    let [l, a, b] = lab.map(f64::from);
    let fy = (l + 16.0) / 116.0;
    let f = [fy + a / 500.0, fy, fy - b / 200.0];
    let t = f.map(|f| {
        if f > 6.0 / 29.0 {
            f * f * f
        } else {
            (f - 4.0 / 29.0) / LINEAR_SLOPE
        }
    });
    let xyz = [
        t[0] * WHITE_D65[0],
        t[1] * WHITE_D65[1],
        t[2] * WHITE_D65[2],
    ];
    let mut out = [0u8; 3];
    for (o, row) in out.iter_mut().zip(XYZ_TO_SRGB.iter()) {
        let lin = row[0] * xyz[0] + row[1] * xyz[1] + row[2] * xyz[2];
        *o = (srgb_encode(lin.clamp(0.0, 1.0)) * 255.0).round() as u8;
    }
    out
}

/// Converts interleaved Lab floats back into interleaved sRGB bytes.
pub fn lab_to_srgb_slice(lab: &[f32], rgb: &mut [u8]) -> Result<(), Error> {
    check_lengths(lab.len(), rgb.len())?;
    for (p, o) in lab.chunks_exact(3).zip(rgb.chunks_exact_mut(3)) {
        o.copy_from_slice(&lab_pixel_to_srgb([p[0], p[1], p[2]]));
    }
    Ok(())
}

/// Converts a Lab image back to sRGB.
pub fn lab_to_srgb(lab: &LabImage) -> RgbImage {
    let (w, h) = lab.dimensions();
    let mut out = vec![0u8; lab.as_raw().len()];
    let _ = lab_to_srgb_slice(lab.as_raw(), &mut out);
    RgbImage::from_raw(w, h, out).unwrap_or_else(|| RgbImage::new(w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_black_and_primaries() {
        let w = srgb_pixel_to_lab([255, 255, 255]);
        assert!(
            (w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-2 && w[2].abs() < 1e-2,
            "{w:?}"
        );
        assert_eq!(srgb_pixel_to_lab([0, 0, 0]), [0.0, 0.0, 0.0]);
        // Red: the textbook value L 53.24, a 80.09, b 67.20.
        let r = srgb_pixel_to_lab([255, 0, 0]);
        assert!(
            (r[0] - 53.24).abs() < 0.01 && (r[1] - 80.09).abs() < 0.02,
            "{r:?}"
        );
    }

    #[test]
    fn wrong_lengths_are_errors() {
        assert!(srgb_to_lab_slice(&[0; 4], &mut [0.0; 4]).is_err());
        assert!(srgb_to_lab_slice(&[0; 3], &mut [0.0; 6]).is_err());
        assert!(lab_to_srgb_slice(&[0.0; 3], &mut [0; 2]).is_err());
    }

    #[test]
    fn round_trip_is_exact_on_a_sample() {
        for r in (0..=255).step_by(17) {
            for g in (0..=255).step_by(15) {
                for b in (0..=255).step_by(51) {
                    let px = [r as u8, g as u8, b as u8];
                    assert_eq!(lab_pixel_to_srgb(srgb_pixel_to_lab(px)), px);
                }
            }
        }
    }
}
