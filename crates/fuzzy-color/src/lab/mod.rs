//! sRGB (u8, D65) ⇄ CIELab (f32, D65, 2° observer).
//!
//! # The forward kernel
//!
//! Every path computes the same thing the f64 reference [`srgb_pixel_to_lab_f64`] does — the
//! exact piecewise sRGB decoding, the IEC 61966-2-1 matrix, the D65 white, and CIE's f(t) with its
//! linear segment below ε = (6/29)³ — in f32, and is tested against it over all 2²⁴ colours
//! (max |ΔL|, |Δa|, |Δb| ≤ 1e-3; measured figures in `BENCHMARKS.md`). It is fast because:
//!
//! * **No transcendental work on the input side.** The decoding of an 8-bit channel has only 256
//!   possible results, so it is a 256-entry table; the matrix and the white point follow as nine
//!   multiply-adds.
//! * **A cube root without division.** f(t) = ∛t for t in (ε, 1]. The kernels look up a seed
//!   r₀ ≈ t^(-1/3) from a tiny table indexed by the exponent and top mantissa bits of `t` (a
//!   straight line or a parabola per segment, fitted at Chebyshev nodes), form y = t·r₀² and the
//!   residual h = 1 − y·r₀, and correct with the series ∛t = y·(1 − h)^(-2/3) =
//!   y·(1 + 2h/3 + 5h²/9 + 40h³/81 + …), truncated where the remainder is below f32 rounding.
//!   The seed tables are small enough to live in registers and are indexed with a register
//!   permute (`vpermps`/`vpermt2ps`), not a memory gather.
//! * **SIMD chosen at run time.** [`InstructionSet::detect`] picks AVX-512 (F + BW), AVX2 (+ FMA)
//!   or the portable scalar code with `is_x86_feature_detected!`, so one binary (and the Python
//!   wheel) runs everywhere and uses the widest unit present. All three give the same results to
//!   within the accuracy bound, not bit for bit (FMA and different seed tables round differently),
//!   and each is tested exhaustively on its own. [`LabKernel`] runs one named path explicitly.
//!
//! The parallel variants are bit-identical to the sequential ones: a pixel's result never depends
//! on where it sits in the buffer (a short tail runs through the same vector code, padded), so
//! splitting the work cannot change it.

use crate::Error;
use image::{ImageBuffer, Rgb, RgbImage};
use rayon::prelude::*;
use std::mem::MaybeUninit;
use std::sync::OnceLock;

#[allow(unsafe_code)]
pub(crate) mod simd;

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
const LINEAR_OFFSET: f64 = 4.0 / 29.0;

/// The f32 constants every kernel shares.
const EPSILON_F32: f32 = EPSILON as f32;
const SLOPE_F32: f32 = LINEAR_SLOPE as f32;
const OFFSET_F32: f32 = LINEAR_OFFSET as f32;
/// Taylor coefficients of (1 − h)^(-2/3): 2/3, 5/9, 40/81.
const CORRECTION: [f32; 3] = [2.0 / 3.0, 5.0 / 9.0, 40.0 / 81.0];

