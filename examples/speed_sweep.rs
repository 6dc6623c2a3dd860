//! A sweep written in code: the tare wagon's response to its 25 kN lateral impulse at a
//! series of speeds, one 1.5 s run per speed. The leading wheelset's peak and remaining
//! (last 10 % of the run) lateral amplitudes grow with speed as the kinematic oscillation's
//! damping falls towards the critical speed (`raildyn stability` finds it).
//!
//! ```sh
//! cargo run --release --example speed_sweep
//! ```

use raildyn::prelude::*;

fn main() -> std::process::ExitCode {
    match sweep() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("speed_sweep: {e}");
            std::process::ExitCode::from(if e.is_input() { 2 } else { 1 })
        }
    }
}

fn sweep() -> raildyn::Result<()> {
    let base = embedded_scenario("y25_tare_straight")?;
    println!("speed [m/s]  max |y1| [mm]  final |y1| [mm]  max |ΣY1| [kN]  outcome");
    for speed in [10.0, 20.0, 30.0, 40.0] {
        let mut s = base.clone();
        s.speed = SpeedProfile::Constant { speed };
        s.duration = 1.5;
        let r = run(&s, &mut |_t| {})?;
        let w = r
            .wheelsets
            .iter()
            .find(|w| w.index == 1)
            .ok_or_else(|| Error::analysis("speed sweep", "the vehicle has no wheelset 1"))?;
        println!(
            "{speed:11.1}  {:13.3}  {:15.3}  {:14.2}  {}",
            w.max_abs_y_m * 1e3,
            w.final_amplitude_m * 1e3,
            w.max_abs_sum_y_n / 1e3,
            r.outcome
        );
    }
    Ok(())
}
