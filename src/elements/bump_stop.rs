//! Unilateral bump stop with a gap (seed §3.1: 1e8 N/m, 1000 N·s/m).
//!
//! The stop acts along marker `j`'s z axis, which points from the stop face toward body
//! `i`. With s = z_jᵀ(p_i − p_j), the penetration is δ = −s − gap; for δ > 0 the force on
//! `i` is max(0, kδ + cδ̇) along +z_j (it pushes, never pulls). A negative gap is an
//! interference at the design position, i.e. a preload of −k·gap.

use super::spec::{BuildCx, ElementSpec, Quantity};
use super::{ElementInput, ElementOutput, ForceElement, Relative};

/// Unilateral linear stop: stiffness, damping and gap.
#[derive(Debug, Clone, PartialEq)]
pub struct BumpStop {
    /// Contact stiffness [N/m].
    pub stiffness: f64,
    /// Contact damping [N·s/m], active only while in contact.
    pub damping: f64,
    /// Clearance before contact [m] (negative: preloaded interference).
    pub gap: f64,
}

impl BumpStop {
    /// Penetration δ [m] and its rate [m/s] (positive when closing).
    #[inline]
    pub fn penetration(&self, input: &ElementInput<'_>) -> (f64, f64) {
        let rel = Relative::of(input.i, input.j);
        (-rel.d[2] - self.gap, -rel.v[2])
    }
}

impl ForceElement for BumpStop {
    /// Relative marker kinematics only (checked in the tests below).
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        let (delta, rate) = self.penetration(input);
        let n = if delta > 0.0 {
            (self.stiffness * delta + self.damping * rate).max(0.0)
        } else {
            0.0
        };
        let elastic = if delta > 0.0 {
            self.stiffness * delta
        } else {
            0.0
        };
        // damping force actually applied (the clamp may cut it)
        let viscous = n - elastic;
        ElementOutput {
            force: input.j.axes.column(2) * n,
            point: input.i.position,
            signal: n,
            power_loss: viscous * rate,
            energy: if delta > 0.0 {
                0.5 * self.stiffness * delta * delta
            } else {
                0.0
            },
            ..ElementOutput::default()
        }
    }

    fn signal_names(&self) -> &'static [&'static str] {
        BumpStopSpec::SIGNALS
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[bump_stop]]`: unilateral stop along the element z axis (pointing from the stop
    /// face on `j` toward `i`).
    BumpStopSpec, BumpStopType {
        /// Contact stiffness [N/m].
        stiffness: f64,
        /// Contact damping [N·s/m].
        damping: f64,
        /// Clearance before contact [m]; negative for a preloaded interference.
        gap: f64,
    }
);

impl ElementSpec for BumpStopSpec {
    const SIGNALS: &'static [&'static str] = &["normal_force"];
    fn build(p: &BumpStopType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        use Quantity::*;
        let k = cx.require("stiffness", &p.stiffness)?;
        Some(super::Element::BumpStop(BumpStop {
            stiffness: cx.positive("stiffness", k, Stiffness),
            damping: cx.or("damping", p.damping, 0.0, Damping),
            gap: cx.or("gap", p.gap, 0.0, Clearance),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;
    use crate::bodies::MarkerState;
    use crate::math::Vec3;

    fn at(z: f64, vz: f64) -> MarkerState {
        MarkerState {
            position: Vec3::new(0.0, 0.0, z),
            velocity: Vec3::new(0.0, 0.0, vz),
            ..MarkerState::default()
        }
    }

    /// Catches a stop that pulls, acts inside the gap, or ignores the preload.
    #[test]
    fn unilateral_with_gap() {
        let s = BumpStop {
            stiffness: 1e8,
            damping: 1e3,
            gap: 0.001,
        };
        let j = MarkerState::default();
        let eval = |i: &MarkerState| s.evaluate(&ElementInput::new(0.0, i, &j, &[]));
        assert_eq!(eval(&at(-0.0005, 0.0)).signal, 0.0); // inside the gap
        assert!((eval(&at(-0.002, 0.0)).signal - 1e5).abs() < 1e-6);
        assert_eq!(eval(&at(-0.0011, 20.0)).signal, 0.0); // separating fast: damping cannot pull
        let pre = BumpStop {
            stiffness: 1e6,
            damping: 0.0,
            gap: -0.01,
        };
        let i0 = at(0.0, 0.0);
        let out = pre.evaluate(&ElementInput::new(0.0, &i0, &j, &[]));
        assert!((out.signal - 1e4).abs() < 1e-9);
        assert!((out.force - Vec3::new(0.0, 0.0, 1e4)).norm() < 1e-9);
    }

    /// Catches energy/power bookkeeping errors of the contact.
    #[test]
    fn power_balance_in_contact() {
        let e = Element::BumpStop(BumpStop {
            stiffness: 1e6,
            damping: 100.0,
            gap: 0.0,
        });
        check_power_balance(
            &e,
            [
                Vec3::new(0.0, 0.0, -0.01),
                Vec3::zeros(),
                Vec3::new(0.0, 0.1, -0.2),
                Vec3::zeros(),
            ],
            [Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()],
            &[],
            1e-4,
        );
    }
}
