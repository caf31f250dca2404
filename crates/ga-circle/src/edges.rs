//! Sobel gradients, their threshold, and the edge-point list V of the paper.
//!
//! Our own 3×3 Sobel on `i16` lanes (replicated borders); it is faster than imageproc 0.27's
//! `sobel_gradients` on the same images (see `benches/detect.rs` and BENCHMARKS.md), which the
//! tests keep as the reference.

use crate::Error;
use image::{GrayImage, ImageBuffer, Luma};
use multiversion::multiversion;

/// Horizontal and vertical Sobel derivatives of a grey image.
///
/// Kernels `[-1 0 1; -2 0 2; -1 0 1]` (x, towards larger columns) and its transpose (y, towards
/// larger rows), borders replicated. A step of height `h` grey levels gives a magnitude of `4h`,
/// so magnitudes lie in `[0, 1443]` (`4 · 255 · √2`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gradients {
    width: u32,
    height: u32,
    gx: Vec<i16>,
    gy: Vec<i16>,
    /// Over every other row (0, 2, 4, …): the pixels whose magnitude is below each of
    /// [`LEVELS`], counted while the rows are made (see [`Gradients::magnitude_quantile`]).
    below: [u32; LEVELS.len()],
    /// Per row, the largest `|gx| + |gy|` (≥ the magnitude): rows below a threshold need no
    /// visit.
    row_l1: Vec<i16>,
}

/// The magnitude levels [`Gradients::magnitude_quantile`] counts below.
const LEVELS: [i32; 5] = [32, 64, 128, 256, 512];

/// How many pixels of one row have a magnitude below each of [`LEVELS`] (on exact squared
/// magnitudes, in a loop that vectorises).
fn count_below_levels(gx: &[i16], gy: &[i16]) -> [u32; LEVELS.len()] {
    let sq = LEVELS.map(|l| l * l);
    gx.iter()
        .zip(gy)
        .fold([0u32; 5], |[c0, c1, c2, c3, c4], (&a, &b)| {
            let m = i32::from(a) * i32::from(a) + i32::from(b) * i32::from(b);
            [
                c0 + u32::from(m < sq[0]),
                c1 + u32::from(m < sq[1]),
                c2 + u32::from(m < sq[2]),
                c3 + u32::from(m < sq[3]),
                c4 + u32::from(m < sq[4]),
            ]
        })
}

impl Gradients {
    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The x derivatives, row-major.
    pub fn gx(&self) -> &[i16] {
        &self.gx
    }
    /// The y derivatives, row-major.
    pub fn gy(&self) -> &[i16] {
        &self.gy
    }

