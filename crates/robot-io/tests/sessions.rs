//! ARCOS sessions that can never leave a robot driving (issue 14): a robot whose client goes
//! away stops, whoever connects next; a live client keeps its robot against a newcomer; a
//! restarting client can always close an old session; the pose has one documented convention;
//! a frozen robot ends a drive loop; error text never repeats itself.

use robot_io::arcos::{Command, P3at, P3atConfig};
use robot_io::sim::{EmulatorConfig, P3atEmulator, P3atSim};
use robot_io::transport::{self, Transport};
use robot_io::Error;
use std::time::{Duration, Instant};

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    f()
}

/// Syncs, opens, enables the motors and commands VEL 300 by hand, the way a client that is
/// about to crash would; returns the raw link (dropping it closes without CLOSE).
fn crashing_client(address: &str) -> Box<dyn Transport> {
    let mut t = transport::open(address, 9600, Duration::from_secs(2)).unwrap();
    for cmd in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
        Command::Vel(300),
    ] {
        t.write_all(&cmd.encode().unwrap()).unwrap();
        std::thread::sleep(Duration::from_millis(30));
    }
    t
}

fn open_session(sim: &mut P3atSim) {
    for c in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
    ] {
        sim.receive(&c.encode().unwrap(), 0.0);
    }
}

#[test]
fn state_machine_halts_on_disconnect_and_every_open_starts_halted() {
    let mut sim = P3atSim::new(EmulatorConfig::default());
    open_session(&mut sim);
    sim.receive(&Command::Enable(true).encode().unwrap(), 0.0);
    sim.receive(&Command::Vel(300).encode().unwrap(), 0.0);
    sim.advance(1.5);
    let t = sim.truth();
    assert!(t.velocity_mm_s > 250.0 && t.motors_enabled, "{t:?}");
    // SIPs are type 0x32 even while moving (ARIA's reconnect recognises only 0x32).
    let sip = sim.sip().to_packet().encode().unwrap();
    assert_eq!(sip[3], 0x32);
    sim.disconnect();
    let t = sim.truth();
    assert_eq!((t.velocity_mm_s, t.motors_enabled), (0.0, false), "{t:?}");
    assert!(t.x_mm > 100.0);
    // Odometry is zeroed with the session (MobileSim): the next SIP says (0, 0).
    let next = sim.sip();
    assert_eq!((next.x, next.y, next.theta), (0, 0, 0));
    // A session that was never disconnected (a serial line) is halted by the next OPEN.
    let mut sim = P3atSim::new(EmulatorConfig::default());
    open_session(&mut sim);
    sim.receive(&Command::Enable(true).encode().unwrap(), 0.0);
    sim.receive(&Command::Vel(300).encode().unwrap(), 0.0);
    sim.advance(1.0);
    sim.receive(&Command::Close.encode().unwrap(), 1.0);
    open_session(&mut sim);
    sim.advance(1.1);
    let t = sim.truth();
    assert_eq!((t.velocity_mm_s, t.motors_enabled), (0.0, false), "{t:?}");
}

#[test]
fn a_new_tcp_client_never_inherits_a_dead_clients_motion() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let link = crashing_client(&emu.address());
    assert!(wait_until(Duration::from_secs(3), || emu
        .truth()
        .velocity_mm_s
        > 200.0));
    let died = Instant::now();
    drop(link);
    assert!(
        wait_until(Duration::from_secs(2), || {
            let t = emu.truth();
            t.velocity_mm_s == 0.0 && !t.motors_enabled
        }),
        "the robot stops when its client goes away: {:?}",
        emu.truth()
    );
    let stopped_after = died.elapsed();
    // Whoever connects next finds it halted, with the motors off, at (0, 0, 0).
    let b = P3at::connect(&emu.address()).unwrap();
    let s = b.wait_for_sip(Duration::from_secs(2)).unwrap();
    assert_eq!(s.velocity_mm_s, 0.0);
    assert!(!s.motors_enabled);
    for _ in 0..5 {
        let s = b.wait_for_sip(Duration::from_secs(2)).unwrap();
        assert_eq!(
            s.velocity_mm_s, 0.0,
            "no SIP shows the dead client's motion"
        );
    }
    assert!(stopped_after < Duration::from_secs(2), "{stopped_after:?}");
}

