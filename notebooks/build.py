"""Writes the notebooks in this folder from the cell sources below (stored without outputs).

    python notebooks/build.py

Edit the cells here, not the .ipynb files: the test suite executes the .ipynb files and checks
they are what this script writes (tests/test_notebooks.py), so the two never drift.
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

NOTEBOOKS = {}

NOTEBOOKS["01_fuzzy_color_tracking.ipynb"] = [
    ("md", """# Fuzzy colour tracking (paper §2)

A target's colour is a fuzzy set per CIELab channel (eqs. 1–5); a pixel belongs to the target by
`min` over the channels, the region is an α-cut of that membership, and the sets' centres follow the
region's mean colour as the light changes (eqs. 6–11). This notebook fits a model on the first frame
of the paper's red-ball sequence, tracks it through a light change, and plots Fig. 6 and Fig. 7."""),
    ("code", """import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pysoftvision as sv

frames, truth = sv.synthetic.ball_sequence(frames=100, width=320, height=240, seed=0)
cx, cy, r = truth["center_x"][0], truth["center_y"][0], truth["radius"][0]
roi = (round(cx - r), round(cy - r), round(2 * r), round(2 * r))  # the ball's bounding box
model = sv.FuzzyColorModel.fit(frames[0], roi=roi)
print(model.n_colors, "colour(s); centres (L, a, b):", [tuple(round(v, 1) for v in c) for c in model.centers])"""),
    ("md", "Track every frame with the default options, starting on the same ROI:"),
    ("code", """tracker = sv.ColorTracker(model, roi=roi)
tracks = [tracker.update(f) for f in frames]
err = np.hypot([t.center_x - x for t, x in zip(tracks, truth["center_x"])],
               [t.center_y - y for t, y in zip(tracks, truth["center_y"])])
print(f"mean error {err.mean():.2f} px, max {err.max():.2f} px (paper, Fig. 6: at most 4 px)")
assert all(t.found for t in tracks) and err.max() < 4"""),
    ("code", """fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3))
a.plot(err); a.axhline(4, ls="--", c="gray", label="paper: max 4 px"); a.set(xlabel="frame", ylabel="error (px)", title="Fig. 6"); a.legend()
b.plot([t.pixels for t in tracks]); b.set(xlabel="frame", ylabel="pixels in the α-cut", title="Fig. 7")
plt.tight_layout(); plt.show()"""),
    ("md", "The α-cut region of the last frame, drawn over it:"),
    ("code", """last = frames[-1]
mask, blob = tracker.model.alpha_cut(last, 0.2)  # the adapted model
plt.imshow(last); plt.contour(mask.astype(float), levels=[0.5], colors="yellow")
plt.scatter([tracks[-1].center_x], [tracks[-1].center_y], marker="+", c="cyan", s=200)
plt.title("last frame, α-cut outline and track centre"); plt.axis("off"); plt.show()"""),
]

NOTEBOOKS["02_ga_circle_detection.ipynb"] = [
    ("md", """# GA circle detection (paper §3)

Each individual is three edge points (indices into the list of Sobel edge points); the circle through
them (eqs. 12–15) is scored by sampling its circumference on the edge map (eqs. 17–19). The best circle
is refined by least squares to sub-pixel accuracy, its edge points are removed, and the search repeats.
Only the radius range is given below: the defaults choose smoothing and the edge threshold."""),
    ("code", """import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Circle as Ring
import pysoftvision as sv

truth = [(60.3, 70.6, 25.2), (170.0, 150.5, 40.7), (190.5, 50.2, 15.4)]
image = sv.synthetic.circle_image(truth, size=(256, 256), noise_sigma=20, seed=1)
circles = sv.detect_circles(image, max_circles=3, min_radius=8, max_radius=60, seed=0)
for c in circles:
    print(f"({c.center_x:7.2f}, {c.center_y:7.2f})  r = {c.radius:6.2f}  score {c.score:.2f}")"""),
    ("code", """def show(img, circles, title):
    plt.imshow(img, cmap="gray")
    for c in circles:
        plt.gca().add_patch(Ring((c.center_x, c.center_y), c.radius, fill=False, ec="lime", lw=1.5))
    plt.title(title); plt.axis("off")

plt.figure(figsize=(9, 4))
plt.subplot(1, 2, 1); show(image, circles, "three discs, noise σ = 20")
plt.subplot(1, 2, 2); plt.imshow(sv.sobel_edges(image), cmap="magma"); plt.title("Sobel magnitude"); plt.axis("off")
plt.show()
best = {min(truth, key=lambda t: (t[0] - c.center_x) ** 2 + (t[1] - c.center_y) ** 2): c for c in circles}
assert len(best) == 3 and all(abs(c.radius - t[2]) < 1 for t, c in best.items())"""),
    ("md", "A real photograph that ships with scikit-image: `coins` (24 coins)."),
    ("code", """from skimage import data
coins = data.coins()
found = sv.detect_circles(coins, max_circles=30, min_radius=15, max_radius=40, seed=0)
plt.figure(figsize=(6, 5)); show(coins, found, f"coins: {len(found)} circles"); plt.show()
print(len(found), "circles")"""),
]

