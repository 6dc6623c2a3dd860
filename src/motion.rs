//! Time functions for applied loads and prescribed motions (test-rig actuators).

use serde::{Deserialize, Serialize};

/// Pieces a pulse's duration is cut into by [`TimeFunction::stops`]: a solver landing on
/// every piece's end evaluates the pulse at least this often whatever its tolerance.
pub const PULSE_PIECES: usize = 8;

/// A scalar function of time with its rate, for loads and prescribed displacements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeFunction {
    /// A constant value.
    Constant {
        /// The value.
        value: f64,
    },
    /// 0 before `start`, `value` from `start` on (a step load).
    Step {
        /// Step time [s].
        start: f64,
        /// Value after the step.
        value: f64,
    },
    /// 0 until `start`, then changing at `rate` per second until it reaches `target`.
    Ramp {
        /// Ramp start time [s].
        start: f64,
        /// Rate of change [unit/s], sign taken from `target`.
        rate: f64,
        /// Final value.
        target: f64,
    },
    /// Like `Ramp`, but the velocity rises and falls smoothly (half-cosine) over `blend`
    /// seconds at both ends, so an actuator starts and stops without a velocity jump.
    /// The constant-velocity part runs at `rate`; the total time is |target|/rate + blend.
    SmoothRamp {
        /// Ramp start time [s].
        start: f64,
        /// Velocity of the constant part [unit/s].
        rate: f64,
        /// Final value.
        target: f64,
        /// Duration of each velocity blend [s] (shortened if the stroke is too short).
        blend: f64,
    },
    /// 0 outside [start, start + duration], a half-sine pulse of height `peak` inside:
    /// peak·sin(π(t − start)/duration) (an impulse load; area 2·peak·duration/π).
    HalfSine {
        /// Pulse start [s].
        start: f64,
        /// Pulse duration [s] (> 0).
        duration: f64,
        /// Peak value.
        peak: f64,
    },
    /// `value` on [start, start + duration), 0 outside (a rectangular pulse).
    Pulse {
        /// Pulse start [s].
        start: f64,
        /// Pulse duration [s] (> 0).
        duration: f64,
        /// Value during the pulse.
        value: f64,
    },
    /// Piecewise-linear through (t, value) points, constant outside.
    Table {
        /// Points sorted by time.
        points: Vec<[f64; 2]>,
    },
}

