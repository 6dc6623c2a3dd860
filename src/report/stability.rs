//! The study's running-stability tables (seed Tables 4.3–4.7, Fig. 4.3 and the
//! extensions) as report tables and charts, from the results of
//! [`crate::analysis::stability_study`]: each table with its notes below it, critical
//! speed against μ and χ (Tables 4.3/4.4) and against λ (Table 4.5), Fig. 4.3, and the
//! bifurcation diagram (the final amplitude of every run of the baseline searches against
//! speed). Reads results only.

use crate::analysis::LoadCase;
use crate::Result;
use serde_json::Value;

use super::document::{pct, Artifact, Section, Table};
use super::plot::{Chart, Series};
use crate::analysis::stability::HUNTING_AMPLITUDE;
use crate::analysis::stability_study::{describe, impulse_rows, CaseResult, ImpulseRow, Method};

/// One transient run of a case: its speed, final amplitude and verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPoint {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Final amplitude of the watched wheelset [m].
    pub final_amplitude_m: f64,
    /// The run's verdict.
    pub stable: bool,
}

/// A study result as the report shows it: the cases, each case's runs, and where the
/// result comes from.
#[derive(Debug, Clone, Default)]
pub struct StudyResult {
    /// The cases in study order.
    pub cases: Vec<CaseResult>,
    /// The runs of each case (empty for eigenvalue and ramp-down cases).
    pub runs: Vec<Vec<RunPoint>>,
    /// Where the result comes from (a run by this report, or a result directory with its
    /// version and date when recorded), for the provenance.
    pub origin: String,
}

impl StudyResult {
    /// From results computed in this process.
    pub fn from_cases(cases: Vec<CaseResult>, origin: String) -> Self {
        let runs = cases
            .iter()
            .map(|c| {
                c.runs
                    .iter()
                    .map(|(v, m)| RunPoint {
                        speed_m_s: *v,
                        final_amplitude_m: m.final_amplitude_m,
                        stable: m.stable,
                    })
                    .collect()
            })
            .collect();
        Self {
            cases,
            runs,
            origin,
        }
    }

    /// With the runs read from a study.json value (`cases[k].runs`: `[speed, measure]`
    /// pairs or objects with `speed_m_s`); a case whose runs cannot be read has none.
    pub fn with_runs_from(mut self, json: &Value) -> Self {
        let cases = json.get("cases").and_then(Value::as_array);
        self.runs = (0..self.cases.len())
            .map(|k| {
                let runs = cases
                    .and_then(|c| c.get(k))
                    .and_then(|c| c.get("runs"))
                    .and_then(Value::as_array);
                runs.map(|r| r.iter().filter_map(run_point).collect())
                    .unwrap_or_default()
            })
            .collect();
        self
    }
}

/// One run of a study.json, in either shape.
fn run_point(v: &Value) -> Option<RunPoint> {
    let (speed, m) = match v {
        Value::Array(a) if a.len() == 2 => (a[0].as_f64()?, &a[1]),
        Value::Object(o) => (o.get("speed_m_s")?.as_f64()?, o.get("measure").unwrap_or(v)),
        _ => return None,
    };
    Some(RunPoint {
        speed_m_s: speed,
        final_amplitude_m: m.get("final_amplitude_m")?.as_f64()?,
        stable: m.get("stable")?.as_bool()?,
    })
}

/// Heading of a table group.
fn group_title(table: &str, load: LoadCase) -> String {
    let what = match table {
        "4.3" | "4.4" => {
            format!("Table {table}: sidebearer friction μ and χ, and the Linear column")
        }
        "4.5" => "Table 4.5: equivalent conicity λ".into(),
        "4.6" => "Table 4.6: failure of one sidebearer".into(),
        "4.7" => "Table 4.7: steady lateral acceleration".into(),
        "fig4.3" => "Fig. 4.3: critical speed against the impulse peak".into(),
        "lenoir" => "Lenoir-link friction (the seed: \u{201c}no influence\u{201d})".into(),
        "ky" => "Sidebearer pad shear stiffness K_y (Table 3.4) in series".into(),
        "ramp" => "Ramp-down method, baseline".into(),
        t => format!("Table {t}"),
    };
    format!("{what}, {load}")
}

