//! The camera plant of eq. 24, C(s) = 1/(Ts + a), discretised exactly (zero-order hold), with a
//! transport delay of whole loop periods and the EVI-D30's limits.

use crate::scenario::{Axis, Scenario};

/// One axis of the pan–tilt head: commanded speed u (°/s) → speed ω through 1/(Ts + a) →
/// angle θ = ∫ω.
///
/// State space, x = (θ, ω): θ' = ω, ω' = (u − aω)/T. With u held over a period Δt (zero-order
/// hold) the exact discretisation is, with α = a/T and φ = e^(−αΔt),
///
/// ```text
/// ω[k+1] = φ ω[k] + (1 − φ)/a · u[k]
/// θ[k+1] = θ[k] + (1 − φ)/α · ω[k] + (Δt − (1 − φ)/α)/a · u[k]
/// ```
///
/// (`python-control`'s `c2d(ss, Δt, "zoh")` gives the same matrices; a Python test checks it).
/// Before the plant, the command is delayed by `delay_periods`, clamped to the axis's speed
/// limit and, if the scenario asks, rounded to a VISCA speed code; after it, the angle is held
/// inside the mechanical range (the head stops at its end stop: ω = 0 there).
#[derive(Debug, Clone)]
pub struct Plant {
    axis: Axis,
    /// ω coefficient on ω, on u; θ coefficient on ω, on u.
    phi: f64,
    w_u: f64,
    t_w: f64,
    t_u: f64,
    max_speed: f64,
    /// VISCA speed step when quantising, else 0.
    quantum: f64,
    limit: f64,
    angle: f64,
    speed: f64,
    /// Commands not yet applied, oldest first (a ring of `delay_periods` slots).
    pending: Vec<f64>,
    head: usize,
}

impl Plant {
    /// The plant of `axis` in `scenario`, at rest at angle 0. The scenario must be valid
    /// ([`Scenario::validate`]); its fields are used as they are.
    pub fn new(scenario: &Scenario, axis: Axis) -> Self {
        let dt = scenario.period_s();
        let (t, a) = (scenario.plant_time_constant_s, scenario.plant_inertia);
        let alpha = a / t;
        let phi = (-alpha * dt).exp();
        // 1 − φ without cancellation for small αΔt.
        let one_minus_phi = -(-alpha * dt).exp_m1();
        Self {
            axis,
            phi,
            w_u: one_minus_phi / a,
            t_w: one_minus_phi / alpha,
            t_u: (dt - one_minus_phi / alpha) / a,
            max_speed: axis.max_speed_deg_s(),
            quantum: if scenario.quantise_speed {
                axis.speed_step_deg_s()
            } else {
                0.0
            },
            limit: axis.limit_deg(),
            angle: 0.0,
            speed: 0.0,
            pending: vec![0.0; scenario.delay_periods as usize],
            head: 0,
        }
    }

    /// The axis.
    pub fn axis(&self) -> Axis {
        self.axis
    }

    /// The camera's angle on this axis, degrees.
    pub fn angle_deg(&self) -> f64 {
        self.angle
    }

    /// The camera's speed on this axis, °/s.
    pub fn speed_deg_s(&self) -> f64 {
        self.speed
    }

    /// The angle (degrees) the camera turns over the next period if sent a zero command now:
    /// its coast at the present speed, plus the delayed command that falls due (if any).
    pub fn coast_deg(&self) -> f64 {
        let due = if self.pending.is_empty() {
            0.0
        } else {
            self.pending[self.head]
        };
        self.t_w * self.speed + self.t_u * due
    }

    /// The angle (degrees) one period of a held command of 1 °/s adds, from rest: the plant's
    /// angle-per-command over a period, (Δt − (1 − φ)/α)/a (> 0 for a valid scenario).
    pub fn command_gain_deg(&self) -> f64 {
        self.t_u
    }

    /// What the head is actually asked for when `command` (°/s) is sent: clamped to the speed
    /// limit and, when quantising, rounded to the nearest speed code (a NaN command stops).
    pub fn actuate(&self, command: f64) -> f64 {
        if command.is_nan() {
            return 0.0;
        }
        let u = command.clamp(-self.max_speed, self.max_speed);
        if self.quantum > 0.0 {
            (u / self.quantum).round() * self.quantum
        } else {
            u
        }
    }

