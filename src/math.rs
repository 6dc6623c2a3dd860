//! Small 3-D kinematics helpers: Cardan angles, rotation errors.
//!
//! Orientation of a body is given by Cardan angles in the sequence **yaw ψ (z), roll φ
//! (x'), pitch θ (y'')**: `R = Rz(ψ)·Rx(φ)·Ry(θ)` maps body axes to world axes. The
//! sequence is singular only at roll φ = ±90°, which a railway vehicle never reaches,
//! while a wheelset may spin (pitch) without limit.

use nalgebra::{Matrix3, Vector3};

/// 3-vector of f64.
pub type Vec3 = Vector3<f64>;
/// 3×3 matrix of f64.
pub type Mat3 = Matrix3<f64>;

/// Sines and cosines of the roll φ and pitch θ of Cardan angles `[φ, θ, ψ]`:
/// `[sin φ, cos φ, sin θ, cos θ]`, the terms [`cardan_rates_from`] needs.
pub type CardanTrig = [f64; 4];

/// Rotation matrix body→world from Cardan angles `[φ roll, θ pitch, ψ yaw]` (z-x-y sequence).
pub fn rotation_from_cardan(angles: &Vec3) -> Mat3 {
    rotation_and_trig_from_cardan(angles).0
}

/// [`rotation_from_cardan`] with the roll and pitch sines and cosines it computed, so
/// that the angle rates of the same state ([`cardan_rates_from`]) need no trigonometry.
#[inline]
pub fn rotation_and_trig_from_cardan(angles: &Vec3) -> (Mat3, CardanTrig) {
    let (sf, cf) = angles[0].sin_cos();
    let (st, ct) = angles[1].sin_cos();
    let (sp, cp) = angles[2].sin_cos();
    // Rz(ψ)·Rx(φ)·Ry(θ), written out.
    let r = Mat3::new(
        cp * ct - sp * sf * st,
        -sp * cf,
        cp * st + sp * sf * ct,
        sp * ct + cp * sf * st,
        cp * cf,
        sp * st - cp * sf * ct,
        -cf * st,
        sf,
        cf * ct,
    );
    (r, [sf, cf, st, ct])
}

/// Cardan angles `[φ, θ, ψ]` of a rotation matrix (inverse of [`rotation_from_cardan`]).
pub fn cardan_from_rotation(r: &Mat3) -> Vec3 {
    let phi = r[(2, 1)].clamp(-1.0, 1.0).asin();
    let theta = (-r[(2, 0)]).atan2(r[(2, 2)]);
    let psi = (-r[(0, 1)]).atan2(r[(1, 1)]);
    Vec3::new(phi, theta, psi)
}

/// Cardan angle rates from the body-frame angular velocity ω (inverse kinematic relation).
///
/// With ω_body = (cθ φ̇ − sθ cφ ψ̇, θ̇ + sφ ψ̇, sθ φ̇ + cθ cφ ψ̇):
/// φ̇ = cθ ωx + sθ ωz, ψ̇ = (cθ ωz − sθ ωx)/cφ, θ̇ = ωy − sφ ψ̇.
pub fn cardan_rates(angles: &Vec3, omega_body: &Vec3) -> Vec3 {
    let (sf, cf) = angles[0].sin_cos();
    let (st, ct) = angles[1].sin_cos();
    cardan_rates_from(&[sf, cf, st, ct], omega_body)
}

/// [`cardan_rates`] from the angles' sines and cosines ([`rotation_and_trig_from_cardan`]).
#[inline]
pub fn cardan_rates_from(trig: &CardanTrig, omega_body: &Vec3) -> Vec3 {
    let [sf, cf, st, ct] = *trig;
    let phi_dot = ct * omega_body[0] + st * omega_body[2];
    let psi_dot = (ct * omega_body[2] - st * omega_body[0]) / cf;
    let theta_dot = omega_body[1] - sf * psi_dot;
    Vec3::new(phi_dot, theta_dot, psi_dot)
}

/// Body-frame angular velocity from Cardan angle rates (forward kinematic relation).
pub fn omega_from_rates(angles: &Vec3, rates: &Vec3) -> Vec3 {
    let (sf, cf) = angles[0].sin_cos();
    let (st, ct) = angles[1].sin_cos();
    Vec3::new(
        ct * rates[0] - st * cf * rates[2],
        rates[1] + sf * rates[2],
        st * rates[0] + ct * cf * rates[2],
    )
}

/// Orientation error of frame `i` relative to frame `j`, ½ Σₖ eₖʲ × eₖⁱ (world axes).
///
/// Equals sin θ · axis for a single rotation θ about `axis`, so it is the rotation
/// vector for small angles and vanishes only when the frames are aligned (|θ| < π).
pub fn orientation_error(r_i: &Mat3, r_j: &Mat3) -> Vec3 {
    let mut e = Vec3::zeros();
    for k in 0..3 {
        e += r_j.column(k).cross(&r_i.column(k));
    }
    0.5 * e
}