    /// Gradient magnitude `√(gx² + gy²)` at column `x`, row `y` (0 outside the image).
    #[inline]
    pub fn magnitude(&self, x: i32, y: i32) -> f32 {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return 0.0;
        }
        let i = y as usize * self.width as usize + x as usize;
        let (gx, gy) = (f32::from(self.gx[i]), f32::from(self.gy[i]));
        (gx * gx + gy * gy).sqrt()
    }

    /// The whole magnitude image.
    pub fn magnitude_image(&self) -> ImageBuffer<Luma<f32>, Vec<f32>> {
        let data = self
            .gx
            .iter()
            .zip(&self.gy)
            .map(|(&gx, &gy)| (f32::from(gx).powi(2) + f32::from(gy).powi(2)).sqrt())
            .collect();
        // The buffer has exactly width · height values, so `from_raw` cannot fail.
        ImageBuffer::from_raw(self.width, self.height, data).unwrap_or_default()
    }

    /// The pixels whose magnitude exceeds `threshold`: the edge map E and the edge list V.
    pub fn threshold(&self, threshold: f32) -> EdgeMap {
        self.threshold_with(threshold, false)
    }

    /// Like [`Gradients::threshold`], keeping only the pixels whose magnitude is also a local
    /// maximum along their gradient direction (Canny's non-maximum suppression, the direction
    /// quantised to 0°, 45°, 90°, 135°; ties go to the pixel on the lower-index side): edges one
    /// pixel thick, on the ridge of the magnitude.
    pub fn threshold_thin(&self, threshold: f32) -> EdgeMap {
        self.threshold_with(threshold, true)
    }

    fn threshold_with(&self, threshold: f32, thin: bool) -> EdgeMap {
        self.threshold_maps(threshold, thin, false).0
    }

    /// [`Gradients::threshold`] and, in the same pass, its [`EdgeMap::ridge`] (equal to
    /// `threshold(t).ridge(self)`: the same points, in the same order).
    pub(crate) fn threshold_and_ridge(&self, threshold: f32) -> (EdgeMap, EdgeMap) {
        let (thick, ridge) = self.threshold_maps(threshold, false, true);
        let ridge = ridge.unwrap_or_else(|| thick.ridge(self));
        (thick, ridge)
    }

    /// The thresholded map (thinned with `thin`) and, with `ridge`, also the ridge points of
    /// that map as a second, thin map.
    fn threshold_maps(
        &self,
        threshold: f32,
        thin: bool,
        ridge: bool,
    ) -> (EdgeMap, Option<EdgeMap>) {
        // Squared magnitudes are exact in i32 (≤ 2 · 1020²); compare them with ⌊t²⌋ so the
        // branch-free first pass vectorises, then collect V from the (few) flagged pixels.
        let t2 = if threshold <= 0.0 {
            -1
        } else {
            (f64::from(threshold) * f64::from(threshold)).min(f64::from(i32::MAX)) as i32
        };
        let w = self.width as usize;
        let mut mask = vec![0u8; self.gx.len()];
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut normals = Vec::new();
        let mut thin_map = ridge.then(|| EdgeMap {
            width: self.width,
            height: self.height,
            mask: vec![0u8; self.gx.len()],
            xs: Vec::new(),
            ys: Vec::new(),
            normals: Vec::new(),
            thin: true,
            threshold,
        });
        // Edge pixels are a small minority. Row by row, in index order: a row whose largest
        // |gx| + |gy| (≥ the magnitude) is at most ⌊√t2⌋ has no squared magnitude above t2 and
        // is skipped; in the others every pixel's squared magnitude is compared with t2 in a
        // branch-free loop on i32 lanes, and only the pixels above it are visited, found eight
        // flags at a time. With `thin`, a visited pixel is kept only on the ridge, which is
        // decided from the magnitudes alone (never from the mask).
        const RUN: usize = 8;
        let l1_limit = integer_sqrt(t2);
        // The scan only picks the pixels (and, with `ridge`, whether each is on the ridge);
        // their bins and normals are computed afterwards, block by block, in loops that
        // vectorise. Pixel (x, y) comes with its index y · w + x (no division per pixel).
        let mut picked: Vec<u32> = Vec::new();
        let mut picked_xy: Vec<(u32, u32)> = Vec::new();
        let mut on_ridge: Vec<bool> = Vec::new();
        let mut visit = |i: usize, x: usize, y: usize| {
            if thin && !self.is_ridge(x, y) {
                return;
            }
            // i < width · height, which `sobel_edges` keeps below 2^32.
            picked.push(i as u32);
            picked_xy.push((x as u32, y as u32));
            if ridge {
                on_ridge.push(self.is_ridge(x, y));
            }
        };
        let mut flags = vec![0u8; w];
        for y in 0..self.height as usize {
            if i32::from(self.row_l1[y]) <= l1_limit {
                continue;
            }
            let start = y * w;
            magnitude_flags(
                &self.gx[start..start + w],
                &self.gy[start..start + w],
                t2,
                &mut flags,
            );
            let mut words = flags.chunks_exact(RUN);
            for (c, chunk) in (&mut words).enumerate() {
                let mut bits = u64::from_le_bytes(chunk.try_into().unwrap_or([0; RUN]));
                while bits != 0 {
                    let k = bits.trailing_zeros() as usize / 8;
                    let x = c * RUN + k;
                    visit(start + x, x, y);
                    bits &= !(0xFFu64 << (8 * k));
                }
            }
            let tail = w - words.remainder().len();
            for (k, &f) in words.remainder().iter().enumerate() {
                if f != 0 {
                    visit(start + tail + k, tail + k, y);
                }
            }
        }
        const BLOCK: usize = 64;
        xs.reserve(picked.len());
        ys.reserve(picked.len());
        normals.reserve(picked.len());
        if let Some(t) = &mut thin_map {
            let n = on_ridge.iter().filter(|&&r| r).count();
            t.xs.reserve(n);
            t.ys.reserve(n);
            t.normals.reserve(n);
        }
        let (mut gxs, mut gys) = ([0f32; BLOCK], [0f32; BLOCK]);
        let mut bins = [0u8; BLOCK];
        let (mut nxs, mut nys) = ([0f32; BLOCK], [0f32; BLOCK]);
        for (b, (block, block_xy)) in picked
            .chunks(BLOCK)
            .zip(picked_xy.chunks(BLOCK))
            .enumerate()
        {
            let m = block.len();
            for ((gx, gy), &i) in gxs.iter_mut().zip(gys.iter_mut()).zip(block) {
                (*gx, *gy) = (
                    f32::from(self.gx[i as usize]),
                    f32::from(self.gy[i as usize]),
                );
            }
            for ((bin, &gx), &gy) in bins.iter_mut().zip(&gxs).zip(&gys).take(m) {
                *bin = sobel_bin_or_miss(gx, gy);
            }
            for (((nx, ny), &gx), &gy) in nxs.iter_mut().zip(nys.iter_mut()).zip(&gxs).zip(&gys) {
                // gx² + gy² ≤ 2 · 1020² is exact in f32, so its correctly rounded square root
                // is `gx.hypot(gy)` (the tests compare the two over every Sobel gradient).
                let norm = (gx * gx + gy * gy).sqrt().max(f32::MIN_POSITIVE);
                (*nx, *ny) = (gx / norm, gy / norm);
            }
            for (k, &i) in block.iter().enumerate() {
                let i = i as usize;
                let bin = match bins[k] {
                    MISS => orientation_bin(gxs[k], gys[k]),
                    bin => bin,
                };
                mask[i] = 1 + bin;
                let (x, y) = (block_xy[k].0 as f32, block_xy[k].1 as f32);
                xs.push(x);
                ys.push(y);
                let normal = (nxs[k], nys[k]);
                normals.push(normal);
                if let Some(t) = &mut thin_map {
                    if on_ridge[b * BLOCK + k] {
                        t.mask[i] = 1 + bin;
                        t.xs.push(x);
                        t.ys.push(y);
                        t.normals.push(normal);
                    }
                }
            }
        }
        let map = EdgeMap {
            width: self.width,
            height: self.height,
            mask,
            xs,
            ys,
            normals,
            thin,
            threshold,
        };
        (map, thin_map)
    }
}

