//! Circles from three points (eqs. 12–15), circumference sampling (eqs. 17–19) and the
//! least-squares refinement.

use crate::edges::{EdgeMap, Gradients, ORIENTATION_BINS};
use multiversion::multiversion;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

/// The circle through three points (eqs. 12–15), or `None` when they are (nearly) collinear.
///
/// "Nearly": the triangle's doubled area is below `1e-3` of the squared longest side, i.e. the
/// points are within a thousandth of a side length of one line — such a circle would be huge and
/// numerically meaningless.
///
/// ```
/// let (x0, y0, r) = ga_circle::circle_through((0.0, 0.0), (2.0, 0.0), (1.0, 1.0)).unwrap();
/// assert!((x0 - 1.0).abs() < 1e-6 && y0.abs() < 1e-6 && (r - 1.0).abs() < 1e-6);
/// assert!(ga_circle::circle_through((0.0, 0.0), (1.0, 1.0), (2.0, 2.0)).is_none());
/// ```
pub fn circle_through(
    (xi, yi): (f32, f32),
    (xj, yj): (f32, f32),
    (xk, yk): (f32, f32),
) -> Option<(f32, f32, f32)> {
    // Work relative to point i: it keeps the determinants small and exact for pixel coordinates.
    let (ax, ay) = (xj - xi, yj - yi);
    let (bx, by) = (xk - xi, yk - yi);
    // The denominator of eqs. 13–14 over 4: twice the signed triangle area.
    let det = ax * by - bx * ay;
    let longest = (ax * ax + ay * ay)
        .max(bx * bx + by * by)
        .max((bx - ax).powi(2) + (by - ay).powi(2));
    if det.abs() <= 1e-3 * longest || longest == 0.0 {
        return None;
    }
    let a2 = ax * ax + ay * ay;
    let b2 = bx * bx + by * by;
    let ux = (a2 * by - b2 * ay) / (2.0 * det);
    let uy = (ax * b2 - bx * a2) / (2.0 * det);
    Some((xi + ux, yi + uy, (ux * ux + uy * uy).sqrt()))
}

/// N_s, the number of circumference samples for radius `r`: one per pixel of arc length
/// (`⌈2πr⌉`), at least 16, so the fitness resolution is the same at every size.
#[inline]
pub fn sample_count(r: f32) -> usize {
    ((std::f32::consts::TAU * r).ceil() as usize).max(16)
}

/// Eq. 19: the fraction of the N_s circumference samples (eqs. 17–18) that fall on edge pixels,
/// and, when `sectors` is non-zero, the fraction of `sectors` equal arcs in which at least half
/// the samples do (the circumference's completeness). With `oriented`, a sample counts only if
/// its edge pixel's gradient is roughly radial (see [`EdgeMap::is_edge_oriented`]) and the
/// fitness counts the samples of the better polarity (gradient outward all round, or inward all
/// round).
pub fn circumference_fitness(
    edges: &EdgeMap,
    x0: f32,
    y0: f32,
    r: f32,
    sectors: usize,
    oriented: bool,
) -> (f32, f32) {
    circumference_fitness_within(
        edges,
        x0,
        y0,
        r,
        sectors,
        oriented.then_some(ORIENTATION_TOLERANCE),
    )
}