NOTEBOOKS["03_fuzzy_servo_and_ga_tuning.ipynb"] = [
    ("md", """# Geno-fuzzy visual servoing (paper §4)

The camera plant C(s) = 1/(Ts + a) (eq. 24), one fuzzy controller multiplexed over pan and tilt
(Fig. 13) on the image error and the target's velocity, the BIOFAM of Table 2, and the GA that tunes
the rules (Case III, Pittsburgh) or the gains (Case IV). This notebook runs the four controllers of
Table 3 on a step and a ramp and tunes the gains."""),
    ("code", """import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pysoftvision as sv
from pysoftvision import servo

table = servo.table3(seed=0)
for name in ("proportional", "fuzzy", "ga_rules", "ga_gains"):
    row = table[name]
    print(f"{name:13s} step max {row['step_max_error_px']:6.2f} px, settles {row['step_settling_time_s']:5.2f} s; "
          f"ramp max {row['ramp_max_error_px']:6.2f} px, steady {row['ramp_steady_state_error_px']:5.2f} px")"""),
    ("code", """fig, axes = plt.subplots(1, 2, figsize=(10, 3))
for ax, motion in zip(axes, ("step", "ramp")):
    for name, controller in (("Case I: P", servo.Proportional()), ("Case II: fuzzy", servo.FuzzyController.paper())):
        r = servo.simulate(controller, motion)
        ax.plot(r.time, r.error[:, 0] if r.error.ndim == 2 else r.error, label=name)
    ax.set(title=f"{motion} response", xlabel="time (s)", ylabel="pan error (px)"); ax.legend()
plt.tight_layout(); plt.show()"""),
    ("md", "Tune the gains (Case IV) with a small budget; the result is an FLL file a user can read:"),
    ("code", """tuned = servo.tune(case="gains", generations=10, seed=1)
print(f"q (eq. 23): {tuned.initial_q:.1f} for the hand-tuned controller -> {tuned.q:.1f} after {tuned.evaluations} evaluations")
print("gains (error, velocity, output):", tuple(round(g, 3) for g in tuned.controller.gains))
plt.plot(tuned.best_q_per_generation, ".-"); plt.xlabel("generation"); plt.ylabel("best q"); plt.title("Case IV: GA on the gains"); plt.show()
assert tuned.q <= tuned.initial_q"""),
    ("md", "The tuned controller is an FLL file: save it, read it, reuse it."),
    ("code", """fll = tuned.controller.to_fll()
print(fll[:600])
again = servo.FuzzyController.from_fll(fll)
r1, r2 = servo.simulate(tuned.controller, "step"), servo.simulate(again, "step")
assert np.allclose(r1.error, r2.error)"""),
]

