//! Pixel rectangles: regions of interest, search windows and bounding boxes.
//!
//! Coordinates follow the workspace's convention (OpenCV's and scikit-image's): pixel centres at
//! integer coordinates, so pixel `(x, y)` covers `[x − ½, x + ½] × [y − ½, y + ½]`, and the
//! rectangle `Rect::new(x, y, w, h)` spans `[x − ½, x + w − ½]` with its centre at
//! `x + (w − 1) / 2`.

use crate::Error;
use serde::{Deserialize, Serialize};
use std::fmt;

/// An axis-aligned rectangle of whole pixels: columns `x .. x + width`, rows `y .. y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl fmt::Display for Rect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "(x={}, y={}, w={}, h={})",
            self.x, self.y, self.width, self.height
        )
    }
}

impl Rect {
    /// The rectangle at `(x, y)` of size `width × height`.
    pub const fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        Self {
            x,
            y,
            width,
            height,
        }
    }

    /// The whole `width × height` frame.
    pub const fn frame(width: u32, height: u32) -> Self {
        Self::new(0, 0, width, height)
    }

    /// Number of pixels covered.
    pub fn area(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// True when it covers no pixel.
    pub fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// One past the right column.
    pub fn right(&self) -> u64 {
        u64::from(self.x) + u64::from(self.width)
    }

    /// One past the bottom row.
    pub fn bottom(&self) -> u64 {
        u64::from(self.y) + u64::from(self.height)
    }

    /// Column of the rectangle's centre: `x + (width − 1) / 2` (pixel centres at integers).
    pub fn center_x(&self) -> f32 {
        self.x as f32 + (self.width as f32 - 1.0) / 2.0
    }

    /// Row of the rectangle's centre: `y + (height − 1) / 2`.
    pub fn center_y(&self) -> f32 {
        self.y as f32 + (self.height as f32 - 1.0) / 2.0
    }

    /// Checks that this is a usable region of interest in a `width × height` frame: not empty
    /// and entirely inside.
    pub fn check_inside(&self, width: u32, height: u32) -> Result<(), Error> {
        if self.is_empty() {
            return Err(Error::EmptyRoi { roi: *self });
        }
        if self.right() > u64::from(width) || self.bottom() > u64::from(height) {
            return Err(Error::RoiOutsideFrame {
                roi: *self,
                width,
                height,
            });
        }
        Ok(())
    }

    /// The pixels from column `round(cx − hx)` to column `round(cx + hx)` (both included) and
    /// likewise for rows: the rectangle centred on `(cx, cy)` with half-extents `(hx, hy)`,
    /// clipped to a `width × height` frame. Non-finite inputs give the whole frame (the safe
    /// search window).
    ///
    /// ```
    /// use fuzzy_color::Rect;
    /// let r = Rect::around(40.0, 60.0, 10.0, 10.0, 100, 100);
    /// assert_eq!(r, Rect::new(30, 50, 21, 21));
    /// assert_eq!((r.center_x(), r.center_y()), (40.0, 60.0));
    /// ```
    pub fn around(cx: f32, cy: f32, hx: f32, hy: f32, width: u32, height: u32) -> Self {
        if !(cx.is_finite() && cy.is_finite() && hx.is_finite() && hy.is_finite()) {
            return Self::frame(width, height);
        }
        // First column in, one past the last: pixel centres at integers.
        let clip = |v: f32, max: u32| v.clamp(0.0, max as f32) as u32;
        let x0 = clip((cx - hx).round(), width);
        let x1 = clip((cx + hx).round() + 1.0, width);
        let y0 = clip((cy - hy).round(), height);
        let y1 = clip((cy + hy).round() + 1.0, height);
        Self::new(x0, y0, x1 - x0, y1 - y0)
    }
}
