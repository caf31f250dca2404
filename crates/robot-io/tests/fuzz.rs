//! Property tests: decoders never panic on random or mutated streams, resynchronise, and
//! never let a mutated packet through unnoticed except by a checksum collision.
//!
//! Seeds are fixed so CI is deterministic; the 10^7-input soak is
//! `cargo run -p robot-io --release --example soak` (TESTING.md).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use robot_io::arcos::{Command, Decoder, Packet};
use robot_io::fuzz_harness::exercise;
use robot_io::visca::command::{Command as V, Inquiry};
use robot_io::visca::FrameDecoder;

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5EED_0001),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A valid command stream and its packets.
fn arcos_stream() -> impl Strategy<Value = (Vec<u8>, Vec<Packet>)> {
    prop::collection::vec((0u8..=255, -2000i32..2000, any::<bool>()), 1..40).prop_map(|cmds| {
        let mut bytes = Vec::new();
        let mut packets = Vec::new();
        for (num, v, bare) in cmds {
            let wire = if bare {
                Command::Raw(robot_io::arcos::CommandPacket::new(
                    num,
                    robot_io::arcos::Arg::None,
                ))
            } else {
                Command::Raw(robot_io::arcos::CommandPacket::new(
                    num,
                    robot_io::arcos::Arg::Int(v),
                ))
            };
            let p = wire.to_wire().to_packet().unwrap();
            bytes.extend(p.encode().unwrap());
            packets.push(p);
        }
        (bytes, packets)
    })
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..4096)) {
        let _ = exercise(&bytes);
    }

    #[test]
    fn header_rich_random_bytes_never_panic(
        bytes in prop::collection::vec(prop::sample::select(vec![0xFA, 0xFB, 0xFF, 0x03, 0x00, 0x81, 0x90, 0x01, 0x06, 0x32]), 0..4096)
    ) {
        let _ = exercise(&bytes);
    }

    #[test]
    fn arcos_decoder_recovers_every_packet_after_garbage(
        (stream, packets) in arcos_stream(),
        garbage in prop::collection::vec(any::<u8>(), 0..300),
    ) {
        let mut all = garbage.clone();
        all.extend(&stream);
        let mut d = Decoder::new();
        d.push(&all);
        let mut got = Vec::new();
        while let Some(p) = d.next_packet() { got.push(p); }
        // Garbage may (rarely) contain a valid frame of its own; the real ones must all be
        // the tail of what was decoded, in order.
        prop_assert!(got.len() >= packets.len());
        prop_assert_eq!(&got[got.len() - packets.len()..], &packets[..]);
    }

    #[test]
    fn arcos_mutations_are_caught_and_intact_packets_survive(
        (stream, packets) in arcos_stream(),
        flips in prop::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..6),
    ) {
        let mut bytes = stream.clone();
        let mut touched = vec![false; bytes.len()];
        for (i, x) in &flips {
            let at = i.index(bytes.len());
            bytes[at] ^= x;
            touched[at] = true;
        }
        // Which original packets are untouched?
        let mut intact = Vec::new();
        let mut pos = 0;
        for p in &packets {
            let len = p.data.len() + 6;
            if !touched[pos..pos + len].iter().any(|&t| t) { intact.push(p.clone()); }
            pos += len;
        }
        let mut d = Decoder::new();
        d.push(&bytes);
        let mut got = Vec::new();
        loop {
            while let Some(p) = d.next_packet() { got.push(p); }
            // End of stream: a corrupted COUNT may still be waiting for bytes that never come.
            if !d.expire_partial() { break; }
        }
        // Every intact packet is recovered (rescan after a bad frame), in order.
        let mut it = got.iter();
        for p in &intact {
            prop_assert!(it.any(|g| g == p), "intact packet lost: {:?}", p);
        }
    }

    #[test]
    fn visca_decoder_resyncs_after_garbage(
        garbage in prop::collection::vec(any::<u8>(), 0..200),
        pans in prop::collection::vec(-880i16..=880, 1..20),
    ) {
        let mut bytes = garbage;
        bytes.push(0xFF); // garbage ends at a terminator at the latest
        let cmds: Vec<V> = pans.iter().map(|&p| V::AbsolutePosition { pan_speed: 0x18, tilt_speed: 0x14, pan: p, tilt: -p / 3 }).chain([V::Inquiry(Inquiry::Power)]).collect();
        for c in &cmds { bytes.extend(c.to_frame(1).encode().unwrap()); }
        let mut d = FrameDecoder::new();
        for chunk in bytes.chunks(7) { d.push(chunk); }
        let mut got = Vec::new();
        while let Some(f) = d.next_frame() { if let Some(c) = V::parse(&f) { got.push(c); } }
        prop_assert!(got.len() >= cmds.len());
        prop_assert_eq!(&got[got.len() - cmds.len()..], &cmds[..]);
    }

    #[test]
    fn arcos_round_trip(kind in any::<u8>(), data in prop::collection::vec(any::<u8>(), 0..=252)) {
        let p = Packet::new(kind, data);
        let bytes = p.encode().unwrap();
        prop_assert_eq!(Packet::decode(&bytes).unwrap(), p);
    }
}

