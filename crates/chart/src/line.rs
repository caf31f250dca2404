//! Line charts: [`Panel`]s of [`Line`]s, drawn stacked into one PNG by [`draw_png`].

use std::fmt;
use std::path::{Path, PathBuf};

/// One line of a [`Panel`]: its legend name, its points, colour and stroke width.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The legend entry; an empty name has none.
    pub name: String,
    /// `(x, y)` points in order; points with a non-finite coordinate are skipped.
    pub points: Vec<(f64, f64)>,
    /// sRGB colour.
    pub color: (u8, u8, u8),
    /// Stroke width in pixels (2 unless changed).
    pub width: u32,
    /// Whether each point is also drawn as a dot (off unless changed).
    pub markers: bool,
}

impl Line {
    /// A line through `points`, 2 px wide, no markers.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, color: (u8, u8, u8)) -> Self {
        Self {
            name: name.into(),
            points,
            color,
            width: 2,
            markers: false,
        }
    }

    /// A 1 px reference level at `y` from x = 0 to `x_end` (a paper's figure, a bound).
    pub fn horizontal(name: impl Into<String>, y: f64, x_end: f64, color: (u8, u8, u8)) -> Self {
        Self::new(name, vec![(0.0, y), (x_end, y)], color).width(1)
    }

    /// The stroke width, pixels.
    #[must_use]
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// Draw each point as a dot as well.
    #[must_use]
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }
}

/// One chart: a title, axis labels and lines. Both axes start at 0; each ends at the data's
/// maximum (y with 10 % headroom) unless set, and at 1 when there is no finite data.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The caption above the chart.
    pub title: String,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
    /// What is drawn, in order (later lines on top).
    pub lines: Vec<Line>,
    /// The x axis's end; `None`: the largest finite x.
    pub x_max: Option<f64>,
    /// The y axis's end; `None`: 1.1 × the largest finite y.
    pub y_max: Option<f64>,
}

impl Panel {
    /// An empty chart with its caption and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines: Vec::new(),
            x_max: None,
            y_max: None,
        }
    }

    /// Adds a line.
    #[must_use]
    pub fn line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }

    /// Fixes the x axis's end.
    #[must_use]
    pub fn x_max(mut self, x_max: f64) -> Self {
        self.x_max = Some(x_max);
        self
    }

    /// Fixes the y axis's end.
    #[must_use]
    pub fn y_max(mut self, y_max: f64) -> Self {
        self.y_max = Some(y_max);
        self
    }

    fn finite_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.lines
            .iter()
            .flat_map(|l| l.points.iter().copied())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    }

    /// The axes' ends: positive and finite whatever the data.
    fn extent(&self) -> (f64, f64) {
        let usable = |v: Option<f64>| v.filter(|v| v.is_finite() && *v > 0.0);
        let x = usable(self.x_max)
            .or_else(|| usable(Some(self.finite_points().map(|p| p.0).fold(0.0, f64::max))))
            .unwrap_or(1.0);
        let y = usable(self.y_max)
            .or_else(|| {
                usable(Some(
                    self.finite_points().map(|p| p.1).fold(0.0, f64::max) * 1.1,
                ))
            })
            .unwrap_or(1.0);
        (x, y)
    }
}

/// Why a chart or a label was not drawn: the file (if any) and plotters' (or the file system's)
/// reason.
#[derive(Debug)]
pub struct Error {
    path: Option<PathBuf>,
    message: String,
}

impl Error {
    /// The file that was to be written (`None` for text drawn into a buffer).
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(path) => write!(f, "cannot draw {}: {}", path.display(), self.message),
            None => write!(f, "cannot draw text: {}", self.message),
        }
    }
}

impl std::error::Error for Error {}

/// Draws black text into an RGB8 buffer of `size` (width, height) pixels, each label at its
/// top-left `(x, y)`, `font_px` high, in the embedded font: captions on a contact sheet or an
/// overlay. Text past the edges is clipped.
///
/// # Errors
/// When `pixels` does not hold `size` RGB pixels, or plotters cannot draw.
pub fn draw_text(
    pixels: &mut [u8],
    size: (u32, u32),
    labels: &[((i32, i32), &str)],
    font_px: u32,
) -> Result<(), Error> {
    use plotters::prelude::*;
    let fail = |message: String| Error {
        path: None,
        message,
    };
    let expected = u64::from(size.0) * u64::from(size.1) * 3;
    if pixels.len() as u64 != expected {
        return Err(fail(format!(
            "a {}x{} RGB buffer holds {expected} bytes, got {}",
            size.0,
            size.1,
            pixels.len()
        )));
    }
    crate::register();
    let mut draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
        let style = (crate::FAMILY, f64::from(font_px))
            .into_font()
            .color(&BLACK);
        for ((x, y), text) in labels {
            root.draw(&Text::new(*text, (*x, *y), style.clone()))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| fail(e.to_string()))
}

