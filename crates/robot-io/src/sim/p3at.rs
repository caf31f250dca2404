//! A software Pioneer P3-AT speaking ARCOS: handshake, CONFIG, SIPs every SIPCYCLE,
//! differential-drive kinematics with acceleration limits, the watchdog, 16 sonar in a world of
//! walls, bumpers and stall.
//!
//! [`P3atSim`] is the device as a pure state machine driven by bytes and a clock (seconds), so
//! tests can step it deterministically; [`P3atEmulator`] serves it on TCP or a pty from a
//! thread.
//!
//! Safety rule: **a robot whose client goes away stops, whoever connects next.** When the link
//! drops (TCP close, a pty nobody reads) the robot halts, disables its motors and zeroes its
//! odometry, as MobileSim does; every OPEN starts a session with the robot halted and the
//! motors disabled, so a new client never inherits a dead client's motion. On a line that
//! cannot tell a client went away (a serial port whose peer just stops), the watchdog stops the
//! robot [`EmulatorConfig::watchdog_ms`] after the last command.
//!
//! Choices where ARCOS.md leaves room (each one deliberate):
//! * ESTOP and the watchdog stop the wheels at once (an instantaneous "maximum deceleration").
//! * Motors start **disabled** after OPEN, as on a real P3-AT (MobileSim reports them enabled).
//! * SIPs are always type 0x32, as MobileSim sends: ARIA's reconnect recovery (a SIP answering
//!   its SYNC0 means "still open from an earlier session", so it sends CLOSE) recognises only
//!   0x32, so a moving-type 0x33 would keep a restarting ARIA from ever closing the old session.
//! * The body is a circle of [`EmulatorConfig::body_radius_mm`] for collisions.

use super::world::World;
use crate::arcos::command::{number as n, Arg, CommandPacket};
use crate::arcos::config::ConfigPacket;
use crate::arcos::packet::{Decoder, DecoderStats, Packet};
use crate::arcos::params::RobotParams;
use crate::arcos::server::SyncReply;
use crate::arcos::sip::{RawSonar, Sip, SipTail};
use crate::arcos::state::normalize_deg;
use crate::error::Result;

