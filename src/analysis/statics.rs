//! Static equilibrium of a vehicle on the level rig: wheel loads Q0, their sum against
//! the weight, and the same under a steady lateral acceleration (Q_anc).

use serde::Serialize;

use crate::error::{InputError, InputErrors};
use crate::math::Vec3;
use crate::model::{validate, Model};
use crate::motion::TimeFunction;
use crate::solver::{solve_static, SolveError, StaticInfo, StaticSettings};
use crate::system::{GroundMotion, System, Workspace, STANDARD_GRAVITY};
use crate::track::{mount_on_rig, RigLayout, RigSettings, Wheel};

/// A vehicle mounted on the rig with given actuator motions, assembled.
#[derive(Debug, Clone)]
pub struct RigSystem {
    /// The assembled system.
    pub system: System,
    /// Wheel layout.
    pub layout: RigLayout,
    /// Index of each wheel's pad contact element, in layout order.
    pub pads: Vec<usize>,
}

impl RigSystem {
    /// Mount `model` on the rig with the actuator motions given per wheel.
    pub fn new(
        model: &Model,
        rig: &RigSettings,
        motion: &dyn Fn(&Wheel) -> TimeFunction,
    ) -> Result<Self, InputErrors> {
        let (spec, layout) = mount_on_rig(&model.spec, &model.source, rig, motion)?;
        let system = validate::assemble(&spec, &model.source)?;
        let pads = layout
            .wheels
            .iter()
            .map(|w| {
                system.element_id(&w.pad).map(|e| e.0).ok_or_else(|| {
                    InputErrors(vec![InputError::new(
                        &model.source,
                        "",
                        format!("rig pad `{}` missing after assembly", w.pad),
                    )])
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            system,
            layout,
            pads,
        })
    }

    /// Set every actuator's motion (by wheel) without re-assembling the system.
    pub fn set_motion(&mut self, motion: &dyn Fn(&Wheel) -> TimeFunction) {
        for (w, &pad) in self.layout.wheels.iter().zip(&self.pads) {
            let marker = self.system.elements[pad].j;
            self.system.set_ground_motion(
                marker,
                GroundMotion {
                    direction: Vec3::z(),
                    displacement: motion(w),
                },
            );
        }
    }

    /// Move each wheelset in `y` with its actuators when they move from `from` to `to` [m]:
    /// heave and roll about the rail-level centre (where the rig holds it laterally), a
    /// predictor that keeps the first iteration out of the pads and the restraints.
    /// `wheelset` gives (e0, r0) of a wheelset body.
    pub fn predict(
        &self,
        y: &mut [f64],
        from: &[f64],
        to: &[f64],
        wheelset: &dyn Fn(&str) -> (f64, f64),
    ) {
        for (k, w) in self.layout.wheels.iter().enumerate() {
            let Some(b) = self.system.body_id(&w.body) else {
                continue;
            };
            let qi = self.system.q_index(b);
            let d = to[k] - from[k];
            let (e0, r0) = wheelset(&w.body);
            // positive roll raises the left (+y) wheel
            let roll = match w.side {
                crate::track::Side::Left => 0.5 * d / e0,
                crate::track::Side::Right => -0.5 * d / e0,
            };
            y[qi + 1] -= r0 * roll;
            y[qi + 2] += 0.5 * d;
            y[qi + 3] += roll;
        }
    }

    /// Wheel loads Q [N] (pad contact forces) at (t, y), in layout order.
    pub fn wheel_loads(&self, t: f64, y: &[f64], ws: &mut Workspace) -> Vec<f64> {
        self.system.evaluate_elements(t, y, ws);
        self.pads.iter().map(|&k| ws.outputs[k].signal).collect()
    }

    /// Static equilibrium at time `t` (actuators at their positions at `t`) under the
    /// field acceleration `gravity`, from `guess` (the design state if `None`).
    pub fn equilibrium(
        &self,
        t: f64,
        gravity: Vec3,
        guess: Option<&[f64]>,
    ) -> Result<(Vec<f64>, Vec<f64>, StaticInfo), SolveError> {
        let sys = self.system.with_gravity(gravity);
        let y0 = guess
            .map(|g| g.to_vec())
            .unwrap_or_else(|| sys.initial_state());
        let (y, info) = solve_static(&sys, &y0, t, &StaticSettings::default())?;
        let mut ws = Workspace::new(&sys);
        sys.evaluate_elements(t, &y, &mut ws);
        let q = self.pads.iter().map(|&k| ws.outputs[k].signal).collect();
        Ok((y, q, info))
    }
}

/// Standard gravity along −z, plus a steady lateral acceleration `a_y` [m/s²] (toward +y, left).
pub fn field(a_y: f64) -> Vec3 {
    Vec3::new(0.0, a_y, -STANDARD_GRAVITY)
}

/// Static wheel loads on the level rig.
#[derive(Debug, Clone, Serialize)]
pub struct StaticLoads {
    /// Model name.
    pub model: String,
    /// Model source.
    pub source: String,
    /// Wheel labels (table order).
    pub wheels: Vec<String>,
    /// Wheel loads Q0 [N].
    pub q0: Vec<f64>,
    /// Sum of the wheel loads [N].
    pub sum: f64,
    /// Total weight m·g [N].
    pub weight: f64,
    /// (sum − weight)/weight.
    pub relative_error: f64,
    /// Solver diagnostics.
    pub info: StaticInfo,
}

/// Wheel loads Q0 of `model` standing on the level rig.
pub fn static_loads(model: &Model, rig: &RigSettings) -> crate::Result<StaticLoads> {
    let rs = RigSystem::new(model, rig, &|_| TimeFunction::Constant { value: 0.0 })?;
    let (_, q, info) = rs.equilibrium(0.0, field(0.0), None)?;
    let sum: f64 = q.iter().sum();
    let weight = rs.system.total_mass() * STANDARD_GRAVITY;
    Ok(StaticLoads {
        model: model.spec.model.name.clone(),
        source: model.source.clone(),
        wheels: rs.layout.labels(),
        q0: q,
        sum,
        weight,
        relative_error: (sum - weight) / weight,
        info,
    })
}
