//! `softvision reproduce`: the paper's experiments, on built-in synthetic scenes, in one command,
//! written as one report (`report.md` and a self-contained `report.html`) with the paper's figures
//! beside ours.
//!
//! Each experiment lives in its system's library (`fuzzy_color::experiments`,
//! `ga_circle::experiments`, `geno_fuzzy::experiments`, `xidoobot`) and writes its tables and
//! figures into its own subdirectory through the subcommand that shows it; this module runs them in
//! the paper's order, turns their results into report sections ([`super::report`]) and prints a
//! summary a person reads in ten seconds.

use super::output::{errln, outln};
use super::report::{Figure, Report, Section};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which of the paper's systems to reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum System {
    /// Every experiment below, in the paper's order.
    All,
    /// §2: the fuzzy colour tracker on the generated red-ball sequence (Figs. 6 and 7).
    Tracking,
    /// §3: Table 1, Fig. 9 and the harder circle sets (sub-pixel, noise, occlusion, several, clutter).
    Circles,
    /// §4: Table 3 and Fig. 17, the four controllers and the beyond-paper rows.
    Servo,
    /// §4.5: the XidooBot closed loop on the emulators.
    Xidoobot,
}

/// Arguments of `softvision reproduce`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Which experiments to run.
    #[arg(value_enum, default_value = "all")]
    system: System,
    /// Output directory for the report and its CSV, Markdown and PNG results (created).
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// A few seeds per experiment instead of the paper's 100 runs: a smoke run in seconds.
    #[arg(long)]
    quick: bool,
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let want = |s| args.system == System::All || args.system == s;
    let started = Instant::now();
    let steps: Vec<(&str, Step)> = [
        (
            System::Tracking,
            "§2 fuzzy colour tracking",
            tracking as Step,
        ),
        (System::Circles, "§3 GA circle detection", circles as Step),
        (System::Servo, "§4 geno-fuzzy servoing", servo as Step),
        (System::Xidoobot, "§4.5 XidooBot", xidoobot as Step),
    ]
    .into_iter()
    .filter(|(system, _, _)| want(*system))
    .map(|(_, name, step)| (name, step))
    .collect();

    let bar = ProgressBar::new(steps.len() as u64).with_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let command = format!(
        "softvision reproduce{}{}",
        match args.system {
            System::All => "",
            System::Tracking => " tracking",
            System::Circles => " circles",
            System::Servo => " servo",
            System::Xidoobot => " xidoobot",
        },
        if args.quick { " --quick" } else { "" }
    );
    let mut report = Report {
        preamble: format!(
            "Made by `{command}` on built-in, seeded scenes; every number below was measured in \
             this run. Each section quotes the paper first, then shows ours beside it; the CSV and \
             PNG files it names are in this directory.{}",
            if args.quick {
                " `--quick` runs a few seeds per experiment: a smoke run, not the paper's 100 runs."
            } else {
                ""
            }
        ),
        sections: Vec::new(),
    };
    for (name, step) in steps {
        bar.set_message(name);
        report.sections.extend(step(&args.out, args.quick)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let html = report.write(&args.out)?;

    outln!(
        "softvision reproduce{}: {} results in {:.1} s",
        if args.quick { " --quick" } else { "" },
        report.sections.len(),
        started.elapsed().as_secs_f64()
    )?;
    for s in &report.sections {
        if !s.summary.is_empty() {
            outln!("  {:<34} {}", short(&s.heading), s.summary)?;
        }
    }
    outln!("report: {}", html.display())?;
    outln!("        {}", args.out.join("report.md").display())?;
    Ok(())
}

type Step = fn(&Path, bool) -> anyhow::Result<Vec<Section>>;

/// The heading up to its colon: "Table 1: circles …" → "Table 1".
fn short(heading: &str) -> &str {
    heading.split(':').next().unwrap_or(heading)
}

fn read(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// A figure under the report's directory, if the experiment wrote it.
fn figure(out: &Path, rel: &str, caption: &str) -> Option<Figure> {
    out.join(rel).exists().then(|| Figure {
        path: rel.into(),
        caption: caption.into(),
    })
}

/// The Markdown an experiment wrote, without its own top-level title (the section has one).
fn body_of(md: &str) -> String {
    md.lines()
        .skip_while(|l| l.starts_with("# ") || l.trim().is_empty())
        .collect::<Vec<_>>()
        .join("\n")
}

fn tracking(out: &Path, quick: bool) -> anyhow::Result<Vec<Section>> {
    let dir = out.join("tracking");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    errln!("== §2 fuzzy colour tracking → {}", dir.display());
    super::output::quietly(|| super::track::reproduce(&dir, quick))?;
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.join("summary.json"))?)
        .context("tracking/summary.json is not JSON")?;
    let num = |who: &str, key: &str| summary[who][key].as_f64().unwrap_or(f64::NAN);
    let (a_mean, a_max, a_lost) = (
        num("adaptive", "mean_error_px"),
        num("adaptive", "max_error_px"),
        num("adaptive", "frames_lost"),
    );
    let (f_mean, f_max, f_lost) = (
        num("fixed", "mean_error_px"),
        num("fixed", "max_error_px"),
        num("fixed", "frames_lost"),
    );
    let body = format!(
        "A red ball goes once round a circular path over a textured background under a light that \
         dims, brightens, shifts colour and drops suddenly; {} frames of {}×{} px, ground truth per \
         frame. The model is fitted on the first frame; the tracker runs with its defaults.\n\n\
         | tracker | mean error (px) | max error (px) | frames lost | paper |\n\
         |---|---|---|---|---|\n\
         | adaptive (eqs. 9–11) | {a_mean:.2} | {a_max:.2} | {a_lost} | max error ≤ 4 px (Fig. 6) |\n\
         | fixed model (γ = 0) | {f_mean:.2} | {f_max:.2} | {f_lost} | — |\n",
        summary["frames"],
        summary["width"],
        summary["height"],
    );
    let holds = a_max <= 4.0 && a_lost == 0.0;
    Ok(vec![Section {
        heading: "Fig. 6 and Fig. 7: fuzzy colour tracking under changing light (§2.3)".into(),
        paper: "\"We observe that maximum error is between 4 pixels\" (Fig. 6), and the number of \
                pixels detected shows a transient between frames 30 and 40 caused by the colour \
                adaptation (Fig. 7)."
            .into(),
        body,
        figures: [
            figure(
                out,
                "tracking/fig6_position_error.png",
                "Fig. 6 reproduced: position error per frame, adaptive and fixed model; the paper's bound is 4 px.",
            ),
            figure(
                out,
                "tracking/fig7_pixels_detected.png",
                "Fig. 7 reproduced: pixels in the α-cut region per frame.",
            ),
        ]
        .into_iter()
        .flatten()
        .collect(),
        differences: vec![
            "The paper's sequence came from an OpenGL simulator we do not have; ours is generated \
             (shading, texture, a wall of the ball's hue, a sudden cloud), so the frame-by-frame \
             curves differ while the claim — error within 4 px — is what is checked."
                .into(),
        ],
        summary: format!(
            "adaptive mean {a_mean:.2} px, max {a_max:.2} px ({}: paper ≤ 4 px)",
            if holds { "holds" } else { "DOES NOT hold" }
        ),
    }])
}

