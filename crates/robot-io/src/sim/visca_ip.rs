//! The camera side of VISCA over IP: a UDP socket in front of a [`CameraSim`].
//!
//! Rules (VISCA.md §7), each tested:
//! * A reply to a datagram's VISCA packet (ACK, inquiry answer, syntax error, …) echoes that
//!   datagram's sequence number and goes to its sender. A Completion or error that ends a
//!   command later (motion finished, superseded, dropped by Power Off) carries the sequence
//!   number of the command it ends and goes to that command's sender, so a client that skips
//!   replies older than its latest request (as `visca-over-ip` does) never mistakes it for an
//!   answer to something newer.
//! * Control RESET (`02 00 … 01`) sets the expected sequence number back to 0 and is
//!   acknowledged (`02 01 … 01`).
//! * A command datagram repeating the sequence number of the command just executed (a
//!   controller's resend after a lost reply) is not executed twice: it gets `0F 01`.
//! * A datagram with a header but an unknown type or a wrong length gets `0F 02`; one shorter
//!   than a header is dropped.

use super::evi_d30::{CameraSim, TICK_S};
use super::server::{lock, Shared};
use crate::visca::frame::{Frame, FrameDecoder};
use crate::visca::ip::{
    IpError, IpMessage, PayloadType, CONTROL_RESET, ERROR_MESSAGE, ERROR_SEQUENCE,
};
use crate::visca::reply::Reply;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::Ordering;
use std::time::Duration;

/// Who sent the command now in a socket, and its sequence number.
type Origin = (SocketAddr, u32);

pub(crate) fn serve(socket: UdpSocket, s: Shared<CameraSim>) {
    let mut buf = [0u8; 256];
    let mut origin: [Option<Origin>; 2] = [None, None];
    // The sequence number of the last command executed, per sender.
    let mut last_command: Option<Origin> = None;
    while !s.stop.load(Ordering::SeqCst) {
        let _ = socket.set_read_timeout(Some(Duration::from_secs_f64(TICK_S)));
        let received = socket.recv_from(&mut buf);
        let now = s.now();
        let mut out: Vec<(SocketAddr, IpMessage)> = Vec::new();
        if let Ok((n, peer)) = received {
            match IpMessage::parse(&buf[..n]) {
                Err(IpError::NoHeader) => {}
                Err(IpError::Abnormal { sequence }) => out.push((
                    peer,
                    IpMessage::new(PayloadType::ControlReply, sequence, ERROR_MESSAGE.to_vec()),
                )),
                Ok(m) => match m.kind {
                    PayloadType::Control if m.payload == CONTROL_RESET => {
                        last_command = None;
                        out.push((
                            peer,
                            IpMessage::new(
                                PayloadType::ControlReply,
                                m.sequence,
                                CONTROL_RESET.to_vec(),
                            ),
                        ));
                    }
                    PayloadType::Command | PayloadType::Inquiry | PayloadType::DeviceSetting => {
                        let is_inquiry = m.payload.get(1) == Some(&0x09);
                        if !is_inquiry && last_command == Some((peer, m.sequence)) {
                            out.push((
                                peer,
                                IpMessage::new(
                                    PayloadType::ControlReply,
                                    m.sequence,
                                    ERROR_SEQUENCE.to_vec(),
                                ),
                            ));
                        } else {
                            if !is_inquiry {
                                last_command = Some((peer, m.sequence));
                            }
                            let cancel = m.payload.get(1).is_some_and(|b| b & 0xF0 == 0x20);
                            let bytes = lock(&s.device).receive(&m.payload, now);
                            route(
                                &bytes,
                                Some((peer, m.sequence)),
                                cancel,
                                &mut origin,
                                &mut out,
                            );
                        }
                    }
                    // Replies and control replies are not for a camera; other control
                    // payloads are abnormal.
                    PayloadType::Control => out.push((
                        peer,
                        IpMessage::new(
                            PayloadType::ControlReply,
                            m.sequence,
                            ERROR_MESSAGE.to_vec(),
                        ),
                    )),
                    PayloadType::Reply | PayloadType::ControlReply => {}
                },
            }
        }
        let later = lock(&s.device).advance(s.now());
        route(&later, None, false, &mut origin, &mut out);
        if s.silent.load(Ordering::SeqCst) {
            continue;
        }
        for (peer, m) in out {
            // A client that went away is not an error for the camera.
            let _ = socket.send_to(&m.encode(), peer);
        }
    }
}

/// Addresses the reply frames in `bytes`: to the request (`Some`) for replies to it, to the
/// recorded origin for a Completion or error that ends an earlier command.
fn route(
    bytes: &[u8],
    request: Option<Origin>,
    request_is_cancel: bool,
    origin: &mut [Option<Origin>; 2],
    out: &mut Vec<(SocketAddr, IpMessage)>,
) {
    let mut dec = FrameDecoder::new();
    dec.push(bytes);
    let mut acked: Option<u8> = None;
    while let Some(frame) = dec.next_frame() {
        let Ok(wire) = frame.encode() else { continue };
        let socket = socket_of(&frame);
        let to = match (socket, request) {
            (Some(y), Some(req)) if matches!(Reply::parse(&frame), Ok((_, Reply::Ack { .. }))) => {
                origin[usize::from(y - 1)] = Some(req);
                acked = Some(y);
                Some(req)
            }
            (Some(y), Some(req)) if acked == Some(y) || request_is_cancel => Some(req),
            (Some(y), _) => origin[usize::from(y - 1)].or(request),
            (None, req) => req,
        };
        if let Some((peer, sequence)) = to {
            out.push((peer, IpMessage::new(PayloadType::Reply, sequence, wire)));
        }
    }
}

/// The socket (1 or 2) an ACK, Completion or error names; `None` for socket 0 and the rest.
fn socket_of(frame: &Frame) -> Option<u8> {
    match Reply::parse(frame) {
        Ok((_, Reply::Ack { socket }))
        | Ok((_, Reply::Completion { socket, .. }))
        | Ok((_, Reply::Error { socket, .. }))
            if (1..=2).contains(&socket) =>
        {
            Some(socket)
        }
        _ => None,
    }
}
