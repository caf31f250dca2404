//! VISCA, the Sony EVI-D30's camera-control protocol: pure codecs, units, and the client.
//!
//! [`frame`] splits bytes at `FF` terminators and does nibble encoding, [`command`] builds and
//! parses controller messages, [`reply`] camera replies, [`units`] converts degrees and speeds.
//! [`ip`] is Sony's VISCA over IP (UDP). [`Evid30`] is the client.

pub mod command;
pub mod frame;
pub mod ip;
pub mod reply;
pub mod units;

mod client;

pub use client::{Evid30, Evid30Config};
pub use command::{Command, Corner, Inquiry, PanDirection, TiltDirection};
pub use frame::{Frame, FrameDecoder, FrameError, FrameStats};
pub use reply::Reply;
pub use units::PanTilt;