impl Gradients {
    /// Whether pixel (x, y)'s magnitude is a maximum along its gradient direction (quantised to
    /// 0°, 45°, 90°, 135°; ≥ the neighbour behind, > the one ahead, so a plateau keeps one).
    #[inline]
    fn is_ridge(&self, x: usize, y: usize) -> bool {
        let (w, h) = (self.width as usize, self.height as usize);
        let m2 = |i: usize| {
            let (a, b) = (i32::from(self.gx[i]), i32::from(self.gy[i]));
            a * a + b * b
        };
        let i = y * w + x;
        let (gx, gy) = (i32::from(self.gx[i]), i32::from(self.gy[i]));
        // tan 22.5° ≈ 106 / 256.
        let (ax, ay) = (gx.abs() * 256, gy.abs() * 256);
        let (dx, dy): (isize, isize) = if ay <= gx.abs() * 106 {
            (1, 0)
        } else if ax <= gy.abs() * 106 {
            (0, 1)
        } else if (gx > 0) == (gy > 0) {
            (1, 1)
        } else {
            (1, -1)
        };
        let at = |sx: isize, sy: isize| {
            let (nx, ny) = (x as isize + sx, y as isize + sy);
            if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                0
            } else {
                m2(ny as usize * w + nx as usize)
            }
        };
        let m = m2(i);
        m >= at(-dx, -dy) && m > at(dx, dy)
    }
}

/// Number of direction bins over [0, 2π) stored for each edge pixel (the gradient's direction,
/// towards brighter, so the two sides of a line differ by `ORIENTATION_BINS / 2`).
pub const ORIENTATION_BINS: u32 = 128;

/// The bin in `0..ORIENTATION_BINS` of the gradient direction `atan2(gy, gx)` in [0, 2π).
#[inline]
pub fn orientation_bin(gx: f32, gy: f32) -> u8 {
    // atan2 lies in [−π, π], within one turn, so its Euclidean remainder by 2π is itself or
    // itself + 2π (what `rem_euclid` computes, without its `fmod`).
    let a = gy.atan2(gx);
    let a = if a < 0.0 {
        a + std::f32::consts::TAU
    } else {
        a
    };
    let t = a / std::f32::consts::TAU;
    ((t * ORIENTATION_BINS as f32) as u32 % ORIENTATION_BINS) as u8
}

/// [`orientation_bin`] of a Sobel gradient (integer components in [−1020, 1020]), mostly
/// without `atan2`: the angle from the octant and a polynomial for atan on [0, 1]
/// (Abramowitz & Stegun 4.4.49, error ≤ 1e-5 rad), and `atan2` only when that angle lies
/// within [`BIN_MARGIN`] bins of a bin boundary, where the two could round apart. The tests
/// check that it equals [`orientation_bin`] on every gradient of that range.
#[cfg(test)]
fn sobel_bin(x: f32, y: f32) -> u8 {
    match sobel_bin_or_miss(x, y) {
        MISS => orientation_bin(x, y),
        bin => bin,
    }
}

/// What [`sobel_bin_or_miss`] returns when `atan2` must decide the bin.
const MISS: u8 = u8::MAX;

/// [`sobel_bin`]'s polynomial bin, or [`MISS`] where it asks `atan2`: without branches or
/// calls, so a loop of it vectorises.
#[inline(always)]
fn sobel_bin_or_miss(x: f32, y: f32) -> u8 {
    use std::f32::consts::{FRAC_PI_2, PI, TAU};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    // hi = 0 gives NaN here, which fails the margin test below.
    let z = lo / hi;
    let z2 = z * z;
    let t = z
        * (0.999_866
            + z2 * (-0.330_299_5 + z2 * (0.180_141 + z2 * (-0.085_133 + z2 * 0.020_835_1))));
    // The angle of (|x|, |y|) in [0, π/2], then of (x, y) in [0, 2π).
    let q = if ay > ax { FRAC_PI_2 - t } else { t };
    let a = if x < 0.0 { PI - q } else { q };
    let a = if y < 0.0 { TAU - a } else { a };
    let u = a * (ORIENTATION_BINS as f32 / TAU);
    // Truncation is the floor for u ≥ 0 (a slightly negative u, from the polynomial's error
    // near 0, has a fraction below the margin).
    let k = u as i32;
    let frac = u - k as f32;
    if (BIN_MARGIN..=1.0 - BIN_MARGIN).contains(&frac) {
        (k as u32 % ORIENTATION_BINS) as u8
    } else {
        MISS
    }
}

/// How near a bin boundary, in bins, [`sobel_bin`]'s polynomial angle must lie for it to ask
/// `atan2` instead: 0.01 bins is 4.9e-4 rad, fifty times the polynomial's error.
const BIN_MARGIN: f32 = 0.01;

