//! The adaptive fuzzy colour tracker (paper §2.2.2 and Fig. 2).
//!
//! Each [`ColorTracker::update`]:
//!
//! 1. **predicts** the search window: the last centre plus the last frame-to-frame motion
//!    (constant velocity), sized from the blob's spread (`window_scale · 2σ + window_pad` each
//!    side — 2σ is the radius of a uniform disc);
//! 2. **classifies only inside it** with the fused kernel (Lab, membership, α-cut and moments in
//!    one pass; see [`crate::fused`]);
//! 3. takes the blob's membership-weighted centroid, pixel count, bounding box and confidence;
//! 4. **re-acquires** when the window holds fewer than `min_pixels` cut pixels: the whole frame is
//!    classified at once, the densest block of a 16-pixel grid of cut counts picked, and the blob
//!    measured in a window around it (twice, the second window sized from the first blob). Only if
//!    that fails too is the frame reported lost (`found = false`), and the next frame again starts
//!    from the whole frame;
//! 5. **adapts** the model (eqs. 6–11).
//!
//! # The target's size as a prior (beyond the paper)
//!
//! The paper's region is every α-cut pixel of the search region. In a real photograph, pixels
//! of the background near the target's colours pass the cut too, and a region that takes them
//! in grows, drags the window after it and teaches the model the background's colour. So the
//! tracker keeps the target's *typical* size — its pixel count and spread, running averages
//! over the frames where the region looked like the target — and:
//!
//! - measures it on the first frame from what the α-cut finds around the start region, not
//!   from the region's size (a user may draw the region well inside the target): the median of
//!   16 rays over the cut from the region's centre is the target's radius. When that disc is
//!   clearly larger than the region (over 1.25× its inscribed radius), the model — fitted on
//!   the region, so on part of the target's shading only — is refitted on the disc (shrunk to
//!   90 % unless the region was well inside, under 1/1.6 of the radius), and the rays run again
//!   until the radius settles; if the ring between 1 and 1.5 radii passes the cut too
//!   (over a quarter of it), the disc is background of the target's colours, not the target,
//!   and the region's own size and model stand;
//!
//! - sizes the search window from the typical spread, not from the last blob's, so a
//!   contaminated frame cannot widen the next one;
//! - when the region is much larger or more spread out than the target (more than
//!   [`TrackerConfig::max_growth`] times its pixels or 1.3× its spread), background of its
//!   colours passes the cut about it, and the target is looked for as the disc of its radius
//!   in the window that holds the most *solid* cut pixels: pixels whose four neighbours pass
//!   the cut too and whose colour differs from their neighbours' by no more than 2.5× the
//!   target's own texture (the crate's `disc` module). A target is a solid, smoothly shaded
//!   area of its colours; textured background of near colours (fur, foliage, grain) passes
//!   the cut in specks and strands and varies sharply, so it can be as dense in the cut as the
//!   target beside it, and a mean over the window (the region's centroid, or a mean-shift step
//!   with a box kernel, as before) is pulled onto it. The region is then the cut pixels within
//!   1.1 radii of that disc's centre (what the found test, the adaptation and the typical size
//!   see), and the disc's centre is where the target is. If the best disc is less than 45 %
//!   solid, no target-sized solid area of its colours is in the window: the target is not
//!   there (`found = false`, and the whole frame is searched). Before the target's size is
//!   known, the region is measured again in a window of the start region's size (a mean-shift
//!   step with a box kernel);
//! - measures the target's texture (the mean RGB difference between adjacent cut pixels in its
//!   disc) on the first frame it finds it with its size known, for the test above;
//! - reports the target as found only when the region looks like it: at least
//!   [`TrackerConfig::min_presence`] of its typical pixels and no more than 1.5× its typical
//!   spread, and a confidence (mean region membership) of at least
//!   [`TrackerConfig::min_confidence`] of its typical one — a blob of background near the
//!   target's colours passes the cut less firmly than the target (a whole-frame
//!   re-acquisition must find as much); else `found = false`, the frame
//!   does not adapt the model, and the next frame is searched whole;
//! - reports as the target's centre, when the region's centroid is in doubt (the region is
//!   larger than the target's disc, its centroid is off its bounding box's centre, or it
//!   touches the window's edge), the centre of the disc of the target's radius that holds the
//!   most cut pixels near the centroid (the crate's `disc` module): background at the rim and a shaded
//!   target's sparse dark side pull a mean, not that disc. A disc that reaches past the
//!   window's edge (the target moved faster than predicted) has the frame measured again in a
//!   window about it;
//! - accepts a region found by a whole-frame search only if it passes the cut nearly as firmly
//!   as the target does and, once the target's size is known, its densest solid disc (in a
//!   window of 1.5 radii about the grid block) is at least 45 % solid, as above, or at least
//!   25 % solid with at least 45 % of the cut pixels about it solid (the model cannot adapt
//!   while the target is away, so when the light changes meanwhile its cut on the returning
//!   target thins, but stays one compact area, unlike textured background's specks); and
//!   measures the next densest blocks when the densest is not the target (background of its
//!   colours elsewhere in the frame);
//! - adapts only from such regions, and within 1.5× the typical count.
//!
//! # Adaptation: the convergent form of eqs. 9–11
//!
//! Eqs. 6–8 take the mean Lab `Ī` of the α-cut pixels; eqs. 9–11 as printed add
//! `Δp₁ = γ (p₁ − Ī)` to each membership centre `p₁`. That moves the centre *away* from the
//! mean: the error `p₁ − Ī` grows by a factor `1 + γ` every frame and the model runs off the
//! target's colour. The text's intent — "update the membership functions" to follow gradual
//! illumination change — needs the opposite sign, so this tracker adds
//! `Δp₁ = γ (Ī − p₁)`: an exponential moving average with smoothing `γ` that converges to the
//! target's current colour. Widths stay as fitted (the paper keeps `p₁ − p₀` and `p₂ − p₁`
//! constant). `γ = 0` is the fixed, non-adaptive model.
//!
//! The update is bounded so it cannot collapse or be hijacked:
//! - no update from fewer than `min_adapt_pixels` pixels (a tiny or empty region says nothing
//!   reliable about the colour), nor from a region more than 3× its running typical size (it has
//!   swallowed background);
//! - in a multi-colour model each colour moves toward the mean of the pixels it won, and only if
//!   it won `min_adapt_pixels` of them;
//! - each centre moves at most `max_step` Lab units per frame.

use crate::disc;
use crate::fused::{self, CellFilter, Grid, Moments, Prepared};
use crate::model::{check_alpha, Blob, FuzzyColorModel, ModelOptions, Selection};
use crate::{Error, Rect};
use fuzzy::fit::ShapeKind;
use fuzzy::membership::Shape;
use image::RgbImage;
use serde::{Deserialize, Serialize};

/// The tracker's knobs. Every field is documented with its default ([`TrackerConfig::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TrackerConfig {
    /// α of the region cut: a pixel is the target when `μ_R(C_p) ≥ alpha`; in (0, 1], sensible
    /// 0.1–0.6. The default is 0.2: with memberships at ½ on the fitted robust range, the cut
    /// reaches 1.6× beyond it, which keeps a shaded ball's dark rim in the region.
    pub alpha: f32,
    /// Smoothing constant γ of the adaptation, in [0, 1]; 0 keeps the model fixed. The default
    /// is 0.5 (on the generated sequence 0.3 lags the light by ~1 px of centroid error, 0.7
    /// follows it as well as 0.5 but passes more noise into the model).
    pub gamma: f32,
    /// Largest move of a membership centre per frame, in Lab units (> 0). The default is 4.
    pub max_step: f32,
    /// Fewer cut pixels than this in the window means the target is not there (≥ 1). The
    /// default is 12.
    pub min_pixels: usize,
    /// Fewer cut pixels than this (per colour) means no adaptation this frame (≥ 1). The default
    /// is 40.
    pub min_adapt_pixels: usize,
    /// A centre step larger than this (Lab units) means the light changed suddenly: the frame
    /// is classified again with the just-updated model, up to `max_refinements` times (≥ 0).
    /// The default is 1.
    pub refine_step: f32,
    /// Extra classifications of one frame after a sudden change. The default is 2; 0 disables.
    pub max_refinements: u32,
    /// Search-window half-size in units of the blob's radius 2σ (≥ 1). The default is 1.6.
    pub window_scale: f32,
    /// Pixels added to each side of the search window (also covers prediction error). The
    /// default is 8.
    pub window_pad: u32,
    /// A region with more than this many times the target's typical pixels has taken in
    /// background: it is measured again in a window of the target's size (> 1). The default is
    /// 1.3.
    pub max_growth: f32,
    /// Fewest pixels, as a share of the target's typical count, for the target to count as
    /// found, in [0, 1]. The default is 0.3.
    pub min_presence: f32,
    /// Lowest confidence (mean region membership), as a share of the target's typical
    /// confidence, for the target to count as found, in [0, 1] (beyond the paper). The default
    /// is 0.7: on the real-scene set a blob of background near the target's colours passes the
    /// cut with a confidence of 0.40–0.45 against the ball's 0.65–0.72, and on the paper
    /// sequence the ball's own confidence never falls below 0.7 of its typical value.
    pub min_confidence: f32,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            alpha: 0.2,
            gamma: 0.5,
            max_step: 4.0,
            min_pixels: 12,
            min_adapt_pixels: 40,
            refine_step: 1.0,
            max_refinements: 2,
            window_scale: 1.6,
            window_pad: 8,
            max_growth: 1.3,
            min_presence: 0.3,
            min_confidence: 0.7,
        }
    }
}

