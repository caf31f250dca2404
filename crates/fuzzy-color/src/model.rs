//! Fuzzy colours and fuzzy colour models (paper §2.2.1, eqs. 1–5).
//!
//! A [`FuzzyColor`] is one membership function per CIELab channel; a pixel's truth value is
//! `C_p = min(C_L, C_a, C_b)` (eq. 3). A [`FuzzyColorModel`] is one or more fuzzy colours —
//! several when the target is not monochromatic — with `C_p` the max over colours of the
//! per-colour min (eq. 5), plus the triangular fuzzy set over `C_p` on [0, 1] whose α-cut forms
//! the region.
//!
//! # How a model is fitted
//!
//! - **Which pixels.** A rectangle selects the ellipse inscribed in it, not the whole rectangle:
//!   a rectangle drawn around a round target puts ~21 % background in its corners, which would
//!   widen every membership function; the inscribed ellipse of a tight box is the target itself.
//!   A mask selects exactly its non-zero pixels.
//! - **Outliers.** For one colour, pixels farther from the selection's median colour than 3.5
//!   times the median such distance (ΔE76, at least 4) are dropped as background.
//! - **One colour** ([`FuzzyColorModel::fit`]): the selected pixels' L, a and b histograms
//!   (0.25-unit bins) each get a membership function by the rule of [`fuzzy::fit`] — peak at the
//!   mean, membership ½ at the 2 % and 98 % quantiles — with a half-width of at least
//!   [`ModelOptions::min_half_width`] Lab units so a flat colour still tolerates sensor noise.
//! - **Shading slices** (beyond the paper). One triangle per channel over a shaded object's
//!   light-to-dark spread is a big box in Lab: a red ball lit from one side spans L ≈ 25…70 and,
//!   because chroma falls with brightness, a and b ranges that together take in wood, brown and
//!   shaded surfaces of a real photograph. So after fitting the paper's one colour,
//!   [`FuzzyColorModel::fit`] measures how much of the image *around* the selection (the frame
//!   between 2× and 5× the selection's size, where the target is not) passes the model's
//!   α-cut (α = [`ModelOptions::leak_alpha`]), relative to the selection's own pixels. When that
//!   leak exceeds [`ModelOptions::max_leak`], it splits the selected pixels into 2, 3 or 4 slices
//!   by L (equal counts) and fits each slice as one colour of a multi-colour model (eq. 5): the
//!   union of thin boxes along the shading instead of one fat box. It keeps the first split
//!   whose leak is within bounds, else the one that leaks least. On a target whose surroundings
//!   are far from its colours (the generated paper sequence) the one-colour model is kept, and
//!   with it the one-colour fast path. `max_slices = 1` turns this off.
//! - **Several colours** ([`FuzzyColorModel::fit_multicolor`]): mean shift in Lab (flat kernel of
//!   radius [`ModelOptions::bandwidth`], seeds on a grid of that size) finds the modes; the number
//!   of colours `k` is the number of modes holding at least [`ModelOptions::min_share`] of the
//!   pixels (at most [`MAX_COLORS`]); each pixel goes to its nearest mode and each group is fitted
//!   as one colour.

use crate::fused::{self, Moments, Prepared};
use crate::{Error, Rect};
use fuzzy::fit::{FitOptions, Histogram, ShapeKind};
use fuzzy::membership::{Gaussian, Membership, Shape, Trapezoidal, Triangular};
use image::{GrayImage, ImageBuffer, Luma, RgbImage};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The most colours one model holds (mean shift keeps the largest clusters).
pub const MAX_COLORS: usize = 8;

/// A fuzzy colour: one membership function per CIELab channel (paper §2.2.1, steps 1–5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FuzzyColor {
    l: Shape,
    a: Shape,
    b: Shape,
}

impl FuzzyColor {
    /// The colour with membership functions `l`, `a`, `b` over L in [0, 100] and a, b in
    /// about [-128, 127].
    pub fn new(l: Shape, a: Shape, b: Shape) -> Self {
        Self { l, a, b }
    }

    /// Fits one membership function of kind `shape` to each channel's histogram of `lab`
    /// (see the [module docs](self) for the rule).
    pub fn fit(lab: &[[f32; 3]], shape: ShapeKind, options: &ModelOptions) -> Result<Self, Error> {
        if lab.is_empty() {
            return Err(Error::NoPixels {
                what: "the selection",
            });
        }
        let fit = FitOptions {
            min_half_width: options.min_half_width,
            ..options.fit
        };
        let channel = |c: usize, min: f32, max: f32, bins: usize| -> Result<Shape, Error> {
            let values: Vec<f32> = lab.iter().map(|p| p[c]).collect();
            let hist = Histogram::from_samples(&values, min, max, bins)?;
            Ok(shape.fit(&hist, &fit)?)
        };
        Ok(Self {
            l: channel(0, 0.0, 100.0, 400)?,
            a: channel(1, -128.0, 128.0, 1024)?,
            b: channel(2, -128.0, 128.0, 1024)?,
        })
    }