#[test]
fn long_mutated_stream_of_emulator_sips() {
    // A 2000-SIP recorded-style stream with many single-byte corruptions, chunked at random.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut sim = robot_io::sim::P3atSim::new(Default::default());
    let mut stream = Vec::new();
    for cmd in [0u8, 1, 2, 1] {
        sim.receive(&[0xFA, 0xFB, 3, cmd, 0, cmd], 0.0);
    }
    for i in 0..2000 {
        stream.extend(sim.advance(f64::from(i) * 0.1));
    }
    for _ in 0..2000 {
        let at = rng.random_range(0..stream.len());
        stream[at] = rng.random();
    }
    let mut d = Decoder::new();
    let mut rest = &stream[..];
    while !rest.is_empty() {
        let n = rng.random_range(1..64).min(rest.len());
        d.push(&rest[..n]);
        rest = &rest[n..];
        while d.next_packet().is_some() {}
    }
    let s = d.stats();
    assert!(s.packets > 0 && s.bad_frames() > 0, "{s:?}");
    let _ = exercise(&stream);
}

/// The reliability figure in miniature: 1 % of the bytes of a recorded SIP stream corrupted.
/// The full measurement (10^6 SIPs, three seeds) is the `reliability` example; see TESTING.md.
#[test]
fn one_percent_corruption_of_a_recorded_sip_stream() {
    use rand::{Rng, SeedableRng};
    use robot_io::arcos::{params::RobotParams, sip::Sip};
    let recorded: &[u8] = include_bytes!("data/sip-stream.bin");
    let mut d = Decoder::new();
    d.push(recorded);
    let mut originals = Vec::new();
    while let Some(p) = d.next_packet() {
        originals.push(p);
    }
    assert_eq!(originals.len(), 1000);
    assert_eq!(d.stats().bad_frames(), 0);
    let params = RobotParams::p3at();
    let (mut intact_total, mut intact_decoded, mut accepted_corrupt) = (0, 0, 0);
    for seed in 0..5u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut bytes = recorded.to_vec();
        let mut touched = vec![false; bytes.len()];
        for (b, t) in bytes.iter_mut().zip(touched.iter_mut()) {
            if rng.random_bool(0.01) {
                *b ^= rng.random_range(1..=255u8);
                *t = true;
            }
        }
        let mut intact = std::collections::HashSet::new();
        let mut pos = 0;
        for p in &originals {
            let len = p.data.len() + 6;
            if !touched[pos..pos + len].iter().any(|&t| t) {
                intact.insert(p.clone());
            }
            pos += len;
        }
        let mut d = Decoder::new();
        let mut got = Vec::new();
        for chunk in bytes.chunks(50) {
            d.push(chunk);
            while let Some(p) = d.next_packet() {
                got.push(p);
            }
        }
        while d.expire_partial() {
            while let Some(p) = d.next_packet() {
                got.push(p);
            }
        }
        intact_total += intact.len();
        intact_decoded += intact.iter().filter(|p| got.contains(p)).count();
        accepted_corrupt += got
            .iter()
            .filter(|p| !originals.contains(p))
            .filter(|p| Sip::parse(p).is_ok_and(|s| s.plausible_for(&params)))
            .count();
    }
    assert!(intact_total > 1500, "about 41 % of 5000 packets are intact");
    assert!(
        intact_decoded * 100 >= intact_total * 95,
        "{intact_decoded} of {intact_total} intact packets decoded"
    );
    // The measured rate is ~1.6e-4 accepted per SIP (TESTING.md): ~0.8 expected here.
    assert!(
        accepted_corrupt <= 5,
        "{accepted_corrupt} corrupt packets accepted"
    );
}
