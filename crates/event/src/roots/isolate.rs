//! The default root method: isolate every real root between the polynomial's turning points
//! (themselves isolated recursively between the derivative's turning points) and converge on
//! each bracket with safeguarded Newton/bisection (`rtsafe`, Press et al. §9.4).
//!
//! No change of variables, no resolvent: the polynomial is only ever *evaluated*, so a root
//! near zero keeps the relative accuracy of the constant term (DynamO's approach, Bannerman et
//! al. 2014; compare the classical closed forms in the sibling modules).

use super::poly::{cauchy_bound, horner, horner_d};
use super::quadratic::quadratic_roots;

/// Finds the root of the polynomial `c` in `[lo, hi]`, given `f(lo)` and `f(hi)` of opposite
/// signs (or one of them zero), by Newton steps safeguarded with bisection.
pub fn bracket_root(c: &[f64], lo: f64, hi: f64, flo: f64, fhi: f64) -> f64 {
    bracket_root_tol(c, lo, hi, flo, fhi, 2.0 * f64::EPSILON)
}

/// [`bracket_root`] to a relative tolerance `rel` (turning points need far less than full
/// precision: an error δ in a turning point moves f there by ~f''δ²/2).
pub fn bracket_root_tol(c: &[f64], mut lo: f64, mut hi: f64, flo: f64, fhi: f64, rel: f64) -> f64 {
    if flo == 0.0 {
        return lo;
    }
    if fhi == 0.0 {
        return hi;
    }
    // Orient so that f(lo) < 0 < f(hi) in the bookkeeping below.
    let increasing = flo < 0.0;
    // Start from the secant point: good when the bracket is much wider than the root's scale.
    let mut x = lo - flo * (hi - lo) / (fhi - flo);
    if !(x > lo && x < hi) {
        x = 0.5 * (lo + hi);
    }
    for _ in 0..200 {
        let (f, df) = horner_d(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == increasing {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - f / df;
        let next = if df != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let step = (next - x).abs();
        x = next;
        if step <= rel * x.abs() || hi - lo <= rel * x.abs() {
            return x;
        }
        if !(lo < x && x < hi) {
            // Bracket collapsed to adjacent floats.
            return x;
        }
    }
    x
}

/// Real roots of the polynomial `c` (ascending coefficients, degree 1..=4) in `[lo, hi]`,
/// ascending, written into `out`; returns how many. Multiple roots are reported once when the
/// polynomial touches zero without a sign change only if it is exactly zero at a turning point.
pub fn real_roots_in(c: &[f64], lo: f64, hi: f64, out: &mut [f64; 4]) -> usize {
    let n = c.len() - 1;
    debug_assert!((1..=4).contains(&n));
    if n == 1 {
        if c[1] == 0.0 {
            return 0;
        }
        let x = -c[0] / c[1];
        if x >= lo && x <= hi {
            out[0] = x;
            return 1;
        }
        return 0;
    }
    if n == 2 {
        let (r, k) = quadratic_roots(c[2], c[1], c[0]);
        let mut m = 0;
        for &x in &r[..k] {
            if x >= lo && x <= hi {
                out[m] = x;
                m += 1;
            }
        }
        return m;
    }
    // Turning points: roots of the derivative.
    let mut d = [0.0; 4];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
    }
    let mut crit = [0.0; 4];
    let nc = real_roots_in(&d[..n], lo, hi, &mut crit);
    let mut m = 0;
    let mut a = lo;
    let mut fa = horner(c, a);
    if fa == 0.0 {
        out[m] = a;
        m += 1;
    }
    for k in 0..=nc {
        let b = if k < nc { crit[k] } else { hi };
        if b <= a && k < nc {
            continue;
        }
        let fb = horner(c, b);
        if fb == 0.0 {
            if m == 0 || out[m - 1] != b {
                out[m] = b;
                m += 1;
            }
        } else if fa != 0.0 && (fa < 0.0) != (fb < 0.0) {
            out[m] = bracket_root(c, a, b, fa, fb);
            m += 1;
        }
        a = b;
        fa = fb;
        if m == 4 {
            break;
        }
    }
    m
}

/// All real roots of the quartic `c` (ascending coefficients, `c[4] ≠ 0`), ascending.
pub fn quartic_real_roots(c: &[f64; 5]) -> ([f64; 4], usize) {
    let b = cauchy_bound(c);
    let mut out = [0.0; 4];
    let n = real_roots_in(c, -b, b, &mut out);
    (out, n)
}

/// The earliest `τ ≥ 0` at which the gap function `f` (ascending coefficients, degree 2..=4,
/// positive leading coefficient; `f < 0` means overlap) is non-positive **and** decreasing:
/// the overlap-and-approach rule of Bannerman, Strobl, Formella & Pöschel (2014). A pair that
/// overlaps but recedes at `τ = 0` waits for the next turning point; a receding pair that never
/// turns gives `None`.
///
/// `f` is split at its turning points in `[0, B]` (B the Cauchy bound) into monotone pieces;
/// on the first decreasing piece `[a, b]` with `f(b) ≤ 0` the answer is `a` if `f(a) ≤ 0`
/// (already touching), otherwise the bracketed root.
pub fn earliest_approach(c: &[f64]) -> Option<f64> {
    earliest_approach_within(c, f64::INFINITY)
}

/// [`earliest_approach`] restricted to `τ ≤ horizon` (contacts beyond it may be missed; the
/// engine re-predicts before then).
pub fn earliest_approach_within(c: &[f64], horizon: f64) -> Option<f64> {
    let n = c.len() - 1;
    let bound = cauchy_bound(c).min(horizon * (1.0 + 1e-9) + f64::MIN_POSITIVE);
    let mut d = [0.0; 4];
    for k in 1..=n {
        d[k - 1] = k as f64 * c[k];
    }
    let d = &d[..n];
    // Turning points of f' (roots of f''), so the roots of f' can be found lazily, in order,
    // one per monotone piece of f', stopping at the first piece of f that gives a contact.
    let mut dd = [0.0; 4];
    for k in 1..n {
        dd[k - 1] = k as f64 * d[k];
    }
    let mut s = [0.0; 4];
    let ns = if n >= 3 {
        real_roots_in(&dd[..n - 1], 0.0, bound, &mut s)
    } else {
        0
    };
    let mut a = 0.0;
    let mut fa = horner(c, 0.0);
    let mut p = 0.0;
    let mut dp = horner(d, 0.0);
    // Checks the monotone piece [a, b] of f; Some(result) ends the search.
    let piece = |a: f64, b: f64, fa: f64, fb: f64| -> Option<f64> {
        if b <= a || horner(d, 0.5 * (a + b)) >= 0.0 {
            return None;
        }
        if fa <= 0.0 {
            return Some(a);
        }
        if fb <= 0.0 {
            return Some(bracket_root(c, a, b, fa, fb));
        }
        None
    };
    for k in 0..=ns {
        let q = if k < ns { s[k] } else { bound };
        if q < p {
            continue;
        }
        let dq = horner(d, q);
        if dp != 0.0 && dq != 0.0 && (dp < 0.0) != (dq < 0.0) {
            // One turning point of f inside (p, q).
            let t = bracket_root_tol(d, p, q, dp, dq, 1e-10);
            let ft = horner(c, t);
            if let Some(r) = piece(a, t, fa, ft) {
                return Some(r);
            }
            a = t;
            fa = ft;
        } else if dq == 0.0 && q < bound {
            let fq = horner(c, q);
            if let Some(r) = piece(a, q, fa, fq) {
                return Some(r);
            }
            a = q;
            fa = fq;
        }
        p = q;
        dp = dq;
    }
    let fb = horner(c, bound);
    piece(a, bound, fa, fb)
}

#[cfg(test)]
mod tests {
    use super::super::cases::from_roots;
    use super::*;

    #[test]
    fn four_distinct_roots() {
        let want = [-2.0, 0.5, 1.0, 3.0];
        let (r, n) = quartic_real_roots(&from_roots(want));
        assert_eq!(n, 4);
        for (g, w) in r.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{r:?}");
        }
    }

    #[test]
    fn widely_spread_roots() {
        let want = [1e-6, 1e-2, 1.0, 1e3];
        let (r, n) = quartic_real_roots(&from_roots(want));
        assert_eq!(n, 4);
        for (g, w) in r.iter().zip(want) {
            assert!(((g - w) / w).abs() < 1e-9, "{r:?}");
        }
    }

    #[test]
    fn approach_rule() {
        // f = (τ−1)(τ−2): positive, decreasing to 0 at τ = 1 → collision at 1.
        assert!((earliest_approach(&[2.0, -3.0, 1.0]).unwrap() - 1.0).abs() < 1e-15);
        // Overlapping and approaching at 0: f = τ² − τ − 1e-20.
        assert_eq!(earliest_approach(&[-1e-20, -1.0, 1.0]), Some(0.0));
        // Overlapping and receding: f = τ² + τ − 1e-20 → never.
        assert_eq!(earliest_approach(&[-1e-20, 1.0, 1.0]), None);
        // Receding from contact, quartic that comes back: (τ)(τ−2)(τ²+1) style with f'(0)>0.
        // f = −τ(τ − 2)·(−1)… use f = τ(τ−2)(τ+1)(τ+3) which is 0 at 0 and 2, negative between.
        let c = from_roots([0.0, 2.0, -1.0, -3.0]);
        // f'(0) = (0−2)(1)(3) < 0 → touching and approaching now.
        assert_eq!(earliest_approach(&c), Some(0.0));
        // Mirror: roots 0 and −2 and 3, 4: f'(0) > 0? f = τ(τ+2)(τ−3)(τ−4): f'(0)=2·12>0.
        let c = from_roots([0.0, -2.0, 3.0, 4.0]);
        let t = earliest_approach(&c).unwrap();
        assert!((t - 3.0).abs() < 1e-12, "{t}");
    }
}
