//! XidooBot: the paper's three systems in one closed loop on a pan-tilt camera and a mobile
//! robot, in software (a rendered room, the EVI-D30 and P3-AT emulators) or on the hardware.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

pub mod devices;
mod error;
pub mod hausdorff;
pub mod report;
pub mod run;
pub mod scene;
#[cfg(feature = "v4l2")]
pub mod v4l2;

pub use error::{Error, Result};
pub use run::{
    run_loop, run_simulated, ControllerChoice, DetectorKind, Run, RunConfig, Step, Summary,
};