/// [`circumference_fitness`] with the orientation tolerance given, in bins of
/// 360° / [`ORIENTATION_BINS`] (`None`: plain E(x, y), any direction).
pub fn circumference_fitness_within(
    edges: &EdgeMap,
    x0: f32,
    y0: f32,
    r: f32,
    sectors: usize,
    tolerance: Option<u8>,
) -> (f32, f32) {
    let oriented = tolerance.is_some();
    let tolerance = tolerance.unwrap_or(0);
    let n = sample_count(r);
    let sectors = sectors.min(MAX_SECTORS).min(n);
    if oriented && sectors == 0 {
        if let Some(f) = oriented_fitness_inside(edges, x0, y0, r, n, tolerance) {
            return (f, 1.0);
        }
    }
    // Rotate (cos, sin) by 2π/N_s per sample instead of calling sin/cos N_s times; the f64
    // recurrence drifts by < 1e-12 over a few thousand steps.
    let (ds, dc) = (std::f64::consts::TAU / n as f64).sin_cos();
    let (mut c, mut s) = (1.0f64, 0.0f64);
    let (r64, x64, y64) = (f64::from(r), f64::from(x0), f64::from(y0));
    // The outward radius of sample i has angle 2πi/N_s, i.e. direction bin ⌊BINS · i / N_s⌋;
    // tracked in 16.16 fixed point to avoid a division per sample.
    let bins = ORIENTATION_BINS as u8;
    let bin_step = (u64::from(ORIENTATION_BINS) << 16) / n as u64;
    let mut bin_acc = 0u64;
    // hits[0]: gradient outward (the circle darker inside), hits[1]: inward; a plain hit counts
    // in both.
    let mut hits = [0usize; 2];
    let mut per_sector = [[0u32; 3]; MAX_SECTORS];
    let near = |d: u8| d.min(bins - d) <= tolerance;
    for i in 0..n {
        let (x, y) = ((x64 + r64 * c) as f32, (y64 + r64 * s) as f32);
        let hit = if oriented {
            let bin = ((bin_acc >> 16) % u64::from(ORIENTATION_BINS)) as u8;
            match edges.direction_offset(x, y, bin) {
                Some(d) => [near(d), near(d.wrapping_add(bins / 2) % bins)],
                None => [false, false],
            }
        } else {
            let e = edges.is_edge(x, y);
            [e, e]
        };
        bin_acc += bin_step;
        hits[0] += usize::from(hit[0]);
        hits[1] += usize::from(hit[1]);
        if sectors > 0 {
            let k = i * sectors / n;
            per_sector[k][0] += u32::from(hit[0]);
            per_sector[k][1] += u32::from(hit[1]);
            per_sector[k][2] += 1;
        }
        (c, s) = (c * dc - s * ds, s * dc + c * ds);
    }
    // A circle of the image has one polarity all round (a disc brighter or darker than what
    // surrounds it); count the better one.
    let side = usize::from(hits[1] > hits[0]);
    let completeness = if sectors > 0 {
        let full = per_sector[..sectors]
            .iter()
            .filter(|t| 2 * t[side] >= t[2])
            .count();
        full as f32 / sectors as f32
    } else {
        1.0
    };
    (hits[side] as f32 / n as f32, completeness)
}

