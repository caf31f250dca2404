//! Pioneer P3-AT (ARCOS) and Sony EVI-D30 (VISCA) codecs, clients and emulators.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

pub mod arcos;
mod error;
pub mod fuzz_harness;
pub mod sim;
pub mod transport;
pub mod visca;

pub use arcos::{P3at, P3atConfig};
pub use error::{Error, Result, ViscaErrorCode};
pub use sim::{Evid30Emulator, P3atEmulator};
pub use visca::{Evid30, Evid30Config};
