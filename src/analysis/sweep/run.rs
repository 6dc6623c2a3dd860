//! The analysis of each sweep point (`[analysis]` of a sweep file) and its result as JSON.

use serde::{Deserialize, Serialize};

use crate::error::{fmt_num, InputError, InputErrors};
use crate::scenario::Scenario;

/// `[analysis]`: what is computed at each point (`kind` selects it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Analysis {
    /// The scenario's run: per wheelset and wheel maxima, outcome (`raildyn run --json`).
    Run(RunAnalysis),
    /// Critical speed by transient runs after the scenario's impulse (`raildyn stability`).
    CriticalSpeed(CriticalSpeedAnalysis),
    /// Eigenvalues of the vehicle linearised at the scenario's speed, and optionally the
    /// linear critical speed over a range (`raildyn eigen`).
    Eigen(EigenAnalysis),
    /// A curving run on the scenario's track (a curve) at the speed that gives `anc_m_s2`,
    /// from the start of the track to mid-curve (`raildyn curving`).
    Curving(CurvingAnalysis),
    /// The rig's slant (twist) tests of the scenario's vehicle: static wheel loads Q0,
    /// Q_anc, bogie twist and slant between the pivots, quasi-static and dynamic, ΔQ/Q0
    /// per wheel (`raildyn slant --json`).
    Slant(SlantAnalysis),
}

/// Slanted side of a slant analysis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlantSide {
    /// Right side (wheels i1), as the seed.
    #[default]
    Right,
    /// Left side (wheels i2).
    Left,
}

/// `kind = "slant"`: the settings of `raildyn slant`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlantAnalysis {
    /// Actuator speed of the dynamic runs [m/s].
    #[serde(default = "default_rig_speed")]
    pub rig_speed_m_s: f64,
    /// Bogie twist Dz+ between the first and second wheel of the slanted side [m].
    #[serde(default = "default_bogie_twist")]
    pub bogie_twist_m: f64,
    /// Share of the bogie twist taken by raising the first wheel [-].
    #[serde(default = "default_raise_share")]
    pub bogie_raise_share: f64,
    /// Steady lateral acceleration of the Q_anc case [m/s²].
    #[serde(default = "default_slant_anc")]
    pub lateral_acceleration_m_s2: f64,
    /// Slanted side.
    #[serde(default)]
    pub side: SlantSide,
    /// Load case the figures are labelled with (the seed table `raildyn slant --load`
    /// names; the vehicle is the scenario's).
    #[serde(default = "default_slant_load")]
    pub load: crate::analysis::LoadCase,
    /// The reduced test (`raildyn slant --reduced`): the dynamic runs at the rig speed
    /// only (no Fig. 4.2 speeds), no doubled reading, no EN 14363 twist, 6 quasi-static
    /// steps.
    #[serde(default)]
    pub reduced: bool,
}

impl Default for SlantAnalysis {
    fn default() -> Self {
        Self {
            rig_speed_m_s: default_rig_speed(),
            bogie_twist_m: default_bogie_twist(),
            bogie_raise_share: default_raise_share(),
            lateral_acceleration_m_s2: default_slant_anc(),
            side: SlantSide::Right,
            load: default_slant_load(),
            reduced: false,
        }
    }
}

fn default_rig_speed() -> f64 {
    crate::analysis::slant::SlantSettings::default().rig_speed
}
fn default_bogie_twist() -> f64 {
    crate::analysis::slant::SlantSettings::default().bogie_twist
}
fn default_raise_share() -> f64 {
    crate::analysis::slant::SlantSettings::default().bogie_raise_share
}
fn default_slant_anc() -> f64 {
    crate::analysis::slant::SlantSettings::default().lateral_acceleration
}
fn default_slant_load() -> crate::analysis::LoadCase {
    crate::analysis::LoadCase::Tare
}

impl SlantAnalysis {
    /// The slant settings of the analysis (those of `raildyn slant` with the same flags).
    pub fn settings(&self) -> crate::analysis::slant::SlantSettings {
        let mut s = crate::analysis::slant::SlantSettings {
            rig_speed: self.rig_speed_m_s,
            lateral_acceleration: self.lateral_acceleration_m_s2,
            bogie_twist: self.bogie_twist_m,
            bogie_raise_share: self.bogie_raise_share,
            side: match self.side {
                SlantSide::Right => crate::track::Side::Right,
                SlantSide::Left => crate::track::Side::Left,
            },
            ..Default::default()
        };
        if self.reduced {
            s.fig42_speeds = Vec::new();
            s.doubled_reading = false;
            s.en14363 = false;
            s.quasi_static_steps = 6;
        }
        s
    }

