"""Type stubs for the native extension. The public API is re-exported by ``pysoftvision``."""

import typing
from typing import final

import numpy
import numpy.typing as npt

# pyo3 lists every name a module adds; each area adds its names here as it adds them.
__all__ = [
    "__version__",
    # colour
    "srgb_to_lab",
    "lab_to_srgb",
    # GA circle detection
    "Circle",
    "detect_circles",
    "sobel_edges",
    "_circle_image",
    "_circle_experiment_case",
    "_circle_benchmark_case",
    "_circle_table1",
    "_circle_fig9",
    "_circle_benchmark",
    "CircleList",
    # fuzzy inference
    "FuzzyEngine",
    # robot I/O
    "P3AT",
    "EVID30",
    "P3ATEmulator",
    "EVID30Emulator",
    # fuzzy colour tracking
    "FuzzyColorModel",
    "ColorTracker",
    "Track",
    "_ball_sequence",
    "_restore",
    "paper_tracking_experiment",
    # geno-fuzzy visual servoing
    "Proportional",
    "Pid",
    "FuzzyController",
    "Response",
    "Tuned",
    "_servo_default_scenario",
    "_servo_check_scenario",
    "_servo_simulate",
    "_servo_plant_response",
    "_servo_tune",
    "_servo_table3",
    # XidooBot and its Monte Carlo Hausdorff matcher
    "_xidoobot_run",
    "_xidoobot_run_devices",
    "room_frames",
    "directed_hausdorff",
    "partial_hausdorff",
    "hausdorff_locate",
    "hausdorff_edge_scene",
]

__version__: str

# ---- colour (paper section 2) ---------------------------------------------------------------
def srgb_to_lab(
    image: "npt.NDArray[numpy.uint8] | npt.NDArray[numpy.floating]", /
) -> npt.NDArray[numpy.float32]:
    """Convert an ``(H, W, 3)`` uint8 sRGB image (any strides) to ``(H, W, 3)`` float32 CIELab.

    D65 white, 2-degree observer; L in [0, 100], a and b roughly in [-128, 127]. A float32/float64
    image of intensities in [0, 1] is read as ``skimage.util.img_as_ubyte`` reads it; one with
    values outside [0, 1] raises ``InvalidImageError``. Raises ``TypeError`` for another dtype and
    ``ValueError`` for a wrong shape.
    """

def lab_to_srgb(image: npt.NDArray[numpy.float32], /) -> npt.NDArray[numpy.uint8]:
    """Convert an ``(H, W, 3)`` float32 CIELab image back to uint8 sRGB (rounded, clamped)."""

# ---- fuzzy colour tracking (paper section 2) ------------------------------------------------
@final
class FuzzyColorModel:
    """A target's fuzzy colour model: one membership function per L, a, b for each colour."""

    @staticmethod
    def fit(
        image: npt.NDArray[numpy.uint8],
        roi: "tuple[int, int, int, int] | None" = None,
        mask: "npt.NDArray[numpy.uint8] | npt.NDArray[numpy.bool_] | None" = None,
        shape: str = "triangular",
        colors: "str | int | None" = None,
        bandwidth: float = 12.0,
    ) -> "FuzzyColorModel":
        """Fit to ``roi=(x, y, w, h)`` (its inscribed ellipse) or ``mask``; ``colors="auto"``: mean shift."""
    def membership(self, image: npt.NDArray[numpy.uint8]) -> npt.NDArray[numpy.float32]:
        """``C_p`` (eq. 5) of every pixel, ``(H, W)`` float32 in [0, 1]."""
    def alpha_cut(
        self, image: npt.NDArray[numpy.uint8], alpha: float = 0.2
    ) -> "tuple[npt.NDArray[numpy.bool_], dict | None]":
        """``(mask, blob)``: the region ``mu_R(C_p) >= alpha`` and its geometry (None if empty)."""
    def truth(self, lab: "tuple[float, float, float]") -> float: ...
    @property
    def n_colors(self) -> int: ...
    @property
    def centers(self) -> "list[tuple[float, float, float]]": ...
    def to_json(self) -> str: ...
    def __copy__(self) -> FuzzyColorModel: ...
    def __deepcopy__(self, memo: object, /) -> FuzzyColorModel: ...
    @staticmethod
    def from_json(text: str) -> "FuzzyColorModel":
        """Raises ``ParseError`` (with ``line``, ``column``) for text that is not a valid model."""

