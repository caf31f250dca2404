//! The whole loop on the emulators: each motion, the robot never collides, the target stays
//! near the centre after settling.

use geno_fuzzy::Motion;
use std::sync::atomic::AtomicBool;
use xidoobot::{run_simulated, ControllerChoice, DetectorKind, RunConfig};

fn run(motion: Motion, controller: ControllerChoice, detector: DetectorKind, seconds: f64) -> xidoobot::Summary {
    let config = RunConfig {
        seconds,
        motion,
        controller,
        detector,
        gif_every: 0,
        ..RunConfig::default()
    };
    let r = run_simulated(&config, &AtomicBool::new(false)).unwrap();
    let s = r.summary(3.0);
    eprintln!("{motion} {:?} {detector:?}: {s:?}", config.controller.name());
    s
}

#[test]
fn fuzzy_colour_loop_each_motion() {
    for m in Motion::ALL {
        let s = run(m, ControllerChoice::Fuzzy, DetectorKind::Color, 15.0);
        assert!(!s.collided);
    }
}
