//! `softvision camera ADDR pan-tilt|position|home|stop|zoom`: an EVI-D30 over VISCA.

use super::output::{errln, outln};
use anyhow::{Context, Result};
use clap::{Args as ClapArgs, Subcommand};
use robot_io::Evid30;

/// Point a Sony EVI-D30: ADDR is a serial device / pty path, `tcp://host:port` (raw VISCA) or
/// `udp://host:port` (VISCA over IP).
#[derive(Debug, ClapArgs)]
#[command(allow_negative_numbers = true)]
pub(crate) struct Args {
    /// `/dev/ttyUSB1`, a pty path from `softvision emulate evi-d30`, `tcp://host:port`, or
    /// `udp://host:port` (VISCA over IP, port 52381 on Sony cameras).
    address: String,
    #[command(subcommand)]
    action: Action,
}

#[derive(Debug, Subcommand)]
enum Action {
    /// Move to PAN TILT degrees (pan −100…100 right positive, tilt −25…25 up positive) and wait.
    #[command(allow_negative_numbers = true)]
    PanTilt {
        /// Pan, degrees.
        pan: f64,
        /// Tilt, degrees.
        tilt: f64,
        /// Speed, deg/s, more than 0 and at most 80 (default: the maximum, 80 pan / 50 tilt;
        /// tilt never runs faster than 50).
        #[arg(long)]
        speed: Option<f64>,
    },
    /// Print pan and tilt in degrees.
    Position,
    /// Go to 0°, 0°.
    Home,
    /// Stop any motion at once.
    Stop,
    /// Zoom to a position 0 (wide) … 1023 (tele).
    Zoom {
        /// Zoom position, 0–1023.
        #[arg(value_parser = clap::value_parser!(u16).range(0..=1023))]
        position: u16,
    },
}

/// Checks `--speed` before any device is touched; warns when the camera cannot run it as given
/// (the D30's speed codes: pan 3.33 °/s steps, tilt 2.5 °/s steps up to 50 °/s).
fn check_speed(speed: Option<f64>) -> Result<()> {
    let Some(s) = speed else { return Ok(()) };
    let Ok((pan, tilt)) = Evid30::effective_speeds(speed) else {
        super::bad_input!(
            "--speed must be more than 0 and at most 80 deg/s (the EVI-D30's fastest pan), got {s}"
        );
    };
    if (tilt - s).abs() > 1.25 {
        let why = if s > tilt { "maximum" } else { "minimum" };
        errln!(
            "softvision: warning: tilt runs at {tilt:.1} deg/s, the EVI-D30's {why} (--speed {s})"
        );
    }
    if (pan - s).abs() > 5.0 / 3.0 {
        errln!(
            "softvision: warning: pan runs at {pan:.1} deg/s, the EVI-D30's minimum (--speed {s})"
        );
    }
    Ok(())
}

pub(crate) fn run(args: Args) -> Result<()> {
    if let Action::PanTilt { speed, .. } = &args.action {
        check_speed(*speed)?;
    }
    let mut cam = Evid30::open(&args.address)
        .with_context(|| format!("opening the camera at {}", args.address))?;
    match args.action {
        Action::PanTilt { pan, tilt, speed } => {
            cam.pan_tilt_absolute(pan, tilt, speed)?;
            let p = cam.position()?;
            outln!("pan {:.2}° tilt {:.2}°", p.pan_deg, p.tilt_deg)?;
        }
        Action::Position => {
            let p = cam.position()?;
            outln!("pan {:.2}° tilt {:.2}°", p.pan_deg, p.tilt_deg)?;
        }
        Action::Home => cam.home()?,
        Action::Stop => cam.stop()?,
        Action::Zoom { position } => {
            cam.zoom_to(position)?;
            outln!("zoom {}", cam.zoom_position()?)?;
        }
    }
    Ok(())
}
