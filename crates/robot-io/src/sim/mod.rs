//! Software devices: the P3-AT and the EVI-D30, for tests, examples, the CLI and closed loops.
//!
//! Each emulator serves a pure state machine ([`P3atSim`], [`CameraSim`]) from a thread, on
//! an emulator clock that runs at real time by default; `set_time_scale` runs it faster or
//! slower (0 pauses it) and `step_clock` moves it forward at once, so a simulation can drive
//! the devices faster than real time or in lock step. `truth()` reads a device's true state.

pub mod evi_d30;
pub mod p3at;
pub mod world;

mod server;
mod visca_ip;

pub use evi_d30::{CameraConfig, CameraSim, CameraTruth, Evid30Emulator, TICK_S};
pub use p3at::{EmulatorConfig, P3atEmulator, P3atSim, Truth};
pub use world::{Wall, World};
