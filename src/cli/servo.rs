//! `softvision servo …` (simulate one controller, or reproduce Table 3) and `softvision tune …`
//! (GA-tune a fuzzy controller into an FLL file). Everything here formats what `geno_fuzzy`
//! computes.

use super::output::{errln, out, outln};
use super::BadInput;
use anyhow::Context;
use geno_fuzzy::experiments::{self, Table3Report};
use geno_fuzzy::{
    metrics, simulate, Case, Controller, FuzzyController, Motion, Proportional, Response, Scenario,
    TuneConfig,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};

/// Arguments of `softvision servo`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct Args {
    #[command(subcommand)]
    command: Option<ServoCommand>,
    /// The controller: `p` (Case I, K = 0.15), `fuzzy` (Case II, Table 2) or an FLL file
    /// (e.g. one written by `softvision tune`).
    #[arg(long, default_value = "fuzzy")]
    controller: String,
    /// The target's motion: step, ramp, sine or random.
    #[arg(long, default_value = "step")]
    motion: String,
    /// Write a plot of the error response (pixels against seconds) to this PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// A scenario JSON file (fields not named keep their defaults); default: the documented one.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Print the metrics and every sample as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Subcommand)]
enum ServoCommand {
    /// Reproduce Table 3 beside the paper's figures; write CSV and the Fig. 17 plots.
    Table(TableArgs),
}

/// Arguments of `softvision servo table`.
#[derive(Debug, clap::Args)]
struct TableArgs {
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Output directory for table3.csv, responses.csv, fig17_step.png, fig17_ramp.png and the
    /// tuned controllers' FLL files (created).
    #[arg(long, default_value = "out/servo")]
    out: PathBuf,
    /// Seed of the GA runs.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Arguments of `softvision tune`.
#[derive(Debug, clap::Args)]
pub(crate) struct TuneArgs {
    /// What the GA tunes: rules (Case III), gains (Case IV), both, or predictive (Error sets,
    /// rules, gains and a camera-model feed-forward).
    #[arg(long)]
    case: String,
    /// Generations (the initial one included).
    #[arg(long, default_value_t = 100)]
    generations: usize,
    /// Individuals per generation.
    #[arg(long, default_value_t = 50)]
    population: usize,
    /// Seed of the GA.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A scenario JSON file; default: the documented one.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// With `--case predictive`: also re-tune the feed-forward on noisy step, ramp and random
    /// walk runs of this measurement noise (px), for a controller that holds up under noise.
    #[arg(long, value_name = "PX")]
    training_noise: Option<f64>,
    /// Where to write the tuned controller (FLL).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
}

/// Bad input (a bad flag value, an unreadable scenario or controller file): `main` prints it and
/// exits 2, as clap does for a bad flag.
fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

fn load_scenario(path: Option<&Path>) -> anyhow::Result<Scenario> {
    let Some(path) = path else {
        return Ok(Scenario::default());
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("cannot read {}: {e}", path.display())))?;
    Scenario::from_json(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
}

fn load_controller(spec: &str, scenario: &Scenario) -> anyhow::Result<Box<dyn Controller>> {
    Ok(match spec {
        "p" | "proportional" => Box::new(Proportional::paper()),
        "fuzzy" => Box::new(FuzzyController::paper(scenario).map_err(bad)?),
        path => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                bad(format!(
                    "--controller {path}: not p, fuzzy or a readable FLL file ({e})"
                ))
            })?;
            Box::new(FuzzyController::from_fll(&text).map_err(|e| bad(format!("{path}: {e}")))?)
        }
    })
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    if let Some(ServoCommand::Table(t)) = args.command {
        return table(t);
    }
    let scenario = load_scenario(args.scenario.as_deref())?;
    let motion: Motion = args.motion.parse().map_err(bad)?;
    let mut controller = load_controller(&args.controller, &scenario)?;
    let response = simulate(controller.as_mut(), motion, &scenario).map_err(bad)?;
    let m = metrics(&response, &scenario);
    if let Some(path) = &args.plot {
        let label = format!("{} on {motion}", args.controller);
        plot(
            path,
            &format!("Error response: {label}"),
            &[(label.clone(), &response, (200, 30, 40))],
        )?;
    }
    if args.json {
        let v = serde_json::json!({"metrics": m, "response": response, "scenario": scenario});
        outln!("{v:#}")?;
        return Ok(());
    }
    outln!("{} on {motion}: max error {:.3} px (from t = Δt), settling time {}, steady-state error {:.4} px, q = {:.3} px{}",
        args.controller,
        m.max_error_px,
        m.settling_time_s
            .map_or("never".to_string(), |t| format!("{t:.2} s")),
        m.steady_state_error_px,
        m.q,
        m.lost_at_s
            .map_or(String::new(), |t| format!(", target lost at {t:.2} s")),
    )?;
    Ok(())
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("never".into(), |v| format!("{v:.2}"))
}

