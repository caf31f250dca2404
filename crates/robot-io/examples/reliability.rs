//! Reliability figures for TESTING.md / BENCHMARKS.md.
//!
//! ```text
//! cargo run -p robot-io --release --example reliability -- [corruption|watchdog|timeout|all] [--sips N]
//! ```
//! * `corruption`: a SIP stream recorded from the emulator, 1 % of its bytes replaced by random
//!   other bytes, decoded: how many corrupt packets pass the checksum, how many of those the
//!   SIP layout check rejects, how many intact packets are still decoded.
//! * `watchdog`: a client *process* drives the emulated robot and is killed with SIGKILL; how
//!   long until the robot stands still (TCP and pty).
//! * `--record PATH [--sips N]`: write the SIP stream itself (the test fixture
//!   `tests/data/sip-stream.bin` is `--record` with 1000 SIPs).
//! * `timeout`: an emulator *process* is frozen (SIGSTOP: the link stays up, nothing arrives)
//!   and then killed; how long until the client reports the timeout / disconnection, and how
//!   long reconnecting to a restarted emulator takes.
//! * `sessions`: what the robot does when its client goes away, a second client arrives, a
//!   client restarts on a serial line, or the robot freezes mid-drive (in-process emulators).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot_io::arcos::{sip::Sip, Command, Decoder, P3at, P3atConfig, Packet};
use robot_io::sim::{EmulatorConfig, P3atEmulator, P3atSim, World};
use std::collections::HashSet;
use std::process::{Child, Command as Proc};
use std::time::{Duration, Instant};

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// SIPs of a robot driving a slow spiral in an empty world: every SIP differs from the others.
fn recorded_sips(n: usize) -> Vec<Vec<u8>> {
    let mut sim = P3atSim::new(EmulatorConfig {
        world: World::empty(),
        ..EmulatorConfig::default()
    });
    for c in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
    ] {
        sim.receive(&c.encode().expect("command"), 0.0);
    }
    let mut out = Vec::with_capacity(n);
    let mut dec = Decoder::new();
    let mut i = 0u64;
    while out.len() < n {
        let t = i as f64 * 0.1;
        let v = 200 + (i / 50 % 5) as i32 * 50;
        sim.receive(&Command::Vel(v).encode().expect("command"), t);
        sim.receive(&Command::RVel(7).encode().expect("command"), t);
        dec.push(&sim.advance(t));
        while let Some(p) = dec.next_packet() {
            out.push(p.encode().expect("SIP fits"));
        }
        i += 1;
    }
    out
}

