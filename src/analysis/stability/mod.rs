//! Running stability by transient runs: the decay measure of a lateral
//! displacement history after an impulse, and the bracket-and-bisect search for the
//! critical speed over runs at different speeds (`docs/stability.md`).
//!
//! **Criterion** (objective, documented): after the impulse, remove the mean offset ȳ of
//! the later half of the record (a wheelset resting against a flange or held off-centre by
//! friction is not oscillating), take the half-cycle peaks A_k = max |y − ȳ| between
//! successive crossings of ȳ and fit ln A_k against distance
//! over the later half of the peaks: the slope δ [1/m] is the decay rate. A run is
//! *stable* when the oscillation has died out (the final amplitude, max |y| over the last
//! 10 % of the distance about ȳ, is below `dead_amplitude`) or when it still decays
//! (δ < −`min_decay_rate`). A limit cycle (δ ≈ 0 at a finite amplitude) and a growing
//! oscillation (δ > 0) are unstable. `min_decay_rate` = 2e-5 1/m (an e-fold in 50 km,
//! longer than any run) separates a slow linear decay just below the critical speed from
//! a saturated limit cycle.
//!
//! **Hunting criterion** (`hunting_amplitude`, the study's tables): a vehicle with friction
//! dampers settles after the impulse into small self-sustained oscillations (the Y25's
//! sidebearers: 1–3 mm, with a small ΣY) long before it hunts flange to flange. With
//! `hunting_amplitude = Some(a)` a run is unstable when its final amplitude reaches `a`
//! (default 4 mm, 80 % of the 5 mm flangeway clearance of the conicity level), and the
//! small cycles count as stable; the decay rate is still reported.

mod ramp;
pub mod runs_json;
mod scan;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use ramp::{ramp_down, ramp_verdict, RampDown, RAMP_SETTLED_HALF_CYCLES, RAMP_SETTLED_SPEED};
pub use scan::{scan_stability, scenario_scan, Boundary, SpeedScan, MAX_SCAN_SPEEDS};

/// Thresholds of the stability criterion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecayCriterion {
    /// An oscillation below this final amplitude has died out [m].
    #[serde(rename = "dead_amplitude_m")]
    pub dead_amplitude: f64,
    /// Decay rate below −this counts as decaying [1/m].
    #[serde(rename = "min_decay_rate_per_m")]
    pub min_decay_rate: f64,
    /// When set, the verdict is the hunting criterion: unstable when the final amplitude
    /// reaches this value [m] (a limit cycle reaching the flange).
    #[serde(rename = "hunting_amplitude_m")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hunting_amplitude: Option<f64>,
}

impl DecayCriterion {
    /// The hunting criterion at `amplitude` [m], the dead amplitude as the default.
    pub fn hunting(amplitude: f64) -> Self {
        Self {
            hunting_amplitude: Some(amplitude),
            ..Self::default()
        }
    }

    /// Verdict on a final amplitude and decay rate.
    pub fn stable(&self, final_amplitude: f64, decay_rate: f64) -> bool {
        match self.hunting_amplitude {
            Some(a) => final_amplitude < a,
            None => final_amplitude < self.dead_amplitude || decay_rate < -self.min_decay_rate,
        }
    }
}

/// Default amplitude of the hunting criterion [m] (`docs/stability.md` §1).
pub const HUNTING_AMPLITUDE: f64 = 4e-3;

impl Default for DecayCriterion {
    /// 0.1 mm and 2e-5 1/m.
    fn default() -> Self {
        Self {
            dead_amplitude: 1e-4,
            min_decay_rate: 2e-5,
            hunting_amplitude: None,
        }
    }
}

/// What one run says about stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecayMeasure {
    /// Largest |y| after the impulse [m].
    pub peak_amplitude_m: f64,
    /// Largest |y − ȳ| over the last 10 % of the distance [m].
    pub final_amplitude_m: f64,
    /// The final amplitude over the largest |y − ȳ| of the 10 % of the distance before it:
    /// above 1 the oscillation was still growing when the run ended (NaN: not measured).
    pub final_growth: f64,
    /// Mean offset ȳ of the later half of the record [m].
    pub offset_m: f64,
    /// Decay rate δ of the half-cycle peaks over the later half [1/m] (NaN: too few peaks).
    pub decay_rate_per_m: f64,
    /// Frequency of the oscillation from zero crossings over the later half [Hz] (NaN: none).
    pub frequency_hz: f64,
    /// Wavelength V/f from the distance between crossings [m] (NaN: none).
    pub wavelength_m: f64,
    /// The verdict of the criterion.
    pub stable: bool,
    /// Simulated time of the run judged [s] (a search extends provisional runs; 0: the
    /// measure of a record, not of a search's run).
    pub duration_s: f64,
    /// EN 14363 stability quantity: the largest 100 m sliding rms of ΣY over the wheelsets
    /// after the impulse [N] (NaN: not measured, or the run shorter than 100 m).
    pub sum_y_rms_n: f64,
    /// Its limit, half the Prud'homme limit of the mean static axle load [N] (NaN: none).
    pub sum_y_rms_limit_n: f64,
    /// Scale of the impulse peak of the run judged (1: the scenario's; another value: the
    /// ensemble member that hunted, [`SearchSettings::ensemble`]).
    pub impulse_scale: f64,
}

