//! Elastic multi-patch contact geometry over the wheelset lateral displacement (the
//! "profile" contact level).
//!
//! The rigid solver ([`WheelRailPair::solve`]) gives, per wheel, the point where the wheel
//! touches and, when present, a second local minimum of the wheel–rail gap with its gap.
//! On profile pairs with contact-point jumps (S1002 on UIC60 1:40: at y ≈ 0.2 mm on the
//! tread, ≈ 4.8 mm at the flange root) the rigid primary point jumps while both minima have
//! (nearly) zero gap. Here each wheel keeps up to [`MAX_PATCHES`] candidate patches (the
//! local minima), and [`patch_normal_loads`] gives each patch the Hertz load of its own
//! penetration, so the normal load passes gradually from one patch to the other as the
//! wheelset moves.
//!
//! [`ProfileContactTable::build`] tabulates the candidates on a uniform grid of y (yaw 0).
//! A local minimum can also vanish at a small gap (its lateral curvature sum goes through
//! zero and it merges with a maximum); the build then follows that wheel point ("ghost"
//! patch at fixed `s_wheel`) through the neighbouring nodes until its gap exceeds
//! `secondary_max_gap`. [`ProfileContactTable::lookup`] interpolates linearly between
//! neighbouring entries, matching patches by their position on the wheel profile
//! (`s_wheel`), never the primary of one entry with the primary of the next. A patch
//! present at only one end of an interval is faded: its gap is interpolated toward the
//! reporting limit `secondary_max_gap` at the end where it is absent, so its load reaches
//! zero before it disappears (as long as the elastic approach stays below the smallest gap
//! at which a patch appears, [`PatchTableDiagnostics::min_unmatched_gap`]).
//! See `docs/patch-contact.md`.

use rayon::prelude::*;

use super::geometry::{
    Curvatures, GeometryError, GeometryOptions, Side, SideContact, WheelContact, WheelRailPair,
};
use super::hertz::HertzShape;
use super::tangential::Material;

/// Largest number of candidate patches per wheel.
pub const MAX_PATCHES: usize = 2;

/// Floor of the Hertz curvature sums used for the patch stiffness [1/m] (radius 50 m).
///
/// Near-conformal or concave contact (S1002 flange root on a worn-like rail shoulder) can
/// give a non-positive lateral sum, for which Hertz has no solution. Each sum is replaced
/// by `max(sum, MIN_CURVATURE_SUM)`: the stiffness of a very long ellipse, continuous in
/// the sums (so the load stays continuous across the conformal transition), never NaN.
pub const MIN_CURVATURE_SUM: f64 = 0.01;

/// Patches of neighbouring entries are the same patch when they are mutual nearest in
/// `s_wheel` and closer than this fraction of `secondary_min_separation` (3 mm by default,
/// so 2.4 mm). Two patches of one wheel at one node are at least that separation apart, so
/// the matching is one-to-one; a minimum that moves fast on the wheel (S1002 flange root
/// just before flange contact: 1.44 mm per 0.05 mm of y) is still followed.
const MATCH_FRACTION: f64 = 0.8;

/// One candidate contact patch of one wheel, from the rigid geometry at one lateral
/// displacement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PatchPoint {
    /// Contact point lateral position relative to the wheelset centre, track axes (y left) [m].
    pub lateral: f64,
    /// Contact point height in track axes, top of rail = 0, rigid pose [m].
    pub height: f64,
    /// Rolling radius [m].
    pub rolling_radius: f64,
    /// Contact angle [rad], sign as [`WheelContact::contact_angle`] (positive: normal leans
    /// to the track centre).
    pub contact_angle: f64,
    /// Vertical separation in the rigid pose, ≥ 0 (0 for the rigid primary) [m].
    pub gap: f64,
    /// Hertz curvature sum in the rolling direction ([`super::geometry::Curvatures::sums`]) [1/m].
    pub a_sum: f64,
    /// Hertz lateral curvature sum [1/m].
    pub b_sum: f64,
    /// Position on the wheel profile [m].
    pub s_wheel: f64,
    /// Material-free Hertz stiffness c = N / (E*·δ^{3/2}) [1/√m] of the (floored) curvature
    /// sums, so that the load of normal approach δ is N = E*·c·δ^{3/2}. Computed at the table
    /// nodes with [`hertz_coefficient`] and interpolated like the other fields, so that a
    /// lookup needs no elliptic integrals. Zero gives no load.
    pub hertz_coefficient: f64,
}

