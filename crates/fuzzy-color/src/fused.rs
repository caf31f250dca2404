//! The fused fast path: sRGB → Lab, membership, α-cut and moments in one pass over a window.
//!
//! Five observations make a pass cheap enough for 640×480 in a quarter of a millisecond, and a
//! tracking window in a few tens of microseconds:
//!
//! 1. **The α-cut of a min is a box.** Every membership shape here is unimodal, so
//!    `min(μ_L, μ_a, μ_b) ≥ λ` holds exactly when each channel lies in its own λ-level interval:
//!    the cut of one colour is a box in Lab, of a model the union of its colours' boxes. The level
//!    λ on `C_p` is where the region set `μ_R` reaches α.
//! 2. **Most pixels can be rejected from their RGB bits.** RGB space is split into 32³ cells of 8
//!    levels per channel, each with conservative Lab bounds computed once: L from the cell's
//!    extreme corners (X, Y and Z grow with each of R, G, B), a and b also by the mean value
//!    theorem about the cell's centre, which is what keeps them tight (pairing extremes alone
//!    gave a red cell an a-range 3.7 times its true one; now 1.15). A per-cell flag (one byte of
//!    a 32-KB table) says whether the cell can touch any box widened by `CELL_MARGIN`; the
//!    flags are rebuilt, down a hierarchy of 8³, 16³ and 32³ cells, eight cells a call, only
//!    when adaptation moves a box out of what they were built for. All 2²⁴ colours
//!    are tested to lie inside their cells' bounds.
//! 3. **Sixteen pixels are filtered at once.** The flagged cells span an RGB box; a group of 16
//!    pixels is split into channels with byte shuffles and tested against it
//!    (`crate::lab::simd::rgb_box_groups`), which rejects most pixels outright (59 % of a
//!    tracking window's on the moving sequence, 77 % on a still frame) and, for the groups with
//!    any inside, gives the cells whose flags are then looked up without a branch. Passing pixels are packed into 64-pixel
//!    blocks that run on across rows (a group that passes whole is copied whole).
//! 4. **A block is classified without branches or divisions.** Memberships of triangles and
//!    trapezoids are `min(1, up side, down side)` of straight lines; the moments are summed in
//!    f32 lanes as offsets from the window's corner and added to f64 lanes (`LaneSums`),
//!    totalled once per scan. The common case — one colour, straight sides, AVX2 the widest Lab
//!    path — runs a hand-written kernel that keeps Lab in registers
//!    (`crate::lab::simd::single_linear_block_avx2`); every other case converts into planes
//!    with [`crate::lab::LabKernel::srgb_to_lab_planar`] and runs the plain-Rust block code,
//!    compiled for the widest unit present (`crate::lab::simd::Widest`).
//! 5. **The Lab is everyone's.** Both routes use [`crate::lab::LabKernel::best`], the conversion
//!    [`FuzzyColorModel::membership`] and the model fit use, so a cut pixel is one whose
//!    membership reaches α (to float rounding: the cut's straight sides against `membership`'s
//!    division).
//!
//! Measured on AMD Zen 1 (BENCHMARKS.md): a branch per pixel mispredicts on the scattered
//! near-colour pixels of a textured background, and a branch-free append of every pixel is
//! slower still there; converting every pixel of a window instead of the passing ones is slower
//! too.
//!
//! Only stack arrays are used; nothing here allocates.

use crate::lab::simd::{
    rgb_box_groups, single_linear_block_avx2, touching_eight, BlockSums, SingleLinear, GROUP,
};
use crate::lab::{srgb_pixel_to_lab_f64, InstructionSet, LabKernel};
use crate::model::{Blob, FuzzyColorModel, MAX_COLORS};
use crate::Rect;
use fuzzy::membership::{Membership, Shape};
use std::sync::OnceLock;

/// Lab units by which the cell flags' boxes exceed the boxes they were built for: the fewer, the
/// fewer pixels pass the filter only to fail the cut, the more often a moving box forces a
/// rebuild (a sweep of 0–3 on the workload example: 1 was fastest).
pub(crate) const CELL_MARGIN: f32 = 1.0;
/// Side, in pixels, of the coarse grid of α-cut counts used to re-acquire a lost target.
pub(crate) const GRID_CELL: u32 = 16;
/// Number of fine RGB cells (8 levels a channel).
const FINE_CELLS: usize = 32 * 32 * 32;
/// How many rows ahead of the current one the scan asks for the frame's bytes.
const PREFETCH_ROWS: usize = 3;
/// Pixels of a row handed to the group filter at once (a multiple of [`GROUP`]).
const PIECE: usize = 256;
/// Pixels per block of the classifier.
const BLOCK: usize = 64;
/// Lanes of the blocks' partial sums (a multiple of every SIMD width the compiler may choose).
const LANES: usize = 16;

const EPSILON: f64 = 216.0 / 24389.0;
const LINEAR_SLOPE: f64 = 841.0 / 108.0;

fn lab_f(t: f64) -> f64 {
    if t > EPSILON {
        t.cbrt()
    } else {
        LINEAR_SLOPE * t + 4.0 / 29.0
    }
}

fn lab_f_inverse(f: f64) -> f64 {
    if f > 6.0 / 29.0 {
        f * f * f
    } else {
        (f - 4.0 / 29.0) / LINEAR_SLOPE
    }
}

/// The conservative Lab bounds of the RGB cells, built once per process, laid out for the
/// rebuild of [`CellFilter`]: one array per bound, so a bound of many cells is tested at once.
struct Tables {
    /// `top[k][i / 8][i % 8]`: bound `k` (lo L, lo a, lo b, hi L, hi a, hi b) of 8³ cell `i`
    /// (index `(r>>5)<<6 | (g>>5)<<3 | b>>5`): the union of its eight 16³ cells' bounds, in
    /// eights as [`touching_eight`] takes them.
    top: Box<[[[f32; 8]; TOP_CELLS / 8]; 6]>,
    /// `top_children[i][k][child]`: bound `k` of the eight 16³ cells inside 8³ cell `i`, child
    /// `(dr << 2) | (dg << 1) | db` being 16³ cell [`child_of`]`(i, child, 8)`.
    top_children: Vec<[[f32; 8]; 6]>,
    /// `children[i][k][child]`: bound `k` of the eight 32³ cells inside 16³ cell `i` (index
    /// `(r>>4)<<8 | (g>>4)<<4 | b>>4`), child `(dr << 2) | (dg << 1) | db` being fine cell
    /// [`child_of`]`(i, child, 16)`.
    children: Vec<[[f32; 8]; 6]>,
}

/// Number of top-level RGB cells (8 levels a channel).
const TOP_CELLS: usize = 8 * 8 * 8;
/// Number of coarse RGB cells (16 levels a channel).
const COARSE_CELLS: usize = 16 * 16 * 16;

/// The cell one level finer (index packed R, G, B high to low, `2 · per` cells a channel) that
/// is child `child` of cell `parent` of a grid of `per` cells a channel.
fn child_of(parent: usize, child: usize, per: usize) -> usize {
    let (ri, gi, bi) = (parent / (per * per), parent / per % per, parent % per);
    let fine = 2 * per;
    (2 * ri + (child >> 2)) * fine * fine
        + (2 * gi + ((child >> 1) & 1)) * fine
        + 2 * bi
        + (child & 1)
}

/// Channel `c` at value `v`'s contribution to (X/Xn, Y/Yn, Z/Zn), from the reference conversion.
fn contribution(c: usize, v: u8) -> [f64; 3] {
    let mut px = [0u8; 3];
    px[c] = v;
    let [l, a, b] = srgb_pixel_to_lab_f64(px);
    let fy = (l + 16.0) / 116.0;
    [
        lab_f_inverse(fy + a / 500.0),
        lab_f_inverse(fy),
        lab_f_inverse(fy - b / 200.0),
    ]
}

