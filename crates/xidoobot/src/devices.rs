//! The pan-tilt head and the mobile base as the loop sees them, over the real byte protocols.
//!
//! * [`ViscaHead`] drives an EVI-D30 with robot-io's VISCA client over any transport: a serial
//!   port or a pty, `tcp://` (the emulator served by `softvision emulate`, or a bridge to the
//!   real camera), or a [`VirtualWire`].
//! * [`ArcosBase`] drives a P3-AT with robot-io's ARCOS client (serial or TCP, in real time).
//! * [`SimBase`] speaks ARCOS itself — SYNC0/1/2, OPEN, ENABLE, VEL, RVEL, SIP decoding — to
//!   the P3-AT emulator's state machine over a [`VirtualWire`], because robot-io's client runs
//!   its own wall-clock threads (keep-alive, watchdog) and so cannot run in simulated time.
//! * A [`VirtualWire`] carries bytes between a client and an emulator state machine
//!   (robot-io's [`CameraSim`] or [`P3atSim`]) in simulated time: the bytes are the ones a
//!   serial line would carry, only the clock is a [`SimClock`] the loop advances, so a 60 s
//!   run takes as long as its frames take to render and process.

use crate::error::{Error, Result};
use robot_io::arcos::{Command as ArcosCommand, Decoder, Odometry, RobotParams, RobotState, Sip};
use robot_io::sim::{CameraSim, P3atSim};
use robot_io::transport::Transport;
use robot_io::visca::units::{PAN_DEG_S_PER_CODE, TILT_DEG_S_PER_CODE};
use robot_io::visca::{Evid30, Evid30Config, PanDirection, TiltDirection};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Plain simulation state: still consistent if a panicking thread held the lock.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// The simulated clock shared by the loop and every [`VirtualWire`], seconds.
#[derive(Debug, Clone, Default)]
pub struct SimClock(Arc<Mutex<f64>>);

impl SimClock {
    /// A clock at 0 s.
    pub fn new() -> Self {
        Self::default()
    }
    /// The time now, s.
    pub fn now(&self) -> f64 {
        *lock(&self.0)
    }
    /// Moves the clock forward to `t` (never back).
    pub fn advance_to(&self, t: f64) {
        let mut now = lock(&self.0);
        if t > *now {
            *now = t;
        }
    }
}

/// An emulator state machine driven by bytes and a clock (robot-io's [`CameraSim`] and
/// [`P3atSim`]).
pub trait ByteDevice: Send + std::fmt::Debug + 'static {
    /// Bytes received at `now`; returns the replies.
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8>;
    /// Time passes to `now`; returns what the device sends on its own.
    fn advance(&mut self, now: f64) -> Vec<u8>;
}

impl ByteDevice for CameraSim {
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        CameraSim::receive(self, bytes, now)
    }
    fn advance(&mut self, now: f64) -> Vec<u8> {
        CameraSim::advance(self, now)
    }
}

impl ByteDevice for P3atSim {
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        P3atSim::receive(self, bytes, now)
    }
    fn advance(&mut self, now: f64) -> Vec<u8> {
        P3atSim::advance(self, now)
    }
}

#[derive(Debug)]
struct WireState<D> {
    device: D,
    to_client: VecDeque<u8>,
    bytes_to_device: u64,
}

/// A byte link to an emulator state machine in simulated time; cloning gives another handle
/// on the same link (the loop keeps one to read the emulator's ground truth and to let time
/// pass).
#[derive(Debug)]
pub struct VirtualWire<D> {
    state: Arc<Mutex<WireState<D>>>,
    clock: SimClock,
    name: String,
}

impl<D> Clone for VirtualWire<D> {
    fn clone(&self) -> Self {
        Self {
            state: Arc::clone(&self.state),
            clock: self.clock.clone(),
            name: self.name.clone(),
        }
    }
}

/// How far simulated time moves while a client waits on an empty wire, s (a serial byte at
/// 9600 baud takes about 1 ms).
const WAIT_QUANTUM_S: f64 = 0.001;

