//! Ferrari's method (1540, as in Abramowitz & Stegun 3.8.3): depress the quartic, solve the
//! resolvent cubic, split into two quadratics. The depression `x = y − a/4` and the resolvent
//! lose digits when the roots are small compared with the coefficients — the failure the thesis
//! reports for roots of 1e-4..1e-6 s (§3.4.4).

use super::RootSet;
use super::cubic::largest_cubic_root;
use super::depressed::{biquadratic, depress};
use super::quadratic::quadratic_roots;

/// Real roots of `x⁴ + a x³ + b x² + c x + d` by Ferrari's method.
pub fn ferrari(a: f64, b: f64, c: f64, d: f64) -> RootSet {
    let (p, q, r) = depress(a, b, c, d);
    let shift = -a / 4.0;
    let mut out = RootSet::default();
    if q.abs() <= 1e-14 * (p.abs() + r.abs().sqrt() + 1e-300) {
        // Biquadratic: y⁴ + p y² + r = 0.
        return biquadratic(p, r, shift);
    }
    // Resolvent 8m³ + 8p m² + (2p² − 8r) m − q² = 0, monic: m³ + p m² + (p²/4 − r) m − q²/8.
    let m = largest_cubic_root(p, p * p / 4.0 - r, -q * q / 8.0);
    let s = (2.0 * m).max(0.0).sqrt();
    if s == 0.0 {
        return out;
    }
    let half = p / 2.0 + m;
    let t = q / (2.0 * s);
    // y² + s y + (half − t) = 0 and y² − s y + (half + t) = 0.
    for (bb, cc) in [(s, half - t), (-s, half + t)] {
        let (y, ny) = quadratic_roots(1.0, bb, cc);
        for &yk in &y[..ny] {
            out.push(yk + shift);
        }
    }
    out.sort();
    out
}