/// Conservative Lab bounds of RGB cell `index` of side `side` levels (16 or 8): the cell's
/// channel indices are packed high to low as R, G, B with `256 / side` cells per channel.
fn cell_bounds(exact: &[[[f64; 3]; 256]; 3], index: usize, side: usize) -> ([f32; 3], [f32; 3]) {
    let per = 256 / side;
    let (ri, gi, bi) = (index / (per * per), index / per % per, index % per);
    let lo_idx = [ri * side, gi * side, bi * side];
    let hi_idx = lo_idx.map(|i| i + side - 1);
    let sum = |idx: [usize; 3]| {
        let mut t = [0f64; 3];
        for (c, &i) in idx.iter().enumerate() {
            for (k, tk) in t.iter_mut().enumerate() {
                *tk += exact[c][i][k];
            }
        }
        t
    };
    let (tlo, thi) = (sum(lo_idx), sum(hi_idx));
    let (flo, fhi) = (tlo.map(lab_f), thi.map(lab_f));
    // L grows with Y, so its bounds are exact. a = 500 (fX − fY) and b = 200 (fY − fZ) are
    // bounded twice, and the tighter of each bound kept:
    // - pairing each term's extremes (loose: on a red cell 3.7 times a's true range, since
    //   fX and fY rise together);
    // - by the mean value theorem about the cell's centre: each channel c moves t by at
    //   most `half[c]` either way, so a moves by at most Σ_c max |500 (f'(tX) half[c]X −
    //   f'(tY) half[c]Y)|, the maximum over f' at the ends of each t interval (f' does not
    //   increase, and the expression is linear in the two f').
    // The 0.05 margin covers the SIMD conversion (within 1e-3 of the reference) with room
    // to spare.
    let mut centre = [0f64; 3];
    let mut half = [[0f64; 3]; 3];
    for c in 0..3 {
        for k in 0..3 {
            let (lo, hi) = (exact[c][lo_idx[c]][k], exact[c][hi_idx[c]][k]);
            centre[k] += (lo + hi) / 2.0;
            half[c][k] = (hi - lo) / 2.0;
        }
    }
    let slope = |t: f64| {
        if t > EPSILON {
            1.0 / (3.0 * t.cbrt().powi(2))
        } else {
            LINEAR_SLOPE
        }
    };
    // f' over each t interval: (least, greatest).
    let slopes: [(f64, f64); 3] = std::array::from_fn(|k| (slope(thi[k]), slope(tlo[k])));
    let fc = centre.map(lab_f);
    let spread = |scale: f64, p: usize, q: usize| -> f64 {
        (0..3)
            .map(|c| {
                let ends = |(a, b): (f64, f64)| [a, b];
                let mut worst = 0f64;
                for up in ends(slopes[p]) {
                    for down in ends(slopes[q]) {
                        worst = worst.max((scale * (up * half[c][p] - down * half[c][q])).abs());
                    }
                }
                worst
            })
            .sum()
    };
    let (a_mid, a_spread) = (500.0 * (fc[0] - fc[1]), spread(500.0, 0, 1));
    let (b_mid, b_spread) = (200.0 * (fc[1] - fc[2]), spread(200.0, 1, 2));
    let m = 0.05;
    let lo = [
        116.0 * flo[1] - 16.0 - m,
        (500.0 * (flo[0] - fhi[1])).max(a_mid - a_spread) - m,
        (200.0 * (flo[1] - fhi[2])).max(b_mid - b_spread) - m,
    ];
    let hi = [
        116.0 * fhi[1] - 16.0 + m,
        (500.0 * (fhi[0] - flo[1])).min(a_mid + a_spread) + m,
        (200.0 * (fhi[1] - flo[2])).min(b_mid + b_spread) + m,
    ];
    (lo.map(|v| v as f32), hi.map(|v| v as f32))
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut exact = [[[0f64; 3]; 256]; 3];
        for (c, channel) in exact.iter_mut().enumerate() {
            for (v, e) in channel.iter_mut().enumerate() {
                *e = contribution(c, v as u8);
            }
        }
        let mut coarse = vec![([0f32; 3], [0f32; 3]); COARSE_CELLS];
        let mut children = vec![[[0f32; 8]; 6]; COARSE_CELLS];
        for (i, (kids, bounds)) in children.iter_mut().zip(coarse.iter_mut()).enumerate() {
            let (lo, hi) = cell_bounds(&exact, i, 16);
            *bounds = (lo, hi);
            let fine: [_; 8] =
                std::array::from_fn(|child| cell_bounds(&exact, child_of(i, child, 16), 8));
            // Clamped into the parent's bounds (which hold every pixel too), so the rebuild's
            // hierarchy never misses a child: a child touching a box means its parent does.
            for k in 0..3 {
                kids[k] = fine.map(|(l, _)| l[k].max(lo[k]));
                kids[k + 3] = fine.map(|(_, h)| h[k].min(hi[k]));
            }
        }
        // The top level holds the union of its children, so the same holds one level up.
        let mut top = Box::new([[[0f32; 8]; TOP_CELLS / 8]; 6]);
        let mut top_children = vec![[[0f32; 8]; 6]; TOP_CELLS];
        for (i, kids) in top_children.iter_mut().enumerate() {
            let bounds: [_; 8] = std::array::from_fn(|child| coarse[child_of(i, child, 8)]);
            for k in 0..3 {
                kids[k] = bounds.map(|(l, _)| l[k]);
                kids[k + 3] = bounds.map(|(_, h)| h[k]);
                top[k][i / 8][i % 8] = kids[k].into_iter().fold(f32::INFINITY, f32::min);
                top[k + 3][i / 8][i % 8] =
                    kids[k + 3].into_iter().fold(f32::NEG_INFINITY, f32::max);
            }
        }
        Tables {
            top,
            top_children,
            children,
        }
    })
}

/// The Lab conversion the tracker and [`FuzzyColorModel::alpha_cut`] see, for one pixel: the
/// widest SIMD path of [`crate::lab`], i.e. the same as [`crate::lab::srgb_pixel_to_lab`] (kept
/// under this name for code that called it when the fused path had its own tables).
pub fn srgb_pixel_to_lab_fused(rgb: [u8; 3]) -> [f32; 3] {
    crate::lab::srgb_pixel_to_lab(rgb)
}

/// The interval of `x` where `shape`'s membership is at least `level` (> 0), widened by a hair
/// so the box never rejects what the exact test would accept.
fn level_interval(shape: &Shape, level: f32) -> [f32; 2] {
    let level = level.clamp(1e-6, 1.0);
    let [lo, hi] = match shape {
        Shape::Triangular(t) => [
            t.left() + level * (t.peak() - t.left()),
            t.right() - level * (t.right() - t.peak()),
        ],
        Shape::Trapezoidal(z) => {
            let (a, b, c, d) = z.corners();
            [a + level * (b - a), d - level * (d - c)]
        }
        Shape::Gaussian(g) => {
            let w = g.sigma() * (-2.0 * level.ln()).max(0.0).sqrt();
            [g.mean() - w, g.mean() + w]
        }
    };
    let pad = 1e-3 * (1.0 + lo.abs().max(hi.abs()));
    [lo - pad, hi + pad]
}

/// One colour as the kernel uses it: its shapes and its box at the cut level.
#[derive(Debug, Clone, Copy)]
struct ColorKernel {
    shapes: [Shape; 3],
    /// For triangles and trapezoids, per channel `(up slope, up offset, down slope, down
    /// offset)`: membership is `min(1, up, down)` inside the box (no division, no branch).
    linear: Option<[[f32; 4]; 3]>,
    lo: [f32; 3],
    hi: [f32; 3],
}

/// The two straight sides of a triangle or trapezoid as `x ↦ slope·x + offset`.
fn linear_sides(shape: &Shape) -> Option<[f32; 4]> {
    let (a, b, c, d) = match shape {
        Shape::Triangular(t) => (t.left(), t.peak(), t.peak(), t.right()),
        Shape::Trapezoidal(z) => z.corners(),
        Shape::Gaussian(_) => return None,
    };
    // A vertical side (a == b) is the constant 1 on the box's side of it.
    let (su, ou) = if b > a {
        (1.0 / (b - a), -a / (b - a))
    } else {
        (0.0, 1.0)
    };
    let (sd, od) = if d > c {
        (-1.0 / (d - c), d / (d - c))
    } else {
        (0.0, 1.0)
    };
    Some([su, ou, sd, od])
}

impl ColorKernel {
    /// `C_p` of one colour at `lab` through its shapes' own membership functions: the path for
    /// Gaussian channels, which have no straight sides.
    fn truth_general(&self, lab: [f32; 3]) -> f32 {
        self.shapes[0]
            .membership(lab[0])
            .min(self.shapes[1].membership(lab[1]))
            .min(self.shapes[2].membership(lab[2]))
    }
}

/// A model prepared for one α: per-colour boxes and sides, the region set and the level. Built
/// per frame on the stack.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared {
    colors: [ColorKernel; MAX_COLORS],
    n: usize,
    /// Every colour has straight sides on every channel (the branch-free classifier applies).
    all_linear: bool,
    /// The region set's sides, as [`linear_sides`] gives them.
    region: [f32; 4],
    alpha: f32,
    lab: LabKernel,
}

