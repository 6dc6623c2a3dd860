//! Flat centre bowl: a disc on body `i` resting on the plane of body `j`, with a
//! compression-only pressure field and load-sensitive friction over its face.
//!
//! The car body of a European freight wagon rests on each bogie through a flat centre
//! plate (the pivot, a disc on the body) in a bowl on the bogie bolster; a centre pin holds
//! the two horizontal translations (`joint` of kind `pin`). The plate carries the vertical
//! load, holds the body's roll and pitch relative to the bogie until one edge lifts, and
//! resists the bogie's rotation by friction. raildyn integrates the contact over the disc
//! (radius R, optional inner radius Rᵢ for an annular plate): quadrature points fixed on
//! `i`, each a unilateral spring–damper against `j`'s x–y plane with the share of area w
//! it stands for, δ the penetration of the point below the plane (minus `gap`):
//!
//! ```text
//! n = max(0, w·(k·δ + c·δ̇))  for δ > 0,   friction f = f(v_t; n)  (seed eqs. 1–4)
//! ```
//!
//! with k, c the plate's total vertical stiffness and damping, v_t the point's sliding
//! velocity in the plane and f the regularised law with the plate's χ spread over its area
//! (slope w·χ per point, so that the whole plate sliding uniformly has the slope χ). Closed forms the tests check (a rigid plate, uniform pressure):
//!
//! * fully seated: δ = W/k; tilt stiffness k·(R² + Rᵢ²)/4 about any axis in the plane;
//! * the first edge lifts at the tipping moment's kern value M = W·(R² + Rᵢ²)/(4R);
//! * past it the moment rises toward W·R, the plate standing on its rim;
//! * sliding in yaw: the friction torque μ·W·(2/3)·(R³ − Rᵢ³)/(R² − Rᵢ²).
//!
//! Quadrature: Gauss–Lobatto in s = ρ² over [Rᵢ², R²] (the area element is uniform in s,
//! and the rim is a node, so edge lift-off and the rim tipping moment are exact) times
//! equally spaced sectors (a node at θ = 0 and θ = 90°). Tilt moments are exact; the
//! friction torque (∫ρ, not polynomial in s) is within 0.7 % at 5 rings.

use super::spec::{BuildCx, ElementSpec, Quantity};
use super::{ElementInput, ElementOutput, ElementSinks, ForceElement};
use crate::friction::FrictionLaw;
use crate::math::Vec3;

/// Smallest and largest number of quadrature rings (Gauss–Lobatto rules tabulated).
pub const RINGS: (usize, usize) = (3, 6);
/// Smallest and largest number of quadrature sectors.
pub const SECTORS: (usize, usize) = (4, 64);

/// Gauss–Lobatto nodes and weights on [−1, 1] for `n` points (3 … 6).
fn lobatto(n: usize) -> (Vec<f64>, Vec<f64>) {
    let s7 = 7.0_f64.sqrt();
    match n {
        3 => (vec![-1.0, 0.0, 1.0], vec![1.0 / 3.0, 4.0 / 3.0, 1.0 / 3.0]),
        4 => {
            let a = (0.2_f64).sqrt();
            (
                vec![-1.0, -a, a, 1.0],
                vec![1.0 / 6.0, 5.0 / 6.0, 5.0 / 6.0, 1.0 / 6.0],
            )
        }
        5 => {
            let a = (3.0_f64 / 7.0).sqrt();
            (
                vec![-1.0, -a, 0.0, a, 1.0],
                vec![0.1, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 0.1],
            )
        }
        _ => {
            let a = (1.0 / 3.0 - 2.0 * s7 / 21.0).sqrt();
            let b = (1.0 / 3.0 + 2.0 * s7 / 21.0).sqrt();
            let (wa, wb) = ((14.0 + s7) / 30.0, (14.0 - s7) / 30.0);
            (
                vec![-1.0, -b, -a, a, b, 1.0],
                vec![1.0 / 15.0, wb, wa, wa, wb, 1.0 / 15.0],
            )
        }
    }
}

/// A point of the plate's quadrature: position in `i` axes (z = 0) and share of area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatePoint {
    /// x in the plate (marker `i` axes) [m].
    pub x: f64,
    /// y in the plate [m].
    pub y: f64,
    /// Share of the plate's area this point stands for (the shares sum to 1) [-].
    pub share: f64,
}

/// Flat centre plate on `i` against the plane of `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreBowl {
    /// Outer radius R [m].
    pub radius: f64,
    /// Inner radius Rᵢ (0: a full disc) [m].
    pub inner_radius: f64,
    /// Total vertical contact stiffness of the fully seated plate [N/m].
    pub stiffness: f64,
    /// Total vertical contact damping [N·s/m].
    pub damping: f64,
    /// Clearance between plate and bowl at design [m] (negative: preloaded).
    pub gap: f64,
    /// Friction of the plate faces (μ = 0: frictionless).
    pub friction: FrictionLaw,
    /// Quadrature points and their moments (fixed at build; evaluation does not allocate).
    pub quadrature: PlateQuadrature,
}