impl DecayMeasure {
    /// EN 14363 verdict: the sliding rms of ΣY below its limit (`None`: not measured).
    pub fn en14363_stable(&self) -> Option<bool> {
        (self.sum_y_rms_n.is_finite() && self.sum_y_rms_limit_n.is_finite())
            .then_some(self.sum_y_rms_n < self.sum_y_rms_limit_n)
    }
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
            final_growth: nan,
            offset_m: nan,
            decay_rate_per_m: nan,
            frequency_hz: nan,
            wavelength_m: nan,
            stable: false,
            duration_s: 0.0,
            sum_y_rms_n: nan,
            sum_y_rms_limit_n: nan,
            impulse_scale: 1.0,
        };
    }
    let peak = y[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let offset = y[n / 2..n].iter().sum::<f64>() / (n - n / 2) as f64;
    let y: Vec<f64> = y[..n].iter().map(|v| v - offset).collect();
    let s_last = s[n - 1] - 0.1 * (s[n - 1] - s[0]);
    let s_before = s[n - 1] - 0.2 * (s[n - 1] - s[0]);
    let window_max = |lo: f64, hi: f64| {
        y[..n]
            .iter()
            .zip(&s[..n])
            .filter(|(_, sv)| **sv >= lo && **sv < hi)
            .fold(0.0f64, |a, (v, _)| a.max(v.abs()))
    };
    let last = window_max(s_last, f64::INFINITY);
    let before = window_max(s_before, s_last);
    let growth = if before > 0.0 { last / before } else { nan };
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
    let stable = c.stable(last, decay);
    DecayMeasure {
        peak_amplitude_m: peak,
        final_amplitude_m: last,
        final_growth: growth,
        decay_rate_per_m: decay,
        frequency_hz: freq,
        wavelength_m: wl,
        stable,
        duration_s: 0.0,
        offset_m: offset,
        sum_y_rms_n: nan,
        sum_y_rms_limit_n: nan,
        impulse_scale: 1.0,
    }
}

/// Doublings of a run whose stable verdict is provisional ([`DecayMeasure::provisional`]):
/// the search runs it again at 2× and 4× the duration until the verdict is not provisional.
pub const EXTENSIONS: u32 = 2;

/// The measure of `measure(duration)`, run again at twice and four times the duration
/// while its stable verdict is provisional under the hunting criterion of `c` (at most
/// [`EXTENSIONS`] doublings); its `duration_s` is that of the run judged.
pub fn until_decided(
    mut measure: impl FnMut(f64) -> crate::Result<DecayMeasure>,
    duration: f64,
    c: &DecayCriterion,
) -> crate::Result<DecayMeasure> {
    let mut d = duration;
    let mut m = measure(d)?;
    let mut doublings = 0;
    while let Some(a) = c.hunting_amplitude {
        if !m.provisional(a) || doublings == EXTENSIONS {
            break;
        }
        d *= 2.0;
        doublings += 1;
        m = measure(d)?;
    }
    m.duration_s = d;
    Ok(m)
}

/// Share of the hunting amplitude above which a stable run that ends still growing
/// ([`DecayMeasure::final_growth`] > 1) is a provisional verdict.
pub const PROVISIONAL_SHARE: f64 = 0.75;

impl DecayMeasure {
    /// True when this stable verdict under the hunting criterion at `amplitude` may be the
    /// run's length rather than the vehicle: the final amplitude is at least
    /// [`PROVISIONAL_SHARE`] of it and still growing (a longer run may reach it).
    pub fn provisional(&self, amplitude: f64) -> bool {
        self.stable
            && self.final_amplitude_m >= PROVISIONAL_SHARE * amplitude
            && self.final_growth > 1.0
    }
}

/// Result of a critical-speed search: every run made, and the bracket.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSearch {
    /// The highest stable speed and the lowest unstable one found [m/s].
    #[serde(rename = "bracket_m_s")]
    pub bracket: (f64, f64),
    /// Critical speed: the bracket's midpoint [m/s].
    #[serde(rename = "critical_speed_m_s")]
    pub critical_speed: f64,
    /// Every run: speed and its measure, by increasing speed.
    #[serde(with = "runs_json")]
    pub runs: Vec<(f64, DecayMeasure)>,
}

/// A run of a search that could not be judged: why, as the library's error.
pub(crate) fn run_failed(reason: impl std::fmt::Display) -> crate::Error {
    crate::Error::analysis("stability run", reason)
}

