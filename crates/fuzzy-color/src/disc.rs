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
//!
//! Where background of the target's colours passes the cut as densely as the target beside
//! it (a ginger ball on ginger fur), the count of cut pixels does not tell them apart; the
//! count of *solid* pixels does ([`densest_solid_disc`]): the target is a solid area that
//! varies smoothly, textured background passes the cut in specks and varies sharply.

use crate::Rect;

/// Buffers [`disc_centre`] and [`densest_solid_disc`] reuse from call to call (a tracker keeps
/// one).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Row prefix sums of the mask over the pixels the candidate discs can touch.
    prefix: Vec<u32>,
    /// Half-width of each row of the disc.
    half: Vec<i64>,
    /// Which pixels of the window are solid (see [`densest_solid_disc`]).
    solid: Vec<bool>,
}

/// The disc of `radius` that holds the most *solid* pixels of the cut in `window`, among
/// every integer centre of the window: its centre (refined to sub-pixel by a parabola on each
/// axis) and how many solid pixels it holds. `mask` (a row-major buffer `width` pixels wide,
/// non-zero on the cut) and `rgb` (the frame, 3 bytes a pixel, same layout) must be valid over
/// `window`; pixels outside it count as not solid. Of equal counts, the centre nearest `prefer`
/// wins. `None` when no disc holds a solid pixel or the inputs are not usable (a non-finite or
/// non-positive radius or position, an empty window, buffers too short for it).
///
/// A pixel is solid when it and its four neighbours pass the cut and, with `smooth` given, its
/// RGB differs from its right and lower neighbours' by at most `smooth` (L1 over the three
/// channels). A target is a solid area of its colours that varies smoothly (shading, sensor
/// noise); background of near colours that is textured (fur, foliage, grain) passes the cut in
/// specks and strands and varies sharply from pixel to pixel. So the densest disc of solid
/// pixels is the target even where the cut about it is as dense as the target's own.
///
/// Candidates are evaluated on a grid of step `radius / 4` (at least 1), then the best is
/// climbed to the best integer centre by its eight neighbours; the counts come from row prefix
/// sums of the solid pixels, each candidate costing one subtraction per row of the disc. (The
/// counts change slowly on the scale of the radius. Measured on the 32 real-scene sequences of
/// BENCHMARKS.md: a step of `radius / 8` gave the same goals and means within 0.02 px at 1.8×
/// the time of a contaminated frame.)
#[allow(clippy::too_many_arguments)]
pub(crate) fn densest_solid_disc(
    mask: &[u8],
    rgb: &[u8],
    smooth: Option<u32>,
    width: usize,
    window: Rect,
    radius: f32,
    prefer: (f32, f32),
    scratch: &mut Scratch,
) -> Option<((f32, f32), u32)> {
    let sane = |v: f32| v.is_finite() && v.abs() < 1e7;
    if !(sane(radius) && radius >= 1.0 && sane(prefer.0) && sane(prefer.1)) || window.is_empty() {
        return None;
    }
    let (w, h) = (window.width as usize, window.height as usize);
    let (wx, wy) = (window.x as usize, window.y as usize);
    let end = (wy + h).checked_mul(width)?;
    if window.right() > width as u64 || end > mask.len() || end.checked_mul(3)? > rgb.len() {
        return None;
    }
    let Scratch {
        prefix,
        half,
        solid,
    } = scratch;
    // The frame index of window pixel (x, y); in range by the checks above.
    let at = |x: usize, y: usize| (wy + y) * width + wx + x;
    let cut = |i: usize| mask[i] != 0;
    let l1 = |i: usize, j: usize| -> u32 {
        let (a, b) = (&rgb[3 * i..3 * i + 3], &rgb[3 * j..3 * j + 3]);
        a.iter()
            .zip(b)
            .map(|(&p, &q)| u32::from(p.abs_diff(q)))
            .sum()
    };
    solid.clear();
    solid.resize(w * h, false);
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let i = at(x, y);
            solid[y * w + x] = cut(i)
                && cut(i - 1)
                && cut(i + 1)
                && cut(i - width)
                && cut(i + width)
                && smooth.is_none_or(|t| l1(i, i + 1) <= t && l1(i, i + width) <= t);
        }
    }
    let pw = w + 1;
    prefix.clear();
    prefix.resize(pw * h, 0);
    for (y, row) in solid.chunks_exact(w).enumerate() {
        let p = &mut prefix[y * pw..(y + 1) * pw];
        let mut run = 0u32;
        for (slot, &s) in p[1..].iter_mut().zip(row) {
            run += u32::from(s);
            *slot = run;
        }
    }
    // A disc wider than the window cannot be placed in it meaningfully; its rows stay bounded.
    let radius = radius.min(w.max(h) as f32);
    let rr = radius.floor() as i64;
    half.clear();
    half.extend((0..=2 * rr).map(|k| {
        let dy = (k - rr) as f32;
        (radius * radius - dy * dy).max(0.0).sqrt().floor() as i64
    }));
    let (wi, hi) = (w as i64, h as i64);
    // The solid pixels of the disc centred on window pixel (x, y), clipped to the window.
    let count = |x: i64, y: i64| -> u32 {
        let mut total = 0u32;
        for (k, &hw) in half.iter().enumerate() {
            let row = y + k as i64 - rr;
            if !(0..hi).contains(&row) {
                continue;
            }
            let (a, b) = ((x - hw).clamp(0, wi), (x + hw + 1).clamp(0, wi));
            let p = &prefix[row as usize * pw..];
            total += p[b as usize] - p[a as usize];
        }
        total
    };
    let (px, py) = (prefer.0 - wx as f32, prefer.1 - wy as f32);
    let dist = |x: i64, y: i64| (x as f32 - px).powi(2) + (y as f32 - py).powi(2);
    let step = ((radius / 4.0) as usize).max(1);
    let mut best: Option<(u32, i64, i64)> = None;
    for y in (0..hi).step_by(step) {
        for x in (0..wi).step_by(step) {
            let c = count(x, y);
            let better =
                best.is_none_or(|(bc, bx, by)| c > bc || (c == bc && dist(x, y) < dist(bx, by)));
            if better {
                best = Some((c, x, y));
            }
        }
    }
    let (mut bc, mut bx, mut by) = best?;
    // Climb from the grid's best to the best integer centre (each move gains a pixel, so the
    // climb ends).
    loop {
        let mut moved = false;
        for (dx, dy) in NEIGHBOURS {
            let (x, y) = (bx + dx, by + dy);
            if (0..wi).contains(&x) && (0..hi).contains(&y) {
                let c = count(x, y);
                if c > bc {
                    (bc, bx, by, moved) = (c, x, y, true);
                }
            }
        }
        if !moved {
            break;
        }
    }
    if bc == 0 {
        return None;
    }
    // A parabola through the best and its two neighbours on an axis (a neighbour outside the
    // window counts what its disc holds inside).
    let vertex = |m: u32, p: u32| {
        let (m, c, p) = (m as f32, bc as f32, p as f32);
        let curve = m - 2.0 * c + p;
        if curve < 0.0 {
            (0.5 * (m - p) / curve).clamp(-0.5, 0.5)
        } else {
            0.0
        }
    };
    let dx = vertex(count(bx - 1, by), count(bx + 1, by));
    let dy = vertex(count(bx, by - 1), count(bx, by + 1));
    Some(((wx as f32 + bx as f32 + dx, wy as f32 + by as f32 + dy), bc))
}