impl TrackerConfig {
    fn validate(&self) -> Result<(), Error> {
        check_alpha(self.alpha)?;
        let bad =
            |name: &'static str, reason: String| Err(Error::InvalidParameter { name, reason });
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad("gamma", format!("must be in [0, 1], got {}", self.gamma));
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad(
                "max_step",
                format!("must be > 0 Lab units, got {}", self.max_step),
            );
        }
        if self.min_pixels == 0 || self.min_adapt_pixels == 0 {
            return bad(
                "min_pixels",
                "min_pixels and min_adapt_pixels must be >= 1".into(),
            );
        }
        if !(self.refine_step.is_finite() && self.refine_step >= 0.0) {
            return bad(
                "refine_step",
                format!("must be >= 0 Lab units, got {}", self.refine_step),
            );
        }
        if !(self.max_growth.is_finite() && self.max_growth > 1.0) {
            return bad(
                "max_growth",
                format!("must be > 1, got {}", self.max_growth),
            );
        }
        if !(0.0..=1.0).contains(&self.min_presence) {
            return bad(
                "min_presence",
                format!("must be in [0, 1], got {}", self.min_presence),
            );
        }
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return bad(
                "min_confidence",
                format!("must be in [0, 1], got {}", self.min_confidence),
            );
        }
        if !(self.window_scale.is_finite() && self.window_scale >= 1.0) {
            return bad(
                "window_scale",
                format!("must be >= 1, got {}", self.window_scale),
            );
        }
        Ok(())
    }
}

/// The tracker's answer for one frame.
///
/// Geometry is never NaN: when `found` is false, `center_x`/`center_y` are the last known
/// position (the search window's centre if the target was never found), `bbox` is empty there,
/// `pixels` is 0 and `confidence` is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// 0-based index of the frame in the sequence.
    pub frame: u64,
    /// Whether the target was found in this frame.
    pub found: bool,
    /// Sub-pixel centre x (pixel centres at integer coordinates, as OpenCV, scikit-image and
    /// the circle detector: pixel `x` covers [x − ½, x + ½]).
    pub center_x: f32,
    /// Sub-pixel centre y.
    pub center_y: f32,
    /// Pixels in the α-cut.
    pub pixels: usize,
    /// Bounding box of the α-cut pixels.
    pub bbox: Rect,
    /// Mean region membership of the cut pixels, in [α, 1] (0 when lost).
    pub confidence: f32,
    /// The window that was classified (the whole frame after a re-acquisition).
    pub search_window: Rect,
    /// Whether the whole frame had to be searched this frame.
    pub reacquired: bool,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Last {
    center: (f32, f32),
    sigma: f32,
}

#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct State {
    frame: u64,
    /// Where the target was in the previous frame, if it was found there.
    last: Option<Last>,
    velocity: (f32, f32),
    /// The last spread seen (kept while lost, to size the re-acquisition window).
    sigma: Option<f32>,
    /// Last known centre (kept while lost, for the report).
    known: Option<(f32, f32)>,
    /// Running typical pixel count of the target (0: not known yet).
    typical_pixels: f32,
    /// Running typical spread σ of the target, px (0: not known yet).
    #[serde(default)]
    typical_sigma: f32,
    /// Whether the typical size was measured on a frame (else it is the start region's guess).
    #[serde(default)]
    typical_measured: bool,
    /// Running typical confidence (mean region membership) of the target (0: not known yet).
    #[serde(default)]
    typical_confidence: f32,
    /// The start region given to [`ColorTracker::with_start`], until the first frame has
    /// measured the target's size around it.
    #[serde(default)]
    start: Option<Rect>,
    /// The target's texture (see `ColorTracker::texture`), measured on the first frame where it
    /// was found with its size known.
    #[serde(default)]
    typical_texture: Option<f32>,
}

/// A fuzzy colour tracker: a [`FuzzyColorModel`] that follows a target from frame to frame and
/// adapts to its changing colour.
///
/// It (de)serialises with serde — model, configuration and where the target was — so a tracker
/// can be saved, sent to another process and resumed there; the caches the fast path keeps are
/// rebuilt on the way in.
///
/// ```
/// use fuzzy_color::{ColorTracker, ModelOptions, Rect, Selection, TrackerConfig};
/// use image::{Rgb, RgbImage};
///
/// let frame = |cx: u32| RgbImage::from_fn(80, 60, |x, y| {
///     let (dx, dy) = (x as i32 - cx as i32, y as i32 - 30);
///     if dx * dx + dy * dy <= 100 { Rgb([200, 30, 40]) } else { Rgb([40, 120, 60]) }
/// });
/// let mut tracker = ColorTracker::from_selection(
///     &frame(20), Selection::Roi(Rect::new(10, 20, 21, 21)),
///     &ModelOptions::default(), TrackerConfig::default())?;
/// for cx in [22, 24, 26] {
///     let t = tracker.update(&frame(cx))?;
///     assert!(t.found && (t.center_x - cx as f32).abs() < 0.01);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(into = "TrackerFile", try_from = "TrackerFile")]
pub struct ColorTracker {
    model: FuzzyColorModel,
    config: TrackerConfig,
    size: Option<(u32, u32)>,
    state: State,
    cells: CellFilter,
    grid: Grid,
    /// The α-cut (255 = cut) of the area the last disc search looked at, valid there only.
    mask: Vec<u8>,
    disc: disc::Scratch,
    /// This frame's last disc search: the centroid it started from and its answer.
    disc_memo: Option<((f32, f32), (f32, f32))>,
}

/// What a tracker is made of, without the caches (see [`ColorTracker`]'s serde support).
#[derive(Serialize, Deserialize)]
struct TrackerFile {
    model: FuzzyColorModel,
    config: TrackerConfig,
    size: Option<(u32, u32)>,
    state: State,
}

/// Largest share of the ring around the measured start disc that may pass the cut for the
/// disc to count as the target (see `ColorTracker::measure_start`).
const MAX_RING_FILL: f32 = 0.25;

/// Lowest confidence of a region found by a whole-frame search, as a share of the target's
/// typical confidence (see `ColorTracker::firm_for_reacquisition`). Measured on the real-scene
/// set: the ball, re-found by a whole-frame search, passes the cut at a mean membership of
/// 0.64–0.70 against a typical 0.64–0.69 (0.93 of it or more); the orange-chelsea fur blob the
/// search finds once the ball has left, at 0.50 against a typical 0.64 (0.78 of it).
const REACQUIRE_CONFIDENCE: f32 = 0.85;

/// How many of the densest blocks of a whole-frame search are measured before the target is
/// reported lost (see `ColorTracker::acquire`).
const ACQUIRE_CANDIDATES: usize = 3;

/// Radius of the disc [`ColorTracker::robust_centre`] places, in units of the target's typical
/// spread σ.
const DISC_RADIUS: f32 = 1.9;

/// How much larger than the target's disc a region may be (in extent and in pixels) before its
/// centroid is doubted (see `ColorTracker::unsure`).
const UNSURE_MARGIN: f32 = 1.1;

/// How far, in units of the disc's radius, a region's centroid may lie from the centre of its
/// bounding box before it is doubted. (Measured on the real-scene set and the paper sequence:
/// at 0.1 the disc search runs on 29 % of the paper sequence's frames and the real scenes'
/// shaded targets keep up to 0.8 px of mean error; at 0.05, 40 % and 0.6 px; at 0.03, half the
/// frames, so the typical cycle would pay for it.)
const UNSURE_OFFSET: f32 = 0.05;

/// Least share of the target's disc its solid pixels must fill for a region measured by the
/// densest solid disc to be the target (see `ColorTracker::solid_disc_region`). Measured on 32
/// real-scene sequences (the four of the set at 40–120 frames, several noise seeds): any value
/// from 0.3 to 0.6 meets issue 12's goals on all of them; at 0.2 the ginger fur the ball
/// leaves for is kept as the target, at 0.7 the ball behind the pole or back in a changed light
/// is lost.
const MIN_FILL: f32 = 0.45;