/// The reason of a failed run as a search reports it (`run at V m/s failed: reason`).
pub(crate) fn run_reason(e: &crate::Error) -> String {
    match e {
        crate::Error::Analysis { reason, .. } => reason.clone(),
        e => e.to_string(),
    }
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
    /// A scan's grid asks for more runs than [`MAX_SCAN_SPEEDS`].
    #[error("a scan of {speeds} speeds exceeds the limit of {max} (use a coarser step)")]
    TooManySpeeds {
        /// Speeds the grid would need.
        speeds: usize,
        /// The limit.
        max: usize,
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
    mut run: impl FnMut(f64) -> crate::Result<DecayMeasure>,
    start: f64,
    step: f64,
    range: (f64, f64),
    tolerance: f64,
) -> Result<SpeedSearch, SearchError> {
    search_core(
        |speeds: &[f64]| speeds.iter().map(|&v| run(v)).collect(),
        false,
        None,
        start,
        step,
        range,
        tolerance,
    )
}

/// [`search_critical_speed`] using a second core: with each run the search needs, the run
/// it would need next is made beside it — the next step while bracketing, and in the
/// bisection the midpoint of the half where the critical speed is expected: where the
/// final amplitudes of the bracket's two runs, interpolated linearly, reach `threshold`
/// (the hunting amplitude), else the half the last bisection step kept. The decisions are
/// the sequential search's, so the bracket and the critical speed are identical; a
/// speculative run whose speed is never needed is listed with the others.
pub fn search_critical_speed_speculative(
    run: impl Fn(f64) -> crate::Result<DecayMeasure> + Sync,
    threshold: Option<f64>,
    start: f64,
    step: f64,
    range: (f64, f64),
    tolerance: f64,
) -> Result<SpeedSearch, SearchError> {
    use rayon::prelude::*;
    search_core(
        |speeds: &[f64]| speeds.par_iter().map(|&v| run(v)).collect(),
        true,
        threshold,
        start,
        step,
        range,
        tolerance,
    )
}

/// Finest bisection resolution of a search [m/s] (runs are told apart to 1e-6 m/s).
pub const MIN_RESOLUTION: f64 = 1e-5;

/// The search of [`search_critical_speed`]; `runs` makes the runs of a list of speeds
/// (the first needed, the second speculative when `speculate`); `threshold` is the
/// amplitude the bisection's guess interpolates to (see
/// [`search_critical_speed_speculative`]).
fn search_core(
    mut runs: impl FnMut(&[f64]) -> Vec<crate::Result<DecayMeasure>>,
    speculate: bool,
    threshold: Option<f64>,
    start: f64,
    step: f64,
    (v_min, v_max): (f64, f64),
    tolerance: f64,
) -> Result<SpeedSearch, SearchError> {
    let key = |v: f64| (v * 1e6).round() as u64;
    let mut cache: BTreeMap<u64, (f64, DecayMeasure)> = BTreeMap::new();
    // the verdict at `v`, running `next` (if given and new) beside it
    let mut eval = |v: f64,
                    next: Option<f64>,
                    cache: &mut BTreeMap<u64, (f64, DecayMeasure)>|
     -> Result<bool, SearchError> {
        if let Some((_, m)) = cache.get(&key(v)) {
            return Ok(m.stable);
        }
        let mut speeds = vec![v];
        if let Some(n) = next.filter(|n| speculate && (v_min..=v_max).contains(n)) {
            if key(n) != key(v) && !cache.contains_key(&key(n)) {
                speeds.push(n);
            }
        }
        let mut results = runs(&speeds).into_iter();
        let needed = results.next();
        // a failed speculative run is made again, and reported, if it is needed
        for (&sv, r) in speeds[1..].iter().zip(results) {
            if let Ok(m) = r {
                cache.insert(key(sv), (sv, m));
            }
        }
        let m = needed
            .unwrap_or_else(|| Err(run_failed("no run made")))
            .map_err(|e| SearchError::Run {
                speed: v,
                reason: run_reason(&e),
            })?;
        cache.insert(key(v), (v, m));
        Ok(m.stable)
    };
    // every loop below is bounded: a step that does not move the speed (below its
    // rounding, or not positive) is refused, the bracketing makes at most one run per step
    // of the range and the bisection halves the bracket until it is `tolerance` wide
    if !(step.is_finite() && step > 0.0 && tolerance.is_finite() && tolerance >= MIN_RESOLUTION)
        || v_max + step == v_max
    {
        return Err(SearchError::Run {
            speed: start,
            reason: format!(
                "a bracketing step of {} m/s and a resolution of {} m/s do not move the speed (the resolution is at least {MIN_RESOLUTION} m/s)",
                crate::error::fmt_num(step),
                crate::error::fmt_num(tolerance)
            ),
        });
    }
    let mut v = start.clamp(v_min, v_max);
    let first = eval(v, Some((v + step).min(v_max)), &mut cache)?;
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
            if !eval(v, Some((v + step).min(v_max)), &mut cache)? {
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
            // if `v` is unstable too the search steps down again
            if eval(v, Some((v - step).max(v_min)), &mut cache)? {
                lo = v;
                break;
            }
            hi = v;
        }
    }
    let mut last_stable = true;
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break; // the bracket is as narrow as the numbers allow
        }
        // the next midpoint if `mid` gets the verdict expected
        let expect_stable = match threshold {
            Some(a) => {
                let amp = |v: f64| cache.get(&key(v)).map(|(_, m)| m.final_amplitude_m);
                match (amp(lo), amp(hi)) {
                    (Some(al), Some(ah)) if al.is_finite() && ah.is_finite() && ah != al => {
                        lo + (a - al) / (ah - al) * (hi - lo) > mid
                    }
                    _ => last_stable,
                }
            }
            None => last_stable,
        };
        let next = (hi - mid > tolerance).then_some(if expect_stable {
            0.5 * (mid + hi)
        } else {
            0.5 * (lo + mid)
        });
        last_stable = eval(mid, next, &mut cache)?;
        if last_stable {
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

/// Settings of a critical-speed search over transient runs of a scenario (in JSON every
/// key carries its unit: `duration_s`, `range_m_s`, …).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSettings {
    /// Wheelset whose lateral displacement is measured.
    pub wheelset: u32,
    /// Simulated time of each run [s].
    #[serde(rename = "duration_s")]
    pub duration: f64,
    /// Speed range [m/s].
    #[serde(rename = "range_m_s")]
    pub range: (f64, f64),
    /// First speed [m/s].
    #[serde(rename = "start_m_s")]
    pub start: f64,
    /// Bracketing step [m/s].
    #[serde(rename = "step_m_s")]
    pub step: f64,
    /// Bisection resolution: the search stops when the bracket is this narrow [m/s].
    #[serde(rename = "resolution_m_s")]
    pub tolerance: f64,
    /// Stability criterion.
    pub criterion: DecayCriterion,
    /// After the search, run the bracket's two speeds again with every integrator
    /// tolerance divided by this factor ([`tolerance_check`]; `None`: no check).
    #[serde(rename = "tolerance_check_factor")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance_check: Option<f64>,
    /// Scan the whole range on a grid of this step and bisect every verdict change
    /// ([`scan_stability`]) instead of bracketing from `start` (`None`: bracket) [m/s].
    #[serde(rename = "scan_step_m_s")]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scan: Option<f64>,
    /// Runs per speed: a stable verdict is confirmed by `ensemble − 1` more runs with the
    /// impulse peak scaled by 1 ± [`ENSEMBLE_SPREAD`], 1 ± 2·…, and the speed is unstable
    /// when any of them hunts ([`judged_run`]; 1: the scenario's run alone).
    #[serde(rename = "ensemble_runs")]
    pub ensemble: u32,
    /// Every integrator tolerance of the scenario divided by this factor for every run of
    /// the search (1: the scenario's own; a convergence check of the whole search).
    #[serde(rename = "tighten_factor")]
    pub tighten: f64,
}

