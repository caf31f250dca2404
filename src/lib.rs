//! softvision: soft-computing robot vision, from the paper to a robot.
//!
//! This facade re-exports the workspace's crates under one name, so an application can depend on
//! `softvision` alone:
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`fuzzy`] | `softvision-fuzzy` | membership functions, rule bases, inference |
//! | [`genetic`] | `softvision-genetic` | the GA engine |
//! | [`fuzzy_color`] | `fuzzy-color` | sRGB→Lab, fuzzy colour models, the adaptive tracker (§2) |
//! | [`ga_circle`] | `ga-circle` | Sobel edges and GA circle detection (§3) |
//! | [`geno_fuzzy`] | `geno-fuzzy` | fuzzy visual servoing and its GA tuning (§4) |
//! | [`robot_io`] | `robot-io` | ARCOS (Pioneer P3-AT) and VISCA (EVI-D30): codecs, clients, emulators |
//! | [`xidoobot`] | `xidoobot` | the three systems in one closed loop on the robot (§4.5), the Hausdorff matcher |
//!
//! ```
//! let lab = softvision::fuzzy_color::srgb_pixel_to_lab([255, 255, 255]);
//! assert!((lab[0] - 100.0).abs() < 1e-3);
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub use fuzzy;
pub use fuzzy_color;
pub use ga_circle;
pub use genetic;
pub use geno_fuzzy;
pub use image;
pub use robot_io;
pub use xidoobot;
