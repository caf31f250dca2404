//! ARCOS, the Pioneer P3-AT's client–server protocol: pure codecs, and the client.
//!
//! [`packet`] frames bytes, [`command`] encodes what the client sends, [`sip`], [`config`] and
//! [`server`] decode what the robot sends, [`params`] holds the P3-AT conversion factors by
//! subtype, [`state`] turns SIPs into physical units. [`P3at`] is the client.

pub mod command;
pub mod config;
pub mod packet;
pub mod params;
pub mod server;
pub mod sip;
pub mod state;

mod client;

pub use client::{P3at, P3atConfig};
pub use command::{Arg, BumpStall, Command, CommandPacket};
pub use config::ConfigPacket;
pub use packet::{checksum, Decoder, DecoderStats, Packet};
pub use params::{RobotParams, SonarDisc};
pub use server::{ServerPacket, SyncReply};
pub use sip::Sip;
pub use state::{Odometry, Pose, RobotState, SonarReading, Stall};
