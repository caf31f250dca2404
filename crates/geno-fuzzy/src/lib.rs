//! Geno-fuzzy visual servoing of a pan-tilt camera.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;

pub use error::Error;
