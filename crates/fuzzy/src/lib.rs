//! Fuzzy logic for softvision.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;
pub mod fit;
pub mod membership;

pub use error::Error;
