//! The assembled multibody system: bodies, markers, elements in evaluation order, and the
//! allocation-free right-hand side of its equations of motion.
//!
//! Frame convention: x running direction, y left, z up (see the crate doc).
//!
//! ## State layout
//! For `n` bodies the state vector is `y = [q; u; e]` with
//! * `q[6b..6b+6] = [x, y, z, φ, θ, ψ]` (centre of gravity, Cardan angles z-x-y),
//! * `u[6b..6b+6] = [vx, vy, vz, ωx, ωy, ωz]` (world velocity, body-axes angular velocity),
//! * `e` (optional, one entry): energy dissipated since t0, ė = Σ element power loss.
//!
//! ## Equations
//! q̇: ṙ = v and the Cardan-rate relation; u̇: m v̇ = ΣF + m g, J ω̇ = ΣT − ω × Jω
//! (Newton–Euler about the centre of gravity in body axes).

use crate::bodies::{BodyId, BodyState, Marker, MarkerId, MarkerState, RigidBody};
use crate::elements::{
    Element, ElementId, ElementInput, ElementOutput, ElementSinks, ForceElement,
};
use crate::math::{cardan_rates_from, frame_from_axes, rotation_from_cardan, Mat3, Vec3};
use crate::motion::TimeFunction;
use crate::track::frame::TrackFrameState;
use crate::track::run::{TrackRun, TrackView};
use std::sync::Arc;

/// Standard gravity [m/s²] (ISO 80000-3).
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// A prescribed motion of a ground marker (a test-rig actuator).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMotion {
    /// Unit direction of the motion, world axes.
    pub direction: Vec3,
    /// Displacement along `direction` as a function of time [m].
    pub displacement: TimeFunction,
}

/// One element with its name and markers.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementEntry {
    /// Name from the model file, for messages and reports.
    pub name: String,
    /// Marker the element force acts on.
    pub i: MarkerId,
    /// Reference marker (receives the reaction).
    pub j: MarkerId,
    /// The force law.
    pub element: Element,
}

/// Why a system could not be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssemblyError {
    /// An element's normal-load dependencies form a cycle.
    #[error("element `{0}`: its normal-load source depends back on it (cycle)")]
    Cycle(String),
    /// A marker axis is zero or degenerate.
    #[error("{0}: axis is zero or parallel to the x-axis hint")]
    BadAxis(String),
    /// A reference to something that does not exist.
    #[error("{0}")]
    Unknown(String),
}

/// Incrementally builds a [`System`] (assembly resolves names to ids).
#[derive(Debug, Default, Clone)]
pub struct SystemBuilder {
    name: String,
    bodies: Vec<RigidBody>,
    markers: Vec<Marker>,
    motions: Vec<Option<GroundMotion>>,
    elements: Vec<ElementEntry>,
    gravity: Option<Vec3>,
    track: Option<Arc<TrackRun>>,
}

