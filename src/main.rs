//! The `softvision` command line: the paper's experiments and the library's tools.
//!
//! Each subcommand lives in its own module under `src/cli/`; this file only wires them up.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cli;

/// Soft-computing robot vision: fuzzy colour tracking, GA circle detection,
/// geno-fuzzy visual servoing, and the robot I/O to run them on a Pioneer P3-AT.
#[derive(Debug, Parser)]
#[command(name = "softvision", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Reproduce the paper's experiments on built-in synthetic scenes (the main job).
    Reproduce(cli::reproduce::Args),
    /// Convert an image to CIELab and print per-channel statistics.
    Lab(cli::lab::Args),
    /// Track a coloured target with the adaptive fuzzy colour tracker (paper section 2):
    /// `track --frames DIR --roi x,y,w,h [--json] [--overlay OUTDIR]`, or `track --synthetic`.
    Track(cli::track::Args),
    /// Detect circles in an image with the genetic algorithm (paper section 3).
    Circles(cli::circles::Args),
    /// Run the paper's circle experiments (Table 1, Fig. 9, harder sets) into an output directory.
    CirclesExperiment(cli::circles::ExperimentArgs),
    /// Emulate a P3-AT (ARCOS) or EVI-D30 (VISCA) on TCP or a pty.
    Emulate(cli::emulate::Args),
    /// Query or drive a Pioneer P3-AT: `robot status ADDR`, `robot drive ADDR --velocity 200`.
    Robot(cli::robot::Args),
    /// Point a Sony EVI-D30: `camera ADDR pan-tilt PAN TILT`, `camera ADDR position`.
    Camera(cli::camera::Args),
    /// Fuzzy engines from FLL/.fis files: `fuzzy eval FILE --input Error=-12`, `fuzzy plot FILE --out DIR`.
    Fuzzy(cli::fuzzy::Args),
    /// Simulate the visual servo (paper section 4): `servo --controller p|fuzzy|FILE.fll
    /// --motion step|ramp|sine|random [--plot OUT.png]`, or `servo table [--json]` for Table 3.
    Servo(cli::servo::Args),
    /// GA-tune the fuzzy servo controller: `tune --case rules|gains|both -o OUT.fll`.
    Tune(cli::servo::TuneArgs),
    /// The closed loop of §4.5 (camera → tracker → geno-fuzzy servo → VISCA/ARCOS): on the
    /// emulators in simulated time, or with `--camera PORT --robot PORT [--frames DIR]` on hardware.
    Xidoobot(cli::xidoobot::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    // Once, for every subcommand's plots: they name the family `plot_font::FAMILY`.
    plot_font::register();
    let result = match cli.command {
        Command::Reproduce(args) => cli::reproduce::run(args),
        Command::Lab(args) => cli::lab::run(args),
        Command::Track(args) => cli::track::run(args),
        Command::Circles(args) => cli::circles::run(args),
        Command::CirclesExperiment(args) => cli::circles::run_experiment(args),
        Command::Emulate(args) => cli::emulate::run(args),
        Command::Robot(args) => cli::robot::run(args),
        Command::Camera(args) => cli::camera::run(args),
        Command::Fuzzy(args) => cli::fuzzy::run(args),
        Command::Servo(args) => cli::servo::run(args),
        Command::Tune(args) => cli::servo::run_tune(args),
        Command::Xidoobot(args) => cli::xidoobot::run(args),
    };
    // Output still in stdout's line buffer fails here, not silently at exit.
    let result = result.and_then(|()| Ok(cli::output::flush()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A subcommand that wrote stdout with a bare `writeln!` hands its closed pipe up as an
        // `io::Error`; the output module's policy applies to it too (see `cli::output`).
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) if cli::is_bad_input(&e) => {
            cli::output::errln!("softvision: error: {}", cli::output::error_line(&e));
            ExitCode::from(2)
        }
        Err(e) => {
            cli::output::errln!("softvision: error: {}", cli::output::error_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// `BrokenPipe` as the error itself, not as the cause of a context: a context means the
/// subcommand was talking to something other than stdout (a robot's socket, a pty).
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.downcast_ref::<std::io::Error>()
        .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
}

/// `--help`, `--version` and usage errors. clap's own `exit` ignores a failing stdout, so help
/// written to a full disk would exit 0 with nothing written; help and version go through the
/// output policy instead. Usage errors go to stderr with clap's exit code (2).
fn clap_exit(e: &clap::Error) -> ExitCode {
    if e.use_stderr() {
        e.exit();
    }
    let styled = e.render();
    let text = if std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        styled.ansi().to_string()
    } else {
        styled.to_string()
    };
    match cli::output::out!("{text}").and_then(|()| cli::output::flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            cli::output::errln!("softvision: error: {e}");
            ExitCode::FAILURE
        }
    }
}
