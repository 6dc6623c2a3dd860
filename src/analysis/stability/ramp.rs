//! The ramp-down method: the vehicle hunting at the top of the range
//! decelerates slowly, and the nonlinear critical speed is where that hunting dies
//! (`docs/stability.md` §1).

use serde::Serialize;

/// Result of the ramp-down method: the vehicle hunts at the start speed and
/// decelerates slowly; the nonlinear critical speed is where that hunting dies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RampDown {
    /// Start speed [m/s].
    pub speed_start_m_s: f64,
    /// Deceleration [m/s²] (positive).
    pub deceleration_m_s2: f64,
    /// Speed of the first half-cycle after which the envelope stays below the hunting
    /// amplitude for [`RAMP_SETTLED_SPEED`] of ramp [m/s] (None: it hunted to the end, or
    /// never hunted).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_speed_m_s: Option<f64>,
    /// Whether the vehicle hunted at the start (half-cycle amplitude above the threshold).
    pub hunting_at_start: bool,
    /// A second cycle above the hunting amplitude at lower speed, after the first had died:
    /// (highest speed, lowest speed [m/s], largest half-cycle amplitude [m]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regrowth: Option<(f64, f64, f64)>,
    /// Half-cycle amplitudes: (speed [m/s], amplitude [m]) at each half-cycle peak.
    pub envelope: Vec<(f64, f64)>,
    /// Why there is no critical speed, or how it was found.
    pub note: String,
}

/// Speed span over which the ramp-down's envelope must stay below the hunting amplitude
/// for the cycle to count as dead [m/s]: a flange cycle whose peaks dip below the
/// amplitude for a few cycles and come back (the profile level's, measured: for 0.3–1 m/s)
/// is one cycle, not a death and a second cycle (4 s of ramp at 0.5 m/s²).
pub const RAMP_SETTLED_SPEED: f64 = 2.0;

/// Fewest half-cycles below the amplitude that make the cycle dead, however slow the ramp.
pub const RAMP_SETTLED_HALF_CYCLES: usize = 6;

/// The first of the envelope's first 4 half-cycles at or above `amplitude`: the vehicle
/// hunted at the start speed (`None`: it did not).
fn first_hunting(envelope: &[(f64, f64)], amplitude: f64) -> Option<usize> {
    envelope.iter().take(4).position(|e| e.1 >= amplitude)
}

/// Ramp-down verdict of an envelope (speed [m/s], half-cycle amplitude [m]) in decreasing
/// speed: the critical speed where the cycle hunting at the start first stays below
/// `amplitude` for [`RAMP_SETTLED_SPEED`] (and at least [`RAMP_SETTLED_HALF_CYCLES`]
/// half-cycles; the window ends early at the end of the record), and any later cycle above
/// it (a second branch at low speed, reported, not taken for the first one's end).
pub fn ramp_verdict(
    envelope: &[(f64, f64)],
    amplitude: f64,
) -> (Option<f64>, Option<(f64, f64, f64)>, String) {
    let above = |k: usize| envelope[k].1 >= amplitude;
    let Some(first) = first_hunting(envelope, amplitude) else {
        return (None, None, "no hunting at the start speed".to_string());
    };
    // the half-cycles from `j` within the settling span (to the end of the record)
    let span_end = |j: usize| {
        let v = envelope[j].0 - RAMP_SETTLED_SPEED;
        j + envelope[j..].partition_point(|e| e.0 > v)
    };
    let death = (first..envelope.len()).find(|&j| {
        let end = span_end(j);
        end - j >= RAMP_SETTLED_HALF_CYCLES && (j..end).all(|k| !above(k))
    });
    let Some(j) = death else {
        let end = envelope.last().map_or(0.0, |e| e.0);
        return (None, None, format!("still hunting at {end:.1} m/s"));
    };
    let n = span_end(j) - j;
    let later: Vec<(f64, f64)> = envelope[j + n..]
        .iter()
        .copied()
        .filter(|e| e.1 >= amplitude)
        .collect();
    let regrowth = match (later.first(), later.last()) {
        (Some(hi), Some(lo)) => Some((hi.0, lo.0, later.iter().map(|e| e.1).fold(0.0, f64::max))),
        _ => None,
    };
    let mut note = format!(
        "the cycle hunting at the start dies at {:.2} m/s (below {:.1} mm from there on for \
         {RAMP_SETTLED_SPEED} m/s)",
        envelope[j].0,
        amplitude * 1e3
    );
    if let Some((hi, lo, a)) = regrowth {
        note += &format!(
            "; a second cycle reaches {:.2} mm between {hi:.1} and {lo:.1} m/s",
            a * 1e3
        );
    }
    (Some(envelope[j].0), regrowth, note)
}

