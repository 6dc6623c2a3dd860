//! Slant (twist) tests on the rig (seed §4.1, Tables 4.1/4.2, Fig. 4.2).
//!
//! Cases, each relative to the level state Q0:
//! * lateral acceleration: a steady a_y on every body (Q_anc), static;
//! * bogie slant: on one side of one bogie, the first wheel raised and the second lowered
//!   by Dz+ (Q1);
//! * slant between the pivots: one side of one bogie lowered by Dz* (Q2).
//!
//! The slants are run quasi-statically (equilibrium at each rig position; with the
//! regularised law friction vanishes at rest, so this is the frictionless reference) and
//! dynamically (actuators ramping at the rig speed from the static state, then held), so
//! that the Lenoir and sidebearer friction shows in the dynamic loads.

use serde::Serialize;

use super::post::{extremum_swings, time_mean};
use super::statics::{field, RigSystem};
use crate::elements::{Element, ElementInput};
use crate::error::InputErrors;
use crate::model::Model;
use crate::motion::TimeFunction;
use crate::solver::{integrate, OdeSettings, Outcome, SolveError};
use crate::system::{Workspace, STANDARD_GRAVITY};
use crate::track::{RigSettings, Side, Wheel};

/// Which slant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SlantKind {
    /// Bogie twist (Q1): on one side of one bogie a height difference Dz+ between the
    /// first and the second wheel, split as [`SlantSettings::bogie_raise_share`] says.
    Bogie,
    /// The same twist read as the study's code applied it: the first wheel up and the
    /// second down by Dz+ each (a difference of 2·Dz+).
    BogieDoubled,
    /// Slant between the pivots (Q2): one side of one bogie lowered by Dz*.
    Pivots,
    /// EN 14363 twist test: car-body twist between the bogie centres and bogie twist
    /// superposed so that both unload the same wheel (see [`En14363Twist`]).
    En14363,
}

impl SlantKind {
    /// A short name for tables and files.
    pub fn name(self) -> &'static str {
        match self {
            SlantKind::Bogie => "bogie",
            SlantKind::BogieDoubled => "bogie_doubled",
            SlantKind::Pivots => "pivots",
            SlantKind::En14363 => "en14363",
        }
    }
}

/// Limit twist of EN 14363 for a base `base` [m] (2a+ or 2a*), as a gradient [-]:
/// 7 ‰ below 4 m, (20/2a + 2) ‰ between 4 and 30 m, (20/30 + 2) ‰ beyond (EN 14363:2005
/// §4.1.3.2 and 2016 §6.1, as read in docs/wagon.md §6).
pub fn en14363_limit_twist(base: f64) -> f64 {
    let b = base.clamp(4.0, 30.0);
    1e-3 * (20.0 / b + 2.0)
}

/// The twist of the EN 14363 test for this vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct En14363Twist {
    /// Bogie wheelbase 2a+ [m] (from the wheelset positions).
    pub wheelbase: f64,
    /// Distance between the bogie centres 2a* [m].
    pub pivot_distance: f64,
    /// Bogie twist gradient g+lim [-].
    pub bogie_gradient: f64,
    /// Car-body twist gradient g*lim [-].
    pub body_gradient: f64,
    /// Bogie twist: height difference over 2a+ [m].
    pub bogie_twist: f64,
    /// Car-body twist: height difference over 2a* [m].
    pub body_twist: f64,
}

/// Settings of the slant tests.
#[derive(Debug, Clone, Serialize)]
pub struct SlantSettings {
    /// Actuator speed of the dynamic runs [m/s] (seed: 0.1).
    pub rig_speed: f64,
    /// Further actuator speeds for the Fig. 4.2 curves [m/s].
    pub fig42_speeds: Vec<f64>,
    /// Steady lateral acceleration for Q_anc [m/s²] (seed Tables 4.1/4.2: 1.0). Its
    /// inertial force pushes away from the slanted side (toward +y when the right side
    /// is slanted), so that it unloads the wheels the slants unload.
    pub lateral_acceleration: f64,
    /// Bogie twist Dz+: height difference between the first and the second wheel of the
    /// slanted side over the wheelbase [m] (ORE B 55 / EN 14363: g+·2a+ = 8 ‰ × 1.8 m =
    /// 14.4 mm).
    pub bogie_twist: f64,
    /// Share of Dz+ taken by raising the first wheel [-]; the second is lowered by the
    /// rest (0.5: first up Dz+/2, second down Dz+/2; 0: only the second lowered).
    pub bogie_raise_share: f64,
    /// Also run the study's reading of the bogie twist (each wheel moved by Dz+,
    /// difference 2·Dz+) for comparison.
    pub doubled_reading: bool,
    /// Slant between the pivots Dz* [m] (seed: g*·2a* = 36.8 mm).
    pub pivot_slant: f64,
    /// Also run the EN 14363 twist test (bogie and car-body twist superposed).
    pub en14363: bool,
    /// The two wheelsets of the slanted bogie, first (raised) then second (lowered).
    pub bogie_wheelsets: [u32; 2],
    /// Slanted side.
    pub side: Side,
    /// Hold after the ramp of the runs behind the tables [s]; extended by as much again
    /// until the loads settle, up to `max_hold`.
    pub hold: f64,
    /// Longest hold of a table run [s].
    pub max_hold: f64,
    /// Hold of the Fig. 4.2 runs at the other speeds [s] (their curves are the ramp).
    pub fig42_hold: f64,
    /// Averaging window of the settled load [s], rounded down to a whole number of
    /// periods of the residual oscillation (at least one period).
    pub settle_window: f64,
    /// A run counts as settled when ΣQ equals the weight to this fraction and no wheel's
    /// mean load moves by more than this fraction of Q0 from one window to the next [-].
    pub settle_tolerance: f64,
    /// Rig positions of the quasi-static curves.
    pub quasi_static_steps: usize,
    /// Rig supports.
    pub rig: RigSettings,
    /// Integrator.
    pub ode: OdeSettings,
    /// Output sample interval of the dynamic runs [s] (widened so that no run stores
    /// more than [`MAX_SAMPLES`] samples).
    pub dt_out: f64,
}