fn opt(x: Option<f64>, scale: f64, prec: usize) -> String {
    x.map_or("—".to_string(), |v| format!("{:.*}", prec, v * scale))
}

/// The groups (table, load) in study order.
fn groups(cases: &[CaseResult]) -> Vec<(String, LoadCase)> {
    let mut g: Vec<(String, LoadCase)> = Vec::new();
    for r in cases {
        let k = (r.case.table.clone(), r.case.load);
        if !g.contains(&k) {
            g.push(k);
        }
    }
    g
}

/// One group's table and its notes (numbered in the table's last column).
pub fn group_table(cases: &[CaseResult], table: &str, load: LoadCase) -> (Table, Vec<String>) {
    let mut t = Table::new(&[
        "case",
        "critical speed [m/s]",
        "seed [m/s]",
        "difference [m/s]",
        "deviation",
        "f [Hz]",
        "wavelength [m]",
        "limit cycle [mm]",
        "EN 14363 ΣY rms: stable to / unstable from [m/s]",
        "note",
    ]);
    let mut notes = Vec::new();
    for r in cases
        .iter()
        .filter(|r| r.case.table == table && r.case.load == load)
    {
        let note = if r.note.trim().is_empty() {
            "—".to_string()
        } else {
            notes.push(r.note.trim().to_string());
            format!("[{}]", notes.len())
        };
        let diff = match (r.critical_speed_m_s, r.case.seed_m_s) {
            (Some(v), Some(s)) => format!("{:+.2}", v - s),
            _ => "—".into(),
        };
        t.row(vec![
            describe(&r.case),
            opt(r.critical_speed_m_s, 1.0, 2),
            opt(r.case.seed_m_s, 1.0, 2),
            diff,
            r.deviation.map_or("—".to_string(), |d| pct(100.0 * d)),
            opt(r.frequency_hz, 1.0, 2),
            opt(r.wavelength_m, 1.0, 1),
            opt(r.limit_cycle_amplitude_m, 1e3, 2),
            format!(
                "{} / {}",
                opt(r.en14363_stable_up_to_m_s, 1.0, 2),
                opt(r.en14363_unstable_from_m_s, 1.0, 2)
            ),
            note,
        ]);
    }
    (t, notes)
}

/// Fig. 4.3: critical speed against the impulse peak, one line per load, with the seed's
/// chosen impulses and critical speeds (Tables 4.3/4.4 baselines) as crosses.
pub fn impulse_chart(rows: &[ImpulseRow], seed: &[(f64, f64)]) -> Option<Chart> {
    let mut c = Chart::new(
        "Fig. 4.3: critical speed against the impulse peak",
        "impulse peak [kN]",
        "critical speed [m/s]",
    );
    for load in LoadCase::ALL {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.load == load)
            .filter_map(|r| r.critical_speed_m_s.map(|v| (r.impulse_n / 1e3, v)))
            .collect();
        if !pts.is_empty() {
            c = c.with(Series::line(format!("raildyn, {load}"), pts));
        }
    }
    if c.series.is_empty() {
        return None;
    }
    Some(c.with(Series::crosses(
        "seed: its chosen impulse and critical speed per load",
        seed.to_vec(),
    )))
}

