//! Rendering of the wheel–rail contact results: equivalent conicity of S1002 on 60E1 1:40
//! (table, Δr and tan γe charts, CSV) and the EN 15302 Annex E validation. Reads results only.

use crate::Result;

use super::document::{Artifact, Section, Table};
use super::plot::{Chart, Series};
use crate::contact::conicity::ConicityStudy;
use crate::contact::validation::ReferenceCaseResult;

/// Amplitudes ŷ (mm) at which the validation table shows ours/reference.
pub const VALIDATION_AMPLITUDES_MM: [f64; 3] = [2.0, 3.0, 4.0];

/// Axis label of the Δr chart's x axis.
pub const DELTA_R_X_LABEL: &str = "lateral displacement y [mm]";
/// Axis label of the Δr chart's y axis.
pub const DELTA_R_Y_LABEL: &str = "Δr = r_left − r_right [mm]";
/// Axis label of the conicity chart's x axis.
pub const CONICITY_X_LABEL: &str = "amplitude ŷ [mm]";
/// Axis label of the conicity chart's y axis.
pub const CONICITY_Y_LABEL: &str = "equivalent conicity tan γe [–]";

/// The contact results of the report: the S1002/60E1 study and the Annex E cases.
#[derive(Debug, Clone, Copy)]
pub struct ContactComparison<'a> {
    /// Equivalent conicity study of S1002 on 60E1 (UIC60) 1:40.
    pub study: &'a ConicityStudy,
    /// EN 15302 Annex E reference cases, ours beside the reference.
    pub cases: &'a [ReferenceCaseResult],
}

/// tan γe with three decimals, "—" when not computed.
fn tan3(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.3}"))
}