impl SystemBuilder {
    /// A builder for a system called `name`, with standard gravity along −z.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..Self::default()
        }
    }

    /// Set the field acceleration acting on every body [m/s²].
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// Run the system on track: bodies relative to the run's moving track frame.
    pub fn track(&mut self, run: Arc<TrackRun>) -> &mut Self {
        self.track = Some(run);
        self
    }

    /// Add a rigid body.
    pub fn add_body(&mut self, body: RigidBody) -> BodyId {
        self.bodies.push(body);
        BodyId(self.bodies.len() - 1)
    }

    /// Find a body by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Add a marker at world point `point` of the design configuration, with z axis `z`
    /// and x axis close to `x_hint`, fixed to `body` (`None`: ground).
    pub fn add_marker(
        &mut self,
        body: Option<BodyId>,
        point: Vec3,
        z: Vec3,
        x_hint: Option<Vec3>,
    ) -> Result<MarkerId, AssemblyError> {
        let axes_world = frame_from_axes(&z, x_hint.as_ref())
            .ok_or_else(|| AssemblyError::BadAxis(format!("marker at {point:?}")))?;
        let marker = match body {
            None => Marker {
                body: None,
                offset: point,
                axes: axes_world,
            },
            Some(b) => {
                let rb = &self.bodies[b.0];
                let r = rotation_from_cardan(&rb.angles);
                Marker {
                    body: Some(b),
                    offset: r.transpose() * (point - rb.position),
                    axes: r.transpose() * axes_world,
                }
            }
        };
        self.markers.push(marker);
        self.motions.push(None);
        Ok(MarkerId(self.markers.len() - 1))
    }

    /// Add a ground marker that moves along `motion` (a rig actuator).
    pub fn add_moving_ground_marker(
        &mut self,
        point: Vec3,
        z: Vec3,
        x_hint: Option<Vec3>,
        motion: GroundMotion,
    ) -> Result<MarkerId, AssemblyError> {
        let id = self.add_marker(None, point, z, x_hint)?;
        self.motions[id.0] = Some(motion);
        Ok(id)
    }

    /// Add an element between markers `i` and `j`.
    pub fn add_element(
        &mut self,
        name: impl Into<String>,
        i: MarkerId,
        j: MarkerId,
        element: Element,
    ) -> ElementId {
        self.elements.push(ElementEntry {
            name: name.into(),
            i,
            j,
            element,
        });
        ElementId(self.elements.len() - 1)
    }

    /// Order elements so that every signal source comes before its readers, lay out the
    /// signal slots and the element states, then build.
    pub fn build(self) -> Result<System, AssemblyError> {
        let n = self.elements.len();
        let deps: Vec<Vec<usize>> = self
            .elements
            .iter()
            .map(|e| e.element.inputs().iter().map(|r| r.element.0).collect())
            .collect();
        for (e, d) in self.elements.iter().zip(&deps) {
            for (r, &src) in e.element.inputs().iter().zip(d) {
                if src >= n {
                    return Err(AssemblyError::Unknown(format!(
                        "element `{}`: signal source #{src} does not exist",
                        e.name
                    )));
                }
                let names = self.elements[src].element.signal_names();
                if r.index >= names.len() {
                    return Err(AssemblyError::Unknown(format!(
                        "element `{}`: element `{}` has no signal #{}",
                        e.name, self.elements[src].name, r.index
                    )));
                }
            }
        }
        // depth-first topological order (dependencies first)
        let mut order = Vec::with_capacity(n);
        let mut mark = vec![0u8; n]; // 0 new, 1 visiting, 2 done
        fn visit(
            k: usize,
            deps: &[Vec<usize>],
            mark: &mut [u8],
            order: &mut Vec<usize>,
        ) -> Result<(), usize> {
            match mark[k] {
                2 => return Ok(()),
                1 => return Err(k),
                _ => {}
            }
            mark[k] = 1;
            for &d in &deps[k] {
                visit(d, deps, mark, order)?;
            }
            mark[k] = 2;
            order.push(k);
            Ok(())
        }
        for start in 0..n {
            visit(start, &deps, &mut mark, &mut order)
                .map_err(|k| AssemblyError::Cycle(self.elements[k].name.clone()))?;
        }
        let mut new_index = vec![0usize; n];
        for (pos, &old) in order.iter().enumerate() {
            new_index[old] = pos;
        }
        let mut elements: Vec<ElementEntry> =
            order.iter().map(|&k| self.elements[k].clone()).collect();
        // signal slots and element states, in evaluation order
        let (signal_offset, state_offset) = layout(&elements);
        for e in &mut elements {
            e.element.remap_inputs(&mut |r| {
                r.element = ElementId(new_index[r.element.0]);
                r.slot = signal_offset[r.element.0] + r.index;
            });
        }
        let inv_inertia = self
            .bodies
            .iter()
            .map(|b| b.inertia.try_inverse().unwrap_or_else(Mat3::zeros))
            .collect();
        Ok(System {
            name: self.name,
            active: (0..self.bodies.len()).collect(),
            bodies: self.bodies,
            inv_inertia,
            markers: self.markers,
            motions: self.motions,
            elements,
            signal_offset,
            state_offset,
            gravity: self
                .gravity
                .unwrap_or(Vec3::new(0.0, 0.0, -STANDARD_GRAVITY)),
            track_energy: true,
            track: self.track,
        })
    }
}

/// First signal slot and first element state of each element (in this order), each list
/// ending with the total.
fn layout(elements: &[ElementEntry]) -> (Vec<usize>, Vec<usize>) {
    let mut signal_offset = Vec::with_capacity(elements.len() + 1);
    let mut state_offset = Vec::with_capacity(elements.len() + 1);
    let (mut ns, mut nx) = (0usize, 0usize);
    for e in elements {
        signal_offset.push(ns);
        state_offset.push(nx);
        ns += e.element.signal_names().len().max(1);
        nx += e.element.state_names().len();
    }
    signal_offset.push(ns);
    state_offset.push(nx);
    (signal_offset, state_offset)
}