fn circles(out: &Path, quick: bool) -> anyhow::Result<Vec<Section>> {
    let dir = out.join("circles");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    errln!("== §3 GA circle detection → {}", dir.display());
    let results = super::output::quietly(|| super::circles::reproduce(&dir, quick))?;
    let t1 = &results.table1;
    let worst = t1.all.max_error.iter().fold(0f32, |a, &b| a.max(b));
    let mut sections = vec![Section {
        heading: "Table 1: circles on synthetic images with one circle (§3.2)".into(),
        paper:
            "Ten synthetic grey images with one circle each, 100 runs per image: \"our algorithm \
                detects the circle parameters with sub-pixellic accuracy (lower than 0.194 pixels \
                for the center coordinates and radius length)\"; about 5 ms per image."
                .into(),
        body: body_of(&read(&dir.join("table1.md"))?),
        figures: [
            figure(
                out,
                &format!("circles/{}", super::circles::TABLE1_CONTACT_SHEET),
                "All ten Table 1 images with the detected circle of seed 0 (red, with its score) \
                 over the truth (green), each captioned with its |e_x| / |e_y| / |e_r|.",
            ),
            figure(
                out,
                "circles/table1_overlay.png",
                "Table 1, image 1: detected circle (red) over the truth (green).",
            ),
        ]
        .into_iter()
        .flatten()
        .collect(),
        differences: vec![
            "The paper's ten images are not published; ours use its ten (x, y, r) on 256 × 256 \
             anti-aliased discs, so the per-image errors differ while the bound (0.194 px) is \
             what is checked."
                .into(),
            "Times are this machine's, single thread; the paper's 5 ms came from a 2007 PC.".into(),
        ],
        summary: format!(
            "{}/{} runs within {} px, largest error {worst:.3} px ({}: paper < {} px)",
            t1.all.detected,
            t1.all.runs,
            ga_circle::experiments::TABLE1_TOLERANCE,
            if t1.within_paper_bound() {
                "holds"
            } else {
                "DOES NOT hold"
            },
            t1.paper_max_error_px,
        ),
    }];
    let exponent = results.fig9.growth_exponent;
    sections.push(Section {
        heading: "Fig. 9: detection time against radius (§3.2)".into(),
        paper:
            "\"time seems to grow at a quadratic rate with respect to the radius of the circle\"."
                .into(),
        body: format!(
            "Median time of `detect` on one centred disc per radius (`circles/fig9.csv`, \
             `ga_circle::experiments::fig9`). \
             A least-squares line through log(time) against log(radius) has slope {exponent:.2} \
             (2 would be the paper's quadratic growth)."
        ),
        figures: figure(
            out,
            "circles/fig9.png",
            "Fig. 9 reproduced: median detection time against radius.",
        )
        .into_iter()
        .collect(),
        differences: vec![format!(
            "Time grows as radius^{exponent:.2} here against the paper's \"quadratic rate\". The \
             paper does not say how its number of circumference samples N_s or its GA budget \
             changed with the radius; ours are the detector's defaults for every radius, and each \
             call also pays for edge extraction over the whole image, which does not depend on \
             the radius."
        )],
        summary: format!("time ∝ radius^{exponent:.2} (paper: about quadratic)"),
    });
    let mut beyond = String::new();
    let mut figures = Vec::new();
    for name in [
        "benchmark",
        "subpixel",
        "noise20",
        "noise40",
        "occlusion40",
        "multi5",
        "clutter20",
    ] {
        let path = dir.join(format!("{name}.md"));
        if path.exists() {
            beyond.push_str(&format!("### {name}\n\n{}\n\n", body_of(&read(&path)?)));
        }
        if let Some(f) = figure(
            out,
            &format!("circles/{name}_overlay.png"),
            &format!("{name}: detected circles (red) over the truth (green)."),
        ) {
            figures.push(f);
        }
    }
    sections.push(Section {
        heading: "Beyond the paper: harder circle sets with the detector's defaults".into(),
        paper: "The paper claims detection \"even when the circular object has a significative \
                occluded portion\" and on real images, without numbers."
            .into(),
        body: beyond,
        figures,
        differences: Vec::new(),
        summary: "noise, occlusion, clutter, several circles: see report".into(),
    });
    Ok(sections)
}

