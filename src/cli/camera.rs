//! `softvision camera ADDR pan-tilt|position|home|stop|zoom`: an EVI-D30 over VISCA.

use anyhow::{Context, Result};
use clap::{Args as ClapArgs, Subcommand};
use robot_io::Evid30;

/// Point a Sony EVI-D30: ADDR is a serial device / pty path or `tcp://host:port`.
#[derive(Debug, ClapArgs)]
#[command(allow_negative_numbers = true)]
pub(crate) struct Args {
    /// `/dev/ttyUSB1`, a pty path from `softvision emulate evi-d30`, or `tcp://host:port`.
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
        /// Speed, deg/s (default: maximum, 80 pan / 50 tilt).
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
        /// Zoom position.
        position: u16,
    },
}

pub(crate) fn run(args: Args) -> Result<()> {
    let mut cam = Evid30::open(&args.address)
        .with_context(|| format!("opening the camera at {}", args.address))?;
    match args.action {
        Action::PanTilt { pan, tilt, speed } => {
            cam.pan_tilt_absolute(pan, tilt, speed)?;
            let p = cam.position()?;
            println!("pan {:.2}° tilt {:.2}°", p.pan_deg, p.tilt_deg);
        }
        Action::Position => {
            let p = cam.position()?;
            println!("pan {:.2}° tilt {:.2}°", p.pan_deg, p.tilt_deg);
        }
        Action::Home => cam.home()?,
        Action::Stop => cam.stop()?,
        Action::Zoom { position } => {
            cam.zoom_to(position)?;
            println!("zoom {}", cam.zoom_position()?);
        }
    }
    Ok(())
}
