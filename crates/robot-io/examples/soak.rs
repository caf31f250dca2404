//! Fuzz soak: ≥ 10^7 random and mutated inputs through every decoder and both emulators.
//!
//! ```text
//! cargo run -p robot-io --release --example soak -- [--inputs 10000000] [--seed 1]
//! ```
//! Any input that panics is written to `crates/robot-io/tests/regressions/soak-<n>.bin`
//! (replayed by the `regressions` test) and the run exits non-zero.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot_io::arcos::{Command, ConfigPacket};
use robot_io::fuzz_harness::exercise;
use robot_io::sim::{EmulatorConfig, P3atSim};
use robot_io::visca::command::{Command as V, Inquiry};
use std::time::Instant;

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Valid packets and frames to mutate.
fn corpus() -> Vec<Vec<u8>> {
    let mut c = Vec::new();
    let cmds = [
        Command::Sync0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Close,
        Command::Enable(true),
        Command::Vel(300),
        Command::Vel(-300),
        Command::RVel(20),
        Command::Vel2 {
            left: -5,
            right: 10,
        },
        Command::Head(90),
        Command::Move(1000),
        Command::Config,
        Command::Stop,
        Command::EStop,
        Command::SetAccel(-300),
    ];
    for cmd in cmds {
        c.push(cmd.encode().expect("valid command"));
    }
    let mut sim = P3atSim::new(EmulatorConfig::default());
    for k in [0u8, 1, 2, 1] {
        c.push(sim.receive(&[0xFA, 0xFB, 3, k, 0, k], 0.0));
    }
    c.push(sim.advance(0.1));
    c.push(
        ConfigPacket::mobilesim_like("MobileSim", "p3at")
            .to_packet()
            .encode()
            .expect("fits"),
    );
    for v in [
        V::AddressSet,
        V::IfClear { broadcast: true },
        V::Home,
        V::AbsolutePosition {
            pan_speed: 0x18,
            tilt_speed: 0x14,
            pan: -396,
            tilt: 120,
        },
        V::Inquiry(Inquiry::PanTiltPosition),
        V::ZoomDirect(0x200),
        V::Cancel { socket: 1 },
    ] {
        c.push(v.to_frame(1).encode().expect("valid frame"));
    }
    for r in [
        "9041FF",
        "9051FF",
        "90500F0C090000010202FF",
        "906002FF",
        "883002FF",
    ] {
        c.push(
            (0..r.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&r[i..i + 2], 16).unwrap_or(0))
                .collect(),
        );
    }
    c
}

fn mutated(rng: &mut ChaCha8Rng, corpus: &[Vec<u8>]) -> Vec<u8> {
    let mut v = Vec::new();
    for _ in 0..rng.random_range(1..5) {
        v.extend_from_slice(&corpus[rng.random_range(0..corpus.len())]);
    }
    for _ in 0..rng.random_range(1..4) {
        if v.is_empty() {
            break;
        }
        let at = rng.random_range(0..v.len());
        match rng.random_range(0..4) {
            0 => v[at] ^= rng.random_range(1..=255u8),
            1 => v.insert(at, rng.random()),
            2 => {
                v.remove(at);
            }
            _ => v.truncate(at),
        }
    }
    v
}

fn main() {
    let inputs = arg("--inputs", 10_000_000);
    let seed = arg("--seed", 1);
    let corpus = corpus();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let started = Instant::now();
    let (mut random, mut mutations, mut panics, mut bytes) = (0u64, 0u64, 0u64, 0u64);
    let mut total = robot_io::fuzz_harness::Outcome::default();
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..inputs {
        let input = if i % 2 == 0 {
            random += 1;
            let len = rng.random_range(0..96);
            (0..len).map(|_| rng.random()).collect::<Vec<u8>>()
        } else {
            mutations += 1;
            mutated(&mut rng, &corpus)
        };
        bytes += input.len() as u64;
        match std::panic::catch_unwind(|| exercise(&input)) {
            Ok(o) => {
                total.arcos_packets += o.arcos_packets;
                total.arcos_bad_frames += o.arcos_bad_frames;
                total.visca_frames += o.visca_frames;
                total.visca_bad_frames += o.visca_bad_frames;
            }
            Err(_) => {
                panics += 1;
                let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/regressions");
                let path = format!("{dir}/soak-seed{seed}-{i}.bin");
                let _ = std::fs::write(&path, &input);
                eprintln!("panic on input {i}, saved to {path}");
            }
        }
        if (i + 1) % 1_000_000 == 0 {
            eprintln!("{} inputs, {:.0} s", i + 1, started.elapsed().as_secs_f64());
        }
    }
    println!(
        "soak: {inputs} inputs ({random} random, {mutations} mutated; {bytes} bytes) seed {seed} \
         in {:.1} s: {panics} panics; ARCOS {} packets / {} bad frames, VISCA {} frames / {} bad",
        started.elapsed().as_secs_f64(),
        total.arcos_packets,
        total.arcos_bad_frames,
        total.visca_frames,
        total.visca_bad_frames
    );
    if panics > 0 {
        std::process::exit(1);
    }
}
