//! Report sections of the wagon on track (issues 9 and 10): the baseline critical speeds
//! by transient runs with a history just below and just above each, the root locus, the
//! study's stability tables when a `raildyn stability --study` result is given, and the
//! curving Tables 4.8–4.11. Every figure is computed here, or read from the given study
//! result; none is typed in.

use anyhow::{anyhow, Result};

use super::document::{Artifact, Section, Table};
use super::plot::{Chart, Series};
use crate::analysis::curving_study;
use crate::analysis::eigen::{scenario_modes, FrictionTreatment};
use crate::analysis::stability::{
    scenario_critical_speed, DecayCriterion, SearchSettings, SpeedSearch, HUNTING_AMPLITUDE,
};
use crate::analysis::stability_study::{markdown, CaseResult};
use crate::scenario::{self, Scenario};
use crate::track::frame::SpeedProfile;

/// Settings of the baseline searches of the report (those of docs/stability.md §4).
fn search_settings() -> SearchSettings {
    SearchSettings {
        wheelset: 1,
        duration: 8.0,
        range: (5.0, 100.0),
        start: 40.0,
        step: 10.0,
        tolerance: 0.25,
        criterion: DecayCriterion::hunting(HUNTING_AMPLITUDE),
        tolerance_check: None,
        scan: None,
        ensemble: 1,
        tighten: 1.0,
    }
}

/// Lateral displacement of wheelset 1 against distance, for 8 s at `speed`.
fn history(base: &Scenario, speed: f64) -> Result<Vec<(f64, f64)>> {
    let mut s = base.clone();
    s.speed = SpeedProfile::Constant { speed };
    s.duration = 8.0;
    let r = crate::analysis::running::run(&s, &mut |_| {}).map_err(|e| anyhow!("{e}"))?;
    let h = r
        .history("wheelsets")
        .ok_or_else(|| anyhow!("no history"))?;
    let k = h.index("y1_m").ok_or_else(|| anyhow!("no y1"))?;
    Ok(h.column(1)
        .into_iter()
        .zip(h.column(k))
        .map(|(s, y)| (s, y * 1e3))
        .collect())
}

