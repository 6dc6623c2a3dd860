//! The Jacobian by load channels: finite differences of element loads on element subsets,
//! one marker's body probed, the other's columns from objectivity, mapped to the rates in
//! closed form.
//!
//! ## Channels
//! A channel is a sum of element loads W = (F, M_c) (force, and moment about a fixed point
//! c, the probed body's base position) acting on its receivers (+W on the first, −W on
//! the second), and the derivatives ∂W/∂y_p by the 12 states of one probed body p:
//! * every element reading one body only (its other marker on the ground): one channel per
//!   body;
//! * every frame-indifferent element ([`crate::elements::ForceElement::objective`], with
//!   its signal sources) between two bodies a < b: one channel per pair, probed by a;
//! * any other element: one channel per body it reads.
//!
//! ## Objectivity
//! A rigid displacement g = (δx, δθ) about c of both bodies of a pair, with a rigid
//! velocity field (δv, δω), moves the loads with it: δF = δθ×F, δM_c = δθ×M_c + δx×F.
//! So ∂W/∂y_a·Γ_a + ∂W/∂y_b·Γ_b = C(W), where Γ maps g to each body's state change; Γ_b
//! is invertible, which gives the derivatives by b from those by a without evaluating an
//! element again. A pair costs 12 element evaluations instead of 24.
//!
//! ## Rates
//! u̇_r depends on the loads on body r linearly: F/m and J⁻¹Rᵀ·M (moment about the
//! centre), so each channel's derivatives enter the rows of its receivers through a 6×6
//! map, and [`super::body::own_block`] adds the body's own terms at fixed loads.
//!
//! ## Classes
//! Bodies are probed together when no channel of one reads another (greedy); one class
//! costs 12 evaluations of the elements of its channels (and their signal sources).

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{SMatrix, SVector};

use super::body::{own_block, BodyLoads, Orientation};
use super::{element_bodies, sources, Differences, Pattern};
use crate::elements::{ElementOutput, ForceElement};
use crate::math::{Mat3, Vec3};
use crate::system::{Moved, System, Workspace};

/// ∂(F, M)/∂(x, φ, v, ω) of one body.
type LoadBlock = SMatrix<f64, 6, 12>;
/// (F, M).
type Load = SVector<f64, 6>;

/// Where one 6-row block of the Jacobian lives in the values: for each of the 12 columns
/// of a body, the position of the block's first row (the other five follow).
type BlockPos = [usize; 12];

/// One receiver of a channel's load: Jacobian rows of body `body`, columns of the probed
/// (`derived == false`) or the derived body.
#[derive(Debug, Clone)]
struct Target {
    derived: bool,
    body: usize,
    sign: f64,
    pos: BlockPos,
}

#[derive(Debug, Clone)]
struct Channel {
    probed: usize,
    /// (element index, sign of its load onto the first receiver).
    elements: Vec<(usize, f64)>,
    /// The same in the class subsystem's numbering.
    sub_elements: Vec<(usize, f64)>,
    derived: Option<usize>,
    inputs: BTreeSet<usize>,
    targets: Vec<Target>,
    base: Load,
    d: LoadBlock,
}

#[derive(Debug, Clone)]
struct Class {
    bodies: Vec<usize>,
    channels: Vec<usize>,
    sub: System,
    ws: Workspace,
    /// Markers of the subsystem fixed to the class's bodies (recomputed per probe).
    markers: Vec<usize>,
}

impl Class {
    /// The class's element outputs at `y_pert`, where only its bodies moved, as `how` says.
    fn probe(&mut self, t: f64, y_pert: &[f64], how: Moved) {
        self.sub
            .evaluate_elements_moved(t, y_pert, &mut self.ws, &self.bodies, &self.markers, how);
    }
}

/// The channel evaluator of one system (module doc).
#[derive(Debug, Clone)]
pub(super) struct Channels {
    channels: Vec<Channel>,
    classes: Vec<Class>,
    /// Per body: positions of its q̇ rows and of its u̇ rows in its own columns.
    own: Vec<(BlockPos, BlockPos)>,
    /// Value ranges of the columns that are not wanted (zeroed after assembly).
    unwanted: Vec<(usize, usize)>,
    /// Scratch for the plus side of central differences.
    plus: Vec<Load>,
    /// Scratch per body: orientation, and J⁻¹Rᵀ (moment, frame axes → ω̇).
    orientation: Vec<(Orientation, Mat3)>,
}