/// The exact piecewise sRGB decoding function.
pub(crate) fn srgb_decode(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The exact piecewise sRGB encoding function (the inverse of [`srgb_decode`]); the inverse
/// path uses it only through [`srgb_encode_u8`]'s thresholds.
#[cfg(test)]
fn srgb_encode(v: f64) -> f64 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The f64 reference conversion every fast path is tested against.
///
/// Straight from the definitions: no tables, no approximations, f64 throughout.
pub fn srgb_pixel_to_lab_f64(rgb: [u8; 3]) -> [f64; 3] {
    lab_from_linear_f64(rgb.map(|c| srgb_decode(f64::from(c) / 255.0)))
}

/// The second half of [`srgb_pixel_to_lab_f64`], from linear-light RGB.
fn lab_from_linear_f64(lin: [f64; 3]) -> [f64; 3] {
    let mut t = [0.0; 3];
    for (i, row) in SRGB_TO_XYZ.iter().enumerate() {
        t[i] = (row[0] * lin[0] + row[1] * lin[1] + row[2] * lin[2]) / WHITE_D65[i];
    }
    let f = t.map(|t| {
        if t > EPSILON {
            t.cbrt()
        } else {
            LINEAR_SLOPE * t + LINEAR_OFFSET
        }
    });
    [
        116.0 * f[1] - 16.0,
        500.0 * (f[0] - f[1]),
        200.0 * (f[1] - f[2]),
    ]
}

/// Everything the kernels look up, computed once in f64 and rounded to f32.
#[derive(Debug)]
pub(crate) struct Tables {
    /// `linear[v]` is the decoded sRGB value `v / 255` (linear light in [0, 1]).
    pub(crate) linear: [f32; 256],
    /// Row i is the sRGB → XYZ matrix row divided by the white point's component i, so
    /// `matrix · linear` is (X/Xn, Y/Yn, Z/Zn) directly.
    pub(crate) matrix: [[f32; 3]; 3],
    /// Seed r₀ ≈ t^(-1/3) = `line[0][k] + line[1][k]·t`, with k = bits 21..26 of `t` (the low
    /// three exponent bits and the top two mantissa bits: 32 segments of a quarter octave each
    /// over t in [2⁻⁷, 2)). Portable and AVX-512 paths.
    pub(crate) line: [[f32; 32]; 2],
    /// Seed r₀ ≈ t^(-1/3) = `parabola[0][k] + t·(parabola[1][k] + t·parabola[2][k])`, with k =
    /// the low three exponent bits of `t` (eight octaves). The AVX2 path, whose one-register
    /// permute holds eight entries.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) parabola: [[f32; 8]; 3],
}

/// Biased f32 exponent of 2⁻⁷: every t > ε ≈ 0.00886 has a biased exponent in 120..=127, so its
/// low three exponent bits identify the octave uniquely.
const FIRST_EXPONENT: i32 = 120;

pub(crate) fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let linear = std::array::from_fn(|v| srgb_decode(v as f64 / 255.0) as f32);
        let matrix = std::array::from_fn(|i| {
            std::array::from_fn(|c| (SRGB_TO_XYZ[i][c] / WHITE_D65[i]) as f32)
        });
        let mut line = [[0.0; 32]; 2];
        let mut parabola = [[0.0; 8]; 3];
        for (k, c) in (0..32).map(|k| {
            let octave = 2f64.powi(FIRST_EXPONENT - 127 + (k >> 2));
            let lo = octave * (1.0 + f64::from(k & 3) / 4.0);
            (k as usize, fit_inverse_cbrt::<2>(lo, lo + octave / 4.0))
        }) {
            line[0][k] = c[0] as f32;
            line[1][k] = c[1] as f32;
        }
        for (k, c) in (0..8).map(|k| {
            let lo = 2f64.powi(FIRST_EXPONENT - 127 + k);
            (k as usize, fit_inverse_cbrt::<3>(lo, 2.0 * lo))
        }) {
            for (row, coeff) in parabola.iter_mut().zip(c) {
                row[k] = coeff as f32;
            }
        }
        Tables {
            linear,
            matrix,
            line,
            parabola,
        }
    })
}

/// The polynomial of degree `N - 1` interpolating t^(-1/3) at the Chebyshev nodes of [lo, hi]
/// (near-minimax), as coefficients of 1, t, t², … .
fn fit_inverse_cbrt<const N: usize>(lo: f64, hi: f64) -> [f64; N] {
    let nodes: [f64; N] = std::array::from_fn(|i| {
        let x = (std::f64::consts::PI * (2 * i + 1) as f64 / (2 * N) as f64).cos();
        0.5 * (lo + hi) + 0.5 * (hi - lo) * x
    });
    // Lagrange → monomial: accumulate each basis polynomial's coefficients.
    let mut coeffs = [0.0; N];
    for (i, &xi) in nodes.iter().enumerate() {
        let mut basis = [0.0; N];
        basis[0] = 1.0;
        let mut scale = 1.0;
        let mut degree = 0;
        for (j, &xj) in nodes.iter().enumerate() {
            if j == i {
                continue;
            }
            // basis *= (t - xj)
            for d in (0..=degree).rev() {
                basis[d + 1] += basis[d];
                basis[d] *= -xj;
            }
            degree += 1;
            scale *= xi - xj;
        }
        let yi = xi.powf(-1.0 / 3.0);
        for d in 0..N {
            coeffs[d] += yi * basis[d] / scale;
        }
    }
    coeffs
}

