//! The P3-AT client: handshake, keep-alive, client-side command watchdog, state from SIPs.
//!
//! Threading: [`P3at::connect`] runs the handshake on the caller's thread, then one reader
//! thread owns the receiving half of the transport. It decodes SIPs into shared state, sends the
//! keep-alive (ARIA's rule: re-send the current motion command every 500 ms while moving, PULSE
//! when nothing else went out for 500 ms) and enforces the client-side command watchdog. User
//! calls write through a mutex-guarded second handle, so a command never waits behind a read.

use super::command::{BumpStall, Command};
use super::config::ConfigPacket;
use super::packet::{Decoder, DecoderStats, Packet};
use super::params::RobotParams;
use super::server::{ServerPacket, SyncReply};
use super::sip::{SIP_MOVING, SIP_STOPPED};
use super::state::{normalize_deg, Odometry, Pose, RobotState, SonarReading};
use crate::error::{Error, Result};
use crate::transport::{self, Transport};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How a [`P3at`] connects and guards the robot. Every field has a sensible default.
#[derive(Debug, Clone)]
pub struct P3atConfig {
    /// Serial line speed to open at. The default is 9600 (the P3-AT's power-on rate).
    pub baud: u32,
    /// Baud rate to switch to after CONFIG, as ARIA does (serial only, when the robot's CONFIG
    /// says AUTOBAUD = 2). The default is `None` (stay at [`P3atConfig::baud`]); ARIA's P3-AT
    /// choice is 38400.
    pub switch_baud: Option<u32>,
    /// Total time allowed for opening the address and the whole handshake. Default 5 s.
    pub connect_timeout: Duration,
    /// How long to wait for each SYNC reply before retrying. Default 1 s (ARIA's value).
    pub sync_timeout: Duration,
    /// The robot counts as fallen silent when no packet arrived for this long; state queries
    /// then fail with [`Error::Timeout`]. Default 1 s (ten SIP cycles; ARIA waits 8 s).
    pub silence_timeout: Duration,
    /// Client-side command watchdog: when no motion command came from the user for this long,
    /// the client stops the robot itself (and stops refreshing the last command). Default 2 s;
    /// `None` refreshes the last motion command for ever, as ARIA does.
    pub command_watchdog: Option<Duration>,
    /// Keep-alive interval. Default 500 ms (ARIA's state-reflection refresh time).
    pub keepalive: Duration,
    /// Ask for the CONFIG packet after OPEN (re-sent every 200 ms for 1 s). Default `true`.
    pub request_config: bool,
    /// Print a warning on stderr when a velocity is commanded while the motors are off.
    /// Default `true`.
    pub warn_motors_off: bool,
    /// Conversion factors to use when the robot's subtype is unknown. Default `None`: an
    /// unknown subtype is an error, as in ARIA.
    pub fallback_params: Option<RobotParams>,
}

impl Default for P3atConfig {
    fn default() -> Self {
        Self {
            baud: 9600,
            switch_baud: None,
            connect_timeout: Duration::from_secs(5),
            sync_timeout: Duration::from_secs(1),
            silence_timeout: Duration::from_secs(1),
            command_watchdog: Some(Duration::from_secs(2)),
            keepalive: Duration::from_millis(500),
            request_config: true,
            warn_motors_off: true,
            fallback_params: None,
        }
    }
}

/// The motion command the keep-alive refreshes.
#[derive(Debug, Clone, Copy, Default)]
struct Motion {
    vel: Option<i32>,
    rvel: Option<i32>,
    vel2: Option<(i8, i8)>,
    last_user: Option<Instant>,
}

impl Motion {
    fn active(&self) -> bool {
        self.vel.is_some_and(|v| v != 0)
            || self.rvel.is_some_and(|v| v != 0)
            || self.vel2.is_some_and(|(l, r)| l != 0 || r != 0)
    }
}

#[derive(Debug)]
struct Shared {
    state: RobotState,
    odometry: Odometry,
    params: RobotParams,
    last_packet: Instant,
    last_sent: Instant,
    dead: Option<String>,
    stats: DecoderStats,
    motion: Motion,
    enable_sent: bool,
    /// SIP count when ENABLE was last sent.
    enable_mark: u64,
    watchdog_stops: u64,
    config: Option<ConfigPacket>,
    malformed: u64,
}

