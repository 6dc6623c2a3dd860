//! A shear spring in series with 2-D regularised Coulomb friction: an element with
//! internal states (a friction element with memory).
//!
//! Models a sidebearer pad whose elastomer shears (stiffness K, seed Table 3.4:
//! K_y = 380 kN/m) before its face slides. Between marker `i` and the friction face on `j`
//! sits a massless slider at slip displacement s = (s_x, s_y) in marker `j`'s x–y plane
//! (the element's two states). With d the displacement of `i` relative to `j` in `j` axes
//! and e = d_xy − s the shear deflection, the spring force on `i` is −K·e. The slider's
//! balance K·e = φ(|ṡ|)·ṡ/|ṡ| + c_p·ṡ, with φ the regularised law of seed eq. (1),
//! φ(v) = χv/√(1 + (χv/L)²), L = μN, and c_p = 1e-6·χ a small viscous path in parallel
//! with the friction, gives the slip speed v = |ṡ| (along e) as the root of
//!
//! ```text
//! φ(v) + c_p·v = K·|e|
//! ```
//!
//! (solved by Newton's method from below, where it converges monotonically because the
//! left side is concave and increasing). The force rises with slope K (stick: v ≈ K|e|/χ
//! is small) until it reaches μN, where the slider runs and the force stays at the
//! friction limit. Without c_p the root would not exist beyond μN (a massless slider on a
//! saturating law), and the slip rate 1/√(1 − (K|e|/μN)²) would be singular, which no
//! finite-difference Jacobian resolves; with it the slip speed is a smooth function of the
//! deflection (dv/dF between 1/(χ + c_p) and 1/c_p) and the force can exceed μN only by
//! c_p·v (3.5 N·s/m × 0.05 m/s = 0.2 N for the Y25 sidebearer: 0.002 %). Energy ½K|e|²;
//! dissipated power K·e·ṡ ≥ 0 (friction plus the parallel path), so the element is
//! exactly passive.

use super::friction_surface::normal_load_from;
use super::spec::{BuildCx, ElementSpec, Quantity};
use super::{
    ElementInput, ElementOutput, ElementSinks, ForceElement, NormalLoad, Relative, SignalRef,
};
use crate::friction::FrictionLaw;
use crate::math::Vec3;

/// Viscous path in parallel with the friction, as a fraction of χ (module doc).
pub const PARALLEL_DAMPING_RATIO: f64 = 1e-6;

/// Slip speed v ≥ 0 with φ(v) + c·v = f (φ: seed eq. 1 with slope `chi`, limit `limit`).
#[inline]
fn slip_speed(f: f64, chi: f64, limit: f64, c: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    if limit <= 0.0 {
        return f / c;
    }
    // h(v) = φ(v) + c v − f is concave and increasing: from a point left of the root,
    // Newton's iterates rise monotonically to it
    let mut v = (f / (chi + c)).max((f - limit) / c);
    for _ in 0..60 {
        let a = chi * v / limit;
        let q = (1.0 + a * a).sqrt();
        let h = chi * v / q + c * v - f;
        let dh = chi / (q * q * q) + c;
        let dv = -h / dh;
        v += dv;
        if dv.abs() <= 4.0 * f64::EPSILON * v.abs() {
            break;
        }
    }
    v.max(0.0)
}

/// Shear spring K in series with load-sensitive 2-D friction (states: slip s_x, s_y).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionSpring {
    /// Shear stiffness K of the spring in series with the friction [N/m].
    pub stiffness: f64,
    /// μ and χ of the friction face.
    pub law: FrictionLaw,
    /// Source of the normal load.
    pub normal: NormalLoad,
}

/// Everything the element computes at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionSpringState {
    /// Shear deflection e = d − s, `j` axes [m].
    pub deflection: [f64; 2],
    /// Force on `i`, `j` axes [N].
    pub force: [f64; 2],
    /// Slip rate ṡ [m/s].
    pub slip_rate: [f64; 2],
    /// Normal load N [N].
    pub normal_load: f64,
}

impl FrictionSpring {
    /// Deflection, force and slip rate from the relative displacement `d` (j axes), the
    /// slip `s` and the normal load `n`.
    #[inline]
    pub fn state(&self, d: &Vec3, s: [f64; 2], n: f64) -> FrictionSpringState {
        let e = [d[0] - s[0], d[1] - s[1]];
        let k = self.stiffness;
        let limit = self.law.mu * n.max(0.0);
        let e_mag = crate::math::norm2(e[0], e[1]);
        let chi = self.law.chi;
        let v = slip_speed(k * e_mag, chi, limit, PARALLEL_DAMPING_RATIO * chi);
        // ṡ = v·e/|e|; near e = 0, v ≈ K|e|/(χ + c_p), so the ratio stays finite
        let rate = if e_mag > 0.0 {
            v / e_mag
        } else {
            k / (chi * (1.0 + PARALLEL_DAMPING_RATIO))
        };
        FrictionSpringState {
            deflection: e,
            force: [-k * e[0], -k * e[1]],
            slip_rate: [rate * e[0], rate * e[1]],
            normal_load: n,
        }
    }

