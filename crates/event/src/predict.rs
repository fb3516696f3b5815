//! Contact and crossing times under gravity (thesis §3.4.4).
//!
//! - Moving–moving: both spheres feel the same gravity, so their relative motion is straight
//!   and `|r_ij + v_ij τ|² = σ²` is the quadratic (3.12). Partners carry their own local times;
//!   [`flight`] brings one to the other's time with `r_j(t_i) = r_j(t_j) + (t_i − t_j) v_j +
//!   ½ (t_i − t_j)² a` (the printed (3.12) drops the `(t_i − t_j)` factor on `v_j`; see
//!   docs/thesis.md, "(3.12) flight of j").
//! - Moving–fixed: `|r + v τ + ½ a τ²|² = σ²` is the quartic (3.13); in monic form its linear
//!   coefficient is `8 (r·v)/a²` (the printed "8 (t_e − t_i)" is a misprint for 8τ; see
//!   docs/thesis.md, "(3.13) linear term").
//! - Moving–plane, exit floor and cell faces: quadratics in τ solved in cancellation-free form.
//!
//! Every contact time obeys the overlap-and-approach rule (Bannerman et al. 2014): the earliest
//! τ ≥ 0 at which the gap function is ≤ 0 and decreasing. A receding pair never collides.

use glam::DVec3;

use crate::roots::RootMethod;
use crate::roots::poly::gap_c0;

/// Position and velocity after a free flight of duration `dt` under acceleration `a`.
#[inline]
pub fn flight(pos: DVec3, vel: DVec3, a: DVec3, dt: f64) -> (DVec3, DVec3) {
    (pos + dt * vel + (0.5 * dt * dt) * a, vel + dt * a)
}

/// Coefficients (ascending) of the moving–fixed gap function
/// `f(τ) = |r + v τ + ½ a τ²|² − σ²` (3.13, un-normalised).
#[inline]
pub fn quartic_coefficients(r: DVec3, v: DVec3, a: DVec3, sigma: f64) -> [f64; 5] {
    [
        gap_c0(r.to_array(), sigma),
        2.0 * r.dot(v),
        v.length_squared() + a.dot(r),
        a.dot(v),
        0.25 * a.length_squared(),
    ]
}

