//! Pioneer P3-AT (ARCOS) and Sony EVI-D30 (VISCA) codecs, clients and emulators.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;

pub use error::Error;
