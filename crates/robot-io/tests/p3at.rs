//! P3-AT client ⇄ emulator, over TCP and a pty, plus the emulator's ARIA checklist driven
//! byte by byte on the state machine (deterministic, no sockets).
//!
//! Deadlines are generous (CI is a loaded 2-core machine): assertions check what happened,
//! never that it happened fast.

use crate::common::hex;
use robot_io::arcos::packet::Decoder;
use robot_io::arcos::params::RobotParams;
use robot_io::arcos::server::ServerPacket;
use robot_io::arcos::state::{Odometry, RobotState};
use robot_io::arcos::{Command, P3at, P3atConfig};
use robot_io::sim::{EmulatorConfig, P3atEmulator, P3atSim, World};
use std::time::{Duration, Instant};

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    f()
}

fn drive_and_check(emu: &P3atEmulator) {
    let robot = P3at::connect(&emu.address()).expect("connects");
    assert_eq!(robot.identity().unwrap().class, "Pioneer");
    assert!(robot.robot_config().unwrap().is_some(), "CONFIG answered");
    let s = robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    assert!(!s.motors_enabled, "motors start disabled");
    assert!((s.battery_volts - 12.5).abs() < 1e-9);
    assert_eq!(s.sonar.len(), 16);
    robot.enable_motors().unwrap();
    robot.set_velocity(400.0).unwrap();
    assert!(
        wait_until(Duration::from_secs(5), || robot.pose().unwrap().x_mm
            > 150.0),
        "robot moved forward: {:?}",
        robot.pose()
    );
    robot.stop().unwrap();
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        == 0.0));
    let truth = emu.truth();
    let pose = robot.wait_for_sip(Duration::from_secs(2)).unwrap().pose;
    // The client's pose is the robot's, to odometry resolution (0.465 mm/count).
    assert!(
        (pose.x_mm - truth.x_mm).abs() < 1.0,
        "{pose:?} vs {truth:?}"
    );
    assert!(truth.session_open);
}

#[test]
fn client_drives_emulator_over_tcp() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    drive_and_check(&emu);
    // Dropping the client sent STOP + ENABLE 0 + CLOSE.
    assert!(wait_until(Duration::from_secs(3), || !emu
        .truth()
        .session_open));
    assert!(!emu.truth().motors_enabled);
}

#[test]
fn client_drives_emulator_over_pty() {
    let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).unwrap();
    assert!(emu.address().starts_with("/dev/"));
    drive_and_check(&emu);
    assert!(wait_until(Duration::from_secs(3), || !emu
        .truth()
        .session_open));
    // A second session on the same pty works too.
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
}

#[test]
fn rotation_heading_move_and_wheel_commands() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.enable_motors().unwrap();
    robot.set_rotational_velocity(40.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || robot
        .pose()
        .unwrap()
        .theta_deg
        > 15.0));
    robot.set_heading(-90.0).unwrap();
    assert!(
        wait_until(Duration::from_secs(8), || (robot.pose().unwrap().theta_deg
            + 90.0)
            .abs()
            < 1.5),
        "HEAD -90: {:?}",
        robot.pose()
    );
    robot.reset_odometry().unwrap();
    robot.move_by(300.0).unwrap();
    assert!(
        wait_until(Duration::from_secs(8), || {
            let s = robot.state().unwrap();
            (s.pose.x_mm - 300.0).abs() < 5.0 && s.velocity_mm_s == 0.0
        }),
        "MOVE 300 after SETO: {:?}",
        robot.state()
    );
    robot.set_wheel_velocities(-200.0, 200.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || robot
        .state()
        .unwrap()
        .rotational_velocity_deg_s
        > 20.0));
    robot.emergency_stop().unwrap();
    assert!(wait_until(Duration::from_secs(3), || emu
        .truth()
        .rotational_velocity_deg_s
        == 0.0));
}

#[test]
fn client_watchdog_stops_the_robot_when_the_user_stops_commanding() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let cfg = P3atConfig {
        command_watchdog: Some(Duration::from_millis(600)),
        ..P3atConfig::default()
    };
    let robot = P3at::connect_with(&emu.address(), cfg).unwrap();
    robot.enable_motors().unwrap();
    robot.set_velocity(200.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        > 50.0));
    // No further commands: the client's watchdog sends STOP well before the robot's 2 s one.
    assert!(wait_until(Duration::from_secs(5), || robot
        .watchdog_stops()
        .unwrap()
        == 1));
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        == 0.0));
    assert_eq!(
        emu.truth().watchdog_trips,
        0,
        "the robot's own watchdog was not needed"
    );
}