/// Draws `panels` stacked vertically into the PNG at `path`, each `width` × `panel_height`
/// pixels, white background, the embedded font ([`crate::register`] is called here).
///
/// # Errors
/// When `panels` is empty, a size is 0, or plotters cannot draw or write the file (a missing
/// directory, a full disk). Data never makes it fail: non-finite points are skipped.
pub fn draw_png(path: &Path, width: u32, panel_height: u32, panels: &[Panel]) -> Result<(), Error> {
    use plotters::prelude::*;
    let fail = |message: String| Error {
        path: Some(path.to_path_buf()),
        message,
    };
    if panels.is_empty() || width == 0 || panel_height == 0 {
        return Err(fail(format!(
            "nothing to draw ({} panels of {width}x{panel_height} px)",
            panels.len()
        )));
    }
    let height = u32::try_from(panels.len())
        .ok()
        .and_then(|n| n.checked_mul(panel_height))
        .ok_or_else(|| fail("the image would be too tall".into()))?;
    crate::register();
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        for (area, panel) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
            let (x_max, y_max) = panel.extent();
            let mut chart = ChartBuilder::on(area)
                .caption(panel.title.as_str(), (crate::FAMILY, 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0f64..x_max, 0f64..y_max)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style((crate::FAMILY, 14))
                .draw()?;
            for line in &panel.lines {
                let (r, g, b) = line.color;
                let color = RGBColor(r, g, b);
                let points: Vec<(f64, f64)> = line
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .collect();
                let series = chart.draw_series(LineSeries::new(
                    points.iter().copied(),
                    color.stroke_width(line.width),
                ))?;
                if !line.name.is_empty() {
                    series
                        .label(line.name.as_str())
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
                }
                if line.markers {
                    chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
                }
            }
            if panel.lines.iter().any(|l| !l.name.is_empty()) {
                chart
                    .configure_series_labels()
                    .label_font((crate::FAMILY, 14))
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| {
        // plotters reports a file it cannot write as the Debug text of its nested error
        // (`ImageError(IoError(Os { .. }))`); the OS's own reason, when opening the file
        // fails, reads as every other error does. Append mode: an existing file is untouched.
        match std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
        {
            Err(io) => fail(io.to_string()),
            Ok(_) => fail(e.to_string()),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("chart-test-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("chart.png")
    }

    #[test]
    fn draws_a_png_with_every_kind_of_line() {
        let path = temp("kinds");
        let panel = Panel::new("Fig. 9 — α ≤ 4 px", "radius (px)", "time (ms)")
            .line(
                Line::new(
                    "median",
                    vec![(10.0, 1.0), (20.0, 2.5), (40.0, 3.0)],
                    (40, 60, 200),
                )
                .markers(),
            )
            .line(Line::horizontal("bound", 4.0, 125.0, (90, 90, 90)))
            .line(Line::new(
                "",
                vec![(0.0, f64::NAN), (1.0, f64::INFINITY)],
                (0, 0, 0),
            ))
            .x_max(125.0);
        draw_png(&path, 640, 360, &[panel.clone(), panel]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }

    #[test]
    fn degenerate_data_gets_unit_axes() {
        let empty = Panel::new("t", "x", "y");
        assert_eq!(empty.extent(), (1.0, 1.0));
        let flat = Panel::new("t", "x", "y").line(Line::new("z", vec![(0.0, 0.0)], (0, 0, 0)));
        assert_eq!(flat.extent(), (1.0, 1.0));
        let bad = Panel::new("t", "x", "y").x_max(f64::NAN).y_max(-1.0);
        assert_eq!(bad.extent(), (1.0, 1.0));
        let data = Panel::new("t", "x", "y").line(Line::new("z", vec![(2.0, 10.0)], (0, 0, 0)));
        let (x, y) = data.extent();
        assert_eq!(x, 2.0);
        assert!((y - 11.0).abs() < 1e-12);
    }

    #[test]
    fn text_draws_into_a_buffer_and_a_wrong_buffer_is_an_error() {
        let mut pixels = vec![255u8; 120 * 40 * 3];
        draw_text(
            &mut pixels,
            (120, 40),
            &[((4, 4), "e = 0.02 px"), ((200, 200), "clipped")],
            15,
        )
        .unwrap();
        assert!(pixels.iter().any(|&v| v < 128));
        let e = draw_text(&mut pixels, (121, 40), &[((0, 0), "x")], 15).unwrap_err();
        assert!(e.to_string().contains("RGB buffer"), "{e}");
    }

    #[test]
    fn bad_requests_are_errors_naming_the_file() {
        let missing = Path::new("/nonexistent-dir/for/sure/chart.png");
        let e = draw_png(missing, 100, 100, &[Panel::new("t", "x", "y")]).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot draw /nonexistent-dir"),
            "{e}"
        );
        // The file system's reason, not plotters' nested Debug text.
        assert!(e.to_string().ends_with("(os error 2)"), "{e}");
        assert!(!e.to_string().contains("IoError"), "{e}");
        assert!(draw_png(&temp("none"), 100, 100, &[]).is_err());
        assert!(draw_png(&temp("zero"), 0, 100, &[Panel::new("t", "x", "y")]).is_err());
    }
}
