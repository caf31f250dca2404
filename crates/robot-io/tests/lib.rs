//! robot-io's one integration-test binary (one binary keeps CI's link time down).

mod common;
mod evi_d30;
mod fuzz;
#[cfg(feature = "hardware-tests")]
mod hardware;
mod p3at;
mod regressions;
mod vectors;