impl Prepared {
    pub(crate) fn new(model: &FuzzyColorModel, alpha: f32) -> Self {
        let region = model.region();
        // The smallest C_p with μ_R(C_p) ≥ α on the rising side of the region triangle.
        let level = region.left() + alpha * (region.peak() - region.left());
        let kernel = |c: &crate::FuzzyColor| {
            let shapes = c.channels();
            let mut lo = [0f32; 3];
            let mut hi = [0f32; 3];
            for k in 0..3 {
                [lo[k], hi[k]] = level_interval(&shapes[k], level);
            }
            let linear = match (
                linear_sides(&shapes[0]),
                linear_sides(&shapes[1]),
                linear_sides(&shapes[2]),
            ) {
                (Some(l), Some(a), Some(b)) => Some([l, a, b]),
                _ => None,
            };
            ColorKernel {
                shapes,
                linear,
                lo,
                hi,
            }
        };
        let colors = model.colors();
        let first = kernel(&colors[0]);
        let mut out = [first; MAX_COLORS];
        for (o, c) in out.iter_mut().zip(colors).skip(1) {
            *o = kernel(c);
        }
        let n = colors.len().min(MAX_COLORS);
        let region_sides = linear_sides(&Shape::Triangular(region)).unwrap_or([0.0, 1.0, 0.0, 1.0]);
        Self {
            colors: out,
            n,
            all_linear: out[..n].iter().all(|c| c.linear.is_some()),
            region: region_sides,
            alpha,
            lab: LabKernel::best(),
        }
    }
}

/// `a < b ? a : b` — what `minps` computes; Lab values are never NaN, so `f32::min`'s NaN care
/// (three instructions a lane instead of one) buys nothing here.
#[inline(always)]
fn lesser(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Up to [`BLOCK`] packed pixels (from one row or several), as the classifier sees them; while
/// packing, up to one group more, which [`scan`] carries into the next block.
struct Block {
    /// Packed RGB of the block's pixels (room for one more group: see [`scan`]).
    rgb: [u8; 3 * (BLOCK + GROUP)],
    /// L, a and b of the block's pixels, one plane each.
    planar: [[f32; BLOCK]; 3],
    /// Each pixel's column, relative to the window's first column.
    dx: [f32; BLOCK + GROUP],
    /// Each pixel's row, relative to the window's first row.
    dy: [f32; BLOCK + GROUP],
    /// `μ_R(C_p)` where it reaches α, else 0 (also 0 past the block's pixels, up to the
    /// multiple of [`LANES`] the block code runs to; only the first `n` are read).
    weight: [f32; BLOCK],
    /// Index of the colour with the largest `C_p`.
    winner: [u8; BLOCK],
    /// Best `C_p` so far.
    best: [f32; BLOCK],
}

impl Block {
    #[cfg(test)]
    fn clone_for_test(&self) -> Self {
        Self {
            rgb: self.rgb,
            planar: self.planar,
            dx: self.dx,
            dy: self.dy,
            weight: self.weight,
            winner: self.winner,
            best: self.best,
        }
    }

    fn new() -> Self {
        Self {
            rgb: [0; 3 * (BLOCK + GROUP)],
            planar: [[0.0; BLOCK]; 3],
            dx: [0.0; BLOCK + GROUP],
            dy: [0.0; BLOCK + GROUP],
            weight: [0.0; BLOCK],
            winner: [0; BLOCK],
            best: [0.0; BLOCK],
        }
    }

    /// Converts the `px.len() / 3` pixels of `px` into the planes.
    #[inline(always)]
    fn convert(&mut self, kernel: LabKernel, px: &[u8]) {
        let n = px.len() / 3;
        let [l, a, b] = &mut self.planar;
        // Whole pixels and planes of exactly `n`: the kernel's checks always pass.
        let _ = kernel.srgb_to_lab_planar(px, &mut l[..n], &mut a[..n], &mut b[..n]);
    }

    /// Converts, classifies and adds the first `n` packed pixels (offsets from the window's
    /// corner `(x0, y0)` in a frame `width` pixels wide) to `sums`, marking the cut ones in
    /// `mask` and `grid`.
    ///
    /// Out of line, so the packing loop around it stays small; the block work inside is
    /// compiled for the widest unit present ([`crate::lab::simd::Widest`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn finish(
        &mut self,
        p: &Prepared,
        n: usize,
        x0: u32,
        y0: u32,
        width: usize,
        sums: &mut LaneSums,
        mask: Option<&mut [u8]>,
        grid: Option<&mut Grid>,
    ) {
        if !self.single_linear_avx2(p, n, sums) {
            let packed = self.rgb;
            self.convert(p.lab, &packed[..3 * n]);
            let job = ProcessJob {
                block: self,
                p,
                n,
                sums,
            };
            crate::lab::simd::run_widest(p.lab.instruction_set(), job);
        }
        if mask.is_none() && grid.is_none() {
            return;
        }
        let (mut mask, mut grid) = (mask, grid);
        if let (Some(mk), None) = (mask.as_deref_mut(), grid.as_deref()) {
            // The mask alone (the tracking window): the window was cleared before the scan, so
            // every packed pixel is stored, cut or not, without a branch on its weight.
            let offsets = self.dx[..n].iter().zip(&self.dy[..n]);
            for (&wi, (&dx, &dy)) in self.weight[..n].iter().zip(offsets) {
                let i = (y0 + dy as u32) as usize * width + (x0 + dx as u32) as usize;
                if let Some(v) = mk.get_mut(i) {
                    *v = u8::from(wi > 0.0).wrapping_mul(255);
                }
            }
            return;
        }
        let offsets = self.dx[..n].iter().zip(&self.dy[..n]);
        for (&wi, (&dx, &dy)) in self.weight[..n].iter().zip(offsets) {
            if wi <= 0.0 {
                continue;
            }
            let (x, y) = (x0 + dx as u32, y0 + dy as u32);
            if let Some(mk) = mask.as_deref_mut() {
                if let Some(v) = mk.get_mut(y as usize * width + x as usize) {
                    *v = 255;
                }
            }
            if let Some(g) = grid.as_deref_mut() {
                let gi = (y / GRID_CELL) as usize * g.cols + (x / GRID_CELL) as usize;
                if let Some(c) = g.counts.get_mut(gi) {
                    *c += 1;
                }
            }
        }
    }

    /// The common case — one colour with straight sides, AVX2 the widest Lab path — through
    /// the hand-written kernel that keeps Lab in registers
    /// ([`crate::lab::simd::single_linear_block_avx2`]: the weights of [`Self::process`] bit
    /// for bit, its sums to f32 rounding; tested); `false` when it does not apply.
    fn single_linear_avx2(&mut self, p: &Prepared, n: usize, sums: &mut LaneSums) -> bool {
        let (1, Some(sides), InstructionSet::Avx2) =
            (p.n, p.colors[0].linear, p.lab.instruction_set())
        else {
            return false;
        };
        let kernel = SingleLinear {
            sides,
            region: p.region,
            alpha: p.alpha,
        };
        let (Some(rgb), Some(dx), Some(dy)) = (
            self.rgb.first_chunk::<{ 3 * BLOCK }>(),
            self.dx.first_chunk::<BLOCK>(),
            self.dy.first_chunk::<BLOCK>(),
        ) else {
            return false;
        };
        let [color, ..] = &mut sums.per_color;
        single_linear_block_avx2(
            &kernel,
            rgb,
            n,
            dx,
            dy,
            &mut self.weight,
            BlockSums {
                position: &mut sums.position,
                lo: &mut sums.lo,
                hi: &mut sums.hi,
                color,
            },
        )
    }

    /// Classifies the first `n` pixels (their Lab in the planes) and adds those in the cut to
    /// `sums`. Leaves `weight` set for the first `n`.
    ///
    /// Everything here is `inline(always)` so that it is compiled into [`ProcessJob`]'s `run`
    /// for the widest instruction set (see [`crate::lab::simd::Widest`]).
    #[inline(always)]
    fn process(&mut self, p: &Prepared, n: usize, sums: &mut LaneSums) {
        let len = n.next_multiple_of(LANES).min(BLOCK);
        match (p.n, p.colors[0].linear) {
            (1, Some(sides)) => {
                let best = &mut self.best[..len];
                best.fill(1.0);
                for (ch, [su, ou, sd, od]) in sides.into_iter().enumerate() {
                    for (t, &x) in best.iter_mut().zip(&self.planar[ch][..len]) {
                        *t = lesser(lesser(*t, su * x + ou), sd * x + od);
                    }
                }
                self.weigh(p, n, len);
                if self.position_sums(len, sums) {
                    self.color_sums(len, None, &mut sums.per_color[0]);
                }
            }
            _ => {
                if p.all_linear {
                    self.classify_linear(p, len);
                } else {
                    self.classify_general(p, len);
                }
                self.weigh(p, n, len);
                if self.position_sums(len, sums) {
                    for (k, pc) in sums.per_color[..p.n].iter_mut().enumerate() {
                        self.color_sums(len, Some(k as u8), pc);
                    }
                }
            }
        }
    }

    /// Adds the counts, weights, position moments and bounding box of the first `len` weighed
    /// entries to `sums`, lane by lane; `false` when none of them is in the cut.
    ///
    /// Each quantity is summed in [`LANES`] f32 lanes over the block (in block order) and the
    /// lanes are then added to f64 lanes: no horizontal sum per block. Two passes: the ten
    /// accumulators of one would not fit AVX2's sixteen registers.
    #[inline(always)]
    fn position_sums(&self, len: usize, sums: &mut LaneSums) -> bool {
        let (w, dx, dy) = (&self.weight[..len], &self.dx[..len], &self.dy[..len]);
        let mut acc = [[0f32; LANES]; 6];
        for ((w, dx), dy) in w
            .chunks_exact(LANES)
            .zip(dx.chunks_exact(LANES))
            .zip(dy.chunks_exact(LANES))
        {
            for j in 0..LANES {
                let (wx, wy) = (w[j] * dx[j], w[j] * dy[j]);
                acc[0][j] += if w[j] > 0.0 { 1.0 } else { 0.0 };
                acc[1][j] += w[j];
                acc[2][j] += wx;
                acc[3][j] += wx * dx[j];
                acc[4][j] += wy;
                acc[5][j] += wy * dy[j];
            }
        }
        if acc[0].iter().all(|&c| c == 0.0) {
            return false;
        }
        for (total, a) in sums.position.iter_mut().zip(&acc) {
            add_lanes(total, a);
        }
        let mut lo = [[f32::INFINITY; LANES]; 2];
        let mut hi = [[f32::NEG_INFINITY; LANES]; 2];
        for ((w, dx), dy) in w
            .chunks_exact(LANES)
            .zip(dx.chunks_exact(LANES))
            .zip(dy.chunks_exact(LANES))
        {
            for j in 0..LANES {
                let (x, y) = (dx[j], dy[j]);
                let hit = w[j] > 0.0;
                // `f32::min`, not `lesser`: LLVM turns `lo = if lo < v { lo } else { v }` on an
                // array into masked stores (measured: slow on AMD Zen 1), but keeps `minnum`
                // in registers.
                lo[0][j] = lo[0][j].min(if hit { x } else { f32::INFINITY });
                hi[0][j] = hi[0][j].max(if hit { x } else { f32::NEG_INFINITY });
                lo[1][j] = lo[1][j].min(if hit { y } else { f32::INFINITY });
                hi[1][j] = hi[1][j].max(if hit { y } else { f32::NEG_INFINITY });
            }
        }
        for k in 0..2 {
            for j in 0..LANES {
                sums.lo[k][j] = sums.lo[k][j].min(lo[k][j]);
                sums.hi[k][j] = sums.hi[k][j].max(hi[k][j]);
            }
        }
        true
    }

    /// Adds the pixel count and Σ L, Σ a, Σ b of the first `len` cut entries — of those won by
    /// colour `only`, if given — to one colour's lanes.
    #[inline(always)]
    fn color_sums(&self, len: usize, only: Option<u8>, lanes: &mut [[f64; LANES]; 4]) {
        let mut on = [0f32; BLOCK];
        for ((o, &w), &c) in on[..len]
            .iter_mut()
            .zip(&self.weight[..len])
            .zip(&self.winner[..len])
        {
            let mine = only.is_none_or(|k| c == k);
            *o = if w > 0.0 && mine { 1.0 } else { 0.0 };
        }
        add_lanes(&mut lanes[0], &lane_sums(&on[..len]));
        for ch in 0..3 {
            let mut masked = [0f32; BLOCK];
            for ((o, &f), &v) in masked[..len]
                .iter_mut()
                .zip(&on[..len])
                .zip(&self.planar[ch][..len])
            {
                *o = if f > 0.0 { v } else { 0.0 };
            }
            add_lanes(&mut lanes[ch + 1], &lane_sums(&masked[..len]));
        }
    }

    /// `best` and `winner` over several colours with straight sides, colour by colour so the
    /// inner loops run over pixels.
    #[inline(always)]
    fn classify_linear(&mut self, p: &Prepared, len: usize) {
        let best = &mut self.best[..len];
        let winner = &mut self.winner[..len];
        best.fill(0.0);
        winner.fill(0);
        for (k, c) in p.colors[..p.n].iter().enumerate() {
            let sides = c.linear.unwrap_or([[0.0, 1.0, 0.0, 1.0]; 3]);
            let mut t = [1f32; BLOCK];
            let t = &mut t[..len];
            for (ch, [su, ou, sd, od]) in sides.into_iter().enumerate() {
                for (ti, &x) in t.iter_mut().zip(&self.planar[ch][..len]) {
                    *ti = lesser(lesser(*ti, su * x + ou), sd * x + od);
                }
            }
            for ((bi, wi), &ti) in best.iter_mut().zip(winner.iter_mut()).zip(t.iter()) {
                let better = ti > *bi;
                *bi = if better { ti } else { *bi };
                *wi = if better { k as u8 } else { *wi };
            }
        }
    }

    /// `best` and `winner` through the shapes' own membership functions (Gaussian channels).
    #[inline(always)]
    fn classify_general(&mut self, p: &Prepared, len: usize) {
        for i in 0..len {
            let lab = [self.planar[0][i], self.planar[1][i], self.planar[2][i]];
            let (mut best, mut winner) = (0f32, 0u8);
            for (k, c) in p.colors[..p.n].iter().enumerate() {
                let inside = (0..3).all(|j| lab[j] >= c.lo[j] && lab[j] <= c.hi[j]);
                let cp = if inside { c.truth_general(lab) } else { 0.0 };
                if cp > best {
                    best = cp;
                    winner = k as u8;
                }
            }
            self.best[i] = best;
            self.winner[i] = winner;
        }
    }

    /// `weight` from `best`: `μ_R(C_p)` where it reaches α, else 0, and 0 past `n`.
    #[inline(always)]
    fn weigh(&mut self, p: &Prepared, n: usize, len: usize) {
        let [su, ou, sd, od] = p.region;
        for (wi, &bi) in self.weight[..len].iter_mut().zip(&self.best[..len]) {
            let mu = lesser(lesser(1.0, su * bi + ou), sd * bi + od);
            *wi = if bi > 0.0 && mu >= p.alpha { mu } else { 0.0 };
        }
        self.weight[n..len].fill(0.0);
    }
}