/// `base` with every integrator tolerance divided by `factor`.
pub fn tightened(base: &crate::scenario::Scenario, factor: f64) -> crate::scenario::Scenario {
    let mut s = base.clone();
    s.ode.rtol /= factor;
    s.ode.atol_position /= factor;
    s.ode.atol_velocity /= factor;
    s
}

/// Relative step of the impulse peak between ensemble members ([`SearchSettings::ensemble`]).
pub const ENSEMBLE_SPREAD: f64 = 0.02;

/// Most runs per speed an ensemble may ask for.
pub const MAX_ENSEMBLE: u32 = 9;

/// Impulse scale of ensemble member `k` (0: the scenario's own): 1, 1 + ε, 1 − ε, 1 + 2ε, …
pub fn ensemble_scale(k: u32) -> f64 {
    let n = k.div_ceil(2) as f64;
    1.0 + if k % 2 == 1 { n } else { -n } * ENSEMBLE_SPREAD
}

/// The verdict of scenario `base` at speed `v` as a search judges it: the run extended
/// while provisional ([`until_decided`]), and a stable verdict confirmed by the other
/// members of the ensemble ([`SearchSettings::ensemble`]); the measure returned is the
/// scenario's own run, or that of the first member that hunted. In a band where the
/// verdict depends on perturbations of the size of the integration error (§1 of
/// docs/stability.md), "unstable when any member hunts" finds the band's lower edge
/// instead of one draw from it.
pub fn judged_run(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    v: f64,
) -> crate::Result<DecayMeasure> {
    ensemble_verdict(st.ensemble, |k| {
        // member 0 is the scenario itself: no copy
        let perturbed;
        let s = if k == 0 {
            base
        } else {
            let mut p = base.clone();
            let Some(i) = p.impulse.as_mut() else {
                return Err(run_failed(
                    "an ensemble perturbs the impulse: the scenario has none",
                ));
            };
            i.peak *= ensemble_scale(k);
            perturbed = p;
            &perturbed
        };
        until_decided(|d| measure_run(s, st, v, d), st.duration, &st.criterion)
    })
}

