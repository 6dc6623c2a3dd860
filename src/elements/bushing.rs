//! Linear 6-axis spring–damper (bushing) between two markers.
//!
//! Translational deflection d and its rate are measured in marker `j` axes: force on `i`
//! is −R_j (K d + C ḋ − F₀), with ḋ the exact rate of d in the rotating `j` frame.
//!
//! Rotation: with A = R_jᵀR_i the relative rotation, the deflection is
//! θ = ½ vee(A − Aᵀ) (= sin ϑ·axis, [`crate::math::orientation_error`] in `j` axes) and the
//! energy ½θᵀK_rθ. Since θ̇ = ½(tr A·I − Aᵀ)·Ω (Ω: relative angular velocity in `i` axes),
//! the work-conjugate couple on `i` is τ = −R_i·½(tr A·I − A)·K_rθ; it reduces to −K_rθ
//! for small angles and keeps the bushing exactly conservative for any rotation below
//! 90°, also when the reference body spins. Rotational damping acts on ω_i − ω_j.

use super::spec::{BuildCx, ElementSpec, Quantity};
use super::{ElementInput, ElementOutput, ForceElement, Relative};
use crate::math::{orientation_error, Mat3, Vec3};

/// Linear bushing: diagonal stiffness and damping in marker `j` axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Bushing {
    /// Translational stiffness [kx, ky, kz] [N/m].
    pub stiffness: Vec3,
    /// Translational damping [cx, cy, cz] [N·s/m].
    pub damping: Vec3,
    /// Rotational stiffness about x, y, z [N·m/rad].
    pub rot_stiffness: Vec3,
    /// Rotational damping about x, y, z [N·m·s/rad].
    pub rot_damping: Vec3,
    /// Preload: force on `i` at zero deflection, in `j` axes [N].
    pub preload: Vec3,
}

impl Bushing {
    /// A translational spring–damper with no rotational stiffness and no preload.
    pub fn translational(stiffness: Vec3, damping: Vec3) -> Self {
        Self {
            stiffness,
            damping,
            rot_stiffness: Vec3::zeros(),
            rot_damping: Vec3::zeros(),
            preload: Vec3::zeros(),
        }
    }
}

