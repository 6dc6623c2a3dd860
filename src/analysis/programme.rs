//! The bifurcation diagram of a stepwise speed programme: at the end of each dwell the
//! limit cycle of the wheelsets — its amplitude, offset, frequency and whether it is
//! sustained, of the wheelset that hunts most (or of the one the scenario names) — and,
//! from the sequence of dwells, the speed where the cycle dies (stepping down: the
//! nonlinear critical speed) or starts (stepping up) (`docs/running.md` §4).
//!
//! **Criterion.** Over the last `measure` fraction of a dwell, ȳ is the mean of y, the
//! amplitude max |y − ȳ|, the frequency from the crossings of ȳ, and the growth the
//! amplitude of the window's last quarter over that of its first quarter. A dwell carries
//! a limit cycle when the amplitude is at least `amplitude` and the growth at least
//! [`GROWTH_MIN`]: a cycle still decaying by more than 10 % across the window is dying.

use serde::Serialize;

use crate::scenario::ProgrammeSettings;
use crate::track::programme::SpeedProgramme;

/// Smallest growth across the measuring window of a sustained cycle.
pub const GROWTH_MIN: f64 = 0.9;

/// The cycle at the end of one dwell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DwellMeasure {
    /// Speed of the dwell [m/s].
    pub speed_m_s: f64,
    /// The wheelset measured: the one of largest amplitude, or the scenario's.
    pub wheelset: u32,
    /// Amplitude max |y − ȳ| over the window of every wheelset, by index [m].
    pub amplitudes_m: Vec<(u32, f64)>,
    /// Start and end of the measuring window [s].
    pub window_s: (f64, f64),
    /// max |y − ȳ| over the window [m].
    pub amplitude_m: f64,
    /// Mean ȳ over the window [m].
    pub offset_m: f64,
    /// Frequency from the crossings of ȳ [Hz] (NaN: fewer than three crossings, or no
    /// motion: an amplitude below a thousandth of the cycle amplitude).
    pub frequency_hz: f64,
    /// Amplitude of the window's last quarter over its first quarter [-] (NaN: no motion).
    pub growth: f64,
    /// Whether the dwell carries a sustained limit cycle.
    pub cycle: bool,
}

/// The bifurcation diagram of a programme.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProgrammeResult {
    /// Wheelset measured (None: in each dwell the one of largest amplitude).
    pub wheelset: Option<u32>,
    /// Smallest amplitude of a limit cycle [m].
    pub amplitude_threshold_m: f64,
    /// One entry per dwell reached by the run.
    pub dwells: Vec<DwellMeasure>,
    /// Stepping down: the speed of the last dwell with a cycle, every dwell below it
    /// without one (the nonlinear critical speed, to the step); stepping up: the first
    /// speed from which every dwell carries a cycle.
    pub critical_speed_m_s: Option<f64>,
    /// The two dwell speeds between which the cycle dies (down) or starts (up) [m/s].
    pub bracket_m_s: Option<(f64, f64)>,
    /// How it was decided, or why there is no critical speed.
    pub note: String,
}

/// Measure the dwells of `p` on the records (t; wheelset index, y) of the wheelsets.
pub fn measure_programme(
    p: &SpeedProgramme,
    set: &ProgrammeSettings,
    t: &[f64],
    ys: &[(u32, Vec<f64>)],
) -> ProgrammeResult {
    let t_end = t.last().copied().unwrap_or(0.0);
    let mut dwells = Vec::new();
    for (k, &v) in p.speeds.iter().enumerate() {
        let (_, t1) = p.dwell_times(k);
        if t1 > t_end + 1e-9 {
            break; // the run stopped before this dwell ended
        }
        let t0 = t1 - set.measure * p.dwell;
        let all: Vec<(u32, DwellMeasure)> = ys
            .iter()
            .filter(|(i, _)| set.wheelset.is_none_or(|w| w == *i))
            .map(|(i, y)| (*i, measure_window(t, y, t0, t1, v, set.amplitude)))
            .collect();
        let Some((i, best)) = all
            .iter()
            .max_by(|a, b| a.1.amplitude_m.total_cmp(&b.1.amplitude_m))
            .cloned()
        else {
            break;
        };
        dwells.push(DwellMeasure {
            wheelset: i,
            amplitudes_m: ys
                .iter()
                .map(|(j, y)| {
                    (
                        *j,
                        measure_window(t, y, t0, t1, v, set.amplitude).amplitude_m,
                    )
                })
                .collect(),
            ..best
        });
    }
    let (critical, bracket, note) = verdict(&dwells, p);
    ProgrammeResult {
        wheelset: set.wheelset,
        amplitude_threshold_m: set.amplitude,
        dwells,
        critical_speed_m_s: critical,
        bracket_m_s: bracket,
        note,
    }
}