fn table(args: TableArgs) -> anyhow::Result<()> {
    let report = experiments::table3(args.seed)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    write_files(&args.out, &report)?;
    if args.json {
        outln!("{}", report.to_json())?;
        return Ok(());
    }
    outln!("Table 3 in our scenario (ours | paper). Step: max error px, settling s; ramp: max error px, steady-state px."
    )?;
    outln!(
        "{:<38} {:>17} {:>15} {:>15} {:>15}",
        "controller",
        "step max",
        "settling",
        "ramp max",
        "ramp ss"
    )?;
    for (key, label, row) in report.rows() {
        let paper = report.paper.get(key);
        let p = |f: fn(&experiments::PaperRow) -> f64| {
            paper.map_or("     ".to_string(), |r| format!("{:>5.2}", f(r)))
        };
        outln!(
            "{:<38} {:>8.2} | {} {:>6} | {} {:>6.2} | {} {:>6.3} | {}",
            label,
            row.step_max_error_px,
            p(|r| r.step_max_error_px),
            fmt_opt(row.step_settling_time_s),
            p(|r| r.step_settling_time_s),
            row.ramp_max_error_px,
            p(|r| r.ramp_max_error_px),
            row.ramp_steady_state_error_px,
            p(|r| r.ramp_steady_state_error_px),
        )?;
    }
    let c = &report.checks;
    outln!("\nThe qualitative result:")?;
    for (claim, ok) in [
        (
            "fuzzy beats proportional on every metric",
            c.fuzzy_beats_proportional_on_every_metric,
        ),
        (
            "Case III beats the hand-tuned fuzzy on step max error",
            c.ga_rules_beats_fuzzy_on_step_max_error,
        ),
        (
            "Case IV beats the hand-tuned fuzzy on step max error",
            c.ga_gains_beats_fuzzy_on_step_max_error,
        ),
        (
            "Case IV's ramp steady-state error is ≈ 0 (< 0.05 px)",
            c.ga_gains_ramp_steady_state_error_near_zero,
        ),
        (
            "Case III trained on the step alone is worse on the ramp",
            c.ga_rules_step_only_degrades_on_ramp,
        ),
        (
            "rules + gains is nowhere worse than Case IV",
            c.ga_both_never_worse_than_ga_gains,
        ),
        (
            "rules + gains beats Case IV on all four metrics",
            c.ga_both_beats_ga_gains_on_every_metric,
        ),
        (
            "predictive (sets + rules + gains + camera-model FF) beats Case IV on all four metrics",
            c.ga_predictive_beats_ga_gains_on_every_metric,
        ),
        (
            "predictive is no worse than Case IV on the noisy step, noisy ramp and random walk (q)",
            c.ga_predictive_no_worse_than_ga_gains_under_noise,
        ),
    ] {
        outln!("  [{}] {claim}", if ok { "yes" } else { "NO" })?;
    }
    let vs: Vec<String> = c
        .ga_both_vs_ga_gains
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    outln!("  rules + gains against Case IV: {}", vs.join(", "))?;
    let pv: Vec<String> = c
        .ga_predictive_vs_ga_gains
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    outln!("  predictive against Case IV: {}", pv.join(", "))?;
    outln!("\nGA budget (seed {}):", report.tune_config.seed)?;
    for (key, t) in &report.training {
        outln!(
            "  {key:<20} {} × {} ({} evaluations) on {}, minimising {}: q {:.3} -> {:.3} px",
            t.population,
            t.generations,
            t.evaluations,
            t.motions
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(" + "),
            t.fitness.name(),
            t.initial_q,
            t.q,
        )?;
    }
    outln!("\nGeneralisation: q (px) per motion (* = trained on it)")?;
    let motions: Vec<&String> = report
        .generalisation
        .values()
        .next()
        .map(|m| m.keys().collect())
        .unwrap_or_default();
    out!("{:<20}", "controller")?;
    for m in &motions {
        out!(" {m:>14}")?;
    }
    outln!()?;
    for (key, _, _) in report.rows() {
        let Some(per) = report.generalisation.get(key) else {
            continue;
        };
        out!("{key:<20}")?;
        for m in &motions {
            let g = &per[*m];
            let mark = if g.trained { "*" } else { " " };
            out!(" {:>13.2}{mark}", g.q)?;
        }
        outln!()?;
    }
    outln!("\nWhy our figures differ from the paper's:")?;
    for n in &report.notes {
        outln!("  - {n}")?;
    }
    outln!("\nFiles in {}", args.out.display())?;
    Ok(())
}

