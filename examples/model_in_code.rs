//! A model built in code, without a model file: a 1000 kg mass hanging on a vertical spring
//! of 1 MN/m under gravity, released 10 mm above its equilibrium. The integrated motion is
//! checked against the closed forms: the static deflection m·g/k and the natural frequency
//! f = √(k/m)/(2π) (5.03 Hz).
//!
//! ```sh
//! cargo run --release --example model_in_code
//! ```

use raildyn::prelude::*;

/// Mass [kg].
const MASS: f64 = 1000.0;
/// Vertical spring stiffness [N/m].
const STIFFNESS: f64 = 1.0e6;
/// Release height above the static equilibrium [m].
const LIFT: f64 = 0.01;

fn main() -> std::process::ExitCode {
    match spring_mass() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("model_in_code: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn spring_mass() -> raildyn::Result<()> {
    // the spring is unstretched with the mass at z = 0; it hangs at z = −m·g/k
    let deflection = MASS * STANDARD_GRAVITY / STIFFNESS;
    let z0 = -deflection + LIFT;
    let mut b = SystemBuilder::new("mass on a spring");
    let mass = b.add_body(RigidBody::new(
        "mass",
        MASS,
        [10.0, 10.0, 10.0],
        Vec3::new(0.0, 0.0, z0),
    ));
    // markers: one on the mass at its centre, one on the ground where the spring is
    // unstretched (the spring's axis is z)
    let on_mass = b.add_marker(Some(mass), Vec3::new(0.0, 0.0, z0), Vec3::z(), None)?;
    let ground = b.add_marker(None, Vec3::zeros(), Vec3::z(), None)?;
    let spring = Bushing {
        stiffness: Vec3::new(STIFFNESS, STIFFNESS, STIFFNESS),
        damping: Vec3::zeros(),
        rot_stiffness: Vec3::new(1.0e4, 1.0e4, 1.0e4),
        rot_damping: Vec3::zeros(),
        preload: Vec3::zeros(),
    };
    b.add_element("spring", on_mass, ground, Element::Bushing(spring));
    let system = b.build()?;

    let y0 = system.initial_state();
    let settings = OdeSettings {
        rtol: 1e-8,
        ..OdeSettings::default()
    };
    let r = integrate(&system, &y0, 0.0, 2.0, 1e-4, &settings, &mut |_t| {});
    if let Outcome::Failed { t, reason, .. } = &r.outcome {
        return Err(Error::analysis(
            "mass on a spring",
            format!("t = {t} s: {reason}"),
        ));
    }
    let zi = system.q_index(mass) + 2;
    let z: Vec<f64> = r.trajectory.y.iter().map(|y| y[zi] + deflection).collect();
    // upward zero crossings of the motion about the equilibrium, interpolated
    let up: Vec<f64> = r
        .trajectory
        .t
        .windows(2)
        .zip(z.windows(2))
        .filter(|(_, z)| z[0] < 0.0 && z[1] >= 0.0)
        .map(|(t, z)| t[0] + (t[1] - t[0]) * z[0] / (z[0] - z[1]))
        .collect();
    let (Some(first), Some(last)) = (up.first(), up.last()) else {
        return Err(Error::analysis(
            "mass on a spring",
            "the mass does not oscillate",
        ));
    };
    if up.len() < 3 {
        return Err(Error::analysis(
            "mass on a spring",
            "fewer than two periods",
        ));
    }
    let f_measured = (up.len() - 1) as f64 / (last - first);
    let f_closed = (STIFFNESS / MASS).sqrt() / (2.0 * std::f64::consts::PI);
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    println!("natural frequency: {f_measured:.4} Hz integrated, {f_closed:.4} Hz closed form");
    println!(
        "mean position about the static deflection m·g/k = {:.3} mm: {:+.4} mm",
        deflection * 1e3,
        mean * 1e3
    );
    let deviation = (f_measured - f_closed).abs() / f_closed;
    if deviation > 1e-3 {
        return Err(Error::analysis(
            "mass on a spring",
            format!("frequency off by {:.3} %", deviation * 100.0),
        ));
    }
    Ok(())
}