/// Ramp-down method: run `base` from `speed_start` decelerating at `deceleration` down to
/// `speed_end` after its impulse; the half-cycle peaks |y − ȳ| of wheelset `wheelset`
/// (ȳ the mean of the whole record) give the envelope against speed, judged by
/// [`ramp_verdict`].
pub fn ramp_down(
    base: &crate::scenario::Scenario,
    wheelset: u32,
    speed_start: f64,
    speed_end: f64,
    deceleration: f64,
    amplitude: f64,
) -> crate::Result<RampDown> {
    if !(speed_start > speed_end && speed_end > 0.0 && deceleration > 0.0) {
        return Err(super::run_failed(format!(
            "need speed_start > speed_end > 0 and a positive deceleration, got {speed_start}, \
             {speed_end}, {deceleration}"
        )));
    }
    let mut s = base.clone();
    s.speed = crate::track::frame::SpeedProfile::Ramp {
        speed_start,
        acceleration: -deceleration,
    };
    s.duration = (speed_start - speed_end) / deceleration;
    let r = crate::analysis::running::run(&s, &mut |_| {})?;
    let h = r
        .history("wheelsets")
        .ok_or_else(|| super::run_failed("no wheelset history"))?;
    let k = h
        .index(&format!("y{wheelset}_m"))
        .ok_or_else(|| super::run_failed(format!("no wheelset {wheelset}")))?;
    let (t, y) = (h.column(0), h.column(k));
    let after = s.impulse.as_ref().map_or(0.0, |i| i.start + i.duration);
    let k0 = t.partition_point(|x| *x < after);
    let (t, y) = (&t[k0..], &y[k0..]);
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let mut envelope = Vec::new();
    let mut best = (0.0f64, 0.0f64);
    for j in 1..y.len() {
        let (a, b) = (y[j - 1] - mean, y[j] - mean);
        if b.abs() > best.0 {
            best = (b.abs(), t[j]);
        }
        if (a < 0.0) != (b < 0.0) {
            if best.0 > 0.0 {
                envelope.push((speed_start - deceleration * best.1, best.0));
            }
            best = (0.0, t[j]);
        }
    }
    let hunting_at_start = first_hunting(&envelope, amplitude).is_some();
    let (critical, regrowth, note) = match r.failure.as_ref() {
        Some(f) => (None, None, format!("the run failed: {}", f.reason)),
        None => ramp_verdict(&envelope, amplitude),
    };
    Ok(RampDown {
        speed_start_m_s: speed_start,
        deceleration_m_s2: deceleration,
        critical_speed_m_s: critical,
        hunting_at_start,
        regrowth,
        envelope,
        note,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Envelope of a ramp from 100 m/s: `a(v)` at 10 half-cycles per m/s.
    fn envelope(a: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..950)
            .map(|k| 100.0 - 0.1 * k as f64)
            .map(|v| (v, a(v)))
            .collect()
    }

    /// Catches a ramp-down that takes a low-speed second cycle for the first one's end
    /// (the laden wagon's: flange hunting dies near 53 m/s, a 4.2–4.7 mm cycle grows again
    /// at 10–20 m/s), one low peak of a flange cycle for its death, or a run hunting to
    /// the end for a critical speed.
    #[test]
    fn ramp_verdict_finds_where_the_first_cycle_dies() {
        let flange = |v: f64| if v > 53.05 { 5.2e-3 } else { 1.8e-3 };
        let (vc, again, note) = ramp_verdict(&envelope(flange), 4e-3);
        assert!((vc.unwrap() - 53.0).abs() < 1e-9, "{vc:?}");
        assert_eq!(again, None);
        assert!(note.contains("dies at 53.00"), "{note}");
        // a second branch at low speed is reported beside, not taken for the end
        let two = |v: f64| match v {
            v if v > 53.05 => 5.2e-3,
            v if (9.95..19.95).contains(&v) => 4.6e-3,
            _ => 1.8e-3,
        };
        let (vc, again, note) = ramp_verdict(&envelope(two), 4e-3);
        assert!((vc.unwrap() - 53.0).abs() < 1e-9, "{vc:?}");
        let (hi, lo, a) = again.unwrap();
        assert!((hi - 19.9).abs() < 1e-9 && (lo - 10.0).abs() < 1e-9 && a == 4.6e-3);
        assert!(note.contains("second cycle reaches 4.60 mm"), "{note}");
        // isolated low peaks (every 5th half-cycle) do not end the cycle
        let mut e = envelope(flange);
        for (k, p) in e.iter_mut().enumerate() {
            if p.0 > 53.05 && k % 5 == 0 {
                p.1 = 3.5e-3;
            }
        }
        assert!((ramp_verdict(&e, 4e-3).0.unwrap() - 53.0).abs() < 1e-9);
        // a dip below the amplitude for 1 m/s (10 half-cycles) is the same cycle going on
        let dip = |v: f64| match v {
            v if (70.05..71.05).contains(&v) => 3.0e-3,
            v => flange(v),
        };
        let (vc, again, _) = ramp_verdict(&envelope(dip), 4e-3);
        assert!((vc.unwrap() - 53.0).abs() < 1e-9, "{vc:?}");
        assert_eq!(again, None);
        // hunting to the end, and no hunting at the start
        let (vc, _, note) = ramp_verdict(&envelope(|_| 5.2e-3), 4e-3);
        assert_eq!(vc, None);
        assert!(note.contains("still hunting at 5.1 m/s"), "{note}");
        let (vc, _, note) = ramp_verdict(&envelope(|_| 1e-3), 4e-3);
        assert_eq!(vc, None);
        assert!(note.contains("no hunting"), "{note}");
        assert_eq!(ramp_verdict(&[], 4e-3).0, None);
    }
}
