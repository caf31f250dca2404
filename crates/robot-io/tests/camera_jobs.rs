//! Camera jobs always finish: every ACKed command gets a Completion or an error, zoom commands
//! take over from each other, Power Off answers what it drops, Address Set takes any start
//! number, out-of-range moves are refused alike, garbage cannot swallow a command (issue 14).
//!
//! Every test steps the state machine in the served emulator's 10 ms tick (`TickedCamera`):
//! with 1 s steps a continuous zoom and a Zoom Direct fighting over the lens look finished.

use crate::common::{hex, TickedCamera};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn has(replies: &[Vec<u8>], bytes: &str) -> bool {
    replies.contains(&hex(bytes))
}

#[test]
fn zoom_direct_takes_over_from_a_continuous_zoom() {
    // The byte sequence from issue 14: Direct to 0x200, Tele at speed 7, Direct to 0.
    let mut cam = TickedCamera::new();
    assert_eq!(
        cam.send("81 01 04 47 00 02 00 00 FF"),
        vec![hex("90 41 FF")]
    );
    cam.run(0.2);
    // Tele supersedes the running Direct: its socket completes, then Tele's own ACK/Completion.
    let r = cam.send("81 01 04 07 27 FF");
    assert_eq!(
        r,
        vec![hex("90 42 FF"), hex("90 51 FF"), hex("90 52 FF")],
        "Tele goes to socket 2, the Direct in socket 1 completes: {r:02X?}"
    );
    cam.run(0.2);
    assert_eq!(
        cam.send("81 01 04 47 00 00 00 00 FF"),
        vec![hex("90 41 FF")]
    );
    let r = cam.run(3.0);
    assert_eq!(r, vec![hex("90 51 FF")], "the Direct to 0 completes");
    assert_eq!(cam.sim.zoom_position(), 0);
    cam.run(1.0);
    assert_eq!(
        cam.sim.zoom_position(),
        0,
        "and the zoom stays at its target"
    );
    assert!(cam.sim.busy_sockets().is_empty());
}

#[test]
fn zoom_stop_stops_a_running_zoom_direct() {
    let mut cam = TickedCamera::new();
    assert_eq!(
        cam.send("81 01 04 47 00 03 0F 0F FF"),
        vec![hex("90 41 FF")]
    );
    cam.run(0.5);
    let r = cam.send("81 01 04 07 00 FF");
    assert!(has(&r, "90 51 FF"), "the Direct ends at the Stop: {r:02X?}");
    let at_stop = cam.sim.truth().zoom;
    assert!(at_stop > 100.0 && at_stop < 1000.0, "{at_stop}");
    assert!(cam.run(2.0).is_empty());
    assert_eq!(cam.sim.truth().zoom, at_stop, "the lens stopped");
}

#[test]
fn two_zoom_directs_never_hold_both_sockets() {
    let mut cam = TickedCamera::new();
    assert_eq!(
        cam.send("81 01 04 47 00 03 0F 0F FF"),
        vec![hex("90 41 FF")]
    );
    let r = cam.send("81 01 04 47 00 00 08 00 FF");
    assert_eq!(r, vec![hex("90 42 FF"), hex("90 51 FF")], "{r:02X?}");
    assert_eq!(cam.sim.busy_sockets(), vec![2]);
    // A pan-tilt move is not refused as "buffer full".
    assert_eq!(
        cam.send("81 01 06 02 18 14 00 00 05 08 00 00 00 00 FF"),
        vec![hex("90 41 FF")]
    );
    let r = cam.run(3.0);
    assert!(has(&r, "90 51 FF") && has(&r, "90 52 FF"), "{r:02X?}");
    assert_eq!(cam.sim.zoom_position(), 0x80);
}

#[test]
fn power_off_answers_every_socket_it_drops() {
    // A slow move in socket 1, a zoom in socket 2: with both busy, Power Off is refused as
    // "buffer full" (Sony's rule), and both moves still finish.
    let mut cam = TickedCamera::new();
    cam.send("81 01 06 02 01 01 00 03 07 00 00 00 00 00 FF");
    cam.send("81 01 04 47 00 03 0F 0F FF");
    assert_eq!(cam.send("81 01 04 00 03 FF"), vec![hex("90 60 03 FF")]);
    // Power Off in socket 2: ACK, socket 1 cancelled, its own Completion.
    let mut cam = TickedCamera::new();
    cam.send("81 01 06 02 01 01 00 03 07 00 00 00 00 00 FF");
    cam.run(0.1);
    let r = cam.send("81 01 04 00 03 FF");
    assert_eq!(
        r,
        vec![hex("90 42 FF"), hex("90 61 04 FF"), hex("90 52 FF")],
        "{r:02X?}"
    );
    assert!(cam.sim.busy_sockets().is_empty());
    assert_eq!(cam.send("81 09 04 00 FF"), vec![hex("90 50 03 FF")]);
}

