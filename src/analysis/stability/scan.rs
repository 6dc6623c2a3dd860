//! Stability over a whole speed range (`--scan`): every speed of a grid run,
//! every change of verdict bisected, for vehicles whose stability is not monotone in
//! speed (`docs/stability.md` §1, §4).

use serde::Serialize;

use super::{judged_run, DecayMeasure, SearchError, SearchSettings, SpeedSearch};

/// Most speeds a scan's grid may run ([`scan_stability`]; bounds `--scan`).
pub const MAX_SCAN_SPEEDS: usize = 400;

/// A change of verdict found by [`scan_stability`], bisected to the scan's tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Boundary {
    /// The stable speed next to the boundary [m/s].
    pub stable_m_s: f64,
    /// The unstable speed next to the boundary [m/s].
    pub unstable_m_s: f64,
    /// The boundary: their midpoint [m/s].
    pub speed_m_s: f64,
    /// Unstable above the boundary (an onset of hunting); false: stable above it.
    pub onset: bool,
}

/// Stability over a whole speed range: every verdict change of a grid, bisected.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedScan {
    /// Grid step [m/s].
    #[serde(rename = "step_m_s")]
    pub step: f64,
    /// Speed range [m/s].
    #[serde(rename = "range_m_s")]
    pub range: (f64, f64),
    /// Verdict changes by increasing speed.
    pub boundaries: Vec<Boundary>,
    /// Every run: speed and its measure, by increasing speed.
    #[serde(with = "super::runs_json")]
    pub runs: Vec<(f64, DecayMeasure)>,
}

impl SpeedScan {
    /// The lowest speed of hunting: the first onset, the range's start when the grid's
    /// first speed already hunts, `None` when nothing hunts [m/s].
    pub fn critical_speed(&self) -> Option<f64> {
        match self.runs.first() {
            Some((v, m)) if !m.stable => Some(*v),
            _ => self
                .boundaries
                .iter()
                .find(|b| b.onset)
                .map(|b| b.speed_m_s),
        }
    }

    /// The scan as a search whose bracket is the lowest onset of hunting (its runs all
    /// kept); no onset is [`SearchError::NoBracket`], as for a bracketing search.
    pub fn as_search(&self) -> Result<SpeedSearch, SearchError> {
        let no_bracket = |verdict| SearchError::NoBracket {
            v_min: self.range.0,
            v_max: self.range.1,
            verdict,
        };
        match self.runs.first() {
            None => return Err(no_bracket("stable")),
            Some((_, m)) if !m.stable => return Err(no_bracket("unstable")),
            _ => {}
        }
        let b = self
            .boundaries
            .iter()
            .find(|b| b.onset)
            .ok_or_else(|| no_bracket("stable"))?;
        Ok(SpeedSearch {
            bracket: (b.stable_m_s, b.unstable_m_s),
            critical_speed: b.speed_m_s,
            runs: self.runs.clone(),
        })
    }

    /// The windows as one line: "stable 5.00–29.77, unstable 29.77–53.05, … m/s".
    pub fn windows_text(&self) -> String {
        let w: Vec<String> = self
            .windows()
            .iter()
            .map(|(a, b, stable)| {
                format!(
                    "{} {a:.2}–{b:.2}",
                    if *stable { "stable" } else { "unstable" }
                )
            })
            .collect();
        w.join(", ") + " m/s"
    }

    /// The range cut at the boundaries: (from, to [m/s], stable) by increasing speed.
    pub fn windows(&self) -> Vec<(f64, f64, bool)> {
        let Some((_, first)) = self.runs.first() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let (mut from, mut stable) = (self.range.0, first.stable);
        for b in &self.boundaries {
            out.push((from, b.speed_m_s, stable));
            (from, stable) = (b.speed_m_s, !b.onset);
        }
        out.push((from, self.range.1, stable));
        out
    }
}

/// Scan the range [v_min, v_max] on a grid of `step` (every grid speed is run, in
/// parallel), then bisect every change of verdict to `tolerance`: the stability windows of
/// a vehicle whose verdict is not monotone in speed, which a bracketing search cannot see
/// (the tare wagon under a lateral acceleration hunts at 30–50 m/s and is stable again
/// above: docs/stability.md §4).
pub fn scan_stability(
    run: impl Fn(f64) -> crate::Result<DecayMeasure> + Sync,
    step: f64,
    (v_min, v_max): (f64, f64),
    tolerance: f64,
) -> Result<SpeedScan, SearchError> {
    use rayon::prelude::*;
    let cells = ((v_max - v_min) / step).floor();
    let n = if cells.is_finite() && cells >= 0.0 {
        cells as usize + 1
    } else {
        usize::MAX
    };
    let mut speeds: Vec<f64> = (0..n.min(MAX_SCAN_SPEEDS + 1))
        .map(|k| v_min + k as f64 * step)
        .collect();
    if speeds.last().is_some_and(|v| v_max - v > 1e-9 * v_max) {
        speeds.push(v_max);
    }
    if n > MAX_SCAN_SPEEDS || speeds.len() > MAX_SCAN_SPEEDS {
        return Err(SearchError::TooManySpeeds {
            speeds: n.max(speeds.len()),
            max: MAX_SCAN_SPEEDS,
        });
    }
    let measured = |v: f64| {
        run(v).map(|m| (v, m)).map_err(|e| SearchError::Run {
            speed: v,
            reason: super::run_reason(&e),
        })
    };
    let grid: Vec<(f64, DecayMeasure)> = speeds
        .par_iter()
        .map(|&v| measured(v))
        .collect::<Result<_, _>>()?;
    let bisected: Vec<(Boundary, Vec<(f64, DecayMeasure)>)> = grid
        .windows(2)
        .filter(|w| w[0].1.stable != w[1].1.stable)
        .map(|w| (w[0].0, w[0].1.stable, w[1].0))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(mut lo, lo_stable, mut hi)| {
            let mut runs = Vec::new();
            while hi - lo > tolerance {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break; // as narrow as the numbers allow
                }
                let (v, m) = measured(mid)?;
                if m.stable == lo_stable {
                    lo = mid;
                } else {
                    hi = mid;
                }
                runs.push((v, m));
            }
            let (stable_m_s, unstable_m_s) = if lo_stable { (lo, hi) } else { (hi, lo) };
            let b = Boundary {
                stable_m_s,
                unstable_m_s,
                speed_m_s: 0.5 * (lo + hi),
                onset: lo_stable,
            };
            Ok((b, runs))
        })
        .collect::<Result<_, SearchError>>()?;
    let mut runs = grid;
    let mut boundaries = Vec::new();
    for (b, r) in bisected {
        boundaries.push(b);
        runs.extend(r);
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(SpeedScan {
        step,
        range: (v_min, v_max),
        boundaries,
        runs,
    })
}