impl TimeFunction {
    /// Value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            TimeFunction::Constant { value } => *value,
            TimeFunction::Step { start, value } => {
                if t >= *start {
                    *value
                } else {
                    0.0
                }
            }
            TimeFunction::Ramp {
                start,
                rate,
                target,
            } => {
                let r = rate.abs();
                if t <= *start || r == 0.0 {
                    return 0.0;
                }
                let v = r * (t - start);
                if v >= target.abs() {
                    *target
                } else {
                    v * target.signum()
                }
            }
            TimeFunction::SmoothRamp {
                start,
                rate,
                target,
                blend,
            } => smooth_ramp(*start, *rate, *target, *blend, t).0,
            TimeFunction::HalfSine {
                start,
                duration,
                peak,
            } => half_sine(*start, *duration, *peak, t).0,
            TimeFunction::Pulse {
                start,
                duration,
                value,
            } => {
                if t >= *start && t < start + duration {
                    *value
                } else {
                    0.0
                }
            }
            TimeFunction::Table { points } => table_value(points, t).0,
        }
    }

    /// Rate of change at time `t` (right derivative at kinks).
    pub fn rate(&self, t: f64) -> f64 {
        match self {
            TimeFunction::Constant { .. }
            | TimeFunction::Step { .. }
            | TimeFunction::Pulse { .. } => 0.0,
            TimeFunction::HalfSine {
                start,
                duration,
                peak,
            } => half_sine(*start, *duration, *peak, t).1,
            TimeFunction::Ramp {
                start,
                rate,
                target,
            } => {
                let r = rate.abs();
                if t < *start || r == 0.0 || r * (t - start) >= target.abs() {
                    0.0
                } else {
                    r * target.signum()
                }
            }
            TimeFunction::SmoothRamp {
                start,
                rate,
                target,
                blend,
            } => smooth_ramp(*start, *rate, *target, *blend, t).1,
            TimeFunction::Table { points } => table_value(points, t).1,
        }
    }

    /// Times a solver must land on to see the function's every feature, appended to `out`:
    /// its kinks and jumps, and inside a pulse the ends of [`PULSE_PIECES`] equal pieces (a
    /// step across a whole half-sine sees only its zero ends, one across a rectangle only
    /// the zero after it).
    pub fn stops(&self, out: &mut Vec<f64>) {
        match self {
            TimeFunction::Constant { .. } => {}
            TimeFunction::Step { start, .. } => out.push(*start),
            TimeFunction::Ramp { start, .. } => out.extend([*start, self.end_time()]),
            TimeFunction::SmoothRamp {
                start,
                rate,
                target,
                blend,
            } => {
                let (b, tc) = smooth_ramp_phases(*rate, *target, *blend);
                out.extend([*start, start + b, start + b + tc, start + 2.0 * b + tc]);
            }
            TimeFunction::HalfSine {
                start, duration, ..
            }
            | TimeFunction::Pulse {
                start, duration, ..
            } => out.extend(
                (0..=PULSE_PIECES).map(|k| start + duration * k as f64 / PULSE_PIECES as f64),
            ),
            TimeFunction::Table { points } => out.extend(points.iter().map(|p| p[0])),
        }
    }

    /// Time after which the function no longer changes (`None` if it never settles).
    pub fn end_time(&self) -> f64 {
        match self {
            TimeFunction::Constant { .. } => 0.0,
            TimeFunction::Step { start, .. } => *start,
            TimeFunction::Ramp {
                start,
                rate,
                target,
            } => {
                if rate.abs() > 0.0 {
                    start + target.abs() / rate.abs()
                } else {
                    *start
                }
            }
            TimeFunction::SmoothRamp {
                start,
                rate,
                target,
                blend,
            } => {
                let (b, tc) = smooth_ramp_phases(*rate, *target, *blend);
                start + 2.0 * b + tc
            }
            TimeFunction::HalfSine {
                start, duration, ..
            }
            | TimeFunction::Pulse {
                start, duration, ..
            } => start + duration,
            TimeFunction::Table { points } => points.last().map_or(0.0, |p| p[0]),
        }
    }

    /// Why the function is malformed, if it is.
    pub fn problem(&self) -> Option<String> {
        let finite = |v: f64| v.is_finite();
        match self {
            TimeFunction::Constant { value } if !finite(*value) => {
                Some("value is not finite".into())
            }
            TimeFunction::Step { start, value } if !finite(*start) || !finite(*value) => {
                Some("start and value must be finite".into())
            }
            TimeFunction::Ramp {
                start,
                rate,
                target,
            } => {
                if !finite(*start) || !finite(*rate) || !finite(*target) {
                    Some("start, rate and target must be finite".into())
                } else if *rate == 0.0 && *target != 0.0 {
                    Some("rate must be non-zero".into())
                } else {
                    None
                }
            }
            TimeFunction::SmoothRamp {
                start,
                rate,
                target,
                blend,
            } => {
                if ![*start, *rate, *target, *blend]
                    .iter()
                    .all(|v| v.is_finite())
                {
                    Some("start, rate, target and blend must be finite".into())
                } else if *rate == 0.0 && *target != 0.0 {
                    Some("rate must be non-zero".into())
                } else if *blend < 0.0 {
                    Some("blend must be >= 0".into())
                } else {
                    None
                }
            }
            TimeFunction::HalfSine {
                start,
                duration,
                peak: value,
            }
            | TimeFunction::Pulse {
                start,
                duration,
                value,
            } => {
                if ![*start, *duration, *value].iter().all(|v| v.is_finite()) {
                    Some("start, duration and the value must be finite".into())
                } else if *duration <= 0.0 {
                    Some(format!("duration must be > 0 s, got {duration}"))
                } else {
                    None
                }
            }
            TimeFunction::Table { points } => {
                if points.is_empty() {
                    Some("points is empty".into())
                } else if points.iter().any(|p| !finite(p[0]) || !finite(p[1])) {
                    Some("points must be finite".into())
                } else if points.windows(2).any(|w| w[1][0] <= w[0][0]) {
                    Some("point times must increase strictly".into())
                } else {
                    None
                }
            }
            _ => None,
        }
    }

    /// Largest |value| the function takes [its unit] and largest |time| in its definition
    /// [s], for the plausible-range checks of the model validation.
    pub fn extremes(&self) -> (f64, f64) {
        match self {
            TimeFunction::Constant { value } => (value.abs(), 0.0),
            TimeFunction::Step { start, value } => (value.abs(), start.abs()),
            TimeFunction::Ramp { start, target, .. } => (target.abs(), start.abs()),
            TimeFunction::SmoothRamp {
                start,
                target,
                blend,
                ..
            } => (target.abs(), start.abs().max(blend.abs())),
            TimeFunction::HalfSine {
                start,
                duration,
                peak: value,
            }
            | TimeFunction::Pulse {
                start,
                duration,
                value,
            } => (value.abs(), start.abs().max((start + duration).abs())),
            TimeFunction::Table { points } => points.iter().fold((0.0, 0.0), |(v, t), p| {
                (f64::max(v, p[1].abs()), f64::max(t, p[0].abs()))
            }),
        }
    }

    /// [`Self::problem`], and values beyond ±`max_value` or times beyond ±1e5 s.
    pub fn problem_within(&self, max_value: f64, unit: &str) -> Option<String> {
        self.problem().or_else(|| {
            let (v, t) = self.extremes();
            if v > max_value {
                Some(format!(
                    "a value of {v:e} {unit} is outside the plausible range ±{max_value:e} {unit}"
                ))
            } else if t > 1e5 {
                Some(format!(
                    "a time of {t:e} s is outside the plausible range ±1e5 s"
                ))
            } else {
                None
            }
        })
    }
}

