//! The part of the Jacobian that belongs to a body alone: the derivatives of its state
//! rates by its own state with the loads on it held fixed, in closed form.
//!
//! With the force F and the moment M about the body's base position x⁰ held fixed, the
//! rates of [`crate::system::System::rhs_into`] are (docs/track.md §4 for the frame terms)
//!
//! * ẋ = v, φ̇ = E(φ)·ω (Cardan rates of the body angular velocity ω),
//! * v̇ = F/m + g − (a_O + α×x + w×(w×x) + 2w×v),
//! * ω̇ = J⁻¹(Rᵀ(M − (x − x⁰)×F) − Ω×JΩ) + ω×Rᵀw − Rᵀα, with Ω = ω + Rᵀw,
//!
//! where w and α are the track frame's angular velocity and acceleration (zero off track).
//! R = Rz(ψ)·Rx(φ)·Ry(θ) gives ∂R/∂φₖ = [aₖ]×·R ([`cardan_axes`]).

use nalgebra::SMatrix;

use crate::bodies::BodyState;
use crate::math::{Mat3, Vec3};
use crate::track::frame::TrackFrameState;

/// ∂(q̇, u̇)/∂(x, φ, v, ω) of one body: rows ẋ, φ̇, v̇, ω̇; columns x, φ, v, ω.
pub(super) type OwnBlock = SMatrix<f64, 12, 12>;

/// What the Jacobian needs of a body's orientation, read off its rotation matrix (no
/// trigonometry): R = Rz(ψ)Rx(φ)Ry(θ) has R₂₁ = sin φ, R₀₁ = −sin ψ cos φ,
/// R₁₁ = cos ψ cos φ, R₂₀ = −cos φ sin θ, R₂₂ = cos φ cos θ.
#[derive(Debug, Clone, Copy)]
pub(super) struct Orientation {
    /// sin φ, cos φ (roll).
    pub sf: f64,
    pub cf: f64,
    /// sin θ, cos θ (pitch).
    pub st: f64,
    pub ct: f64,
    /// The world axes aₖ of the Cardan angles [φ, θ, ψ] (columns): a small change δφ of
    /// the angles rotates the body by Σ aₖ·δφₖ (world axes), since ∂R/∂φₖ = [aₖ]×·R;
    /// a₀ = Rz(ψ)·x, a₁ = R·y, a₂ = z.
    pub axes: Mat3,
    /// Its inverse: the Cardan increments of a small world rotation.
    pub axes_inv: Mat3,
}

impl Orientation {
    /// From the rotation matrix of a body at |φ| < 90°.
    pub(super) fn of(r: &Mat3) -> Self {
        let sf = r[(2, 1)];
        let cf = r[(0, 1)].hypot(r[(1, 1)]);
        let (sp, cp) = (-r[(0, 1)] / cf, r[(1, 1)] / cf);
        let axes = Mat3::new(cp, r[(0, 1)], 0.0, sp, r[(1, 1)], 0.0, 0.0, sf, 1.0);
        Self {
            sf,
            cf,
            st: -r[(2, 0)] / cf,
            ct: r[(2, 2)] / cf,
            axes,
            axes_inv: axes
                .try_inverse()
                .unwrap_or_else(|| Mat3::from_element(f64::NAN)),
        }
    }
}

/// Mass properties and loads of the body whose own block is wanted.
pub(super) struct BodyLoads<'a> {
    /// Inertia tensor, body axes [kg·m²].
    pub inertia: &'a Mat3,
    /// Its inverse.
    pub inv_inertia: &'a Mat3,
    /// Total force on the body (world or frame axes) [N].
    pub force: Vec3,
    /// Total moment about the centre of gravity (world or frame axes) [N·m].
    pub torque: Vec3,
}

/// The own block of a body at state `st` with orientation `o` (module doc).
pub(super) fn own_block(
    body: &BodyLoads<'_>,
    o: &Orientation,
    st: &BodyState,
    frame: Option<&TrackFrameState>,
) -> OwnBlock {
    let mut d = OwnBlock::zeros();
    let w = st.omega_body;
    // ẋ = v
    for k in 0..3 {
        d[(k, 6 + k)] = 1.0;
    }
    // φ̇ = E(φ)·ω (math::cardan_rates), rows in the order (φ̇, θ̇, ψ̇): linear in ω, in
    // the angles through φ and θ only
    let (sf, cf, st_, ct) = (o.sf, o.cf, o.st, o.ct);
    let e = Mat3::new(
        ct,
        0.0,
        st_,
        sf * st_ / cf,
        1.0,
        -sf * ct / cf,
        -st_ / cf,
        0.0,
        ct / cf,
    );
    d.fixed_view_mut::<3, 3>(3, 9).copy_from(&e);
    let psi_dot = (ct * w[2] - st_ * w[0]) / cf;
    d[(4, 3)] = -psi_dot / cf;
    d[(5, 3)] = psi_dot * sf / cf;
    let dpsi_dtheta = (-st_ * w[2] - ct * w[0]) / cf;
    d[(3, 4)] = -st_ * w[0] + ct * w[2];
    d[(4, 4)] = -sf * dpsi_dtheta;
    d[(5, 4)] = dpsi_dtheta;
    // v̇: the frame's transport and Coriolis terms
    let rt = st.rotation.transpose();
    let (wf, omega_f, alpha_f) = match frame {
        Some(f) => {
            let wx = f.angular_velocity.cross_matrix();
            let dx = -(f.angular_acceleration.cross_matrix() + wx * wx);
            d.fixed_view_mut::<3, 3>(6, 0).copy_from(&dx);
            d.fixed_view_mut::<3, 3>(6, 6).copy_from(&(-2.0 * wx));
            (
                rt * f.angular_velocity,
                f.angular_velocity,
                f.angular_acceleration,
            )
        }
        None => (Vec3::zeros(), Vec3::zeros(), Vec3::zeros()),
    };
    // ω̇ by x: the moment about the moving centre, M − (x − x⁰)×F
    let jinv = body.inv_inertia;
    let dx = jinv * rt * body.force.cross_matrix();
    d.fixed_view_mut::<3, 3>(9, 0).copy_from(&dx);
    // ω̇ by the angles: every Rᵀ·z changes by −Rᵀ(aₖ × z)
    let big = w + wf;
    let jb = body.inertia * big;
    for k in 0..3 {
        let a = o.axes.column(k).into_owned();
        let du = |z: &Vec3| -(rt * a.cross(z));
        let dwf = du(&omega_f);
        let dgyro = dwf.cross(&jb) + big.cross(&(body.inertia * dwf));
        let col = jinv * (du(&body.torque) - dgyro) + w.cross(&dwf) - du(&alpha_f);
        d.fixed_view_mut::<3, 1>(9, 3 + k).copy_from(&col);
    }
    // ω̇ by ω: gyroscopic and frame-rate terms
    for k in 0..3 {
        let e = Vec3::ith(k, 1.0);
        let col = -(jinv * (e.cross(&jb) + big.cross(&(body.inertia * e)))) + e.cross(&wf);
        d.fixed_view_mut::<3, 1>(9, 9 + k).copy_from(&col);
    }
    d
}
