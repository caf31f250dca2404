//! `pysoftvision.robot`: the P3-AT and EVI-D30 clients and their emulators.
//!
//! Thin wrappers over `robot_io`: every blocking call (connect, handshake, waiting for a
//! Completion) runs inside `py.detach`, so the GIL is released and emulators served from the same
//! process keep running. Errors map by kind: timeouts → `DeviceTimeoutError` (a `TimeoutError`),
//! bad bytes → `ProtocolError`, other device failures → `DeviceError` (both `OSError`), bad
//! arguments → `InvalidParameterError` (a `ValueError`).

use crate::errors::{raise, Kind};
use pyo3::exceptions::PyRuntimeWarning;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use robot_io::arcos::params::RobotParams;
use robot_io::sim::{CameraConfig, EmulatorConfig, World};
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

fn to_pyerr(py: Python<'_>, e: &robot_io::Error) -> PyErr {
    use robot_io::Error as E;
    let kind = match e {
        E::InvalidParameter { .. } => Kind::InvalidParameter,
        E::Timeout { .. } => Kind::DeviceTimeout,
        E::BadChecksum { .. } | E::Protocol(_) => Kind::Protocol,
        _ => Kind::Device,
    };
    // The whole chain: an i/o error's message names what failed, its source says why.
    raise(py, kind, e.full_message())
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A poisoned lock means a panic mid-call; the client's own state is still consistent.
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn seconds(py: Python<'_>, name: &str, s: f64) -> PyResult<Duration> {
    if s.is_finite() && s > 0.0 {
        Ok(Duration::from_secs_f64(s))
    } else {
        Err(raise(
            py,
            Kind::InvalidParameter,
            format!("{name} must be a positive number of seconds, got {s}"),
        ))
    }
}

fn closed(py: Python<'_>, what: &str) -> PyErr {
    raise(py, Kind::Device, format!("the {what} is closed"))
}

/// A Pioneer P3-AT over ARCOS (serial port or TCP, e.g. MobileSim or `P3ATEmulator`).
#[pyclass(name = "P3AT", module = "pysoftvision.robot")]
struct P3atPy {
    inner: Mutex<Option<robot_io::P3at>>,
}

impl P3atPy {
    fn run<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut robot_io::P3at) -> robot_io::Result<T> + Send,
    ) -> PyResult<T> {
        let r = py.detach(|| lock(&self.inner).as_mut().map(f));
        match r {
            None => Err(closed(py, "robot connection")),
            Some(r) => r.map_err(|e| to_pyerr(py, &e)),
        }
    }

    fn warn_if_motors_off(&self, py: Python<'_>) -> PyResult<()> {
        let off = !self.run(py, |r| r.motors_enabled())?;
        if off {
            let msg =
                c"velocity commanded while the motors are disabled; call enable_motors() first";
            PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), msg, 1)?;
        }
        Ok(())
    }
}