pub(crate) fn write_files(dir: &Path, report: &Table3Report) -> anyhow::Result<()> {
    let write = |name: &str, text: String| -> anyhow::Result<()> {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))
    };
    let mut csv = String::from(
        "controller,step_max_error_px,step_settling_time_s,ramp_max_error_px,ramp_steady_state_error_px,step_q,ramp_q,paper_step_max_error_px,paper_step_settling_time_s,paper_ramp_max_error_px,paper_ramp_steady_state_error_px\n",
    );
    for (key, _, r) in report.rows() {
        let paper = report.paper.get(key).map_or(",,,".to_string(), |p| {
            format!(
                "{},{},{},{}",
                p.step_max_error_px,
                p.step_settling_time_s,
                p.ramp_max_error_px,
                p.ramp_steady_state_error_px
            )
        });
        csv += &format!(
            "{key},{},{},{},{},{},{},{paper}\n",
            r.step_max_error_px,
            r.step_settling_time_s
                .map_or(String::new(), |t| t.to_string()),
            r.ramp_max_error_px,
            r.ramp_steady_state_error_px,
            r.step_q,
            r.ramp_q
        );
    }
    write("table3.csv", csv)?;
    let mut series = String::from(
        "controller,motion,time_s,error_x_px,error_y_px,command_pan_deg_s,command_tilt_deg_s\n",
    );
    for (key, step, ramp) in &report.runs {
        for r in [step, ramp] {
            for k in 0..r.time_s.len() {
                series += &format!(
                    "{key},{},{},{},{},{},{}\n",
                    r.motion,
                    r.time_s[k],
                    r.error_px[k][0],
                    r.error_px[k][1],
                    r.command_deg_s[k][0],
                    r.command_deg_s[k][1]
                );
            }
        }
    }
    write("responses.csv", series)?;
    for (key, c) in &report.tuned {
        match c.to_fll() {
            Ok(text) => write(&format!("{key}.fll"), text)?,
            Err(e) => errln!("softvision: not writing {key}.fll: {e}"),
        }
    }
    write("table3.json", report.to_json() + "\n")?;
    let colours = [
        (40, 40, 40),
        (60, 60, 200),
        (200, 30, 40),
        (30, 150, 60),
        (200, 120, 0),
        (140, 40, 160),
        (0, 150, 170),
    ];
    for (i, name) in ["step", "ramp"].iter().enumerate() {
        let series: Vec<(String, &Response, (u8, u8, u8))> = report
            .runs
            .iter()
            .zip(colours)
            .map(|((key, s, r), c)| (key.clone(), if i == 0 { s } else { r }, c))
            .collect();
        plot(
            &dir.join(format!("fig17_{name}.png")),
            &format!("Error response to a {name} input (Fig. 17)"),
            &series,
        )?;
    }
    Ok(())
}

/// Plots |e| (pixels) against time for each response.
fn plot(
    path: &Path,
    title: &str,
    series: &[(String, &Response, (u8, u8, u8))],
) -> anyhow::Result<()> {
    let panel = series.iter().fold(
        chart::Panel::new(title, "time (s)", "|error| (px)"),
        |panel, (name, r, color)| {
            let points = r
                .time_s
                .iter()
                .zip(&r.error_px)
                .map(|(&t, e)| (t, e[0].hypot(e[1])))
                .collect();
            panel.line(chart::Line::new(name.as_str(), points, *color))
        },
    );
    Ok(chart::draw_png(path, 800, 450, &[panel])?)
}

pub(crate) fn run_tune(args: TuneArgs) -> anyhow::Result<()> {
    let case: Case = args.case.parse().map_err(bad)?;
    if case == Case::Pid {
        return Err(bad(
            "--case pid: a PID is not a fuzzy controller and has no FLL form; use rules, gains, both or predictive",
        ));
    }
    super::check_output_folder("-o", &args.output)?;
    let scenario = load_scenario(args.scenario.as_deref())?;
    let config = TuneConfig {
        population: args.population,
        generations: args.generations,
        seed: args.seed,
        training_noise_px: args.training_noise,
        ..TuneConfig::default()
    };
    let bar =
        ProgressBar::with_draw_target(Some(args.generations as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} generations, best q {msg} px {eta}")
    {
        bar.set_style(style);
    }
    let tuned = geno_fuzzy::tune(case, &scenario, &config, |g| {
        bar.set_message(format!("{:.3}", -g.run_best_fitness));
        bar.inc(1);
    })
    .map_err(bad);
    bar.finish_and_clear();
    let tuned = tuned?;
    let fll = tuned.controller.to_fll()?;
    std::fs::write(&args.output, &fll)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    outln!(
        "tuned {} ({} generations, {} evaluations): q {:.3} px -> {:.3} px on {:?}; wrote {}",
        case.name(),
        tuned.history.len(),
        tuned.evaluations,
        tuned.initial_q,
        tuned.q,
        config.motions.iter().map(|m| m.name()).collect::<Vec<_>>(),
        args.output.display()
    )?;
    let g = tuned.controller.gains();
    outln!(
        "gains: error {:.5}, velocity {:.5}, output {:.5}",
        g.error,
        g.velocity,
        g.output
    )?;
    let ff = tuned.controller.feedforward();
    if ff != geno_fuzzy::Feedforward::NONE {
        outln!(
            "feed-forward: plant compensation {:.5}, velocity lead {:.5}, velocity smoothing {:.5}, \
             error integral {:.5} (saved as a comment line)",
            ff.plant_compensation,
            ff.velocity_lead,
            ff.velocity_smoothing,
            ff.error_integral
        )?;
    }
    if let Some(r) = tuned.controller.rules() {
        out!("{r}")?;
    }
    Ok(())
}