/// [`Block::process`]'s arguments, so that it can be compiled per instruction set.
struct ProcessJob<'a> {
    block: &'a mut Block,
    p: &'a Prepared,
    n: usize,
    sums: &'a mut LaneSums,
}

impl crate::lab::simd::Widest for ProcessJob<'_> {
    type Output = ();

    #[inline(always)]
    fn run(self) {
        self.block.process(self.p, self.n, self.sums);
    }
}

/// The running sums of one [`scan`], kept in [`LANES`] lanes so that a block adds its lanes
/// without a horizontal sum; [`LaneSums::add_to`] totals them at the end of the scan.
///
/// Positions are offsets from the window's corner (exact in f32 below 2²⁴), summed per block in
/// f32 and then in f64, so even a 4K frame's Σw·dy² loses nothing that matters. The plain-Rust
/// block code fills all sixteen lanes in pixel order, the AVX2 one-colour kernel eight: totals
/// agree to f32 rounding across instruction sets, counts and extremes exactly.
struct LaneSums {
    /// Count, Σw, Σw·dx, Σw·dx², Σw·dy, Σw·dy².
    position: [[f64; LANES]; 6],
    /// Least and greatest dx and dy of the cut pixels.
    lo: [[f32; LANES]; 2],
    hi: [[f32; LANES]; 2],
    /// Per colour: pixels won, Σ L, Σ a, Σ b.
    per_color: [[[f64; LANES]; 4]; MAX_COLORS],
}

impl LaneSums {
    fn new() -> Self {
        Self {
            position: [[0.0; LANES]; 6],
            lo: [[f32::INFINITY; LANES]; 2],
            hi: [[f32::NEG_INFINITY; LANES]; 2],
            per_color: [[[0.0; LANES]; 4]; MAX_COLORS],
        }
    }