#[test]
fn keepalive_feeds_the_robot_watchdog() {
    let emu = P3atEmulator::serve_tcp(
        "127.0.0.1:0",
        EmulatorConfig {
            // Three keep-alive periods of margin for a loaded CI machine.
            watchdog_ms: 1500,
            ..EmulatorConfig::default()
        },
    )
    .unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    assert!(robot.state().is_ok());
    assert_eq!(
        emu.truth().watchdog_trips,
        0,
        "PULSE every 500 ms kept it quiet"
    );
}

#[test]
fn robot_watchdog_stops_when_the_client_dies() {
    // A client that opens, enables, commands a velocity and then goes silent without closing:
    // what a killed process leaves behind (the process-kill measurement is in TESTING.md).
    let emu = P3atEmulator::serve_tcp(
        "127.0.0.1:0",
        EmulatorConfig {
            watchdog_ms: 800,
            ..EmulatorConfig::default()
        },
    )
    .unwrap();
    let addr = emu.address();
    let mut t = robot_io::transport::open(&addr, 9600, Duration::from_secs(2)).unwrap();
    for c in [Command::Sync0, Command::Sync1, Command::Sync2] {
        t.write_all(&c.encode().unwrap()).unwrap();
        std::thread::sleep(Duration::from_millis(30));
    }
    for c in [Command::Open, Command::Enable(true), Command::Vel(300)] {
        t.write_all(&c.encode().unwrap()).unwrap();
    }
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        > 100.0));
    let silent_from = emu.truth().last_command_s;
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        == 0.0));
    let truth = emu.truth();
    assert_eq!(truth.watchdog_trips, 1);
    let stopped_after = truth.time_s - silent_from;
    assert!(
        stopped_after >= 0.8,
        "not before the watchdog: {stopped_after}"
    );
    drop(t);
}

#[test]
fn silent_robot_is_a_timeout_and_reconnect_works_after_restart() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let addr = emu.address();
    let cfg = P3atConfig {
        silence_timeout: Duration::from_millis(500),
        ..P3atConfig::default()
    };
    let mut robot = P3at::connect_with(&addr, cfg).unwrap();
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    emu.set_silent(true);
    let err = loop {
        match robot.state() {
            Err(e) => break e,
            Ok(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    assert!(err.is_timeout(), "{err}");
    assert!(matches!(robot.wait_for_sip(Duration::from_millis(300)), Err(e) if e.is_timeout()));
    // Kill the robot, bring a new one up on the same port, reconnect.
    emu.shutdown();
    assert!(robot.reconnect().is_err(), "nothing listens now");
    let port = addr.trim_start_matches("tcp://");
    let emu2 = P3atEmulator::serve_tcp(port, EmulatorConfig::default()).unwrap();
    robot.reconnect().unwrap();
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    assert!(robot.state().is_ok());
    drop(emu2);
}

#[test]
fn sonar_sees_walls_and_bumping_stalls() {
    let cfg = EmulatorConfig {
        world: World::room(4000.0, 4000.0),
        ..EmulatorConfig::default()
    };
    // Deterministic: drive the state machine directly.
    let mut sim = P3atSim::new(cfg);
    let mut dec = Decoder::new();
    let mut t = 0.0;
    let send = |sim: &mut P3atSim, c: Command, t: f64| sim.receive(&c.encode().unwrap(), t);
    for c in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
    ] {
        send(&mut sim, c, t);
    }
    dec.push(&sim.advance(t));
    let sip = match ServerPacket::parse(&dec.next_packet().unwrap()).unwrap() {
        ServerPacket::Sip(s) => s,
        p => panic!("{p:?}"),
    };
    // Discs 3 and 4 (±10°, 245 mm forward) see the wall 2000 mm ahead.
    let r3 = f64::from(sip.sonar[3].range);
    assert!((r3 - (2000.0 - 245.0)).abs() < 40.0, "sonar 3 = {r3}");
    // Disc 0 looks left (90°) from y = 136: wall at 2000 - 136.
    assert!((f64::from(sip.sonar[0].range) - 1864.0).abs() < 40.0);
    send(&mut sim, Command::Enable(true), t);
    send(
        &mut sim,
        Command::BumpStall(robot_io::arcos::BumpStall::Off),
        t,
    );
    let mut stalled = None;
    while t < 20.0 {
        t += 0.1;
        send(&mut sim, Command::Vel(500), t);
        dec.push(&sim.advance(t));
        while let Some(p) = dec.next_packet() {
            if let Ok(ServerPacket::Sip(s)) = ServerPacket::parse(&p) {
                if s.left_stalled() && s.front_bumpers() != 0 {
                    stalled = Some(s);
                }
            }
        }
        if stalled.is_some() {
            break;
        }
    }
    let s = stalled.expect("robot hit the wall");
    assert!(s.right_stalled());
    let truth = sim.truth();
    assert!(
        truth.x_mm < 2000.0 - 299.0 && truth.x_mm > 1600.0,
        "{truth:?}"
    );
    assert!(f64::from(s.sonar[3].range) < 400.0);
}

#[test]
fn odometry_wraps_at_15_bits_and_client_unwraps_it() {
    // 20 m straight in an empty world: the p3at's 0.465 mm counter wraps at 15.2 m.
    let mut sim = P3atSim::new(EmulatorConfig {
        world: World::empty(),
        watchdog_ms: 0,
        ..EmulatorConfig::default()
    });
    for c in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
    ] {
        sim.receive(&c.encode().unwrap(), 0.0);
    }
    sim.receive(&Command::SetMaxVelocity(1200).encode().unwrap(), 0.0);
    sim.receive(&Command::Vel(1200).encode().unwrap(), 0.0);
    let params = RobotParams::p3at();
    let (mut state, mut odo, mut dec) = (RobotState::default(), Odometry::new(), Decoder::new());
    let mut wrapped = false;
    let mut last_x = 0u16;
    for i in 0..=180 {
        dec.push(&sim.advance(f64::from(i) * 0.1));
        while let Some(p) = dec.next_packet() {
            if let Ok(ServerPacket::Sip(s)) = ServerPacket::parse(&p) {
                wrapped |= s.x < last_x;
                last_x = s.x;
                state.apply(&s, &params, &mut odo);
            }
        }
    }
    assert!(wrapped, "the raw counter wrapped");
    let truth = sim.truth();
    assert!(truth.x_mm > 16_000.0);
    assert!(
        (state.pose.x_mm - truth.x_mm).abs() < 1.0,
        "{} vs {}",
        state.pose.x_mm,
        truth.x_mm
    );
}

