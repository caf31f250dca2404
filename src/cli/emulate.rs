//! `softvision emulate p3at|evi-d30`: serve a software robot or camera until interrupted.

use super::output::{errln, outln};
use anyhow::{Context, Result};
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
        /// Stop after this many seconds of real time (default: run until interrupted).
        #[arg(long, allow_negative_numbers = true)]
        seconds: Option<f64>,
        /// Run the emulator clock this many times faster than real time (0–1000; SIP cycle,
        /// watchdog and motion follow it, a client's 500 ms keep-alive does not: above 4×
        /// raise --watchdog-ms or set it to 0).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        time_scale: f64,
    },
    /// A Sony EVI-D30 pan-tilt camera speaking VISCA (a pty, raw TCP, or VISCA over IP).
    EviD30 {
        /// Serve on a new pseudo-terminal (the default; its path is printed).
        #[arg(long, conflicts_with_all = ["tcp", "udp"])]
        pty: bool,
        /// Listen on this TCP address instead (raw VISCA bytes).
        #[arg(long, conflicts_with = "udp")]
        tcp: Option<String>,
        /// Listen on this UDP address instead, speaking Sony's VISCA over IP (8-byte header,
        /// sequence numbers; Sony cameras use port 52381).
        #[arg(long)]
        udp: Option<String>,
        /// Stop after this many seconds of real time (default: run until interrupted).
        #[arg(long, allow_negative_numbers = true)]
        seconds: Option<f64>,
        /// Run the emulator clock this many times faster than real time (0–1000).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        time_scale: f64,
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

fn check_seconds(seconds: Option<f64>) -> Result<()> {
    match seconds {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            super::bad_input!("--seconds must be a positive number of seconds, got {s}")
        }
        _ => Ok(()),
    }
}

fn check_time_scale(scale: f64) -> Result<()> {
    if !(scale.is_finite() && (0.0..=1000.0).contains(&scale)) {
        super::bad_input!("--time-scale must be 0 (paused) to 1000, got {scale}");
    }
    Ok(())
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
            time_scale,
        } => {
            check_seconds(seconds)?;
            check_time_scale(time_scale)?;
            let Some(params) = RobotParams::for_subtype(&subtype) else {
                super::bad_input!("--subtype must be p3at or p3at-sh, got {subtype:?}");
            };
            if !(room_mm.is_finite() && room_mm >= 0.0) {
                super::bad_input!("--room-mm must be a non-negative number of mm, got {room_mm}");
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
            emu.set_time_scale(time_scale)?;
            outln!("{}", emu.address())?;
            errln!(
                "P3-AT emulator ({subtype}) serving on {}; Ctrl-C stops it",
                emu.address()
            );
            run_for(seconds, || {
                let t = emu.truth();
                errln!("x {:.0} mm, y {:.0} mm, th {:.1}°, v {:.0} mm/s, w {:.1}°/s, motors {}, session {}",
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
            udp,
            seconds,
            time_scale,
        } => {
            check_seconds(seconds)?;
            check_time_scale(time_scale)?;
            let emu = match (tcp, udp) {
                (Some(addr), _) => Evid30Emulator::serve_tcp(&addr, CameraConfig::default())
                    .with_context(|| format!("listening on {addr}"))?,
                (None, Some(addr)) => Evid30Emulator::serve_udp(&addr, CameraConfig::default())
                    .with_context(|| format!("listening on udp {addr}"))?,
                (None, None) => {
                    Evid30Emulator::serve_pty(CameraConfig::default()).context("opening a pty")?
                }
            };
            emu.set_time_scale(time_scale)?;
            outln!("{}", emu.address())?;
            errln!(
                "EVI-D30 emulator serving on {}; Ctrl-C stops it",
                emu.address()
            );
            run_for(seconds, || {
                let t = emu.truth();
                errln!(
                    "pan {:.2}°, tilt {:.2}°, zoom {:.0}",
                    t.pan_deg,
                    t.tilt_deg,
                    t.zoom
                );
            });
        }
    }
    Ok(())
}