#[derive(Debug)]
struct Link {
    writer: Arc<Mutex<Box<dyn Transport>>>,
    shared: Arc<(Mutex<Shared>, Condvar)>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    identity: SyncReply,
}

/// A connection to a Pioneer P3-AT (or MobileSim, or [`crate::sim::P3atEmulator`]).
///
/// ```no_run
/// let mut robot = robot_io::arcos::P3at::connect("tcp://127.0.0.1:8101")?;
/// robot.enable_motors()?;
/// robot.set_velocity(200.0)?;
/// std::thread::sleep(std::time::Duration::from_secs(1));
/// println!("{:?}", robot.pose()?);
/// # Ok::<(), robot_io::Error>(())
/// ```
///
/// Dropping it stops the robot, disables the motors and closes the session.
#[derive(Debug)]
pub struct P3at {
    address: String,
    config: P3atConfig,
    link: Option<Link>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A poisoned lock only means another thread panicked mid-update; the data (plain state)
    // is still usable, and refusing it would turn one bug into a hang.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl P3at {
    /// Connects with the default [`P3atConfig`]: `tcp://host:port` or a serial path.
    pub fn connect(address: &str) -> Result<Self> {
        Self::connect_with(address, P3atConfig::default())
    }

    /// Connects with an explicit configuration.
    pub fn connect_with(address: &str, config: P3atConfig) -> Result<Self> {
        let mut robot = Self {
            address: address.to_string(),
            config,
            link: None,
        };
        robot.reconnect()?;
        Ok(robot)
    }

    /// Drops the current link (without CLOSE if it is dead) and connects again.
    pub fn reconnect(&mut self) -> Result<()> {
        if let Some(link) = self.link.take() {
            shut_down(link, false);
        }
        let t = transport::open(&self.address, self.config.baud, self.config.connect_timeout)?;
        self.link = Some(handshake(t, &self.config)?);
        Ok(())
    }

    /// The address this client connects to.
    pub fn address(&self) -> &str {
        &self.address
    }

    fn link(&self) -> Result<&Link> {
        self.link
            .as_ref()
            .ok_or_else(|| Error::Disconnected("the connection is closed; call reconnect".into()))
    }

    fn send(&self, cmd: &Command) -> Result<()> {
        let link = self.link()?;
        if let Some(reason) = &lock(&link.shared.0).dead {
            return Err(Error::Disconnected(reason.clone()));
        }
        let bytes = cmd.encode()?;
        lock(&link.writer).write_all(&bytes)?;
        lock(&link.shared.0).last_sent = Instant::now();
        Ok(())
    }

    fn with_motion(&self, f: impl FnOnce(&mut Motion)) -> Result<()> {
        let link = self.link()?;
        let mut s = lock(&link.shared.0);
        f(&mut s.motion);
        s.motion.last_user = Some(Instant::now());
        let warn = self.config.warn_motors_off && s.motion.active() && !motors_on(&s);
        drop(s);
        if warn {
            eprintln!(
                "robot-io: warning: velocity commanded on {} while the motors are disabled; \
                 call enable_motors() first",
                self.address
            );
        }
        Ok(())
    }

    /// Name, class and subtype the robot sent in its SYNC2 reply.
    pub fn identity(&self) -> Result<SyncReply> {
        Ok(self.link()?.identity.clone())
    }

    /// The conversion factors in use (chosen by the subtype).
    pub fn params(&self) -> Result<RobotParams> {
        Ok(lock(&self.link()?.shared.0).params.clone())
    }

    /// The robot's CONFIG packet, if it answered the request.
    pub fn robot_config(&self) -> Result<Option<ConfigPacket>> {
        Ok(lock(&self.link()?.shared.0).config.clone())
    }

    /// Turns the motors on. Motors are off until this is called (ARCOS's power-on state).
    pub fn enable_motors(&self) -> Result<()> {
        self.send(&Command::Enable(true))?;
        let mut s = lock(&self.link()?.shared.0);
        s.enable_sent = true;
        s.enable_mark = s.state.sip_count;
        Ok(())
    }

