//! VISCA framing: `header message… FF`, nibble encoding, and a resynchronising decoder.

use crate::error::{Error, Result};

/// The terminator of every VISCA packet.
pub const TERMINATOR: u8 = 0xFF;
/// Longest message (between header and terminator).
pub const MAX_MESSAGE_LEN: usize = 14;

/// One VISCA packet: header byte and message bytes (terminator not stored).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// `1sssbrrr`: sender, broadcast flag, receiver.
    pub header: u8,
    /// 1–14 bytes, none of them `FF`.
    pub message: Vec<u8>,
}

impl Frame {
    /// A frame from controller (address 0) to camera `camera` (1–7).
    pub fn to_camera(camera: u8, message: Vec<u8>) -> Self {
        Self {
            header: 0x80 | (camera & 0x07),
            message,
        }
    }

    /// A broadcast frame (`88`).
    pub fn broadcast(message: Vec<u8>) -> Self {
        Self {
            header: 0x88,
            message,
        }
    }

    /// A frame from camera `camera` to the controller (`(camera + 8) << 4`).
    pub fn from_camera(camera: u8, message: Vec<u8>) -> Self {
        Self {
            header: ((camera & 0x07) + 8) << 4,
            message,
        }
    }

    /// Sender address (0 = controller).
    pub fn sender(&self) -> u8 {
        (self.header >> 4) & 0x07
    }

    /// Receiver address (0 for broadcast).
    pub fn receiver(&self) -> u8 {
        self.header & 0x07
    }

    /// Whether the broadcast bit is set.
    pub fn is_broadcast(&self) -> bool {
        self.header & 0x08 != 0
    }

    /// The bytes on the wire; fails on a message that is empty, longer than 14 bytes, or
    /// contains `FF`.
    pub fn encode(&self) -> Result<Vec<u8>> {
        if self.message.is_empty() || self.message.len() > MAX_MESSAGE_LEN {
            return Err(Error::invalid(
                "message",
                format!("a VISCA message is 1–14 bytes, got {}", self.message.len()),
            ));
        }
        if self.message.contains(&TERMINATOR) || self.header & 0x80 == 0 {
            return Err(Error::invalid(
                "message",
                "a VISCA header has bit 7 set and no message byte may be FF",
            ));
        }
        let mut out = Vec::with_capacity(self.message.len() + 2);
        out.push(self.header);
        out.extend_from_slice(&self.message);
        out.push(TERMINATOR);
        Ok(out)
    }
}

/// A 16-bit value as four nibble bytes, most significant first (`0xFC90` → `0F 0C 09 00`).
pub fn to_nibbles(v: u16) -> [u8; 4] {
    [
        (v >> 12) as u8 & 0x0F,
        (v >> 8) as u8 & 0x0F,
        (v >> 4) as u8 & 0x0F,
        v as u8 & 0x0F,
    ]
}

/// Four nibble bytes back to a value; `None` if a byte has its high nibble set.
pub fn from_nibbles(b: &[u8]) -> Option<u16> {
    if b.len() != 4 || b.iter().any(|&x| x > 0x0F) {
        return None;
    }
    Some(b.iter().fold(0u16, |acc, &x| (acc << 4) | u16::from(x)))
}

/// Why a candidate packet was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// More than 14 message bytes before the terminator (the header byte is kept so a camera
    /// can answer with error 01).
    TooLong {
        /// The header byte of the oversized packet.
        header: u8,
    },
    /// A terminator with no message (`hh FF` or a bare `FF`).
    TooShort,
    /// The first byte before the terminator is not a header (bit 7 clear): garbage.
    NoHeader,
}

/// What a [`FrameDecoder`] has seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Frames returned.
    pub frames: u64,
    /// Candidates longer than 16 bytes.
    pub too_long: u64,
    /// Candidates shorter than 3 bytes.
    pub too_short: u64,
    /// Candidates not starting with a header byte.
    pub no_header: u64,
    /// Bytes thrown away in rejected candidates.
    pub discarded_bytes: u64,
}

impl FrameStats {
    /// All rejected candidates.
    pub fn bad_frames(&self) -> u64 {
        self.too_long + self.too_short + self.no_header
    }
}

/// Splits a byte stream at `FF` terminators. Never panics; memory stays bounded (a run of
/// more than 64 bytes without a terminator is dropped as one too-long candidate).
///
/// [`FrameDecoder::with_header_resync`] also starts a new candidate at every header byte
/// (bit 7 set): right for the controller → camera direction, where no message byte reaches
/// 0x80, so garbage without a terminator cannot swallow the next command. Replies may carry
/// such bytes (a ROM version in CAM_VersionInq), so a client decodes with [`FrameDecoder::new`].
#[derive(Debug, Clone, Default)]
pub struct FrameDecoder {
    header_resync: bool,
    buf: Vec<u8>,
    overflow: Option<u8>,
    overflow_len: usize,
    stats: FrameStats,
    ready: std::collections::VecDeque<std::result::Result<Frame, FrameError>>,
}

const MAX_BUFFER: usize = 64;

impl FrameDecoder {
    /// An empty decoder that frames by `FF` only.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty decoder that also resynchronises on header bytes (for a camera).
    pub fn with_header_resync() -> Self {
        Self {
            header_resync: true,
            ..Self::default()
        }
    }

    /// Statistics so far.
    pub fn stats(&self) -> FrameStats {
        self.stats
    }