@final
class Track:
    """One frame's answer; when ``found`` is False the geometry is the last known position.

    ``center_x`` is the column, ``center_y`` the row, pixel centres at integer coordinates (as
    OpenCV, scikit-image and ``Circle``). Pickles and deep-copies."""

    frame: int
    found: bool
    center_x: float
    center_y: float
    pixels: int
    bbox: "tuple[int, int, int, int]"
    confidence: float
    search_window: "tuple[int, int, int, int]"
    reacquired: bool
    def __copy__(self) -> Track: ...
    def __deepcopy__(self, memo: object, /) -> Track: ...

def paper_tracking_experiment(
    frames: int = 100, width: int = 640, height: int = 480, seed: int = 0
) -> "dict[str, typing.Any]":
    """The paper's Figs. 6/7 experiment (``fuzzy_color::experiments``): adaptive and fixed
    tracker on the generated ball sequence; a dict with ``adaptive``/``fixed`` summaries,
    ``frames`` and ``adapted_model``."""

@final
class ColorTracker:
    """The adaptive fuzzy colour tracker (gamma=0: a fixed model). Pickles and deep-copies,
    position and adapted model included."""

    def __new__(
        cls,
        model: FuzzyColorModel,
        alpha: float = 0.2,
        gamma: float = 0.5,
        roi: "tuple[int, int, int, int] | None" = None,
    ) -> ColorTracker: ...
    def update(self, frame: "npt.NDArray[numpy.uint8] | npt.NDArray[numpy.floating]") -> Track:
        """Track in the next ``(H, W, 3)`` uint8 frame (or float in [0, 1]); errors leave the
        tracker unchanged."""
    @property
    def model(self) -> FuzzyColorModel: ...
    def reset(self) -> None: ...
    def __copy__(self) -> ColorTracker: ...
    def __deepcopy__(self, memo: object, /) -> ColorTracker: ...

def _ball_sequence(
    frames: int = 100,
    width: int = 640,
    height: int = 480,
    seed: int = 0,
    noise_sigma: float = 2.5,
    light_changes: bool = True,
) -> "tuple[npt.NDArray[numpy.uint8], dict]": ...

# ---- fuzzy inference engine (paper section 4) ----------------------------------------------
@final
class FuzzyEngine:
    """A fuzzy inference engine (Mamdani, Takagi-Sugeno, Tsukamoto, hybrid), fuzzylite-compatible.

    ``evaluate`` keeps state between calls, as fuzzylite does (``lock-previous`` sees the previous
    call; ``reset()`` forgets); ``evaluate_many`` treats rows independently and runs in parallel
    with the GIL released. Errors are ``ValueError`` subclasses naming the culprit; text that does
    not parse raises ``ParseError`` with ``.line`` and ``.column``.
    """

    @staticmethod
    def from_fll(text: str, *, strict: bool = True) -> FuzzyEngine:
        """Read FuzzyLite Language text. ``strict=False`` accepts repeated term names as
        fuzzylite does (rules mean the last one; earlier ones are renamed ``NAME_1``, ...)."""
    @staticmethod
    def from_fis(text: str) -> FuzzyEngine:
        """Read a MATLAB/Octave ``.fis`` file's text."""
    @staticmethod
    def paper_servo_controller() -> FuzzyEngine:
        """The paper's 7x4 controller (Table 2 BIOFAM, singleton outputs, centre-of-average)."""
    @staticmethod
    def biofam(
        row: tuple[str, float, float, dict[str, tuple]],
        column: tuple[str, float, float, dict[str, tuple]],
        output: tuple[str, float, float, dict[str, tuple]],
        table: list[list[str]],
        *,
        name: str = "biofam",
        conjunction: str = "Minimum",
        resolution: int = 100,
    ) -> FuzzyEngine:
        """Two-input engine from a BIOFAM table: ``table[i][j]`` is the output term for row term i
        and column term j (``""``/``"-"``: no rule). Variables are ``(name, min, max, {term:
        (type, *params)})`` with fuzzylite type names (``("Triangle", a, b, c)``,
        ``("Constant", c)``). All-Constant outputs use centre-of-average, otherwise centroid."""
    def to_fll(self) -> str:
        """The engine as FLL text (round-trip stable)."""
    def to_fis(self) -> str:
        """The engine as ``.fis`` text; ``ValueError`` if ``.fis`` cannot express it."""
    @property
    def input_names(self) -> list[str]: ...
    @property
    def output_names(self) -> list[str]: ...
    def evaluate(self, inputs: dict[str, float]) -> dict[str, float]:
        """``{"Error": -12.0, "Velocity": 3.0}`` -> ``{"Correction": ...}``; every input required."""
    def evaluate_many(
        self, inputs: npt.ArrayLike, *, sequential: bool = False
    ) -> npt.NDArray[numpy.float64]:
        """``(N, n_inputs)`` array (columns in ``input_names`` order) -> ``(N, n_outputs)`` float64.

        Rows are independent (in parallel, GIL released) unless ``sequential=True``: then rows run
        in order with the state carried, as fuzzylite's datasets were generated."""
    def rule_activations(self) -> list[float]:
        """Activation degree of every rule in the last ``evaluate`` call."""
    def reset(self) -> None:
        """Forget the state ``evaluate`` carries between calls."""
    def __copy__(self) -> FuzzyEngine: ...
    def __deepcopy__(self, memo: object, /) -> FuzzyEngine: ...
    def coverage(self, samples: int = 21) -> dict[str, object]:
        """Grid cells where no rule fires: keys ``samples``, ``covered_fraction``, ``uncovered``
        (list of (bounds per input, outputs)), ``report`` (text)."""