    /// Turns the motors off.
    pub fn disable_motors(&self) -> Result<()> {
        self.send(&Command::Enable(false))?;
        let mut s = lock(&self.link()?.shared.0);
        s.enable_sent = false;
        s.enable_mark = s.state.sip_count;
        Ok(())
    }

    /// Whether the motors are on: the latest SIP's flag, or before any SIP, whether ENABLE 1
    /// was sent.
    pub fn motors_enabled(&self) -> Result<bool> {
        Ok(motors_on(&lock(&self.link()?.shared.0)))
    }

    /// The robot's absolute limits: translational mm/s and rotational deg/s (TRANSVELTOP /
    /// ROTVELTOP from its CONFIG packet, else the subtype's defaults).
    pub fn velocity_limits(&self) -> Result<(f64, f64)> {
        let s = lock(&self.link()?.shared.0);
        let top = |v: Option<u16>, fallback: f64| v.filter(|&v| v > 0).map_or(fallback, f64::from);
        Ok((
            top(
                s.config.as_ref().map(|c| c.trans_vel_top),
                s.params.max_velocity_mm_s,
            ),
            top(
                s.config.as_ref().map(|c| c.rot_vel_top),
                s.params.max_rot_velocity_deg_s,
            ),
        ))
    }

    /// Fails when the link is dead or the robot fell silent: a motion command to a robot that
    /// does not report back is refused (a frozen robot is noticed by a drive loop within
    /// [`P3atConfig::silence_timeout`]).
    fn check_alive(&self) -> Result<()> {
        self.checked(|_| ())
    }

    /// Translational velocity (VEL), mm/s, forward positive, within ± the robot's
    /// TRANSVELTOP (1200 mm/s on a P3-AT; [`P3at::velocity_limits`]); more is an
    /// [`Error::InvalidParameter`] naming the limit. Refreshed by the keep-alive until the
    /// command watchdog runs out. Fails with [`Error::Timeout`] if the robot fell silent.
    pub fn set_velocity(&self, mm_per_s: f64) -> Result<()> {
        let (top, _) = self.velocity_limits()?;
        let v = within("mm_per_s", mm_per_s, top, "mm/s", "TRANSVELTOP")?;
        self.check_alive()?;
        self.with_motion(|m| {
            m.vel = Some(v);
            m.vel2 = None;
        })?;
        self.send(&Command::Vel(v))
    }

    /// Rotational velocity (RVEL), deg/s, counter-clockwise positive, within ± the robot's
    /// ROTVELTOP (300 °/s on a P3-AT).
    pub fn set_rotational_velocity(&self, deg_per_s: f64) -> Result<()> {
        let (_, top) = self.velocity_limits()?;
        let v = within("deg_per_s", deg_per_s, top, "deg/s", "ROTVELTOP")?;
        self.check_alive()?;
        self.with_motion(|m| {
            m.rvel = Some(v);
            m.vel2 = None;
        })?;
        self.send(&Command::RVel(v))
    }

    /// ROTATE: the same as RVEL on ARCOS and MobileSim (same limits).
    pub fn rotate(&self, deg_per_s: f64) -> Result<()> {
        let (_, top) = self.velocity_limits()?;
        let v = within("deg_per_s", deg_per_s, top, "deg/s", "ROTVELTOP")?;
        self.check_alive()?;
        self.with_motion(|m| {
            m.rvel = Some(v);
            m.vel2 = None;
        })?;
        self.send(&Command::Rotate(v))
    }

