//! A software Sony EVI-D30 speaking VISCA: two command sockets, ACK/Completion, syntax,
//! buffer-full and not-executable errors, pan/tilt at the commanded speed inside the D30
//! limits, zoom, inquiry replies in the D30 layout.
//!
//! Choices where VISCA.md leaves room (each deliberate, each tested):
//! * Continuous drives (pan-tilt drive, zoom tele/wide/stop, focus) complete right after their
//!   ACK; absolute/relative moves, Home, Reset and Zoom Direct hold their socket until the
//!   motion ends (§4 rule 6).
//! * A new command for an axis group supersedes the running one of that group: pan-tilt
//!   commands supersede a pan-tilt move, zoom commands (Tele, Wide, Stop, Direct) a Zoom
//!   Direct. The old socket gets its Completion at that moment (the head stops obeying it), so
//!   a Drive Stop or Zoom Stop always stops, and two moves can never hold both sockets for ever.
//! * **Every ACKed command gets a Completion or an error**: Power Off ends running moves with
//!   `6y 04` (cancelled) on their sockets before it completes.
//! * Targets outside the mechanical range (±880 pan / ±300 tilt units) are syntax errors, for
//!   absolute and relative moves alike (a relative move is checked against the position when
//!   it arrives); targets inside the mechanical range but outside a user limit window are
//!   clamped to the window (that is what the window is for); drives stop at the window.
//! * Address Set takes any start number 1–7 and answers with the next one.
//! * The decoder resynchronises on a header byte (bit 7 set) as well as on `FF`: every byte of
//!   a controller's message is below 0x80, so garbage without a terminator cannot swallow the
//!   command that follows it.
//! * Speed bytes on an axis whose direction is "stop" are not checked (third-party clients
//!   send 00 or 0x15 there, §4 rule 7); otherwise pan 1–0x18, tilt 1–0x14.
//! * In standby only Power On, inquiries, IF_Clear, Address Set and Cancel work; other
//!   commands get ACK then "not executable" (§4 rule 8).

use super::server::{Device, Server};
use crate::error::{Error, Result, ViscaErrorCode};
use crate::visca::command::{
    Command, Corner, Inquiry, PanDirection, TiltDirection, MAX_PAN_SPEED, MAX_TILT_SPEED,
    PAN_LIMIT, TILT_LIMIT, ZOOM_MAX,
};
use crate::visca::frame::{to_nibbles, Frame, FrameDecoder, FrameError, FrameStats};
use crate::visca::reply::Reply;
use crate::visca::units::{pan_rate_units, tilt_rate_units, PanTilt};

/// How the emulated camera identifies itself.
#[derive(Debug, Clone)]
pub struct CameraConfig {
    /// Vendor id in CAM_VersionInq. Default 0x0020 (Sony per FCB / libVISCA).
    pub vendor: u16,
    /// Model id. Default 0x0402 (EVI-D30/D31).
    pub model: u16,
    /// ROM version. Default 0x0100.
    pub rom: u16,
    /// NTSC (EVI-D30, `true`) or PAL (EVI-D31).
    pub ntsc: bool,
    /// Seconds for a full wide↔tele zoom at speed 7. Default 2.
    pub zoom_full_range_s: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            vendor: 0x0020,
            model: 0x0402,
            rom: 0x0100,
            ntsc: true,
            zoom_full_range_s: 2.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Job {
    /// Move to target at rates (units/s); `then` = a second leg (Reset runs to the end stop
    /// and back to the centre).
    PanTilt {
        pan: f64,
        tilt: f64,
        pan_rate: f64,
        tilt_rate: f64,
        then: Option<(f64, f64)>,
    },
    Zoom {
        target: f64,
        rate: f64,
    },
}

/// The camera's ground truth, for tests and closed loops.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraTruth {
    /// Pan, degrees (right positive), unrounded.
    pub pan_deg: f64,
    /// Tilt, degrees (up positive), unrounded.
    pub tilt_deg: f64,
    /// Zoom position 0 (wide) … 1023 (tele), unrounded.
    pub zoom: f64,
    /// Powered on (not in standby).
    pub power: bool,
    /// Sockets (1, 2) holding a running command.
    pub busy_sockets: Vec<u8>,
    /// Emulator clock, s.
    pub time_s: f64,
}