/// Largest `reach` (candidate offsets each way) [`disc_centre`] takes; the counts of one call
/// live in a stack array of this side.
pub(crate) const MAX_REACH: i64 = 12;

/// The eight neighbours of a pixel, as (dx, dy), in row order.
const NEIGHBOURS: [(i64, i64); 8] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (-1, 0),
    (1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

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
    let Scratch { prefix, half, .. } = scratch;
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
        for (dx, dy) in NEIGHBOURS {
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

    /// A disc of the cut beside a larger area that passes the cut densely too, but in strands
    /// (every third column out) or with sharp pixel-to-pixel changes of colour: the densest
    /// solid disc is the disc.
    #[test]
    fn the_densest_solid_disc_is_the_target_not_textured_background_as_dense() {
        let (w, h) = (120usize, 80usize);
        let mut m = disc_mask(w, h, (40.0, 40.0), 10.0);
        let mut rgb = vec![100u8; 3 * w * h];
        for y in 10..70 {
            for x in 52..110 {
                let i = y * w + x;
                // Strands: two columns in, one out, on the left half; a checkerboard of two
                // colours 60 levels apart (all passing the cut) on the right half.
                if x < 80 {
                    m[i] = if x % 3 == 2 { 0 } else { 255 };
                } else {
                    m[i] = 255;
                    let v = if (x + y) % 2 == 0 { 70 } else { 130 };
                    rgb[3 * i..3 * i + 3].fill(v);
                }
            }
        }
        let mut s = Scratch::default();
        let frame = Rect::frame(w as u32, h as u32);
        let (c, n) =
            densest_solid_disc(&m, &rgb, Some(20), w, frame, 9.5, (60.0, 40.0), &mut s).unwrap();
        assert!(
            (c.0 - 40.0).abs() <= 0.5 && (c.1 - 40.0).abs() <= 0.5,
            "{c:?}"
        );
        // The solid pixels: the disc's interior (its rim's four-neighbours fall outside).
        assert!((200..=320).contains(&n), "{n}");
        // Without the smoothness test the checkerboard is solid, and larger.
        let (c, _) =
            densest_solid_disc(&m, &rgb, None, w, frame, 9.5, (60.0, 40.0), &mut s).unwrap();
        assert!(c.0 > 85.0, "{c:?}");
    }

    #[test]
    fn solid_disc_search_refuses_bad_input_without_panicking() {
        let (w, h) = (40usize, 30usize);
        let m = disc_mask(w, h, (20.0, 15.0), 8.0);
        let rgb = vec![0u8; 3 * w * h];
        let mut s = Scratch::default();
        let frame = Rect::frame(w as u32, h as u32);
        let c = densest_solid_disc(&m, &rgb, Some(3), w, frame, 7.5, (0.0, 0.0), &mut s);
        assert!(c.is_some_and(|((x, y), _)| (x - 20.0).abs() < 1e-3 && (y - 15.0).abs() < 1e-3));
        // Each bad input alone: a mask or pixels of the wrong length, a NaN or sub-pixel radius,
        // a window past the frame or empty.
        let empty_mask = [0u8; 1200];
        let bad: [(&[u8], &[u8], Rect, f32); 7] = [
            (&empty_mask, &rgb, frame, 7.5),
            (&m, &rgb, frame, f32::NAN),
            (&m, &rgb, frame, 0.5),
            (&m, &rgb[..10], frame, 7.5),
            (&m[..100], &rgb, frame, 7.5),
            (&m, &rgb, Rect::new(0, 0, 41, 30), 7.5),
            (&m, &rgb, Rect::new(5, 5, 0, 3), 7.5),
        ];
        for (k, (mask, pixels, window, radius)) in bad.into_iter().enumerate() {
            let found =
                densest_solid_disc(mask, pixels, None, w, window, radius, (0.0, 0.0), &mut s);
            assert_eq!(found, None, "case {k}");
        }
        // A huge radius and far-off preference: bounded, no panic.
        let _ = densest_solid_disc(&m, &rgb, None, w, frame, 1e6, (-1e6, 1e6), &mut s);
        let small = Rect::new(3, 3, 2, 2);
        let _ = densest_solid_disc(&m, &rgb, None, w, small, 5.0, (4.0, 4.0), &mut s);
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
