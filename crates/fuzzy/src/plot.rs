//! Pictures (feature `plot`): a variable's membership functions, and an engine's control surface,
//! as PNG files drawn with plotters' bitmap backend (text in the font `softvision-chart` embeds).

use std::path::Path;

use plotters::prelude::*;

use crate::engine::Engine;
use crate::term::Term;
use crate::variable::NamedTerm;
use crate::Error;

fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::Plot {
        message: e.to_string(),
    }
}

fn finite_range(name: &str, minimum: f64, maximum: f64) -> Result<(f64, f64), Error> {
    if minimum.is_finite() && maximum.is_finite() && minimum < maximum {
        Ok((minimum, maximum))
    } else {
        Err(Error::Plot {
            message: format!("variable '{name}' needs a finite, non-empty range to be plotted"),
        })
    }
}

fn terms_of<'e>(engine: &'e Engine, variable: &str) -> Result<(&'e [NamedTerm], f64, f64), Error> {
    if let Some(v) = engine.inputs().iter().find(|v| v.name == variable) {
        return Ok((&v.terms, v.minimum, v.maximum));
    }
    if let Some(v) = engine.outputs().iter().find(|v| v.name == variable) {
        return Ok((&v.terms, v.minimum, v.maximum));
    }
    Err(Error::UnknownVariable {
        name: variable.to_string(),
        context: "plot".into(),
        known: engine
            .input_names()
            .into_iter()
            .chain(engine.output_names())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// Draws the membership functions of `variable` (an input or an output) to a PNG at `path`.
///
/// Constant (singleton) terms are drawn as stems of height 1; Linear and Function terms, which
/// depend on the engine's inputs rather than on `x`, are listed in the legend but not drawn.
pub fn plot_variable(engine: &Engine, variable: &str, path: &Path) -> Result<(), Error> {
    chart::register();
    let (terms, minimum, maximum) = terms_of(engine, variable)?;
    let (lo, hi) = finite_range(variable, minimum, maximum)?;
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    // the tallest term sets the y axis (heights may exceed 1)
    let top = terms
        .iter()
        .filter(|t| t.term.is_static() && !t.term.is_takagi_sugeno())
        .flat_map(|t| {
            (0..=200).map(move |k| t.term.membership_at(lo + (hi - lo) * k as f64 / 200.0))
        })
        .filter(|m| m.is_finite())
        .fold(1.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{} — {variable}", engine.name()),
            ("sans-serif", 24),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, 0.0..top * 1.1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(variable)
        .y_desc("membership")
        .draw()
        .map_err(plot_error)?;
    const SAMPLES: usize = 600;
    for (i, t) in terms.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points: Vec<(f64, f64)> = match t.term {
            Term::Constant { value } if value >= lo && value <= hi => {
                vec![(value, 0.0), (value, 1.0)]
            }
            Term::Constant { .. } | Term::Linear { .. } | Term::Function(_) => Vec::new(),
            ref shape => (0..=SAMPLES)
                .map(|k| {
                    let x = lo + (hi - lo) * k as f64 / SAMPLES as f64;
                    (x, shape.membership_at(x))
                })
                .collect(),
        };
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(plot_error)?
            .label(format!("{} ({})", t.name, t.term.type_name()))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}

/// Draws output `output` as a function of the inputs to a PNG at `path`: a colour map over the
/// first two inputs (others held at the middle of their ranges), or a curve for a one-input
/// engine. `resolution` points per axis; points where the output is NaN are left white.
pub fn plot_surface(
    engine: &Engine,
    output: &str,
    resolution: usize,
    path: &Path,
) -> Result<(), Error> {
    chart::register();
    let o = engine
        .output_index(output)
        .ok_or_else(|| Error::UnknownVariable {
            name: output.to_string(),
            context: "plot".into(),
            known: engine.output_names().join(", "),
        })?;
    let inputs = engine.inputs();
    if inputs.is_empty() {
        return Err(Error::Plot {
            message: "an engine without inputs has no surface".into(),
        });
    }
    let n = resolution.clamp(2, 400);
    let mut point: Vec<f64> = inputs
        .iter()
        .map(|v| 0.5 * (v.minimum + v.maximum))
        .collect();
    let mut state = engine.state();
    let mut eval = |p: &[f64]| -> Result<f64, Error> {
        state.reset();
        Ok(engine.evaluate(p, &mut state)?.outputs[o])
    };
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let (x0, x1) = finite_range(&inputs[0].name, inputs[0].minimum, inputs[0].maximum)?;
    if inputs.len() == 1 {
        let mut pts = Vec::with_capacity(n);
        for k in 0..n {
            point[0] = x0 + (x1 - x0) * k as f64 / (n - 1) as f64;
            pts.push((point[0], eval(&point)?));
        }
        let finite: Vec<f64> = pts.iter().map(|p| p.1).filter(|v| v.is_finite()).collect();
        let (y0, y1) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (y0, y1) = if y0 < y1 {
            (y0, y1)
        } else {
            (y0 - 1.0, y0 + 1.0)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{} — {output}", engine.name()), ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(inputs[0].name.as_str())
            .y_desc(output)
            .draw()
            .map_err(plot_error)?;
        chart
            .draw_series(LineSeries::new(
                pts.into_iter().filter(|p| p.1.is_finite()),
                BLUE.stroke_width(2),
            ))
            .map_err(plot_error)?;
        return root.present().map_err(plot_error);
    }
    let (y0, y1) = finite_range(&inputs[1].name, inputs[1].minimum, inputs[1].maximum)?;
    let mut grid = vec![f64::NAN; n * n];
    for j in 0..n {
        for i in 0..n {
            point[0] = x0 + (x1 - x0) * (i as f64 + 0.5) / n as f64;
            point[1] = y0 + (y1 - y0) * (j as f64 + 0.5) / n as f64;
            grid[j * n + i] = eval(&point)?;
        }
    }
    let (lo, hi) = grid
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{} — {output} from {lo:.3} (blue) to {hi:.3} (red)",
                engine.name()
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(inputs[0].name.as_str())
        .y_desc(inputs[1].name.as_str())
        .draw()
        .map_err(plot_error)?;
    let (dx, dy) = ((x1 - x0) / n as f64, (y1 - y0) / n as f64);
    chart
        .draw_series((0..n * n).filter(|k| grid[*k].is_finite()).map(|k| {
            let (i, j) = (k % n, k / n);
            let u = (grid[k] - lo) / span;
            let color = HSLColor(2.0 / 3.0 * (1.0 - u), 0.85, 0.5);
            let (cx, cy) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
            Rectangle::new([(cx, cy), (cx + dx, cy + dy)], color.filled())
        }))
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_pngs() {
        let dir = std::env::temp_dir().join(format!("fuzzy-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = crate::examples::paper_servo_controller().unwrap();
        for v in ["Error", "Velocity", "Correction"] {
            let p = dir.join(format!("{v}.png"));
            plot_variable(&e, v, &p).unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        }
        let p = dir.join("surface.png");
        plot_surface(&e, "Correction", 40, &p).unwrap();
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        assert!(plot_variable(&e, "Nope", &p).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
