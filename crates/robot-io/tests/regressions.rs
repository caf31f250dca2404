//! Inputs that once crashed (or nearly) a decoder, replayed through every decoder.
//!
//! The soak binary writes any panicking input to `tests/regressions/` as a `.bin` file; this
//! test replays every file there, so a fixed crash stays fixed.

use robot_io::fuzz_harness::exercise;

#[test]
fn regression_inputs_do_not_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("tests/regressions exists") {
        let path = entry.expect("readable entry").path();
        if path.extension().is_some_and(|e| e == "bin") {
            let bytes = std::fs::read(&path).expect("readable regression input");
            let _ = exercise(&bytes);
            n += 1;
        }
    }
    assert!(n > 0, "no regression inputs found in {}", dir.display());
}
