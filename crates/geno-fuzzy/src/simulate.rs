//! The closed loop of Fig. 12 in simulation, and the figures of merit of Table 3 and eq. 23.

use crate::controller::{Controller, Observation};
use crate::plant::Plant;
use crate::scenario::{Axis, Motion, Scenario};
use crate::Error;
use serde::{Deserialize, Serialize};

/// One simulated run: every sample t = k·Δt, k = 0 … N (fewer if the target was lost).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// The motion the target made.
    pub motion: Motion,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// True image error (x, y), pixels: where the target's image is, minus the image centre.
    pub error_px: Vec<[f64; 2]>,
    /// The error the controller saw (true error plus measurement noise), pixels.
    pub measured_error_px: Vec<[f64; 2]>,
    /// The speed command (pan, tilt) the head received at each sample, °/s, after its limits
    /// (and quantisation, when the scenario asks).
    pub command_deg_s: Vec<[f64; 2]>,
    /// The camera's angles (pan, tilt) at each sample, degrees (tilt positive = down the image).
    pub camera_deg: Vec<[f64; 2]>,
    /// The target's position in rest pixels (its image with the camera at pan = tilt = 0).
    pub target_px: Vec<[f64; 2]>,
    /// When the target left the image, if it did: the run stops there (as the paper's
    /// simulation stops when the object leaves its world).
    pub lost_at_s: Option<f64>,
    /// N, the number of loop periods the scenario asked for.
    pub planned_periods: usize,
}

/// A motion's target path and noise, computed once and shared by many runs (the GA's).
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub(crate) motion: Motion,
    target_px: Vec<[f64; 2]>,
    target_deg: Vec<[f64; 2]>,
    noise: Vec<[f64; 2]>,
    /// The target's angles one period before t = 0, if the loop saw it then.
    previous_deg: Option<[f64; 2]>,
}

impl Prepared {
    pub(crate) fn new(scenario: &Scenario, motion: Motion) -> Self {
        let target_px = scenario.trajectory(motion);
        let target_deg = target_px
            .iter()
            .map(|p| [scenario.angle_deg(p[0]), scenario.angle_deg(p[1])])
            .collect();
        let previous_deg = scenario
            .previous_position(motion)
            .map(|p| [scenario.angle_deg(p[0]), scenario.angle_deg(p[1])]);
        Self {
            motion,
            target_px,
            target_deg,
            noise: scenario.noise(motion),
            previous_deg,
        }
    }
}

/// What the loop reports at each sample.
struct Sample {
    error: [f64; 2],
    measured: [f64; 2],
    command: [f64; 2],
    camera: [f64; 2],
}

/// The loop: at each sample measure, estimate the target's velocity, command pan then tilt,
/// advance the plant one period. Returns the index of the sample at which the target was lost.
fn run<C: Controller + ?Sized>(
    scenario: &Scenario,
    prepared: &Prepared,
    controller: &mut C,
    mut sink: impl FnMut(&Sample),
) -> Option<usize> {
    let f = scenario.focal_px();
    let half = scenario.half_size_px();
    let dt = scenario.period_s();
    let deg_per_px = scenario.deg_per_px();
    let mut plants = [
        Plant::new(scenario, Axis::Pan),
        Plant::new(scenario, Axis::Tilt),
    ];
    controller.reset();
    // The camera rested at 0 before the run, so an earlier sighting is the target's angle.
    let mut previous_estimate: Option<[f64; 2]> = prepared.previous_deg;
    let n = prepared.target_deg.len();
    for k in 0..n {
        let target = prepared.target_deg[k];
        let noise = prepared.noise[k];
        let camera = [plants[0].angle_deg(), plants[1].angle_deg()];
        let mut sample = Sample {
            error: [0.0; 2],
            measured: [0.0; 2],
            command: [0.0; 2],
            camera,
        };
        let mut estimate = [0.0; 2];
        for a in 0..2 {
            let off = (target[a] - camera[a]).to_radians();
            let e = f * off.tan();
            if !(off.abs() < std::f64::consts::FRAC_PI_2 && e.abs() <= half[a]) {
                return Some(k);
            }
            sample.error[a] = e;
            sample.measured[a] = e + noise[a];
            // The target's angle as the camera sees it: its own angle plus the image's.
            estimate[a] = camera[a] + (sample.measured[a] / f).atan().to_degrees();
        }
        for (a, axis) in Axis::BOTH.into_iter().enumerate() {
            let velocity_px_per_s =
                previous_estimate.map_or(0.0, |p| (estimate[a] - p[a]) / dt / deg_per_px);
            let observation = Observation {
                error_px: sample.measured[a],
                velocity_px_per_s,
                deg_per_px,
                period_s: dt,
            };
            sample.command[a] = plants[a].actuate(controller.command(axis, &observation));
        }
        previous_estimate = Some(estimate);
        sink(&sample);
        if k + 1 < n {
            for (plant, &command) in plants.iter_mut().zip(&sample.command) {
                plant.step(command);
            }
        }
    }
    None
}