    /// Independent wheel velocities (VEL2), mm/s; quantised to the subtype's Vel2Divisor
    /// (20 mm/s on the P3-AT). Each wheel is within ±127 units (±2540 mm/s on a P3-AT); more
    /// is an error naming that limit.
    pub fn set_wheel_velocities(&self, left_mm_per_s: f64, right_mm_per_s: f64) -> Result<()> {
        let div = self.params()?.vel2_divisor;
        let top = 127.0 * div;
        let unit = |name, v: f64| -> Result<i8> {
            let units = within(name, v, top, "mm/s", "VEL2's ±127 units")?;
            Ok((f64::from(units) / div).round().clamp(-127.0, 127.0) as i8)
        };
        let (l, r) = (
            unit("left_mm_per_s", left_mm_per_s)?,
            unit("right_mm_per_s", right_mm_per_s)?,
        );
        self.check_alive()?;
        self.with_motion(|m| {
            m.vel2 = Some((l, r));
            m.vel = None;
            m.rvel = None;
        })?;
        self.send(&Command::Vel2 { left: l, right: r })
    }

    /// Turn to an absolute heading (HEAD), degrees, in the frame of [`P3at::pose`] (the
    /// session frame; the client adds the robot's heading at the first SIP).
    pub fn set_heading(&self, deg: f64) -> Result<()> {
        if !deg.is_finite() {
            return Err(Error::invalid(
                "deg",
                format!("must be a finite number of degrees, got {deg}"),
            ));
        }
        let offset = {
            let s = lock(&self.link()?.shared.0);
            (f64::from(s.odometry.session_heading_units()) * s.params.angle_conv_rad).to_degrees()
        };
        let v = normalize_deg(deg + offset).round() as i32;
        self.check_alive()?;
        self.with_motion(|m| m.rvel = None)?;
        self.send(&Command::Head(v))
    }

    /// Turn by ± degrees (DHEAD), at most ±32767.
    pub fn turn_by(&self, deg: f64) -> Result<()> {
        let v = within("deg", deg, 32767.0, "degrees", "a command argument's range")?;
        self.check_alive()?;
        self.with_motion(|m| m.rvel = None)?;
        self.send(&Command::DHead(v))
    }

    /// Drive ± mm and stop (MOVE), at most ±32767 mm.
    pub fn move_by(&self, mm: f64) -> Result<()> {
        let v = within("mm", mm, 32767.0, "mm", "a command argument's range")?;
        self.check_alive()?;
        self.with_motion(|m| m.vel = None)?;
        self.send(&Command::Move(v))
    }

    /// Maximum translational velocity (SETV), mm/s, up to the robot's TRANSVELTOP.
    pub fn set_max_velocity(&self, mm_per_s: f64) -> Result<()> {
        let (top, _) = self.velocity_limits()?;
        let v = positive_within("mm_per_s", mm_per_s, top, "mm/s", "TRANSVELTOP")?;
        self.send(&Command::SetMaxVelocity(v))
    }

    /// Translational acceleration (SETA +), mm/s², up to 32767.
    pub fn set_acceleration(&self, mm_per_s2: f64) -> Result<()> {
        self.send(&Command::SetAccel(argument(
            "mm_per_s2",
            mm_per_s2,
            "mm/s²",
        )?))
    }

    /// Translational deceleration (SETA −), mm/s² (give a positive number), up to 32767.
    pub fn set_deceleration(&self, mm_per_s2: f64) -> Result<()> {
        self.send(&Command::SetAccel(-argument(
            "mm_per_s2",
            mm_per_s2,
            "mm/s²",
        )?))
    }

    /// Maximum rotational velocity (SETRV), deg/s, up to the robot's ROTVELTOP.
    pub fn set_max_rotational_velocity(&self, deg_per_s: f64) -> Result<()> {
        let (_, top) = self.velocity_limits()?;
        let v = positive_within("deg_per_s", deg_per_s, top, "deg/s", "ROTVELTOP")?;
        self.send(&Command::SetMaxRotVelocity(v))
    }

    /// Rotational acceleration (SETRA +), deg/s², up to 32767.
    pub fn set_rotational_acceleration(&self, deg_per_s2: f64) -> Result<()> {
        self.send(&Command::SetRotAccel(argument(
            "deg_per_s2",
            deg_per_s2,
            "deg/s²",
        )?))
    }

    /// Rotational deceleration (SETRA −), deg/s² (give a positive number), up to 32767.
    pub fn set_rotational_deceleration(&self, deg_per_s2: f64) -> Result<()> {
        self.send(&Command::SetRotAccel(-argument(
            "deg_per_s2",
            deg_per_s2,
            "deg/s²",
        )?))
    }

