//! The library used from Rust through `raildyn::prelude`: a scenario parsed from text and
//! run, its outcome typed (a derailment stop told apart from a solver failure) and
//! serialised as the command line prints it; bad input as a typed error naming the field.

use raildyn::prelude::*;

/// The tare wagon on straight track with the conicity level: the base of the runs below.
const BASE: &str = r#"
vehicle = "y25_tare"
track = "straight"
speed = 20.0
duration = 1.0

[contact]
level = "conicity"
conicity = 0.2
friction = 0.3
"#;

/// Catches a derailment stop reported as a generic failure (or as completed), a wrong
/// wheelset in it, and a JSON outcome that is no longer the word `failed` the command line
/// and the Python bindings read: a soft 0.5 mm flangeway with a 1 mm derailment shift,
/// pushed by a 25 kN impulse on wheelset 1, derails it.
#[test]
fn derailment_stop_is_a_typed_outcome() {
    let text = format!(
        "{BASE}flange_clearance = 0.0005\nflange_stiffness = 1.0e3\nderailment_shift = 0.001\n\n[impulse]\nwheelset = 1\npeak = 25000.0\n"
    );
    let s = parse_scenario(&text, &Source::Embedded("derail".into())).expect("valid scenario");
    let r = run(&s, &mut |_| {}).expect("the run starts");
    match &r.outcome {
        RunOutcome::Derailed { t, wheelset, .. } => {
            assert_eq!(*wheelset, 1);
            assert!(*t > 0.0 && *t < s.duration, "stop at t = {t}");
        }
        other => panic!("expected a derailment stop, got {other:?}"),
    }
    assert!(!r.completed());
    let f = r.failure.as_ref().expect("a stopped run says why");
    assert_eq!(r.outcome.stop_time(), Some(f.t));
    let v = serde_json::to_value(&r).expect("serialisable");
    assert_eq!(v["outcome"], "failed");
}

/// Catches bad input that comes back as a failure of the run instead of an input error
/// (exit code 2 in the command line), or an error that loses the file or the field.
#[test]
fn bad_input_is_an_input_error_naming_the_field() {
    let text = BASE.replace("speed = 20.0", "speed = -20.0");
    let e: Error = parse_scenario(&text, &Source::Embedded("bad".into()))
        .expect_err("a negative speed is rejected")
        .into();
    assert!(e.is_input(), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("<embedded:bad>") && msg.contains("speed"),
        "{msg}"
    );
}