/// Critical speed against the sidebearer μ (Tables 4.3/4.4): one line per load and χ,
/// the seed's values as crosses in the line's colour.
fn friction_chart(cases: &[CaseResult]) -> Option<Chart> {
    let mut c = Chart::new(
        "Critical speed against sidebearer friction μ (Tables 4.3, 4.4)",
        "sidebearer friction coefficient μ [-]",
        "critical speed [m/s]",
    );
    let mut k = 0;
    for (table, load) in [("4.3", LoadCase::Laden), ("4.4", LoadCase::Tare)] {
        let mut chis: Vec<f64> = cases
            .iter()
            .filter(|r| r.case.table == table && r.case.method == Method::Transient)
            .filter_map(|r| r.case.variant.sidebearer_chi)
            .collect();
        chis.dedup();
        for chi in chis {
            let rows: Vec<&CaseResult> = cases
                .iter()
                .filter(|r| {
                    r.case.table == table
                        && r.case.method == Method::Transient
                        && r.case.variant.sidebearer_chi == Some(chi)
                })
                .collect();
            let ours: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|r| Some((r.case.variant.sidebearer_mu?, r.critical_speed_m_s?)))
                .collect();
            let seed: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|r| Some((r.case.variant.sidebearer_mu?, r.case.seed_m_s?)))
                .collect();
            if ours.is_empty() {
                continue;
            }
            c.series
                .push(Series::line(format!("{load}, χ = {chi:.2e} N·s/m"), ours).coloured_as(k));
            c.series
                .push(Series::crosses(format!("seed, {load}, χ = {chi:.2e}"), seed).coloured_as(k));
            k += 1;
        }
    }
    (!c.series.is_empty()).then_some(c)
}

/// Critical speed against the equivalent conicity (Table 4.5).
fn conicity_chart(cases: &[CaseResult]) -> Option<Chart> {
    let rows: Vec<&CaseResult> = cases.iter().filter(|r| r.case.table == "4.5").collect();
    let ours: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| Some((r.case.variant.conicity?, r.critical_speed_m_s?)))
        .collect();
    if ours.is_empty() {
        return None;
    }
    let seed: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| Some((r.case.variant.conicity?, r.case.seed_m_s?)))
        .collect();
    let load = rows.first().map_or("", |r| r.case.load.name());
    Some(
        Chart::new(
            "Critical speed against equivalent conicity λ (Table 4.5)",
            "equivalent conicity λ [-]",
            "critical speed [m/s]",
        )
        .with(Series::line(format!("raildyn, {load}"), ours))
        .with(Series::crosses(format!("seed, {load}"), seed).coloured_as(0)),
    )
}

/// The bifurcation diagram: the final amplitude of every run of the baseline searches
/// (the first transient case of Tables 4.3/4.4) against speed, stable and hunting runs
/// apart, with the hunting amplitude as a level.
fn bifurcation_chart(study: &StudyResult) -> Option<Chart> {
    let mut c = Chart::new(
        "Final amplitude of wheelset 1 against speed (baseline searches)",
        "speed [m/s]",
        "final lateral amplitude of wheelset 1 [mm]",
    );
    let mut span = (f64::INFINITY, f64::NEG_INFINITY);
    for (k, (table, load)) in [("4.4", LoadCase::Tare), ("4.3", LoadCase::Laden)]
        .iter()
        .enumerate()
    {
        let Some(i) = study
            .cases
            .iter()
            .position(|r| r.case.table == *table && r.case.method == Method::Transient)
        else {
            continue;
        };
        let runs = study.runs.get(i).map_or(&[][..], |r| r.as_slice());
        let pick = |stable: bool| -> Vec<(f64, f64)> {
            runs.iter()
                .filter(|p| p.stable == stable)
                .map(|p| (p.speed_m_s, 1e3 * p.final_amplitude_m))
                .collect()
        };
        for p in runs {
            span = (span.0.min(p.speed_m_s), span.1.max(p.speed_m_s));
        }
        let (s, u) = (pick(true), pick(false));
        if s.is_empty() && u.is_empty() {
            continue;
        }
        c.series
            .push(Series::points(format!("{load}: stable runs"), s).coloured_as(2 * k));
        c.series
            .push(Series::crosses(format!("{load}: hunting runs"), u).coloured_as(2 * k + 1));
    }
    if c.series.is_empty() {
        return None;
    }
    c.series.push(
        Series::levels(
            format!("hunting amplitude {} mm", 1e3 * HUNTING_AMPLITUDE),
            &[1e3 * HUNTING_AMPLITUDE],
            span,
        )
        .coloured_as(6),
    );
    Some(c)
}