    /// The membership functions for L, a and b.
    pub fn channels(&self) -> [Shape; 3] {
        [self.l, self.a, self.b]
    }

    /// The truth value `C_p = min(μ_L(L), μ_a(a), μ_b(b))` of a Lab pixel (eq. 3).
    #[inline]
    pub fn truth(&self, lab: [f32; 3]) -> f32 {
        self.l
            .membership(lab[0])
            .min(self.a.membership(lab[1]))
            .min(self.b.membership(lab[2]))
    }

    /// The centres `p1` of the three membership functions (what adaptation moves).
    pub fn centers(&self) -> [f32; 3] {
        [self.l.center(), self.a.center(), self.b.center()]
    }

    /// A copy with the same widths, moved so its centres are `centers`.
    pub fn with_centers(&self, centers: [f32; 3]) -> Self {
        Self {
            l: self.l.with_center(centers[0]),
            a: self.a.with_center(centers[1]),
            b: self.b.with_center(centers[2]),
        }
    }

    /// Re-validates the parameters (used after deserialising, which bypasses the constructors).
    fn validate(&self) -> Result<(), fuzzy::Error> {
        for s in self.channels() {
            match s {
                Shape::Triangular(t) => {
                    Triangular::new(t.left(), t.peak(), t.right())?;
                }
                Shape::Trapezoidal(t) => {
                    let (a, b, c, d) = t.corners();
                    Trapezoidal::new(a, b, c, d)?;
                }
                Shape::Gaussian(g) => {
                    Gaussian::new(g.mean(), g.sigma())?;
                }
            }
        }
        Ok(())
    }
}

/// How models are fitted. Every field has a sensible default ([`ModelOptions::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelOptions {
    /// Membership shape for every channel. The default is triangular (the paper's Fig. 3).
    pub shape: ShapeKind,
    /// The histogram fitting rule (robust tail, membership at the robust quantiles); see
    /// [`fuzzy::fit`]. Its `min_half_width` is overridden by [`Self::min_half_width`].
    pub fit: FitOptions,
    /// Smallest half-width of any channel's set, in Lab units (≥ 0). The default is 2, about the
    /// Lab spread that ±2 levels of 8-bit sensor noise cause.
    pub min_half_width: f32,
    /// Mean-shift bandwidth (kernel radius) in Lab units for [`FuzzyColorModel::fit_multicolor`];
    /// positive, sensible 5–25. The default is 12: shades of one paint under one light stay together,
    /// red and yellow do not.
    pub bandwidth: f32,
    /// Smallest share of the selected pixels a mean-shift cluster needs to become a colour, in
    /// (0, 1]. The default is 0.08.
    pub min_share: f32,
    /// Most shading slices [`FuzzyColorModel::fit`] may split a one-colour selection into
    /// (1 to 4; 1 is the paper's one colour). The default is 4.
    pub max_slices: usize,
    /// Largest tolerated leak: pixels of the selection's surroundings that pass the cut, per
    /// selected pixel (≥ 0). The default is 0.25.
    pub max_leak: f32,
    /// α of the cut the leak is measured with, in (0, 1]. The default is 0.2, the tracker's.
    pub leak_alpha: f32,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            shape: ShapeKind::Triangular,
            fit: FitOptions::default(),
            min_half_width: 2.0,
            bandwidth: 12.0,
            min_share: 0.08,
            max_slices: 4,
            max_leak: 0.25,
            leak_alpha: 0.2,
        }
    }
}

impl ModelOptions {
    fn validate(&self) -> Result<(), Error> {
        if !(self.min_half_width.is_finite() && self.min_half_width >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "min_half_width",
                reason: format!("must be finite and >= 0, got {}", self.min_half_width),
            });
        }
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0) {
            return Err(Error::InvalidParameter {
                name: "bandwidth",
                reason: format!(
                    "must be a positive number of Lab units (sensible 5-25), got {}",
                    self.bandwidth
                ),
            });
        }
        if !(1..=4).contains(&self.max_slices) {
            return Err(Error::InvalidParameter {
                name: "max_slices",
                reason: format!("must be 1 to 4, got {}", self.max_slices),
            });
        }
        if !(self.max_leak.is_finite() && self.max_leak >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "max_leak",
                reason: format!("must be finite and >= 0, got {}", self.max_leak),
            });
        }
        check_alpha(self.leak_alpha)?;
        if !(self.min_share > 0.0 && self.min_share <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "min_share",
                reason: format!("must be in (0, 1], got {}", self.min_share),
            });
        }
        Ok(())
    }
}

