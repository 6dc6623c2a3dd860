//! Creep force against creepage for each tangential law (Kalker linear, FASTSIM with both
//! traction bounds, Shen–Hedrick–Elkins, Polach) on one contact ellipse: the chart an
//! engineer compares laws with. Reads results only.

use crate::Result;

use super::document::{Artifact, Section};
use super::plot::{Chart, Series};
use crate::contact::fastsim::{FastsimGrid, TractionBound};
use crate::contact::saturation::PolachParams;
use crate::contact::tangential::{ContactEllipse, Creepages, Material, TangentialModel};

/// Ellipse semi-axes [m], normal load [N] and friction of the comparison (a typical
/// freight-wagon tread contact: 6 × 4 mm, 80 kN, μ = 0.3).
pub const CASE: (f64, f64, f64, f64) = (6e-3, 4e-3, 8.0e4, 0.3);

/// The laws compared, with their labels.
fn laws() -> Vec<(&'static str, TangentialModel)> {
    let grid = FastsimGrid { nx: 25, ny: 25 };
    vec![
        ("Kalker linear", TangentialModel::Linear),
        (
            "FASTSIM (parabolic bound)",
            TangentialModel::Fastsim {
                bound: TractionBound::Parabolic,
                grid,
            },
        ),
        (
            "FASTSIM (elliptic bound)",
            TangentialModel::Fastsim {
                bound: TractionBound::Elliptic,
                grid,
            },
        ),
        ("Shen–Hedrick–Elkins", TangentialModel::ShenHedrickElkins),
        (
            "Polach",
            TangentialModel::Polach(PolachParams { k_a: 1.0, k_s: 1.0 }),
        ),
    ]
}

/// One creepage swept from 0 to its maximum (61 points).
#[derive(Debug, Clone, Copy)]
enum Sweep {
    /// ξ up to 0.01.
    Longitudinal,
    /// η up to 0.01.
    Lateral,
    /// φ up to 3 rad/m.
    Spin,
}

impl Sweep {
    fn creepages(self, t: f64) -> Creepages {
        let (xi, eta, phi) = match self {
            Sweep::Longitudinal => (0.01 * t, 0.0, 0.0),
            Sweep::Lateral => (0.0, 0.01 * t, 0.0),
            Sweep::Spin => (0.0, 0.0, 3.0 * t),
        };
        Creepages { xi, eta, phi }
    }
}

/// The chart of one sweep: the force component the creepage drives, over μN, against the
/// creepage (‰ for ξ and η, rad/m for φ), every law; the y axis spans the bounded laws
/// (the linear law leaves it).
fn sweep_chart(sweep: Sweep, e: ContactEllipse, n: f64, mu: f64, material: &Material) -> Chart {
    let (title, x_label, y_label, sign, x_scale) = match sweep {
        Sweep::Longitudinal => (
            "Longitudinal creep force against creepage",
            "longitudinal creepage ξ [‰]",
            "−Fx / (μN) [-]",
            -1.0,
            1e3,
        ),
        Sweep::Lateral => (
            "Lateral creep force against creepage",
            "lateral creepage η [‰]",
            "−Fy / (μN) [-]",
            -1.0,
            1e3,
        ),
        Sweep::Spin => (
            "Lateral creep force against spin",
            "spin creepage φ [rad/m]",
            "Fy / (μN) [-]",
            1.0,
            1.0,
        ),
    };
    let mut chart = Chart::new(title, x_label, y_label);
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for (label, law) in laws() {
        let pts: Vec<(f64, f64)> = (0..=60)
            .map(|k| {
                let c = sweep.creepages(f64::from(k) / 60.0);
                let f = law.forces(e, n, c, mu, material);
                let x = match sweep {
                    Sweep::Longitudinal => c.xi,
                    Sweep::Lateral => c.eta,
                    Sweep::Spin => c.phi,
                };
                let fc = match sweep {
                    Sweep::Longitudinal => f.fx,
                    _ => f.fy,
                };
                (x * x_scale, sign * fc / (mu * n))
            })
            .collect();
        if !matches!(law, TangentialModel::Linear) {
            for p in &pts {
                lo = lo.min(p.1);
                hi = hi.max(p.1);
            }
        }
        chart.series.push(Series::line(label, pts));
    }
    let pad = 0.15 * (hi - lo).max(1e-3);
    chart.y_range = Some((lo - if lo < 0.0 { pad } else { 0.0 }, hi + pad));
    chart
}

/// Report section: the creep force against each creepage for every law (the others 0).
pub fn creep_section() -> Result<Section> {
    let (a, b, n, mu) = CASE;
    let material = Material::new(8.2e10, 0.28, "<report>")?;
    let e = ContactEllipse { a, b };
    let mut s = Section::new("creep", "Creep forces: the tangential laws compared");
    s.paragraph(&format!(
        "Computed by raildyn: contact ellipse a = {:.0} mm, b = {:.0} mm, N = {:.0} kN, μ = {mu}, G = 82 GPa, ν = 0.28, one creepage at a time. Forces are those the rail exerts on the wheel (they oppose the creepage); the linear law is not bounded by μN and leaves the charts at the top edge.",
        a * 1e3,
        b * 1e3,
        n / 1e3
    ));
    for (sweep, file, caption) in [
        (Sweep::Longitudinal, "creep_laws.svg", "Creep force −Fx/(μN) against the longitudinal creepage ξ for each law"),
        (Sweep::Lateral, "creep_laws_lateral.svg", "Creep force −Fy/(μN) against the lateral creepage η for each law"),
        (Sweep::Spin, "creep_laws_spin.svg", "Lateral force Fy/(μN) from spin φ alone for each law (the laws without a spin term give none)"),
    ] {
        s.figure(Artifact::text(file, sweep_chart(sweep, e, n, mu, &material).to_svg()?), caption);
    }
    Ok(s)
}