#[test]
fn a_second_tcp_client_waits_and_the_first_keeps_its_robot() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let first = P3at::connect(&emu.address()).unwrap();
    first.enable_motors().unwrap();
    first.set_velocity(200.0).unwrap();
    let second = P3at::connect_with(
        &emu.address(),
        P3atConfig {
            connect_timeout: Duration::from_millis(1500),
            ..P3atConfig::default()
        },
    );
    let err = second.expect_err("the robot is busy with the first client");
    assert!(err.is_timeout(), "{err}");
    assert!(err.to_string().contains("another client"), "{err}");
    // The first client was never disturbed.
    first.set_velocity(200.0).unwrap();
    let s = first.wait_for_sip(Duration::from_secs(1)).unwrap();
    assert!(s.velocity_mm_s > 100.0, "{s:?}");
    assert!(emu.truth().session_open);
    // Once it leaves, the next client gets the robot.
    drop(first);
    let third = P3at::connect(&emu.address()).unwrap();
    assert_eq!(
        third
            .wait_for_sip(Duration::from_secs(2))
            .unwrap()
            .velocity_mm_s,
        0.0
    );
}

#[test]
fn a_silent_stale_tcp_client_is_replaced() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    // Connects and never says a word (a half-open socket, a stuck program).
    let _stale = std::net::TcpStream::connect(emu.address().trim_start_matches("tcp://")).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    // Stale after the 2 s watchdog time; the newcomer's 5 s handshake outlasts that.
    let robot = P3at::connect(&emu.address()).expect("takes over from the stale client");
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
}

#[test]
fn a_restarting_client_on_a_serial_line_closes_the_old_session() {
    let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).unwrap();
    let link = crashing_client(&emu.address());
    assert!(wait_until(Duration::from_secs(3), || emu
        .truth()
        .velocity_mm_s
        > 200.0));
    // The client dies without CLOSE; on a serial line nothing tells the robot.
    drop(link);
    let restarted = Instant::now();
    let robot = P3at::connect(&emu.address()).expect("reconnects to a robot still open");
    let t = emu.truth();
    assert_eq!(
        (t.velocity_mm_s, t.motors_enabled),
        (0.0, false),
        "the handshake's CLOSE halted the old session: {t:?}"
    );
    assert!(restarted.elapsed() < Duration::from_secs(4));
    robot.wait_for_sip(Duration::from_secs(2)).unwrap();
}

#[test]
fn pose_is_session_relative_and_raw_pose_is_the_robots() {
    // Over a pty the robot keeps its odometry between sessions (no disconnect is seen).
    let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.enable_motors().unwrap();
    robot.set_heading(60.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || (emu
        .truth()
        .theta_deg
        - 60.0)
        .abs()
        < 1.0
        && emu.truth().rotational_velocity_deg_s == 0.0));
    drop(robot);
    let robot = P3at::connect(&emu.address()).unwrap();
    let s = robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    assert_eq!(
        (s.pose.x_mm, s.pose.y_mm, s.pose.theta_deg),
        (0.0, 0.0, 0.0),
        "session pose starts at zero"
    );
    assert!(
        (s.raw_pose.theta_deg - 60.0).abs() < 1.0,
        "{:?}",
        s.raw_pose
    );
    // HEAD is in the session frame: 90° more than where the session began.
    robot.enable_motors().unwrap();
    robot.set_heading(90.0).unwrap();
    assert!(wait_until(Duration::from_secs(5), || (emu
        .truth()
        .theta_deg
        - 150.0)
        .abs()
        < 1.0
        && emu.truth().rotational_velocity_deg_s == 0.0));
    robot.set_velocity(300.0).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    robot.stop().unwrap();
    assert!(wait_until(Duration::from_secs(3), || emu
        .truth()
        .velocity_mm_s
        == 0.0));
    let s = robot.wait_for_sip(Duration::from_secs(2)).unwrap();
    // Driving at session heading 90° moves along the session's +y.
    assert!(
        s.pose.y_mm > 100.0 && s.pose.x_mm.abs() < 0.1 * s.pose.y_mm,
        "{:?}",
        s.pose
    );
    assert!((s.pose.theta_deg - 90.0).abs() < 1.0);
}

