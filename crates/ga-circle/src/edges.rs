//! Sobel gradients, their threshold, and the edge-point list V of the paper.
//!
//! Our own 3×3 Sobel on `i16` lanes (replicated borders); it is faster than imageproc 0.27's
//! `sobel_gradients` on the same images (see `benches/detect.rs` and BENCHMARKS.md), which the
//! tests keep as the reference.

use crate::Error;
use image::{GrayImage, ImageBuffer, Luma};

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
        // Squared magnitudes are exact in i32 (≤ 2 · 1020²); compare them with ⌊t²⌋ so the
        // branch-free first pass vectorises, then collect V from the (few) flagged pixels.
        let t2 = if threshold <= 0.0 {
            -1
        } else {
            (f64::from(threshold) * f64::from(threshold)).min(f64::from(i32::MAX)) as i32
        };
        let w = self.width as usize;
        let mut mask: Vec<u8> = self
            .gx
            .iter()
            .zip(&self.gy)
            .map(|(&a, &b)| {
                let (a, b) = (i32::from(a), i32::from(b));
                u8::from(a * a + b * b > t2)
            })
            .collect();
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (i, m) in mask.iter_mut().enumerate() {
            if *m != 0 {
                *m = 1 + orientation_bin(f32::from(self.gx[i]), f32::from(self.gy[i]));
                xs.push((i % w) as f32);
                ys.push((i / w) as f32);
            }
        }
        EdgeMap {
            width: self.width,
            height: self.height,
            mask,
            xs,
            ys,
        }
    }
}

/// Number of orientation bins over [0, π) stored for each edge pixel.
pub const ORIENTATION_BINS: u32 = 16;

/// The bin in `0..ORIENTATION_BINS` of the gradient's orientation modulo π (so a dark-to-light and
/// a light-to-dark edge of the same line share a bin).
#[inline]
pub fn orientation_bin(gx: f32, gy: f32) -> u8 {
    let t = gy.atan2(gx).rem_euclid(std::f32::consts::PI) / std::f32::consts::PI;
    ((t * ORIENTATION_BINS as f32) as u32 % ORIENTATION_BINS) as u8
}

/// A thresholded edge image: the mask E of eq. 19 and the list V of edge points (eq. 16).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeMap {
    width: u32,
    height: u32,
    mask: Vec<u8>,
    xs: Vec<f32>,
    ys: Vec<f32>,
}

impl EdgeMap {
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

    /// Like [`EdgeMap::is_edge`], but the edge pixel's gradient orientation must also lie within
    /// `tolerance` bins of `bin` (modulo π): the sample sits on an edge running the same way.
    #[inline]
    pub fn is_edge_oriented(&self, x: f32, y: f32, bin: u8, tolerance: u8) -> bool {
        let m = self.mask_at(x, y);
        if m == 0 {
            return false;
        }
        let d = (m - 1).abs_diff(bin);
        d.min(ORIENTATION_BINS as u8 - d) <= tolerance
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
                k += 1;
            }
        }
        self.xs.truncate(k);
        self.ys.truncate(k);
    }

    /// The mask as a 0/255 image.
    pub fn to_image(&self) -> GrayImage {
        let data = self.mask.iter().map(|&m| m * 255).collect();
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
    // Pad by one replicated pixel on each side so the inner loop has no branches.
    let pw = w + 2;
    let mut pad = vec![0i16; pw * (h + 2)];
    for py in 0..h + 2 {
        let sy = py.saturating_sub(1).min(h - 1);
        let row = &src[sy * w..(sy + 1) * w];
        let out = &mut pad[py * pw..(py + 1) * pw];
        out[0] = i16::from(row[0]);
        out[pw - 1] = i16::from(row[w - 1]);
        for (o, &v) in out[1..pw - 1].iter_mut().zip(row) {
            *o = i16::from(v);
        }
    }
    let mut gx = vec![0i16; w * h];
    let mut gy = vec![0i16; w * h];
    for y in 0..h {
        let r0 = &pad[y * pw..(y + 1) * pw];
        let r1 = &pad[(y + 1) * pw..(y + 2) * pw];
        let r2 = &pad[(y + 2) * pw..(y + 3) * pw];
        let ox = &mut gx[y * w..(y + 1) * w];
        let oy = &mut gy[y * w..(y + 1) * w];
        for x in 0..w {
            // |values| ≤ 4 · 255 = 1020: no i16 overflow.
            ox[x] = (r0[x + 2] - r0[x]) + 2 * (r1[x + 2] - r1[x]) + (r2[x + 2] - r2[x]);
            oy[x] = (r2[x] + 2 * r2[x + 1] + r2[x + 2]) - (r0[x] + 2 * r0[x + 1] + r0[x + 2]);
        }
    }
    Ok(Gradients {
        width: w as u32,
        height: h as u32,
        gx,
        gy,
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
    let clampx = |x: isize| x.clamp(0, w as isize - 1) as usize;
    let clampy = |y: isize| y.clamp(0, h as isize - 1) as usize;
    // Rows: u16 sums of weight 16.
    let mut tmp = vec![0u16; w * h];
    for y in 0..h {
        let row = &src[y * w..(y + 1) * w];
        let out = &mut tmp[y * w..(y + 1) * w];
        for (x, o) in out.iter_mut().enumerate() {
            let xi = x as isize;
            let at = |d: isize| u16::from(row[clampx(xi + d)]);
            *o = at(-2) + 4 * at(-1) + 6 * at(0) + 4 * at(1) + at(2);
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