impl ForceElement for Bushing {
    /// Relative marker kinematics only (checked in the tests below).
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        let rel = Relative::of(input.i, input.j);
        let rj = input.j.axes;
        let elastic = self.stiffness.component_mul(&rel.d);
        let viscous = self.damping.component_mul(&rel.v);
        let f_local = self.preload - elastic - viscous;
        let theta = rj.transpose() * orientation_error(&input.i.axes, &rj);
        let a = rj.transpose() * input.i.axes;
        let w_rel = rj.transpose() * (input.i.omega - input.j.omega);
        let t_el = self.rot_stiffness.component_mul(&theta);
        let t_vis = self.rot_damping.component_mul(&w_rel);
        // conjugate map ½(tr A·I − A) takes the j-axes moment to i axes
        let g_t = 0.5 * (Mat3::identity() * a.trace() - a);
        let torque = -(input.i.axes * (g_t * t_el)) - rj * t_vis;
        ElementOutput {
            force: rj * f_local,
            torque,
            point: input.i.position,
            signal: f_local[2],
            power_loss: viscous.dot(&rel.v) + t_vis.dot(&w_rel),
            energy: 0.5 * elastic.dot(&rel.d) - self.preload.dot(&rel.d) + 0.5 * t_el.dot(&theta),
        }
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[bushing]]`: linear 6-axis spring–damper in the element axes.
    BushingSpec, BushingType {
        /// [kx, ky, kz] [N/m].
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_arr3")]
        stiffness: [f64; 3],
        /// [cx, cy, cz] [N·s/m].
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_arr3")]
        damping: [f64; 3],
        /// Rotational stiffness [N·m/rad].
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_arr3")]
        rot_stiffness: [f64; 3],
        /// Rotational damping [N·m·s/rad].
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_arr3")]
        rot_damping: [f64; 3],
        /// Force on `i` at zero deflection, element axes [N].
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_arr3")]
        preload: [f64; 3],
    }
);

impl ElementSpec for BushingSpec {
    const SIGNALS: &'static [&'static str] = &["force_z"];
    fn build(p: &BushingType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        use Quantity::*;
        let stiffness = cx.require("stiffness", &p.stiffness)?;
        let zero = [0.0; 3];
        Some(super::Element::Bushing(Bushing {
            stiffness: cx.vec3("stiffness", stiffness, Stiffness),
            damping: cx.vec3("damping", p.damping.unwrap_or(zero), Damping),
            rot_stiffness: cx.vec3(
                "rot_stiffness",
                p.rot_stiffness.unwrap_or(zero),
                RotStiffness,
            ),
            rot_damping: cx.vec3("rot_damping", p.rot_damping.unwrap_or(zero), RotDamping),
            preload: cx.vec3("preload", p.preload.unwrap_or(zero), Force),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;
    use crate::bodies::MarkerState;

    /// Catches a force that is not −K·d in the reference frame, or a sign slip in damping.
    #[test]
    fn static_and_viscous_force() {
        let b = Bushing::translational(Vec3::new(1.0, 2.0, 3.0), Vec3::new(10.0, 20.0, 30.0));
        let j = MarkerState::default();
        let i = MarkerState {
            position: Vec3::new(0.1, 0.2, 0.3),
            velocity: Vec3::new(0.0, 0.0, 1.0),
            ..MarkerState::default()
        };
        let out = b.evaluate(&ElementInput::new(0.0, &i, &j, &[]));
        assert!((out.force - Vec3::new(-0.1, -0.4, -0.9 - 30.0)).norm() < 1e-12);
        assert!((out.power_loss - 30.0).abs() < 1e-12);
    }

    /// Catches a couple that is not work-conjugate to the stored energy: exact power balance
    /// with a large relative rotation (0.6 rad) while the reference body spins.
    #[test]
    fn power_balance_large_rotation_spinning_reference() {
        let b = Element::Bushing(Bushing {
            stiffness: Vec3::new(1e5, 2e5, 3e5),
            damping: Vec3::zeros(),
            rot_stiffness: Vec3::new(1e3, 5e3, 2e3),
            rot_damping: Vec3::zeros(),
            preload: Vec3::zeros(),
        });
        check_power_balance(
            &b,
            [
                Vec3::new(0.01, -0.02, 0.03),
                Vec3::new(0.4, -0.3, 0.35),
                Vec3::new(0.3, -0.2, 0.1),
                Vec3::new(0.7, -0.2, 0.4),
            ],
            [
                Vec3::new(0.0, 0.1, 0.0),
                Vec3::new(0.1, 0.0, -0.2),
                Vec3::new(0.05, 0.0, 0.0),
                Vec3::new(-0.5, 0.9, 0.3),
            ],
            &[],
            1e-6,
        );
    }

    /// Catches inconsistent energy and power bookkeeping (used by the energy-balance tests).
    #[test]
    fn power_balance_with_rotation() {
        let b = Element::Bushing(Bushing {
            stiffness: Vec3::new(1e5, 2e5, 3e5),
            damping: Vec3::new(100.0, 200.0, 300.0),
            rot_stiffness: Vec3::new(1e3, 2e3, 3e3),
            rot_damping: Vec3::new(1.0, 2.0, 3.0),
            preload: Vec3::new(0.0, 0.0, 50.0),
        });
        check_power_balance(
            &b,
            [
                Vec3::new(0.01, -0.02, 0.03),
                Vec3::new(0.001, 0.002, -0.001),
                Vec3::new(0.3, -0.2, 0.1),
                Vec3::new(0.01, 0.02, -0.03),
            ],
            [
                Vec3::zeros(),
                Vec3::zeros(),
                Vec3::new(0.05, 0.0, 0.0),
                Vec3::zeros(),
            ],
            &[],
            1e-3,
        );
    }
}
