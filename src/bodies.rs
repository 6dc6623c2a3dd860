//! Rigid bodies and markers (points with axes fixed to a body or to the ground).
//!
//! Frame convention (see the crate doc): x running direction, y left, z up. A body's
//! state is its centre-of-gravity position, its Cardan angles (z-x-y sequence, see
//! [`crate::math`]), the velocity of its centre of gravity (world axes) and its angular
//! velocity (body axes). Markers are given at assembly in world coordinates of the design
//! configuration and stored relative to their body.

use crate::math::{rotation_and_trig_from_cardan, CardanTrig, Mat3, Vec3};

/// Index of a rigid body in a [`crate::system::System`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// Index of a marker in a [`crate::system::System`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MarkerId(pub usize);

/// A rigid body: mass, inertia about its centre of gravity, design position and orientation.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Name, for messages and report labels.
    pub name: String,
    /// Mass [kg].
    pub mass: f64,
    /// Inertia tensor about the centre of gravity in body axes [kg·m²].
    pub inertia: Mat3,
    /// Design position of the centre of gravity (world) [m].
    pub position: Vec3,
    /// Design Cardan angles [φ, θ, ψ] [rad].
    pub angles: Vec3,
    /// Initial velocity of the centre of gravity (world) [m/s].
    pub velocity: Vec3,
    /// Initial angular velocity (body axes) [rad/s].
    pub angular_velocity: Vec3,
}

impl RigidBody {
    /// A body at rest at `position` with principal inertias `[Ixx, Iyy, Izz]`.
    pub fn new(
        name: impl Into<String>,
        mass: f64,
        principal_inertia: [f64; 3],
        position: Vec3,
    ) -> Self {
        Self {
            name: name.into(),
            mass,
            inertia: Mat3::from_diagonal(&Vec3::from(principal_inertia)),
            position,
            angles: Vec3::zeros(),
            velocity: Vec3::zeros(),
            angular_velocity: Vec3::zeros(),
        }
    }

    /// Why this body's mass properties are not physical, if they are not.
    pub fn mass_properties_problem(&self) -> Option<String> {
        if !self.mass.is_finite() || self.mass <= 0.0 {
            return Some(format!(
                "mass must be positive and finite, got {}",
                self.mass
            ));
        }
        if self.inertia.iter().any(|v| !v.is_finite()) {
            return Some("inertia has a non-finite entry".into());
        }
        if (self.inertia - self.inertia.transpose()).abs().max() > 1e-9 * self.inertia.abs().max() {
            return Some("inertia tensor is not symmetric".into());
        }
        let eig = self.inertia.symmetric_eigenvalues();
        if eig.iter().any(|&e| e <= 0.0) {
            return Some(format!(
                "inertia tensor is not positive definite (eigenvalues {:.4e}, {:.4e}, {:.4e})",
                eig[0], eig[1], eig[2]
            ));
        }
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-9 * (a + b + c);
        if a + b < c - tol || a + c < b - tol || b + c < a - tol {
            return Some("principal inertias violate the triangle inequality".into());
        }
        None
    }
}

/// A point with axes, attached to a body or to the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// The body it is fixed to; `None` for the ground.
    pub body: Option<BodyId>,
    /// Position relative to the body's centre of gravity, in body axes [m]
    /// (world position for the ground).
    pub offset: Vec3,
    /// Marker axes in body axes (columns x, y, z).
    pub axes: Mat3,
}

/// Kinematic state of a body at one instant (world axes unless stated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Centre-of-gravity position [m].
    pub position: Vec3,
    /// Rotation body→world.
    pub rotation: Mat3,
    /// Centre-of-gravity velocity [m/s].
    pub velocity: Vec3,
    /// Angular velocity in world axes [rad/s].
    pub omega: Vec3,
    /// Angular velocity in body axes [rad/s].
    pub omega_body: Vec3,
    /// Sines and cosines of the roll and pitch the rotation was built from (the angle
    /// rates' terms, so the right-hand side takes them without trigonometry).
    pub cardan_trig: CardanTrig,
}

impl Default for BodyState {
    fn default() -> Self {
        Self {
            position: Vec3::zeros(),
            rotation: Mat3::identity(),
            velocity: Vec3::zeros(),
            omega: Vec3::zeros(),
            omega_body: Vec3::zeros(),
            cardan_trig: [0.0, 1.0, 0.0, 1.0],
        }
    }
}

impl BodyState {
    /// Set the velocities `u` = (centre velocity, body-axes angular velocity), keeping the
    /// pose (in place: writing a whole state costs a library memcpy call per body).
    #[inline]
    pub fn set_velocities(&mut self, u: &[f64]) {
        self.velocity = Vec3::new(u[0], u[1], u[2]);
        self.omega_body = Vec3::new(u[3], u[4], u[5]);
        self.omega = self.rotation * self.omega_body;
    }