/// A plate's quadrature points with their moments, kept consistent by construction.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateQuadrature {
    points: Vec<PlatePoint>,
    moments: PlateMoments,
}

impl PlateQuadrature {
    /// The quadrature of `points`.
    pub fn new(points: Vec<PlatePoint>) -> Self {
        let moments = PlateMoments::of(&points);
        Self { points, moments }
    }

    /// The standard rule over the annulus [Rᵢ, R] ([`plate_quadrature`]).
    pub fn annulus(radius: f64, inner_radius: f64, rings: usize, sectors: usize) -> Self {
        Self::new(plate_quadrature(radius, inner_radius, rings, sectors))
    }

    /// The points.
    pub fn points(&self) -> &[PlatePoint] {
        &self.points
    }

    /// Their share-weighted moments.
    pub fn moments(&self) -> &PlateMoments {
        &self.moments
    }
}

/// Share-weighted moments of a plate's quadrature points: Σw, Σw·x, Σw·y, Σw·x², Σw·x·y,
/// Σw·y² (plate axes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlateMoments {
    /// Σw [-].
    pub m0: f64,
    /// Σw·x [m].
    pub mx: f64,
    /// Σw·y [m].
    pub my: f64,
    /// Σw·x² [m²].
    pub mxx: f64,
    /// Σw·x·y [m²].
    pub mxy: f64,
    /// Σw·y² [m²].
    pub myy: f64,
    /// Largest distance of a point from the plate's centre [m].
    pub reach: f64,
}

impl PlateMoments {
    /// The moments of `points`.
    pub fn of(points: &[PlatePoint]) -> Self {
        points.iter().fold(Self::default(), |m, p| Self {
            m0: m.m0 + p.share,
            mx: m.mx + p.share * p.x,
            my: m.my + p.share * p.y,
            mxx: m.mxx + p.share * p.x * p.x,
            mxy: m.mxy + p.share * p.x * p.y,
            myy: m.myy + p.share * p.y * p.y,
            reach: m.reach.max(p.x.hypot(p.y)),
        })
    }

    /// Σw·f(p) for f affine in the plate coordinates, f = f0 + fx·x + fy·y.
    #[inline]
    fn linear(&self, f: [f64; 3]) -> f64 {
        f[0] * self.m0 + f[1] * self.mx + f[2] * self.my
    }

    /// Σw·f(p)·(x, y) for f affine in the plate coordinates.
    #[inline]
    fn first(&self, f: [f64; 3]) -> [f64; 2] {
        [
            f[0] * self.mx + f[1] * self.mxx + f[2] * self.mxy,
            f[0] * self.my + f[1] * self.mxy + f[2] * self.myy,
        ]
    }

    /// Σw·f(p)² for f affine in the plate coordinates.
    #[inline]
    fn square(&self, f: [f64; 3]) -> f64 {
        let [f0, fx, fy] = f;
        f0 * f0 * self.m0
            + 2.0 * f0 * (fx * self.mx + fy * self.my)
            + fx * fx * self.mxx
            + 2.0 * fx * fy * self.mxy
            + fy * fy * self.myy
    }

    /// The smallest value of f affine over a disc of radius `reach` (a lower bound of f
    /// at every point).
    #[inline]
    fn lower_bound(&self, f: [f64; 3]) -> f64 {
        f[0] - self.reach * f[1].hypot(f[2])
    }
}

/// What the plate does at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CentreBowlOutput {
    /// Total normal force [N].
    pub normal: f64,
    /// Moment of the contact forces on `i` about its centre, `j` axes [N·m].
    pub moment: [f64; 3],
    /// Share of the plate's area in contact [-].
    pub contact_share: f64,
}

/// The plate's quadrature: `rings` × `sectors` points over the annulus [Rᵢ, R] (a full
/// disc's centre ring is one point).
pub fn plate_quadrature(
    radius: f64,
    inner_radius: f64,
    rings: usize,
    sectors: usize,
) -> Vec<PlatePoint> {
    let rings = rings.clamp(RINGS.0, RINGS.1);
    let sectors = sectors.clamp(SECTORS.0, SECTORS.1);
    let (nodes, weights) = lobatto(rings);
    let (s0, s1) = (inner_radius * inner_radius, radius * radius);
    let mut points = Vec::with_capacity(rings * sectors);
    for (t, w) in nodes.iter().zip(&weights) {
        let rho = (s0 + 0.5 * (t + 1.0) * (s1 - s0)).max(0.0).sqrt();
        if rho == 0.0 {
            // a full disc's centre node: its sectors coincide, one point carries their
            // shares (exact: a point's normal load and friction slope scale with its share)
            points.push(PlatePoint {
                x: 0.0,
                y: 0.0,
                share: 0.5 * w,
            });
            continue;
        }
        for k in 0..sectors {
            let th = std::f64::consts::TAU * k as f64 / sectors as f64;
            points.push(PlatePoint {
                x: rho * th.cos(),
                y: rho * th.sin(),
                share: 0.5 * w / sectors as f64,
            });
        }
    }
    points
}