    /// The figures of a slant test as JSON (`raildyn slant --json` without the seed's
    /// comparison): loads [N], ΔQ/Q0 per wheel (unloading positive), the runs' settling.
    pub fn json(
        &self,
        m: &crate::model::Model,
        r: &crate::analysis::slant::SlantResult,
    ) -> serde_json::Value {
        let mut v = r.json(self.load);
        v["frame"] = match crate::model::flexible_frame::twist_stiffness_of(m) {
            Some(k) => serde_json::json!({"kind": "flexible", "twist_stiffness_n_m_rad": k}),
            None => serde_json::json!({"kind": "rigid"}),
        };
        v
    }
}

/// `kind = "curving"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvingAnalysis {
    /// Non-compensated lateral acceleration of the run [m/s²].
    #[serde(default = "default_anc")]
    pub anc_m_s2: f64,
    /// Half wheelbase a of the bogies for Ψ0 = a/R [m].
    #[serde(default = "default_half_wheelbase")]
    pub half_wheelbase_m: f64,
}

fn default_anc() -> f64 {
    0.6
}
fn default_half_wheelbase() -> f64 {
    0.9
}

/// `kind = "run"`: no settings (the scenario's own duration, speed, contact).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunAnalysis {}

/// The stability criterion of a critical-speed search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Unstable when the final amplitude reaches `hunting_amplitude_mm`.
    #[default]
    Hunting,
    /// Unstable unless the oscillation decays (or has died out).
    Decay,
}

/// `kind = "critical_speed"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalSpeedAnalysis {
    /// Speed range of the search [m/s].
    #[serde(default = "default_range")]
    pub range_m_s: [f64; 2],
    /// First speed [m/s] (default 40, or the middle of the range when 40 is outside it).
    #[serde(default)]
    pub start_m_s: Option<f64>,
    /// Bracketing step [m/s] (default 10 or half the range, whichever is smaller).
    #[serde(default)]
    pub step_m_s: Option<f64>,
    /// Bisection resolution [m/s].
    #[serde(default = "default_resolution")]
    pub resolution_m_s: f64,
    /// Simulated time of each run [s] (default the scenario's duration).
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Wheelset whose lateral displacement is measured (1-based).
    #[serde(default = "default_wheelset")]
    pub wheelset: u32,
    /// Stability criterion.
    #[serde(default)]
    pub criterion: Criterion,
    /// Amplitude of the hunting criterion [mm].
    #[serde(default = "default_hunting_mm")]
    pub hunting_amplitude_mm: f64,
}

fn default_range() -> [f64; 2] {
    [5.0, 100.0]
}
fn default_resolution() -> f64 {
    0.25
}
fn default_wheelset() -> u32 {
    1
}
fn default_hunting_mm() -> f64 {
    crate::analysis::stability::HUNTING_AMPLITUDE * 1e3
}

/// How friction enters the linearisation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Friction {
    /// Viscous dampers of slope χ.
    #[default]
    Viscous,
    /// Removed (μ = 0).
    Removed,
}

/// `kind = "eigen"`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EigenAnalysis {
    /// Friction treatment.
    #[serde(default)]
    pub friction: Friction,
    /// Also search the linear critical speed over this range [m/s].
    #[serde(default)]
    pub critical_range_m_s: Option<[f64; 2]>,
}

