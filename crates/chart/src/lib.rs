//! The look of every softvision plot: the font its text is drawn with, and the one line chart
//! the CLI, `fuzzy` and XidooBot share.
//!
//! **The font.** plotters can draw text two ways: its `ttf` feature asks the system for fonts
//! through fontconfig and freetype (system libraries, and their development files at build time),
//! its `ab_glyph` feature draws with fonts the program registers. softvision uses the second, with
//! DejaVu Sans embedded here, so a build needs nothing beyond a Rust and C toolchain and every
//! machine draws the same pixels. Every function that draws text with plotters calls
//! [`register`] first and names the family [`FAMILY`]; text in a family nobody registered fails
//! with plotters' `FontUnavailable`.
//!
//! **The line chart.** [`draw_png`] draws [`Panel`]s of [`Line`]s stacked in one PNG, with axes
//! from 0 to the data's maximum, a legend and the font registered, so a plot is its data and
//! labels, not forty lines of plotters set-up.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("chart-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let error: Vec<(f64, f64)> = (0..50).map(|k| (k as f64 * 0.25, 12.0 * (-0.3 * k as f64).exp())).collect();
//! let panel = chart::Panel::new("Step response", "time (s)", "|error| (px)")
//!     .line(chart::Line::new("fuzzy", error, (200, 30, 40)))
//!     .line(chart::Line::horizontal("paper: 12.00 px", 12.0, 12.25, (90, 90, 90)));
//! chart::draw_png(&dir.join("step.png"), 800, 450, &[panel])?;
//! assert!(std::fs::metadata(dir.join("step.png"))?.len() > 1000);
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use plotters::style::FontStyle;
use std::sync::Once;

mod line;
pub use line::{draw_png, Error, Line, Panel};

/// The family name plots use for their text (plotters' conventional default family name, so
/// `("sans-serif", size)` tuples written before this crate keep working).
pub const FAMILY: &str = "sans-serif";

/// DejaVu Sans 2.37, unmodified (licence: `fonts/LICENSE-DejaVu`). It covers the text plots
/// print: Latin, Greek (α, σ), degrees, dashes, arrows, and the maths signs (≤, ±, ×).
const DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Registers the embedded font as [`FAMILY`] for every style (bold and italic text fall back
/// to the regular face: the font is shipped once, not four times). Idempotent and thread-safe.
pub fn register() {
    static REGISTERED: Once = Once::new();
    REGISTERED.call_once(|| {
        // The bytes are a constant parsed by the test below, so this cannot fail at run time;
        // were it to, text would report `FontUnavailable` where it is drawn, not panic here.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    fn dark_pixels(text: &str, family: &str) -> Result<usize, String> {
        let mut pixels = vec![255u8; 300 * 60 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (300, 60)).into_drawing_area();
            root.draw_text(text, &(family, 24).into_font().color(&BLACK), (5, 15))
                .map_err(|e| e.to_string())?;
        }
        Ok(pixels.iter().filter(|&&v| v < 128).count())
    }

    #[test]
    fn the_embedded_font_parses() {
        assert!(
            plotters::style::register_font("chart-font-test", FontStyle::Normal, DEJAVU_SANS)
                .is_ok()
        );
    }

    #[test]
    fn registered_text_draws_pixels_in_every_style() {
        register();
        register(); // a second call is harmless
        assert!(dark_pixels("Fig. 9 — α ≤ 4 px, 90°", FAMILY).unwrap() > 100);
        let bold = ("sans-serif", 24, FontStyle::Bold)
            .into_font()
            .color(&BLACK);
        let mut pixels = vec![255u8; 300 * 60 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (300, 60)).into_drawing_area();
            root.draw_text("bold", &bold, (5, 15)).unwrap();
        }
        assert!(pixels.iter().any(|&v| v < 128));
    }

    #[test]
    fn an_unregistered_family_is_an_error_not_a_blank() {
        assert!(dark_pixels("x", "no-such-family").is_err());
    }
}