NOTEBOOKS["04_robot_io_emulators.ipynb"] = [
    ("md", """# Robot I/O: the P3-AT over ARCOS and the EVI-D30 over VISCA

Both devices have emulators that speak the same bytes as the hardware, over TCP or a pty. Point the
same client at `/dev/ttyUSB0` or `tcp://robot:8101` to drive the real robot."""),
    ("code", """import time
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from pysoftvision.robot import P3AT, P3ATEmulator, EVID30, EVID30Emulator

emu = P3ATEmulator().serve_tcp("127.0.0.1:0")
robot = P3AT.connect(emu.address)
print("connected to", robot.identity)
robot.enable_motors()
path = []
robot.set_velocity(300); robot.set_rotational_velocity(30)
for _ in range(20):
    robot.wait_for_sip(); path.append(robot.pose[:2]); time.sleep(0.05)
robot.stop()
print("pose after the arc:", tuple(round(v, 1) for v in robot.pose))"""),
    ("code", """xs, ys = zip(*path)
plt.plot(xs, ys, ".-"); plt.axis("equal"); plt.xlabel("x (mm)"); plt.ylabel("y (mm)"); plt.title("odometry"); plt.show()
robot.close(); emu.shutdown()"""),
    ("md", "The camera: move, read back, stop."),
    ("code", """cam_emu = EVID30Emulator().serve_tcp("127.0.0.1:0")
cam = EVID30.open(cam_emu.address)
cam.pan_tilt_absolute(30.0, -10.0, speed=40.0)
print("camera at", cam.position())
cam.home(); print("home:", cam.position())
cam.close(); cam_emu.shutdown()"""),
]

NOTEBOOKS["05_xidoobot_closed_loop.ipynb"] = [
    ("md", """# XidooBot: the three systems as one robot

Frame → fuzzy colour tracker → geno-fuzzy servo → VISCA pan/tilt commands to the (emulated) EVI-D30,
while the (emulated) P3-AT's base follows the ball over ARCOS. The world is rendered from the
emulated camera's pan, tilt and zoom, so what the tracker sees depends on what the controller did."""),
    ("code", """import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from pysoftvision import xidoobot

runs = {c: xidoobot.run(seconds=20, motion="sine", controller=c, seed=0) for c in ("proportional", "fuzzy")}
for c, r in runs.items():
    s = r["summary"]
    print(f"{c:12s} found {s['found']}/{s['steps']} frames; after {s['settle_s']:.0f} s: mean error "
          f"{s['mean_error_after_settle_px']:.1f} px, max {s['max_error_after_settle_px']:.1f} px; collided: {s['collided']}")
    assert not s["collided"]"""),
    ("code", """fig, ax = plt.subplots(figsize=(9, 3))
for c, r in runs.items():
    st = r["steps"]
    ax.plot(st["time_s"], np.hypot(st["error_x_px"], st["error_y_px"]), label=c)
ax.set(xlabel="time (s)", ylabel="|image error| (px)", title="XidooBot: the ball kept near the image centre")
ax.legend(); plt.show()"""),
    ("md", """## On your own camera

The same loop runs on any iterator of `(H, W, 3)` frames, driving the devices at `camera=` and
`robot=` (serial ports or `tcp://host:port`) in real time. Here the devices are the emulators
served over TCP and the frames are the rendered room seen from a fixed pose; with a webcam, pass
OpenCV's frames instead:

```python
cap = cv2.VideoCapture(0)
frames = (f for ok, f in iter(cap.read, (False, None)) if ok)
xidoobot.run(30, frames=frames, bgr=True, camera="/dev/ttyUSB0", robot="tcp://pioneer:8101")
```"""),
    ("code", """from pysoftvision.robot import EVID30Emulator, P3ATEmulator

cam_emu = EVID30Emulator().serve_tcp("127.0.0.1:0")
bot_emu = P3ATEmulator().serve_tcp("127.0.0.1:0")
frames = xidoobot.room_frames(12, "step", loop_rate_hz=10.0)
live = xidoobot.run(5, "step", frames=iter(frames), camera=cam_emu.address, robot=bot_emu.address,
                    loop_rate_hz=10.0, settle_s=0.0)
print("found", live["summary"]["found"], "of", live["summary"]["steps"], "frames;",
      "the camera panned to", round(cam_emu.truth()["pan_deg"], 2), "deg")
cam_emu.shutdown(); bot_emu.shutdown()"""),
]


def build() -> dict:
    out = {}
    for name, cells in NOTEBOOKS.items():
        stem = name.split("_")[0]
        nb = new_notebook(
            # Cell ids are fixed (notebook number and cell index) so a rebuild is byte-identical.
            cells=[
                (new_markdown_cell if kind == "md" else new_code_cell)(src, id=f"c{stem}-{i}")
                for i, (kind, src) in enumerate(cells)
            ],
            metadata={
                "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                "language_info": {"name": "python"},
            },
        )
        out[name] = nbformat.writes(nb) + "\n"
    return out


if __name__ == "__main__":
    for name, text in build().items():
        (HERE / name).write_text(text)
        print("wrote", HERE / name)
