//! Safety against derailment on twisted track (`docs/twist-derailment.md`): the wagon at
//! low speed through a tight curve whose cant ramp twists the track under it, against the
//! same curve without the twist; the leading outer wheel's Y/Q (maximum and 2 m mean)
//! against Nadal's limit of its flange and EN 14363's (Y/Q)lim = 1.2, its unloading ΔQ/Q0,
//! and the margin.

use serde::Serialize;

use super::curving::{run_setup, sliding_mean_max, CurvingResult, CurvingSetup};
use crate::scenario::{embedded, Scenario};

/// EN 14363's limit of the leading outer wheel's Y/Q (2 m mean) on twisted track:
/// Nadal's limit of a 70° flange at μ = 0.36.
pub const EN14363_Y_Q_LIMIT: f64 = 1.2;

/// Radius of the test curve [m] (EN 14363's twisted-track test curve).
pub const TEST_RADIUS: f64 = 150.0;

/// Half wheelbase of the Y25 bogie for Ψ0 = a/R [m].
pub const HALF_WHEELBASE: f64 = 0.9;

/// Window of the sliding mean of Y/Q and ΔQ/Q0 [m] (EN 14363).
pub const MEAN_WINDOW: f64 = 2.0;

/// The track of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackCase {
    /// The curve with the cant ramp (`tracks/twist_r150.toml`).
    Twisted,
    /// The same curve without cant or twist (`tracks/curve_r150.toml`).
    CurveAlone,
}

impl TrackCase {
    /// Track name of the case's scenarios.
    pub fn track(self) -> &'static str {
        match self {
            TrackCase::Twisted => "twist_r150",
            TrackCase::CurveAlone => "curve_r150",
        }
    }
}

/// One case: load, frame and track, naming its embedded scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// `tare` or `laden`.
    pub load: String,
    /// True for the flexible frame.
    pub flexible: bool,
    /// Twisted track or the curve alone.
    pub track: TrackCase,
}

impl Case {
    /// The embedded scenario of the case (`scenarios/y25_<load>[_flex]_<track>.toml`).
    pub fn scenario_name(&self) -> String {
        format!(
            "y25_{}{}_{}",
            self.load,
            if self.flexible { "_flex" } else { "" },
            self.track.track()
        )
    }
}

/// The figures of one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelFigures {
    /// Label "ij".
    pub wheel: String,
    /// Largest Y/Q toward the field side [-].
    pub y_over_q_max: f64,
    /// Largest 2 m sliding mean of Y/Q [-].
    pub y_over_q_2m: f64,
    /// Where Y/Q peaks: the wheel's distance along the track [m].
    pub y_over_q_max_s_m: f64,
    /// Largest unloading (Q0 − Q)/Q0 over the run, 2 m mean [-].
    pub dq_over_q_2m: f64,
    /// Largest unloading, instantaneous [-].
    pub dq_over_q_max: f64,
    /// Static wheel load Q0 [N].
    pub q0_n: f64,
}

/// One case's result.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// The scenario run.
    pub scenario: String,
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Friction coefficient of the run [-].
    pub friction: Option<f64>,
    /// Flange angle of the contact's wheel on its rail [rad].
    pub flange_angle_rad: Option<f64>,
    /// Nadal's limit at that angle and friction [-].
    pub nadal_limit: Option<f64>,
    /// The leading outer wheel (wheel 11 in the left curve).
    pub leading_outer: WheelFigures,
    /// Every wheel.
    pub wheels: Vec<WheelFigures>,
    /// The curving result behind it (histories not serialised).
    #[serde(skip)]
    pub curving: CurvingResult,
}

impl CaseResult {
    /// The binding limit: Nadal's at the run's flange and friction, else EN 14363's 1.2.
    pub fn limit(&self) -> f64 {
        self.nadal_limit.unwrap_or(EN14363_Y_Q_LIMIT)
    }

    /// Flange-climb margin of the leading outer wheel: 1 − (Y/Q)₂ₘ / limit (the share of
    /// the limit left) [-].
    pub fn margin(&self) -> f64 {
        1.0 - self.leading_outer.y_over_q_2m / self.limit()
    }
}

/// The cases of `loads` × `frames` (false rigid, true flexible) × both tracks, in that
/// order.
pub fn cases(loads: &[&str], frames: &[bool]) -> Vec<Case> {
    let mut v = Vec::new();
    for load in loads {
        for &flexible in frames {
            for track in [TrackCase::Twisted, TrackCase::CurveAlone] {
                v.push(Case {
                    load: load.to_string(),
                    flexible,
                    track,
                });
            }
        }
    }
    v
}

