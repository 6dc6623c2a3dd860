//! Track irregularities as functions of s: lateral alignment and vertical level of the
//! track centre line, cross level (z_left − z_right) and gauge deviation, all in metres,
//! sampled on an increasing s grid and interpolated by natural cubic splines (C²), so the
//! rails' velocities V·d/ds and accelerations V²·d²/ds² are continuous: a C¹ interpolant
//! kinks the contact forces at every sample, which cost the integrator a quarter more steps
//! on ERRI irregularities (3 744 against 2 987, docs/track.md). Lookup is O(log n) and
//! allocation-free. Outside the sampled range every channel is zero (perfect track);
//! [`IrregularityProfile::covers`] lets a caller check that a run stays inside.
//!
//! Sources: a measured-geometry CSV ([`IrregularityProfile::from_csv`]) or a synthesis from
//! PSDs (`super::synthesis`).
//!
//! CSV format: a header of `quantity_unit` names, `s_m` first, then any of `alignment`,
//! `level`, `cross_level`, `gauge_deviation`, each with `_mm` or `_m`; a missing channel
//! is zero. Example: `s_m,alignment_mm,level_mm,cross_level_mm,gauge_deviation_mm`.

use std::path::Path;

use super::psd::Channel;
use crate::error::{InputError, InputErrors};

/// Irregularity values (or their s-derivatives) at one s [m] (derivatives: [-]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Irregularity {
    /// Lateral alignment, +y (left) [m].
    pub alignment: f64,
    /// Vertical level, +z [m].
    pub level: f64,
    /// Cross level z_left − z_right [m].
    pub cross_level: f64,
    /// Gauge deviation from nominal, positive wider [m].
    pub gauge: f64,
}

impl Irregularity {
    /// Value of one channel.
    pub fn get(&self, c: Channel) -> f64 {
        match c {
            Channel::Alignment => self.alignment,
            Channel::Level => self.level,
            Channel::CrossLevel => self.cross_level,
            Channel::Gauge => self.gauge,
        }
    }

    fn set(&mut self, c: Channel, v: f64) {
        match c {
            Channel::Alignment => self.alignment = v,
            Channel::Level => self.level = v,
            Channel::CrossLevel => self.cross_level = v,
            Channel::Gauge => self.gauge = v,
        }
    }
}

/// Sampled irregularities of the four channels with their spline slopes.
#[derive(Debug, Clone, PartialEq)]
pub struct IrregularityProfile {
    /// Where the data came from (file, or a synthesis description).
    pub source: String,
    s: Vec<f64>,
    values: [Vec<f64>; 4],
    /// Per node the four values then the four spline slopes: what one evaluation reads,
    /// side by side in memory.
    nodes: Vec<[f64; 8]>,
    /// First s and 1/Δs when the samples are equally spaced (to 1e-9 of Δs): the cell is
    /// then found in O(1) instead of by bisection.
    uniform: Option<(f64, f64)>,
}

/// Node slopes of the natural cubic spline through (s, v): the C² interpolant (de Boor,
/// *A Practical Guide to Splines*, ch. IV), so the rails' velocities *and* accelerations
/// V²·d²/ds² are continuous. Interior nodes: hᵢ·mᵢ₋₁ + 2(hᵢ₋₁ + hᵢ)·mᵢ + hᵢ₋₁·mᵢ₊₁ =
/// 3(hᵢ·δᵢ₋₁ + hᵢ₋₁·δᵢ); ends: zero curvature. Solved by the Thomas algorithm (the matrix is
/// strictly diagonally dominant). Two samples give the straight line.
fn slopes(s: &[f64], v: &[f64]) -> Vec<f64> {
    let n = s.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let delta = |i: usize| (v[i + 1] - v[i]) / (s[i + 1] - s[i]);
    // rows: a·m[i-1] + b·m[i] + c·m[i+1] = r
    let (mut c_star, mut r_star) = (vec![0.0; n], vec![0.0; n]);
    // first row: 2·m0 + m1 = 3·δ0
    c_star[0] = 0.5;
    r_star[0] = 1.5 * delta(0);
    for i in 1..n {
        let (a, b, c, r) = if i == n - 1 {
            (1.0, 2.0, 0.0, 3.0 * delta(n - 2))
        } else {
            let (h0, h1) = (s[i] - s[i - 1], s[i + 1] - s[i]);
            (
                h1,
                2.0 * (h0 + h1),
                h0,
                3.0 * (h1 * delta(i - 1) + h0 * delta(i)),
            )
        };
        let den = b - a * c_star[i - 1];
        c_star[i] = c / den;
        r_star[i] = (r - a * r_star[i - 1]) / den;
    }
    let mut m = r_star;
    for i in (0..n - 1).rev() {
        m[i] -= c_star[i] * m[i + 1];
    }
    m
}

/// Rows out of order a file's errors name one by one; the rest are counted in one error
/// (the errors of a file of millions of bad rows would take gigabytes).
pub const LISTED_ROWS: usize = 100;