/// An assembled multibody system. Plain data: `Send + Sync`, shared by reference.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// Name of the model.
    pub name: String,
    /// Rigid bodies.
    pub bodies: Vec<RigidBody>,
    inv_inertia: Vec<Mat3>,
    /// Markers.
    pub markers: Vec<Marker>,
    motions: Vec<Option<GroundMotion>>,
    /// Elements in evaluation order.
    pub elements: Vec<ElementEntry>,
    /// First signal slot of each element (evaluation order), plus the total at the end.
    signal_offset: Vec<usize>,
    /// First internal state of each element (evaluation order), plus the total at the end.
    state_offset: Vec<usize>,
    /// Field acceleration on every body (gravity plus any steady acceleration) [m/s²].
    pub gravity: Vec3,
    /// Whether the state carries the dissipated-energy accumulator.
    pub track_energy: bool,
    /// The run on track: when set, bodies are described relative to the vehicle's
    /// moving track frame (`docs/track.md` §4) and ground markers are fixed in it.
    pub track: Option<Arc<TrackRun>>,
    /// Bodies whose kinematics and state rates an evaluation computes: all of them, except
    /// in the Jacobian's element subsets ([`System::restricted`]).
    active: Vec<usize>,
}

const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<System>();
};

/// Scratch memory for evaluating a [`System`], sized once.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Body states of the last evaluation.
    pub bodies: Vec<BodyState>,
    /// Marker states of the last evaluation.
    pub markers: Vec<MarkerState>,
    /// Element outputs of the last evaluation (evaluation order).
    pub outputs: Vec<ElementOutput>,
    /// Signals of the last evaluation, by slot ([`System::signal`] reads them by element).
    pub signals: Vec<f64>,
    /// Time derivatives of the element states of the last evaluation.
    state_rates: Vec<f64>,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    /// Element that produced a non-finite output in the last evaluation, with the time.
    pub fault: Option<(ElementId, f64)>,
    /// First such fault since the workspace was created (kept for error reports).
    pub first_fault: Option<(ElementId, f64)>,
    /// The vehicle's track frame at the last evaluation (runs on track only).
    pub frame: Option<TrackFrameState>,
    /// Which track run and time `frame` was computed for (the Jacobian's probes all
    /// evaluate at one time: the frame is computed once for them).
    /// The run is held so that its identity cannot be reused by another.
    frame_key: Option<(Arc<TrackRun>, u64)>,
}

impl Workspace {
    /// Total force and moment about the centre on body `b` of the last evaluation
    /// (world axes, or the track frame's).
    pub(crate) fn body_loads(&self, b: usize) -> (Vec3, Vec3) {
        (self.force[b], self.torque[b])
    }

    /// Scratch sized for `system`.
    pub fn new(system: &System) -> Self {
        let nb = system.bodies.len();
        let ne = system.elements.len();
        Self {
            bodies: vec![BodyState::default(); nb],
            markers: vec![MarkerState::default(); system.markers.len()],
            outputs: vec![ElementOutput::default(); ne],
            signals: vec![0.0; system.n_signals()],
            state_rates: vec![0.0; system.n_element_states()],
            force: vec![Vec3::zeros(); nb],
            torque: vec![Vec3::zeros(); nb],
            fault: None,
            first_fault: None,
            frame: None,
            frame_key: None,
        }
    }
}

impl System {
    /// Number of bodies.
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Length of the state vector.
    pub fn n_states(&self) -> usize {
        12 * self.bodies.len() + self.n_element_states() + usize::from(self.track_energy)
    }

    /// Inverse inertia tensor of body `b` (body axes).
    pub(crate) fn inv_inertia(&self, b: usize) -> &Mat3 {
        &self.inv_inertia[b]
    }

    /// Number of element internal states (after the body velocities in the state vector).
    pub fn n_element_states(&self) -> usize {
        self.state_offset.last().copied().unwrap_or(0)
    }

    /// Indices of element `e`'s internal states in the state vector.
    pub fn element_state_range(&self, e: ElementId) -> std::ops::Range<usize> {
        let base = 12 * self.bodies.len();
        base + self.state_offset[e.0]..base + self.state_offset[e.0 + 1]
    }

    /// Number of signal slots.
    pub fn n_signals(&self) -> usize {
        self.signal_offset.last().copied().unwrap_or(0)
    }

