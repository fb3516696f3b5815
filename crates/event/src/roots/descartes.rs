//! Descartes' method (1637): factor the depressed quartic `y⁴ + p y² + q y + r` as
//! `(y² + k y + l)(y² − k y + n)` where `u = k²` is a positive root of the resolvent
//! `u³ + 2p u² + (p² − 4r) u − q² = 0`. Same depression as Ferrari, hence the same loss of
//! digits for small roots.

use super::RootSet;
use super::cubic::largest_cubic_root;
use super::depressed::{biquadratic, depress};
use super::quadratic::quadratic_roots;

/// Real roots of `x⁴ + a x³ + b x² + c x + d` by Descartes' factorisation.
pub fn descartes(a: f64, b: f64, c: f64, d: f64) -> RootSet {
    let (p, q, r) = depress(a, b, c, d);
    let shift = -a / 4.0;
    let mut out = RootSet::default();
    let u = largest_cubic_root(2.0 * p, p * p - 4.0 * r, -q * q);
    if u <= 0.0 {
        // q ≈ 0: biquadratic.
        return biquadratic(p, r, shift);
    }
    let k = u.sqrt();
    let l = 0.5 * (p + u - q / k);
    let n = 0.5 * (p + u + q / k);
    for (bb, cc) in [(k, l), (-k, n)] {
        let (y, ny) = quadratic_roots(1.0, bb, cc);
        for &yk in &y[..ny] {
            out.push(yk + shift);
        }
    }
    out.sort();
    out
}
