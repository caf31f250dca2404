//! The target-sized disc that holds the most α-cut pixels (beyond the paper).
//!
//! The paper's position is the centroid of the α-cut region. On a real photograph that centroid
//! is pulled off the target two ways: pixels of near colours beside the target pass the cut at
//! its rim and join the region, and a shaded target passes the cut densely on its lit side and
//! sparsely on its dark side. Both shift the mean, not the region's extent. So the tracker
//! reports, as the target's centre, the position of a disc of the target's own radius that
//! covers the most cut pixels: a matched filter of the target's size run over the cut mask
//! near the centroid. Pixels more than a radius from it do not count at all, and every
//! covered pixel counts once whatever its density around it.
//!
//! The counts come from row prefix sums of the cut mask over the window that was classified,
//! so each candidate centre costs one subtraction per row of the disc. Candidates are the
//! integer positions within `reach` of the centroid; a unique best is refined to sub-pixel by
//! a parabola through its neighbours' counts on each axis, tied bests are averaged.

use crate::Rect;

/// Buffers [`disc_centre`] reuses from call to call (a tracker keeps one).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Row prefix sums of the mask over the pixels the candidate discs can touch.
    prefix: Vec<u32>,
    /// Half-width of each row of the disc.
    half: Vec<i64>,
}

/// Largest `reach` (candidate offsets each way) [`disc_centre`] takes; the counts of one call
/// live in a stack array of this side.
pub(crate) const MAX_REACH: i64 = 12;
const SIDE: usize = 2 * MAX_REACH as usize + 1;

