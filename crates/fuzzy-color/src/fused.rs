//! The fused fast path: sRGB → Lab, membership, α-cut and moments in one pass over a window.
//!
//! Three observations make a pass cheap enough for 640×480 in well under a millisecond:
//!
//! 1. **The α-cut of a min is a box.** Every membership shape here is unimodal, so
//!    `min(μ_L, μ_a, μ_b) ≥ λ` holds exactly when each channel lies in its own λ-level interval:
//!    the cut of one colour is a box in Lab, of a model the union of its colours' boxes. The level
//!    λ on `C_p` is where the region set `μ_R` reaches α.
//! 2. **Most pixels can be rejected from their RGB bits.** RGB space is split into 32³ cells of
//!    8 levels per channel; since X, Y and Z grow with each of R, G, B, a cell's Lab values lie
//!    between bounds computed once from its two extreme corners. A per-cell flag (one bit of a
//!    4-KB set) says whether the cell can touch any box; a pixel in an unflagged cell costs one
//!    table load. (On frame 0 of the generated sequence 3.3 k pixels reach the Lab path; with the
//!    16³ cells of 16 levels it was 45 k.) The flags are
//!    built for the boxes widened by 3 Lab units (`CELL_MARGIN`) and rebuilt only when adaptation has moved a
//!    box out of what they were built for.
//! 3. **Lab without `cbrt`.** For the pixels that remain, X/Xn, Y/Yn, Z/Zn are sums of three rows
//!    of per-channel tables, and `f(t)` (the CIE cube root with its linear toe) is read from a
//!    2048-segment piecewise-linear table: within 2·10⁻⁵ of `f`, i.e. about 0.01 in a or b.
//!    The per-channel tables are derived from the public reference conversion
//!    [`crate::lab::srgb_pixel_to_lab_f64`] (a pixel with two channels at 0 *is* the third
//!    channel's contribution), so this path and the reference share one definition of Lab.
//!
//! Only pixels that pass the exact test touch the accumulators, which are plain sums on the
//! stack (`Moments`); nothing here allocates.

use crate::lab::srgb_pixel_to_lab_f64;
use crate::model::{Blob, FuzzyColorModel, MAX_COLORS};
use crate::Rect;
use fuzzy::membership::{Membership, Shape, Triangular};
use std::sync::OnceLock;

/// Lab units by which the cell flags' boxes exceed the boxes they were built for.
pub(crate) const CELL_MARGIN: f32 = 3.0;
/// Segments of the piecewise-linear `f(t)` table over t in [0, 1].
const F_SEGMENTS: usize = 2048;
/// Side, in pixels, of the coarse grid of α-cut counts used to re-acquire a lost target.
pub(crate) const GRID_CELL: u32 = 16;
/// Number of fine RGB cells (8 levels a channel).
const FINE_CELLS: usize = 32 * 32 * 32;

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