/// Plausible actuator speeds of a twist rig [m/s]: the bounds of `rig_speed` and of
/// the Fig. 4.2 speeds (the study uses 0.01–2 m/s; below 1 mm/s a run takes hours of
/// simulated time, above 10 m/s the wheels leave the pads).
pub const RIG_SPEED_RANGE: (f64, f64) = (1e-3, 10.0);

/// Upper bound of the samples stored per dynamic run (bounds the memory of any run).
pub const MAX_SAMPLES: usize = 20_000;

impl Default for SlantSettings {
    fn default() -> Self {
        Self {
            rig_speed: 0.1,
            fig42_speeds: vec![0.01, 0.1, 0.5, 2.0],
            lateral_acceleration: 1.0,
            bogie_twist: 0.0144,
            bogie_raise_share: 0.5,
            doubled_reading: true,
            pivot_slant: 0.0368,
            en14363: true,
            bogie_wheelsets: [3, 4],
            side: Side::Right,
            hold: 2.0,
            max_hold: 16.0,
            fig42_hold: 0.5,
            settle_window: 1.0,
            settle_tolerance: 0.01,
            quasi_static_steps: 12,
            rig: RigSettings::default(),
            // rtol 1e-9: the dynamic runs' settled friction depends on the integration
            // path; at 1e-8 a rounding-level change moved the tare pivots slant by 1.1 %
            // of Q0 on one side only; at 1e-9 (absolute tolerances 10× tighter) the sides
            // mirror to rounding and the figures are within 0.11 points of Q0 of 1e-10, for
            // about 0.1 s more per slant command (docs/wagon.md §4)
            ode: OdeSettings {
                rtol: 1e-9,
                atol_position: 1e-10,
                atol_velocity: 1e-7,
                ..OdeSettings::default()
            },
            dt_out: 1e-3,
        }
    }
}

impl SlantSettings {
    /// Check the settings a user can set: finite, physically plausible values.
    pub fn validate(&self) -> Result<(), SlantError> {
        let (lo, hi) = RIG_SPEED_RANGE;
        for (name, v) in std::iter::once(("rig_speed", self.rig_speed))
            .chain(self.fig42_speeds.iter().map(|v| ("fig42_speeds", *v)))
        {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(SlantError::Settings(format!(
                    "{name}: the rig speed must lie between {lo} and {hi} m/s, got {v}"
                )));
            }
        }
        let checks = [
            (
                "lateral_acceleration",
                self.lateral_acceleration,
                -10.0,
                10.0,
            ),
            ("bogie_twist", self.bogie_twist, 0.0, 0.1),
            ("bogie_raise_share", self.bogie_raise_share, 0.0, 1.0),
            ("pivot_slant", self.pivot_slant, 0.0, 0.2),
            ("hold", self.hold, 0.0, 60.0),
            ("max_hold", self.max_hold, 0.0, 120.0),
            ("fig42_hold", self.fig42_hold, 0.0, 60.0),
            ("settle_window", self.settle_window, 0.0, 60.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(SlantError::Settings(format!(
                    "{name}: must lie between {lo} and {hi}, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// Bogie twist of `kind` as (height difference, share raised) [m, -].
    fn bogie_part(&self, kind: SlantKind, en: Option<&En14363Twist>) -> (f64, f64) {
        match kind {
            SlantKind::Bogie => (self.bogie_twist, self.bogie_raise_share),
            SlantKind::BogieDoubled => (2.0 * self.bogie_twist, 0.5),
            SlantKind::Pivots => (0.0, 0.5),
            SlantKind::En14363 => (en.map_or(0.0, |e| e.bogie_twist), 0.5),
        }
    }

    /// Final actuator displacement of `wheel` in slant `kind` [m] (`en`: the EN 14363
    /// twist, needed for that kind only).
    pub fn target_with(&self, kind: SlantKind, wheel: &Wheel, en: Option<&En14363Twist>) -> f64 {
        if wheel.side != self.side {
            return 0.0;
        }
        let [first, second] = self.bogie_wheelsets;
        if wheel.wheelset != first && wheel.wheelset != second {
            return 0.0;
        }
        let (diff, share) = self.bogie_part(kind, en);
        let bogie = if wheel.wheelset == first {
            share * diff
        } else {
            -(1.0 - share) * diff
        };
        let pivots = match kind {
            SlantKind::Pivots => -self.pivot_slant,
            SlantKind::En14363 => -en.map_or(0.0, |e| e.body_twist),
            _ => 0.0,
        };
        bogie + pivots
    }

    /// Final actuator displacement of `wheel` in slant `kind` [m] (EN 14363: zero; use
    /// [`SlantSettings::target_with`]).
    pub fn target(&self, kind: SlantKind, wheel: &Wheel) -> f64 {
        self.target_with(kind, wheel, None)
    }
}

/// A load curve of one wheel against the rig displacement under it.
#[derive(Debug, Clone, Serialize)]
pub struct LoadCurve {
    /// `quasi-static` or the rig speed.
    pub label: String,
    /// Actuator speed [m/s]; `None` for the quasi-static curve.
    pub speed: Option<f64>,
    /// Displacement of the wheel's actuator [m].
    pub rig_displacement: Vec<f64>,
    /// Wheel load [N].
    pub load: Vec<f64>,
}

/// Quasi-static loads of all wheels along a slant.
#[derive(Debug, Clone, Serialize)]
pub struct QuasiStaticSweep {
    /// Which slant.
    pub kind: SlantKind,
    /// Fraction of the final rig displacement at each step [-].
    pub fraction: Vec<f64>,
    /// Final displacement of every actuator, layout order [m].
    pub targets: Vec<f64>,
    /// Wheel loads at each step, layout order [N].
    pub q: Vec<Vec<f64>>,
}

impl QuasiStaticSweep {
    /// Loads at the end of the sweep [N].
    pub fn last(&self) -> Vec<f64> {
        self.q.last().cloned().unwrap_or_default()
    }
}

/// A number when finite, else the string "not measured" (JSON has no infinity).
fn finite_or_not_measured<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_str("not measured")
    }
}

/// Whether a dynamic run has settled by the end of its hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Settling {
    /// (ΣQ − weight)/weight of the settled loads [-].
    pub load_sum_error: f64,
    /// Largest change of a wheel's mean load from the averaging window before the last
    /// one to the last, over Q0 [-] (infinite when the hold is shorter than two windows;
    /// written in JSON as the string "not measured" then, never as a non-number).
    #[serde(serialize_with = "finite_or_not_measured")]
    pub drift: f64,
    /// Largest peak-to-peak swing of a wheel load within the last window, over Q0 [-]
    /// (the residual oscillation the mean removes; reported, not judged).
    pub swing: f64,
    /// Averaging window: a whole number of periods of the residual oscillation [s].
    pub window: f64,
    /// ΣQ and drift within the tolerance of the settings.
    pub settled: bool,
}

/// Friction forces at the end of a dynamic run (the mechanism behind dynamic ≠
/// quasi-static).
#[derive(Debug, Clone, Serialize)]
pub struct FrictionState {
    /// Element name.
    pub element: String,
    /// Friction force on the element's `i` body, world axes [N] (for a Lenoir box the
    /// y and z components of the face friction, x = 0).
    pub force: [f64; 3],
}

/// One dynamic slant run.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicRun {
    /// Which slant.
    pub kind: SlantKind,
    /// Actuator speed [m/s].
    pub speed: f64,
    /// Time [s].
    pub t: Vec<f64>,
    /// Wheel loads per sample, layout order [N].
    pub q: Vec<Vec<f64>>,
    /// Settled wheel loads: time mean over the last `settle_window` of the hold [N].
    pub q_final: Vec<f64>,
    /// Loads at the end of the ramp (last actuator stopped) [N].
    pub q_ramp_end: Vec<f64>,
    /// Time the last actuator stops [s].
    pub t_ramp_end: f64,
    /// Settling check.
    pub settling: Settling,
    /// Friction forces at the end of the run (Lenoir boxes and sidebearers).
    pub friction: Vec<FrictionState>,
    /// How the run ended.
    pub outcome: Outcome,
}

/// Closed forms of the bogie warp for a rigid frame: springs of vertical
/// stiffness k_box at ±b_s, wheels at ±e0; a height difference d between the two wheels
/// of one side warps the wheel plane by d/4 at each corner, so
/// ΔQ = k_box·(b_s/e0)²·d/4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WarpClosedForm {
    /// Vertical stiffness of one axle box at the static state [N/m] (inner spring and
    /// link spring, plus the outer springs when engaged).
    pub k_box: f64,
    /// Lateral half-spacing of the primary springs b_s [m].
    pub spring_half_spacing: f64,
    /// Contact half-spacing e0 [m].
    pub contact_half_spacing: f64,
}