/// Least solid share of the target's disc for a region found by a whole-frame search (see
/// `ColorTracker::acquire`) whose disc is less than [`MIN_FILL`] solid; such a region must
/// also have at least [`MIN_SOLID_SHARE`] of its cut pixels solid. The model cannot adapt
/// while the target is out of sight: when the light changes meanwhile, the stale model passes
/// less of the returning target, so its disc is less solid, but what it passes is still one
/// compact area; textured background of the target's colours is as little solid because its
/// cut is specks and strands, most of them not solid. (Measured: the held-out white-rocket
/// ball returns under a brighter, cooler light 0.44 to 0.27 solid with the model of the frame
/// it left on, against 0.86 while tracked, with 0.58 to 0.42 of its cut solid; the fur of the
/// crate's fur test is 0.32 to 0.38 solid with 0.28 to 0.33 of its cut solid.)
const ACQUIRE_MIN_FILL: f32 = 0.25;

/// Least share of a region's cut pixels that must be solid when its disc is less than
/// [`MIN_FILL`] solid (see [`ACQUIRE_MIN_FILL`]).
const MIN_SOLID_SHARE: f32 = 0.45;

/// How much more than the target's own texture a solid pixel may differ from its right and
/// lower neighbours (see `disc::densest_solid_disc`). On the 32 sequences 2 to 3 meet the
/// goals; at 1.5 the ball's shaded side drops out and a disc beside it wins on one.
const SMOOTH_TEXTURE: f32 = 2.5;

/// The least smoothness threshold, in RGB levels summed over the channels (a target of one
/// flat colour has a texture of 0, and a level of noise must not break it up).
const MIN_SMOOTH: u32 = 3;

/// Radius of the region measured about the densest solid disc (see
/// `ColorTracker::solid_disc_region`), in units of the target's disc radius: a little beyond
/// it, so a target a pixel or two larger than its typical size keeps its rim.
const REGION_RADIUS: f32 = 1.1;

/// The largest frame a saved tracker may name (2³² pixels, a 12-GB RGB frame).
const MAX_FRAME_PIXELS: u64 = 1 << 32;

impl From<ColorTracker> for TrackerFile {
    fn from(t: ColorTracker) -> Self {
        Self {
            model: t.model,
            config: t.config,
            size: t.size,
            state: t.state,
        }
    }
}

impl TryFrom<TrackerFile> for ColorTracker {
    type Error = Error;

    fn try_from(f: TrackerFile) -> Result<Self, Error> {
        let mut t = Self::new(f.model, f.config)?;
        if let Some((w, h)) = f.size {
            // The grid of a frame is (w/16)·(h/16) counts: a file must not make it huge.
            if w == 0 || h == 0 || u64::from(w) * u64::from(h) > MAX_FRAME_PIXELS {
                return Err(Error::InvalidParameter {
                    name: "size",
                    reason: format!(
                        "a saved tracker's frame size must be 1 to {MAX_FRAME_PIXELS} pixels, got {w}x{h}"
                    ),
                });
            }
            t.grid = Grid::for_frame(w, h);
            t.mask = vec![0; w as usize * h as usize];
        }
        t.size = f.size;
        t.state = f.state;
        Ok(t)
    }
}

impl ColorTracker {
    /// A tracker for `model` that will look for the target in the whole first frame (use
    /// [`Self::from_selection`] or [`Self::with_start`] to start from a known region).
    pub fn new(model: FuzzyColorModel, config: TrackerConfig) -> Result<Self, Error> {
        config.validate()?;
        let cells = CellFilter::new(&Prepared::new(&model, config.alpha));
        Ok(Self {
            model,
            config,
            size: None,
            state: State::default(),
            cells,
            grid: Grid::default(),
            mask: Vec::new(),
            disc: disc::Scratch::default(),
            disc_memo: None,
        })
    }

    /// Fits a one-colour model to the selected pixels of `frame` and starts the search there.
    pub fn from_selection(
        frame: &RgbImage,
        selection: Selection<'_>,
        options: &ModelOptions,
        config: TrackerConfig,
    ) -> Result<Self, Error> {
        let model = FuzzyColorModel::fit(frame, selection, options)?;
        let start = match selection {
            Selection::Roi(r) => r,
            Selection::Mask(m) => mask_bbox(m).ok_or(Error::NoPixels { what: "the mask" })?,
        };
        Self::new(model, config)?.with_start(start)
    }

    /// Starts the search of the next frame around `region` (e.g. the ROI the model was fitted
    /// on) instead of the whole frame.
    ///
    /// The next frame measures the target's size around the region's centre (see the module
    /// docs); when the target is clearly larger than the region, the model is refitted on the
    /// target found there (default [`ModelOptions`], the model's membership shape).
    pub fn with_start(mut self, region: Rect) -> Result<Self, Error> {
        if region.is_empty() {
            return Err(Error::EmptyRoi { roi: region });
        }
        let center = (region.center_x(), region.center_y());
        // A uniform disc of radius r has σ = r/2; take r from the rectangle's smaller side.
        let sigma = region.width.min(region.height) as f32 / 4.0;
        self.state.last = Some(Last { center, sigma });
        self.state.sigma = Some(sigma);
        self.state.known = Some(center);
        // The region may be drawn inside the target: allow it 1.5× the size until measured.
        // The first frame measures the target's size from its cut around the region
        // (`measure_start`); this guess stands only if that finds nothing.
        self.state.typical_sigma = 1.5 * sigma;
        self.state.typical_pixels = std::f32::consts::PI * (3.0 * sigma).powi(2);
        self.state.start = Some(region);
        Ok(self)
    }