#[pymethods]
impl P3atPy {
    /// Connect to ``"tcp://host:port"`` or a serial device such as ``"/dev/ttyUSB0"``.
    #[staticmethod]
    // text_signature spells the defaults out: pyo3 renders `Some(2.0)` as `...`.
    #[pyo3(signature = (address, *, baud=9600, switch_baud=None, connect_timeout=5.0,
                        silence_timeout=1.0, command_watchdog=Some(2.0)),
           text_signature = "(address, *, baud=9600, switch_baud=None, connect_timeout=5.0, \
                             silence_timeout=1.0, command_watchdog=2.0)")]
    fn connect(
        py: Python<'_>,
        address: &str,
        baud: u32,
        switch_baud: Option<u32>,
        connect_timeout: f64,
        silence_timeout: f64,
        command_watchdog: Option<f64>,
    ) -> PyResult<Self> {
        let cfg = robot_io::P3atConfig {
            baud,
            switch_baud,
            connect_timeout: seconds(py, "connect_timeout", connect_timeout)?,
            silence_timeout: seconds(py, "silence_timeout", silence_timeout)?,
            command_watchdog: command_watchdog
                .map(|s| seconds(py, "command_watchdog", s))
                .transpose()?,
            // Python users get a RuntimeWarning instead of a line on stderr.
            warn_motors_off: false,
            ..robot_io::P3atConfig::default()
        };
        let address = address.to_string();
        let robot = py
            .detach(move || robot_io::P3at::connect_with(&address, cfg))
            .map_err(|e| to_pyerr(py, &e))?;
        Ok(Self {
            inner: Mutex::new(Some(robot)),
        })
    }

    /// Turn the motors on (they are off after connecting).
    fn enable_motors(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.enable_motors())
    }

    /// Turn the motors off.
    fn disable_motors(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.disable_motors())
    }

    /// Whether the motors are on.
    #[getter]
    fn motors_enabled(&self, py: Python<'_>) -> PyResult<bool> {
        self.run(py, |r| r.motors_enabled())
    }

    /// Translational velocity in mm/s (forward positive). Warns if the motors are off.
    fn set_velocity(&self, py: Python<'_>, mm_s: f64) -> PyResult<()> {
        self.run(py, |r| r.set_velocity(mm_s))?;
        self.warn_if_motors_off(py)
    }

    /// Rotational velocity in deg/s (counter-clockwise positive). Warns if the motors are off.
    fn set_rotational_velocity(&self, py: Python<'_>, deg_s: f64) -> PyResult<()> {
        self.run(py, |r| r.set_rotational_velocity(deg_s))?;
        self.warn_if_motors_off(py)
    }

    /// Independent wheel velocities in mm/s (VEL2, 20 mm/s steps on the P3-AT).
    fn set_wheel_velocities(
        &self,
        py: Python<'_>,
        left_mm_s: f64,
        right_mm_s: f64,
    ) -> PyResult<()> {
        self.run(py, |r| r.set_wheel_velocities(left_mm_s, right_mm_s))?;
        self.warn_if_motors_off(py)
    }

    /// Turn to an absolute heading, degrees.
    fn set_heading(&self, py: Python<'_>, deg: f64) -> PyResult<()> {
        self.run(py, |r| r.set_heading(deg))
    }

    /// Turn by a relative angle, degrees.
    fn turn_by(&self, py: Python<'_>, deg: f64) -> PyResult<()> {
        self.run(py, |r| r.turn_by(deg))
    }

    /// Drive a distance in mm and stop.
    fn move_by(&self, py: Python<'_>, mm: f64) -> PyResult<()> {
        self.run(py, |r| r.move_by(mm))
    }

    /// Reset odometry to (0, 0, 0).
    fn reset_odometry(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.reset_odometry())
    }

    /// Stop translation and rotation.
    fn stop(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.stop())
    }

    /// Emergency stop at maximum deceleration.
    fn emergency_stop(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.emergency_stop())
    }

    /// Sonar on or off.
    fn enable_sonar(&self, py: Python<'_>, on: bool) -> PyResult<()> {
        self.run(py, |r| r.enable_sonar(on))
    }

    /// ``(x_mm, y_mm, theta_deg)`` in the session frame: (0, 0, 0) at connection (as ARIA
    /// reports it), x forward then. ``DeviceTimeoutError`` if the robot is silent.
    #[getter]
    fn pose(&self, py: Python<'_>) -> PyResult<(f64, f64, f64)> {
        let p = self.run(py, |r| r.pose())?;
        Ok((p.x_mm, p.y_mm, p.theta_deg))
    }

    /// ``(x_mm, y_mm, theta_deg)`` of the robot's own odometry (ARIA's raw encoder pose).
    #[getter]
    fn raw_pose(&self, py: Python<'_>) -> PyResult<(f64, f64, f64)> {
        let p = self.run(py, |r| r.state())?.raw_pose;
        Ok((p.x_mm, p.y_mm, p.theta_deg))
    }

    /// ``(mm_s, deg_s)``: the largest translational and rotational velocity the robot takes
    /// (its CONFIG's TRANSVELTOP / ROTVELTOP); ``set_velocity`` beyond them is a ``ValueError``.
    #[getter]
    fn velocity_limits(&self, py: Python<'_>) -> PyResult<(f64, f64)> {
        self.run(py, |r| r.velocity_limits())
    }

    /// Latest range of each sonar disc in mm, ordered by disc number (16 on the P3-AT).
    #[getter]
    fn sonar(&self, py: Python<'_>) -> PyResult<Vec<f64>> {
        Ok(self
            .run(py, |r| r.sonar())?
            .iter()
            .map(|s| s.range_mm)
            .collect())
    }

    /// Sonar discs' geometry: list of ``(x_mm, y_mm, heading_deg)`` in the robot frame.
    #[getter]
    fn sonar_geometry(&self, py: Python<'_>) -> PyResult<Vec<(f64, f64, f64)>> {
        Ok(self
            .run(py, |r| r.params())?
            .sonar
            .iter()
            .map(|d| (d.x_mm, d.y_mm, d.heading_deg))
            .collect())
    }

    /// Battery voltage, V.
    #[getter]
    fn battery(&self, py: Python<'_>) -> PyResult<f64> {
        self.run(py, |r| r.battery_volts())
    }

    /// The full latest state as a dict.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.run(py, |r| r.state())?;
        let d = PyDict::new(py);
        d.set_item("x_mm", s.pose.x_mm)?;
        d.set_item("y_mm", s.pose.y_mm)?;
        d.set_item("theta_deg", s.pose.theta_deg)?;
        d.set_item("raw_x_mm", s.raw_pose.x_mm)?;
        d.set_item("raw_y_mm", s.raw_pose.y_mm)?;
        d.set_item("raw_theta_deg", s.raw_pose.theta_deg)?;
        d.set_item("velocity_mm_s", s.velocity_mm_s)?;
        d.set_item("rotational_velocity_deg_s", s.rotational_velocity_deg_s)?;
        d.set_item("left_velocity_mm_s", s.left_velocity_mm_s)?;
        d.set_item("right_velocity_mm_s", s.right_velocity_mm_s)?;
        d.set_item("battery_volts", s.battery_volts)?;
        d.set_item("motors_enabled", s.motors_enabled)?;
        d.set_item("left_stalled", s.stall.left_wheel)?;
        d.set_item("right_stalled", s.stall.right_wheel)?;
        d.set_item("front_bumpers", s.stall.front_bumpers)?;
        d.set_item("rear_bumpers", s.stall.rear_bumpers)?;
        d.set_item("flags", s.flags)?;
        d.set_item("sip_count", s.sip_count)?;
        Ok(d)
    }

    /// ``(name, class, subtype)`` from the handshake.
    #[getter]
    fn identity(&self, py: Python<'_>) -> PyResult<(String, String, String)> {
        let i = self.run(py, |r| r.identity())?;
        Ok((i.name, i.class, i.subclass))
    }

    /// Wait for the next SIP (at most ``timeout`` seconds).
    #[pyo3(signature = (timeout=1.0))]
    fn wait_for_sip(&self, py: Python<'_>, timeout: f64) -> PyResult<()> {
        let t = seconds(py, "timeout", timeout)?;
        self.run(py, |r| r.wait_for_sip(t)).map(|_| ())
    }

    /// Drop the link and connect again (after the robot came back).
    fn reconnect(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |r| r.reconnect())
    }

    /// Stop, disable the motors and close the session.
    fn close(&self, py: Python<'_>) {
        let robot = lock(&self.inner).take();
        py.detach(move || drop(robot));
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __exit__(
        &self,
        py: Python<'_>,
        _t: Option<Bound<'_, PyAny>>,
        _v: Option<Bound<'_, PyAny>>,
        _tb: Option<Bound<'_, PyAny>>,
    ) {
        self.close(py);
    }
}

