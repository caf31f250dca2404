//! The EVI-D30 client: synchronous, every read under a deadline, sockets tracked.
//!
//! [`Evid30::send`] returns at the ACK with the socket the camera chose; the Completion is
//! collected separately by [`Evid30::wait_completion`] (replies for other sockets that arrive
//! meanwhile are kept, never lost). [`Evid30::stop`] and [`Evid30::cancel`] go out at once:
//! stop first cancels whatever holds a socket, so it can never be refused as "buffer full".

use super::command::{
    Command, Corner, Inquiry, PanDirection, TiltDirection, MAX_PAN_SPEED, MAX_TILT_SPEED, ZOOM_MAX,
};
use super::frame::{from_nibbles, FrameDecoder, FrameStats};
use super::reply::Reply;
use super::units::{
    pan_speed_code, pan_units, tilt_speed_code, tilt_units, PanTilt, MAX_PAN_DEG_S, MAX_TILT_DEG_S,
};
use crate::error::{Error, Result, ViscaErrorCode};
use crate::transport::{self, Transport};
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// How an [`Evid30`] talks to the camera.
#[derive(Debug, Clone)]
pub struct Evid30Config {
    /// Camera address on the chain. Default 1.
    pub camera: u8,
    /// Deadline for any single reply (ACK, inquiry answer). Default 1 s (a D30 answers within a
    /// video field, 17 ms).
    pub reply_timeout: Duration,
    /// Deadline for a motion's Completion in the blocking helpers. Default 10 s (a full pan
    /// at the slowest speed takes about 60 s; pass a longer one to `wait_completion` for that).
    pub motion_timeout: Duration,
    /// Send Address Set and IF_Clear on open, as Sony advises. Default `true`.
    pub initialize: bool,
}

impl Default for Evid30Config {
    fn default() -> Self {
        Self {
            camera: 1,
            reply_timeout: Duration::from_secs(1),
            motion_timeout: Duration::from_secs(10),
            initialize: true,
        }
    }
}

/// A socket's outcome once the camera reported it.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Outcome {
    Done,
    Failed(ViscaErrorCode),
}

/// A connection to a Sony EVI-D30 (or [`crate::sim::Evid30Emulator`]).
///
/// ```no_run
/// let mut cam = robot_io::visca::Evid30::open("/dev/ttyUSB1")?;
/// cam.pan_tilt_absolute(30.0, -10.0, None)?;
/// let p = cam.position()?;
/// assert!((p.pan_deg - 30.0).abs() < 0.2);
/// # Ok::<(), robot_io::Error>(())
/// ```
#[derive(Debug)]
pub struct Evid30 {
    t: Box<dyn Transport>,
    dec: FrameDecoder,
    cfg: Evid30Config,
    /// Sockets holding a command the camera has not completed.
    outstanding: HashMap<u8, Command>,
    /// Completions / errors that arrived while waiting for something else.
    finished: HashMap<u8, Outcome>,
    cameras: u8,
}

impl Evid30 {
    /// Opens a serial path (9600 8N1), `tcp://host:port` (raw VISCA bytes) or `udp://host:port`
    /// (Sony's VISCA over IP, port 52381 on Sony cameras) with the default config.
    pub fn open(address: &str) -> Result<Self> {
        Self::open_with(address, Evid30Config::default())
    }

    /// Opens with an explicit configuration.
    pub fn open_with(address: &str, cfg: Evid30Config) -> Result<Self> {
        if !(1..=7).contains(&cfg.camera) {
            return Err(Error::invalid(
                "camera",
                format!("a VISCA address is 1–7, got {}", cfg.camera),
            ));
        }
        if let Some(rest) = address.strip_prefix("udp://") {
            // VISCA over IP: one camera per address, so no Address Set; the transport has
            // sent control RESET; the addressed IF_Clear empties the sockets.
            let t = super::ip::ViscaIpTransport::connect(rest, cfg.reply_timeout)?;
            let initialize = cfg.initialize;
            let mut cam = Self::from_transport(
                Box::new(t),
                Evid30Config {
                    initialize: false,
                    ..cfg
                },
            )?;
            cam.cfg.initialize = initialize;
            cam.cameras = 1;
            if initialize {
                cam.if_clear_addressed()?;
            }
            return Ok(cam);
        }
        let t = transport::open(address, 9600, cfg.reply_timeout.max(Duration::from_secs(2)))?;
        Self::from_transport(t, cfg)
    }