impl WarpClosedForm {
    /// ΔQ [N] for a height difference `d` [m] between the two wheels of one side.
    pub fn dq(&self, d: f64) -> f64 {
        self.k_box * (self.spring_half_spacing / self.contact_half_spacing).powi(2) * d / 4.0
    }
}

/// Wheel-by-wheel loads of one slant, dynamic and quasi-static.
#[derive(Debug, Clone, Serialize)]
pub struct CaseLoads {
    /// Which slant.
    pub kind: SlantKind,
    /// Dynamic loads at the rig speed, settled [N].
    pub dynamic: Vec<f64>,
    /// Quasi-static (frictionless) loads [N].
    pub quasi_static: Vec<f64>,
}

/// All slant-test results of one vehicle.
#[derive(Debug, Clone, Serialize)]
pub struct SlantResult {
    /// Model name.
    pub model: String,
    /// Model source.
    pub source: String,
    /// Wheel labels, table order (41, 42, 31, 32, …).
    pub wheels: Vec<String>,
    /// Level static loads Q0 [N].
    pub q0: Vec<f64>,
    /// Total weight m·g [N].
    pub weight: f64,
    /// Loads under the lateral acceleration Q_anc [N].
    pub q_anc: Vec<f64>,
    /// Bogie slant, dynamic at the rig speed, Q1 [N].
    pub q1: Vec<f64>,
    /// Slant between the pivots, dynamic at the rig speed, Q2 [N].
    pub q2: Vec<f64>,
    /// Bogie slant, quasi-static (frictionless) [N].
    pub q1_quasi_static: Vec<f64>,
    /// Slant between the pivots, quasi-static [N].
    pub q2_quasi_static: Vec<f64>,
    /// The study's reading of the bogie twist (difference 2·Dz+), when run.
    pub bogie_doubled: Option<CaseLoads>,
    /// The EN 14363 twist test, when run.
    pub en14363: Option<(En14363Twist, CaseLoads)>,
    /// Closed form of the bogie warp from the model's data.
    pub warp: Option<WarpClosedForm>,
    /// Quasi-static sweeps, one per slant run.
    pub sweeps: Vec<QuasiStaticSweep>,
    /// Fig. 4.2: load of the first lowered wheel against its rig displacement.
    pub fig42_wheel: String,
    /// Fig. 4.2 curves (quasi-static first).
    pub fig42: Vec<LoadCurve>,
    /// Every dynamic run (all Fig. 4.2 speeds of the bogie slant, then the others at the
    /// rig speed).
    pub runs: Vec<DynamicRun>,
    /// Settings used.
    pub settings: SlantSettings,
}

/// Terms of the total ΔQ/Q0 of one wheel: each slant's
/// quasi-static (frictionless) part and the share the friction adds in the dynamic run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WheelBreakdown {
    /// Lateral acceleration (static, no friction share) [-].
    pub anc: f64,
    /// Bogie twist, quasi-static [-].
    pub bogie_quasi_static: f64,
    /// Bogie twist, friction share (dynamic − quasi-static) [-].
    pub bogie_friction: f64,
    /// Bogie twist closed form (rigid frame) [-].
    pub bogie_closed_form: f64,
    /// Slant between the pivots, quasi-static [-].
    pub pivot_quasi_static: f64,
    /// Slant between the pivots, friction share [-].
    pub pivot_friction: f64,
}