/// The candidate patches of one wheel, sorted by `s_wheel`; `patches[..count]` are valid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PatchSet {
    /// Number of valid patches (1 or 2 from a table; 0 only for a default value).
    pub count: usize,
    /// The patches; entries from `count` on are unused (default).
    pub patches: [PatchPoint; MAX_PATCHES],
}

impl PatchSet {
    /// The valid patches.
    pub fn as_slice(&self) -> &[PatchPoint] {
        &self.patches[..self.count]
    }

    /// The patch with the smallest gap (the rigid primary at a table node).
    pub fn primary(&self) -> Option<&PatchPoint> {
        self.as_slice()
            .iter()
            .min_by(|a, b| a.gap.total_cmp(&b.gap))
    }
}

/// Candidate patches of a wheelset at lateral displacement `y` (yaw 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelsetPatches {
    /// Lateral displacement of the wheelset centre [m].
    pub y: f64,
    /// Rigid rise of the wheelset centre relative to the centred wheelset [m].
    pub rise: f64,
    /// Rigid roll angle [rad], positive lifting the left wheel.
    pub roll: f64,
    /// Left wheel.
    pub left: PatchSet,
    /// Right wheel.
    pub right: PatchSet,
}

/// Figures of a built table that bear on the continuity of the interpolated loads.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PatchTableDiagnostics {
    /// Largest |Δs_wheel| between two patches matched across one interval [m].
    pub max_matched_ds: f64,
    /// Smallest gap of a patch that is present at one end of an interval and not matched
    /// at the other (it appears or disappears there) [m]; `INFINITY` if none. Loads stay
    /// continuous as long as the elastic approach is below `secondary_max_gap`; a small
    /// value here means the patch (dis)appears near the rail and its load is faded in over
    /// one interval.
    pub min_unmatched_gap: f64,
    /// Number of intervals with more than [`MAX_PATCHES`] distinct patches on one wheel
    /// (then the two with the smallest gap are kept, which can make the load jump).
    pub crowded_intervals: usize,
}

/// Candidate contact patches tabulated over the lateral displacement y (yaw 0).
#[derive(Debug, Clone)]
pub struct ProfileContactTable {
    y_start: f64,
    dy: f64,
    entries: Vec<WheelsetPatches>,
    centre_height: f64,
    max_gap: f64,
    match_tolerance: f64,
    diagnostics: PatchTableDiagnostics,
}

/// Material-free Hertz stiffness c = N/(E*·δ^{3/2}) [1/√m] for curvature sums `a_sum`,
/// `b_sum` [1/m], each floored at [`MIN_CURVATURE_SUM`] (documented fallback for
/// non-positive, conformal sums); finite and positive for finite input, 0 for NaN input.
pub fn hertz_coefficient(a_sum: f64, b_sum: f64) -> f64 {
    if a_sum.is_nan() || b_sum.is_nan() {
        return 0.0; // f64::max would silently replace NaN by the floor
    }
    let (a, b) = (a_sum.max(MIN_CURVATURE_SUM), b_sum.max(MIN_CURVATURE_SUM));
    let material = Material::default();
    match HertzShape::new(a, b) {
        Ok(shape) => {
            // δ₁: approach for 1 N; N = (δ/δ₁)^{3/2} and δ₁ ∝ E*^{-2/3}.
            let d1 = shape.contact(1.0, &material).approach;
            1.0 / (d1.powf(1.5) * material.contact_modulus())
        }
        Err(_) => 0.0,
    }
}

fn patch_from(c: &WheelContact, y: f64) -> PatchPoint {
    let (a_sum, b_sum) = c.curvatures.sums();
    PatchPoint {
        lateral: c.y - y,
        height: c.z,
        rolling_radius: c.rolling_radius,
        contact_angle: c.contact_angle,
        gap: c.gap.max(0.0),
        a_sum,
        b_sum,
        s_wheel: c.s_wheel,
        hertz_coefficient: hertz_coefficient(a_sum, b_sum),
    }
}

