//! Kalker's FASTSIM (simplified theory of rolling contact; Kalker, Vehicle System Dynamics
//! 11, 1982) with the parabolic (original) or the elliptic traction bound.
//!
//! The ellipse is cut into `ny` strips of equal width; along each strip `nx` elements of
//! equal length are swept from the leading edge x = a_j to the trailing edge. In adhesion
//! the traction grows as dp_x/dx = ξ/L₁ − φy/L₃, dp_y/dx = η/L₂ + φx/L₃ (integrated exactly
//! between element centres); where |p| exceeds the bound g(x, y) it is scaled back onto it
//! (slip). Flexibilities L₁ = 8a/(3C₁₁G), L₂ = 8a/(3C₂₂G), L₃ = πa√(a/b)/(4GC₂₃), so that
//! Fx, Fy equal Kalker's linear theory at small creepage up to the midpoint quadratures:
//! 1 + 1/(2ny²) over the strips for ξ and η, and for the spin term (traction quadratic in
//! x) also 1 + 1/(2nx²) along them. As in Kalker's algorithm, sliding traction keeps the
//! direction in which it grew, (ξ/L₁ − φy/L₃, η/L₂ + φx/L₃). The sweep keeps one traction
//! vector per strip: no storage, no allocation. Strips are swept eight at a time, interleaved
//! (the same arithmetic per strip, so the same result as one strip after the other).

use serde::Serialize;

use super::kalker::kalker_coefficients;
use super::tangential::{ContactEllipse, CreepForces, Creepages, Material};

/// Shape of the traction bound μ·p(x, y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TractionBound {
    /// Kalker's original: 2μN/(πab)·(1 − x²/a² − y²/b²).
    Parabolic,
    /// Hertz pressure: 3μN/(2πab)·√(1 − x²/a² − y²/b²).
    Elliptic,
}

/// FASTSIM discretisation: `nx` elements along each of `ny` strips.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FastsimGrid {
    /// Elements per strip (rolling direction).
    pub nx: usize,
    /// Number of strips (lateral).
    pub ny: usize,
}

impl Default for FastsimGrid {
    /// 25 × 25 elements.
    fn default() -> Self {
        Self { nx: 25, ny: 25 }
    }
}

/// Strips swept together: independent sweeps interleaved so that the processor overlaps
/// their dependency chains (each element's slip test waits for the previous element of its
/// strip; a sliding element adds a root and a division to that chain). Every strip does
/// exactly the arithmetic of a sweep on its own, so the result does not depend on it.
const LANES: usize = 8;

/// Sweep `L` strips: half-lengths `ha`, lateral positions `y`, bound parameters `ry`,
/// longitudinal rates `kx` (ξ/L₁ − φy/L₃ per strip), lateral rate `ky` (η/L₂) and spin rate
/// `kspin` (φ/L₃); returns each strip's force and spin-moment contributions per unit width.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep<const L: usize>(
    ha: [f64; L],
    y: [f64; L],
    ry: [f64; L],
    kx: [f64; L],
    ky: f64,
    kspin: f64,
    nx: usize,
    bound: impl Fn(f64, f64) -> f64,
) -> [(f64, f64, f64); L] {
    let dx = ha.map(|h| 2.0 * h / nx as f64);
    let (mut px, mut py) = ([0.0_f64; L], [0.0_f64; L]);
    let mut x_prev = ha;
    let (mut fx, mut fy, mut mz) = ([0.0; L], [0.0; L], [0.0; L]);
    for i in 0..nx {
        let centre = i as f64 + 0.5;
        for l in 0..L {
            let x = ha[l] - centre * dx[l];
            let step = x - x_prev[l]; // negative
            px[l] += kx[l] * step;
            py[l] += ky * step + 0.5 * kspin * (x * x - x_prev[l] * x_prev[l]);
            let g = bound(x, ry[l]);
            // compare squares: no root (and no overflow-safe hypot) while the element adheres
            let p2 = px[l] * px[l] + py[l] * py[l];
            if p2 > g * g {
                let s = g / p2.sqrt();
                px[l] *= s;
                py[l] *= s;
            }
            fx[l] += px[l];
            fy[l] += py[l];
            mz[l] += x * py[l] - y[l] * px[l];
            x_prev[l] = x;
        }
    }
    std::array::from_fn(|l| (fx[l] * dx[l], fy[l] * dx[l], mz[l] * dx[l]))
}