/// `flags[x]` = whether `gx[x]² + gy[x]²` exceeds `t2`, for one row (exact in i32: Sobel
/// values are at most 1020 in size).
#[multiversion(targets("x86_64+avx2"))]
fn magnitude_flags(gx: &[i16], gy: &[i16], t2: i32, flags: &mut [u8]) {
    for ((f, &a), &b) in flags.iter_mut().zip(gx).zip(gy) {
        let (a, b) = (i32::from(a), i32::from(b));
        *f = u8::from(a * a + b * b > t2);
    }
}

/// ⌊√v⌋ for v ≥ 0; −1 for negative v.
fn integer_sqrt(v: i32) -> i32 {
    if v < 0 {
        return -1;
    }
    let mut r = f64::from(v).sqrt() as i32;
    while r > 0 && r * r > v {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|s| s <= v) {
        r += 1;
    }
    r
}

/// A thresholded edge image: the mask E of eq. 19 and the list V of edge points (eq. 16).
///
/// Invariant: V is in row-major order (by row, then column), as the threshold's scan finds the
/// points; thinning and removing keep the order, and no other way makes a map. The
/// refinement relies on it to look only at the rows near a circle.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeMap {
    width: u32,
    height: u32,
    mask: Vec<u8>,
    xs: Vec<f32>,
    ys: Vec<f32>,
    /// The unit gradient of each point of V.
    normals: Vec<(f32, f32)>,
    thin: bool,
    threshold: f32,
}

impl EdgeMap {
    /// The Sobel-magnitude threshold it was made with.
    pub fn threshold(&self) -> f32 {
        self.threshold
    }

    /// The map's points that lie on the ridge of `gradients` (the gradients it was thresholded
    /// from): [`Gradients::threshold_thin`] of the same threshold, restricted to what is left
    /// of this map, in O(|V|).
    pub fn ridge(&self, gradients: &Gradients) -> EdgeMap {
        let mut out = self.clone();
        out.thin = true;
        if gradients.width != self.width || gradients.height != self.height {
            return out;
        }
        out.remove(|x, y| !gradients.is_ridge(x as usize, y as usize));
        out
    }

    /// Keep only the points that are also edge points of `other` (same size).
    pub fn keep_where(&mut self, other: &EdgeMap) {
        if other.width != self.width || other.height != self.height {
            return;
        }
        let w = self.width as usize;
        let mask = &other.mask;
        self.remove(|x, y| mask[y as usize * w + x as usize] == 0);
    }

    /// Whether the map was thinned ([`Gradients::threshold_thin`]).
    pub fn is_thin(&self) -> bool {
        self.thin
    }
    /// Number of edge points |V|.
    pub fn len(&self) -> usize {
        self.xs.len()
    }
    /// Whether there are no edge points.
    pub fn is_empty(&self) -> bool {
        self.xs.is_empty()
    }
    /// Image width.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Edge point `i` of V as (column, row).
    pub fn point(&self, i: usize) -> (f32, f32) {
        (self.xs[i], self.ys[i])
    }
    /// The unit gradient (towards brighter) of edge point `i` of V.
    pub fn normal(&self, i: usize) -> (f32, f32) {
        self.normals[i]
    }
    /// Columns of V.
    pub fn xs(&self) -> &[f32] {
        &self.xs
    }
    /// Rows of V.
    pub fn ys(&self) -> &[f32] {
        &self.ys
    }

    /// E(x, y): whether the pixel nearest to (x, y) is an edge pixel (false outside the image).
    #[inline]
    pub fn is_edge(&self, x: f32, y: f32) -> bool {
        self.mask_at(x, y) != 0
    }

    /// The mask bytes, row-major: 0 off the edges, else 1 + the pixel's orientation bin.
    #[inline]
    pub(crate) fn mask_bytes(&self) -> &[u8] {
        &self.mask
    }

    /// The row-major index of the pixel nearest to (x, y), if it is an edge pixel.
    #[inline]
    pub(crate) fn pixel_index(&self, x: f32, y: f32) -> Option<usize> {
        let (fx, fy) = (x + 0.5, y + 0.5);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (xi, yi) = (fx as u32, fy as u32);
        if xi >= self.width || yi >= self.height {
            return None;
        }
        let i = yi as usize * self.width as usize + xi as usize;
        (self.mask[i] != 0).then_some(i)
    }

    /// The mask byte of the pixel nearest to (x, y): 0, or 1 + orientation bin; 0 outside.
    #[inline]
    fn mask_at(&self, x: f32, y: f32) -> u8 {
        let (fx, fy) = (x + 0.5, y + 0.5);
        // Truncation is the floor for non-negative values (and `floorf` is a libm call on
        // baseline x86-64); NaN fails the comparison, huge values saturate and fail the bound.
        if !(fx >= 0.0 && fy >= 0.0) {
            return 0;
        }
        let (xi, yi) = (fx as u32, fy as u32);
        if xi >= self.width || yi >= self.height {
            return 0;
        }
        self.mask[yi as usize * self.width as usize + xi as usize]
    }

