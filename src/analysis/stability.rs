//! Running stability by transient runs (issue 9 §1): the decay measure of a lateral
//! displacement history after an impulse, and the bracket-and-bisect search for the
//! critical speed over runs at different speeds (`docs/stability.md`).
//!
//! **Criterion** (objective, documented): after the impulse, take the half-cycle peaks
//! A_k = max |y| between successive zero crossings of y and fit ln A_k against distance
//! over the later half of the peaks: the slope δ [1/m] is the decay rate. A run is
//! *stable* when the oscillation has died out (the final amplitude, max |y| over the last
//! 10 % of the distance, is below `dead_amplitude`) or when it still decays
//! (δ < −`min_decay_rate`). A limit cycle (δ ≈ 0 at a finite amplitude) and a growing
//! oscillation (δ > 0) are unstable. `min_decay_rate` = 2e-5 1/m (an e-fold in 50 km,
//! longer than any run) separates a slow linear decay just below the critical speed from
//! a saturated limit cycle.

use std::collections::BTreeMap;

use serde::Serialize;

/// Thresholds of the stability criterion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecayCriterion {
    /// An oscillation below this final amplitude has died out [m].
    pub dead_amplitude: f64,
    /// Decay rate below −this counts as decaying [1/m].
    pub min_decay_rate: f64,
}

impl Default for DecayCriterion {
    /// 0.1 mm and 2e-5 1/m.
    fn default() -> Self {
        Self {
            dead_amplitude: 1e-4,
            min_decay_rate: 2e-5,
        }
    }
}

/// What one run says about stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecayMeasure {
    /// Largest |y| after the impulse [m].
    pub peak_amplitude_m: f64,
    /// Largest |y| over the last 10 % of the distance [m].
    pub final_amplitude_m: f64,
    /// Decay rate δ of the half-cycle peaks over the later half [1/m] (NaN: too few peaks).
    pub decay_rate_per_m: f64,
    /// Frequency of the oscillation from zero crossings over the later half [Hz] (NaN: none).
    pub frequency_hz: f64,
    /// Wavelength V/f from the distance between crossings [m] (NaN: none).
    pub wavelength_m: f64,
    /// The verdict of the criterion.
    pub stable: bool,
}

/// Decay measure of y(s) sampled at times t and distances s, from distance `s_from` on.
pub fn decay_measure(
    t: &[f64],
    s: &[f64],
    y: &[f64],
    s_from: f64,
    c: &DecayCriterion,
) -> DecayMeasure {
    let k0 = s.partition_point(|v| *v < s_from);
    let (t, s, y) = (
        &t[k0.min(t.len())..],
        &s[k0.min(s.len())..],
        &y[k0.min(y.len())..],
    );
    let n = y.len().min(s.len()).min(t.len());
    let nan = f64::NAN;
    if n < 3 {
        return DecayMeasure {
            peak_amplitude_m: nan,
            final_amplitude_m: nan,
            decay_rate_per_m: nan,
            frequency_hz: nan,
            wavelength_m: nan,
            stable: false,
        };
    }
    let peak = y[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let s_last = s[n - 1] - 0.1 * (s[n - 1] - s[0]);
    let last = y[..n]
        .iter()
        .zip(&s[..n])
        .filter(|(_, sv)| **sv >= s_last)
        .fold(0.0f64, |a, (v, _)| a.max(v.abs()));
    // zero crossings (linear interpolation) and half-cycle peaks between them
    let mut crossings: Vec<(f64, f64)> = Vec::new();
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    let mut best = (0.0f64, s[0]);
    for k in 1..n {
        if y[k].abs() > best.0 {
            best = (y[k].abs(), s[k]);
        }
        if (y[k - 1] < 0.0) != (y[k] < 0.0) {
            let f = -y[k - 1] / (y[k] - y[k - 1]);
            crossings.push((
                t[k - 1] + f * (t[k] - t[k - 1]),
                s[k - 1] + f * (s[k] - s[k - 1]),
            ));
            if best.0 > 0.0 {
                peaks.push(best);
            }
            best = (0.0, s[k]);
        }
    }
    let later = &peaks[peaks.len() / 2..];
    let decay = if later.len() >= 3 {
        let m = later.len() as f64;
        let (sx, sy) = later
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.1, a.1 + p.0.ln()));
        let (mx, my) = (sx / m, sy / m);
        let (num, den) = later.iter().fold((0.0, 0.0), |a, p| {
            (
                a.0 + (p.1 - mx) * (p.0.ln() - my),
                a.1 + (p.1 - mx) * (p.1 - mx),
            )
        });
        if den > 0.0 {
            num / den
        } else {
            nan
        }
    } else {
        nan
    };
    let late_cross = &crossings[crossings.len() / 2..];
    let (freq, wl) = if late_cross.len() >= 3 {
        let (a, b) = (late_cross[0], late_cross[late_cross.len() - 1]);
        let half_cycles = (late_cross.len() - 1) as f64;
        (
            half_cycles / (2.0 * (b.0 - a.0)),
            2.0 * (b.1 - a.1) / half_cycles,
        )
    } else {
        (nan, nan)
    };
    let stable = last < c.dead_amplitude || decay < -c.min_decay_rate;
    DecayMeasure {
        peak_amplitude_m: peak,
        final_amplitude_m: last,
        decay_rate_per_m: decay,
        frequency_hz: freq,
        wavelength_m: wl,
        stable,
    }
}