    /// The current (adapted) model.
    pub fn model(&self) -> &FuzzyColorModel {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// Forgets the target's position and velocity (the model stays); the next frame is searched
    /// whole, and any frame size is accepted again.
    pub fn reset(&mut self) {
        self.state = State::default();
        self.size = None;
    }

    /// Processes the next frame.
    ///
    /// Errors (the frame is empty, or its size differs from the first frame's) leave the
    /// tracker exactly as it was.
    pub fn update(&mut self, frame: &RgbImage) -> Result<Track, Error> {
        self.update_raw(frame.as_raw(), frame.width(), frame.height(), 3)
    }

    /// [`Self::update`] on interleaved 8-bit pixels with `channels` per pixel (must be 3: RGB).
    pub fn update_raw(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        channels: usize,
    ) -> Result<Track, Error> {
        // --- every check first: an error must leave the state untouched
        if channels != 3 {
            return Err(Error::NotRgb { channels });
        }
        if width == 0 || height == 0 {
            return Err(Error::EmptyFrame { width, height });
        }
        let expected = width as usize * height as usize * 3;
        if data.len() != expected {
            return Err(Error::BufferSize {
                what: "frame pixels",
                expected,
                got: data.len(),
            });
        }
        if let Some((w, h)) = self.size {
            if (w, h) != (width, height) {
                return Err(Error::FrameSizeChanged {
                    width: w,
                    height: h,
                    got_width: width,
                    got_height: height,
                });
            }
        } else {
            // The only allocations of the tracker's life after construction (and the disc
            // search's scratch, grown to the target's size once).
            self.grid = Grid::for_frame(width, height);
            self.mask = vec![0; width as usize * height as usize];
            self.size = Some((width, height));
        }

        // --- detect
        self.disc_memo = None;
        if let Some(start) = self.state.start.take() {
            self.measure_start(data, width, height, start);
        }
        let prepared = Prepared::new(&self.model, self.config.alpha);
        self.cells.refresh(&prepared);
        let mut result = None;
        let mut window = Rect::frame(width, height);
        let mut reacquired = false;
        if let Some(last) = self.state.last {
            let pred = (
                last.center.0 + self.state.velocity.0,
                last.center.1 + self.state.velocity.1,
            );
            let half = self.half_size(self.gated_sigma(last.sigma));
            window = Rect::around(pred.0, pred.1, half, half, width, height);
            let mut m = self.measure(data, width, height, window, pred, &prepared);
            // A target that moved faster than predicted lies partly outside the window: when
            // the disc that holds it crosses the window's edge, the window is centred on that
            // disc and the frame measured again (once).
            let crossing = m
                .blob()
                .and_then(|b| self.disc_crossing(data, width, height, &b, window, &prepared));
            if let Some(c) = crossing {
                window = Rect::around(c.0, c.1, half, half, width, height);
                m = self.measure(data, width, height, window, c, &prepared);
            }
            if m.count as usize >= self.config.min_pixels && self.looks_like_target(&m) {
                result = Some(m);
            }
        }
        if result.is_none() {
            reacquired = true;
            let (m, w) = self.acquire(data, width, height, &prepared);
            window = w;
            result = m.filter(|m| self.looks_like_target(m) && self.firm_for_reacquisition(m));
        }

        // --- report and adapt
        let frame_index = self.state.frame;
        // Wrapping: a deserialised tracker may carry any count, and a frame index is a label.
        self.state.frame = self.state.frame.wrapping_add(1);
        let blob = result.as_ref().and_then(Moments::blob);
        match (result, blob) {
            (Some(mut m), Some(mut b)) => {
                // Adapt; after a sudden change, classify the same frame again with the moved
                // model (the window stays: the target has not moved, its colour has).
                let mut step = self.adapt(&m);
                let mut passes = 0;
                // The model and window the reported region was measured with.
                let (mut last_p, mut last_window) = (prepared, window);
                while step > self.config.refine_step && passes < self.config.max_refinements {
                    passes += 1;
                    let prepared = Prepared::new(&self.model, self.config.alpha);
                    self.cells.refresh(&prepared);
                    let refine = window_for_refine(&b, self, width, height);
                    let again = self.measure(
                        data,
                        width,
                        height,
                        refine,
                        (b.center_x, b.center_y),
                        &prepared,
                    );
                    match again.blob() {
                        Some(nb) if again.count as usize >= self.config.min_pixels => {
                            m = again;
                            b = nb;
                            (last_p, last_window) = (prepared, refine);
                            step = self.adapt(&m);
                        }
                        _ => break,
                    }
                }
                let center = self.robust_centre(data, width, height, &b, last_window, &last_p);
                if self.state.typical_texture.is_none() {
                    self.state.typical_texture =
                        self.texture_about(data, width, height, center, &last_p);
                }
                self.state.velocity = match (reacquired, self.state.last) {
                    (false, Some(l)) => (center.0 - l.center.0, center.1 - l.center.1),
                    _ => (0.0, 0.0),
                };
                let sigma = blob_sigma(&b);
                self.state.last = Some(Last { center, sigma });
                self.state.sigma = Some(sigma);
                self.state.known = Some(center);
                Ok(Track {
                    frame: frame_index,
                    found: true,
                    center_x: center.0,
                    center_y: center.1,
                    pixels: b.pixels,
                    bbox: b.bbox,
                    confidence: b.confidence,
                    search_window: window,
                    reacquired,
                })
            }
            _ => {
                let (cx, cy) = self
                    .state
                    .known
                    .unwrap_or((window.center_x(), window.center_y()));
                self.state.last = None;
                self.state.velocity = (0.0, 0.0);
                Ok(Track {
                    frame: frame_index,
                    found: false,
                    center_x: cx,
                    center_y: cy,
                    pixels: 0,
                    bbox: Rect::new(cx.round().max(0.0) as u32, cy.round().max(0.0) as u32, 0, 0),
                    confidence: 0.0,
                    search_window: window,
                    reacquired,
                })
            }
        }
    }

    /// The target's size from the α-cut around the start region (beyond the paper).
    ///
    /// The start region says where the target is, not how big it is: a user may draw it well
    /// inside the target (the cut then reaches beyond it) or around it. So 16 rays go out from
    /// the region's centre over the cut; each ends where three pixels in a row fail the cut
    /// (noise and a dark pixel or two do not end it). The median ray is the target's radius —
    /// a few rays that run off along background of the target's colour do not move a median —
    /// and the cut pixels in that disc give its typical pixel count and spread, its centre the
    /// first position. If fewer than half the rays find the target, the start region's guess
    /// stands.
    fn measure_start(&mut self, data: &[u8], width: u32, height: u32, start: Rect) {
        let (cx, cy) = (start.center_x(), start.center_y());
        let Some(mut radius) = self.start_radius(data, width, height, start) else {
            return;
        };
        // A target is a blob its surroundings do not share: when the ring beyond the disc
        // passes the cut too (the start region sits on a large area of the target's colours),
        // the rays measured that area, and the start region's guess stands. (A model fitted
        // well inside a shaded target passes part of the target's own rim, so the ring is
        // judged after the refit.)
        let spills =
            |t: &Self, r: f32| t.ring_fill(data, width, height, (cx, cy), r) > MAX_RING_FILL;
        // The model was fitted on the start region, which may cover only part of the target's
        // shading (a region well inside a shaded ball sees its lit side only): refit it on the
        // disc the cut found, shrunk to 90 % (the anti-aliased rim and what lies beyond it stay
        // out), and measure again, until the radius settles (at most three refits). A refit
        // whose cut spills into the ring is undone (the first one: the measurement is dropped).
        let options = ModelOptions {
            shape: shape_kind(&self.model),
            ..ModelOptions::default()
        };
        // A region about the target's size or larger keeps the model fitted on it.
        let inscribed = start.width.min(start.height) as f32 / 2.0;
        let image = RgbImage::from_raw(width, height, data.to_vec());
        // A region well inside the target has seen none of its rim: the refit then takes the
        // whole disc. (Measured on the paper ball and the real-scene set: 90 % keeps the
        // photographs' colours at the rim out, the whole disc gives a region a quarter of the
        // ball's area the ball's dark side.)
        let shrink = if radius > 1.6 * inscribed { 1.0 } else { 0.9 };
        for round in 0..3 {
            let Some(image) = image.as_ref() else {
                break;
            };
            if radius <= 1.25 * inscribed {
                if round == 0 && spills(self, radius) {
                    return;
                }
                break;
            }
            let half = (shrink * radius).max(1.0);
            let disc = Rect::around(cx, cy, half, half, width, height);
            let Ok(refit) = FuzzyColorModel::fit(image, Selection::Roi(disc), &options) else {
                break;
            };
            let before = std::mem::replace(&mut self.model, refit);
            let measured = self
                .start_radius(data, width, height, start)
                .filter(|&r| !spills(self, r));
            let Some(r) = measured else {
                self.model = before;
                if round == 0 {
                    return;
                }
                break;
            };
            self.cells = CellFilter::new(&Prepared::new(&self.model, self.config.alpha));
            let settled = (r - radius).abs() <= 0.05 * radius;
            radius = r;
            if settled {
                break;
            }
        }
        let alpha = self.config.alpha;
        // `radius` is a ray's length, so at most `width + height` (see `start_radius`): the
        // disc's loop is bounded by the frame.
        let (mut n, mut sx, mut sy, mut sxx, mut syy) = (0f64, 0f64, 0f64, 0f64, 0f64);
        let r = radius.ceil() as i64;
        let (icx, icy) = (cx.round() as i64, cy.round() as i64);
        for y in icy - r..=icy + r {
            for x in icx - r..=icx + r {
                let (fx, fy) = (x as f32 - cx, y as f32 - cy);
                if fx * fx + fy * fy <= radius * radius
                    && cut_at(&self.model, alpha, data, width, height, x, y)
                {
                    let (x, y) = (x as f64, y as f64);
                    n += 1.0;
                    sx += x;
                    sy += y;
                    sxx += x * x;
                    syy += y * y;
                }
            }
        }
        if n < self.config.min_pixels as f64 {
            return;
        }
        let (mx, my) = (sx / n, sy / n);
        let sigma = ((sxx / n - mx * mx).max(syy / n - my * my)).max(1.0).sqrt() as f32;
        let center = (mx as f32, my as f32);
        self.state.last = Some(Last { center, sigma });
        self.state.sigma = Some(sigma);
        self.state.known = Some(center);
        self.state.typical_sigma = sigma;
        self.state.typical_pixels = n as f32;
        self.state.typical_measured = true;
    }

    /// The share of the pixels in the ring between `radius` and 1.5 `radius` about `center`
    /// (inside the frame) that pass the cut.
    fn ring_fill(
        &self,
        data: &[u8],
        width: u32,
        height: u32,
        center: (f32, f32),
        radius: f32,
    ) -> f32 {
        let outer = 1.5 * radius;
        let r = outer.ceil() as i64;
        let (icx, icy) = (center.0.round() as i64, center.1.round() as i64);
        let (mut inside, mut cut) = (0u32, 0u32);
        for y in (icy - r).max(0)..=(icy + r).min(i64::from(height) - 1) {
            for x in (icx - r).max(0)..=(icx + r).min(i64::from(width) - 1) {
                let (fx, fy) = (x as f32 - center.0, y as f32 - center.1);
                let d2 = fx * fx + fy * fy;
                if d2 > radius * radius && d2 <= outer * outer {
                    inside += 1;
                    cut += u32::from(cut_at(
                        &self.model,
                        self.config.alpha,
                        data,
                        width,
                        height,
                        x,
                        y,
                    ));
                }
            }
        }
        if inside == 0 {
            0.0
        } else {
            cut as f32 / inside as f32
        }
    }

    /// The median length of 16 rays from the start region's centre over the cut (see
    /// [`Self::measure_start`]); `None` if fewer than half of them find the target.
    fn start_radius(&self, data: &[u8], width: u32, height: u32, start: Rect) -> Option<f32> {
        const RAYS: usize = 16;
        let (cx, cy) = (start.center_x(), start.center_y());
        // Rays may run to four times the region's larger side (a region drawn well inside),
        // never farther than across the frame (a hostile region cannot make the loop long).
        let reach = start
            .width
            .max(start.height)
            .max(4)
            .saturating_mul(4)
            .min(width.saturating_add(height));
        let inner = start.width.min(start.height) as f32 / 2.0;
        let mut radii = [0f32; RAYS];
        for (k, radius) in radii.iter_mut().enumerate() {
            let angle = k as f32 * std::f32::consts::TAU / RAYS as f32;
            let (dx, dy) = (angle.cos(), angle.sin());
            let (mut last_hit, mut misses) = (None, 0);
            for t in 0..=reach {
                let t = t as f32;
                let (x, y) = ((cx + t * dx).round() as i64, (cy + t * dy).round() as i64);
                if cut_at(&self.model, self.config.alpha, data, width, height, x, y) {
                    last_hit = Some(t);
                    misses = 0;
                } else if last_hit.is_some() || t > inner {
                    misses += 1;
                    if misses >= 3 {
                        break;
                    }
                }
            }
            // A ray that found nothing counts as radius 0 in the median.
            *radius = last_hit.map_or(0.0, |t| t + 0.5);
        }
        radii.sort_by(f32::total_cmp);
        let median = radii[RAYS / 2];
        (median > 0.0).then_some(median)
    }

    fn half_size(&self, sigma: f32) -> f32 {
        self.config.window_scale * 2.0 * sigma.max(1.0) + self.config.window_pad as f32
    }

    /// `sigma`, but never more than 1.3× the target's typical spread (once that is known).
    fn gated_sigma(&self, sigma: f32) -> f32 {
        let typical = self.state.typical_sigma;
        if typical > 0.0 {
            sigma.min(1.3 * typical)
        } else {
            sigma
        }
    }

    /// Whether the region is far larger or more spread out than the target: it has taken in
    /// background.
    fn swollen(&self, m: &Moments) -> bool {
        let (tp, ts) = (self.state.typical_pixels, self.state.typical_sigma);
        if tp <= 0.0 || ts <= 0.0 {
            return false;
        }
        m.count as f32 > self.config.max_growth * tp
            || m.blob().is_some_and(|b| blob_sigma(&b) > 1.3 * ts)
    }

    /// Whether the region is the target as far as its size says: enough of its pixels, not
    /// much more spread out.
    fn looks_like_target(&self, m: &Moments) -> bool {
        let (tp, ts) = (self.state.typical_pixels, self.state.typical_sigma);
        if tp <= 0.0 || ts <= 0.0 {
            return true;
        }
        let tc = self.state.typical_confidence;
        let k = self.config.min_confidence;
        m.count as f32 >= self.config.min_presence * tp
            && m.blob().is_some_and(|b| {
                blob_sigma(&b) <= 1.5 * ts && (tc <= 0.0 || b.confidence >= k * tc)
            })
    }

    /// Whether a region found by a whole-frame search passes the cut as firmly as the target
    /// does: at least [`REACQUIRE_CONFIDENCE`] of its typical confidence (beyond the paper). A
    /// blob of background of the target's colours anywhere in the frame may match the target's
    /// size; it passes the cut less firmly, and a search of the whole frame meets such blobs
    /// far more often than a window about the target does.
    fn firm_for_reacquisition(&self, m: &Moments) -> bool {
        let tc = self.state.typical_confidence;
        tc <= 0.0
            || m.blob()
                .is_some_and(|b| b.confidence >= REACQUIRE_CONFIDENCE * tc)
    }

    /// The region measured in a window of the target's own size (half-side 2σ + 2) about
    /// `center`, then once more about that blob's centre.
    fn recentre(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        center: (f32, f32),
        p: &Prepared,
    ) -> Moments {
        let half = 2.0 * self.state.typical_sigma + 2.0;
        let mut c = center;
        let mut m = Moments::default();
        for _ in 0..2 {
            let w = Rect::around(c.0, c.1, half, half, width, height);
            m = self.scan(data, width, w, p, false);
            match m.blob() {
                Some(b) => c = (b.center_x, b.center_y),
                None => break,
            }
        }
        m
    }

    /// One pass of the fused kernel over `window`; with `grid`, the grid of cut counts is
    /// rebuilt, and with `mask` the cut mask is written over the window (for the disc search).
    fn scan_with(
        &mut self,
        data: &[u8],
        width: u32,
        window: Rect,
        p: &Prepared,
        grid: bool,
        mask: bool,
    ) -> Moments {
        let mut m = Moments::default();
        let grid = if grid {
            self.grid.counts.fill(0);
            Some(&mut self.grid)
        } else {
            None
        };
        let mask = if mask && !self.mask.is_empty() {
            Some(self.mask.as_mut_slice())
        } else {
            None
        };
        fused::scan(data, width, window, p, &self.cells, &mut m, mask, grid);
        m
    }

    /// The region in `window`; a region swollen with background is the target's densest solid
    /// disc in the window (see [`Self::solid_disc_region`]; empty when there is none), or,
    /// until the target's size is known, the region in a window of the target's size about
    /// `around` (see [`Self::recentre`]).
    fn measure(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        window: Rect,
        around: (f32, f32),
        p: &Prepared,
    ) -> Moments {
        let m = self.scan(data, width, window, p, false);
        if !self.swollen(&m) {
            m
        } else if self.disc_radius().is_some() {
            self.solid_disc_region(data, width, height, window, around, p, MIN_FILL)
                .unwrap_or_default()
        } else {
            self.recentre(data, width, height, around, p)
        }
    }

    /// The target in `window` where background of its colours passes the cut about it
    /// (beyond the paper): the disc of the target's radius holding the most solid pixels (see
    /// `disc::densest_solid_disc`; ties go to the one nearest `around`), and as the region
    /// the cut pixels within [`REGION_RADIUS`] of that radius about its centre. The disc's
    /// centre is this frame's robust centre of the region. `None` until the target's size is
    /// known, or when the best disc is less than `min_fill` solid ([`MIN_FILL`] in a window
    /// about the target), or less than [`MIN_FILL`] solid with under [`MIN_SOLID_SHARE`] of the
    /// region's cut pixels solid: no target-sized solid area of its colours is there.
    ///
    /// Until the target's texture is known, every solid pixel counts whatever its texture.
    #[allow(clippy::too_many_arguments)]
    fn solid_disc_region(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        window: Rect,
        around: (f32, f32),
        p: &Prepared,
        min_fill: f32,
    ) -> Option<Moments> {
        let r = self.disc_radius()?;
        self.scan_with(data, width, window, p, false, true);
        let smooth = self
            .state
            .typical_texture
            .map(|t| ((SMOOTH_TEXTURE * t).round() as u32).max(MIN_SMOOTH));
        let (c, solid) = disc::densest_solid_disc(
            &self.mask,
            data,
            smooth,
            width as usize,
            window,
            r,
            around,
            &mut self.disc,
        )?;
        let fill = solid as f32 / (std::f32::consts::PI * r * r);
        if (solid as usize) < self.config.min_pixels || fill < min_fill {
            return None;
        }
        let m = self.disc_moments(data, width, height, c, REGION_RADIUS * r, p);
        if fill < MIN_FILL && (solid as f32) < MIN_SOLID_SHARE * m.count as f32 {
            return None;
        }
        let b = m.blob()?;
        self.disc_memo = Some(((b.center_x, b.center_y), c));
        Some(m)
    }

    /// The target's texture about `c` (see [`Self::texture`]) over its disc, once its size is
    /// known.
    fn texture_about(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        c: (f32, f32),
        p: &Prepared,
    ) -> Option<f32> {
        let r = self.disc_radius()?;
        let w = Rect::around(c.0, c.1, r + 1.0, r + 1.0, width, height);
        self.scan_with(data, width, w, p, false, true);
        self.texture(data, width, w, c, r)
    }

    /// The texture of the cut about `c`: the mean L1 distance in RGB between horizontally
    /// adjacent pixels that both pass the cut, within `radius` of `c` and inside `window` (over
    /// which `self.mask` holds this frame's cut). `None` with fewer than `min_pixels` pairs.
    fn texture(
        &self,
        data: &[u8],
        width: u32,
        window: Rect,
        c: (f32, f32),
        radius: f32,
    ) -> Option<f32> {
        let w = width as usize;
        let (x0, x1) = (i64::from(window.x), window.right() as i64);
        let (y0, y1) = (i64::from(window.y), window.bottom() as i64);
        let r = radius.max(0.0);
        let ya = ((c.1 - r).ceil() as i64).max(y0);
        let yb = ((c.1 + r).floor() as i64).min(y1 - 1);
        let cut = |i: usize| self.mask.get(i).is_some_and(|&v| v != 0);
        let (mut pairs, mut sum) = (0u32, 0u64);
        for y in ya..=yb {
            let dy = y as f32 - c.1;
            let hw = (r * r - dy * dy).max(0.0).sqrt();
            let xa = ((c.0 - hw).ceil() as i64).max(x0);
            let xb = ((c.0 + hw).floor() as i64).min(x1 - 1);
            let row = y as usize * w;
            for x in xa..xb {
                let i = row + x as usize;
                if !(cut(i) && cut(i + 1)) {
                    continue;
                }
                if let (Some(a), Some(b)) =
                    (data.get(3 * i..3 * i + 3), data.get(3 * i + 3..3 * i + 6))
                {
                    pairs += 1;
                    sum += a
                        .iter()
                        .zip(b)
                        .map(|(&p, &q)| u64::from(p.abs_diff(q)))
                        .sum::<u64>();
                }
            }
        }
        (pairs as usize >= self.config.min_pixels).then(|| sum as f32 / pairs as f32)
    }

    /// The moments of the cut pixels within `radius` of `c` (one scan per row of the disc).
    fn disc_moments(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        c: (f32, f32),
        radius: f32,
        p: &Prepared,
    ) -> Moments {
        let mut m = Moments::default();
        // Bounded by the frame, so a hostile radius cannot make the loop long.
        let r = radius.max(0.0).min((width + height) as f32);
        let y0 = (c.1 - r).ceil().max(0.0);
        let y1 = (c.1 + r).floor().min(height as f32 - 1.0);
        if !(y0.is_finite() && y1.is_finite()) || y0 > y1 {
            return m;
        }
        for y in y0 as u32..=y1 as u32 {
            let dy = y as f32 - c.1;
            let hw = (r * r - dy * dy).max(0.0).sqrt();
            let x0 = (c.0 - hw).ceil().max(0.0);
            let x1 = (c.0 + hw).floor().min(width as f32 - 1.0);
            if x0 <= x1 {
                let row = Rect::new(x0 as u32, y, x1 as u32 - x0 as u32 + 1, 1);
                fused::scan(data, width, row, p, &self.cells, &mut m, None, None);
            }
        }
        m
    }

    /// The target's disc (see [`Self::robust_centre`]), if it reaches past an edge of `window`
    /// that is not the frame's: its centre, about which to measure again.
    fn disc_crossing(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        b: &Blob,
        window: Rect,
        p: &Prepared,
    ) -> Option<(f32, f32)> {
        let r = self.disc_radius()?;
        let c = self.robust_centre(data, width, height, b, window, p);
        let (x0, y0) = (window.x as f32, window.y as f32);
        let (x1, y1) = (window.right() as f32 - 1.0, window.bottom() as f32 - 1.0);
        let crosses = (c.0 - r < x0 && window.x > 0)
            || (c.1 - r < y0 && window.y > 0)
            || (c.0 + r > x1 && window.right() < u64::from(width))
            || (c.1 + r > y1 && window.bottom() < u64::from(height));
        crosses.then_some(c)
    }

    /// The radius of the target's disc, once its size is known: a uniform disc of radius r has
    /// σ = r/2; a shaded target's cut is sparser at its dark rim, so its σ is a little below
    /// that, and [`DISC_RADIUS`] σ fits the cut's extent.
    fn disc_radius(&self) -> Option<f32> {
        let ts = self.state.typical_sigma;
        (self.state.typical_measured && ts > 0.0).then_some(DISC_RADIUS * ts)
    }

    /// Whether the centroid of region `b` (measured in `window`) may be off the target: the
    /// region is larger than the target's disc (by [`UNSURE_MARGIN`]) in pixels or extent,
    /// its centroid is off the centre of its bounding box by more than [`UNSURE_OFFSET`] of the
    /// radius (background on one side, or a shaded target cut densely on its lit side), or it
    /// touches an edge of the window that is not the frame's (the target is partly outside).
    fn unsure(&self, b: &Blob, window: Rect, width: u32, height: u32, r: f32) -> bool {
        let d = 2.0 * r * UNSURE_MARGIN;
        let bb = b.bbox;
        let off = (b.center_x - bb.center_x()).hypot(b.center_y - bb.center_y());
        let edge = (bb.x == window.x && window.x > 0)
            || (bb.y == window.y && window.y > 0)
            || (bb.right() == window.right() && window.right() < u64::from(width))
            || (bb.bottom() == window.bottom() && window.bottom() < u64::from(height));
        bb.width as f32 > d
            || bb.height as f32 > d
            || b.pixels as f32 > UNSURE_MARGIN * self.state.typical_pixels
            || off > UNSURE_OFFSET * r
            || edge
    }

    fn scan(&mut self, data: &[u8], width: u32, window: Rect, p: &Prepared, grid: bool) -> Moments {
        self.scan_with(data, width, window, p, grid, false)
    }

    /// Where the target is, given its region `b`, measured in `window` with `p` (beyond the
    /// paper; see the `disc` module): the centroid when the region looks like the target alone
    /// (see [`Self::unsure`]); else the centre of the disc of the target's radius that holds the
    /// most cut pixels near the centroid, from a cut mask of the pixels such discs can touch.
    /// The centroid too until the target's size is known.
    fn robust_centre(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        b: &Blob,
        window: Rect,
        p: &Prepared,
    ) -> (f32, f32) {
        let centroid = (b.center_x, b.center_y);
        let Some(radius) = self.disc_radius() else {
            return centroid;
        };
        if let Some((from, answer)) = self.disc_memo {
            if from == centroid {
                return answer;
            }
        }
        let answer = if self.unsure(b, window, width, height, radius) {
            let reach = (radius / 3.0).ceil();
            let half = radius + reach + 1.0;
            let area = Rect::around(centroid.0, centroid.1, half, half, width, height);
            self.scan_with(data, width, area, p, false, true);
            disc::disc_centre(
                &self.mask,
                width as usize,
                area,
                centroid,
                radius,
                reach as i64,
                &mut self.disc,
            )
            .unwrap_or(centroid)
        } else {
            centroid
        };
        self.disc_memo = Some((centroid, answer));
        answer
    }

    /// Whole-frame search: the densest grid block, then the blob around it, twice.
    fn acquire(
        &mut self,
        data: &[u8],
        width: u32,
        height: u32,
        p: &Prepared,
    ) -> (Option<Moments>, Rect) {
        let whole = Rect::frame(width, height);
        let all = self.scan(data, width, whole, p, true);
        if (all.count as usize) < self.config.min_pixels {
            return (None, whole);
        }
        // Block side ≈ the target's diameter 4σ (3 cells ≈ 48 px when the size is unknown).
        let k = Some(self.state.typical_sigma)
            .filter(|&s| s > 0.0)
            .or(self.state.sigma)
            .map(|s| ((4.0 * s) / fused::GRID_CELL as f32).ceil() as usize)
            .unwrap_or(3)
            .max(1);
        let Some((cx, cy)) = self.grid.densest(k) else {
            return (None, whole);
        };
        if self.state.typical_sigma > 0.0 {
            // The target's size is known: measure it in a window of that size only. A blob
            // that does not look like the target (background of its colours, denser than the
            // target) leaves the next densest blocks to try (beyond the paper).
            let mut centre = (cx, cy);
            for round in 1..=ACQUIRE_CANDIDATES {
                let m = match self.disc_radius() {
                    // The target's solid disc near the block (its window reaches a radius and
                    // a half about the block's centre, which lies within the target's disc).
                    Some(r) => {
                        let half = 1.5 * r + 2.0;
                        let w = Rect::around(centre.0, centre.1, half, half, width, height);
                        self.solid_disc_region(data, width, height, w, centre, p, ACQUIRE_MIN_FILL)
                            .unwrap_or_default()
                    }
                    None => self.recentre(data, width, height, centre, p),
                };
                if m.count as usize >= self.config.min_pixels
                    && self.looks_like_target(&m)
                    && self.firm_for_reacquisition(&m)
                {
                    return (Some(m), whole);
                }
                if round == ACQUIRE_CANDIDATES {
                    break;
                }
                self.grid.clear_block(centre, k);
                match self.grid.densest(k) {
                    Some(c) => centre = c,
                    None => break,
                }
            }
            return (None, whole);
        }
        let mut sigma = self
            .state
            .sigma
            .unwrap_or(k as f32 * fused::GRID_CELL as f32 / 4.0);
        let mut center = (cx, cy);
        let mut best = None;
        for _ in 0..2 {
            let half = self.half_size(sigma);
            let w = Rect::around(center.0, center.1, half, half, width, height);
            let m = self.scan(data, width, w, p, false);
            match m.blob() {
                Some(b) if m.count as usize >= self.config.min_pixels => {
                    center = (b.center_x, b.center_y);
                    sigma = blob_sigma(&b);
                    best = Some(m);
                }
                _ => break,
            }
        }
        (best, whole)
    }

    /// Eqs. 6–11 in their convergent form, bounded (see the module docs).
    /// Returns the largest centre move made, in Lab units (0 when nothing moved).
    fn adapt(&mut self, m: &Moments) -> f32 {
        let count = m.count as f32;
        let typical = self.state.typical_pixels;
        let measured = self.state.typical_measured && typical > 0.0;
        let sigma = m.blob().map(|b| blob_sigma(&b));
        if !measured {
            // The first region found gives the target's size — unless it is larger than the
            // start region allows (then it has taken in background, and the start region's
            // guess stands).
            if typical <= 0.0 || count < typical {
                self.state.typical_pixels = count;
                if let Some(s) = sigma {
                    self.state.typical_sigma = s;
                }
            }
            self.state.typical_measured = true;
        }
        // Only a region of the target's size and spread teaches the tracker (its typical size)
        // and the model: a larger or more spread out one has taken in background.
        let ts = self.state.typical_sigma;
        let consistent = (0.7 * typical..=1.3 * typical).contains(&count)
            && sigma.is_some_and(|s| ts <= 0.0 || s <= 1.15 * ts);
        let confidence = m.blob().map_or(0.0, |b| b.confidence);
        if self.state.typical_confidence <= 0.0 {
            self.state.typical_confidence = confidence;
        }
        if measured && consistent {
            self.state.typical_confidence = 0.9 * self.state.typical_confidence + 0.1 * confidence;
            self.state.typical_pixels = 0.9 * typical + 0.1 * count;
            if let Some(s) = sigma {
                self.state.typical_sigma = 0.9 * ts + 0.1 * s;
            }
        }
        // A region smaller than the target (its lit core, when the light has moved away from
        // the model) is still the target's colour, and adapting from it is how the model
        // follows the light; only a larger or more spread out one is kept out.
        let not_swollen =
            count <= 1.3 * typical && sigma.is_some_and(|s| ts <= 0.0 || s <= 1.15 * ts);
        let clean = !measured || not_swollen;
        if self.config.gamma <= 0.0 || !clean {
            return 0.0;
        }
        let mut largest = 0f32;
        let gamma = f64::from(self.config.gamma);
        let max_step = f64::from(self.config.max_step);
        for k in 0..self.model.colors().len() {
            let pc = m.per_color[k];
            if pc[0] < self.config.min_adapt_pixels as f64 {
                continue;
            }
            let centers = self.model.colors()[k].centers();
            let mut next = centers;
            for c in 0..3 {
                let mean = pc[c + 1] / pc[0]; // eqs. 6–8
                let delta = (gamma * (mean - f64::from(centers[c]))).clamp(-max_step, max_step);
                next[c] = (f64::from(centers[c]) + delta) as f32;
                largest = largest.max(delta.abs() as f32);
            }
            self.model.set_centers(k, next);
        }
        largest
    }
}

/// The window for re-classifying a frame: around the blob just measured.
fn window_for_refine(b: &Blob, t: &ColorTracker, width: u32, height: u32) -> Rect {
    let half = t.half_size(t.gated_sigma(blob_sigma(b)));
    Rect::around(b.center_x, b.center_y, half, half, width, height)
}

/// Whether pixel `(x, y)` of `data` (`width × height` RGB, as [`ColorTracker::update_raw`]
/// checked) passes the α-cut of `model`; pixels outside the frame do not.
fn cut_at(
    model: &FuzzyColorModel,
    alpha: f32,
    data: &[u8],
    width: u32,
    height: u32,
    x: i64,
    y: i64,
) -> bool {
    if x < 0 || y < 0 || x >= i64::from(width) || y >= i64::from(height) {
        return false;
    }
    let i = 3 * (y as usize * width as usize + x as usize);
    match data.get(i..i + 3) {
        Some(&[r, g, b]) => model.region_membership(crate::srgb_pixel_to_lab([r, g, b])) >= alpha,
        _ => false,
    }
}

/// The membership shape the model's colours use (the first colour's L set), so a refit keeps it.
fn shape_kind(model: &FuzzyColorModel) -> ShapeKind {
    match model.colors().first().map(|c| c.channels()[0]) {
        Some(Shape::Trapezoidal(_)) => ShapeKind::Trapezoidal,
        Some(Shape::Gaussian(_)) => ShapeKind::Gaussian,
        _ => ShapeKind::Triangular,
    }
}

fn blob_sigma(b: &Blob) -> f32 {
    b.sigma_x.max(b.sigma_y).max(1.0)
}

fn mask_bbox(mask: &image::GrayImage) -> Option<Rect> {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in mask.enumerate_pixels() {
        if p.0[0] != 0 {
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
    }
    (x0 != u32::MAX).then(|| Rect::new(x0, y0, x1 - x0 + 1, y1 - y0 + 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{BallScene, BallSceneConfig};
    use image::Rgb;

    fn disc_frame(cx: u32, cy: u32) -> RgbImage {
        RgbImage::from_fn(80, 60, |x, y| {
            let (dx, dy) = (x as i32 - cx as i32, y as i32 - cy as i32);
            if dx * dx + dy * dy <= 100 {
                Rgb([200, 30, 40])
            } else {
                Rgb([40, 120, 60])
            }
        })
    }

    fn disc_tracker() -> ColorTracker {
        ColorTracker::from_selection(
            &disc_frame(20, 30),
            Selection::Roi(Rect::new(10, 20, 21, 21)),
            &ModelOptions::default(),
            TrackerConfig::default(),
        )
        .unwrap()
    }

    #[test]
    fn follows_a_moving_disc() {
        let mut t = disc_tracker();
        for cx in [22, 24, 26, 28, 30] {
            let r = t.update(&disc_frame(cx, 30)).unwrap();
            assert!(r.found, "{r:?}");
            assert!((r.center_x - cx as f32).abs() < 1e-3, "{r:?}");
            assert!((r.center_y - 30.0).abs() < 1e-3, "{r:?}");
            assert_eq!(r.pixels, 317);
            assert_eq!(r.bbox, Rect::new(cx - 10, 20, 21, 21));
        }
    }

    #[test]
    fn lost_is_reported_plainly_and_reacquired_anywhere() {
        let mut t = disc_tracker();
        t.update(&disc_frame(20, 30)).unwrap();
        let empty = RgbImage::from_pixel(80, 60, Rgb([40, 120, 60]));
        let lost = t.update(&empty).unwrap();
        assert!(!lost.found && lost.pixels == 0 && lost.confidence == 0.0);
        assert!(lost.center_x.is_finite() && lost.center_y.is_finite());
        assert_eq!(lost.search_window, Rect::frame(80, 60));
        // It comes back far from where it was lost.
        let back = t.update(&disc_frame(65, 45)).unwrap();
        assert!(back.found && back.reacquired, "{back:?}");
        assert!((back.center_x - 65.0).abs() < 1e-3 && (back.center_y - 45.0).abs() < 1e-3);
    }

    #[test]
    fn errors_leave_the_state_unchanged() {
        let mut t = disc_tracker();
        t.update(&disc_frame(20, 30)).unwrap();
        let before = format!("{:?}", t.state);
        let model = t.model().clone();
        assert!(matches!(
            t.update(&RgbImage::new(81, 60)),
            Err(Error::FrameSizeChanged { .. })
        ));
        assert!(matches!(
            t.update_raw(&[0; 80 * 60], 80, 60, 1),
            Err(Error::NotRgb { channels: 1 })
        ));
        assert!(matches!(
            t.update_raw(&[0; 10], 80, 60, 3),
            Err(Error::BufferSize { .. })
        ));
        assert!(t.update_raw(&[], 0, 0, 3).is_err());
        assert_eq!(format!("{:?}", t.state), before);
        assert_eq!(t.model(), &model);
        assert!(t.update(&disc_frame(22, 30)).unwrap().found);
    }

    #[test]
    fn bad_configs_are_errors() {
        let m = disc_tracker().model().clone();
        for c in [
            TrackerConfig {
                alpha: 0.0,
                ..TrackerConfig::default()
            },
            TrackerConfig {
                gamma: 1.5,
                ..TrackerConfig::default()
            },
            TrackerConfig {
                max_step: 0.0,
                ..TrackerConfig::default()
            },
            TrackerConfig {
                window_scale: 0.5,
                ..TrackerConfig::default()
            },
        ] {
            assert!(ColorTracker::new(m.clone(), c).is_err(), "{c:?}");
        }
        assert!(ColorTracker::new(m, TrackerConfig::default())
            .unwrap()
            .with_start(Rect::new(3, 3, 0, 2))
            .is_err());
    }

    #[test]
    fn adaptation_converges_to_the_new_colour_and_ignores_tiny_regions() {
        let mut t = disc_tracker();
        let start = t.model().colors()[0].centers();
        // The disc darkens a little: the centres move toward it, never past it.
        let dark = |cx| {
            let mut f = disc_frame(cx, 30);
            for p in f.pixels_mut() {
                if p.0 == [200, 30, 40] {
                    p.0 = [192, 29, 38];
                }
            }
            f
        };
        let target = crate::srgb_pixel_to_lab([192, 29, 38]);
        let mut gap = (start[0] - target[0]).abs();
        for i in 0..30 {
            t.update(&dark(20 + i % 2)).unwrap();
            let c = t.model().colors()[0].centers();
            let g = (c[0] - target[0]).abs();
            assert!(g <= gap + 1e-3, "diverged: {g} > {gap}");
            gap = g;
        }
        assert!(gap < 0.1, "{gap}");
        // A 3-pixel region is found (min_pixels 2) but does not move the model.
        let mut t = ColorTracker::new(
            t.model().clone(),
            TrackerConfig {
                min_pixels: 2,
                ..TrackerConfig::default()
            },
        )
        .unwrap();
        let mut f = RgbImage::from_pixel(80, 60, Rgb([40, 120, 60]));
        for x in 10..13 {
            f.put_pixel(x, 10, Rgb([192, 29, 38]));
        }
        let before = t.model().clone();
        assert!(t.update(&f).unwrap().found);
        assert_eq!(t.model(), &before);
    }

    /// The paper's experiment on a short, small, seeded sequence: every frame within 4 px.
    #[test]
    fn short_synthetic_sequence_is_tracked_within_the_papers_error() {
        let cfg = BallSceneConfig {
            frames: 24,
            ..BallSceneConfig::scaled(320, 240)
        };
        let scene = BallScene::new(cfg).unwrap();
        let (f0, t0) = scene.render(0);
        let mut tracker = ColorTracker::from_selection(
            &f0,
            Selection::Roi(t0.roi(320, 240)),
            &ModelOptions::default(),
            TrackerConfig::default(),
        )
        .unwrap();
        let mut frame = f0;
        let mut sum = 0.0;
        for i in 0..scene.len() {
            let truth = scene.render_into(i, &mut frame);
            let t = tracker.update(&frame).unwrap();
            let err = (t.center_x - truth.center_x).hypot(t.center_y - truth.center_y);
            assert!(t.found && err <= 4.0, "frame {i}: {t:?} vs {truth:?}");
            sum += err;
        }
        assert!(
            sum / scene.len() as f32 <= 1.0,
            "mean error {}",
            sum / scene.len() as f32
        );
    }

    /// The issue's own use: the model fitted on a small square inside the ball and the tracker
    /// started on it. The target's size comes from the cut around the square, not from the
    /// square, so the whole ball is tracked (the start region's size once gated it out).
    #[test]
    fn a_start_region_well_inside_the_ball_tracks_the_whole_ball() {
        let scene = BallScene::new(BallSceneConfig::scaled(320, 240)).unwrap();
        let (f0, t0) = scene.render(0);
        for side in [0.5, 0.8, 1.0] {
            let half = side * t0.radius / 2.0;
            let roi = Rect::around(t0.center_x, t0.center_y, half, half, 320, 240);
            let model =
                FuzzyColorModel::fit(&f0, Selection::Roi(roi), &ModelOptions::default()).unwrap();
            let mut tracker = ColorTracker::new(model, TrackerConfig::default())
                .unwrap()
                .with_start(roi)
                .unwrap();
            let (mut frame, mut sum, mut max) = (f0.clone(), 0f32, 0f32);
            for i in 0..scene.len() {
                let truth = scene.render_into(i, &mut frame);
                let t = tracker.update(&frame).unwrap();
                let err = (t.center_x - truth.center_x).hypot(t.center_y - truth.center_y);
                assert!(t.found, "side {side} r, frame {i}: {t:?}");
                sum += err;
                max = max.max(err);
            }
            let mean = sum / scene.len() as f32;
            assert!(
                max <= 4.0 && mean <= 1.0,
                "side {side} r: mean {mean}, max {max}"
            );
        }
    }

    /// A start region on a large area of the target's colour (no blob its surroundings do not
    /// share): the rays measure that area, so the model stays as fitted and the size as guessed.
    #[test]
    fn a_start_region_on_a_wide_area_of_its_colour_keeps_the_model() {
        let frame = RgbImage::from_fn(80, 60, |x, y| {
            if x < 70 && y < 55 {
                Rgb([200, 30, 40])
            } else {
                Rgb([40, 120, 60])
            }
        });
        let roi = Rect::new(30, 25, 6, 6);
        let model =
            FuzzyColorModel::fit(&frame, Selection::Roi(roi), &ModelOptions::default()).unwrap();
        let mut t = ColorTracker::new(model.clone(), TrackerConfig::default())
            .unwrap()
            .with_start(roi)
            .unwrap();
        t.update(&frame).unwrap();
        assert_eq!(t.model().colors(), model.colors());
        assert!(t.state.start.is_none());
    }

    /// A frame of the "fur" scene: a shaded ginger ball of radius 12 centred on `ball` (none if
    /// `None`) over a textured background of the ball's colours in specks and strands, with
    /// seeded noise. The fur passes the cut about the ball as densely as the ball does.
    fn fur_frame(ball: Option<(f32, f32)>, seed: u64) -> RgbImage {
        let (w, h) = (200u32, 150u32);
        let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let albedo = [215.0f32, 120.0, 50.0];
        // The background is fixed (the same photograph every frame); only the noise is seeded.
        let fur = |x: u32, y: u32| -> [f32; 3] {
            let k = u64::from(x).wrapping_mul(0x2545_f491_4f6c_dd1d)
                ^ u64::from(y / 3).wrapping_mul(0x9e37_79b9);
            let k = (k ^ (k >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            // Strands three rows tall: ginger in light and shade, or dark.
            match (k >> 40) % 4 {
                0 => [60.0, 40.0, 25.0],
                1 => [0.55 * albedo[0], 0.55 * albedo[1], 0.55 * albedo[2]],
                _ => [0.85 * albedo[0], 0.85 * albedo[1], 0.85 * albedo[2]],
            }
        };
        RgbImage::from_fn(w, h, |x, y| {
            let mut c = fur(x, y);
            if let Some((bx, by)) = ball {
                let (dx, dy) = (x as f32 - bx, y as f32 - by);
                let d = dx.hypot(dy);
                let r = 12.0f32;
                let cover = (r + 0.5 - d).clamp(0.0, 1.0);
                if cover > 0.0 {
                    let (nx, ny) = (dx / r, dy / r);
                    let nz = (1.0 - nx * nx - ny * ny).max(0.0).sqrt();
                    let lambert = (-0.5 * nx - 0.5 * ny + 0.7 * nz).max(0.0) / 0.99;
                    let shade = 0.35 + 0.65 * lambert;
                    for k in 0..3 {
                        c[k] = c[k] * (1.0 - cover) + albedo[k] * shade * cover;
                    }
                }
            }
            let noise = |v: f32, n: u64| v + ((n % 5) as f32 - 2.0);
            let n = next();
            Rgb([
                noise(c[0], n).clamp(0.0, 255.0) as u8,
                noise(c[1], n >> 8).clamp(0.0, 255.0) as u8,
                noise(c[2], n >> 16).clamp(0.0, 255.0) as u8,
            ])
        })
    }

    /// Re-acquisition on a background of the target's colours: the ball is tracked over fur,
    /// leaves the frame, is reported lost within 2 frames while the fur stays, comes back
    /// elsewhere and is found again within 3 frames, at its centre.
    #[test]
    fn a_target_that_leaves_over_fur_is_lost_and_found_again_where_it_returns() {
        // Frames 0–9: the ball crosses the fur to the right edge; 10–11: half out; 12–16: gone;
        // 17–24: back, entering at the left side and moving right.
        let path = |i: u32| -> Option<(f32, f32)> {
            match i {
                0..=11 => Some((60.0 + 12.0 * i as f32, 70.0 + 2.0 * i as f32)),
                12..=16 => None,
                _ => Some((30.0 + 6.0 * (i - 17) as f32, 50.0)),
            }
        };
        let f0 = fur_frame(path(0), 0);
        let roi = Rect::new(52, 62, 17, 17);
        let mut t = ColorTracker::from_selection(
            &f0,
            Selection::Roi(roi),
            &ModelOptions::default(),
            TrackerConfig::default(),
        )
        .unwrap();
        let mut lost_at = None;
        let mut found_again = None;
        for i in 0..25u32 {
            let truth = path(i);
            let r = t.update(&fur_frame(truth, u64::from(i))).unwrap();
            let whole = truth.is_some_and(|(x, y)| (12.0..=187.0).contains(&x) && y >= 12.0);
            match truth {
                Some((x, y)) if whole && (i < 10 || found_again.is_some()) => {
                    let e = (r.center_x - x).hypot(r.center_y - y);
                    assert!(
                        r.found && e <= 4.0,
                        "frame {i}: {r:?}, truth ({x}, {y}), {e} px"
                    );
                }
                Some(_) if i >= 17 && r.found && found_again.is_none() => {
                    found_again = Some(i);
                    let (x, y) = truth.unwrap();
                    let e = (r.center_x - x).hypot(r.center_y - y);
                    assert!(
                        e <= 4.0,
                        "frame {i}: re-found {r:?}, truth ({x}, {y}), {e} px"
                    );
                }
                None if !r.found && lost_at.is_none() => lost_at = Some(i),
                None if lost_at.is_some() => assert!(!r.found, "frame {i}: gone, {r:?}"),
                _ => {}
            }
        }
        assert!(lost_at.is_some_and(|i| i <= 12 + 2), "lost at {lost_at:?}");
        assert!(
            found_again.is_some_and(|i| i <= 17 + 3),
            "found again at {found_again:?}"
        );
    }
}
