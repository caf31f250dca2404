//! The genetic-algorithm engine shared by softvision's circle detector and servo tuner.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

mod engine;
mod error;
mod genome;
mod operators;

pub use engine::{
    evolve, evolve_observed, evolve_with, FnProblem, GaConfig, Generation, GenerationRecord,
    Outcome, Problem, StopReason, TARGET_WAVE,
};
pub use error::Error;
pub use genome::{decode_quantised, encode_quantised, Gene, GenomeLayout};
pub use operators::{Crossover, Mutation, Selection};
pub use rand;
/// The generator the engine hands to [`Problem::initialize`].
pub use rand_chacha::ChaCha8Rng;
