//! `softvision fuzzy`: evaluate and draw fuzzy engines read from FLL or `.fis` files.
//!
//! ```text
//! softvision fuzzy eval FILE.fll --input Error=-12 --input Velocity=3 [--rules] [--json]
//! softvision fuzzy plot FILE.fll --out DIR [--resolution 80]
//! softvision fuzzy paper [--fis]          # the paper's 7x4 servo controller as FLL (or .fis)
//! softvision fuzzy coverage FILE.fll [--samples 21]
//! softvision fuzzy convert FILE.fll [-o OUT.fis] [--to fis]   # FLL <-> MATLAB/Octave .fis
//! ```

use super::output::{out, outln};
use anyhow::Context;
use softvision::fuzzy::Engine;
use std::path::{Path, PathBuf};

/// Arguments of `softvision fuzzy`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    #[command(subcommand)]
    command: FuzzyCommand,
}

#[derive(Debug, clap::Subcommand)]
enum FuzzyCommand {
    /// Evaluate an engine at one input and print its outputs.
    Eval {
        /// FLL file (or `.fis`, by extension).
        file: PathBuf,
        /// An input value, `NAME=VALUE`; give one per input variable.
        #[arg(long = "input", value_parser = parse_assignment)]
        inputs: Vec<(String, f64)>,
        /// Also print every rule's activation degree.
        #[arg(long)]
        rules: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Draw every variable's membership functions and each output's control surface as PNGs.
    Plot {
        /// FLL file (or `.fis`, by extension).
        file: PathBuf,
        /// Directory for the PNG files (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Grid points per axis of the control surface.
        /// Surface points per axis, 2 to 400 (the plot's own limits).
        #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(u16).range(2..=400))]
        resolution: u16,
    },
    /// Print the paper's 7x4 servo controller (Table 2 BIOFAM, centre-of-average).
    Paper {
        /// Print it as a MATLAB/Octave `.fis` file instead of FLL.
        #[arg(long)]
        fis: bool,
    },
    /// Convert an engine between FLL and MATLAB/Octave `.fis` (readable by fuzzylite, MATLAB and
    /// Octave's fuzzy-logic-toolkit).
    Convert {
        /// FLL file (or `.fis`, by extension).
        file: PathBuf,
        /// Write here instead of printing; its extension picks the format unless `--to` is given.
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// The format to write: fll or fis (default: the output file's extension, else the
        /// format FILE is not in).
        #[arg(long, value_parser = ["fll", "fis"])]
        to: Option<String>,
    },
    /// Report the input regions where no rule fires.
    Coverage {
        /// FLL file (or `.fis`, by extension).
        file: PathBuf,
        /// Grid points per input.
        #[arg(long, default_value_t = 21)]
        samples: usize,
    },
}

fn parse_assignment(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got '{s}'"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("'{value}' is not a number (in '{s}')"))?;
    Ok((name.trim().to_string(), value))
}

fn load(path: &Path) -> anyhow::Result<Engine> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let engine = if is_fis(path) {
        Engine::from_fis(&text)
    } else {
        Engine::from_fll(&text)
    };
    match engine {
        // nothing to evaluate is bad input, like a bad flag: exit 2, as clap does
        Err(softvision::fuzzy::Error::NoEngine) => Err(super::BadInput(format!(
            "no engine in {} (it is empty or holds only comments)",
            path.display()
        ))
        .into()),
        engine => engine.with_context(|| format!("{}", path.display())),
    }
}

pub(crate) fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        FuzzyCommand::Eval {
            file,
            inputs,
            rules,
            json,
        } => eval(&file, &inputs, rules, json),
        FuzzyCommand::Plot {
            file,
            out,
            resolution,
        } => plot(&file, &out, usize::from(resolution)),
        FuzzyCommand::Paper { fis } => {
            let engine = softvision::fuzzy::examples::paper_servo_controller()?;
            let text = if fis {
                engine.to_fis()?
            } else {
                engine.to_fll()
            };
            out!("{text}")?;
            Ok(())
        }
        FuzzyCommand::Convert { file, out, to } => convert(&file, out.as_deref(), to.as_deref()),
        FuzzyCommand::Coverage { file, samples } => {
            let report = load(&file)?.coverage(samples)?;
            outln!("{report}")?;
            Ok(())
        }
    }
}

fn is_fis(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fis"))
}

fn convert(file: &Path, out: Option<&Path>, to: Option<&str>) -> anyhow::Result<()> {
    let engine = load(file)?;
    let to_fis = match (to, out) {
        (Some(format), _) => format == "fis",
        (None, Some(path)) if path.extension().is_some() => is_fis(path),
        (None, _) => !is_fis(file),
    };
    let text = if to_fis {
        engine
            .to_fis()
            .with_context(|| format!("{} cannot be written as .fis", file.display()))?
    } else {
        engine.to_fll()
    };
    match out {
        // the file is written whatever happens to stdout afterwards
        Some(path) => std::fs::write(path, &text)
            .with_context(|| format!("cannot write {}", path.display()))?,
        None => out!("{text}")?,
    }
    Ok(())
}

fn eval(file: &Path, given: &[(String, f64)], rules: bool, json: bool) -> anyhow::Result<()> {
    let engine = load(file)?;
    for (name, _) in given {
        if engine.input_index(name).is_none() {
            super::bad_input!(
                "unknown input '{name}'; the engine's inputs are {:?}",
                engine.input_names()
            );
        }
    }
    let mut x = Vec::with_capacity(engine.inputs().len());
    for v in engine.inputs() {
        match given.iter().rev().find(|(n, _)| *n == v.name) {
            Some((_, value)) => x.push(*value),
            None => super::bad_input!(
                "missing --input {}=VALUE (the engine's inputs are {:?})",
                v.name,
                engine.input_names()
            ),
        }
    }
    let mut state = engine.state();
    let e = engine.evaluate(&x, &mut state)?;
    let texts: Vec<&String> = engine
        .rule_blocks()
        .iter()
        .flat_map(|b| b.rules.iter())
        .collect();
    if json {
        let outputs: serde_json::Map<String, serde_json::Value> = engine
            .output_names()
            .iter()
            .zip(e.outputs)
            .map(|(n, v)| (n.to_string(), serde_json::json!(v)))
            .collect();
        let mut v = serde_json::json!({ "outputs": outputs });
        if rules {
            v["rules"] = texts
                .iter()
                .zip(e.rule_activations)
                .zip(e.triggered)
                .map(|((t, a), f)| serde_json::json!({"rule": t, "activation": a, "fired": f}))
                .collect();
        }
        outln!("{v}")?;
    } else {
        for (n, v) in engine.output_names().iter().zip(e.outputs) {
            outln!("{n} = {v}")?;
        }
        if rules {
            for ((t, a), f) in texts.iter().zip(e.rule_activations).zip(e.triggered) {
                outln!("{:>8.5} {} {t}", a, if *f { "*" } else { " " })?;
            }
        }
    }
    Ok(())
}

fn plot(file: &Path, out: &Path, resolution: usize) -> anyhow::Result<()> {
    use softvision::fuzzy::plot::{plot_surface, plot_variable};
    let engine = load(file)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut written = Vec::new();
    for name in engine
        .input_names()
        .into_iter()
        .chain(engine.output_names())
    {
        let path = out.join(format!("{name}.png"));
        plot_variable(&engine, name, &path)?;
        written.push(path);
    }
    for name in engine.output_names() {
        let path = out.join(format!("surface_{name}.png"));
        plot_surface(&engine, name, resolution, &path)?;
        written.push(path);
    }
    for p in written {
        outln!("{}", p.display())?;
    }
    Ok(())
}