/// The point of wheel profile coordinate `s` in the rigid pose (yaw 0) of node `e`, as a
/// patch with its vertical gap to the rail: the continuation of a patch whose gap minimum
/// has vanished (see [`ProfileContactTable::build`]). `z_centre` is the absolute height of
/// the wheelset centre. `None` off the profiles.
fn point_at(
    pair: &WheelRailPair,
    side: Side,
    s: f64,
    y: f64,
    roll: f64,
    z_centre: f64,
) -> Option<PatchPoint> {
    let sigma = side.sign();
    let w = pair.wheel(side).eval(s)?;
    let r = pair.nominal_radius(side) + w.z;
    let l = sigma * (pair.tape_circle_offset(side) + s);
    let (sr, cr) = roll.sin_cos();
    let y_t = y + l * cr + r * sr;
    let z_t = z_centre + l * sr - r * cr;
    let p = pair.rail(side).surface.eval(sigma * y_t)?;
    let wheel_slope = 1.0 + w.dz * w.dz;
    let (a_sum, b_sum) = Curvatures {
        wheel_x: 1.0 / (r * wheel_slope.sqrt()),
        wheel_y: -w.d2z / wheel_slope.powf(1.5),
        rail_y: -p.d2z / (1.0 + p.dz * p.dz).powf(1.5),
    }
    .sums();
    Some(PatchPoint {
        lateral: y_t - y,
        height: z_t,
        rolling_radius: r,
        contact_angle: p.dz.atan(),
        gap: z_t - p.z,
        a_sum,
        b_sum,
        s_wheel: s,
        hertz_coefficient: hertz_coefficient(a_sum, b_sum),
    })
}

/// Limits of the patch bookkeeping [m]: `secondary_max_gap`, the matching tolerance and
/// `secondary_min_separation`.
#[derive(Debug, Clone, Copy)]
struct Limits {
    max_gap: f64,
    tol: f64,
    min_sep: f64,
}

/// Continue into `next` (a node with pose (y, roll, absolute centre height)) the patches of
/// `prev` (its neighbour) that have no partner there, at their wheel coordinate, while their
/// gap stays below `max_gap`, a slot is free and they are at least `min_sep` from the
/// patches of `next`.
fn carry_ghosts(
    pair: &WheelRailPair,
    side: Side,
    prev: &PatchSet,
    next: &mut PatchSet,
    node: (f64, f64, f64),
    lim: Limits,
) {
    let m = matching(prev, next, lim.tol);
    for (p, partner) in prev.as_slice().iter().zip(m) {
        if partner.is_some() || next.count >= MAX_PATCHES {
            continue;
        }
        let s = p.s_wheel;
        if next
            .as_slice()
            .iter()
            .any(|q| (q.s_wheel - s).abs() < lim.min_sep)
        {
            continue;
        }
        let Some(g) = point_at(pair, side, s, node.0, node.1, node.2) else {
            continue;
        };
        if g.gap > 0.0 && g.gap < lim.max_gap {
            next.patches[next.count] = g;
            next.count += 1;
            next.patches[..next.count].sort_unstable_by(|x, y| x.s_wheel.total_cmp(&y.s_wheel));
        }
    }
}

/// The solved patches of `base` plus the ghosts that `fwd` and `bwd` (copies of `base` with
/// ghosts carried in from either neighbour) added: ghosts closer than `min_sep` to each
/// other are one (the smaller gap kept), and the free slots go to the smallest gaps.
fn merge_ghosts(base: &PatchSet, fwd: &PatchSet, bwd: &PatchSet, min_sep: f64) -> PatchSet {
    let is_base = |g: &PatchPoint| base.as_slice().iter().any(|p| p == g);
    let mut ghosts = [PatchPoint::default(); 2 * MAX_PATCHES];
    let mut n = 0;
    for g in fwd.as_slice().iter().chain(bwd.as_slice()) {
        if is_base(g) {
            continue;
        }
        if let Some(h) = ghosts[..n]
            .iter_mut()
            .find(|h| (h.s_wheel - g.s_wheel).abs() < min_sep)
        {
            if g.gap < h.gap {
                *h = *g;
            }
        } else {
            ghosts[n] = *g;
            n += 1;
        }
    }
    let ghosts = &mut ghosts[..n];
    ghosts.sort_unstable_by(|x, y| x.gap.total_cmp(&y.gap));
    let mut out = *base;
    for g in ghosts.iter() {
        if out.count < MAX_PATCHES {
            out.patches[out.count] = *g;
            out.count += 1;
        }
    }
    out.patches[..out.count].sort_unstable_by(|x, y| x.s_wheel.total_cmp(&y.s_wheel));
    out
}