/// Runs `controller` on `motion` in `scenario` from rest (camera at pan = tilt = 0, still) for
/// the scenario's duration.
///
/// # Errors
/// [`Error::InvalidParameter`] for an invalid scenario.
///
/// ```
/// use geno_fuzzy::{simulate, metrics, FuzzyController, Motion, Proportional, Scenario};
/// let s = Scenario::default();
/// let p = simulate(&mut Proportional::paper(), Motion::Ramp, &s)?;
/// let f = simulate(&mut FuzzyController::paper(&s)?, Motion::Ramp, &s)?;
/// // the proportional loop lags a ramp by v·Δt/K; the fuzzy one's prediction removes it
/// assert!(metrics(&p, &s).steady_state_error_px > 10.0);
/// assert!(metrics(&f, &s).steady_state_error_px < 0.5);
/// # Ok::<(), geno_fuzzy::Error>(())
/// ```
pub fn simulate<C: Controller + ?Sized>(
    controller: &mut C,
    motion: Motion,
    scenario: &Scenario,
) -> Result<Response, Error> {
    scenario.validate()?;
    let prepared = Prepared::new(scenario, motion);
    Ok(simulate_prepared(controller, &prepared, scenario))
}

pub(crate) fn simulate_prepared<C: Controller + ?Sized>(
    controller: &mut C,
    prepared: &Prepared,
    scenario: &Scenario,
) -> Response {
    let n = scenario.samples();
    let dt = scenario.period_s();
    let mut r = Response {
        motion: prepared.motion,
        time_s: Vec::with_capacity(n + 1),
        error_px: Vec::with_capacity(n + 1),
        measured_error_px: Vec::with_capacity(n + 1),
        command_deg_s: Vec::with_capacity(n + 1),
        camera_deg: Vec::with_capacity(n + 1),
        target_px: Vec::with_capacity(n + 1),
        lost_at_s: None,
        planned_periods: n,
    };
    let lost = run(scenario, prepared, controller, |s| {
        let k = r.time_s.len();
        r.time_s.push(k as f64 * dt);
        r.error_px.push(s.error);
        r.measured_error_px.push(s.measured);
        r.command_deg_s.push(s.command);
        r.camera_deg.push(s.camera);
        r.target_px.push(prepared.target_px[k]);
    });
    r.lost_at_s = lost.map(|k| k as f64 * dt);
    r
}

/// The squared error a lost sample counts in q: the frame's half-diagonal squared (the largest
/// error a visible target can have), so losing the target is worse than any tracked run.
fn lost_penalty(scenario: &Scenario) -> f64 {
    let [hx, hy] = scenario.half_size_px();
    hx * hx + hy * hy
}

/// What the GA's fitness reads from one run, computed without recording it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Score {
    /// q² of eq. 23 (a lost target counted as [`metrics`] counts it).
    pub(crate) q_squared: f64,
    /// (max |e(t)| over t = Δt … t_max)², the frame's half-diagonal² if the target was lost.
    pub(crate) max_error_squared: f64,
    /// The samples q sums over (t = Δt … t_max as planned): N.
    pub(crate) periods: usize,
    /// The settling sample: one past the last sample (t = 0 included) whose |e| exceeds the
    /// settling band, so [`Metrics::settling_time_s`] is this times Δt; N + 1 when the run never
    /// settles (last sample outside, or the target lost).
    pub(crate) settling_samples: usize,
    /// The scenario's settling band, pixels.
    pub(crate) band_px: f64,
    /// Σₖ (k · max(0, |e(kΔt)| − band))², pixels²: how far outside the band the run is, each
    /// sample weighted by how late it is (0 for a run that stays inside; ∞ if lost).
    pub(crate) late_excess_squared: f64,
    /// Mean |e| over the steady-state window, as [`Metrics::steady_state_error_px`] (∞ if lost).
    pub(crate) steady_state_px: f64,
}