impl WheelBreakdown {
    /// The total: the sum of all terms but the closed form.
    pub fn total(&self) -> f64 {
        self.anc
            + self.bogie_quasi_static
            + self.bogie_friction
            + self.pivot_quasi_static
            + self.pivot_friction
    }
}

impl SlantResult {
    /// The test's figures as JSON (`raildyn slant --json` without the seed's comparison):
    /// loads [N], ΔQ/Q0 per wheel (unloading positive) against the ORE B 55 and EN 14363
    /// limits, every run's settling, the closed-form warp check and the breakdown.
    pub fn json(&self, load: crate::analysis::LoadCase) -> serde_json::Value {
        use crate::seed::{EN14363_LIMIT, ORE_B55_LIMIT};
        use serde_json::json;
        let r = self;
        let total = r.total_ratio();
        let mut out = json!({
            "load": load,
            "model": r.model,
            "source": r.source,
            "wheels": r.wheels,
            "q0_n": r.q0.to_vec(),
            "q_anc_n": r.q_anc.to_vec(),
            "q1_n": r.q1.to_vec(),
            "q2_n": r.q2.to_vec(),
            "dq_total_ratio": total,
            "limit": ORE_B55_LIMIT,
            "limit_en14363": EN14363_LIMIT,
            "pass": total.iter().map(|t| t.abs() <= ORE_B55_LIMIT).collect::<Vec<_>>(),
            "pass_en14363": total.iter().map(|t| t.abs() <= EN14363_LIMIT).collect::<Vec<_>>(),
            "dq_ratio": {"anc": r.ratio(&r.q_anc), "q1": r.ratio(&r.q1), "q2": r.ratio(&r.q2),
                         "q1_quasi_static": r.ratio(&r.q1_quasi_static), "q2_quasi_static": r.ratio(&r.q2_quasi_static)},
            "q1_quasi_static_n": r.q1_quasi_static.to_vec(),
            "q2_quasi_static_n": r.q2_quasi_static.to_vec(),
            "definitions": {"q1": "bogie twist: height difference Dz+ between the first and second wheel of one side (first up by share*Dz+, second down by the rest), dynamic at the rig speed",
                            "q2": "slant between the pivots (one side of one bogie down by Dz*), dynamic at the rig speed",
                            "dq": "Q0 - Q, unloading positive"},
            "rig_speed_m_s": r.settings.rig_speed,
            "lateral_acceleration_m_s2": r.settings.lateral_acceleration,
            "bogie_twist_m": r.settings.bogie_twist,
            "bogie_raise_share": r.settings.bogie_raise_share,
            "pivot_slant_m": r.settings.pivot_slant,
            "completed": r.completed(),
            "settled": r.settled(),
            "runs": r.runs.iter().map(|run| json!({
                "slant": run.kind.name(), "speed_m_s": run.speed,
                "t_ramp_end_s": run.t_ramp_end,
                "q_ramp_end_n": run.q_ramp_end.to_vec(), "q_settled_n": run.q_final.to_vec(),
                "load_sum_error": run.settling.load_sum_error,
                "drift": if run.settling.drift.is_finite() { json!(run.settling.drift) } else { json!("not measured") },
                "swing": run.settling.swing, "settled": run.settling.settled,
                "max_load_n": run.q.iter().flatten().copied().fold(0.0, f64::max),
            })).collect::<Vec<_>>(),
        });
        if let Some(d) = &r.bogie_doubled {
            out["bogie_doubled"] = json!({
                "definition": "the study's reading: first wheel up and second down by Dz+ each (difference 2 Dz+)",
                "q_n": d.dynamic.to_vec(), "q_quasi_static_n": d.quasi_static.to_vec(),
                "dq_ratio": r.ratio(&d.dynamic), "dq_ratio_quasi_static": r.ratio(&d.quasi_static),
                "dq_total_ratio": r.total_ratio_doubled(),
                "pass": r.total_ratio_doubled().unwrap_or_default().iter().map(|t| *t <= ORE_B55_LIMIT).collect::<Vec<_>>(),
            });
        }
        if let Some(w) = &r.warp {
            out["warp_closed_form"] = json!({
                "k_box_n_m": w.k_box, "spring_half_spacing_m": w.spring_half_spacing,
                "contact_half_spacing_m": w.contact_half_spacing,
                "dq_ratio_standard": w.dq(r.settings.bogie_twist) / r.q0[0],
                "dq_ratio_doubled": w.dq(2.0 * r.settings.bogie_twist) / r.q0[0],
            });
        }
        if let Some((e, c)) = &r.en14363 {
            let ratio = r.ratio(&c.dynamic);
            out["en14363"] = json!({
                "twist": e, "limit": EN14363_LIMIT,
                "q_n": c.dynamic.to_vec(), "q_quasi_static_n": c.quasi_static.to_vec(),
                "dq_ratio": ratio, "dq_ratio_quasi_static": r.ratio(&c.quasi_static),
                "pass": ratio.iter().map(|x| *x <= EN14363_LIMIT).collect::<Vec<_>>(),
            });
        }
        let label = format!(
            "{}{}",
            r.settings.bogie_wheelsets[1],
            r.settings.side.digit()
        );
        out["breakdown"] = json!({
            "wheel": label,
            "standard": r.breakdown(&label, false),
            "doubled": r.breakdown(&label, true),
        });
        out
    }

    /// ΔQ = Q0 − Q (unloading positive, the seed's sign) divided by Q0.
    pub fn ratio(&self, q: &[f64]) -> Vec<f64> {
        self.q0.iter().zip(q).map(|(q0, q)| (q0 - q) / q0).collect()
    }