# ---- robot I/O: P3-AT over ARCOS, EVI-D30 over VISCA (re-exported by pysoftvision.robot) ----
@final
class P3AT:
    """A Pioneer P3-AT over ARCOS: ``"tcp://host:port"`` (MobileSim, P3ATEmulator) or a serial path.

    Motors are off until ``enable_motors()``; commanding a velocity with them off warns
    (``RuntimeWarning``). The client stops the robot itself when no motion command came for
    ``command_watchdog`` seconds (None: refresh the last command for ever). State getters and
    motion commands raise ``DeviceTimeoutError`` when no packet arrived for ``silence_timeout``
    seconds. Velocities beyond ``velocity_limits`` are a ``ValueError`` naming the limit.
    """

    @staticmethod
    def connect(
        address: str,
        *,
        baud: int = 9600,
        switch_baud: int | None = None,
        connect_timeout: float = 5.0,
        silence_timeout: float = 1.0,
        command_watchdog: float | None = 2.0,
    ) -> P3AT: ...
    def enable_motors(self) -> None: ...
    def disable_motors(self) -> None: ...
    @property
    def motors_enabled(self) -> bool: ...
    def set_velocity(self, mm_s: float) -> None: ...
    def set_rotational_velocity(self, deg_s: float) -> None: ...
    def set_wheel_velocities(self, left_mm_s: float, right_mm_s: float) -> None: ...
    def set_heading(self, deg: float) -> None:
        """Turn to an absolute heading in the ``pose`` (session) frame."""
    def turn_by(self, deg: float) -> None: ...
    def move_by(self, mm: float) -> None: ...
    def reset_odometry(self) -> None: ...
    def stop(self) -> None: ...
    def emergency_stop(self) -> None: ...
    def enable_sonar(self, on: bool) -> None: ...
    @property
    def pose(self) -> tuple[float, float, float]:
        """``(x_mm, y_mm, theta_deg)`` in the session frame: (0, 0, 0) at connection."""
    @property
    def raw_pose(self) -> tuple[float, float, float]:
        """``(x_mm, y_mm, theta_deg)`` of the robot's own odometry (ARIA's raw encoder pose)."""
    @property
    def velocity_limits(self) -> tuple[float, float]:
        """``(mm_s, deg_s)``: the robot's TRANSVELTOP and ROTVELTOP."""
    @property
    def sonar(self) -> list[float]:
        """Latest range of each disc in mm, by disc number."""
    @property
    def sonar_geometry(self) -> list[tuple[float, float, float]]: ...
    @property
    def battery(self) -> float:
        """Battery voltage, V."""
    @property
    def state(self) -> dict[str, float | int | bool]: ...
    @property
    def identity(self) -> tuple[str, str, str]: ...
    def wait_for_sip(self, timeout: float = 1.0) -> None: ...
    def reconnect(self) -> None: ...
    def close(self) -> None: ...
    def __enter__(self) -> P3AT: ...
    def __exit__(self, t: object, v: object, tb: object) -> None: ...