/// Which pixels of an image show the target.
#[derive(Debug, Clone, Copy)]
pub enum Selection<'a> {
    /// The ellipse inscribed in this rectangle (see the [module docs](self) for why).
    Roi(Rect),
    /// The non-zero pixels of this mask, which must have the image's size.
    Mask(&'a GrayImage),
}

/// The Lab values of the selected pixels, in row-major order, from [`crate::srgb_to_lab_slice`]:
/// the conversion [`FuzzyColorModel::membership`], [`FuzzyColorModel::alpha_cut`] and the
/// tracker use, so that a pixel of exactly a fitted colour gets exactly its peak membership.
pub fn selected_lab(image: &RgbImage, selection: Selection<'_>) -> Result<Vec<[f32; 3]>, Error> {
    let (w, h) = image.dimensions();
    // The selected pixels' bytes first, then one conversion call for all of them.
    let mut out: Vec<u8> = Vec::new();
    match selection {
        Selection::Roi(roi) => {
            roi.check_inside(w, h)?;
            // The ellipse inscribed in the rectangle's outer edges: pixel `x` covers
            // [x − ½, x + ½], so the rectangle spans [roi.x − ½, roi.x + width − ½].
            let (cx, cy) = (roi.center_x(), roi.center_y());
            let (rx, ry) = (roi.width as f32 / 2.0, roi.height as f32 / 2.0);
            for y in roi.y..roi.y + roi.height {
                for x in roi.x..roi.x + roi.width {
                    let dx = (x as f32 - cx) / rx;
                    let dy = (y as f32 - cy) / ry;
                    if dx * dx + dy * dy <= 1.0 {
                        out.extend_from_slice(&image.get_pixel(x, y).0);
                    }
                }
            }
        }
        Selection::Mask(mask) => {
            if mask.dimensions() != (w, h) {
                return Err(Error::MaskSize {
                    width: w,
                    height: h,
                    got_width: mask.width(),
                    got_height: mask.height(),
                });
            }
            for (p, m) in image.pixels().zip(mask.pixels()) {
                if m.0[0] != 0 {
                    out.extend_from_slice(&p.0);
                }
            }
        }
    }
    if out.is_empty() {
        return Err(Error::NoPixels {
            what: match selection {
                Selection::Roi(_) => "the region of interest",
                Selection::Mask(_) => "the mask",
            },
        });
    }
    let mut lab = vec![0f32; out.len()];
    crate::srgb_to_lab_slice(&out, &mut lab)?;
    Ok(lab.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect())
}

/// The region an α-cut forms: the mask and, when it is not empty, its blob.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// 255 where the pixel is in the region, 0 elsewhere; the image's size.
    pub mask: GrayImage,
    /// The region's geometry and colour, `None` when no pixel passed the cut.
    pub blob: Option<Blob>,
}

/// Geometry and colour of the pixels in an α-cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Number of pixels in the cut.
    pub pixels: usize,
    /// Sub-pixel centroid, x (pixel centres at integer coordinates, as OpenCV and
    /// scikit-image: pixel `x` covers [x − ½, x + ½]), weighted by each pixel's region
    /// membership so pixels barely above the cut count less.
    pub center_x: f32,
    /// Sub-pixel centroid, y.
    pub center_y: f32,
    /// Standard deviation of the pixels' x about the centroid (same weights).
    pub sigma_x: f32,
    /// Standard deviation of the pixels' y about the centroid.
    pub sigma_y: f32,
    /// Smallest rectangle holding every pixel of the cut.
    pub bbox: Rect,
    /// Mean region membership `μ_R(C_p)` of the pixels in the cut, in [α, 1]: how well the
    /// region matches the model.
    pub confidence: f32,
    /// Mean Lab of the pixels in the cut (eqs. 6–8).
    pub mean_lab: [f32; 3],
}

/// A target's fuzzy colour model: one or more [`FuzzyColor`]s and the fuzzy set over `C_p`
/// whose α-cut forms the region.
///
/// It (de)serialises with serde as the layout of [`Self::to_json`], checked on the way in like
/// [`Self::from_json`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "ModelFile", try_from = "ModelFile")]
pub struct FuzzyColorModel {
    colors: Vec<FuzzyColor>,
    region: Triangular,
}