impl Analysis {
    /// The analysis's name as in the sweep file.
    pub fn kind(&self) -> &'static str {
        match self {
            Analysis::Run(_) => "run",
            Analysis::CriticalSpeed(_) => "critical_speed",
            Analysis::Eigen(_) => "eigen",
            Analysis::Curving(_) => "curving",
            Analysis::Slant(_) => "slant",
        }
    }

    /// Check the settings' ranges (errors name `file` and `analysis.KEY`).
    pub fn check(&self, file: &str) -> Result<(), InputErrors> {
        let mut errors = Vec::new();
        let mut e = |k: &str, r: String| {
            errors.push(InputError::new(file, format!("analysis.{k}"), r));
        };
        let max = crate::scenario::MAX_SPEED;
        let range_ok = |[lo, hi]: [f64; 2]| {
            lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi && hi <= max
        };
        match self {
            Analysis::Run(_) => {}
            Analysis::CriticalSpeed(c) => {
                if !range_ok(c.range_m_s) {
                    e(
                        "range_m_s",
                        format!(
                            "needs 0 < low < high ≤ {max} m/s, got [{}, {}]",
                            fmt_num(c.range_m_s[0]),
                            fmt_num(c.range_m_s[1])
                        ),
                    );
                }
                if !(c.resolution_m_s.is_finite() && (0.01..=10.0).contains(&c.resolution_m_s)) {
                    e(
                        "resolution_m_s",
                        format!(
                            "must be in [0.01, 10] m/s, got {}",
                            fmt_num(c.resolution_m_s)
                        ),
                    );
                }
                if let Some(d) = c.duration_s {
                    if !(d.is_finite()
                        && (crate::scenario::MIN_DURATION..=crate::scenario::MAX_DURATION)
                            .contains(&d))
                    {
                        e(
                            "duration_s",
                            format!(
                                "must be in [{}, {}] s, got {}",
                                crate::scenario::MIN_DURATION,
                                crate::scenario::MAX_DURATION,
                                fmt_num(d)
                            ),
                        );
                    }
                }
                if let Some(v) = c.start_m_s {
                    if !(v.is_finite() && c.range_m_s[0] <= v && v <= c.range_m_s[1]) {
                        e(
                            "start_m_s",
                            format!("must lie in range_m_s, got {}", fmt_num(v)),
                        );
                    }
                }
                if let Some(s) = c.step_m_s {
                    if !(s.is_finite() && s >= c.resolution_m_s && s <= max) {
                        e(
                            "step_m_s",
                            format!(
                                "must be from resolution_m_s to {max} m/s, got {}",
                                fmt_num(s)
                            ),
                        );
                    }
                }
                if !(c.hunting_amplitude_mm.is_finite()
                    && c.hunting_amplitude_mm > 0.0
                    && c.hunting_amplitude_mm <= 100.0)
                {
                    e(
                        "hunting_amplitude_mm",
                        format!(
                            "must be in (0, 100] mm, got {}",
                            fmt_num(c.hunting_amplitude_mm)
                        ),
                    );
                }
                if c.wheelset == 0 {
                    e("wheelset", "wheelsets are numbered from 1".into());
                }
            }
            Analysis::Curving(c) => {
                if !(c.anc_m_s2.is_finite() && c.anc_m_s2.abs() <= 3.0) {
                    e(
                        "anc_m_s2",
                        format!("must be within ±3 m/s², got {}", fmt_num(c.anc_m_s2)),
                    );
                }
                if !(c.half_wheelbase_m.is_finite()
                    && c.half_wheelbase_m > 0.0
                    && c.half_wheelbase_m < 10.0)
                {
                    e(
                        "half_wheelbase_m",
                        format!("must be in (0, 10) m, got {}", fmt_num(c.half_wheelbase_m)),
                    );
                }
            }
            Analysis::Slant(a) => {
                let (lo, hi) = crate::analysis::slant::RIG_SPEED_RANGE;
                if !(a.rig_speed_m_s.is_finite() && (lo..=hi).contains(&a.rig_speed_m_s)) {
                    e(
                        "rig_speed_m_s",
                        format!(
                            "must be an actuator speed in [{lo}, {hi}] m/s, got {}",
                            fmt_num(a.rig_speed_m_s)
                        ),
                    );
                }
                if !(a.bogie_twist_m.is_finite() && (0.0..=0.1).contains(&a.bogie_twist_m)) {
                    e(
                        "bogie_twist_m",
                        format!("must be in [0, 0.1] m, got {}", fmt_num(a.bogie_twist_m)),
                    );
                }
                if !(a.bogie_raise_share.is_finite() && (0.0..=1.0).contains(&a.bogie_raise_share))
                {
                    e(
                        "bogie_raise_share",
                        format!("must be in [0, 1], got {}", fmt_num(a.bogie_raise_share)),
                    );
                }
                if !(a.lateral_acceleration_m_s2.is_finite()
                    && a.lateral_acceleration_m_s2.abs() < 10.0)
                {
                    e(
                        "lateral_acceleration_m_s2",
                        format!(
                            "must be below 10 m/s² in magnitude, got {}",
                            fmt_num(a.lateral_acceleration_m_s2)
                        ),
                    );
                }
            }
            Analysis::Eigen(g) => {
                if let Some(r) = g.critical_range_m_s {
                    if !range_ok(r) {
                        e(
                            "critical_range_m_s",
                            format!(
                                "needs 0 < low < high ≤ {max} m/s, got [{}, {}]",
                                fmt_num(r[0]),
                                fmt_num(r[1])
                            ),
                        );
                    }
                }
            }
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(InputErrors(errors))
        }
    }
}

