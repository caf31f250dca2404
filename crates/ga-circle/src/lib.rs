//! Sobel edges and genetic-algorithm circle detection with sub-pixel accuracy.
#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
#![warn(missing_debug_implementations)]

mod detector;
mod edges;
mod error;
pub mod experiments;
mod geometry;
pub mod synthetic;

pub use detector::{
    detect, detect_circles, detect_circles_dynamic, detect_in_edges, edge_gradients, Circle,
    CircleOptions, Detection, EdgeChoice, SMOOTHING_NOISE,
};
pub use edges::{
    binomial_blur, estimate_noise, orientation_bin, sobel_edges, EdgeMap, Gradients,
    ORIENTATION_BINS,
};
pub use error::Error;
pub use geometry::{
    circle_through, circumference_fitness, circumference_fitness_within, curved_fitness, refine,
    sample_count, MAX_SECTORS, ORIENTATION_TOLERANCE, STRAIGHT_RUN_SPAN,
};
pub use image;
