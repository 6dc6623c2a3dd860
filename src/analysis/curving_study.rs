//! The study's curving tables (seed §4.3, Tables 4.8–4.11) on the embedded Y25 wagons,
//! ours beside the seed's values with the deviation (`docs/curving.md` §3).
//!
//! Contact levels (the mapping is argued in `docs/curving.md` §2): the seed's "Level I"
//! is raildyn's `conicity` level (λ = 0.2, the flange as a stop after 5 mm, creep
//! saturated by Polach's law); "Level III" is the `profile` level (S1002 on UIC60 1:40)
//! with FASTSIM.

use rayon::prelude::*;
use serde::Serialize;

use super::curving::{curving_run, CurvingResult};
use crate::analysis::LoadCase;
use crate::scenario::Scenario;

/// A contact level of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Level {
    /// The seed's Level I: equivalent conicity 0.2, flange stop, Polach creep.
    I,
    /// The seed's Level III: S1002/UIC60 profiles, FASTSIM.
    III,
}

impl Level {
    /// The scenario with this level's contact.
    pub fn apply(self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        match self {
            Level::I => {
                s.contact.set_level("conicity");
                s.contact.conicity = Some(s.contact.conicity.unwrap_or(0.2));
                // linear (unsaturated) creep derails the wagon at R = 60 m: its creep
                // forces exceed μQ many times (docs/curving.md §2)
                s.contact.creep_law = Some("polach".into());
            }
            Level::III => {
                s.contact.set_level("profile");
                s.contact.creep_law = Some("fastsim".into());
            }
        }
        s
    }
}

/// One curving run of the tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Run {
    /// Load case.
    pub load: LoadCase,
    /// Curve radius [m].
    pub radius_m: f64,
    /// Contact level.
    pub level: Level,
}

/// The runs behind Tables 4.8–4.11.
pub fn runs() -> Vec<Run> {
    let r = |load, radius_m, level| Run {
        load,
        radius_m,
        level,
    };
    vec![
        r(LoadCase::Tare, 200.0, Level::I),
        r(LoadCase::Tare, 100.0, Level::I),
        r(LoadCase::Tare, 60.0, Level::I),
        r(LoadCase::Laden, 60.0, Level::I),
        r(LoadCase::Tare, 200.0, Level::III),
        r(LoadCase::Laden, 200.0, Level::III),
        r(LoadCase::Laden, 400.0, Level::III),
        r(LoadCase::Laden, 1000.0, Level::III),
    ]
}

/// One row of a table: a quantity, ours and the seed's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Table: "4.8", "4.9", "4.10", "4.11".
    pub table: &'static str,
    /// What the row is (load, radius, wheelset, quantity).
    pub label: String,
    /// Our value (None: the run failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ours: Option<f64>,
    /// The seed's value.
    pub seed: f64,
    /// Unit of both.
    pub unit: &'static str,
}

impl Row {
    /// (ours − seed)/|seed| [-].
    pub fn deviation(&self) -> Option<f64> {
        self.ours
            .filter(|_| self.seed != 0.0)
            .map(|o| (o - self.seed) / self.seed.abs())
    }
}

/// A finished run or why it failed.
pub type Outcome = (Run, crate::Result<CurvingResult>);

/// Run every case in parallel; `base(load)` is the load case's scenario.
pub fn run_all(
    base: &(dyn Fn(&str) -> crate::Result<Scenario> + Sync),
    half_wheelbase: f64,
    done: &(dyn Fn() + Sync),
) -> Vec<Outcome> {
    runs()
        .into_par_iter()
        .map(|run| {
            let res = base(run.load.name()).and_then(|b| {
                let name = format!("curve_r{:.0}", run.radius_m);
                let track = crate::track::geometry_file::embedded(&name)?;
                curving_run(&run.level.apply(&b), track, &name, 0.6, half_wheelbase)
            });
            done();
            (run, res)
        })
        .collect()
}

fn find(out: &[Outcome], load: LoadCase, radius: f64, level: Level) -> Option<&CurvingResult> {
    out.iter()
        .find(|(r, _)| r.load == load && r.radius_m == radius && r.level == level)
        .and_then(|(_, res)| res.as_ref().ok())
}