/// The EVI-D30 as a state machine over bytes and time.
#[derive(Debug, Clone)]
pub struct CameraSim {
    cfg: CameraConfig,
    dec: FrameDecoder,
    address: u8,
    now: f64,
    power: bool,
    pan: f64,
    tilt: f64,
    /// Continuous drive velocity, units/s.
    pan_vel: f64,
    tilt_vel: f64,
    zoom: f64,
    zoom_vel: f64,
    focus: u16,
    focus_auto: bool,
    limits: (f64, f64, f64, f64),
    sockets: [Option<Job>; 2],
    errors_sent: u64,
}

impl CameraSim {
    /// A powered-on camera at home, address 1.
    pub fn new(cfg: CameraConfig) -> Self {
        Self {
            cfg,
            dec: FrameDecoder::with_header_resync(),
            address: 1,
            now: 0.0,
            power: true,
            pan: 0.0,
            tilt: 0.0,
            pan_vel: 0.0,
            tilt_vel: 0.0,
            zoom: 0.0,
            zoom_vel: 0.0,
            focus: 0x1000,
            focus_auto: true,
            limits: full_limits(),
            sockets: [None, None],
            errors_sent: 0,
        }
    }

    /// Position now, degrees.
    pub fn position(&self) -> PanTilt {
        PanTilt::from_units(self.pan.round() as i16, self.tilt.round() as i16)
    }

    /// Position now, raw units.
    pub fn position_units(&self) -> (i16, i16) {
        (self.pan.round() as i16, self.tilt.round() as i16)
    }

    /// The ground truth now.
    pub fn truth(&self) -> CameraTruth {
        CameraTruth {
            pan_deg: self.pan / crate::visca::units::PAN_UNITS_PER_DEG,
            tilt_deg: self.tilt / crate::visca::units::TILT_UNITS_PER_DEG,
            zoom: self.zoom,
            power: self.power,
            busy_sockets: self.busy_sockets(),
            time_s: self.now,
        }
    }

    /// Zoom position 0–0x3FF.
    pub fn zoom_position(&self) -> u16 {
        self.zoom.round() as u16
    }

    /// Whether the camera is on.
    pub fn power(&self) -> bool {
        self.power
    }

    /// Which sockets hold a running command.
    pub fn busy_sockets(&self) -> Vec<u8> {
        (1..=2)
            .filter(|&y| self.sockets[usize::from(y - 1)].is_some())
            .collect()
    }

    /// Frame statistics of the bytes received.
    pub fn frame_stats(&self) -> FrameStats {
        self.dec.stats()
    }

    /// Error replies sent so far.
    pub fn errors_sent(&self) -> u64 {
        self.errors_sent
    }

    fn reply(&mut self, out: &mut Vec<u8>, r: Reply) {
        if matches!(r, Reply::Error { .. }) {
            self.errors_sent += 1;
        }
        // Replies we build are always well-formed frames.
        if let Ok(b) = r.to_frame(self.address).encode() {
            out.extend_from_slice(&b);
        }
    }