    /// Resets odometry to (0, 0, 0) on the robot (SETO) and here.
    pub fn reset_odometry(&self) -> Result<()> {
        self.send(&Command::ResetOdometry)?;
        let link = self.link()?;
        let mut s = lock(&link.shared.0);
        s.odometry.reset();
        s.state.pose = Pose::default();
        Ok(())
    }

    /// Stops translation and rotation (STOP) and stops refreshing motion.
    pub fn stop(&self) -> Result<()> {
        {
            let link = self.link()?;
            lock(&link.shared.0).motion = Motion::default();
        }
        self.send(&Command::Stop)
    }

    /// Emergency stop at maximum deceleration (ESTOP).
    pub fn emergency_stop(&self) -> Result<()> {
        {
            let link = self.link()?;
            lock(&link.shared.0).motion = Motion::default();
        }
        self.send(&Command::EStop)
    }

    /// Sonar on or off (SONAR).
    pub fn enable_sonar(&self, on: bool) -> Result<()> {
        self.send(&Command::Sonar(on))
    }

    /// Which bumpers stall the motors (BUMPSTALL).
    pub fn set_bump_stall(&self, which: BumpStall) -> Result<()> {
        self.send(&Command::BumpStall(which))
    }

    /// Sends any command as is.
    pub fn send_command(&self, cmd: &Command) -> Result<()> {
        self.send(cmd)
    }

    fn checked<T>(&self, f: impl FnOnce(&Shared) -> T) -> Result<T> {
        let link = self.link()?;
        let s = lock(&link.shared.0);
        if let Some(reason) = &s.dead {
            return Err(Error::Disconnected(reason.clone()));
        }
        let silent = s.last_packet.elapsed();
        if silent > self.config.silence_timeout {
            return Err(Error::Timeout {
                what: format!("no packet from the robot at {}", self.address),
                waited: silent,
            });
        }
        Ok(f(&s))
    }

    /// The latest state; [`Error::Timeout`] if the robot fell silent, [`Error::Disconnected`]
    /// if the link broke.
    pub fn state(&self) -> Result<RobotState> {
        self.checked(|s| s.state.clone())
    }

    /// The pose (x, y in mm, theta in degrees).
    pub fn pose(&self) -> Result<Pose> {
        self.checked(|s| s.state.pose)
    }

    /// The latest sonar reading of each disc, with geometry.
    pub fn sonar(&self) -> Result<Vec<SonarReading>> {
        self.checked(|s| s.state.sonar.clone())
    }

    /// Battery voltage, V.
    pub fn battery_volts(&self) -> Result<f64> {
        self.checked(|s| s.state.battery_volts)
    }

    /// Decoder statistics of this session (packets, bad frames, discarded bytes).
    pub fn decoder_stats(&self) -> Result<DecoderStats> {
        Ok(lock(&self.link()?.shared.0).stats)
    }

    /// Checksum-valid packets whose body did not parse (e.g. a SIP shorter than its sonar
    /// count says): corruption the checksum missed, caught by the layout checks.
    pub fn malformed_packets(&self) -> Result<u64> {
        Ok(lock(&self.link()?.shared.0).malformed)
    }

    /// How many times the client-side watchdog stopped the robot.
    pub fn watchdog_stops(&self) -> Result<u64> {
        Ok(lock(&self.link()?.shared.0).watchdog_stops)
    }