/// The [`Score`] of one run of `controller` on `prepared`.
pub(crate) fn score<C: Controller + ?Sized>(
    controller: &mut C,
    prepared: &Prepared,
    scenario: &Scenario,
) -> Score {
    let mut sum = 0.0;
    let mut max = 0.0f64;
    let mut k = 0usize;
    let band = scenario.settling_band_px;
    let mut settling = 0usize;
    let n = prepared.target_deg.len() - 1;
    let window = ((n as f64 * scenario.steady_state_fraction).ceil() as usize).clamp(1, n + 1);
    let mut tail = 0.0;
    let mut late_excess = 0.0;
    let lost = run(scenario, prepared, controller, |s| {
        let e2 = s.error[0] * s.error[0] + s.error[1] * s.error[1];
        let norm = e2.sqrt();
        // the norm against the band, as `metrics` compares it
        if norm > band {
            settling = k + 1;
            let late = k as f64 * (norm - band);
            late_excess += late * late;
        }
        if k + window > n {
            tail += norm;
        }
        if k > 0 {
            sum += e2;
            max = max.max(e2);
        }
        k += 1;
    });
    if let Some(at) = lost {
        let penalty = lost_penalty(scenario);
        sum += (n + 1 - at.max(1)) as f64 * penalty;
        max = max.max(penalty);
        settling = n + 1;
        tail = f64::INFINITY;
        late_excess = f64::INFINITY;
    }
    Score {
        q_squared: sum,
        max_error_squared: max,
        periods: n,
        settling_samples: settling,
        band_px: band,
        steady_state_px: tail / window as f64,
        late_excess_squared: late_excess,
    }
}

/// The figures of merit of one run (Table 3's columns, eq. 23's q and more).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// max |e(t)| over t = Δt … t_max (eq. 23's range), |e| the Euclidean image error in pixels.
    /// The sample at t = 0 is left out: it is the input itself (a step's height), the same for
    /// every controller.
    pub max_error_px: f64,
    /// The first sample time after which |e| stays within the settling band for the rest of the
    /// run, s (`None` if it never does, or the target was lost).
    pub settling_time_s: Option<f64>,
    /// Mean |e| over the last `steady_state_fraction` of the run, pixels (the steady-state
    /// static error).
    pub steady_state_error_px: f64,
    /// Root mean square |e| over t = Δt … t_max, pixels.
    pub rms_error_px: f64,
    /// The paper's figure of merit q (eq. 23): √(Σₜ Σᵢ (Xᵢ(t) − X_d,i(t))²) over t = Δt … t_max,
    /// pixels; a lost target adds the frame's half-diagonal² for every remaining sample.
    pub q: f64,
    /// When the target left the image, if it did.
    pub lost_at_s: Option<f64>,
}