/// The ensemble's verdict: member 0's measure unless it is stable and a later member
/// (`member(k)`, k < `ensemble`, made only while every earlier one was stable) hunts, whose
/// measure is returned with its [`ensemble_scale`].
pub fn ensemble_verdict(
    ensemble: u32,
    mut member: impl FnMut(u32) -> crate::Result<DecayMeasure>,
) -> crate::Result<DecayMeasure> {
    let m = member(0)?;
    for k in 1..ensemble.clamp(1, MAX_ENSEMBLE) {
        if !m.stable {
            break;
        }
        let mk = member(k)?;
        if !mk.stable {
            return Ok(DecayMeasure {
                impulse_scale: ensemble_scale(k),
                ..mk
            });
        }
    }
    Ok(m)
}

/// The bracket's two verdicts again at tighter integrator tolerances: a
/// verdict that flips says the critical speed lies in a band where the verdict depends on
/// perturbations of the size of the integration error (`docs/stability.md` §1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToleranceCheck {
    /// Every tolerance divided by this factor.
    pub factor: f64,
    /// The bracket's stable speed [m/s] and whether it is still stable.
    pub stable_speed_m_s: f64,
    /// Still stable at the tighter tolerances.
    pub stable_holds: bool,
    /// The bracket's unstable speed [m/s].
    pub unstable_speed_m_s: f64,
    /// Still unstable at the tighter tolerances.
    pub unstable_holds: bool,
}

impl ToleranceCheck {
    /// Both verdicts hold.
    pub fn holds(&self) -> bool {
        self.stable_holds && self.unstable_holds
    }

    /// A note for a check that failed (`None` when both verdicts hold).
    pub fn note(&self) -> Option<String> {
        let flipped: Vec<String> = [
            (!self.stable_holds)
                .then(|| format!("{:.2} m/s turns unstable", self.stable_speed_m_s)),
            (!self.unstable_holds)
                .then(|| format!("{:.2} m/s turns stable", self.unstable_speed_m_s)),
        ]
        .into_iter()
        .flatten()
        .collect();
        (!flipped.is_empty()).then(|| {
            format!(
                "; with {}× tighter tolerances {}: the verdict near the critical speed depends \
                 on the integration error (a chaotic band, docs/stability.md §1)",
                self.factor,
                flipped.join(" and ")
            )
        })
    }
}

/// [`ToleranceCheck`] of a search's bracket: the scenario `base` with every integrator
/// tolerance divided by `factor`, its runs measured as the search measures them.
pub fn tolerance_check(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    found: &SpeedSearch,
    factor: f64,
) -> Result<ToleranceCheck, SearchError> {
    let tight = tightened(base, factor);
    let (lo, hi) = found.bracket;
    let verdict = |v: f64| {
        judged_run(&tight, st, v)
            .map(|m| m.stable)
            .map_err(|e| SearchError::Run {
                speed: v,
                reason: run_reason(&e),
            })
    };
    Ok(ToleranceCheck {
        factor,
        stable_speed_m_s: lo,
        stable_holds: verdict(lo)?,
        unstable_speed_m_s: hi,
        unstable_holds: !verdict(hi)?,
    })
}

/// One run of scenario `base` at speed `v` for `duration` seconds, measured as the search
/// measures its runs (wheelset `st.wheelset` after the impulse; a derailment is unstable).
pub fn measure_run(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    v: f64,
    duration: f64,
) -> crate::Result<DecayMeasure> {
    let after = base
        .impulse
        .as_ref()
        .map(|i| i.start + i.duration)
        .unwrap_or(0.0);
    let column = format!("y{}_m", st.wheelset);
    let mut s = tightened(base, st.tighten);
    s.speed = crate::track::frame::SpeedProfile::Constant { speed: v };
    s.duration = duration;
    let r = crate::analysis::running::run(&s, &mut |_| {})?;
    if let Some(f) = &r.failure {
        if f.reason.contains("derailment") {
            return Ok(DecayMeasure {
                peak_amplitude_m: f64::INFINITY,
                final_amplitude_m: f64::INFINITY,
                final_growth: f64::NAN,
                offset_m: f64::NAN,
                decay_rate_per_m: f64::INFINITY,
                frequency_hz: f64::NAN,
                wavelength_m: f64::NAN,
                stable: false,
                duration_s: 0.0,
                sum_y_rms_n: f64::INFINITY,
                sum_y_rms_limit_n: f64::NAN,
                impulse_scale: 1.0,
            });
        }
        return Err(run_failed(format!("t = {:.3} s: {}", f.t, f.reason)));
    }
    let h = r
        .history("wheelsets")
        .ok_or_else(|| run_failed("no wheelset history"))?;
    let k = h
        .index(&column)
        .ok_or_else(|| run_failed(format!("no wheelset {}", st.wheelset)))?;
    let (t, sv, y) = (h.column(0), h.column(1), h.column(k));
    let s_from = sv
        .iter()
        .zip(&t)
        .find(|(_, tt)| **tt >= after)
        .map(|(s, _)| *s)
        .unwrap_or(0.0);
    let mut m = decay_measure(&t, &sv, &y, s_from, &st.criterion);
    // EN 14363: sliding rms of ΣY over 100 m after the impulse, against half the
    // Prud'homme limit of the mean static axle load
    let k0 = sv.partition_point(|x| *x < s_from);
    let mut rms = f64::NAN;
    for w in &r.wheelsets {
        if let Some(j) = h.index(&format!("sum_y{}_n", w.index)) {
            let q = sliding_rms_max(&sv[k0..], &h.column(j)[k0..], 100.0);
            if q.is_finite() {
                rms = if rms.is_finite() { rms.max(q) } else { q };
            }
        }
    }
    let axles = r.wheelsets.len().max(1) as f64;
    m.sum_y_rms_n = rms;
    m.sum_y_rms_limit_n = 0.5 * prudhomme_limit(r.static_sum_q_n / axles, 0.85);
    Ok(m)
}