    /// Adds the totals to `m`, back from offsets to pixel centres (`x = x0 + dx`: pixel centres
    /// at integer coordinates, the workspace's convention).
    fn add_to(&self, m: &mut Moments, x0: u32, y0: u32) {
        let total = |a: &[f64; LANES]| a.iter().sum::<f64>();
        let [count, sw, swx, swxx, swy, swyy] = self.position.each_ref().map(total);
        if count == 0.0 {
            return;
        }
        let cx = f64::from(x0);
        let cy = f64::from(y0);
        m.count += count as u32;
        m.sum_w += sw;
        m.sum_wx += swx + cx * sw;
        m.sum_wxx += swxx + 2.0 * cx * swx + cx * cx * sw;
        m.sum_wy += swy + cy * sw;
        m.sum_wyy += swyy + 2.0 * cy * swy + cy * cy * sw;
        let lo = self.lo.map(|l| l.into_iter().fold(f32::INFINITY, f32::min));
        let hi = self
            .hi
            .map(|h| h.into_iter().fold(f32::NEG_INFINITY, f32::max));
        m.min_x = m.min_x.min(x0 + lo[0] as u32);
        m.max_x = m.max_x.max(x0 + hi[0] as u32);
        m.min_y = m.min_y.min(y0 + lo[1] as u32);
        m.max_y = m.max_y.max(y0 + hi[1] as u32);
        for (pc, lanes) in m.per_color.iter_mut().zip(&self.per_color) {
            for (v, l) in pc.iter_mut().zip(lanes) {
                *v += total(l);
            }
        }
    }
}

/// `a` (a multiple of [`LANES`] long) summed into [`LANES`] f32 lanes, in order.
#[inline(always)]
fn lane_sums(a: &[f32]) -> [f32; LANES] {
    let mut lanes = [0f32; LANES];
    for c in a.chunks_exact(LANES) {
        for j in 0..LANES {
            lanes[j] += c[j];
        }
    }
    lanes
}

/// `total[j] += a[j]` in f64.
#[inline(always)]
fn add_lanes(total: &mut [f64; LANES], a: &[f32; LANES]) {
    for j in 0..LANES {
        total[j] += f64::from(a[j]);
    }
}

/// The per-RGB-cell "may pass" flags (see the module docs), with the boxes they were built for.
///
/// The flags are kept for the fine 32³ cells (8 levels a channel), one byte each: far fewer
/// pixels pass than with 16³ cells. A byte per cell (32 KB), not a bit (4 KB): a lookup is then
/// one load and no shifts, and measured 17 % faster on a whole frame, although the table no
/// longer fits L1 beside the frame on every CPU. They are built hierarchically — a cell lies
/// inside its parent one level up (8³ → 16³ → 32³), so only the children of a parent that
/// touches a box are tested.
#[derive(Debug)]
pub(crate) struct CellFilter {
    flags: Box<[u8; FINE_CELLS]>,
    /// The RGB box around every flagged cell, `None` when no cell is flagged.
    rgb_box: Option<([u8; 3], [u8; 3])>,
    /// The flagged cells, so that a rebuild clears only those (room for all, reserved once).
    flagged: Vec<u16>,
    built: [([f32; 3], [f32; 3]); MAX_COLORS],
    n: usize,
}

/// By hand, not derived: a derived clone of `flagged` would not keep its reserved room, and the
/// clone's first rebuild would allocate.
impl Clone for CellFilter {
    fn clone(&self) -> Self {
        let mut flagged = Vec::with_capacity(FINE_CELLS);
        flagged.extend_from_slice(&self.flagged);
        Self {
            flags: self.flags.clone(),
            rgb_box: self.rgb_box,
            flagged,
            built: self.built,
            n: self.n,
        }
    }
}

/// The fine cell of a pixel: `(r >> 3) << 10 | (g >> 3) << 5 | b >> 3`, as
/// [`crate::lab::simd::rgb_box_groups`] computes it sixteen at a time.
#[cfg(test)]
fn fine_cell(r: u8, g: u8, b: u8) -> usize {
    (usize::from(r >> 3) << 10) | (usize::from(g >> 3) << 5) | usize::from(b >> 3)
}

/// Bit `child` set when child `child`'s bounds (`kids[k][child]`) touch one of `boxes`.
#[inline(always)]
fn touching_children(kids: &[[f32; 8]; 6], boxes: &[([f32; 3], [f32; 3])]) -> u8 {
    let bounds = [0, 1, 2, 3, 4, 5].map(|k| &kids[k]);
    boxes
        .iter()
        .fold(0, |acc, (lo, hi)| acc | touching_eight(bounds, lo, hi))
}

impl CellFilter {
    pub(crate) fn new(p: &Prepared) -> Self {
        let mut f = Self {
            flags: Box::new([0; FINE_CELLS]),
            rgb_box: None,
            flagged: Vec::with_capacity(FINE_CELLS),
            built: [([0.0; 3], [0.0; 3]); MAX_COLORS],
            n: 0,
        };
        f.rebuild(p);
        f
    }

    /// Rebuilds the flags if some box of `p` is no longer inside the boxes they were built for.
    /// Allocation-free.
    pub(crate) fn refresh(&mut self, p: &Prepared) {
        let inside = self.n == p.n
            && p.colors[..p.n]
                .iter()
                .zip(&self.built[..p.n])
                .all(|(c, (lo, hi))| (0..3).all(|k| c.lo[k] >= lo[k] && c.hi[k] <= hi[k]));
        if !inside {
            self.rebuild(p);
        }
    }

    /// Flags the fine cells whose bounds touch a box of `p` widened by [`CELL_MARGIN`], down a
    /// hierarchy of 8³, 16³ and 32³ cells: every top cell against every box, bound by bound over
    /// all cells at once, then the eight children of each cell that touches one, twice.
    /// Allocation-free. (Starting at the 8³ level with SSE tests measured close to half the cost
    /// of starting at 16³ with scalar ones, on the ball model.)
    fn rebuild(&mut self, p: &Prepared) {
        self.n = p.n;
        for (b, c) in self.built.iter_mut().zip(&p.colors[..p.n]) {
            *b = (c.lo.map(|v| v - CELL_MARGIN), c.hi.map(|v| v + CELL_MARGIN));
        }
        let t = tables();
        let boxes = &self.built[..self.n];
        // One bit per top cell, 64 to a word, so the touching ones are found with a count of
        // trailing zeros instead of a branch per cell.
        let mut touching = [0u64; TOP_CELLS / 64];
        for (lo, hi) in boxes {
            for (w, word) in touching.iter_mut().enumerate() {
                for e in 0..8 {
                    let bounds = [0, 1, 2, 3, 4, 5].map(|k| &t.top[k][8 * w + e]);
                    *word |= u64::from(touching_eight(bounds, lo, hi)) << (8 * e);
                }
            }
        }
        for &cell in &self.flagged {
            self.flags[usize::from(cell)] = 0;
        }
        self.flagged.clear();
        let (mut lo, mut hi) = ([31usize; 3], [0usize; 3]);
        for (w, &word) in touching.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let top = 64 * w + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let mut middle = touching_children(&t.top_children[top], boxes);
                while middle != 0 {
                    let coarse = child_of(top, middle.trailing_zeros() as usize, 8);
                    middle &= middle - 1;
                    let mut hits = touching_children(&t.children[coarse], boxes);
                    while hits != 0 {
                        let fine = child_of(coarse, hits.trailing_zeros() as usize, 16);
                        hits &= hits - 1;
                        self.flags[fine] = 1;
                        self.flagged.push(fine as u16);
                        let cell = [fine >> 10, (fine >> 5) & 31, fine & 31];
                        for k in 0..3 {
                            lo[k] = lo[k].min(cell[k]);
                            hi[k] = hi[k].max(cell[k]);
                        }
                    }
                }
            }
        }
        // Cell i of a channel holds levels 8i..=8i+7.
        self.rgb_box = (0..3)
            .all(|k| lo[k] <= hi[k])
            .then(|| (lo.map(|v| (8 * v) as u8), hi.map(|v| (8 * v + 7) as u8)));
    }

    /// 1 if fine cell `cell` (`(r >> 3) << 10 | (g >> 3) << 5 | b >> 3`) may touch a box, else 0.
    #[inline(always)]
    fn flag(&self, cell: u16) -> u16 {
        u16::from(self.flags[usize::from(cell) & (FINE_CELLS - 1)])
    }

    /// Fraction of fine RGB cells flagged (for diagnostics).
    #[cfg(test)]
    pub(crate) fn flagged_fraction(&self) -> f32 {
        self.flags.iter().map(|&w| u32::from(w)).sum::<u32>() as f32 / FINE_CELLS as f32
    }
}

