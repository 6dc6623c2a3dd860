//! Equivalent force law of the Lenoir-link axle box (seed §3.2, eqs. 10–16, resolved).
//!
//! One element between the bogie-frame spring seat (marker `j`, axes of the frame: x
//! from the guide face toward the pusher, z up) and the axle-box centre on the wheelset
//! (marker `i`). With (dx, dy, dz) the box displacement relative to the seat in `j` axes
//! and s = s₀ + dz the compression of the spring nests (s₀ the compression at design):
//!
//! * direct inner spring: F = k_z·s vertically, k_x·dx and k_y·dy in shear (eq. 13);
//! * link inner spring: compression s_L = s + tan α·dx (eqs. 9–10), force k_z·s_L
//!   vertically, carried by the link, whose horizontal component N_p = tan α·k_z·s_L
//!   (eq. 5) presses the pusher on the box (toward −x); the link carries tension only;
//! * outer springs: 2·k_z2·(s − Δz₀) when s ≥ Δz₀ (eq. 14 with the typo Δz·Δz₀ read as
//!   Δz − Δz₀);
//! * guide face F1 (clearance c₁ on the −x side) and opposite stop F2 (clearance c₂ on
//!   the +x side), linear bump stops (seed §3.4, Fig. 3.5);
//! * friction on the two faces in the y–z plane (eqs. 1–4, eqs. 11–12 with the square
//!   restored): pusher face with normal load N_p + F2, guide face with normal load F1.
//!
//! The resolution of the seed's inconsistency: eq. (16) makes Fx vanish at equilibrium
//! while eq. (11) uses Fx as the friction normal load. The link's horizontal force is not
//! a net force on the box: it is reacted by the guide (F1), so the *normal load* follows
//! the link load while the *net* longitudinal force is −N_p − k_x·dx + F1 − F2, which is
//! zero at rest with N_p ≠ 0. See `docs/axlebox.md` for the derivation.
//!
//! Two readings of the box's longitudinal support ([`Guide`], `docs/axlebox.md` §2.1):
//! `contact` (default) keeps the box on a rigid guide face, so it moves longitudinally
//! only once a force beyond N_p pulls it off; `floating` is the seed's eq. (15) about the
//! static position: the box is held by F_x = −(k_x + k_z tan²α)·dx − c·ẋ between the
//! clearance stops (c the stop damping: the seed's law has no longitudinal damping, and
//! without it the box rings undamped on a test rig), while the link's static push N_p still presses both faces (normal load N_p each,
//! the seed's factor 2). The vertical and lateral laws are the same in both.

use super::spec::{BuildCx, ElementSpec};
use super::{ElementInput, ElementOutput, ElementSinks, ForceElement, Relative};
use crate::friction::{dissipated_power, FrictionLaw};
use crate::math::Vec3;

/// How the axle box is held longitudinally (`docs/axlebox.md` §2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Guide {
    /// Pressed by the link on a rigid guide face (unilateral stop F1 at the guide clearance).
    #[default]
    Contact,
    /// Seed eq. (15) about the static position: springs k_x + k_z tan²α (and the stop
    /// damping) between the clearance stops; both faces carry the link push N_p.
    Floating,
}

/// Parameters of the equivalent Lenoir-link axle box.
#[derive(Debug, Clone, PartialEq)]
pub struct AxleboxLenoir {
    /// Vertical stiffness of each inner spring (direct and link) [N/m].
    pub kz: f64,
    /// Longitudinal shear stiffness of the direct inner spring [N/m].
    pub kx: f64,
    /// Lateral shear stiffness of each inner spring [N/m] (two act).
    pub ky: f64,
    /// Vertical stiffness of each outer spring [N/m] (two act once the gap closes).
    pub kz_outer: f64,
    /// Compression at which the outer springs engage, Δz₀ [m].
    pub outer_gap: f64,
    /// Tangent of the Lenoir link inclination to the vertical, tan α [-].
    pub tan_alpha: f64,
    /// Friction law of each of the two faces.
    pub friction: FrictionLaw,
    /// Stiffness of the guide and clearance stops F1, F2 [N/m].
    pub stop_stiffness: f64,
    /// Damping of the guide and clearance stops, and of the floating box's dx [N·s/m].
    pub stop_damping: f64,
    /// Clearance between the box and the guide face (−x side) at design, c₁ [m].
    pub guide_clearance: f64,
    /// Clearance before the opposite stop (+x side), c₂ [m]; `f64::INFINITY` for none.
    pub stop_clearance: f64,
    /// Spring compression at the design position, s₀ [m].
    pub preload_compression: f64,
    /// Longitudinal support of the box.
    pub guide: Guide,
}

