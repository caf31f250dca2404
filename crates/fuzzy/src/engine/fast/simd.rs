//! The crate's one module with `unsafe`: the AVX2 form of the two-input grid's block kernel
//! ([`Blocks`]), four rows per step, one row per 64-bit lane.
//!
//! `unsafe` is used for three things only: calling a `#[target_feature]` function after checking
//! the CPU at run time, and loading from / storing to fixed-size arrays through their pointers.
//! The arithmetic uses the intrinsics Rust declares safe inside `#[target_feature]` functions.
//!
//! Every lane performs exactly the IEEE operations the scalar kernel performs for its row —
//! the same adds, multiplies and divisions in the same order, the same comparisons, with
//! selects (`blendv`, `and`) where the scalar code has `if`s, and `min`/`max` only where their
//! operand order reproduces the scalar comparison including which of two equal zeros wins — so
//! results are bit-identical to the portable kernel and to the general path. No FMA: a fused
//! multiply-add rounds once where the scalar code rounds twice.
//!
//! One step: the two input columns of four rows are transposed into lanes, clamped, and each
//! lane's segment counted with one compare per breakpoint; the four rows' segment records and
//! cell tables are transposed into lanes two fields at a time (a 128-bit load per row, one
//! unpack per pair of fields; AVX2 gathers were not tried); then the candidates' memberships,
//! the four cells and the weighted average in lanes.

use super::{Blocks, Cells, FastOutput, Record, LANES};
use std::arch::x86_64::*;

/// Whether the AVX2 kernel can run here.
pub(super) fn avx2_available() -> bool {
    is_x86_feature_detected!("avx2")
}

/// The whole steps of a batch: `scalar` redoes a step row by row when one of its rows is in a
/// wide segment. Falls back to the portable kernel if the CPU lacks AVX2.
pub(super) fn steps_avx2(
    blocks: &Blocks,
    rows: &[[[f64; 2]; LANES]],
    out: &mut [[f64; LANES]],
    o: &FastOutput,
    scalar: impl Fn(&[[f64; 2]; LANES], &mut [f64; LANES]),
) {
    if avx2_available() {
        // SAFETY: `steps` needs AVX2 (and the AVX it implies), detected just above.
        unsafe { steps(blocks, rows, out, o, scalar) }
    } else {
        for (r, y) in rows.iter().zip(out) {
            if !blocks.step_portable(r, o, y) {
                scalar(r, y);
            }
        }
    }
}

#[target_feature(enable = "avx2")]
fn steps(
    blocks: &Blocks,
    rows: &[[[f64; 2]; LANES]],
    out: &mut [[f64; LANES]],
    o: &FastOutput,
    scalar: impl Fn(&[[f64; 2]; LANES], &mut [f64; LANES]),
) {
    // the shortcuts the tables allow (see `Blocks`), fixed per monomorphised loop
    let b = blocks;
    match (b.unit_height, b.unit_weight, b.start_check) {
        (false, false, false) => run::<false, false, false>(b, rows, out, o, scalar),
        (false, false, true) => run::<false, false, true>(b, rows, out, o, scalar),
        (false, true, false) => run::<false, true, false>(b, rows, out, o, scalar),
        (false, true, true) => run::<false, true, true>(b, rows, out, o, scalar),
        (true, false, false) => run::<true, false, false>(b, rows, out, o, scalar),
        (true, false, true) => run::<true, false, true>(b, rows, out, o, scalar),
        (true, true, false) => run::<true, true, false>(b, rows, out, o, scalar),
        (true, true, true) => run::<true, true, true>(b, rows, out, o, scalar),
    }
}

#[inline]
#[target_feature(enable = "avx2")]
fn run<const UNIT_HEIGHT: bool, const UNIT_WEIGHT: bool, const START_CHECK: bool>(
    blocks: &Blocks,
    rows: &[[[f64; 2]; LANES]],
    out: &mut [[f64; LANES]],
    o: &FastOutput,
    scalar: impl Fn(&[[f64; 2]; LANES], &mut [f64; LANES]),
) {
    for (r, y) in rows.iter().zip(out) {
        if !step::<UNIT_HEIGHT, UNIT_WEIGHT, START_CHECK>(blocks, r, o, y) {
            scalar(r, y);
        }
    }
}