@final
class EVID30:
    """A Sony EVI-D30 over VISCA (serial/pty path, ``"tcp://host:port"`` or
    ``"udp://host:port"`` for VISCA over IP); angles in degrees."""

    @staticmethod
    def open(
        port: str, *, camera: int = 1, reply_timeout: float = 1.0, motion_timeout: float = 10.0
    ) -> EVID30: ...
    def pan_tilt_absolute(self, pan_deg: float, tilt_deg: float, speed: float | None = None) -> None:
        """Move and wait; ``speed`` in (0, 80] deg/s (None = 80 °/s pan, 50 °/s tilt)."""
    def pan_tilt_relative(self, pan_deg: float, tilt_deg: float, speed: float | None = None) -> None: ...
    def position(self) -> tuple[float, float]:
        """``(pan_deg, tilt_deg)``: pan −100…100 (right positive), tilt −25…25 (up positive)."""
    def stop(self) -> None: ...
    def home(self) -> None: ...
    def reset(self) -> None: ...
    def zoom_to(self, position: int) -> None: ...
    def zoom_position(self) -> int: ...
    def set_power(self, on: bool) -> None: ...
    @property
    def power(self) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> EVID30: ...
    def __exit__(self, t: object, v: object, tb: object) -> None: ...

@final
class P3ATEmulator:
    """A software P3-AT; ``serve_tcp`` / ``serve_pty`` start it and return it. Pickles and
    deep-copies as an unserved emulator with the same settings."""

    def __new__(
        cls,
        *,
        subtype: str = "p3at",
        name: str = "softvision",
        watchdog_ms: int = 2000,
        sip_cycle_ms: int = 100,
        room_mm: tuple[float, float] | None = (10000.0, 10000.0),
        battery_volts: float = 12.5,
    ) -> P3ATEmulator: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, object]]: ...
    def serve_tcp(self, address: str = "127.0.0.1:8101") -> P3ATEmulator: ...
    def serve_pty(self) -> P3ATEmulator: ...
    @property
    def address(self) -> str | None: ...
    def truth(self) -> dict[str, float | int | bool]: ...
    def set_silent(self, silent: bool) -> None: ...
    def set_time_scale(self, scale: float) -> None:
        """Run the emulator clock at ``scale`` × real time (0 pauses it, at most 1000)."""
    def step_clock(self, seconds: float) -> None:
        """Move the emulator clock forward by ``seconds`` at once."""
    @property
    def clock_s(self) -> float: ...
    def shutdown(self) -> None: ...
    def __enter__(self) -> P3ATEmulator: ...
    def __exit__(self, t: object, v: object, tb: object) -> None: ...

@final
class EVID30Emulator:
    """A software EVI-D30; ``serve_pty``, ``serve_tcp`` or ``serve_udp`` (VISCA over IP)
    starts it and returns it. Pickles and deep-copies as an unserved emulator."""

    def __new__(cls, *, ntsc: bool = True, zoom_full_range_s: float = 2.0) -> EVID30Emulator: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, object]]: ...
    def serve_pty(self) -> EVID30Emulator: ...
    def serve_tcp(self, address: str = "127.0.0.1:0") -> EVID30Emulator: ...
    def serve_udp(self, address: str = "127.0.0.1:0") -> EVID30Emulator: ...
    @property
    def address(self) -> str | None: ...
    def position(self) -> tuple[float, float]: ...
    def position_units(self) -> tuple[int, int]: ...
    def truth(self) -> dict[str, object]:
        """``pan_deg``, ``tilt_deg``, ``zoom`` (unrounded), ``power``, ``busy_sockets``, ``time_s``."""
    def set_time_scale(self, scale: float) -> None: ...
    def step_clock(self, seconds: float) -> None: ...
    @property
    def clock_s(self) -> float: ...
    def set_silent(self, silent: bool) -> None: ...
    def shutdown(self) -> None: ...
    def __enter__(self) -> EVID30Emulator: ...
    def __exit__(self, t: object, v: object, tb: object) -> None: ...

