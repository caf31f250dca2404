//! robot-io's one integration-test binary (one binary keeps CI's link time down).

mod camera_jobs;
mod common;
mod evi_d30;
mod fuzz;
#[cfg(feature = "hardware-tests")]
mod hardware;
mod p3at;
mod regressions;
mod sessions;
mod vectors;
mod visca_ip;