/// Plain sums over the pixels of an α-cut: enough for the blob and for adaptation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moments {
    pub(crate) count: u32,
    sum_w: f64,
    sum_wx: f64,
    sum_wy: f64,
    sum_wxx: f64,
    sum_wyy: f64,
    min_x: u32,
    min_y: u32,
    max_x: u32,
    max_y: u32,
    /// Per colour: pixels won, then Σ L, Σ a, Σ b of those pixels.
    pub(crate) per_color: [[f64; 4]; MAX_COLORS],
}

impl Default for Moments {
    fn default() -> Self {
        Self {
            count: 0,
            sum_w: 0.0,
            sum_wx: 0.0,
            sum_wy: 0.0,
            sum_wxx: 0.0,
            sum_wyy: 0.0,
            min_x: u32::MAX,
            min_y: u32::MAX,
            max_x: 0,
            max_y: 0,
            per_color: [[0.0; 4]; MAX_COLORS],
        }
    }
}

impl Moments {
    /// The blob of these sums, `None` when empty.
    pub(crate) fn blob(&self) -> Option<Blob> {
        if self.count == 0 || self.sum_w <= 0.0 {
            return None;
        }
        let cx = self.sum_wx / self.sum_w;
        let cy = self.sum_wy / self.sum_w;
        let vx = (self.sum_wxx / self.sum_w - cx * cx).max(0.0);
        let vy = (self.sum_wyy / self.sum_w - cy * cy).max(0.0);
        let mut lab = [0f64; 3];
        for pc in &self.per_color {
            for k in 0..3 {
                lab[k] += pc[k + 1];
            }
        }
        let n = f64::from(self.count);
        Some(Blob {
            pixels: self.count as usize,
            center_x: cx as f32,
            center_y: cy as f32,
            sigma_x: vx.sqrt() as f32,
            sigma_y: vy.sqrt() as f32,
            bbox: Rect::new(
                self.min_x,
                self.min_y,
                self.max_x - self.min_x + 1,
                self.max_y - self.min_y + 1,
            ),
            confidence: (self.sum_w / n) as f32,
            mean_lab: lab.map(|v| (v / n) as f32),
        })
    }
}

/// A coarse grid of α-cut pixel counts, [`GRID_CELL`] pixels a side.
#[derive(Debug, Clone, Default)]
pub(crate) struct Grid {
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    pub(crate) counts: Vec<u32>,
}

impl Grid {
    pub(crate) fn for_frame(width: u32, height: u32) -> Self {
        let cols = width.div_ceil(GRID_CELL) as usize;
        let rows = height.div_ceil(GRID_CELL) as usize;
        Self {
            cols,
            rows,
            counts: vec![0; cols * rows],
        }
    }

    /// Centre (in pixels, pixel centres at integers) of the `k × k` block of cells with the most
    /// counts, if any count.
    pub(crate) fn densest(&self, k: usize) -> Option<(f32, f32)> {
        let k = k.clamp(1, self.cols.min(self.rows).max(1));
        let mut best = (0u64, 0usize, 0usize);
        for r in 0..=self.rows.saturating_sub(k) {
            for c in 0..=self.cols.saturating_sub(k) {
                let mut s = 0u64;
                for rr in r..(r + k).min(self.rows) {
                    for cc in c..(c + k).min(self.cols) {
                        s += u64::from(self.counts[rr * self.cols + cc]);
                    }
                }
                if s > best.0 {
                    best = (s, r, c);
                }
            }
        }
        (best.0 > 0).then(|| {
            let g = GRID_CELL as f32;
            (
                (best.2 as f32 + k as f32 / 2.0) * g - 0.5,
                (best.1 as f32 + k as f32 / 2.0) * g - 0.5,
            )
        })
    }

    /// Clears the counts of the `k × k` block [`Self::densest`] reported at `centre`, so the
    /// next call reports the next densest block elsewhere.
    pub(crate) fn clear_block(&mut self, centre: (f32, f32), k: usize) {
        let k = k.clamp(1, self.cols.min(self.rows).max(1));
        let g = GRID_CELL as f32;
        let first = |v: f32, n: usize| {
            let i = ((v + 0.5) / g - k as f32 / 2.0).round();
            if i.is_finite() {
                (i.max(0.0) as usize).min(n)
            } else {
                n
            }
        };
        let (c0, r0) = (first(centre.0, self.cols), first(centre.1, self.rows));
        for r in r0..(r0 + k).min(self.rows) {
            let row = r * self.cols;
            if let Some(cells) = self.counts.get_mut(row + c0..row + (c0 + k).min(self.cols)) {
                cells.fill(0);
            }
        }
    }
}

