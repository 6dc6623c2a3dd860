//! `raildyn report`: run every study on the embedded data, the stability study included,
//! and write `report/index.html` and `report/README.md`. Progress goes to stderr: one line
//! per stage, and a bar (or, when stderr is not a terminal, a line) per study case.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};

use super::axlebox::{load_models, run_case};
use super::slant::run_study;
use super::wagon::load_wagon;
use crate::analysis::axlebox::AxleboxSettings;
use crate::analysis::slant::SlantSettings;
use crate::analysis::stability_study::{self as study, StudySettings};
use crate::analysis::LoadCase;
use crate::contact::conicity::s1002_uic60_study;
use crate::contact::validation::en15302_reference_cases;
use crate::report::axlebox::AxleboxComparison;
use crate::report::contact::ContactComparison;
use crate::report::document::{self, Artifact, Table};
use crate::report::provenance::{self, Provenance};
use crate::report::slant::SlantComparison;
use crate::report::stability::StudyResult;

/// Flags of `raildyn report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (replaced atomically).
    #[arg(long, default_value = "report", value_name = "DIR")]
    pub out: PathBuf,
    /// Take the stability study (Tables 4.3–4.7, Fig. 4.3) from this result instead of
    /// running it: a directory with the study.json of `raildyn stability --study all --out
    /// DIR` or of an earlier report (`report/stability`).
    #[arg(long, value_name = "DIR", conflicts_with = "quick")]
    pub stability: Option<PathBuf>,
    /// Skip the stability study (about 3½ min on 2 cores); the report says it is missing.
    #[arg(long)]
    pub quick: bool,
}

/// Progress of the report's stages on stderr (stages may run on two threads: each line is
/// whole, numbered in the order the stages started).
struct Stages {
    total: usize,
    started: AtomicUsize,
    start: Instant,
}

impl Stages {
    fn new(total: usize) -> Self {
        Self {
            total,
            started: AtomicUsize::new(0),
            start: Instant::now(),
        }
    }

    /// Run one stage, with a line before and after it.
    fn run<T>(&self, what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let k = 1 + self.started.fetch_add(1, Ordering::Relaxed);
        eprintln!("raildyn report [{k}/{}] {what} …", self.total);
        let t = Instant::now();
        let r = f()?;
        eprintln!(
            "raildyn report [{k}/{}] {what}: done in {:.1} s ({:.0} s in all)",
            self.total,
            t.elapsed().as_secs_f64(),
            self.start.elapsed().as_secs_f64()
        );
        Ok(r)
    }
}

/// The integrator settings of each study, as a table.
fn solver_table(axlebox: &AxleboxSettings, slant: &SlantSettings) -> Result<Table> {
    let mut t = Table::new(&[
        "study",
        "method",
        "rtol",
        "atol position [m]",
        "atol velocity [m/s]",
    ]);
    let mut row = |name: &str, o: &crate::solver::OdeSettings| {
        t.row(vec![
            name.to_string(),
            format!("{:?}", o.method),
            format!("{:e}", o.rtol),
            format!("{:e}", o.atol_position),
            format!("{:e}", o.atol_velocity),
        ]);
    };
    row("axle box", &axlebox.ode);
    row("slant tests", &slant.ode);
    for load in ["tare", "laden"] {
        let s = crate::scenario::embedded(&format!("y25_{load}_straight"))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        row(
            &format!("running: stability and curving ({load} scenario)"),
            &s.ode,
        );
    }
    Ok(t)
}

/// The embedded input files, attached under their kind's folder.
fn inputs() -> Vec<(&'static str, Vec<Artifact>)> {
    let files = |dir: &str, list: &[(&str, &str)]| -> Vec<Artifact> {
        list.iter()
            .map(|(name, text)| Artifact::text(format!("{dir}/{name}.toml"), *text))
            .collect()
    };
    vec![
        (
            "Vehicle model files",
            files("models", crate::model::EMBEDDED),
        ),
        (
            "Study files",
            files("studies", crate::model::EMBEDDED_STUDIES),
        ),
        (
            "Scenario files",
            files("scenarios", crate::scenario::EMBEDDED),
        ),
        (
            "Track files",
            files("tracks", crate::track::geometry_file::EMBEDDED),
        ),
    ]
}