/// Warns when the camera cannot run `speed` as given (tilt above its 50 °/s maximum, either
/// axis below its slowest speed code); out-of-range speeds are the library's error.
fn warn_speed(py: Python<'_>, speed: Option<f64>) -> PyResult<()> {
    let Some(s) = speed else { return Ok(()) };
    let Ok((pan, tilt)) = robot_io::Evid30::effective_speeds(speed) else {
        return Ok(());
    };
    let mut notes = Vec::new();
    if (tilt - s).abs() > 1.25 {
        let why = if s > tilt { "maximum" } else { "minimum" };
        notes.push(format!("tilt runs at {tilt:.1} deg/s, the EVI-D30's {why}"));
    }
    if (pan - s).abs() > 5.0 / 3.0 {
        notes.push(format!("pan runs at {pan:.1} deg/s, the EVI-D30's minimum"));
    }
    if notes.is_empty() {
        return Ok(());
    }
    let msg = std::ffi::CString::new(format!("speed {s}: {}", notes.join("; ")))
        .unwrap_or_else(|_| c"speed limited by the EVI-D30".to_owned());
    PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &msg, 1)
}

/// A Sony EVI-D30 pan–tilt camera over VISCA (serial port, pty, raw TCP, or VISCA over IP).
#[pyclass(name = "EVID30", module = "pysoftvision.robot")]
struct Evid30Py {
    inner: Mutex<Option<robot_io::Evid30>>,
}