/// The cycle over [t0, t1] of (t, y).
fn measure_window(t: &[f64], y: &[f64], t0: f64, t1: f64, v: f64, amplitude: f64) -> DwellMeasure {
    let k0 = t.partition_point(|x| *x < t0 - 1e-12);
    let k1 = t.partition_point(|x| *x <= t1 + 1e-12);
    let (tw, yw) = (&t[k0..k1], &y[k0..k1]);
    let n = yw.len();
    let nan = f64::NAN;
    if n < 3 {
        return DwellMeasure {
            speed_m_s: v,
            wheelset: 0,
            amplitudes_m: Vec::new(),
            window_s: (t0, t1),
            amplitude_m: nan,
            offset_m: nan,
            frequency_hz: nan,
            growth: nan,
            cycle: false,
        };
    }
    let mean = yw.iter().sum::<f64>() / n as f64;
    let amp = yw.iter().fold(0.0f64, |a, x| a.max((x - mean).abs()));
    let quarter = |lo: f64, hi: f64| {
        tw.iter()
            .zip(yw)
            .filter(|(tt, _)| **tt >= lo && **tt <= hi)
            .fold(0.0f64, |a, (_, x)| a.max((x - mean).abs()))
    };
    let q = 0.25 * (t1 - t0);
    let (first, last) = (quarter(t0, t0 + q), quarter(t1 - q, t1));
    // no motion (below a thousandth of the cycle amplitude): no frequency or growth
    let still = amp < 1e-3 * amplitude;
    let growth = if first > 0.0 && !still {
        last / first
    } else {
        nan
    };
    let mut crossings = Vec::new();
    for j in 1..n {
        let (a, b) = (yw[j - 1] - mean, yw[j] - mean);
        if (a < 0.0) != (b < 0.0) {
            crossings.push(tw[j - 1] + a / (a - b) * (tw[j] - tw[j - 1]));
        }
    }
    let frequency = if crossings.len() >= 3 && !still {
        (crossings.len() - 1) as f64 / (2.0 * (crossings[crossings.len() - 1] - crossings[0]))
    } else {
        nan
    };
    DwellMeasure {
        speed_m_s: v,
        wheelset: 0,
        amplitudes_m: Vec::new(),
        window_s: (t0, t1),
        amplitude_m: amp,
        offset_m: mean,
        frequency_hz: frequency,
        growth,
        cycle: amp >= amplitude && growth >= GROWTH_MIN,
    }
}

/// The speeds of the dwells whose `cycle` is as given, "v m/s, …" (`None`: there are none).
fn speeds_where(d: &[DwellMeasure], cycle: bool) -> Option<String> {
    let v: Vec<String> = d
        .iter()
        .filter(|m| m.cycle == cycle)
        .map(|m| format!("{} m/s", m.speed_m_s))
        .collect();
    (!v.is_empty()).then(|| v.join(", "))
}