/// Run the whole stability study on the embedded scenarios, with a progress bar (a line
/// per case when stderr is not a terminal).
fn run_stability_study(prov: &Provenance) -> Result<(StudyResult, Artifact)> {
    let cases = study::cases(study::Study::All, &crate::analysis::LoadCase::ALL)?;
    let base = |load: &str| {
        crate::scenario::embedded(&format!("y25_{load}_straight"))
            .map_err(|e| crate::Error::analysis("stability study", e))
    };
    let search = crate::report::running::search_settings();
    let settings = StudySettings {
        search,
        eigen_range: search.range,
    };
    let bars = super::progress::Bars::new();
    let pb = bars.cases("stability study", cases.len());
    let results = study::run_cases(&cases, &base, &settings, &|r| {
        pb.done(&format!(
            "Table {} {}, {} ({:.1} s)",
            r.case.table,
            r.case.load,
            study::describe(&r.case),
            r.wall_s
        ));
    });
    pb.finish();
    let file_settings = crate::analysis::study_file::FileSettings::new(
        study::Study::All,
        &crate::analysis::LoadCase::ALL,
        settings,
    );
    let mut json = crate::analysis::study_file::to_json(&file_settings, &results);
    json["provenance"] = serde_json::to_value(prov)?;
    let file = Artifact::text(
        "stability/study.json",
        serde_json::to_string_pretty(&json)? + "\n",
    );
    let origin = format!("run by this report, {}", prov.line());
    Ok((StudyResult::from_cases(results, origin), file))
}

/// Read a study result directory, with its runs and its recorded provenance (or the
/// file's modification time when it records none).
fn read_stability(dir: &std::path::Path) -> Result<StudyResult> {
    let path = dir.join("study.json");
    // one strict read: the cases with their runs, and the recorded provenance
    let read = crate::analysis::study_file::read(&path)?;
    let recorded = read
        .provenance
        .clone()
        .and_then(|p| serde_json::from_value::<Provenance>(serde_json::Value::Object(p)).ok());
    let origin = match recorded {
        Some(p) => format!("read from {}, computed by {}", path.display(), p.line()),
        None => {
            let modified = std::fs::metadata(&path)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or("unknown".into(), |d| provenance::iso8601(d.as_secs()));
            format!(
                "read from {} (its version and date are not recorded in it; file modified {modified})",
                path.display()
            )
        }
    };
    let runs = read
        .cases
        .iter()
        .map(|c| {
            c.runs
                .iter()
                .map(|(v, m)| crate::report::stability::RunPoint {
                    speed_m_s: *v,
                    final_amplitude_m: m.final_amplitude_m,
                    stable: m.stable,
                })
                .collect()
        })
        .collect();
    Ok(StudyResult {
        cases: read.cases,
        runs,
        origin,
    })
}