/// One pass over `window` of the interleaved RGB frame `rgb` (`width` pixels a row): adds every
/// pixel with `μ_R(C_p) ≥ α` to `moments`, sets it to 255 in `mask` (a full-frame buffer whose
/// window part is cleared first) and counts it in `grid`.
///
/// The caller guarantees `window` lies inside the frame and `rgb` holds the whole frame.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scan(
    rgb: &[u8],
    width: u32,
    window: Rect,
    p: &Prepared,
    cells: &CellFilter,
    moments: &mut Moments,
    mut mask: Option<&mut [u8]>,
    mut grid: Option<&mut Grid>,
) {
    let w = width as usize;
    let (x0, x1) = (window.x as usize, window.right() as usize);
    if let Some(m) = mask.as_deref_mut() {
        for y in window.y as usize..window.bottom() as usize {
            if let Some(row) = m.get_mut(y * w + x0..y * w + x1) {
                row.fill(0);
            }
        }
    }
    let Some((lo, hi)) = cells.rgb_box else {
        return;
    };
    let isa = p.lab.instruction_set();
    let mut masks = [0u16; PIECE / GROUP];
    let mut cell_ids = [0u16; PIECE];
    // The rows the loop's look-ahead does not cover.
    if x1 - x0 < w {
        for y in
            window.y as usize..(window.y as usize + PREFETCH_ROWS).min(window.bottom() as usize)
        {
            if let Some(row) = rgb.get((y * w + x0) * 3..(y * w + x1) * 3) {
                crate::lab::simd::prefetch(row);
            }
        }
    }
    let mut block = Block::new();
    let mut sums = LaneSums::new();
    // Blocks run on across rows, so that a window whose rows each pass a few dozen pixels
    // still fills them: offsets are from the window's corner.
    let (wx, wy) = (window.x, window.y);
    let mut n = 0usize;
    for y in window.y..window.bottom() as u32 {
        let start = (y as usize * w + x0) * 3;
        let Some(row) = rgb.get(start..start + (x1 - x0) * 3) else {
            break;
        };
        // A window narrower than the frame reads short runs a row apart, which the hardware
        // prefetcher does not follow in time; whole rows it streams well without hints
        // (measured: the hints cost 7 % on a full frame and save 7 % on a tracking window).
        let ahead = start + PREFETCH_ROWS * w * 3;
        if x1 - x0 < w {
            if let Some(next) = rgb.get(ahead..ahead + (x1 - x0) * 3) {
                crate::lab::simd::prefetch(next);
            }
        }
        // Pack the pixels whose RGB cell may reach the cut, a group of 16 at a time: the RGB
        // box test rejects most of a frame's groups outright; in the others every pixel's
        // cell flag is looked up without a branch, and only the passing pixels are visited.
        // (Measured: a branch per pixel mispredicts on the scattered pixels of a textured
        // background near the target's colour; a branch-free append of every pixel is slower
        // still on AMD Zen 1.)
        for (piece_index, piece) in row.chunks(3 * PIECE).enumerate() {
            let groups = (piece.len() / 3).div_ceil(GROUP);
            rgb_box_groups(
                isa,
                piece,
                lo,
                hi,
                &mut masks[..groups],
                &mut cell_ids[..GROUP * groups],
            );
            for (g, (&inside, ids)) in masks[..groups]
                .iter()
                .zip(cell_ids.chunks_exact(GROUP))
                .enumerate()
            {
                if inside == 0 {
                    continue;
                }
                let mut pass = 0u16;
                for (k, &id) in ids.iter().enumerate() {
                    pass |= cells.flag(id) << k;
                }
                pass &= inside;
                if pass == 0 {
                    continue;
                }
                let first = piece_index * PIECE + g * GROUP;
                let dy = (y - wy) as f32;
                let px = &piece[3 * g * GROUP..];
                if pass == u16::MAX {
                    block.rgb[3 * n..3 * n + 3 * GROUP].copy_from_slice(&px[..3 * GROUP]);
                    for k in 0..GROUP {
                        block.dx[n + k] = (first + k) as f32;
                        block.dy[n + k] = dy;
                    }
                    n += GROUP;
                } else {
                    while pass != 0 {
                        let k = pass.trailing_zeros() as usize;
                        pass &= pass - 1;
                        block.rgb[3 * n..3 * n + 3].copy_from_slice(&px[3 * k..3 * k + 3]);
                        block.dx[n] = (first + k) as f32;
                        block.dy[n] = dy;
                        n += 1;
                    }
                }
                if n >= BLOCK {
                    block.finish(
                        p,
                        BLOCK,
                        wx,
                        wy,
                        w,
                        &mut sums,
                        mask.as_deref_mut(),
                        grid.as_deref_mut(),
                    );
                    // The pixels past the block, all of this group, start the next one.
                    n -= BLOCK;
                    block.rgb.copy_within(3 * BLOCK..3 * (BLOCK + n), 0);
                    block.dx.copy_within(BLOCK..BLOCK + n, 0);
                    block.dy.copy_within(BLOCK..BLOCK + n, 0);
                }
            }
        }
    }
    if n > 0 {
        block.finish(p, n, wx, wy, w, &mut sums, mask, grid);
    }
    sums.add_to(moments, wx, wy);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FuzzyColorModel, ModelOptions, Selection};

    #[test]
    fn fused_lab_matches_the_reference() {
        let mut worst = [0f64; 3];
        for r in (0..256).step_by(5) {
            for g in (0..256).step_by(7) {
                for b in (0..256).step_by(3) {
                    let px = [r as u8, g as u8, b as u8];
                    let fast = srgb_pixel_to_lab_fused(px);
                    let exact = srgb_pixel_to_lab_f64(px);
                    for k in 0..3 {
                        worst[k] = worst[k].max((f64::from(fast[k]) - exact[k]).abs());
                    }
                }
            }
        }
        assert!(worst.iter().all(|w| *w < 0.015), "{worst:?}");
    }

    #[test]
    fn group_filter_paths_agree_with_the_definition() {
        use crate::lab::simd::rgb_box_groups_portable;
        use crate::InstructionSet;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut byte = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 32) as u8
        };
        let boxes = [
            ([0, 0, 0], [255, 255, 255]),
            ([40, 0, 10], [199, 95, 255]),
            ([128, 128, 128], [128, 128, 128]),
            ([0, 200, 0], [7, 255, 63]),
        ];
        for pixels in [1usize, 15, 16, 17, 33, 100, 255, 256] {
            let mut row: Vec<u8> = (0..3 * pixels).map(|_| byte()).collect();
            // Some pixels exactly on the boxes' edges.
            row[..3].copy_from_slice(&[40, 95, 10]);
            let groups = pixels.div_ceil(GROUP);
            for (lo, hi) in boxes {
                let mut expected = (vec![0u16; groups], vec![0u16; GROUP * groups]);
                for (i, c) in row.chunks_exact(3).enumerate() {
                    let inside = (0..3).all(|k| c[k] >= lo[k] && c[k] <= hi[k]);
                    expected.0[i / GROUP] |= u16::from(inside) << (i % GROUP);
                    expected.1[i] = fine_cell(c[0], c[1], c[2]) as u16;
                }
                let mut portable = (vec![0u16; groups], vec![0u16; GROUP * groups]);
                rgb_box_groups_portable(&row, lo, hi, &mut portable.0, &mut portable.1);
                let mut best = (vec![0u16; groups], vec![0u16; GROUP * groups]);
                rgb_box_groups(
                    InstructionSet::detect(),
                    &row,
                    lo,
                    hi,
                    &mut best.0,
                    &mut best.1,
                );
                assert_eq!(portable.0, expected.0, "{pixels} px, box {lo:?}..{hi:?}");
                assert_eq!(best.0, expected.0, "{pixels} px, box {lo:?}..{hi:?}");
                for (i, &want) in expected.1[..pixels].iter().enumerate() {
                    if expected.0[i / GROUP] != 0 {
                        assert_eq!(portable.1[i], want, "pixel {i}");
                        assert_eq!(best.1[i], want, "pixel {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_single_colour_kernel_matches_the_block_code() {
        let scene = crate::BallScene::new(crate::BallSceneConfig::default()).unwrap();
        let (frame, t) = scene.render(3);
        let roi = t.roi(frame.width(), frame.height());
        let model =
            FuzzyColorModel::fit(&frame, Selection::Roi(roi), &ModelOptions::default()).unwrap();
        let p = Prepared::new(&model, 0.3);
        if p.lab.instruction_set() != InstructionSet::Avx2 {
            println!("no AVX2 as the widest path here: the kernel does not run");
            return;
        }
        // Pixels from around the ball (some cut, some not), offsets like a window's.
        let pixels: Vec<[u8; 3]> = (0..2000)
            .map(|i| {
                let (x, y) = (
                    roi.x + (i * 7) % (roi.width + 20),
                    roi.y + (i * 3) % roi.height,
                );
                frame.get_pixel(x.min(639), y.min(479)).0
            })
            .collect();
        let mut cut = 0;
        for (round, n) in [64, 1, 15, 16, 17, 33, 40, 63, 64, 64]
            .into_iter()
            .enumerate()
        {
            let mut fast = Block::new();
            for j in 0..BLOCK + GROUP {
                let px = pixels[(round * 97 + j * 13) % pixels.len()];
                fast.rgb[3 * j..3 * j + 3].copy_from_slice(&px);
                fast.dx[j] = ((j * 5 + round) % 120) as f32;
                // Rows never decrease along a block, as the scan packs them.
                fast.dy[j] = (j / 3 + round * 11) as f32;
            }
            let mut plain = fast.clone_for_test();
            let (mut a, mut b) = (LaneSums::new(), LaneSums::new());
            assert!(fast.single_linear_avx2(&p, n, &mut a));
            let packed = plain.rgb;
            plain.convert(p.lab, &packed[..3 * n]);
            plain.process(&p, n, &mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fast.weight[..n]), bits(&plain.weight[..n]), "n = {n}");
            // The kernel sums in eight lanes, the block code in sixteen: the totals agree to
            // f32 rounding, the extremes exactly.
            let close = |x: &[[f64; LANES]], y: &[[f64; LANES]]| {
                for (a, b) in x.iter().zip(y) {
                    let (a, b) = (a.iter().sum::<f64>(), b.iter().sum::<f64>());
                    assert!(
                        (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                        "n = {n}: {a} vs {b}"
                    );
                }
            };
            close(&a.position, &b.position);
            close(&a.per_color[0], &b.per_color[0]);
            let least =
                |v: &[[f32; LANES]; 2]| v.map(|l| l.into_iter().fold(f32::INFINITY, f32::min));
            let most =
                |v: &[[f32; LANES]; 2]| v.map(|l| l.into_iter().fold(f32::NEG_INFINITY, f32::max));
            assert_eq!(least(&a.lo), least(&b.lo));
            assert_eq!(most(&a.hi), most(&b.hi));
            cut += fast.weight[..n].iter().filter(|&&w| w > 0.0).count();
        }
        assert!(cut > 20, "{cut} cut pixels: the test needs some");
    }

    #[test]
    fn cell_bounds_contain_every_pixel_of_the_cell() {
        // All 2^24 colours, through the Lab kernel the cut uses, in slabs of one red value
        // (over rayon's threads): the bounds are derived, not sampled, so a bound that is too
        // tight anywhere would drop pixels from the cut.
        use rayon::prelude::*;
        let t = tables();
        let kernel = LabKernel::best();
        (0..256usize).into_par_iter().for_each(|r| {
            let rgb: Vec<u8> = (0..65536usize)
                .flat_map(|gb| [r as u8, (gb >> 8) as u8, gb as u8])
                .collect();
            let mut lab = vec![0f32; rgb.len()];
            kernel.srgb_to_lab_slice(&rgb, &mut lab).unwrap();
            for (px, lab) in rgb.chunks_exact(3).zip(lab.chunks_exact(3)) {
                let (r, g, b) = (px[0], px[1], px[2]);
                let top =
                    (usize::from(r >> 5) << 6) | (usize::from(g >> 5) << 3) | usize::from(b >> 5);
                let octant = |shift: u8| {
                    (usize::from((r >> shift) & 1) << 2)
                        | (usize::from((g >> shift) & 1) << 1)
                        | usize::from((b >> shift) & 1)
                };
                let (middle, child) = (octant(4), octant(3));
                let coarse = child_of(top, middle, 8);
                assert_eq!(child_of(coarse, child, 16), fine_cell(r, g, b));
                let (kids, mids) = (&t.children[coarse], &t.top_children[top]);
                for k in 0..3 {
                    let v = lab[k];
                    let fine = (kids[k][child], kids[k + 3][child]);
                    let parent = (mids[k][middle], mids[k + 3][middle]);
                    let root = (t.top[k][top / 8][top % 8], t.top[k + 3][top / 8][top % 8]);
                    for (lo, hi) in [fine, parent, root] {
                        assert!(v >= lo && v <= hi, "{r} {g} {b} ch {k}: {v} vs {lo}..{hi}");
                    }
                }
            }
        });
        // A cell lies inside its parent (the hierarchical build).
        for (top, mids) in t.top_children.iter().enumerate() {
            for (middle, k) in (0..8).flat_map(|m| (0..3).map(move |k| (m, k))) {
                let coarse = child_of(top, middle, 8);
                let kids = &t.children[coarse];
                assert!(mids[k][middle] >= t.top[k][top / 8][top % 8]);
                assert!(mids[k + 3][middle] <= t.top[k + 3][top / 8][top % 8]);
                assert!(kids[k].iter().all(|&lo| lo >= mids[k][middle]));
                assert!(kids[k + 3].iter().all(|&hi| hi <= mids[k + 3][middle]));
            }
        }
    }

    #[test]
    fn the_hierarchical_rebuild_flags_every_touching_cell() {
        // Against a flat test of all 32³ fine cells, for a one-colour and a two-colour model,
        // and after the boxes move (the rebuild clears what it set before).
        let scene = crate::BallScene::new(crate::BallSceneConfig::default()).unwrap();
        let (frame, truth) = scene.render(0);
        let roi = Selection::Roi(truth.roi(640, 480));
        let one = FuzzyColorModel::fit(&frame, roi, &ModelOptions::default()).unwrap();
        let two = FuzzyColorModel::new(vec![
            one.colors()[0],
            one.colors()[0].with_centers([60.0, -20.0, 30.0]),
        ])
        .unwrap();
        let t = tables();
        let mut filter = CellFilter::new(&Prepared::new(&two, 0.3));
        for (model, alpha) in [(&one, 0.3), (&two, 0.5), (&one, 0.8)] {
            let p = Prepared::new(model, alpha);
            filter.rebuild(&p);
            let mut expected = 0;
            for fine in 0..FINE_CELLS {
                let (coarse, child) = (
                    ((fine >> 11) << 8) | (((fine >> 6) & 15) << 4) | ((fine >> 1) & 15),
                    (((fine >> 10) & 1) << 2) | (((fine >> 5) & 1) << 1) | (fine & 1),
                );
                assert_eq!(child_of(coarse, child, 16), fine);
                let kids = &t.children[coarse];
                let touches = filter.built[..filter.n].iter().any(|(lo, hi)| {
                    (0..3).all(|k| kids[k + 3][child] >= lo[k] && kids[k][child] <= hi[k])
                });
                assert_eq!(filter.flags[fine] == 1, touches, "cell {fine}");
                expected += usize::from(touches);
            }
            assert!(expected > 0);
            assert_eq!(filter.flagged.len(), expected);
        }
    }

    #[test]
    fn the_box_prefilter_never_changes_the_cut() {
        // Every pixel colour of a sweep: the fused cut equals the exact test on fused Lab.
        // 263 wide: a row is one whole piece of 256 and a partial group of 7.
        let img = image::RgbImage::from_fn(263, 64, |x, y| {
            image::Rgb([x as u8, (y * 4) as u8, ((x + 3 * y) % 256) as u8])
        });
        let sel = Selection::Roi(crate::Rect::new(100, 10, 30, 30));
        let model = FuzzyColorModel::fit(&img, sel, &ModelOptions::default()).unwrap();
        let cut = model.alpha_cut(&img, 0.3).unwrap();
        let mut expected = 0;
        for (x, y, px) in img.enumerate_pixels() {
            let lab = srgb_pixel_to_lab_fused(px.0);
            let inside = model.region_membership(lab) >= 0.3;
            expected += usize::from(inside);
            assert_eq!(cut.mask.get_pixel(x, y).0[0] == 255, inside, "{x},{y}");
        }
        assert!(expected > 100);
        let p = Prepared::new(&model, 0.3);
        assert!(CellFilter::new(&p).flagged_fraction() < 0.2);
    }

    /// Runs [`scan`] over the whole of `img` but a thin border, with a mask and a grid.
    fn cut_with(
        img: &image::RgbImage,
        model: &FuzzyColorModel,
        alpha: f32,
    ) -> (Vec<u8>, Moments, Grid) {
        let (w, h) = img.dimensions();
        let p = Prepared::new(model, alpha);
        let cells = CellFilter::new(&p);
        let mut m = Moments::default();
        let mut mask = vec![7u8; (w * h) as usize];
        let mut grid = Grid::for_frame(w, h);
        let window = crate::Rect::new(3, 2, w - 5, h - 4);
        scan(
            img.as_raw(),
            w,
            window,
            &p,
            &cells,
            &mut m,
            Some(&mut mask),
            Some(&mut grid),
        );
        (mask, m, grid)
    }

    #[test]
    fn block_moments_match_per_pixel_sums() {
        // The lane sums of the blocks against plain f64 sums over every pixel, with
        // the weights computed one pixel at a time through the model's public functions.
        let scene = crate::BallScene::new(crate::BallSceneConfig::default()).unwrap();
        let (frame, t) = scene.render(5);
        let roi = t.roi(frame.width(), frame.height());
        let one = FuzzyColorModel::fit(&frame, Selection::Roi(roi), &ModelOptions::default());
        // And a many-coloured model (the ball's shading and its surround): the per-colour path.
        let wide = crate::Rect::new(roi.x.saturating_sub(20), roi.y.saturating_sub(20), 100, 100);
        let many =
            FuzzyColorModel::fit_multicolor(&frame, Selection::Roi(wide), &ModelOptions::default())
                .unwrap();
        assert!(many.colors().len() > 1);
        for model in [one.unwrap(), many] {
            check_block_moments(&frame, &model);
        }
    }

    fn check_block_moments(frame: &image::RgbImage, model: &FuzzyColorModel) {
        let alpha = 0.3;
        let (mask, m, grid) = cut_with(frame, model, alpha);
        assert_eq!(grid.counts.iter().sum::<u32>(), m.count);
        let (mut n, mut sw, mut sx, mut sy, mut sxx) = (0u32, 0f64, 0f64, 0f64, 0f64);
        let mut syy = 0f64;
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0u32, 0u32));
        for (x, y, px) in frame.enumerate_pixels() {
            let inside_window = x >= 3 && y >= 2 && x < frame.width() - 2 && y < frame.height() - 2;
            if !inside_window {
                assert_eq!(
                    mask[(y * frame.width() + x) as usize],
                    7,
                    "outside the window"
                );
                continue;
            }
            let mu = model.region_membership(srgb_pixel_to_lab_fused(px.0));
            let cut = inside_window && mu >= alpha && mu > 0.0;
            assert_eq!(
                mask[(y * frame.width() + x) as usize] == 255,
                cut,
                "{x},{y}"
            );
            if cut {
                let (fx, fy, w) = (f64::from(x), f64::from(y), f64::from(mu));
                n += 1;
                sw += w;
                sx += w * fx;
                sy += w * fy;
                sxx += w * fx * fx;
                syy += w * fy * fy;
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
        }
        assert!(n > 1000, "{n}");
        assert_eq!(n, m.count);
        let b = m.blob().unwrap();
        let (cx, cy) = (sx / sw, sy / sw);
        assert!(
            (f64::from(b.center_x) - cx).abs() < 1e-3,
            "{} {cx}",
            b.center_x
        );
        assert!(
            (f64::from(b.center_y) - cy).abs() < 1e-3,
            "{} {cy}",
            b.center_y
        );
        let sigma_x = (sxx / sw - cx * cx).sqrt();
        assert!(
            (f64::from(b.sigma_x) - sigma_x).abs() < 1e-3,
            "{} {sigma_x}",
            b.sigma_x
        );
        let sigma_y = (syy / sw - cy * cy).sqrt();
        assert!(
            (f64::from(b.sigma_y) - sigma_y).abs() < 1e-3,
            "{} {sigma_y}",
            b.sigma_y
        );
        let bbox = crate::Rect::new(lo.0, lo.1, hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
        assert_eq!(b.bbox, bbox);
        assert!((f64::from(b.confidence) - sw / f64::from(n)).abs() < 1e-5);
        // Every cut pixel is won by exactly one colour.
        let won: f64 = m.per_color.iter().map(|pc| pc[0]).sum();
        assert_eq!(won as u32, n);
    }
}