/// The JSON layout; `format`/`version` let later versions read old files.
#[derive(Serialize, Deserialize)]
pub(crate) struct ModelFile {
    format: String,
    version: u32,
    colors: Vec<FuzzyColor>,
    region: Triangular,
}

const FORMAT: &str = "softvision-fuzzy-color-model";

impl From<FuzzyColorModel> for ModelFile {
    fn from(m: FuzzyColorModel) -> Self {
        Self {
            format: FORMAT.into(),
            version: 1,
            colors: m.colors,
            region: m.region,
        }
    }
}

impl TryFrom<ModelFile> for FuzzyColorModel {
    type Error = String;

    /// Every check of [`FuzzyColorModel::from_json`] after parsing.
    fn try_from(file: ModelFile) -> Result<Self, String> {
        if file.format != FORMAT {
            return Err(format!("format is {:?}, expected {FORMAT:?}", file.format));
        }
        if file.version != 1 {
            return Err(format!(
                "version {} is newer than this reader (1)",
                file.version
            ));
        }
        for (i, c) in file.colors.iter().enumerate() {
            c.validate().map_err(|e| format!("colour {i}: {e}"))?;
        }
        let model = Self::new(file.colors).map_err(|e| e.to_string())?;
        model.with_region(file.region).map_err(|e| e.to_string())
    }
}

/// The default fuzzy set over `C_p`: the triangle (0, 1, 1), so `μ_R(C_p) = C_p`.
fn default_region() -> Triangular {
    // (0, 1, 1) satisfies left <= peak <= right and is finite, so `new` cannot fail.
    Triangular::new(0.0, 1.0, 1.0).unwrap_or_else(|_| unreachable!())
}

fn check_region(t: &Triangular) -> Result<(), Error> {
    if !(t.left() >= 0.0 && t.right() <= 1.0 && t.left() < t.peak().max(1e-6)) {
        return Err(Error::InvalidParameter {
            name: "region",
            reason: format!(
                "the fuzzy set over C_p must lie in [0, 1] with left < peak, got \
                 ({}, {}, {})",
                t.left(),
                t.peak(),
                t.right()
            ),
        });
    }
    Ok(())
}

impl FuzzyColorModel {
    /// A model of `colors` (1 to [`MAX_COLORS`]) with the default region set (0, 1, 1).
    pub fn new(colors: Vec<FuzzyColor>) -> Result<Self, Error> {
        if colors.is_empty() || colors.len() > MAX_COLORS {
            return Err(Error::InvalidParameter {
                name: "colors",
                reason: format!(
                    "a model needs 1 to {MAX_COLORS} colours, got {}",
                    colors.len()
                ),
            });
        }
        Ok(Self {
            colors,
            region: default_region(),
        })
    }

    /// Replaces the triangular fuzzy set over `C_p` (it must lie in [0, 1]).
    pub fn with_region(mut self, region: Triangular) -> Result<Self, Error> {
        check_region(&region)?;
        self.region = region;
        Ok(self)
    }

