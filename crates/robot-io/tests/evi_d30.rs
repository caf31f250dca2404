//! EVI-D30 client ⇄ emulator over TCP and a pty, and the camera's rules on the state machine.

use crate::common::{hex, TickedCamera};
use robot_io::sim::Evid30Emulator;
use robot_io::visca::command::{Command as V, Corner, PanDirection as P, TiltDirection as T};
use robot_io::visca::{Evid30, Frame, Reply};
use robot_io::{Error, ViscaErrorCode};
use std::time::{Duration, Instant};

fn exercise_camera(addr: &str) {
    let mut cam = Evid30::open(addr).unwrap();
    assert_eq!(cam.cameras_on_chain(), 1);
    assert_eq!(cam.version().unwrap(), (0x0020, 0x0402, 0x0100, 2));
    assert!(cam.power().unwrap());
    cam.pan_tilt_absolute(-45.0, 10.0, None).unwrap();
    let p = cam.position().unwrap();
    assert!(
        (p.pan_deg + 45.0).abs() < 0.12 && (p.tilt_deg - 10.0).abs() < 0.09,
        "{p:?}"
    );
    assert_eq!(cam.position_units().unwrap(), (-396, 120));
    cam.pan_tilt_relative(10.0, -5.0, Some(40.0)).unwrap();
    assert_eq!(cam.position_units().unwrap(), (-396 + 88, 60));
    cam.home().unwrap();
    assert_eq!(cam.position_units().unwrap(), (0, 0));
    cam.zoom_to(0x200).unwrap();
    assert_eq!(cam.zoom_position().unwrap(), 0x200);
    assert!(cam.outstanding_sockets().is_empty());
}

#[test]
fn client_drives_camera_over_tcp() {
    let emu = Evid30Emulator::serve_tcp("127.0.0.1:0", Default::default()).unwrap();
    exercise_camera(&emu.address());
}

#[test]
fn client_drives_camera_over_pty() {
    let emu = Evid30Emulator::serve_pty(Default::default()).unwrap();
    exercise_camera(&emu.address());
    assert_eq!(emu.position().pan_deg, 0.0);
}

#[test]
fn send_returns_at_ack_and_completion_is_separate() {
    let emu = Evid30Emulator::serve_tcp("127.0.0.1:0", Default::default()).unwrap();
    let mut cam = Evid30::open(&emu.address()).unwrap();
    // 100° at 10 °/s takes 10 s; send must return long before.
    let t0 = Instant::now();
    let socket = cam.start_pan_tilt_absolute(100.0, 0.0, Some(10.0)).unwrap();
    assert!(t0.elapsed() < Duration::from_secs(2));
    assert!(socket == 1 || socket == 2);
    assert_eq!(cam.outstanding_sockets(), vec![socket]);
    // Inquiries work while a socket is busy.
    std::thread::sleep(Duration::from_millis(300));
    let moving = cam.position().unwrap().pan_deg;
    assert!(moving > 0.5 && moving < 90.0, "{moving}");
    // A second motion fills the other socket; a third is refused as buffer full.
    let s2 = cam.send(&V::ZoomDirect(0x3FF)).unwrap();
    assert_ne!(s2, socket);
    match cam.send(&V::Home) {
        Err(Error::Camera {
            socket: 0,
            code: ViscaErrorCode::BufferFull,
        }) => {}
        other => panic!("{other:?}"),
    }
    // stop() cancels both sockets and stops at once.
    let t0 = Instant::now();
    cam.stop().unwrap();
    assert!(t0.elapsed() < Duration::from_secs(2));
    assert!(cam.outstanding_sockets().is_empty());
    let a = cam.position().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(cam.position().unwrap(), a, "stopped");
    assert!(a.pan_deg < 90.0);
}

#[test]
fn cancel_and_errors() {
    let emu = Evid30Emulator::serve_tcp("127.0.0.1:0", Default::default()).unwrap();
    let mut cam = Evid30::open(&emu.address()).unwrap();
    let s = cam
        .start_pan_tilt_absolute(-100.0, -25.0, Some(5.0))
        .unwrap();
    assert!(cam.cancel(s).unwrap(), "cancelled");
    assert!(!cam.cancel(s).unwrap(), "nothing left in the socket");
    // Syntax errors: pan speed 0x19 > 0x18, target outside ±880.
    let bad = V::PanTiltDrive {
        pan: P::Left,
        tilt: T::Stop,
        pan_speed: 0x19,
        tilt_speed: 1,
    };
    assert!(matches!(
        cam.send(&bad),
        Err(Error::Camera {
            socket: 0,
            code: ViscaErrorCode::Syntax
        })
    ));
    let bad = V::AbsolutePosition {
        pan_speed: 1,
        tilt_speed: 1,
        pan: 881,
        tilt: 0,
    };
    assert!(matches!(
        cam.send(&bad),
        Err(Error::Camera {
            code: ViscaErrorCode::Syntax,
            ..
        })
    ));
    // The client refuses out-of-range degrees before sending.
    assert!(matches!(
        cam.pan_tilt_absolute(120.0, 0.0, None),
        Err(Error::InvalidParameter {
            name: "pan_deg",
            ..
        })
    ));
    assert!(matches!(
        cam.drive(P::Left, T::Up, 0x19, 1),
        Err(Error::InvalidParameter { .. })
    ));
    // Standby: pan-tilt is not executable, power on works.
    cam.set_power(false).unwrap();
    assert!(!cam.power().unwrap());
    assert!(matches!(
        cam.home(),
        Err(Error::Camera {
            code: ViscaErrorCode::NotExecutable,
            ..
        })
    ));
    cam.set_power(true).unwrap();
    cam.home().unwrap();
}

