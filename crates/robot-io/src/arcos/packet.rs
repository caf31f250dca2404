//! ARCOS framing: `FA FB COUNT TYPE data… CHK_hi CHK_lo`, and a resynchronising stream decoder.
//!
//! The framing is the same in both directions (ARCOS.md §2). COUNT counts the bytes after it
//! (TYPE + data + 2 checksum bytes), so the smallest legal COUNT is 3 and a packet is COUNT + 3
//! bytes long.

use crate::error::{Error, Result};

/// The two sync bytes that start every packet.
pub const HEADER: [u8; 2] = [0xFA, 0xFB];
/// The largest packet a sender should emit (the protocol limit, ARCOS.md §2).
pub const MAX_SEND_LEN: usize = 200;
/// The largest data length a packet can carry at all (COUNT ≤ 255).
pub const MAX_DATA_LEN: usize = 255 - 3;

/// The ARCOS checksum of `bytes` (TYPE through the last data byte).
///
/// Pairs of bytes are summed as big-endian 16-bit words, carries beyond 16 bits dropped; an odd
/// trailing byte is XORed into the low byte.
///
/// ```
/// // VEL 250 drops a carry: 0x0B3B + 0xFA00 = 0x1053B -> 0x053B (ARCOS.md V9).
/// assert_eq!(robot_io::arcos::checksum(&[0x0B, 0x3B, 0xFA, 0x00]), 0x053B);
/// ```
pub fn checksum(bytes: &[u8]) -> u16 {
    let mut pairs = bytes.chunks_exact(2);
    let mut sum: u16 = 0;
    for pair in &mut pairs {
        sum = sum.wrapping_add(u16::from_be_bytes([pair[0], pair[1]]));
    }
    if let [last] = pairs.remainder() {
        sum ^= u16::from(*last);
    }
    sum
}

/// One ARCOS packet: its type byte (command number or server packet type) and its data.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Packet {
    /// TYPE: the command number (client → robot) or packet type (robot → client).
    pub kind: u8,
    /// The bytes between TYPE and the checksum.
    pub data: Vec<u8>,
}

impl Packet {
    /// A packet of `kind` carrying `data`.
    pub fn new(kind: u8, data: Vec<u8>) -> Self {
        Self { kind, data }
    }

    /// The packet on the wire, header and checksum included.
    ///
    /// Fails if the data is longer than [`MAX_DATA_LEN`] (COUNT would not fit a byte).
    pub fn encode(&self) -> Result<Vec<u8>> {
        if self.data.len() > MAX_DATA_LEN {
            return Err(Error::invalid(
                "data",
                format!(
                    "an ARCOS packet carries at most {MAX_DATA_LEN} data bytes, got {}",
                    self.data.len()
                ),
            ));
        }
        let mut out = Vec::with_capacity(self.data.len() + 6);
        out.extend_from_slice(&HEADER);
        // Fits: checked above (data ≤ 252 → count ≤ 255).
        out.push((self.data.len() + 3) as u8);
        out.push(self.kind);
        out.extend_from_slice(&self.data);
        let sum = checksum(&out[3..]);
        out.extend_from_slice(&sum.to_be_bytes());
        Ok(out)
    }

    /// Parses exactly one complete packet (header to checksum).
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        if bytes.len() < 6 {
            return Err(Error::Protocol(format!(
                "an ARCOS packet is at least 6 bytes, got {}",
                bytes.len()
            )));
        }
        if bytes[..2] != HEADER {
            return Err(Error::Protocol(format!(
                "an ARCOS packet starts with FA FB, got {:02X} {:02X}",
                bytes[0], bytes[1]
            )));
        }
        let count = usize::from(bytes[2]);
        if count < 3 || count + 3 != bytes.len() {
            return Err(Error::Protocol(format!(
                "COUNT {count} does not match a {}-byte packet",
                bytes.len()
            )));
        }
        let body = &bytes[3..bytes.len() - 2];
        let got = u16::from_be_bytes([bytes[bytes.len() - 2], bytes[bytes.len() - 1]]);
        let expected = checksum(body);
        if got != expected {
            return Err(Error::BadChecksum { expected, got });
        }
        Ok(Self {
            kind: body[0],
            data: body[1..].to_vec(),
        })
    }
}

/// What a [`Decoder`] has seen, for a user to read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecoderStats {
    /// Packets that passed the checksum and were returned.
    pub packets: u64,
    /// Candidate frames rejected for a checksum mismatch.
    pub bad_checksums: u64,
    /// Candidate frames rejected because COUNT was below 3.
    pub bad_counts: u64,
    /// Incomplete frames given up by [`Decoder::expire_partial`].
    pub truncated: u64,
    /// Bytes skipped while hunting for `FA FB` (garbage, or the header of a rejected frame).
    pub discarded_bytes: u64,
}