fn set_from(side: &SideContact, y: f64) -> PatchSet {
    let mut set = PatchSet {
        count: 1,
        patches: [patch_from(&side.primary, y), PatchPoint::default()],
    };
    if let Some(s) = &side.secondary {
        set.patches[1] = patch_from(s, y);
        set.count = 2;
        if set.patches[1].s_wheel < set.patches[0].s_wheel {
            set.patches.swap(0, 1);
        }
    }
    set
}

fn lerp_patch(a: &PatchPoint, b: &PatchPoint, t: f64) -> PatchPoint {
    let l = |p: f64, q: f64| p + t * (q - p);
    PatchPoint {
        lateral: l(a.lateral, b.lateral),
        height: l(a.height, b.height),
        rolling_radius: l(a.rolling_radius, b.rolling_radius),
        contact_angle: l(a.contact_angle, b.contact_angle),
        gap: l(a.gap, b.gap),
        a_sum: l(a.a_sum, b.a_sum),
        b_sum: l(a.b_sum, b.b_sum),
        s_wheel: l(a.s_wheel, b.s_wheel),
        hertz_coefficient: l(a.hertz_coefficient, b.hertz_coefficient),
    }
}

/// For each patch of `a`, the index of its partner in `b`: mutual nearest in `s_wheel`
/// and closer than `tol`.
fn matching(a: &PatchSet, b: &PatchSet, tol: f64) -> [Option<usize>; MAX_PATCHES] {
    let nearest = |p: &PatchPoint, set: &PatchSet| {
        (0..set.count).min_by(|&i, &j| {
            (set.patches[i].s_wheel - p.s_wheel)
                .abs()
                .total_cmp(&(set.patches[j].s_wheel - p.s_wheel).abs())
        })
    };
    let mut out = [None; MAX_PATCHES];
    for (i, slot) in out.iter_mut().enumerate().take(a.count) {
        let p = &a.patches[i];
        if let Some(j) = nearest(p, b) {
            let q = &b.patches[j];
            if (q.s_wheel - p.s_wheel).abs() <= tol && nearest(q, a) == Some(i) {
                *slot = Some(j);
            }
        }
    }
    out
}

/// Interpolate one wheel's patches between neighbouring entries (see the module docs).
fn lerp_set(a: &PatchSet, b: &PatchSet, t: f64, max_gap: f64, tol: f64) -> PatchSet {
    let m = matching(a, b, tol);
    let mut taken_b = [false; MAX_PATCHES];
    let mut cand = [PatchPoint::default(); 2 * MAX_PATCHES];
    let mut n = 0;
    for (p, partner) in a.as_slice().iter().zip(m) {
        cand[n] = match partner {
            Some(j) => {
                taken_b[j] = true;
                lerp_patch(p, &b.patches[j], t)
            }
            None => PatchPoint {
                gap: p.gap + t * (p.gap.max(max_gap) - p.gap),
                ..*p
            },
        };
        n += 1;
    }
    for (q, taken) in b.as_slice().iter().zip(taken_b) {
        if !taken {
            let g0 = q.gap.max(max_gap);
            cand[n] = PatchPoint {
                gap: g0 + t * (q.gap - g0),
                ..*q
            };
            n += 1;
        }
    }
    // A fading patch at the end where it is absent has gap ≥ max_gap: no load, drop it.
    let mut kept = [PatchPoint::default(); 2 * MAX_PATCHES];
    let mut k = 0;
    for c in &cand[..n] {
        if c.gap < max_gap {
            kept[k] = *c;
            k += 1;
        }
    }
    let kept = &mut kept[..k];
    if k > MAX_PATCHES {
        kept.sort_unstable_by(|x, y| x.gap.total_cmp(&y.gap));
    }
    let count = k.min(MAX_PATCHES);
    let mut set = PatchSet {
        count,
        patches: [PatchPoint::default(); MAX_PATCHES],
    };
    set.patches[..count].copy_from_slice(&kept[..count]);
    set.patches[..count].sort_unstable_by(|x, y| x.s_wheel.total_cmp(&y.s_wheel));
    set
}

