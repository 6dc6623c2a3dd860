//! Regularised Coulomb friction, 1-D and 2-D, load-sensitive (seed §2, eqs. 1–4).
//!
//! The seed's eq. (1) replaces the discontinuous Coulomb law by a smooth function of the
//! sliding velocity V:
//!
//! ```text
//! F = V·χ / √(1 + (V·χ/(N·μ))²)
//! ```
//!
//! It behaves like a viscous damper of coefficient χ at small V and saturates at ±μN.
//! The 2-D law (eqs. 2–4) applies eq. (1) to the magnitude V = |v| of the sliding
//! velocity in the contact plane and points the force against v. Eqs. (11)–(12) of the
//! seed drop the square inside the root (a typo): with it the force would grow without
//! bound as √V, so raildyn uses eq. (1) throughout (`docs/friction.md`).
//!
//! All functions return the force **acting on the sliding body** (opposing its velocity
//! relative to the surface). A normal load N ≤ 0 (lift-off) gives no force.

/// Resisting force magnitude law of seed eq. (1), evaluated as `a·L/√(L² + a²)` with
/// `a = χ|v|`, `L = μN` (the root by [`crate::math::norm2`]), which is exact and has no
/// division by a vanishing `L`.
#[inline]
fn saturate(a: f64, limit: f64) -> f64 {
    if limit <= 0.0 || a == 0.0 {
        return 0.0;
    }
    a * limit / crate::math::norm2(limit, a)
}

/// Parameters of a regularised Coulomb contact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrictionLaw {
    /// Kinetic friction coefficient μ [-].
    pub mu: f64,
    /// Initial slope χ of force against sliding velocity [N·s/m] (seed eq. 1).
    pub chi: f64,
}

impl FrictionLaw {
    /// 1-D friction force on the sliding body, seed eq. (1) with the sign opposing `v`.
    #[inline]
    pub fn force_1d(&self, v: f64, normal: f64) -> f64 {
        friction_force_1d(v, normal, self.mu, self.chi)
    }

    /// 2-D friction force on the sliding body, seed eqs. (1)–(4).
    #[inline]
    pub fn force_2d(&self, v: [f64; 2], normal: f64) -> [f64; 2] {
        friction_force_2d(v, normal, self.mu, self.chi)
    }
}

/// 1-D regularised Coulomb friction force on the sliding body (seed eq. 1, opposing `v`).
///
/// `v` sliding velocity [m/s], `normal` normal load N [N], `mu` μ [-], `chi` χ [N·s/m].
#[inline]
pub fn friction_force_1d(v: f64, normal: f64, mu: f64, chi: f64) -> f64 {
    let mag = saturate(chi * v.abs(), mu * normal);
    -mag * v.signum()
}

/// 2-D regularised Coulomb friction force on the sliding body (seed eqs. 1–4).
///
/// The magnitude follows eq. (1) with V = |v| (eq. 2); the direction is −v/|v| (eqs. 3–4).
/// Written as −v·χ/√(1 + (χ|v|/(μN))²), it is smooth through v = 0.
#[inline]
pub fn friction_force_2d(v: [f64; 2], normal: f64, mu: f64, chi: f64) -> [f64; 2] {
    let limit = mu * normal;
    let speed2 = v[0] * v[0] + v[1] * v[1];
    if limit <= 0.0 || (speed2 == 0.0 && v[0] == 0.0 && v[1] == 0.0) {
        return [0.0, 0.0];
    }
    // factor = χ / √(1 + (χ|v|/L)²) = χ·L/√(L² + χ²|v|²): one root, |v| itself unused
    let a2 = chi * chi * speed2;
    let l2 = limit * limit;
    let root2 = l2 + a2;
    let factor =
        if root2.is_finite() && l2 > f64::MIN_POSITIVE && (a2 > f64::MIN_POSITIVE || a2 == 0.0) {
            chi * limit / root2.sqrt()
        } else {
            // squares that overflow or underflow: the overflow-safe roots
            let speed = crate::math::norm2(v[0], v[1]);
            chi * limit / crate::math::norm2(limit, chi * speed)
        };
    [-factor * v[0], -factor * v[1]]
}