/// Critical speed, bracket and note from the dwells (see [`ProgrammeResult`]).
fn verdict(d: &[DwellMeasure], p: &SpeedProgramme) -> (Option<f64>, Option<(f64, f64)>, String) {
    let Some(first) = d.first() else {
        return (None, None, "no dwell completed".into());
    };
    let down = p.speeds.len() > 1 && p.speeds[p.speeds.len() - 1] < p.speeds[0];
    if down {
        if !first.cycle {
            return (
                None,
                None,
                format!(
                    "no limit cycle at the first speed ({} m/s)",
                    first.speed_m_s
                ),
            );
        }
        // the car hunts down to the last dwell that carries a cycle; a dwell above it
        // without a settled one (the car changing from one cycle to another within the
        // dwell, its amplitude still moving) does not end the hunting, and the note names it
        let last = d.iter().rposition(|m| m.cycle).unwrap_or(0);
        let aside = speeds_where(&d[..last], false).map_or(String::new(), |v| {
            format!(" (no settled cycle at {v}, hunting again below)")
        });
        match d.get(last + 1) {
            Some(next) => {
                let (lo, hi) = (next.speed_m_s, d[last].speed_m_s);
                (
                    Some(hi),
                    Some((lo, hi)),
                    format!("the limit cycle dies between {hi} and {lo} m/s{aside}"),
                )
            }
            None => (
                None,
                None,
                format!(
                    "still a limit cycle at the last speed ({} m/s){aside}",
                    d[last].speed_m_s
                ),
            ),
        }
    } else {
        // the hunting starts at the first dwell from which every dwell carries a cycle; a
        // cycle below it that did not last is named in the note
        let Some(last) = d.iter().rposition(|m| !m.cycle) else {
            return (
                None,
                None,
                format!(
                    "a limit cycle already at the first speed ({} m/s)",
                    first.speed_m_s
                ),
            );
        };
        let aside = speeds_where(&d[..last], true).map_or(String::new(), |v| {
            format!(" (a cycle that did not last at {v})")
        });
        match d.get(last + 1) {
            Some(onset) => {
                let (lo, hi) = (d[last].speed_m_s, onset.speed_m_s);
                (
                    Some(hi),
                    Some((lo, hi)),
                    format!("a limit cycle from {hi} m/s on (none at {lo} m/s){aside}"),
                )
            }
            None => (
                None,
                None,
                format!("no lasting limit cycle at any speed{aside}"),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dwells at the programme's speeds carrying a cycle or not, as `cycle` says (a 5 mm,
    /// 5 Hz cycle; a dwell without one still settling, growth 0.8).
    fn dwells(p: &SpeedProgramme, cycle: &[bool]) -> Vec<DwellMeasure> {
        p.speeds
            .iter()
            .zip(cycle)
            .map(|(&v, &cycle)| DwellMeasure {
                speed_m_s: v,
                wheelset: 1,
                amplitudes_m: vec![(1, 5e-3)],
                window_s: (0.0, 1.0),
                amplitude_m: 5e-3,
                offset_m: 0.0,
                frequency_hz: 5.0,
                growth: if cycle { 1.0 } else { 0.8 },
                cycle,
            })
            .collect()
    }

    /// Catches a verdict that ends the hunting at a dwell where the car only changes cycle:
    /// stepping down, the critical speed is the last dwell with a cycle when every dwell
    /// below has none, whatever unsettled dwell lies above it (named in the note).
    #[test]
    fn stepping_down_ends_at_the_last_cycle_not_at_an_unsettled_dwell() {
        let p = SpeedProgramme::new(vec![150.0, 130.0, 125.0, 60.0, 55.0], 10.0, 1.0);
        let d = dwells(&p, &[true, false, true, true, false]);
        let (v, bracket, note) = verdict(&d, &p);
        assert_eq!(v, Some(60.0), "{note}");
        assert_eq!(bracket, Some((55.0, 60.0)));
        assert!(note.contains("no settled cycle at 130 m/s"), "{note}");
        // a cycle to the last dwell: no critical speed, the unsettled dwell still named
        let d = dwells(&p, &[true, false, true, true, true]);
        let (v, _, note) = verdict(&d, &p);
        assert_eq!(v, None);
        assert!(
            note.contains("still a limit cycle") && note.contains("130 m/s"),
            "{note}"
        );
        // the cycle dying at once: the first two dwells' bracket
        let d = dwells(&p, &[true, false, false, false, false]);
        assert_eq!(verdict(&d, &p).1, Some((130.0, 150.0)));
    }

    /// Catches an onset read from a cycle that did not last: stepping up, the critical
    /// speed is the first dwell from which every dwell carries a cycle.
    #[test]
    fn stepping_up_starts_at_the_lasting_cycle() {
        let p = SpeedProgramme::new(vec![40.0, 45.0, 50.0, 55.0, 60.0], 10.0, 1.0);
        let verdict_of = |cycle: [bool; 5]| verdict(&dwells(&p, &cycle), &p);
        let (v, bracket, note) = verdict_of([false, true, false, true, true]);
        assert_eq!((v, bracket), (Some(55.0), Some((50.0, 55.0))), "{note}");
        assert!(note.contains("did not last at 45 m/s"), "{note}");
        assert_eq!(verdict_of([false, false, true, true, true]).0, Some(50.0));
        assert_eq!(verdict_of([true; 5]).0, None);
        let (v, _, note) = verdict_of([false, true, false, false, false]);
        assert_eq!(v, None);
        assert!(note.contains("no lasting limit cycle"), "{note}");
    }

    /// Catches a wrong window, frequency or verdict: a record whose cycle (5 mm, 2 Hz) dies
    /// in the third of four dwells stepping down gives the third dwell's bracket, the
    /// cycle's amplitude and frequency, and no cycle where it decays.
    #[test]
    fn stepping_down_finds_where_the_cycle_dies() {
        let p = SpeedProgramme::new(vec![60.0, 55.0, 50.0, 45.0], 4.0, 1.0);
        let set = ProgrammeSettings {
            measure: 0.5,
            wheelset: None,
            amplitude: 1e-3,
        };
        let t: Vec<f64> = (0..=19_000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&tt| {
                // sustained up to t = 10 s (the second dwell's end), then an e-fold per 0.5 s
                let a = if tt < 10.0 {
                    5e-3
                } else {
                    5e-3 * (-(tt - 10.0) / 0.5).exp()
                };
                1e-4 + a * (2.0 * std::f64::consts::PI * 2.0 * tt).sin()
            })
            .collect();
        // wheelset 2 moves less: the diagram follows wheelset 1, unless asked for 2
        let y2: Vec<f64> = y.iter().map(|v| 0.1 * v).collect();
        let ys = vec![(1, y.clone()), (2, y2)];
        let r = measure_programme(&p, &set, &t, &ys);
        assert_eq!(r.dwells.len(), 4);
        assert_eq!(r.dwells[0].wheelset, 1);
        assert!((r.dwells[0].amplitudes_m[1].1 - 5e-4).abs() < 1e-6);
        let only2 = ProgrammeSettings {
            wheelset: Some(2),
            ..set.clone()
        };
        let r2 = measure_programme(&p, &only2, &t, &ys);
        assert_eq!(r2.dwells[0].wheelset, 2);
        assert!(!r2.dwells[0].cycle, "0.5 mm is below the cycle amplitude");
        assert!(r.dwells[0].cycle && r.dwells[1].cycle);
        assert!(!r.dwells[2].cycle && !r.dwells[3].cycle);
        assert!((r.dwells[0].amplitude_m - 5e-3).abs() < 1e-5);
        assert!((r.dwells[0].frequency_hz - 2.0).abs() < 1e-3);
        assert!((r.dwells[0].offset_m - 1e-4).abs() < 1e-5);
        assert_eq!(r.critical_speed_m_s, Some(55.0));
        assert_eq!(r.bracket_m_s, Some((50.0, 55.0)));
        // a run that stopped in the last dwell measures the dwells it completed
        let cut = vec![(1, y[..17_000].to_vec())];
        let r = measure_programme(&p, &set, &t[..17_000], &cut);
        assert_eq!(r.dwells.len(), 3);
    }
}