impl ProfileContactTable {
    /// Tabulate `pair` for y in [−y_max, y_max] with step `dy` [m] (in parallel, rayon); the
    /// step is adjusted so that y = 0 is a node.
    ///
    /// The pair is solved with [`GeometryOptions::default`] (its own options are not
    /// readable; use [`Self::build_with_options`] for others): a second patch is reported
    /// while its rigid gap is below `secondary_max_gap` = 1 mm. That limit must stay
    /// comfortably above the largest elastic approach of a patch (0.062 mm at 100 kN on the
    /// centred S1002/UIC60 tread, see `docs/patch-contact.md`), so that a patch appears or
    /// disappears only where its load is already zero; the lookup fades a patch's gap
    /// toward this limit across an interval where the patch is present at one end only.
    pub fn build(pair: &WheelRailPair, y_max: f64, dy: f64) -> Result<Self, GeometryError> {
        Self::build_with_options(pair, GeometryOptions::default(), y_max, dy)
    }

    /// [`Self::build`] with the solver settings `options` (replacing the pair's).
    pub fn build_with_options(
        pair: &WheelRailPair,
        options: GeometryOptions,
        y_max: f64,
        dy: f64,
    ) -> Result<Self, GeometryError> {
        let pair = pair.clone().with_options(options)?;
        let pair = &pair;
        let n = (y_max / dy).round() as i64;
        let dy = if n > 0 { y_max / n as f64 } else { dy };
        let solved = (-n..=n)
            .into_par_iter()
            .map(|k| pair.solve(k as f64 * dy, 0.0))
            .collect::<Result<Vec<_>, _>>()?;
        let centred = &solved[n as usize];
        let centre_height = centred.left.primary.z - centred.left.primary.position[2];
        let entries: Vec<WheelsetPatches> = solved
            .iter()
            .map(|c| WheelsetPatches {
                y: c.y,
                rise: c.rise,
                roll: c.roll,
                left: set_from(&c.left, c.y),
                right: set_from(&c.right, c.y),
            })
            .collect();
        // Where a gap minimum vanishes (its second derivative, the lateral curvature sum,
        // goes through zero, e.g. S1002 at y ≈ 0.48 mm with 0.01 mm gap), the wheel region
        // is still close to the rail: follow that wheel point (fixed s) through the next
        // nodes, forward and backward in y, until its gap reaches `secondary_max_gap`.
        let tol = MATCH_FRACTION * options.secondary_min_separation;
        let lim = Limits {
            max_gap: options.secondary_max_gap,
            tol,
            min_sep: options.secondary_min_separation,
        };
        // The two passes run on copies and are merged per node, so that the result does not
        // depend on the direction (mirror symmetry of a symmetric pair).
        let pose = |e: &WheelsetPatches| (e.y, e.roll, e.rise + centre_height);
        let mut fwd = entries.clone();
        for i in 1..fwd.len() {
            let (prev, rest) = fwd.split_at_mut(i);
            let (p, e) = (&prev[i - 1], &mut rest[0]);
            let node = pose(e);
            carry_ghosts(pair, Side::Left, &p.left, &mut e.left, node, lim);
            carry_ghosts(pair, Side::Right, &p.right, &mut e.right, node, lim);
        }
        let mut bwd = entries.clone();
        for i in (0..bwd.len() - 1).rev() {
            let (head, tail) = bwd.split_at_mut(i + 1);
            let (e, p) = (&mut head[i], &tail[0]);
            let node = pose(e);
            carry_ghosts(pair, Side::Left, &p.left, &mut e.left, node, lim);
            carry_ghosts(pair, Side::Right, &p.right, &mut e.right, node, lim);
        }
        let mut entries = entries;
        for ((e, f), b) in entries.iter_mut().zip(&fwd).zip(&bwd) {
            e.left = merge_ghosts(&e.left, &f.left, &b.left, lim.min_sep);
            e.right = merge_ghosts(&e.right, &f.right, &b.right, lim.min_sep);
        }
        let mut table = Self {
            y_start: -(n as f64) * dy,
            dy,
            entries,
            centre_height,
            max_gap: options.secondary_max_gap,
            match_tolerance: tol,
            diagnostics: PatchTableDiagnostics::default(),
        };
        table.diagnostics = table.diagnose();
        Ok(table)
    }