    /// Bytes received at `now` (s); returns the replies.
    pub fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        let mut out = self.advance(now);
        self.dec.push(bytes);
        while let Some(event) = self.dec.next_event() {
            match event {
                Ok(frame) => self.handle(&frame, &mut out),
                Err(FrameError::TooLong { header }) if header & 0x07 == self.address => self.reply(
                    &mut out,
                    Reply::Error {
                        socket: 0,
                        code: ViscaErrorCode::MessageLength,
                    },
                ),
                Err(_) => {}
            }
        }
        out
    }

    fn handle(&mut self, frame: &Frame, out: &mut Vec<u8>) {
        if frame.sender() != 0 {
            return; // another camera's reply on a chain
        }
        let for_us = frame.is_broadcast() || frame.receiver() == self.address;
        if !for_us {
            return;
        }
        let Some(cmd) = Command::parse(frame) else {
            if !frame.is_broadcast() {
                self.reply(out, syntax());
            }
            return;
        };
        match cmd {
            Command::AddressSet => {
                // The parser admits start numbers 1–7 only.
                if let [_, n] = frame.message.as_slice() {
                    self.address = (*n).clamp(1, 7);
                    let wire = Reply::AddressSet {
                        next: self.address + 1,
                    };
                    // The reply goes on along the chain as a broadcast (`88 30 0n FF`).
                    if let Ok(b) = wire.to_frame(0).encode() {
                        out.extend_from_slice(&b);
                    }
                }
            }
            Command::IfClear { broadcast } => {
                self.sockets = [None, None];
                self.pan_vel = 0.0;
                self.tilt_vel = 0.0;
                self.zoom_vel = 0.0;
                if broadcast {
                    if let Ok(b) = Reply::IfClearBroadcast.to_frame(0).encode() {
                        out.extend_from_slice(&b);
                    }
                } else {
                    self.reply(
                        out,
                        Reply::Completion {
                            socket: 0,
                            data: Vec::new(),
                        },
                    );
                }
            }
            _ if frame.is_broadcast() => {}
            Command::Cancel { socket } => {
                let idx = usize::from(socket).wrapping_sub(1);
                let code = match self.sockets.get_mut(idx) {
                    Some(slot @ Some(_)) => {
                        if let Some(Job::Zoom { .. }) = slot.take() {
                            self.zoom_vel = 0.0;
                        }
                        ViscaErrorCode::Cancelled
                    }
                    _ => ViscaErrorCode::NoSocket,
                };
                self.reply(out, Reply::Error { socket, code });
            }
            Command::Inquiry(q) => {
                let data = self.inquiry(q);
                self.reply(out, Reply::Completion { socket: 0, data });
            }
            cmd => self.command(cmd, out),
        }
    }

    fn inquiry(&self, q: Inquiry) -> Vec<u8> {
        let (pan, tilt) = self.position_units();
        match q {
            Inquiry::Power => vec![if self.power { 0x02 } else { 0x03 }],
            Inquiry::ZoomPosition => to_nibbles(self.zoom_position()).to_vec(),
            Inquiry::FocusMode => vec![if self.focus_auto { 0x02 } else { 0x03 }],
            Inquiry::FocusPosition => to_nibbles(self.focus).to_vec(),
            Inquiry::PanTiltMode => vec![0x00, 0x00],
            Inquiry::PanTiltMaxSpeed => vec![MAX_PAN_SPEED, MAX_TILT_SPEED],
            Inquiry::PanTiltPosition => {
                let mut v = to_nibbles(pan as u16).to_vec();
                v.extend_from_slice(&to_nibbles(tilt as u16));
                v
            }
            Inquiry::Version => {
                let mut v = Vec::new();
                v.extend_from_slice(&self.cfg.vendor.to_be_bytes());
                v.extend_from_slice(&self.cfg.model.to_be_bytes());
                v.extend_from_slice(&self.cfg.rom.to_be_bytes());
                v.push(0x02);
                // None of these may be FF on the wire.
                v.iter_mut().for_each(|b| *b = (*b).min(0xFE));
                v
            }
            Inquiry::VideoSystem => vec![if self.cfg.ntsc { 0x00 } else { 0x01 }],
        }
    }

    fn free_socket(&self) -> Option<u8> {
        (1..=2).find(|&y| self.sockets[usize::from(y - 1)].is_none())
    }

    /// Ends a running pan-tilt job (superseded): its socket completes now.
    fn supersede_pan_tilt(&mut self, out: &mut Vec<u8>) {
        self.supersede(out, |j| matches!(j, Job::PanTilt { .. }));
    }

    /// Ends a running zoom job (superseded): its socket completes now.
    fn supersede_zoom(&mut self, out: &mut Vec<u8>) {
        self.supersede(out, |j| matches!(j, Job::Zoom { .. }));
    }

    fn supersede(&mut self, out: &mut Vec<u8>, which: impl Fn(&Job) -> bool) {
        for y in 1..=2u8 {
            if self.sockets[usize::from(y - 1)]
                .as_ref()
                .is_some_and(&which)
            {
                self.sockets[usize::from(y - 1)] = None;
                self.reply(
                    out,
                    Reply::Completion {
                        socket: y,
                        data: Vec::new(),
                    },
                );
            }
        }
    }

    fn command(&mut self, cmd: Command, out: &mut Vec<u8>) {
        // Parameter checks first: a syntax error never occupies a socket.
        if !self.valid(&cmd) {
            self.reply(out, syntax());
            return;
        }
        let Some(y) = self.free_socket() else {
            self.reply(
                out,
                Reply::Error {
                    socket: 0,
                    code: ViscaErrorCode::BufferFull,
                },
            );
            return;
        };
        self.reply(out, Reply::Ack { socket: y });
        let done = |s: &mut Self, out: &mut Vec<u8>| {
            s.reply(
                out,
                Reply::Completion {
                    socket: y,
                    data: Vec::new(),
                },
            )
        };
        if !self.power && cmd != Command::Power(true) && cmd != Command::Power(false) {
            self.reply(
                out,
                Reply::Error {
                    socket: y,
                    code: ViscaErrorCode::NotExecutable,
                },
            );
            return;
        }
        let (pmin, pmax, tmin, tmax) = self.limits;
        let job = match cmd {
            Command::PanTiltDrive {
                pan,
                tilt,
                pan_speed,
                tilt_speed,
            } => {
                self.supersede_pan_tilt(out);
                self.pan_vel = match pan {
                    PanDirection::Left => -pan_rate_units(pan_speed),
                    PanDirection::Right => pan_rate_units(pan_speed),
                    PanDirection::Stop => 0.0,
                };
                self.tilt_vel = match tilt {
                    TiltDirection::Up => tilt_rate_units(tilt_speed),
                    TiltDirection::Down => -tilt_rate_units(tilt_speed),
                    TiltDirection::Stop => 0.0,
                };
                None
            }
            Command::AbsolutePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => Some(self.move_job(
                f64::from(pan).clamp(pmin, pmax),
                f64::from(tilt).clamp(tmin, tmax),
                pan_speed,
                tilt_speed,
                out,
            )),
            Command::RelativePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => {
                // In the mechanical range (checked in `valid`); clamped to the user window.
                let (tp, tt) = (
                    (self.pan + f64::from(pan)).clamp(pmin, pmax),
                    (self.tilt + f64::from(tilt)).clamp(tmin, tmax),
                );
                Some(self.move_job(tp, tt, pan_speed, tilt_speed, out))
            }
            Command::Home => Some(self.move_job(0.0, 0.0, MAX_PAN_SPEED, MAX_TILT_SPEED, out)),
            Command::Reset => {
                let mut j = self.move_job(pmax, tmax, MAX_PAN_SPEED, MAX_TILT_SPEED, out);
                if let Job::PanTilt { then, .. } = &mut j {
                    *then = Some((0.0, 0.0));
                }
                Some(j)
            }
            Command::LimitSet { corner, pan, tilt } => {
                let (p, t) = (f64::from(pan), f64::from(tilt));
                match corner {
                    Corner::UpRight => {
                        self.limits.1 = p;
                        self.limits.3 = t;
                    }
                    Corner::DownLeft => {
                        self.limits.0 = p;
                        self.limits.2 = t;
                    }
                }
                None
            }
            Command::LimitClear { corner } => {
                let full = full_limits();
                match corner {
                    Corner::UpRight => {
                        self.limits.1 = full.1;
                        self.limits.3 = full.3;
                    }
                    Corner::DownLeft => {
                        self.limits.0 = full.0;
                        self.limits.2 = full.2;
                    }
                }
                None
            }
            Command::Power(on) => {
                self.power = on;
                if !on {
                    for s in 1..=2u8 {
                        if self.sockets[usize::from(s - 1)].take().is_some() {
                            self.reply(
                                out,
                                Reply::Error {
                                    socket: s,
                                    code: ViscaErrorCode::Cancelled,
                                },
                            );
                        }
                    }
                    self.pan_vel = 0.0;
                    self.tilt_vel = 0.0;
                    self.zoom_vel = 0.0;
                }
                None
            }
            Command::ZoomStop => {
                self.supersede_zoom(out);
                self.zoom_vel = 0.0;
                None
            }
            Command::ZoomTele(p) | Command::ZoomWide(p) => {
                self.supersede_zoom(out);
                let rate = self.zoom_rate(p.unwrap_or(4));
                self.zoom_vel = if matches!(cmd, Command::ZoomTele(_)) {
                    rate
                } else {
                    -rate
                };
                None
            }
            Command::ZoomDirect(z) => {
                self.supersede_zoom(out);
                self.zoom_vel = 0.0;
                Some(Job::Zoom {
                    target: f64::from(z),
                    rate: self.zoom_rate(7),
                })
            }
            Command::FocusAuto(on) => {
                self.focus_auto = on;
                None
            }
            Command::FocusDirect(f) => {
                self.focus = f;
                None
            }
            Command::FocusStop | Command::FocusFar | Command::FocusNear => None,
            // Handled before: address set, IF_Clear, cancel, inquiries.
            _ => None,
        };
        match job {
            None => done(self, out),
            Some(j) => self.sockets[usize::from(y - 1)] = Some(j),
        }
    }

    fn zoom_rate(&self, p: u8) -> f64 {
        f64::from(ZOOM_MAX) / self.cfg.zoom_full_range_s.max(0.01) * f64::from(p.clamp(2, 7)) / 7.0
    }

    fn move_job(&mut self, pan: f64, tilt: f64, vv: u8, ww: u8, out: &mut Vec<u8>) -> Job {
        self.supersede_pan_tilt(out);
        self.pan_vel = 0.0;
        self.tilt_vel = 0.0;
        Job::PanTilt {
            pan,
            tilt,
            pan_rate: pan_rate_units(vv),
            tilt_rate: tilt_rate_units(ww),
            then: None,
        }
    }

    fn valid(&self, cmd: &Command) -> bool {
        let pan_ok = |v: u8| (1..=MAX_PAN_SPEED).contains(&v);
        let tilt_ok = |v: u8| (1..=MAX_TILT_SPEED).contains(&v);
        let in_range = |p: i16, t: i16| p.abs() <= PAN_LIMIT && t.abs() <= TILT_LIMIT;
        match *cmd {
            Command::PanTiltDrive {
                pan,
                tilt,
                pan_speed,
                tilt_speed,
            } => {
                (pan == PanDirection::Stop || pan_ok(pan_speed))
                    && (tilt == TiltDirection::Stop || tilt_ok(tilt_speed))
            }
            Command::AbsolutePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => pan_ok(pan_speed) && tilt_ok(tilt_speed) && in_range(pan, tilt),
            Command::RelativePosition {
                pan_speed,
                tilt_speed,
                pan,
                tilt,
            } => {
                let (tp, tt) = (self.pan + f64::from(pan), self.tilt + f64::from(tilt));
                pan_ok(pan_speed)
                    && tilt_ok(tilt_speed)
                    && tp.abs() <= f64::from(PAN_LIMIT)
                    && tt.abs() <= f64::from(TILT_LIMIT)
            }
            Command::LimitSet { pan, tilt, .. } => in_range(pan, tilt),
            Command::ZoomTele(Some(p)) | Command::ZoomWide(Some(p)) => (2..=7).contains(&p),
            Command::ZoomDirect(z) => z <= ZOOM_MAX,
            Command::FocusDirect(f) => (0x1000..=0x9FFF).contains(&f),
            _ => true,
        }
    }

    /// Time passes to `now`; returns Completions of motions that finished.
    pub fn advance(&mut self, now: f64) -> Vec<u8> {
        let mut out = Vec::new();
        if now <= self.now {
            return out;
        }
        let dt = now - self.now;
        self.now = now;
        let (pmin, pmax, tmin, tmax) = self.limits;
        self.pan = (self.pan + self.pan_vel * dt).clamp(pmin.min(self.pan), pmax.max(self.pan));
        self.tilt =
            (self.tilt + self.tilt_vel * dt).clamp(tmin.min(self.tilt), tmax.max(self.tilt));
        self.zoom = (self.zoom + self.zoom_vel * dt).clamp(0.0, f64::from(ZOOM_MAX));
        for y in 1..=2u8 {
            let idx = usize::from(y - 1);
            let Some(job) = self.sockets[idx] else {
                continue;
            };
            let finished = match job {
                Job::PanTilt {
                    pan,
                    tilt,
                    pan_rate,
                    tilt_rate,
                    then,
                } => {
                    self.pan = step_towards(self.pan, pan, pan_rate * dt);
                    self.tilt = step_towards(self.tilt, tilt, tilt_rate * dt);
                    let arrived = self.pan == pan && self.tilt == tilt;
                    match (arrived, then) {
                        (true, Some((p, t))) => {
                            self.sockets[idx] = Some(Job::PanTilt {
                                pan: p,
                                tilt: t,
                                pan_rate,
                                tilt_rate,
                                then: None,
                            });
                            false
                        }
                        (arrived, _) => arrived,
                    }
                }
                Job::Zoom { target, rate } => {
                    self.zoom = step_towards(self.zoom, target, rate * dt);
                    self.zoom == target
                }
            };
            if finished {
                self.sockets[idx] = None;
                self.reply(
                    &mut out,
                    Reply::Completion {
                        socket: y,
                        data: Vec::new(),
                    },
                );
            }
        }
        out
    }
}