    /// Like [`EdgeMap::is_edge`], but the edge pixel's gradient direction must also lie within
    /// `tolerance` bins of `bin` (modulo 2π): the sample sits on an edge running the same way,
    /// with brighter on the same side.
    #[inline]
    pub fn is_edge_oriented(&self, x: f32, y: f32, bin: u8, tolerance: u8) -> bool {
        self.direction_offset(x, y, bin)
            .is_some_and(|d| d.min(ORIENTATION_BINS as u8 - d) <= tolerance)
    }

    /// For an edge pixel nearest to (x, y): its direction bin minus `bin`, modulo
    /// [`ORIENTATION_BINS`]; `None` off the edges.
    #[inline]
    pub fn direction_offset(&self, x: f32, y: f32, bin: u8) -> Option<u8> {
        let m = self.mask_at(x, y);
        (m != 0).then(|| (m - 1).wrapping_sub(bin) % ORIENTATION_BINS as u8)
    }

    /// Remove from E and V every edge point for which `explained(x, y)` is true.
    pub fn remove(&mut self, mut explained: impl FnMut(f32, f32) -> bool) {
        let w = self.width as usize;
        let mut k = 0;
        for i in 0..self.xs.len() {
            let (x, y) = (self.xs[i], self.ys[i]);
            if explained(x, y) {
                self.mask[y as usize * w + x as usize] = 0;
            } else {
                self.xs[k] = x;
                self.ys[k] = y;
                self.normals[k] = self.normals[i];
                k += 1;
            }
        }
        self.xs.truncate(k);
        self.ys.truncate(k);
        self.normals.truncate(k);
    }

    /// The mask as a 0/255 image.
    pub fn to_image(&self) -> GrayImage {
        let data = self
            .mask
            .iter()
            .map(|&m| if m != 0 { 255 } else { 0 })
            .collect();
        GrayImage::from_raw(self.width, self.height, data).unwrap_or_default()
    }
}

/// The Sobel gradients of `image` (the paper's "classical Sobel edge detector").
///
/// # Errors
/// [`Error::EmptyImage`] for a zero-sized image.
///
/// ```
/// use ga_circle::{sobel_edges, image::GrayImage};
/// // A vertical step of 100 grey levels: magnitude 4 · 100 on both sides of it.
/// let img = GrayImage::from_fn(8, 4, |x, _| image::Luma([if x < 4 { 0 } else { 100 }]));
/// let g = sobel_edges(&img)?;
/// assert_eq!(g.magnitude(3, 1), 400.0);
/// assert_eq!(g.magnitude(4, 1), 400.0);
/// assert_eq!(g.magnitude(1, 1), 0.0);
/// # Ok::<(), ga_circle::Error>(())
/// ```
// The i16 lanes are twice as many with AVX2; integer arithmetic, so both copies agree.
#[multiversion(targets("x86_64+avx2"))]
pub fn sobel_edges(image: &GrayImage) -> Result<Gradients, Error> {
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(Error::EmptyImage {
            width: w,
            height: h,
        });
    }
    let (w, h) = (w as usize, h as usize);
    let src = image.as_raw();
    let mut gx = vec![0i16; w * h];
    let mut gy = vec![0i16; w * h];
    let mut below = [0u32; LEVELS.len()];
    let mut row_l1 = vec![0i16; h];
    for y in 0..h {
        // Rows y − 1, y, y + 1, replicated at the top and bottom.
        let row = |r: usize| &src[r * w..(r + 1) * w];
        let (r0, r1, r2) = (row(y.saturating_sub(1)), row(y), row((y + 1).min(h - 1)));
        let ox = &mut gx[y * w..(y + 1) * w];
        let oy = &mut gy[y * w..(y + 1) * w];
        let v = |r: &[u8], x: usize| i16::from(r[x]);
        // |values| ≤ 4 · 255 = 1020: no i16 overflow. Columns x − 1, x, x + 1 as (a, b, c).
        let at = |a: usize, b: usize, c: usize| {
            (
                (v(r0, c) - v(r0, a)) + 2 * (v(r1, c) - v(r1, a)) + (v(r2, c) - v(r2, a)),
                (v(r2, a) + 2 * v(r2, b) + v(r2, c)) - (v(r0, a) + 2 * v(r0, b) + v(r0, c)),
            )
        };
        // The interior without bounds logic (the loop vectorises), then the two border
        // columns with the replicated neighbour.
        if w >= 3 {
            let (i0, i1, i2) = (&r0[..w], &r1[..w], &r2[..w]);
            for (x, (o, p)) in ox[1..w - 1].iter_mut().zip(&mut oy[1..w - 1]).enumerate() {
                let t = |r: &[u8], k: usize| i16::from(r[x + k]);
                *o = (t(i0, 2) - t(i0, 0)) + 2 * (t(i1, 2) - t(i1, 0)) + (t(i2, 2) - t(i2, 0));
                *p = (t(i2, 0) + 2 * t(i2, 1) + t(i2, 2)) - (t(i0, 0) + 2 * t(i0, 1) + t(i0, 2));
            }
        }
        (ox[0], oy[0]) = at(0, 0, 1.min(w - 1));
        (ox[w - 1], oy[w - 1]) = at(w.saturating_sub(2), w - 1, w - 1);
        if y % 2 == 0 {
            for (t, p) in below.iter_mut().zip(count_below_levels(ox, oy)) {
                *t += p;
            }
        }
        // |gx| + |gy| ≤ 2040 fits i16.
        row_l1[y] = ox
            .iter()
            .zip(&*oy)
            .fold(0i16, |t, (&a, &b)| t.max(a.abs() + b.abs()));
    }
    Ok(Gradients {
        width: w as u32,
        height: h as u32,
        gx,
        gy,
        below,
        row_l1,
    })
}

