//! Run a scenario and print what a running test reads: the outcome, the static wheel loads
//! against the weight, each wheelset's largest lateral displacement and the largest Y/Q.
//!
//! ```sh
//! cargo run --release --example run_scenario                  # the embedded tare wagon, 1 s
//! cargo run --release --example run_scenario -- my_scenario.toml
//! ```

use raildyn::prelude::*;

fn main() -> std::process::ExitCode {
    match run_example() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("run_scenario: {e}");
            std::process::ExitCode::from(if e.is_input() { 2 } else { 1 })
        }
    }
}

fn run_example() -> raildyn::Result<()> {
    let s = match std::env::args_os().nth(1) {
        Some(path) => load_scenario(std::path::Path::new(&path))?,
        None => {
            // the embedded tare wagon at 20 m/s with its 25 kN lateral impulse, shortened to 1 s
            let mut s = embedded_scenario("y25_tare_straight")?;
            s.duration = 1.0;
            s
        }
    };
    let r = run(&s, &mut |_t| {})?;
    println!(
        "{}: {} on {} at {:.1} m/s, {:.2} of {:.2} s simulated: {}",
        r.scenario,
        r.vehicle,
        r.track,
        r.speed_m_s,
        r.duration_s,
        r.requested_duration_s,
        r.outcome
    );
    println!(
        "static ΣQ = {:.2} kN, weight = {:.2} kN",
        r.static_sum_q_n / 1e3,
        r.weight_n / 1e3
    );
    for w in &r.wheelsets {
        println!(
            "wheelset {}: max |y| = {:.2} mm, max |ΣY| = {:.2} kN",
            w.index,
            w.max_abs_y_m * 1e3,
            w.max_abs_sum_y_n / 1e3
        );
    }
    if let Some(w) = r
        .wheels
        .iter()
        .max_by(|a, b| a.max_y_over_q.total_cmp(&b.max_y_over_q))
    {
        println!("largest Y/Q = {:.3} (wheel {})", w.max_y_over_q, w.name);
    }
    match &r.outcome {
        RunOutcome::Completed => Ok(()),
        RunOutcome::Derailed { t, wheelset, side } => Err(Error::analysis(
            "run",
            format!("wheelset {wheelset} derailed ({side:?} wheel) at t = {t:.3} s"),
        )),
        other => Err(Error::analysis(
            "run",
            r.failure
                .as_ref()
                .map_or_else(|| format!("{other:?}"), |f| f.reason.clone()),
        )),
    }
}
