//! `softvision reproduce`: the paper's experiments, on built-in synthetic scenes, in one command.
//!
//! Each system's experiment lives beside its own subcommand (`track --synthetic`,
//! `circles-experiment`); this
//! module only runs them in order into one output directory and says where the results are.

use super::output::errln;
use anyhow::Context;
use std::path::PathBuf;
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
}

/// Arguments of `softvision reproduce`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Which experiments to run.
    #[arg(value_enum, default_value = "all")]
    system: System,
    /// Output directory for CSV, Markdown and PNG results (created).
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
    if want(System::Tracking) {
        let dir = args.out.join("tracking");
        errln!("== §2 fuzzy colour tracking → {}", dir.display());
        super::track::reproduce(&dir, args.quick)?;
    }
    if want(System::Circles) {
        let dir = args.out.join("circles");
        errln!("== §3 GA circle detection → {}", dir.display());
        super::circles::reproduce(&dir, args.quick)?;
    }
    errln!(
        "== done in {:.1} s; results in {}",
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