/// Run `raildyn report`.
pub fn run_cmd(args: Args) -> Result<ExitCode> {
    super::output::check_replaceable(&args.out, "--out")?;
    let prov = Provenance::current();
    // a given result is read (and checked) before any work
    let given = match &args.stability {
        Some(d) => Some(read_stability(d)?),
        None => None,
    };
    let run_study_here = given.is_none() && !args.quick;
    let stages = Stages::new(13 + usize::from(run_study_here));
    let axlebox_settings = AxleboxSettings::default();
    let models = load_models(&[])?;
    let slant_settings = SlantSettings::default();
    // the rig studies (axle box, slant tests: about 3 s) beside the contact and track
    // sections (about 3 s), one per core
    let rig_stages = || {
        let mut sections = Vec::new();
        let mut appendix = Vec::new();
        let mut completed = true;
        for case in ["tare", "laden"] {
            let responses = stages.run(&format!("axle box, {case}"), || {
                Ok(run_case(&models, case, &axlebox_settings)?)
            })?;
            completed &= responses.iter().all(|r| r.completed());
            sections.push(
                AxleboxComparison {
                    case,
                    responses: &responses,
                }
                .section(),
            );
        }
        for load in LoadCase::ALL {
            let r = stages.run(&format!("slant tests, {}", load.name()), || {
                let m = load_wagon(None, load)?;
                Ok(run_study(&m, &slant_settings)?)
            })?;
            completed &= r.completed();
            let cmp = SlantComparison {
                load,
                result: &r,
                seed: Some(super::wagon::seed_table(load)),
            };
            sections.push(cmp.section());
            appendix.push(cmp.friction_appendix());
        }
        Ok::<_, anyhow::Error>((sections, appendix, completed))
    };
    let contact_stages = || {
        let conicity = stages.run("wheel-rail contact: conicity", || {
            let study = s1002_uic60_study().context("S1002/UIC60 equivalent conicity study")?;
            let cases = en15302_reference_cases().context("EN 15302 Annex E reference cases")?;
            Ok(ContactComparison {
                study: &study,
                cases: &cases,
            }
            .section()?)
        })?;
        let geometry = stages.run("wheel-rail contact: geometry", || {
            use crate::contact::conicity::{STUDY_DY, STUDY_Y_MAX};
            use crate::contact::geometry::WheelRailPair;
            use crate::contact::geometry_table::ContactGeometryTable;
            use crate::contact::track_setup::TrackSetup;
            let pair = WheelRailPair::symmetric(
                &crate::contact::s1002::s1002(),
                &crate::contact::rail_60e1::rail_60e1(),
                TrackSetup::default(),
            )?;
            let table = ContactGeometryTable::build(&pair, STUDY_Y_MAX, STUDY_DY)
                .context("S1002/UIC60 contact geometry table")?;
            Ok(crate::report::geometry::geometry_section(&pair, &table)?)
        })?;
        let creep = stages.run(
            "creep forces",
            || Ok(crate::report::creep::creep_section()?),
        )?;
        let track = stages.run("track irregularities", || {
            Ok(crate::report::track::irregularity_section()?)
        })?;
        Ok::<_, anyhow::Error>([conicity, geometry, creep, track])
    };
    let (rig, contact) = rayon::join(rig_stages, contact_stages);
    let (mut sections, appendix, mut ok) = rig?;
    sections.extend(contact?);
    let (study_result, study_file) = if run_study_here {
        let (r, f) = stages.run(
            "stability study (every case, about 3½ min on 2 cores)",
            || run_stability_study(&prov),
        )?;
        (Some(r), Some(f))
    } else {
        (given, None)
    };
    // the four sections after the study are independent single-threaded computations
    // (about 46 s together): two on each core, paired by their measured times (13 + 11 s
    // and 15 + 9 s), pushed in their order
    let stability_stage = || {
        stages.run("running stability: baseline and root loci", || {
            crate::report::running::stability_section(study_result.as_ref())
                .context("running-stability section")
        })
    };
    let curving_stage = || {
        stages.run("curving", || {
            crate::report::running::curving_section().context("curving section")
        })
    };
    let frame_stage = || {
        stages.run(
            "flexible bogie frame: slant tests over its stiffness",
            || {
                let mut sweeps = Vec::new();
                let mut settled = true;
                for load in LoadCase::ALL {
                    let s = crate::analysis::frame_sweep::run_sweep(
                        load.name(),
                        &slant_settings,
                        &mut |_, _| {},
                    )?;
                    settled &= s
                        .points
                        .iter()
                        .all(|p| p.result.completed() && p.result.settled());
                    sweeps.push(s);
                }
                Ok((crate::report::frame_sweep::section(&sweeps), settled))
            },
        )
    };
    let twist_stage = || {
        stages.run("derailment on twisted track", || {
            use crate::analysis::twist_derailment::{cases, run_case};
            let mut results = Vec::new();
            for c in cases(&["tare", "laden"], &[false, true]) {
                results.push(
                    run_case(&c, &mut |_| {})
                        .map_err(|e| anyhow::anyhow!("{}: {e}", c.scenario_name()))?,
                );
            }
            Ok(
                crate::report::twist_derailment::TwistDerailmentReport { results: &results }
                    .section(),
            )
        })
    };
    let ((stability, frames), (twist, curving)) = rayon::join(
        || (stability_stage(), frame_stage()),
        || (twist_stage(), curving_stage()),
    );
    let mut stability = stability?;
    if let Some(f) = study_file {
        stability.files(
            "The study's result (`raildyn report --stability DIR` reads it again)",
            vec![f],
        );
    }
    let (frames, settled) = frames?;
    ok &= settled;
    sections.extend([stability, curving?, frames, twist?]);
    let stability_origin = study_result
        .as_ref()
        .map_or_else(|| "skipped (--quick)".to_string(), |s| s.origin.clone());
    sections.extend(appendix);
    sections.push(provenance::section(
        &prov,
        &solver_table(&axlebox_settings, &slant_settings)?,
        &stability_origin,
        inputs(),
    ));
    stages.run("writing the report", || {
        document::write(
            &args.out,
            "raildyn report: Y25 freight wagon with friction dampers, and wheel-rail contact",
            &format!(
                "Study reproduced: \u{201c}Simulation of a freight bogie with friction dampers\u{201d} (the seed study; the copy raildyn works from names no authors, institution, venue or year, and its reference list is empty, so it is cited by title). Results computed by {} on the embedded Y25 data, beside the seed study's tables: the Lenoir-link axle box (Tables 3.1/3.2), the wagon on the twist rig (Tables 4.1/4.2, Fig. 4.2), the wheel-rail contact (S1002/UIC60 conicity, EN 15302 Annex E validation, creep laws), the track irregularities, the running stability (baseline critical speeds, root loci, Tables 4.3–4.7 and Fig. 4.3) and curving (Tables 4.8–4.11). Provenance, solver settings and every input file: the last section.",
                prov.line()
            ),
            &sections,
        )
        .with_context(|| format!("writing the report into {}", args.out.display()))
    })?;
    super::print_out(&format!(
        "report written to {}\n",
        args.out.join("index.html").display()
    ))?;
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a study result that the report cannot read back: the cases, each case's runs
    /// and the recorded provenance of a study.json written as the report writes it, and the
    /// file's date when it records none.
    #[test]
    fn a_study_result_reads_back_with_its_runs_and_origin() {
        let dir = std::env::temp_dir().join(format!("raildyn-report-study-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut cases: Vec<study::CaseResult> =
            study::cases(study::Study::Anc, &[crate::analysis::LoadCase::Tare])
                .unwrap()
                .into_iter()
                .map(|case| study::CaseResult {
                    deviation: case.seed_m_s.map(|s| (50.0 - s) / s),
                    case,
                    critical_speed_m_s: Some(50.0),
                    frequency_hz: None,
                    wavelength_m: None,
                    limit_cycle_amplitude_m: None,
                    en14363_stable_up_to_m_s: None,
                    en14363_unstable_from_m_s: None,
                    runs: Vec::new(),
                    note: String::new(),
                    wall_s: 0.0,
                })
                .collect();
        cases.truncate(1);
        let run = |speed: f64, amplitude: f64, stable: bool| {
            let m = crate::analysis::stability::DecayMeasure {
                peak_amplitude_m: amplitude,
                final_amplitude_m: amplitude,
                final_growth: 1.0,
                offset_m: 0.0,
                decay_rate_per_m: 0.0,
                frequency_hz: 2.0,
                wavelength_m: 10.0,
                stable,
                duration_s: 8.0,
                sum_y_rms_n: 1e3,
                sum_y_rms_limit_n: 1e4,
                impulse_scale: 1.0,
            };
            (speed, m)
        };
        cases[0].runs = vec![run(40.0, 0.001, true), run(60.0, 0.006, false)];
        let search = crate::report::running::search_settings();
        let settings = StudySettings {
            search,
            eigen_range: search.range,
        };
        let file = crate::analysis::study_file::FileSettings::new(
            study::Study::Anc,
            &[crate::analysis::LoadCase::Tare],
            settings,
        );
        let prov = Provenance::current();
        let mut json = crate::analysis::study_file::to_json(&file, &cases);
        json["provenance"] = serde_json::to_value(&prov).unwrap();
        std::fs::write(dir.join("study.json"), json.to_string()).unwrap();
        let r = read_stability(&dir).unwrap();
        assert_eq!(r.cases.len(), 1);
        assert_eq!(r.runs[0].len(), 2);
        assert!(!r.runs[0][1].stable);
        assert!(r.origin.contains(&prov.date_utc), "{}", r.origin);
        json.as_object_mut().unwrap().remove("provenance");
        std::fs::write(dir.join("study.json"), json.to_string()).unwrap();
        let r = read_stability(&dir).unwrap();
        assert!(r.origin.contains("not recorded"), "{}", r.origin);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