impl IrregularityProfile {
    /// Build from samples; `s` strictly increasing and every value finite (checked, with
    /// errors naming `field_prefix[i]`).
    pub fn from_samples(
        source: impl Into<String>,
        s: Vec<f64>,
        values: [Vec<f64>; 4],
    ) -> Result<Self, InputErrors> {
        let source = source.into();
        let mut errs = Vec::new();
        if s.len() < 2 {
            errs.push(InputError::new(
                &source,
                "s_m",
                format!("needs at least 2 samples, got {}", s.len()),
            ));
        }
        let mut disordered = 0;
        for (i, w) in s.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]) == Some(std::cmp::Ordering::Greater) {
                continue;
            }
            disordered += 1;
            if disordered <= LISTED_ROWS {
                errs.push(InputError::new(
                    &source,
                    format!("s_m[{}]", i + 1),
                    format!(
                        "s must increase strictly: {} after {} (data row {})",
                        w[1],
                        w[0],
                        i + 2
                    ),
                ));
            }
        }
        if disordered > LISTED_ROWS {
            errs.push(InputError::new(
                &source,
                "s_m",
                format!(
                    "and {} more rows where s does not increase",
                    disordered - LISTED_ROWS
                ),
            ));
        }
        for (c, v) in Channel::ALL.iter().zip(values.iter()) {
            if v.len() != s.len() {
                errs.push(InputError::new(
                    &source,
                    format!("{c:?}"),
                    format!("{} values for {} s samples", v.len(), s.len()),
                ));
            }
        }
        if !errs.is_empty() {
            return Err(InputErrors(errs));
        }
        let slopes = [
            slopes(&s, &values[0]),
            slopes(&s, &values[1]),
            slopes(&s, &values[2]),
            slopes(&s, &values[3]),
        ];
        let nodes = (0..s.len())
            .map(|i| {
                let mut n = [0.0; 8];
                for k in 0..4 {
                    n[k] = values[k][i];
                    n[4 + k] = slopes[k][i];
                }
                n
            })
            .collect();
        let ds = (s[s.len() - 1] - s[0]) / (s.len() - 1) as f64;
        let uniform = s
            .windows(2)
            .all(|w| ((w[1] - w[0]) - ds).abs() <= 1e-9 * ds)
            .then_some((s[0], 1.0 / ds));
        Ok(Self {
            source,
            s,
            values,
            nodes,
            uniform,
        })
    }

    /// The cell [s_i, s_i+1] holding s (s inside the range): the last i with s_i ≤ s, at most
    /// n − 2.
    #[inline]
    fn cell(&self, s: f64) -> usize {
        let last = self.s.len() - 2;
        match self.uniform {
            Some((s0, inv)) => {
                // the guess is exact but for rounding at a node: step to the right cell
                let mut i = (((s - s0) * inv).max(0.0) as usize).min(last);
                while i > 0 && s < self.s[i] {
                    i -= 1;
                }
                while i < last && s >= self.s[i + 1] {
                    i += 1;
                }
                i
            }
            None => self
                .s
                .partition_point(|x| *x <= s)
                .saturating_sub(1)
                .min(last),
        }
    }

    /// First and last s of the samples [m].
    pub fn range(&self) -> (f64, f64) {
        (
            self.s.first().copied().unwrap_or(0.0),
            self.s.last().copied().unwrap_or(0.0),
        )
    }

    /// True when [s_from, s_to] lies inside the sampled range.
    pub fn covers(&self, s_from: f64, s_to: f64) -> bool {
        let (a, b) = self.range();
        s_from >= a && s_to <= b
    }

    /// The samples of one channel (s, values).
    pub fn samples(&self, c: Channel) -> (&[f64], &[f64]) {
        (&self.s, &self.values[c as usize])
    }

    /// Values and s-derivatives at s (zero outside the sampled range); O(log n).
    pub fn at(&self, s: f64) -> (Irregularity, Irregularity) {
        let (mut v, mut d) = (Irregularity::default(), Irregularity::default());
        let (a, b) = self.range();
        if !(s >= a && s <= b) {
            return (v, d);
        }
        let i = self.cell(s);
        let (s0, s1) = (self.s[i], self.s[i + 1]);
        let h = s1 - s0;
        let t = (s - s0) / h;
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        let (g00, g10, g01, g11) = (
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            -6.0 * t2 + 6.0 * t,
            3.0 * t2 - 2.0 * t,
        );
        let (n0, n1) = (&self.nodes[i], &self.nodes[i + 1]);
        for c in Channel::ALL {
            let k = c as usize;
            let (y0, y1) = (n0[k], n1[k]);
            let (m0, m1) = (n0[4 + k], n1[4 + k]);
            v.set(c, h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1);
            d.set(c, (g00 * y0 + g01 * y1) / h + g10 * m0 + g11 * m1);
        }
        (v, d)
    }

    /// Read a measured-geometry CSV (format in the module doc).
    pub fn from_csv(path: &Path) -> Result<Self, InputErrors> {
        let source = path.display().to_string();
        let text = crate::error::read_text_file(path, &source).map_err(|e| InputErrors(vec![e]))?;
        Self::parse_csv(&text, &source)
    }

    /// Parse measured-geometry CSV text; `source` names it in errors.
    pub fn parse_csv(text: &str, source: &str) -> Result<Self, InputErrors> {
        let one =
            |field: &str, reason: String| InputErrors(vec![InputError::new(source, field, reason)]);
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header = rdr
            .headers()
            .map_err(|e| one("", format!("cannot read the CSV header: {e}")))?
            .clone();
        // Column map: (channel or None for s, scale to metres).
        let mut columns: Vec<(Option<Channel>, f64)> = Vec::new();
        let mut errs = Vec::new();
        for (k, name) in header.iter().enumerate() {
            let (q, unit) = match name.rsplit_once('_') {
                Some((q, u)) => (q, u),
                None => (name, ""),
            };
            let scale = match unit {
                "m" => 1.0,
                "mm" => 1e-3,
                _ => {
                    errs.push(InputError::new(
                        source,
                        name,
                        "a column name must end in its unit, `_m` or `_mm` (e.g. `alignment_mm`)",
                    ));
                    1.0
                }
            };
            let ch = match q {
                "s" => None,
                "alignment" => Some(Channel::Alignment),
                "level" => Some(Channel::Level),
                "cross_level" => Some(Channel::CrossLevel),
                "gauge_deviation" => Some(Channel::Gauge),
                _ => {
                    errs.push(InputError::new(
                        source,
                        name,
                        "unknown column: expected s, alignment, level, cross_level or gauge_deviation with a unit",
                    ));
                    continue;
                }
            };
            if k == 0 && ch.is_some() || k > 0 && ch.is_none() {
                errs.push(InputError::new(
                    source,
                    name,
                    "the first column, and only it, must be `s_m` (or `s_mm`)",
                ));
            }
            if ch.is_some() && columns.iter().any(|(c, _)| *c == ch) {
                errs.push(InputError::new(source, name, "column given twice"));
            }
            columns.push((ch, scale));
        }
        if columns.is_empty() {
            errs.push(InputError::new(source, "", "the CSV has no columns"));
        }
        if !errs.is_empty() {
            return Err(InputErrors(errs));
        }
        let mut s = Vec::new();
        let mut values: [Vec<f64>; 4] = Default::default();
        for (row, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| one("", format!("data row {}: {e}", row + 1)))?;
            if rec.len() != columns.len() {
                errs.push(InputError::new(
                    source,
                    "",
                    format!(
                        "data row {}: {} fields for {} columns",
                        row + 1,
                        rec.len(),
                        columns.len()
                    ),
                ));
                continue;
            }
            let mut present = [false; 4];
            for (k, ((ch, scale), field)) in columns.iter().zip(rec.iter()).enumerate() {
                let v = match field.parse::<f64>() {
                    Ok(v) if v.is_finite() => v * scale,
                    _ => {
                        errs.push(InputError::new(
                            source,
                            format!("{}[{row}]", header.get(k).unwrap_or("?")),
                            format!("data row {}: `{field}` is not a finite number", row + 1),
                        ));
                        0.0
                    }
                };
                match ch {
                    None => s.push(v),
                    Some(c) => {
                        values[*c as usize].push(v);
                        present[*c as usize] = true;
                    }
                }
            }
            for c in Channel::ALL {
                if !present[c as usize] {
                    values[c as usize].push(0.0);
                }
            }
        }
        if !errs.is_empty() {
            return Err(InputErrors(errs));
        }
        Self::from_samples(source, s, values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches an O(1) cell lookup on equally spaced samples that picks another cell than
    /// the bisection (at the nodes, one ulp either side of them, between them and at the
    /// ends), or that is taken on a grid that is not equally spaced: the values and slopes
    /// must be bit for bit those of the bisection.
    #[test]
    fn uniform_grid_lookup_equals_the_bisection() {
        let n = 401;
        let ds = 0.25;
        let s: Vec<f64> = (0..n).map(|i| 5.6 + ds * i as f64).collect();
        let v = |f: f64| s.iter().map(|x| (f * x).sin() * 1e-3).collect::<Vec<_>>();
        let p =
            IrregularityProfile::from_samples("test", s.clone(), [v(0.7), v(1.3), v(2.1), v(0.4)])
                .unwrap();
        assert!(p.uniform.is_some());
        let mut bisect = p.clone();
        bisect.uniform = None;
        let mut at = vec![s[0], s[n - 1]];
        for &x in &s {
            at.extend([x, x.next_up(), x.next_down(), x + 0.5 * ds, x + 0.137 * ds]);
        }
        for x in at {
            let (a, b) = (p.at(x), bisect.at(x));
            for c in Channel::ALL {
                assert_eq!(a.0.get(c).to_bits(), b.0.get(c).to_bits(), "value at {x}");
                assert_eq!(a.1.get(c).to_bits(), b.1.get(c).to_bits(), "slope at {x}");
            }
        }
        // a grid with one uneven spacing is not taken as uniform
        let mut s2 = s.clone();
        s2[200] += 0.01;
        let p2 = IrregularityProfile::from_samples("test", s2, [v(0.7), v(1.3), v(2.1), v(0.4)])
            .unwrap();
        assert!(p2.uniform.is_none());
    }
}
