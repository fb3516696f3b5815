//! The inelastic hard-sphere collision operator (Lominé 2007 §3.4.2, eqs. (3.1)–(3.10)).
//!
//! With `n = (r_i − r_j)/|r_i − r_j|` (3.1), the contact-point relative velocity (3.2) is
//! `V_r = V_i − V_j − (R_i ω_i + R_j ω_j) × n`, split into `V^n = (V_r·n) n` (3.3) and
//! `V^t = V_r − V^n` (3.4). The impulse (3.9) is
//! `J = −m_ij (1 + e_n) V^n − m_ij (2/7)(1 + e_t) V^t` with `m_ij⁻¹ = m_i⁻¹ + m_j⁻¹`, and
//! (3.10) gives `V'_i = V_i + J/m_i`, `V'_j = V_j − J/m_j`,
//! `ω'_{i,j} = ω_{i,j} + (2 R/(7 I)) m_ij (1 + e_t) (n × V^t)` — with the `n ×` that the thesis's
//! printed w' lines drop (see docs/thesis.md, "(3.10) n ×"). A fixed bed sphere has infinite
//! mass: `m_ij = m_i`.
//!
//! Without rotation (the thesis's production rule; see docs/thesis.md, "ED rotation and e_t")
//! only the normal part acts: `e_t = −1`, `ω ≡ 0`. The choice is a const generic, so the
//! rotation-free kernel carries no tangential arithmetic.

use glam::DVec3;

/// Restitution coefficients of one collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restitution {
    /// Normal restitution e_n ∈ [0, 1] (3.5).
    pub normal: f64,
    /// Tangential restitution e_t ∈ [−1, 1] (3.6); −1 is a smooth contact.
    pub tangential: f64,
}

/// One side of a collision: velocity, angular velocity, mass, radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// Velocity, m/s.
    pub vel: DVec3,
    /// Angular velocity, rad/s (ignored without rotation).
    pub omega: DVec3,
    /// Mass, kg.
    pub mass: f64,
    /// Radius, m.
    pub radius: f64,
}

/// Applies (3.10) to a pair of mobile spheres; `n` is the unit normal from j to i. Returns the
/// updated sides. With `ROT = false` the angular velocities are returned unchanged.
#[inline]
pub fn collide_pair<const ROT: bool>(n: DVec3, i: Side, j: Side, e: Restitution) -> (Side, Side) {
    let m_ij = 1.0 / (1.0 / i.mass + 1.0 / j.mass);
    let v_ij = i.vel - j.vel;
    let (vn, vt) = if ROT {
        let vr = v_ij - (i.radius * i.omega + j.radius * j.omega).cross(n);
        let vn = vr.dot(n) * n;
        (vn, vr - vn)
    } else {
        (v_ij.dot(n) * n, DVec3::ZERO)
    };
    let mut jimp = -m_ij * (1.0 + e.normal) * vn;
    if ROT {
        jimp -= m_ij * (2.0 / 7.0) * (1.0 + e.tangential) * vt;
    }
    let mut a = i;
    let mut b = j;
    a.vel = i.vel + jimp / i.mass;
    b.vel = j.vel - jimp / j.mass;
    if ROT {
        let k = m_ij * (1.0 + e.tangential) * n.cross(vt) * (2.0 / 7.0);
        a.omega = i.omega + k * (i.radius / inertia(i));
        b.omega = j.omega + k * (j.radius / inertia(j));
    }
    (a, b)
}

/// Applies (3.10) against an immobile, infinite-mass sphere (a bed grain, a resting particle or
/// a plane); `n` is the unit normal from the obstacle to i.
#[inline]
pub fn collide_fixed<const ROT: bool>(n: DVec3, i: Side, e: Restitution) -> Side {
    let fixed = Side {
        vel: DVec3::ZERO,
        omega: DVec3::ZERO,
        mass: f64::INFINITY,
        radius: 0.0,
    };
    // m_ij = 1/(1/m_i + 0) = m_i exactly.
    collide_pair::<ROT>(n, i, fixed, e).0
}

#[inline]
fn inertia(s: Side) -> f64 {
    0.4 * s.mass * s.radius * s.radius
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(vel: DVec3, omega: DVec3, mass: f64, radius: f64) -> Side {
        Side {
            vel,
            omega,
            mass,
            radius,
        }
    }

    #[test]
    fn head_on_normal_restitution() {
        let e = Restitution {
            normal: 0.5,
            tangential: -1.0,
        };
        let n = DVec3::X;
        let (a, b) = collide_pair::<false>(
            n,
            side(DVec3::new(-1.0, 0.3, 0.0), DVec3::ZERO, 1.0, 1.0),
            side(DVec3::new(1.0, 0.0, 0.0), DVec3::ZERO, 1.0, 1.0),
            e,
        );
        // Relative normal velocity −2 → +1; tangential unchanged; momentum conserved.
        assert!(((a.vel - b.vel).x - 1.0).abs() < 1e-15);
        assert_eq!(a.vel.y, 0.3);
        assert!((a.vel + b.vel - DVec3::new(0.0, 0.3, 0.0)).length() < 1e-15);
    }

    #[test]
    fn fixed_partner_reflects() {
        let e = Restitution {
            normal: 0.9,
            tangential: -1.0,
        };
        let a = collide_fixed::<false>(
            DVec3::Z,
            side(DVec3::new(0.2, 0.0, -2.0), DVec3::ZERO, 3.0, 1.0),
            e,
        );
        assert!((a.vel.z - 1.8).abs() < 1e-15);
        assert_eq!(a.vel.x, 0.2);
    }

    #[test]
    fn rough_contact_reverses_slip_and_keeps_angular_momentum() {
        let e = Restitution {
            normal: 0.7,
            tangential: 0.4,
        };
        let n = DVec3::new(0.3, -0.4, 0.866).normalize();
        let i = side(
            DVec3::new(0.1, 0.5, -1.0),
            DVec3::new(3.0, -1.0, 2.0),
            2.0,
            0.5,
        );
        let j = side(
            DVec3::new(-0.4, 0.2, 0.3),
            DVec3::new(-1.0, 0.5, 4.0),
            5.0,
            0.8,
        );
        let (a, b) = collide_pair::<true>(n, i, j, e);
        let vr =
            |i: Side, j: Side| i.vel - j.vel - (i.radius * i.omega + j.radius * j.omega).cross(n);
        let before = vr(i, j);
        let after = vr(a, b);
        let tb = before - before.dot(n) * n;
        let ta = after - after.dot(n) * n;
        assert!((ta + e.tangential * tb).length() < 1e-13, "{ta} {tb}");
        assert!((after.dot(n) + e.normal * before.dot(n)).abs() < 1e-13);
        // Angular momentum about the contact point c: r_i − c = R_i n, r_j − c = −R_j n.
        let l = |i: Side, j: Side| {
            i.mass * (i.radius * n).cross(i.vel)
                + j.mass * (-j.radius * n).cross(j.vel)
                + inertia(i) * i.omega
                + inertia(j) * j.omega
        };
        assert!((l(a, b) - l(i, j)).length() < 1e-13);
        let p = |i: Side, j: Side| i.mass * i.vel + j.mass * j.vel;
        assert!((p(a, b) - p(i, j)).length() < 1e-13);
    }
}