/// The run of scenario `s` set up as a curving run of the test curve.
pub fn setup(s: Scenario) -> CurvingSetup {
    let g = s.vehicle.system.gravity.norm();
    let v = s.initial_speed();
    CurvingSetup {
        cant_base: s.geometry.cant_base,
        scenario: s,
        radius: TEST_RADIUS,
        cant_angle: 0.0,
        gravity: g,
        anc: v * v / TEST_RADIUS,
        half_wheelbase: HALF_WHEELBASE,
    }
}

/// Run one case from its embedded scenario; `progress` gets the simulated time.
pub fn run_case(case: &Case, progress: &mut dyn FnMut(f64)) -> crate::Result<CaseResult> {
    let name = case.scenario_name();
    let s = embedded(&name)?;
    run_scenario(case.clone(), &name, s, progress)
}

/// Run `case` on scenario `s` (named `name`).
pub fn run_scenario(
    case: Case,
    name: &str,
    s: Scenario,
    progress: &mut dyn FnMut(f64),
) -> crate::Result<CaseResult> {
    // each wheelset's distance ahead of the vehicle's reference point (design x)
    let offsets: Vec<(u32, f64)> = s
        .vehicle
        .spec
        .wheelset
        .iter()
        .filter_map(|w| {
            let b = s.vehicle.spec.body.iter().find(|b| b.name == w.body)?;
            Some((w.index, b.position[0]))
        })
        .collect();
    let c = run_setup(&setup(s), progress)?;
    let hw = c.run.history("wheels").ok_or_else(|| {
        crate::Error::analysis(format!("twist derailment {name}"), "no wheel history")
    })?;
    let s_col = hw.column(1);
    let col = |name: &str| hw.index(name).map(|k| hw.column(k)).unwrap_or_default();
    // static loads: the t = 0 loads scaled to the static sum (as the curving figures)
    let q_first = |label: &str| col(&format!("q{label}_n")).first().copied().unwrap_or(0.0);
    let labels: Vec<String> = c.wheels.iter().map(|w| w.name.clone()).collect();
    let total: f64 = labels.iter().map(|l| q_first(l)).sum();
    let scale = if total > 0.0 {
        c.run.static_sum_q_n / total
    } else {
        1.0
    };
    let wheels: Vec<WheelFigures> = c
        .wheels
        .iter()
        .map(|w| {
            let q = col(&format!("q{}_n", w.name));
            let q0 = q_first(&w.name) * scale;
            let y = col(&format!("y{}_n", w.name));
            let sign = if w.name.ends_with('1') { -1.0 } else { 1.0 };
            let ratio: Vec<f64> = y
                .iter()
                .zip(&q)
                .map(|(y, q)| if *q > 0.0 { sign * y / q } else { 0.0 })
                .collect();
            let unload: Vec<f64> = q.iter().map(|q| (q0 - q) / q0).collect();
            let k_max = ratio
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |(k, _)| k);
            let index: u32 = w.name[..w.name.len() - 1].parse().unwrap_or(0);
            let offset = offsets
                .iter()
                .find(|(i, _)| *i == index)
                .map_or(0.0, |(_, x)| *x);
            WheelFigures {
                wheel: w.name.clone(),
                y_over_q_max: w.max_y_over_q,
                y_over_q_2m: w.max_y_over_q_2m,
                y_over_q_max_s_m: s_col.get(k_max).copied().unwrap_or(f64::NAN) + offset,
                dq_over_q_2m: sliding_mean_max(&s_col, &unload, MEAN_WINDOW),
                dq_over_q_max: unload.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                q0_n: q0,
            }
        })
        .collect();
    let leading_outer = wheels
        .iter()
        .find(|w| w.wheel == "11")
        .cloned()
        .ok_or_else(|| {
            crate::Error::analysis(
                format!("twist derailment {name}"),
                "the vehicle has no wheel 11 (leading wheelset, right wheel)",
            )
        })?;
    Ok(CaseResult {
        case,
        scenario: name.to_string(),
        speed_m_s: c.speed_m_s,
        friction: c.friction,
        flange_angle_rad: c.flange_angle_rad,
        nadal_limit: c.nadal_limit,
        leading_outer,
        wheels,
        curving: c,
    })
}
