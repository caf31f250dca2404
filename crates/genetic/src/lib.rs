//! The genetic-algorithm engine shared by softvision's circle detector and servo tuner.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;

pub use error::Error;