    /// Signal `index` of element `e` from the last evaluation in `ws`.
    pub fn signal(&self, ws: &Workspace, e: ElementId, index: usize) -> f64 {
        ws.signals[self.signal_offset[e.0] + index]
    }

    /// Signal of element `e` by name (`None` if it has no such signal).
    pub fn signal_by_name(&self, ws: &Workspace, e: ElementId, name: &str) -> Option<f64> {
        let k = self.elements[e.0]
            .element
            .signal_names()
            .iter()
            .position(|n| *n == name)?;
        Some(self.signal(ws, e, k))
    }

    /// Index of the first coordinate of body `b` in the state (x; then y, z, φ, θ, ψ).
    pub fn q_index(&self, b: BodyId) -> usize {
        6 * b.0
    }

    /// Index of the first velocity of body `b` in the state (vx; then vy, vz, ωx, ωy, ωz).
    pub fn u_index(&self, b: BodyId) -> usize {
        6 * self.bodies.len() + 6 * b.0
    }

    /// Index of the dissipated-energy accumulator, if tracked.
    pub fn energy_index(&self) -> Option<usize> {
        self.track_energy
            .then(|| 12 * self.bodies.len() + self.n_element_states())
    }

    /// Find a body by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Times a run must land on to see its prescribed inputs (applied forces, ground
    /// motions): [`TimeFunction::stops`] of each, sorted, repeats removed.
    pub fn input_stops(&self) -> Vec<f64> {
        let mut t = Vec::new();
        for e in &self.elements {
            if let Element::AppliedForce(a) = &e.element {
                a.magnitude.stops(&mut t);
            }
        }
        for m in self.motions.iter().flatten() {
            m.displacement.stops(&mut t);
        }
        t.retain(|v| v.is_finite());
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    /// Find an element by name.
    pub fn element_id(&self, name: &str) -> Option<ElementId> {
        self.elements
            .iter()
            .position(|e| e.name == name)
            .map(ElementId)
    }

    /// The state at the design configuration with the bodies' initial velocities.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.n_states()];
        for (k, b) in self.bodies.iter().enumerate() {
            let qi = self.q_index(BodyId(k));
            let ui = self.u_index(BodyId(k));
            y[qi..qi + 3].copy_from_slice(b.position.as_slice());
            y[qi + 3..qi + 6].copy_from_slice(b.angles.as_slice());
            y[ui..ui + 3].copy_from_slice(b.velocity.as_slice());
            y[ui + 3..ui + 6].copy_from_slice(b.angular_velocity.as_slice());
        }
        for (k, e) in self.elements.iter().enumerate() {
            let r = self.element_state_range(ElementId(k));
            e.element.initial_states(&mut y[r]);
        }
        y
    }

    /// State of body `b` in `y`.
    pub fn body_state(&self, y: &[f64], b: BodyId) -> BodyState {
        let qi = self.q_index(b);
        let ui = self.u_index(b);
        BodyState::from_coordinates(&y[qi..qi + 6], &y[ui..ui + 6])
    }

    /// Kinematics of the active bodies and of every marker at (t, y).
    #[inline]
    pub(crate) fn update_kinematics(&self, t: f64, y: &[f64], ws: &mut Workspace) {
        for &k in &self.active {
            let (qi, ui) = (self.q_index(BodyId(k)), self.u_index(BodyId(k)));
            ws.bodies[k].set_coordinates(&y[qi..qi + 6], &y[ui..ui + 6]);
        }
        for ((marker, motion), s) in self.markers.iter().zip(&self.motions).zip(&mut ws.markers) {
            marker_state(t, marker, motion.as_ref(), &ws.bodies, s);
        }
    }

    /// Evaluate all elements at (t, y) into the workspace (kinematics, outputs, loads).
    pub fn evaluate_elements(&self, t: f64, y: &[f64], ws: &mut Workspace) {
        self.update_kinematics(t, y, ws);
        self.evaluate_loads::<true>(t, y, ws);
    }