    /// Fits a one-colour model (eq. 3) to the selected pixels of `image`.
    ///
    /// ```
    /// use fuzzy_color::{FuzzyColorModel, ModelOptions, Rect, Selection};
    /// let img = image::RgbImage::from_pixel(20, 20, image::Rgb([200, 30, 40]));
    /// let model = FuzzyColorModel::fit(&img, Selection::Roi(Rect::new(5, 5, 10, 10)), &ModelOptions::default())?;
    /// assert_eq!(model.truth(fuzzy_color::srgb_pixel_to_lab([200, 30, 40])), 1.0);
    /// assert_eq!(model.truth(fuzzy_color::srgb_pixel_to_lab([30, 200, 40])), 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit(
        image: &RgbImage,
        selection: Selection<'_>,
        options: &ModelOptions,
    ) -> Result<Self, Error> {
        options.validate()?;
        let mut lab = drop_outliers(selected_lab(image, selection)?);
        let one = Self::new(vec![FuzzyColor::fit(&lab, options.shape, options)?])?;
        if options.max_slices <= 1 || lab.len() < 8 * options.max_slices {
            return Ok(one);
        }
        let Some(around) = surroundings(image, selection) else {
            return Ok(one);
        };
        let selected = lab.len() as f32;
        let leak_of = |m: &Self| -> Result<f32, Error> {
            Ok(m.leak(image, around, options.leak_alpha)? as f32 / selected)
        };
        let mut best = (leak_of(&one)?, one);
        if best.0 <= options.max_leak {
            return Ok(best.1);
        }
        // Slices of equal counts along L, each fitted as one colour.
        lab.sort_by(|p, q| p[0].total_cmp(&q[0]));
        for k in 2..=options.max_slices {
            let per = lab.len().div_ceil(k);
            let colors = lab
                .chunks(per)
                .map(|slice| FuzzyColor::fit(slice, options.shape, options))
                .collect::<Result<Vec<_>, _>>()?;
            let model = Self::new(colors)?;
            let leak = leak_of(&model)?;
            if leak < best.0 {
                best = (leak, model);
            }
            if best.0 <= options.max_leak {
                break;
            }
        }
        Ok(best.1)
    }

    /// Pixels of `around` (the selection's surroundings; see [`surroundings`]) that pass the
    /// α-cut at `alpha`.
    fn leak(&self, image: &RgbImage, around: (Rect, Rect), alpha: f32) -> Result<u64, Error> {
        let (outer, inner) = around;
        let prepared = Prepared::new(self, alpha);
        let cells = fused::CellFilter::new(&prepared);
        let count = |r: Rect| {
            let mut m = Moments::default();
            if !r.is_empty() {
                fused::scan(
                    image.as_raw(),
                    image.width(),
                    r,
                    &prepared,
                    &cells,
                    &mut m,
                    None,
                    None,
                );
            }
            u64::from(m.count)
        };
        Ok(count(outer).saturating_sub(count(inner)))
    }

    /// Fits a model of `k` colours (eq. 5), `k` found by mean shift in Lab (see the
    /// [module docs](self)).
    pub fn fit_multicolor(
        image: &RgbImage,
        selection: Selection<'_>,
        options: &ModelOptions,
    ) -> Result<Self, Error> {
        options.validate()?;
        let lab = selected_lab(image, selection)?;
        let clusters = mean_shift_clusters(&lab, options.bandwidth, options.min_share);
        let colors = clusters
            .iter()
            .map(|c| FuzzyColor::fit(c, options.shape, options))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(colors)
    }

    /// The model's colours.
    pub fn colors(&self) -> &[FuzzyColor] {
        &self.colors
    }

    /// The triangular fuzzy set over `C_p` on [0, 1] whose α-cut forms the region.
    pub fn region(&self) -> Triangular {
        self.region
    }

    /// A copy whose colour `i` has its centres moved to `centers` (no-op for a bad index).
    pub(crate) fn set_centers(&mut self, i: usize, centers: [f32; 3]) {
        if let Some(c) = self.colors.get_mut(i) {
            *c = c.with_centers(centers);
        }
    }

    /// The truth value `C_p` of a Lab pixel: max over colours of the per-colour min (eq. 5).
    #[inline]
    pub fn truth(&self, lab: [f32; 3]) -> f32 {
        self.colors.iter().map(|c| c.truth(lab)).fold(0.0, f32::max)
    }

    /// The region membership `μ_R(C_p)` of a Lab pixel.
    pub fn region_membership(&self, lab: [f32; 3]) -> f32 {
        self.region.membership(self.truth(lab))
    }

    /// `C_p` (eq. 5) for every pixel of `image`, with Lab from [`crate::srgb_to_lab_slice`] (the
    /// widest SIMD path, the conversion [`Self::alpha_cut`] and the tracker use) and the
    /// membership functions evaluated as written.
    pub fn membership(&self, image: &RgbImage) -> ImageBuffer<Luma<f32>, Vec<f32>> {
        let (w, h) = image.dimensions();
        let mut data = vec![0f32; w as usize * h as usize];
        // Row by row: one row of Lab at a time stays in cache, and no frame-sized buffer is made.
        let mut lab = vec![0f32; 3 * w as usize];
        for (row, out) in image
            .as_raw()
            .chunks_exact(3 * w as usize)
            .zip(data.chunks_exact_mut(w as usize))
        {
            // Equal lengths, whole pixels: the conversion's checks always pass.
            let _ = crate::srgb_to_lab_slice(row, &mut lab);
            for (o, px) in out.iter_mut().zip(lab.chunks_exact(3)) {
                *o = self.truth([px[0], px[1], px[2]]);
            }
        }
        // `data` has exactly w*h values, so `from_raw` cannot fail.
        ImageBuffer::from_raw(w, h, data).unwrap_or_else(|| ImageBuffer::new(w, h))
    }

    /// The α-cut of the region set over the whole image: pixels with `μ_R(C_p) ≥ alpha`,
    /// `alpha` in (0, 1].
    ///
    /// This runs the fused kernel the tracker uses (RGB cells that cannot reach the cut skipped
    /// first, then the same Lab as [`Self::membership`]); its memberships are computed as
    /// straight lines `slope·x + offset` rather than by division, so a pixel within float
    /// rounding of the cut's border can fall on the other side than `membership` puts it.
    pub fn alpha_cut(&self, image: &RgbImage, alpha: f32) -> Result<Region, Error> {
        check_alpha(alpha)?;
        let (w, h) = image.dimensions();
        let mut mask = GrayImage::new(w, h);
        let prepared = Prepared::new(self, alpha);
        let cells = fused::CellFilter::new(&prepared);
        let mut moments = Moments::default();
        fused::scan(
            image.as_raw(),
            w,
            Rect::frame(w, h),
            &prepared,
            &cells,
            &mut moments,
            Some(mask.as_mut()),
            None,
        );
        Ok(Region {
            mask,
            blob: moments.blob(),
        })
    }

    /// Serialises the model as JSON.
    pub fn to_json(&self) -> String {
        // Plain structs of finite floats and strings always serialise.
        serde_json::to_string_pretty(&ModelFile::from(self.clone())).unwrap_or_default()
    }

    /// Reads a model written by [`Self::to_json`], checking every parameter.
    pub fn from_json(text: &str) -> Result<Self, Error> {
        let file: ModelFile = serde_json::from_str(text).map_err(|e| Error::ModelParse {
            reason: e.to_string(),
            line: e.line(),
            column: e.column(),
        })?;
        Self::try_from(file).map_err(|reason| Error::ModelParse {
            reason,
            line: 0,
            column: 0,
        })
    }
}