/// The centre of the disc of `radius` that holds the most set pixels of `mask` (a row-major
/// buffer `width` pixels wide) inside `valid`, among integer centres within `reach` (clamped to
/// 1..=[`MAX_REACH`]) of `near` on each axis; pixels outside `valid` count as unset. `None`
/// when no candidate disc holds any pixel, or the inputs are not usable (a non-finite or
/// non-positive radius or position, an empty window).
///
/// `scratch` is grown as needed and reused across calls.
pub(crate) fn disc_centre(
    mask: &[u8],
    width: usize,
    valid: Rect,
    near: (f32, f32),
    radius: f32,
    reach: i64,
    scratch: &mut Scratch,
) -> Option<(f32, f32)> {
    // Positions beyond any frame are refused before they reach integer arithmetic.
    let sane = |v: f32| v.is_finite() && v.abs() < 1e7;
    if !(sane(radius) && radius >= 1.0 && sane(near.0) && sane(near.1)) || valid.is_empty() {
        return None;
    }
    let Scratch { prefix, half } = scratch;
    // A disc wider than the window cannot be placed in it meaningfully; its rows stay bounded.
    let radius = radius.min(valid.width.max(valid.height) as f32);
    let reach = reach.clamp(1, MAX_REACH);
    let rr = radius.floor() as i64;
    let (cx, cy) = (near.0.round() as i64, near.1.round() as i64);
    // The pixels any candidate disc can touch: a square whose pixels outside the window count
    // as unset, so no disc row needs clipping.
    let (bx0, by0) = (cx - reach - rr, cy - reach - rr);
    let n = (2 * (reach + rr) + 1) as usize;
    let (vx0, vx1) = (i64::from(valid.x), valid.right() as i64);
    let (vy0, vy1) = (i64::from(valid.y), valid.bottom() as i64);
    let (ax0, ax1) = (bx0.max(vx0), (bx0 + n as i64).min(vx1));
    let (ay0, ay1) = (by0.max(vy0), (by0 + n as i64).min(vy1));
    if ax0 >= ax1 || ay0 >= ay1 {
        return None;
    }
    let pw = n + 1;
    prefix.clear();
    prefix.resize(pw * n, 0);
    for y in ay0..ay1 {
        let start = y as usize * width + ax0 as usize;
        let row = mask.get(start..start + (ax1 - ax0) as usize)?;
        let p = &mut prefix[(y - by0) as usize * pw..][..pw];
        let first = (ax0 - bx0) as usize;
        let mut run = 0u32;
        for (slot, &v) in p[first + 1..].iter_mut().zip(row) {
            run += u32::from(v != 0);
            *slot = run;
        }
        // Past the window the sum stays.
        let last = first + row.len();
        p[last + 1..].fill(run);
    }
    // Each row of the disc as the prefix-sum columns it spans, relative to the centre.
    half.clear();
    half.extend((0..=2 * rr).map(|k| {
        let dy = (k - rr) as f32;
        (radius * radius - dy * dy).max(0.0).sqrt().floor() as i64
    }));
    // (x, y) within `reach` of (cx, cy): every index below lies inside the square.
    let count = |x: i64, y: i64| -> u32 {
        let (x, y) = ((x - bx0) as usize, (y - rr - by0) as usize);
        let mut total = 0u32;
        for (k, &h) in half.iter().enumerate() {
            let p = &prefix[(y + k) * pw..];
            let h = h as usize;
            total += p[x + h + 1] - p[x - h];
        }
        total
    };
    // Counts of the candidates evaluated so far (`u32::MAX`: not yet).
    let mut memo = [[u32::MAX; SIDE]; SIDE];
    let side = 2 * reach + 1;
    let mut eval = |ox: i64, oy: i64| -> Option<u32> {
        let (i, j) = (oy + reach, ox + reach);
        if !(0..side).contains(&i) || !(0..side).contains(&j) {
            return None;
        }
        let slot = &mut memo[i as usize][j as usize];
        if *slot == u32::MAX {
            *slot = count(cx + ox, cy + oy);
        }
        Some(*slot)
    };
    // The counts are the cut convolved with the disc: smooth, so a climb from the centroid in
    // halving steps reaches the best, and the pixels about it (all evaluated by the last step) are compared.
    let (mut at, mut here) = ((0i64, 0i64), eval(0, 0)?);
    let mut step = (reach / 2).max(1);
    loop {
        let mut next = None;
        for (dx, dy) in [
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ] {
            let cand = (at.0 + dx * step, at.1 + dy * step);
            if let Some(c) = eval(cand.0, cand.1) {
                if c > here && next.is_none_or(|(_, b)| c > b) {
                    next = Some((cand, c));
                }
            }
        }
        match next {
            Some((cand, c)) => (at, here) = (cand, c),
            None if step > 1 => step /= 2,
            None => break,
        }
    }
    let (mut best, mut ties, mut sum) = (0u32, 0u32, (0i64, 0i64));
    for oy in at.1 - 1..=at.1 + 1 {
        for ox in at.0 - 1..=at.0 + 1 {
            let Some(c) = eval(ox, oy) else { continue };
            if c > best {
                (best, ties, sum) = (c, 1, (ox, oy));
            } else if c == best && c > 0 {
                ties += 1;
                sum = (sum.0 + ox, sum.1 + oy);
            }
        }
    }
    if best == 0 {
        return None;
    }
    if ties > 1 {
        let t = ties as f32;
        return Some((cx as f32 + sum.0 as f32 / t, cy as f32 + sum.1 as f32 / t));
    }
    // A parabola through the best and its two neighbours on an axis (the best is a strict
    // maximum, so the curvature is negative unless a neighbour is outside the reach).
    let vertex = |m: Option<u32>, p: Option<u32>| match (m, p) {
        (Some(m), Some(p)) => {
            let (m, c, p) = (m as f32, best as f32, p as f32);
            let curve = m - 2.0 * c + p;
            if curve < 0.0 {
                (0.5 * (m - p) / curve).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        }
        _ => 0.0,
    };
    let (bx, by) = sum;
    let dx = vertex(eval(bx - 1, by), eval(bx + 1, by));
    let dy = vertex(eval(bx, by - 1), eval(bx, by + 1));
    Some(((cx + bx) as f32 + dx, (cy + by) as f32 + dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc_mask(w: usize, h: usize, c: (f32, f32), r: f32) -> Vec<u8> {
        let mut m = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                if (x as f32 - c.0).hypot(y as f32 - c.1) <= r {
                    m[y * w + x] = 255;
                }
            }
        }
        m
    }

    #[test]
    fn finds_a_disc_beside_a_blob_that_pulls_the_centroid() {
        let (w, h) = (120, 100);
        let mut m = disc_mask(w, h, (50.0, 50.0), 15.0);
        // A block of near colours touching the disc's right side.
        for y in 40..60 {
            for x in 64..80 {
                m[y * w + x] = 255;
            }
        }
        let mut scratch = Scratch::default();
        let (x, y) = disc_centre(
            &m,
            w,
            Rect::frame(120, 100),
            (56.0, 50.0),
            14.5,
            8,
            &mut scratch,
        )
        .unwrap();
        assert!(
            (x - 50.0).abs() <= 1.0 && (y - 50.0).abs() <= 0.5,
            "{x} {y}"
        );
    }

    #[test]
    fn a_symmetric_disc_gives_its_centre_exactly() {
        let (w, h) = (80, 60);
        let m = disc_mask(w, h, (30.0, 25.0), 10.0);
        let mut scratch = Scratch::default();
        for near in [(30.0, 25.0), (33.0, 22.0), (26.4, 27.6)] {
            let c = disc_centre(&m, w, Rect::frame(80, 60), near, 9.5, 6, &mut scratch).unwrap();
            assert!(
                (c.0 - 30.0).abs() < 1e-4 && (c.1 - 25.0).abs() < 1e-4,
                "{near:?}: {c:?}"
            );
        }
    }

    #[test]
    fn pixels_outside_the_window_do_not_count_and_bad_input_is_none() {
        let (w, h) = (80, 60);
        let m = disc_mask(w, h, (30.0, 25.0), 10.0);
        let mut s = Scratch::default();
        assert_eq!(
            disc_centre(
                &m,
                w,
                Rect::new(60, 0, 20, 60),
                (65.0, 25.0),
                9.5,
                4,
                &mut s
            ),
            None
        );
        assert_eq!(
            disc_centre(&m, w, Rect::frame(80, 60), (f32::NAN, 1.0), 9.5, 4, &mut s),
            None
        );
        assert_eq!(
            disc_centre(&m, w, Rect::frame(80, 60), (30.0, 25.0), 0.5, 4, &mut s),
            None
        );
        assert_eq!(
            disc_centre(&m, w, Rect::new(0, 0, 0, 5), (30.0, 25.0), 9.5, 4, &mut s),
            None
        );
        // Far outside the frame, a huge radius: no panic.
        let _ = disc_centre(&m, w, Rect::frame(80, 60), (1e9, -1e9), 1e9, 99, &mut s);
        let _ = disc_centre(
            &m[..100],
            w,
            Rect::frame(80, 60),
            (30.0, 25.0),
            9.5,
            4,
            &mut s,
        );
    }
}