#[test]
fn a_frozen_robot_ends_a_drive_loop_within_the_silence_timeout() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.enable_motors().unwrap();
    robot.set_velocity(200.0).unwrap();
    robot.wait_for_sip(Duration::from_secs(1)).unwrap();
    emu.set_silent(true);
    let frozen = Instant::now();
    let err = loop {
        if let Err(e) = robot.set_velocity(200.0) {
            break e;
        }
        assert!(frozen.elapsed() < Duration::from_secs(5), "never noticed");
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(err.is_timeout(), "{err}");
    // Silence timeout 1 s; the loop notices within one more command period.
    assert!(
        frozen.elapsed() < Duration::from_secs(3),
        "{:?}",
        frozen.elapsed()
    );
}

#[test]
fn velocities_beyond_the_robot_are_errors_that_name_the_limit() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    assert_eq!(robot.velocity_limits().unwrap(), (1200.0, 300.0));
    for v in [99999.0, 1e9, -1201.0, f64::NAN] {
        let e = robot.set_velocity(v).expect_err("refused");
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
        assert!(e.to_string().contains("±1200 mm/s"), "{e}");
    }
    robot.set_velocity(-1200.0).unwrap();
    let e = robot.set_rotational_velocity(301.0).unwrap_err();
    assert!(e.to_string().contains("±300"), "{e}");
    let e = robot.set_wheel_velocities(3000.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("±2540"), "{e}");
    let e = robot.set_max_velocity(5000.0).unwrap_err();
    assert!(e.to_string().contains("1200"), "{e}");
    let e = robot.move_by(40000.0).unwrap_err();
    assert!(e.to_string().contains("32767"), "{e}");
    robot.stop().unwrap();
}

#[test]
fn error_text_never_repeats_its_source() {
    let e = P3at::connect("tcp://127.0.0.1:1").unwrap_err();
    let text = e.full_message();
    assert_eq!(text.matches("Connection refused").count(), 1, "{text}");
    assert!(
        !e.to_string().contains("os error"),
        "Display leaves the source to the chain"
    );
    // A link that dies says "disconnected" once.
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    emu.shutdown();
    let e = loop {
        match robot.wait_for_sip(Duration::from_secs(2)) {
            Err(e) => break e,
            Ok(_) => continue,
        }
    };
    let text = e.full_message();
    assert_eq!(text.matches("disconnected").count(), 1, "{text}");
}

#[test]
fn the_emulator_clock_scales_and_steps() {
    let emu = P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).unwrap();
    emu.set_time_scale(10.0).unwrap();
    let robot = P3at::connect(&emu.address()).unwrap();
    robot.wait_for_sip(Duration::from_secs(1)).unwrap();
    let (c0, r0) = (emu.clock_s(), Instant::now());
    std::thread::sleep(Duration::from_millis(300));
    let ratio = (emu.clock_s() - c0) / r0.elapsed().as_secs_f64();
    assert!((9.0..=11.0).contains(&ratio), "{ratio}");
    // Paused: nothing moves until stepped; a step moves the robot by its emulated time.
    drop(robot);
    let emu = P3atEmulator::serve_tcp(
        "127.0.0.1:0",
        EmulatorConfig {
            watchdog_ms: 0,
            ..EmulatorConfig::default()
        },
    )
    .unwrap();
    let robot = P3at::connect_with(
        &emu.address(),
        P3atConfig {
            silence_timeout: Duration::from_secs(30),
            command_watchdog: None,
            ..P3atConfig::default()
        },
    )
    .unwrap();
    robot.enable_motors().unwrap();
    robot.set_velocity(300.0).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    emu.set_time_scale(0.0).unwrap();
    // The device catches up to the paused clock within a tick.
    std::thread::sleep(Duration::from_millis(50));
    let x0 = emu.truth().x_mm;
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(emu.truth().x_mm, x0, "paused");
    emu.step_clock(2.0).unwrap();
    assert!(wait_until(Duration::from_secs(1), || emu.truth().x_mm > x0 + 400.0));
    assert!(emu.set_time_scale(-1.0).is_err() && emu.step_clock(f64::NAN).is_err());
}