/// The tables of the fused conversion, built once per process.
struct Tables {
    /// `xyz[c][v]`: channel `c` at value `v`'s contribution to (X/Xn, Y/Yn, Z/Zn).
    xyz: [[[f32; 3]; 256]; 3],
    /// `f[i] = (f(tᵢ), f(tᵢ₊₁) − f(tᵢ))` at `tᵢ = i / F_SEGMENTS`.
    f: Vec<[f32; 2]>,
    /// Conservative Lab bounds `(lo, hi)` of each RGB cell (see the module docs).
    cells: Vec<([f32; 3], [f32; 3])>,
    /// The same for the 32³ cells of 8 levels a channel (index `(r>>3)<<10 | (g>>3)<<5 | b>>3`).
    fine: Vec<([f32; 3], [f32; 3])>,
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
    // L grows with Y; a = 500 (fX − fY) and b = 200 (fY − fZ) are bounded by
    // pairing each term's extremes. The 0.05 margin covers the f32 tables.
    let m = 0.05;
    let lo = [
        116.0 * flo[1] - 16.0 - m,
        500.0 * (flo[0] - fhi[1]) - m,
        200.0 * (flo[1] - fhi[2]) - m,
    ];
    let hi = [
        116.0 * fhi[1] - 16.0 + m,
        500.0 * (fhi[0] - flo[1]) + m,
        200.0 * (fhi[1] - flo[2]) + m,
    ];
    (lo.map(|v| v as f32), hi.map(|v| v as f32))
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut exact = [[[0f64; 3]; 256]; 3];
        let mut xyz = [[[0f32; 3]; 256]; 3];
        for c in 0..3 {
            for v in 0..256 {
                exact[c][v] = contribution(c, v as u8);
                xyz[c][v] = exact[c][v].map(|t| t as f32);
            }
        }
        let f = (0..F_SEGMENTS)
            .map(|i| {
                let t0 = i as f64 / F_SEGMENTS as f64;
                let t1 = (i + 1) as f64 / F_SEGMENTS as f64;
                [lab_f(t0) as f32, (lab_f(t1) - lab_f(t0)) as f32]
            })
            .collect();
        let cells = (0..4096).map(|i| cell_bounds(&exact, i, 16)).collect();
        let fine = (0..FINE_CELLS).map(|i| cell_bounds(&exact, i, 8)).collect();
        Tables {
            xyz,
            f,
            cells,
            fine,
        }
    })
}

#[inline(always)]
fn f_table(f: &[[f32; 2]], t: f32) -> f32 {
    let s = t * F_SEGMENTS as f32;
    // `as usize` saturates (negative → 0); t ≤ 1 up to rounding, so the clamp only guards the
    // last segment, which then extrapolates linearly.
    let i = (s as usize).min(F_SEGMENTS - 1);
    let [v, d] = f[i];
    v + d * (s - i as f32)
}

#[inline(always)]
fn lab_fast(t: &Tables, r: u8, g: u8, b: u8) -> [f32; 3] {
    let (tr, tg, tb) = (
        &t.xyz[0][r as usize],
        &t.xyz[1][g as usize],
        &t.xyz[2][b as usize],
    );
    let fx = f_table(&t.f, tr[0] + tg[0] + tb[0]);
    let fy = f_table(&t.f, tr[1] + tg[1] + tb[1]);
    let fz = f_table(&t.f, tr[2] + tg[2] + tb[2]);
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The fused conversion of one pixel (what the tracker sees); exposed for tests and benches.
pub fn srgb_pixel_to_lab_fused(rgb: [u8; 3]) -> [f32; 3] {
    lab_fast(tables(), rgb[0], rgb[1], rgb[2])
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
    #[inline(always)]
    fn truth(&self, lab: [f32; 3]) -> f32 {
        match &self.linear {
            Some(s) => {
                let mut m = 1f32;
                for k in 0..3 {
                    let [su, ou, sd, od] = s[k];
                    m = m.min(su * lab[k] + ou).min(sd * lab[k] + od);
                }
                m.max(0.0)
            }
            None => self.shapes[0]
                .membership(lab[0])
                .min(self.shapes[1].membership(lab[1]))
                .min(self.shapes[2].membership(lab[2])),
        }
    }
}

/// A model prepared for one α: per-colour boxes, the region set and the level. Built per frame
/// on the stack.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Prepared {
    colors: [ColorKernel; MAX_COLORS],
    n: usize,
    /// Y/Yn range of the union of the boxes' L ranges: pixels outside need no cube root.
    y_lo: f32,
    y_hi: f32,
    region: Triangular,
    alpha: f32,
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
        let l_lo = out[..n]
            .iter()
            .map(|c| c.lo[0])
            .fold(f32::INFINITY, f32::min);
        let l_hi = out[..n]
            .iter()
            .map(|c| c.hi[0])
            .fold(f32::NEG_INFINITY, f32::max);
        // Y = f⁻¹((L + 16) / 116), padded for the f table's 2·10⁻⁵ and f32 sums.
        let y_of = |l: f32| lab_f_inverse((f64::from(l) + 16.0) / 116.0) as f32;
        Self {
            colors: out,
            n,
            y_lo: y_of(l_lo - 0.05) - 1e-5,
            y_hi: y_of(l_hi + 0.05) + 1e-5,
            region,
            alpha,
        }
    }
}