impl Evid30Py {
    fn run<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut robot_io::Evid30) -> robot_io::Result<T> + Send,
    ) -> PyResult<T> {
        let r = py.detach(|| lock(&self.inner).as_mut().map(f));
        match r {
            None => Err(closed(py, "camera connection")),
            Some(r) => r.map_err(|e| to_pyerr(py, &e)),
        }
    }
}

#[pymethods]
impl Evid30Py {
    /// Open the camera on a serial port / pty path (9600 8N1), ``"tcp://host:port"`` (raw
    /// VISCA) or ``"udp://host:port"`` (Sony's VISCA over IP, port 52381 on Sony cameras).
    #[staticmethod]
    #[pyo3(signature = (port, *, camera=1, reply_timeout=1.0, motion_timeout=10.0))]
    fn open(
        py: Python<'_>,
        port: &str,
        camera: u8,
        reply_timeout: f64,
        motion_timeout: f64,
    ) -> PyResult<Self> {
        let cfg = robot_io::Evid30Config {
            camera,
            reply_timeout: seconds(py, "reply_timeout", reply_timeout)?,
            motion_timeout: seconds(py, "motion_timeout", motion_timeout)?,
            initialize: true,
        };
        let port = port.to_string();
        let cam = py
            .detach(move || robot_io::Evid30::open_with(&port, cfg))
            .map_err(|e| to_pyerr(py, &e))?;
        Ok(Self {
            inner: Mutex::new(Some(cam)),
        })
    }

    /// Move to (pan_deg, tilt_deg) and wait until done. ``speed`` in deg/s, more than 0 and at
    /// most 80 (None = maximum, 80 °/s pan and 50 °/s tilt); above 50 tilt runs at its
    /// maximum 50 with a ``RuntimeWarning``.
    #[pyo3(signature = (pan_deg, tilt_deg, speed=None))]
    fn pan_tilt_absolute(
        &self,
        py: Python<'_>,
        pan_deg: f64,
        tilt_deg: f64,
        speed: Option<f64>,
    ) -> PyResult<()> {
        warn_speed(py, speed)?;
        self.run(py, |c| c.pan_tilt_absolute(pan_deg, tilt_deg, speed))
    }

    /// Move by (pan_deg, tilt_deg) and wait; a target outside the mechanical range is
    /// refused by the camera (``DeviceError``). ``speed`` as for ``pan_tilt_absolute``.
    #[pyo3(signature = (pan_deg, tilt_deg, speed=None))]
    fn pan_tilt_relative(
        &self,
        py: Python<'_>,
        pan_deg: f64,
        tilt_deg: f64,
        speed: Option<f64>,
    ) -> PyResult<()> {
        warn_speed(py, speed)?;
        self.run(py, |c| c.pan_tilt_relative(pan_deg, tilt_deg, speed))
    }

    /// ``(pan_deg, tilt_deg)`` now.
    fn position(&self, py: Python<'_>) -> PyResult<(f64, f64)> {
        let p = self.run(py, |c| c.position())?;
        Ok((p.pan_deg, p.tilt_deg))
    }