    /// Sends `command` (°/s, already [`Plant::actuate`]d or not: it is actuated here) and advances
    /// one loop period; the delayed command that falls due is the one applied. Returns the angle.
    pub fn step(&mut self, command: f64) -> f64 {
        let mut u = self.actuate(command);
        if !self.pending.is_empty() {
            std::mem::swap(&mut u, &mut self.pending[self.head]);
            self.head = (self.head + 1) % self.pending.len();
        }
        let (w, th) = (self.speed, self.angle);
        self.speed = self.phi * w + self.w_u * u;
        self.angle = th + self.t_w * w + self.t_u * u;
        if self.angle.abs() > self.limit {
            self.angle = self.angle.clamp(-self.limit, self.limit);
            self.speed = 0.0;
        }
        self.angle
    }
}

/// The angles (degrees) of one axis's plant driven by `commands` (°/s, one per period), from rest:
/// `out[k]` is the angle at t = k·Δt, so `out.len() == commands.len() + 1`.
pub fn plant_response(scenario: &Scenario, axis: Axis, commands: &[f64]) -> Vec<f64> {
    let mut plant = Plant::new(scenario, axis);
    let mut out = Vec::with_capacity(commands.len() + 1);
    out.push(plant.angle_deg());
    for &u in commands {
        out.push(plant.step(u));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fine Runge–Kutta (RK4) integration of the continuous model, for comparison.
    fn rk4(s: &Scenario, commands: &[f64]) -> Vec<f64> {
        let (t, a) = (s.plant_time_constant_s, s.plant_inertia);
        let sub = 1000;
        let h = s.period_s() / sub as f64;
        let (mut th, mut w) = (0.0f64, 0.0f64);
        let mut out = vec![0.0];
        for &u in commands {
            let dw = |w: f64| (u - a * w) / t;
            for _ in 0..sub {
                let (k1t, k1w) = (w, dw(w));
                let (k2t, k2w) = (w + h / 2.0 * k1w, dw(w + h / 2.0 * k1w));
                let (k3t, k3w) = (w + h / 2.0 * k2w, dw(w + h / 2.0 * k2w));
                let (k4t, k4w) = (w + h * k3w, dw(w + h * k3w));
                th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
                w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            }
            out.push(th);
        }
        out
    }

    #[test]
    fn zoh_discretisation_matches_the_continuous_model() {
        let s = Scenario {
            plant_inertia: 1.7,
            plant_time_constant_s: 0.2,
            ..Scenario::default()
        };
        let u = [10.0, 10.0, -5.0, 0.0, 30.0, 30.0, 30.0, -12.5];
        let exact = plant_response(&s, Axis::Pan, &u);
        let fine = rk4(&s, &u);
        for (a, b) in exact.iter().zip(&fine) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // steady speed is u / a (8 periods: e^(-17), and still short of the end stop)
        let mut p = Plant::new(&s, Axis::Pan);
        for _ in 0..8 {
            p.step(17.0);
        }
        assert!((p.speed_deg_s() - 10.0).abs() < 1e-6);
    }

    #[test]
    fn delay_shifts_the_response_by_whole_periods() {
        let s = Scenario::default();
        let d = Scenario {
            delay_periods: 2,
            ..s.clone()
        };
        let u = [5.0, -3.0, 8.0, 1.0];
        let plain = plant_response(&s, Axis::Tilt, &u);
        let delayed = plant_response(&d, Axis::Tilt, &[u.as_slice(), &[0.0, 0.0]].concat());
        assert_eq!(&delayed[..3], &[0.0, 0.0, 0.0]);
        for k in 0..plain.len() {
            assert!((delayed[k + 2] - plain[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn limits_and_quantisation() {
        let s = Scenario::default();
        let p = Plant::new(&s, Axis::Pan);
        assert_eq!(p.actuate(500.0), 80.0);
        assert_eq!(p.actuate(f64::NAN), 0.0);
        let q = Plant::new(
            &Scenario {
                quantise_speed: true,
                ..s.clone()
            },
            Axis::Pan,
        );
        assert_eq!(q.actuate(4.0), 10.0 / 3.0);
        assert_eq!(q.actuate(1.0), 0.0);
        assert_eq!(q.actuate(-79.0), -80.0);
        // the tilt end stop at 25°
        let mut t = Plant::new(&s, Axis::Tilt);
        for _ in 0..100 {
            t.step(50.0);
        }
        assert_eq!(t.angle_deg(), 25.0);
        assert_eq!(t.speed_deg_s(), 0.0);
    }
}