impl<D: ByteDevice> VirtualWire<D> {
    /// A link to `device` on `clock`.
    pub fn new(device: D, clock: SimClock, name: &str) -> Self {
        Self {
            state: Arc::new(Mutex::new(WireState {
                device,
                to_client: VecDeque::new(),
                bytes_to_device: 0,
            })),
            clock,
            name: format!("virtual://{name}"),
        }
    }

    /// Runs `f` on the emulator (its ground truth; the loop's decisions never read it).
    pub fn with_device<R>(&self, f: impl FnOnce(&mut D) -> R) -> R {
        f(&mut lock(&self.state).device)
    }

    /// Lets the device's time pass to the clock's now, queueing what it sends.
    pub fn pump(&self) {
        let now = self.clock.now();
        let mut s = lock(&self.state);
        let out = s.device.advance(now);
        s.to_client.extend(out);
    }

    /// The clock the wire runs on.
    pub fn clock(&self) -> SimClock {
        self.clock.clone()
    }

    /// Bytes the client has written so far.
    pub fn bytes_to_device(&self) -> u64 {
        lock(&self.state).bytes_to_device
    }

    /// The link as a robot-io transport.
    pub fn transport(&self) -> Box<dyn Transport> {
        Box::new(self.clone())
    }
}

impl<D: ByteDevice> Transport for VirtualWire<D> {
    fn read_before(&mut self, buf: &mut [u8], _deadline: Instant) -> robot_io::Result<usize> {
        let mut s = lock(&self.state);
        if s.to_client.is_empty() {
            // Waiting costs simulated time, not wall-clock time.
            let now = self.clock.now() + WAIT_QUANTUM_S;
            self.clock.advance_to(now);
            let out = s.device.advance(now);
            s.to_client.extend(out);
        }
        let n = buf.len().min(s.to_client.len());
        for (b, v) in buf.iter_mut().zip(s.to_client.drain(..n)) {
            *b = v;
        }
        Ok(n)
    }

    fn write_all(&mut self, bytes: &[u8]) -> robot_io::Result<()> {
        let now = self.clock.now();
        let mut s = lock(&self.state);
        s.bytes_to_device += bytes.len() as u64;
        let out = s.device.receive(bytes, now);
        s.to_client.extend(out);
        Ok(())
    }

    fn clear_input(&mut self) -> robot_io::Result<()> {
        lock(&self.state).to_client.clear();
        Ok(())
    }

    fn try_clone(&self) -> robot_io::Result<Box<dyn Transport>> {
        Ok(Box::new(self.clone()))
    }

    fn set_baud_rate(&mut self, _baud: u32) -> robot_io::Result<()> {
        Ok(())
    }

    fn is_serial(&self) -> bool {
        false
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}

/// What the head reports.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct HeadState {
    /// Pan, degrees, positive right.
    pub pan_deg: f64,
    /// Tilt, degrees, positive up.
    pub tilt_deg: f64,
    /// Zoom position, 0 (wide) … 0x3FF (tele).
    pub zoom: u16,
}

/// A pan-tilt head the loop drives with speeds.
pub trait Head: Send {
    /// Drives pan at `pan_deg_s` (positive right) and tilt at `tilt_deg_s` (positive up);
    /// returns the speeds actually commanded (the head's speed steps and limits).
    fn drive(&mut self, pan_deg_s: f64, tilt_deg_s: f64) -> Result<[f64; 2]>;
    /// The head's position and zoom.
    fn state(&mut self) -> Result<HeadState>;
    /// Stops both axes.
    fn stop(&mut self) -> Result<()>;
}

/// What the base reports.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BaseState {
    /// Odometry x, mm.
    pub x_mm: f64,
    /// Odometry y, mm.
    pub y_mm: f64,
    /// Odometry heading, degrees.
    pub theta_deg: f64,
    /// The nearest echo of the forward sonar discs (±30°), mm; `None` before any reading.
    pub front_clearance_mm: Option<f64>,
    /// The nearest echo of the rear discs, mm.
    pub rear_clearance_mm: Option<f64>,
    /// A wheel stalled or a bumper pressed.
    pub stalled: bool,
}