    /// The element outputs of [`Self::evaluate_elements`] (not the loads per body) when
    /// only `bodies` moved since the kinematics in `ws`, as `how` says: their states are
    /// taken from `y` and only `markers` (those fixed to them) are recomputed. The
    /// Jacobian's probes perturb one state slot of a few bodies at a time.
    #[inline]
    pub(crate) fn evaluate_elements_moved(
        &self,
        t: f64,
        y: &[f64],
        ws: &mut Workspace,
        bodies: &[usize],
        markers: &[usize],
        how: Moved,
    ) {
        for &k in bodies {
            let (qi, ui) = (self.q_index(BodyId(k)), self.u_index(BodyId(k)));
            let b = &mut ws.bodies[k];
            match how {
                Moved::Velocities => b.set_velocities(&y[ui..ui + 6]),
                Moved::Translation => {
                    b.position = Vec3::new(y[qi], y[qi + 1], y[qi + 2]);
                    b.set_velocities(&y[ui..ui + 6]);
                }
                Moved::Any => b.set_coordinates(&y[qi..qi + 6], &y[ui..ui + 6]),
            }
        }
        for &m in markers {
            let motion = self.motions[m].as_ref();
            let marker = &self.markers[m];
            let s = &mut ws.markers[m];
            match (how, marker.body) {
                (Moved::Velocities, Some(b)) if motion.is_none() => {
                    marker.write_velocity(&ws.bodies[b.0], s)
                }
                (Moved::Translation, Some(b)) if motion.is_none() => {
                    marker.write_translated(&ws.bodies[b.0], s)
                }
                _ => marker_state(t, marker, motion, &ws.bodies, s),
            }
        }
        self.evaluate_loads::<false>(t, y, ws);
    }

    /// The element loop of an evaluation, on the kinematics in `ws`; with `ACCUMULATE`,
    /// the loads are also summed per body (the Jacobian's probes read the element
    /// outputs only).
    #[inline]
    fn evaluate_loads<const ACCUMULATE: bool>(&self, t: f64, y: &[f64], ws: &mut Workspace) {
        match &self.track {
            Some(run) => {
                let fresh = matches!(&ws.frame_key,
                    Some((r, bits)) if Arc::ptr_eq(r, run) && *bits == t.to_bits());
                if !fresh || ws.frame.is_none() {
                    ws.frame = Some(run.frame(t));
                    ws.frame_key = Some((Arc::clone(run), t.to_bits()));
                }
            }
            None => ws.frame = None,
        }
        if ACCUMULATE {
            for f in ws.force.iter_mut() {
                *f = Vec3::zeros();
            }
            for tq in ws.torque.iter_mut() {
                *tq = Vec3::zeros();
            }
        }
        ws.fault = None;
        let nb12 = 12 * self.bodies.len();
        for (k, e) in self.elements.iter().enumerate() {
            let (s0, s1) = (self.signal_offset[k], self.signal_offset[k + 1]);
            let (x0, x1) = (self.state_offset[k], self.state_offset[k + 1]);
            let (before, mine) = ws.signals.split_at_mut(s0);
            let (primary, extra) = mine[..s1 - s0].split_at_mut(1);
            let input = ElementInput {
                t,
                i: &ws.markers[e.i.0],
                j: &ws.markers[e.j.0],
                signals: before,
                states: &y[nb12 + x0..nb12 + x1],
                track: match (&self.track, &ws.frame) {
                    (Some(run), Some(frame)) => Some(TrackView { run, frame }),
                    _ => None,
                },
            };
            let mut sinks = ElementSinks {
                signals: extra,
                state_rates: &mut ws.state_rates[x0..x1],
            };
            let out = e.element.evaluate_into(&input, &mut sinks);
            primary[0] = out.signal;
            if !out.is_finite() && ws.fault.is_none() {
                ws.fault = Some((ElementId(k), t));
                ws.first_fault.get_or_insert((ElementId(k), t));
            }
            ws.outputs[k] = out;
            if !ACCUMULATE {
                continue;
            }
            if let Some(b) = self.markers[e.i.0].body {
                let arm = out.point - ws.bodies[b.0].position;
                ws.force[b.0] += out.force;
                ws.torque[b.0] += out.torque + arm.cross(&out.force);
            }
            if let Some(b) = self.markers[e.j.0].body {
                let arm = out.point - ws.bodies[b.0].position;
                ws.force[b.0] -= out.force;
                ws.torque[b.0] -= out.torque + arm.cross(&out.force);
            }
        }
    }