    /// Stop at once (cancels running moves first).
    fn stop(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |c| c.stop())
    }

    /// Go to (0°, 0°) and wait.
    fn home(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |c| c.home())
    }

    /// Re-initialise the head and wait.
    fn reset(&self, py: Python<'_>) -> PyResult<()> {
        self.run(py, |c| c.reset())
    }

    /// Zoom to 0 (wide) … 1023 (tele) and wait.
    fn zoom_to(&self, py: Python<'_>, position: u16) -> PyResult<()> {
        self.run(py, |c| c.zoom_to(position))
    }

    /// Zoom position 0–1023.
    fn zoom_position(&self, py: Python<'_>) -> PyResult<u16> {
        self.run(py, |c| c.zoom_position())
    }

    /// Power on (True) or standby.
    fn set_power(&self, py: Python<'_>, on: bool) -> PyResult<()> {
        self.run(py, |c| c.set_power(on))
    }

    /// Whether the camera is on.
    #[getter]
    fn power(&self, py: Python<'_>) -> PyResult<bool> {
        self.run(py, |c| c.power())
    }

    /// Close the port.
    fn close(&self) {
        lock(&self.inner).take();
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __exit__(
        &self,
        _t: Option<Bound<'_, PyAny>>,
        _v: Option<Bound<'_, PyAny>>,
        _tb: Option<Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}

/// A software P3-AT; call ``serve_tcp`` or ``serve_pty`` to start it.
///
/// The object is also its configuration: it pickles and deep-copies as an unserved emulator
/// with the same settings (a served one's socket or pty is not copied).
#[pyclass(name = "P3ATEmulator", module = "pysoftvision.robot")]
struct P3atEmulatorPy {
    cfg: EmulatorConfig,
    subtype: String,
    room_mm: Option<(f64, f64)>,
    running: Mutex<Option<robot_io::P3atEmulator>>,
}

impl P3atEmulatorPy {
    fn with_running<T>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&robot_io::P3atEmulator) -> robot_io::Result<T>,
    ) -> PyResult<T> {
        match lock(&self.running).as_ref() {
            None => Err(closed(py, "emulator (not serving)")),
            Some(e) => f(e).map_err(|e| to_pyerr(py, &e)),
        }
    }
}