#[test]
fn p3at_sh_reports_whole_millimetres() {
    let emu = P3atEmulator::serve_tcp(
        "127.0.0.1:0",
        EmulatorConfig {
            params: RobotParams::p3at_sh(),
            ..EmulatorConfig::default()
        },
    )
    .unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    assert_eq!(robot.identity().unwrap().subclass, "p3at-sh");
    assert_eq!(robot.params().unwrap().dist_conv_mm, 1.0);
    robot.enable_motors().unwrap();
    robot.set_velocity(300.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || robot
        .pose()
        .unwrap()
        .x_mm
        > 100.0));
    robot.stop().unwrap();
    assert!(wait_until(Duration::from_secs(5), || emu
        .truth()
        .velocity_mm_s
        == 0.0));
    let pose = robot.wait_for_sip(Duration::from_secs(2)).unwrap().pose;
    assert!((pose.x_mm - emu.truth().x_mm).abs() < 1.0);
}

/// The ARIA checklist of ARCOS-peers.md §3.3, on the state machine.
#[test]
fn aria_checklist() {
    let mut sim = P3atSim::new(EmulatorConfig::default());
    let mut dec = Decoder::new();
    let mut replies = |sim: &mut P3atSim, bytes: &[u8], t: f64| {
        dec.push(&sim.receive(bytes, t));
        let mut v = Vec::new();
        while let Some(p) = dec.next_packet() {
            v.push(p);
        }
        v
    };
    // 1. Junk before FA FB (ARIA's WMS2\r on serial) is ignored.
    let mut junk = b"WMS2\r".to_vec();
    junk.extend(hex("FA FB 03 00 00 00"));
    assert_eq!(replies(&mut sim, &junk, 0.0)[0].kind, 0);
    // 2. Echo, and follow the client's number if it skips.
    assert_eq!(replies(&mut sim, &hex("FA FB 03 01 00 01"), 0.0)[0].kind, 1);
    let r = replies(&mut sim, &hex("FA FB 03 02 00 02"), 0.0);
    match ServerPacket::parse(&r[0]).unwrap() {
        ServerPacket::Sync2(s) => {
            assert_eq!((s.class.as_str(), s.subclass.as_str()), ("Pioneer", "p3at"))
        }
        p => panic!("{p:?}"),
    }
    // 3. OPEN with an argument (ARIA) starts SIPs.
    assert!(replies(&mut sim, &hex("FA FB 06 01 3B 01 00 02 3B"), 0.1).is_empty());
    assert!(sim.truth().session_open);
    let sip = sim.advance(0.1);
    assert_eq!(&sip[..4], &[0xFA, 0xFB, sip[2], 0x32]);
    // 4. CONFIG is answered at once (well within 200 ms).
    let r = replies(&mut sim, &hex("FA FB 06 12 3B 01 00 13 3B"), 0.12);
    assert_eq!(r[0].kind, 0x20);
    // 5. Unknown commands are ignored; bad checksums too.
    assert!(replies(&mut sim, &hex("FA FB 06 3E 3B 01 00 3F 3B"), 0.13).is_empty());
    assert!(replies(&mut sim, &hex("FA FB 03 63 00 63"), 0.13).is_empty());
    assert!(replies(&mut sim, &hex("FA FB 06 0B 3B 2C 01 37 3D"), 0.13).is_empty());
    assert_eq!(sim.truth().ignored_commands, 1);
    // 6. SETA sign = accel/decel; VEL2 packed negative; motion needs ENABLE.
    replies(&mut sim, &hex("FA FB 06 0B 3B 2C 01 37 3C"), 0.2); // VEL 300, motors off
    sim.advance(1.0);
    assert_eq!(sim.truth().velocity_mm_s, 0.0, "motors off: no motion");
    replies(&mut sim, &hex("FA FB 06 04 3B 01 00 05 3B"), 1.0);
    replies(&mut sim, &hex("FA FB 06 20 1B F6 04 16 1F"), 1.0); // VEL2 left -5 right +10
    sim.advance(3.0);
    let t = sim.truth();
    assert!(
        (t.velocity_mm_s - 50.0).abs() < 1e-6,
        "(−100 + 200) / 2: {t:?}"
    );
    assert!(t.rotational_velocity_deg_s > 0.0);
    // 7. Watchdog: no command for 2 s stops the robot, a PULSE counts as a command.
    replies(&mut sim, &hex("FA FB 03 00 00 00"), 3.0);
    sim.advance(4.9);
    assert!(sim.truth().velocity_mm_s != 0.0);
    sim.advance(5.1);
    assert_eq!(sim.truth().velocity_mm_s, 0.0);
    assert_eq!(sim.truth().watchdog_trips, 1);
    // 8. CLOSE without argument ends the session, stops SIPs, disables the motors.
    replies(&mut sim, &hex("FA FB 03 02 00 02"), 5.2);
    let t = sim.truth();
    assert!(!t.session_open && !t.motors_enabled);
    assert!(sim.advance(6.0).is_empty(), "no SIPs after CLOSE");
    // And a new handshake works, with CLOSE 1 this time.
    for b in [
        "FA FB 03 00 00 00",
        "FA FB 03 01 00 01",
        "FA FB 03 02 00 02",
        "FA FB 03 01 00 01",
    ] {
        replies(&mut sim, &hex(b), 6.0);
    }
    assert!(sim.truth().session_open);
    replies(&mut sim, &hex("FA FB 06 02 3B 01 00 03 3B"), 6.1);
    assert!(!sim.truth().session_open);
}