/// The four tables from the runs, beside the seed's values. Y/Q of Table 4.9 per wheel
/// is at the middle of the circle, signed toward +y as the seed's. The seed's curve turns
/// right: its left wheel is the outer one, in flange contact (43.8 kN of Table 4.11, Y/Q
/// +0.37 against the inner wheel's −0.26), where the embedded curves turn left; so the
/// seed's rows are compared with the mirror image of the runs (its left wheel with our
/// outer wheel i1, its lateral sign flipped), labelled "outer (seed: left)".
pub fn tables(out: &[Outcome]) -> Vec<Row> {
    let mut rows = Vec::new();
    let max_yq = |c: &CurvingResult| {
        c.wheels
            .iter()
            .map(|w| w.max_y_over_q)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // Table 4.8: maximum Y/Q, Level I
    for (load, radius, seed) in [
        (LoadCase::Tare, 200.0, 0.15),
        (LoadCase::Tare, 100.0, 0.20),
        (LoadCase::Tare, 60.0, 0.43),
        (LoadCase::Laden, 60.0, 0.13),
    ] {
        rows.push(Row {
            table: "4.8",
            label: format!("{load}, R = {radius:.0} m, max Y/Q (Level I)"),
            ours: find(out, load, radius, Level::I).map(max_yq),
            seed,
            unit: "-",
        });
    }
    // Table 4.9: R = 200 m tare, per wheelset
    let seed49 = [
        (0.12, 0.37, -0.26, 0.11),
        (0.09, 0.05, 0.02, 0.07),
        (0.15, 0.36, -0.26, 0.10),
        (0.08, 0.05, 0.02, 0.07),
    ];
    let l1 = find(out, LoadCase::Tare, 200.0, Level::I);
    let l3 = find(out, LoadCase::Tare, 200.0, Level::III);
    for (k, (s1, sl, sr, ss)) in seed49.iter().enumerate() {
        let i = k + 1;
        let wheel = |c: &CurvingResult, j: u32| {
            c.wheels
                .iter()
                .find(|w| w.name == format!("{i}{j}"))
                .map(|w| {
                    if w.q_mid_n > 0.0 {
                        w.y_mid_n / w.q_mid_n
                    } else {
                        0.0
                    }
                })
        };
        let level1 = l1.and_then(|c| {
            c.wheels
                .iter()
                .filter(|w| w.name.starts_with(&i.to_string()))
                .map(|w| w.max_y_over_q)
                .reduce(f64::max)
        });
        // the mirror image: the seed's left (outer) wheel is our right wheel i1
        let left = l3.and_then(|c| wheel(c, 1)).map(|v| -v);
        let right = l3.and_then(|c| wheel(c, 2)).map(|v| -v);
        for (what, ours, seed) in [
            ("Level I max Y/Q", level1, *s1),
            ("Level III outer (seed: left) Y/Q", left, *sl),
            ("Level III inner (seed: right) Y/Q", right, *sr),
            ("Level III sum", left.zip(right).map(|(a, b)| a + b), *ss),
        ] {
            rows.push(Row {
                table: "4.9",
                label: format!("tare, R = 200 m, wheelset {i}, {what}"),
                ours,
                seed,
                unit: "-",
            });
        }
    }
    // Tables 4.10 and 4.11: wheelset 1, Level III
    let t410 = [
        (
            LoadCase::Laden,
            200.0,
            4.1,
            4.1,
            43_800.0,
            29_500.0,
            14_300.0,
        ),
        (LoadCase::Laden, 400.0, 0.9, 1.4, 10_300.0, 350.0, 9_950.0),
        (LoadCase::Laden, 1000.0, 0.3, 0.7, 7_900.0, 3_100.0, 4_800.0),
        (LoadCase::Tare, 200.0, 4.9, 4.9, 11_500.0, 6_900.0, 4_600.0),
    ];
    for (load, radius, psi, peak, yl, yr, ysum) in t410 {
        let c = find(out, load, radius, Level::III);
        let ws1 = c.and_then(|c| c.wheelsets.iter().find(|w| w.index == 1));
        let wheel = |j: u32| {
            c.and_then(|c| c.wheels.iter().find(|w| w.name == format!("1{j}")))
                .map(|w| w.y_mid_n)
        };
        let l = format!("{load}, R = {radius:.0} m, wheelset 1");
        let mrad = |x: f64| x * 1e3;
        rows.push(Row {
            table: "4.10",
            label: format!("{l}, steady yaw |Ψ|"),
            ours: ws1.map(|w| mrad(w.yaw_mid_rad.abs())),
            seed: psi,
            unit: "mrad",
        });
        rows.push(Row {
            table: "4.10",
            label: format!("{l}, peak yaw"),
            ours: ws1.map(|w| mrad(w.yaw_peak_rad)),
            seed: peak,
            unit: "mrad",
        });
        rows.push(Row {
            table: "4.10",
            label: format!("{l}, Ψ/Ψ0 (seed Ψ0 = 1 m/R)"),
            ours: ws1.map(|w| w.yaw_mid_rad.abs() * radius),
            seed: psi * 1e-3 * radius,
            unit: "-",
        });
        // Table 4.11: the seed's left/right are magnitudes; ours |Y| at mid-arc, its left
        // (outer) wheel our i1 (the mirror image, as Table 4.9)
        for (what, ours, seed) in [
            ("|Y| outer (seed: left) wheel", wheel(1).map(f64::abs), yl),
            ("|Y| inner (seed: right) wheel", wheel(2).map(f64::abs), yr),
            ("|ΣY|", ws1.map(|w| w.sum_y_mid_n.abs()), ysum),
        ] {
            rows.push(Row {
                table: "4.11",
                label: format!("{l}, {what}"),
                ours,
                seed,
                unit: "N",
            });
        }
        let seed_limit = if load == LoadCase::Laden {
            65_150.0
        } else {
            19_750.0
        };
        rows.push(Row {
            table: "4.11",
            label: format!("{l}, Prud'homme limit"),
            ours: ws1.map(|w| w.prudhomme_n),
            seed: seed_limit,
            unit: "N",
        });
    }
    rows
}

/// The tables as Markdown.
pub fn markdown(rows: &[Row], out: &[Outcome]) -> String {
    let mut s = String::new();
    let mut last = "";
    let mut sorted: Vec<&Row> = rows.iter().collect();
    let order = |t: &str| ["4.8", "4.9", "4.10", "4.11"].iter().position(|x| *x == t);
    sorted.sort_by_key(|r| order(r.table));
    for r in sorted {
        if r.table != last {
            s += &format!(
                "\n### Table {}\n\n| quantity | raildyn | seed | deviation | unit |\n|---|---|---|---|---|\n",
                r.table
            );
            last = r.table;
        }
        s += &format!(
            "| {} | {} | {:.3} | {} | {} |\n",
            r.label.replace('|', "\\|"),
            r.ours.map_or("failed".to_string(), |v| format!("{v:.3}")),
            r.seed,
            r.deviation()
                .map_or("—".to_string(), |d| format!("{:+.0} %", 100.0 * d)),
            r.unit
        );
    }
    for (run, res) in out {
        if let Err(e) = res {
            s += &format!(
                "\nrun {} R = {} m {:?} failed: {e}\n",
                run.load, run.radius_m, run.level
            );
        }
    }
    s
}