/// The selection's surroundings as `(outer, inner)`: the frame between 2× and 5× the
/// selection's bounding box (both about its centre, clipped to the image); `None` when there
/// is no room for it.
fn surroundings(image: &RgbImage, selection: Selection<'_>) -> Option<(Rect, Rect)> {
    let (w, h) = image.dimensions();
    let bbox = match selection {
        Selection::Roi(r) => r,
        Selection::Mask(m) => {
            let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
            for (x, y, p) in m.enumerate_pixels() {
                if p.0[0] != 0 {
                    (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
                }
            }
            if x0 == u32::MAX {
                return None;
            }
            Rect::new(x0, y0, x1 - x0 + 1, y1 - y0 + 1)
        }
    };
    let (cx, cy) = (bbox.center_x(), bbox.center_y());
    let (hx, hy) = (bbox.width as f32 / 2.0, bbox.height as f32 / 2.0);
    let outer = Rect::around(cx, cy, 5.0 * hx, 5.0 * hy, w, h);
    let inner = Rect::around(cx, cy, 2.0 * hx, 2.0 * hy, w, h);
    (outer.area() > inner.area()).then_some((outer, inner))
}

/// How many median distances from the median colour a pixel may lie before it counts as
/// background caught in the selection.
const OUTLIER_FACTOR: f32 = 3.5;
/// The outlier radius never shrinks below this many Lab units (sensor noise alone spreads a
/// flat colour by 1–2).
const OUTLIER_FLOOR: f32 = 4.0;

/// Drops the pixels farther (Euclidean Lab, ΔE76) from the per-channel median colour than
/// `OUTLIER_FACTOR` times the median such distance (at least `OUTLIER_FLOOR`).
///
/// A one-colour selection is mostly target, so the median is the target's colour; what lies far
/// beyond the target's own spread is background at the selection's rim (the corners of a box,
/// the thin ring an inscribed ellipse shares with a hard-edged disc). Per-channel robust
/// quantiles cannot catch it: a green rim pixel's L may be inside the red target's L range.
fn drop_outliers(mut lab: Vec<[f32; 3]>) -> Vec<[f32; 3]> {
    let median = |mut v: Vec<f32>| {
        let mid = v.len() / 2;
        v.select_nth_unstable_by(mid, f32::total_cmp);
        v[mid]
    };
    let center: [f32; 3] = std::array::from_fn(|c| median(lab.iter().map(|p| p[c]).collect()));
    let dist: Vec<f32> = lab.iter().map(|p| dist2(p, &center).sqrt()).collect();
    let radius = (OUTLIER_FACTOR * median(dist.clone())).max(OUTLIER_FLOOR);
    let mut i = 0;
    lab.retain(|_| {
        i += 1;
        dist[i - 1] <= radius
    });
    lab
}

pub(crate) fn check_alpha(alpha: f32) -> Result<(), Error> {
    if alpha > 0.0 && alpha <= 1.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "alpha",
            reason: format!("the α-cut level must be in (0, 1], got {alpha}"),
        })
    }
}