#[test]
fn client_resyncs_with_a_robot_left_open() {
    // A previous client died with the session open (pty: nobody saw it go). Our client gets
    // SIPs in answer to SYNC0, closes the stale session and syncs again, as ARIA does.
    let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).unwrap();
    {
        let mut t =
            robot_io::transport::open(&emu.address(), 9600, Duration::from_secs(2)).unwrap();
        for c in [
            Command::Sync0,
            Command::Sync1,
            Command::Sync2,
            Command::Open,
        ] {
            t.write_all(&c.encode().unwrap()).unwrap();
            std::thread::sleep(Duration::from_millis(30));
        }
    }
    assert!(wait_until(Duration::from_secs(3), || emu
        .truth()
        .session_open));
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
}

#[test]
fn invalid_parameters_are_errors() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    assert!(matches!(
        robot.set_velocity(f64::NAN),
        Err(robot_io::Error::InvalidParameter {
            name: "mm_per_s",
            ..
        })
    ));
    assert!(robot.set_acceleration(-5.0).is_err());
    assert!(P3at::connect("tcp://127.0.0.1:1").is_err());
}

#[test]
fn baud_switch_over_a_pty() {
    // The emulator's CONFIG says AUTOBAUD = 2, so the client sends HOSTBAUD 2 and moves its
    // side of the line to 38400 (a pty carries any rate), then needs a packet to keep it.
    let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).unwrap();
    let cfg = P3atConfig {
        switch_baud: Some(38400),
        ..P3atConfig::default()
    };
    let robot = P3at::connect_with(&emu.address(), cfg).unwrap();
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    assert_eq!(emu.truth().ignored_commands, 0, "HOSTBAUD is understood");
}