fn servo(out: &Path, _quick: bool) -> anyhow::Result<Vec<Section>> {
    let dir = out.join("servo");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    errln!("== §4 geno-fuzzy servoing → {}", dir.display());
    // Table 3 is one seeded GA budget either way; `--quick` does not shorten it (it takes
    // seconds), so quick and full reports show the same table.
    let report = geno_fuzzy::experiments::table3(0)?;
    super::servo::write_files(&dir, &report)?;
    let opt = |x: Option<f64>| x.map_or_else(|| "never".to_string(), |v| format!("{v:.2}"));
    let mut body = String::from(
        "Step and ramp inputs in our documented scenario (`servo/table3.json` holds it, with every \
         constant and its reason in `geno_fuzzy`'s docs). Ours first, the paper's in brackets.\n\n\
         | controller | step max error (px) | settling time (s) | ramp max error (px) | ramp steady-state error (px) |\n\
         |---|---|---|---|---|\n",
    );
    for (key, label, row) in report.rows() {
        let paper = report.paper.get(key);
        let p = |f: fn(&geno_fuzzy::experiments::PaperRow) -> f64| {
            paper.map_or(String::new(), |r| format!(" ({:.2})", f(r)))
        };
        body.push_str(&format!(
            "| {label} | {:.2}{} | {}{} | {:.2}{} | {:.3}{} |\n",
            row.step_max_error_px,
            p(|r| r.step_max_error_px),
            opt(row.step_settling_time_s),
            p(|r| r.step_settling_time_s),
            row.ramp_max_error_px,
            p(|r| r.ramp_max_error_px),
            row.ramp_steady_state_error_px,
            p(|r| r.ramp_steady_state_error_px),
        ));
    }
    let c = &report.checks;
    let claims = [
        (
            "the fuzzy controller beats the proportional one on every metric",
            c.fuzzy_beats_proportional_on_every_metric,
        ),
        (
            "Case III beats the hand-tuned fuzzy controller on step maximum error",
            c.ga_rules_beats_fuzzy_on_step_max_error,
        ),
        (
            "Case IV beats the hand-tuned fuzzy controller on step maximum error",
            c.ga_gains_beats_fuzzy_on_step_max_error,
        ),
        (
            "Case IV drives the ramp steady-state error to ≈ 0",
            c.ga_gains_ramp_steady_state_error_near_zero,
        ),
        (
            "Case III tuned on the step alone degrades on the ramp",
            c.ga_rules_step_only_degrades_on_ramp,
        ),
    ];
    let beyond = [
        (
            "the predictive row beats Case IV on all four metrics",
            c.ga_predictive_beats_ga_gains_on_every_metric,
        ),
        (
            "the predictive row is no worse than Case IV on the noisy step, noisy ramp and \
             random walk (q)",
            c.ga_predictive_no_worse_than_ga_gains_under_noise,
        ),
    ];
    for (title, list) in [
        (
            "The paper's qualitative result, checked in our simulation",
            &claims[..],
        ),
        ("Beyond the paper, checked the same way", &beyond[..]),
    ] {
        body.push_str(&format!("\n**{title}:**\n\n"));
        for &(claim, ok) in list {
            let verdict = if ok {
                "✔ holds:"
            } else {
                "✘ does not hold:"
            };
            body.push_str(&format!("- {verdict} {claim}\n"));
        }
    }
    let held = claims.iter().filter(|(_, ok)| *ok).count();
    Ok(vec![Section {
        heading: "Table 3 and Fig. 17: geno-fuzzy visual servoing (§4.5)".into(),
        paper: "Table 3: Case I proportional 16.40 px / 5.25 s / 11.12 px / 11.12 px; Case II fuzzy \
                12.00 / 1.50 / 0.18 / 0.17; Case III rule base adaptation 4.48 / 2.00 / 0.22 / 0.01; \
                Case IV data base adaptation 3.31 / 1.50 / 0.16 / 0.00 (step maximum error, settling \
                time, ramp maximum error, ramp steady-state error)."
            .into(),
        body,
        figures: [
            figure(out, "servo/fig17_step.png", "Fig. 17 (a), (b) reproduced: error response to a step."),
            figure(out, "servo/fig17_ramp.png", "Fig. 17 (c), (d) reproduced: error response to a ramp."),
        ]
        .into_iter()
        .flatten()
        .collect(),
        differences: report.notes.clone(),
        summary: format!("{held}/{} of the paper's claims hold", claims.len()),
    }])
}