#[inline]
#[target_feature(enable = "avx2")]
fn load2(a: &[f64; 2]) -> __m128d {
    // SAFETY: reads exactly the two doubles of `a`; unaligned loads are allowed.
    unsafe { _mm_loadu_pd(a.as_ptr()) }
}

/// Four rows' pairs `[u, v]` as the lanes of `u` and of `v`.
#[inline]
#[target_feature(enable = "avx2")]
fn transpose(p: [&[f64; 2]; LANES]) -> (__m256d, __m256d) {
    let ac = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(load2(p[0])), load2(p[2]));
    let bd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(load2(p[1])), load2(p[3]));
    (_mm256_unpacklo_pd(ac, bd), _mm256_unpackhi_pd(ac, bd))
}

/// The scalar `bound`: `hi` above `hi`, else `lo` below `lo`, else `x`.
#[inline]
#[target_feature(enable = "avx2")]
fn bound(x: __m256d, lock: Option<(f64, f64)>) -> __m256d {
    match lock {
        // `min(hi, x)` is `hi` if `hi < x`, else `x` (NaN too); then `max(lo, ·)` is `lo` if
        // `lo > ·`: the same choice when `lo <= hi`
        Some((lo, hi)) if lo <= hi => {
            _mm256_max_pd(_mm256_set1_pd(lo), _mm256_min_pd(_mm256_set1_pd(hi), x))
        }
        Some((lo, hi)) => {
            let (lo, hi) = (_mm256_set1_pd(lo), _mm256_set1_pd(hi));
            let r = _mm256_blendv_pd(x, lo, _mm256_cmp_pd::<_CMP_LT_OQ>(x, lo));
            _mm256_blendv_pd(r, hi, _mm256_cmp_pd::<_CMP_GT_OQ>(x, hi))
        }
        None => x,
    }
}

/// Each lane's segment: `base` plus the breakpoints `<= x` (a true compare is all ones, −1).
#[inline]
#[target_feature(enable = "avx2")]
fn segments(base: usize, compare: &[f64], x: __m256d) -> [usize; LANES] {
    let mut count = _mm256_set1_epi64x(base as i64);
    for &b in compare {
        let le = _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_set1_pd(b), x);
        count = _mm256_sub_epi64(count, _mm256_castpd_si256(le));
    }
    let mut s = [0u64; LANES];
    // SAFETY: writes exactly the four 64-bit integers of `s`.
    unsafe { _mm256_storeu_si256(s.as_mut_ptr().cast(), count) };
    // at most `base + compare.len()`, the last segment's index
    s.map(|s| s as usize)
}

/// The first two candidates' memberships (`GridInput::fuzzify`): `at_start` on the segment's
/// first point, else `(height × (sign × x' + offset)) / denominator` with `x'` clamped to
/// `[first, last]` (`f64::clamp`: `max(first, x)` keeps `x` when equal, then `min(last, ·)`).
/// `d` are the lanes' denominators (loaded by the caller for the wide test).
#[inline]
#[target_feature(enable = "avx2")]
fn memberships<const UNIT_HEIGHT: bool, const START_CHECK: bool>(
    first: f64,
    last: f64,
    x: __m256d,
    r: [&Record; LANES],
    (d0, d1): (__m256d, __m256d),
) -> [__m256d; 2] {
    let field = |f: usize| transpose(r.map(|r| &r[f]));
    let xf = _mm256_min_pd(
        _mm256_set1_pd(last),
        _mm256_max_pd(_mm256_set1_pd(first), x),
    );
    let (h0, h1) = if UNIT_HEIGHT {
        (_mm256_setzero_pd(), _mm256_setzero_pd())
    } else {
        field(2)
    };
    let (s0, s1) = field(3);
    let (o0, o1) = field(4);
    let piece = |h, s, o, d| {
        let y = _mm256_add_pd(_mm256_mul_pd(s, xf), o);
        let y = if UNIT_HEIGHT { y } else { _mm256_mul_pd(h, y) };
        _mm256_div_pd(y, d)
    };
    let m = [piece(h0, s0, o0, d0), piece(h1, s1, o1, d1)];
    if START_CHECK {
        let (start, _) = field(0);
        let on_start = _mm256_cmp_pd::<_CMP_EQ_OQ>(x, start);
        let (a0, a1) = field(1);
        [
            _mm256_blendv_pd(m[0], a0, on_start),
            _mm256_blendv_pd(m[1], a1, on_start),
        ]
    } else {
        m
    }
}

