//! The "none" tangential slot: smooth spheres.

use crate::{Effective, TangentialLaw};
use tamis_core::DVec3;

/// No tangential force (smooth spheres, e_t = −1 in (3.6)). Zero-sized with `History = ()` and
/// `NEEDS_ROTATION = false`: [`crate::PairLaw`] skips the tangential kinematics altogether.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Frictionless;

impl TangentialLaw for Frictionless {
    type History = ();
    const HAS_HISTORY: bool = false;
    const NAME: &'static str = "frictionless";
    const NEEDS_ROTATION: bool = false;

    #[inline(always)]
    fn force(&self, _: f64, _: DVec3, _: DVec3, _: f64, _: &Effective, _: &mut ()) -> DVec3 {
        DVec3::ZERO
    }

    fn swapped(_history: ()) {}
}