fn xidoobot(out: &Path, quick: bool) -> anyhow::Result<Vec<Section>> {
    let dir = out.join("xidoobot");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    errln!("== §4.5 XidooBot closed loop → {}", dir.display());
    let config = xidoobot::RunConfig {
        seconds: if quick { 15.0 } else { 60.0 },
        gif_every: if quick { 2 } else { 1 },
        ..xidoobot::RunConfig::default()
    };
    config.validate()?;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let run = xidoobot::run_simulated(&config, &stop)?;
    let summary = run.summary(3.0);
    xidoobot::report::write_all(&run, &summary, config.loop_rate_hz, &dir)?;
    let body = format!(
        "The three systems as one robot, over the real byte protocols: frames rendered from the \
         emulated EVI-D30's pan, tilt and zoom on the emulated P3-AT → the fuzzy colour tracker → \
         the Case II fuzzy controller → VISCA pan/tilt speed commands; the base follows over ARCOS. \
         {:.0} s of simulated time at {} Hz, the ball on a {} path.\n\n\
         | after {:.0} s | mean |error| (px) | max |error| (px) |\n|---|---|---|\n\
         | measured by the tracker | {:.2} | {:.2} |\n\
         | true (emulators' ground truth) | {:.2} | {:.2} |\n\n\
         Target found in {} of {} frames; collided with a wall: {}; median step {:.1} ms.",
        config.seconds,
        config.loop_rate_hz,
        run.motion,
        summary.settle_s,
        summary.mean_error_after_settle_px,
        summary.max_error_after_settle_px,
        summary.mean_truth_error_after_settle_px,
        summary.max_truth_error_after_settle_px,
        summary.found,
        summary.steps,
        if summary.collided { "yes" } else { "no" },
        summary.median_step_us / 1000.0,
    );
    Ok(vec![Section {
        heading: "XidooBot: the closed loop on the robot (§4.5, functional performance evaluation)".into(),
        paper: "\"We have tested our fuzzy visual servocontroller on a real time robotic platform. We \
                aim to center an object in the image acquired by the vision system of a robot.\" The \
                paper gives no figures for it beyond a frame rate of about 10 frames/s."
            .into(),
        body,
        figures: [
            figure(out, "xidoobot/pixel_error.png", "Pixel error over time, beside Table 3's figure for the same controller."),
            figure(out, "xidoobot/camera.gif", "The camera's view with the track drawn."),
        ]
        .into_iter()
        .flatten()
        .collect(),
        differences: vec![
            "No hardware here: the run is on the emulators and a rendered room (the same code runs \
             on a P3-AT and an EVI-D30 with `softvision xidoobot --camera PORT --robot PORT`)."
                .into(),
        ],
        summary: format!(
            "mean |error| {:.1} px after {:.0} s, {} of {} frames found",
            summary.mean_error_after_settle_px, summary.settle_s, summary.found, summary.steps
        ),
    }])
}
