//! The same loop over TCP to robot-io's emulators in real time (what `--camera tcp://…
//! --robot tcp://…` does): real VISCA and ARCOS clients, real sockets.

use robot_io::sim::{CameraConfig, EmulatorConfig, Evid30Emulator, P3atEmulator};
use std::sync::atomic::AtomicBool;
use std::time::Instant;
use xidoobot::devices::{ArcosBase, ViscaHead};
use xidoobot::run::{Pacer, RenderedRoom};
use xidoobot::{run_loop, RunConfig};

#[test]
fn two_seconds_in_real_time_over_tcp() {
    let config = RunConfig {
        seconds: 2.0,
        gif_every: 0,
        ..RunConfig::default()
    };
    let camera = Evid30Emulator::serve_tcp("127.0.0.1:0", CameraConfig::default()).unwrap();
    let robot = P3atEmulator::serve_tcp(
        "127.0.0.1:0",
        EmulatorConfig {
            world: config.scene.world(),
            ..EmulatorConfig::default()
        },
    )
    .unwrap();
    let mut head = ViscaHead::open(&camera.address()).unwrap();
    let mut base = ArcosBase::connect(&robot.address()).unwrap();
    let mut room = RenderedRoom::new(&config).unwrap();
    let start = Instant::now();
    let pacer = Pacer::RealTime { start };
    let run = run_loop(
        &config,
        &mut head,
        &mut base,
        &mut room,
        &pacer,
        &AtomicBool::new(false),
        &|| false,
    )
    .unwrap();
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(run.steps.len(), 9);
    assert!(wall >= 2.0, "real time: {wall} s");
    assert!(run.steps.iter().all(|s| s.found));
    // The camera moved where VISCA told it to: the emulator's pan follows the commands sent.
    let sent: f64 = run.steps.iter().map(|s| s.pan_sent_deg_s.abs()).sum();
    assert!(sent > 0.0);
    assert!(camera.position().pan_deg.abs() > 0.0);
    // The loop stopped the robot on its way out.
    assert_eq!(robot.truth().velocity_mm_s, 0.0);
}