    /// Total ΔQ/Q0: sum of the three contributions (seed: "summing the contribution of
    /// Qanc, Q1 and Q2").
    pub fn total_ratio(&self) -> Vec<f64> {
        let a = self.ratio(&self.q_anc);
        let b = self.ratio(&self.q1);
        let c = self.ratio(&self.q2);
        (0..a.len()).map(|k| a[k] + b[k] + c[k]).collect()
    }

    /// Total ΔQ/Q0 with the study's reading of the bogie twist (difference 2·Dz+).
    pub fn total_ratio_doubled(&self) -> Option<Vec<f64>> {
        let d = self.bogie_doubled.as_ref()?;
        let a = self.ratio(&self.q_anc);
        let b = self.ratio(&d.dynamic);
        let c = self.ratio(&self.q2);
        Some((0..a.len()).map(|k| a[k] + b[k] + c[k]).collect())
    }

    /// Term-by-term ΔQ/Q0 of wheel `label`, for the default bogie twist (`doubled` false)
    /// or the study's reading.
    pub fn breakdown(&self, label: &str, doubled: bool) -> Option<WheelBreakdown> {
        let k = self.wheels.iter().position(|w| w == label)?;
        let r = |q: &[f64]| (self.q0[k] - q[k]) / self.q0[k];
        let (bq, bd, d) = if doubled {
            let c = self.bogie_doubled.as_ref()?;
            (
                r(&c.quasi_static),
                r(&c.dynamic),
                2.0 * self.settings.bogie_twist,
            )
        } else {
            (
                r(&self.q1_quasi_static),
                r(&self.q1),
                self.settings.bogie_twist,
            )
        };
        let closed = self.warp.map_or(f64::NAN, |w| w.dq(d) / self.q0[k]);
        Some(WheelBreakdown {
            anc: r(&self.q_anc),
            bogie_quasi_static: bq,
            bogie_friction: bd - bq,
            bogie_closed_form: closed,
            pivot_quasi_static: r(&self.q2_quasi_static),
            pivot_friction: r(&self.q2) - r(&self.q2_quasi_static),
        })
    }

    /// The dynamic run of `kind` at `speed`.
    pub fn run_of(&self, kind: SlantKind, speed: f64) -> Option<&DynamicRun> {
        self.runs
            .iter()
            .find(|r| r.kind == kind && (r.speed - speed).abs() < 1e-12)
    }

    /// The dynamic runs behind the tables (rig speed only).
    pub fn table_runs(&self) -> impl Iterator<Item = &DynamicRun> {
        let v = self.settings.rig_speed;
        self.runs
            .iter()
            .filter(move |r| (r.speed - v).abs() < 1e-12)
    }

    /// True when every dynamic run completed.
    pub fn completed(&self) -> bool {
        self.runs
            .iter()
            .all(|r| matches!(r.outcome, Outcome::Completed))
    }

    /// True when every dynamic run behind the tables settled.
    pub fn settled(&self) -> bool {
        self.table_runs().all(|r| r.settling.settled)
    }
}

/// Errors of the slant study: bad input, or a static solve that failed.
#[derive(Debug, thiserror::Error)]
pub enum SlantError {
    /// The model could not be mounted or assembled.
    #[error(transparent)]
    Input(#[from] InputErrors),
    /// A static equilibrium failed.
    #[error("{case}: {source}")]
    Static {
        /// Which case.
        case: String,
        /// The solver error.
        source: SolveError,
    },
    /// A setting out of its range.
    #[error("slant settings: {0}")]
    Settings(String),
}

/// (e0, r0) of the wheelset body, for the rig predictor.
fn wheelset_geometry(model: &Model) -> impl Fn(&str) -> (f64, f64) + '_ {
    move |body: &str| {
        model
            .spec
            .wheelset
            .iter()
            .find(|w| w.body == body)
            .map_or((0.75, 0.46), |w| (w.contact_half_spacing, w.rolling_radius))
    }
}

/// Quasi-static curve: equilibria at `steps` rig positions from the level state.
fn quasi_static(
    model: &Model,
    rs: &mut RigSystem,
    y_level: &[f64],
    kind: SlantKind,
    targets: &[f64],
    s: &SlantSettings,
) -> Result<QuasiStaticSweep, SlantError> {
    let n = s.quasi_static_steps.max(1);
    let mut y = y_level.to_vec();
    let mut prev = vec![0.0; targets.len()];
    let mut fractions = vec![0.0];
    let mut loads = Vec::new();
    let hs = wheelset_geometry(model);
    // level loads first
    let mut ws = Workspace::new(&rs.system);
    rs.set_motion(&|_| TimeFunction::Constant { value: 0.0 });
    loads.push(rs.wheel_loads(0.0, &y, &mut ws));
    for k in 1..=n {
        let f = k as f64 / n as f64;
        let now: Vec<f64> = targets.iter().map(|t| f * t).collect();
        let layout = rs.layout.clone();
        rs.set_motion(&|w| {
            let idx = layout.index(&w.label).unwrap_or(0);
            TimeFunction::Constant { value: now[idx] }
        });
        rs.predict(&mut y, &prev, &now, &hs);
        let (yn, q, _) =
            rs.equilibrium(0.0, field(0.0), Some(&y))
                .map_err(|e| SlantError::Static {
                    case: format!("{kind:?} slant, quasi-static step {k}/{n}"),
                    source: e,
                })?;
        y = yn;
        prev = now;
        fractions.push(f);
        loads.push(q);
    }
    Ok(QuasiStaticSweep {
        kind,
        fraction: fractions,
        targets: targets.to_vec(),
        q: loads,
    })
}