    /// Right-hand side ẏ = f(t, y) into `dy`. Allocation-free.
    pub fn rhs_into(&self, t: f64, y: &[f64], ws: &mut Workspace, dy: &mut [f64]) {
        self.evaluate_elements(t, y, ws);
        let nb = self.bodies.len();
        for &k in &self.active {
            let b = &self.bodies[k];
            let qi = 6 * k;
            let ui = 6 * nb + 6 * k;
            let st = &ws.bodies[k];
            // the state's own roll and pitch (set from `y` by the kinematics above)
            let rates = cardan_rates_from(&st.cardan_trig, &st.omega_body);
            dy[qi..qi + 3].copy_from_slice(st.velocity.as_slice());
            dy[qi + 3..qi + 6].copy_from_slice(rates.as_slice());
            let torque_body = st.rotation.transpose() * ws.torque[k];
            let (acc, wdot) = match &ws.frame {
                None => {
                    let jw = b.inertia * st.omega_body;
                    (
                        ws.force[k] / b.mass + self.gravity,
                        self.inv_inertia[k] * (torque_body - st.omega_body.cross(&jw)),
                    )
                }
                Some(f) => {
                    // Relative to the moving frame (docs/track.md §4): a_rel = F/m + g −
                    // (a_O + α×r + ω×(ω×r) + 2ω×v_rel); with Ω = ω_rel + Rᵀω_f the absolute
                    // angular velocity (body axes), J Ω̇ = M − Ω×JΩ and
                    // ω̇_rel = Ω̇ + ω_rel×(Rᵀω_f) − Rᵀα_f.
                    let g = f.rotation.transpose() * self.gravity;
                    let acc = ws.force[k] / b.mass + g
                        - f.absolute_acceleration(&st.position, &st.velocity, &Vec3::zeros());
                    let rt = st.rotation.transpose();
                    let wf = rt * f.angular_velocity;
                    let big = st.omega_body + wf;
                    let jw = b.inertia * big;
                    let wdot = self.inv_inertia[k] * (torque_body - big.cross(&jw))
                        + st.omega_body.cross(&wf)
                        - rt * f.angular_acceleration;
                    (acc, wdot)
                }
            };
            dy[ui..ui + 3].copy_from_slice(acc.as_slice());
            dy[ui + 3..ui + 6].copy_from_slice(wdot.as_slice());
        }
        dy[12 * nb..12 * nb + ws.state_rates.len()].copy_from_slice(&ws.state_rates);
        if let Some(ei) = self.energy_index() {
            dy[ei] = ws.outputs.iter().map(|o| o.power_loss).sum();
        }
        if ws.fault.is_some() {
            for v in dy.iter_mut() {
                *v = f64::NAN;
            }
        }
    }

    /// Kinetic energy of all bodies [J].
    pub fn kinetic_energy(&self, y: &[f64]) -> f64 {
        (0..self.bodies.len())
            .map(|k| {
                let b = &self.bodies[k];
                let s = self.body_state(y, BodyId(k));
                0.5 * b.mass * s.velocity.norm_squared()
                    + 0.5 * s.omega_body.dot(&(b.inertia * s.omega_body))
            })
            .sum()
    }

    /// Potential energy in the field acceleration (gravity) [J], zero at the origin.
    pub fn field_potential_energy(&self, y: &[f64]) -> f64 {
        (0..self.bodies.len())
            .map(|k| {
                let qi = self.q_index(BodyId(k));
                let r = Vec3::new(y[qi], y[qi + 1], y[qi + 2]);
                -self.bodies[k].mass * self.gravity.dot(&r)
            })
            .sum()
    }

    /// Energy stored in the elements [J] (evaluates the elements).
    pub fn element_energy(&self, t: f64, y: &[f64], ws: &mut Workspace) -> f64 {
        self.evaluate_elements(t, y, ws);
        ws.outputs.iter().map(|o| o.energy).sum()
    }

    /// Total mechanical energy: kinetic + field potential + stored in elements [J].
    pub fn mechanical_energy(&self, t: f64, y: &[f64], ws: &mut Workspace) -> f64 {
        self.kinetic_energy(y) + self.field_potential_energy(y) + self.element_energy(t, y, ws)
    }

    /// Total mass of all bodies [kg].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Name of the element at `id`.
    pub fn element_name(&self, id: ElementId) -> &str {
        &self.elements[id.0].name
    }

    /// A copy with a different field acceleration (e.g. gravity plus a lateral acceleration).
    pub fn with_gravity(&self, g: Vec3) -> System {
        let mut s = self.clone();
        s.gravity = g;
        s
    }