/// A 5-tap binomial blur (`[1 4 6 4 1] / 16` along rows then columns, σ ≈ 1 px, borders
/// replicated), the optional noise suppression before Sobel.
pub fn binomial_blur(image: &GrayImage) -> GrayImage {
    let (w, h) = (image.width() as usize, image.height() as usize);
    if w == 0 || h == 0 {
        return image.clone();
    }
    let src = image.as_raw();
    let clampy = |y: isize| y.clamp(0, h as isize - 1) as usize;
    // Rows: u16 sums of weight 16, over a copy of the row padded by two replicated pixels on
    // each side, so the taps need no bounds logic and the loop vectorises.
    let mut tmp = vec![0u16; w * h];
    let mut padded = vec![0u16; w + 4];
    for y in 0..h {
        let row = &src[y * w..(y + 1) * w];
        for (p, &v) in padded[2..w + 2].iter_mut().zip(row) {
            *p = u16::from(v);
        }
        let (first, last) = (u16::from(row[0]), u16::from(row[w - 1]));
        padded[0] = first;
        padded[1] = first;
        padded[w + 2] = last;
        padded[w + 3] = last;
        let out = &mut tmp[y * w..(y + 1) * w];
        for (x, o) in out.iter_mut().enumerate() {
            let p = &padded[x..x + 5];
            *o = p[0] + 4 * p[1] + 6 * p[2] + 4 * p[3] + p[4];
        }
    }
    // Columns: weight 256 in u32, rounded.
    let mut out = vec![0u8; w * h];
    for y in 0..h {
        let yi = y as isize;
        let rows = [-2isize, -1, 0, 1, 2].map(|d| &tmp[clampy(yi + d) * w..][..w]);
        for (x, o) in out[y * w..(y + 1) * w].iter_mut().enumerate() {
            let s = u32::from(rows[0][x])
                + 4 * u32::from(rows[1][x])
                + 6 * u32::from(rows[2][x])
                + 4 * u32::from(rows[3][x])
                + u32::from(rows[4][x]);
            *o = ((s + 128) >> 8) as u8;
        }
    }
    GrayImage::from_raw(w as u32, h as u32, out).unwrap_or_default()
}

/// A robust estimate of the image's additive noise σ, grey levels.
///
/// Immerkær's operator (the 3 × 3 kernel `[1 −2 1]ᵀ ⊗ [1 −2 1]`, which is zero on constant,
/// linear and ramp-like regions) applied to every other row; for Gaussian noise of σ its output
/// is `N(0, 36σ²)`. Edges and texture answer it too, so instead of Immerkær's mean we take the
/// median of the absolute outputs (edges are a minority of pixels) over `0.6745 · 6`. Fine
/// texture counts as noise, which is what the caller wants it for: deciding how much to smooth.
/// Images smaller than 3 × 3 give 0.
pub fn estimate_noise(image: &GrayImage) -> f32 {
    let (w, h) = (image.width() as usize, image.height() as usize);
    if w < 3 || h < 3 {
        return 0.0;
    }
    let src = image.as_raw();
    // |output| ≤ 16 · 255. Four histograms, one per column mod 4, so runs of equal values (a
    // flat image answers 0 everywhere) do not serialise on one counter; summed before the walk.
    let bins = 16 * 255 + 1;
    let mut histograms = vec![0u32; 4 * bins];
    let mut count = 0u32;
    // Second differences along a row lie in [−510, 510], the operator's output in
    // [−2040, 2040]: i16 lanes hold both.
    let second = |row: &[u8], out: &mut [i16]| {
        for (x, o) in out.iter_mut().enumerate() {
            *o = i16::from(row[x]) - 2 * i16::from(row[x + 1]) + i16::from(row[x + 2]);
        }
    };
    let mut row_diff = vec![0u16; w - 2];
    let (mut d0, mut d1, mut d2) = (vec![0i16; w - 2], vec![0i16; w - 2], vec![0i16; w - 2]);
    // Rows y − 1, y, y + 1 for y = 1, 3, 5, …: row y + 1 is the next step's row y − 1, so its
    // second differences carry over.
    let mut have_d0 = false;
    for y in (1..h - 1).step_by(2) {
        if have_d0 {
            std::mem::swap(&mut d0, &mut d2);
        } else {
            second(&src[(y - 1) * w..y * w], &mut d0);
            have_d0 = true;
        }
        second(&src[y * w..(y + 1) * w], &mut d1);
        second(&src[(y + 1) * w..(y + 2) * w], &mut d2);
        for (x, o) in row_diff.iter_mut().enumerate() {
            *o = (d0[x] - 2 * d1[x] + d2[x]).unsigned_abs();
        }
        count += row_diff.len() as u32;
        // A flat row answers 0 throughout (found by a test that vectorises): counted in bin 0
        // at once.
        if row_diff.iter().fold(0, |a, &v| a | v) == 0 {
            histograms[0] += row_diff.len() as u32;
            continue;
        }
        // Likewise each flat run of 16 (the inside and outside of a clean shape); only the
        // total per bin matters.
        let mut runs = row_diff.chunks_exact(16);
        for run in &mut runs {
            if run.iter().fold(0, |a, &v| a | v) == 0 {
                histograms[0] += 16;
                continue;
            }
            for q in run.chunks_exact(4) {
                histograms[q[0] as usize] += 1;
                histograms[bins + q[1] as usize] += 1;
                histograms[2 * bins + q[2] as usize] += 1;
                histograms[3 * bins + q[3] as usize] += 1;
            }
        }
        for &v in runs.remainder() {
            histograms[v as usize] += 1;
        }
    }
    let (h01, h23) = histograms.split_at_mut(2 * bins);
    let (h0, h1) = h01.split_at_mut(bins);
    let (h2, h3) = h23.split_at(bins);
    for (((a, b), c), d) in h0.iter_mut().zip(&*h1).zip(h2).zip(h3) {
        *a += b + c + d;
    }
    let histogram = &h0[..];
    let median = quantile_of_histogram(histogram, count, 0.5);
    median / (0.6745 * 6.0)
}