fn bind_udp(addr: &str) -> Result<std::net::UdpSocket> {
    use std::net::ToSocketAddrs;
    let ctx = || format!("binding udp://{addr}");
    let target = addr
        .to_socket_addrs()
        .map_err(|e| Error::io(ctx(), e))?
        .next()
        .ok_or_else(|| Error::io(ctx(), std::io::Error::other("no address")))?;
    let socket = socket2::Socket::new(
        socket2::Domain::for_address(target),
        socket2::Type::DGRAM,
        Some(socket2::Protocol::UDP),
    )
    .map_err(|e| Error::io(ctx(), e))?;
    socket
        .set_reuse_address(true)
        .map_err(|e| Error::io(ctx(), e))?;
    socket
        .bind(&target.into())
        .map_err(|e| Error::io(ctx(), e))?;
    Ok(socket.into())
}

fn full_limits() -> (f64, f64, f64, f64) {
    (
        -f64::from(PAN_LIMIT),
        f64::from(PAN_LIMIT),
        -f64::from(TILT_LIMIT),
        f64::from(TILT_LIMIT),
    )
}

fn syntax() -> Reply {
    Reply::Error {
        socket: 0,
        code: ViscaErrorCode::Syntax,
    }
}

fn step_towards(current: f64, target: f64, step: f64) -> f64 {
    if (target - current).abs() <= step {
        target
    } else {
        current + step * (target - current).signum()
    }
}