#[test]
fn drive_limits_and_reset() {
    let emu = Evid30Emulator::serve_tcp("127.0.0.1:0", Default::default()).unwrap();
    let mut cam = Evid30::open(&emu.address()).unwrap();
    cam.set_limit(Corner::UpRight, 20.0, 5.0).unwrap();
    cam.drive(P::Right, T::Up, 0x18, 0x14).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    let p = cam.position().unwrap();
    assert!(
        (p.pan_deg - 20.0).abs() < 0.12 && (p.tilt_deg - 5.0).abs() < 0.09,
        "held at the limit: {p:?}"
    );
    cam.stop().unwrap();
    cam.clear_limit(Corner::UpRight).unwrap();
    cam.pan_tilt_absolute(50.0, 0.0, None).unwrap();
    assert!((cam.position().unwrap().pan_deg - 50.0).abs() < 0.12);
    cam.reset().unwrap();
    assert_eq!(cam.position_units().unwrap(), (0, 0));
    cam.zoom(Some(true), Some(7)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    cam.zoom(None, None).unwrap();
    let z = cam.zoom_position().unwrap();
    assert!(z > 0 && z < 0x3FF, "{z}");
    assert!(cam.zoom(Some(true), Some(8)).is_err());
}

/// The camera's rules, byte by byte on the state machine (deterministic), stepped in the
/// served emulator's 10 ms tick.
#[test]
fn camera_state_machine_rules() {
    let mut cam = TickedCamera::new();
    assert_eq!(cam.send("88 30 01 FF"), vec![hex("88 30 02 FF")]);
    assert_eq!(cam.send("88 01 00 01 FF"), vec![hex("88 01 00 01 FF")]);
    assert_eq!(cam.send("81 01 00 01 FF"), vec![hex("90 50 FF")]);
    // Vector 4: continuous drive → ACK + Completion at once.
    assert_eq!(
        cam.send("81 01 06 01 10 0A 01 03 FF"),
        vec![hex("90 41 FF"), hex("90 51 FF")]
    );
    // pan left at 0x10 = 53.3 °/s for 0.5 s → −26.7° = −234.7 units.
    assert!(cam.run(0.5).is_empty());
    cam.send("81 01 06 01 18 14 03 03 FF");
    assert_eq!(cam.sim.position_units(), (-235, 0));
    cam.run(0.5);
    // Vector 7 at max speed: 396 − 235 = 161 units of pan at 704 units/s and 120 of tilt at 600.
    assert_eq!(
        cam.send("81 01 06 02 18 14 0F 0E 07 04 00 00 07 08 FF"),
        vec![hex("90 41 FF")]
    );
    assert!(cam.run(0.1).is_empty(), "still moving at 0.1 s");
    assert_eq!(cam.run(0.15), vec![hex("90 51 FF")]);
    assert_eq!(cam.sim.position_units(), (-396, 120));
    // Vector 14 layout.
    cam.send("81 01 06 02 18 14 0F 0C 09 00 00 01 02 0C FF");
    assert_eq!(cam.run(4.0), vec![hex("90 51 FF")]);
    assert_eq!(
        cam.send("81 09 06 12 FF"),
        vec![hex("90 50 0F 0C 09 00 00 01 02 0C FF")]
    );
    assert_eq!(cam.send("81 09 06 11 FF"), vec![hex("90 50 18 14 FF")]);
    // Vector 20–23.
    assert_eq!(
        cam.send("81 01 06 01 19 14 01 03 FF"),
        vec![hex("90 60 02 FF")]
    );
    assert_eq!(cam.send("81 77 FF"), vec![hex("90 60 02 FF")]);
    cam.send("81 01 06 02 01 01 00 00 00 00 00 00 00 00 FF");
    cam.send("81 01 04 47 00 03 0F 0F FF");
    assert_eq!(cam.send("81 01 06 04 FF"), vec![hex("90 60 03 FF")]);
    assert_eq!(cam.send("81 21 FF"), vec![hex("90 61 04 FF")]);
    assert_eq!(cam.send("81 21 FF"), vec![hex("90 61 05 FF")]);
    // Message too long → error 01.
    assert_eq!(
        cam.send("81 01 01 01 01 01 01 01 01 01 01 01 01 01 01 01 FF"),
        vec![hex("90 60 01 FF")]
    );
    // Stop-direction axes take any speed byte (pyvisca sends 0x15 tilt speed).
    assert_eq!(cam.send("81 01 06 01 05 15 01 03 FF").len(), 2);
    // Other cameras' traffic is ignored.
    assert!(cam.send("82 09 06 12 FF").is_empty());
    let _ = Frame::to_camera(1, vec![1]);
    assert!(matches!(
        Reply::parse(&Frame {
            header: 0x90,
            message: vec![0x41]
        }),
        Ok((1, Reply::Ack { socket: 1 }))
    ));
}

#[test]
fn pan_speed_is_the_commanded_speed() {
    // 40° at speed code 0x0C (40 °/s) takes 1 s; at 0x06 (20 °/s) 2 s.
    for (code, secs) in [(0x0Cu8, 1.0f64), (0x06, 2.0)] {
        let mut cam = TickedCamera::new();
        let cmd = V::AbsolutePosition {
            pan_speed: code,
            tilt_speed: 1,
            pan: 352,
            tilt: 0,
        };
        let bytes = cmd.to_frame(1).encode().unwrap();
        cam.sim.receive(&bytes, 0.0);
        cam.run(secs * 0.5);
        assert_eq!(cam.sim.position_units().0, 176, "halfway at half time");
        assert!(cam.run(secs * 0.5 - 0.02).is_empty());
        assert!(!cam.run(0.03).is_empty(), "Completion when it arrives");
    }
}