/// Table 3's measures of `response` in `scenario` (which gives the settling band, the
/// steady-state window and the lost-target penalty).
pub fn metrics(response: &Response, scenario: &Scenario) -> Metrics {
    let norms: Vec<f64> = response
        .error_px
        .iter()
        .map(|e| (e[0] * e[0] + e[1] * e[1]).sqrt())
        .collect();
    let after_start = norms.get(1..).unwrap_or(&[]);
    let max_error_px = after_start.iter().copied().fold(0.0, f64::max);
    let sum_sq: f64 = after_start.iter().map(|x| x * x).sum();
    let n = response.planned_periods;
    let lost_samples = if response.lost_at_s.is_some() {
        (n + 1).saturating_sub(norms.len().max(1))
    } else {
        0
    };
    let q = (sum_sq + lost_samples as f64 * lost_penalty(scenario)).sqrt();
    let rms_error_px = if after_start.is_empty() {
        0.0
    } else {
        (sum_sq / after_start.len() as f64).sqrt()
    };
    let settling_time_s = if response.lost_at_s.is_some() {
        None
    } else {
        let band = scenario.settling_band_px;
        let last_out = norms.iter().rposition(|&x| x > band);
        match last_out {
            None => Some(0.0),
            Some(k) if k + 1 < norms.len() => Some(response.time_s[k + 1]),
            Some(_) => None,
        }
    };
    let window = ((n as f64 * scenario.steady_state_fraction).ceil() as usize).max(1);
    let tail = &norms[norms.len().saturating_sub(window)..];
    let steady_state_error_px = if response.lost_at_s.is_some() || tail.is_empty() {
        f64::INFINITY
    } else {
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    Metrics {
        max_error_px,
        settling_time_s,
        steady_state_error_px,
        rms_error_px,
        q,
        lost_at_s: response.lost_at_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{FuzzyController, Proportional};

    #[test]
    fn q_of_the_fast_path_equals_the_recorded_runs() {
        let s = Scenario {
            noise_px: 0.7,
            ..Scenario::default()
        };
        for m in Motion::ALL {
            let p = Prepared::new(&s, m);
            let mut c = FuzzyController::paper(&s).unwrap();
            let r = simulate_prepared(&mut c, &p, &s);
            let fast = score(&mut c, &p, &s);
            let m = metrics(&r, &s);
            assert!((m.q - fast.q_squared.sqrt()).abs() < 1e-9, "{m:?}");
            assert!((m.max_error_px - fast.max_error_squared.sqrt()).abs() < 1e-9);
            assert_eq!(fast.periods, s.samples());
            let settling = m
                .settling_time_s
                .map_or(s.samples() + 1, |t| (t / s.period_s()).round() as usize);
            assert_eq!(fast.settling_samples, settling, "{m:?}");
            let ss = (m.steady_state_error_px - fast.steady_state_px).abs();
            assert!(ss <= 1e-12 * m.steady_state_error_px.max(1.0), "{m:?}");
        }
    }

    #[test]
    fn proportional_step_decays_by_one_minus_k_per_period() {
        // With a fast plant the camera covers (almost) all of a period's command.
        let s = Scenario {
            plant_time_constant_s: 1e-4,
            ..Scenario::default()
        };
        let r = simulate(&mut Proportional::paper(), Motion::Step, &s).unwrap();
        let e: Vec<f64> = r.error_px.iter().map(|e| e[0]).collect();
        for k in 1..10 {
            let ratio = e[k] / e[k - 1];
            assert!((ratio - 0.85).abs() < 2e-3, "{k}: {ratio}");
        }
    }

    #[test]
    fn a_lost_target_stops_the_run_and_is_penalised() {
        let s = Scenario {
            ramp_px_per_s: [200.0, 0.0],
            ..Scenario::default()
        };
        let r = simulate(&mut Proportional::paper(), Motion::Ramp, &s).unwrap();
        let m = metrics(&r, &s);
        assert!(r.lost_at_s.is_some());
        assert!(r.time_s.len() < s.samples() + 1);
        assert_eq!(m.settling_time_s, None);
        assert!(m.q > 200.0 * (s.samples() as f64 / 2.0).sqrt());
    }

    #[test]
    fn settling_time_is_the_first_sample_after_the_last_one_outside_the_band() {
        let s = Scenario::default();
        let r = Response {
            motion: Motion::Step,
            time_s: vec![0.0, 0.25, 0.5, 0.75, 1.0],
            error_px: vec![[20.0, 0.0], [3.0, 0.0], [0.5, 0.0], [1.5, 0.0], [0.2, 0.0]],
            measured_error_px: vec![[0.0; 2]; 5],
            command_deg_s: vec![[0.0; 2]; 5],
            camera_deg: vec![[0.0; 2]; 5],
            target_px: vec![[0.0; 2]; 5],
            lost_at_s: None,
            planned_periods: 4,
        };
        let m = metrics(&r, &s);
        assert_eq!(m.settling_time_s, Some(1.0));
        assert_eq!(m.max_error_px, 3.0);
        assert!((m.q - (9.0f64 + 0.25 + 2.25 + 0.04).sqrt()).abs() < 1e-12);
    }
}