/// Column of slot `s` (0..6 coordinates, 6..12 velocities) of body `b`.
fn column(nb: usize, b: usize, s: usize) -> usize {
    if s < 6 {
        6 * b + s
    } else {
        6 * nb + 6 * b + s - 6
    }
}

/// Position of rows `row..row + 6` in each column of body `b`, if the pattern has them.
fn block_pos(pattern: &Pattern, nb: usize, row: usize, b: usize) -> Option<BlockPos> {
    let mut pos = [0; 12];
    for (s, p) in pos.iter_mut().enumerate() {
        let j = column(nb, b, s);
        let rows = pattern.column(j);
        let k = rows.binary_search(&row).ok()?;
        if rows.get(k + 5) != Some(&(row + 5)) {
            return None;
        }
        *p = pattern.col_start[j] + k;
    }
    Some(pos)
}

/// The load of a channel's elements, `(element, sign)` in the numbering of `outputs`,
/// about `c`.
#[inline]
fn channel_load(elements: &[(usize, f64)], outputs: &[ElementOutput], c: &Vec3) -> Load {
    elements
        .iter()
        .map(|&(k, s)| s * load(&outputs[k], c))
        .sum()
}

/// An element's load about `c`.
#[inline]
fn load(out: &ElementOutput, c: &Vec3) -> Load {
    let m = out.torque + (out.point - c).cross(&out.force);
    Load::new(out.force[0], out.force[1], out.force[2], m[0], m[1], m[2])
}

