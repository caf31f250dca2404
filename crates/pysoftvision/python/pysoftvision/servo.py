"""Geno-fuzzy visual servoing (paper section 4): a pan-tilt camera recentering a moving target.

>>> from pysoftvision import servo
>>> r = servo.simulate(servo.Proportional(), "ramp")
>>> r.error.shape[1], round(r.metrics()["steady_state_error_px"], 1)
(2, 11.0)
>>> f = servo.simulate(servo.FuzzyController.paper(), servo.Motion.RAMP)
>>> f.metrics()["steady_state_error_px"] < 0.05
True

``Scenario`` holds every constant of the experiment (its defaults are the documented scenario of
the Rust crate ``geno_fuzzy``); ``simulate`` runs one controller on one motion; ``tune`` runs the
GA (case ``"rules"``, ``"gains"`` or ``"both"``); ``table3`` reproduces Table 3 and returns the
same dict as ``softvision servo table --json``. Bad input raises ``InvalidParameterError`` (a
``ValueError``); unreadable FLL raises ``ParseError`` (a ``ValueError``).
"""

import enum
import json

from . import _native
from ._native import FuzzyController, Pid, Proportional, Response, Tuned
from .errors import InvalidParameterError


class Motion(str, enum.Enum):
    """How the target moves (its parameters are the scenario's)."""

    STEP = "step"
    RAMP = "ramp"
    SINE = "sine"
    RANDOM = "random"


class Scenario:
    """Every constant of the simulated experiment; keyword arguments override the defaults.

    >>> s = Scenario(loop_rate_hz=10)
    >>> s.loop_rate_hz, s.image_width
    (10, 320)
    >>> Scenario(plant_time_constant_s=0)
    Traceback (most recent call last):
    ...
    pysoftvision.errors.InvalidParameterError: invalid parameter `plant_time_constant_s`: must be positive and finite, got 0
    """

    def __init__(self, **fields):
        defaults = json.loads(_native._servo_default_scenario())
        unknown = sorted(set(fields) - set(defaults))
        if unknown:
            raise InvalidParameterError(
                f"unknown scenario field(s) {unknown}; known: {sorted(defaults)}"
            )
        defaults.update(fields)
        # Validated (and completed) by the Rust definition.
        checked = json.loads(_native._servo_check_scenario(json.dumps(defaults)))
        object.__setattr__(self, "_fields", defaults)
        object.__setattr__(self, "_checked", checked)

    def __getattr__(self, name):
        try:
            return self.__dict__["_fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError("Scenario is immutable; use Scenario(**{**s.to_dict(), name: value})")

    def to_dict(self):
        """The fields as a dict."""
        return dict(self._fields)

    def to_json(self):
        """The scenario as the JSON the Rust side reads."""
        return json.dumps(self._fields)

    @classmethod
    def from_json(cls, text):
        """A scenario from JSON text (missing fields default)."""
        return cls(**json.loads(text))

    def __eq__(self, other):
        return isinstance(other, Scenario) and self._checked == other._checked

    def __repr__(self):
        return "Scenario(" + ", ".join(f"{k}={v!r}" for k, v in self._fields.items()) + ")"


def _scenario_json(scenario):
    if scenario is None:
        return None
    if isinstance(scenario, Scenario):
        return scenario.to_json()
    if isinstance(scenario, dict):
        return Scenario(**scenario).to_json()
    raise TypeError(f"scenario must be a Scenario, a dict or None, got {type(scenario).__name__}")


def _motion_name(motion):
    return motion.value if isinstance(motion, Motion) else str(motion)


def simulate(controller, motion, scenario=None):
    """Run ``controller`` (``Proportional``, ``FuzzyController`` or ``Pid``) on ``motion``.

    Returns a :class:`Response` with numpy arrays ``time`` (N,), ``error``, ``command``,
    ``camera``, ``target`` (N, 2) and ``metrics()``.
    """
    return _native._servo_simulate(controller, _motion_name(motion), _scenario_json(scenario))


def plant_response(commands, scenario=None, axis="pan"):
    """Angles (degrees, from rest) of one axis's camera plant driven by ``commands`` (°/s, one
    per loop period): ``len(commands) + 1`` values. The discretised eq. 24 with the scenario's
    delay and the EVI-D30 limits."""
    return _native._servo_plant_response(
        [float(c) for c in commands], _scenario_json(scenario), axis
    )


def tune(case="gains", generations=100, seed=0, population=50, scenario=None,
         training_noise_px=None):
    """GA-tune the fuzzy controller on step + ramp: ``case`` is ``"rules"`` (Case III),
    ``"gains"`` (Case IV), ``"both"`` (an odd-symmetric rule base and the gains, minimising
    q² + N·max² per motion) or ``"predictive"`` (the Error sets, the odd rule base, the gains and
    a camera-model feed-forward; ``controller.feedforward`` holds its ``(plant_compensation,
    velocity_lead, velocity_smoothing, error_integral)``). Returns a :class:`Tuned`
    (``controller``, ``q``, ``initial_q``, ``fitness``, ``figure``, ``best_q_per_generation``,
    ``evaluations``). Seeded; the same on any number of threads.

    ``training_noise_px`` (``"predictive"`` only; ``None``: the case's default, 0) above 0 adds a
    second stage that re-tunes the feed-forward on noisy step, ramp and random-walk runs of that
    measurement noise beside the noise-free figure: a controller that holds up under noise, at a
    cost on the noise-free metrics (BENCHMARKS.md has the trade-off)."""
    return _native._servo_tune(
        str(case), int(generations), int(seed), int(population), _scenario_json(scenario),
        None if training_noise_px is None else float(training_noise_px),
    )


def table3(seed=0):
    """Table 3 in the documented scenario (GA seed ``seed``): the dict ``softvision servo table
    --json`` prints — rows ``proportional``, ``fuzzy``, ``ga_rules``, ``ga_gains`` (and
    ``ga_both``, ``pid``, ``ga_rules_step_only``, ``ga_predictive``), each with ``step_max_error_px``,
    ``step_settling_time_s``, ``ramp_max_error_px``, ``ramp_steady_state_error_px``; plus
    ``paper``, ``generalisation``, ``training``, ``checks``, ``notes`` and ``scenario``."""
    return json.loads(_native._servo_table3(int(seed)))


__all__ = [
    "Motion",
    "Scenario",
    "Proportional",
    "FuzzyController",
    "Pid",
    "Response",
    "Tuned",
    "simulate",
    "plant_response",
    "tune",
    "table3",
]