/// A mobile base the loop drives with velocities.
pub trait Base: Send {
    /// Translational `mm_s` (positive forward) and rotational `deg_s` (positive
    /// counter-clockwise) velocity.
    fn drive(&mut self, mm_s: f64, deg_s: f64) -> Result<()>;
    /// Pose and sonar.
    fn state(&mut self) -> Result<BaseState>;
    /// Stops the base.
    fn stop(&mut self) -> Result<()>;
}

/// Holds a head and a base and stops both when it goes out of scope — on a return, a `?`, or a
/// panic's unwinding — so no path out of a loop leaves either device moving. The EVI-D30 has
/// no watchdog; the P3-AT's only stops the base after its timeout.
///
/// [`StopGuard::new`] stops both at once (the first commands of a loop); [`StopGuard::finish`]
/// stops them and reports the stop's errors, which a drop can only ignore.
pub struct StopGuard<'a> {
    head: &'a mut dyn Head,
    base: &'a mut dyn Base,
    /// Cleared by [`StopGuard::finish`], which has already stopped both.
    armed: bool,
}

impl std::fmt::Debug for StopGuard<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StopGuard")
            .field("armed", &self.armed)
            .finish_non_exhaustive()
    }
}

impl<'a> StopGuard<'a> {
    /// Takes the devices and stops both (head first, then base; both are tried).
    ///
    /// # Errors
    /// The first stop that failed (the guard is dropped, which tries both once more).
    pub fn new(head: &'a mut dyn Head, base: &'a mut dyn Base) -> Result<Self> {
        let mut guard = Self {
            head,
            base,
            armed: true,
        };
        guard.stop()?;
        Ok(guard)
    }

    /// The devices, to drive.
    pub fn devices(&mut self) -> (&mut dyn Head, &mut dyn Base) {
        (&mut *self.head, &mut *self.base)
    }

    /// Stops both devices; both are tried even when the first fails.
    ///
    /// # Errors
    /// The head's error if its stop failed, else the base's.
    pub fn stop(&mut self) -> Result<()> {
        let head = self.head.stop();
        let base = self.base.stop();
        head.and(base)
    }

    /// Stops both devices and disarms the guard.
    ///
    /// # Errors
    /// As [`StopGuard::stop`].
    pub fn finish(mut self) -> Result<()> {
        self.armed = false;
        self.stop()
    }
}

impl Drop for StopGuard<'_> {
    fn drop(&mut self) {
        if self.armed {
            // Nothing to report to: a drop runs on the error or panic that is already leaving.
            let _ = self.stop();
        }
    }
}

/// An EVI-D30 over VISCA.
///
/// The EVI-D30 has no watchdog: a client that dies mid-pan (SIGKILL, a pulled cable) leaves it
/// panning at its last speed until a mechanical limit. So every constructor's first motion
/// command, right after the interface initialisation (Address Set, IF_Clear), is a pan-tilt
/// Drive Stop: whoever connects next stops it, before it does anything else.
#[derive(Debug)]
pub struct ViscaHead {
    camera: Evid30,
}

impl ViscaHead {
    /// Opens the camera at `address` (serial path or `tcp://host:port`) and stops pan and tilt.
    ///
    /// # Errors
    /// [`Error::Device`] when the camera does not answer.
    pub fn open(address: &str) -> Result<Self> {
        Self::stopped(Evid30::open(address).map_err(Error::camera)?)
    }

    /// Uses an open transport (a [`VirtualWire`] to the emulator, say) and stops pan and tilt.
    ///
    /// # Errors
    /// [`Error::Device`] when the camera does not answer the initialisation.
    pub fn from_transport(transport: Box<dyn Transport>) -> Result<Self> {
        Self::from_transport_with(transport, Evid30Config::default())
    }

    /// As [`ViscaHead::from_transport`] with robot-io's client configuration (with
    /// `initialize: false` the Drive Stop is the only command sent on connection).
    ///
    /// # Errors
    /// [`Error::Device`] when the camera does not answer the initialisation or the stop.
    pub fn from_transport_with(
        transport: Box<dyn Transport>,
        config: Evid30Config,
    ) -> Result<Self> {
        Self::stopped(Evid30::from_transport(transport, config).map_err(Error::camera)?)
    }