# ---- GA circle detection (paper section 3) ---------------------------------------------------
@final
class Circle:
    """A detected circle: ``center_x`` column, ``center_y`` row (pixel centres at integers),
    ``radius`` in pixels, ``score`` the eq. 19 fitness in [0, 1]."""

    def __new__(
        cls, center_x: float, center_y: float, radius: float, score: float = 1.0
    ) -> Circle: ...
    @property
    def center_x(self) -> float: ...
    @property
    def center_y(self) -> float: ...
    @property
    def radius(self) -> float: ...
    @property
    def score(self) -> float: ...
    def as_tuple(self) -> tuple[float, float, float]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __getnewargs__(self) -> tuple[float, float, float, float]: ...
    def __copy__(self) -> Circle: ...
    def __deepcopy__(self, memo: object) -> Circle: ...

class CircleList(list[Circle]):
    """The circles ``detect_circles`` found (best score first) and how it made its edge map."""

    automatic: bool
    noise_sigma: float | None
    presmooth: bool
    edge_threshold: float

def detect_circles(
    image: npt.NDArray[numpy.uint8] | npt.NDArray[numpy.floating],
    max_circles: int = 1,
    min_radius: float = 5.0,
    max_radius: float | None = None,
    seed: int = 0,
    *,
    edge_threshold: float | None = None,
    presmooth: bool | None = None,
    refine: bool = True,
    oriented_edges: bool = True,
    min_score: float = 0.3,
    min_distance: float | None = None,
    thin_edges: bool = True,
    center_margin: float = 0.0,
    completeness_weight: float = 0.0,
    preferred_radius: float | None = None,
    size_weight: float = 1.0,
    population_size: int = 64,
    max_generations: int = 60,
    stall_generations: int = 8,
    parallel: bool = False,
    confirm_fitness: float = 0.8,
    confirm_generations: int = 3,
    target_fitness: float = 0.95,
) -> CircleList:
    """Detect up to ``max_circles`` circles in an ``(H, W)`` or ``(H, W, 3)`` uint8 image (or
    floats in [0, 1]), best score first. ``presmooth=None`` / ``edge_threshold=None`` (defaults):
    chosen from the image's noise and contrast; the choice is on the result's attributes.
    A circle's GA stops when a circle scores ``target_fitness`` (default 0.95; with
    ``refine=False`` pass 1.0 to let the GA polish the circle it returns), after
    ``stall_generations`` without improvement, or after ``confirm_generations`` (>= 1) once its
    best scores at least ``confirm_fitness`` (in [0, 1]).
    Raises ``InvalidParameterError`` (ValueError) for options out of range,
    ``InvalidImageError`` for an empty image or floats outside [0, 1], ``TypeError`` for other
    dtypes. Releases the GIL."""

def sobel_edges(image: npt.NDArray[numpy.uint8], /) -> npt.NDArray[numpy.float32]:
    """Sobel gradient magnitude ``sqrt(gx**2 + gy**2)`` of an ``(H, W)`` or ``(H, W, 3)`` uint8
    image, as ``(H, W)`` float32 (3x3 kernels, replicated borders)."""

def _circle_image(
    circles: list[tuple[float, float, float, float | None]],
    width: int,
    height: int,
    background: int,
    foreground: int,
    noise_sigma: float,
    occlusion: float,
    clutter: int,
    seed: int,
) -> npt.NDArray[numpy.uint8]: ...
def _circle_experiment_case(
    set: str, index: int, parameter: float | None = None
) -> tuple[npt.NDArray[numpy.uint8], list[tuple[float, float, float]]]: ...
def _circle_benchmark_case(
    name: str, index: int
) -> tuple[
    npt.NDArray[numpy.uint8], list[tuple[float, float, float]], tuple[float, float], int
]: ...
def _circle_table1(runs: int) -> str: ...
def _circle_fig9(seeds: int) -> str: ...
def _circle_benchmark(name: str, n: int) -> str: ...

# --- geno-fuzzy visual servoing (paper section 4); the public API is `pysoftvision.servo` ---