#[pymethods]
impl P3atEmulatorPy {
    /// ``subtype`` "p3at" (0.465 mm/count) or "p3at-sh"; ``room_mm`` (width, height) of the
    /// walled room centred on the start, or None for no walls.
    #[new]
    #[pyo3(signature = (*, subtype="p3at", name="softvision", watchdog_ms=2000, sip_cycle_ms=100,
                        room_mm=Some((10000.0, 10000.0)), battery_volts=12.5),
           text_signature = "(*, subtype='p3at', name='softvision', watchdog_ms=2000, \
                             sip_cycle_ms=100, room_mm=(10000.0, 10000.0), battery_volts=12.5)")]
    fn new(
        py: Python<'_>,
        subtype: &str,
        name: &str,
        watchdog_ms: u16,
        sip_cycle_ms: u8,
        room_mm: Option<(f64, f64)>,
        battery_volts: f64,
    ) -> PyResult<Self> {
        let params = RobotParams::for_subtype(subtype).ok_or_else(|| {
            raise(
                py,
                Kind::InvalidParameter,
                format!("subtype must be \"p3at\" or \"p3at-sh\", got {subtype:?}"),
            )
        })?;
        if sip_cycle_ms == 0 {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                "sip_cycle_ms must be at least 1",
            ));
        }
        if let Some((w, h)) = room_mm {
            if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
                return Err(raise(
                    py,
                    Kind::InvalidParameter,
                    format!("room_mm must be two positive sizes in mm (or None), got ({w}, {h})"),
                ));
            }
        }
        if !(battery_volts.is_finite() && (0.0..=25.5).contains(&battery_volts)) {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("battery_volts must be 0 to 25.5 V, got {battery_volts}"),
            ));
        }
        let cfg = EmulatorConfig {
            name: name.to_string(),
            params,
            sip_cycle_ms,
            watchdog_ms,
            world: room_mm.map_or_else(World::empty, |(w, h)| World::room(w, h)),
            battery_volts,
            ..EmulatorConfig::default()
        };
        Ok(Self {
            cfg,
            subtype: subtype.to_string(),
            room_mm,
            running: Mutex::new(None),
        })
    }

    /// Keyword arguments that rebuild this configuration (pickle, ``copy.deepcopy``).
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, pyo3::types::PyTuple>, Bound<'py, PyDict>)> {
        let kw = PyDict::new(py);
        kw.set_item("subtype", &self.subtype)?;
        kw.set_item("name", &self.cfg.name)?;
        kw.set_item("watchdog_ms", self.cfg.watchdog_ms)?;
        kw.set_item("sip_cycle_ms", self.cfg.sip_cycle_ms)?;
        kw.set_item("room_mm", self.room_mm)?;
        kw.set_item("battery_volts", self.cfg.battery_volts)?;
        Ok((pyo3::types::PyTuple::empty(py), kw))
    }

    fn __repr__(&self) -> String {
        let room = self
            .room_mm
            .map_or("None".to_string(), |(w, h)| format!("({w:?}, {h:?})"));
        format!(
            "P3ATEmulator(subtype={:?}, name={:?}, watchdog_ms={}, sip_cycle_ms={}, room_mm={room}, \
             battery_volts={:?})",
            self.subtype, self.cfg.name, self.cfg.watchdog_ms, self.cfg.sip_cycle_ms,
            self.cfg.battery_volts
        )
    }

    /// Listen on TCP (default 127.0.0.1:8101, like MobileSim; port 0 = any free port).
    #[pyo3(signature = (address="127.0.0.1:8101"))]
    fn serve_tcp<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        address: &str,
    ) -> PyResult<PyRef<'py, Self>> {
        let emu = robot_io::P3atEmulator::serve_tcp(address, slf.cfg.clone())
            .map_err(|e| to_pyerr(py, &e))?;
        *lock(&slf.running) = Some(emu);
        Ok(slf)
    }

    /// Serve on a new pseudo-terminal; ``address`` is its path.
    fn serve_pty<'py>(slf: PyRef<'py, Self>, py: Python<'py>) -> PyResult<PyRef<'py, Self>> {
        let emu =
            robot_io::P3atEmulator::serve_pty(slf.cfg.clone()).map_err(|e| to_pyerr(py, &e))?;
        *lock(&slf.running) = Some(emu);
        Ok(slf)
    }

    /// Where clients connect (``tcp://...`` or a pty path); None before serving.
    #[getter]
    fn address(&self) -> Option<String> {
        lock(&self.running).as_ref().map(|e| e.address())
    }

    /// The robot's ground truth as a dict (x_mm, y_mm, theta_deg, velocity_mm_s, …).
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = lock(&self.running)
            .as_ref()
            .map(|e| e.truth())
            .ok_or_else(|| closed(py, "emulator"))?;
        let d = PyDict::new(py);
        d.set_item("x_mm", t.x_mm)?;
        d.set_item("y_mm", t.y_mm)?;
        d.set_item("theta_deg", t.theta_deg)?;
        d.set_item("velocity_mm_s", t.velocity_mm_s)?;
        d.set_item("rotational_velocity_deg_s", t.rotational_velocity_deg_s)?;
        d.set_item("motors_enabled", t.motors_enabled)?;
        d.set_item("session_open", t.session_open)?;
        d.set_item("watchdog_trips", t.watchdog_trips)?;
        d.set_item("stalled", t.stalled)?;
        d.set_item("time_s", t.time_s)?;
        Ok(d)
    }

    /// Make the robot fall silent (True) or talk again.
    fn set_silent(&self, silent: bool) {
        if let Some(e) = lock(&self.running).as_ref() {
            e.set_silent(silent);
        }
    }

    /// Run the emulator clock at ``scale`` times real time (0 pauses it, at most 1000). SIP
    /// cycle, watchdog and motion follow it; a client's 500 ms keep-alive does not, so above
    /// 4× serve with a longer ``watchdog_ms`` (or 0).
    fn set_time_scale(&self, py: Python<'_>, scale: f64) -> PyResult<()> {
        self.with_running(py, |e| e.set_time_scale(scale))
    }

    /// Move the emulator clock forward by ``seconds`` at once (0–3600).
    fn step_clock(&self, py: Python<'_>, seconds: f64) -> PyResult<()> {
        self.with_running(py, |e| e.step_clock(seconds))
    }

    /// The emulator clock now, s.
    #[getter]
    fn clock_s(&self, py: Python<'_>) -> PyResult<f64> {
        self.with_running(py, |e| Ok(e.clock_s()))
    }

    /// Stop serving.
    fn shutdown(&self, py: Python<'_>) {
        let emu = lock(&self.running).take();
        py.detach(move || drop(emu));
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __exit__(
        &self,
        py: Python<'_>,
        _t: Option<Bound<'_, PyAny>>,
        _v: Option<Bound<'_, PyAny>>,
        _tb: Option<Bound<'_, PyAny>>,
    ) {
        self.shutdown(py);
    }
}

