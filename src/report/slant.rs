//! Rendering of the slant tests in the layout of Tables 4.1/4.2, beside the study, with
//! the ORE B 55 and EN 14363 limits; JSON, CSV and SVG (Fig. 4.2, load sweeps).

use serde_json::{json, Value};

use crate::csvfile::{self, Cell};

use super::document::{pct, sig, Artifact, Section, Table};
use super::plot::{Chart, Series};
use crate::analysis::slant::{DynamicRun, SlantKind, SlantResult, WheelBreakdown};
use crate::analysis::LoadCase;
use crate::seed::{SlantTable, EN14363_LIMIT, ORE_B55_LIMIT, SLANT_WHEELS};

/// One load case of the slant study beside its seed table.
#[derive(Debug, Clone, Copy)]
pub struct SlantComparison<'a> {
    /// Load case.
    pub load: LoadCase,
    /// Our results.
    pub result: &'a SlantResult,
    /// The seed's table for this load case, when the wheel layout matches it.
    pub seed: Option<&'a SlantTable>,
}

/// A seed value below this share of the largest in its row is "near zero": its deviation
/// is given as a difference, not a ratio.
pub const NEAR_ZERO: f64 = 0.1;

fn kn(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x / 1000.0).collect()
}

fn seed_ratio(q0: &[f64; 8], q: &[f64; 8]) -> Vec<f64> {
    q0.iter().zip(q).map(|(a, b)| (a - b) / a).collect()
}

fn ratios(v: &[f64]) -> Vec<String> {
    v.iter().map(|x| format!("{:.2} %", 100.0 * x)).collect()
}

/// Unloading limits apply to unloading (ΔQ/Q0 > 0) only: a wheel whose load rises passes.
fn verdict(v: &[f64], lim: f64) -> Vec<String> {
    v.iter()
        .map(|x| if *x <= lim { "pass" } else { "FAIL" }.to_string())
        .collect()
}

