//! Contact geometry tabulated over lateral displacement and yaw angle (y, ψ), for a
//! wheel–rail contact element in curves, where the wheelset runs yawed.
//!
//! [`GeometryTable2d::build`] solves the rigid contact ([`WheelRailPair::solve`]) on a
//! uniform (y, ψ) grid in parallel (rayon); [`GeometryTable2d::lookup`] interpolates
//! bilinearly without allocating. Contact-point jumps are smeared over one grid cell, as in
//! the 1-D [`super::geometry_table::ContactGeometryTable`]. Plain data, `Send + Sync`.

use rayon::prelude::*;

use super::axis::Axis;
use super::geometry::{GeometryError, SideContact, WheelRailPair, WheelsetContact};

/// Contact geometry tabulated over lateral displacement y and yaw angle ψ.
#[derive(Debug, Clone)]
pub struct GeometryTable2d {
    y: Axis,
    yaw: Axis,
    /// Row-major: `entries[i_yaw * n_y + i_y]`.
    entries: Vec<WheelsetContact>,
}

impl GeometryTable2d {
    /// Tabulate `pair` for y in [−y_max, y_max] step `dy` [m] and ψ in [−yaw_max, yaw_max]
    /// step `dyaw` [rad], all points solved in parallel. Refuses non-positive or non-finite
    /// steps and ranges; returns the first solver failure.
    pub fn build(
        pair: &WheelRailPair,
        y_max: f64,
        dy: f64,
        yaw_max: f64,
        dyaw: f64,
    ) -> Result<Self, GeometryError> {
        let [y, yaw] = Axis::checked_pair(
            "<geometry table>",
            [
                ("y_max", y_max, "dy", dy),
                ("yaw_max", yaw_max, "dyaw", dyaw),
            ],
        )?;
        let entries = (0..y.n * yaw.n)
            .into_par_iter()
            .map(|k| pair.solve(y.value(k % y.n), yaw.value(k / y.n)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { y, yaw, entries })
    }

    /// Tabulated range of y [m].
    pub fn y_range(&self) -> (f64, f64) {
        (self.y.start, self.y.end())
    }

    /// Tabulated range of ψ [rad].
    pub fn yaw_range(&self) -> (f64, f64) {
        (self.yaw.start, self.yaw.end())
    }

    /// Grid steps (dy [m], dψ [rad]).
    pub fn steps(&self) -> (f64, f64) {
        (self.y.step, self.yaw.step)
    }

    /// Number of grid points (n_y, n_ψ).
    pub fn shape(&self) -> (usize, usize) {
        (self.y.n, self.yaw.n)
    }

    /// The tabulated solution at grid indices (i_y, i_ψ).
    pub fn entry(&self, i_y: usize, i_yaw: usize) -> &WheelsetContact {
        &self.entries[i_yaw * self.y.n + i_y]
    }

    /// Contact geometry at (y [m], ψ [rad]) by bilinear interpolation; both are clamped to
    /// the tabulated ranges. Allocation-free, O(1).
    #[inline]
    pub fn lookup(&self, y: f64, yaw: f64) -> WheelsetContact {
        let (i, t) = self.y.locate(y);
        let (j, u) = self.yaw.locate(yaw);
        let i1 = (i + 1).min(self.y.n - 1);
        let j1 = (j + 1).min(self.yaw.n - 1);
        let (a, b) = (self.entry(i, j), self.entry(i1, j));
        let (c, d) = (self.entry(i, j1), self.entry(i1, j1));
        let l = |p: f64, q: f64, r: f64, s: f64| {
            let lo = p + t * (q - p);
            let hi = r + t * (s - r);
            lo + u * (hi - lo)
        };
        let side = |p: &SideContact, q: &SideContact, r: &SideContact, s: &SideContact| {
            let lo = SideContact::lerp(p, q, t);
            let hi = SideContact::lerp(r, s, t);
            SideContact::lerp(&lo, &hi, u)
        };
        WheelsetContact {
            y: y.clamp(self.y.start, self.y.end()),
            yaw: yaw.clamp(self.yaw.start, self.yaw.end()),
            roll: l(a.roll, b.roll, c.roll, d.roll),
            rise: l(a.rise, b.rise, c.rise, d.rise),
            left: side(&a.left, &b.left, &c.left, &d.left),
            right: side(&a.right, &b.right, &c.right, &d.right),
        }
    }
}