    /// Waits for the next SIP after this call, at most `timeout`.
    pub fn wait_for_sip(&self, timeout: Duration) -> Result<RobotState> {
        let link = self.link()?;
        let (m, cv) = &*link.shared;
        let deadline = Instant::now() + timeout;
        let mut s = lock(m);
        let start = s.state.sip_count;
        loop {
            if let Some(reason) = &s.dead {
                return Err(Error::Disconnected(reason.clone()));
            }
            if s.state.sip_count > start {
                return Ok(s.state.clone());
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(Error::Timeout {
                    what: format!("waiting for a SIP from {}", self.address),
                    waited: timeout,
                });
            }
            s = cv
                .wait_timeout(s, deadline - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
        }
    }

    /// Stops the robot, disables the motors and closes the session (also done on drop).
    pub fn close(&mut self) {
        if let Some(link) = self.link.take() {
            shut_down(link, true);
        }
    }
}

impl Drop for P3at {
    fn drop(&mut self) {
        self.close();
    }
}

fn motors_on(s: &Shared) -> bool {
    // Trust a SIP only once one has arrived after our last ENABLE (the robot may not have
    // processed it yet).
    if s.state.sip_count > s.enable_mark + 1 {
        s.state.motors_enabled
    } else {
        s.enable_sent
    }
}

/// `v` rounded, or an error that names the valid range and where the limit comes from.
fn within(name: &'static str, v: f64, limit: f64, unit: &str, source: &str) -> Result<i32> {
    if !(v.is_finite() && v.abs() <= limit) {
        return Err(Error::invalid(
            name,
            format!("must be within ±{limit} {unit} ({source}), got {v}"),
        ));
    }
    Ok(v.round() as i32)
}

/// A positive command argument (1–32767 after rounding).
fn argument(name: &'static str, v: f64, unit: &str) -> Result<i32> {
    positive_within(name, v, 32767.0, unit, "a command argument's range")
}

/// Like [`within`] for a limit setting: (0, limit], at least 1 after rounding.
fn positive_within(
    name: &'static str,
    v: f64,
    limit: f64,
    unit: &str,
    source: &str,
) -> Result<i32> {
    if !(v.is_finite() && v > 0.0 && v <= limit.max(1.0)) {
        return Err(Error::invalid(
            name,
            format!("must be in (0, {limit}] {unit} ({source}), got {v}"),
        ));
    }
    Ok((v.round() as i32).max(1))
}

fn shut_down(mut link: Link, polite: bool) {
    let alive = lock(&link.shared.0).dead.is_none();
    if polite && alive {
        let mut w = lock(&link.writer);
        // Best effort: the robot may already be gone, and there is nobody to report to in drop.
        for cmd in [Command::Stop, Command::Enable(false), Command::Close] {
            if let Ok(bytes) = cmd.encode() {
                let _ = w.write_all(&bytes);
            }
        }
    }
    link.stop.store(true, Ordering::SeqCst);
    if let Some(t) = link.thread.take() {
        let _ = t.join();
    }
}

/// Reads packets until `deadline`, handing each to `f`; stops early when `f` returns `Some`.
fn read_until<T>(
    t: &mut dyn Transport,
    dec: &mut Decoder,
    deadline: Instant,
    mut f: impl FnMut(Packet) -> Option<T>,
) -> Result<Option<T>> {
    let mut buf = [0u8; 512];
    loop {
        while let Some(p) = dec.next_packet() {
            if let Some(v) = f(p) {
                return Ok(Some(v));
            }
        }
        if Instant::now() >= deadline {
            return Ok(None);
        }
        let n = t.read_before(&mut buf, deadline)?;
        dec.push(&buf[..n]);
    }
}

fn handshake(mut t: Box<dyn Transport>, cfg: &P3atConfig) -> Result<Link> {
    let started = Instant::now();
    let deadline = started + cfg.connect_timeout;
    let what = t.describe();
    t.clear_input()?;
    let mut dec = Decoder::new();
    let mut step = 0u8;
    let mut unanswered = 0u32;
    let mut replies = 0u32;
    let mut identity = None;
    while identity.is_none() {
        if Instant::now() >= deadline {
            let what = if replies == 0 {
                format!(
                    "handshake with {what}: no reply at all (is the robot on? a robot serving \
                     another client does not answer)"
                )
            } else {
                format!("handshake with {what} (reached SYNC{step})")
            };
            return Err(Error::Timeout {
                what,
                waited: cfg.connect_timeout,
            });
        }
        let sync = [Command::Sync0, Command::Sync1, Command::Sync2][usize::from(step)].clone();
        t.write_all(&sync.encode()?)?;
        let reply_deadline = (Instant::now() + cfg.sync_timeout).min(deadline);
        let reply = read_until(&mut *t, &mut dec, reply_deadline, Some)?;
        replies += u32::from(reply.is_some());
        match reply {
            Some(p) if p.kind == step => {
                if step == 2 {
                    identity = Some(SyncReply::parse(&p)?);
                }
                step += 1;
            }
            Some(p) if p.kind == SIP_STOPPED || p.kind == SIP_MOVING => {
                // Still open from an earlier session: close it, drain, start over (ARIA).
                t.write_all(&Command::Close.encode()?)?;
                std::thread::sleep(Duration::from_millis(100));
                t.clear_input()?;
                dec.clear();
                step = 0;
            }
            Some(_) => {
                // Out of step (replies to SYNCs queued while the robot served someone else,
                // or an old session's echo): drain them all, or every later reply is read one
                // behind and the handshake never converges.
                std::thread::sleep(Duration::from_millis(50));
                t.clear_input()?;
                dec.clear();
                step = 0;
            }
            None => {
                unanswered += 1;
                step = 0;
                if unanswered > 2 {
                    // Synced but not open robots ignore SYNC0 (it is a PULSE to them); OPEN
                    // makes them stream SIPs, which the branch above then closes (ARIA).
                    t.write_all(&Command::Open.encode()?)?;
                }
            }
        }
    }
    let identity = identity.unwrap_or_else(|| unreachable!("loop exits only with identity"));
    let params = RobotParams::for_subtype(&identity.subclass)
        .or_else(|| cfg.fallback_params.clone())
        .ok_or_else(|| {
            Error::Protocol(format!(
                "robot subtype `{}` is unknown (known: p3at, p3at-sh); set \
                 P3atConfig::fallback_params to drive it anyway",
                identity.subclass
            ))
        })?;
    t.write_all(&Command::Open.encode()?)?;
    let mut early = Vec::new();
    let mut config = None;
    if cfg.request_config {
        for _ in 0..5 {
            t.write_all(&Command::Config.encode()?)?;
            let d = (Instant::now() + Duration::from_millis(200)).min(deadline);
            config = read_until(&mut *t, &mut dec, d, |p| {
                if p.kind == super::config::CONFIG_TYPE {
                    ConfigPacket::parse(&p).ok()
                } else {
                    early.push(p);
                    None
                }
            })?;
            if config.is_some() || Instant::now() >= deadline {
                break;
            }
        }
    }
    if let (Some(baud), Some(c)) = (cfg.switch_baud, &config) {
        if t.is_serial() && c.autobaud == 2 && baud > cfg.baud {
            switch_baud(&mut *t, &mut dec, cfg.baud, baud)?;
        }
    }
    let now = Instant::now();
    let mut shared = Shared {
        state: RobotState::default(),
        odometry: Odometry::new(),
        params,
        last_packet: now,
        last_sent: now,
        dead: None,
        stats: DecoderStats::default(),
        motion: Motion::default(),
        enable_sent: false,
        enable_mark: 0,
        watchdog_stops: 0,
        config,
        malformed: 0,
    };
    for p in early {
        absorb(&mut shared, &p);
    }
    let reader = t.try_clone()?;
    let writer = Arc::new(Mutex::new(t));
    let shared = Arc::new((Mutex::new(shared), Condvar::new()));
    let stop = Arc::new(AtomicBool::new(false));
    let thread = {
        let (writer, shared, stop, cfg) =
            (writer.clone(), shared.clone(), stop.clone(), cfg.clone());
        std::thread::Builder::new()
            .name("p3at-reader".into())
            .spawn(move || reader_loop(reader, dec, writer, shared, stop, cfg))
            .map_err(|e| Error::io("spawning the P3-AT reader thread", e))?
    };
    Ok(Link {
        writer,
        shared,
        stop,
        thread: Some(thread),
        identity,
    })
}

fn switch_baud(t: &mut dyn Transport, dec: &mut Decoder, from: u32, to: u32) -> Result<()> {
    let index = match to {
        9600 => 0,
        19200 => 1,
        38400 => 2,
        57600 => 3,
        115200 => 4,
        other => {
            return Err(Error::invalid(
                "switch_baud",
                format!("{other} is not one of 9600, 19200, 38400, 57600, 115200"),
            ))
        }
    };
    t.write_all(&Command::HostBaud(index).encode()?)?;
    std::thread::sleep(Duration::from_millis(10));
    t.set_baud_rate(to)?;
    t.write_all(&Command::Pulse.encode()?)?;
    let ok = read_until(t, dec, Instant::now() + Duration::from_millis(900), |_| {
        Some(())
    })?;
    if ok.is_none() {
        // No packet at the new rate: go back, as ARIA does.
        t.set_baud_rate(from)?;
    }
    Ok(())
}

fn absorb(s: &mut Shared, p: &Packet) {
    s.last_packet = Instant::now();
    match ServerPacket::parse(p) {
        Ok(ServerPacket::Sip(sip)) if !sip.plausible_for(&s.params) => s.malformed += 1,
        Ok(ServerPacket::Sip(sip)) => {
            let Shared {
                state,
                params,
                odometry,
                ..
            } = s;
            state.apply(&sip, params, odometry);
        }
        Ok(ServerPacket::Config(c)) => s.config = Some(*c),
        Ok(ServerPacket::Reset(kind)) => {
            s.dead = Some(format!(
                "the robot's controller reset (packet 0x{kind:02X})"
            ));
        }
        Ok(_) => {}
        // A checksum-valid packet with a malformed body: counted as a bad frame, not fatal.
        Err(_) => s.malformed += 1,
    }
}

fn reader_loop(
    mut reader: Box<dyn Transport>,
    mut dec: Decoder,
    writer: Arc<Mutex<Box<dyn Transport>>>,
    shared: Arc<(Mutex<Shared>, Condvar)>,
    stop: Arc<AtomicBool>,
    cfg: P3atConfig,
) {
    let mut buf = [0u8; 1024];
    let mut last_byte = Instant::now();
    while !stop.load(Ordering::SeqCst) {
        let read = reader.read_before(&mut buf, Instant::now() + Duration::from_millis(20));
        let (m, cv) = &*shared;
        let n = match read {
            Ok(n) => n,
            Err(e) => {
                lock(m).dead = Some(e.disconnect_reason());
                cv.notify_all();
                return;
            }
        };
        dec.push(&buf[..n]);
        if n > 0 {
            last_byte = Instant::now();
        } else if dec.pending() > 0 && last_byte.elapsed() > Duration::from_millis(100) {
            // ARIA's rule: 100 ms of silence mid-packet drops the packet.
            dec.expire_partial();
        }
        let mut s = lock(m);
        let mut got_sip = false;
        while let Some(p) = dec.next_packet() {
            got_sip |= p.kind == SIP_STOPPED || p.kind == SIP_MOVING;
            absorb(&mut s, &p);
        }
        s.stats = dec.stats();
        if got_sip {
            cv.notify_all();
        }
        if s.dead.is_some() {
            cv.notify_all();
            return;
        }
        // Client-side command watchdog, then keep-alive.
        let now = Instant::now();
        let mut out: Vec<Command> = Vec::new();
        if let (Some(limit), Some(last)) = (cfg.command_watchdog, s.motion.last_user) {
            if s.motion.active() && now.duration_since(last) > limit {
                s.motion = Motion::default();
                s.watchdog_stops += 1;
                out.push(Command::Stop);
            }
        }
        if out.is_empty() && now.duration_since(s.last_sent) >= cfg.keepalive {
            let m = s.motion;
            if m.active() {
                if let Some((left, right)) = m.vel2 {
                    out.push(Command::Vel2 { left, right });
                } else {
                    out.extend(m.vel.map(Command::Vel));
                    out.extend(m.rvel.map(Command::RVel));
                }
            } else {
                out.push(Command::Pulse);
            }
        }
        if !out.is_empty() {
            s.last_sent = now;
        }
        drop(s);
        for cmd in out {
            let sent = cmd
                .encode()
                .and_then(|bytes| lock(&writer).write_all(&bytes));
            if let Err(e) = sent {
                lock(m).dead = Some(e.disconnect_reason());
                cv.notify_all();
                return;
            }
        }
    }
}
