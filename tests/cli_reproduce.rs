//! `softvision reproduce --quick`: one report with the paper's results beside ours.

use std::process::Command;

#[test]
fn reproduce_quick_writes_a_report_with_the_papers_figures_beside_ours() {
    let dir = std::env::temp_dir().join(format!("softvision-reproduce-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_softvision"))
        .args(["reproduce", "--quick", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A summary a person reads in ten seconds: a line per result and the report's path.
    assert!(stdout.lines().count() <= 15, "{stdout}");
    assert!(
        stdout.contains("report.html") && !stdout.contains("CircleOptions"),
        "{stdout}"
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "Fig. 6", "Fig. 7", "Table 1", "Fig. 9", "Table 3", "Fig. 17", "XidooBot", "0.194",
        "16.40", "4 px",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.matches("src=\"data:image/").count() >= 6,
        "figures are embedded"
    );
    assert!(
        !html.contains("src=\"tracking/"),
        "no figure is left as a file link"
    );
    std::fs::remove_dir_all(&dir).ok();
}
