//! Nonlinear spring from a force–compression table, acting along marker `j`'s z axis.
//!
//! Compression c = −z_jᵀ(p_i − p_j). The table gives the force pushing `i` along +z_j as a
//! function of c; it is interpolated linearly and extrapolated with the end slopes.
//! An optional linear damper acts along the same axis.

use super::spec::{BuildCx, ElementSpec};
use super::{ElementInput, ElementOutput, ForceElement, Relative};

/// Piecewise-linear spring (plus optional viscous damping) along z_j.
#[derive(Debug, Clone, PartialEq)]
pub struct TableSpring {
    /// Compression values [m], strictly increasing.
    compression: Vec<f64>,
    /// Force at each compression [N].
    force: Vec<f64>,
    /// Energy ∫F dc from c = 0 to each table point [J].
    energy_at: Vec<f64>,
    /// Damping [N·s/m].
    pub damping: f64,
}

/// Why a force table cannot make a spring.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableSpringError {
    /// Fewer than two points.
    #[error("needs at least two points")]
    TooFewPoints,
    /// A compression or force that is NaN or infinite.
    #[error("points must be finite")]
    NotFinite,
    /// Compressions that do not increase strictly.
    #[error("compression values must increase strictly")]
    NotIncreasing,
    /// A damping coefficient that is negative or not finite [N·s/m].
    #[error("damping must be finite and >= 0, got {0}")]
    BadDamping(f64),
}

impl TableSpring {
    /// Build from (compression, force) points; `Err` names what is wrong.
    pub fn new(points: &[[f64; 2]], damping: f64) -> Result<Self, TableSpringError> {
        if points.len() < 2 {
            return Err(TableSpringError::TooFewPoints);
        }
        if points
            .iter()
            .any(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(TableSpringError::NotFinite);
        }
        if points.windows(2).any(|w| w[1][0] <= w[0][0]) {
            return Err(TableSpringError::NotIncreasing);
        }
        if !damping.is_finite() || damping < 0.0 {
            return Err(TableSpringError::BadDamping(damping));
        }
        let compression: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let force: Vec<f64> = points.iter().map(|p| p[1]).collect();
        let mut s = Self {
            compression,
            force,
            energy_at: Vec::new(),
            damping,
        };
        s.energy_at = s
            .compression
            .iter()
            .map(|&c| s.integral_from_zero(c))
            .collect();
        Ok(s)
    }

    /// Force and local slope at compression `c`.
    #[inline]
    pub fn force_at(&self, c: f64) -> (f64, f64) {
        let n = self.compression.len();
        let k = self
            .compression
            .partition_point(|&x| x <= c)
            .clamp(1, n - 1)
            - 1;
        let (c0, c1) = (self.compression[k], self.compression[k + 1]);
        let (f0, f1) = (self.force[k], self.force[k + 1]);
        let slope = (f1 - f0) / (c1 - c0);
        (f0 + slope * (c - c0), slope)
    }

    /// ∫₀ᶜ F dc, exact for the piecewise-linear law (trapezoids between breakpoints).
    fn integral_from_zero(&self, c: f64) -> f64 {
        let (lo, hi, sign) = if c >= 0.0 {
            (0.0, c, 1.0)
        } else {
            (c, 0.0, -1.0)
        };
        let mut breaks: Vec<f64> = vec![lo];
        breaks.extend(
            self.compression
                .iter()
                .copied()
                .filter(|&x| x > lo && x < hi),
        );
        breaks.push(hi);
        let mut sum = 0.0;
        for w in breaks.windows(2) {
            sum += 0.5 * (self.force_at(w[0]).0 + self.force_at(w[1]).0) * (w[1] - w[0]);
        }
        sign * sum
    }

    /// Stored energy at compression `c` without allocation: the precomputed integral up to
    /// the left breakpoint of `c`'s segment plus the exact trapezoid on that linear segment.
    #[inline]
    fn energy(&self, c: f64) -> f64 {
        let n = self.compression.len();
        let k = self
            .compression
            .partition_point(|&x| x <= c)
            .clamp(1, n - 1)
            - 1;
        let ck = self.compression[k];
        self.energy_at[k] + 0.5 * (self.force[k] + self.force_at(c).0) * (c - ck)
    }
}

