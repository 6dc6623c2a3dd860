//! Force elements: one small type per file behind the [`ForceElement`] trait.
//!
//! Every element acts between two markers, `i` (on the body it pushes) and `j` (its
//! reference: another body or the ground). It returns a force and a couple acting on
//! `i`'s body at a world point; `j`'s body receives the opposite force and couple at the
//! same point, so every element satisfies action = reaction exactly.
//!
//! Elements are pure functions of the marker states (and of the *signals* of elements
//! evaluated before them, which is how a friction surface gets its normal load from a
//! bump stop). They take `&self`, never allocate and keep no hidden state.

mod applied_force;
mod axlebox_lenoir;
mod bump_stop;
mod bushing;
mod centre_bowl;
mod coupling;
mod friction_spring;
mod friction_surface;
mod joint;
pub mod spec;
mod table_spring;
pub mod wheel_rail;

pub use applied_force::{AppliedForce, AppliedForceSpec, AppliedForceType};
pub use axlebox_lenoir::{
    AxleboxLenoir, AxleboxLenoirOutput, AxleboxLenoirSpec, AxleboxLenoirType,
};
pub use bump_stop::{BumpStop, BumpStopSpec, BumpStopType};
pub use bushing::{Bushing, BushingSpec, BushingType};
pub use centre_bowl::{
    plate_quadrature, CentreBowl, CentreBowlOutput, CentreBowlSpec, CentreBowlType, PlateMoments,
    PlatePoint, PlateQuadrature,
};
pub use coupling::{Coupling, CouplingSpec, CouplingType};
pub use friction_spring::{FrictionSpring, FrictionSpringSpec, FrictionSpringType};
pub use friction_surface::{FrictionSurface, FrictionSurfaceSpec, FrictionSurfaceType, NormalLoad};
pub use joint::{Joint, JointKind, JointKindSpec, JointSpec, JointType};
pub use table_spring::{TableSpring, TableSpringError, TableSpringSpec, TableSpringType};
pub use wheel_rail::{WheelRail, WheelRailSpec, WheelRailType};

use crate::bodies::MarkerState;
use crate::math::Vec3;

/// The registry of element kinds: ONE line per kind.
///
/// Each line names the enum variant, the element type, the model-file key of its array
/// of tables (`[[bushing]]`), the key of its named parameter sets (`[bushing_type.NAME]`),
/// and its schema and parameter-set types (which implement [`spec::ElementSpec`], beside
/// the element in its own file). The macro hands the list to `$callback`, which generates
/// the [`Element`] enum here and the model-file fields and the assembly loop in
/// [`crate::model`]. Adding a kind is one new file plus one line here.
#[macro_export]
#[doc(hidden)]
macro_rules! element_kinds {
    ($callback:ident) => {
        $callback! {
            Joint($crate::elements::Joint) joint, joint_type: $crate::elements::JointSpec, $crate::elements::JointType;
            Bushing($crate::elements::Bushing) bushing, bushing_type: $crate::elements::BushingSpec, $crate::elements::BushingType;
            BumpStop($crate::elements::BumpStop) bump_stop, bump_stop_type: $crate::elements::BumpStopSpec, $crate::elements::BumpStopType;
            CentreBowl($crate::elements::CentreBowl) centre_bowl, centre_bowl_type: $crate::elements::CentreBowlSpec, $crate::elements::CentreBowlType;
            TableSpring($crate::elements::TableSpring) table_spring, table_spring_type: $crate::elements::TableSpringSpec, $crate::elements::TableSpringType;
            FrictionSurface($crate::elements::FrictionSurface) friction_surface, friction_surface_type: $crate::elements::FrictionSurfaceSpec, $crate::elements::FrictionSurfaceType;
            FrictionSpring($crate::elements::FrictionSpring) friction_spring, friction_spring_type: $crate::elements::FrictionSpringSpec, $crate::elements::FrictionSpringType;
            Coupling($crate::elements::Coupling) coupling, coupling_type: $crate::elements::CouplingSpec, $crate::elements::CouplingType;
            AppliedForce($crate::elements::AppliedForce) applied_force, applied_force_type: $crate::elements::AppliedForceSpec, $crate::elements::AppliedForceType;
            AxleboxLenoir($crate::elements::AxleboxLenoir) axlebox_lenoir, axlebox_lenoir_type: $crate::elements::AxleboxLenoirSpec, $crate::elements::AxleboxLenoirType;
            WheelRail($crate::elements::WheelRail) wheel_rail, wheel_rail_type: $crate::elements::WheelRailSpec, $crate::elements::WheelRailType;
        }
    };
}

/// Index of an element in a [`crate::system::System`] (in evaluation order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ElementId(pub usize);

/// A reference to one output signal of another element (e.g. the normal force of the bump
/// stop that loads a friction surface). Assembly orders the source first and resolves
/// `slot`, the signal's place in the workspace's signal vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SignalRef {
    /// The element producing the signal.
    pub element: ElementId,
    /// Which of its signals ([`ForceElement::signal_names`]; 0 is the primary one).
    pub index: usize,
    /// Resolved slot in the signal vector (set by [`crate::system::SystemBuilder::build`]).
    pub slot: usize,
}