    #[inline]
    fn compute(&self, input: &ElementInput<'_>) -> (ElementOutput, FrictionSpringState) {
        let rel = Relative::of(input.i, input.j);
        let s = match input.states {
            [sx, sy, ..] => [*sx, *sy],
            _ => [0.0, 0.0],
        };
        let st = self.state(&rel.d, s, self.normal.value(input.signals));
        let e = st.deflection;
        let loads = ElementOutput {
            force: input.j.axes * Vec3::new(st.force[0], st.force[1], 0.0),
            point: input.i.position,
            signal: crate::math::norm2(st.force[0], st.force[1]),
            power_loss: -(st.force[0] * st.slip_rate[0] + st.force[1] * st.slip_rate[1]),
            energy: 0.5 * self.stiffness * (e[0] * e[0] + e[1] * e[1]),
            ..ElementOutput::default()
        };
        (loads, st)
    }
}

impl ForceElement for FrictionSpring {
    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        self.compute(input).0
    }

    #[inline]
    fn evaluate_into(
        &self,
        input: &ElementInput<'_>,
        sinks: &mut ElementSinks<'_>,
    ) -> ElementOutput {
        let (loads, st) = self.compute(input);
        sinks
            .signals
            .copy_from_slice(&[st.normal_load, st.force[0], st.force[1]]);
        sinks.state_rates.copy_from_slice(&st.slip_rate);
        loads
    }

    fn signal_names(&self) -> &'static [&'static str] {
        FrictionSpringSpec::SIGNALS
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["slip_x", "slip_y"]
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
    /// `[[friction_spring]]`: shear spring in series with 2-D regularised Coulomb friction
    /// in the element x–y plane (a sidebearer pad's compliance; two internal states).
    FrictionSpringSpec, FrictionSpringType {
        /// Shear stiffness in series with the friction [N/m] (Y25 sidebearer: 380 kN/m).
        stiffness: f64,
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

impl ElementSpec for FrictionSpringSpec {
    const SIGNALS: &'static [&'static str] = &["force", "normal_load", "force_x", "force_y"];
    fn build(p: &FrictionSpringType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        let k = cx.require("stiffness", &p.stiffness);
        let (mu, chi) = (cx.require("mu", &p.mu), cx.require("chi", &p.chi));
        let normal = normal_load_from(cx, &p.normal_element, p.normal_scale, p.normal_force);
        let stiffness = cx.positive("stiffness", k?, Quantity::Stiffness);
        let law = FrictionLaw {
            mu: cx.quantity("mu", mu?, Quantity::FrictionCoefficient),
            chi: cx.positive("chi", chi?, Quantity::FrictionSlope),
        };
        Some(super::Element::FrictionSpring(FrictionSpring {
            stiffness,
            law,
            normal: normal?,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pad() -> FrictionSpring {
        FrictionSpring {
            stiffness: 3.8e5,
            law: FrictionLaw {
                mu: 0.4,
                chi: 3.5e6,
            },
            normal: NormalLoad::Constant(2.0e4),
        }
    }

    /// Catches a slip law that does not invert seed eq. (1): in steady sliding at speed v
    /// (ṡ = v along e) the spring force must equal the friction force φ(v) + c_p·v.
    #[test]
    fn slip_rate_inverts_the_friction_law() {
        let p = pad();
        let limit = 0.4 * 2.0e4;
        for &v in &[1e-5, 1e-3, 1e-2, 0.1] {
            let phi = p.law.force_1d(-v, 2.0e4) + PARALLEL_DAMPING_RATIO * p.law.chi * v;
            // deflection whose spring force is φ(v)
            let e = phi / p.stiffness;
            let st = p.state(&Vec3::new(e, 0.0, 0.0), [0.0, 0.0], 2.0e4);
            assert!(
                (st.slip_rate[0] - v).abs() <= 1e-9 * v.max(1e-6) + 1e-12,
                "v = {v}: slip rate {} (phi {phi}, limit {limit})",
                st.slip_rate[0]
            );
        }
    }

    /// Catches an element that gains energy: the loads' power equals −dE/dt − loss with the
    /// states moving at their computed rate.
    #[test]
    fn passive_with_its_states() {
        let p = pad();
        let d = Vec3::new(0.004, -0.003, 0.0);
        let s = [0.001, 0.0005];
        let st = p.state(&d, s, 2.0e4);
        let ddot = [0.02, 0.01];
        let e = st.deflection;
        let de_dt =
            p.stiffness * (e[0] * (ddot[0] - st.slip_rate[0]) + e[1] * (ddot[1] - st.slip_rate[1]));
        let power_loads = st.force[0] * ddot[0] + st.force[1] * ddot[1];
        let loss = -(st.force[0] * st.slip_rate[0] + st.force[1] * st.slip_rate[1]);
        assert!(loss >= 0.0);
        assert!((power_loads - (-de_dt - loss)).abs() < 1e-9 * power_loads.abs().max(1.0));
    }
}
