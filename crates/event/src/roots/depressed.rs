//! The depressed quartic `y⁴ + p y² + q y + r` (x = y − a/4) that Ferrari, Descartes and the
//! factored method start from, and its biquadratic case `q = 0`.

use super::RootSet;
use super::quadratic::quadratic_roots;

/// `(p, q, r)` of the depressed form of `x⁴ + a x³ + b x² + c x + d` under `x = y − a/4`.
#[inline]
pub(crate) fn depress(a: f64, b: f64, c: f64, d: f64) -> (f64, f64, f64) {
    let a2 = a * a;
    let p = b - 3.0 * a2 / 8.0;
    let q = c - a * b / 2.0 + a2 * a / 8.0;
    let r = d - a * c / 4.0 + a2 * b / 16.0 - 3.0 * a2 * a2 / 256.0;
    (p, q, r)
}

/// Real roots `x = ±√z + shift` of the biquadratic `y⁴ + p y² + r = 0` (z = y² ≥ 0), ascending.
pub(crate) fn biquadratic(p: f64, r: f64, shift: f64) -> RootSet {
    let mut out = RootSet::default();
    let (z, nz) = quadratic_roots(1.0, p, r);
    for &zk in &z[..nz] {
        if zk >= 0.0 {
            let s = zk.sqrt();
            out.push(s + shift);
            out.push(-s + shift);
        }
    }
    out.sort();
    out
}