impl Device for CameraSim {
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        CameraSim::receive(self, bytes, now)
    }
    fn advance(&mut self, now: f64) -> Vec<u8> {
        CameraSim::advance(self, now)
    }
    fn disconnect(&mut self) {
        self.dec.clear();
    }
    fn next_event_at(&self) -> Option<f64> {
        // Poll every 10 ms while something moves, so Completions are prompt.
        (self.sockets.iter().any(Option::is_some)).then_some(self.now + TICK_S)
    }
    fn stale_after_s(&self) -> Option<f64> {
        // A camera has no session to protect: the newest controller takes over.
        None
    }
}

/// The served emulator's simulation step, s: Completions come at most this late, and unit
/// tests of camera jobs step the state machine by it.
pub const TICK_S: f64 = 0.01;

/// A [`CameraSim`] served on a pty (as on its RS-232 port) or TCP.
///
/// ```
/// let emu = robot_io::sim::Evid30Emulator::serve_tcp("127.0.0.1:0", Default::default())?;
/// let mut cam = robot_io::visca::Evid30::open(&emu.address())?;
/// cam.pan_tilt_absolute(10.0, 5.0, None)?;
/// assert!((cam.position()?.pan_deg - 10.0).abs() < 0.2);
/// # Ok::<(), robot_io::Error>(())
/// ```
#[derive(Debug)]
pub struct Evid30Emulator {
    server: Server<CameraSim>,
}