/// Earliest contact time of two spheres in straight relative motion (3.12): relative position
/// `r` (i − j), relative velocity `v`, contact distance `sigma`. `None` when they never touch
/// while approaching.
#[inline]
pub fn pair_contact(r: DVec3, v: DVec3, sigma: f64) -> Option<f64> {
    let a = v.length_squared();
    let b = 2.0 * r.dot(v);
    if b >= 0.0 || a == 0.0 {
        // Receding or at rest relative to each other (f' ≥ 0 for all τ ≥ 0).
        return None;
    }
    let c = gap_c0(r.to_array(), sigma);
    if c <= 0.0 {
        return Some(0.0);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    // Smaller root 2c/(−b + √Δ): no cancellation since b < 0.
    Some(2.0 * c / (-b + disc.sqrt()))
}

/// Earliest contact time of a moving sphere (relative position `r` to the fixed centre,
/// velocity `v`, acceleration `a`) with an immobile one, by the quartic (3.13) and `method`.
#[inline]
pub fn fixed_contact(r: DVec3, v: DVec3, a: DVec3, sigma: f64, method: RootMethod) -> Option<f64> {
    fixed_contact_within(r, v, a, sigma, method, f64::INFINITY)
}

/// [`fixed_contact`] restricted to `τ ≤ horizon`. A cheap bound rejects spheres the particle
/// cannot reach in time: `|r(τ)| ≥ |r| − |v| τ − ½ |a| τ²`.
#[inline]
pub fn fixed_contact_within(
    r: DVec3,
    v: DVec3,
    a: DVec3,
    sigma: f64,
    method: RootMethod,
    horizon: f64,
) -> Option<f64> {
    if horizon.is_finite() {
        let reach = v.length() * horizon + 0.5 * a.length() * horizon * horizon;
        if r.length() - sigma > reach * (1.0 + 1e-9) {
            return None;
        }
    }
    if a == DVec3::ZERO {
        return pair_contact(r, v, sigma).filter(|&t| t <= horizon * (1.0 + 1e-9));
    }
    let c = quartic_coefficients(r, v, a, sigma);
    method.earliest_contact_within(&c, horizon)
}

/// The descending root of `h + v τ − ½ g τ² = 0` (the time a body at height `h` above a level,
/// rising at `v`, falls back through it), `h ≥ 0`. Clamped at 0 when `h < 0` and `v ≤ 0`.
#[inline]
pub fn fall_time(h: f64, v: f64, g: f64) -> f64 {
    let s = (v * v + 2.0 * g * h).max(0.0).sqrt();
    if v > 0.0 {
        (v + s) / g
    } else if s - v > 0.0 {
        (2.0 * h / (s - v)).max(0.0)
    } else {
        0.0
    }
}

/// Contact time with a horizontal plane: `h = z − r − z_plane`, vertical velocity `v`, gravity
/// `g > 0`. Overlap-and-approach: touching and moving down (or at its apex) collides at once; a
/// sphere that overlaps while rising collides at its apex if still overlapping there.
#[inline]
pub fn plane_contact(h: f64, v: f64, g: f64) -> f64 {
    if v <= 0.0 {
        if h <= 0.0 {
            return 0.0;
        }
        return fall_time(h, v, g);
    }
    let apex = v / g;
    if h + 0.5 * v * apex <= 0.0 {
        return apex;
    }
    fall_time(h, v, g)
}

/// Time until a body at `z` with vertical velocity `v` rises through the level `hi > z`
/// (`None` if its apex stays at or below it: a face exactly at the apex is touched, not crossed).
#[inline]
pub fn rise_time(gap: f64, v: f64, g: f64) -> Option<f64> {
    if v <= 0.0 {
        return None;
    }
    let gap = gap.max(0.0);
    let disc = v * v - 2.0 * g * gap;
    if disc <= 0.0 {
        return None;
    }
    Some(2.0 * gap / (v + disc.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: DVec3 = DVec3::new(0.0, 0.0, -9.81);

    #[test]
    fn pair_head_on_and_miss() {
        let t = pair_contact(DVec3::new(3.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, 0.0), 1.0).unwrap();
        assert!((t - 2.0).abs() < 1e-15);
        assert!(pair_contact(DVec3::new(3.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0), 1.0).is_none());
        assert!(pair_contact(DVec3::new(3.0, 1.5, 0.0), DVec3::new(-1.0, 0.0, 0.0), 1.0).is_none());
    }

    #[test]
    fn apex_bounce_next_hit_after_two_v_over_g() {
        // A sphere resting on the apex of a fixed sphere, leaving upwards at v.
        let sigma = 0.01;
        for v in [1.0, 1e-2, 1e-4] {
            let r = DVec3::new(0.0, 0.0, sigma);
            let t =
                fixed_contact(r, DVec3::new(0.0, 0.0, v), G, sigma, RootMethod::Isolate).unwrap();
            let want = 2.0 * v / 9.81;
            assert!(((t - want) / want).abs() < 1e-9, "v={v} t={t}");
        }
    }

    #[test]
    fn plane_and_faces() {
        // Dropped from h = 0.5 at rest: sqrt(2h/g).
        let t = plane_contact(0.5, 0.0, 9.81);
        assert!((t - (1.0f64 / 9.81).sqrt()).abs() < 1e-15);
        // Just bounced (h = 0) upwards at 2 m/s: next contact at 2v/g.
        assert!((plane_contact(0.0, 2.0, 9.81) - 4.0 / 9.81).abs() < 1e-15);
        // Overlapping, approaching: now.
        assert_eq!(plane_contact(-1e-15, -1.0, 9.81), 0.0);
        // A face exactly at the apex is not crossed.
        let v: f64 = 1.0;
        let apex = v * v / (2.0 * 9.81);
        assert!(rise_time(apex, v, 9.81).is_none());
        assert!(rise_time(apex * 0.999, v, 9.81).is_some());
    }
}