    /// A copy with only the elements where `keep` is true (evaluation order kept), the
    /// signal slots laid out anew and every signal reference renumbered. Every signal
    /// source of a kept element must be kept (`None` otherwise). Used by the sparse
    /// Jacobian to evaluate only the elements a perturbed body reaches.
    pub fn subset(&self, keep: &[bool]) -> Option<System> {
        let ne = self.elements.len();
        let mut map = vec![usize::MAX; ne];
        let mut elements = Vec::new();
        for (k, e) in self.elements.iter().enumerate() {
            if keep[k] {
                map[k] = elements.len();
                elements.push(e.clone());
            }
        }
        let (signal_offset, state_offset) = layout(&elements);
        let mut ok = true;
        for e in &mut elements {
            e.element.remap_inputs(&mut |r| {
                let new = map[r.element.0];
                if new == usize::MAX {
                    ok = false;
                    return;
                }
                r.element = ElementId(new);
                r.slot = signal_offset[new] + r.index;
            });
        }
        ok.then(|| System {
            elements,
            signal_offset,
            state_offset,
            ..self.clone()
        })
    }

    /// [`Self::subset`] restricted further for one Jacobian probe class: only the markers
    /// of the kept elements are kept (renumbered), and an evaluation computes the
    /// kinematics and state rates of only the bodies those markers are fixed to and of
    /// `bodies` (the probed ones). The rows of the other bodies are left untouched in `dy`:
    /// they do not depend on the probed states, and the Jacobian does not read them.
    pub fn restricted(&self, keep: &[bool], bodies: &[usize]) -> Option<System> {
        let mut sub = self.subset(keep)?;
        let mut map = vec![usize::MAX; sub.markers.len()];
        let (mut markers, mut motions) = (Vec::new(), Vec::new());
        for e in &mut sub.elements {
            for m in [&mut e.i, &mut e.j] {
                if map[m.0] == usize::MAX {
                    map[m.0] = markers.len();
                    markers.push(sub.markers[m.0].clone());
                    motions.push(sub.motions[m.0].clone());
                }
                *m = MarkerId(map[m.0]);
            }
        }
        let mut active: Vec<usize> = markers
            .iter()
            .filter_map(|m| m.body.map(|b| b.0))
            .chain(bodies.iter().copied().filter(|&b| b < sub.bodies.len()))
            .collect();
        active.sort_unstable();
        active.dedup();
        sub.markers = markers;
        sub.motions = motions;
        sub.active = active;
        Some(sub)
    }

    /// Replace the prescribed motion of a moving ground marker.
    pub fn set_ground_motion(&mut self, marker: MarkerId, motion: GroundMotion) {
        self.motions[marker.0] = Some(motion);
    }
}

/// How the probed bodies moved since the kinematics a workspace holds
/// ([`System::evaluate_elements_moved`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Moved {
    /// Only their velocities changed: the poses are kept.
    Velocities,
    /// Their positions and velocities changed, not their orientations.
    Translation,
    /// Anything changed.
    Any,
}