impl DecoderStats {
    /// All rejected candidate frames.
    pub fn bad_frames(&self) -> u64 {
        self.bad_checksums + self.bad_counts + self.truncated
    }
}

/// A streaming decoder: push bytes as they arrive, pull packets out.
///
/// Never panics on any input. It hunts for `FA FB`, reads COUNT, waits for the whole frame and
/// checks the checksum. **Resynchronisation** differs on purpose from ARIA's receiver (which
/// discards a whole bad frame): on a rejected frame we drop only its first header byte and hunt
/// again from the next byte, so a corrupted COUNT byte can never swallow the intact packets that
/// follow it. The cost is a rescan of at most 258 bytes per bad frame.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    buf: Vec<u8>,
    start: usize,
    stats: DecoderStats,
}

impl Decoder {
    /// An empty decoder.
    pub fn new() -> Self {
        Self::default()
    }

    /// What the decoder has seen so far.
    pub fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        // Compact lazily so pushing stays amortised O(n).
        if self.start > 4096 && self.start * 2 > self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes buffered but not yet part of a returned packet.
    pub fn pending(&self) -> usize {
        self.buf.len() - self.start
    }

    /// Gives up on an incomplete frame at the front of the buffer (its COUNT promised bytes
    /// that have not come) and rescans from the byte after its header; returns whether there
    /// was one. Call it at the end of a stream, or after ARIA's 100 ms of mid-packet silence:
    /// a corrupted COUNT byte otherwise holds back the packets behind it until COUNT bytes
    /// have arrived (at most 258).
    pub fn expire_partial(&mut self) -> bool {
        let window = &self.buf[self.start..];
        if window.len() >= 2 && window[..2] == HEADER {
            self.stats.truncated += 1;
            self.stats.discarded_bytes += 1;
            self.start += 1;
            true
        } else {
            false
        }
    }

    /// Drops everything buffered (e.g. after a baud-rate switch).
    pub fn clear(&mut self) {
        self.buf.clear();
        self.start = 0;
    }

    /// The next complete, checksum-valid packet, or `None` if more bytes are needed.
    pub fn next_packet(&mut self) -> Option<Packet> {
        loop {
            let window = &self.buf[self.start..];
            // Hunt for FA FB.
            let Some(pos) = window.windows(2).position(|w| w == HEADER) else {
                // Keep a trailing FA: it may be the first half of a header.
                let keep = usize::from(window.last() == Some(&HEADER[0]));
                let skip = window.len() - keep;
                self.stats.discarded_bytes += skip as u64;
                self.start += skip;
                return None;
            };
            self.stats.discarded_bytes += pos as u64;
            self.start += pos;
            let window = &self.buf[self.start..];
            let count = usize::from(*window.get(2)?);
            if count < 3 {
                self.stats.bad_counts += 1;
                self.stats.discarded_bytes += 1;
                self.start += 1;
                continue;
            }
            let total = count + 3;
            if window.len() < total {
                return None;
            }
            let body = &window[3..total - 2];
            let got = u16::from_be_bytes([window[total - 2], window[total - 1]]);
            if checksum(body) == got {
                let packet = Packet {
                    kind: body[0],
                    data: body[1..].to_vec(),
                };
                self.start += total;
                self.stats.packets += 1;
                return Some(packet);
            }
            self.stats.bad_checksums += 1;
            self.stats.discarded_bytes += 1;
            self.start += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_examples() {
        assert_eq!(checksum(&[0x0B, 0x3B, 0x2C, 0x01]), 0x373C);
        assert_eq!(checksum(&[0x0F, 0x2B, 0x02, 0x0A, 0x3C]), 0x1109);
        assert_eq!(checksum(&[0x00]), 0x0000);
    }

    #[test]
    fn decoder_skips_garbage_and_bad_frames() {
        let good = Packet::new(0x0B, vec![0x3B, 0x2C, 0x01]).encode().unwrap();
        let mut bad = good.clone();
        bad[5] ^= 0x10;
        let mut stream = b"WMS2\r".to_vec();
        stream.extend_from_slice(&bad);
        stream.extend_from_slice(&[0xFA, 0xFB, 0x01]);
        stream.extend_from_slice(&good);
        let mut d = Decoder::new();
        d.push(&stream);
        assert_eq!(d.next_packet().unwrap().kind, 0x0B);
        assert!(d.next_packet().is_none());
        let s = d.stats();
        assert_eq!(s.packets, 1);
        assert_eq!(s.bad_checksums, 1);
        assert_eq!(s.bad_counts, 1);
    }

    #[test]
    fn decoder_handles_split_input() {
        let good = Packet::new(0x20, vec![1, 2, 3, 4, 5]).encode().unwrap();
        let mut d = Decoder::new();
        for b in &good {
            assert!(d.next_packet().is_none());
            d.push(&[*b]);
        }
        assert_eq!(d.next_packet().unwrap().data, vec![1, 2, 3, 4, 5]);
    }
}
