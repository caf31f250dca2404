//! The crate's one module with `unsafe`: the x86-64 SIMD paths of the forward kernel — AVX2 +
//! FMA (8 pixels a step) and AVX-512 F + BW (16 pixels a step) — and writing the kernels' output
//! into memory that is not initialised yet (so a new Lab buffer is not zeroed only to be
//! overwritten: on a VGA frame zeroing costs a third of the conversion).
//!
//! It also holds the fused cut's two SIMD pieces (see `crate::fused`): [`rgb_box_groups`], the
//! 16-pixel RGB-box filter with byte shuffles, and [`single_linear_block_avx2`], the one-colour
//! classifier that keeps Lab in registers; and [`run_widest`], which runs other modules'
//! plain-Rust loops (the fused classifier's) compiled for the widest unit present.
//!
//! `unsafe` is used for four things only: calling a `#[target_feature]` function after checking
//! the CPU at run time, loading and storing through a pointer into a slice, gathering from the
//! 256-entry decoding table, and declaring a fully written buffer initialised. Everything else —
//! the arithmetic, the shuffles — uses the intrinsics Rust declares safe inside
//! `#[target_feature]` functions.
//!
//! One SIMD step, for N = 8 or 16 pixels:
//! 1. the decoded (linear) R, G, B of the N pixels from the 256-entry table, as three vectors.
//!    AVX-512 loads 3N bytes, spreads them so each 128-bit lane holds four whole pixels (12
//!    bytes), picks R, G, B out as 32-bit indices with one in-lane byte shuffle each and
//!    gathers; AVX2 reads the 3N entries with plain loads and inserts (a `vpgatherdd` is
//!    microcoded on AMD Zen 1 and measured slower there; the values are the same; not measured
//!    on an Intel CPU without AVX-512, where a gather is cheaper);
//! 2. nine FMAs for the matrix, three cube roots (seed from a register-resident table with a
//!    permute, then the correction series), blend in the linear segment below ε;
//! 3. L, a, b, re-interleaved with permutes and stored (or stored as planes).
//!
//! The planar AVX2 path runs two steps in one body (`vectors_pair`): the six cube roots are long
//! dependent chains, and side by side the core overlaps them (measured faster than one step a body;
//! three or four steps spill registers and were slower: BENCHMARKS.md, appendix).
//!
//! A tail shorter than N pixels is copied to a padded buffer and run through the same step, so
//! every pixel gets exactly the same instructions wherever it sits.

use super::LabKernel;
use std::mem::MaybeUninit;

/// Views an initialised buffer as possibly-uninitialised, for kernels that only write to it.
pub(super) fn as_uninit(s: &mut [f32]) -> &mut [MaybeUninit<f32>] {
    // SAFETY: `MaybeUninit<f32>` has the layout of `f32`, and the view is only ever passed to
    // `LabKernel::run`, which writes initialised floats and never writes uninitialised ones, so
    // `s` is still fully initialised when the borrow ends.
    unsafe { &mut *(s as *mut [f32] as *mut [MaybeUninit<f32>]) }
}

/// [`as_uninit`] for an array.
fn as_uninit_array<const N: usize>(a: &mut [f32; N]) -> &mut [MaybeUninit<f32>; N] {
    // SAFETY: as for `as_uninit`: same layout, and the SIMD steps only write initialised floats.
    unsafe { &mut *(a as *mut [f32; N] as *mut [MaybeUninit<f32>; N]) }
}

/// A new buffer of Lab values for `rgb` (whole pixels), written by `kernel` without zeroing it
/// first; `parallel` splits the work over rayon's threads as
/// [`LabKernel::srgb_to_lab_slice_parallel`] does.
pub(super) fn new_lab_buffer(kernel: LabKernel, rgb: &[u8], parallel: bool) -> Vec<f32> {
    // Whole pixels only: the portable path leaves a partial pixel's bytes unwritten.
    let rgb = &rgb[..rgb.len() - rgb.len() % 3];
    let n = rgb.len();
    let mut lab = Vec::with_capacity(n);
    let out = &mut lab.spare_capacity_mut()[..n];
    if parallel {
        kernel.run_parallel(rgb, out);
    } else {
        kernel.run(rgb, out);
    }
    // SAFETY: the capacity is at least `n`, and given whole pixels, `run`/`run_parallel` write
    // every one of the `n` elements of the output (the SIMD paths: whole steps, then a padded
    // step whose results are copied over the remaining elements; the portable path: pixel by
    // pixel).
    unsafe { lab.set_len(n) };
    lab
}

#[cfg(target_arch = "x86_64")]
pub(super) use x86::{
    avx2_available, avx512_available, srgb_to_lab_avx2, srgb_to_lab_avx512,
    srgb_to_lab_planar_avx2, srgb_to_lab_planar_avx512,
};

/// Asks the CPU to start loading `bytes` into cache (one hint per 64-byte line); no effect on
/// results, a no-op off x86-64. The fused cut calls it for rows ahead of the one it is on: a
/// tracking window's rows are short runs 1–2 KB apart in a frame fresh from memory, which the
/// hardware prefetcher does not follow in time. The non-temporal hint, not T0: each row is read
/// once, a few rows later, and the tracking cycle measured faster with it than with T0 (`workload`
/// example, alternating runs: BENCHMARKS.md, appendix).
#[inline(always)]
pub(crate) fn prefetch(bytes: &[u8]) {
    #[cfg(target_arch = "x86_64")]
    {
        // The first byte, then the first byte of every later cache line: every line `bytes`
        // touches, however it is aligned.
        let next_line = bytes.as_ptr().align_offset(64).max(1);
        let starts = std::iter::once(0).chain((next_line..bytes.len()).step_by(64));
        for at in starts.filter(|&at| at < bytes.len()) {
            // SAFETY: SSE is part of the x86-64 baseline, so the instruction exists; a
            // prefetch never faults and only reads, and the address lies inside `bytes`.
            unsafe {
                std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_NTA }>(
                    bytes.as_ptr().add(at).cast(),
                )
            };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = bytes;
}

/// The cell-flag rebuild's test (see `crate::fused`), eight cells a call in SSE compares of
/// four: bit `j` set when cell `j` (`bounds[k][j]`, bound `k`: least L, a, b, then greatest L,
/// a, b) touches the box `lo..=hi`.
#[inline(always)]
pub(crate) fn touching_eight(bounds: [&[f32; 8]; 6], lo: &[f32; 3], hi: &[f32; 3]) -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        let half = |h: usize| {
            // SAFETY: SSE is part of the x86-64 baseline; each load reads floats 4h..4h+4 of
            // an array of eight, h < 2.
            unsafe {
                let at = |k: usize| _mm_loadu_ps(bounds[k].as_ptr().add(4 * h));
                let ge = |k: usize, v: f32| _mm_cmpge_ps(at(k), _mm_set1_ps(v));
                let le = |k: usize, v: f32| _mm_cmple_ps(at(k), _mm_set1_ps(v));
                let all = _mm_and_ps(
                    _mm_and_ps(
                        _mm_and_ps(ge(3, lo[0]), ge(4, lo[1])),
                        _mm_and_ps(ge(5, lo[2]), le(0, hi[0])),
                    ),
                    _mm_and_ps(le(1, hi[1]), le(2, hi[2])),
                );
                _mm_movemask_ps(all) as u8
            }
        };
        half(0) | (half(1) << 4)
    }
    #[cfg(not(target_arch = "x86_64"))]
    (0..8).fold(0u8, |acc, j| {
        let hit = (bounds[3][j] >= lo[0])
            & (bounds[4][j] >= lo[1])
            & (bounds[5][j] >= lo[2])
            & (bounds[0][j] <= hi[0])
            & (bounds[1][j] <= hi[1])
            & (bounds[2][j] <= hi[2]);
        acc | (u8::from(hit) << j)
    })
}

