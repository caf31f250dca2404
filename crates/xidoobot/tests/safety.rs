//! The project rule "a robot whose client goes away stops, whoever connects next", on the
//! EVI-D30, which has no watchdog: a dead client leaves it panning, the next [`ViscaHead`]
//! stops it before anything else, and no way out of [`run_loop`] (the end, the stop flag, an
//! error, a panic, a bad configuration) leaves the camera or the base moving.

use image::RgbImage;
use robot_io::sim::{CameraConfig, CameraSim, P3atSim};
use robot_io::Evid30Config;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use xidoobot::devices::{
    Base, BaseState, ByteDevice, Head, HeadState, SimClock, VirtualWire, ViscaHead,
};
use xidoobot::run::{FrameContext, FrameSource, Pacer, RunConfig, SimulatedRobot};
use xidoobot::{run_loop, ControllerChoice, Error, Result};

/// The camera emulator, keeping every byte it was sent.
#[derive(Debug)]
struct Recorded {
    camera: CameraSim,
    received: Vec<u8>,
}

impl ByteDevice for Recorded {
    fn receive(&mut self, bytes: &[u8], now: f64) -> Vec<u8> {
        self.received.extend_from_slice(bytes);
        self.camera.receive(bytes, now)
    }
    fn advance(&mut self, now: f64) -> Vec<u8> {
        self.camera.advance(now)
    }
}

fn recorded_camera() -> VirtualWire<Recorded> {
    let camera = Recorded {
        camera: CameraSim::new(CameraConfig::default()),
        received: Vec::new(),
    };
    VirtualWire::new(camera, SimClock::new(), "evi-d30")
}

/// The camera's pan, degrees, once the clock has moved on to `t`.
fn pan_at(wire: &VirtualWire<Recorded>, t: f64) -> f64 {
    wire.clock().advance_to(t);
    wire.pump();
    wire.with_device(|d| d.camera.truth().pan_deg)
}

/// The VISCA packets (each up to its `FF`) the camera received from byte `from` on.
fn packets_since(wire: &VirtualWire<Recorded>, from: usize) -> Vec<Vec<u8>> {
    wire.with_device(|d| {
        d.received[from..]
            .split_inclusive(|&b| b == 0xFF)
            .map(<[u8]>::to_vec)
            .collect()
    })
}

/// Pan-tilt Drive with both direction bytes "stop": `81 01 06 01 VV WW 03 03 FF`.
fn is_drive_stop(p: &[u8]) -> bool {
    matches!(p, [0x81, 0x01, 0x06, 0x01, _, _, 0x03, 0x03, 0xFF])
}

/// A first client drives the head right at 20 °/s and dies (dropped: it sends nothing more).
/// Returns the wire, the time of death and the recorded byte count then.
fn camera_left_panning() -> (VirtualWire<Recorded>, f64, usize) {
    let wire = recorded_camera();
    let mut first = ViscaHead::from_transport(wire.transport()).unwrap();
    first.drive(20.0, 0.0).unwrap();
    drop(first);
    let p1 = pan_at(&wire, 1.0);
    let p2 = pan_at(&wire, 2.0);
    // A fact of the hardware, which the emulator models: no watchdog, the pan goes on.
    assert!(
        (p2 - p1 - 20.0).abs() < 0.5,
        "the camera should still pan at 20 °/s without a client: {p1} → {p2}"
    );
    let sent = wire.with_device(|d| d.received.len());
    (wire, 2.0, sent)
}

#[test]
fn a_dead_client_leaves_the_camera_panning_and_the_next_head_stops_it_first() {
    let (wire, t, mark) = camera_left_panning();
    let _second = ViscaHead::from_transport(wire.transport()).unwrap();
    let packets = packets_since(&wire, mark);
    // Address Set, IF_Clear (broadcast), then the Drive Stop: the first pan-tilt command.
    assert_eq!(packets.len(), 3, "{packets:02X?}");
    assert_eq!(packets[0], [0x88, 0x30, 0x01, 0xFF]);
    assert_eq!(packets[1], [0x88, 0x01, 0x00, 0x01, 0xFF]);
    assert!(is_drive_stop(&packets[2]), "{packets:02X?}");
    let p = pan_at(&wire, t + 0.1);
    assert_eq!(
        pan_at(&wire, t + 1.1),
        p,
        "still panning after the second client connected"
    );
}

/// Without the interface initialisation (whose IF_Clear the emulator also lets end a drive —
/// on a real D30 that is not documented), the explicit Drive Stop alone stops the camera.
#[test]
fn the_drive_stop_alone_stops_the_camera() {
    let (wire, t, mark) = camera_left_panning();
    let config = Evid30Config {
        initialize: false,
        ..Evid30Config::default()
    };
    let _second = ViscaHead::from_transport_with(wire.transport(), config).unwrap();
    let packets = packets_since(&wire, mark);
    assert_eq!(packets.len(), 1, "{packets:02X?}");
    assert!(is_drive_stop(&packets[0]), "{packets:02X?}");
    let p = pan_at(&wire, t + 0.1);
    assert_eq!(
        pan_at(&wire, t + 1.1),
        p,
        "still panning after the Drive Stop"
    );
}