/// Power dissipated by a friction force `f` acting against sliding velocity `v` (≥ 0).
#[inline]
pub fn dissipated_power(f: [f64; 2], v: [f64; 2]) -> f64 {
    -(f[0] * v[0] + f[1] * v[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    const MU: f64 = 0.3;
    const CHI: f64 = 3.5e6;
    const N: f64 = 1.0e4;

    /// Catches a wrong regularisation: slope χ at the origin and ±μN far away (seed eq. 1 limits).
    #[test]
    fn limits_of_eq_1() {
        let h = 1e-12;
        let slope =
            -(friction_force_1d(h, N, MU, CHI) - friction_force_1d(-h, N, MU, CHI)) / (2.0 * h);
        assert_relative_eq!(slope, CHI, max_relative = 1e-9);
        assert_relative_eq!(
            friction_force_1d(1e3, N, MU, CHI),
            -MU * N,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            friction_force_1d(-1e3, N, MU, CHI),
            MU * N,
            max_relative = 1e-9
        );
        // exact value at the knee V·χ = μN: F = μN/√2
        let v_knee = MU * N / CHI;
        assert_relative_eq!(
            friction_force_1d(v_knee, N, MU, CHI),
            -MU * N / 2f64.sqrt(),
            max_relative = 1e-12
        );
    }

    /// Catches friction that pulls (tension) or pushes when the surfaces separate.
    #[test]
    fn no_force_without_normal_load() {
        assert_eq!(friction_force_1d(0.5, 0.0, MU, CHI), 0.0);
        assert_eq!(friction_force_1d(0.5, -100.0, MU, CHI), 0.0);
        assert_eq!(friction_force_2d([0.1, 0.2], -1.0, MU, CHI), [0.0, 0.0]);
        assert_eq!(friction_force_2d([0.0, 0.0], N, MU, CHI), [0.0, 0.0]);
    }

    /// Catches a 2-D law that differs from eq. (1) along an axis.
    #[test]
    fn two_d_reduces_to_one_d_along_axes() {
        for &v in &[1e-7, 1e-4, 0.01, 1.0] {
            let f = friction_force_2d([v, 0.0], N, MU, CHI);
            assert_relative_eq!(f[0], friction_force_1d(v, N, MU, CHI), max_relative = 1e-14);
            assert_eq!(f[1], 0.0);
            let g = friction_force_2d([0.0, -v], N, MU, CHI);
            assert_relative_eq!(
                g[1],
                friction_force_1d(-v, N, MU, CHI),
                max_relative = 1e-14
            );
        }
    }

    /// Catches a discontinuity at v = 0 (the reason for regularising at all).
    #[test]
    fn continuous_through_zero() {
        let eps = 1e-15;
        let a = friction_force_1d(eps, N, MU, CHI);
        let b = friction_force_1d(-eps, N, MU, CHI);
        assert!((a - b).abs() < 2.0 * CHI * eps * 1.0001);
    }

    proptest! {
        /// Catches a force that exceeds the Coulomb limit or does not oppose the sliding
        /// velocity, in any direction, for any load and velocity.
        #[test]
        fn bounded_and_opposing(vx in -10.0f64..10.0, vy in -10.0f64..10.0,
                                n in 0.0f64..1e6, mu in 0.0f64..1.0, chi in 1.0f64..1e8) {
            let f = friction_force_2d([vx, vy], n, mu, chi);
            let mag = f[0].hypot(f[1]);
            prop_assert!(mag <= mu * n * (1.0 + 1e-12) + 1e-300);
            prop_assert!(dissipated_power(f, [vx, vy]) >= 0.0);
            // anti-parallel: cross product zero
            prop_assert!((f[0] * vy - f[1] * vx).abs() <= 1e-9 * (mag * vx.hypot(vy)).max(1e-300));
            let f1 = friction_force_1d(vx, n, mu, chi);
            prop_assert!(f1.abs() <= mu * n * (1.0 + 1e-12));
            prop_assert!(f1 * vx <= 0.0);
        }

        /// Catches a one-root evaluation of eq. (1) that departs from the law written with
        /// |v| and an overflow-safe root (the form it replaced), at any magnitude of
        /// velocity, load and slope, including squares that overflow or underflow.
        #[test]
        fn one_root_form_equals_the_reference(vx in -1.0f64..1.0, vy in -1.0f64..1.0,
                                              ev in -200i32..200, n in 1e-3f64..1e6,
                                              en in -150i32..150, mu in 0.0f64..1.0,
                                              chi in 1.0f64..1e8) {
            let (v, n) = ([vx * 10f64.powi(ev), vy * 10f64.powi(ev)], n * 10f64.powi(en));
            let f = friction_force_2d(v, n, mu, chi);
            let speed = crate::math::norm2(v[0], v[1]);
            let limit = mu * n;
            let reference = if limit <= 0.0 || speed == 0.0 {
                [0.0, 0.0]
            } else {
                let k = chi * limit / crate::math::norm2(limit, chi * speed);
                [-k * v[0], -k * v[1]]
            };
            for (a, b) in f.iter().zip(&reference) {
                prop_assert!(a.is_finite());
                prop_assert!((a - b).abs() <= 1e-14 * b.abs() + 1e-300, "{a} vs {b}");
            }
        }

        /// Catches a law that is not monotone in the sliding speed.
        #[test]
        fn monotone_in_speed(v1 in 0.0f64..5.0, dv in 0.0f64..5.0, n in 1.0f64..1e5) {
            let a = friction_force_1d(v1, n, MU, CHI).abs();
            let b = friction_force_1d(v1 + dv, n, MU, CHI).abs();
            prop_assert!(b >= a * (1.0 - 1e-12));
        }
    }
}