/// Critical speed of a scenario's vehicle by transient runs: at each speed the scenario
/// (its impulse, contact, vehicle) runs for `duration` seconds and the lateral
/// displacement of the measured wheelset after the impulse goes through
/// [`decay_measure`]; a derailment counts as unstable. `progress` sees every run. With
/// `speculate` the search makes a second run beside each one
/// ([`search_critical_speed_speculative`]: the same result in fewer run times when a core
/// is idle; leave it off where other searches keep the cores busy). With `st.scan` the
/// range is scanned instead ([`scenario_scan`]) and the lowest onset is the bracket.
pub fn scenario_critical_speed(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    speculate: bool,
    progress: &(dyn Fn(f64, &DecayMeasure) + Sync),
) -> Result<SpeedSearch, SearchError> {
    if let Some(step) = st.scan {
        return scenario_scan(base, st, step, progress)?.as_search();
    }
    let run_at = |v: f64| -> crate::Result<DecayMeasure> {
        let m = judged_run(base, st, v)?;
        progress(v, &m);
        Ok(m)
    };
    if speculate {
        let threshold = st.criterion.hunting_amplitude;
        search_critical_speed_speculative(
            run_at,
            threshold,
            st.start,
            st.step,
            st.range,
            st.tolerance,
        )
    } else {
        search_critical_speed(run_at, st.start, st.step, st.range, st.tolerance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A run whose verdict switches at `vc`, with a final amplitude rising through the
    /// 4 mm threshold there (3 mm below, 5 mm above, linear in between over ±2 m/s).
    fn fake_run(v: f64, vc: f64) -> crate::Result<DecayMeasure> {
        let a = (4e-3 + 5e-4 * (v - vc)).clamp(3e-3, 5e-3);
        let mut m = decay_measure(
            &[0.0, 1.0, 2.0],
            &[0.0, 1.0, 2.0],
            &[0.0; 3],
            0.0,
            &DecayCriterion::default(),
        );
        m.final_amplitude_m = a;
        m.stable = v < vc;
        Ok(m)
    }

    /// Catches an ensemble that stops at a stable member, runs members after a hunting
    /// one, reports the wrong member's measure, or perturbs the impulse asymmetrically.
    #[test]
    fn ensemble_is_unstable_when_any_member_hunts() {
        let scales: Vec<f64> = (0..5).map(ensemble_scale).collect();
        for (s, want) in scales.iter().zip([1.0, 1.02, 0.98, 1.04, 0.96]) {
            assert!((s - want).abs() < 1e-12, "{scales:?}");
        }
        let measure = |stable: bool, a: f64| {
            let mut m = fake_run(50.0, 60.0).unwrap();
            m.stable = stable;
            m.final_amplitude_m = a;
            m
        };
        // member 2 hunts: its measure, with its scale; member 3 is never made
        let mut made = Vec::new();
        let m = ensemble_verdict(4, |k| {
            made.push(k);
            Ok(measure(k != 2, 1e-3 * (k + 1) as f64))
        })
        .unwrap();
        assert_eq!(made, [0, 1, 2]);
        assert!(!m.stable && m.final_amplitude_m == 3e-3 && m.impulse_scale == 0.98);
        // all stable: member 0's measure; unstable at once: one run only
        let mut made = 0;
        let m = ensemble_verdict(3, |k| {
            made += 1;
            Ok(measure(true, 1e-3 * (k + 1) as f64))
        })
        .unwrap();
        assert!(m.stable && m.final_amplitude_m == 1e-3 && m.impulse_scale == 1.0 && made == 3);
        let mut made = 0;
        let m = ensemble_verdict(3, |_| {
            made += 1;
            Ok(measure(false, 5e-3))
        })
        .unwrap();
        assert!(!m.stable && made == 1);
        // a failed member fails the verdict; an ensemble of 0 is one run
        assert!(ensemble_verdict(3, |k| if k == 1 {
            Err(run_failed("boom"))
        } else {
            Ok(measure(true, 1e-3))
        })
        .is_err());
        let mut made = 0;
        ensemble_verdict(0, |_| {
            made += 1;
            Ok(measure(true, 1e-3))
        })
        .unwrap();
        assert_eq!(made, 1);
    }

    /// The sequential search of the tests: from 40 m/s in 10 m/s steps over 5–100 m/s.
    fn sequential(run: impl FnMut(f64) -> crate::Result<DecayMeasure>) -> SpeedSearch {
        search_critical_speed(run, 40.0, 10.0, (5.0, 100.0), 0.25).unwrap()
    }

    /// The same search on both cores, guessing by the 4 mm threshold.
    fn speculative(run: impl Fn(f64) -> crate::Result<DecayMeasure> + Sync) -> SpeedSearch {
        search_critical_speed_speculative(run, Some(4e-3), 40.0, 10.0, (5.0, 100.0), 0.25).unwrap()
    }

    /// Catches a speculative search that decides differently from the sequential one, or
    /// that fails on a speculative run it never needed: the same bracket and critical
    /// speed over critical speeds across the range, a failing speculative speed ignored.
    #[test]
    fn speculative_search_decides_as_the_sequential_one() {
        for vc in [12.3, 47.9, 60.23, 62.73, 88.8] {
            let seq = sequential(|v| fake_run(v, vc));
            let made = AtomicUsize::new(0);
            let spec = speculative(|v| {
                made.fetch_add(1, Ordering::Relaxed);
                fake_run(v, vc)
            });
            assert_eq!(spec.bracket, seq.bracket, "vc {vc}");
            assert_eq!(spec.critical_speed, seq.critical_speed);
            assert!(spec.bracket.0 < vc && vc <= spec.bracket.1);
            // every sequential run is among the speculative search's runs
            for (v, _) in &seq.runs {
                assert!(
                    spec.runs.iter().any(|(w, _)| w == v),
                    "vc {vc}: {v} missing"
                );
            }
            assert_eq!(made.load(Ordering::Relaxed), spec.runs.len());
            assert!(spec.runs.len() <= 2 * seq.runs.len());
        }
        // a speculative run that fails at a speed the search never needed does not fail
        // the search
        let mut checked = 0;
        for vc in [12.3, 47.9, 60.23, 62.73, 88.8, 33.3, 71.7] {
            let run = |v| fake_run(v, vc);
            let seq = sequential(run);
            let spec = speculative(run);
            let Some(&(unneeded, _)) = spec
                .runs
                .iter()
                .find(|(w, _)| !seq.runs.iter().any(|(v, _)| v == w))
            else {
                continue;
            };
            let failing = speculative(|v| {
                if v == unneeded {
                    Err(run_failed("fails"))
                } else {
                    fake_run(v, vc)
                }
            });
            assert_eq!(failing.bracket, seq.bracket, "vc {vc}");
            checked += 1;
        }
        assert!(checked > 0, "no speculative run was unneeded");
    }

    /// Catches a search that loops forever when its step does not move the speed (a step
    /// below the rounding of the speeds, 1e-300) or whose resolution is finer than the
    /// search tells speeds apart: an error before any run; at the finest resolution the
    /// bracket is found in a bounded number of runs.
    #[test]
    fn searches_end_whatever_the_step_and_resolution() {
        let made = AtomicUsize::new(0);
        let r = search_critical_speed(
            |v| {
                made.fetch_add(1, Ordering::Relaxed);
                fake_run(v, 60.0)
            },
            60.0,
            1e-300,
            (55.0, 75.0),
            2.0,
        );
        assert!(matches!(r, Err(SearchError::Run { .. })), "{r:?}");
        assert_eq!(made.load(Ordering::Relaxed), 0);
        let r = search_critical_speed(|v| fake_run(v, 60.0), 55.0, 10.0, (55.0, 75.0), 1e-300);
        assert!(matches!(r, Err(SearchError::Run { .. })), "{r:?}");
        let found = search_critical_speed(
            |v| fake_run(v, 60.0),
            55.0,
            10.0,
            (55.0, 75.0),
            MIN_RESOLUTION,
        )
        .unwrap();
        assert!(found.bracket.0 < 60.0 && 60.0 <= found.bracket.1);
        assert!(found.runs.len() < 30, "{} runs", found.runs.len());
    }

    /// Catches a growth ratio that does not see the trend, or a provisional flag on a
    /// settled run: sinusoids whose envelope grows, decays or holds over the run give a
    /// final growth above 1, below 1 and 1; only a stable growing run near the hunting
    /// amplitude is provisional.
    #[test]
    fn final_growth_and_provisional_verdicts() {
        let n = 4000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 2e-3).collect();
        let s: Vec<f64> = t.iter().map(|t| 50.0 * t).collect();
        let signal = |rate: f64, a0: f64| -> Vec<f64> {
            t.iter()
                .map(|t| a0 * (rate * t).exp() * (2.0 * std::f64::consts::PI * 5.0 * t).sin())
                .collect()
        };
        let c = DecayCriterion::hunting(HUNTING_AMPLITUDE);
        let growing = decay_measure(&t, &s, &signal(0.05, 2.5e-3), 0.0, &c);
        let decaying = decay_measure(&t, &s, &signal(-0.05, 5e-3), 0.0, &c);
        let settled = decay_measure(&t, &s, &signal(0.0, 3.5e-3), 0.0, &c);
        // over 0.8 s between the windows' peaks: e^{±0.04}
        let g = 0.04f64.exp();
        assert!(
            (growing.final_growth - g).abs() < 2e-3,
            "{}",
            growing.final_growth
        );
        assert!(
            (decaying.final_growth - 1.0 / g).abs() < 2e-3,
            "{}",
            decaying.final_growth
        );
        assert!(
            (settled.final_growth - 1.0).abs() < 1e-3,
            "{}",
            settled.final_growth
        );
        // 2.5 mm·e^{0.4} ≈ 3.7 mm at the end: stable, growing, above 75 % of 4 mm
        assert!(growing.stable && growing.provisional(HUNTING_AMPLITUDE));
        assert!(!settled.provisional(HUNTING_AMPLITUDE), "settled at 3.5 mm");
        assert!(!decaying.provisional(HUNTING_AMPLITUDE));
        let small = decay_measure(&t, &s, &signal(0.05, 1e-3), 0.0, &c);
        assert!(
            small.stable && !small.provisional(HUNTING_AMPLITUDE),
            "1.5 mm growing"
        );
    }

    /// Catches a provisional verdict taken as final, or a run extended for nothing: a
    /// growing oscillation judged stable at 8 s (3.7 mm) is run at 16 s, where it reaches
    /// the hunting amplitude; a settled one is not extended; one still growing after the
    /// doublings keeps its last (provisional) verdict at 32 s.
    #[test]
    fn provisional_runs_are_run_longer() {
        let c = DecayCriterion::hunting(HUNTING_AMPLITUDE);
        let record = |rate: f64, a0: f64, duration: f64| {
            let n = (duration / 2e-3) as usize;
            let t: Vec<f64> = (0..n).map(|k| k as f64 * 2e-3).collect();
            let s: Vec<f64> = t.iter().map(|t| 50.0 * t).collect();
            let y: Vec<f64> = t
                .iter()
                .map(|t| {
                    let env = (a0 * (rate * t).exp()).min(5.2e-3);
                    env * (2.0 * std::f64::consts::PI * 5.0 * t).sin()
                })
                .collect();
            Ok(decay_measure(&t, &s, &y, 0.0, &c))
        };
        // the measure and the durations run, from 8 s
        let decide = |rate: f64, a0: f64| {
            let mut made = Vec::new();
            let m = until_decided(
                |d| {
                    made.push(d);
                    record(rate, a0, d)
                },
                8.0,
                &c,
            )
            .unwrap();
            (m, made)
        };
        let (growing, made) = decide(0.05, 2.5e-3);
        assert_eq!(made, vec![8.0, 16.0]);
        assert!(!growing.stable && growing.duration_s == 16.0);
        let (settled, made) = decide(0.0, 3.5e-3);
        assert_eq!(made, vec![8.0]);
        assert!(settled.stable && settled.duration_s == 8.0);
        // growing slowly: 3.1 mm at 8 s … 3.7 mm at 32 s, still below 4 mm
        let (slow, made) = decide(0.0075, 3.1e-3 / (0.06f64).exp());
        assert_eq!(made, vec![8.0, 16.0, 32.0]);
        assert!(slow.stable && slow.provisional(HUNTING_AMPLITUDE) && slow.duration_s == 32.0);
    }

    /// Catches a tolerance check that hides a flipped verdict or reports one that held.
    #[test]
    fn tolerance_check_notes_only_flipped_verdicts() {
        let c = ToleranceCheck {
            factor: 10.0,
            stable_speed_m_s: 53.91,
            stable_holds: true,
            unstable_speed_m_s: 54.06,
            unstable_holds: true,
        };
        assert!(c.holds() && c.note().is_none());
        let flipped = ToleranceCheck {
            stable_holds: false,
            ..c
        };
        let n = flipped.note().unwrap();
        assert!(!flipped.holds());
        assert!(
            n.contains("53.91 m/s turns unstable") && !n.contains("54.06"),
            "{n}"
        );
        let both = ToleranceCheck {
            unstable_holds: false,
            ..flipped
        };
        assert!(both.note().unwrap().contains(" and 54.06 m/s turns stable"));
    }
}
