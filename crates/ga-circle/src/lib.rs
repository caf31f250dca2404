//! Sobel edges and genetic-algorithm circle detection with sub-pixel accuracy.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;

pub use error::Error;