/// The study's tables and charts as blocks of `sec`.
pub fn add_study(
    sec: &mut Section,
    study: &StudyResult,
    seed_impulse: &[(f64, f64)],
) -> Result<()> {
    let cases = &study.cases;
    for (table, load) in groups(cases) {
        sec.heading(&group_title(&table, load));
        let (t, notes) = group_table(cases, &table, load);
        sec.table(&t);
        sec.notes(notes);
    }
    let mut csv = Table::new(&[
        "table",
        "load",
        "case",
        "method",
        "critical_speed_m_s",
        "seed_m_s",
        "frequency_hz",
        "wavelength_m",
        "limit_cycle_amplitude_m",
        "note",
    ]);
    for r in cases {
        let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
        csv.row(vec![
            r.case.table.clone(),
            r.case.load.to_string(),
            describe(&r.case),
            format!("{:?}", r.case.method).to_lowercase(),
            f(r.critical_speed_m_s),
            f(r.case.seed_m_s),
            f(r.frequency_hz),
            f(r.wavelength_m),
            f(r.limit_cycle_amplitude_m),
            r.note.clone(),
        ]);
    }
    sec.files(
        "Data",
        vec![Artifact::text("stability_study.csv", csv.csv())],
    );
    let rows = impulse_rows(cases);
    if let Some(c) = impulse_chart(&rows, seed_impulse) {
        sec.figure(
            Artifact::text("stability_fig4_3_impulse.svg", c.to_svg()?),
            "Fig. 4.3: critical speed by transient runs against the peak of the lateral impulse on wheelset 1 (50 ms half-sine), each load; crosses: the impulse the seed chose per load and its critical speed there",
        );
    }
    if let Some(c) = friction_chart(cases) {
        sec.figure(
            Artifact::text("stability_mu_chi.svg", c.to_svg()?),
            "Tables 4.3 (laden) and 4.4 (tare) as a chart: critical speed against the sidebearer friction coefficient μ for both regularisation slopes χ; crosses: the seed's values",
        );
    }
    if let Some(c) = conicity_chart(cases) {
        sec.figure(
            Artifact::text("stability_conicity.svg", c.to_svg()?),
            "Table 4.5 as a chart: critical speed against the equivalent conicity λ of the contact; crosses: the seed's values",
        );
    }
    if let Some(c) = bifurcation_chart(study) {
        sec.figure(
            Artifact::text("stability_bifurcation.svg", c.to_svg()?),
            "Bifurcation diagram from the baseline searches: the final amplitude of wheelset 1 of every transient run against its speed (dots stable, crosses hunting); the critical speed lies between the highest stable and the lowest hunting run",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a study.json whose runs are not read back in either shape (pairs, objects),
    /// and a note that is lost from its table.
    #[test]
    fn runs_are_read_in_both_shapes() {
        let pair = serde_json::json!([42.0, {"final_amplitude_m": 0.005, "stable": false}]);
        let obj =
            serde_json::json!({"speed_m_s": 30.0, "final_amplitude_m": 0.001, "stable": true});
        assert_eq!(
            run_point(&pair),
            Some(RunPoint {
                speed_m_s: 42.0,
                final_amplitude_m: 0.005,
                stable: false
            })
        );
        assert_eq!(run_point(&obj).map(|p| p.speed_m_s), Some(30.0));
        assert_eq!(run_point(&serde_json::json!("x")), None);
        let cases = crate::analysis::stability_study::cases(
            crate::analysis::stability_study::Study::Failure,
            &[LoadCase::Tare],
        )
        .unwrap();
        let results: Vec<CaseResult> = cases
            .into_iter()
            .map(|case| CaseResult {
                case,
                critical_speed_m_s: None,
                frequency_hz: None,
                wavelength_m: None,
                limit_cycle_amplitude_m: None,
                en14363_stable_up_to_m_s: None,
                en14363_unstable_from_m_s: None,
                deviation: None,
                runs: Vec::new(),
                note: "not run | here".into(),
                wall_s: 0.0,
            })
            .collect();
        let (t, notes) = group_table(&results, "4.6", LoadCase::Tare);
        assert_eq!(t.rows.len(), results.len());
        assert_eq!(notes.len(), results.len());
        assert!(t
            .rows
            .iter()
            .all(|r| r.last().is_some_and(|c| c.starts_with('['))));
    }
}