/// The running-stability section; `study` is the `cases` of a `raildyn stability --study`
/// result to show as the study's tables.
pub fn stability_section(study: Option<&[CaseResult]>) -> Result<Section> {
    let mut sec = Section {
        id: "stability".into(),
        title: "Running stability (seed §4.2)".into(),
        ..Default::default()
    };
    sec.paragraph("Critical speed by transient runs on straight track after the lateral impulse on wheelset 1 (25 kN tare, 100 kN laden, 50 ms half-sine), the hunting criterion (a final amplitude of wheelset 1 of 4 mm or more, the flange cycle; the small friction cycles of the sidebearers count as stable), equivalent conicity 0.2 with Polach's creep, bisection to 0.25 m/s. Method and the discussion of every deviation: docs/stability.md.");
    let st = search_settings();
    let loads = ["tare", "laden"];
    let seeds = [65.0, 61.0];
    let found: Vec<(Scenario, Result<SpeedSearch, String>)> = {
        use rayon::prelude::*;
        loads
            .par_iter()
            .map(|l| {
                let base =
                    scenario::embedded(&format!("y25_{l}_straight")).map_err(|e| e.to_string())?;
                let r = scenario_critical_speed(&base, &st, false, &|_, _| {})
                    .map_err(|e| e.to_string());
                Ok::<_, String>((base, r))
            })
            .collect::<Result<Vec<_>, String>>()
            .map_err(|e| anyhow!(e))?
    };
    let mut t = Table::new(&[
        "load",
        "critical speed [m/s]",
        "seed [m/s]",
        "deviation",
        "runs",
    ]);
    for ((l, seed), (base, r)) in loads.iter().zip(seeds).zip(&found) {
        match r {
            Ok(f) => {
                t.row(vec![
                    l.to_string(),
                    format!("{:.2}", f.critical_speed),
                    format!("{seed}"),
                    super::document::pct(100.0 * (f.critical_speed - seed) / seed),
                    f.runs.len().to_string(),
                ]);
                let below = history(base, 0.9 * f.bracket.0)?;
                let above = history(base, 1.05 * f.bracket.1)?;
                let chart = Chart::new(
                    format!(
                        "{l}: wheelset 1 after the impulse, below and above the critical speed"
                    ),
                    "distance s [m]",
                    "lateral displacement y₁ [mm]",
                )
                .with(Series::line(format!("{:.1} m/s", 0.9 * f.bracket.0), below))
                .with(Series::line(
                    format!("{:.1} m/s", 1.05 * f.bracket.1),
                    above,
                ));
                sec.figure(
                    Artifact::text(format!("stability_history_{l}.svg"), chart.to_svg()?),
                    &format!("{l}: lateral displacement of wheelset 1 at 90 % of the highest stable speed and at 105 % of the lowest unstable one"),
                );
            }
            Err(e) => t.row(vec![
                l.to_string(),
                format!("not found: {e}"),
                format!("{seed}"),
                "—".into(),
                "—".into(),
            ]),
        }
    }
    sec.table(&t);
    // root locus of the tare wagon, friction as χ dampers
    let (base, _) = &found[0];
    let mut roots = Vec::new();
    let mut damping = Vec::new();
    for k in 1..=16 {
        let v = 5.0 * k as f64;
        let mut s = base.clone();
        s.speed = SpeedProfile::Constant { speed: v };
        let r = scenario_modes(&s, FrictionTreatment::Viscous).map_err(|e| anyhow!(e))?;
        roots.extend(
            r.modes
                .iter()
                .filter(|m| m.imag > 0.1 && m.frequency_hz <= 15.0)
                .map(|m| (m.real, m.frequency_hz)),
        );
        if let Some(h) = &r.hunting {
            damping.push((v, h.damping_ratio));
        }
    }
    let locus = Chart::new(
        "Root locus, tare, 5–80 m/s (friction linearised as χ dampers)",
        "real part [1/s]",
        "frequency [Hz]",
    )
    .with(Series::points("modes up to 15 Hz", roots));
    sec.figure(
        Artifact::text("root_locus_tare.svg", locus.to_svg()?),
        "Root locus of the tare wagon (the linearised model is unstable far below the transient critical speed: docs/stability.md §4)",
    );
    let dchart = Chart::new(
        "Damping ratio of the least-damped hunting mode, tare",
        "speed [m/s]",
        "damping ratio [-]",
    )
    .with(Series::line("hunting mode", damping));
    sec.figure(
        Artifact::text("hunting_damping_tare.svg", dchart.to_svg()?),
        "Damping ratio of the least-damped hunting mode against speed (tare, χ dampers)",
    );
    match study {
        Some(cases) => {
            sec.heading("The study's Tables 4.3–4.7 and Fig. 4.3 (from the given study result)");
            sec.markdown += &markdown(cases);
            sec.markdown += "\n";
            sec.html += &format!("<pre>{}</pre>\n", super::document::escape(&markdown(cases)));
        }
        None => {
            let n = crate::analysis::stability_study::cases(
                crate::analysis::stability_study::Study::All,
                &["tare", "laden"],
            )
            .len();
            sec.paragraph(&format!("The study's tables (Tables 4.3–4.7, Fig. 4.3 and the extensions: {n} cases, about 2 min on 2 cores) are not run by the report: run `raildyn stability --study all --out DIR` and `raildyn report --stability DIR` to include them (last full run: docs/results/stability_study.md)."))
        }
    }
    Ok(sec)
}

