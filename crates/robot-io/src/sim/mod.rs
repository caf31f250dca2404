//! Software devices: the P3-AT and the EVI-D30, for tests, examples and the CLI.

pub mod evi_d30;
pub mod p3at;
pub mod world;

mod server;

pub use evi_d30::{CameraConfig, CameraSim, Evid30Emulator};
pub use p3at::{EmulatorConfig, P3atEmulator, P3atSim, Truth};
pub use world::{Wall, World};
