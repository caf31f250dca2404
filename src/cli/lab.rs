//! `softvision lab IMAGE`: the sRGB → CIELab kernel on a file.

use super::output::outln;
use std::path::PathBuf;

/// Arguments of `softvision lab`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Image file (PNG, JPEG, BMP or TIFF; the format is read from the file's content).
    image: PathBuf,
    /// Print the statistics as one JSON object.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    let img = super::open_image(&args.image)?.to_rgb8();
    let lab = softvision::fuzzy_color::srgb_to_lab_parallel(&img);
    let n = (lab.width() as usize * lab.height() as usize).max(1) as f64;
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    let mut sum = [0f64; 3];
    for p in lab.pixels() {
        for c in 0..3 {
            min[c] = min[c].min(p.0[c]);
            max[c] = max[c].max(p.0[c]);
            sum[c] += f64::from(p.0[c]);
        }
    }
    let mean = sum.map(|s| s / n);
    if args.json {
        let v = serde_json::json!({
            "width": lab.width(), "height": lab.height(),
            "mean": mean, "min": min, "max": max,
        });
        outln!("{v}")?;
    } else {
        outln!("{}x{} pixels", lab.width(), lab.height())?;
        for (c, name) in ["L", "a", "b"].iter().enumerate() {
            outln!(
                "{name}: mean {:8.3}  min {:8.3}  max {:8.3}",
                mean[c],
                min[c],
                max[c]
            )?;
        }
    }
    Ok(())
}