    fn diagnose(&self) -> PatchTableDiagnostics {
        let mut d = PatchTableDiagnostics {
            max_matched_ds: 0.0,
            min_unmatched_gap: f64::INFINITY,
            crowded_intervals: 0,
        };
        for w in self.entries.windows(2) {
            let mut crowded = false;
            for (a, b) in [(&w[0].left, &w[1].left), (&w[0].right, &w[1].right)] {
                let m = matching(a, b, self.match_tolerance);
                let mut taken = [false; MAX_PATCHES];
                for (p, partner) in a.as_slice().iter().zip(m) {
                    match partner {
                        Some(j) => {
                            taken[j] = true;
                            let ds = (p.s_wheel - b.patches[j].s_wheel).abs();
                            d.max_matched_ds = d.max_matched_ds.max(ds);
                        }
                        None => d.min_unmatched_gap = d.min_unmatched_gap.min(p.gap),
                    }
                }
                for (q, t) in b.as_slice().iter().zip(taken) {
                    if !t {
                        d.min_unmatched_gap = d.min_unmatched_gap.min(q.gap);
                    }
                }
                let distinct = a.count + b.count - taken.iter().filter(|&&x| x).count();
                crowded |= distinct > MAX_PATCHES;
            }
            d.crowded_intervals += usize::from(crowded);
        }
        d
    }

    /// Tabulated range of y [m].
    pub fn y_range(&self) -> (f64, f64) {
        (
            self.y_start,
            self.y_start + (self.entries.len() - 1) as f64 * self.dy,
        )
    }

    /// Grid step [m].
    pub fn step(&self) -> f64 {
        self.dy
    }

    /// The tabulated entries (the solved nodes), in increasing y.
    pub fn entries(&self) -> &[WheelsetPatches] {
        &self.entries
    }

    /// Continuity figures of the table (see [`PatchTableDiagnostics`]).
    pub fn diagnostics(&self) -> PatchTableDiagnostics {
        self.diagnostics
    }

    /// The gap up to which second patches were reported (`secondary_max_gap`) [m].
    pub fn max_gap(&self) -> f64 {
        self.max_gap
    }

    /// Centre height of the centred wheelset above the top of rail, rigid [m] (z of the
    /// wheelset axis when y = 0).
    pub fn centre_height(&self) -> f64 {
        self.centre_height
    }

    /// Interpolated patches at `y` [m]; `None` outside [`Self::y_range`] (never clamped) or
    /// for NaN. Allocation-free, O(1).
    #[inline]
    pub fn lookup(&self, y: f64) -> Option<WheelsetPatches> {
        let last = self.entries.len() - 1;
        let x = (y - self.y_start) / self.dy;
        // Allow the rounding of the end node itself.
        if !(x >= -1e-9 && x <= last as f64 + 1e-9) {
            return None;
        }
        // A node reproduces its entry exactly (a fading patch is then at its end value).
        let x = if (x - x.round()).abs() < 1e-9 {
            x.round()
        } else {
            x
        }
        .clamp(0.0, last as f64);
        if last == 0 {
            return Some(WheelsetPatches {
                y,
                ..self.entries[0]
            });
        }
        let i = (x as usize).min(last - 1);
        let t = x - i as f64;
        let (a, b) = (&self.entries[i], &self.entries[i + 1]);
        let l = |p: f64, q: f64| p + t * (q - p);
        let (g, tol) = (self.max_gap, self.match_tolerance);
        Some(WheelsetPatches {
            y,
            rise: l(a.rise, b.rise),
            roll: l(a.roll, b.roll),
            left: lerp_set(&a.left, &b.left, t, g, tol),
            right: lerp_set(&a.right, &b.right, t, g, tol),
        })
    }
}

