//! Load-sensitive 2-D friction surface (seed §2, eqs. 1–4).
//!
//! The contact plane is marker `j`'s x–y plane. The sliding velocity is the velocity of
//! `i`'s point relative to `j`'s body at that point, projected on x_j and y_j; the force
//! follows [`crate::friction::friction_force_2d`]. The normal load is either a constant or
//! the signal of another element (e.g. the bump stop pressing the faces together), which
//! makes the damping load-sensitive as in the Lenoir link and the sidebearers.

use super::spec::{BuildCx, ElementSpec, Quantity};
use super::{ElementInput, ElementOutput, ElementSinks, ForceElement, Relative, SignalRef};
use crate::friction::{dissipated_power, FrictionLaw};
use crate::math::Vec3;

/// Where a friction surface takes its normal load from.
#[derive(Debug, Clone, PartialEq)]
pub enum NormalLoad {
    /// A fixed normal load [N].
    Constant(f64),
    /// `scale` × a signal of another element (its normal force).
    Element {
        /// The signal providing the normal force.
        source: SignalRef,
        /// Multiplier (e.g. a share of a load) [-].
        scale: f64,
    },
}

impl NormalLoad {
    /// The normal load from the current signals [N].
    #[inline]
    pub fn value(&self, signals: &[f64]) -> f64 {
        match *self {
            NormalLoad::Constant(n) => n,
            NormalLoad::Element { source, scale } => scale * signals[source.slot],
        }
    }

    /// The signal it reads, if any.
    pub fn inputs(&self) -> Vec<SignalRef> {
        match self {
            NormalLoad::Element { source, .. } => vec![*source],
            NormalLoad::Constant(_) => Vec::new(),
        }
    }

    /// Rewrite the signal reference (assembly).
    pub fn remap(&mut self, f: &mut dyn FnMut(&mut SignalRef)) {
        if let NormalLoad::Element { source, .. } = self {
            f(source);
        }
    }
}

/// 2-D regularised Coulomb friction in marker `j`'s x–y plane.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionSurface {
    /// μ and χ.
    pub law: FrictionLaw,
    /// Source of the normal load.
    pub normal: NormalLoad,
}

impl FrictionSurface {
    /// Normal load from the current signals [N].
    #[inline]
    pub fn normal_load(&self, signals: &[f64]) -> f64 {
        self.normal.value(signals)
    }
}

impl ForceElement for FrictionSurface {
    /// Relative marker kinematics only (checked in the tests below).
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        let rel = Relative::of(input.i, input.j);
        let v = [rel.v[0], rel.v[1]];
        let n = self.normal_load(input.signals);
        let f = self.law.force_2d(v, n);
        let f_local = Vec3::new(f[0], f[1], 0.0);
        ElementOutput {
            force: input.j.axes * f_local,
            point: input.i.position,
            signal: crate::math::norm2(f[0], f[1]),
            power_loss: dissipated_power(f, v),
            ..ElementOutput::default()
        }
    }

    #[inline]
    fn evaluate_into(
        &self,
        input: &ElementInput<'_>,
        sinks: &mut ElementSinks<'_>,
    ) -> ElementOutput {
        sinks.signals[0] = self.normal_load(input.signals);
        self.evaluate(input)
    }

    fn signal_names(&self) -> &'static [&'static str] {
        FrictionSurfaceSpec::SIGNALS
    }

    fn inputs(&self) -> Vec<SignalRef> {
        self.normal.inputs()
    }

    fn remap_inputs(&mut self, f: &mut dyn FnMut(&mut SignalRef)) {
        self.normal.remap(f);
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[friction_surface]]`: 2-D regularised Coulomb friction in the element x–y plane.
    FrictionSurfaceSpec, FrictionSurfaceType {
        /// Kinetic friction coefficient μ [-].
        mu: f64,
        /// Initial slope χ [N·s/m] (seed eq. 1).
        chi: f64,
        /// Signal giving the normal load: `element` (its primary signal) or `element.signal`.
        normal_element: String,
        /// Multiplier on that signal [-] (default 1).
        normal_scale: f64,
        /// Constant normal load [N] (instead of `normal_element`).
        normal_force: f64,
    }
);

/// Build the normal-load source of a friction element from its schema fields.
pub(crate) fn normal_load_from(
    cx: &mut BuildCx<'_>,
    element: &Option<String>,
    scale: Option<f64>,
    force: Option<f64>,
) -> Option<NormalLoad> {
    match (element, force) {
        (Some(src), None) => {
            let source = cx.signal("normal_element", src)?;
            let scale = cx.or("normal_scale", scale, 1.0, Quantity::Factor);
            Some(NormalLoad::Element { source, scale })
        }
        (None, Some(n)) => {
            let n = cx.quantity("normal_force", n, Quantity::Force);
            if n < 0.0 {
                cx.err("normal_force", format!("must be non-negative, got {n}"));
            }
            Some(NormalLoad::Constant(n))
        }
        _ => {
            cx.err(
                "normal_element",
                "give exactly one of `normal_element` and `normal_force`",
            );
            None
        }
    }
}

impl ElementSpec for FrictionSurfaceSpec {
    const SIGNALS: &'static [&'static str] = &["force", "normal_load"];
    fn build(p: &FrictionSurfaceType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        let (mu, chi) = (cx.require("mu", &p.mu), cx.require("chi", &p.chi));
        let normal = normal_load_from(cx, &p.normal_element, p.normal_scale, p.normal_force);
        let law = FrictionLaw {
            mu: cx.quantity("mu", mu?, Quantity::FrictionCoefficient),
            chi: cx.positive("chi", chi?, Quantity::FrictionSlope),
        };
        Some(super::Element::FrictionSurface(FrictionSurface {
            law,
            normal: normal?,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;

    /// Catches friction that reads the wrong signal, acts out of plane, or gains energy.
    #[test]
    fn reads_normal_from_signal_and_dissipates() {
        let e = Element::FrictionSurface(FrictionSurface {
            law: FrictionLaw { mu: 0.3, chi: 1e6 },
            normal: NormalLoad::Element {
                source: SignalRef {
                    element: crate::elements::ElementId(1),
                    index: 0,
                    slot: 1,
                },
                scale: 0.5,
            },
        });
        let signals = [999.0, 2000.0];
        check_power_balance(
            &e,
            [
                Vec3::zeros(),
                Vec3::zeros(),
                Vec3::new(0.2, -0.1, 0.05),
                Vec3::zeros(),
            ],
            [
                Vec3::zeros(),
                Vec3::new(0.0, 0.0, 0.4),
                Vec3::zeros(),
                Vec3::zeros(),
            ],
            &signals,
            1e-9,
        );
        let i = crate::bodies::MarkerState {
            velocity: Vec3::new(1.0, 0.0, 3.0),
            ..Default::default()
        };
        let j = crate::bodies::MarkerState::default();
        let out = e.evaluate(&ElementInput::new(0.0, &i, &j, &signals));
        assert!((out.force[0] + 0.3 * 1000.0).abs() < 1e-3);
        assert_eq!(out.force[2], 0.0);
        assert_eq!(e.inputs()[0].element, crate::elements::ElementId(1));
    }
}
