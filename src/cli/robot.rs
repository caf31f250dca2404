//! `softvision robot status|drive ADDR`: talk to a P3-AT (or MobileSim, or our emulator).

use super::output::outln;
use anyhow::{Context, Result};
use clap::{Args as ClapArgs, Subcommand};
use robot_io::{P3at, P3atConfig};
use std::time::{Duration, Instant};

/// Drive a Pioneer P3-AT over ARCOS: ADDR is `tcp://host:port` or a serial device.
#[derive(Debug, ClapArgs)]
pub(crate) struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(Debug, Subcommand)]
enum Action {
    /// Connect, print identity and the latest state (as JSON with --json). The pose is in the
    /// session frame ((0, 0, 0) at connection, as ARIA reports it); the raw odometry beside it.
    Status {
        /// `tcp://127.0.0.1:8101` or `/dev/ttyUSB0`.
        address: String,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Enable the motors, drive for a while, stop, print where the robot ended up.
    #[command(allow_negative_numbers = true)]
    Drive {
        /// `tcp://127.0.0.1:8101` or `/dev/ttyUSB0`.
        address: String,
        /// Translational velocity, mm/s (forward positive), within the robot's maximum
        /// (±1200 on a P3-AT).
        #[arg(long, default_value_t = 0.0)]
        velocity: f64,
        /// Rotational velocity, deg/s (counter-clockwise positive), within the robot's
        /// maximum (±300 on a P3-AT).
        #[arg(long, default_value_t = 0.0)]
        rotation: f64,
        /// How long to drive, s.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
    },
}

fn connect(address: &str) -> Result<P3at> {
    P3at::connect_with(address, P3atConfig::default())
        .with_context(|| format!("connecting to the robot at {address}"))
}

pub(crate) fn run(args: Args) -> Result<()> {
    match args.action {
        Action::Status { address, json } => {
            let robot = connect(&address)?;
            let id = robot.identity()?;
            let s = robot
                .wait_for_sip(Duration::from_secs(2))
                .context("waiting for a SIP")?;
            let sonar: Vec<f64> = s.sonar.iter().map(|r| r.range_mm).collect();
            if json {
                let v = serde_json::json!({
                    "name": id.name, "class": id.class, "subtype": id.subclass,
                    "x_mm": s.pose.x_mm, "y_mm": s.pose.y_mm, "theta_deg": s.pose.theta_deg,
                    "raw_x_mm": s.raw_pose.x_mm, "raw_y_mm": s.raw_pose.y_mm,
                    "raw_theta_deg": s.raw_pose.theta_deg,
                    "velocity_mm_s": s.velocity_mm_s,
                    "rotational_velocity_deg_s": s.rotational_velocity_deg_s,
                    "battery_volts": s.battery_volts, "motors_enabled": s.motors_enabled,
                    "left_stalled": s.stall.left_wheel, "right_stalled": s.stall.right_wheel,
                    "front_bumpers": s.stall.front_bumpers, "rear_bumpers": s.stall.rear_bumpers,
                    "flags": s.flags, "sonar_mm": sonar,
                });
                outln!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                outln!("robot      {} ({} {})", id.name, id.class, id.subclass)?;
                outln!(
                    "pose       x {:.1} mm, y {:.1} mm, theta {:.2}° (raw odometry x {:.1} mm, \
                     y {:.1} mm, theta {:.2}°)",
                    s.pose.x_mm,
                    s.pose.y_mm,
                    s.pose.theta_deg,
                    s.raw_pose.x_mm,
                    s.raw_pose.y_mm,
                    s.raw_pose.theta_deg
                )?;
                outln!(
                    "velocity   {:.0} mm/s, {:.1}°/s",
                    s.velocity_mm_s,
                    s.rotational_velocity_deg_s
                )?;
                outln!("battery    {:.1} V", s.battery_volts)?;
                outln!(
                    "motors     {}; stall L {} R {}; bumpers front {:#04x} rear {:#04x}",
                    if s.motors_enabled {
                        "enabled"
                    } else {
                        "disabled"
                    },
                    s.stall.left_wheel,
                    s.stall.right_wheel,
                    s.stall.front_bumpers,
                    s.stall.rear_bumpers
                )?;
                let text: Vec<String> = sonar.iter().map(|r| format!("{r:.0}")).collect();
                outln!("sonar mm   {}", text.join(" "))?;
            }
        }
        Action::Drive {
            address,
            velocity,
            rotation,
            seconds,
        } => {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0) {
                super::bad_input!("--seconds must be in (0, 3600], got {seconds}");
            }
            if !velocity.is_finite() || !rotation.is_finite() {
                super::bad_input!(
                    "--velocity and --rotation must be numbers, got {velocity} and {rotation}"
                );
            }
            let robot = connect(&address)?;
            let (top_v, top_w) = robot.velocity_limits()?;
            if velocity.abs() > top_v {
                super::bad_input!(
                    "--velocity must be within ±{top_v} mm/s (the robot's maximum, TRANSVELTOP), \
                     got {velocity}"
                );
            }
            if rotation.abs() > top_w {
                super::bad_input!(
                    "--rotation must be within ±{top_w} deg/s (the robot's maximum, ROTVELTOP), \
                     got {rotation}"
                );
            }
            robot.enable_motors()?;
            let started = Instant::now();
            // Re-command every 100 ms: the client watchdog stops the robot if we stop talking,
            // and each command fails once the robot has been silent for a second, so a frozen
            // robot ends the drive (dropping the client then sends STOP).
            while started.elapsed().as_secs_f64() < seconds {
                robot.set_velocity(velocity).context("driving")?;
                robot.set_rotational_velocity(rotation).context("driving")?;
                std::thread::sleep(Duration::from_millis(100));
            }
            robot.stop()?;
            let deadline = Instant::now() + Duration::from_secs(10);
            let s = loop {
                let s = robot.wait_for_sip(Duration::from_secs(2))?;
                if (s.velocity_mm_s == 0.0 && s.rotational_velocity_deg_s == 0.0)
                    || Instant::now() > deadline
                {
                    break s;
                }
            };
            outln!(
                "stopped at x {:.1} mm, y {:.1} mm, theta {:.2}° after {:.1} s",
                s.pose.x_mm,
                s.pose.y_mm,
                s.pose.theta_deg,
                seconds
            )?;
        }
    }
    Ok(())
}