impl SlantComparison<'_> {
    /// The seed table, only if our wheels are the seed's eight in its order.
    fn seed(&self) -> Option<&SlantTable> {
        let same = self
            .result
            .wheels
            .iter()
            .map(|s| s.as_str())
            .eq(SLANT_WHEELS.iter().copied());
        self.seed.filter(|_| same)
    }

    /// Number of the seed table of this load case.
    fn table_number(&self) -> &'static str {
        if self.load == LoadCase::Laden {
            "4.2"
        } else {
            "4.1"
        }
    }

    /// The study's loads [kN] after a slant of this kind, when it gives them.
    fn seed_loads(&self, kind: SlantKind) -> Option<[f64; 8]> {
        let t = self.seed()?;
        match kind {
            SlantKind::Bogie | SlantKind::BogieDoubled => Some(t.bogie_slant_kn()),
            SlantKind::Pivots => Some(t.pivot_slant_kn()),
            SlantKind::En14363 => None,
        }
    }

    /// Cross markers of the study's wheel loads at `x`, each in its wheel's colour; one
    /// legend entry.
    fn seed_crosses(&self, kind: SlantKind, x: f64, what: &str) -> Vec<Series> {
        let Some(q) = self.seed_loads(kind) else {
            return Vec::new();
        };
        q.iter()
            .enumerate()
            .map(|(k, v)| {
                let label = if k == 0 {
                    format!(
                        "seed ADAMS/Rail, Table {} (× in the wheel's colour): {what}",
                        self.table_number()
                    )
                } else {
                    String::new()
                };
                Series::crosses(label, vec![(x, *v)]).coloured_as(k)
            })
            .collect()
    }

    /// JSON: loads in N (as every command), ratios, quasi-static loads and pass/fail.
    pub fn json(&self) -> Value {
        let r = self.result;
        let mut out = r.json(self.load);
        if let Some(t) = self.seed() {
            let bogie = t.bogie_slant_kn();
            let pivot = t.pivot_slant_kn();
            let n = |v: &[f64]| v.iter().map(|x| x * 1000.0).collect::<Vec<_>>();
            out["seed"] = json!({
                "wheels": SLANT_WHEELS,
                "q0_n": n(&t.q0_kn),
                "q_anc_n": n(&t.q_anc_kn),
                "q1_n": n(&bogie),
                "q2_n": n(&pivot),
                "dq_total_ratio": t.total_ratio,
                "note": "q1/q2 follow the study's text (q1 bogie slant, q2 slant between pivots); the study's tables print these rows as Q2 and Q1 respectively (docs/wagon.md)",
            });
            // a deviation from a seed value of zero is undefined: said, not printed as null
            let dev = |ours: Vec<f64>, seed: Vec<f64>| -> Vec<serde_json::Value> {
                ours.iter()
                    .zip(&seed)
                    .map(|(o, s)| {
                        let d = 100.0 * (o - s) / s;
                        if d.is_finite() {
                            json!(d)
                        } else {
                            json!("undefined (seed value 0)")
                        }
                    })
                    .collect()
            };
            out["deviation_percent"] = json!({
                "q0": dev(kn(&r.q0), t.q0_kn.to_vec()),
                "dq_anc_ratio": dev(r.ratio(&r.q_anc), seed_ratio(&t.q0_kn, &t.q_anc_kn)),
                "dq1_ratio": dev(r.ratio(&r.q1), seed_ratio(&t.q0_kn, &bogie)),
                "dq2_ratio": dev(r.ratio(&r.q2), seed_ratio(&t.q0_kn, &pivot)),
            });
        }
        out
    }

    /// The table in the layout of Tables 4.1/4.2 (wheels as columns), with both readings
    /// of the bogie twist.
    pub fn table(&self) -> Table {
        let r = self.result;
        let mut header = vec!["quantity".to_string()];
        header.extend(r.wheels.iter().cloned());
        let hdr: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        let mut t = Table::new(&hdr);
        let seed = self.seed();
        let row = |t: &mut Table, label: &str, v: Vec<String>| {
            let mut cells = vec![label.to_string()];
            cells.extend(v);
            t.row(cells);
        };
        let loads = |v: &[f64]| v.iter().map(|x| sig(x / 1000.0, 5)).collect::<Vec<_>>();
        let dqs = |q: &[f64]| {
            r.q0.iter()
                .zip(q)
                .map(|(a, b)| sig((a - b) / 1000.0, 4))
                .collect::<Vec<_>>()
        };
        let v = r.settings.rig_speed;
        let dz = 1000.0 * r.settings.bogie_twist;
        row(&mut t, "Q0 [kN]", loads(&r.q0));
        if let Some(s) = seed {
            row(
                &mut t,
                "  seed Q0 [kN]",
                s.q0_kn.iter().map(|x| sig(*x, 5)).collect(),
            );
        }
        row(&mut t, "Q_anc [kN]", loads(&r.q_anc));
        row(&mut t, "ΔQ_anc [kN]", dqs(&r.q_anc));
        row(&mut t, "ΔQ_anc/Q0", ratios(&r.ratio(&r.q_anc)));
        if let Some(s) = seed {
            row(
                &mut t,
                "  seed ΔQ_anc/Q0",
                ratios(&seed_ratio(&s.q0_kn, &s.q_anc_kn)),
            );
        }
        row(
            &mut t,
            &format!("Q1 bogie twist, difference {dz:.1} mm, {v} m/s [kN]"),
            loads(&r.q1),
        );
        row(&mut t, "ΔQ1 [kN]", dqs(&r.q1));
        row(&mut t, "ΔQ1/Q0", ratios(&r.ratio(&r.q1)));
        row(
            &mut t,
            "  quasi-static ΔQ1/Q0",
            ratios(&r.ratio(&r.q1_quasi_static)),
        );
        if let Some(d) = &r.bogie_doubled {
            row(
                &mut t,
                &format!(
                    "Q1' study reading ±{dz:.1} mm (difference {:.1} mm): ΔQ1'/Q0",
                    2.0 * dz
                ),
                ratios(&r.ratio(&d.dynamic)),
            );
            row(
                &mut t,
                "  quasi-static ΔQ1'/Q0",
                ratios(&r.ratio(&d.quasi_static)),
            );
        }
        if let Some(s) = seed {
            row(
                &mut t,
                "  seed ΔQ1/Q0 (printed Q2)",
                ratios(&seed_ratio(&s.q0_kn, &s.bogie_slant_kn())),
            );
        }
        row(
            &mut t,
            &format!("Q2 slant between pivots, {v} m/s [kN]"),
            loads(&r.q2),
        );
        row(&mut t, "ΔQ2 [kN]", dqs(&r.q2));
        row(&mut t, "ΔQ2/Q0", ratios(&r.ratio(&r.q2)));
        row(
            &mut t,
            "  quasi-static ΔQ2/Q0",
            ratios(&r.ratio(&r.q2_quasi_static)),
        );
        if let Some(s) = seed {
            row(
                &mut t,
                "  seed ΔQ2/Q0 (printed Q1)",
                ratios(&seed_ratio(&s.q0_kn, &s.pivot_slant_kn())),
            );
        }
        let total = r.total_ratio();
        row(
            &mut t,
            &format!("ΔQ/Q0 total (Q1 difference {dz:.1} mm)"),
            ratios(&total),
        );
        let doubled = r.total_ratio_doubled();
        if let Some(d) = &doubled {
            row(&mut t, "ΔQ/Q0 total (study reading Q1')", ratios(d));
        }
        if let Some(s) = seed {
            row(&mut t, "  seed ΔQ/Q0 total", ratios(&s.total_ratio));
        }
        row(
            &mut t,
            &format!("ORE B 55 unloading ≤ {ORE_B55_LIMIT} (total)"),
            verdict(&total, ORE_B55_LIMIT),
        );
        if let Some(d) = &doubled {
            row(
                &mut t,
                &format!("ORE B 55 unloading ≤ {ORE_B55_LIMIT} (total, Q1')"),
                verdict(d, ORE_B55_LIMIT),
            );
        }
        t
    }

    /// The EN 14363 twist test: bogie and car-body twist superposed, limit on the
    /// unloading of each wheel.
    pub fn en14363_table(&self) -> Option<Table> {
        let r = self.result;
        let (e, c) = r.en14363.as_ref()?;
        let mut header = vec![format!(
            "EN 14363: g+ = {:.2} ‰ over 2a+ = {:.2} m ({:.1} mm) and g* = {:.2} ‰ over 2a* = {:.2} m ({:.1} mm)",
            1000.0 * e.bogie_gradient,
            e.wheelbase,
            1000.0 * e.bogie_twist,
            1000.0 * e.body_gradient,
            e.pivot_distance,
            1000.0 * e.body_twist
        )];
        header.extend(r.wheels.iter().cloned());
        let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
        let mut t = Table::new(&hdr);
        let mut add = |label: String, cells: Vec<String>| {
            let mut v = vec![label];
            v.extend(cells);
            t.row(v);
        };
        let dynamic = r.ratio(&c.dynamic);
        add(
            format!("ΔQ/Q0, {} m/s", r.settings.rig_speed),
            ratios(&dynamic),
        );
        add(
            "ΔQ/Q0, quasi-static".into(),
            ratios(&r.ratio(&c.quasi_static)),
        );
        add(
            format!("EN 14363 unloading ≤ {EN14363_LIMIT}"),
            verdict(&dynamic, EN14363_LIMIT),
        );
        Some(t)
    }

    /// Term-by-term ΔQ/Q0 of the first lowered wheel (41), both readings and the study.
    pub fn breakdown_table(&self) -> Option<Table> {
        let r = self.result;
        let label = format!(
            "{}{}",
            r.settings.bogie_wheelsets[1],
            r.settings.side.digit()
        );
        let std = r.breakdown(&label, false)?;
        let dbl = r.breakdown(&label, true);
        let dz = 1000.0 * r.settings.bogie_twist;
        let a = format!("Q1: difference {dz:.1} mm (default)");
        let b = format!("Q1': ±{dz:.1} mm (difference {:.1} mm)", 2.0 * dz);
        let mut hdr = vec![format!("wheel {label}: ΔQ/Q0 term"), a];
        if dbl.is_some() {
            hdr.push(b);
        }
        let seed = self.seed();
        if seed.is_some() {
            hdr.push("study".into());
        }
        let h: Vec<&str> = hdr.iter().map(|x| x.as_str()).collect();
        let mut t = Table::new(&h);
        let k = r.wheels.iter().position(|w| *w == label).unwrap_or(0);
        let seed_terms = seed.map(|s| {
            let q0 = s.q0_kn[k];
            (
                (q0 - s.q_anc_kn[k]) / q0,
                (q0 - s.bogie_slant_kn()[k]) / q0,
                (q0 - s.pivot_slant_kn()[k]) / q0,
                s.total_ratio[k],
            )
        });
        type Term = fn(&WheelBreakdown) -> f64;
        let terms: [(&str, Term, Option<usize>); 8] = [
            ("lateral acceleration (static)", |b| b.anc, Some(0)),
            ("bogie twist, quasi-static", |b| b.bogie_quasi_static, None),
            ("bogie twist, friction share", |b| b.bogie_friction, None),
            (
                "bogie twist, dynamic",
                |b| b.bogie_quasi_static + b.bogie_friction,
                Some(1),
            ),
            ("  closed form (rigid frame)", |b| b.bogie_closed_form, None),
            (
                "slant between pivots, quasi-static",
                |b| b.pivot_quasi_static,
                None,
            ),
            (
                "slant between pivots, friction share",
                |b| b.pivot_friction,
                None,
            ),
            ("total", |b| b.total(), Some(3)),
        ];
        for (name, f, seed_col) in terms {
            let mut cells = vec![name.to_string(), pct(100.0 * f(&std))];
            if let Some(d) = &dbl {
                cells.push(pct(100.0 * f(d)));
            }
            if let Some(st) = seed_terms {
                let v = match seed_col {
                    Some(0) => Some(st.0),
                    Some(1) => Some(st.1),
                    Some(3) => Some(st.3),
                    _ => None,
                };
                cells.push(v.map_or("—".into(), |x| pct(100.0 * x)));
            }
            t.row(cells);
            if name.starts_with("slant between pivots, friction") {
                let mut cells = vec![
                    "slant between pivots, dynamic".to_string(),
                    pct(100.0 * (std.pivot_quasi_static + std.pivot_friction)),
                ];
                if let Some(d) = &dbl {
                    cells.push(pct(100.0 * (d.pivot_quasi_static + d.pivot_friction)));
                }
                if let Some(st) = seed_terms {
                    cells.push(pct(100.0 * st.2));
                }
                t.row(cells);
            }
        }
        Some(t)
    }

    /// Settling of every dynamic run (ΣQ against the weight, drift and swing of the
    /// loads over the settle window).
    pub fn settling_table(&self) -> Table {
        let r = self.result;
        let mut t = Table::new(&[
            "run",
            "speed [m/s]",
            "ramp end [s]",
            "end [s]",
            "window [s]",
            "(ΣQ − W)/W",
            "drift/Q0",
            "swing/Q0",
            "peak load [kN]",
            "settled",
        ]);
        for run in &r.runs {
            let peak = run.q.iter().flatten().copied().fold(0.0, f64::max);
            t.row(vec![
                run.kind.name().to_string(),
                sig(run.speed, 3),
                sig(run.t_ramp_end, 3),
                sig(run.t.last().copied().unwrap_or(0.0), 3),
                sig(run.settling.window, 3),
                pct(100.0 * run.settling.load_sum_error),
                pct(100.0 * run.settling.drift),
                pct(100.0 * run.settling.swing),
                sig(peak / 1000.0, 4),
                if run.settling.settled {
                    "yes".into()
                } else {
                    "NO".into()
                },
            ]);
        }
        t
    }

    /// Friction forces at the end of the table runs (the mechanism of dynamic ≠
    /// quasi-static): Lenoir boxes (y, z) and sidebearers (x, y) above 1 N.
    pub fn friction_table(&self) -> Table {
        let r = self.result;
        let mut t = Table::new(&["run", "element", "Fx [kN]", "Fy [kN]", "Fz [kN]"]);
        for run in r.table_runs() {
            for f in &run.friction {
                if f.force.iter().map(|x| x.abs()).fold(0.0, f64::max) > 1.0 {
                    t.row(vec![
                        run.kind.name().to_string(),
                        f.element.clone(),
                        sig(f.force[0] / 1000.0, 3),
                        sig(f.force[1] / 1000.0, 3),
                        sig(f.force[2] / 1000.0, 3),
                    ]);
                }
            }
        }
        t
    }

    /// Caption of the Fig. 4.2 zoom: the cut and the curves that peak above it.
    fn zoom_caption(&self) -> String {
        let r = self.result;
        let k = r
            .wheels
            .iter()
            .position(|w| *w == r.fig42_wheel)
            .unwrap_or(0);
        let hi = 2.0 * r.q0.get(k).copied().unwrap_or(0.0);
        let peaks: Vec<String> = r
            .fig42
            .iter()
            .filter_map(|c| {
                let peak = c.load.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (peak > hi).then(|| format!("{} peaks at {} kN", c.label, sig(peak / 1000.0, 4)))
            })
            .collect();
        format!(
            "The same, y axis cut at 2·Q0 = {} kN; leaving the chart: {}",
            sig(hi / 1000.0, 3),
            peaks.join(", ")
        )
    }

    /// The appendix section with the friction table, and the table as CSV.
    pub fn friction_appendix(&self) -> Section {
        let t = self.friction_table();
        let mut s = Section::new(
            format!("appendix-friction-{}", self.load),
            format!(
                "Appendix: friction forces at the end of the slant runs, {}",
                self.load
            ),
        );
        s.paragraph("Lenoir boxes (y, z) and sidebearers (x, y) above 1 N, at the end of each run at the rig speed.");
        s.files(
            "CSV",
            vec![Artifact::text(
                format!("slant_{}_friction.csv", self.load),
                t.csv(),
            )],
        );
        s.table(&t);
        s
    }

    /// Deviations of our ΔQ/Q0 from the seed's per case and wheel: relative in percent,
    /// or in percentage points of Q0 where the seed's ratio is near zero (below
    /// [`NEAR_ZERO`] of the row's largest), where a relative figure says nothing.
    pub fn deviation_table(&self) -> Option<Table> {
        let s = self.seed()?;
        let r = self.result;
        let mut header = vec![
            "ΔQ/Q0: deviation from the seed (pp: difference in percentage points)".to_string(),
        ];
        header.extend(r.wheels.iter().cloned());
        let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
        let mut t = Table::new(&hdr);
        let add = |t: &mut Table, label: &str, ours: Vec<f64>, seed: Vec<f64>| {
            let mut cells = vec![label.to_string()];
            let scale = seed.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            cells.extend(ours.iter().zip(&seed).map(|(o, s)| {
                if s.abs() <= NEAR_ZERO * scale || s.abs() < 1e-9 {
                    format!("{:+.1} pp", 100.0 * (o - s))
                } else {
                    pct(100.0 * (o - s) / s)
                }
            }));
            t.row(cells);
        };
        add(
            &mut t,
            "lateral acceleration",
            r.ratio(&r.q_anc),
            seed_ratio(&s.q0_kn, &s.q_anc_kn),
        );
        add(
            &mut t,
            "bogie slant",
            r.ratio(&r.q1),
            seed_ratio(&s.q0_kn, &s.bogie_slant_kn()),
        );
        add(
            &mut t,
            "slant between pivots",
            r.ratio(&r.q2),
            seed_ratio(&s.q0_kn, &s.pivot_slant_kn()),
        );
        add(&mut t, "total", r.total_ratio(), s.total_ratio.to_vec());
        Some(t)
    }

    /// Warnings a reader must see: runs that failed or have not settled.
    fn warnings(&self) -> String {
        let r = self.result;
        let mut s = String::new();
        if !r.completed() {
            s += "WARNING: a dynamic run did not complete; its loads are from the samples computed before the failure.\n";
        }
        for run in r.table_runs().filter(|run| !run.settling.settled) {
            s += &format!(
                "WARNING: the {} run at {} m/s has not settled (ΣQ − W = {} of the weight, drift {} and swing {} of Q0 over the last {} s; tolerance {}): its loads are not equilibrium loads.\n",
                run.kind.name(),
                run.speed,
                pct(100.0 * run.settling.load_sum_error),
                pct(100.0 * run.settling.drift),
                pct(100.0 * run.settling.swing),
                sig(run.settling.window, 3),
                pct(100.0 * r.settings.settle_tolerance),
            );
        }
        s
    }

    /// Terminal output.
    pub fn text(&self) -> String {
        let r = self.result;
        let mut s = format!(
            "Slant tests, {} ({}): lateral acceleration {} m/s², bogie twist Dz+ = {:.1} mm height difference over the wheelbase (first wheel up {:.1} mm, second down {:.1} mm), slant between pivots Dz* = {:.1} mm, rig speed {} m/s\n\n",
            self.load,
            r.model,
            r.settings.lateral_acceleration,
            1000.0 * r.settings.bogie_twist,
            1000.0 * r.settings.bogie_twist * r.settings.bogie_raise_share,
            1000.0 * r.settings.bogie_twist * (1.0 - r.settings.bogie_raise_share),
            1000.0 * r.settings.pivot_slant,
            r.settings.rig_speed
        );
        s += &self.table().text();
        if let Some(d) = self.deviation_table() {
            s += "\n";
            s += &d.text();
        }
        if let Some(b) = self.breakdown_table() {
            s += "\n";
            s += &b.text();
        }
        if let Some(e) = self.en14363_table() {
            s += "\n";
            s += &e.text();
        }
        s += "\n";
        s += &self.settling_table().text();
        s += "\nΔQ = Q0 − Q (unloading positive); the limits apply to unloading only. The study prints the bogie slant as its Q2 row and the slant between the pivots as its Q1 row; they are compared here by what they are (docs/wagon.md).\n";
        let w = self.warnings();
        if !w.is_empty() {
            s += "\n";
            s += &w;
        }
        s
    }

    /// CSV tables and SVG charts, prefixed `slant_<load>_`.
    pub fn artifacts(&self) -> Vec<Artifact> {
        let r = self.result;
        let p = format!("slant_{}", self.load);
        let mut out = Vec::new();
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        let (a, b, c, tot) = (
            r.ratio(&r.q_anc),
            r.ratio(&r.q1),
            r.ratio(&r.q2),
            r.total_ratio(),
        );
        for k in 0..r.wheels.len() {
            rows.push(vec![
                r.wheels[k].clone().into(),
                r.q0[k].into(),
                r.q_anc[k].into(),
                r.q1[k].into(),
                r.q1_quasi_static[k].into(),
                r.q2[k].into(),
                r.q2_quasi_static[k].into(),
                a[k].into(),
                b[k].into(),
                c[k].into(),
                tot[k].into(),
            ]);
        }
        let csv = csvfile::text(
            &[
                "wheel",
                "q0_n",
                "q_anc_n",
                "q1_n",
                "q1_quasi_static_n",
                "q2_n",
                "q2_quasi_static_n",
                "dq_anc_ratio",
                "dq1_ratio",
                "dq2_ratio",
                "dq_total_ratio",
            ],
            rows,
        );
        out.push(Artifact::text(format!("{p}_loads.csv"), csv));
        // Fig. 4.2, full range, and a zoom that says what it leaves out
        let fig_k = r
            .wheels
            .iter()
            .position(|w| *w == r.fig42_wheel)
            .unwrap_or(0);
        let q0 = r.q0.get(fig_k).copied().unwrap_or(0.0);
        let title = format!(
            "Load on wheel {} in the bogie twist ({}), cf. seed Fig. 4.2",
            r.fig42_wheel, self.load
        );
        let mut fig = Chart::new(
            title.clone(),
            format!("displacement of the rig under wheel {} [mm]", r.fig42_wheel),
            format!("load on wheel {} [kN]", r.fig42_wheel),
        )
        .distinguishable();
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        let zoom_hi = 2.0 * q0 / 1000.0;
        let mut clipped = Vec::new();
        for c in &r.fig42 {
            let pts: Vec<(f64, f64)> = c
                .rig_displacement
                .iter()
                .zip(&c.load)
                .map(|(d, q)| (1000.0 * d, q / 1000.0))
                .collect();
            for (d, q) in c.rig_displacement.iter().zip(&c.load) {
                rows.push(vec![
                    c.label.clone().into(),
                    c.speed.unwrap_or(f64::NAN).into(),
                    (*d).into(),
                    (*q).into(),
                ]);
            }
            let peak = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            if peak > zoom_hi {
                clipped.push(c.label.clone());
            }
            fig.series.push(Series::line(c.label.clone(), pts));
        }
        // the study's load on this wheel after its bogie slant, as a reference level
        if let Some(q) = self.seed_loads(SlantKind::Bogie) {
            let xs = r.fig42.iter().flat_map(|c| &c.rig_displacement);
            let lo = xs.clone().fold(f64::INFINITY, |m, d| m.min(1000.0 * d));
            let hi = xs.fold(f64::NEG_INFINITY, |m, d| m.max(1000.0 * d));
            if lo.is_finite() && hi.is_finite() {
                fig.series.push(Series::levels(
                    format!(
                        "seed ADAMS/Rail (Table {}): wheel {} after the bogie slant, {} kN",
                        self.table_number(),
                        r.fig42_wheel,
                        sig(q[fig_k], 5)
                    ),
                    &[q[fig_k]],
                    (lo, hi),
                ));
            }
        }
        out.push(Artifact::text(
            format!("{p}_fig42.csv"),
            csvfile::text(
                &["curve", "speed_m_s", "rig_displacement_m", "load_n"],
                rows,
            ),
        ));
        if let Ok(svg) = fig.to_svg() {
            out.push(Artifact::text(format!("{p}_fig42.svg"), svg));
        }
        if !clipped.is_empty() {
            let mut zoom = fig.clone();
            zoom.title = format!("{title}, axis cut at 2·Q0 = {} kN", sig(zoom_hi, 3));
            zoom.y_range = Some((0.0, zoom_hi));
            if let Ok(svg) = zoom.to_svg() {
                out.push(Artifact::text(format!("{p}_fig42_zoom.svg"), svg));
            }
        }
        // quasi-static sweeps
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        for sw in &r.sweeps {
            let name = sw.kind.name();
            let title = kind_title(sw.kind);
            let lead = sw.targets.iter().position(|t| *t != 0.0).unwrap_or(0);
            let mut chart = Chart::new(
                format!("Wheel loads, quasi-static {title} ({})", self.load),
                format!(
                    "displacement of the rig under wheel {} [mm]",
                    r.wheels.get(lead).map_or("?", |s| s.as_str())
                ),
                "wheel load [kN]",
            )
            .distinguishable();
            for (k, w) in r.wheels.iter().enumerate() {
                let pts: Vec<(f64, f64)> = sw
                    .fraction
                    .iter()
                    .zip(&sw.q)
                    .map(|(f, q)| (1000.0 * f * sw.targets[lead], q[k] / 1000.0))
                    .collect();
                for (f, q) in sw.fraction.iter().zip(&sw.q) {
                    rows.push(vec![
                        name.into(),
                        (*f).into(),
                        w.clone().into(),
                        (f * sw.targets[k]).into(),
                        q[k].into(),
                    ]);
                }
                chart.series.push(Series::line(format!("wheel {w}"), pts));
            }
            let x_end = 1000.0 * sw.fraction.last().copied().unwrap_or(0.0) * sw.targets[lead];
            let what = match sw.kind {
                SlantKind::Bogie => "after its bogie slant (its Dz+: docs/wagon.md)",
                _ => "after the slant",
            };
            chart.series.extend(self.seed_crosses(sw.kind, x_end, what));
            if let Ok(svg) = chart.to_svg() {
                out.push(Artifact::text(format!("{p}_{name}_sweep.svg"), svg));
            }
        }
        out.push(Artifact::text(
            format!("{p}_sweeps.csv"),
            csvfile::text(
                &["slant", "fraction", "wheel", "rig_displacement_m", "load_n"],
                rows,
            ),
        ));
        // dynamic histories: CSV and one load-against-time chart per run
        let mut header = vec!["slant".to_string(), "speed_m_s".into(), "t_s".into()];
        header.extend(r.wheels.iter().map(|w| format!("q{w}_n")));
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        for run in &r.runs {
            for (t, q) in run.t.iter().zip(&run.q) {
                let mut row: Vec<Cell> =
                    vec![run.kind.name().into(), run.speed.into(), (*t).into()];
                row.extend(q.iter().map(|v| Cell::from(*v)));
                rows.push(row);
            }
            if let Some(svg) = self.history_chart(run) {
                out.push(Artifact::text(
                    format!("{p}_{}_{}_history.svg", run.kind.name(), run.speed),
                    svg,
                ));
            }
        }
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        out.push(Artifact::text(
            format!("{p}_runs.csv"),
            csvfile::text(&header, rows),
        ));
        out.push(Artifact::text(
            format!("{p}.json"),
            serde_json::to_string_pretty(&self.json()).unwrap_or_default(),
        ));
        out
    }

    /// Every wheel's load against time in one dynamic run (full range, nothing clipped).
    fn history_chart(&self, run: &DynamicRun) -> Option<String> {
        let r = self.result;
        let mut chart = Chart::new(
            format!(
                "Wheel loads, {} at {} m/s, {}{}",
                kind_title(run.kind),
                run.speed,
                self.load,
                if run.settling.settled {
                    ""
                } else {
                    " — NOT SETTLED"
                }
            ),
            "time [s]",
            "wheel load [kN]",
        )
        .distinguishable();
        // at most ~2000 points per series
        let step = (run.t.len() / 2000).max(1);
        for (k, w) in r.wheels.iter().enumerate() {
            let pts: Vec<(f64, f64)> = run
                .t
                .iter()
                .zip(&run.q)
                .step_by(step)
                .map(|(t, q)| (*t, q[k] / 1000.0))
                .collect();
            chart.series.push(Series::line(format!("wheel {w}"), pts));
        }
        if (run.speed - r.settings.rig_speed).abs() < 1e-12 {
            if let Some(t_end) = run.t.last() {
                chart
                    .series
                    .extend(self.seed_crosses(run.kind, *t_end, "loads after the slant"));
            }
        }
        chart.to_svg().ok()
    }

    /// Report section.
    pub fn section(&self) -> Section {
        let r = self.result;
        let mut s = Section {
            id: format!("slant-{}", self.load),
            title: format!(
                "Slant tests, {} (seed §4.1, Table {})",
                self.load,
                if self.load == LoadCase::Laden {
                    "4.2"
                } else {
                    "4.1"
                }
            ),
            ..Default::default()
        };
        let [first, second] = r.settings.bogie_wheelsets;
        let j = r.settings.side.digit();
        s.paragraph(&format!(
            "Computed by raildyn from {} ({}) on the vertical test rig: static level loads Q0; Q_anc under a steady lateral acceleration of {} m/s²; Q1 bogie twist (height difference Dz+ = {:.1} mm between wheels {first}{j} and {second}{j}: {first}{j} up {:.1} mm, {second}{j} down {:.1} mm, the definition of ORE B 55 and EN 14363, g+·2a+), Q1' the study's reading (each wheel moved by Dz+, a difference of {:.1} mm), and Q2 slant between the pivots (wheels {first}{j} and {second}{j} down by {:.1} mm), all with the actuators moving at {} m/s and held {} s, beside the frictionless quasi-static values. The limits apply to unloading only.",
            r.model,
            r.source,
            r.settings.lateral_acceleration,
            1000.0 * r.settings.bogie_twist,
            1000.0 * r.settings.bogie_twist * r.settings.bogie_raise_share,
            1000.0 * r.settings.bogie_twist * (1.0 - r.settings.bogie_raise_share),
            2000.0 * r.settings.bogie_twist,
            1000.0 * r.settings.pivot_slant,
            r.settings.rig_speed,
            r.settings.hold,
        ));
        let w = self.warnings();
        if !w.is_empty() {
            s.paragraph(&w);
        }
        s.table(&self.table());
        if let Some(d) = self.deviation_table() {
            s.heading("Deviation of our ΔQ/Q0 (Q1: default twist) from the seed");
            s.table(&d);
            s.paragraph("The study prints the bogie slant as its Q2 row and the slant between the pivots as its Q1 row (its bogie-slant loads are zero on the unslanted bogie, which only a bogie-internal twist gives); they are compared here by what they are. Why our slant figures differ from the study's: docs/wagon.md (closed-form warp and roll estimates from the study's own stiffness data).");
        }
        if let Some(b) = self.breakdown_table() {
            s.heading("Term by term: the total of the first lowered wheel");
            s.table(&b);
            s.paragraph("Quasi-static: frictionless equilibrium; friction share: dynamic minus quasi-static (Lenoir and sidebearer friction, with the regularised law of seed eq. 1 still relaxing at the end of the hold); closed form: ΔQ = k_box·(b_s/e0)²·d/4 for a rigid frame and a height difference d between the two wheels.");
        }
        if let Some(e) = self.en14363_table() {
            s.heading("EN 14363 twist test (bogie and car-body twist superposed)");
            s.table(&e);
        }
        s.heading("Settling of the dynamic runs");
        s.table(&self.settling_table());
        s.paragraph(&format!(
            "Friction forces of every Lenoir box and sidebearer at the end of the runs at the rig speed (the mechanism of dynamic ≠ quasi-static): {} rows in the appendix, and as CSV: slant_{}_friction.csv.",
            self.friction_table().rows.len(),
            self.load
        ));
        let arts = self.artifacts();
        let mut data = Vec::new();
        for a in arts {
            if a.name.ends_with("fig42.svg") {
                s.figure(a, "Load on the lowered wheel against the rig displacement for several actuator speeds and quasi-statically (cf. seed Fig. 4.2), full range");
            } else if a.name.ends_with("fig42_zoom.svg") {
                s.figure(a, &self.zoom_caption());
            } else if a.name.ends_with("_sweep.svg") {
                s.figure(a, "All wheel loads along a quasi-static slant");
            } else if a.name.ends_with("_history.svg") {
                let run = r.runs.iter().find(|run| {
                    a.name
                        .ends_with(&format!("_{}_{}_history.svg", run.kind.name(), run.speed))
                });
                let detail = run.map_or(String::new(), |run| {
                    format!(
                        ": {} at {} m/s; the ramp ends at {} s, the settled value is the mean over the last {} s",
                        kind_title(run.kind),
                        run.speed,
                        sig(run.t_ramp_end, 3),
                        sig(run.settling.window, 3)
                    )
                });
                s.figure(
                    a,
                    &format!(
                        "Every wheel's load against time in one dynamic run, full range{detail}"
                    ),
                );
            } else {
                data.push(a);
            }
        }
        s.files("Data", data);
        s
    }
}

fn kind_title(kind: SlantKind) -> &'static str {
    match kind {
        SlantKind::Bogie => "bogie twist",
        SlantKind::BogieDoubled => "bogie twist, study reading (difference 2·Dz+)",
        SlantKind::Pivots => "slant between the pivots",
        SlantKind::En14363 => "EN 14363 twist (bogie + car body)",
    }
}