/// The plate's pose and motion relative to the bowl, in the bowl's (`j`) axes, taken once
/// per evaluation: a point p of the plate is at d0 + R·p and slides at a + w × (R·p).
#[derive(Debug, Clone, Copy)]
struct Relative {
    /// The plate's centre (marker `i`), world axes [m].
    centre: Vec3,
    /// The plate's x and y axes (columns of R = Aⱼᵀ·Aᵢ).
    ex: Vec3,
    ey: Vec3,
    /// The plate's centre relative to the bowl's [m].
    d0: Vec3,
    /// Velocity of the plate's centre relative to the bowl's material point there [m/s].
    a: Vec3,
    /// Angular velocity of the plate relative to the bowl [rad/s].
    w: Vec3,
}

impl Relative {
    #[inline]
    fn of(input: &ElementInput<'_>) -> Self {
        let (mi, mj) = (input.i, input.j);
        let rjt = mj.axes.transpose();
        let r = rjt * mi.axes;
        let rel = mi.position - mj.position;
        Self {
            centre: mi.position,
            ex: r.column(0).into_owned(),
            ey: r.column(1).into_owned(),
            d0: rjt * rel,
            a: rjt * (mi.velocity - mj.velocity - mj.omega.cross(&rel)),
            w: rjt * (mi.omega - mj.omega),
        }
    }
}

/// The element's output and the breakdown from the contact force and its moment about the
/// plate's centre in the bowl's axes (`force_j` z: the normal force).
#[inline]
fn output(
    mj: &crate::bodies::MarkerState,
    centre: Vec3,
    force_j: Vec3,
    torque_j: Vec3,
    contact_share: f64,
    energy: f64,
    power_loss: f64,
) -> (ElementOutput, CentreBowlOutput) {
    let loads = ElementOutput {
        force: mj.axes * force_j,
        torque: mj.axes * torque_j,
        point: centre,
        signal: force_j[2],
        power_loss,
        energy,
    };
    let out = CentreBowlOutput {
        normal: force_j[2],
        moment: [torque_j[0], torque_j[1], torque_j[2]],
        contact_share,
    };
    (loads, out)
}

impl CentreBowl {
    /// Loads on `i` (force, couple about `i`'s origin, world axes) and the breakdown.
    #[inline]
    fn loads(&self, input: &ElementInput<'_>) -> (ElementOutput, CentreBowlOutput) {
        let rel = Relative::of(input);
        if self.friction.mu == 0.0 {
            return self.frictionless(input.j, &rel);
        }
        self.summed(input.j, &rel)
    }

    /// A frictionless plate: penetration δ and closing rate δ̇ are affine in the point's
    /// plate coordinates (the plate is rigid). Where every point presses (δ > 0 and
    /// k·δ + c·δ̇ ≥ 0; a bound over the plate's disc shows it without visiting the points,
    /// `all_press`) every sum over the points (normal force, its moment, elastic energy,
    /// damping loss) is one over the quadrature's moments ([`PlateMoments`]), exact to
    /// rounding. Elsewhere (an edge lifted, or the plate pulled by its damping) the points
    /// are summed one by one on those affine fields, with no friction to evaluate. Equal to
    /// the point sum of the general plate to rounding.
    #[inline]
    fn frictionless(
        &self,
        mj: &crate::bodies::MarkerState,
        rel: &Relative,
    ) -> (ElementOutput, CentreBowlOutput) {
        let Relative { ex, ey, .. } = *rel;
        let (k, c) = (self.stiffness, self.damping);
        let fields = self.affine(rel);
        let [delta, rate, press] = fields;
        let m = self.quadrature.moments();
        let (normal, sx, sy, share, energy, loss) = if self.all_press(&fields) {
            let [sx, sy] = m.first(press);
            let energy = 0.5 * k * m.square(delta);
            (m.linear(press), sx, sy, m.m0, energy, c * m.square(rate))
        } else {
            let mut sums = [0.0; 6];
            for p in self.quadrature.points() {
                let d = delta[0] + delta[1] * p.x + delta[2] * p.y;
                if d <= 0.0 {
                    continue;
                }
                let r = rate[0] + rate[1] * p.x + rate[2] * p.y;
                let elastic = p.share * k * d;
                let n = (elastic + p.share * c * r).max(0.0);
                sums[0] += n;
                sums[1] += n * p.x;
                sums[2] += n * p.y;
                sums[3] += p.share;
                sums[4] += 0.5 * elastic * d;
                sums[5] += (n - elastic) * r;
            }
            let [n, sx, sy, share, energy, loss] = sums;
            (n, sx, sy, share, energy, loss)
        };
        let arm = ex * sx + ey * sy;
        output(
            mj,
            rel.centre,
            Vec3::new(0.0, 0.0, normal),
            Vec3::new(arm[1], -arm[0], 0.0),
            share,
            energy,
            loss,
        )
    }

