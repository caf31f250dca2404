//! sRGB → CIELab conversion, fuzzy colour models and an adaptive colour tracker.
#![doc = include_str!("../README.md")]
// `deny`, not `forbid`: the one SIMD module `lab::simd` opts out with `#[allow(unsafe_code)]`,
// and every `unsafe` block there carries a `// SAFETY:` comment.
#![deny(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod disc;
mod error;
pub mod experiments;
pub mod fused;
mod geometry;
pub mod lab;
pub mod model;
pub mod synthetic;
pub mod tracker;

pub use error::Error;
pub use fused::srgb_pixel_to_lab_fused;
pub use fuzzy::fit::{FitOptions, ShapeKind};
pub use geometry::Rect;
pub use lab::{
    lab_pixel_to_srgb, lab_to_srgb, lab_to_srgb_slice, srgb_pixel_to_lab, srgb_to_lab,
    srgb_to_lab_parallel, srgb_to_lab_slice, srgb_to_lab_slice_parallel, srgb_to_lab_vec,
    srgb_to_lab_vec_parallel, InstructionSet, LabImage, LabKernel,
};
pub use model::{Blob, FuzzyColor, FuzzyColorModel, ModelOptions, Region, Selection, MAX_COLORS};
pub use synthetic::{ball_sequence, BallScene, BallSceneConfig, GroundTruth};
pub use tracker::{ColorTracker, Track, TrackerConfig};