/// How the emulated robot is built and where it stands.
#[derive(Debug, Clone)]
pub struct EmulatorConfig {
    /// Name in the SYNC2 reply and CONFIG. Default `"softvision"`.
    pub name: String,
    /// `p3at` (DistConvFactor 0.465) or `p3at-sh` (1.0). Default `p3at`, as MobileSim.
    pub params: RobotParams,
    /// ms between SIPs. Default 100.
    pub sip_cycle_ms: u8,
    /// ms without a command after which the robot stops. Default 2000.
    pub watchdog_ms: u16,
    /// The walls. Default a 10 m × 10 m room centred on the start.
    pub world: World,
    /// Start pose: x, y mm and heading degrees. Default (0, 0, 0).
    pub start: (f64, f64, f64),
    /// Battery, V. Default 12.5.
    pub battery_volts: f64,
    /// Collision radius, mm. Default 300 (between the P3-AT's half width 253 and half length
    /// 313).
    pub body_radius_mm: f64,
    /// Sonar range reported when nothing echoes, mm. Default 5000 (MobileSim).
    pub sonar_max_mm: u16,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        Self {
            name: "softvision".into(),
            params: RobotParams::p3at(),
            sip_cycle_ms: 100,
            watchdog_ms: 2000,
            world: World::room(10_000.0, 10_000.0),
            start: (0.0, 0.0, 0.0),
            battery_volts: 12.5,
            body_radius_mm: 300.0,
            sonar_max_mm: 5000,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Trans {
    Velocity(f64),
    Move { remaining: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Rot {
    Velocity(f64),
    Heading(f64),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Session {
    Sync,
    Synced,
    Open,
}

/// The emulator's ground truth, for tests and the CLI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// World x, mm.
    pub x_mm: f64,
    /// World y, mm.
    pub y_mm: f64,
    /// World heading, degrees.
    pub theta_deg: f64,
    /// Translational velocity, mm/s.
    pub velocity_mm_s: f64,
    /// Rotational velocity, deg/s.
    pub rotational_velocity_deg_s: f64,
    /// Motors enabled.
    pub motors_enabled: bool,
    /// A client has opened the session.
    pub session_open: bool,
    /// How many times the watchdog has stopped the robot.
    pub watchdog_trips: u64,
    /// Pressed against a wall.
    pub stalled: bool,
    /// Emulator clock, s.
    pub time_s: f64,
    /// When the last valid command arrived, emulator clock s.
    pub last_command_s: f64,
    /// Commands received that the emulator ignores (unknown or unsupported numbers).
    pub ignored_commands: u64,
}

/// The P3-AT as a state machine over bytes and time.
#[derive(Debug, Clone)]
pub struct P3atSim {
    cfg: EmulatorConfig,
    decoder: Decoder,
    session: Session,
    now: f64,
    next_sip: f64,
    last_command: f64,
    // body
    x: f64,
    y: f64,
    th: f64,
    v: f64,
    w: f64,
    trans: Trans,
    rot: Rot,
    odo_origin: (f64, f64, f64),
    // settings
    motors: bool,
    sonar_on: bool,
    bump_stall: i32,
    max_v: f64,
    accel: f64,
    decel: f64,
    max_w: f64,
    rot_accel: f64,
    rot_decel: f64,
    stalled: bool,
    bumped_front: bool,
    bumped_rear: bool,
    watchdog_trips: u64,
    watchdog_tripped: bool,
    ignored: u64,
}

impl P3atSim {
    /// A robot at `cfg.start`, waiting for SYNC0.
    pub fn new(cfg: EmulatorConfig) -> Self {
        let (x, y, th) = cfg.start;
        Self {
            decoder: Decoder::new(),
            session: Session::Sync,
            now: 0.0,
            next_sip: 0.0,
            last_command: 0.0,
            x,
            y,
            th: th.to_radians(),
            v: 0.0,
            w: 0.0,
            trans: Trans::Velocity(0.0),
            rot: Rot::Velocity(0.0),
            odo_origin: (x, y, th.to_radians()),
            motors: false,
            sonar_on: true,
            bump_stall: 0,
            max_v: 750.0,
            accel: 300.0,
            decel: 300.0,
            max_w: 100.0,
            rot_accel: 100.0,
            rot_decel: 100.0,
            stalled: false,
            bumped_front: false,
            bumped_rear: false,
            watchdog_trips: 0,
            watchdog_tripped: false,
            ignored: 0,
            cfg,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EmulatorConfig {
        &self.cfg
    }

    /// The CONFIG packet this robot sends.
    pub fn config_packet(&self) -> ConfigPacket {
        let mut c = ConfigPacket::mobilesim_like(&self.cfg.name, &self.cfg.params.subtype);
        c.serial_number = "EMU".into();
        c.sip_cycle_ms = self.cfg.sip_cycle_ms;
        c.watchdog_ms = self.cfg.watchdog_ms;
        c.trans_vel_top = self.cfg.params.max_velocity_mm_s as u16;
        c.rot_vel_top = self.cfg.params.max_rot_velocity_deg_s as u16;
        c.trans_vel_max = self.max_v as u16;
        c.rot_vel_max = self.max_w as u16;
        c.trans_acc = self.accel as u16;
        c.trans_decel = self.decel as u16;
        c.rot_acc = self.rot_accel as u16;
        c.rot_decel = self.rot_decel as u16;
        c.front_bumps = 5;
        c.rear_bumps = 5;
        c
    }

    /// Decoder statistics of the bytes received so far.
    pub fn decoder_stats(&self) -> DecoderStats {
        self.decoder.stats()
    }

    /// The ground truth.
    pub fn truth(&self) -> Truth {
        Truth {
            x_mm: self.x,
            y_mm: self.y,
            theta_deg: normalize_deg(self.th.to_degrees()),
            velocity_mm_s: self.v,
            rotational_velocity_deg_s: self.w,
            motors_enabled: self.motors,
            session_open: self.session == Session::Open,
            watchdog_trips: self.watchdog_trips,
            stalled: self.stalled,
            time_s: self.now,
            last_command_s: self.last_command,
            ignored_commands: self.ignored,
        }
    }

    /// The link dropped: the robot halts, its motors go off, its odometry returns to zero
    /// (MobileSim's rule) and it waits for SYNC0.
    pub fn disconnect(&mut self) {
        self.session = Session::Sync;
        self.decoder.clear();
        self.motors = false;
        self.halt();
        self.odo_origin = (self.x, self.y, self.th);
    }

    /// Feeds received bytes at time `now` (s); returns the bytes to send back.
    pub fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        self.advance_physics(now);
        self.decoder.push(bytes);
        let mut out = Vec::new();
        while let Some(p) = self.decoder.next_packet() {
            for reply in self.handle(&p) {
                // Replies are built by us and always fit a packet.
                if let Ok(b) = reply.encode() {
                    out.extend_from_slice(&b);
                }
            }
        }
        out
    }

    /// Advances the clock to `now` (s); returns any SIPs that came due.
    pub fn advance(&mut self, now: f64) -> Vec<u8> {
        self.advance_physics(now);
        let mut out = Vec::new();
        if self.session == Session::Open && self.now >= self.next_sip {
            if let Ok(b) = self.sip().to_packet().encode() {
                out.extend_from_slice(&b);
            }
            let cycle = f64::from(self.cfg.sip_cycle_ms.max(1)) / 1000.0;
            self.next_sip += cycle;
            if self.next_sip < self.now {
                self.next_sip = self.now + cycle;
            }
        }
        out
    }

    /// When the next SIP is due (emulator clock, s), if the session is open.
    pub fn next_sip_at(&self) -> Option<f64> {
        (self.session == Session::Open).then_some(self.next_sip)
    }

    fn handle(&mut self, p: &Packet) -> Vec<Packet> {
        let Ok(cmd) = CommandPacket::from_packet(p) else {
            self.ignored += 1;
            return Vec::new();
        };
        match self.session {
            Session::Sync | Session::Synced => {
                match cmd.number {
                    // Follow the client's number, whatever order (MobileSim).
                    0 | 1 if !(self.session == Session::Synced && cmd.number == n::OPEN) => {
                        self.session = Session::Sync;
                        vec![Packet::new(cmd.number, Vec::new())]
                    }
                    n::OPEN => {
                        // A new session never inherits an old one's motion or motors.
                        self.motors = false;
                        self.halt();
                        self.session = Session::Open;
                        self.last_command = self.now;
                        self.next_sip = self.now;
                        self.watchdog_tripped = false;
                        Vec::new()
                    }
                    2 if self.session == Session::Sync => {
                        self.session = Session::Synced;
                        vec![SyncReply {
                            name: self.cfg.name.clone(),
                            class: "Pioneer".into(),
                            subclass: self.cfg.params.subtype.clone(),
                        }
                        .to_packet()]
                    }
                    2 => {
                        // CLOSE while synced: back to the start.
                        self.session = Session::Sync;
                        Vec::new()
                    }
                    _ => Vec::new(),
                }
            }
            Session::Open => {
                self.last_command = self.now;
                self.watchdog_tripped = false;
                self.command(&cmd)
            }
        }
    }

    fn command(&mut self, cmd: &CommandPacket) -> Vec<Packet> {
        let int = cmd.arg.int().unwrap_or(0);
        let val = f64::from(int);
        match cmd.number {
            n::PULSE | n::OPEN => {}
            n::CLOSE => {
                self.session = Session::Sync;
                self.motors = false;
                self.halt();
            }
            n::ENABLE => {
                self.motors = int != 0;
                if !self.motors {
                    self.halt();
                }
            }
            n::SETA => {
                if int > 0 {
                    self.accel = val;
                } else if int < 0 {
                    self.decel = -val;
                }
            }
            n::SETV => self.max_v = val.abs().min(self.cfg.params.max_velocity_mm_s),
            n::SETRV => self.max_w = val.abs().min(self.cfg.params.max_rot_velocity_deg_s),
            n::SETRA => {
                if int > 0 {
                    self.rot_accel = val;
                } else if int < 0 {
                    self.rot_decel = -val;
                }
            }
            n::SETO => self.odo_origin = (self.x, self.y, self.th),
            n::MOVE => self.trans = Trans::Move { remaining: val },
            n::VEL => self.trans = Trans::Velocity(val),
            n::ROTATE | n::RVEL => self.rot = Rot::Velocity(val),
            n::HEAD => {
                let origin = self.odo_origin.2.to_degrees();
                self.rot = Rot::Heading(normalize_deg(val + origin));
            }
            n::DHEAD => self.rot = Rot::Heading(normalize_deg(self.th.to_degrees() + val)),
            n::CONFIG => return vec![self.config_packet().to_packet()],
            n::SONAR => self.sonar_on = int != 0,
            n::STOP => {
                self.trans = Trans::Velocity(0.0);
                self.rot = Rot::Velocity(0.0);
            }
            n::ESTOP => self.halt(),
            n::VEL2 => {
                let (hi, lo) = Arg::unpack(int);
                let div = self.cfg.params.vel2_divisor;
                let (l, r) = (f64::from(hi as i8) * div, f64::from(lo as i8) * div);
                self.trans = Trans::Velocity((l + r) / 2.0);
                let w_rad = (r - l) / 2.0 * self.cfg.params.diff_conv;
                self.rot = Rot::Velocity(w_rad.to_degrees());
            }
            n::BUMPSTALL => self.bump_stall = int,
            // Accepted and meaningless on an emulated line (ARIA may send them).
            n::HOSTBAUD | n::BATTERYINFO | n::IOREQUEST | n::ENCODER | n::JOYINFO => {}
            _ => self.ignored += 1,
        }
        let _ = &cmd.arg;
        Vec::new()
    }

    fn halt(&mut self) {
        self.v = 0.0;
        self.w = 0.0;
        self.trans = Trans::Velocity(0.0);
        self.rot = Rot::Velocity(0.0);
    }

    fn advance_physics(&mut self, now: f64) {
        if now <= self.now {
            return;
        }
        let watchdog = f64::from(self.cfg.watchdog_ms) / 1000.0;
        while self.now < now {
            let dt = (now - self.now).min(0.01);
            self.now += dt;
            if self.session == Session::Open
                && watchdog > 0.0
                && !self.watchdog_tripped
                && self.now - self.last_command > watchdog
            {
                self.watchdog_trip();
            }
            if self.session != Session::Open
                && !self.watchdog_tripped
                && self.now - self.last_command > watchdog
                && (self.v != 0.0 || self.w != 0.0 || self.trans != Trans::Velocity(0.0))
            {
                // The link is gone and nothing feeds the watchdog either.
                self.watchdog_trip();
            }
            self.step(dt);
        }
    }

    fn watchdog_trip(&mut self) {
        self.watchdog_tripped = true;
        self.watchdog_trips += 1;
        self.halt();
    }

    fn step(&mut self, dt: f64) {
        if !self.motors {
            self.v = 0.0;
            self.w = 0.0;
            return;
        }
        let v_des = match self.trans {
            Trans::Velocity(v) => v.clamp(-self.max_v, self.max_v),
            Trans::Move { remaining } => {
                if remaining.abs() < 1.0 {
                    self.trans = Trans::Velocity(0.0);
                    0.0
                } else {
                    remaining.signum() * self.max_v.min((2.0 * self.decel * remaining.abs()).sqrt())
                }
            }
        };
        let w_des = match self.rot {
            Rot::Velocity(w) => w.clamp(-self.max_w, self.max_w),
            Rot::Heading(target) => {
                let err = normalize_deg(target - self.th.to_degrees());
                if err.abs() < 0.5 {
                    self.rot = Rot::Velocity(0.0);
                    0.0
                } else {
                    err.signum() * self.max_w.min((2.0 * self.rot_decel * err.abs()).sqrt())
                }
            }
        };
        self.v = approach(self.v, v_des, self.accel, self.decel, dt);
        self.w = approach(self.w, w_des, self.rot_accel, self.rot_decel, dt);
        self.th += self.w.to_radians() * dt;
        let (nx, ny) = (
            self.x + self.v * self.th.cos() * dt,
            self.y + self.v * self.th.sin() * dt,
        );
        let blocked = self.cfg.world.clearance(nx, ny) < self.cfg.body_radius_mm
            && self.cfg.world.clearance(nx, ny) < self.cfg.world.clearance(self.x, self.y);
        if blocked && self.v != 0.0 {
            self.stalled = true;
            self.bumped_front = self.v > 0.0;
            self.bumped_rear = self.v < 0.0;
            let stall_side = if self.v > 0.0 { 1 } else { 2 };
            if self.bump_stall & stall_side != 0 {
                self.trans = Trans::Velocity(0.0);
            }
            self.v = 0.0;
        } else {
            if let Trans::Move { remaining } = &mut self.trans {
                *remaining -= self.v * dt;
            }
            if self.v != 0.0 {
                self.stalled = false;
                self.bumped_front = false;
                self.bumped_rear = false;
            }
            self.x = nx;
            self.y = ny;
        }
    }

    fn sonar(&self) -> Vec<RawSonar> {
        if !self.sonar_on {
            return Vec::new();
        }
        let max = f64::from(self.cfg.sonar_max_mm);
        self.cfg
            .params
            .sonar
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let (c, s) = (self.th.cos(), self.th.sin());
                let ox = self.x + c * d.x_mm - s * d.y_mm;
                let oy = self.y + s * d.x_mm + c * d.y_mm;
                let heading = self.th + d.heading_deg.to_radians();
                // Three rays across the ±10° of the beam that matter most.
                let range = [-10f64, 0.0, 10.0]
                    .iter()
                    .filter_map(|off| self.cfg.world.ray(ox, oy, heading + off.to_radians()))
                    .fold(max, f64::min);
                RawSonar {
                    disc: i as u8,
                    range: range.round().clamp(0.0, max) as u16,
                }
            })
            .collect()
    }

    /// The SIP describing the robot now.
    pub fn sip(&self) -> Sip {
        let p = &self.cfg.params;
        let (ox, oy, oth) = self.odo_origin;
        // Odometry frame: relative to the last SETO (or the start).
        let (dx, dy) = (self.x - ox, self.y - oy);
        let (c, s) = (oth.cos(), oth.sin());
        let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
        let counts = |mm: f64| ((mm / p.dist_conv_mm).round() as i64).rem_euclid(0x8000) as u16;
        let th_units = ((self.th - oth) / p.angle_conv_rad).round() as i64;
        let th_units = (th_units + 2048).rem_euclid(4096) - 2048;
        let w_rad = self.w.to_radians();
        let half_track = 1.0 / p.diff_conv;
        let left = ((self.v - w_rad * half_track) / p.vel_conv).round() as i16;
        let right = ((self.v + w_rad * half_track) / p.vel_conv).round() as i16;
        let mut stall_bump = 0u16;
        if self.stalled {
            stall_bump |= 0x0101;
        }
        if self.bumped_front {
            stall_bump |= 0x1F << 9;
        }
        if self.bumped_rear {
            stall_bump |= 0x1F << 1;
        }
        let mut flags = 0u16;
        if self.motors {
            flags |= 1;
        }
        if self.sonar_on {
            flags |= 0x1E;
        }
        let battery_x10 = (self.cfg.battery_volts * 10.0).round().clamp(0.0, 65535.0) as u16;
        Sip {
            // Always 0x32 (see the module doc: ARIA's reconnect needs it).
            moving: false,
            x: counts(lx),
            y: counts(ly),
            theta: th_units as i16,
            left_vel: left,
            right_vel: right,
            battery: battery_x10.min(255) as u8,
            stall_bump,
            control: 0,
            flags,
            compass: 0,
            sonar: self.sonar(),
            tail: Some(SipTail {
                digital_in: 0xFF,
                battery_x10: Some(battery_x10),
                charge_state: Some(0),
                rot_vel: Some((self.w * 10.0).round() as i16),
                fault_flags: Some(0),
                ..SipTail::default()
            }),
        }
    }
}

fn approach(current: f64, target: f64, accel: f64, decel: f64, dt: f64) -> f64 {
    let speeding_up = target.abs() > current.abs() && target * current >= 0.0;
    let rate = if speeding_up { accel } else { decel }.max(1.0);
    let step = rate * dt;
    current + (target - current).clamp(-step, step)
}

impl super::server::Device for P3atSim {
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        P3atSim::receive(self, bytes, now)
    }
    fn advance(&mut self, now: f64) -> Vec<u8> {
        P3atSim::advance(self, now)
    }
    fn disconnect(&mut self) {
        P3atSim::disconnect(self)
    }
    fn next_event_at(&self) -> Option<f64> {
        self.next_sip_at()
    }
    fn stale_after_s(&self) -> Option<f64> {
        // A live ARIA or robot-io client sends at least a PULSE every 500 ms.
        Some(f64::from(self.cfg.watchdog_ms.max(1000)) / 1000.0)
    }
}

/// A [`P3atSim`] served on TCP or a pty from a background thread.
///
/// ```
/// use robot_io::sim::{EmulatorConfig, P3atEmulator};
/// let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default())?;
/// let robot = robot_io::arcos::P3at::connect(&emu.address())?;
/// assert_eq!(robot.identity()?.subclass, "p3at");
/// # Ok::<(), robot_io::Error>(())
/// ```
#[derive(Debug)]
pub struct P3atEmulator {
    server: super::server::Server<P3atSim>,
}

impl P3atEmulator {
    /// Listens on `addr` (`"127.0.0.1:8101"` like MobileSim; port 0 picks a free one).
    pub fn serve_tcp(addr: &str, cfg: EmulatorConfig) -> Result<Self> {
        Ok(Self {
            server: super::server::Server::tcp(addr, P3atSim::new(cfg), "p3at-emulator")?,
        })
    }

    /// Serves on a new pseudo-terminal; [`P3atEmulator::address`] is the path to open.
    #[cfg(feature = "serial")]
    pub fn serve_pty(cfg: EmulatorConfig) -> Result<Self> {
        Ok(Self {
            server: super::server::Server::pty(P3atSim::new(cfg), "p3at-emulator")?,
        })
    }

    /// Where a client connects: `tcp://127.0.0.1:PORT` or a pty path.
    pub fn address(&self) -> String {
        self.server.address()
    }

    /// The robot's ground truth now.
    pub fn truth(&self) -> Truth {
        self.server.with(|s| s.truth())
    }

    /// Runs `f` on the simulation (e.g. to read its decoder statistics).
    pub fn with_sim<R>(&self, f: impl FnOnce(&mut P3atSim) -> R) -> R {
        self.server.with(f)
    }

    /// Makes the robot fall silent (`true`): it keeps running but sends nothing, as if its
    /// transmit line were cut. For testing client timeouts.
    pub fn set_silent(&self, silent: bool) {
        self.server.set_silent(silent);
    }

    /// Runs the emulator clock at `scale` times real time from now on: 0 pauses it (then move
    /// it with [`P3atEmulator::step_clock`]), 10 runs ten times faster (SIPs come every 10 ms
    /// of real time). Every emulated time — SIP cycle, watchdog, accelerations — follows the
    /// clock; a client's keep-alive (500 ms real) does not, so above 4× give the emulator a
    /// longer `watchdog_ms` (or 0) or the watchdog trips between keep-alives.
    pub fn set_time_scale(&self, scale: f64) -> Result<()> {
        self.server.set_time_scale(scale)
    }

    /// The clock's rate relative to real time (1 unless changed).
    pub fn time_scale(&self) -> f64 {
        self.server.time_scale()
    }

    /// The emulator clock now, s (the time [`Truth::time_s`] catches up to).
    pub fn clock_s(&self) -> f64 {
        self.server.clock_s()
    }

    /// Moves the emulator clock forward by `seconds` at once (0–3600); the robot moves (in
    /// 10 ms physics steps) and, within 10 ms of real time, a SIP reports where it got to. With
    /// the clock paused (`set_time_scale(0.0)`) this runs the robot in lock step with a
    /// simulation; no SIP comes while paused, so give the client a long
    /// [`crate::P3atConfig::silence_timeout`].
    pub fn step_clock(&self, seconds: f64) -> Result<()> {
        self.server.step_clock(seconds)
    }

    /// Stops serving and closes the listener / pty (the robot is "switched off").
    pub fn shutdown(self) {
        self.server.shutdown();
    }
}