    /// IF_Clear to this camera only (`8x 01 00 01 FF` → `z0 50 FF`).
    fn if_clear_addressed(&mut self) -> Result<()> {
        self.write(&Command::IfClear { broadcast: false })?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        self.read_until(deadline, "IF_Clear completion", |_, r| {
            matches!(r, Reply::Completion { socket: 0, data } if data.is_empty()).then_some(Ok(()))
        })?;
        self.outstanding.clear();
        self.finished.clear();
        Ok(())
    }

    /// Uses an already open transport.
    pub fn from_transport(mut t: Box<dyn Transport>, cfg: Evid30Config) -> Result<Self> {
        t.clear_input()?;
        let mut cam = Self {
            t,
            dec: FrameDecoder::new(),
            cfg,
            outstanding: HashMap::new(),
            finished: HashMap::new(),
            cameras: 0,
        };
        if cam.cfg.initialize {
            cam.address_set()?;
            cam.if_clear()?;
        }
        Ok(cam)
    }

    /// Decoder statistics (frames, bad frames).
    pub fn frame_stats(&self) -> FrameStats {
        self.dec.stats()
    }

    /// Number of cameras the last Address Set found.
    pub fn cameras_on_chain(&self) -> u8 {
        self.cameras
    }

    /// Sockets currently holding an uncompleted command.
    pub fn outstanding_sockets(&self) -> Vec<u8> {
        let mut v: Vec<u8> = self.outstanding.keys().copied().collect();
        v.sort_unstable();
        v
    }

    fn write(&mut self, cmd: &Command) -> Result<()> {
        let bytes = cmd.to_frame(self.cfg.camera).encode()?;
        self.t.write_all(&bytes)
    }

    /// Reads replies until `want` returns `Some`, or the deadline. Completions and errors for
    /// tracked sockets are filed in `finished` on the way.
    fn read_until<T>(
        &mut self,
        deadline: Instant,
        what: &str,
        mut want: impl FnMut(&mut Self, &Reply) -> Option<Result<T>>,
    ) -> Result<T> {
        let started = Instant::now();
        let mut buf = [0u8; 256];
        loop {
            while let Some(frame) = self.dec.next_frame() {
                let Ok((_, reply)) = Reply::parse(&frame) else {
                    continue;
                };
                if let Some(r) = want(self, &reply) {
                    return r;
                }
                let filed = match reply {
                    Reply::Completion { socket, .. } if socket != 0 => {
                        Some((socket, Outcome::Done))
                    }
                    Reply::Error { socket, code } if socket != 0 => {
                        Some((socket, Outcome::Failed(code)))
                    }
                    _ => None,
                };
                if let Some((socket, outcome)) = filed {
                    if self.outstanding.remove(&socket).is_some() {
                        self.finished.insert(socket, outcome);
                    }
                }
            }
            if Instant::now() >= deadline {
                return Err(Error::Timeout {
                    what: format!("{what} from the camera at {}", self.t.describe()),
                    waited: started.elapsed(),
                });
            }
            let n = self.t.read_before(&mut buf, deadline)?;
            self.dec.push(&buf[..n]);
        }
    }

    /// Address Set (`88 30 01 FF`); returns how many cameras answered.
    pub fn address_set(&mut self) -> Result<u8> {
        self.write(&Command::AddressSet)?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        let next = self.read_until(deadline, "Address Set reply", |_, r| match r {
            Reply::AddressSet { next } if (2..=8).contains(next) => Some(Ok(*next)),
            _ => None,
        })?;
        self.cameras = next - 1;
        Ok(self.cameras)
    }

    /// Broadcast IF_Clear: empties both command buffers. Forgets outstanding sockets.
    pub fn if_clear(&mut self) -> Result<()> {
        self.write(&Command::IfClear { broadcast: true })?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        self.read_until(deadline, "IF_Clear echo", |_, r| {
            matches!(r, Reply::IfClearBroadcast).then_some(Ok(()))
        })?;
        self.outstanding.clear();
        self.finished.clear();
        Ok(())
    }

    /// Sends a command and returns at its ACK with the socket it occupies.
    ///
    /// Syntax errors, buffer-full and not-executable come back as [`Error::Camera`]. For
    /// commands the camera answers without an ACK (inquiries, IF_Clear, Cancel) use
    /// [`Evid30::inquire`], [`Evid30::if_clear`], [`Evid30::cancel`].
    pub fn send(&mut self, cmd: &Command) -> Result<u8> {
        if cmd.is_immediate() {
            return Err(Error::invalid(
                "cmd",
                "inquiries, IF_Clear, Address Set and Cancel get no ACK; use their own methods",
            ));
        }
        self.write(cmd)?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        let socket = self.read_until(deadline, "ACK", |_, r| match r {
            Reply::Ack { socket } => Some(Ok(*socket)),
            Reply::Error { socket: 0, code } => Some(Err(Error::Camera {
                socket: 0,
                code: *code,
            })),
            _ => None,
        })?;
        self.finished.remove(&socket);
        self.outstanding.insert(socket, cmd.clone());
        Ok(socket)
    }