/// Blend duration actually used and duration of the constant-velocity part.
fn smooth_ramp_phases(rate: f64, target: f64, blend: f64) -> (f64, f64) {
    let r = rate.abs();
    if r == 0.0 {
        return (0.0, 0.0);
    }
    // each blend covers r·b/2; keep at least half the stroke at constant speed
    let stroke = target.abs();
    let b = blend.max(0.0).min(0.5 * stroke / r);
    (b, stroke / r - b)
}

/// Value and rate of the smooth ramp: half-cosine velocity blends, constant velocity between.
fn smooth_ramp(start: f64, rate: f64, target: f64, blend: f64, t: f64) -> (f64, f64) {
    let (b, tc) = smooth_ramp_phases(rate, target, blend);
    let v = rate.abs() * target.signum();
    let tau = t - start;
    if tau <= 0.0 || v == 0.0 {
        return (0.0, 0.0);
    }
    let pi = std::f64::consts::PI;
    if b > 0.0 && tau < b {
        // v(τ) = V(1 − cos(πτ/b))/2
        let x = v * 0.5 * (tau - b / pi * (pi * tau / b).sin());
        return (x, v * 0.5 * (1.0 - (pi * tau / b).cos()));
    }
    let x_b = 0.5 * v * b;
    if tau < b + tc {
        return (x_b + v * (tau - b), v);
    }
    let tau2 = tau - b - tc;
    if b > 0.0 && tau2 < b {
        let x = x_b + v * tc + v * 0.5 * (tau2 + b / pi * (pi * tau2 / b).sin());
        return (x, v * 0.5 * (1.0 + (pi * tau2 / b).cos()));
    }
    (target, 0.0)
}