/// Every internal force of the axle box at one instant, for reports and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleboxLenoirOutput {
    /// Box displacement relative to the seat, j axes [m].
    pub displacement: Vec3,
    /// Box velocity relative to the seat, j axes [m/s].
    pub velocity: Vec3,
    /// Nest compression s [m].
    pub compression: f64,
    /// Direct inner spring vertical force [N].
    pub inner_spring: f64,
    /// Link spring vertical force [N].
    pub link_spring: f64,
    /// Outer springs vertical force (both) [N].
    pub outer_springs: f64,
    /// Pusher (link) normal load N_p [N].
    pub pusher_normal: f64,
    /// Normal load of the guide face [N]: the stop F1 (`contact`), N_p + F1 (`floating`).
    pub guide_contact: f64,
    /// Opposite clearance stop F2 [N].
    pub stop_contact: f64,
    /// Total friction force on the box in the y–z plane [N].
    pub friction: [f64; 2],
    /// Power dissipated by the damping of the stops F1 and F2 [W].
    pub stop_power_loss: f64,
    /// Net force on the box, j axes [N].
    pub force: Vec3,
}

impl AxleboxLenoir {
    /// Unilateral linear contact: penetration, rate → (force, elastic part).
    #[inline]
    fn contact(&self, pen: f64, rate: f64) -> (f64, f64) {
        if pen > 0.0 {
            let el = self.stop_stiffness * pen;
            ((el + self.stop_damping * rate).max(0.0), el)
        } else {
            (0.0, 0.0)
        }
    }

    /// All internal forces from the relative displacement `d` and velocity `v` (j axes).
    #[inline]
    pub fn forces(&self, d: &Vec3, v: &Vec3) -> AxleboxLenoirOutput {
        let floating = self.guide == Guide::Floating;
        let s = self.preload_compression + d[2];
        let inner = self.kz * s;
        // floating: eq. (15) linearised about the static position, the link's dx
        // coupling carried by the longitudinal spring k_z tan²α below
        let s_link = if floating {
            s
        } else {
            s + self.tan_alpha * d[0]
        };
        let link = self.kz * s_link.max(0.0);
        let pusher = self.tan_alpha * link;
        let outer = if s > self.outer_gap {
            2.0 * self.kz_outer * (s - self.outer_gap)
        } else {
            0.0
        };
        let (f1, el1) = self.contact(-d[0] - self.guide_clearance, -v[0]);
        let (f2, el2) = self.contact(d[0] - self.stop_clearance, v[0]);
        let vs = [v[1], v[2]];
        let (guide_normal, fx_springs) = if floating {
            (
                pusher + f1,
                -(self.kx + self.kz * self.tan_alpha * self.tan_alpha) * d[0]
                    - self.stop_damping * v[0],
            )
        } else {
            (f1, -pusher - self.kx * d[0])
        };
        let fp = self.friction.force_2d(vs, pusher + f2);
        let fg = self.friction.force_2d(vs, guide_normal);
        let friction = [fp[0] + fg[0], fp[1] + fg[1]];
        let force = Vec3::new(
            fx_springs + f1 - f2,
            -2.0 * self.ky * d[1] + friction[0],
            -inner - link - outer + friction[1],
        );
        AxleboxLenoirOutput {
            displacement: *d,
            velocity: *v,
            compression: s,
            inner_spring: inner,
            link_spring: link,
            outer_springs: outer,
            pusher_normal: pusher,
            guide_contact: guide_normal,
            stop_contact: f2,
            friction,
            stop_power_loss: (f1 - el1) * (-v[0])
                + (f2 - el2) * v[0]
                + if floating {
                    self.stop_damping * v[0] * v[0]
                } else {
                    0.0
                },
            force,
        }
    }

