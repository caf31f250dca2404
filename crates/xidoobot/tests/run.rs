//! The whole loop on the emulators for a bounded number of steps: after a 3 s settling
//! allowance the ball stays within a stated (measured) pixel error of the image centre, the
//! robot never collides, and a loop killed mid-run leaves the robot stopped by its watchdog.

use geno_fuzzy::Motion;
use std::sync::atomic::{AtomicBool, Ordering};
use xidoobot::devices::Base;
use xidoobot::run::{RunConfig, SimulatedRobot};
use xidoobot::{run_simulated, ControllerChoice, DetectorKind, Summary};

fn run(
    motion: Motion,
    controller: ControllerChoice,
    detector: DetectorKind,
    seconds: f64,
) -> Summary {
    let config = RunConfig {
        seconds,
        motion,
        controller,
        detector,
        gif_every: 0,
        ..RunConfig::default()
    };
    let r = run_simulated(&config, &AtomicBool::new(false)).unwrap();
    assert!(!r.interrupted);
    assert_eq!(r.steps.len(), config.steps() + 1);
    let s = r.summary(3.0);
    eprintln!("{motion} {} {detector:?}: {s:?}", config.controller.name());
    s
}

/// Upper bounds on the true |error| after 3 s, per motion, for Case II with the colour tracker
/// (measured 15 s runs: step 5.5, ramp 3.3, sine 11.1, random 16.0 px max). The step's
/// residual is the EVI-D30's speed step: corrections under half of 3.3 °/s round to "stop".
#[test]
fn fuzzy_controller_with_the_colour_tracker_on_each_motion() {
    for (m, bound) in [
        (Motion::Step, 8.0),
        (Motion::Ramp, 6.0),
        (Motion::Sine, 15.0),
        (Motion::RandomWalk, 20.0),
    ] {
        let s = run(m, ControllerChoice::Fuzzy, DetectorKind::Color, 15.0);
        assert!(!s.collided, "{m}: collided");
        assert_eq!(s.found, s.steps, "{m}: the tracker lost the ball");
        assert!(s.max_truth_error_after_settle_px <= bound, "{m}: {s:?}");
    }
}

#[test]
fn proportional_controller_lags_the_ramp_more_than_the_fuzzy_one() {
    let p = run(
        Motion::Ramp,
        ControllerChoice::Proportional,
        DetectorKind::Color,
        15.0,
    );
    let f = run(
        Motion::Ramp,
        ControllerChoice::Fuzzy,
        DetectorKind::Color,
        15.0,
    );
    assert!(!p.collided && !f.collided);
    assert!(
        p.mean_truth_error_after_settle_px > f.mean_truth_error_after_settle_px,
        "proportional {p:?} fuzzy {f:?}"
    );
}

#[test]
fn raising_the_stop_flag_ends_the_run_with_the_devices_stopped() {
    let stop = AtomicBool::new(true);
    let config = RunConfig {
        seconds: 5.0,
        gif_every: 0,
        ..RunConfig::default()
    };
    let r = run_simulated(&config, &stop).unwrap();
    assert!(r.interrupted);
    assert!(r.steps.is_empty());
    stop.store(false, Ordering::SeqCst);
}

#[test]
fn a_killed_loop_leaves_the_robot_stopped_within_its_watchdog() {
    let robot = SimulatedRobot::new(&Default::default()).unwrap();
    let SimulatedRobot {
        mut base,
        robot_wire,
        ..
    } = robot;
    base.drive(200.0, 10.0).unwrap();
    let clock = robot_wire.clock();
    for k in 1..=10 {
        clock.advance_to(f64::from(k) * 0.1);
        robot_wire.pump();
    }
    let moving = robot_wire.with_device(|r| r.truth());
    assert!(
        moving.velocity_mm_s > 100.0 && moving.rotational_velocity_deg_s > 5.0,
        "{moving:?}"
    );
    // The loop dies here: no stop, no further command.
    drop(base);
    let watchdog = robot_io::sim::EmulatorConfig::default().watchdog_ms;
    let deadline = 1.0 + f64::from(watchdog) / 1000.0 + 0.5;
    let mut t = 1.0;
    while t < deadline {
        t += 0.1;
        clock.advance_to(t);
        robot_wire.pump();
    }
    let after = robot_wire.with_device(|r| r.truth());
    assert_eq!(after.velocity_mm_s, 0.0, "{after:?}");
    assert_eq!(after.rotational_velocity_deg_s, 0.0, "{after:?}");
    assert!(after.watchdog_trips >= 1);
}

/// The same loop with §4.5's detector, the Monte Carlo Hausdorff matcher on the edges of the
/// ball-coloured regions, searched around the last sighting. Measured 15 s runs, true |error|
/// after 3 s: step 0.6, ramp 3.6, sine 13.5, random 15.5 px max (on the grey frame's edges
/// it locked onto bricks and landmarks: 78–260 px). Bounds as the colour tracker's, the sine's
/// raised for its 13.5.
#[test]
fn fuzzy_controller_with_the_hausdorff_matcher_on_each_motion() {
    for (m, bound) in [
        (Motion::Step, 8.0),
        (Motion::Ramp, 6.0),
        (Motion::Sine, 18.0),
        (Motion::RandomWalk, 20.0),
    ] {
        let s = run(m, ControllerChoice::Fuzzy, DetectorKind::Hausdorff, 15.0);
        assert!(!s.collided, "{m}: collided");
        assert_eq!(s.found, s.steps, "{m}: the matcher lost the ball");
        assert!(s.max_truth_error_after_settle_px <= bound, "{m}: {s:?}");
    }
}

/// The ramp runs below the floor's horizon at the ball's distance after ~17 s: the ball must
/// roll toward the robot on the floor and stay in sight, not sink out of it (it was lost at
/// 25.75 s, the tracker centring the visible cap 17 px above the true centre).
#[test]
fn the_ramp_past_the_floors_horizon_keeps_the_ball_in_sight() {
    let s = run(
        Motion::Ramp,
        ControllerChoice::Fuzzy,
        DetectorKind::Color,
        30.0,
    );
    assert!(!s.collided);
    assert_eq!(s.found, s.steps, "{s:?}");
    assert!(s.max_truth_error_after_settle_px <= 8.0, "{s:?}");
}
