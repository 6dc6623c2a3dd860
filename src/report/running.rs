//! Report sections of the wagon on track: the baseline critical speeds by transient runs
//! with a history just below and just above each, the root locus of each load coloured by
//! speed with the least-damped modes, the study's stability tables (from
//! [`super::stability`]), and the curving Tables 4.8–4.11 with Y/Q and ΣY against the
//! curve radius. Every figure is computed here, or read from the given study result; none
//! is typed in.

use crate::analysis::LoadCase;
use crate::{Error, Result};

use super::document::{Artifact, Section, Table};
use super::plot::{Chart, Series};
use crate::analysis::curving_study;
use crate::analysis::eigen::{scenario_modes, FrictionTreatment};
use crate::analysis::stability::{
    scenario_critical_speed, DecayCriterion, SearchSettings, SpeedSearch, HUNTING_AMPLITUDE,
};
use crate::scenario::{self, Scenario};
use crate::track::frame::SpeedProfile;

/// Settings of the baseline searches of the report (those of `raildyn stability`).
pub fn search_settings() -> SearchSettings {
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
    let r = crate::analysis::running::run(&s, &mut |_| {})?;
    let h = r
        .history("wheelsets")
        .ok_or_else(|| Error::analysis("report run", "no history"))?;
    let k = h
        .index("y1_m")
        .ok_or_else(|| Error::analysis("report run", "no y1 column"))?;
    Ok(h.column(1)
        .into_iter()
        .zip(h.column(k))
        .map(|(s, y)| (s, y * 1e3))
        .collect())
}