impl Evid30Emulator {
    /// Serves on a new pseudo-terminal; [`Evid30Emulator::address`] is its path.
    #[cfg(feature = "serial")]
    pub fn serve_pty(cfg: CameraConfig) -> Result<Self> {
        Ok(Self {
            server: Server::pty(CameraSim::new(cfg), "evi-d30-emulator")?,
        })
    }

    /// Listens on TCP `addr` (raw VISCA bytes, no VISCA-over-IP header; port 0 = any free).
    pub fn serve_tcp(addr: &str, cfg: CameraConfig) -> Result<Self> {
        Ok(Self {
            server: Server::tcp(addr, CameraSim::new(cfg), "evi-d30-emulator")?,
        })
    }

    /// Listens on UDP `addr` speaking Sony's VISCA over IP (8-byte header, sequence numbers,
    /// control RESET; rules in the crate's `sim::visca_ip` source). Sony cameras use port
    /// 52381; port 0 picks a free one. The socket is bound with `SO_REUSEADDR`, because some
    /// clients (the `visca-over-ip` Python package) bind the camera's port number on their
    /// side too: serve on a loopback address other than theirs (e.g. `127.0.0.2:52381`).
    pub fn serve_udp(addr: &str, cfg: CameraConfig) -> Result<Self> {
        let socket = bind_udp(addr)?;
        let local = socket
            .local_addr()
            .map_err(|e| Error::io(format!("binding udp://{addr}"), e))?;
        Ok(Self {
            server: Server::spawn(
                format!("udp://{local}"),
                CameraSim::new(cfg),
                "evi-d30-visca-ip",
                move |s| super::visca_ip::serve(socket, s),
            )?,
        })
    }