    /// Waits for the Completion (or error) of the command in `socket`, at most `timeout`.
    pub fn wait_completion(&mut self, socket: u8, timeout: Duration) -> Result<()> {
        let settle = |o: Outcome| match o {
            Outcome::Done => Ok(()),
            Outcome::Failed(code) => Err(Error::Camera { socket, code }),
        };
        if let Some(o) = self.finished.remove(&socket) {
            return settle(o);
        }
        if !self.outstanding.contains_key(&socket) {
            return Err(Error::invalid(
                "socket",
                format!("socket {socket} holds no command of ours"),
            ));
        }
        let deadline = Instant::now() + timeout;
        let outcome = self.read_until(deadline, "Completion", |_, r| match r {
            Reply::Completion { socket: y, .. } if *y == socket => Some(Ok(Outcome::Done)),
            Reply::Error { socket: y, code } if *y == socket => Some(Ok(Outcome::Failed(*code))),
            _ => None,
        });
        match outcome {
            Ok(o) => {
                self.outstanding.remove(&socket);
                settle(o)
            }
            Err(Error::Timeout { waited, .. }) => Err(Error::Timeout {
                what: format!(
                    "Completion of socket {socket} from the camera at {}",
                    self.t.describe()
                ),
                waited,
            }),
            Err(e) => Err(e),
        }
    }

    /// Sends and waits for the Completion.
    pub fn execute(&mut self, cmd: &Command, timeout: Duration) -> Result<()> {
        let socket = self.send(cmd)?;
        self.wait_completion(socket, timeout)
    }

    /// Cancels the command in `socket` (1 or 2). `Ok(true)` if it was cancelled, `Ok(false)` if
    /// the camera had nothing there (`6y 05`).
    pub fn cancel(&mut self, socket: u8) -> Result<bool> {
        if !(1..=2).contains(&socket) {
            return Err(Error::invalid(
                "socket",
                format!("sockets are 1 and 2, got {socket}"),
            ));
        }
        self.write(&Command::Cancel { socket })?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        let r = self.read_until(deadline, "Cancel reply", |_, r| match r {
            Reply::Error {
                socket: y,
                code: ViscaErrorCode::Cancelled,
            } if *y == socket => Some(Ok(true)),
            Reply::Error {
                socket: y,
                code: ViscaErrorCode::NoSocket,
            } if *y == socket => Some(Ok(false)),
            _ => None,
        });
        // Either way nothing of ours runs there any more (a Completion racing the Cancel was
        // filed in `finished` by read_until).
        self.outstanding.remove(&socket);
        r
    }

    /// Sends an inquiry; returns the data bytes of its answer (`z0 50 data… FF`).
    pub fn inquire(&mut self, q: Inquiry) -> Result<Vec<u8>> {
        self.write(&Command::Inquiry(q))?;
        let deadline = Instant::now() + self.cfg.reply_timeout;
        self.read_until(deadline, "inquiry answer", |_, r| match r {
            Reply::Completion { socket: 0, data } if !data.is_empty() => Some(Ok(data.clone())),
            Reply::Error { socket: 0, code } => Some(Err(Error::Camera {
                socket: 0,
                code: *code,
            })),
            _ => None,
        })
    }

    // ---- the degree-level API ----

    fn speeds(speed_deg_s: Option<f64>) -> Result<(u8, u8)> {
        match speed_deg_s {
            None => Ok((MAX_PAN_SPEED, MAX_TILT_SPEED)),
            Some(s) if s.is_finite() && s > 0.0 && s <= MAX_PAN_DEG_S => {
                Ok((pan_speed_code(s), tilt_speed_code(s)))
            }
            Some(s) => Err(Error::invalid(
                "speed",
                format!(
                    "the EVI-D30 moves at more than 0 and at most {MAX_PAN_DEG_S} deg/s (pan; \
                     tilt tops out at {MAX_TILT_DEG_S}), got {s}"
                ),
            )),
        }
    }

