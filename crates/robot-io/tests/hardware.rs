//! Tests against real devices, run with `--features hardware-tests` and
//! `SOFTVISION_PIONEER_PORT` / `SOFTVISION_VISCA_PORT` naming them (see TESTING.md). They only
//! read state and make small, slow motions.

use robot_io::{Evid30, P3at};
use std::time::Duration;

/// The device address; with the feature on, a missing variable is a misconfiguration.
fn port(var: &str) -> String {
    std::env::var(var)
        .ok()
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| panic!("--features hardware-tests needs {var} set to the device"))
}

#[test]
fn real_p3at_reports_state() {
    let addr = port("SOFTVISION_PIONEER_PORT");
    let robot = P3at::connect(&addr).expect("connects to the robot");
    let s = robot
        .wait_for_sip(Duration::from_secs(2))
        .expect("SIPs arrive");
    assert!(s.battery_volts > 9.0 && s.battery_volts < 16.0, "{s:?}");
}

#[test]
fn real_evid30_moves_and_reports() {
    let addr = port("SOFTVISION_VISCA_PORT");
    let mut cam = Evid30::open(&addr).expect("opens the camera");
    cam.pan_tilt_absolute(10.0, 5.0, Some(20.0)).expect("moves");
    let p = cam.position().expect("position");
    assert!(
        (p.pan_deg - 10.0).abs() < 0.5 && (p.tilt_deg - 5.0).abs() < 0.5,
        "{p:?}"
    );
    cam.home().expect("home");
}