/// Friction forces of the Lenoir boxes and sidebearers at (t, y).
fn friction_state(rs: &RigSystem, t: f64, y: &[f64]) -> Vec<FrictionState> {
    let mut ws = Workspace::new(&rs.system);
    rs.system.evaluate_elements(t, y, &mut ws);
    let mut out = Vec::new();
    for (k, e) in rs.system.elements.iter().enumerate() {
        match &e.element {
            Element::AxleboxLenoir(a) => {
                let input = ElementInput::new(t, &ws.markers[e.i.0], &ws.markers[e.j.0], &[]);
                let b = a.breakdown(&input);
                out.push(FrictionState {
                    element: e.name.clone(),
                    force: [0.0, b.friction[0], b.friction[1]],
                });
            }
            Element::FrictionSurface(_) => {
                let f = ws.outputs[k].force;
                out.push(FrictionState {
                    element: e.name.clone(),
                    force: [f[0], f[1], f[2]],
                });
            }
            _ => {}
        }
    }
    out
}

/// The averaging window of a hold [s]: a whole number of periods of the residual
/// oscillation (the body roll on the sidebearer springs, which the friction-locked
/// primary suspension leaves lightly damped) when one can be found, so that the mean
/// removes it; otherwise `fallback`. An oscillation needs a whole period (two swings): a
/// slow relaxation of the friction-held loads with a dip at the start of the hold has
/// one swing, whose "period" (twice the hold) would leave no room for the drift check.
fn averaging_window(t: &[f64], q: &[Vec<f64>], q0: &[f64], fallback: f64, tolerance: f64) -> f64 {
    // the wheel that swings most
    let swing = |k: usize| {
        let hi = q.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max);
        let lo = q.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min);
        (hi - lo) / q0[k]
    };
    let Some(k) = (0..q0.len()).max_by(|a, b| swing(*a).total_cmp(&swing(*b))) else {
        return fallback;
    };
    // a residual swing below half the settling tolerance cannot bias the mean: no
    // period-aligned window needed (a slow wander would otherwise stretch it)
    if swing(k) < 0.5 * tolerance {
        return fallback;
    }
    let x: Vec<f64> = q.iter().map(|r| r[k]).collect();
    match extremum_swings(t, &x, 1e-3 * q0[k]) {
        Some((f, swings)) if swings >= 2 && f > 0.0 && f.is_finite() => {
            let period = 1.0 / f;
            period * (fallback / period).floor().max(1.0)
        }
        _ => fallback,
    }
}

