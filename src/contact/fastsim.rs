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
//! vector per strip: no storage, no allocation.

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

/// Sweep one strip of half-length `ha` at lateral position `y`: returns the force and the
/// spin-moment contributions per unit strip width.
#[allow(clippy::too_many_arguments)]
#[inline]
fn strip(
    ha: f64,
    y: f64,
    nx: usize,
    rate: (f64, f64, f64),
    bound: impl Fn(f64) -> f64,
) -> (f64, f64, f64) {
    let (kx, ky, kspin) = rate; // ξ/L1 − φy/L3, η/L2, φ/L3
    let dx = 2.0 * ha / nx as f64;
    let (mut px, mut py) = (0.0_f64, 0.0_f64);
    let mut x_prev = ha;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for i in 0..nx {
        let x = ha - (i as f64 + 0.5) * dx;
        let step = x - x_prev; // negative
        px += kx * step;
        py += ky * step + 0.5 * kspin * (x * x - x_prev * x_prev);
        let g = bound(x);
        // compare squares: no root (and no overflow-safe hypot) while the element adheres
        let p2 = px * px + py * py;
        if p2 > g * g {
            let s = g / p2.sqrt();
            px *= s;
            py *= s;
        }
        fx += px;
        fy += py;
        mz += x * py - y * px;
        x_prev = x;
    }
    (fx * dx, fy * dx, mz * dx)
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
    for j in 0..grid.ny {
        let y = -b + (j as f64 + 0.5) * dy;
        let ry = 1.0 - (y / b) * (y / b);
        let ha = a * ry.sqrt();
        let rate = (c.xi / l1 - c.phi * y / l3, c.eta / l2, c.phi / l3);
        let (fx, fy, mz) = match bound {
            TractionBound::Parabolic => {
                let g0 = 2.0 * mu * n / (std::f64::consts::PI * a * b);
                strip(ha, y, grid.nx, rate, |x| {
                    g0 * (ry - x * x * inv_a2).max(0.0)
                })
            }
            TractionBound::Elliptic => {
                let g0 = 1.5 * mu * n / (std::f64::consts::PI * a * b);
                strip(ha, y, grid.nx, rate, |x| {
                    g0 * (ry - x * x * inv_a2).max(0.0).sqrt()
                })
            }
        };
        total.fx += fx * dy;
        total.fy += fy * dy;
        total.mz += mz * dy;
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
    let rate = (xi / l, 0.0, 0.0);
    let (fx, _, _) = match bound {
        TractionBound::Parabolic => {
            let g0 = 0.75 * mu * n_per_length / a;
            strip(a, 0.0, nx, rate, |x| {
                g0 * (1.0 - (x / a) * (x / a)).max(0.0)
            })
        }
        TractionBound::Elliptic => {
            let g0 = 2.0 * mu * n_per_length / (std::f64::consts::PI * a);
            strip(a, 0.0, nx, rate, |x| {
                g0 * (1.0 - (x / a) * (x / a)).max(0.0).sqrt()
            })
        }
    };
    fx
}
