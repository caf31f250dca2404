//! Fuzzy logic for softvision.
#![doc = include_str!("../README.md")]
// `deny`, not `forbid`: the one SIMD module `engine::fast::simd` opts out with
// `#[allow(unsafe_code)]`, and every `unsafe` block there carries a `// SAFETY:` comment.
#![deny(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

pub mod biofam;
pub mod coverage;
mod engine;
mod error;
pub mod examples;
pub mod fis;
pub mod fit;
pub mod fll;
pub mod formula;
pub mod membership;
pub mod norm;
#[cfg(feature = "plot")]
pub mod plot;
pub mod rule;
pub mod term;
pub mod variable;

pub use engine::{Activated, Engine, Evaluation, State};
pub use error::Error;
pub use norm::{Hedge, SNorm, TNorm};
pub use term::Term;
pub use variable::{
    Activation, Comparator, Defuzzifier, InputVariable, NamedTerm, OutputVariable, RuleBlock,
    WeightedKind,
};