    /// The head, after a Drive Stop (IF_Clear aborts what sits in a socket; whether it also ends
    /// a continuous drive on a D30 is not documented, so the stop is explicit).
    fn stopped(camera: Evid30) -> Result<Self> {
        let mut head = Self { camera };
        head.stop()?;
        Ok(head)
    }
}

/// The speed code for `deg_s` with `step` °/s per code: 0 (stop) below half a step.
fn speed_code(deg_s: f64, step: f64, max: u8) -> u8 {
    if !deg_s.is_finite() {
        return 0;
    }
    (deg_s.abs() / step).round().min(f64::from(max)) as u8
}

impl Head for ViscaHead {
    fn drive(&mut self, pan_deg_s: f64, tilt_deg_s: f64) -> Result<[f64; 2]> {
        use robot_io::visca::command::{MAX_PAN_SPEED, MAX_TILT_SPEED};
        let p = speed_code(pan_deg_s, PAN_DEG_S_PER_CODE, MAX_PAN_SPEED);
        let t = speed_code(tilt_deg_s, TILT_DEG_S_PER_CODE, MAX_TILT_SPEED);
        let pan = match (p, pan_deg_s > 0.0) {
            (0, _) => PanDirection::Stop,
            (_, true) => PanDirection::Right,
            (_, false) => PanDirection::Left,
        };
        let tilt = match (t, tilt_deg_s > 0.0) {
            (0, _) => TiltDirection::Stop,
            (_, true) => TiltDirection::Up,
            (_, false) => TiltDirection::Down,
        };
        self.camera
            .drive(pan, tilt, p.max(1), t.max(1))
            .map_err(Error::camera)?;
        Ok([
            f64::from(p) * PAN_DEG_S_PER_CODE * pan_deg_s.signum(),
            f64::from(t) * TILT_DEG_S_PER_CODE * tilt_deg_s.signum(),
        ])
    }

    fn state(&mut self) -> Result<HeadState> {
        let p = self.camera.position().map_err(Error::camera)?;
        let zoom = self.camera.zoom_position().map_err(Error::camera)?;
        Ok(HeadState {
            pan_deg: p.pan_deg,
            tilt_deg: p.tilt_deg,
            zoom,
        })
    }

    fn stop(&mut self) -> Result<()> {
        self.camera.stop().map_err(Error::camera)
    }
}

/// The forward (±30°) and rear discs' nearest echoes.
fn clearances(state: &RobotState) -> (Option<f64>, Option<f64>) {
    let mut front: Option<f64> = None;
    let mut rear: Option<f64> = None;
    for s in &state.sonar {
        let h = s.geometry.heading_deg;
        // Ranges are from the disc; add its offset so the figure is from the robot's centre
        // line, comparable with the body radius.
        let r = s.range_mm + s.geometry.x_mm.abs();
        if h.abs() <= 31.0 {
            front = Some(front.map_or(r, |f| f.min(r)));
        } else if h.abs() >= 149.0 {
            rear = Some(rear.map_or(r, |f| f.min(r)));
        }
    }
    (front, rear)
}

/// What the loop needs of an ARCOS robot state, whichever client decoded it.
fn base_state(s: &RobotState) -> BaseState {
    let (front, rear) = clearances(s);
    BaseState {
        x_mm: s.pose.x_mm,
        y_mm: s.pose.y_mm,
        theta_deg: s.pose.theta_deg,
        front_clearance_mm: front,
        rear_clearance_mm: rear,
        stalled: s.stall.left_wheel
            || s.stall.right_wheel
            || s.stall.front_bumpers != 0
            || s.stall.rear_bumpers != 0,
    }
}

/// A P3-AT over robot-io's ARCOS client (real time).
#[derive(Debug)]
pub struct ArcosBase {
    robot: robot_io::P3at,
}

impl ArcosBase {
    /// Connects to `address`, stops the base and enables the motors.
    ///
    /// # Errors
    /// [`Error::Device`] when the robot does not answer.
    pub fn connect(address: &str) -> Result<Self> {
        let robot = robot_io::P3at::connect(address).map_err(Error::robot)?;
        // The first motion command is STOP (whatever the last client left), before ENABLE.
        robot.stop().map_err(Error::robot)?;
        robot.enable_motors().map_err(Error::robot)?;
        Ok(Self { robot })
    }
}