impl SignalRef {
    /// The primary signal (index 0) of `element`.
    pub fn primary(element: ElementId) -> Self {
        Self {
            element,
            index: 0,
            slot: usize::MAX,
        }
    }
}

/// What an element sees: time, its two markers, earlier signals and its own states.
#[derive(Debug, Clone, Copy)]
pub struct ElementInput<'a> {
    /// Time [s].
    pub t: f64,
    /// State of marker `i` (the body the element force acts on).
    pub i: &'a MarkerState,
    /// State of marker `j` (the reference; receives the reaction).
    pub j: &'a MarkerState,
    /// Signals of the elements evaluated before this one, indexed by [`SignalRef::slot`].
    pub signals: &'a [f64],
    /// The element's internal states ([`ForceElement::state_names`]; empty for most).
    pub states: &'a [f64],
    /// The track and the vehicle's track frame (runs on track only).
    pub track: Option<crate::track::run::TrackView<'a>>,
}

impl<'a> ElementInput<'a> {
    /// Input without internal states.
    pub fn new(t: f64, i: &'a MarkerState, j: &'a MarkerState, signals: &'a [f64]) -> Self {
        Self {
            t,
            i,
            j,
            signals,
            states: &[],
            track: None,
        }
    }
}

/// Where an element writes what goes beyond its loads: its secondary signals and the
/// time derivatives of its internal states (both sized by the system, allocation-free).
#[derive(Debug)]
pub struct ElementSinks<'a> {
    /// Signals 1.. of [`ForceElement::signal_names`] (signal 0 is `ElementOutput::signal`).
    pub signals: &'a mut [f64],
    /// Time derivatives of the internal states.
    pub state_rates: &'a mut [f64],
}

/// What an element produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementOutput {
    /// Force on marker `i`'s body, world axes [N]. Marker `j`'s body gets −force.
    pub force: Vec3,
    /// Couple on marker `i`'s body, world axes [N·m]. Marker `j`'s body gets −torque.
    pub torque: Vec3,
    /// World point where `force` (and its reaction) acts [m].
    pub point: Vec3,
    /// The element's primary signal (name: `signal_names()[0]`), by convention the force on
    /// `i` along marker `j`'s z axis (a contact's normal force).
    pub signal: f64,
    /// Power dissipated [W] (≥ 0 for dampers and friction; negative for work put in
    /// by applied forces).
    pub power_loss: f64,
    /// Potential energy stored in the element [J].
    pub energy: f64,
}

impl Default for ElementOutput {
    fn default() -> Self {
        Self {
            force: Vec3::zeros(),
            torque: Vec3::zeros(),
            point: Vec3::zeros(),
            signal: 0.0,
            power_loss: 0.0,
            energy: 0.0,
        }
    }
}

impl ElementOutput {
    /// True when every number is finite (a blown-up element is reported by name).
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.force.iter().all(|v| v.is_finite())
            && self.torque.iter().all(|v| v.is_finite())
            && self.point.iter().all(|v| v.is_finite())
            && self.signal.is_finite()
            && self.power_loss.is_finite()
            && self.energy.is_finite()
    }
}

/// The force-element interface: loads from the marker states (and the element's own states).
pub trait ForceElement {
    /// Loads on marker `i`'s body (reaction on `j`'s), primary signal, dissipated power, energy.
    fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput;

    /// [`Self::evaluate`] that also writes the secondary signals and the state derivatives.
    /// Elements without either keep the default.
    #[inline]
    fn evaluate_into(
        &self,
        input: &ElementInput<'_>,
        _sinks: &mut ElementSinks<'_>,
    ) -> ElementOutput {
        self.evaluate(input)
    }

    /// Names of the output signals; index 0 is the primary one (`ElementOutput::signal`).
    fn signal_names(&self) -> &'static [&'static str] {
        &["force_z"]
    }

    /// Names of the internal states the element integrates with the bodies (none by default).
    fn state_names(&self) -> &'static [&'static str] {
        &[]
    }

    /// Initial values of the internal states (zero by default).
    fn initial_states(&self, out: &mut [f64]) {
        out.fill(0.0);
    }

    /// Signals of other elements this one reads (assembly evaluates them first).
    fn inputs(&self) -> Vec<SignalRef> {
        Vec::new()
    }

    /// Rewrite the signal references (assembly reorders elements and assigns slots).
    fn remap_inputs(&mut self, _f: &mut dyn FnMut(&mut SignalRef)) {}

    /// Whether the loads are frame-indifferent: they depend on the two markers' relative
    /// motion only (and on signals that do), so a rigid displacement of both markers
    /// rotates and moves the loads with them and a rigid velocity field added to both
    /// changes nothing. No time, track or absolute position. The Jacobian then obtains
    /// the derivatives by one marker's body from those by the other's
    /// ([`crate::solver::jacobian`]); `test_util::check_objectivity` tests the claim.
    fn objective(&self) -> bool {
        false
    }
}

