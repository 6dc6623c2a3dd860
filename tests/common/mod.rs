//! Shared by the running tests: the closed-form twin of
//! `tests/data/running/sprung_wheelset.toml`.

use raildyn::track::closed_forms::SprungWheelset;

/// The 2-DOF wheelset of `sprung_wheelset.toml` (mass, yaw inertia, springs, linear
/// contact of `free_wheelset.toml`) as the closed form's parameters.
pub fn sprung_wheelset() -> SprungWheelset {
    SprungWheelset {
        mass: 1225.0,
        yaw_inertia: 750.0,
        lateral_stiffness: 1.0e6,
        yaw_stiffness: 1.0e6,
        r0: 0.46,
        e: 0.75,
        conicity: 0.2,
        f11: 6.0e6,
        f22: 6.0e6,
    }
}
