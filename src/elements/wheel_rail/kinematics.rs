//! The wheelset seen from the local track: pose, absolute velocities and the contact
//! kinematics shared by every contact level (`docs/wheel-rail.md` §5).
//!
//! The wheelset body is described relative to the vehicle's track frame (as every body of
//! a run on track). Its pitch is not the wheel's rotation: the nominal spin Ω₀ = V/r₀ is
//! added here, and the body's own pitch rate is the spin *perturbation* (so markers on the
//! wheelset keep their orientation and the axle boxes see no wheel rotation).

use crate::math::{Mat3, Vec3};
use crate::track::run::{LocalTrack, TrackView};

/// The wheelset relative to the local track frame under its centre.
#[derive(Debug, Clone, Copy)]
pub struct WheelsetPose {
    /// Distance s of the local track frame [m].
    pub s: f64,
    /// Centre position, local track axes [m] (y: lateral, z: height above rail level).
    pub centre: Vec3,
    /// Rotation wheelset → local track axes.
    pub rotation: Mat3,
    /// Absolute velocity of the centre, local track axes [m/s].
    pub velocity: Vec3,
    /// Absolute angular velocity including the nominal spin, local track axes [rad/s].
    pub omega: Vec3,
    /// Absolute angular velocity of the (non-spinning) wheelset body, local axes [rad/s].
    pub omega_body: Vec3,
    /// Roll angle relative to the track plane [rad], positive lifting the left wheel.
    pub roll: f64,
    /// Yaw angle relative to the track tangent [rad].
    pub yaw: f64,
    /// Speed of the track frame V [m/s].
    pub speed: f64,
    /// dV/dt [m/s²].
    pub acceleration: f64,
    /// The local track frame (rotation local → vehicle frame, for the output loads).
    pub local: LocalTrack,
}

impl WheelsetPose {
    /// Pose of the wheelset whose centre marker has position `r`, axes `axes`, velocity
    /// `v_rel` and angular velocity `w_rel` (all relative to the vehicle frame, its axes),
    /// with nominal spin Ω₀ = V/`r0` about the axle.
    pub fn new(
        view: &TrackView<'_>,
        r: &Vec3,
        axes: &Mat3,
        v_rel: &Vec3,
        w_rel: &Vec3,
        r0: f64,
    ) -> Self {
        let f = view.frame;
        let local = view.local_at(r);
        let to_local = local.rotation.transpose();
        let centre = to_local * (r - local.origin);
        let rotation = to_local * axes;
        // Absolute velocity: origin (V along its x) + ω_f × r + relative velocity.
        let v_abs = Vec3::new(f.speed, 0.0, 0.0) + f.angular_velocity.cross(r) + v_rel;
        let w_body = f.angular_velocity + w_rel;
        let axle = axes.column(1).into_owned();
        let w_abs = w_body + axle * (f.speed / r0);
        let roll = rotation[(2, 1)].clamp(-1.0, 1.0).asin();
        let yaw = (-rotation[(0, 1)]).atan2(rotation[(1, 1)]);
        Self {
            s: local.state.s,
            centre,
            rotation,
            velocity: to_local * v_abs,
            omega: to_local * w_abs,
            omega_body: to_local * w_body,
            roll,
            yaw,
            speed: f.speed,
            acceleration: f.acceleration,
            local,
        }
    }

    /// Axle direction (wheelset y axis), local track axes.
    pub fn axle(&self) -> Vec3 {
        self.rotation.column(1).into_owned()
    }

    /// Unit vector perpendicular to the axle, in the plane of the axle and the track
    /// normal, pointing down (from the axle to the wheel's lowest point).
    pub fn down(&self) -> Vec3 {
        let a = self.axle();
        let d = -Vec3::z() + a * a.z;
        let n = d.norm();
        if n > 0.0 {
            d / n
        } else {
            -Vec3::z()
        }
    }

    /// Absolute velocity of the wheel material at point `p` (local axes, absolute position).
    pub fn material_velocity(&self, p: &Vec3) -> Vec3 {
        self.velocity + self.omega.cross(&(p - self.centre))
    }
}

/// Orthonormal contact frame of a patch on wheel `sign` (+1 left, −1 right) with contact
/// angle δ (positive leaning toward the track centre): t_x along the track, t_y lateral in
/// the contact plane, n the normal pointing from the rail into the wheel.
#[derive(Debug, Clone, Copy)]
pub struct ContactAxes {
    /// Longitudinal tangent.
    pub tx: Vec3,
    /// Lateral tangent.
    pub ty: Vec3,
    /// Normal (rail → wheel).
    pub n: Vec3,
}

impl ContactAxes {
    /// Axes for contact angle `delta` on side `sign`: n = (0, −σ sin δ, cos δ), t_y = (0, cos δ, σ sin δ).
    #[inline]
    pub fn new(sign: f64, delta: f64) -> Self {
        let (s, c) = delta.sin_cos();
        Self {
            tx: Vec3::x(),
            ty: Vec3::new(0.0, c, sign * s),
            n: Vec3::new(0.0, -sign * s, c),
        }
    }
}