/// The oriented fitness of [`circumference_fitness_within`] without sectors, for a circle
/// whose samples all fall inside the image (`None` otherwise, or for a tolerance of half a turn
/// or more): the same samples, pixels and counts, without the per-sample bounds tests.
#[multiversion(targets("x86_64+avx2"))]
fn oriented_fitness_inside(
    edges: &EdgeMap,
    x0: f32,
    y0: f32,
    r: f32,
    n: usize,
    tolerance: u8,
) -> Option<f32> {
    let (r64, x64, y64) = (f64::from(r), f64::from(x0), f64::from(y0));
    let (w, h) = (f64::from(edges.width()), f64::from(edges.height()));
    // Every sample lies within r (+ the recurrence's drift, < 1e-9 px) of the centre, so with
    // the centre at least r from each border, `x + 0.5` is in [0.5 − ε, w − 0.5 + ε] and its
    // truncation is a column of the image (likewise rows); NaN fails these tests.
    let inside =
        x64 - r64 >= 0.0 && x64 + r64 <= w - 1.0 && y64 - r64 >= 0.0 && y64 + r64 <= h - 1.0;
    let bins = ORIENTATION_BINS as u8;
    if !inside || tolerance >= bins / 2 {
        return None;
    }
    let mask = edges.mask_bytes();
    let width = edges.width() as usize;
    let (mut out, mut inward) = (0u32, 0u32);
    let mut count = |m: u8, bin: u8| {
        // The edge's direction bin minus the sample's, modulo the bins: near 0 for a gradient
        // pointing outward, near half a turn for one pointing inward.
        let d = m.wrapping_sub(1).wrapping_sub(bin) & (bins - 1);
        let edge = m != 0;
        out += u32::from(edge & (d <= tolerance || d >= bins - tolerance));
        inward += u32::from(edge & (d.abs_diff(bins / 2) <= tolerance));
    };
    let pixel = |c: f64, s: f64| {
        let (x, y) = ((x64 + r64 * c) as f32, (y64 + r64 * s) as f32);
        (y + 0.5) as i32 as usize * width + (x + 0.5) as i32 as usize
    };
    // For images below 2^22 px a side and 2^31 pixels, the same indices on i32 lanes with the
    // truncations done by `floor_small` (the samples' `x + 0.5` lie in (0, 2^22), see
    // `inside`), a loop without float-to-integer range checks that vectorises.
    let small = edges.width() < 1 << 22
        && edges.height() < 1 << 22
        && width * edges.height() as usize <= i32::MAX as usize;
    let width32 = edges.width() as i32;
    let pixel32 = |c: f64, s: f64| {
        let (x, y) = ((x64 + r64 * c) as f32, (y64 + r64 * s) as f32);
        floor_small(y + 0.5) * width32 + floor_small(x + 0.5)
    };
    match rotation_table(n) {
        Some(table) if small => {
            // Per block of samples: the pixel indices, their mask bytes, then the counts (the
            // first and last loops vectorise).
            const BLOCK: usize = 64;
            let mut index = [0i32; BLOCK];
            let mut bytes = [0u8; BLOCK];
            let blocks = table.cos.chunks(BLOCK).zip(table.sin.chunks(BLOCK));
            for ((cs, ss), bs) in blocks.zip(table.bin.chunks(BLOCK)) {
                for ((o, &c), &s) in index.iter_mut().zip(cs).zip(ss) {
                    *o = pixel32(c, s);
                }
                for (b, &i) in bytes.iter_mut().zip(&index) {
                    *b = mask.get(i as usize).copied().unwrap_or(0);
                }
                let (mut o, mut n) = (0u8, 0u8);
                for (&m, &bin) in bytes.iter().zip(bs) {
                    let d = m.wrapping_sub(1).wrapping_sub(bin) & (bins - 1);
                    let edge = m != 0;
                    o += u8::from(edge & ((d <= tolerance) | (d >= bins - tolerance)));
                    n += u8::from(edge & (d.abs_diff(bins / 2) <= tolerance));
                }
                out += u32::from(o);
                inward += u32::from(n);
            }
        }
        Some(table) => {
            // Pixel indices of a block of samples first (a loop without lookups), then their
            // mask bytes.
            const BLOCK: usize = 64;
            let mut index = [0usize; BLOCK];
            let blocks = table.cos.chunks(BLOCK).zip(table.sin.chunks(BLOCK));
            for ((cs, ss), bs) in blocks.zip(table.bin.chunks(BLOCK)) {
                for ((o, &c), &s) in index.iter_mut().zip(cs).zip(ss) {
                    *o = pixel(c, s);
                }
                for (&i, &bin) in index.iter().zip(bs) {
                    count(mask.get(i).copied().unwrap_or(0), bin);
                }
            }
        }
        None => {
            let bin_step = (u64::from(ORIENTATION_BINS) << 16) / n as u64;
            let mut bin_acc = 0u64;
            let (ds, dc) = (std::f64::consts::TAU / n as f64).sin_cos();
            let (mut c, mut s) = (1.0f64, 0.0f64);
            for _ in 0..n {
                let bin = (bin_acc >> 16) as u8 & (bins - 1);
                count(mask.get(pixel(c, s)).copied().unwrap_or(0), bin);
                bin_acc += bin_step;
                (c, s) = (c * dc - s * ds, s * dc + c * ds);
            }
        }
    }
    Some(out.max(inward) as f32 / n as f32)
}