/// Result of a critical-speed search: every run made, and the bracket.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSearch {
    /// The highest stable speed and the lowest unstable one found [m/s].
    pub bracket: (f64, f64),
    /// Critical speed: the bracket's midpoint [m/s].
    pub critical_speed: f64,
    /// Every run: speed and its measure, by increasing speed.
    pub runs: Vec<(f64, DecayMeasure)>,
}

/// Why a search failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    /// A run failed (its reason).
    #[error("run at {speed:.2} m/s failed: {reason}")]
    Run {
        /// Speed of the failed run [m/s].
        speed: f64,
        /// Why.
        reason: String,
    },
    /// Stable (or unstable) over the whole speed range.
    #[error("no change of stability between {v_min} and {v_max} m/s (all runs {verdict})")]
    NoBracket {
        /// Lower end [m/s].
        v_min: f64,
        /// Upper end [m/s].
        v_max: f64,
        /// "stable" or "unstable".
        verdict: &'static str,
    },
}

/// Find the critical speed: step from `start` by `step` (up while stable, down while
/// unstable) within [v_min, v_max], then bisect the bracket to `tolerance` [m/s]. Runs
/// are cached by speed; `run(V)` makes one run and measures it.
pub fn search_critical_speed(
    mut run: impl FnMut(f64) -> Result<DecayMeasure, String>,
    start: f64,
    step: f64,
    (v_min, v_max): (f64, f64),
    tolerance: f64,
) -> Result<SpeedSearch, SearchError> {
    let mut cache: BTreeMap<u64, (f64, DecayMeasure)> = BTreeMap::new();
    let mut eval =
        |v: f64, cache: &mut BTreeMap<u64, (f64, DecayMeasure)>| -> Result<bool, SearchError> {
            let key = (v * 1e6).round() as u64;
            if let Some((_, m)) = cache.get(&key) {
                return Ok(m.stable);
            }
            let m = run(v).map_err(|reason| SearchError::Run { speed: v, reason })?;
            cache.insert(key, (v, m));
            Ok(m.stable)
        };
    let mut v = start.clamp(v_min, v_max);
    let first = eval(v, &mut cache)?;
    let (mut lo, mut hi);
    if first {
        lo = v;
        loop {
            if v >= v_max {
                return Err(SearchError::NoBracket {
                    v_min,
                    v_max,
                    verdict: "stable",
                });
            }
            v = (v + step).min(v_max);
            if !eval(v, &mut cache)? {
                hi = v;
                break;
            }
            lo = v;
        }
    } else {
        hi = v;
        loop {
            if v <= v_min {
                return Err(SearchError::NoBracket {
                    v_min,
                    v_max,
                    verdict: "unstable",
                });
            }
            v = (v - step).max(v_min);
            if eval(v, &mut cache)? {
                lo = v;
                break;
            }
            hi = v;
        }
    }
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if eval(mid, &mut cache)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(SpeedSearch {
        bracket: (lo, hi),
        critical_speed: 0.5 * (lo + hi),
        runs: cache.into_values().collect(),
    })
}