@final
class Proportional:
    """Case I: the camera turns by ``k`` of the measured error per loop period."""
    def __new__(cls, k: float = 0.15) -> Proportional: ...
    @property
    def k(self) -> float: ...

@final
class Pid:
    """PID with velocity feed-forward, in Case I's units."""
    def __new__(
        cls, kp: float, ki: float = 0.0, kd: float = 0.0, kff: float = 0.0
    ) -> Pid: ...
    @property
    def gains(self) -> tuple[float, float, float, float]: ...

@final
class FuzzyController:
    """The fuzzy visual servo controller (Cases II-IV); ``gains`` defaults to unit gains."""
    def __new__(
        cls,
        rules: list[list[str]] | None = None,
        gains: tuple[float, float, float] = ...,
        scenario: str | None = None,
    ) -> FuzzyController: ...
    @staticmethod
    def paper(scenario: str | None = None) -> FuzzyController: ...
    @staticmethod
    def from_fll(text: str) -> FuzzyController: ...
    def to_fll(self) -> str: ...
    @property
    def gains(self) -> tuple[float, float, float]: ...
    @property
    def feedforward(self) -> tuple[float, float, float, float]: ...
    @property
    def rules(self) -> list[list[str]] | None: ...

@final
class Response:
    """One simulated run."""
    @property
    def time(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def error(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def measured_error(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def command(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def camera(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def target(self) -> npt.NDArray[numpy.float64]: ...
    @property
    def lost_at(self) -> float | None: ...
    @property
    def motion(self) -> str: ...
    def metrics(self) -> dict[str, float | None]: ...
    def __len__(self) -> int: ...

@final
class Tuned:
    """A GA run's result."""
    controller: FuzzyController
    q: float
    initial_q: float
    fitness: str
    figure: float
    best_q_per_generation: list[float]
    evaluations: int

def _restore(kind: str, json: str) -> typing.Any:
    """Rebuilds a pickled ``FuzzyColorModel``, ``ColorTracker`` or ``Track`` from its JSON."""

def _servo_default_scenario() -> str: ...
def _servo_check_scenario(json: str) -> str: ...
def _servo_simulate(controller: Proportional | FuzzyController | Pid, motion: str, scenario: str | None = None) -> Response: ...
def _servo_plant_response(commands: list[float], scenario: str | None = None, axis: str = "pan") -> npt.NDArray[numpy.float64]: ...
def _servo_tune(
    case: str,
    generations: int,
    seed: int,
    population: int,
    scenario: str | None = None,
    training_noise_px: float | None = None,
) -> Tuned: ...
def _servo_table3(seed: int = 0) -> str: ...

def _xidoobot_run(
    seconds: float,
    motion: str,
    controller: str,
    detector: str,
    loop_rate_hz: float,
    seed: int,
    settle_s: float,
) -> dict[str, typing.Any]: ...
def _xidoobot_run_devices(
    camera: str,
    robot: str,
    frames: typing.Iterable[npt.NDArray[typing.Any]],
    bgr: bool,
    seconds: float,
    motion: str,
    controller: str,
    detector: str,
    loop_rate_hz: float,
    settle_s: float,
) -> dict[str, typing.Any]: ...
def room_frames(
    count: int, motion: str = "sine", *, loop_rate_hz: float = 4.0, seed: int = 0
) -> list[npt.NDArray[numpy.uint8]]: ...

# ---- XidooBot's Monte Carlo Hausdorff matcher (paper section 4.5); public in pysoftvision.xidoobot
def directed_hausdorff(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> float: ...
def partial_hausdorff(
    edges: npt.NDArray[typing.Any],
    model: list[tuple[float, float]],
    x: int,
    y: int,
    scale: float = 1.0,
    fraction: float = 1.0,
) -> float: ...
def hausdorff_locate(
    edges: npt.NDArray[typing.Any],
    model: list[tuple[float, float]],
    *,
    exhaustive: bool = False,
    seed: int = 0,
    sample_size: int = 48,
    candidates: int = 16,
    scales: list[float] | None = None,
    tau: float = 1.0,
) -> dict[str, typing.Any]: ...
def hausdorff_edge_scene(
    seed: int, missing: float = 0.3
) -> tuple[npt.NDArray[numpy.uint8], tuple[int, int], list[tuple[float, float]]]: ...