/// ⌊v⌋ for v in [0, 2^22] (what `v as i32` gives there), by float additions and bit
/// operations only: adding 2^23 rounds v to the nearest integer n, which the sum's low
/// mantissa bits hold; n − 1 when that rounded up.
#[inline(always)]
fn floor_small(v: f32) -> i32 {
    const MAGIC: f32 = 8_388_608.0;
    let r = v + MAGIC;
    let n = r.to_bits() as i32 - MAGIC.to_bits() as i32;
    n - i32::from(r - MAGIC > v)
}

/// Largest sample count (a radius of about 80 px) whose unit-circle tables are kept.
const TABLE_MAX: usize = 512;

/// Per sample count n ≤ [`TABLE_MAX`], the (cos, sin) sequence of
/// [`circumference_fitness_within`]'s rotation recurrence and each sample's direction bin,
/// computed once per process: the values depend on n alone, so a table gives the recurrence's
/// samples without its chain of dependent multiplications (at most ~2 MB over every n).
/// [`curved_fitness`] takes its samples from the same tables.
static ROTATIONS: [OnceLock<Rotation>; TABLE_MAX + 1] = [const { OnceLock::new() }; TABLE_MAX + 1];

/// The samples of one sample count: unit-circle cosines and sines, and direction bins.
struct Rotation {
    cos: Box<[f64]>,
    sin: Box<[f64]>,
    bin: Box<[u8]>,
}

/// Every sample count ≤ this has its table in [`ROTATIONS`] (see [`prepare_tables`]).
static PREPARED: AtomicUsize = AtomicUsize::new(0);

/// Build the tables of every sample count of a circle of radius at most `r_max` now, in one
/// go (about 1 ms for radii up to 68 px, once per process), rather than one by one as a search
/// first meets each radius: a detection then costs the same from the second call of a process
/// on, instead of paying for new radii over its first few dozen images. Later calls with no
/// larger radius cost one atomic load.
pub(crate) fn prepare_tables(r_max: f32) {
    let n_max = if r_max.is_finite() {
        sample_count(r_max.max(0.0)).min(TABLE_MAX)
    } else {
        TABLE_MAX
    };
    if PREPARED.load(Ordering::Acquire) >= n_max {
        return;
    }
    for n in 16..=n_max {
        rotation_table(n);
    }
    PREPARED.fetch_max(n_max, Ordering::AcqRel);
}

fn rotation_table(n: usize) -> Option<&'static Rotation> {
    let cell = ROTATIONS.get(n)?;
    Some(cell.get_or_init(|| {
        let (ds, dc) = (std::f64::consts::TAU / n as f64).sin_cos();
        let (mut c, mut s) = (1.0f64, 0.0f64);
        let (mut cos, mut sin) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            cos.push(c);
            sin.push(s);
            (c, s) = (c * dc - s * ds, s * dc + c * ds);
        }
        // As the recurrence's loop tracks it: ⌊BINS · i / n⌋ in 16.16 fixed point.
        let bin_step = (u64::from(ORIENTATION_BINS) << 16) / n.max(1) as u64;
        let bin = (0..n as u64)
            .map(|i| ((i * bin_step) >> 16) as u8 & (ORIENTATION_BINS as u8 - 1))
            .collect();
        Rotation {
            cos: cos.into(),
            sin: sin.into(),
            bin,
        }
    }))
}