/// The running-stability section; `study`: the study's result to show as its tables
/// (`None`: the study was skipped).
pub fn stability_section(study: Option<&super::stability::StudyResult>) -> Result<Section> {
    let mut sec = Section {
        id: "stability".into(),
        title: "Running stability (seed §4.2)".into(),
        ..Default::default()
    };
    sec.paragraph("Critical speed by transient runs on straight track after the lateral impulse on wheelset 1 (25 kN tare, 100 kN laden, 50 ms half-sine), the hunting criterion (a final amplitude of wheelset 1 of 4 mm or more, the flange cycle; the small friction cycles of the sidebearers count as stable), equivalent conicity 0.2 with Polach's creep, bisection to 0.25 m/s. Method and the discussion of every deviation: docs/stability.md.");
    let st = search_settings();
    let loads = LoadCase::ALL;
    let seeds = [65.0, 61.0];
    let found: Vec<(Scenario, crate::Result<SpeedSearch>)> = {
        use rayon::prelude::*;
        loads
            .par_iter()
            .map(|l| {
                let base = scenario::embedded(&format!("y25_{l}_straight"))?;
                let r = scenario_critical_speed(&base, &st, false, &|_, _| {})
                    .map_err(crate::Error::from);
                Ok::<_, crate::Error>((base, r))
            })
            .collect::<Result<Vec<_>>>()?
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
    for (base, load) in found.iter().map(|(b, _)| b).zip(loads) {
        locus_figures(&mut sec, base, load.name())?;
    }
    match study {
        Some(st) => {
            sec.heading("The study's Tables 4.3–4.7 and Fig. 4.3");
            sec.paragraph(&format!("Every case of the study ({} cases; {}). The notes below each table say how each critical speed was found.", st.cases.len(), st.origin));
            super::stability::add_study(&mut sec, st, &[(100.0, seeds[1]), (25.0, seeds[0])])?;
        }
        None => {
            let n = crate::analysis::stability_study::cases(
                crate::analysis::stability_study::Study::All,
                &LoadCase::ALL,
            )?
            .len();
            sec.paragraph(&format!("The study's tables (Tables 4.3–4.7, Fig. 4.3 and the extensions: {n} cases, about 2 min on 2 cores) were skipped (`--quick`): run `raildyn report` without it, or include a result with `raildyn report --stability DIR`."))
        }
    }
    Ok(sec)
}

/// Speeds of the root locus [m/s]: 5 to 80 in steps of 5.
const LOCUS_SPEEDS: std::ops::RangeInclusive<u32> = 1..=16;

/// Root locus of `load` (friction linearised as χ dampers), one colour per speed, the
/// damping ratio of the least-damped hunting mode against speed, and the least-damped
/// oscillatory modes at the middle speed with their dominant coordinates.
fn locus_figures(sec: &mut Section, base: &Scenario, load: &str) -> Result<()> {
    use super::plot::palette::sequential;
    let n = LOCUS_SPEEDS.count() as f64;
    let mut locus = Chart::new(
        format!("Root locus, {load}: modes up to 15 Hz"),
        "real part of the eigenvalue [1/s]",
        "frequency [Hz]",
    );
    let mut damping = Vec::new();
    let mut middle = None;
    for k in LOCUS_SPEEDS {
        let v = 5.0 * f64::from(k);
        let mut s = base.clone();
        s.speed = SpeedProfile::Constant { speed: v };
        let r = scenario_modes(&s, FrictionTreatment::Viscous)?;
        let pts: Vec<(f64, f64)> = r
            .modes
            .iter()
            .filter(|m| m.imag > 0.1 && m.frequency_hz <= 15.0)
            .map(|m| (m.real, m.frequency_hz))
            .collect();
        let colour = sequential((f64::from(k) - 1.0) / (n - 1.0));
        locus
            .series
            .push(Series::points(format!("{v:.0} m/s"), pts).in_colour(colour));
        if let Some(h) = &r.hunting {
            damping.push((v, h.damping_ratio));
        }
        if k == 8 {
            middle = Some((v, r.modes));
        }
    }
    sec.figure(
        Artifact::text(format!("root_locus_{load}.svg"), locus.to_svg()?),
        &format!("Root locus of the {load} wagon, friction linearised as viscous dampers of slope χ, at 5–80 m/s (colour: speed, dark blue slow to olive fast); the linearised model is unstable far below the transient critical speed (docs/stability.md)"),
    );
    let dchart = Chart::new(
        format!("Least-damped hunting mode, {load}"),
        "speed [m/s]",
        "damping ratio [-]",
    )
    .with(Series::line("hunting mode", damping));
    sec.figure(
        Artifact::text(format!("hunting_damping_{load}.svg"), dchart.to_svg()?),
        &format!(
            "Damping ratio of the least-damped hunting mode against speed ({load}, χ dampers)"
        ),
    );
    if let Some((v, modes)) = middle {
        let mut t = Table::new(&[
            "f [Hz]",
            "Re λ [1/s]",
            "damping ratio",
            "dominant coordinates (share of |v|²)",
        ]);
        for m in modes
            .iter()
            .filter(|m| m.imag > 0.1 && m.frequency_hz <= 15.0)
            .take(6)
        {
            let shape: Vec<String> = m
                .dominant
                .iter()
                .take(4)
                .map(|d| format!("{} {:.0} %", d.coordinate, 100.0 * d.share))
                .collect();
            t.row(vec![
                super::document::sig(m.frequency_hz, 3),
                super::document::sig(m.real, 3),
                super::document::sig(m.damping_ratio, 3),
                shape.join(", "),
            ]);
        }
        sec.heading(&format!(
            "Mode shapes of the least-damped modes, {load}, {v:.0} m/s"
        ));
        sec.table(&t);
    }
    Ok(())
}

/// The curving section: the study's Tables 4.8–4.11, computed.
pub fn curving_section() -> Result<Section> {
    let mut sec = Section {
        id: "curving".into(),
        title: "Curving (seed §4.3, Tables 4.8–4.11)".into(),
        ..Default::default()
    };
    sec.paragraph("Non-canted curves entered through a clothoid, V = √(0.6 m/s²·R), quantities at the middle of the circular part (20 m means) and over the run. Level I = equivalent conicity 0.2 with Polach's creep and a 5 mm flange stop; Level III = S1002 on UIC60 1:40 with FASTSIM. The mapping and every deviation: docs/curving.md. On R ≤ 200 m Level III tabulates the contact in wheelset yaw as well (±2Ψ0, at least 10 mrad).");
    let base = |load: &str| -> Result<Scenario> {
        Ok(scenario::embedded(&format!("y25_{load}_straight"))?)
    };
    let out = curving_study::run_all(&base, 0.9, &|| {});
    let rows = curving_study::tables(&out);
    let mut t = Table::new(&[
        "table",
        "quantity",
        "raildyn",
        "seed",
        "difference",
        "deviation",
        "unit",
    ]);
    for r in &rows {
        // the largest |seed| of the same table and unit: the scale "near zero" refers to
        let scale = rows
            .iter()
            .filter(|q| q.table == r.table && q.unit == r.unit)
            .fold(0.0f64, |m, q| m.max(q.seed.abs()));
        let relative = r.ours.is_some_and(|o| {
            o.signum() == r.seed.signum() && r.seed.abs() > super::slant::NEAR_ZERO * scale
        });
        t.row(vec![
            r.table.to_string(),
            r.label.clone(),
            r.ours
                .map_or("failed".into(), |v| super::document::sig(v, 3)),
            super::document::sig(r.seed, 3),
            r.ours.map_or("—".into(), |o| {
                format!("{:+}", super::document::sig(o - r.seed, 3))
            }),
            match r.deviation() {
                Some(d) if relative => super::document::pct(100.0 * d),
                _ => "— (seed near 0 or of the other sign)".into(),
            },
            r.unit.to_string(),
        ]);
    }
    sec.table(&t);
    sec.paragraph("Difference: raildyn − seed. The relative deviation is given only where the seed's value has raildyn's sign and is not near zero (more than a tenth of the largest of its table in that unit): for a signed sum near zero a ratio says nothing.");
    for (artifact, caption) in curving_figures(&out)? {
        sec.figure(artifact, &caption);
    }
    for (artifact, caption) in radius_figures(&out)? {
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

/// Y/Q and ΣY against the curve radius: the largest of the run (over the wheels, over the
/// wheelsets) per load and level, with the Nadal and Prud'homme limits of the runs.
fn radius_figures(out: &[curving_study::Outcome]) -> Result<Vec<(Artifact, String)>> {
    use curving_study::Level;
    let mut yq = Chart::new(
        "Largest Y/Q against curve radius",
        "curve radius R [m]",
        "max Y/Q [-]",
    );
    let mut sy = Chart::new(
        "Largest ΣY against curve radius",
        "curve radius R [m]",
        "max ΣY [kN]",
    );
    yq.x_log = true;
    sy.x_log = true;
    let mut nadal = Vec::new();
    let mut prudhomme = Vec::new();
    let mut k = 0;
    for level in [Level::I, Level::III] {
        for load in LoadCase::ALL {
            let mut a = Vec::new();
            let mut b = Vec::new();
            for (run, res) in out {
                let Ok(c) = res else { continue };
                if run.level != level || run.load != load {
                    continue;
                }
                let max_yq = c
                    .wheels
                    .iter()
                    .map(|w| w.max_y_over_q)
                    .fold(f64::NAN, f64::max);
                let max_sy = c
                    .wheelsets
                    .iter()
                    .map(|w| w.max_sum_y_n.abs())
                    .fold(f64::NAN, f64::max);
                a.push((run.radius_m, max_yq));
                b.push((run.radius_m, 1e-3 * max_sy));
                if let Some(l) = c.nadal_limit {
                    nadal.push((run.radius_m, l));
                }
                prudhomme.push((run.radius_m, load, 1e-3 * c.prudhomme_limit_n));
            }
            if a.is_empty() {
                continue;
            }
            a.sort_by(|p, q| p.0.total_cmp(&q.0));
            b.sort_by(|p, q| p.0.total_cmp(&q.0));
            let label = format!("{load}, Level {level:?}");
            let (sa, sb) = if a.len() > 1 {
                (Series::line(label.clone(), a), Series::line(label, b))
            } else {
                (Series::points(label.clone(), a), Series::points(label, b))
            };
            yq.series.push(sa.coloured_as(k));
            sy.series.push(sb.coloured_as(k));
            k += 1;
        }
    }
    if let Some(l) = nadal.first().map(|p| p.1) {
        let (lo, hi) = nadal.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
        yq.series.push(
            Series::levels(
                format!("Nadal limit {}", super::document::sig(l, 2)),
                &[l],
                (lo, hi),
            )
            .coloured_as(6),
        );
    }
    for (j, load) in LoadCase::ALL.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = prudhomme
            .iter()
            .filter(|p| p.1 == *load)
            .map(|p| (p.0, p.2))
            .collect();
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        pts.dedup_by(|p, q| p.0 == q.0);
        if !pts.is_empty() {
            sy.series.push(
                Series::crosses(format!("Prud'homme limit, {load}"), pts).coloured_as(6 + 2 * j),
            );
        }
    }
    let mut figures = Vec::new();
    if !yq.series.is_empty() {
        figures.push((Artifact::text("curving_y_over_q_radius.svg", yq.to_svg()?), "The largest Y/Q of any wheel in each curving run against the curve radius (Tables 4.8/4.9 runs), per load and contact level, with the Nadal limit".to_string()));
        figures.push((Artifact::text("curving_sum_y_radius.svg", sy.to_svg()?), "The largest track-shifting force ΣY of any wheelset in each run against the curve radius, with the Prud'homme limit of each load".to_string()));
    }
    Ok(figures)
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
