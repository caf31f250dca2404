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

/// Why a chart was not drawn: the file and plotters' (or the file system's) reason.
#[derive(Debug)]
pub struct Error {
    path: PathBuf,
    message: String,
}

impl Error {
    /// The file that was to be written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot draw {}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for Error {}

/// Draws `panels` stacked vertically into the PNG at `path`, each `width` × `panel_height`
/// pixels, white background, the embedded font ([`crate::register`] is called here).
///
/// # Errors
/// When `panels` is empty, a size is 0, or plotters cannot draw or write the file (a missing
/// directory, a full disk). Data never makes it fail: non-finite points are skipped.
pub fn draw_png(path: &Path, width: u32, panel_height: u32, panels: &[Panel]) -> Result<(), Error> {
    use plotters::prelude::*;
    let fail = |message: String| Error {
        path: path.to_path_buf(),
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
    draw().map_err(|e| fail(e.to_string()))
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
    fn bad_requests_are_errors_naming_the_file() {
        let missing = Path::new("/nonexistent-dir/for/sure/chart.png");
        let e = draw_png(missing, 100, 100, &[Panel::new("t", "x", "y")]).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot draw /nonexistent-dir"),
            "{e}"
        );
        assert!(draw_png(&temp("none"), 100, 100, &[]).is_err());
        assert!(draw_png(&temp("zero"), 0, 100, &[Panel::new("t", "x", "y")]).is_err());
    }
}