/// Normal load of each patch of one wheel from its own elastic penetration: with the
/// wheelset centre `dz` above its rigid position (dz < 0 presses the wheels into the rails)
/// and rolled `droll` more than the rigid roll (positive lifts the left wheel), patch k's
/// vertical penetration is p = −dz − droll·lateral_k − gap_k, its normal approach
/// p·cos(contact_angle_k), and its load the Hertz load of that approach
/// N = E*·c_k·(p cos γ_k)^{3/2} ([`PatchPoint::hertz_coefficient`]; zero when p ≤ 0, never
/// negative). Returns the loads [N] in the order of `set.patches`; unused slots are 0.
#[inline]
pub fn patch_normal_loads(
    set: &PatchSet,
    dz: f64,
    droll: f64,
    material: &Material,
) -> [f64; MAX_PATCHES] {
    let e_star = material.contact_modulus();
    let mut out = [0.0; MAX_PATCHES];
    for (load, p) in out
        .iter_mut()
        .zip(&set.patches[..set.count.min(MAX_PATCHES)])
    {
        let pen = -dz - droll * p.lateral - p.gap;
        let approach = pen * p.contact_angle.cos();
        if approach > 0.0 && p.hertz_coefficient > 0.0 {
            *load = e_star * p.hertz_coefficient * approach * approach.sqrt();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::rail_60e1::rail_60e1;
    use crate::contact::s1002::s1002;
    use crate::contact::track_setup::TrackSetup;

    /// The ghost evaluation reproduces the solver's contact points (gap 0 for the primary,
    /// the reported gap for a secondary) at the solved pose.
    #[test]
    fn point_at_reproduces_solved_points() {
        let pair = WheelRailPair::symmetric(&s1002(), &rail_60e1(), TrackSetup::default()).unwrap();
        let table = ProfileContactTable::build(&pair, 8e-3, 0.5e-3).unwrap();
        let h = table.centre_height();
        let mut checked = 0;
        for k in -16..=16 {
            let y = k as f64 * 0.5e-3;
            let c = pair.solve(y, 0.0).unwrap();
            for (side, sc) in [(Side::Left, &c.left), (Side::Right, &c.right)] {
                for w in std::iter::once(&sc.primary).chain(sc.secondary.iter()) {
                    let p = point_at(&pair, side, w.s_wheel, y, c.roll, c.rise + h).unwrap();
                    let q = patch_from(w, y);
                    assert!((p.gap - q.gap).abs() < 1e-12, "{p:?} {q:?}");
                    assert!((p.lateral - q.lateral).abs() < 1e-12);
                    assert!((p.height - q.height).abs() < 1e-12);
                    assert!((p.contact_angle - q.contact_angle).abs() < 1e-12);
                    assert!((p.a_sum - q.a_sum).abs() < 1e-9 && (p.b_sum - q.b_sum).abs() < 1e-9);
                    checked += 1;
                }
            }
        }
        assert!(checked >= 66);
    }

    /// Conformal (non-positive) curvature sums give a finite positive stiffness, continuous
    /// through zero.
    #[test]
    fn conformal_fallback_is_finite_and_continuous() {
        let a = 1.08;
        let at_floor = hertz_coefficient(a, MIN_CURVATURE_SUM);
        for b in [-5.0, -1e-3, 0.0, 1e-4, MIN_CURVATURE_SUM] {
            let c = hertz_coefficient(a, b);
            assert!(c.is_finite() && c > 0.0);
            assert_eq!(c, at_floor);
        }
        let above = hertz_coefficient(a, MIN_CURVATURE_SUM * (1.0 + 1e-9));
        assert!((above - at_floor).abs() < 1e-6 * at_floor);
        assert_eq!(hertz_coefficient(f64::NAN, 1.0), 0.0);
    }

    /// Interpolation keeps patch identity: primary and secondary exchange their roles
    /// (tread/flange), and each patch's gap is interpolated with itself.
    #[test]
    fn lerp_follows_s_wheel_not_role() {
        let p = |s: f64, gap: f64| PatchPoint {
            s_wheel: s,
            gap,
            hertz_coefficient: 1.0,
            ..PatchPoint::default()
        };
        let a = PatchSet {
            count: 2,
            patches: [p(-0.028, 2e-5), p(-0.018, 0.0)],
        };
        let b = PatchSet {
            count: 2,
            patches: [p(-0.0285, 0.0), p(-0.0178, 3e-5)],
        };
        let m = lerp_set(&a, &b, 0.5, 1e-3, 2.4e-3);
        assert_eq!(m.count, 2);
        assert!((m.patches[0].gap - 1e-5).abs() < 1e-18);
        assert!((m.patches[1].gap - 1.5e-5).abs() < 1e-18);
        // A patch absent at one end fades toward the limit.
        let c = PatchSet {
            count: 1,
            patches: [p(-0.0285, 0.0), PatchPoint::default()],
        };
        let m = lerp_set(&a, &c, 0.25, 1e-3, 2.4e-3);
        assert_eq!(m.count, 2);
        assert!((m.patches[1].gap - 0.25e-3).abs() < 1e-15);
        assert_eq!(lerp_set(&a, &c, 1.0, 1e-3, 2.4e-3).count, 1);
    }
}