macro_rules! define_element_enum {
    ($($variant:ident($ty:ty) $field:ident, $tfield:ident: $spec:ty, $params:ty;)*) => {
        /// The closed set of element kinds (static dispatch, one contiguous list), generated
        /// from the registry [`element_kinds!`].
        // the wheel–rail contact is the largest kind (about 340 bytes); elements sit in one
        // contiguous list evaluated in place, so a box would add a pointer chase per
        // contact evaluation to save a few kB on a wagon's 60 elements
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, PartialEq)]
        pub enum Element {
            $(
                #[doc = concat!("`[[", stringify!($field), "]]`.")]
                $variant($ty),
            )*
        }

        impl Element {
            /// Kind name, as the model-file key (`bushing`, `bump_stop`, …).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Element::$variant(_) => stringify!($field),)*
                }
            }

            /// Every kind name, in registry order.
            pub const KINDS: &'static [&'static str] = &[$(stringify!($field)),*];
        }

        impl ForceElement for Element {
            #[inline]
            fn evaluate(&self, input: &ElementInput<'_>) -> ElementOutput {
                match self {
                    $(Element::$variant(e) => e.evaluate(input),)*
                }
            }
            #[inline]
            fn evaluate_into(&self, input: &ElementInput<'_>, sinks: &mut ElementSinks<'_>) -> ElementOutput {
                match self {
                    $(Element::$variant(e) => e.evaluate_into(input, sinks),)*
                }
            }
            fn signal_names(&self) -> &'static [&'static str] {
                match self {
                    $(Element::$variant(e) => e.signal_names(),)*
                }
            }
            fn state_names(&self) -> &'static [&'static str] {
                match self {
                    $(Element::$variant(e) => e.state_names(),)*
                }
            }
            fn initial_states(&self, out: &mut [f64]) {
                match self {
                    $(Element::$variant(e) => e.initial_states(out),)*
                }
            }
            fn inputs(&self) -> Vec<SignalRef> {
                match self {
                    $(Element::$variant(e) => e.inputs(),)*
                }
            }
            fn remap_inputs(&mut self, f: &mut dyn FnMut(&mut SignalRef)) {
                match self {
                    $(Element::$variant(e) => e.remap_inputs(f),)*
                }
            }
            fn objective(&self) -> bool {
                match self {
                    $(Element::$variant(e) => e.objective(),)*
                }
            }
        }
    };
}

element_kinds!(define_element_enum);

/// Relative kinematics of marker `i` seen from marker `j`, shared by several elements.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Relative {
    /// Displacement of i's origin from j's origin, in j axes [m].
    pub d: Vec3,
    /// Velocity of i's origin relative to the point of j's body coinciding with it, j axes.
    pub v: Vec3,
}

impl Relative {
    #[inline]
    pub fn of(i: &MarkerState, j: &MarkerState) -> Self {
        let dw = i.position - j.position;
        let vw = i.velocity - j.velocity_at(&i.position);
        let rt = j.axes.transpose();
        Self {
            d: rt * dw,
            v: rt * vw,
        }
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    //! Finite-difference energy checks shared by the element tests.
    use super::*;
    use crate::math::{rotation_from_cardan, Mat3};

    /// A marker state moving with constant velocity and angular velocity from a pose.
    pub fn moving_marker(p: Vec3, angles: Vec3, v: Vec3, w: Vec3, t: f64) -> MarkerState {
        let r0 = rotation_from_cardan(&angles);
        let wn = w.norm();
        let rot = if wn > 0.0 {
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(w), wn * t)
                .into_inner()
        } else {
            Mat3::identity()
        };
        MarkerState {
            position: p + v * t,
            axes: rot * r0,
            velocity: v,
            omega: w,
        }
    }

    /// Check power balance: power of the element loads on both markers' bodies equals
    /// −dE/dt − power_loss (central difference of the stored energy along the motion).
    pub fn check_power_balance(
        e: &Element,
        mi: [Vec3; 4],
        mj: [Vec3; 4],
        signals: &[f64],
        tol: f64,
    ) {
        let h = 1e-6;
        let at = |t: f64| {
            let i = moving_marker(mi[0], mi[1], mi[2], mi[3], t);
            let j = moving_marker(mj[0], mj[1], mj[2], mj[3], t);
            (i, j)
        };
        let eval = |t: f64| {
            let (i, j) = at(t);
            e.evaluate(&ElementInput::new(t, &i, &j, signals))
        };
        let (i0, j0) = at(0.0);
        let out = eval(0.0);
        let p_i = out.force.dot(&i0.velocity_at(&out.point)) + out.torque.dot(&i0.omega);
        let p_j = -out.force.dot(&j0.velocity_at(&out.point)) - out.torque.dot(&j0.omega);
        let de_dt = (eval(h).energy - eval(-h).energy) / (2.0 * h);
        let lhs = p_i + p_j;
        let rhs = -de_dt - out.power_loss;
        let scale = lhs
            .abs()
            .max(de_dt.abs())
            .max(out.power_loss.abs())
            .max(1e-9);
        assert!(
            (lhs - rhs).abs() <= tol * scale,
            "power balance: loads {lhs} vs -dE/dt - loss {rhs} (dE/dt {de_dt}, loss {})",
            out.power_loss
        );
    }
}
