//! Helpers shared by the integration tests.

/// Bytes from a hex string with spaces (`"FA FB 03 00 00 00"`).
pub(crate) fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).expect("test vector is valid hex"))
        .collect()
}

/// An EVI-D30 state machine stepped exactly as the served emulator steps it: in ticks of
/// `robot_io::sim::TICK_S` (10 ms), replies collected as frames.
pub(crate) struct TickedCamera {
    pub(crate) sim: robot_io::sim::CameraSim,
    pub(crate) t: f64,
    dec: robot_io::visca::FrameDecoder,
}

impl TickedCamera {
    pub(crate) fn new() -> Self {
        Self {
            sim: robot_io::sim::CameraSim::new(Default::default()),
            t: 0.0,
            dec: robot_io::visca::FrameDecoder::new(),
        }
    }

    fn frames(&mut self, bytes: &[u8]) -> Vec<Vec<u8>> {
        self.dec.push(bytes);
        let mut v = Vec::new();
        while let Some(f) = self.dec.next_frame() {
            v.push(f.encode().expect("camera frames encode"));
        }
        v
    }

    /// Sends hex bytes now; the replies that come at once.
    pub(crate) fn send(&mut self, bytes: &str) -> Vec<Vec<u8>> {
        let out = self.sim.receive(&hex(bytes), self.t);
        self.frames(&out)
    }

    /// Runs the clock forward by `seconds` in 10 ms ticks; every reply on the way.
    pub(crate) fn run(&mut self, seconds: f64) -> Vec<Vec<u8>> {
        let ticks = (seconds / robot_io::sim::TICK_S).round() as u64;
        let mut v = Vec::new();
        for _ in 0..ticks {
            self.t += robot_io::sim::TICK_S;
            let out = self.sim.advance(self.t);
            v.extend(self.frames(&out));
        }
        v
    }
}