/// A head and a base that only log the calls made on them.
#[derive(Debug, Clone, Default)]
struct Log(Arc<Mutex<Vec<&'static str>>>);

impl Log {
    fn push(&self, what: &'static str) {
        self.0.lock().unwrap().push(what);
    }
    fn entries(&self) -> Vec<&'static str> {
        self.0.lock().unwrap().clone()
    }
}

impl Head for Log {
    fn drive(&mut self, pan_deg_s: f64, tilt_deg_s: f64) -> Result<[f64; 2]> {
        self.push("head.drive");
        Ok([pan_deg_s, tilt_deg_s])
    }
    fn state(&mut self) -> Result<HeadState> {
        self.push("head.state");
        Ok(HeadState::default())
    }
    fn stop(&mut self) -> Result<()> {
        self.push("head.stop");
        Ok(())
    }
}

impl Base for Log {
    fn drive(&mut self, _mm_s: f64, _deg_s: f64) -> Result<()> {
        self.push("base.drive");
        Ok(())
    }
    fn state(&mut self) -> Result<BaseState> {
        self.push("base.state");
        Ok(BaseState::default())
    }
    fn stop(&mut self) -> Result<()> {
        self.push("base.stop");
        Ok(())
    }
}

/// A 320×240 grey frame with a red ball of `radius` centred `dx` pixels right of the middle.
fn ball_frame(dx: f32, radius: f32) -> RgbImage {
    RgbImage::from_fn(320, 240, |x, y| {
        let (ex, ey) = (x as f32 - 159.5 - dx, y as f32 - 119.5);
        if ex * ex + ey * ey <= radius * radius {
            image::Rgb([210, 40, 35])
        } else {
            image::Rgb([110, 115, 120])
        }
    })
}

/// `count` frames of a centred ball, logged.
struct LoggedFrames {
    log: Log,
    left: usize,
}

impl FrameSource for LoggedFrames {
    fn next_frame(&mut self, _c: &FrameContext) -> Result<Option<RgbImage>> {
        self.log.push("frame");
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        Ok(Some(ball_frame(0.0, 12.0)))
    }
}

#[test]
fn run_loop_stops_head_and_base_before_the_first_frame_and_on_the_way_out() {
    let log = Log::default();
    let (mut head, mut base) = (log.clone(), log.clone());
    let mut frames = LoggedFrames {
        log: log.clone(),
        left: 2,
    };
    let config = RunConfig {
        seconds: 10.0,
        loop_rate_hz: 100.0,
        gif_every: 0,
        ..RunConfig::default()
    };
    let pacer = Pacer::RealTime {
        start: std::time::Instant::now(),
    };
    let stop = AtomicBool::new(false);
    let run = run_loop(
        &config,
        &mut head,
        &mut base,
        &mut frames,
        &pacer,
        &stop,
        &|| false,
    )
    .unwrap();
    assert_eq!(run.steps.len(), 2);
    let e = log.entries();
    assert_eq!(e[..2], ["head.stop", "base.stop"], "{e:?}");
    let first_frame = e.iter().position(|&x| x == "frame").unwrap();
    let first_drive = e.iter().position(|x| x.ends_with(".drive")).unwrap();
    assert!(first_frame < first_drive, "{e:?}");
    assert!(
        !e[..first_frame].iter().any(|x| x.ends_with(".drive")),
        "{e:?}"
    );
    assert_eq!(e[e.len() - 2..], ["head.stop", "base.stop"], "{e:?}");
    assert_eq!(e.iter().filter(|&&x| x == "head.drive").count(), 2, "{e:?}");
}

/// How the frame source ends the run at its step `at`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ending {
    Error,
    StopFlag,
    Panic,
}

/// The ball centred (radius 12) on the first frame, then 25 px right and a third smaller: the
/// head pans right and the base drives forward. At step `at` it notes how fast both move (the
/// emulators' ground truth) and ends the run as `ending` says.
struct EndingFrames {
    camera: VirtualWire<CameraSim>,
    robot: VirtualWire<P3atSim>,
    at: usize,
    ending: Ending,
    stop: Arc<AtomicBool>,
    last_pan: Option<(f64, f64)>,
    moving: Arc<Mutex<Option<(f64, f64)>>>,
}

impl FrameSource for EndingFrames {
    fn next_frame(&mut self, c: &FrameContext) -> Result<Option<RgbImage>> {
        let (t, pan) = self.camera.with_device(|d| {
            let truth = d.truth();
            (truth.time_s, truth.pan_deg)
        });
        if c.step == self.at {
            let pan_rate = self
                .last_pan
                .map_or(0.0, |(t0, p0)| (pan - p0) / (t - t0).max(1e-9));
            let v = self.robot.with_device(|r| r.truth().velocity_mm_s);
            *self.moving.lock().unwrap() = Some((pan_rate, v));
            match self.ending {
                Ending::Error => {
                    return Err(Error::FrameSource("the camera cable came out".into()))
                }
                Ending::StopFlag => self.stop.store(true, Ordering::SeqCst),
                Ending::Panic => panic!("a frame source bug"),
            }
        }
        self.last_pan = Some((t, pan));
        Ok(Some(if c.step == 0 {
            ball_frame(0.0, 12.0)
        } else {
            ball_frame(25.0, 8.0)
        }))
    }
}

