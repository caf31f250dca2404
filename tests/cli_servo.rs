//! `softvision servo`, `softvision servo table` and `softvision tune`, driven as a user would.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "softvision-cli-servo-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn succeeds(out: Output) -> Output {
    assert!(
        out.status.success(),
        "status {:?}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Bad input: exit code 2 and a message naming the problem, nothing on stdout.
fn bad_input(out: Output, mentions: &str) {
    assert_eq!(
        out.status.code(),
        Some(2),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(mentions), "{err}");
    assert!(out.stdout.is_empty());
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn servo_simulates_each_controller_and_motion() {
    let p = succeeds(
        softvision()
            .args(["servo", "--controller", "p", "--motion", "ramp", "--json"])
            .output()
            .unwrap(),
    );
    let v = json(&p);
    // Case I lags a ramp by v·Δt/K: |v| = 20/3 px/s, Δt = 0.25 s, K = 0.15 → 11.1 px.
    let ss = v["metrics"]["steady_state_error_px"].as_f64().unwrap();
    assert!((ss - 11.1).abs() < 0.3, "{ss}");
    assert_eq!(v["response"]["time_s"].as_array().unwrap().len(), 41);
    let f = succeeds(
        softvision()
            .args(["servo", "--motion", "ramp", "--json"])
            .output()
            .unwrap(),
    );
    assert!(
        json(&f)["metrics"]["steady_state_error_px"]
            .as_f64()
            .unwrap()
            < 0.05
    );
    for motion in ["step", "sine", "random"] {
        let out = succeeds(
            softvision()
                .args(["servo", "--motion", motion])
                .output()
                .unwrap(),
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains(&format!("fuzzy on {motion}")), "{text}");
    }
    let dir = temp_dir("plot");
    let png = dir.join("step.png");
    succeeds(
        softvision()
            .args(["servo", "--plot"])
            .arg(&png)
            .output()
            .unwrap(),
    );
    assert!(image::open(&png).unwrap().width() > 100);
}

#[test]
fn table_reproduces_the_qualitative_result_and_writes_its_files() {
    let dir = temp_dir("table");
    let out = succeeds(
        softvision()
            .args(["servo", "table", "--json", "--out"])
            .arg(&dir)
            .output()
            .unwrap(),
    );
    let v = json(&out);
    let get = |row: &str, col: &str| v[row][col].as_f64().unwrap();
    for col in [
        "step_max_error_px",
        "step_settling_time_s",
        "ramp_max_error_px",
        "ramp_steady_state_error_px",
    ] {
        assert!(get("fuzzy", col) < get("proportional", col), "{col}");
    }
    assert!(get("ga_rules", "step_max_error_px") < get("fuzzy", "step_max_error_px"));
    assert!(get("ga_gains", "step_max_error_px") < get("fuzzy", "step_max_error_px"));
    assert!(get("ga_gains", "ramp_steady_state_error_px") < 0.05);
    assert!(v["pid"].is_object() && v["ga_both"].is_object());
    // beyond the paper: rules + gains lowers Case IV's step maximum and is nowhere worse
    assert!(get("ga_both", "step_max_error_px") < get("ga_gains", "step_max_error_px"));
    assert_eq!(v["checks"]["ga_both_never_worse_than_ga_gains"], true);
    assert_eq!(v["training"]["ga_both"]["fitness"], "q_and_max_error");
    assert_eq!(v["training"]["ga_gains"]["fitness"], "q");
    assert!(v["generalisation"]["ga_gains"]["sine"]["q"].is_number());
    assert_eq!(v["paper"]["proportional"]["step_settling_time_s"], 5.25);
    for f in [
        "table3.csv",
        "responses.csv",
        "table3.json",
        "fig17_step.png",
        "fig17_ramp.png",
        "ga_rules.fll",
        "ga_gains.fll",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert!(image::open(dir.join("fig17_step.png")).is_ok());
    // the text table shows the paper's figures beside ours
    let text = succeeds(
        softvision()
            .args(["servo", "table", "--out"])
            .arg(&dir)
            .output()
            .unwrap(),
    );
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("16.40") && text.contains("3.31"), "{text}");
    // a tuned controller written by the table loads back
    succeeds(
        softvision()
            .args(["servo", "--controller"])
            .arg(dir.join("ga_gains.fll"))
            .output()
            .unwrap(),
    );
}

#[test]
fn tune_writes_an_fll_controller_that_servo_reads() {
    let dir = temp_dir("tune");
    let tune_gains = |path: &Path| {
        succeeds(
            softvision()
                .args([
                    "tune",
                    "--case",
                    "gains",
                    "--generations",
                    "5",
                    "--seed",
                    "3",
                    "-o",
                ])
                .arg(path)
                .output()
                .unwrap(),
        )
    };
    let fll = dir.join("gains.fll");
    let text = String::from_utf8(tune_gains(&fll).stdout).unwrap();
    assert!(text.contains("tuned gains"), "{text}");
    let again = dir.join("again.fll");
    tune_gains(&again);
    // seeded: the same file twice
    assert_eq!(
        std::fs::read_to_string(&fll).unwrap(),
        std::fs::read_to_string(&again).unwrap()
    );
    let run = succeeds(
        softvision()
            .args(["servo", "--json", "--controller"])
            .arg(&fll)
            .output()
            .unwrap(),
    );
    assert!(json(&run)["metrics"]["q"].is_number());
}

#[test]
fn tune_predictive_writes_an_fll_with_its_feedforward_that_servo_reads_back() {
    let dir = temp_dir("tune_predictive");
    let fll = dir.join("predictive.fll");
    let out = succeeds(
        softvision()
            .args([
                "tune",
                "--case",
                "predictive",
                "--generations",
                "4",
                "--seed",
                "1",
                "-o",
            ])
            .arg(&fll)
            .output()
            .unwrap(),
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("tuned predictive"), "{text}");
    let saved = std::fs::read_to_string(&fll).unwrap();
    assert!(saved.contains("# geno-fuzzy feedforward:"), "{saved}");
    // the file's controller is the tuned one: its q over the training motions (step + ramp)
    // is the q the tuner printed
    let q = |motion: &str| {
        let run = succeeds(
            softvision()
                .args(["servo", "--json", "--motion", motion, "--controller"])
                .arg(&fll)
                .output()
                .unwrap(),
        );
        let v = json(&run);
        (v["metrics"]["q"].as_f64().unwrap(), v["response"].clone())
    };
    let (step, step_response) = q("step");
    let (ramp, _) = q("ramp");
    let printed = format!("-> {:.3} px", step.hypot(ramp));
    assert!(text.contains(&printed), "{printed} not in {text}");
    // and it loads the same way twice
    assert_eq!(q("step").1, step_response);
}

#[test]
fn bad_input_is_a_clear_error_with_exit_code_2() {
    bad_input(
        softvision()
            .args(["servo", "--motion", "jump"])
            .output()
            .unwrap(),
        "jump",
    );
    bad_input(
        softvision()
            .args(["servo", "--controller", "/nonexistent/c.fll"])
            .output()
            .unwrap(),
        "/nonexistent/c.fll",
    );
    let dir = temp_dir("bad");
    let three = dir.join("three.fll");
    std::fs::write(
        &three,
        "Engine: one\nInputVariable: a\n  range: 0 1\n  term: A Triangle 0 0.5 1\n\
         OutputVariable: y\n  range: 0 1\n  defuzzifier: WeightedAverage\n  default: 0\n  term: Y Constant 1\n\
         RuleBlock: r\n  rule: if a is A then y is Y\n",
    )
    .unwrap();
    bad_input(
        softvision()
            .args(["servo", "--controller"])
            .arg(&three)
            .output()
            .unwrap(),
        "2 inputs",
    );
    let garbage = dir.join("garbage.fll");
    std::fs::write(&garbage, "not fll at all").unwrap();
    bad_input(
        softvision()
            .args(["servo", "--controller"])
            .arg(&garbage)
            .output()
            .unwrap(),
        "garbage.fll",
    );
    // an FLL controller whose rule names a term its variable does not have
    let unknown = dir.join("unknown.fll");
    let paper = geno_fuzzy::FuzzyController::paper(&geno_fuzzy::Scenario::default())
        .unwrap()
        .to_fll()
        .unwrap();
    let (head, tail) = paper.split_once("then Correction is NS").unwrap();
    std::fs::write(&unknown, format!("{head}then Correction is XX{tail}")).unwrap();
    bad_input(
        softvision()
            .args(["servo", "--controller"])
            .arg(&unknown)
            .output()
            .unwrap(),
        "XX",
    );
    for (field, json) in [
        ("plant_time_constant_s", r#"{"plant_time_constant_s": 0}"#),
        ("loop_rate_hz", r#"{"loop_rate_hz": -4}"#),
        ("duration_s", r#"{"duration_s": 0}"#),
    ] {
        let scenario = dir.join(format!("{field}.json"));
        std::fs::write(&scenario, json).unwrap();
        bad_input(
            softvision()
                .args(["servo", "--scenario"])
                .arg(&scenario)
                .output()
                .unwrap(),
            field,
        );
        bad_input(
            softvision()
                .args(["tune", "--case", "gains", "-o"])
                .arg(dir.join("never.fll"))
                .arg("--scenario")
                .arg(&scenario)
                .output()
                .unwrap(),
            field,
        );
    }
    assert!(!dir.join("never.fll").exists());
    let out = dir.join("x.fll");
    bad_input(
        softvision()
            .args(["tune", "--case", "fast", "-o"])
            .arg(&out)
            .output()
            .unwrap(),
        "fast",
    );
    bad_input(
        softvision()
            .args(["tune", "--case", "rules", "--generations", "0", "-o"])
            .arg(&out)
            .output()
            .unwrap(),
        "generations",
    );
    assert!(!out.exists());
}