fn corruption(n: usize, seed: u64) {
    let sips = recorded_sips(n);
    let originals: HashSet<&[u8]> = sips.iter().map(|s| &s[..]).collect();
    let unique = originals.len();
    let mut stream = Vec::new();
    let mut spans = Vec::new();
    for s in &sips {
        spans.push((stream.len(), s.len()));
        stream.extend_from_slice(s);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut touched = vec![false; stream.len()];
    let mut corrupted_bytes = 0usize;
    for (b, t) in stream.iter_mut().zip(touched.iter_mut()) {
        if rng.random_bool(0.01) {
            *b ^= rng.random_range(1..=255u8);
            *t = true;
            corrupted_bytes += 1;
        }
    }
    let intact: Vec<&[u8]> = spans
        .iter()
        .filter(|(at, len)| !touched[*at..at + len].iter().any(|&t| t))
        .map(|(at, len)| &stream[*at..at + len])
        .collect();
    let started = Instant::now();
    let mut dec = Decoder::new();
    let mut decoded: Vec<Packet> = Vec::new();
    for chunk in stream.chunks(64) {
        dec.push(chunk);
        while let Some(p) = dec.next_packet() {
            decoded.push(p);
        }
    }
    loop {
        while let Some(p) = dec.next_packet() {
            decoded.push(p);
        }
        if !dec.expire_partial() {
            break;
        }
    }
    let elapsed = started.elapsed();
    let params = robot_io::arcos::RobotParams::p3at();
    let mut corrupt_passed_checksum = 0;
    let mut corrupt_rejected_by_layout = 0;
    let mut corrupt_accepted = Vec::new();
    let mut seen: HashSet<Vec<u8>> = HashSet::new();
    for p in &decoded {
        let bytes = p.encode().expect("decoded packets re-encode");
        if originals.contains(&bytes[..]) {
            seen.insert(bytes);
        } else {
            corrupt_passed_checksum += 1;
            if !Sip::parse(p).is_ok_and(|s| s.plausible_for(&params)) {
                corrupt_rejected_by_layout += 1;
            } else {
                corrupt_accepted.push(bytes);
            }
        }
    }
    let intact_decoded = intact.iter().filter(|s| seen.contains(**s)).count();
    let s = dec.stats();
    println!("corruption: seed {seed}, {n} SIPs ({unique} distinct), {} bytes, {corrupted_bytes} corrupted ({:.3} %)",
        stream.len(), 100.0 * corrupted_bytes as f64 / stream.len() as f64);
    println!(
        "  intact packets: {} ({:.1} % of all), decoded {} = {:.3} %",
        intact.len(),
        100.0 * intact.len() as f64 / n as f64,
        intact_decoded,
        100.0 * intact_decoded as f64 / intact.len().max(1) as f64
    );
    println!("  corrupt packets that passed the checksum: {corrupt_passed_checksum}; rejected by the SIP layout + plausibility checks: {corrupt_rejected_by_layout}; accepted: {}",
        corrupt_accepted.len());
    println!(
        "  decoder stats: {s:?}; decode time {:.1} ms ({:.0} MB/s)",
        elapsed.as_secs_f64() * 1e3,
        stream.len() as f64 / elapsed.as_secs_f64() / 1e6
    );
    for b in corrupt_accepted.iter().take(3) {
        println!("  accepted corrupt packet: {b:02X?}");
    }
}

fn me() -> std::path::PathBuf {
    std::env::current_exe().expect("own path")
}

fn child_client(addr: &str) {
    let cfg = P3atConfig {
        command_watchdog: None,
        ..P3atConfig::default()
    };
    let robot = P3at::connect_with(addr, cfg).expect("child connects");
    robot.enable_motors().expect("enable");
    loop {
        robot.set_velocity(300.0).expect("command");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn child_emulator(port: &str) {
    let _emu = P3atEmulator::serve_tcp(&format!("127.0.0.1:{port}"), EmulatorConfig::default())
        .expect("child emulator binds");
    println!("ready");
    loop {
        std::thread::sleep(Duration::from_secs(1));
    }
}

fn wait(timeout: Duration, mut f: impl FnMut() -> bool) -> Option<Duration> {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return Some(t0.elapsed());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    None
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn watchdog(runs: usize) {
    for pty in [false, true] {
        let mut stops = Vec::new();
        for _ in 0..runs {
            let emu = if pty {
                P3atEmulator::serve_pty(EmulatorConfig::default()).expect("pty")
            } else {
                P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).expect("tcp")
            };
            let mut child: Child = Proc::new(me())
                .args(["--child-client", &emu.address()])
                .spawn()
                .expect("spawn");
            wait(Duration::from_secs(20), || {
                emu.truth().velocity_mm_s > 250.0
            })
            .expect("child drives");
            std::thread::sleep(Duration::from_millis(500));
            child.kill().expect("SIGKILL the client");
            let killed = Instant::now();
            let _ = child.wait();
            wait(Duration::from_secs(10), || emu.truth().velocity_mm_s == 0.0)
                .expect("robot stops");
            let t = killed.elapsed().as_secs_f64();
            let truth = emu.truth();
            // TCP: the closed socket halts the robot at once; a pty cannot tell, so the
            // watchdog does.
            assert_eq!(truth.watchdog_trips, u64::from(pty));
            stops.push(t);
        }
        println!("watchdog ({}): client killed → robot still after median {:.3} s, max {:.3} s over {runs} runs ({})",
            if pty { "pty" } else { "tcp" }, median(stops.clone()), stops.iter().cloned().fold(0.0, f64::max),
            if pty { "by the watchdog, 2.000 s; last command ≤ 0.1 s before the kill" } else { "by the closed socket" });
    }
}

fn spawn_emulator(port: u16) -> Child {
    let mut c = Proc::new(me())
        .args(["--child-emulator", &port.to_string()])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("spawn emulator");
    let mut line = String::new();
    use std::io::BufRead;
    let out = c.stdout.take().expect("piped");
    std::io::BufReader::new(out)
        .read_line(&mut line)
        .expect("ready line");
    c
}

fn timeout(runs: usize) {
    let silence = Duration::from_millis(1000);
    let (mut frozen, mut killed, mut reconnect) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .expect("free port")
            .local_addr()
            .expect("addr")
            .port();
        let mut emu = spawn_emulator(port);
        let addr = format!("tcp://127.0.0.1:{port}");
        let cfg = P3atConfig {
            silence_timeout: silence,
            ..P3atConfig::default()
        };
        let mut robot = P3at::connect_with(&addr, cfg).expect("connect");
        robot.wait_for_sip(Duration::from_secs(2)).expect("sip");
        Proc::new("kill")
            .args(["-STOP", &emu.id().to_string()])
            .status()
            .expect("kill -STOP");
        let t0 = Instant::now();
        wait(
            Duration::from_secs(10),
            || matches!(robot.state(), Err(e) if e.is_timeout()),
        )
        .expect("timeout reported");
        frozen.push(t0.elapsed().as_secs_f64());
        emu.kill().expect("SIGKILL");
        let t1 = Instant::now();
        let _ = emu.wait();
        wait(Duration::from_secs(10), || {
            matches!(robot.state(), Err(robot_io::Error::Disconnected(_)))
        })
        .expect("disconnect seen");
        killed.push(t1.elapsed().as_secs_f64());
        let mut emu2 = spawn_emulator(port);
        let t2 = Instant::now();
        robot.reconnect().expect("reconnects");
        robot
            .wait_for_sip(Duration::from_secs(2))
            .expect("sip after reconnect");
        reconnect.push(t2.elapsed().as_secs_f64());
        drop(robot);
        let _ = emu2.kill();
        let _ = emu2.wait();
    }
    println!("timeout: emulator frozen (SIGSTOP) → client Timeout after median {:.3} s, max {:.3} s (silence_timeout {:.3} s)",
        median(frozen.clone()), frozen.iter().cloned().fold(0.0, f64::max), silence.as_secs_f64());
    println!("timeout: emulator killed (SIGKILL) → client Disconnected after median {:.3} s, max {:.3} s",
        median(killed.clone()), killed.iter().cloned().fold(0.0, f64::max));
    println!("timeout: restarted emulator → reconnect + first SIP in median {:.3} s, max {:.3} s over {runs} runs",
        median(reconnect.clone()), reconnect.iter().cloned().fold(0.0, f64::max));
}

fn main() {
    if let Some(addr) = arg("--child-client") {
        return child_client(&addr);
    }
    if let Some(port) = arg("--child-emulator") {
        return child_emulator(&port);
    }
    if let Some(path) = arg("--record") {
        let n: usize = arg("--sips").and_then(|s| s.parse().ok()).unwrap_or(1000);
        let bytes: Vec<u8> = recorded_sips(n).concat();
        std::fs::write(&path, &bytes).expect("writable --record path");
        println!("recorded {n} SIPs ({} bytes) to {path}", bytes.len());
        return;
    }
    let what = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    let sips: usize = arg("--sips")
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let runs: usize = arg("--runs").and_then(|s| s.parse().ok()).unwrap_or(5);
    let seed: u64 = arg("--seed").and_then(|s| s.parse().ok()).unwrap_or(1);
    if what == "corruption" || what == "all" {
        corruption(sips, seed);
    }
    if what == "watchdog" || what == "all" {
        watchdog(runs);
    }
    if what == "timeout" || what == "all" {
        timeout(runs);
    }
    if what == "sessions" || what == "all" {
        sessions(runs);
    }
}

fn poll_until(limit: Duration, mut f: impl FnMut() -> bool) -> Option<Duration> {
    let started = Instant::now();
    while started.elapsed() < limit {
        if f() {
            return Some(started.elapsed());
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    None
}

/// Syncs, opens, enables and drives at 300 mm/s by hand; dropping the link is a crash.
fn crashing_client(address: &str) -> Box<dyn robot_io::transport::Transport> {
    let mut t = robot_io::transport::open(address, 9600, Duration::from_secs(2)).expect("opens");
    for cmd in [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
        Command::Vel(300),
    ] {
        t.write_all(&cmd.encode().expect("command"))
            .expect("writes");
        std::thread::sleep(Duration::from_millis(30));
    }
    t
}

fn report(what: &str, mut times: Vec<Duration>) {
    times.sort();
    let median = times[times.len() / 2];
    let max = times[times.len() - 1];
    println!(
        "  {what}: median {:.3} s, max {:.3} s ({} runs)",
        median.as_secs_f64(),
        max.as_secs_f64(),
        times.len()
    );
}

fn sessions(runs: usize) {
    println!("sessions: what the robot does when …");
    let still = |emu: &P3atEmulator| {
        let t = emu.truth();
        t.velocity_mm_s == 0.0 && !t.motors_enabled
    };
    let moving = |emu: &P3atEmulator| emu.truth().velocity_mm_s > 250.0;
    // 1. Its TCP client goes away mid-motion without CLOSE.
    let mut times = Vec::new();
    for _ in 0..runs {
        let emu =
            P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).expect("serves");
        let link = crashing_client(&emu.address());
        poll_until(Duration::from_secs(5), || moving(&emu)).expect("drives");
        let started = Instant::now();
        drop(link);
        poll_until(Duration::from_secs(5), || still(&emu)).expect("stops");
        times.push(started.elapsed());
    }
    report(
        "TCP client's socket closes mid-motion → robot halted, motors off",
        times,
    );
    // 2. Its serial client dies; nothing tells the robot; a restarted client connects.
    let (mut alone, mut restart) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).expect("serves");
        let link = crashing_client(&emu.address());
        // The watchdog counts from the last command (sent 30 ms before this).
        let last_command = Instant::now() - Duration::from_millis(30);
        poll_until(Duration::from_secs(5), || moving(&emu)).expect("drives");
        drop(link);
        let _ = poll_until(Duration::from_secs(5), || emu.truth().velocity_mm_s == 0.0);
        alone.push(last_command.elapsed());
        // A fresh robot for the restart (the hand-made handshake above assumes one).
        let emu = P3atEmulator::serve_pty(EmulatorConfig::default()).expect("serves");
        let link = crashing_client(&emu.address());
        poll_until(Duration::from_secs(5), || moving(&emu)).expect("drives again");
        drop(link);
        let started = Instant::now();
        let robot = P3at::connect(&emu.address()).expect("reconnects");
        poll_until(Duration::from_secs(5), || still(&emu)).expect("stopped by the handshake");
        restart.push(started.elapsed());
        drop(robot);
    }
    report(
        "pty client dies, nobody reconnects → watchdog stops it (from its last command)",
        alone,
    );
    report(
        "pty client dies, a restarted client connects → robot halted",
        restart,
    );
    // 3. A second client arrives while the first drives.
    let (mut refused, mut gaps) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        let emu =
            P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).expect("serves");
        let first = P3at::connect(&emu.address()).expect("connects");
        first.enable_motors().expect("enables");
        first.set_velocity(200.0).expect("drives");
        let addr = emu.address();
        let second = std::thread::spawn(move || {
            let started = Instant::now();
            let r = P3at::connect(&addr);
            (r.is_err(), started.elapsed())
        });
        let mut worst = Duration::ZERO;
        let mut last = Instant::now();
        while !second.is_finished() {
            first.set_velocity(200.0).expect("first keeps driving");
            first
                .wait_for_sip(Duration::from_secs(1))
                .expect("first keeps its SIPs");
            worst = worst.max(last.elapsed());
            last = Instant::now();
        }
        let (was_refused, took) = second.join().expect("joins");
        assert!(was_refused, "the second client must not get the robot");
        refused.push(took);
        gaps.push(worst);
    }
    report(
        "second TCP client while the first drives → its connect times out",
        refused,
    );
    report(
        "  … the first client's longest gap between SIPs meanwhile",
        gaps,
    );
    // 4. A silent stale TCP client holds the robot.
    let mut takeover = Vec::new();
    for _ in 0..runs {
        let emu =
            P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).expect("serves");
        let _stale = std::net::TcpStream::connect(emu.address().trim_start_matches("tcp://"))
            .expect("connects");
        std::thread::sleep(Duration::from_millis(50));
        let started = Instant::now();
        let robot = P3at::connect(&emu.address()).expect("takes over");
        takeover.push(started.elapsed());
        drop(robot);
    }
    report(
        "a silent client holds the socket → next client connected after",
        takeover,
    );
    // 5. The robot freezes mid-drive.
    let mut noticed = Vec::new();
    for _ in 0..runs {
        let emu =
            P3atEmulator::serve_tcp("127.0.0.1:0", EmulatorConfig::default()).expect("serves");
        let robot = P3at::connect(&emu.address()).expect("connects");
        robot.enable_motors().expect("enables");
        robot.set_velocity(200.0).expect("drives");
        robot.wait_for_sip(Duration::from_secs(1)).expect("SIP");
        emu.set_silent(true);
        let started = Instant::now();
        while robot.set_velocity(200.0).is_ok() {
            std::thread::sleep(Duration::from_millis(100));
        }
        noticed.push(started.elapsed());
    }
    report(
        "robot freezes mid-drive (100 ms command loop) → command fails",
        noticed,
    );
}