/// The curving section: the study's Tables 4.8–4.11, computed.
pub fn curving_section() -> Result<Section> {
    let mut sec = Section {
        id: "curving".into(),
        title: "Curving (seed §4.3, Tables 4.8–4.11)".into(),
        ..Default::default()
    };
    sec.paragraph("Non-canted curves entered through a clothoid, V = √(0.6 m/s²·R), quantities at the middle of the circular part (20 m means) and over the run. Level I = equivalent conicity 0.2 with Polach's creep and a 5 mm flange stop; Level III = S1002 on UIC60 1:40 with FASTSIM. The mapping and every deviation: docs/curving.md. On R ≤ 200 m Level III tabulates the contact in wheelset yaw as well (±2Ψ0, at least 10 mrad).");
    let base =
        |load: &str| scenario::embedded(&format!("y25_{load}_straight")).map_err(|e| e.to_string());
    let out = curving_study::run_all(&base, 0.9, &|| {});
    let rows = curving_study::tables(&out);
    let mut t = Table::new(&["table", "quantity", "raildyn", "seed", "deviation", "unit"]);
    for r in &rows {
        t.row(vec![
            r.table.to_string(),
            r.label.clone(),
            r.ours
                .map_or("failed".into(), |v| super::document::sig(v, 3)),
            super::document::sig(r.seed, 3),
            r.deviation()
                .map_or("—".into(), |d| super::document::pct(100.0 * d)),
            r.unit.to_string(),
        ]);
    }
    sec.table(&t);
    for (artifact, caption) in curving_figures(&out)? {
        sec.figure(artifact, &caption);
    }
    for (run, res) in &out {
        if let Err(e) = res {
            sec.paragraph(&format!(
                "Run {} R = {} m {:?} failed: {e}",
                run.load, run.radius_m, run.level
            ));
        }
    }
    Ok(sec)
}

/// The curving charts of the report from the study's runs: wheelset 1's yaw and ΣY against
/// distance on Level III (Tables 4.10, 4.11), the leading outer wheel's Y/Q on Level I
/// (Table 4.8), one line per run; with their captions.
pub fn curving_figures(out: &[curving_study::Outcome]) -> Result<Vec<(Artifact, String)>> {
    let mut figures = Vec::new();
    use curving_study::Level;
    let charts: [(&str, &str, Level, &str, &str, f64, &str); 3] = [
        (
            "curving_yaw_level3.svg",
            "Level III: wheelset 1 yaw against distance (Table 4.10)",
            Level::III,
            "wheelsets",
            "yaw1_rad",
            1e3,
            "yaw ψ₁ [mrad]",
        ),
        (
            "curving_sum_y_level3.svg",
            "Level III: wheelset 1 track-shifting force against distance (Table 4.11)",
            Level::III,
            "wheelsets",
            "sum_y1_n",
            1e-3,
            "ΣY₁ [kN]",
        ),
        (
            "curving_y_over_q_level1.svg",
            "Level I: Y/Q of the leading outer wheel against distance (Table 4.8)",
            Level::I,
            "wheels",
            "",
            1.0,
            "Y/Q [-]",
        ),
    ];
    for (file, title, level, group, column, scale, y_label) in charts {
        let mut chart = Chart::new(title, "distance s [m]", y_label);
        for (run, res) in out {
            let Ok(c) = res else { continue };
            if run.level != level {
                continue;
            }
            let Some(h) = c.run.history(group) else {
                continue;
            };
            // Y/Q: the wheel of wheelset 1 with the largest maximum (the outer one)
            let column = if column.is_empty() {
                c.wheels
                    .iter()
                    .filter(|w| w.name.starts_with('1'))
                    .max_by(|a, b| a.max_y_over_q.total_cmp(&b.max_y_over_q))
                    .map(|w| format!("y_over_q{}", w.name))
                    .unwrap_or_default()
            } else {
                column.to_string()
            };
            let Some(k) = h.index(&column) else { continue };
            let outward = if column.starts_with("y_over_q") {
                // Y toward the field side: −Y for the right wheel ("i1")
                if column.ends_with('1') {
                    -1.0
                } else {
                    1.0
                }
            } else {
                1.0
            };
            let pts = h
                .column(1)
                .into_iter()
                .zip(h.column(k))
                .map(|(x, v)| (x, outward * scale * v))
                .collect();
            chart = chart.with(Series::line(
                format!("{}, R = {} m", run.load, run.radius_m),
                pts,
            ));
        }
        figures.push((Artifact::text(file, chart.to_svg()?), title.to_string()));
    }
    Ok(figures)
}