/// Work whose code is compiled once per instruction set: [`run_widest`] calls [`Widest::run`]
/// from inside a function compiled for AVX-512 or AVX2, so whatever `run` inlines is
/// auto-vectorised for that unit. Implementations mark `run` and everything it calls
/// `#[inline(always)]` (code that is not inlined keeps the baseline instruction set).
///
/// The code stays plain Rust, and Rust never fuses a multiply and an add on its own, so every
/// path performs the same IEEE operations in the same order: the results are identical, only
/// the vector width differs.
pub(crate) trait Widest {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `work` compiled for `isa` if this CPU has it, else for the baseline.
#[inline]
pub(crate) fn run_widest<W: Widest>(isa: super::InstructionSet, work: W) -> W::Output {
    match isa {
        #[cfg(target_arch = "x86_64")]
        super::InstructionSet::Avx512 if avx512_available() => {
            // SAFETY: `x86::widest_avx512` needs AVX-512 F + BW (and what they imply), detected
            // just above.
            unsafe { x86::widest_avx512(work) }
        }
        #[cfg(target_arch = "x86_64")]
        super::InstructionSet::Avx2 if avx2_available() => {
            // SAFETY: `x86::widest_avx2` needs AVX2 and FMA, detected just above.
            unsafe { x86::widest_avx2(work) }
        }
        _ => work.run(),
    }
}

/// Pixels per group of [`rgb_box_groups`].
pub(crate) const GROUP: usize = 16;

/// The fused cut's first filter, over interleaved RGB `row` (whole pixels) in groups of
/// [`GROUP`] pixels: bit k of `masks[g]` is set when pixel `16g + k` lies inside the RGB box
/// `lo..=hi` in all three channels, and, where `masks[g]` is not 0, `cells[16g + k]` is that
/// pixel's fine RGB cell `(r >> 3) << 10 | (g >> 3) << 5 | b >> 3` (inside the box or not; the
/// cells of a group with no pixel inside are left unspecified).
///
/// `masks` holds at least `row.len() / 3` divided by [`GROUP`] rounded up, `cells` 16 entries
/// per mask; a last partial group has its bits past the row's end cleared. With `isa` AVX2 or
/// AVX-512 (and the CPU having AVX2) sixteen pixels are split into channels with byte shuffles
/// and tested at once; otherwise pixel by pixel. Both give the same masks and cells.
pub(crate) fn rgb_box_groups(
    isa: super::InstructionSet,
    row: &[u8],
    lo: [u8; 3],
    hi: [u8; 3],
    masks: &mut [u16],
    cells: &mut [u16],
) {
    #[cfg(target_arch = "x86_64")]
    if isa != super::InstructionSet::Portable && avx2_available() {
        // SAFETY: `x86::rgb_box_groups_avx2` needs AVX2, detected just above.
        return unsafe { x86::rgb_box_groups_avx2(row, lo, hi, masks, cells) };
    }
    let _ = isa;
    rgb_box_groups_portable(row, lo, hi, masks, cells)
}

/// [`rgb_box_groups`] one pixel at a time.
pub(crate) fn rgb_box_groups_portable(
    row: &[u8],
    lo: [u8; 3],
    hi: [u8; 3],
    masks: &mut [u16],
    cells: &mut [u16],
) {
    let groups = row.chunks(3 * GROUP).zip(masks.iter_mut());
    for ((px, mask), cell) in groups.zip(cells.chunks_mut(GROUP)) {
        *mask = 0;
        for (k, (c, cell)) in px.chunks_exact(3).zip(cell.iter_mut()).enumerate() {
            let inside = (0..3).all(|ch| c[ch] >= lo[ch] && c[ch] <= hi[ch]);
            *mask |= u16::from(inside) << k;
            *cell =
                (u16::from(c[0] >> 3) << 10) | (u16::from(c[1] >> 3) << 5) | u16::from(c[2] >> 3);
        }
    }
}

/// What the fused cut's one-colour classifier needs (see `crate::fused`): the colour's straight
/// sides per channel and the region set's, as `(up slope, up offset, down slope, down offset)`,
/// and α.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SingleLinear {
    pub(crate) sides: [[f32; 4]; 3],
    pub(crate) region: [f32; 4],
    pub(crate) alpha: f32,
}

/// The lane sums one block adds to (see `crate::fused::LaneSums`): count, Σw, Σw·dx, Σw·dx²,
/// Σw·dy, Σw·dy²; least and greatest dx and dy; pixels, Σ L, Σ a, Σ b of the colour.
pub(crate) struct BlockSums<'a> {
    pub(crate) position: &'a mut [[f64; 16]; 6],
    pub(crate) lo: &'a mut [[f32; 16]; 2],
    pub(crate) hi: &'a mut [[f32; 16]; 2],
    pub(crate) color: &'a mut [[f64; 16]; 4],
}