/// [`Blocks::step_portable`] in lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn step<const UNIT_HEIGHT: bool, const UNIT_WEIGHT: bool, const START_CHECK: bool>(
    b: &Blocks,
    rows: &[[f64; 2]; LANES],
    o: &FastOutput,
    y: &mut [f64; LANES],
) -> bool {
    let (c0, c1) = transpose([&rows[0], &rows[1], &rows[2], &rows[3]]);
    let column = |k: usize| if b.pivot[k] == 0 { c0 } else { c1 };
    let [i0, i1] = &*b.inputs;
    let x0 = bound(column(0), i0.lock);
    let x1 = bound(column(1), i1.lock);
    let s = [
        segments(i0.base, &i0.compare, x0),
        segments(i1.base, &i1.compare, x1),
    ];
    let r0 = s[0].map(|s| &i0.records[s]);
    let r1 = s[1].map(|s| &i1.records[s]);
    let d0 = transpose(r0.map(|r| &r[5]));
    let d1 = transpose(r1.map(|r| &r[5]));
    // the denominators are −1 (sign bit set) in a wide segment, positive elsewhere
    let signs = _mm256_or_pd(_mm256_or_pd(d0.0, d0.1), _mm256_or_pd(d1.0, d1.1));
    if _mm256_movemask_pd(signs) != 0 {
        return false;
    }
    let [m00, m01] = memberships::<UNIT_HEIGHT, START_CHECK>(i0.first, i0.last, x0, r0, d0);
    let [m10, m11] = memberships::<UNIT_HEIGHT, START_CHECK>(i1.first, i1.last, x1, r1, d1);
    let cells: [&Cells; LANES] = b.cells(s);
    let ((w00, w01), (w10, w11)) = if UNIT_WEIGHT {
        let one = _mm256_set1_pd(1.0);
        ((one, one), (one, one))
    } else {
        (
            transpose(cells.map(|c| &c[0])),
            transpose(cells.map(|c| &c[1])),
        )
    };
    let (v00, v01) = transpose(cells.map(|c| &c[2]));
    let (v10, v11) = transpose(cells.map(|c| &c[3]));
    let tolerance = _mm256_set1_pd(crate::formula::FIRING_THRESHOLD);
    let (mut sum, mut weights, mut any) = (
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
    );
    for (a, c, w, v) in [
        (m00, m10, w00, v00),
        (m00, m11, w01, v01),
        (m01, m10, w10, v10),
        (m01, m11, w11, v11),
    ] {
        // Minimum is Python's `min(a, c)`: `c` if `c < a`, else `a`
        let t = if b.product {
            _mm256_mul_pd(a, c)
        } else {
            _mm256_min_pd(c, a)
        };
        let d = if UNIT_WEIGHT { t } else { _mm256_mul_pd(w, t) };
        // `d > FIRING_THRESHOLD` (false for NaN); unfired cells add +0.0, as the scalar select does
        let fired = _mm256_cmp_pd::<_CMP_GT_OQ>(d, tolerance);
        sum = _mm256_add_pd(sum, _mm256_and_pd(fired, _mm256_mul_pd(d, v)));
        weights = _mm256_add_pd(weights, _mm256_and_pd(fired, d));
        any = _mm256_or_pd(any, fired);
    }
    let result = if o.average {
        _mm256_div_pd(sum, weights)
    } else {
        sum
    };
    let result = _mm256_blendv_pd(_mm256_set1_pd(o.default_value), result, any);
    let result = bound(result, o.lock);
    // SAFETY: writes exactly the four doubles of `y`; unaligned stores are allowed.
    unsafe { _mm256_storeu_pd(y.as_mut_ptr(), result) };
    true
}