/// Sweep strips `j = 0..ny` (`strip(j)` = lateral position, half-length, bound parameter,
/// longitudinal rate) in groups of [`LANES`], the remainder in groups of 4, 2 and 1, adding
/// each strip's contribution times `dy` to `total` in strip order.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep_all(
    ny: usize,
    strip: impl Fn(usize) -> (f64, f64, f64, f64),
    ky: f64,
    kspin: f64,
    nx: usize,
    dy: f64,
    bound: impl Fn(f64, f64) -> f64 + Copy,
    total: &mut CreepForces,
) {
    let mut add = |(fx, fy, mz): (f64, f64, f64)| {
        total.fx += fx * dy;
        total.fy += fy * dy;
        total.mz += mz * dy;
    };
    let mut j = 0;
    // groups of 8, then one of 4 and 2 and 1 for the remainder
    macro_rules! group {
        ($l:literal) => {{
            let p: [(f64, f64, f64, f64); $l] = std::array::from_fn(|l| strip(j + l));
            let r = sweep::<$l>(
                p.map(|q| q.1),
                p.map(|q| q.0),
                p.map(|q| q.2),
                p.map(|q| q.3),
                ky,
                kspin,
                nx,
                bound,
            );
            r.into_iter().for_each(&mut add);
            j += $l;
        }};
    }
    while j + LANES <= ny {
        group!(8);
    }
    if j + 4 <= ny {
        group!(4);
    }
    if j + 2 <= ny {
        group!(2);
    }
    if j < ny {
        group!(1);
    }
    debug_assert_eq!(j, ny);
}

/// FASTSIM creep forces for ellipse `e`, normal load `n` [N], creepages `c`, friction `mu`.
pub fn fastsim(
    e: ContactEllipse,
    n: f64,
    c: Creepages,
    mu: f64,
    m: &Material,
    bound: TractionBound,
    grid: FastsimGrid,
) -> CreepForces {
    if !(n > 0.0 && e.a > 0.0 && e.b > 0.0) || grid.nx == 0 || grid.ny == 0 {
        return CreepForces::default();
    }
    let (a, b) = (e.a, e.b);
    let k = kalker_coefficients(a, b, m.poisson_ratio);
    let g = m.shear_modulus;
    let l1 = 8.0 * a / (3.0 * k.c11 * g);
    let l2 = 8.0 * a / (3.0 * k.c22 * g);
    let l3 = std::f64::consts::PI * a * (a / b).sqrt() / (4.0 * g * k.c23);
    let mu = mu.max(0.0);
    let dy = 2.0 * b / grid.ny as f64;
    let inv_a2 = 1.0 / (a * a);
    let mut total = CreepForces::default();
    let strip_at = |j: usize| {
        let y = -b + (j as f64 + 0.5) * dy;
        let ry = 1.0 - (y / b) * (y / b);
        (y, a * ry.sqrt(), ry, c.xi / l1 - c.phi * y / l3)
    };
    let (ky, kspin) = (c.eta / l2, c.phi / l3);
    match bound {
        TractionBound::Parabolic => {
            let g0 = 2.0 * mu * n / (std::f64::consts::PI * a * b);
            let g = move |x: f64, ry: f64| g0 * (ry - x * x * inv_a2).max(0.0);
            sweep_all(grid.ny, strip_at, ky, kspin, grid.nx, dy, g, &mut total);
        }
        TractionBound::Elliptic => {
            let g0 = 1.5 * mu * n / (std::f64::consts::PI * a * b);
            let g = move |x: f64, ry: f64| g0 * (ry - x * x * inv_a2).max(0.0).sqrt();
            sweep_all(grid.ny, strip_at, ky, kspin, grid.nx, dy, g, &mut total);
        }
    }
    total
}