/// Converts the first `n` (≤ 64) pixels of `rgb` with the AVX2 Lab kernel, classifies them
/// against one straight-sided colour and adds the cut ones to `sums` (lanes 0..8), leaving each
/// pixel's weight in `weight` (0 past `n`): the weights of converting to planes and running the
/// fused cut's plain-Rust block code, bit for bit, and its sums to f32 rounding, in one pass over
/// registers. `false`, touching nothing, when the CPU lacks AVX2 + FMA.
///
/// `dy` must not decrease over the first `n` pixels (the scan packs rows in order): the rows of
/// the cut are read from its first and last cut pixels.
pub(crate) fn single_linear_block_avx2(
    c: &SingleLinear,
    rgb: &[u8; 3 * 64],
    n: usize,
    dx: &[f32; 64],
    dy: &[f32; 64],
    weight: &mut [f32; 64],
    sums: BlockSums<'_>,
) -> bool {
    debug_assert!(dy[..n.min(64)].windows(2).all(|w| w[0] <= w[1]));
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: `x86::avx2::single_linear_block` needs AVX2 and FMA, detected just above.
        unsafe {
            x86::avx2::single_linear_block(super::tables(), c, rgb, n.min(64), dx, dy, weight, sums)
        };
        return true;
    }
    let _ = (c, rgb, n, dx, dy, weight, sums);
    false
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::super::{
        srgb_to_lab_planar_portable, srgb_to_lab_portable, Tables, CORRECTION, EPSILON_F32,
        OFFSET_F32, SLOPE_F32,
    };
    use super::as_uninit_array;
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;

    /// The planar AVX-512 path; the portable one if the CPU lacks AVX-512 F + BW.
    pub(in crate::lab) fn srgb_to_lab_planar_avx512(
        tables: &Tables,
        rgb: &[u8],
        out: [&mut [f32]; 3],
    ) {
        if avx512_available() {
            // SAFETY: `avx512::convert_planar` needs AVX-512F and AVX-512BW, detected just above.
            unsafe { avx512::convert_planar(tables, rgb, out) }
        } else {
            srgb_to_lab_planar_portable(rgb, out)
        }
    }

    /// The planar AVX2 path; the portable one if the CPU lacks AVX2 + FMA.
    pub(in crate::lab) fn srgb_to_lab_planar_avx2(
        tables: &Tables,
        rgb: &[u8],
        out: [&mut [f32]; 3],
    ) {
        if avx2_available() {
            // SAFETY: `avx2::convert_planar` needs AVX2 and FMA, detected just above.
            unsafe { avx2::convert_planar(tables, rgb, out) }
        } else {
            srgb_to_lab_planar_portable(rgb, out)
        }
    }

    /// [`super::Widest::run`] compiled for AVX-512 F + BW.
    #[target_feature(enable = "avx512f,avx512bw,avx2,fma")]
    pub(super) unsafe fn widest_avx512<W: super::Widest>(work: W) -> W::Output {
        work.run()
    }

    /// [`super::Widest::run`] compiled for AVX2 + FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn widest_avx2<W: super::Widest>(work: W) -> W::Output {
        work.run()
    }

    /// Whether the AVX-512 path can run here.
    pub(in crate::lab) fn avx512_available() -> bool {
        is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bw")
    }

    /// Whether the AVX2 path can run here.
    pub(in crate::lab) fn avx2_available() -> bool {
        is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
    }

    /// The AVX-512 path; falls back to the portable one if the CPU lacks AVX-512 F + BW.
    /// `rgb.len() == lab.len()`, a multiple of 3 (checked by the caller).
    pub(in crate::lab) fn srgb_to_lab_avx512(
        tables: &Tables,
        rgb: &[u8],
        lab: &mut [MaybeUninit<f32>],
    ) {
        if avx512_available() {
            // SAFETY: `avx512::convert` needs AVX-512F and AVX-512BW, detected just above.
            unsafe { avx512::convert(tables, rgb, lab) }
        } else {
            srgb_to_lab_portable(rgb, lab)
        }
    }

    /// The AVX2 path; falls back to the portable one if the CPU lacks AVX2 + FMA.
    pub(in crate::lab) fn srgb_to_lab_avx2(
        tables: &Tables,
        rgb: &[u8],
        lab: &mut [MaybeUninit<f32>],
    ) {
        if avx2_available() {
            // SAFETY: `avx2::convert` needs AVX2 and FMA, detected just above.
            unsafe { avx2::convert(tables, rgb, lab) }
        } else {
            srgb_to_lab_portable(rgb, lab)
        }
    }

    /// The `pshufb` control that moves channel `c` of pixels 0..16 (48 interleaved bytes) out of
    /// their 16-byte part `part` into bytes 0..16, zero where a pixel's byte lies in another part.
    const fn deinterleave(c: usize, part: usize) -> [i8; 16] {
        let mut ctrl = [-1i8; 16];
        let mut p = 0;
        while p < 16 {
            let byte = 3 * p + c;
            if byte >= 16 * part && byte < 16 * part + 16 {
                ctrl[p] = (byte - 16 * part) as i8;
            }
            p += 1;
        }
        ctrl
    }

    /// [`super::rgb_box_groups`] for CPUs with AVX2 (128-bit VEX code: on AMD Zen 1 a 256-bit
    /// shuffle is two, and the groups need no more width).
    #[target_feature(enable = "avx2")]
    pub(super) fn rgb_box_groups_avx2(
        row: &[u8],
        lo: [u8; 3],
        hi: [u8; 3],
        masks: &mut [u16],
        cells: &mut [u16],
    ) {
        /// The nine shuffle controls, built at compile time.
        static CONTROLS: [[[i8; 16]; 3]; 3] = {
            let mut t = [[[0i8; 16]; 3]; 3];
            let mut c = 0;
            while c < 3 {
                let mut part = 0;
                while part < 3 {
                    t[c][part] = deinterleave(c, part);
                    part += 1;
                }
                c += 1;
            }
            t
        };
        let load = |b: &[i8; 16]| {
            // SAFETY: reads the 16 bytes of `b`.
            unsafe { _mm_loadu_si128(b.as_ptr().cast()) }
        };
        let ctrl = [
            [
                load(&CONTROLS[0][0]),
                load(&CONTROLS[0][1]),
                load(&CONTROLS[0][2]),
            ],
            [
                load(&CONTROLS[1][0]),
                load(&CONTROLS[1][1]),
                load(&CONTROLS[1][2]),
            ],
            [
                load(&CONTROLS[2][0]),
                load(&CONTROLS[2][1]),
                load(&CONTROLS[2][2]),
            ],
        ];
        let low = [
            _mm_set1_epi8(lo[0] as i8),
            _mm_set1_epi8(lo[1] as i8),
            _mm_set1_epi8(lo[2] as i8),
        ];
        let span = |c: usize| _mm_set1_epi8(hi[c].wrapping_sub(lo[c]) as i8);
        let range = [span(0), span(1), span(2)];
        let consts = GroupConsts {
            ctrl,
            low,
            range,
            five_bits: _mm_set1_epi8(0x1f),
        };
        let (whole, tail) = row.as_chunks::<48>();
        let (cell_groups, _) = cells.as_chunks_mut::<16>();
        let mut groups = masks.iter_mut().zip(cell_groups.iter_mut());
        for (px, (mask, cell)) in whole.iter().zip(groups.by_ref()) {
            *mask = box_group(&consts, px, cell);
        }
        if !tail.is_empty() {
            if let Some((mask, cell)) = groups.next() {
                let mut px = [0u8; 48];
                px[..tail.len()].copy_from_slice(tail);
                *mask = box_group(&consts, &px, cell) & ((1u16 << (tail.len() / 3)) - 1);
            }
        }
    }

    struct GroupConsts {
        ctrl: [[__m128i; 3]; 3],
        low: [__m128i; 3],
        range: [__m128i; 3],
        five_bits: __m128i,
    }

    /// One group of [`rgb_box_groups_avx2`]: the box mask, and the cells into `cell`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn box_group(c: &GroupConsts, px: &[u8; 48], cell: &mut [u16; 16]) -> u16 {
        let GroupConsts {
            ctrl,
            low,
            range,
            five_bits,
        } = c;
        let zero = _mm_setzero_si128();
        {
            // SAFETY: the three loads read bytes 0..16, 16..32 and 32..48 of `px`, which has 48.
            let parts = unsafe {
                let p = px.as_ptr().cast::<__m128i>();
                [
                    _mm_loadu_si128(p),
                    _mm_loadu_si128(p.add(1)),
                    _mm_loadu_si128(p.add(2)),
                ]
            };
            let channel = |c: usize| {
                let pick = |part: usize| _mm_shuffle_epi8(parts[part], ctrl[c][part]);
                _mm_or_si128(_mm_or_si128(pick(0), pick(1)), pick(2))
            };
            let rgb = [channel(0), channel(1), channel(2)];
            // v − lo (wrapping) ≤ hi − lo, unsigned: lo ≤ v ≤ hi in two byte operations.
            let inside = |c: usize| {
                let x = _mm_sub_epi8(rgb[c], low[c]);
                _mm_cmpeq_epi8(_mm_min_epu8(x, range[c]), x)
            };
            let all = _mm_and_si128(_mm_and_si128(inside(0), inside(1)), inside(2));
            let mask = _mm_movemask_epi8(all) as u16;
            if mask == 0 {
                // Most groups of a frame: their cells are never looked at.
                return 0;
            }
            // Per byte v >> 3: a 16-bit shift, then clear the bits shifted in from the next byte.
            let q = rgb.map(|v| _mm_and_si128(_mm_srli_epi16::<3>(v), *five_bits));
            let index = |r: __m128i, g: __m128i, b: __m128i| {
                _mm_or_si128(
                    _mm_or_si128(_mm_slli_epi16::<10>(r), _mm_slli_epi16::<5>(g)),
                    b,
                )
            };
            let low_half = index(
                _mm_unpacklo_epi8(q[0], zero),
                _mm_unpacklo_epi8(q[1], zero),
                _mm_unpacklo_epi8(q[2], zero),
            );
            let high_half = index(
                _mm_unpackhi_epi8(q[0], zero),
                _mm_unpackhi_epi8(q[1], zero),
                _mm_unpackhi_epi8(q[2], zero),
            );
            // SAFETY: the two stores write entries 0..8 and 8..16 of `cell`, which has 16.
            unsafe {
                let p = cell.as_mut_ptr().cast::<__m128i>();
                _mm_storeu_si128(p, low_half);
                _mm_storeu_si128(p.add(1), high_half);
            }
            mask
        }
    }

    /// For lane j of a 128-bit lane holding four pixels (12 bytes), the `pshufb` control that moves
    /// channel `c` of pixel j into dword j, zero-extended.
    const fn pick_channel(c: usize) -> [i8; 16] {
        let mut ctrl = [-1i8; 16];
        let mut j = 0;
        while j < 4 {
            ctrl[4 * j] = (3 * j + c) as i8;
            j += 1;
        }
        ctrl
    }

    mod avx512 {
        use super::*;

        /// 16 floats from an array.
        #[inline]
        #[target_feature(enable = "avx512f")]
        fn load_ps(a: &[f32; 16]) -> __m512 {
            // SAFETY: reads exactly the 16 floats of `a`; unaligned loads are allowed.
            unsafe { _mm512_loadu_ps(a.as_ptr()) }
        }

        #[inline]
        #[target_feature(enable = "avx512f")]
        fn load_epi32(a: &[i32; 16]) -> __m512i {
            // SAFETY: reads exactly the 16 integers of `a`.
            unsafe { _mm512_loadu_si512(a.as_ptr().cast()) }
        }

        /// Everything one step needs in registers.
        struct Consts {
            spread: __m512i,
            pick: [__m512i; 3],
            matrix: [[__m512; 3]; 3],
            /// The 32-entry line seed as two register halves per coefficient.
            line: [[__m512; 2]; 2],
            epsilon: __m512,
            slope: __m512,
            offset: __m512,
            one: __m512,
            correction: [__m512; 2],
            k116: __m512,
            k16: __m512,
            k500: __m512,
            k200: __m512,
            zero: __m512,
            hundred: __m512,
            /// Interleaving: output vector o is `permutex2var(permutex2var(L, first[o], a),
            /// second[o], b)`.
            first: [__m512i; 3],
            second: [__m512i; 3],
        }

        impl Consts {
            #[target_feature(enable = "avx512f")]
            fn new(t: &Tables) -> Self {
                // Lane j (four pixels) gets dwords 3j, 3j+1, 3j+2 = bytes 12j..12j+12.
                let spread: [i32; 16] = std::array::from_fn(|i| {
                    let (lane, d) = (i / 4, i % 4);
                    if d < 3 {
                        (3 * lane + d) as i32
                    } else {
                        0
                    }
                });
                let pick = [0, 1, 2].map(|c| {
                    let lane = pick_channel(c);
                    let bytes: [i8; 64] = std::array::from_fn(|i| lane[i % 16]);
                    // SAFETY: reads exactly the 64 bytes of `bytes`.
                    unsafe { _mm512_loadu_si512(bytes.as_ptr().cast()) }
                });
                let halves = |row: &[f32; 32]| {
                    let lo: [f32; 16] = std::array::from_fn(|i| row[i]);
                    let hi: [f32; 16] = std::array::from_fn(|i| row[16 + i]);
                    [load_ps(&lo), load_ps(&hi)]
                };
                let interleave = |second: bool, o: usize| -> __m512i {
                    let idx: [i32; 16] = std::array::from_fn(|p| {
                        let g = 16 * o + p;
                        let (pixel, comp) = ((g / 3) as i32, g % 3);
                        match (second, comp) {
                            (false, 0) => pixel,
                            (false, 1) => 16 + pixel,
                            (false, _) => 0,
                            (true, 2) => 16 + pixel,
                            (true, _) => p as i32,
                        }
                    });
                    load_epi32(&idx)
                };
                let s = |v: f32| _mm512_set1_ps(v);
                Consts {
                    spread: load_epi32(&spread),
                    pick,
                    matrix: t.matrix.map(|row| row.map(s)),
                    line: [halves(&t.line[0]), halves(&t.line[1])],
                    epsilon: s(EPSILON_F32),
                    slope: s(SLOPE_F32),
                    offset: s(OFFSET_F32),
                    one: s(1.0),
                    correction: [s(CORRECTION[0]), s(CORRECTION[1])],
                    k116: s(116.0),
                    k16: s(16.0),
                    k500: s(500.0),
                    k200: s(200.0),
                    zero: s(0.0),
                    hundred: s(100.0),
                    first: [0, 1, 2].map(|o| interleave(false, o)),
                    second: [0, 1, 2].map(|o| interleave(true, o)),
                }
            }
        }

        /// CIE f(t): ∛t above ε (seeded from the quarter-octave line, corrected to second order),
        /// the linear segment below.
        #[inline]
        #[target_feature(enable = "avx512f")]
        fn lab_f(c: &Consts, t: __m512) -> __m512 {
            // vpermt2ps reads the low five bits of each index: bits 21..26 of t.
            let k = _mm512_srli_epi32::<21>(_mm512_castps_si512(t));
            let s0 = _mm512_permutex2var_ps(c.line[0][0], k, c.line[0][1]);
            let s1 = _mm512_permutex2var_ps(c.line[1][0], k, c.line[1][1]);
            let r = _mm512_fmadd_ps(s1, t, s0);
            let y = _mm512_mul_ps(t, _mm512_mul_ps(r, r));
            let h = _mm512_fnmadd_ps(y, r, c.one);
            let p = _mm512_fmadd_ps(h, c.correction[1], c.correction[0]);
            let cbrt = _mm512_fmadd_ps(_mm512_mul_ps(y, h), p, y);
            let linear = _mm512_fmadd_ps(t, c.slope, c.offset);
            let above = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(t, c.epsilon);
            _mm512_mask_blend_ps(above, linear, cbrt)
        }

        /// L, a, b of the 16 pixels of `src`, one vector each.
        #[inline]
        #[target_feature(enable = "avx512f,avx512bw")]
        fn vectors(c: &Consts, linear: &[f32; 256], src: &[u8; 48]) -> [__m512; 3] {
            // SAFETY: the mask selects dwords 0..12, i.e. exactly the 48 bytes of `src`.
            let raw = unsafe { _mm512_maskz_loadu_epi32(0x0fff, src.as_ptr().cast()) };
            let lanes = _mm512_permutexvar_epi32(c.spread, raw);
            let r = _mm512_shuffle_epi8(lanes, c.pick[0]);
            let g = _mm512_shuffle_epi8(lanes, c.pick[1]);
            let b = _mm512_shuffle_epi8(lanes, c.pick[2]);
            // SAFETY: each index is one byte zero-extended to 32 bits, so in 0..256: inside
            // `linear`, which has 256 entries.
            let (lr, lg, lb) = unsafe {
                (
                    _mm512_i32gather_ps::<4>(r, linear.as_ptr()),
                    _mm512_i32gather_ps::<4>(g, linear.as_ptr()),
                    _mm512_i32gather_ps::<4>(b, linear.as_ptr()),
                )
            };
            let m = &c.matrix;
            let xyz = |i: usize| {
                _mm512_fmadd_ps(
                    lb,
                    m[i][2],
                    _mm512_fmadd_ps(lg, m[i][1], _mm512_mul_ps(lr, m[i][0])),
                )
            };
            let fx = lab_f(c, xyz(0));
            let fy = lab_f(c, xyz(1));
            let fz = lab_f(c, xyz(2));
            let lum = _mm512_min_ps(
                _mm512_max_ps(_mm512_fmsub_ps(fy, c.k116, c.k16), c.zero),
                c.hundred,
            );
            let a = _mm512_mul_ps(_mm512_sub_ps(fx, fy), c.k500);
            let bb = _mm512_mul_ps(_mm512_sub_ps(fy, fz), c.k200);
            [lum, a, bb]
        }

        #[inline]
        #[target_feature(enable = "avx512f,avx512bw")]
        fn step(c: &Consts, linear: &[f32; 256], src: &[u8; 48], dst: &mut [MaybeUninit<f32>; 48]) {
            let [lum, a, bb] = vectors(c, linear, src);
            for o in 0..3 {
                let v = _mm512_permutex2var_ps(lum, c.first[o], a);
                let v = _mm512_permutex2var_ps(v, c.second[o], bb);
                // SAFETY: writes floats 16·o .. 16·o + 16 of `dst`, which has 48.
                unsafe { _mm512_storeu_ps(dst.as_mut_ptr().cast::<f32>().add(16 * o), v) };
            }
        }

        /// Converts `rgb` into `lab` (`rgb.len() == lab.len()`); callable once the CPU is known to
        /// support AVX-512F and AVX-512BW.
        #[target_feature(enable = "avx512f,avx512bw")]
        pub(super) fn convert(tables: &Tables, rgb: &[u8], lab: &mut [MaybeUninit<f32>]) {
            let c = Consts::new(tables);
            let (src, src_tail) = rgb.as_chunks::<48>();
            let (dst, dst_tail) = lab.as_chunks_mut::<48>();
            for (s, d) in src.iter().zip(dst.iter_mut()) {
                step(&c, &tables.linear, s, d);
            }
            if !src_tail.is_empty() {
                let mut s = [0u8; 48];
                let mut d = [0f32; 48];
                s[..src_tail.len()].copy_from_slice(src_tail);
                step(&c, &tables.linear, &s, as_uninit_array(&mut d));
                for (o, v) in dst_tail.iter_mut().zip(d) {
                    o.write(v);
                }
            }
        }

        /// Converts `rgb` into planar `out` (each of `out` holds `rgb.len() / 3` floats, checked by
        /// the caller); callable once the CPU is known to support AVX-512F and AVX-512BW.
        #[target_feature(enable = "avx512f,avx512bw")]
        pub(super) fn convert_planar(tables: &Tables, rgb: &[u8], out: [&mut [f32]; 3]) {
            let c = Consts::new(tables);
            let (src, src_tail) = rgb.as_chunks::<48>();
            let [l, a, b] = out;
            let (l, l_tail) = l.as_chunks_mut::<16>();
            let (a, a_tail) = a.as_chunks_mut::<16>();
            let (b, b_tail) = b.as_chunks_mut::<16>();
            for (i, s) in src.iter().enumerate() {
                let v = vectors(&c, &tables.linear, s);
                for (k, d) in [&mut l[i], &mut a[i], &mut b[i]].into_iter().enumerate() {
                    // SAFETY: writes exactly the 16 floats of `d`.
                    unsafe { _mm512_storeu_ps(d.as_mut_ptr(), v[k]) };
                }
            }
            if !src_tail.is_empty() {
                let mut s = [0u8; 48];
                s[..src_tail.len()].copy_from_slice(src_tail);
                let v = vectors(&c, &tables.linear, &s);
                for (k, d) in [l_tail, a_tail, b_tail].into_iter().enumerate() {
                    let mut full = [0f32; 16];
                    // SAFETY: writes exactly the 16 floats of `full`.
                    unsafe { _mm512_storeu_ps(full.as_mut_ptr(), v[k]) };
                    d.copy_from_slice(&full[..d.len()]);
                }
            }
        }
    }

    pub(super) mod avx2 {
        use super::*;

        #[inline]
        #[target_feature(enable = "avx2")]
        fn load_ps(a: &[f32; 8]) -> __m256 {
            // SAFETY: reads exactly the 8 floats of `a`.
            unsafe { _mm256_loadu_ps(a.as_ptr()) }
        }

        #[inline]
        #[target_feature(enable = "avx2")]
        fn load_epi32(a: &[i32; 8]) -> __m256i {
            // SAFETY: reads exactly the 8 integers of `a`.
            unsafe { _mm256_loadu_si256(a.as_ptr().cast()) }
        }

        struct Consts {
            matrix: [[__m256; 3]; 3],
            parabola: [__m256; 3],
            epsilon: __m256,
            slope: __m256,
            offset: __m256,
            one: __m256,
            correction: [__m256; 3],
            k116: __m256,
            k16: __m256,
            k500: __m256,
            k200: __m256,
            zero: __m256,
            hundred: __m256,
            /// Output vector o takes pixel `gather[o][p]` at position p (from L, a or b by blend).
            gather: [__m256i; 3],
        }

        impl Consts {
            #[target_feature(enable = "avx2,fma")]
            fn new(t: &Tables) -> Self {
                let s = |v: f32| _mm256_set1_ps(v);
                Consts {
                    matrix: t.matrix.map(|row| row.map(s)),
                    parabola: t.parabola.map(|row| load_ps(&row)),
                    epsilon: s(EPSILON_F32),
                    slope: s(SLOPE_F32),
                    offset: s(OFFSET_F32),
                    one: s(1.0),
                    correction: CORRECTION.map(s),
                    k116: s(116.0),
                    k16: s(16.0),
                    k500: s(500.0),
                    k200: s(200.0),
                    zero: s(0.0),
                    hundred: s(100.0),
                    gather: [0, 1, 2]
                        .map(|o| load_epi32(&std::array::from_fn(|p| ((8 * o + p) / 3) as i32))),
                }
            }
        }

        /// CIE f(t): ∛t above ε (seeded from the per-octave parabola, corrected to third order),
        /// the linear segment below.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn lab_f(c: &Consts, t: __m256) -> __m256 {
            // vpermps reads the low three bits of each index: the low exponent bits of t.
            let k = _mm256_srli_epi32::<23>(_mm256_castps_si256(t));
            let s0 = _mm256_permutevar8x32_ps(c.parabola[0], k);
            let s1 = _mm256_permutevar8x32_ps(c.parabola[1], k);
            let s2 = _mm256_permutevar8x32_ps(c.parabola[2], k);
            let r = _mm256_fmadd_ps(_mm256_fmadd_ps(s2, t, s1), t, s0);
            let y = _mm256_mul_ps(t, _mm256_mul_ps(r, r));
            let h = _mm256_fnmadd_ps(y, r, c.one);
            let p = _mm256_fmadd_ps(
                _mm256_fmadd_ps(h, c.correction[2], c.correction[1]),
                h,
                c.correction[0],
            );
            let cbrt = _mm256_fmadd_ps(_mm256_mul_ps(y, h), p, y);
            let linear = _mm256_fmadd_ps(t, c.slope, c.offset);
            let above = _mm256_cmp_ps::<_CMP_GT_OQ>(t, c.epsilon);
            _mm256_blendv_ps(linear, cbrt, above)
        }

        /// The linear R, G, B of the 8 pixels of `src`, one vector each.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn decoded(linear: &[f32; 256], src: &[u8; 24]) -> [__m256; 3] {
            // The decoded channels from the table by plain loads, not `vpgatherdd`: on AMD Zen 1
            // a gather of eight is microcoded and costs more than the eight loads and inserts
            // (measured: BENCHMARKS.md, fuzzy colour tracking). The values, hence the results,
            // are the same either way.
            let channel = |k: usize| {
                let v = |p: usize| linear[usize::from(src[3 * p + k])];
                _mm256_setr_ps(v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7))
            };
            [channel(0), channel(1), channel(2)]
        }

        /// X/Xn, Y/Yn, Z/Zn of linear R, G, B.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn xyz(c: &Consts, [lr, lg, lb]: [__m256; 3]) -> [__m256; 3] {
            let m = &c.matrix;
            let row = |i: usize| {
                _mm256_fmadd_ps(
                    lb,
                    m[i][2],
                    _mm256_fmadd_ps(lg, m[i][1], _mm256_mul_ps(lr, m[i][0])),
                )
            };
            [row(0), row(1), row(2)]
        }

        /// L, a, b from f(X/Xn), f(Y/Yn), f(Z/Zn).
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn lab(c: &Consts, [fx, fy, fz]: [__m256; 3]) -> [__m256; 3] {
            let lum = _mm256_min_ps(
                _mm256_max_ps(_mm256_fmsub_ps(fy, c.k116, c.k16), c.zero),
                c.hundred,
            );
            let a = _mm256_mul_ps(_mm256_sub_ps(fx, fy), c.k500);
            let bb = _mm256_mul_ps(_mm256_sub_ps(fy, fz), c.k200);
            [lum, a, bb]
        }

        /// L, a, b of the 8 pixels of `src`, one vector each.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn vectors(c: &Consts, linear: &[f32; 256], src: &[u8; 24]) -> [__m256; 3] {
            let t = xyz(c, decoded(linear, src));
            lab(c, [lab_f(c, t[0]), lab_f(c, t[1]), lab_f(c, t[2])])
        }

        /// [`vectors`] of the two 8-pixel halves of `src` in one body: the six cube roots are
        /// long dependent chains, and side by side the core overlaps them (measured on AMD Zen
        /// 1: BENCHMARKS.md). The same operations per pixel, so the same results.
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn vectors_pair(c: &Consts, linear: &[f32; 256], src: &[u8; 48]) -> [[__m256; 3]; 2] {
            let (halves, _) = src.as_chunks::<24>();
            let t0 = xyz(c, decoded(linear, &halves[0]));
            let t1 = xyz(c, decoded(linear, &halves[1]));
            let f = [t0[0], t1[0], t0[1], t1[1], t0[2], t1[2]].map(|t| lab_f(c, t));
            [lab(c, [f[0], f[2], f[4]]), lab(c, [f[1], f[3], f[5]])]
        }

        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn step(c: &Consts, linear: &[f32; 256], src: &[u8; 24], dst: &mut [MaybeUninit<f32>; 24]) {
            let [lum, a, bb] = vectors(c, linear, src);
            // Position p of output vector o is component (8o + p) % 3 of pixel (8o + p) / 3.
            let parts = |o: usize| {
                (
                    _mm256_permutevar8x32_ps(lum, c.gather[o]),
                    _mm256_permutevar8x32_ps(a, c.gather[o]),
                    _mm256_permutevar8x32_ps(bb, c.gather[o]),
                )
            };
            let (l0, a0, b0) = parts(0);
            let v0 = _mm256_blend_ps::<0x24>(_mm256_blend_ps::<0x92>(l0, a0), b0);
            let (l1, a1, b1) = parts(1);
            let v1 = _mm256_blend_ps::<0x49>(_mm256_blend_ps::<0x24>(l1, a1), b1);
            let (l2, a2, b2) = parts(2);
            let v2 = _mm256_blend_ps::<0x92>(_mm256_blend_ps::<0x49>(l2, a2), b2);
            // SAFETY: the three stores write floats 0..8, 8..16 and 16..24 of `dst`, which has 24.
            unsafe {
                let dst = dst.as_mut_ptr().cast::<f32>();
                _mm256_storeu_ps(dst, v0);
                _mm256_storeu_ps(dst.add(8), v1);
                _mm256_storeu_ps(dst.add(16), v2);
            }
        }

        /// Converts `rgb` into `lab` (`rgb.len() == lab.len()`); callable once the CPU is known to
        /// support AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn convert(tables: &Tables, rgb: &[u8], lab: &mut [MaybeUninit<f32>]) {
            let c = Consts::new(tables);
            let (src, src_tail) = rgb.as_chunks::<24>();
            let (dst, dst_tail) = lab.as_chunks_mut::<24>();
            for (s, d) in src.iter().zip(dst.iter_mut()) {
                step(&c, &tables.linear, s, d);
            }
            if !src_tail.is_empty() {
                let mut s = [0u8; 24];
                let mut d = [0f32; 24];
                s[..src_tail.len()].copy_from_slice(src_tail);
                step(&c, &tables.linear, &s, as_uninit_array(&mut d));
                for (o, v) in dst_tail.iter_mut().zip(d) {
                    o.write(v);
                }
            }
        }

        /// [`super::super::single_linear_block_avx2`]: eight pixels a step, Lab in registers,
        /// then the block code of `crate::fused` written out for eight lanes. The Lab is
        /// `vectors_pair`'s (with its FMAs); after it every per-pixel operation is the
        /// plain-Rust one (a multiply and an add, never an FMA; `minps` for `a < b ? a : b`),
        /// so the weights are bit for bit those of the block code; the sums
        /// run in eight lanes rather than sixteen (fewer registers: the sixteen-lane version
        /// spilled), so they agree to f32 rounding.
        #[allow(clippy::too_many_arguments)]
        #[target_feature(enable = "avx2,fma")]
        pub(in crate::lab) fn single_linear_block(
            tables: &Tables,
            k: &super::super::SingleLinear,
            rgb: &[u8; 3 * 64],
            n: usize,
            dx: &[f32; 64],
            dy: &[f32; 64],
            weight: &mut [f32; 64],
            sums: super::super::BlockSums<'_>,
        ) {
            let c = Consts::new(tables);
            let s = |v: f32| _mm256_set1_ps(v);
            let side = |f: [f32; 4]| f.map(s);
            let sides = k.sides.map(side);
            let region = side(k.region);
            let (alpha, one, zero) = (s(k.alpha), s(1.0), s(0.0));
            let (inf, neg_inf) = (s(f32::INFINITY), s(f32::NEG_INFINITY));
            let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            let count = _mm256_set1_epi32(n as i32);
            let vectors_used = n.next_multiple_of(16).min(64) / 8;
            let load = |a: &[f32; 64], v: usize| {
                // SAFETY: reads floats 8v..8v+8 of `a`, v < 8.
                unsafe { _mm256_loadu_ps(a.as_ptr().add(8 * v)) }
            };
            // [Σw, Σw·dx, Σw·dx², Σw·dy, Σw·dy², Σ L, Σ a, Σ b] per lane; the least and
            // greatest dx. The count and the rows come from `hits`, bit i for pixel i: blocks are
            // packed row after row, so dy never decreases along one and its first and last cut
            // pixels hold the least and greatest (fewer live registers than two more pairs of
            // lanes, measured faster on AMD Zen 1).
            let mut acc = [zero; 8];
            let mut lo = inf;
            let mut hi = neg_inf;
            let mut hits = 0u64;
            let (pairs, _) = rgb.as_chunks::<48>();
            for (pair, px) in pairs.iter().enumerate().take(vectors_used / 2) {
                // `vectors_pair` spelt out, so that nothing here is a call (measured: a call
                // to the Lab kernel sends every constant and accumulator through the stack).
                let (halves, _) = px.as_chunks::<24>();
                let t0 = xyz(&c, decoded(&tables.linear, &halves[0]));
                let t1 = xyz(&c, decoded(&tables.linear, &halves[1]));
                let f = [t0[0], t1[0], t0[1], t1[1], t0[2], t1[2]].map(|t| lab_f(&c, t));
                let labs = [lab(&c, [f[0], f[2], f[4]]), lab(&c, [f[1], f[3], f[5]])];
                for (h, lab) in labs.into_iter().enumerate() {
                    let v = 2 * pair + h;
                    let mut t = one;
                    for (ch, [su, ou, sd, od]) in sides.iter().enumerate() {
                        let up = _mm256_add_ps(_mm256_mul_ps(*su, lab[ch]), *ou);
                        let down = _mm256_add_ps(_mm256_mul_ps(*sd, lab[ch]), *od);
                        t = _mm256_min_ps(_mm256_min_ps(t, up), down);
                    }
                    let [su, ou, sd, od] = region;
                    let mu = _mm256_min_ps(
                        _mm256_min_ps(one, _mm256_add_ps(_mm256_mul_ps(su, t), ou)),
                        _mm256_add_ps(_mm256_mul_ps(sd, t), od),
                    );
                    let inside = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
                        count,
                        _mm256_add_epi32(lane, _mm256_set1_epi32(8 * v as i32)),
                    ));
                    let keep = _mm256_and_ps(
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_GT_OQ>(t, zero),
                            _mm256_cmp_ps::<_CMP_GE_OQ>(mu, alpha),
                        ),
                        inside,
                    );
                    let w = _mm256_and_ps(keep, mu);
                    // SAFETY: writes floats 8v..8v+8 of `weight`, v < 8.
                    unsafe { _mm256_storeu_ps(weight.as_mut_ptr().add(8 * v), w) };
                    let hit = _mm256_cmp_ps::<_CMP_GT_OQ>(w, zero);
                    hits |= u64::from(_mm256_movemask_ps(hit) as u8) << (8 * v);
                    let (x, y) = (load(dx, v), load(dy, v));
                    let (wx, wy) = (_mm256_mul_ps(w, x), _mm256_mul_ps(w, y));
                    let terms = [
                        w,
                        wx,
                        _mm256_mul_ps(wx, x),
                        wy,
                        _mm256_mul_ps(wy, y),
                        _mm256_and_ps(hit, lab[0]),
                        _mm256_and_ps(hit, lab[1]),
                        _mm256_and_ps(hit, lab[2]),
                    ];
                    for (a, term) in acc.iter_mut().zip(terms) {
                        *a = _mm256_add_ps(*a, term);
                    }
                    lo = _mm256_min_ps(lo, _mm256_blendv_ps(inf, x, hit));
                    hi = _mm256_max_ps(hi, _mm256_blendv_ps(neg_inf, x, hit));
                }
            }
            for v in vectors_used..8 {
                // SAFETY: writes floats 8v..8v+8 of `weight`, v < 8.
                unsafe { _mm256_storeu_ps(weight.as_mut_ptr().add(8 * v), zero) };
            }
            if hits == 0 {
                return;
            }
            // The eight f32 lanes into f64 lanes 0..8 of the sixteen.
            let add = |total: &mut [f64; 16], sum: __m256| {
                let parts = [_mm256_castps256_ps128(sum), _mm256_extractf128_ps::<1>(sum)];
                for (q, part) in parts.into_iter().enumerate() {
                    // SAFETY: reads and writes doubles 4q..4q+4 of `total`, q < 2.
                    unsafe {
                        let p = total.as_mut_ptr().add(4 * q);
                        _mm256_storeu_pd(
                            p,
                            _mm256_add_pd(_mm256_loadu_pd(p), _mm256_cvtps_pd(part)),
                        );
                    }
                }
            };
            let cut = f64::from(hits.count_ones());
            sums.position[0][0] += cut;
            for (total, a) in sums.position[1..].iter_mut().zip(&acc[..5]) {
                add(total, *a);
            }
            sums.color[0][0] += cut;
            for ch in 0..3 {
                add(&mut sums.color[ch + 1], acc[5 + ch]);
            }
            // SAFETY: reads and writes floats 0..8 of `sums.lo[0]` and `sums.hi[0]`.
            unsafe {
                let p = sums.lo[0].as_mut_ptr();
                _mm256_storeu_ps(p, _mm256_min_ps(_mm256_loadu_ps(p), lo));
                let p = sums.hi[0].as_mut_ptr();
                _mm256_storeu_ps(p, _mm256_max_ps(_mm256_loadu_ps(p), hi));
            }
            let (first, last) = (hits.trailing_zeros(), 63 - hits.leading_zeros());
            sums.lo[1][0] = sums.lo[1][0].min(dy[first as usize]);
            sums.hi[1][0] = sums.hi[1][0].max(dy[last as usize]);
        }

        /// Converts `rgb` into planar `out` (each of `out` holds `rgb.len() / 3` floats, checked by
        /// the caller); callable once the CPU is known to support AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn convert_planar(tables: &Tables, rgb: &[u8], out: [&mut [f32]; 3]) {
            let c = Consts::new(tables);
            let (src, src_tail) = rgb.as_chunks::<24>();
            let [l, a, b] = out;
            let (l, l_tail) = l.as_chunks_mut::<8>();
            let (a, a_tail) = a.as_chunks_mut::<8>();
            let (b, b_tail) = b.as_chunks_mut::<8>();
            let store = |i: usize,
                         v: [__m256; 3],
                         l: &mut [[f32; 8]],
                         a: &mut [[f32; 8]],
                         b: &mut [[f32; 8]]| {
                for (k, d) in [&mut l[i], &mut a[i], &mut b[i]].into_iter().enumerate() {
                    // SAFETY: writes exactly the 8 floats of `d`.
                    unsafe { _mm256_storeu_ps(d.as_mut_ptr(), v[k]) };
                }
            };
            let (pairs, single) = rgb[..24 * src.len()].as_chunks::<48>();
            for (i, s) in pairs.iter().enumerate() {
                let [v0, v1] = vectors_pair(&c, &tables.linear, s);
                store(2 * i, v0, l, a, b);
                store(2 * i + 1, v1, l, a, b);
            }
            if let Ok(s) = <&[u8; 24]>::try_from(single) {
                store(2 * pairs.len(), vectors(&c, &tables.linear, s), l, a, b);
            }
            if !src_tail.is_empty() {
                let mut s = [0u8; 24];
                s[..src_tail.len()].copy_from_slice(src_tail);
                let v = vectors(&c, &tables.linear, &s);
                for (k, d) in [l_tail, a_tail, b_tail].into_iter().enumerate() {
                    let mut full = [0f32; 8];
                    // SAFETY: writes exactly the 8 floats of `full`.
                    unsafe { _mm256_storeu_ps(full.as_mut_ptr(), v[k]) };
                    d.copy_from_slice(&full[..d.len()]);
                }
            }
        }
    }
}