/// Value and rate of the half-sine pulse.
fn half_sine(start: f64, duration: f64, peak: f64, t: f64) -> (f64, f64) {
    let tau = t - start;
    if duration <= 0.0 || tau < 0.0 || tau > duration {
        return (0.0, 0.0);
    }
    let w = std::f64::consts::PI / duration;
    let (s, c) = (w * tau).sin_cos();
    (peak * s, peak * w * c)
}

fn table_value(points: &[[f64; 2]], t: f64) -> (f64, f64) {
    match points {
        [] => (0.0, 0.0),
        [p] => (p[1], 0.0),
        _ => {
            let first = points[0];
            let last = points[points.len() - 1];
            if t <= first[0] {
                return (first[1], 0.0);
            }
            if t >= last[0] {
                return (last[1], 0.0);
            }
            let k = points.partition_point(|p| p[0] <= t).max(1) - 1;
            let (a, b) = (points[k], points[k + 1]);
            let slope = (b[1] - a[1]) / (b[0] - a[0]);
            (a[1] + slope * (t - a[0]), slope)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a kink or jump a solver could step across: on a fine grid, wherever the
    /// value or the rate of a function of any kind jumps, a stop lies in or next to that
    /// grid cell; a pulse is cut into `PULSE_PIECES` pieces.
    #[test]
    fn stops_mark_every_jump_and_kink_and_cut_pulses() {
        let fs = [
            TimeFunction::Constant { value: 2.0 },
            TimeFunction::Step {
                start: 0.3,
                value: 2.0,
            },
            TimeFunction::Ramp {
                start: 0.2,
                rate: 4.0,
                target: -1.0,
            },
            TimeFunction::SmoothRamp {
                start: 0.1,
                rate: 2.0,
                target: 1.0,
                blend: 0.2,
            },
            TimeFunction::HalfSine {
                start: 0.4,
                duration: 0.05,
                peak: 1e5,
            },
            TimeFunction::Pulse {
                start: 0.4,
                duration: 0.05,
                value: 3.0,
            },
            TimeFunction::Table {
                points: vec![[0.1, 0.0], [0.5, 1.0], [0.7, -1.0]],
            },
        ];
        let dt = 1e-4;
        for f in &fs {
            let mut stops = Vec::new();
            f.stops(&mut stops);
            let near = |a: f64, b: f64| stops.iter().any(|&s| s >= a - 1e-12 && s <= b + 1e-12);
            let (v, r) = (
                |k: i32| f.value(k as f64 * dt),
                |k: i32| f.rate(k as f64 * dt),
            );
            let small = 1e-6 * (0..10_000).map(|k| r(k).abs()).fold(1.0, f64::max);
            for k in 1..10_000 {
                let (a, b) = (k as f64 * dt, (k + 1) as f64 * dt);
                // a jump: the value moves by more than its rates allow over the cell
                let allowed = dt * r(k).abs().max(r(k + 1).abs()) * 1.5 + small * dt;
                if (v(k + 1) - v(k)).abs() > allowed + 1e-12 {
                    assert!(near(a, b), "{f:?}: a jump in [{a}, {b}] without a stop");
                }
                // a kink: the rate changes across the cell far more than across its neighbours
                let here = (r(k + 1) - r(k)).abs();
                let around = (r(k) - r(k - 1)).abs() + (r(k + 2) - r(k + 1)).abs();
                if here > small && here > 2.0 * around {
                    assert!(
                        near(a - dt, b + dt),
                        "{f:?}: a kink in [{a}, {b}] without a stop"
                    );
                }
            }
            if let TimeFunction::HalfSine {
                start, duration, ..
            }
            | TimeFunction::Pulse {
                start, duration, ..
            } = f
            {
                let inside = stops
                    .iter()
                    .filter(|&&s| s >= *start && s <= start + duration)
                    .count();
                assert_eq!(inside, PULSE_PIECES + 1, "{f:?}: {stops:?}");
            }
        }
    }

    /// Catches a ramp that overshoots its target or has the wrong sign of rate.
    #[test]
    fn ramp_reaches_target_at_rate() {
        let f = TimeFunction::Ramp {
            start: 1.0,
            rate: 0.1,
            target: -0.0144,
        };
        assert_eq!(f.value(0.5), 0.0);
        assert!((f.value(1.1) + 0.01).abs() < 1e-15);
        assert_eq!(f.value(5.0), -0.0144);
        assert_eq!(f.rate(1.05), -0.1);
        assert_eq!(f.rate(3.0), 0.0);
        assert!((f.end_time() - 1.144).abs() < 1e-12);
    }

    /// Catches a smooth ramp that misses its target, jumps in velocity, or whose rate is
    /// not the derivative of its value.
    #[test]
    fn smooth_ramp_is_c1_and_reaches_target() {
        let f = TimeFunction::SmoothRamp {
            start: 0.1,
            rate: 0.1,
            target: -0.0144,
            blend: 0.02,
        };
        assert_eq!(f.value(0.0), 0.0);
        assert_eq!(f.rate(0.1), 0.0);
        assert!((f.value(f.end_time()) + 0.0144).abs() < 1e-12);
        assert!((f.value(10.0) + 0.0144).abs() < 1e-15);
        let mut t = 0.1;
        while t < f.end_time() {
            let h = 1e-7;
            let num = (f.value(t + h) - f.value(t - h)) / (2.0 * h);
            assert!(
                (num - f.rate(t)).abs() < 1e-6,
                "t={t}: {num} vs {}",
                f.rate(t)
            );
            t += 0.001;
        }
        // peak speed is the nominal rate
        assert!((f.rate(0.1 + 0.07) + 0.1).abs() < 1e-12);
    }

    /// Catches a half-sine pulse with the wrong peak, support or rate, and a pulse
    /// whose bad duration is accepted.
    #[test]
    fn half_sine_and_pulse() {
        let f = TimeFunction::HalfSine {
            start: 0.1,
            duration: 0.05,
            peak: 25e3,
        };
        assert_eq!(f.value(0.09), 0.0);
        assert_eq!(f.value(0.16), 0.0);
        assert!((f.value(0.125) - 25e3).abs() < 1e-9);
        assert!((f.end_time() - 0.15).abs() < 1e-15);
        let h = 1e-8;
        let t = 0.11;
        let num = (f.value(t + h) - f.value(t - h)) / (2.0 * h);
        assert!((num - f.rate(t)).abs() < 1e-3 * f.rate(t).abs());
        let p = TimeFunction::Pulse {
            start: 0.1,
            duration: 0.05,
            value: 2.0,
        };
        assert_eq!(p.value(0.12), 2.0);
        assert_eq!(p.value(0.151), 0.0);
        let (v, t_max) = p.extremes();
        assert_eq!(v, 2.0);
        assert!((t_max - 0.15).abs() < 1e-12);
        for d in [0.0, -1.0, f64::NAN] {
            let bad = TimeFunction::HalfSine {
                start: 0.0,
                duration: d,
                peak: 1.0,
            };
            assert!(bad.problem().is_some(), "{d}");
        }
    }

    /// Catches a wrong interpolation segment in tables.
    #[test]
    fn table_interpolates_and_clamps() {
        let f = TimeFunction::Table {
            points: vec![[0.0, 0.0], [1.0, 2.0], [3.0, 0.0]],
        };
        assert_eq!(f.value(-1.0), 0.0);
        assert_eq!(f.value(0.5), 1.0);
        assert_eq!(f.value(2.0), 1.0);
        assert_eq!(f.rate(2.0), -1.0);
        assert_eq!(f.value(9.0), 0.0);
        assert!(TimeFunction::Table {
            points: vec![[1.0, 0.0], [1.0, 1.0]]
        }
        .problem()
        .is_some());
    }
}