    /// The affine fields over the plate, each as (value at the centre, x and y slopes):
    /// penetration δ(p) = −(d0 + R·p)_z − gap, closing rate δ̇(p) = −(a + w × R·p)_z and
    /// the point's pressure k·δ + c·δ̇ per unit share.
    #[inline]
    fn affine(&self, rel: &Relative) -> [[f64; 3]; 3] {
        let Relative {
            ex, ey, d0, a, w, ..
        } = *rel;
        let delta = [-d0[2] - self.gap, -ex[2], -ey[2]];
        let rate = [
            -a[2],
            -(w[0] * ex[1] - w[1] * ex[0]),
            -(w[0] * ey[1] - w[1] * ey[0]),
        ];
        let press = [0, 1, 2].map(|i| self.stiffness * delta[i] + self.damping * rate[i]);
        [delta, rate, press]
    }

    /// True when a bound over the plate's disc shows that every point presses (δ > 0
    /// and k·δ + c·δ̇ ≥ 0): the closed form then needs no visit of the points.
    #[inline]
    fn all_press(&self, [delta, _, press]: &[[f64; 3]; 3]) -> bool {
        let m = self.quadrature.moments();
        m.lower_bound(*delta) > 0.0 && m.lower_bound(*press) >= 0.0
    }

    /// The loads summed over the quadrature points one by one.
    #[inline]
    fn summed(
        &self,
        mj: &crate::bodies::MarkerState,
        rel: &Relative,
    ) -> (ElementOutput, CentreBowlOutput) {
        let Relative {
            centre,
            ex,
            ey,
            d0,
            a,
            w,
        } = *rel;
        let (mut force_j, mut torque_j) = (Vec3::zeros(), Vec3::zeros());
        let (mut energy, mut loss, mut contact_share) = (0.0, 0.0, 0.0);
        for p in self.quadrature.points() {
            let arm = ex * p.x + ey * p.y;
            let delta = -(d0[2] + arm[2]) - self.gap;
            if delta <= 0.0 {
                continue;
            }
            let v = a + w.cross(&arm);
            let rate = -v[2];
            let elastic = p.share * self.stiffness * delta;
            let n = (elastic + p.share * self.damping * rate).max(0.0);
            // the plate's χ spread over its area: uniform sliding sees the slope χ
            let f = crate::friction::friction_force_2d(
                [v[0], v[1]],
                n,
                self.friction.mu,
                self.friction.chi * p.share,
            );
            let local = Vec3::new(f[0], f[1], n);
            force_j += local;
            torque_j += arm.cross(&local);
            energy += 0.5 * elastic * delta;
            loss += (n - elastic) * rate - (f[0] * v[0] + f[1] * v[1]);
            contact_share += p.share;
        }
        output(mj, centre, force_j, torque_j, contact_share, energy, loss)
    }

    /// The plate's breakdown at the current marker states.
    pub fn breakdown(&self, input: &ElementInput<'_>) -> CentreBowlOutput {
        self.loads(input).1
    }
}