/// State of `marker` from its body's state in `bodies` and its prescribed motion, in place.
#[inline(always)]
fn marker_state(
    t: f64,
    marker: &Marker,
    motion: Option<&GroundMotion>,
    bodies: &[BodyState],
    s: &mut MarkerState,
) {
    marker.write_state(marker.body.map(|b| &bodies[b.0]), s);
    if let Some(mo) = motion {
        s.position += mo.direction * mo.displacement.value(t);
        s.velocity += mo.direction * mo.displacement.rate(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::{BumpStop, Bushing, FrictionSurface, NormalLoad, SignalRef};
    use crate::friction::FrictionLaw;

    fn block() -> (System, ElementId) {
        let mut b = SystemBuilder::new("block");
        let body = b.add_body(RigidBody::new(
            "block",
            10.0,
            [1.0, 1.0, 1.0],
            Vec3::new(0.0, 0.0, 0.0),
        ));
        let mi = b
            .add_marker(Some(body), Vec3::zeros(), Vec3::z(), None)
            .unwrap();
        let mg = b.add_marker(None, Vec3::zeros(), Vec3::z(), None).unwrap();
        // friction first in the file: assembly must move its normal-load source before it
        b.add_element(
            "friction",
            mi,
            mg,
            Element::FrictionSurface(FrictionSurface {
                law: FrictionLaw { mu: 0.3, chi: 1e6 },
                normal: NormalLoad::Element {
                    source: SignalRef::primary(ElementId(1)),
                    scale: 1.0,
                },
            }),
        );
        b.add_element(
            "floor",
            mi,
            mg,
            Element::BumpStop(BumpStop::new(1e7, 0.0, 0.0)),
        );
        let s = b.build().unwrap();
        let floor = s.element_id("floor").unwrap();
        (s, floor)
    }

    /// Catches an evaluation order that lets a friction surface read a stale normal load.
    #[test]
    fn dependencies_are_evaluated_first() {
        let (s, floor) = block();
        assert_eq!(floor, ElementId(0));
        let f = s.element_id("friction").unwrap();
        assert_eq!(s.elements[f.0].element.inputs()[0].element, floor);
    }

    /// Catches a cycle of normal-load dependencies being accepted.
    #[test]
    fn cycles_are_rejected() {
        let mut b = SystemBuilder::new("cycle");
        let body = b.add_body(RigidBody::new("b", 1.0, [1.0, 1.0, 1.0], Vec3::zeros()));
        let mi = b
            .add_marker(Some(body), Vec3::zeros(), Vec3::z(), None)
            .unwrap();
        let mg = b.add_marker(None, Vec3::zeros(), Vec3::z(), None).unwrap();
        let law = FrictionLaw { mu: 0.3, chi: 1e6 };
        b.add_element(
            "a",
            mi,
            mg,
            Element::FrictionSurface(FrictionSurface {
                law,
                normal: NormalLoad::Element {
                    source: SignalRef::primary(ElementId(1)),
                    scale: 1.0,
                },
            }),
        );
        b.add_element(
            "b",
            mi,
            mg,
            Element::FrictionSurface(FrictionSurface {
                law,
                normal: NormalLoad::Element {
                    source: SignalRef::primary(ElementId(0)),
                    scale: 1.0,
                },
            }),
        );
        assert!(matches!(b.build(), Err(AssemblyError::Cycle(_))));
    }

    /// Catches an element load that is not applied equal and opposite (momentum leak):
    /// two bodies joined by a bushing, no gravity: Σ m·a = 0 and Σ moments = 0.
    #[test]
    fn internal_forces_conserve_momentum() {
        let mut b = SystemBuilder::new("pair");
        b.gravity(Vec3::zeros());
        let a = b.add_body(RigidBody::new(
            "a",
            2.0,
            [1.0, 2.0, 2.5],
            Vec3::new(0.0, 0.0, 0.0),
        ));
        let c = b.add_body(RigidBody::new(
            "c",
            3.0,
            [1.5, 1.0, 2.0],
            Vec3::new(1.0, 0.5, 0.0),
        ));
        let ma = b
            .add_marker(Some(a), Vec3::new(0.5, 0.2, 0.1), Vec3::z(), None)
            .unwrap();
        let mc = b
            .add_marker(Some(c), Vec3::new(0.5, 0.2, 0.1), Vec3::z(), None)
            .unwrap();
        b.add_element(
            "bush",
            ma,
            mc,
            Element::Bushing(Bushing {
                stiffness: Vec3::new(1e4, 2e4, 3e4),
                damping: Vec3::new(10.0, 20.0, 30.0),
                rot_stiffness: Vec3::new(100.0, 200.0, 300.0),
                rot_damping: Vec3::new(1.0, 1.0, 1.0),
                preload: Vec3::zeros(),
            }),
        );
        let s = b.build().unwrap();
        let mut y = s.initial_state();
        // displace and spin body a
        y[0] = 0.01;
        y[1] = -0.02;
        y[3] = 0.03;
        y[5] = -0.02;
        let ua = s.u_index(BodyId(0));
        y[ua + 3] = 0.5;
        y[ua + 1] = 0.2;
        let mut ws = Workspace::new(&s);
        let mut dy = vec![0.0; s.n_states()];
        s.rhs_into(0.0, &y, &mut ws, &mut dy);
        let mut p = Vec3::zeros();
        let mut l = Vec3::zeros();
        for k in 0..2 {
            let bs = s.body_state(&y, BodyId(k));
            let ui = s.u_index(BodyId(k));
            let acc = Vec3::new(dy[ui], dy[ui + 1], dy[ui + 2]);
            let m = s.bodies[k].mass;
            p += m * acc;
            l += bs.position.cross(&ws.force[k]) + ws.torque[k];
        }
        assert!(p.norm() < 1e-9, "net force {p}");
        assert!(l.norm() < 1e-9, "net moment {l}");
    }
}