    /// Set the state from coordinates and velocities as [`Self::from_coordinates`], in place.
    #[inline]
    pub fn set_coordinates(&mut self, q: &[f64], u: &[f64]) {
        self.position = Vec3::new(q[0], q[1], q[2]);
        (self.rotation, self.cardan_trig) =
            rotation_and_trig_from_cardan(&Vec3::new(q[3], q[4], q[5]));
        self.set_velocities(u);
    }

    /// State from generalised coordinates q = [r, φ, θ, ψ] and velocities u = [v, ω_body].
    #[inline]
    pub fn from_coordinates(q: &[f64], u: &[f64]) -> Self {
        let mut s = Self::default();
        s.set_coordinates(q, u);
        s
    }
}

/// Kinematic state of a marker (world axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerState {
    /// Position [m].
    pub position: Vec3,
    /// Marker axes in world axes (columns x, y, z).
    pub axes: Mat3,
    /// Velocity of the marker point [m/s].
    pub velocity: Vec3,
    /// Angular velocity of the marker's body [rad/s].
    pub omega: Vec3,
}

impl Default for MarkerState {
    fn default() -> Self {
        Self {
            position: Vec3::zeros(),
            axes: Mat3::identity(),
            velocity: Vec3::zeros(),
            omega: Vec3::zeros(),
        }
    }
}

impl Marker {
    /// World state of this marker given its body's state (`None` for the ground).
    #[inline]
    pub fn state(&self, body: Option<&BodyState>) -> MarkerState {
        let mut s = MarkerState::default();
        self.write_state(body, &mut s);
        s
    }

    /// [`Self::state`] written in place (returning the state by value costs a library
    /// memcpy call per marker).
    #[inline]
    pub fn write_state(&self, body: Option<&BodyState>, out: &mut MarkerState) {
        match body {
            None => {
                out.position = self.offset;
                out.axes = self.axes;
                out.velocity = Vec3::zeros();
                out.omega = Vec3::zeros();
            }
            Some(b) => {
                out.axes = b.rotation * self.axes;
                self.write_translated(b, out);
            }
        }
    }

    /// Update the velocities of `out`, the state of this body-fixed marker, after its
    /// body's velocities changed and its pose did not.
    #[inline]
    pub fn write_velocity(&self, b: &BodyState, out: &mut MarkerState) {
        out.velocity = b.velocity + b.omega.cross(&(out.position - b.position));
        out.omega = b.omega;
    }

    /// Update the position and velocities of `out`, the state of this body-fixed marker,
    /// after its body moved without turning.
    #[inline]
    pub fn write_translated(&self, b: &BodyState, out: &mut MarkerState) {
        let arm = b.rotation * self.offset;
        out.position = b.position + arm;
        out.velocity = b.velocity + b.omega.cross(&arm);
        out.omega = b.omega;
    }
}

impl MarkerState {
    /// Velocity of a world point `p` moving with this marker's body.
    #[inline]
    pub fn velocity_at(&self, p: &Vec3) -> Vec3 {
        self.velocity + self.omega.cross(&(p - self.position))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches acceptance of unphysical inertia (negative, indefinite, triangle-violating).
    #[test]
    fn mass_property_checks() {
        let mut b = RigidBody::new("b", 10.0, [1.0, 2.0, 2.5], Vec3::zeros());
        assert!(b.mass_properties_problem().is_none());
        b.mass = -1.0;
        assert!(b.mass_properties_problem().unwrap().contains("mass"));
        b.mass = 1.0;
        b.inertia = Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 5.0));
        assert!(b.mass_properties_problem().unwrap().contains("triangle"));
        b.inertia = Mat3::from_diagonal(&Vec3::new(1.0, -1.0, 1.0));
        assert!(b
            .mass_properties_problem()
            .unwrap()
            .contains("positive definite"));
    }

    /// Catches a wrong transport of velocity to an offset point (v + ω × r).
    #[test]
    fn marker_velocity_is_rigid_body_transport() {
        let q = [1.0, 2.0, 3.0, 0.0, 0.0, 0.3];
        let u = [0.5, 0.0, 0.0, 0.0, 0.0, 2.0];
        let bs = BodyState::from_coordinates(&q, &u);
        let m = Marker {
            body: Some(BodyId(0)),
            offset: Vec3::new(1.0, 0.0, 0.0),
            axes: Mat3::identity(),
        };
        let s = m.state(Some(&bs));
        let arm = bs.rotation * Vec3::new(1.0, 0.0, 0.0);
        let expected = Vec3::new(0.5, 0.0, 0.0) + Vec3::new(0.0, 0.0, 2.0).cross(&arm);
        assert!((s.velocity - expected).norm() < 1e-14);
        assert!((s.velocity_at(&s.position) - s.velocity).norm() < 1e-14);
    }
}