    /// Internal forces at the current marker states.
    pub fn breakdown(&self, input: &ElementInput<'_>) -> AxleboxLenoirOutput {
        let rel = Relative::of(input.i, input.j);
        self.forces(&rel.d, &rel.v)
    }

    /// Elastic energy at displacement `d` (springs and stops) [J].
    fn energy(&self, d: &Vec3) -> f64 {
        let s = self.preload_compression + d[2];
        let floating = self.guide == Guide::Floating;
        let s_link = if floating {
            s.max(0.0)
        } else {
            (s + self.tan_alpha * d[0]).max(0.0)
        };
        let kx = if floating {
            self.kx + self.kz * self.tan_alpha * self.tan_alpha
        } else {
            self.kx
        };
        let outer = (s - self.outer_gap).max(0.0);
        let p1 = (-d[0] - self.guide_clearance).max(0.0);
        let p2 = (d[0] - self.stop_clearance).max(0.0);
        0.5 * self.kz * (s * s + s_link * s_link)
            + self.kz_outer * outer * outer
            + 0.5 * kx * d[0] * d[0]
            + self.ky * d[1] * d[1]
            + 0.5 * self.stop_stiffness * (p1 * p1 + p2 * p2)
    }
}

impl AxleboxLenoir {
    #[inline]
    fn output(&self, input: &ElementInput<'_>) -> (ElementOutput, AxleboxLenoirOutput) {
        let rel = Relative::of(input.i, input.j);
        let out = self.forces(&rel.d, &rel.v);
        let loads = ElementOutput {
            force: input.j.axes * out.force,
            point: input.i.position,
            signal: out.pusher_normal + out.guide_contact + out.stop_contact,
            power_loss: dissipated_power(out.friction, [rel.v[1], rel.v[2]]) + out.stop_power_loss,
            energy: self.energy(&rel.d),
            ..ElementOutput::default()
        };
        (loads, out)
    }
}

impl ForceElement for AxleboxLenoir {
    /// Relative marker kinematics only (checked in the tests below).
    fn objective(&self) -> bool {
        true
    }

    #[inline]
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
        self.output(input).0
    }

    #[inline]
    fn evaluate_into(
        &self,
        input: &ElementInput<'_>,
        sinks: &mut ElementSinks<'_>,
    ) -> ElementOutput {
        let (loads, out) = self.output(input);
        sinks.signals.copy_from_slice(&[
            out.inner_spring + out.link_spring + out.outer_springs,
            out.friction[0],
            out.friction[1],
            out.pusher_normal,
            out.guide_contact,
            out.stop_contact,
        ]);
        loads
    }

    fn signal_names(&self) -> &'static [&'static str] {
        AxleboxLenoirSpec::SIGNALS
    }
}

// ---- model file ------------------------------------------------------------------

crate::element_spec!(
    /// `[[axlebox_lenoir]]`: equivalent Lenoir-link axle box (seed eqs. 10–16, resolved;
    /// element x axis from the guide face toward the pusher).
    AxleboxLenoirSpec, AxleboxLenoirType {
        /// Vertical stiffness of each inner spring [N/m].
        kz: f64,
        /// Longitudinal shear stiffness of the direct inner spring [N/m].
        kx: f64,
        /// Lateral shear stiffness of each inner spring [N/m].
        ky: f64,
        /// Vertical stiffness of each outer spring [N/m].
        kz_outer: f64,
        /// Compression at which the outer springs engage, Δz₀ [m].
        outer_gap: f64,
        /// Link inclination to the vertical [rad].
        link_angle: f64,
        /// Friction coefficient of each face [-].
        mu: f64,
        /// χ of each face [N·s/m].
        chi: f64,
        /// Guide/clearance stop stiffness [N/m] (default 1e8, seed §3.4).
        stop_stiffness: f64,
        /// Guide/clearance stop damping [N·s/m] (default 1e3, seed §3.1).
        stop_damping: f64,
        /// Clearance to the guide face at design [m] (default 0: pressed by the link).
        guide_clearance: f64,
        /// Clearance to the opposite stop [m] (default: none).
        stop_clearance: f64,
        /// Spring compression at the design position [m] (default 0).
        preload_compression: f64,
        /// Longitudinal support: `contact` (default, rigid guide face) or `floating`
        /// (seed eq. 15 about the static position; docs/axlebox.md §2.1).
        guide: Guide,
    }
);