    /// Drops everything buffered.
    pub fn clear(&mut self) {
        self.buf.clear();
        self.overflow = None;
        self.overflow_len = 0;
        self.ready.clear();
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if b == TERMINATOR {
                let event = self.finish();
                self.ready.push_back(event);
            } else if self.header_resync
                && b & 0x80 != 0
                && (self.overflow.is_some() || !self.buf.is_empty())
            {
                // A header inside a candidate: what came before it is garbage.
                let dropped = if self.overflow.take().is_some() {
                    std::mem::take(&mut self.overflow_len)
                } else {
                    self.buf.len()
                };
                self.buf.clear();
                self.stats.no_header += 1;
                self.stats.discarded_bytes += dropped as u64;
                self.ready.push_back(Err(FrameError::NoHeader));
                self.buf.push(b);
            } else if self.overflow.is_some() {
                self.overflow_len += 1;
            } else {
                self.buf.push(b);
                if self.buf.len() > MAX_BUFFER {
                    self.overflow = Some(self.buf[0]);
                    self.overflow_len = self.buf.len();
                    self.buf.clear();
                }
            }
        }
    }

    fn finish(&mut self) -> std::result::Result<Frame, FrameError> {
        if let Some(header) = self.overflow.take() {
            self.stats.discarded_bytes += self.overflow_len as u64 + 1;
            self.overflow_len = 0;
            if header & 0x80 == 0 {
                self.stats.no_header += 1;
                return Err(FrameError::NoHeader);
            }
            self.stats.too_long += 1;
            return Err(FrameError::TooLong { header });
        }
        let candidate = std::mem::take(&mut self.buf);
        let reject = |stats: &mut FrameStats, n: usize| stats.discarded_bytes += n as u64 + 1;
        match candidate.first() {
            None => {
                reject(&mut self.stats, 0);
                self.stats.too_short += 1;
                Err(FrameError::TooShort)
            }
            Some(&h) if h & 0x80 == 0 => {
                reject(&mut self.stats, candidate.len());
                self.stats.no_header += 1;
                Err(FrameError::NoHeader)
            }
            Some(_) if candidate.len() == 1 => {
                reject(&mut self.stats, 1);
                self.stats.too_short += 1;
                Err(FrameError::TooShort)
            }
            Some(&h) if candidate.len() > MAX_MESSAGE_LEN + 1 => {
                reject(&mut self.stats, candidate.len());
                self.stats.too_long += 1;
                Err(FrameError::TooLong { header: h })
            }
            Some(&header) => {
                self.stats.frames += 1;
                Ok(Frame {
                    header,
                    message: candidate[1..].to_vec(),
                })
            }
        }
    }

    /// The next candidate packet: a frame, or why it was rejected. `None` until a terminator
    /// arrives.
    pub fn next_event(&mut self) -> Option<std::result::Result<Frame, FrameError>> {
        self.ready.pop_front()
    }

    /// The next valid frame, skipping rejected candidates (they are counted in the stats).
    pub fn next_frame(&mut self) -> Option<Frame> {
        while let Some(e) = self.ready.pop_front() {
            if let Ok(f) = e {
                return Some(f);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nibbles() {
        assert_eq!(to_nibbles((-880i16) as u16), [0x0F, 0x0C, 0x09, 0x00]);
        assert_eq!(from_nibbles(&[0x0F, 0x0C, 0x09, 0x00]), Some(0xFC90));
        assert_eq!(from_nibbles(&[0x10, 0, 0, 0]), None);
    }

    #[test]
    fn decoder_resyncs_after_garbage() {
        let mut d = FrameDecoder::new();
        d.push(&[0x12, 0x34, 0xFF, 0x90, 0x41, 0xFF, 0xFF]);
        d.push(&[0x90; 70]);
        d.push(&[0xFF, 0x90, 0x51, 0xFF]);
        assert_eq!(d.next_event(), Some(Err(FrameError::NoHeader)));
        assert_eq!(d.next_event().unwrap().unwrap().message, vec![0x41]);
        assert_eq!(d.next_event(), Some(Err(FrameError::TooShort)));
        assert_eq!(
            d.next_event(),
            Some(Err(FrameError::TooLong { header: 0x90 }))
        );
        assert_eq!(d.next_frame().unwrap().message, vec![0x51]);
        assert_eq!(d.stats().bad_frames(), 3);
    }

    #[test]
    fn header_resync_keeps_the_command_after_unterminated_garbage() {
        // Garbage with no FF, then Home: the FF-only decoder loses Home inside one candidate.
        let bytes = [0x12, 0x34, 0xA5, 0x5A, 0x81, 0x01, 0x06, 0x04, 0xFF];
        let mut plain = FrameDecoder::new();
        plain.push(&bytes);
        assert_eq!(plain.next_frame(), None);
        let mut d = FrameDecoder::with_header_resync();
        d.push(&bytes);
        let f = d.next_frame().expect("Home survives the garbage");
        assert_eq!((f.header, f.message), (0x81, vec![0x01, 0x06, 0x04]));
        assert_eq!(d.stats().discarded_bytes, 4);
        // After an overflow run, too.
        d.push(&[0x01; 80]);
        d.push(&[0x81, 0x09, 0x06, 0x12, 0xFF]);
        assert_eq!(d.next_frame().unwrap().message, vec![0x09, 0x06, 0x12]);
    }
}