/// [`scan_stability`] of a scenario's transient runs, measured as
/// [`scenario_critical_speed`] measures them; `progress` sees every run.
pub fn scenario_scan(
    base: &crate::scenario::Scenario,
    st: &SearchSettings,
    step: f64,
    progress: &(dyn Fn(f64, &DecayMeasure) + Sync),
) -> Result<SpeedScan, SearchError> {
    let run_at = |v: f64| -> crate::Result<DecayMeasure> {
        let m = judged_run(base, st, v)?;
        progress(v, &m);
        Ok(m)
    };
    scan_stability(run_at, step, st.range, st.tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stability::{decay_measure, DecayCriterion};

    /// A measure with the given verdict.
    fn measure(stable: bool) -> crate::Result<DecayMeasure> {
        let mut m = decay_measure(
            &[0.0, 1.0, 2.0],
            &[0.0, 1.0, 2.0],
            &[0.0; 3],
            0.0,
            &DecayCriterion::default(),
        );
        m.stable = stable;
        Ok(m)
    }

    /// Catches a scan that misses a window a bracketing search cannot see (hunting at
    /// 30–50 m/s, stable above, hunting again from 68 m/s), bisects a boundary the wrong
    /// way, or lets input ask for an unbounded grid or lose a failed run.
    #[test]
    fn scan_finds_every_window() {
        let hunts = |v: f64| (30.0..50.0).contains(&v) || v >= 68.0;
        let run = |v: f64| measure(!hunts(v));
        let scan = scan_stability(run, 5.0, (5.0, 100.0), 0.25).unwrap();
        let got: Vec<(f64, bool)> = scan
            .boundaries
            .iter()
            .map(|b| (b.speed_m_s, b.onset))
            .collect();
        assert_eq!(got.len(), 3, "{got:?}");
        for ((v, onset), (want, want_onset)) in
            got.iter().zip([(30.0, true), (50.0, false), (68.0, true)])
        {
            assert!((v - want).abs() <= 0.25, "{v} vs {want}");
            assert_eq!(*onset, want_onset);
        }
        for b in &scan.boundaries {
            assert!(!hunts(b.stable_m_s) && hunts(b.unstable_m_s), "{b:?}");
            assert!((b.stable_m_s - b.unstable_m_s).abs() <= 0.25);
        }
        assert!((scan.critical_speed().unwrap() - 30.0).abs() <= 0.25);
        let as_search = scan.as_search().unwrap();
        assert_eq!(as_search.critical_speed, scan.critical_speed().unwrap());
        assert!(!hunts(as_search.bracket.0) && hunts(as_search.bracket.1));
        let w = scan.windows();
        assert_eq!(w.len(), 4);
        assert_eq!((w[0].0, w[0].2, w[3].1, w[3].2), (5.0, true, 100.0, false));
        // 20 grid speeds (5, 10, …, 100) and about 5 bisections per boundary
        assert!(
            scan.runs.len() >= 20 && scan.runs.len() <= 20 + 3 * 6,
            "{}",
            scan.runs.len()
        );
        assert!(scan.runs.windows(2).all(|r| r[0].0 < r[1].0));
        // the whole range stable: no boundary, no critical speed
        let calm = scan_stability(|_| measure(true), 10.0, (5.0, 100.0), 0.25).unwrap();
        assert!(calm.boundaries.is_empty() && calm.critical_speed().is_none());
        assert!(matches!(
            calm.as_search(),
            Err(SearchError::NoBracket {
                verdict: "stable",
                ..
            })
        ));
        assert_eq!(calm.windows(), vec![(5.0, 100.0, true)]);
        assert_eq!(calm.runs.last().unwrap().0, 100.0);
        // bounded grid, and a failed run named
        let e = scan_stability(|v| measure(v < 50.0), 1e-3, (5.0, 100.0), 0.25).unwrap_err();
        assert!(matches!(e, SearchError::TooManySpeeds { .. }), "{e}");
        let e = scan_stability(
            |v| {
                if v > 60.0 {
                    Err(crate::analysis::stability::run_failed("boom"))
                } else {
                    measure(v < 50.0)
                }
            },
            10.0,
            (5.0, 100.0),
            0.25,
        )
        .unwrap_err();
        assert!(e.to_string().contains("failed: boom"), "{e}");
    }
}