/// The outcome of one point: `ok` with its figures, or `failed` with why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// `ok` or `failed`.
    pub status: String,
    /// The analysis's figures (`failed`: `{"error": …}`).
    pub result: serde_json::Value,
}

impl Outcome {
    fn ok(result: serde_json::Value) -> Self {
        Self {
            status: "ok".into(),
            result,
        }
    }

    fn failed(reason: String) -> Self {
        Self {
            status: "failed".into(),
            result: serde_json::json!({ "error": reason }),
        }
    }
}

/// Run `analysis` on a point's scenario.
pub fn run_point(s: &Scenario, analysis: &Analysis) -> Outcome {
    let json = |v: Result<serde_json::Value, serde_json::Error>| match v {
        Ok(mut v) => {
            crate::output::explain_nulls(&mut v, "not a finite number");
            Outcome::ok(v)
        }
        Err(e) => Outcome::failed(format!("cannot write the result: {e}")),
    };
    match analysis {
        Analysis::Run(_) => match crate::analysis::running::run(s, &mut |_| {}) {
            Ok(r) => {
                let mut v = serde_json::to_value(&r);
                if let Ok(serde_json::Value::Object(o)) = &mut v {
                    // wall times differ from run to run: kept beside the figures, not in them
                    o.remove("wall_s");
                    o.remove("real_time_factor");
                }
                json(v)
            }
            Err(e) => Outcome::failed(e.to_string()),
        },
        Analysis::CriticalSpeed(c) => {
            use crate::analysis::stability::{DecayCriterion, SearchSettings};
            let [lo, hi] = c.range_m_s;
            let start = c.start_m_s.unwrap_or(if (lo..=hi).contains(&40.0) {
                40.0
            } else {
                0.5 * (lo + hi)
            });
            let step = c
                .step_m_s
                .unwrap_or(10f64.min(0.5 * (hi - lo)))
                .max(c.resolution_m_s);
            let st = SearchSettings {
                wheelset: c.wheelset,
                duration: c.duration_s.unwrap_or(s.duration),
                range: (lo, hi),
                start,
                step,
                tolerance: c.resolution_m_s,
                criterion: match c.criterion {
                    Criterion::Hunting => DecayCriterion::hunting(c.hunting_amplitude_mm * 1e-3),
                    Criterion::Decay => DecayCriterion::default(),
                },
                tolerance_check: None,
                scan: None,
                ensemble: 1,
                tighten: 1.0,
            };
            match crate::analysis::stability::scenario_critical_speed(s, &st, false, &|_, _| {}) {
                Ok(found) => json(serde_json::to_value(&found)),
                Err(e) => Outcome::failed(e.to_string()),
            }
        }
        Analysis::Curving(c) => match crate::analysis::curving::curving_run(
            s,
            s.geometry.clone(),
            &s.track_name,
            c.anc_m_s2,
            c.half_wheelbase_m,
        ) {
            Ok(r) => json(serde_json::to_value(&r)),
            Err(e) => Outcome::failed(e.to_string()),
        },
        Analysis::Slant(a) => {
            match crate::analysis::slant::run(&s.vehicle, &a.settings(), &mut |_, _| {}) {
                Ok(r) => json(Ok(a.json(&s.vehicle, &r))),
                Err(e) => Outcome::failed(e.to_string()),
            }
        }
        Analysis::Eigen(g) => {
            use crate::analysis::eigen::{
                linear_critical_speed, scenario_modes, FrictionTreatment,
            };
            let f = match g.friction {
                Friction::Viscous => FrictionTreatment::Viscous,
                Friction::Removed => FrictionTreatment::Removed,
            };
            let modes = match scenario_modes(s, f) {
                Ok(m) => m,
                Err(e) => return Outcome::failed(e.to_string()),
            };
            let mut v = match serde_json::to_value(&modes) {
                Ok(v) => v,
                Err(e) => return Outcome::failed(e.to_string()),
            };
            if let Some([lo, hi]) = g.critical_range_m_s {
                match linear_critical_speed(s, f, lo, hi) {
                    Ok(c) => v["critical"] = serde_json::to_value(&c).unwrap_or_default(),
                    Err(e) => return Outcome::failed(e.to_string()),
                }
            }
            json(Ok(v))
        }
    }
}
