//! `softvision emulate p3at|evi-d30`: serve a software robot or camera until interrupted.

use anyhow::{bail, Context, Result};
use clap::{Args as ClapArgs, Subcommand};
use robot_io::arcos::params::RobotParams;
use robot_io::sim::{CameraConfig, EmulatorConfig, Evid30Emulator, P3atEmulator, World};
use std::time::{Duration, Instant};

/// Emulate a device so clients (ours, ARIA programs, pyvisca, …) can connect without hardware.
#[derive(Debug, ClapArgs)]
pub(crate) struct Args {
    #[command(subcommand)]
    device: Device,
}

#[derive(Debug, Subcommand)]
enum Device {
    /// A Pioneer P3-AT speaking ARCOS (TCP like MobileSim, or a pty).
    P3at {
        /// Listen on this TCP address.
        #[arg(long, default_value = "127.0.0.1:8101", conflicts_with = "pty")]
        tcp: String,
        /// Serve on a new pseudo-terminal instead (its path is printed).
        #[arg(long)]
        pty: bool,
        /// "p3at" (0.465 mm/count, as MobileSim) or "p3at-sh" (1 mm/count).
        #[arg(long, default_value = "p3at")]
        subtype: String,
        /// Robot watchdog, ms (0 disables it).
        #[arg(long, default_value_t = 2000)]
        watchdog_ms: u16,
        /// Side of the square walled room centred on the start, mm (0 = no walls).
        #[arg(long, default_value_t = 10000.0)]
        room_mm: f64,
        /// Stop after this many seconds (default: run until interrupted).
        #[arg(long)]
        seconds: Option<f64>,
    },
    /// A Sony EVI-D30 pan-tilt camera speaking VISCA (a pty, or raw TCP).
    EviD30 {
        /// Serve on a new pseudo-terminal (the default; its path is printed).
        #[arg(long, conflicts_with = "tcp")]
        pty: bool,
        /// Listen on this TCP address instead.
        #[arg(long)]
        tcp: Option<String>,
        /// Stop after this many seconds (default: run until interrupted).
        #[arg(long)]
        seconds: Option<f64>,
    },
}

fn run_for(seconds: Option<f64>, mut report: impl FnMut()) {
    let started = Instant::now();
    let mut last = Instant::now();
    loop {
        if seconds.is_some_and(|s| started.elapsed().as_secs_f64() >= s) {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
        if last.elapsed() >= Duration::from_secs(5) {
            report();
            last = Instant::now();
        }
    }
}

pub(crate) fn run(args: Args) -> Result<()> {
    match args.device {
        Device::P3at {
            tcp,
            pty,
            subtype,
            watchdog_ms,
            room_mm,
            seconds,
        } => {
            let Some(params) = RobotParams::for_subtype(&subtype) else {
                bail!("--subtype must be p3at or p3at-sh, got {subtype:?}");
            };
            if !(room_mm.is_finite() && room_mm >= 0.0) {
                bail!("--room-mm must be a non-negative number of mm, got {room_mm}");
            }
            let cfg = EmulatorConfig {
                params,
                watchdog_ms,
                world: if room_mm == 0.0 {
                    World::empty()
                } else {
                    World::room(room_mm, room_mm)
                },
                ..EmulatorConfig::default()
            };
            let emu = if pty {
                P3atEmulator::serve_pty(cfg).context("opening a pty")?
            } else {
                P3atEmulator::serve_tcp(&tcp, cfg).with_context(|| format!("listening on {tcp}"))?
            };
            println!("{}", emu.address());
            eprintln!(
                "P3-AT emulator ({subtype}) serving on {}; Ctrl-C stops it",
                emu.address()
            );
            run_for(seconds, || {
                let t = emu.truth();
                eprintln!(
                    "x {:.0} mm, y {:.0} mm, th {:.1}°, v {:.0} mm/s, w {:.1}°/s, motors {}, session {}",
                    t.x_mm,
                    t.y_mm,
                    t.theta_deg,
                    t.velocity_mm_s,
                    t.rotational_velocity_deg_s,
                    if t.motors_enabled { "on" } else { "off" },
                    if t.session_open { "open" } else { "closed" }
                );
            });
        }
        Device::EviD30 {
            pty: _,
            tcp,
            seconds,
        } => {
            let emu = match tcp {
                Some(addr) => Evid30Emulator::serve_tcp(&addr, CameraConfig::default())
                    .with_context(|| format!("listening on {addr}"))?,
                None => {
                    Evid30Emulator::serve_pty(CameraConfig::default()).context("opening a pty")?
                }
            };
            println!("{}", emu.address());
            eprintln!(
                "EVI-D30 emulator serving on {}; Ctrl-C stops it",
                emu.address()
            );
            run_for(seconds, || {
                let p = emu.position();
                eprintln!("pan {:.2}°, tilt {:.2}°", p.pan_deg, p.tilt_deg);
            });
        }
    }
    Ok(())
}
