//! Runs one input through every decoder and device state machine of the crate.
//!
//! Shared by the proptest properties, the regression inputs under `tests/regressions/` and the
//! soak binary (`cargo run -p robot-io --release --example soak`), so all three exercise the
//! same code. Each call must return without panicking, whatever the bytes.

use crate::arcos::{
    command::CommandPacket, config::ConfigPacket, params::RobotParams, server::ServerPacket,
    sip::Sip, state::Odometry, state::RobotState, Decoder,
};
use crate::sim::{CameraSim, EmulatorConfig, P3atSim};
use crate::visca::{Command as ViscaCommand, FrameDecoder, Reply};

/// What one input produced (so the work cannot be optimised away, and for stats).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Outcome {
    /// ARCOS packets that passed the checksum.
    pub arcos_packets: u64,
    /// ARCOS candidate frames rejected.
    pub arcos_bad_frames: u64,
    /// VISCA frames accepted.
    pub visca_frames: u64,
    /// VISCA candidates rejected.
    pub visca_bad_frames: u64,
    /// Bytes the two emulators sent back.
    pub reply_bytes: u64,
}

/// Feeds `bytes` (split into chunks at points derived from the bytes themselves) through the
/// ARCOS decoder, every ARCOS packet parser, the client state update, the P3-AT emulator, the
/// VISCA decoders (terminator-only and header-resynchronising), the VISCA command/reply
/// parsers, the VISCA-over-IP datagram parser (each chunk as a datagram) and the EVI-D30
/// emulator.
pub fn exercise(bytes: &[u8]) -> Outcome {
    let mut out = Outcome::default();
    let mut arcos = Decoder::new();
    let mut visca = FrameDecoder::new();
    let mut visca_resync = FrameDecoder::with_header_resync();
    let params = RobotParams::p3at();
    let mut state = RobotState::default();
    let mut odo = Odometry::new();
    let mut robot = P3atSim::new(EmulatorConfig::default());
    let mut camera = CameraSim::new(Default::default());
    // An already-open robot too, so post-handshake command handling is reached.
    let mut open_robot = P3atSim::new(EmulatorConfig::default());
    for cmd in [0u8, 1, 2] {
        let _ = open_robot.receive(&[0xFA, 0xFB, 3, cmd, 0, cmd], 0.0);
    }
    let _ = open_robot.receive(&[0xFA, 0xFB, 3, 1, 0, 1], 0.0);
    let mut t = 0.0;
    let mut rest = bytes;
    while !rest.is_empty() {
        let cut = (usize::from(rest[0]) % 37 + 1).min(rest.len());
        let (chunk, tail) = rest.split_at(cut);
        rest = tail;
        t += 0.013;
        arcos.push(chunk);
        while let Some(p) = arcos.next_packet() {
            if let Ok(ServerPacket::Sip(sip)) = ServerPacket::parse(&p) {
                state.apply(&sip, &params, &mut odo);
            }
            let _ = Sip::parse(&p);
            let _ = ConfigPacket::parse(&p);
            let _ = CommandPacket::from_packet(&p);
        }
        visca.push(chunk);
        while let Some(e) = visca.next_event() {
            if let Ok(f) = e {
                let _ = ViscaCommand::parse(&f);
                let _ = Reply::parse(&f);
            }
        }
        visca_resync.push(chunk);
        while let Some(e) = visca_resync.next_event() {
            if let Ok(f) = e {
                let _ = ViscaCommand::parse(&f);
            }
        }
        if let Ok(m) = crate::visca::ip::IpMessage::parse(chunk) {
            out.reply_bytes += camera.receive(&m.payload, t).len() as u64;
        }
        out.reply_bytes += robot.receive(chunk, t).len() as u64;
        out.reply_bytes += robot.advance(t).len() as u64;
        out.reply_bytes += open_robot.receive(chunk, t).len() as u64;
        out.reply_bytes += camera.receive(chunk, t).len() as u64;
        out.reply_bytes += camera.advance(t).len() as u64;
    }
    let a = arcos.stats();
    let v = visca.stats();
    out.arcos_packets = a.packets;
    out.arcos_bad_frames = a.bad_frames();
    out.visca_frames = v.frames;
    out.visca_bad_frames = v.bad_frames();
    out
}
