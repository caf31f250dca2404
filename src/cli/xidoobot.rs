//! `softvision xidoobot`: the closed loop of §4.5 on the emulators (simulated time) or on a
//! real P3-AT and EVI-D30 (real time). The loop itself lives in the `xidoobot` crate.

use super::output::outln;
use anyhow::{bail, Context, Result};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use xidoobot::devices::{ArcosBase, ViscaHead};
use xidoobot::run::{FrameDir, FrameSource, Pacer, RenderedRoom};
use xidoobot::{ControllerChoice, DetectorKind, RunConfig};

/// Run XidooBot: camera → detector → geno-fuzzy servo → VISCA pan/tilt, the base following
/// over ARCOS. Without `--camera`/`--robot` it runs on the EVI-D30 and P3-AT emulators in a
/// rendered room, in simulated time (a 60 s run takes seconds).
#[derive(Debug, ClapArgs)]
#[command(after_help = SAFETY_HELP)]
pub(crate) struct Args {
    /// Duration, s (simulated on the emulators, real on hardware).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Write xidoobot.csv, xidoobot.json, pixel_error.png and camera.gif here.
    #[arg(long, default_value = "out/xidoobot")]
    out: PathBuf,
    /// Loop rate, Hz (the paper's PC loop ran at about 4 Hz).
    #[arg(long, default_value_t = 4.0)]
    rate: f64,
    /// The ball's motion: step, ramp, sine or random.
    #[arg(long, default_value = "sine")]
    motion: String,
    /// proportional (Table 3 case I), fuzzy (case II), or an FLL file (cases III/IV as tuned).
    #[arg(long, default_value = "fuzzy")]
    controller: String,
    /// color (the fuzzy colour tracker) or hausdorff (the Monte Carlo Hausdorff matcher).
    #[arg(long, default_value = "color")]
    detector: String,
    /// Seed of the scene's textures, noise and random walk.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The EVI-D30: a serial device or tcp://host:port (needs --robot).
    #[arg(long, requires = "robot")]
    camera: Option<String>,
    /// The P3-AT: a serial device or tcp://host:port (needs --camera).
    #[arg(long, requires = "camera")]
    robot: Option<String>,
    /// Frames from this directory (PNG/JPEG, name order) instead of the rendered room; with
    /// devices, the live camera's frames dumped there.
    #[arg(long)]
    frames: Option<PathBuf>,
    /// Frames from this Video4Linux2 camera (`/dev/video0`) at 320×240 (needs --camera and
    /// --robot; built with the cargo feature `v4l2`).
    #[cfg(feature = "v4l2")]
    #[arg(long, conflicts_with = "frames")]
    v4l2: Option<String>,
    /// Do not write the animated GIF.
    #[arg(long)]
    no_gif: bool,
}

/// What `--help` says after the options (the subcommand's summary comes from `main.rs`).
const SAFETY_HELP: &str = "\
The EVI-D30 has no watchdog: if this process dies without stopping it (kill -9, a pulled \
cable), the camera keeps panning at its last speed until a mechanical limit; the P3-AT's \
watchdog stops the base. So on connecting, the loop's first commands are a pan-tilt stop and \
a base stop, before any frame is processed, and every exit (the end, Ctrl-C, an error) stops \
both. After a crash, run it again at once (or `softvision camera ADDR stop`).";

pub(crate) fn run(args: Args) -> Result<()> {
    let motion: geno_fuzzy::Motion = args.motion.parse().context("--motion")?;
    let detector: DetectorKind = args.detector.parse().context("--detector")?;
    let controller = ControllerChoice::parse(&args.controller).context("--controller")?;
    let mut config = RunConfig {
        seconds: args.seconds,
        loop_rate_hz: args.rate,
        motion,
        controller,
        detector,
        gif_every: usize::from(!args.no_gif),
        ..RunConfig::default()
    };
    config.scene.seed = args.seed;
    config.scenario.seed = args.seed;
    config.validate().context("invalid run")?;

    let stop = xidoobot::run::stop_flag();
    {
        let stop = stop.clone();
        // A second handler cannot be installed (tests run several loops in one process);
        // the loop then simply runs to its end.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let started = std::time::Instant::now();
    let run = match (&args.camera, &args.robot) {
        (Some(camera), Some(robot)) => {
            let mut head = ViscaHead::open(camera).with_context(|| format!("camera {camera}"))?;
            let mut base = ArcosBase::connect(robot).with_context(|| format!("robot {robot}"))?;
            let mut source: Box<dyn FrameSource> = match &args.frames {
                Some(dir) => Box::new(FrameDir::open(dir)?),
                None => Box::new(RenderedRoom::new(&config)?),
            };
            #[cfg(feature = "v4l2")]
            if let Some(device) = &args.v4l2 {
                let (w, h) = (config.scene.width, config.scene.height);
                source = Box::new(
                    xidoobot::v4l2::V4l2Frames::open(device, w, h)
                        .with_context(|| format!("camera frames {device}"))?,
                );
            }
            let pacer = Pacer::RealTime {
                start: std::time::Instant::now(),
            };
            xidoobot::run_loop(
                &config,
                &mut head,
                &mut base,
                source.as_mut(),
                &pacer,
                &stop,
                &|| false,
            )?
        }
        (None, None) => {
            #[cfg(feature = "v4l2")]
            if args.v4l2.is_some() {
                super::bad_input!(
                    "--v4l2 needs --camera and --robot (the emulated run renders its own frames)"
                );
            }
            if args.frames.is_some() {
                super::bad_input!(
                    "--frames needs --camera and --robot (the emulated run renders its own frames)"
                );
            }
            xidoobot::run_simulated(&config, &stop)?
        }
        _ => super::bad_input!("--camera and --robot go together"),
    };
    let summary = run.summary(3.0);
    xidoobot::report::write_all(&run, &summary, config.loop_rate_hz, &args.out)?;
    outln!(
        "xidoobot: {} steps ({} found) in {:.2} s wall, {} controller, {} motion{}",
        summary.steps,
        summary.found,
        started.elapsed().as_secs_f64(),
        run.controller,
        run.motion,
        if run.interrupted { ", interrupted" } else { "" }
    )?;
    outln!(
        "after {:.0} s: |error| mean {:.2} px, max {:.2} px (true: mean {:.2}, max {:.2}); collided: {}; median step {:.1} ms",
        summary.settle_s,
        summary.mean_error_after_settle_px,
        summary.max_error_after_settle_px,
        summary.mean_truth_error_after_settle_px,
        summary.max_truth_error_after_settle_px,
        summary.collided,
        summary.median_step_us / 1000.0
    )?;
    outln!("wrote {}", args.out.display())?;
    if run.interrupted {
        bail!("interrupted; the robot and the camera were stopped");
    }
    Ok(())
}
