//! A killed loop process leaves the robot stopped: `softvision emulate` serves the P3-AT (on a
//! pseudo-terminal, like its serial port, so nothing tells the robot its client died) and the
//! EVI-D30 (TCP) as processes; `softvision xidoobot --camera … --robot …` drives them as
//! another, on frames in which the ball shrinks, so the base drives forward to keep its
//! distance; `kill -9` ends the loop mid-run and the robot's watchdog must stop the base.

use std::io::{BufRead, BufReader};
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
    image::RgbImage::from_fn(320, 240, |x, y| {
        let (dx, dy) = (x as f32 - 159.5, y as f32 - 119.5);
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