/// FASTSIM for a 2-D (plane-strain) rolling contact of half-width `a` [m] under line load
/// `n_per_length` [N/m] with longitudinal creepage `xi`: tangential force per unit length
/// [N/m]. Flexibility L = 4a(1 − ν)/(πG) matches Carter's initial slope; the elliptic bound
/// is the 2-D Hertz pressure μ·2N'/(πa)·√(1 − x²/a²), the parabolic one μ·3N'/(4a)·(1 − x²/a²).
pub fn fastsim_2d(
    a: f64,
    n_per_length: f64,
    xi: f64,
    mu: f64,
    m: &Material,
    bound: TractionBound,
    nx: usize,
) -> f64 {
    if !(n_per_length > 0.0 && a > 0.0) || nx == 0 {
        return 0.0;
    }
    let l = 4.0 * a * (1.0 - m.poisson_ratio) / (std::f64::consts::PI * m.shear_modulus);
    let [(fx, _, _)] = match bound {
        TractionBound::Parabolic => {
            let g0 = 0.75 * mu * n_per_length / a;
            sweep([a], [0.0], [1.0], [xi / l], 0.0, 0.0, nx, |x, _| {
                g0 * (1.0 - (x / a) * (x / a)).max(0.0)
            })
        }
        TractionBound::Elliptic => {
            let g0 = 2.0 * mu * n_per_length / (std::f64::consts::PI * a);
            sweep([a], [0.0], [1.0], [xi / l], 0.0, 0.0, nx, |x, _| {
                g0 * (1.0 - (x / a) * (x / a)).max(0.0).sqrt()
            })
        }
    };
    fx
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One strip swept alone: the sweep as written before the strips were interleaved.
    fn strip_alone(
        ha: f64,
        y: f64,
        ry: f64,
        nx: usize,
        k: (f64, f64, f64),
        g0: f64,
        a: f64,
    ) -> (f64, f64, f64) {
        let dx = 2.0 * ha / nx as f64;
        let (mut px, mut py, mut x_prev) = (0.0_f64, 0.0_f64, ha);
        let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
        for i in 0..nx {
            let x = ha - (i as f64 + 0.5) * dx;
            let step = x - x_prev;
            px += k.0 * step;
            py += k.1 * step + 0.5 * k.2 * (x * x - x_prev * x_prev);
            let g = g0 * (ry - x * x / (a * a)).max(0.0);
            let p = px.hypot(py);
            if p > g {
                px *= g / p;
                py *= g / p;
            }
            fx += px;
            fy += py;
            mz += x * py - y * px;
            x_prev = x;
        }
        (fx * dx, fy * dx, mz * dx)
    }

    /// Interleaving the strips gives each strip's own result: the totals agree with strips
    /// swept one after the other to round-off, in adhesion, partial slip and full slip, for
    /// strip counts that fill the lanes and leave remainders.
    #[test]
    fn interleaved_strips_equal_strips_alone() {
        let m = Material::default();
        let e = ContactEllipse { a: 6e-3, b: 4e-3 };
        let (n, mu) = (60e3, 0.3);
        for ny in [1, 3, 4, 7, 8, 12, 25] {
            let grid = FastsimGrid { nx: 9, ny };
            for (xi, eta, phi) in [
                (1e-5, 0.0, 0.0),
                (-4e-4, 1e-3, 0.5),
                (2e-3, -3e-3, 2.0),
                (0.0, 0.0, -3.0),
                (0.02, 0.01, 1.0),
            ] {
                let c = Creepages { xi, eta, phi };
                let got = fastsim(e, n, c, mu, &m, TractionBound::Parabolic, grid);
                let k = kalker_coefficients(e.a, e.b, m.poisson_ratio);
                let g = m.shear_modulus;
                let l1 = 8.0 * e.a / (3.0 * k.c11 * g);
                let l2 = 8.0 * e.a / (3.0 * k.c22 * g);
                let l3 = std::f64::consts::PI * e.a * (e.a / e.b).sqrt() / (4.0 * g * k.c23);
                let g0 = 2.0 * mu * n / (std::f64::consts::PI * e.a * e.b);
                let dy = 2.0 * e.b / ny as f64;
                let mut want = CreepForces::default();
                for j in 0..ny {
                    let y = -e.b + (j as f64 + 0.5) * dy;
                    let ry = 1.0 - (y / e.b) * (y / e.b);
                    let rate = (xi / l1 - phi * y / l3, eta / l2, phi / l3);
                    let (fx, fy, mz) = strip_alone(e.a * ry.sqrt(), y, ry, grid.nx, rate, g0, e.a);
                    want.fx += fx * dy;
                    want.fy += fy * dy;
                    want.mz += mz * dy;
                }
                let scale = mu * n;
                for (a, b) in [
                    (got.fx, want.fx),
                    (got.fy, want.fy),
                    (got.mz / e.a, want.mz / e.a),
                ] {
                    assert!((a - b).abs() <= 1e-12 * scale, "ny {ny}, {c:?}: {a} vs {b}");
                }
                assert!(
                    got.fx != 0.0 || got.fy != 0.0 || got.mz != 0.0,
                    "non-trivial case {c:?}"
                );
            }
        }
    }
}