/// The `q` quantile of the values a histogram of unit bins counts (`count` values in all),
/// linearly interpolated inside its bin.
fn quantile_of_histogram(histogram: &[u32], count: u32, q: f64) -> f32 {
    if count == 0 {
        return 0.0;
    }
    let target = q * f64::from(count);
    let mut below = 0f64;
    for (v, &n) in histogram.iter().enumerate() {
        let n = f64::from(n);
        if below + n > target {
            // Values of bin v spread uniformly over [v − 0.5, v + 0.5); a bin of zeros stays 0.
            let frac = (target - below) / n;
            return if v == 0 {
                0.0
            } else {
                (v as f64 - 0.5 + frac) as f32
            };
        }
        below += n;
    }
    (histogram.len() - 1) as f32
}

impl Gradients {
    /// The `q` quantile (in [0, 1]) of the gradient magnitude over every other row.
    pub fn magnitude_quantile(&self, q: f64) -> f32 {
        let q = q.clamp(0.0, 1.0);
        let w = self.width as usize;
        let rows = || (0..self.height as usize).step_by(2);
        let row = |y: usize| (&self.gx[y * w..(y + 1) * w], &self.gy[y * w..(y + 1) * w]);
        let m2 = |a: i16, b: i16| i32::from(a) * i32::from(a) + i32::from(b) * i32::from(b);
        // Magnitudes below a level L need only be counted when the quantile lies at or above
        // L: the walk over the unit bins then never stops below L, so lumping those bins into
        // bin 0 gives the value of the full histogram. So the pixels below each of a few levels
        // are counted (as the rows are made: `below`); then only the pixels at or above the
        // highest level the quantile reaches are binned, if they are few.
        let below = self.below;
        let count = (self.height as usize).div_ceil(2) as u32 * w as u32;
        let target = q * f64::from(count);
        let level = (0..LEVELS.len())
            .rev()
            .find(|&k| f64::from(below[k]) <= target)
            .filter(|&k| 8 * (count - below[k]) < count);
        let mut histogram = vec![0u32; MAGNITUDE_BINS];
        match level {
            Some(k) => {
                let l2 = LEVELS[k] * LEVELS[k];
                histogram[0] = below[k];
                for y in rows() {
                    // A row whose largest |gx| + |gy| is below the level has no magnitude at
                    // or above it.
                    if i32::from(self.row_l1[y]) < LEVELS[k] {
                        continue;
                    }
                    let (gx, gy) = row(y);
                    for (gx, gy) in gx.chunks(8).zip(gy.chunks(8)) {
                        let top = gx.iter().zip(gy).fold(0, |t, (&a, &b)| m2(a, b).max(t));
                        if top < l2 {
                            continue;
                        }
                        for (&a, &b) in gx.iter().zip(gy) {
                            if m2(a, b) >= l2 {
                                histogram[magnitude_bin(a, b)] += 1;
                            }
                        }
                    }
                }
            }
            None => {
                for y in rows() {
                    let (gx, gy) = row(y);
                    for (&a, &b) in gx.iter().zip(gy) {
                        histogram[magnitude_bin(a, b)] += 1;
                    }
                }
            }
        }
        quantile_of_histogram(&histogram, count, q)
    }
}

/// Unit bins of the Sobel magnitude, `[0, 1443]`.
const MAGNITUDE_BINS: usize = 1444;