/// Dynamic run: ramp every actuator to its target at `speed`, then hold; the hold is
/// extended by `hold` at a time (up to `max_hold`) until the loads have settled, when
/// `adaptive` is set.
#[allow(clippy::too_many_arguments)]
fn dynamic(
    rs: &mut RigSystem,
    y_level: &[f64],
    kind: SlantKind,
    targets: &[f64],
    speed: f64,
    q0: &[f64],
    weight: f64,
    s: &SlantSettings,
    adaptive: bool,
    progress: &mut dyn FnMut(f64),
) -> DynamicRun {
    let stroke = targets.iter().map(|t| t.abs()).fold(0.0, f64::max);
    // velocity blends over a tenth of the stroke time at each end (ADAMS STEP-like start)
    let blend = 0.1 * stroke / speed;
    let layout = rs.layout.clone();
    rs.set_motion(&|w| TimeFunction::SmoothRamp {
        start: 0.0,
        rate: speed,
        target: layout.index(&w.label).map_or(0.0, |k| targets[k]),
        blend,
    });
    let t_ramp_end = stroke / speed + blend;
    let hold = if adaptive { s.hold } else { s.fig42_hold };
    let t_max = t_ramp_end + if adaptive { s.max_hold.max(hold) } else { hold };
    // bounded history: no more than MAX_SAMPLES samples whatever the speed
    let dt_out = s.dt_out.min(t_max / 200.0).max(t_max / MAX_SAMPLES as f64);
    let mut ws = Workspace::new(&rs.system);
    let (mut t, mut q): (Vec<f64>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    let mut y_last = y_level.to_vec();
    let mut t_from = 0.0;
    let mut t_to = t_ramp_end + hold;
    let mut outcome;
    loop {
        let run = integrate(
            &rs.system,
            &y_last,
            t_from,
            t_to,
            dt_out,
            &s.ode,
            &mut |tt| progress(tt / t_max),
        );
        for (ti, yi) in run.trajectory.t.iter().zip(&run.trajectory.y) {
            if t.last().is_some_and(|tl| *ti <= *tl) {
                continue;
            }
            t.push(*ti);
            q.push(rs.wheel_loads(*ti, yi, &mut ws));
        }
        if let Some(yl) = run.trajectory.y.last() {
            y_last.clone_from(yl);
        }
        outcome = run.outcome;
        let done = !matches!(outcome, Outcome::Completed) || !adaptive || t_to >= t_max - 1e-9 || {
            let st = settle(&t, &q, t_ramp_end, q0, weight, s);
            st.1.settled
        };
        if done {
            break;
        }
        t_from = *t.last().unwrap_or(&t_to);
        t_to = (t_to + hold).min(t_max);
    }
    let (q_final, settling) = settle(&t, &q, t_ramp_end, q0, weight, s);
    let i_ramp = t
        .partition_point(|&ti| ti < t_ramp_end)
        .min(q.len().saturating_sub(1));
    let q_ramp_end = q.get(i_ramp).cloned().unwrap_or_default();
    let friction = match t.last() {
        Some(tl) => friction_state(rs, *tl, &y_last),
        None => Vec::new(),
    };
    DynamicRun {
        kind,
        speed,
        t,
        q_final,
        q_ramp_end,
        t_ramp_end,
        settling,
        friction,
        q,
        outcome,
    }
}

/// Settled loads (mean over the last averaging window of the hold) and the settling
/// check: ΣQ against the weight, and the change from the window before.
fn settle(
    t: &[f64],
    q: &[Vec<f64>],
    t_ramp_end: f64,
    q0: &[f64],
    weight: f64,
    s: &SlantSettings,
) -> (Vec<f64>, Settling) {
    let n = q0.len();
    let t_end = t.last().copied().unwrap_or(0.0);
    let i_hold = t.partition_point(|&ti| ti < t_ramp_end);
    let window = averaging_window(
        &t[i_hold..],
        &q[i_hold..],
        q0,
        s.settle_window,
        s.settle_tolerance,
    )
    .min(t_end - t_ramp_end)
    .max(0.0);
    let mean_over = |a: f64, b: f64| -> Vec<f64> {
        let i0 = t.partition_point(|&ti| ti < a);
        let i1 = t.partition_point(|&ti| ti <= b);
        (0..n)
            .map(|k| {
                let xs: Vec<f64> = q[i0..i1].iter().map(|r| r[k]).collect();
                time_mean(&t[i0..i1], &xs)
                    .or_else(|| xs.last().copied())
                    .unwrap_or(f64::NAN)
            })
            .collect()
    };
    let last = mean_over(t_end - window, t_end);
    let sum: f64 = last.iter().sum();
    let load_sum_error = (sum - weight) / weight;
    // drift: the window before, if the hold holds two windows
    let drift = if t_end - 2.0 * window >= t_ramp_end - 1e-9 && window > 0.0 {
        let prev = mean_over(t_end - 2.0 * window, t_end - window);
        (0..n)
            .map(|k| (last[k] - prev[k]).abs() / q0[k])
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    let i0 = t.partition_point(|&ti| ti < t_end - window);
    let swing = (0..n)
        .map(|k| {
            let xs = q[i0..].iter().map(|r| r[k]);
            let hi = xs.clone().fold(f64::NEG_INFINITY, f64::max);
            let lo = xs.fold(f64::INFINITY, f64::min);
            if hi >= lo {
                (hi - lo) / q0[k]
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max);
    let ok = |x: f64| x.is_finite() && x <= s.settle_tolerance;
    let settled = ok(load_sum_error.abs()) && ok(drift);
    (
        last,
        Settling {
            load_sum_error,
            drift,
            swing,
            window,
            settled,
        },
    )
}

/// The EN 14363 twist of this layout: 2a+ from the slanted bogie's wheelsets, 2a* from
/// the mean positions of its wheelsets and of the others.
fn en14363_twist(rs: &RigSystem, s: &SlantSettings) -> Option<En14363Twist> {
    let x_of = |ws: u32| {
        rs.layout
            .wheels
            .iter()
            .find(|w| w.wheelset == ws)
            .map(|w| w.point[0])
    };
    let [a, b] = s.bogie_wheelsets;
    let (xa, xb) = (x_of(a)?, x_of(b)?);
    let others: Vec<f64> = rs
        .layout
        .wheels
        .iter()
        .filter(|w| w.wheelset != a && w.wheelset != b && w.side == Side::Right)
        .map(|w| w.point[0])
        .collect();
    if others.is_empty() {
        return None;
    }
    let x_other = others.iter().sum::<f64>() / others.len() as f64;
    let wheelbase = (xa - xb).abs();
    let pivot_distance = (0.5 * (xa + xb) - x_other).abs();
    let bogie_gradient = en14363_limit_twist(wheelbase);
    let body_gradient = en14363_limit_twist(pivot_distance);
    Some(En14363Twist {
        wheelbase,
        pivot_distance,
        bogie_gradient,
        body_gradient,
        bogie_twist: bogie_gradient * wheelbase,
        body_twist: body_gradient * pivot_distance,
    })
}

/// Warp closed form from the slanted bogie's axle boxes at the static state `y`.
fn warp_closed_form(
    model: &Model,
    rs: &RigSystem,
    y: &[f64],
    s: &SlantSettings,
) -> Option<WarpClosedForm> {
    let bodies: Vec<&str> = rs
        .layout
        .wheels
        .iter()
        .filter(|w| s.bogie_wheelsets.contains(&w.wheelset))
        .map(|w| w.body.as_str())
        .collect();
    let box_spec = model
        .spec
        .axlebox_lenoir
        .iter()
        .find(|b| bodies.contains(&b.i.as_str()))?;
    let body_y = model
        .spec
        .body
        .iter()
        .find(|b| b.name == box_spec.i)
        .map_or(0.0, |b| b.position[1]);
    let mut ws = Workspace::new(&rs.system);
    rs.system.evaluate_elements(0.0, y, &mut ws);
    let e = rs
        .system
        .elements
        .iter()
        .find(|e| e.name == box_spec.name)?;
    let Element::AxleboxLenoir(a) = &e.element else {
        return None;
    };
    let input = ElementInput::new(0.0, &ws.markers[e.i.0], &ws.markers[e.j.0], &[]);
    let c = a.breakdown(&input).compression;
    let k_box = 2.0 * a.kz
        + if c > a.outer_gap {
            2.0 * a.kz_outer
        } else {
            0.0
        };
    let e0 = model
        .spec
        .wheelset
        .iter()
        .find(|w| w.body == box_spec.i)
        .map_or(0.75, |w| w.contact_half_spacing);
    Some(WarpClosedForm {
        k_box,
        spring_half_spacing: (box_spec.point[1] - body_y).abs(),
        contact_half_spacing: e0,
    })
}

/// Run all slant tests on `model`. `progress` receives (stage, fraction).
pub fn run(
    model: &Model,
    s: &SlantSettings,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<SlantResult, SlantError> {
    s.validate()?;
    let mut rs = RigSystem::new(model, &s.rig, &|_| TimeFunction::Constant { value: 0.0 })?;
    progress("static", 0.0);
    let (y0, q0, _) = rs
        .equilibrium(0.0, field(0.0), None)
        .map_err(|e| SlantError::Static {
            case: "level static equilibrium".into(),
            source: e,
        })?;
    let weight = rs.system.total_mass() * STANDARD_GRAVITY;
    // the inertial force pushes away from the slanted side (mirrors with --side)
    let a_y = match s.side {
        Side::Right => s.lateral_acceleration,
        Side::Left => -s.lateral_acceleration,
    };
    let (_, q_anc, _) =
        rs.equilibrium(0.0, field(a_y), Some(&y0))
            .map_err(|e| SlantError::Static {
                case: "lateral acceleration".into(),
                source: e,
            })?;
    let en = if s.en14363 {
        en14363_twist(&rs, s)
    } else {
        None
    };
    let warp = warp_closed_form(model, &rs, &y0, s);
    let mut kinds = vec![SlantKind::Bogie, SlantKind::Pivots];
    if s.doubled_reading {
        kinds.push(SlantKind::BogieDoubled);
    }
    if en.is_some() {
        kinds.push(SlantKind::En14363);
    }
    let targets_of = |kind: SlantKind, rs: &RigSystem| -> Vec<f64> {
        rs.layout
            .wheels
            .iter()
            .map(|w| s.target_with(kind, w, en.as_ref()))
            .collect()
    };
    progress("quasi-static", 0.0);
    let mut sweeps = Vec::new();
    for &kind in &kinds {
        let targets = targets_of(kind, &rs);
        sweeps.push(quasi_static(model, &mut rs, &y0, kind, &targets, s)?);
    }
    // Fig. 4.2: the lowered wheel of the bogie slant
    let fig_label = format!("{}{}", s.bogie_wheelsets[1], s.side.digit());
    let fig_idx = rs.layout.index(&fig_label).unwrap_or(0);
    let bogie_targets = targets_of(SlantKind::Bogie, &rs);
    let fig_target = bogie_targets.get(fig_idx).copied().unwrap_or(0.0);
    let stroke = bogie_targets.iter().map(|t| t.abs()).fold(0.0, f64::max);
    let mut fig42 = vec![LoadCurve {
        label: "quasi-static".into(),
        speed: None,
        rig_displacement: sweeps[0].fraction.iter().map(|f| f * fig_target).collect(),
        load: sweeps[0].q.iter().map(|q| q[fig_idx]).collect(),
    }];
    let mut runs = Vec::new();
    let mut speeds = s.fig42_speeds.clone();
    if !speeds.iter().any(|v| (v - s.rig_speed).abs() < 1e-12) {
        speeds.push(s.rig_speed);
    }
    speeds.sort_by(f64::total_cmp);
    speeds.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    for &v in &speeds {
        let mut cb = |f: f64| progress(&format!("bogie slant {v} m/s"), f);
        let r = dynamic(
            &mut rs,
            &y0,
            SlantKind::Bogie,
            &bogie_targets,
            v,
            &q0,
            weight,
            s,
            (v - s.rig_speed).abs() < 1e-12,
            &mut cb,
        );
        let ramp = TimeFunction::SmoothRamp {
            start: 0.0,
            rate: v,
            target: fig_target,
            blend: 0.1 * stroke / v,
        };
        fig42.push(LoadCurve {
            label: format!("{v} m/s"),
            speed: Some(v),
            rig_displacement: r.t.iter().map(|t| ramp.value(*t)).collect(),
            load: r.q.iter().map(|q| q[fig_idx]).collect(),
        });
        runs.push(r);
    }
    for &kind in &kinds[1..] {
        let targets = targets_of(kind, &rs);
        let mut cb = |f: f64| progress(&format!("{} slant", kind.name()), f);
        runs.push(dynamic(
            &mut rs,
            &y0,
            kind,
            &targets,
            s.rig_speed,
            &q0,
            weight,
            s,
            true,
            &mut cb,
        ));
    }
    let v = s.rig_speed;
    let find = |kind: SlantKind| {
        runs.iter()
            .find(|r| r.kind == kind && (r.speed - v).abs() < 1e-12)
            .map(|r| r.q_final.clone())
            .unwrap_or_default()
    };
    let sweep_end = |kind: SlantKind| {
        sweeps
            .iter()
            .find(|w| w.kind == kind)
            .map(|w| w.last())
            .unwrap_or_default()
    };
    let case = |kind: SlantKind| CaseLoads {
        kind,
        dynamic: find(kind),
        quasi_static: sweep_end(kind),
    };
    Ok(SlantResult {
        model: model.spec.model.name.clone(),
        source: model.source.clone(),
        wheels: rs.layout.labels(),
        q0: q0.clone(),
        weight,
        q_anc,
        q1: find(SlantKind::Bogie),
        q2: find(SlantKind::Pivots),
        q1_quasi_static: sweep_end(SlantKind::Bogie),
        q2_quasi_static: sweep_end(SlantKind::Pivots),
        bogie_doubled: s.doubled_reading.then(|| case(SlantKind::BogieDoubled)),
        en14363: en.map(|e| (e, case(SlantKind::En14363))),
        warp,
        sweeps,
        fig42_wheel: fig_label,
        fig42,
        runs,
        settings: s.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::averaging_window;

    /// Samples of `f` at 1 kHz over [0, `span`] as one wheel's load history.
    fn history(span: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<Vec<f64>>) {
        let t: Vec<f64> = (0..=(span * 1e3) as usize)
            .map(|k| k as f64 * 1e-3)
            .collect();
        let q = t.iter().map(|&ti| vec![f(ti)]).collect();
        (t, q)
    }

    #[test]
    fn the_window_spans_whole_periods_of_a_residual_oscillation() {
        let q0 = 26_524.0;
        let period = 1.0 / 1.7;
        let (t, q) = history(6.0, |ti| {
            q0 + 0.05 * q0 * (-ti / 4.0).exp() * (2.0 * std::f64::consts::PI * ti / period).sin()
        });
        let w = averaging_window(&t, &q, &[q0], 1.0, 0.01);
        assert!(
            (w - period).abs() < 1e-3 * period,
            "{w} s for a period of {period} s"
        );
    }

    #[test]
    fn a_relaxation_is_averaged_over_the_fallback_window() {
        // the friction-held loads creep toward their equilibrium after a dip at the start
        // of the hold, with one late ripple past the band: one swing, not an oscillation
        let q0 = 26_524.0;
        let (t, q) = history(16.0, |ti| {
            let creep = q0 - 0.06 * q0 * (-ti / 3.0).exp() - 0.02 * q0 * (-ti / 0.05).exp();
            let ripple = 60.0 * (-((ti - 15.8) / 0.05).powi(2)).exp();
            creep + ripple
        });
        assert_eq!(averaging_window(&t, &q, &[q0], 1.0, 0.01), 1.0);
    }
}
