//! A killed loop process leaves the robot stopped: `softvision emulate` serves the P3-AT (on a
//! pseudo-terminal, like its serial port, so nothing tells the robot its client died) and the
//! EVI-D30 (TCP) as processes; `softvision xidoobot --camera … --robot …` drives them as
//! another, on frames in which the ball shrinks, so the base drives forward to keep its
//! distance; `kill -9` ends the loop mid-run and the robot's watchdog must stop the base.
//!
//! The EVI-D30 has no watchdog: after `kill -9` mid-pan it keeps panning (the second test
//! documents that from the emulator's status lines), and the next loop to connect stops it
//! before its first motion command.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

fn softvision() -> Command {
    Command::new(env!("CARGO_BIN_EXE_softvision"))
}

/// Kills the child when the test ends, however it ends.
struct Reaped(Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// An emulator process: its address (first stdout line) and its stderr lines (the status it
/// reports every 5 s).
fn emulator(args: &[&str]) -> (Reaped, String, Receiver<String>) {
    let mut child = softvision()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut address = String::new();
    stdout.read_line(&mut address).unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (Reaped(child), address.trim().to_string(), rx)
}

/// `v N mm/s` and `w N°/s` of a P3-AT status line.
fn velocities(line: &str) -> Option<(f64, f64)> {
    let field = |key: &str, unit: &str| -> Option<f64> {
        let start = line.find(key)? + key.len();
        let rest = &line[start..];
        rest[..rest.find(unit)?].trim().parse().ok()
    };
    Some((field(", v ", "mm/s")?, field(", w ", "°/s")?))
}

/// A 320×240 grey frame with a red ball of `radius` at the centre.
fn ball_frame(radius: f32) -> image::RgbImage {
    ball_frame_at(0.0, radius)
}

/// A 320×240 grey frame with a red ball of `radius`, `dx` pixels right of the centre.
fn ball_frame_at(dx: f32, radius: f32) -> image::RgbImage {
    image::RgbImage::from_fn(320, 240, |x, y| {
        let (dx, dy) = (x as f32 - 159.5 - dx, y as f32 - 119.5);
        if dx * dx + dy * dy <= radius * radius {
            image::Rgb([210, 40, 35])
        } else {
            image::Rgb([110, 115, 120])
        }
    })
}

#[test]
fn kill_9_of_the_loop_leaves_the_robot_stopped_by_its_watchdog() {
    let dir = std::env::temp_dir().join(format!("softvision-xidoobot-kill-{}", std::process::id()));
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    // The first frame sets the reference size; in the others the ball looks a third smaller.
    ball_frame(12.0).save(frames.join("f0000.png")).unwrap();
    ball_frame(8.0).save(frames.join("f0001.png")).unwrap();
    for i in 2..400 {
        std::fs::copy(
            frames.join("f0001.png"),
            frames.join(format!("f{i:04}.png")),
        )
        .unwrap();
    }
    let (_robot, robot_at, robot_status) =
        emulator(&["emulate", "p3at", "--pty", "--watchdog-ms", "1000"]);
    let (_camera, camera_at, _camera_status) =
        emulator(&["emulate", "evi-d30", "--tcp", "127.0.0.1:0"]);
    let mut looping = softvision()
        .args([
            "xidoobot",
            "--seconds",
            "90",
            "--no-gif",
            "--camera",
            &camera_at,
        ])
        .args(["--robot", &robot_at, "--frames"])
        .arg(&frames)
        .arg("--out")
        .arg(dir.join("out"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for a status line with the base driving forward.
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut driving = None;
    while Instant::now() < deadline {
        let Ok(line) = robot_status.recv_timeout(Duration::from_secs(1)) else {
            continue;
        };
        if let Some((v, w)) = velocities(&line) {
            if v >= 100.0 {
                driving = Some((v, w));
                break;
            }
        }
    }
    let _ = looping.kill(); // SIGKILL: no handler runs, nothing is sent to the robot.
    let _ = looping.wait();
    let (v, _) = driving.expect("the loop never drove the base forward");
    assert!(v >= 100.0);
    // The next status line (within 5 s; the watchdog is 1 s) shows the base stopped.
    let after = loop {
        let line = robot_status
            .recv_timeout(Duration::from_secs(10))
            .expect("the robot emulator stopped reporting");
        if let Some(vw) = velocities(&line) {
            break vw;
        }
    };
    assert_eq!(after, (0.0, 0.0), "still moving after the loop died");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `pan N°` of an EVI-D30 status line (`pan 12.34°, tilt 0.00°, zoom 0`).
fn pan_of(line: &str) -> Option<f64> {
    let rest = line.strip_prefix("pan ")?;
    rest[..rest.find('°')?].trim().parse().ok()
}

/// The pan of the next status line the camera emulator prints (every 5 s), lines already
/// queued dropped: a line printed after this call.
fn next_pan(status: &Receiver<String>) -> f64 {
    while status.try_recv().is_ok() {}
    loop {
        let line = status
            .recv_timeout(Duration::from_secs(10))
            .expect("the camera emulator stopped reporting");
        if let Some(p) = pan_of(&line) {
            return p;
        }
    }
}

/// Frames that make the loop pan right: the ball centred on the first (the detector starts at
/// the image centre on devices), then 15 and 30 px right, where it stays. With the
/// proportional controller 30 px asks for 2.7 °/s, the EVI-D30's slowest speed code (3.3 °/s):
/// 30 s from the centre to the +100° stop. `first` false leaves `f0000.png` out.
fn panning_frames(dir: &std::path::Path, first: bool) {
    std::fs::create_dir_all(dir).unwrap();
    if first {
        ball_frame(20.0).save(dir.join("f0000.png")).unwrap();
    }
    ball_frame_at(15.0, 20.0)
        .save(dir.join("f0001.png"))
        .unwrap();
    ball_frame_at(30.0, 20.0)
        .save(dir.join("f0002.png"))
        .unwrap();
    for i in 3..400 {
        std::fs::copy(dir.join("f0002.png"), dir.join(format!("f{i:04}.png"))).unwrap();
    }
}

fn xidoobot_on(
    camera: &str,
    robot: &str,
    frames: &std::path::Path,
    out: &std::path::Path,
) -> Child {
    softvision()
        .args([
            "xidoobot",
            "--seconds",
            "90",
            "--no-gif",
            "--controller",
            "proportional",
        ])
        .args(["--camera", camera, "--robot", robot, "--frames"])
        .arg(frames)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// The second loop is `softvision xidoobot` again, not `softvision camera ADDR stop`: the rule
/// under test is "whoever connects next stops it", and restarting the loop is what a user does
/// after a crash. Its first frame is a FIFO, so it blocks reading that frame — after it has
/// connected to both devices, before it has processed any frame or sent any motion command —
/// for as long as the test likes: two status lines 5 s apart show the pan has stopped. Then
/// the frame is written and the loop pans the head again.
#[test]
fn kill_9_mid_pan_leaves_the_camera_panning_until_the_next_loop_stops_it() {
    let dir = std::env::temp_dir().join(format!(
        "softvision-xidoobot-kill-pan-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let (first_frames, second_frames) = (dir.join("frames1"), dir.join("frames2"));
    panning_frames(&first_frames, true);
    panning_frames(&second_frames, false);
    let fifo = second_frames.join("f0000.png");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success(), "mkfifo {}", fifo.display());

    let (_robot, robot_at, _robot_status) =
        emulator(&["emulate", "p3at", "--pty", "--watchdog-ms", "1000"]);
    let (_camera, camera_at, camera_status) =
        emulator(&["emulate", "evi-d30", "--tcp", "127.0.0.1:0"]);
    let first = Reaped(xidoobot_on(
        &camera_at,
        &robot_at,
        &first_frames,
        &dir.join("out1"),
    ));
    // Wait for a status line with the head panned right, then kill -9 the loop mid-pan.
    let deadline = Instant::now() + Duration::from_secs(40);
    let panned = loop {
        assert!(Instant::now() < deadline, "the loop never panned the head");
        let p = next_pan(&camera_status);
        if p > 1.0 {
            break p;
        }
    };
    drop(first); // SIGKILL and reap: no handler runs, nothing more is sent to the camera.

    // A fact of the hardware, modelled by the emulator: no watchdog, so it keeps panning.
    let a = next_pan(&camera_status);
    let b = next_pan(&camera_status);
    assert!(
        b - a >= 10.0 && b < 99.0,
        "after kill -9 the camera should go on panning at ~3.3 °/s, short of +100°: \
         {panned}° then {a}°, {b}° 5 s apart"
    );

    // The next loop connects; the test holds its first frame back.
    let (opened_tx, opened) = channel();
    let (go, go_rx) = channel::<()>();
    let mut png = Vec::new();
    ball_frame(20.0)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            // Opening blocks until the loop opens the FIFO to read its first frame.
            let mut f = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
            let _ = opened_tx.send(());
            if go_rx.recv().is_ok() {
                f.write_all(&png).unwrap();
            }
        })
    };
    let second = Reaped(xidoobot_on(
        &camera_at,
        &robot_at,
        &second_frames,
        &dir.join("out2"),
    ));
    opened
        .recv_timeout(Duration::from_secs(30))
        .expect("the second loop never asked for its first frame");
    let c = next_pan(&camera_status);
    let d = next_pan(&camera_status);
    assert!(
        (d - c).abs() < 0.005 && c > b && c < 99.0,
        "the second loop has connected and sent no motion command yet: the pan must be still, \
         short of the +100° stop ({b}° at the kill's last line, then {c}°, {d}° 5 s apart)"
    );

    // The first frame goes in: the loop runs and pans the head again.
    go.send(()).unwrap();
    writer.join().unwrap();
    let e = next_pan(&camera_status);
    eprintln!(
        "pan at 5 s intervals: {panned}° (killed), {a}°, {b}°; second loop connected: {c}°, \
         {d}°; first frame written: {e}°"
    );
    assert!(
        e > d + 1.0,
        "the second loop did not pan the head: {d}° then {e}°"
    );
    drop(second);
    let _ = std::fs::remove_dir_all(&dir);
}