    /// The pty path, `tcp://host:port` or `udp://host:port`.
    pub fn address(&self) -> String {
        self.server.address()
    }

    /// The camera's ground truth now (unrounded pan, tilt, zoom; power; busy sockets).
    pub fn truth(&self) -> CameraTruth {
        self.server.with(|c| c.truth())
    }

    /// Runs the emulator clock at `scale` times real time (0 pauses it, up to 1000); moves
    /// and zooms follow it.
    pub fn set_time_scale(&self, scale: f64) -> Result<()> {
        self.server.set_time_scale(scale)
    }

    /// The clock's rate relative to real time.
    pub fn time_scale(&self) -> f64 {
        self.server.time_scale()
    }

    /// The emulator clock now, s.
    pub fn clock_s(&self) -> f64 {
        self.server.clock_s()
    }

    /// Moves the emulator clock forward by `seconds` at once (0–3600); Completions that came
    /// due go out within the next tick.
    pub fn step_clock(&self, seconds: f64) -> Result<()> {
        self.server.step_clock(seconds)
    }

    /// Makes the camera fall silent (`true`): it keeps running but sends nothing.
    pub fn set_silent(&self, silent: bool) {
        self.server.set_silent(silent);
    }

    /// Runs `f` on the camera state.
    pub fn with_camera<R>(&self, f: impl FnOnce(&mut CameraSim) -> R) -> R {
        self.server.with(f)
    }

    /// The head's position now.
    pub fn position(&self) -> PanTilt {
        self.server.with(|c| c.position())
    }

    /// Stops serving.
    pub fn shutdown(self) {
        self.server.shutdown();
    }
}
