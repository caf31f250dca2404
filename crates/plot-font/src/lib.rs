//! The font softvision's plots draw their text with.
//!
//! plotters can draw text two ways: its `ttf` feature asks the system for fonts through
//! fontconfig and freetype (system libraries, and their development files at build time), its
//! `ab_glyph` feature draws with fonts the program registers. softvision uses the second, with
//! DejaVu Sans embedded here, so a build needs nothing beyond a Rust and C toolchain and every
//! machine draws the same pixels.
//!
//! Every function that draws text with plotters calls [`register`] first and names the family
//! [`FAMILY`]. Text in a family nobody registered fails with plotters' `FontUnavailable`.
//!
//! ```
//! use plotters::prelude::*;
//!
//! plot_font::register();
//! let mut pixels = vec![255u8; 200 * 60 * 3];
//! {
//!     let root = BitMapBackend::with_buffer(&mut pixels, (200, 60)).into_drawing_area();
//!     root.draw_text("Fig. 6 — 4 px", &(plot_font::FAMILY, 20).into_font().color(&BLACK), (5, 20))
//!         .unwrap();
//! }
//! assert!(pixels.iter().any(|&v| v < 128), "the text put dark pixels on the white canvas");
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use plotters::style::FontStyle;
use std::sync::Once;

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
            plotters::style::register_font("plot-font-test", FontStyle::Normal, DEJAVU_SANS)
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