impl ForceElement for TableSpring {
    /// Relative marker kinematics only (checked in the tests below).
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        let rel = Relative::of(input.i, input.j);
        let c = -rel.d[2];
        let c_rate = -rel.v[2];
        let (f_el, _) = self.force_at(c);
        let f_vis = self.damping * c_rate;
        let n = f_el + f_vis;
        ElementOutput {
            force: input.j.axes.column(2) * n,
            point: input.i.position,
            signal: n,
            power_loss: f_vis * c_rate,
            energy: self.energy(c),
            ..ElementOutput::default()
        }
    }

    fn signal_names(&self) -> &'static [&'static str] {
        TableSpringSpec::SIGNALS
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[table_spring]]`: nonlinear spring along the element z axis.
    TableSpringSpec, TableSpringType {
        /// Points [compression m, force N], compression increasing.
        #[serde(deserialize_with = "crate::elements::spec::strict::opt_pairs")]
        points: Vec<[f64; 2]>,
        /// Damping [N·s/m].
        damping: f64,
    }
);

/// Most points a force–deflection table may have.
pub const MAX_TABLE_POINTS: usize = 10_000;

impl ElementSpec for TableSpringSpec {
    const SIGNALS: &'static [&'static str] = &["normal_force"];
    fn build(p: &TableSpringType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        use crate::elements::spec::Quantity::*;
        let points = cx.require("points", &p.points)?;
        if points.len() > MAX_TABLE_POINTS {
            cx.err(
                "points",
                format!("{} points; at most {MAX_TABLE_POINTS}", points.len()),
            );
            return None;
        }
        for pt in &points {
            if let Some(e) = Clearance.problem(pt[0]).or_else(|| Force.problem(pt[1])) {
                cx.err("points", format!("{e} (point {pt:?})"));
                return None;
            }
        }
        let damping = cx.or("damping", p.damping, 0.0, Damping);
        match TableSpring::new(&points, damping) {
            Ok(t) => Some(super::Element::TableSpring(t)),
            Err(e @ TableSpringError::BadDamping(_)) => {
                cx.err("damping", e.to_string());
                None
            }
            Err(e) => {
                cx.err("points", e.to_string());
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;
    use crate::math::Vec3;

    /// Catches wrong interpolation/extrapolation of the force table.
    #[test]
    fn interpolation_and_extrapolation() {
        let s = TableSpring::new(
            &[[-0.01, -100.0], [0.0, 0.0], [0.01, 100.0], [0.02, 400.0]],
            0.0,
        )
        .unwrap();
        assert!((s.force_at(0.005).0 - 50.0).abs() < 1e-9);
        assert!((s.force_at(0.015).0 - 250.0).abs() < 1e-9);
        assert!((s.force_at(0.03).0 - 700.0).abs() < 1e-9);
        assert!((s.force_at(-0.02).0 + 200.0).abs() < 1e-9);
        assert!(TableSpring::new(&[[0.0, 0.0]], 0.0).is_err());
        assert!(TableSpring::new(&[[0.0, 0.0], [0.0, 1.0]], 0.0).is_err());
    }

    /// Catches an energy that is not the integral of the force (energy balance relies on it).
    #[test]
    fn energy_is_integral_of_force() {
        let s = TableSpring::new(
            &[[-0.01, -50.0], [0.0, 0.0], [0.01, 100.0], [0.02, 400.0]],
            0.0,
        )
        .unwrap();
        for &c in &[-0.02, -0.005, 0.0, 0.004, 0.01, 0.017, 0.03] {
            // central difference; at a kink its error is h·Δslope/2 (≤ 2e-4 here)
            let h = 1e-8;
            let de = (s.energy(c + h) - s.energy(c - h)) / (2.0 * h);
            assert!(
                (de - s.force_at(c).0).abs() < 1e-3 * (1.0 + s.force_at(c).0.abs()),
                "c={c}"
            );
        }
        let e = Element::TableSpring(
            TableSpring::new(&[[0.0, 0.0], [0.01, 100.0], [0.02, 400.0]], 5.0).unwrap(),
        );
        check_power_balance(
            &e,
            [
                Vec3::new(0.0, 0.0, -0.012),
                Vec3::zeros(),
                Vec3::new(0.0, 0.0, -0.1),
                Vec3::zeros(),
            ],
            [Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()],
            &[],
            1e-5,
        );
    }
}