/// A software EVI-D30; call ``serve_pty``, ``serve_tcp`` or ``serve_udp`` to start it.
///
/// Pickles and deep-copies as an unserved emulator with the same settings.
#[pyclass(name = "EVID30Emulator", module = "pysoftvision.robot")]
struct Evid30EmulatorPy {
    cfg: CameraConfig,
    running: Mutex<Option<robot_io::Evid30Emulator>>,
}

impl Evid30EmulatorPy {
    fn with_running<T>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&robot_io::Evid30Emulator) -> robot_io::Result<T>,
    ) -> PyResult<T> {
        match lock(&self.running).as_ref() {
            None => Err(closed(py, "emulator (not serving)")),
            Some(e) => f(e).map_err(|e| to_pyerr(py, &e)),
        }
    }

    fn start(
        slf: &PyRef<'_, Self>,
        py: Python<'_>,
        serve: impl FnOnce(CameraConfig) -> robot_io::Result<robot_io::Evid30Emulator>,
    ) -> PyResult<()> {
        let emu = serve(slf.cfg.clone()).map_err(|e| to_pyerr(py, &e))?;
        *lock(&slf.running) = Some(emu);
        Ok(())
    }
}

#[pymethods]
impl Evid30EmulatorPy {
    /// ``ntsc`` True for the EVI-D30, False for the PAL EVI-D31; ``zoom_full_range_s`` seconds
    /// for a full wide-to-tele Zoom Direct.
    #[new]
    #[pyo3(signature = (*, ntsc=true, zoom_full_range_s=2.0))]
    fn new(py: Python<'_>, ntsc: bool, zoom_full_range_s: f64) -> PyResult<Self> {
        if !(zoom_full_range_s.is_finite() && (0.01..=600.0).contains(&zoom_full_range_s)) {
            return Err(raise(
                py,
                Kind::InvalidParameter,
                format!("zoom_full_range_s must be 0.01 to 600 s, got {zoom_full_range_s}"),
            ));
        }
        Ok(Self {
            cfg: CameraConfig {
                ntsc,
                zoom_full_range_s,
                ..CameraConfig::default()
            },
            running: Mutex::new(None),
        })
    }