impl ElementSpec for AxleboxLenoirSpec {
    const SIGNALS: &'static [&'static str] = &[
        "normal_load",
        "spring_force",
        "friction_y",
        "friction_z",
        "pusher_normal",
        "guide_contact",
        "stop_contact",
    ];
    fn build(p: &AxleboxLenoirType, cx: &mut BuildCx<'_>) -> Option<super::Element> {
        use crate::elements::spec::Quantity::*;
        let required = (
            cx.require("kz", &p.kz),
            cx.require("kx", &p.kx),
            cx.require("ky", &p.ky),
            cx.require("kz_outer", &p.kz_outer),
            cx.require("outer_gap", &p.outer_gap),
            cx.require("link_angle", &p.link_angle),
            cx.require("mu", &p.mu),
            cx.require("chi", &p.chi),
        );
        let (kz, kx, ky, kz_outer, outer_gap, angle, mu, chi) = (
            required.0?,
            required.1?,
            required.2?,
            required.3?,
            required.4?,
            required.5?,
            required.6?,
            required.7?,
        );
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&angle) {
            cx.err(
                "link_angle",
                format!("must be in [0, π/2) rad, got {angle}"),
            );
        }
        let stop_clearance = match p.stop_clearance {
            Some(v) => cx.quantity("stop_clearance", v, Clearance).max(0.0),
            None => f64::INFINITY,
        };
        if p.stop_clearance.is_some_and(|v| v < 0.0) {
            cx.err("stop_clearance", "must be non-negative");
        }
        let guide_clearance = cx.or("guide_clearance", p.guide_clearance, 0.0, Clearance);
        if guide_clearance < 0.0 {
            cx.err("guide_clearance", "must be non-negative");
        }
        Some(super::Element::AxleboxLenoir(AxleboxLenoir {
            kz: cx.positive("kz", kz, Stiffness),
            kx: cx.quantity("kx", kx, Stiffness),
            ky: cx.quantity("ky", ky, Stiffness),
            kz_outer: cx.quantity("kz_outer", kz_outer, Stiffness),
            outer_gap: cx.quantity("outer_gap", outer_gap, Clearance),
            tan_alpha: angle.tan(),
            friction: FrictionLaw {
                mu: cx.quantity("mu", mu, FrictionCoefficient),
                chi: cx.positive("chi", chi, FrictionSlope),
            },
            stop_stiffness: cx.positive(
                "stop_stiffness",
                p.stop_stiffness.unwrap_or(1e8),
                Stiffness,
            ),
            stop_damping: cx.or("stop_damping", p.stop_damping, 1e3, Damping),
            guide_clearance,
            stop_clearance,
            preload_compression: cx.or(
                "preload_compression",
                p.preload_compression,
                0.0,
                Clearance,
            ),
            guide: p.guide.unwrap_or_default(),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_power_balance;
    use super::super::Element;
    use super::*;

    fn tare() -> AxleboxLenoir {
        crate::cases::y25_axlebox()
    }

    /// Catches the seed's inconsistency: at rest under load the net longitudinal force is
    /// zero while the friction normal load is the link's horizontal force (not zero).
    #[test]
    fn normal_load_follows_link_load_at_rest() {
        let a = tare();
        let dz = 0.02;
        // box pressed on the guide: find dx where the net Fx vanishes (bisection)
        let (mut lo, mut hi) = (-1e-3, 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            // net Fx decreases with dx (the guide pushes back when dx < 0)
            if a.forces(&Vec3::new(mid, 0.0, dz), &Vec3::zeros()).force[0] > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let out = a.forces(&Vec3::new(0.5 * (lo + hi), 0.0, dz), &Vec3::zeros());
        assert!(out.force[0].abs() < 1e-3);
        let n_expected = a.tan_alpha * a.kz * dz;
        assert!((out.pusher_normal - n_expected).abs() < 1e-3 * n_expected);
        assert!((out.guide_contact - out.pusher_normal).abs() < 1e-2 * n_expected);
        // vertical: both inner springs (eq. 15: 2·kz·Δz)
        assert!((out.force[2] + 2.0 * a.kz * dz).abs() < 1e-2 * a.kz * dz);
    }

    /// Catches the eq. (14) typo (Δz·Δz₀) surviving: outer springs engage past the gap, linearly.
    #[test]
    fn outer_springs_engage_past_gap() {
        let a = tare();
        let below = a.forces(&Vec3::new(0.0, 0.0, 0.04), &Vec3::zeros());
        let above = a.forces(&Vec3::new(0.0, 0.0, 0.05), &Vec3::zeros());
        assert_eq!(below.outer_springs, 0.0);
        assert!((above.outer_springs - 2.0 * 175_000.0 * 0.005).abs() < 1e-6);
    }

    /// Catches a friction that is not load-sensitive or exceeds μ(N_p + F1).
    #[test]
    fn friction_bounded_by_both_faces() {
        let a = tare();
        let out = a.forces(&Vec3::new(-1e-5, 0.0, 0.03), &Vec3::new(0.0, 0.3, -0.4));
        let limit = a.friction.mu * (out.pusher_normal + out.guide_contact + out.stop_contact);
        let f = crate::math::norm2(out.friction[0], out.friction[1]);
        assert!(f <= limit * (1.0 + 1e-12));
        assert!(f > 0.99 * limit);
        // opposite to the sliding velocity
        assert!(out.friction[0] < 0.0 && out.friction[1] > 0.0);
    }

    fn floating() -> AxleboxLenoir {
        AxleboxLenoir {
            guide: Guide::Floating,
            guide_clearance: 0.005,
            stop_clearance: 0.005,
            ..tare()
        }
    }

    /// Catches a floating box that is not the seed's eq. (15) about the static position:
    /// no net Fx at dx = 0 under any load, stiffness k_x + k_z tan²α, both faces at N_p.
    #[test]
    fn floating_box_is_seed_eq15() {
        let a = floating();
        for dz in [0.01, 0.03, 0.06] {
            let rest = a.forces(&Vec3::new(0.0, 0.0, dz), &Vec3::zeros());
            assert!(rest.force[0].abs() < 1e-9);
            let n = a.tan_alpha * a.kz * dz;
            assert!((rest.pusher_normal - n).abs() < 1e-9 * n);
            assert!((rest.guide_contact - n).abs() < 1e-9 * n);
            // same vertical law as the contact reading at dx = 0
            let c = tare().forces(&Vec3::new(0.0, 0.0, dz), &Vec3::zeros());
            assert!((rest.force[2] - c.force[2]).abs() < 1e-9 * c.force[2].abs());
            let dx = 1e-3;
            let moved = a.forces(&Vec3::new(dx, 0.0, dz), &Vec3::zeros());
            let k = -moved.force[0] / dx;
            let k_seed = a.kx + a.kz * a.tan_alpha * a.tan_alpha;
            assert!((k - k_seed).abs() < 1e-9 * k_seed, "{k} vs {k_seed}");
            assert!(
                (-a.forces(&Vec3::new(-dx, 0.0, dz), &Vec3::zeros()).force[0] / -dx - k_seed).abs()
                    < 1e-9 * k_seed
            );
        }
        // the clearance stops close at ±5 mm
        let past = a.forces(&Vec3::new(-0.006, 0.0, 0.02), &Vec3::zeros());
        assert!(past.force[0] > 0.9 * a.stop_stiffness * 0.001);
    }

    /// Catches energy bookkeeping errors of the floating reading.
    #[test]
    fn power_balance_floating() {
        let e = Element::AxleboxLenoir(floating());
        check_power_balance(
            &e,
            [
                Vec3::new(-2e-3, 0.001, 0.02),
                Vec3::zeros(),
                Vec3::new(-1e-2, 0.05, 0.2),
                Vec3::zeros(),
            ],
            [Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()],
            &[],
            1e-4,
        );
    }

    /// Catches energy bookkeeping errors (springs, stops, friction loss).
    #[test]
    fn power_balance() {
        let e = Element::AxleboxLenoir(tare());
        check_power_balance(
            &e,
            [
                Vec3::new(-2e-6, 0.001, 0.02),
                Vec3::zeros(),
                Vec3::new(-1e-4, 0.05, 0.2),
                Vec3::zeros(),
            ],
            [Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()],
            &[],
            1e-4,
        );
    }
}