// ---------------------------------------------------------------------------------------------
// The portable path: plain Rust, no FMA (a fused multiply-add without hardware support is a
// slow library call), the same algorithm as the AVX-512 path.

/// ∛t for t in (ε, 2), from the quarter-octave line seed and a second-order correction.
#[inline]
fn cbrt_portable(tables: &Tables, t: f32) -> f32 {
    let k = ((t.to_bits() >> 21) & 31) as usize;
    let r = tables.line[0][k] + tables.line[1][k] * t;
    let y = t * (r * r);
    let h = 1.0 - y * r;
    let p = CORRECTION[0] + h * CORRECTION[1];
    y + (y * h) * p
}

#[inline]
fn lab_f_portable(tables: &Tables, t: f32) -> f32 {
    if t > EPSILON_F32 {
        cbrt_portable(tables, t)
    } else {
        SLOPE_F32 * t + OFFSET_F32
    }
}

#[inline]
fn convert_pixel_portable(tables: &Tables, r: u8, g: u8, b: u8) -> [f32; 3] {
    let (lr, lg, lb) = (
        tables.linear[r as usize],
        tables.linear[g as usize],
        tables.linear[b as usize],
    );
    let m = &tables.matrix;
    let fx = lab_f_portable(tables, m[0][0] * lr + m[0][1] * lg + m[0][2] * lb);
    let fy = lab_f_portable(tables, m[1][0] * lr + m[1][1] * lg + m[1][2] * lb);
    let fz = lab_f_portable(tables, m[2][0] * lr + m[2][1] * lg + m[2][2] * lb);
    [
        // f32 rounding can put black at -5e-7 and white at 100.00001; the documented range wins.
        (116.0 * fy - 16.0).clamp(0.0, 100.0),
        500.0 * (fx - fy),
        200.0 * (fy - fz),
    ]
}

fn srgb_to_lab_portable(rgb: &[u8], lab: &mut [MaybeUninit<f32>]) {
    let t = tables();
    for (p, o) in rgb.chunks_exact(3).zip(lab.chunks_exact_mut(3)) {
        let [l, a, b] = convert_pixel_portable(t, p[0], p[1], p[2]);
        o[0].write(l);
        o[1].write(a);
        o[2].write(b);
    }
}

fn srgb_to_lab_planar_portable(rgb: &[u8], out: [&mut [f32]; 3]) {
    let t = tables();
    let [l, a, b] = out;
    for (((p, l), a), b) in rgb.chunks_exact(3).zip(l).zip(a).zip(b) {
        [*l, *a, *b] = convert_pixel_portable(t, p[0], p[1], p[2]);
    }
}

// ---------------------------------------------------------------------------------------------
// Choosing and naming the path.

/// The instruction sets the forward kernel has a path for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum InstructionSet {
    /// Plain Rust, any CPU.
    Portable,
    /// x86-64 AVX2 + FMA, 8 pixels per step.
    Avx2,
    /// x86-64 AVX-512 F + BW, 16 pixels per step.
    Avx512,
}

impl InstructionSet {
    /// Every path, narrowest first.
    pub const ALL: [InstructionSet; 3] = [Self::Portable, Self::Avx2, Self::Avx512];