    /// Keyword arguments that rebuild this configuration (pickle, ``copy.deepcopy``).
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, pyo3::types::PyTuple>, Bound<'py, PyDict>)> {
        let kw = PyDict::new(py);
        kw.set_item("ntsc", self.cfg.ntsc)?;
        kw.set_item("zoom_full_range_s", self.cfg.zoom_full_range_s)?;
        Ok((pyo3::types::PyTuple::empty(py), kw))
    }

    fn __repr__(&self) -> String {
        format!(
            "EVID30Emulator(ntsc={}, zoom_full_range_s={:?})",
            if self.cfg.ntsc { "True" } else { "False" },
            self.cfg.zoom_full_range_s
        )
    }

    /// Serve on a new pseudo-terminal; ``address`` is its path (what pyserial/pyvisca open).
    fn serve_pty<'py>(slf: PyRef<'py, Self>, py: Python<'py>) -> PyResult<PyRef<'py, Self>> {
        Self::start(&slf, py, robot_io::Evid30Emulator::serve_pty)?;
        Ok(slf)
    }

    /// Listen on TCP (raw VISCA bytes).
    #[pyo3(signature = (address="127.0.0.1:0"))]
    fn serve_tcp<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        address: &str,
    ) -> PyResult<PyRef<'py, Self>> {
        Self::start(&slf, py, |c| {
            robot_io::Evid30Emulator::serve_tcp(address, c)
        })?;
        Ok(slf)
    }

    /// Listen on UDP speaking Sony's VISCA over IP (Sony cameras use port 52381). Clients
    /// such as ``visca_over_ip`` bind the camera's port number locally too: serve on another
    /// loopback address than theirs, e.g. ``"127.0.0.2:52381"``.
    #[pyo3(signature = (address="127.0.0.1:0"))]
    fn serve_udp<'py>(
        slf: PyRef<'py, Self>,
        py: Python<'py>,
        address: &str,
    ) -> PyResult<PyRef<'py, Self>> {
        Self::start(&slf, py, |c| {
            robot_io::Evid30Emulator::serve_udp(address, c)
        })?;
        Ok(slf)
    }

    /// The camera's true state: ``pan_deg``, ``tilt_deg``, ``zoom`` (unrounded), ``power``,
    /// ``busy_sockets``, ``time_s``.
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.with_running(py, |e| Ok(e.truth()))?;
        let d = PyDict::new(py);
        d.set_item("pan_deg", t.pan_deg)?;
        d.set_item("tilt_deg", t.tilt_deg)?;
        d.set_item("zoom", t.zoom)?;
        d.set_item("power", t.power)?;
        // A list of ints (a Vec<u8> would become `bytes`).
        let busy: Vec<u32> = t.busy_sockets.iter().map(|&y| u32::from(y)).collect();
        d.set_item("busy_sockets", busy)?;
        d.set_item("time_s", t.time_s)?;
        Ok(d)
    }

    /// Run the emulator clock at ``scale`` times real time (0 pauses it, at most 1000).
    fn set_time_scale(&self, py: Python<'_>, scale: f64) -> PyResult<()> {
        self.with_running(py, |e| e.set_time_scale(scale))
    }

    /// Move the emulator clock forward by ``seconds`` at once (0–3600).
    fn step_clock(&self, py: Python<'_>, seconds: f64) -> PyResult<()> {
        self.with_running(py, |e| e.step_clock(seconds))
    }

    /// The emulator clock now, s.
    #[getter]
    fn clock_s(&self, py: Python<'_>) -> PyResult<f64> {
        self.with_running(py, |e| Ok(e.clock_s()))
    }

    /// Make the camera fall silent (True) or answer again.
    fn set_silent(&self, silent: bool) {
        if let Some(e) = lock(&self.running).as_ref() {
            e.set_silent(silent);
        }
    }

    /// The pty path, ``tcp://...`` or ``udp://...``; None before serving.
    #[getter]
    fn address(&self) -> Option<String> {
        lock(&self.running).as_ref().map(|e| e.address())
    }

    /// The head's true ``(pan_deg, tilt_deg)``.
    fn position(&self, py: Python<'_>) -> PyResult<(f64, f64)> {
        let p = lock(&self.running)
            .as_ref()
            .map(|e| e.position())
            .ok_or_else(|| closed(py, "emulator"))?;
        Ok((p.pan_deg, p.tilt_deg))
    }

    /// The head's true position in raw units ``(pan, tilt)``.
    fn position_units(&self, py: Python<'_>) -> PyResult<(i16, i16)> {
        lock(&self.running)
            .as_ref()
            .map(|e| e.with_camera(|c| c.position_units()))
            .ok_or_else(|| closed(py, "emulator"))
    }

    /// Stop serving.
    fn shutdown(&self, py: Python<'_>) {
        let emu = lock(&self.running).take();
        py.detach(move || drop(emu));
    }

    fn __enter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __exit__(
        &self,
        py: Python<'_>,
        _t: Option<Bound<'_, PyAny>>,
        _v: Option<Bound<'_, PyAny>>,
        _tb: Option<Bound<'_, PyAny>>,
    ) {
        self.shutdown(py);
    }
}

/// Adds the robot classes to the native module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<P3atPy>()?;
    m.add_class::<Evid30Py>()?;
    m.add_class::<P3atEmulatorPy>()?;
    m.add_class::<Evid30EmulatorPy>()?;
    Ok(())
}
