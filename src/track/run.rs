//! A run on track: the track geometry, its irregularities, and the motion of the vehicle's
//! track frame along it. A [`crate::system::System`] that carries a `TrackRun` describes
//! its bodies relative to that moving frame (`docs/track.md` §4): the frame's inertial
//! terms enter the equations of motion, ground markers are fixed in the frame, and force
//! elements (the wheel–rail contact) see the frame and the rails through [`TrackView`].

use super::frame::{SpeedProfile, TrackFrameState};
use super::geometry::TrackGeometry;
use super::irregularity::{Irregularity, IrregularityProfile};
use crate::math::{Mat3, Vec3};

/// Track, irregularities and the speed of the vehicle's track frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackRun {
    /// Centre-line geometry (curvature and cant along s).
    pub geometry: TrackGeometry,
    /// Rail irregularities (`None`: perfect track).
    pub irregularities: Option<IrregularityProfile>,
    /// Distance of the frame origin at t = 0 [m].
    pub s0: f64,
    /// Speed of the frame along s.
    pub speed: SpeedProfile,
    /// Half the distance between the nominal contact points, for the rails' positions [m].
    pub rail_half_spacing: f64,
}

/// Position and velocity of one rail at a distance s: its lateral and vertical offset
/// from the nominal position (irregularity), track axes, and their rates for the frame speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RailOffset {
    /// Lateral offset, +y [m].
    pub lateral: f64,
    /// Vertical offset, +z [m].
    pub vertical: f64,
    /// Lateral velocity V·d(lateral)/ds [m/s].
    pub lateral_rate: f64,
    /// Vertical velocity V·d(vertical)/ds [m/s].
    pub vertical_rate: f64,
}

impl TrackRun {
    /// Perfect track at constant speed from s0.
    pub fn new(geometry: TrackGeometry, s0: f64, speed: SpeedProfile) -> Self {
        Self {
            geometry,
            irregularities: None,
            s0,
            speed,
            rail_half_spacing: 0.75,
        }
    }

    /// The vehicle's track frame at time t.
    pub fn frame(&self, t: f64) -> TrackFrameState {
        TrackFrameState::at_time(&self.geometry, self.s0, &self.speed, t)
    }

    /// The rails' offsets `[left, right]` at distance s for frame speed `speed`
    /// (alignment and gauge move them laterally, level and cross level vertically).
    pub fn rails(&self, s: f64, speed: f64) -> [RailOffset; 2] {
        let (v, d): (Irregularity, Irregularity) = match &self.irregularities {
            Some(p) => p.at(s),
            None => Default::default(),
        };
        let side = |sign: f64| RailOffset {
            lateral: v.alignment + sign * 0.5 * v.gauge,
            vertical: v.level + sign * 0.5 * v.cross_level,
            lateral_rate: speed * (d.alignment + sign * 0.5 * d.gauge),
            vertical_rate: speed * (d.level + sign * 0.5 * d.cross_level),
        };
        [side(1.0), side(-1.0)]
    }
}

/// What an element sees of the track at one evaluation: the run and the vehicle's frame.
#[derive(Debug, Clone, Copy)]
pub struct TrackView<'a> {
    /// The run (geometry, irregularities, speed).
    pub run: &'a TrackRun,
    /// The vehicle's track frame at the evaluation time.
    pub frame: &'a TrackFrameState,
}

/// The local track frame at a point of the vehicle, relative to the vehicle's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalTrack {
    /// The local frame itself (at its own s).
    pub state: TrackFrameState,
    /// Its origin in vehicle-frame coordinates [m].
    pub origin: Vec3,
    /// Rotation local → vehicle frame.
    pub rotation: Mat3,
}

impl TrackView<'_> {
    /// The local track frame under the point `r` (vehicle-frame coordinates): the centre
    /// line's foot point of r, found by two Newton steps on the tangential offset.
    pub fn local_at(&self, r: &Vec3) -> LocalTrack {
        let f = self.frame;
        let mut s = f.s + r.x;
        let mut local = self.local_frame(s);
        for _ in 0..2 {
            let rel = local.rotation.transpose() * (r - local.origin);
            if rel.x.abs() < 1e-9 {
                break;
            }
            s += rel.x;
            local = self.local_frame(s);
        }
        local
    }

    /// The local track frame at distance s, relative to the vehicle frame.
    pub fn local_frame(&self, s: f64) -> LocalTrack {
        let f = self.frame;
        let state = TrackFrameState::new(&self.run.geometry, s, f.speed, f.acceleration);
        let rt = f.rotation.transpose();
        LocalTrack {
            origin: rt * (state.position - f.position),
            rotation: rt * state.rotation,
            state,
        }
    }
}