/// A CSV cell: shortest round-trip value, empty when not computed.
impl ContactComparison<'_> {
    /// The three methods' values at amplitude index `k`.
    fn methods(&self, k: usize) -> [Option<f64>; 3] {
        let s = self.study;
        let at = |v: &[Option<f64>]| v.get(k).copied().flatten();
        [
            at(&s.conicity),
            at(&s.conicity_harmonic),
            at(&s.conicity_regression),
        ]
    }

    /// Equivalent conicity of the study, one row per amplitude.
    pub fn conicity_table(&self) -> Table {
        let mut t = Table::new(&[
            "ŷ [mm]",
            "tan γe Klingel (Annex B)",
            "harmonic linearisation",
            "linear regression (Annex C)",
        ]);
        for (k, a) in self.study.amplitude_mm.iter().enumerate() {
            let mut row = vec![format!("{a:.1}")];
            row.extend(self.methods(k).map(tan3));
            t.row(row);
        }
        t
    }

    /// One Annex E case as a table row.
    fn validation_row(c: &ReferenceCaseResult) -> Vec<String> {
        let range = match (c.amplitude_mm.first(), c.amplitude_mm.last()) {
            (Some(a), Some(b)) => format!("{a:.1}…{b:.1}"),
            _ => "—".into(),
        };
        let (dev, at) = c
            .largest_deviation()
            .map_or(("—".into(), "—".into()), |(d, a)| {
                (format!("{d:.4}"), format!("{a:.1}"))
            });
        let mut row = vec![
            format!("E{}", c.id),
            c.setup.clone(),
            range,
            c.amplitude_mm.len().to_string(),
            c.within_count().to_string(),
            dev,
            at,
        ];
        for a in VALIDATION_AMPLITUDES_MM {
            row.push(
                c.at(a)
                    .map_or_else(|| "—".into(), |(o, r)| format!("{o:.3} / {r:.3}")),
            );
        }
        row
    }

    /// EN 15302 Annex E validation, one row per case.
    pub fn validation_table(&self) -> Table {
        let heads: Vec<String> = VALIDATION_AMPLITUDES_MM
            .iter()
            .map(|a| format!("ŷ = {a:.0} mm ours / ref."))
            .collect();
        let mut header = vec![
            "case",
            "set-up",
            "ŷ compared [mm]",
            "amplitudes checked",
            "within tolerance",
            "largest deviation (abs.)",
            "at ŷ [mm]",
        ];
        header.extend(heads.iter().map(String::as_str));
        let mut t = Table::new(&header);
        for c in self.cases {
            t.row(Self::validation_row(c));
        }
        t
    }

    /// Chart of Δr(y) (SVG).
    fn delta_r_chart(&self) -> Result<Artifact> {
        let d = &self.study.dr_mm;
        let pts = d.y_mm.iter().copied().zip(d.dr_mm.iter().copied());
        let svg = Chart::new(
            format!(
                "Rolling-radius difference, {} on {}",
                self.study.wheel, self.study.rail
            ),
            DELTA_R_X_LABEL,
            DELTA_R_Y_LABEL,
        )
        .with(Series::line("Δr(y)", pts.collect()))
        .to_svg()?;
        Ok(Artifact::text("contact_s1002_uic60_delta_r.svg", svg))
    }

    /// Chart of tan γe(ŷ) by the three methods (SVG).
    fn conicity_chart(&self) -> Result<Artifact> {
        let labels = [
            "Klingel (Annex B)",
            "harmonic linearisation",
            "linear regression",
        ];
        let mut chart = Chart::new(
            format!(
                "Equivalent conicity, {} on {}",
                self.study.wheel, self.study.rail
            ),
            CONICITY_X_LABEL,
            CONICITY_Y_LABEL,
        );
        for (m, label) in labels.iter().enumerate() {
            let pts = (0..self.study.amplitude_mm.len())
                .map(|k| {
                    let v = self.methods(k)[m].unwrap_or(f64::NAN);
                    (self.study.amplitude_mm[k], v)
                })
                .collect();
            chart.series.push(Series::line(*label, pts));
        }
        // Headroom above the curves for the legend (upper right).
        let top = chart
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        chart.y_range = Some((0.0, 1.3 * top.max(0.01)));
        Ok(Artifact::text(
            "contact_s1002_uic60_conicity.svg",
            chart.to_svg()?,
        ))
    }

    /// CSV files: Δr(y), tan γe(ŷ) and the Annex E comparison.
    pub fn csv(&self) -> Vec<Artifact> {
        use crate::csvfile::{numbers, text, Cell};
        let d = &self.study.dr_mm;
        let rows: Vec<[f64; 2]> = d.y_mm.iter().zip(&d.dr_mm).map(|(y, v)| [*y, *v]).collect();
        let dr = numbers(&["y_mm", "dr_mm"], rows.iter().map(|r| r.as_slice()));
        let rows: Vec<Vec<Cell>> = self
            .study
            .amplitude_mm
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let mut row = vec![Cell::from(*a)];
                row.extend(self.methods(k).map(|m| match m {
                    Some(v) => Cell::from(v),
                    None => Cell::from(f64::NAN),
                }));
                row
            })
            .collect();
        let tan = text(
            &[
                "amplitude_mm",
                "tan_gamma_e_klingel",
                "tan_gamma_e_harmonic",
                "tan_gamma_e_regression",
            ],
            rows,
        );
        let mut rows: Vec<Vec<Cell>> = Vec::new();
        for c in self.cases {
            for k in 0..c.amplitude_mm.len() {
                rows.push(vec![
                    format!("E{}", c.id).into(),
                    c.amplitude_mm[k].into(),
                    c.reference[k].into(),
                    c.ours[k].into(),
                    c.tolerance[k].into(),
                    c.within[k].into(),
                ]);
            }
        }
        let en = text(
            &[
                "case",
                "amplitude_mm",
                "reference",
                "ours",
                "tolerance",
                "within",
            ],
            rows,
        );
        vec![
            Artifact::text("contact_s1002_uic60_delta_r.csv", dr),
            Artifact::text("contact_s1002_uic60_conicity.csv", tan),
            Artifact::text("contact_en15302_annex_e.csv", en),
        ]
    }

    /// Paragraph describing the S1002/60E1 set-up and the methods.
    fn study_text(&self) -> String {
        let s = self.study;
        let st = &s.setup;
        let y_max = s.dr_mm.y_mm.last().copied().unwrap_or(f64::NAN);
        format!(
            "Computed by raildyn from the built-in profiles: {} wheels on {} rails, inclination {}, gauge {:.1} mm measured {:.0} mm below the top of rail, flange-back distance {:.1} mm, r₀ = {:.1} mm; Δr(y) tabulated for |y| ≤ {:.1} mm. tan γe by the Klingel wavelength of the kinematic oscillation (EN 15302 Annex B), by harmonic linearisation of Δr, and by linear regression of Δr over ±ŷ (Annex C); ŷ is half the peak-to-peak lateral motion, \"—\" where the motion leaves the Δr table. Details and the check against the Manchester benchmark profile files: docs/contact.md.",
            s.wheel,
            s.rail,
            st.inclination.label(),
            st.gauge * 1e3,
            st.gauge_depth * 1e3,
            st.flange_back_distance * 1e3,
            st.wheel_radius_left * 1e3,
            y_max,
        )
    }

    /// Paragraph describing where the Annex E figures come from.
    fn validation_text(&self) -> String {
        "Our tan γe (Klingel) computed by the running code from the nine EN 15302 Annex E reference Δr functions embedded in the binary (source: criogenox/B_ECC-Equivalent-Conicity-Calculation, MIT, as listed in tests/data/README.md), at every reference amplitude whose orbit stays inside the tabulated Δr range, against the reference tan γe with the EN 15302 Annex F tolerance ±min(0.05, 0.5·tan γe) of the reference value. The same cases rebuilt from the UIC 519 wheel and rail profiles are reported in docs/contact.md (E3 misses the tolerance at three amplitudes there, where its orbit turns at a jump of Δr).".into()
    }

    /// The report section.
    pub fn section(&self) -> Result<Section> {
        let mut s = Section {
            id: "contact".into(),
            title: "Wheel–rail contact: equivalent conicity (EN 15302)".into(),
            ..Default::default()
        };
        s.paragraph(&self.study_text());
        s.heading(&format!(
            "{} on {}, gauge {:.0} mm, flange-back {:.0} mm: equivalent conicity",
            self.study.wheel,
            self.study.rail,
            self.study.setup.gauge * 1e3,
            self.study.setup.flange_back_distance * 1e3
        ));
        s.table(&self.conicity_table());
        s.figure(self.delta_r_chart()?, "Rolling-radius difference Δr(y)");
        s.figure(
            self.conicity_chart()?,
            "Equivalent conicity tan γe against the amplitude ŷ, three methods",
        );
        s.heading("EN 15302 Annex E reference cases");
        s.paragraph(&self.validation_text());
        s.table(&self.validation_table());
        s.files("Data", self.csv());
        Ok(s)
    }
}
