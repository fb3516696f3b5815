//! Conventions on which DEM codes differ while implementing the same laws. tamis defaults to
//! the thesis's; the alternatives reproduce a peer exactly (`docs/peers.md`, "Physics").

use serde::{Deserialize, Serialize};

/// Lever arm from a sphere's centre to the contact point, used in the relative velocity at the
/// contact point and in the torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LeverArm {
    /// The sphere's radius R_i, as in the thesis's (3.2) and torque (3.19).
    #[default]
    Radius,
    /// R_i − δ/2, the distance to the middle of the overlap (LIGGGHTS 3.8
    /// `surface_model_default.h`, LAMMPS `pair granular`).
    ContactPoint,
}

impl LeverArm {
    /// Lever arm, m, of a sphere of radius `radius` (m) at overlap `overlap` (m); a plane
    /// (radius 0) keeps 0.
    #[inline]
    pub fn arm(self, radius: f64, overlap: f64) -> f64 {
        match self {
            Self::Radius => radius,
            Self::ContactPoint if radius > 0.0 => radius - 0.5 * overlap,
            Self::ContactPoint => 0.0,
        }
    }
}

/// How a tangential spring (Cundall–Strack, (3.39)) follows the tangent plane as the contact
/// normal turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpringRotation {
    /// Rotate the spring into the new tangent plane keeping its length, so that a rolling or
    /// orbiting contact neither loses nor gains stored tangential force.
    #[default]
    Rotate,
    /// Drop the spring's normal component without rescaling (LIGGGHTS 3.8
    /// `tangential_model_history.h`, LAMMPS `pair gran/hooke/history`): the spring shortens by
    /// a factor cos θ when the normal turns by θ in one step.
    Project,
}

/// The set of conventions of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conventions {
    /// Lever arm to the contact point.
    #[serde(default)]
    pub lever_arm: LeverArm,
    /// Tangential spring rotation.
    #[serde(default)]
    pub spring: SpringRotation,
}

impl Conventions {
    /// The thesis's conventions (tamis's default).
    pub const THESIS: Self = Self {
        lever_arm: LeverArm::Radius,
        spring: SpringRotation::Rotate,
    };

    /// LIGGGHTS 3.8's conventions (`pair gran model hooke/stiffness tangential history`).
    pub const LIGGGHTS: Self = Self {
        lever_arm: LeverArm::ContactPoint,
        spring: SpringRotation::Project,
    };
}