/// Prud'homme limit of the track-shifting force ΣY for static axle load `axle_load` [N]:
/// α·(10 kN + P/3) with α = 0.85 for freight wagons (EN 14363) [N].
pub fn prudhomme_limit(axle_load: f64, alpha: f64) -> f64 {
    alpha * (10e3 + axle_load / 3.0)
}

/// EN 14363 stability quantity: the largest sliding rms of ΣY(s) over windows of
/// `window` metres (100 m in the standard), for samples at distances `s` [N]. Samples are
/// weighted by their distance step (trapezoidal), so uneven sampling is allowed; NaN when
/// the run is shorter than one window.
pub fn sliding_rms_max(s: &[f64], v: &[f64], window: f64) -> f64 {
    let squares: Vec<f64> = v.iter().map(|x| x * x).collect();
    super::post::sliding_mean_max(s, &squares, window).sqrt()
}

/// Settings of a critical-speed search over transient runs of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SearchSettings {
    /// Wheelset whose lateral displacement is measured.
    pub wheelset: u32,
    /// Simulated time of each run [s].
    pub duration: f64,
    /// Speed range [m/s].
    pub range: (f64, f64),
    /// First speed [m/s].
    pub start: f64,
    /// Bracketing step [m/s].
    pub step: f64,
    /// Bisection tolerance [m/s] (0.25 in issue 9).
    pub tolerance: f64,
    /// Stability criterion.
    pub criterion: DecayCriterion,
}

/// Critical speed of a scenario's vehicle by transient runs: at each speed the scenario
/// (its impulse, contact, vehicle) runs for `duration` seconds and the lateral
/// displacement of the measured wheelset after the impulse goes through
/// [`decay_measure`]; a derailment counts as unstable. `progress` sees every run.
pub fn scenario_critical_speed(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    progress: &mut dyn FnMut(f64, &DecayMeasure),
) -> Result<SpeedSearch, SearchError> {
    let after = base
        .impulse
        .as_ref()
        .map(|i| i.start + i.duration)
        .unwrap_or(0.0);
    let column = format!("y{}_m", st.wheelset);
    let run_at = |v: f64| -> Result<DecayMeasure, String> {
        let mut s = base.clone();
        s.speed = crate::track::frame::SpeedProfile::Constant { speed: v };
        s.duration = st.duration;
        let r = crate::analysis::running::run(&s, &mut |_| {}).map_err(|e| e.to_string())?;
        if let Some(f) = &r.failure {
            if f.reason.contains("derailment") {
                let m = DecayMeasure {
                    peak_amplitude_m: f64::INFINITY,
                    final_amplitude_m: f64::INFINITY,
                    decay_rate_per_m: f64::INFINITY,
                    frequency_hz: f64::NAN,
                    wavelength_m: f64::NAN,
                    stable: false,
                };
                progress(v, &m);
                return Ok(m);
            }
            return Err(format!("t = {:.3} s: {}", f.t, f.reason));
        }
        let h = r.history("wheelsets").ok_or("no wheelset history")?;
        let k = h
            .index(&column)
            .ok_or_else(|| format!("no wheelset {}", st.wheelset))?;
        let (t, sv, y) = (h.column(0), h.column(1), h.column(k));
        let s_from = sv
            .iter()
            .zip(&t)
            .find(|(_, tt)| **tt >= after)
            .map(|(s, _)| *s)
            .unwrap_or(0.0);
        let m = decay_measure(&t, &sv, &y, s_from, &st.criterion);
        progress(v, &m);
        Ok(m)
    };
    search_critical_speed(run_at, st.start, st.step, st.range, st.tolerance)
}