/// A right-handed orthonormal frame (columns x, y, z) whose z axis is `z` and whose x axis
/// is as close as possible to `x_hint`. Returns `None` when `z` is zero or parallel to the hint
/// and no fallback works.
pub fn frame_from_axes(z: &Vec3, x_hint: Option<&Vec3>) -> Option<Mat3> {
    let zn = z.try_normalize(1e-12)?;
    let candidates = [
        x_hint.copied().unwrap_or_else(Vec3::x),
        Vec3::x(),
        Vec3::y(),
    ];
    for h in candidates.iter() {
        let x = h - zn * zn.dot(h);
        if let Some(xn) = x.try_normalize(1e-9) {
            let y = zn.cross(&xn);
            return Some(Mat3::from_columns(&[xn, y, zn]));
        }
    }
    None
}

/// √(x² + y²) at the cost of a root (glibc's overflow-safe `hypot` costs several times
/// more, and the creep laws call it on every evaluation); where the squares
/// would overflow or underflow it falls back to [`f64::hypot`], so it is as safe.
#[inline]
pub fn norm2(x: f64, y: f64) -> f64 {
    let s = x * x + y * y;
    if s.is_finite() && s > f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        x.hypot(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn rx(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Mat3 {
        let (s, c) = a.sin_cos();
        Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Catches a wrong sequence or sign in the written-out product.
    #[test]
    fn rotation_is_z_x_y_product_and_inverts() {
        let a = Vec3::new(0.3, -1.2, 2.5);
        let r = rotation_from_cardan(&a);
        assert_relative_eq!(r, rz(a[2]) * rx(a[0]) * ry(a[1]), epsilon = 1e-14);
        assert_relative_eq!(r.transpose() * r, Mat3::identity(), epsilon = 1e-14);
        assert_relative_eq!(cardan_from_rotation(&r), a, epsilon = 1e-12);
    }

    /// Catches a wrong angular-velocity relation: differentiate R numerically and
    /// compare skew(ω_body) = Rᵀ Ṙ with the analytic map, and check the inverse map.
    #[test]
    fn angular_velocity_matches_numerical_derivative() {
        let a = Vec3::new(0.2, 0.7, -0.4);
        let rates = Vec3::new(0.3, -1.1, 0.8);
        let h = 1e-6;
        let rp = rotation_from_cardan(&(a + rates * h));
        let rm = rotation_from_cardan(&(a - rates * h));
        let rdot = (rp - rm) / (2.0 * h);
        let w = rotation_from_cardan(&a).transpose() * rdot;
        let omega_num = Vec3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let omega = omega_from_rates(&a, &rates);
        assert_relative_eq!(omega, omega_num, epsilon = 1e-8);
        assert_relative_eq!(cardan_rates(&a, &omega), rates, epsilon = 1e-12);
    }

    /// Catches a sign error in the orientation error used by joints and bushings.
    #[test]
    fn orientation_error_is_rotation_vector_for_small_angles() {
        let r_j = rotation_from_cardan(&Vec3::new(0.1, 0.2, 0.3));
        let small = 1e-4;
        let r_i = r_j * rx(small);
        let e = orientation_error(&r_i, &r_j);
        assert_relative_eq!(e, r_j.column(0) * small, epsilon = 1e-10);
    }

    /// Catches a non-orthonormal or left-handed frame construction.
    #[test]
    fn frame_from_axes_is_orthonormal() {
        let f = frame_from_axes(&Vec3::new(0.0, 0.3, 1.0), Some(&Vec3::x())).unwrap();
        assert_relative_eq!(f.transpose() * f, Mat3::identity(), epsilon = 1e-14);
        assert_relative_eq!(f.determinant(), 1.0, epsilon = 1e-14);
        assert!(frame_from_axes(&Vec3::zeros(), None).is_none());
        // hint parallel to z falls back to another axis
        assert!(frame_from_axes(&Vec3::x(), Some(&Vec3::x())).is_some());
    }

    /// Catches a norm that loses hypot's range or accuracy: equal to hypot within 2 ulp on
    /// ordinary magnitudes, and right where the squares overflow or underflow.
    #[test]
    fn norm2_matches_hypot_over_the_whole_range() {
        for (x, y) in [
            (3.0, 4.0),
            (1e-3, 2e-4),
            (-7.5e5, 3.2e4),
            (0.0, 0.0),
            (0.0, -2.5),
            (1e200, 1e200),
            (1e-200, 3e-200),
            (f64::MAX, 1.0),
        ] {
            let (a, b) = (norm2(x, y), x.hypot(y));
            assert!(
                (a - b).abs() <= 2.0 * f64::EPSILON * b,
                "{x} {y}: {a} vs {b}"
            );
        }
        assert!(norm2(f64::NAN, 1.0).is_nan());
        assert_eq!(norm2(f64::INFINITY, 1.0), f64::INFINITY);
    }
}
