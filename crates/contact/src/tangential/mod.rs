//! Tangential contact laws (Lominé 2007 §3.5.2, "Modélisation de la composante tangentielle"),
//! one file each. Every law keeps |F_t| ≤ μ |F_n| (the norm of (3.36)–(3.40), so an
//! attractive LSD force (3.27) still bounds friction by its magnitude).

/// Implements [`TangentialLaw`](crate::TangentialLaw) for a history-free law that needs
/// rotation, from its inherent `slip_force(&self, f_n, v_t) -> DVec3` (the force on i for the
/// normal force `f_n`, N, and the tangential velocity `v_t`, m/s).
macro_rules! history_free_law {
    ($law:ty, $name:literal) => {
        impl $crate::TangentialLaw for $law {
            type History = ();
            const HAS_HISTORY: bool = false;
            const NAME: &'static str = $name;
            const NEEDS_ROTATION: bool = true;

            #[inline]
            fn force(
                &self,
                f_n: f64,
                v_t: DVec3,
                _n: DVec3,
                _dt: f64,
                _e: &$crate::Effective,
                _h: &mut (),
            ) -> DVec3 {
                self.slip_force(f_n, v_t)
            }

            fn swapped(_history: ()) {}
        }
    };
}

mod coulomb;
mod cundall_strack;
mod frictionless;
mod haff_werner;
mod walton_braun;

pub use coulomb::Coulomb;
pub use cundall_strack::CundallStrack;
pub use frictionless::Frictionless;
pub use haff_werner::HaffWerner;
pub use walton_braun::{WaltonBraunTangential, WaltonBraunTangentialHistory};

use tamis_core::DVec3;

/// Scales `f` down onto the Coulomb disc |f| ≤ `cap` (returns `f` unchanged inside it).
#[inline]
pub(crate) fn cap_force(f: DVec3, cap: f64) -> DVec3 {
    let l2 = f.length_squared();
    if l2 > cap * cap {
        f * (cap / l2.sqrt())
    } else {
        f
    }
}

/// Rotates a history vector into the tangent plane of `n`, keeping its length.
#[inline]
pub(crate) fn into_plane(v: DVec3, n: DVec3) -> DVec3 {
    let p = v - v.dot(n) * n;
    let lp2 = p.length_squared();
    if lp2 > 0.0 {
        p * (v.length_squared() / lp2).sqrt()
    } else {
        DVec3::ZERO
    }
}