fn dist2(p: &[f32; 3], q: &[f32; 3]) -> f32 {
    let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Mean shift (flat kernel of radius `bandwidth`) over `points`; returns the points grouped by
/// mode, largest group first, groups under `min_share` dropped (the largest is always kept),
/// at most [`MAX_COLORS`] groups. Deterministic: seeds come from a grid, in grid order.
pub fn mean_shift_clusters(
    points: &[[f32; 3]],
    bandwidth: f32,
    min_share: f32,
) -> Vec<Vec<[f32; 3]>> {
    if points.is_empty() {
        return Vec::new();
    }
    // Mean shift costs seeds × iterations × points; 4000 evenly strided samples find the same
    // modes as a 60×60 target's every pixel.
    let stride = points.len().div_ceil(4000);
    let sample: Vec<[f32; 3]> = points.iter().step_by(stride).copied().collect();
    let h2 = bandwidth * bandwidth;

    // Seeds: the mean of each occupied grid cell of side `bandwidth`.
    let mut cells: BTreeMap<[i32; 3], ([f64; 3], usize)> = BTreeMap::new();
    for p in &sample {
        let key = p.map(|v| (v / bandwidth).floor() as i32);
        let e = cells.entry(key).or_insert(([0.0; 3], 0));
        for (s, v) in e.0.iter_mut().zip(p) {
            *s += f64::from(*v);
        }
        e.1 += 1;
    }
    let min_seed = (sample.len() / 100).max(1);
    let seeds: Vec<[f32; 3]> = cells
        .values()
        .filter(|(_, n)| *n >= min_seed)
        .map(|(s, n)| s.map(|v| (v / *n as f64) as f32))
        .collect();

    // Climb each seed to its mode.
    let mut modes: Vec<([f32; 3], usize)> = Vec::new();
    for mut m in seeds {
        let mut support = 0;
        for _ in 0..100 {
            let mut sum = [0f64; 3];
            let mut n = 0usize;
            for p in &sample {
                if dist2(p, &m) <= h2 {
                    for (s, v) in sum.iter_mut().zip(p) {
                        *s += f64::from(*v);
                    }
                    n += 1;
                }
            }
            if n == 0 {
                break;
            }
            let next = sum.map(|v| (v / n as f64) as f32);
            let moved = dist2(&next, &m);
            m = next;
            support = n;
            if moved < 1e-6 * h2 {
                break;
            }
        }
        if support > 0 {
            modes.push((m, support));
        }
    }
    // Densest modes first; a mode within one bandwidth of a kept one is the same colour.
    modes.sort_by_key(|m| std::cmp::Reverse(m.1));
    let mut kept: Vec<[f32; 3]> = Vec::new();
    for (m, _) in modes {
        if kept.iter().all(|k| dist2(k, &m) > h2) {
            kept.push(m);
        }
    }
    if kept.is_empty() {
        return vec![points.to_vec()];
    }
    // Every pixel (not only the sample) joins its nearest mode.
    let mut groups: Vec<Vec<[f32; 3]>> = vec![Vec::new(); kept.len()];
    for p in points {
        let mut best = 0;
        for (i, k) in kept.iter().enumerate() {
            if dist2(p, k) < dist2(p, &kept[best]) {
                best = i;
            }
        }
        groups[best].push(*p);
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.len()));
    let min_len = (min_share * points.len() as f32).ceil() as usize;
    let mut out: Vec<_> = groups
        .into_iter()
        .enumerate()
        .filter(|(i, g)| *i == 0 || g.len() >= min_len)
        .map(|(_, g)| g)
        .collect();
    out.truncate(MAX_COLORS);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::srgb_pixel_to_lab;
    use image::Rgb;

    fn two_colour_image() -> RgbImage {
        RgbImage::from_fn(40, 20, |x, _| {
            if x < 20 {
                Rgb([200, 30, 40])
            } else {
                Rgb([230, 210, 40])
            }
        })
    }

    #[test]
    fn one_colour_fit_and_truth() {
        let img = two_colour_image();
        let m = FuzzyColorModel::fit(
            &img,
            Selection::Roi(Rect::new(2, 2, 16, 16)),
            &ModelOptions::default(),
        )
        .unwrap();
        assert_eq!(m.colors().len(), 1);
        assert_eq!(m.truth(srgb_pixel_to_lab([200, 30, 40])), 1.0);
        assert_eq!(m.truth(srgb_pixel_to_lab([230, 210, 40])), 0.0);
        let c = m.membership(&img);
        assert_eq!(c.get_pixel(5, 5).0[0], 1.0);
        assert_eq!(c.get_pixel(35, 5).0[0], 0.0);
    }

    #[test]
    fn mean_shift_finds_two_colours_without_being_told() {
        let img = two_colour_image();
        let m = FuzzyColorModel::fit_multicolor(
            &img,
            Selection::Roi(Rect::frame(40, 20)),
            &ModelOptions::default(),
        )
        .unwrap();
        assert_eq!(m.colors().len(), 2);
        for px in [[200, 30, 40], [230, 210, 40]] {
            assert_eq!(m.truth(srgb_pixel_to_lab(px)), 1.0, "{px:?}");
        }
        assert_eq!(m.truth(srgb_pixel_to_lab([30, 30, 200])), 0.0);
        // One colour only when the selection is one colour.
        let one = FuzzyColorModel::fit_multicolor(
            &img,
            Selection::Roi(Rect::new(0, 0, 20, 20)),
            &ModelOptions::default(),
        )
        .unwrap();
        assert_eq!(one.colors().len(), 1);
    }

    #[test]
    fn alpha_cut_region() {
        let mut img = RgbImage::from_pixel(50, 40, Rgb([40, 120, 60]));
        for y in 10..20 {
            for x in 20..31 {
                img.put_pixel(x, y, Rgb([200, 30, 40]));
            }
        }
        let m = FuzzyColorModel::fit(
            &img,
            Selection::Roi(Rect::new(21, 11, 9, 8)),
            &ModelOptions::default(),
        )
        .unwrap();
        let r = m.alpha_cut(&img, 0.5).unwrap();
        let b = r.blob.unwrap();
        assert_eq!(b.pixels, 110);
        assert_eq!(b.bbox, Rect::new(20, 10, 11, 10));
        assert!((b.center_x - 25.0).abs() < 1e-4 && (b.center_y - 14.5).abs() < 1e-4);
        assert!(b.confidence > 0.99);
        assert_eq!(r.mask.get_pixel(25, 15).0[0], 255);
        assert_eq!(r.mask.get_pixel(5, 5).0[0], 0);
        let none = m
            .alpha_cut(&RgbImage::from_pixel(8, 8, Rgb([0, 0, 255])), 0.5)
            .unwrap();
        assert!(none.blob.is_none());
        assert!(m.alpha_cut(&img, 0.0).is_err());
        assert!(m.alpha_cut(&img, f32::NAN).is_err());
    }

    #[test]
    fn json_round_trip_and_bad_files() {
        let img = two_colour_image();
        let m = FuzzyColorModel::fit_multicolor(
            &img,
            Selection::Roi(Rect::frame(40, 20)),
            &ModelOptions::default(),
        )
        .unwrap();
        let text = m.to_json();
        assert_eq!(FuzzyColorModel::from_json(&text).unwrap(), m);
        match FuzzyColorModel::from_json("{\"format\": 3") {
            Err(Error::ModelParse { line: 1, .. }) => {}
            other => panic!("{other:?}"),
        }
        let broken = text.replacen("\"peak\"", "\"pea\"", 1);
        assert!(FuzzyColorModel::from_json(&broken).is_err());
        // Parameters out of order are caught even though serde accepted them.
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut v2 = v.clone();
        v2["colors"][0]["l"]["left"] = serde_json::json!(1000.0);
        let e = FuzzyColorModel::from_json(&v2.to_string()).unwrap_err();
        assert!(e.to_string().contains("colour 0"), "{e}");
        let mut v3 = v;
        v3["colors"] = serde_json::json!([]);
        assert!(FuzzyColorModel::from_json(&v3.to_string()).is_err());
    }

    #[test]
    fn bad_selections() {
        let img = two_colour_image();
        let o = ModelOptions::default();
        assert!(matches!(
            FuzzyColorModel::fit(&img, Selection::Roi(Rect::new(0, 0, 0, 5)), &o),
            Err(Error::EmptyRoi { .. })
        ));
        assert!(matches!(
            FuzzyColorModel::fit(&img, Selection::Roi(Rect::new(30, 0, 20, 5)), &o),
            Err(Error::RoiOutsideFrame { .. })
        ));
        let empty = GrayImage::new(40, 20);
        assert!(matches!(
            FuzzyColorModel::fit(&img, Selection::Mask(&empty), &o),
            Err(Error::NoPixels { .. })
        ));
        let small = GrayImage::new(4, 4);
        assert!(matches!(
            FuzzyColorModel::fit(&img, Selection::Mask(&small), &o),
            Err(Error::MaskSize { .. })
        ));
        let bad = ModelOptions {
            bandwidth: 0.0,
            ..o
        };
        assert!(
            FuzzyColorModel::fit_multicolor(&img, Selection::Roi(Rect::frame(40, 20)), &bad)
                .is_err()
        );
    }
}