impl Channels {
    /// The channels, classes and block positions of `system`; `None` if the system has
    /// element states (their rows are dense) or a probe subsystem cannot be formed.
    pub(super) fn new(
        system: &System,
        pattern: &Pattern,
        wanted: &BTreeSet<usize>,
    ) -> Option<Self> {
        if system.n_element_states() > 0 {
            return None;
        }
        let nb = system.n_bodies();
        let ne = system.elements.len();
        let (inputs, _) = element_bodies(system);
        // frame indifference of an element together with its signal sources
        let mut objective: Vec<bool> = system
            .elements
            .iter()
            .map(|e| e.element.objective())
            .collect();
        for _ in 0..=ne {
            let mut changed = false;
            for k in 0..ne {
                if objective[k] && sources(system, k).iter().any(|&s| !objective[s]) {
                    objective[k] = false;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut channels: Vec<Channel> = Vec::new();
        let mut keyed: BTreeMap<(usize, Option<usize>), usize> = BTreeMap::new();
        let new_channel =
            |probed: usize, derived: Option<usize>, inputs: BTreeSet<usize>| Channel {
                probed,
                elements: Vec::new(),
                sub_elements: Vec::new(),
                derived,
                inputs,
                targets: Vec::new(),
                base: Load::zeros(),
                d: LoadBlock::zeros(),
            };
        // receivers are resolved below from (body, sign) lists
        let mut receivers: Vec<Vec<(usize, f64)>> = Vec::new();
        for (k, e) in system.elements.iter().enumerate() {
            let bi = system.markers[e.i.0].body.map(|b| b.0);
            let bj = system.markers[e.j.0].body.map(|b| b.0);
            let (a, b) = match (bi, bj) {
                (Some(a), Some(b)) if a == b => continue, // loads cancel on the body
                (None, None) => continue,
                (Some(a), None) => (a, None),
                (None, Some(b)) => (b, None),
                (Some(a), Some(b)) => (a.min(b), Some(a.max(b))),
            };
            let sign_on = |r: usize| if bi == Some(r) { 1.0 } else { -1.0 };
            let single = inputs[k].len() == 1 && b.is_none();
            let pair = b.is_some() && objective[k] && inputs[k].len() == 2;
            if single || pair {
                let idx = *keyed.entry((a, b)).or_insert_with(|| {
                    channels.push(new_channel(a, b, inputs[k].clone()));
                    let mut r = vec![(a, 1.0)];
                    if let Some(b) = b {
                        r.push((b, -1.0));
                    }
                    receivers.push(r);
                    channels.len() - 1
                });
                channels[idx].elements.push((k, sign_on(a)));
            } else {
                let r: Vec<(usize, f64)> = [(bi, 1.0), (bj, -1.0)]
                    .into_iter()
                    .filter_map(|(b, s)| b.map(|b| (b, s)))
                    .collect();
                for &p in &inputs[k] {
                    let mut ch = new_channel(p, None, inputs[k].clone());
                    ch.elements.push((k, 1.0));
                    channels.push(ch);
                    receivers.push(r.clone());
                }
            }
        }
        // block positions of every receiver in the columns of the probed and derived body
        let row_u = |r: usize| 6 * nb + 6 * r;
        for (ch, recv) in channels.iter_mut().zip(&receivers) {
            for derived in [false, true] {
                let q = match (derived, ch.derived) {
                    (false, _) => ch.probed,
                    (true, Some(b)) => b,
                    (true, None) => continue,
                };
                for &(r, sign) in recv {
                    ch.targets.push(Target {
                        derived,
                        body: r,
                        sign,
                        pos: block_pos(pattern, nb, row_u(r), q)?,
                    });
                }
            }
        }
        let own = (0..nb)
            .map(|b| {
                Some((
                    block_pos(pattern, nb, 6 * b, b)?,
                    block_pos(pattern, nb, row_u(b), b)?,
                ))
            })
            .collect::<Option<Vec<_>>>()?;
        // classes: bodies probed together when no channel of one reads another
        let mut by_body: Vec<Vec<usize>> = vec![Vec::new(); nb];
        for (i, ch) in channels.iter().enumerate() {
            by_body[ch.probed].push(i);
        }
        let mut classes: Vec<(Vec<usize>, BTreeSet<usize>)> = Vec::new();
        for (p, mine) in by_body.iter().enumerate() {
            if mine.is_empty() {
                continue;
            }
            let reads: BTreeSet<usize> = mine
                .iter()
                .flat_map(|&i| channels[i].inputs.iter().copied())
                .collect();
            let fits = |(bodies, read): &(Vec<usize>, BTreeSet<usize>)| {
                !read.contains(&p) && bodies.iter().all(|q| !reads.contains(q))
            };
            match classes.iter_mut().find(|c| fits(c)) {
                Some((bodies, read)) => {
                    bodies.push(p);
                    read.extend(reads);
                }
                None => classes.push((vec![p], reads)),
            }
        }
        let classes = classes
            .into_iter()
            .map(|(bodies, _)| {
                let mine: Vec<usize> = bodies.iter().flat_map(|&b| by_body[b].clone()).collect();
                let mut keep = vec![false; ne];
                for &i in &mine {
                    for &(k, _) in &channels[i].elements {
                        keep[k] = true;
                    }
                }
                close_over_sources(system, &mut keep);
                let sub = system.restricted(&keep, &bodies)?;
                if sub.n_states() != system.n_states() {
                    return None;
                }
                let mut renum = vec![usize::MAX; ne];
                let mut next = 0;
                for (k, &kept) in keep.iter().enumerate() {
                    if kept {
                        renum[k] = next;
                        next += 1;
                    }
                }
                for &i in &mine {
                    let ch = &mut channels[i];
                    ch.sub_elements = ch.elements.iter().map(|&(k, s)| (renum[k], s)).collect();
                }
                let ws = Workspace::new(&sub);
                let markers = (0..sub.markers.len())
                    .filter(|&m| sub.markers[m].body.is_some_and(|b| bodies.contains(&b.0)))
                    .collect();
                Some(Class {
                    bodies,
                    channels: mine,
                    sub,
                    ws,
                    markers,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let unwanted = (0..system.n_states())
            .filter(|j| !wanted.contains(j))
            .map(|j| (pattern.col_start[j], pattern.col_start[j + 1]))
            .collect();
        Some(Self {
            plus: vec![Load::zeros(); channels.len()],
            orientation: vec![(Orientation::of(&Mat3::identity()), Mat3::zeros()); nb],
            channels,
            classes,
            own,
            unwanted,
        })
    }

    /// Probe evaluations per forward-difference Jacobian.
    pub(super) fn probes(&self) -> usize {
        12 * self.classes.len()
    }

    /// Evaluate into `values` (pattern order). `ws` receives the base evaluation; `y_pert`
    /// is scratch of the state size (left equal to `y`). Returns (evaluations, element
    /// evaluations) made.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn evaluate(
        &mut self,
        system: &System,
        t: f64,
        y: &[f64],
        ws: &mut Workspace,
        y_pert: &mut [f64],
        values: &mut [f64],
        scheme: Differences,
    ) -> (usize, usize) {
        let nb = system.n_bodies();
        system.evaluate_elements(t, y, ws);
        let mut evals = 1;
        let mut element_evals = system.elements.len();
        for ch in &mut self.channels {
            let c = ws.bodies[ch.probed].position;
            ch.base = channel_load(&ch.elements, &ws.outputs, &c);
        }
        y_pert.copy_from_slice(y);
        for class in &mut self.classes {
            class.sub.update_kinematics(t, y, &mut class.ws);
            // velocities first: their probes keep the base poses in the workspace; then
            // translations, which keep the orientations
            for slot in (6..12).chain(0..6) {
                let how = match slot {
                    6.. => Moved::Velocities,
                    0..3 => Moved::Translation,
                    _ => Moved::Any,
                };
                for &b in &class.bodies {
                    let j = column(nb, b, slot);
                    y_pert[j] = scheme.perturbed(y[j]);
                }
                class.probe(t, y_pert, how);
                evals += 1;
                element_evals += class.sub.elements.len();
                if scheme == Differences::Central {
                    for &i in &class.channels {
                        let ch = &self.channels[i];
                        let c = ws.bodies[ch.probed].position;
                        self.plus[i] = channel_load(&ch.sub_elements, &class.ws.outputs, &c);
                    }
                    for &b in &class.bodies {
                        let j = column(nb, b, slot);
                        y_pert[j] = y[j] - (y_pert[j] - y[j]);
                    }
                    class.probe(t, y_pert, how);
                    evals += 1;
                    element_evals += class.sub.elements.len();
                }
                for &i in &class.channels {
                    let ch = &mut self.channels[i];
                    let j = column(nb, ch.probed, slot);
                    let c = ws.bodies[ch.probed].position;
                    let w = channel_load(&ch.sub_elements, &class.ws.outputs, &c);
                    // the steps actually taken (exactly representable differences)
                    let dcol = match scheme {
                        Differences::Forward => (w - ch.base) * (1.0 / (y_pert[j] - y[j])),
                        Differences::Central => (self.plus[i] - w) * (0.5 / (y[j] - y_pert[j])),
                    };
                    ch.d.set_column(slot, &dcol);
                }
                for &b in &class.bodies {
                    let j = column(nb, b, slot);
                    y_pert[j] = y[j];
                }
            }
        }
        self.assemble(system, ws, values);
        (evals, element_evals)
    }

    /// Values from the channels' derivatives and the bodies' own blocks.
    fn assemble(&mut self, system: &System, ws: &Workspace, values: &mut [f64]) {
        values.fill(0.0);
        let frame = ws.frame.as_ref();
        for (b, o) in self.orientation.iter_mut().enumerate() {
            let st = &ws.bodies[b];
            *o = (
                Orientation::of(&st.rotation),
                system.inv_inertia(b) * st.rotation.transpose(),
            );
        }
        for (b, (pos_q, pos_u)) in self.own.iter().enumerate() {
            let body = &system.bodies[b];
            let (force, torque) = ws.body_loads(b);
            let loads = BodyLoads {
                inertia: &body.inertia,
                inv_inertia: system.inv_inertia(b),
                force,
                torque,
            };
            let d = own_block(&loads, &self.orientation[b].0, &ws.bodies[b], frame);
            for s in 0..12 {
                for i in 0..6 {
                    values[pos_q[s] + i] += d[(i, s)];
                    values[pos_u[s] + i] += d[(6 + i, s)];
                }
            }
        }
        for ch in &self.channels {
            let c = ws.bodies[ch.probed].position;
            let derived = ch.derived.map(|b| transfer(ch, b, ws, &self.orientation));
            for t in &ch.targets {
                let d = if t.derived {
                    match &derived {
                        Some(d) => d,
                        None => continue,
                    }
                } else {
                    &ch.d
                };
                // u̇ rows: F/m and J⁻¹Rᵀ·M, M taken about the receiver's centre
                let inv_m = t.sign / system.bodies[t.body].mass;
                let a = self.orientation[t.body].1 * t.sign;
                let df = d.fixed_rows::<3>(0);
                let wd = if t.body == ch.probed {
                    a * d.fixed_rows::<3>(3)
                } else {
                    let shift = ws.bodies[t.body].position - c;
                    a * (d.fixed_rows::<3>(3) - shift.cross_matrix() * df)
                };
                for (s, &p) in t.pos.iter().enumerate() {
                    for i in 0..3 {
                        values[p + i] += inv_m * df[(i, s)];
                        values[p + 3 + i] += wd[(i, s)];
                    }
                }
            }
        }
        for &(a, b) in &self.unwanted {
            values[a..b].fill(0.0);
        }
    }
}

/// Keep the signal sources of kept elements, transitively.
fn close_over_sources(system: &System, keep: &mut [bool]) {
    let ne = keep.len();
    for _ in 0..=ne {
        let mut changed = false;
        for k in 0..ne {
            if keep[k] {
                for s in sources(system, k) {
                    changed |= !keep[s];
                    keep[s] = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// Split a 6×12 block into its four 6×3 column blocks (x, φ, v, ω).
fn parts(d: &LoadBlock) -> [SMatrix<f64, 6, 3>; 4] {
    [0, 3, 6, 9].map(|c| d.fixed_view::<6, 3>(0, c).into_owned())
}

/// ∂W/∂y_b of a pair channel from ∂W/∂y_a by objectivity (module doc): with
/// K = C(W) − ∂W/∂y_a·Γ_a, ∂W/∂y_b = K·Γ_b⁻¹.
fn transfer(
    ch: &Channel,
    b: usize,
    ws: &Workspace,
    orientation: &[(Orientation, Mat3)],
) -> LoadBlock {
    let a = ch.probed;
    let (sa, sb) = (&ws.bodies[a], &ws.bodies[b]);
    let p_a = orientation[a].0.axes_inv;
    let [jx, jphi, jv, jw] = parts(&ch.d);
    let f = Vec3::new(ch.base[0], ch.base[1], ch.base[2]);
    let m = Vec3::new(ch.base[3], ch.base[4], ch.base[5]);
    let stack = |top: Mat3, bottom: Mat3| {
        let mut s = SMatrix::<f64, 6, 3>::zeros();
        s.fixed_view_mut::<3, 3>(0, 0).copy_from(&top);
        s.fixed_view_mut::<3, 3>(3, 0).copy_from(&bottom);
        s
    };
    let fx = f.cross_matrix();
    let c_x = stack(Mat3::zeros(), -fx);
    let c_theta = stack(-fx, -m.cross_matrix());
    let kx = c_x - jx;
    let ktheta = c_theta - (jphi * p_a - jv * sa.velocity.cross_matrix());
    let kv = -jv;
    let kw = -(jw * sa.rotation.transpose());
    let r = (sb.position - sa.position).cross_matrix();
    let mut out = LoadBlock::zeros();
    out.fixed_view_mut::<6, 3>(0, 0).copy_from(&kx);
    out.fixed_view_mut::<6, 3>(0, 3)
        .copy_from(&((kx * r + ktheta + kv * sb.velocity.cross_matrix()) * orientation[b].0.axes));
    out.fixed_view_mut::<6, 3>(0, 6).copy_from(&kv);
    out.fixed_view_mut::<6, 3>(0, 9)
        .copy_from(&((kv * r + kw) * sb.rotation));
    out
}