/// [`circumference_fitness_within`] that does not count support from straight edges: each run
/// of consecutive oriented hits is kept only if the edge it lies on turns with the circle.
///
/// Along an arc of the circle the edge pixels' gradient direction (from `gradients`, exact,
/// not binned) rotates with the circle's normal; along a straight edge tangent to the circle —
/// a side of an occluder, a rectangle the circle is inscribed in — it stays fixed while the
/// circle's normal rotates through the contact. So for each run spanning at least
/// [`STRAIGHT_RUN_SPAN`] of the circle, the slope of (edge direction − circle normal) against
/// the sample angle is fitted: about 0 on an arc, about −1 on a straight edge; a run whose edge
/// turns less than half as fast as the circle (slope < −0.5) is dropped. Shorter runs cannot be
/// told from a line and count as hits. `tolerance` is in bins as for
/// [`circumference_fitness_within`]; `None` (unoriented) gives that function's result.
pub fn curved_fitness(
    edges: &EdgeMap,
    gradients: &Gradients,
    (x0, y0, r): (f32, f32, f32),
    sectors: usize,
    tolerance: Option<u8>,
) -> (f32, f32) {
    let Some(tolerance) = tolerance else {
        return circumference_fitness_within(edges, x0, y0, r, sectors, None);
    };
    if gradients.width() != edges.width() || gradients.height() != edges.height() {
        return circumference_fitness_within(edges, x0, y0, r, sectors, Some(tolerance));
    }
    let n = sample_count(r);
    let sectors = sectors.min(MAX_SECTORS).min(n);
    let bins = ORIENTATION_BINS as u8;
    let near = |d: u8| d.min(bins - d) <= tolerance;
    let step = std::f64::consts::TAU / n as f64;
    // Per sample: the hit pixel (if any) for each polarity.
    let mut hit: Vec<[Option<usize>; 2]> = Vec::with_capacity(n);
    let mut count = [0usize; 2];
    let table = rotation_table(n);
    for i in 0..n {
        let (cos, sin) = match table {
            Some(t) => (t.cos[i], t.sin[i]),
            None => {
                let t = step * i as f64;
                (t.cos(), t.sin())
            }
        };
        let (x, y) = (
            (f64::from(x0) + f64::from(r) * cos) as f32,
            (f64::from(y0) + f64::from(r) * sin) as f32,
        );
        let bin = ((i as u64 * u64::from(ORIENTATION_BINS) / n as u64)
            % u64::from(ORIENTATION_BINS)) as u8;
        let h = match (edges.direction_offset(x, y, bin), edges.pixel_index(x, y)) {
            (Some(d), Some(p)) => [
                near(d).then_some(p),
                near(d.wrapping_add(bins / 2) % bins).then_some(p),
            ],
            _ => [None, None],
        };
        count[0] += usize::from(h[0].is_some());
        count[1] += usize::from(h[1].is_some());
        hit.push(h);
    }
    let side = usize::from(count[1] > count[0]);
    let mut keep: Vec<bool> = hit.iter().map(|h| h[side].is_some()).collect();
    // Runs, starting after a miss so none wraps across the start (a full ring is one arc).
    if let Some(start) = keep.iter().position(|k| !k) {
        let min_len = (f64::from(STRAIGHT_RUN_SPAN) / step).ceil() as usize;
        let mut i = 0;
        while i < n {
            let at = (start + i) % n;
            if !keep[at] {
                i += 1;
                continue;
            }
            let mut len = 0;
            while i + len < n && keep[(start + i + len) % n] {
                len += 1;
            }
            if len >= min_len.max(4) {
                // Least-squares slope of the unwrapped angle offset against the sample angle.
                let normal_offset = if side == 0 { 0.0 } else { std::f64::consts::PI };
                let mut prev: Option<f64> = None;
                let (mut st, mut sd, mut stt, mut std_) = (0.0, 0.0, 0.0, 0.0);
                for j in 0..len {
                    let k = (start + i + j) % n;
                    let p = hit[k][side].unwrap_or(0);
                    let (gx, gy) = (f64::from(gradients.gx()[p]), f64::from(gradients.gy()[p]));
                    let theta = step * (i + j) as f64;
                    let mut d = gy.atan2(gx) - (step * k as f64 + normal_offset);
                    d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    if let Some(q) = prev {
                        // Unwrap against the previous sample (offsets move by < π per sample).
                        d = q + (d - q + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                            - std::f64::consts::PI;
                    }
                    prev = Some(d);
                    st += theta;
                    sd += d;
                    stt += theta * theta;
                    std_ += theta * d;
                }
                let m = len as f64;
                let var = stt - st * st / m;
                let slope = if var > 0.0 {
                    (std_ - st * sd / m) / var
                } else {
                    0.0
                };
                if slope < -0.5 {
                    for j in 0..len {
                        keep[(start + i + j) % n] = false;
                    }
                }
            }
            i += len;
        }
    }
    let kept = keep.iter().filter(|k| **k).count();
    let completeness = if sectors > 0 {
        let mut per = [[0u32; 2]; MAX_SECTORS];
        for (i, k) in keep.iter().enumerate() {
            let s = i * sectors / n;
            per[s][0] += u32::from(*k);
            per[s][1] += 1;
        }
        per[..sectors].iter().filter(|t| 2 * t[0] >= t[1]).count() as f32 / sectors as f32
    } else {
        1.0
    };
    (kept as f32 / n as f32, completeness)
}

/// Shortest run of hits, as an angle of the circle in radians, whose straightness
/// [`curved_fitness`] judges (15°): a straight edge touches a circle of radius R over about
/// 2·√(1/R) rad on a one-pixel ridge, more than this for every R below ~60 px.
pub const STRAIGHT_RUN_SPAN: f32 = 0.26;

/// Orientation tolerance of an oriented hit in the GA's fitness, in bins of 360°/128: 3 bins,
/// i.e. the edge's gradient is within about 8–10° of the radial direction. Tight on purpose: a
/// straight edge tangent to a candidate then supports it over ±8° of arc at most, whatever its
/// length, so circles inscribed in an occluder's rectangle (three or four such tangents) no
/// longer outscore a real arc of 40 % of a rim. The GA only needs enough hits to find a
/// candidate, which the rims of the benchmark's noisy subsets and of `coins` still give.
pub const ORIENTATION_TOLERANCE: u8 = 3;

/// Most arcs [`circumference_fitness`] splits a circle into for its completeness.
pub const MAX_SECTORS: usize = 64;

/// A sub-pixel edge point: the Sobel magnitude peak along the pixel's dominant gradient axis,
/// located by a parabola through three magnitudes (Devernay's along-axis variant of Canny's
/// non-maximum suppression). `None` when the pixel is not a local maximum along that axis.
#[inline]
fn subpixel_edge(g: &Gradients, x: i32, y: i32) -> Option<(f32, f32)> {
    let i = y as usize * g.width() as usize + x as usize;
    let (gx, gy) = (g.gx()[i], g.gy()[i]);
    let (dx, dy) = if gx.unsigned_abs() >= gy.unsigned_abs() {
        (1, 0)
    } else {
        (0, 1)
    };
    let m0 = g.magnitude(x, y);
    let mm = g.magnitude(x - dx, y - dy);
    let mp = g.magnitude(x + dx, y + dy);
    if !(m0 > mm && m0 >= mp) {
        return None;
    }
    let denom = mm - 2.0 * m0 + mp;
    let t = if denom < 0.0 {
        0.5 * (mm - mp) / denom
    } else {
        0.0
    };
    let t = t.clamp(-0.5, 0.5);
    Some((x as f32 + t * dx as f32, y as f32 + t * dy as f32))
}

/// Least-squares refinement of a circle (beyond the paper): the sub-pixel edge points of V within
/// `band` px of the circle, fitted by Gauss–Newton on the geometric distance, twice — the second
/// time with a 1 px band around the first fit to shed outliers. `None` when fewer than 8 points
/// support the circle or the fit does not converge.
pub fn refine(
    edges: &EdgeMap,
    gradients: &Gradients,
    circle: (f32, f32, f32),
    band: f32,
) -> Option<(f32, f32, f32)> {
    refine_with(
        edges,
        gradients,
        circle,
        band,
        &mut SubpixelCache::default(),
    )
}

/// The sub-pixel edge points ([`subpixel_edge`]) of an edge map's points, computed on first
/// use: they depend only on the gradients and the point, so every refinement on one edge map
/// can share them. Valid for one edge map as it is (its point indices).
#[derive(Debug, Default)]
pub(crate) struct SubpixelCache {
    /// Per point of V: `None` not yet computed, `Some(None)` not a local maximum.
    points: Vec<Option<Option<(f32, f32)>>>,
}

impl SubpixelCache {
    #[inline]
    fn get(&mut self, gradients: &Gradients, i: usize, x: f32, y: f32) -> Option<(f32, f32)> {
        if self.points.len() <= i {
            self.points.resize(i + 1, None);
        }
        *self.points[i].get_or_insert_with(|| subpixel_edge(gradients, x as i32, y as i32))
    }
}

/// [`refine`] with the sub-pixel points of `edges` taken from (and added to) `cache`.
pub(crate) fn refine_with(
    edges: &EdgeMap,
    gradients: &Gradients,
    (x0, y0, r): (f32, f32, f32),
    band: f32,
    cache: &mut SubpixelCache,
) -> Option<(f32, f32, f32)> {
    let mut circle = (f64::from(x0), f64::from(y0), f64::from(r));
    let mut points: Vec<(f64, f64)> = Vec::new();
    // The first pass's points of V within its reach of its circle that have a sub-pixel
    // point, in V's order (see `covered` below).
    let mut near: Vec<u32> = Vec::new();
    let mut previous: Option<((f64, f64, f64), f64)> = None;
    for pass_band in [f64::from(band), 1.0] {
        points.clear();
        let (cx, cy, cr) = circle;
        // A point whose squared distance lies clearly outside [(cr − reach)², (cr + reach)²]
        // fails the exact test below; the squared test skips its square root (the margin
        // covers the rounding of both).
        let reach = pass_band + 1.0;
        let outer = (cr + reach) * (1.0 + 1e-9);
        let inner = (cr - reach) * (1.0 - 1e-9);
        let (outer2, inner2) = (
            outer * outer,
            if inner > 0.0 { inner * inner } else { -1.0 },
        );
        // A point within `reach` of this circle lies within `reach` + |Δcentre| + |Δr| of the
        // previous pass's circle; when that is inside the previous pass's reach (with a margin
        // for rounding), this pass's points are among the previous pass's `near` ones, which
        // are visited instead of V (in the same order, with the same tests).
        let covered = previous.is_some_and(|((px, py, pr), previous_reach)| {
            let moved = (cx - px).hypot(cy - py) + (cr - pr).abs();
            reach + moved <= previous_reach - 1e-6 * (1.0 + cr.abs() + cx.abs() + cy.abs())
        });
        let scan: Vec<u32> = if covered {
            std::mem::take(&mut near)
        } else {
            // V is in row-major order (see `EdgeMap`), so the points within `reach` of this
            // circle lie in one run of V's rows; a pixel more each way keeps every point the
            // tests below can accept, whatever the rounding.
            let ys = edges.ys();
            let (top, bottom) = (cy - cr - reach - 1.0, cy + cr + reach + 1.0);
            let lo = ys.partition_point(|&y| f64::from(y) < top);
            let hi = ys.partition_point(|&y| f64::from(y) <= bottom).max(lo);
            (lo as u32..hi as u32).collect()
        };
        let record = previous.is_none();
        for p in scan {
            let p = p as usize;
            let (x, y) = edges.point(p);
            let d2 = (f64::from(x) - cx).powi(2) + (f64::from(y) - cy).powi(2);
            if d2 > outer2 || d2 < inner2 {
                continue;
            }
            let d = d2.sqrt();
            if (d - cr).abs() > reach {
                continue;
            }
            if let Some((sx, sy)) = cache.get(gradients, p, x, y) {
                if record {
                    near.push(p as u32);
                }
                let (sx, sy) = (f64::from(sx), f64::from(sy));
                // Only edges running along the circle: gradient within ~26° of the radius
                // (this sheds the straight sides of occluders and clutter touching the circle).
                let i = y as usize * gradients.width() as usize + x as usize;
                let (gx, gy) = (f64::from(gradients.gx()[i]), f64::from(gradients.gy()[i]));
                let (rx, ry) = (sx - cx, sy - cy);
                let dot = gx * rx + gy * ry;
                if dot * dot < 0.8 * (gx * gx + gy * gy) * (rx * rx + ry * ry) {
                    continue;
                }
                let d = ((sx - cx).powi(2) + (sy - cy).powi(2)).sqrt();
                if (d - cr).abs() <= pass_band {
                    points.push((sx, sy));
                }
            }
        }
        if points.len() < 8 {
            return None;
        }
        previous = Some((circle, reach));
        circle = fit_circle(&points, circle)?;
    }
    let (a, b, rr) = circle;
    Some((a as f32, b as f32, rr as f32))
}

/// Gauss–Newton on Σ (|p_i − c| − r)², from `start`.
fn fit_circle(points: &[(f64, f64)], start: (f64, f64, f64)) -> Option<(f64, f64, f64)> {
    let (mut a, mut b, mut r) = start;
    for _ in 0..20 {
        // Normal equations JᵀJ δ = −Jᵀres with J rows (−(x−a)/d, −(y−b)/d, −1).
        let mut jtj = [[0.0f64; 3]; 3];
        let mut jtr = [0.0f64; 3];
        for &(x, y) in points {
            let (dx, dy) = (x - a, y - b);
            let d = (dx * dx + dy * dy).sqrt().max(1e-12);
            let j = [-dx / d, -dy / d, -1.0];
            let res = d - r;
            for p in 0..3 {
                jtr[p] += j[p] * res;
                for q in 0..3 {
                    jtj[p][q] += j[p] * j[q];
                }
            }
        }
        let delta = solve3(jtj, [-jtr[0], -jtr[1], -jtr[2]])?;
        a += delta[0];
        b += delta[1];
        r += delta[2];
        if !(a.is_finite() && b.is_finite() && r.is_finite()) || r <= 0.0 {
            return None;
        }
        if delta.iter().map(|d| d.abs()).fold(0.0, f64::max) < 1e-7 {
            break;
        }
    }
    Some((a, b, r))
}

/// Solve a 3×3 system by Cramer's rule; `None` when it is singular.
fn solve3(m: [[f64; 3]; 3], v: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(&m);
    if d.abs() < 1e-12 {
        return None;
    }
    let mut out = [0.0; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let mut mc = m;
        for r in 0..3 {
            mc[r][c] = v[r];
        }
        *o = det3(&mc) / d;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_through_matches_eqs_12_to_15() {
        let (x0, y0, r) = (37.25f32, -12.5f32, 9.75f32);
        let p = |t: f32| (x0 + r * t.cos(), y0 + r * t.sin());
        let (a, b, rr) = circle_through(p(0.3), p(2.0), p(4.4)).unwrap();
        assert!((a - x0).abs() < 1e-3 && (b - y0).abs() < 1e-3 && (rr - r).abs() < 1e-3);
        assert!(circle_through((1.0, 1.0), (1.0, 1.0), (5.0, 2.0)).is_none());
    }

    #[test]
    fn floor_small_is_truncation_on_its_range() {
        // Every integer k up to 2^22 with its neighbouring floats, and a fine grid below 4096.
        let check = |v: f32| assert_eq!(floor_small(v), v as i32, "{v}");
        for k in 0..=(1u32 << 22) {
            let v = k as f32;
            check(v);
            check(f32::from_bits(v.to_bits() + 1));
            if k > 0 {
                check(f32::from_bits(v.to_bits() - 1));
                check(v - 0.5);
            }
        }
        for i in 0..(4096 * 1024) {
            check(i as f32 / 1024.0);
        }
    }

    #[test]
    fn gauss_newton_recovers_a_circle() {
        let pts: Vec<_> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.1;
                (3.0 + 20.0 * t.cos(), -4.0 + 20.0 * t.sin())
            })
            .collect();
        let (a, b, r) = fit_circle(&pts, (5.0, -3.0, 18.0)).unwrap();
        assert!((a - 3.0).abs() < 1e-6 && (b + 4.0).abs() < 1e-6 && (r - 20.0).abs() < 1e-6);
    }
}
