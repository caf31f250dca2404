//! sRGB → CIELab conversion, fuzzy colour models and an adaptive colour tracker.
#![doc = include_str!("../README.md")]
// `deny`, not `forbid`: the one SIMD module `lab::simd` opts out with `#[allow(unsafe_code)]`,
// and every `unsafe` block there carries a `// SAFETY:` comment.
#![deny(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]

mod error;
pub mod lab;

pub use error::Error;
pub use lab::{
    lab_pixel_to_srgb, lab_to_srgb, lab_to_srgb_slice, srgb_pixel_to_lab, srgb_to_lab,
    srgb_to_lab_parallel, srgb_to_lab_slice, srgb_to_lab_slice_parallel, InstructionSet, LabImage,
    LabKernel,
};