/// The unit bin of the magnitude `√(a² + b²)` (computed in f32, truncated).
#[inline]
fn magnitude_bin(a: i16, b: i16) -> usize {
    let m = (f32::from(a) * f32::from(a) + f32::from(b) * f32::from(b)).sqrt();
    (m as usize).min(MAGNITUDE_BINS - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Sobel of every small size (borders included) against the kernels applied with
    /// clamped coordinates.
    #[test]
    fn sobel_matches_the_clamped_kernels_on_small_images() {
        for (w, h) in [
            (1, 1),
            (1, 4),
            (4, 1),
            (2, 2),
            (3, 2),
            (2, 3),
            (5, 4),
            (17, 9),
        ] {
            let img = GrayImage::from_fn(w, h, |x, y| Luma([((x * 37 + y * 91) * 53 % 256) as u8]));
            let g = sobel_edges(&img).unwrap();
            let p = |x: i32, y: i32| {
                let (x, y) = (x.clamp(0, w as i32 - 1), y.clamp(0, h as i32 - 1));
                i16::from(img.get_pixel(x as u32, y as u32)[0])
            };
            for y in 0..h as i32 {
                for x in 0..w as i32 {
                    let gx = (p(x + 1, y - 1) - p(x - 1, y - 1))
                        + 2 * (p(x + 1, y) - p(x - 1, y))
                        + (p(x + 1, y + 1) - p(x - 1, y + 1));
                    let gy = (p(x - 1, y + 1) + 2 * p(x, y + 1) + p(x + 1, y + 1))
                        - (p(x - 1, y - 1) + 2 * p(x, y - 1) + p(x + 1, y - 1));
                    let i = (y * w as i32 + x) as usize;
                    assert_eq!((g.gx()[i], g.gy()[i]), (gx, gy), "{w}x{h} at ({x}, {y})");
                }
            }
        }
    }

    /// The threshold's points are exactly the pixels whose magnitude exceeds it, in index
    /// order, with their bin and unit normal — on widths around the scan's words of eight
    /// (and the 16- and 32-lane vectors), at thresholds from none to above every pixel.
    #[test]
    fn threshold_keeps_exactly_the_pixels_above_it_in_index_order() {
        for (w, h) in [
            (1, 1),
            (2, 5),
            (7, 3),
            (8, 4),
            (9, 4),
            (15, 2),
            (16, 3),
            (17, 6),
            (33, 5),
        ] {
            let img = GrayImage::from_fn(w, h, |x, y| Luma([((x * 37 + y * 91) * 53 % 256) as u8]));
            let g = sobel_edges(&img).unwrap();
            for t in [-1.0, 0.0, 0.5, 40.0, 200.0, 555.5, 900.0, 2000.0] {
                let e = g.threshold(t);
                let mut n = 0;
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        let i = (y * w as i32 + x) as usize;
                        let (a, b) = (f32::from(g.gx()[i]), f32::from(g.gy()[i]));
                        let above = t <= 0.0 || a * a + b * b > t * t;
                        assert_eq!(e.mask[i] != 0, above, "{w}x{h}, t {t}, ({x}, {y})");
                        if above {
                            assert_eq!(e.point(n), (x as f32, y as f32), "{w}x{h}, t {t}");
                            assert_eq!(e.mask[i], 1 + sobel_bin(a, b));
                            let norm = a.hypot(b).max(f32::MIN_POSITIVE);
                            assert_eq!(e.normal(n), (a / norm, b / norm));
                            n += 1;
                        }
                    }
                }
                assert_eq!(e.len(), n, "{w}x{h}, t {t}");
                // Thinning and removing keep V's row-major order (the refinement's invariant).
                let mut thinned = e.ridge(&g);
                thinned.remove(|x, y| (x + y) % 3.0 == 0.0);
                let order: Vec<(f32, f32)> = (0..thinned.len()).map(|k| thinned.point(k)).collect();
                assert!(order
                    .windows(2)
                    .all(|p| (p[0].1, p[0].0) < (p[1].1, p[1].0)));
            }
        }
    }

    /// The ridge made in the threshold's pass is the thick map's ridge, point for point, on
    /// images with edges, texture and borders, at thresholds from none to every pixel.
    #[test]
    fn threshold_and_ridge_equals_the_thick_maps_ridge() {
        for (w, h) in [(1, 1), (3, 2), (17, 9), (40, 33)] {
            let img = GrayImage::from_fn(w, h, |x, y| {
                let disc = (x as f32 - 15.0).hypot(y as f32 - 12.0) < 9.0;
                Luma([u8::from(disc) * 120 + ((x * 37 + y * 91) * 53 % 23) as u8])
            });
            let g = sobel_edges(&img).unwrap();
            for t in [0.0, 10.0, 60.0, 200.0, 2000.0] {
                let (thick, ridge) = g.threshold_and_ridge(t);
                assert_eq!(thick, g.threshold(t), "{w}x{h} at {t}");
                assert_eq!(ridge, g.threshold(t).ridge(&g), "{w}x{h} at {t}");
                assert_eq!(ridge, g.threshold_thin(t), "{w}x{h} at {t}");
            }
        }
    }

    /// Every gradient a 3×3 Sobel of a u8 image can give: the square-root norm and the
    /// direction bin of `threshold_with` are `hypot`'s and `orientation_bin`'s.
    #[test]
    fn norm_and_bin_match_hypot_and_atan2_on_every_sobel_gradient() {
        for gx in -1020i16..=1020 {
            for gy in -1020i16..=1020 {
                let (x, y) = (f32::from(gx), f32::from(gy));
                assert_eq!((x * x + y * y).sqrt(), x.hypot(y), "gradient ({gx}, {gy})");
                assert_eq!(
                    sobel_bin(x, y),
                    orientation_bin(x, y),
                    "gradient ({gx}, {gy})"
                );
            }
        }
    }
}