/// Runs the loop on the emulators until the frame source ends it at step 12 (3 s); returns the
/// loop's result (`None` after a panic), the speeds at the end, and the robot.
fn end_mid_run(ending: Ending) -> (Option<Result<xidoobot::Run>>, (f64, f64), SimulatedRobot) {
    let config = RunConfig {
        seconds: 20.0,
        controller: ControllerChoice::Proportional,
        gif_every: 0,
        ..RunConfig::default()
    };
    let mut robot = SimulatedRobot::new(&config.scene).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let moving = Arc::new(Mutex::new(None));
    let mut frames = EndingFrames {
        camera: robot.camera_wire.clone(),
        robot: robot.robot_wire.clone(),
        at: 12,
        ending,
        stop: stop.clone(),
        last_pan: None,
        moving: moving.clone(),
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        run_loop(
            &config,
            &mut robot.head,
            &mut robot.base,
            &mut frames,
            &robot.pacer,
            &stop,
            &|| false,
        )
    }))
    .ok();
    let moving = moving
        .lock()
        .unwrap()
        .expect("the run never reached step 12");
    (result, moving, robot)
}

/// After the loop returned: both emulators were moving when it ended (pan ≥ 3 °/s, base ≥
/// 100 mm/s) and one simulated second later (half the P3-AT's 2 s watchdog) neither moves,
/// without a watchdog trip.
fn assert_stopped(ending: Ending, (pan_rate, v): (f64, f64), robot: &SimulatedRobot) {
    assert!(
        pan_rate >= 3.0,
        "{ending:?}: the head was not panning: {pan_rate} °/s"
    );
    assert!(v >= 100.0, "{ending:?}: the base was not driving: {v} mm/s");
    let clock = robot.camera_wire.clock();
    let t = clock.now();
    let pan = |t: f64| {
        clock.advance_to(t);
        robot.camera_wire.pump();
        robot.robot_wire.pump();
        robot.camera_wire.with_device(|c| c.truth().pan_deg)
    };
    let p0 = pan(t + 0.05);
    let p1 = pan(t + 1.0);
    assert_eq!(p1, p0, "{ending:?}: the head still pans");
    let base = robot.robot_wire.with_device(|r| r.truth());
    assert_eq!(base.velocity_mm_s, 0.0, "{ending:?}: {base:?}");
    assert_eq!(base.rotational_velocity_deg_s, 0.0, "{ending:?}: {base:?}");
    assert_eq!(
        base.watchdog_trips, 0,
        "{ending:?}: the watchdog, not the loop, stopped it"
    );
}

#[test]
fn a_frame_source_error_mid_run_leaves_both_emulators_stopped() {
    let (result, moving, robot) = end_mid_run(Ending::Error);
    let err = result
        .expect("no panic")
        .expect_err("the error must come out");
    assert!(matches!(err, Error::FrameSource(_)), "{err}");
    assert_stopped(Ending::Error, moving, &robot);
}

#[test]
fn the_stop_flag_mid_run_leaves_both_emulators_stopped() {
    let (result, moving, robot) = end_mid_run(Ending::StopFlag);
    let run = result.expect("no panic").expect("an interrupted run is Ok");
    assert!(run.interrupted);
    assert_eq!(run.steps.len(), 13);
    assert_stopped(Ending::StopFlag, moving, &robot);
}

#[test]
fn a_panic_mid_run_leaves_both_emulators_stopped() {
    let (result, moving, robot) = end_mid_run(Ending::Panic);
    assert!(result.is_none(), "the panic must propagate");
    assert_stopped(Ending::Panic, moving, &robot);
}

/// A configuration refused by validation still costs the devices a stop: a loop that connects
/// and gives up leaves nothing moving either.
#[test]
fn an_invalid_configuration_still_stops_a_moving_head() {
    let mut robot = SimulatedRobot::new(&Default::default()).unwrap();
    robot.head.drive(20.0, 0.0).unwrap();
    let config = RunConfig {
        seconds: -1.0,
        ..RunConfig::default()
    };
    let mut frames = LoggedFrames {
        log: Log::default(),
        left: 1,
    };
    let err = run_loop(
        &config,
        &mut robot.head,
        &mut robot.base,
        &mut frames,
        &robot.pacer,
        &AtomicBool::new(false),
        &|| false,
    )
    .expect_err("seconds = -1 is invalid");
    assert!(
        matches!(
            err,
            Error::InvalidParameter {
                name: "seconds",
                ..
            }
        ),
        "{err}"
    );
    assert!(frames.log.entries().is_empty(), "no frame was asked for");
    let clock = robot.camera_wire.clock();
    let t = clock.now();
    let pan = |t: f64| {
        clock.advance_to(t);
        robot.camera_wire.pump();
        robot.camera_wire.with_device(|c| c.truth().pan_deg)
    };
    let p0 = pan(t + 0.05);
    assert_eq!(pan(t + 1.0), p0, "the head still pans");
}