#[test]
fn address_set_takes_any_start_number() {
    let mut cam = TickedCamera::new();
    assert_eq!(cam.send("88 30 02 FF"), vec![hex("88 30 03 FF")]);
    assert_eq!(cam.send("82 09 04 00 FF"), vec![hex("A0 50 02 FF")]);
    assert!(cam.send("81 09 04 00 FF").is_empty(), "no longer camera 1");
    assert_eq!(cam.send("88 30 07 FF"), vec![hex("88 30 08 FF")]);
    // 0 and 8 are no addresses: no reply (a broadcast is never answered with an error).
    assert!(cam.send("88 30 00 FF").is_empty());
    assert!(cam.send("88 30 08 FF").is_empty());
    assert_eq!(cam.send("87 09 04 00 FF"), vec![hex("F0 50 02 FF")]);
}

#[test]
fn out_of_range_targets_are_refused_for_absolute_and_relative_moves() {
    let mut cam = TickedCamera::new();
    // Pan to +800 units, then relative +100 would leave ±880: refused, not clamped.
    cam.send("81 01 06 02 18 14 00 03 02 00 00 00 00 00 FF");
    cam.run(2.0);
    assert_eq!(cam.sim.position_units(), (800, 0));
    assert_eq!(
        cam.send("81 01 06 03 18 14 00 00 06 04 00 00 00 00 FF"),
        vec![hex("90 60 02 FF")]
    );
    // Absolute beyond the range: refused too (pan +881 = 0371).
    assert_eq!(
        cam.send("81 01 06 02 18 14 00 03 07 01 00 00 00 00 FF"),
        vec![hex("90 60 02 FF")]
    );
    // Relative −100 stays inside: accepted and carried out.
    assert_eq!(
        cam.send("81 01 06 03 18 14 0F 0F 09 0C 00 00 00 00 FF"),
        vec![hex("90 41 FF")]
    );
    assert_eq!(cam.run(1.0), vec![hex("90 51 FF")]);
    assert_eq!(cam.sim.position_units(), (700, 0));
    // Tilt relative beyond −300 from 0: refused.
    assert_eq!(
        cam.send("81 01 06 03 18 14 00 00 00 00 0F 0E 0C 0F FF"),
        vec![hex("90 60 02 FF")]
    );
}

#[test]
fn garbage_without_a_terminator_does_not_swallow_the_next_command() {
    let mut cam = TickedCamera::new();
    cam.send("81 01 06 02 18 14 00 01 00 00 00 00 00 00 FF");
    cam.run(1.0);
    let r = cam.send("12 34 A5 5A 81 01 06 04 FF");
    assert_eq!(r, vec![hex("90 41 FF")], "Home is heard");
    assert_eq!(cam.run(1.0), vec![hex("90 51 FF")]);
    assert_eq!(cam.sim.position_units(), (0, 0));
}

/// The invariant behind all of the above: under any mix of commands at any timing, every ACK
/// on a socket is followed by that socket's Completion or error before the socket is used
/// again, and once commands stop every socket is free within a bounded time.
#[test]
fn every_acked_command_finishes() {
    let commands = [
        "81 01 04 47 00 03 0F 0F FF",                   // zoom direct tele
        "81 01 04 47 00 00 00 00 FF",                   // zoom direct wide
        "81 01 04 07 27 FF",                            // tele 7
        "81 01 04 07 32 FF",                            // wide 2
        "81 01 04 07 00 FF",                            // zoom stop
        "81 01 06 02 18 14 00 03 07 00 00 01 02 0C FF", // abs corner
        "81 01 06 02 05 05 0F 0C 09 00 0F 0E 0D 04 FF", // abs other corner, slow
        "81 01 06 03 0C 0A 00 00 05 08 00 00 00 00 FF", // relative
        "81 01 06 01 10 0A 01 03 FF",                   // drive left
        "81 01 06 01 18 14 03 03 FF",                   // drive stop
        "81 01 06 04 FF",                               // home
        "81 01 06 05 FF",                               // reset
        "81 01 04 00 03 FF",                            // power off
        "81 01 04 00 02 FF",                            // power on
        "81 21 FF",                                     // cancel 1
        "81 22 FF",                                     // cancel 2
        "81 09 06 12 FF",                               // inquiry
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    for _ in 0..40 {
        let mut cam = TickedCamera::new();
        let mut open = [false; 2];
        let check = |replies: &[Vec<u8>], open: &mut [bool; 2]| {
            for r in replies {
                let (kind, socket) = (r[1] & 0xF0, usize::from(r[1] & 0x0F));
                if !(1..=2).contains(&socket) {
                    continue;
                }
                match kind {
                    0x40 => {
                        assert!(!open[socket - 1], "socket {socket} re-used while busy");
                        open[socket - 1] = true;
                    }
                    0x50 | 0x60 => open[socket - 1] = false,
                    _ => {}
                }
            }
        };
        for _ in 0..30 {
            let cmd = commands[rng.random_range(0..commands.len())];
            let r = cam.send(cmd);
            check(&r, &mut open);
            let r = cam.run(f64::from(rng.random_range(0..40u32)) * 0.01);
            check(&r, &mut open);
        }
        // The slowest job (a Reset at full speed) ends within 5 s.
        cam.send("81 01 04 00 02 FF");
        let r = cam.run(8.0);
        check(&r, &mut open);
        assert_eq!(open, [false, false], "every ACKed command finished");
        assert!(cam.sim.busy_sockets().is_empty());
    }
}