/// The per-RGB-cell "may pass" flags (see the module docs), with the boxes they were built for.
///
/// The flags are kept for the fine 32³ cells (8 levels a channel) as a 4-KB bit set, which stays
/// in L1 beside the frame being streamed: on frame 0 of the generated sequence they let 3.3 k
/// pixels through to the Lab path where the 16³ cells let 45 k. They are built
/// hierarchically — a fine cell lies inside its 16³ parent, so only the children of a parent
/// that touches a box are tested.
#[derive(Debug, Clone)]
pub(crate) struct CellFilter {
    bits: Box<[u64; FINE_CELLS / 64]>,
    built: [([f32; 3], [f32; 3]); MAX_COLORS],
    n: usize,
}

/// The fine cell of a pixel.
#[inline(always)]
fn fine_cell(r: u8, g: u8, b: u8) -> usize {
    (usize::from(r >> 3) << 10) | (usize::from(g >> 3) << 5) | usize::from(b >> 3)
}

impl CellFilter {
    pub(crate) fn new(p: &Prepared) -> Self {
        let mut f = Self {
            bits: Box::new([0; FINE_CELLS / 64]),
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

    fn rebuild(&mut self, p: &Prepared) {
        self.n = p.n;
        for (b, c) in self.built.iter_mut().zip(&p.colors[..p.n]) {
            *b = (c.lo.map(|v| v - CELL_MARGIN), c.hi.map(|v| v + CELL_MARGIN));
        }
        let built = &self.built[..self.n];
        let touches = |(clo, chi): &([f32; 3], [f32; 3])| {
            built
                .iter()
                .any(|(lo, hi)| (0..3).all(|k| chi[k] >= lo[k] && clo[k] <= hi[k]))
        };
        let t = tables();
        self.bits.fill(0);
        for (coarse, bounds) in t.cells.iter().enumerate() {
            if !touches(bounds) {
                continue;
            }
            let (ri, gi, bi) = (coarse >> 8, (coarse >> 4) & 15, coarse & 15);
            for child in 0..8 {
                let fine = ((2 * ri + (child >> 2)) << 10)
                    | ((2 * gi + ((child >> 1) & 1)) << 5)
                    | (2 * bi + (child & 1));
                if touches(&t.fine[fine]) {
                    self.bits[fine >> 6] |= 1 << (fine & 63);
                }
            }
        }
    }

    /// Whether the pixel's fine cell may touch a box.
    #[inline(always)]
    fn may_pass(&self, r: u8, g: u8, b: u8) -> bool {
        let cell = fine_cell(r, g, b);
        (self.bits[cell >> 6] >> (cell & 63)) & 1 != 0
    }

    /// Fraction of fine RGB cells flagged (for diagnostics).
    #[cfg(test)]
    pub(crate) fn flagged_fraction(&self) -> f32 {
        self.bits.iter().map(|w| w.count_ones()).sum::<u32>() as f32 / FINE_CELLS as f32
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

    /// Centre (in pixels) of the `k × k` block of cells with the most counts, if any count.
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
                (best.2 as f32 + k as f32 / 2.0) * g,
                (best.1 as f32 + k as f32 / 2.0) * g,
            )
        })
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
    let t = tables();
    let w = width as usize;
    let (x0, x1) = (window.x as usize, window.right() as usize);
    if let Some(m) = mask.as_deref_mut() {
        for y in window.y as usize..window.bottom() as usize {
            if let Some(row) = m.get_mut(y * w + x0..y * w + x1) {
                row.fill(0);
            }
        }
    }
    let colors = &p.colors[..p.n];
    // A local copy, written back at the end: through `&mut` every `+=` could be a load and a
    // store on the chain of the next one.
    let mut m = *moments;
    for y in window.y..window.bottom() as u32 {
        let start = (y as usize * w + x0) * 3;
        let Some(row) = rgb.get(start..start + (x1 - x0) * 3) else {
            break;
        };
        for (i, px) in row.chunks_exact(3).enumerate() {
            let (r, g, b) = (px[0], px[1], px[2]);
            if !cells.may_pass(r, g, b) {
                continue;
            }
            let (tr, tg, tb) = (
                &t.xyz[0][r as usize],
                &t.xyz[1][g as usize],
                &t.xyz[2][b as usize],
            );
            let yy = tr[1] + tg[1] + tb[1];
            if yy < p.y_lo || yy > p.y_hi {
                continue;
            }
            let fy = f_table(&t.f, yy);
            let fx = f_table(&t.f, tr[0] + tg[0] + tb[0]);
            let fz = f_table(&t.f, tr[2] + tg[2] + tb[2]);
            let lab = [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)];
            let mut best = 0f32;
            let mut best_k = 0usize;
            for (k, c) in colors.iter().enumerate() {
                if (0..3).all(|j| lab[j] >= c.lo[j] && lab[j] <= c.hi[j]) {
                    let cp = c.truth(lab);
                    if cp > best {
                        best = cp;
                        best_k = k;
                    }
                }
            }
            if best <= 0.0 {
                continue;
            }
            let mu = p.region.membership(best);
            if mu < p.alpha {
                continue;
            }
            let x = x0 as u32 + i as u32;
            let (fx, fy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let wgt = f64::from(mu);
            m.count += 1;
            m.sum_w += wgt;
            m.sum_wx += wgt * fx;
            m.sum_wy += wgt * fy;
            m.sum_wxx += wgt * fx * fx;
            m.sum_wyy += wgt * fy * fy;
            m.min_x = m.min_x.min(x);
            m.max_x = m.max_x.max(x);
            m.min_y = m.min_y.min(y);
            m.max_y = m.max_y.max(y);
            let pc = &mut m.per_color[best_k];
            pc[0] += 1.0;
            pc[1] += f64::from(lab[0]);
            pc[2] += f64::from(lab[1]);
            pc[3] += f64::from(lab[2]);
            if let Some(mk) = mask.as_deref_mut() {
                if let Some(v) = mk.get_mut(y as usize * w + x as usize) {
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
    *moments = m;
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
    fn cell_bounds_contain_every_pixel_of_the_cell() {
        let t = tables();
        for r in (0..256).step_by(3) {
            for g in (0..256).step_by(5) {
                for b in (0..256).step_by(7) {
                    let (r, g, b) = (r as u8, g as u8, b as u8);
                    let cell = (usize::from(r >> 4) << 8)
                        | (usize::from(g >> 4) << 4)
                        | usize::from(b >> 4);
                    let lab = lab_fast(t, r, g, b);
                    let (flo, fhi) = t.fine[fine_cell(r, g, b)];
                    for (lo, hi) in [t.cells[cell], (flo, fhi)] {
                        for k in 0..3 {
                            assert!(
                                lab[k] >= lo[k] && lab[k] <= hi[k],
                                "{r} {g} {b} ch {k}: {lab:?} vs {lo:?}..{hi:?}"
                            );
                        }
                    }
                    // A fine cell lies inside its coarse parent (the hierarchical build).
                    let (clo, chi) = t.cells[cell];
                    assert!((0..3).all(|k| flo[k] >= clo[k] - 1e-4 && fhi[k] <= chi[k] + 1e-4));
                }
            }
        }
    }

    #[test]
    fn the_box_prefilter_never_changes_the_cut() {
        // Every pixel colour of a sweep: the fused cut equals the exact test on fused Lab.
        let img = image::RgbImage::from_fn(256, 64, |x, y| {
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
}