impl ForceElement for CentreBowl {
    /// Relative marker kinematics only: points fixed on `i` against `j`'s plane.
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        self.loads(input).0
    }

    #[inline]
    fn evaluate_into(
        &self,
        input: &ElementInput<'_>,
        sinks: &mut ElementSinks<'_>,
    ) -> ElementOutput {
        let (loads, out) = self.loads(input);
        sinks.signals.copy_from_slice(&[
            out.moment[0],
            out.moment[1],
            out.moment[2],
            out.contact_share,
        ]);
        loads
    }

    fn signal_names(&self) -> &'static [&'static str] {
        CentreBowlSpec::SIGNALS
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[centre_bowl]]`: flat centre plate on `i` (a disc in the element x–y plane)
    /// resting on `j`'s plane, with friction over its face.
    CentreBowlSpec, CentreBowlType {
        /// Outer radius of the plate [m].
        radius: f64,
        /// Inner radius (annular plate) [m] (default 0).
        inner_radius: f64,
        /// Total vertical stiffness of the fully seated plate [N/m].
        stiffness: f64,
        /// Total vertical damping [N·s/m] (default 0).
        damping: f64,
        /// Clearance at design [m] (default 0; negative: preloaded).
        gap: f64,
        /// Friction coefficient of the plate faces [-] (default 0).
        mu: f64,
        /// Initial slope χ of the friction law over the whole plate [N·s/m] (required with μ > 0).
        chi: f64,
        /// Quadrature rings, 3 … 6 (default 5).
        rings: u32,
        /// Quadrature sectors, 4 … 64 (default 16).
        sectors: u32,
    }
);

impl ElementSpec for CentreBowlSpec {
    const SIGNALS: &'static [&'static str] = &[
        "normal_force",
        "moment_x",
        "moment_y",
        "friction_torque",
        "contact_share",
    ];
    fn build(p: &CentreBowlType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        use Quantity::*;
        let (r, k) = (
            cx.require("radius", &p.radius),
            cx.require("stiffness", &p.stiffness),
        );
        let radius = cx.positive("radius", r?, Clearance);
        let stiffness = cx.positive("stiffness", k?, Stiffness);
        let inner = cx.or("inner_radius", p.inner_radius, 0.0, Clearance);
        if !(0.0..radius).contains(&inner) {
            cx.err(
                "inner_radius",
                format!("must lie in [0, radius = {radius}) m, got {inner}"),
            );
        }
        let mu = cx.or("mu", p.mu, 0.0, FrictionCoefficient);
        let chi = match (mu > 0.0, p.chi) {
            (true, None) => {
                cx.err("chi", "missing: a plate with friction (mu > 0) needs `chi`");
                1.0
            }
            (_, c) => cx.or("chi", c, 1.0, FrictionSlope),
        };
        if chi <= 0.0 {
            cx.err("chi", format!("must be positive, got {chi}"));
        }
        let mut count = |field: &str, v: Option<u32>, default: usize, (lo, hi): (usize, usize)| {
            let n = v.map_or(default, |v| v as usize);
            if !(lo..=hi).contains(&n) {
                cx.err(field, format!("must be an integer in {lo} … {hi}, got {n}"));
            }
            n
        };
        let rings = count("rings", p.rings, 5, RINGS);
        let sectors = count("sectors", p.sectors, 16, SECTORS);
        Some(super::Element::CentreBowl(CentreBowl {
            radius,
            inner_radius: inner,
            stiffness,
            damping: cx.or("damping", p.damping, 0.0, Damping),
            gap: cx.or("gap", p.gap, 0.0, Clearance),
            friction: FrictionLaw {
                mu,
                chi: chi.max(f64::MIN_POSITIVE),
            },
            quadrature: PlateQuadrature::annulus(radius, inner.clamp(0.0, radius), rings, sectors),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;
    use crate::bodies::MarkerState;
    use crate::math::rotation_from_cardan;

    const R: f64 = 0.15;
    const K: f64 = 2e9;

    fn bowl(inner: f64, k: f64, c: f64, mu: f64, rings: usize, sectors: usize) -> CentreBowl {
        CentreBowl {
            radius: R,
            inner_radius: inner,
            stiffness: k,
            damping: c,
            gap: 0.0,
            friction: FrictionLaw { mu, chi: 1e10 },
            quadrature: PlateQuadrature::annulus(R, inner, rings, sectors),
        }
    }

    fn plate(mu: f64) -> CentreBowl {
        bowl(0.0, K, 0.0, mu, 5, 16)
    }

    /// Plate centre `z` below the plane, tilted by `roll` about x, yaw rate `w`.
    fn at(z: f64, roll: f64, w: f64) -> MarkerState {
        MarkerState {
            position: Vec3::new(0.0, 0.0, z),
            axes: rotation_from_cardan(&Vec3::new(roll, 0.0, 0.0)),
            omega: Vec3::new(0.0, 0.0, w),
            ..Default::default()
        }
    }

    fn eval(e: &CentreBowl, i: &MarkerState) -> (ElementOutput, CentreBowlOutput) {
        let j = MarkerState::default();
        let input = ElementInput::new(0.0, i, &j, &[]);
        (e.evaluate(&input), e.breakdown(&input))
    }

    /// The penetration that carries `w` at a tilt `roll` (bisection on the depth).
    fn seat(e: &CentreBowl, w: f64, roll: f64) -> (f64, ElementOutput) {
        let (mut lo, mut hi) = (-1.0, 1.0);
        for _ in 0..70 {
            let mid = 0.5 * (lo + hi);
            if eval(e, &at(mid, roll, 0.0)).0.signal > w {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (hi, eval(e, &at(hi, roll, 0.0)).0)
    }

    /// The plate's loads written point by point in world axes over the full rings ×
    /// sectors grid (the centre node repeated per sector): the reference the bowl-frame
    /// evaluation must reproduce.
    fn reference_loads(e: &CentreBowl, mi: &MarkerState, mj: &MarkerState) -> (Vec3, Vec3) {
        let (nodes, weights) = lobatto(5);
        let (s0, s1) = (e.inner_radius.powi(2), e.radius.powi(2));
        let rjt = mj.axes.transpose();
        let (mut force, mut torque) = (Vec3::zeros(), Vec3::zeros());
        for (t, w) in nodes.iter().zip(&weights) {
            let rho = (s0 + 0.5 * (t + 1.0) * (s1 - s0)).max(0.0).sqrt();
            for k in 0..16 {
                let th = std::f64::consts::TAU * k as f64 / 16.0;
                let share = 0.5 * w / 16.0;
                let arm = mi.axes * Vec3::new(rho * th.cos(), rho * th.sin(), 0.0);
                let at = mi.position + arm;
                let delta = -(rjt * (at - mj.position))[2] - e.gap;
                if delta <= 0.0 {
                    continue;
                }
                let v = rjt * (mi.velocity + mi.omega.cross(&arm) - mj.velocity_at(&at));
                let n = (share * e.stiffness * delta - share * e.damping * v[2]).max(0.0);
                let speed = v[0].hypot(v[1]);
                let limit = e.friction.mu * n;
                let kf = if limit > 0.0 && speed > 0.0 {
                    e.friction.chi * share * limit / limit.hypot(e.friction.chi * share * speed)
                } else {
                    0.0
                };
                let fw = mj.axes * Vec3::new(-kf * v[0], -kf * v[1], n);
                force += fw;
                torque += arm.cross(&fw);
            }
        }
        (force, torque)
    }

    /// Catches a bowl-frame evaluation (relative pose and motion taken once, the centre
    /// node merged) that departs from the point-by-point world-frame sum: both markers
    /// moving, tilted and yawed, the plate partly lifted and sliding, full and annular.
    #[test]
    fn bowl_frame_evaluation_equals_the_world_frame_sum() {
        for (inner, z, roll, pitch) in [(0.0, -2e-4, 2e-3, -1e-3), (0.05, -1e-4, 0.0, 4e-3)] {
            let mut e = bowl(inner, K, 3e5, 0.3, 5, 16);
            e.friction.chi = 4e6;
            let mj = MarkerState {
                position: Vec3::new(0.3, -0.2, 0.9),
                axes: rotation_from_cardan(&Vec3::new(0.01, -0.02, 0.4)),
                velocity: Vec3::new(20.0, 0.01, -0.002),
                omega: Vec3::new(0.05, -0.03, 0.02),
            };
            let local = Vec3::new(0.001, -0.002, z);
            let mi = MarkerState {
                position: mj.position + mj.axes * local,
                axes: mj.axes * rotation_from_cardan(&Vec3::new(roll, pitch, 0.03)),
                velocity: mj.velocity + Vec3::new(0.004, -0.003, 0.001),
                omega: mj.omega + Vec3::new(-0.02, 0.04, 0.3),
            };
            let input = ElementInput::new(0.0, &mi, &mj, &[]);
            let o = e.evaluate(&input);
            let (f, t) = reference_loads(&e, &mi, &mj);
            let b = e.breakdown(&input);
            assert!(
                b.contact_share > 0.05 && b.contact_share < 0.95,
                "{}",
                b.contact_share
            );
            assert!(
                (o.force - f).norm() <= 1e-12 * f.norm(),
                "{} vs {f}",
                o.force
            );
            assert!(
                (o.torque - t).norm() <= 1e-11 * t.norm(),
                "{} vs {t}",
                o.torque
            );
            let friction = (o.force - mj.axes * Vec3::new(0.0, 0.0, b.normal)).norm();
            assert!(
                friction > 1e-3 * b.normal,
                "no sliding friction: {friction}"
            );
        }
    }

    /// Catches a frictionless plate's closed form (sums over the quadrature's moments)
    /// or its sum on the affine fields that departs from the general point-by-point sum,
    /// or a bound that lets the points go unvisited where one does not press: both
    /// markers moving, tilted, yawed and rolling, full and annular plates, with damping;
    /// seated (the bound holds), an edge lifted, the plate pulled at one side by its
    /// damping, and most of it lifted. Force, moment, energy, loss and contact area must
    /// equal the sum to 1e-12.
    #[test]
    fn frictionless_closed_form_equals_the_point_sum() {
        // (inner radius, depth, roll, pitch, opening speed, roll rate, points not pressing)
        for (inner, z, roll, pitch, opening, roll_rate, off) in [
            (0.0, -2e-4, 1e-4, -5e-5, -1e-4, -2e-3, "none"),
            (0.05, -3e-4, -2e-4, 1e-4, -1e-4, -2e-3, "none"),
            (0.0, -1e-4, 2e-3, -1e-3, -1e-4, -2e-3, "few"),
            (0.0, -1e-4, 0.0, 0.0, 0.5, 2.0, "few"),
            (0.05, -1e-4, 0.0, 0.0, 0.5, 2.0, "few"),
            (0.0, 1e-4, 3e-3, 0.0, -1e-4, -2e-3, "most"),
        ] {
            let e = bowl(inner, K, 3e5, 0.0, 5, 16);
            let mj = MarkerState {
                position: Vec3::new(0.3, -0.2, 0.9),
                axes: rotation_from_cardan(&Vec3::new(0.01, -0.02, 0.4)),
                velocity: Vec3::new(20.0, 0.01, -0.002),
                omega: Vec3::new(0.05, -0.03, 0.02),
            };
            let mi = MarkerState {
                position: mj.position + mj.axes * Vec3::new(0.001, -0.002, z),
                axes: mj.axes * rotation_from_cardan(&Vec3::new(roll, pitch, 0.03)),
                velocity: mj.velocity + mj.axes * Vec3::new(0.004, -0.003, opening),
                omega: mj.omega + mj.axes * Vec3::new(roll_rate, 4e-3, 0.3),
            };
            let input = ElementInput::new(0.0, &mi, &mj, &[]);
            let rel = Relative::of(&input);
            let fields = e.affine(&rel);
            let [delta, _, press] = fields;
            let at = |f: [f64; 3], p: &PlatePoint| f[0] + f[1] * p.x + f[2] * p.y;
            let points = e.quadrature.points();
            let n_off = points
                .iter()
                .filter(|p| !(at(delta, p) > 0.0 && at(press, p) >= 0.0))
                .count();
            let lifted = points.iter().any(|p| at(delta, p) <= 0.0);
            let found = match n_off {
                0 => "none",
                n if 2 * n <= points.len() => "few",
                _ => "most",
            };
            assert_eq!(found, off, "inner {inner}, roll {roll}: {n_off} points off");
            assert_eq!(e.all_press(&fields), n_off == 0, "the bound, inner {inner}");
            let (sum, sum_out) = e.summed(&mj, &rel);
            let (o, out) = e.frictionless(&mj, &rel);
            let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
            let force = sum.force.norm();
            assert!((o.force - sum.force).norm() <= 1e-12 * force);
            let arm = 0.15 * force;
            assert!(
                (o.torque - sum.torque).norm() <= 1e-12 * arm,
                "{} vs {}",
                o.torque,
                sum.torque
            );
            assert!(close(o.energy, sum.energy, sum.energy));
            let loss_scale = sum.power_loss.abs().max(1e-3 * force);
            assert!(
                close(o.power_loss, sum.power_loss, loss_scale),
                "{} vs {}",
                o.power_loss,
                sum.power_loss
            );
            assert!(close(out.normal, sum_out.normal, sum_out.normal));
            assert!(close(out.contact_share, sum_out.contact_share, 1.0));
            assert_eq!(sum_out.contact_share < 1.0 - 1e-9, lifted);
            for k in 0..3 {
                assert!(close(out.moment[k], sum_out.moment[k], arm));
            }
            assert!(sum.torque.norm() > 1.0 && force > 1.0);
            // and the element takes it
            assert_eq!(e.evaluate(&input), o);
        }
    }

    /// Catches a plate that does not carry its load uniformly or has a spurious moment.
    #[test]
    fn seated_plate_carries_load_uniformly() {
        let e = plate(0.0);
        let w = 3.6e5;
        let (o, b) = eval(&e, &at(-w / K, 0.0, 0.0));
        assert!((o.signal - w).abs() < 1e-6 * w);
        assert!((o.force - Vec3::new(0.0, 0.0, w)).norm() < 1e-6 * w);
        assert!(o.torque.norm() < 1e-9 * w);
        assert!((b.contact_share - 1.0).abs() < 1e-12);
    }

    /// Catches a wrong tilt stiffness: a seated plate tilted by θ resists with
    /// k·R²/4·θ (exact for this quadrature), in the restoring sense, about any axis.
    #[test]
    fn tilt_stiffness_of_a_seated_plate() {
        let e = plate(0.0);
        let theta = 1e-5;
        let (o, _) = eval(&e, &at(-1e-3, theta, 0.0));
        let want = K * R * R / 4.0 * theta;
        assert!(
            (o.torque[0] + want).abs() < 1e-6 * want,
            "{} vs {}",
            o.torque[0],
            -want
        );
        let diag = MarkerState {
            position: Vec3::new(0.0, 0.0, -1e-3),
            axes: nalgebra::Rotation3::from_scaled_axis(
                Vec3::new(1.0, 1.0, 0.0).normalize() * theta,
            )
            .into_inner(),
            ..Default::default()
        };
        let (o, _) = eval(&e, &diag);
        assert!((o.torque.norm() - want).abs() < 1e-4 * want);
    }

    /// A plate integrated by a fine midpoint rule in s = ρ² and θ: the continuous
    /// pressure field the quadrature stands for.
    fn fine_plate() -> CentreBowl {
        let (n, m) = (100, 360);
        let mut points = Vec::with_capacity(n * m);
        for a in 0..n {
            let rho = R * ((a as f64 + 0.5) / n as f64).sqrt();
            for b in 0..m {
                let th = std::f64::consts::TAU * (b as f64 + 0.5) / m as f64;
                points.push(PlatePoint {
                    x: rho * th.cos(),
                    y: rho * th.sin(),
                    share: 1.0 / (n * m) as f64,
                });
            }
        }
        CentreBowl {
            quadrature: PlateQuadrature::new(points),
            ..plate(0.0)
        }
    }

    /// Catches a wrong lift-off or tipping: the first edge lifts at M = W·R/4 (the kern of
    /// a disc); beyond, the moment at a given tilt is that of the continuous pressure field
    /// (within 1 % of W·R), rises with the tilt and stays below W·R, the plate on its rim.
    #[test]
    fn edge_lifts_at_the_kern_and_the_plate_tips_toward_the_rim() {
        let e = plate(0.0);
        let w = 3.6e5;
        // at the lift-off tilt θ = W/(k R) the rim point on +y just touches
        let theta = w / (K * R);
        let (_, o) = seat(&e, w, 0.999 * theta);
        assert!((-o.torque[0] - 0.999 * w * R / 4.0).abs() < 1e-6 * w * R);
        let fine = fine_plate();
        let mut last = 0.25;
        for f in [1.5, 3.0, 10.0, 20.0, 50.0] {
            let m = -seat(&e, w, f * theta).1.torque[0] / (w * R);
            let m_ref = -seat(&fine, w, f * theta).1.torque[0] / (w * R);
            assert!(
                (m - m_ref).abs() < 0.01 && m > last && m < 1.0,
                "M/(W R) {m} against {m_ref} at {f}× the lift-off tilt"
            );
            last = m;
        }
        assert!(last > 0.8, "the plate stands on its rim: {last} W·R at 50×");
    }

    /// Catches a wrong friction torque: the seated plate turning steadily resists with
    /// μ·W·2R/3 (within the quadrature's 0.7 %), and no net force.
    #[test]
    fn yaw_friction_torque_of_a_disc() {
        let e = plate(0.2);
        let w = 3.6e5;
        let (o, b) = eval(&e, &at(-w / K, 0.0, 1.0));
        let want = 0.2 * w * 2.0 * R / 3.0;
        assert!(
            (-o.torque[2] - want).abs() < 0.007 * want,
            "{} vs {want}",
            -o.torque[2]
        );
        assert!((b.moment[2] - o.torque[2]).abs() < 1e-9 * want);
        assert!(o.force[0].abs() + o.force[1].abs() < 1e-6 * w);
        // annulus: μ W (2/3)(R³ − Ri³)/(R² − Ri²)
        let ann = bowl(0.1, K, 0.0, 0.2, 6, 16);
        let (o, _) = eval(&ann, &at(-w / K, 0.0, 1.0));
        let want = 0.2 * w * 2.0 / 3.0 * (R.powi(3) - 0.1f64.powi(3)) / (R * R - 0.01);
        assert!((-o.torque[2] - want).abs() < 1e-3 * want);
    }

    /// Catches energy bookkeeping errors of the pressure field, its damping and friction.
    #[test]
    fn power_balance() {
        let mut b = bowl(0.02, 1e8, 1e5, 0.3, 5, 12);
        b.friction.chi = 1e6;
        let e = Element::CentreBowl(b);
        check_power_balance(
            &e,
            [
                Vec3::new(0.01, -0.02, -0.002),
                Vec3::new(0.004, -0.003, 0.2),
                Vec3::new(0.05, 0.02, -0.01),
                Vec3::new(0.01, -0.02, 0.3),
            ],
            [
                Vec3::zeros(),
                Vec3::new(0.001, 0.0, 0.1),
                Vec3::new(0.0, 0.01, 0.0),
                Vec3::new(0.0, 0.0, -0.05),
            ],
            &[],
            1e-5,
        );
    }
}