    /// The pan and tilt speeds (deg/s) a move at `speed_deg_s` really runs at: the speed is
    /// quantised to the D30's speed codes (pan steps of 3.33 °/s, tilt 2.5 °/s), raised to the
    /// slowest code and, for tilt, limited to its maximum 50 °/s. `None` is the maximum
    /// (80, 50). An error for speeds outside (0, 80].
    pub fn effective_speeds(speed_deg_s: Option<f64>) -> Result<(f64, f64)> {
        let (p, t) = Self::speeds(speed_deg_s)?;
        Ok((
            f64::from(p) * super::units::PAN_DEG_S_PER_CODE,
            f64::from(t) * super::units::TILT_DEG_S_PER_CODE,
        ))
    }

    fn target(pan_deg: f64, tilt_deg: f64) -> Result<(i16, i16)> {
        let pan = pan_units(pan_deg).ok_or_else(|| {
            Error::invalid(
                "pan_deg",
                format!("the EVI-D30 pans −100…100°, got {pan_deg}"),
            )
        })?;
        let tilt = tilt_units(tilt_deg).ok_or_else(|| {
            Error::invalid(
                "tilt_deg",
                format!("the EVI-D30 tilts −25…25°, got {tilt_deg}"),
            )
        })?;
        Ok((pan, tilt))
    }

    /// Starts an absolute move; returns its socket (see [`Evid30::wait_completion`]).
    /// `speed_deg_s` = `None` is the maximum (80 °/s pan, 50 °/s tilt); otherwise it must lie
    /// in (0, 80] and runs as [`Evid30::effective_speeds`] says.
    pub fn start_pan_tilt_absolute(
        &mut self,
        pan_deg: f64,
        tilt_deg: f64,
        speed_deg_s: Option<f64>,
    ) -> Result<u8> {
        let (pan, tilt) = Self::target(pan_deg, tilt_deg)?;
        let (pan_speed, tilt_speed) = Self::speeds(speed_deg_s)?;
        self.send(&Command::AbsolutePosition {
            pan_speed,
            tilt_speed,
            pan,
            tilt,
        })
    }

    /// Moves to an absolute position and waits until the camera reports it done.
    pub fn pan_tilt_absolute(
        &mut self,
        pan_deg: f64,
        tilt_deg: f64,
        speed_deg_s: Option<f64>,
    ) -> Result<()> {
        let s = self.start_pan_tilt_absolute(pan_deg, tilt_deg, speed_deg_s)?;
        let t = self.cfg.motion_timeout;
        self.wait_completion(s, t)
    }

    /// Moves by an offset in degrees and waits.
    pub fn pan_tilt_relative(
        &mut self,
        pan_deg: f64,
        tilt_deg: f64,
        speed_deg_s: Option<f64>,
    ) -> Result<()> {
        let (pan, tilt) = (
            (pan_deg * super::units::PAN_UNITS_PER_DEG).round(),
            (tilt_deg * super::units::TILT_UNITS_PER_DEG).round(),
        );
        if !(pan.abs() <= 1760.0 && tilt.abs() <= 600.0) {
            return Err(Error::invalid(
                "pan_deg",
                "a relative move spans at most ±200° / ±50°",
            ));
        }
        let (pan_speed, tilt_speed) = Self::speeds(speed_deg_s)?;
        let s = self.send(&Command::RelativePosition {
            pan_speed,
            tilt_speed,
            pan: pan as i16,
            tilt: tilt as i16,
        })?;
        let t = self.cfg.motion_timeout;
        self.wait_completion(s, t)
    }

    /// Continuous drive in one of the 8 directions (or stop) at speed codes (1–0x18, 1–0x14).
    pub fn drive(
        &mut self,
        pan: PanDirection,
        tilt: TiltDirection,
        pan_speed: u8,
        tilt_speed: u8,
    ) -> Result<()> {
        if !(1..=MAX_PAN_SPEED).contains(&pan_speed) {
            return Err(Error::invalid(
                "pan_speed",
                format!("pan speed codes are 1–{MAX_PAN_SPEED}, got {pan_speed}"),
            ));
        }
        if !(1..=MAX_TILT_SPEED).contains(&tilt_speed) {
            return Err(Error::invalid(
                "tilt_speed",
                format!("tilt speed codes are 1–{MAX_TILT_SPEED}, got {tilt_speed}"),
            ));
        }
        let cmd = Command::PanTiltDrive {
            pan,
            tilt,
            pan_speed,
            tilt_speed,
        };
        let s = self.send(&cmd)?;
        let t = self.cfg.reply_timeout;
        self.wait_completion(s, t)
    }

    /// Stops pan and tilt at once: cancels whatever occupies a socket, then Drive Stop.
    pub fn stop(&mut self) -> Result<()> {
        for socket in self.outstanding_sockets() {
            self.cancel(socket)?;
        }
        self.drive(PanDirection::Stop, TiltDirection::Stop, 1, 1)
    }