impl Base for ArcosBase {
    fn drive(&mut self, mm_s: f64, deg_s: f64) -> Result<()> {
        self.robot.set_velocity(mm_s).map_err(Error::robot)?;
        self.robot
            .set_rotational_velocity(deg_s)
            .map_err(Error::robot)
    }

    fn state(&mut self) -> Result<BaseState> {
        Ok(base_state(&self.robot.state().map_err(Error::robot)?))
    }

    fn stop(&mut self) -> Result<()> {
        self.robot.stop().map_err(Error::robot)
    }
}

/// The P3-AT emulator over ARCOS in simulated time.
#[derive(Debug)]
pub struct SimBase {
    wire: VirtualWire<P3atSim>,
    decoder: Decoder,
    state: RobotState,
    odometry: Odometry,
    params: RobotParams,
}

impl SimBase {
    /// Runs the ARCOS handshake (SYNC0, SYNC1, SYNC2, OPEN) on `wire`, stops the base and
    /// enables the motors.
    ///
    /// # Errors
    /// [`Error::Device`] when the emulator does not answer a SYNC.
    pub fn connect(wire: VirtualWire<P3atSim>) -> Result<Self> {
        let mut base = Self {
            wire,
            decoder: Decoder::new(),
            state: RobotState::default(),
            odometry: Odometry::new(),
            params: RobotParams::p3at(),
        };
        for (step, cmd) in [
            ArcosCommand::Sync0,
            ArcosCommand::Sync1,
            ArcosCommand::Sync2,
        ]
        .into_iter()
        .enumerate()
        {
            base.send(&cmd)?;
            let mut buf = [0u8; 512];
            let n = Transport::read_before(&mut base.wire, &mut buf, Instant::now())
                .map_err(Error::robot)?;
            base.decoder.push(&buf[..n]);
            match base.decoder.next_packet() {
                Some(p) if usize::from(p.kind) == step => {}
                other => {
                    return Err(Error::robot(robot_io::Error::Protocol(format!(
                        "SYNC{step} answered with {other:?}"
                    ))))
                }
            }
        }
        base.send(&ArcosCommand::Open)?;
        // The first motion command is STOP, as on the hardware ([`ArcosBase::connect`]).
        base.send(&ArcosCommand::Stop)?;
        base.send(&ArcosCommand::Enable(true))?;
        base.send(&ArcosCommand::Sonar(true))?;
        Ok(base)
    }

    fn send(&mut self, cmd: &ArcosCommand) -> Result<()> {
        let bytes = cmd.encode().map_err(Error::robot)?;
        Transport::write_all(&mut self.wire, &bytes).map_err(Error::robot)
    }

    /// Reads every SIP that has arrived.
    fn drain(&mut self) {
        self.wire.pump();
        let mut buf = [0u8; 4096];
        loop {
            let n = {
                let mut s = lock(&self.wire.state);
                let n = buf.len().min(s.to_client.len());
                for (b, v) in buf.iter_mut().zip(s.to_client.drain(..n)) {
                    *b = v;
                }
                n
            };
            if n == 0 {
                break;
            }
            self.decoder.push(&buf[..n]);
        }
        while let Some(p) = self.decoder.next_packet() {
            if let Ok(sip) = Sip::parse(&p) {
                self.state.apply(&sip, &self.params, &mut self.odometry);
            }
        }
    }
}

impl Base for SimBase {
    fn drive(&mut self, mm_s: f64, deg_s: f64) -> Result<()> {
        self.send(&ArcosCommand::Vel(mm_s.round() as i32))?;
        self.send(&ArcosCommand::RVel(deg_s.round() as i32))
    }

    fn state(&mut self) -> Result<BaseState> {
        self.drain();
        Ok(base_state(&self.state))
    }

    fn stop(&mut self) -> Result<()> {
        self.send(&ArcosCommand::Stop)
    }
}
