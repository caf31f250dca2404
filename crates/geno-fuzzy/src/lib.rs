//! Geno-fuzzy visual servoing of a pan-tilt camera.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

mod controller;
mod error;
pub mod experiments;
mod paper;
mod plant;
mod scenario;
mod simulate;
mod tune;

pub use controller::{
    Controller, Feedforward, FuzzyController, Gains, Observation, Pid, Proportional, RuleTable,
    ERROR_LABELS, FEEDFORWARD_TAG, OUTPUT_LABELS, VELOCITY_LABELS,
};
pub use error::Error;
pub use plant::{plant_response, Plant};
pub use scenario::{Axis, Motion, Scenario};
pub use simulate::{metrics, simulate, Metrics, Response};
pub use tune::{
    gain_from_gene, gene_from_gain, tune, tune_both, tune_gains, tune_membership, tune_pid,
    tune_predictive, tune_rules, Case, Fitness, TuneConfig, Tuned,
};