    /// Home (0°, 0°) and wait.
    pub fn home(&mut self) -> Result<()> {
        let t = self.cfg.motion_timeout;
        self.execute(&Command::Home, t)
    }

    /// Re-initialise the pan-tilt head and wait.
    pub fn reset(&mut self) -> Result<()> {
        let t = self.cfg.motion_timeout;
        self.execute(&Command::Reset, t)
    }

    /// Sets one corner of the movement window, degrees.
    pub fn set_limit(&mut self, corner: Corner, pan_deg: f64, tilt_deg: f64) -> Result<()> {
        let (pan, tilt) = Self::target(pan_deg, tilt_deg)?;
        let t = self.cfg.reply_timeout;
        self.execute(&Command::LimitSet { corner, pan, tilt }, t)
    }

    /// Clears one corner's limit.
    pub fn clear_limit(&mut self, corner: Corner) -> Result<()> {
        let t = self.cfg.reply_timeout;
        self.execute(&Command::LimitClear { corner }, t)
    }

    /// The current pan and tilt in degrees.
    pub fn position(&mut self) -> Result<PanTilt> {
        let (pan, tilt) = self.position_units()?;
        Ok(PanTilt::from_units(pan, tilt))
    }

    /// The current pan and tilt in raw units (D30 layout: 4 + 4 nibbles).
    pub fn position_units(&mut self) -> Result<(i16, i16)> {
        let d = self.inquire(Inquiry::PanTiltPosition)?;
        match (
            d.get(0..4).and_then(from_nibbles),
            d.get(4..8).and_then(from_nibbles),
        ) {
            (Some(p), Some(t)) if d.len() == 8 => Ok((p as i16, t as i16)),
            _ => Err(Error::Protocol(format!(
                "pan-tilt position reply {d:02X?} is not 8 nibbles"
            ))),
        }
    }

    /// Zooms to `position` (0 = wide … 0x3FF = tele) and waits.
    pub fn zoom_to(&mut self, position: u16) -> Result<()> {
        if position > ZOOM_MAX {
            return Err(Error::invalid(
                "position",
                format!("zoom positions are 0 (wide) to {ZOOM_MAX} (tele), got {position}"),
            ));
        }
        let t = self.cfg.motion_timeout;
        self.execute(&Command::ZoomDirect(position), t)
    }

    /// Continuous zoom: `Some(true)` tele, `Some(false)` wide, `None` stop; speed 2–7 or standard.
    pub fn zoom(&mut self, tele: Option<bool>, speed: Option<u8>) -> Result<()> {
        if let Some(p) = speed {
            if !(2..=7).contains(&p) {
                return Err(Error::invalid(
                    "speed",
                    format!("EVI-D30 zoom speeds are 2–7, got {p}"),
                ));
            }
        }
        let cmd = match tele {
            Some(true) => Command::ZoomTele(speed),
            Some(false) => Command::ZoomWide(speed),
            None => Command::ZoomStop,
        };
        let t = self.cfg.reply_timeout;
        self.execute(&cmd, t)
    }

    /// The zoom position, 0–0x3FF.
    pub fn zoom_position(&mut self) -> Result<u16> {
        let d = self.inquire(Inquiry::ZoomPosition)?;
        d.get(0..4)
            .and_then(from_nibbles)
            .filter(|_| d.len() == 4)
            .ok_or_else(|| Error::Protocol(format!("zoom reply {d:02X?} is not 4 nibbles")))
    }

    /// Power on (`true`) or standby.
    pub fn set_power(&mut self, on: bool) -> Result<()> {
        let t = self.cfg.motion_timeout;
        self.execute(&Command::Power(on), t)
    }

    /// Whether the camera is on (not in standby).
    pub fn power(&mut self) -> Result<bool> {
        match self.inquire(Inquiry::Power)?.as_slice() {
            [0x02] => Ok(true),
            [0x03] => Ok(false),
            d => Err(Error::Protocol(format!(
                "power reply {d:02X?} is neither 02 nor 03"
            ))),
        }
    }

    /// Vendor, model, ROM version, socket count.
    pub fn version(&mut self) -> Result<(u16, u16, u16, u8)> {
        match self.inquire(Inquiry::Version)?.as_slice() {
            [a, b, c, d, e, f, g] => Ok((
                u16::from_be_bytes([*a, *b]),
                u16::from_be_bytes([*c, *d]),
                u16::from_be_bytes([*e, *f]),
                *g,
            )),
            d => Err(Error::Protocol(format!(
                "version reply {d:02X?} is not 7 bytes"
            ))),
        }
    }
}