    /// Whether this CPU can run the path (checked at run time).
    pub fn is_available(self) -> bool {
        match self {
            Self::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => simd::avx2_available(),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => simd::avx512_available(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest path this CPU can run; what [`srgb_to_lab`] and friends use.
    pub fn detect() -> Self {
        static BEST: OnceLock<InstructionSet> = OnceLock::new();
        *BEST.get_or_init(|| {
            Self::ALL
                .into_iter()
                .rev()
                .find(|isa| isa.is_available())
                .unwrap_or(Self::Portable)
        })
    }

    /// A short lower-case name: `"portable"`, `"avx2"`, `"avx512"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Portable => "portable",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }
}

/// One forward-kernel path, proven runnable on this CPU when it was made.
///
/// The free functions ([`srgb_to_lab_slice`], …) use [`LabKernel::best`]; tests and benchmarks
/// use this to run each path by name.
///
/// ```
/// use fuzzy_color::lab::{InstructionSet, LabKernel};
///
/// let portable = LabKernel::new(InstructionSet::Portable).expect("runs everywhere");
/// let mut lab = [0f32; 3];
/// portable.srgb_to_lab_slice(&[255, 0, 0], &mut lab)?;
/// assert!((lab[0] - 53.24).abs() < 0.01);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LabKernel {
    isa: InstructionSet,
}

impl LabKernel {
    /// The path for `isa`, or `None` if this CPU cannot run it.
    pub fn new(isa: InstructionSet) -> Option<Self> {
        isa.is_available().then_some(Self { isa })
    }

    /// The widest path this CPU can run.
    pub fn best() -> Self {
        Self {
            isa: InstructionSet::detect(),
        }
    }

    /// Every path this CPU can run, narrowest first.
    pub fn available() -> Vec<Self> {
        InstructionSet::ALL
            .into_iter()
            .filter_map(Self::new)
            .collect()
    }

    /// Which instruction set this path uses.
    pub fn instruction_set(self) -> InstructionSet {
        self.isa
    }

    /// Converts interleaved sRGB bytes into interleaved Lab floats with this path.
    ///
    /// `rgb.len()` must be a multiple of 3 and `lab.len()` must equal it; otherwise
    /// [`Error::BufferSize`] and nothing is written.
    pub fn srgb_to_lab_slice(self, rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
        check_lengths(rgb.len(), lab.len())?;
        self.run(rgb, simd::as_uninit(lab));
        Ok(())
    }

    /// [`LabKernel::srgb_to_lab_slice`] split over rayon's threads; bit-identical to it.
    pub fn srgb_to_lab_slice_parallel(self, rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
        check_lengths(rgb.len(), lab.len())?;
        self.run_parallel(rgb, simd::as_uninit(lab));
        Ok(())
    }

    /// Converts interleaved sRGB bytes into planar Lab: `l[i]`, `a[i]`, `b[i]` for pixel `i`,
    /// the same numbers [`LabKernel::srgb_to_lab_slice`] gives. Planar output suits code that
    /// works on one channel at a time (the fused classifier does).
    ///
    /// `rgb.len()` must be a multiple of 3 and each output must hold `rgb.len() / 3` floats;
    /// otherwise [`Error::BufferSize`] and nothing is written.
    ///
    /// ```
    /// use fuzzy_color::LabKernel;
    /// let rgb = [255u8, 0, 0, 0, 0, 255];
    /// let (mut l, mut a, mut b) = ([0f32; 2], [0f32; 2], [0f32; 2]);
    /// LabKernel::best().srgb_to_lab_planar(&rgb, &mut l, &mut a, &mut b)?;
    /// assert!((l[0] - 53.24).abs() < 0.01 && b[1] < -100.0);
    /// # Ok::<(), fuzzy_color::Error>(())
    /// ```
    pub fn srgb_to_lab_planar(
        self,
        rgb: &[u8],
        l: &mut [f32],
        a: &mut [f32],
        b: &mut [f32],
    ) -> Result<(), Error> {
        check_lengths(rgb.len(), rgb.len())?;
        let n = rgb.len() / 3;
        for (what, got) in [
            ("L plane", l.len()),
            ("a plane", a.len()),
            ("b plane", b.len()),
        ] {
            if got != n {
                return Err(Error::BufferSize {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        let out = [l, a, b];
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx512 => simd::srgb_to_lab_planar_avx512(tables(), rgb, out),
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx2 => simd::srgb_to_lab_planar_avx2(tables(), rgb, out),
            _ => srgb_to_lab_planar_portable(rgb, out),
        }
        Ok(())
    }

    /// Converts interleaved sRGB bytes into a new buffer of interleaved Lab floats (written once,
    /// never zeroed first). `rgb.len()` must be a multiple of 3.
    pub fn srgb_to_lab_vec(self, rgb: &[u8]) -> Result<Vec<f32>, Error> {
        check_lengths(rgb.len(), rgb.len())?;
        Ok(simd::new_lab_buffer(self, rgb, false))
    }

    /// [`LabKernel::srgb_to_lab_vec`] split over rayon's threads; bit-identical to it.
    pub fn srgb_to_lab_vec_parallel(self, rgb: &[u8]) -> Result<Vec<f32>, Error> {
        check_lengths(rgb.len(), rgb.len())?;
        Ok(simd::new_lab_buffer(self, rgb, true))
    }

    /// Converts `rgb` into `lab`, writing every element. Lengths are checked: `rgb.len() ==
    /// lab.len()`, a multiple of 3.
    fn run(self, rgb: &[u8], lab: &mut [MaybeUninit<f32>]) {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx512 => simd::srgb_to_lab_avx512(tables(), rgb, lab),
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx2 => simd::srgb_to_lab_avx2(tables(), rgb, lab),
            _ => srgb_to_lab_portable(rgb, lab),
        }
    }

    /// [`LabKernel::run`] over rayon's threads.
    fn run_parallel(self, rgb: &[u8], lab: &mut [MaybeUninit<f32>]) {
        // 8192 pixels (24 KiB in, 96 KiB out) per task: long enough to amortise scheduling,
        // short enough to balance two cores. A multiple of every vector width, although
        // correctness does not need that (see the module docs).
        const CHUNK: usize = 3 * 8192;
        // One chunk, or one thread (e.g. `RAYON_NUM_THREADS=1`): run on the calling thread.
        // Handing the work to a pool thread gains nothing then, and on a loaded machine waking
        // that thread can cost more than the whole conversion.
        if rgb.len() <= CHUNK || rayon::current_num_threads() <= 1 {
            return self.run(rgb, lab);
        }
        rgb.par_chunks(CHUNK)
            .zip(lab.par_chunks_mut(CHUNK))
            .for_each(|(i, o)| self.run(i, o));
    }
}

// ---------------------------------------------------------------------------------------------
// The public forward API.

/// Converts one sRGB pixel to Lab with the widest path this CPU has, so that it equals what
/// [`srgb_to_lab_slice`] and the image functions give for the same pixel (and what the fuzzy
/// colour models are fitted and evaluated with). For many pixels use those: this pays a whole
/// SIMD step for one pixel.
pub fn srgb_pixel_to_lab(rgb: [u8; 3]) -> [f32; 3] {
    let mut lab = [0f32; 3];
    // Lengths 3 and 3 always pass the kernel's check.
    let _ = LabKernel::best().srgb_to_lab_slice(&rgb, &mut lab);
    lab
}

/// Converts interleaved sRGB bytes (`R G B R G B …`) into interleaved Lab floats.
///
/// `rgb.len()` must be a multiple of 3 and `lab.len()` must equal it; otherwise
/// [`Error::BufferSize`] and nothing is written. L is in [0, 100], a and b roughly in
/// [-128, 127].
pub fn srgb_to_lab_slice(rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
    LabKernel::best().srgb_to_lab_slice(rgb, lab)
}

/// [`srgb_to_lab_slice`] split over rayon's threads in chunks of whole pixels; the result is
/// bit-identical to the sequential one because a pixel's result never depends on its position.
pub fn srgb_to_lab_slice_parallel(rgb: &[u8], lab: &mut [f32]) -> Result<(), Error> {
    LabKernel::best().srgb_to_lab_slice_parallel(rgb, lab)
}

fn check_lengths(rgb: usize, lab: usize) -> Result<(), Error> {
    if !rgb.is_multiple_of(3) {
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

/// Converts interleaved sRGB bytes into a new buffer of interleaved Lab floats (written once,
/// never zeroed first). `rgb.len()` must be a multiple of 3, else [`Error::BufferSize`].
pub fn srgb_to_lab_vec(rgb: &[u8]) -> Result<Vec<f32>, Error> {
    LabKernel::best().srgb_to_lab_vec(rgb)
}

/// [`srgb_to_lab_vec`] over rayon's threads; bit-identical to it.
pub fn srgb_to_lab_vec_parallel(rgb: &[u8]) -> Result<Vec<f32>, Error> {
    LabKernel::best().srgb_to_lab_vec_parallel(rgb)
}

/// Converts an sRGB image to a Lab image of the same size.
pub fn srgb_to_lab(image: &RgbImage) -> LabImage {
    let rgb = pixel_bytes(image);
    to_lab_image(image, simd::new_lab_buffer(LabKernel::best(), rgb, false))
}

/// [`srgb_to_lab`] over rayon's threads; bit-identical to it.
pub fn srgb_to_lab_parallel(image: &RgbImage) -> LabImage {
    let rgb = pixel_bytes(image);
    to_lab_image(image, simd::new_lab_buffer(LabKernel::best(), rgb, true))
}

/// The image's pixels, exactly width · height · 3 bytes (its buffer may hold more).
fn pixel_bytes(image: &RgbImage) -> &[u8] {
    let n = 3 * image.width() as usize * image.height() as usize;
    // `ImageBuffer` guarantees at least `n` bytes, so `get` always succeeds.
    image.as_raw().get(..n).unwrap_or(image.as_raw())
}

fn to_lab_image(image: &RgbImage, data: Vec<f32>) -> LabImage {
    let (w, h) = image.dimensions();
    // `data` has exactly w·h·3 values, so `from_raw` cannot fail; the fallback only keeps this
    // free of a panic path.
    ImageBuffer::from_raw(w, h, data).unwrap_or_else(|| ImageBuffer::new(w, h))
}

// ---------------------------------------------------------------------------------------------
// The inverse: scalar f64, exact enough to round-trip every 8-bit colour.

/// Converts one Lab pixel back to sRGB, rounding and clamping out-of-gamut colours.
pub fn lab_pixel_to_srgb(lab: [f32; 3]) -> [u8; 3] {
    // Written out rather than with `[T; 3]::map`, which the optimiser does not always inline.
    let (l, a, b) = (f64::from(lab[0]), f64::from(lab[1]), f64::from(lab[2]));
    let fy = (l + 16.0) / 116.0;
    let x = lab_f_inverse(fy + a / 500.0) * WHITE_D65[0];
    let y = lab_f_inverse(fy) * WHITE_D65[1];
    let z = lab_f_inverse(fy - b / 200.0) * WHITE_D65[2];
    let m = &XYZ_TO_SRGB;
    [
        srgb_encode_u8(m[0][0] * x + m[0][1] * y + m[0][2] * z),
        srgb_encode_u8(m[1][0] * x + m[1][1] * y + m[1][2] * z),
        srgb_encode_u8(m[2][0] * x + m[2][1] * y + m[2][2] * z),
    ]
}

/// The inverse of CIE's f(t): f³ above 6/29, the linear segment below.
#[inline]
fn lab_f_inverse(f: f64) -> f64 {
    if f > 6.0 / 29.0 {
        f * f * f
    } else {
        (f - LINEAR_OFFSET) / LINEAR_SLOPE
    }
}

/// round(255 · encode(lin)) for linear light `lin`, clamped to [0, 255] (NaN → 0), without a
/// `powf`. Encoding is increasing, so the 8-bit code is the number of the 255 boundaries
/// decode((k + ½) / 255) at or below `lin`. Boundaries are at least 1/(255 · 12.92) ≈ 3.0e-4
/// apart (the slope of the linear segment is the steepest), so a bucket of width 1/4096 holds
/// at most one: a table gives the code at the bucket's start and one comparison finishes.
fn srgb_encode_u8(lin: f64) -> u8 {
    const BUCKETS: usize = 4096;
    struct Encoder {
        boundaries: [f64; 255],
        bucket_start: [u8; BUCKETS + 1],
    }
    static ENCODER: OnceLock<Encoder> = OnceLock::new();
    let e = ENCODER.get_or_init(|| {
        let boundaries = std::array::from_fn(|k| srgb_decode((k as f64 + 0.5) / 255.0));
        let bucket_start = std::array::from_fn(|i| {
            let start = i as f64 / BUCKETS as f64;
            // At most 255 boundaries, so the count fits a u8.
            boundaries.partition_point(|&b| b <= start) as u8
        });
        Encoder {
            boundaries,
            bucket_start,
        }
    });
    // NaN clamps to NaN and `as usize` saturates it to 0; `lin` ≥ 1 lands on the last entry.
    let bucket = (lin.clamp(0.0, 1.0) * BUCKETS as f64) as usize;
    let code = e.bucket_start[bucket.min(BUCKETS)];
    let next = e
        .boundaries
        .get(usize::from(code))
        .is_some_and(|&b| b <= lin);
    code + u8::from(next)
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
mod tests;
