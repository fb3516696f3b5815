//! A careful closed form after Strobach (2010) and Orellana & De Michele (2020, ACM TOMS
//! Algorithm 1010): start from Descartes' factorisation into two quadratics
//! `(x² + α₁x + β₁)(x² + α₂x + β₂)`, refine `(α₁, β₁, α₂, β₂)` by Newton's method on the four
//! coefficient equations (backward optimisation: the refined factors reproduce the quartic's
//! coefficients to rounding), solve each factor with the cancellation-free quadratic, then polish
//! every root by Newton on the quartic itself (the thesis's remedy, §3.4.4).
//!
//! This is a compact re-implementation of the idea, not a transcription of Algorithm 1010 (which
//! also chooses among several cubic-root strategies and rescales extreme coefficients).

use super::RootSet;
use super::cubic::largest_cubic_root;
use super::depressed::depress;
use super::poly::horner_d;
use super::quadratic::quadratic_roots;

/// Real roots of `x⁴ + a x³ + b x² + c x + d` by refined factorisation plus root polishing.
pub fn factored(a: f64, b: f64, c: f64, d: f64) -> RootSet {
    let (p, q, r) = depress(a, b, c, d);
    let u = largest_cubic_root(2.0 * p, p * p - 4.0 * r, -q * q).max(0.0);
    let k = u.sqrt();
    let (l, n) = if k > 0.0 {
        (0.5 * (p + u - q / k), 0.5 * (p + u + q / k))
    } else {
        // Biquadratic start: y⁴ + p y² + r = (y² + l)(y² + n).
        let (z, nz) = quadratic_roots(1.0, p, r);
        if nz == 2 {
            (-z[0], -z[1])
        } else {
            (0.5 * p, 0.5 * p)
        }
    };
    // Back to x = y − a/4: y² + k y + l = x² + (a/2 + k) x + (a²/16 + k a/4 + l).
    let s = a / 4.0;
    let mut x = [
        2.0 * s + k,
        s * s + k * s + l,
        2.0 * s - k,
        s * s - k * s + n,
    ];
    let resid = |x: &[f64; 4]| -> [f64; 4] {
        [
            x[0] + x[2] - a,
            x[1] + x[3] + x[0] * x[2] - b,
            x[0] * x[3] + x[2] * x[1] - c,
            x[1] * x[3] - d,
        ]
    };
    let norm = |f: &[f64; 4]| f.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let mut f = resid(&x);
    let mut fn0 = norm(&f);
    for _ in 0..8 {
        if fn0 == 0.0 {
            break;
        }
        let jac = [
            [1.0, 0.0, 1.0, 0.0],
            [x[2], 1.0, x[0], 1.0],
            [x[3], x[2], x[1], x[0]],
            [0.0, x[3], 0.0, x[1]],
        ];
        let Some(dx) = solve4(jac, f) else { break };
        let cand = [x[0] - dx[0], x[1] - dx[1], x[2] - dx[2], x[3] - dx[3]];
        let fc = resid(&cand);
        let nc = norm(&fc);
        if nc.is_nan() || nc >= fn0 {
            break;
        }
        x = cand;
        f = fc;
        fn0 = nc;
    }
    let coeffs = [d, c, b, a, 1.0];
    let mut out = RootSet::default();
    for (bb, cc) in [(x[0], x[1]), (x[2], x[3])] {
        let (rt, nr) = quadratic_roots(1.0, bb, cc);
        for &root in &rt[..nr] {
            let mut t = root;
            let (mut ft, _) = horner_d(&coeffs, t);
            for _ in 0..3 {
                let (pv, dp) = horner_d(&coeffs, t);
                if pv == 0.0 || dp == 0.0 {
                    break;
                }
                let nt = t - pv / dp;
                let (fnew, _) = horner_d(&coeffs, nt);
                if fnew.abs() < ft.abs() {
                    t = nt;
                    ft = fnew;
                } else {
                    break;
                }
            }
            out.push(t);
        }
    }
    out.sort();
    out
}

/// Solves the 4 × 4 system `m x = v` by Gaussian elimination with partial pivoting.
fn solve4(mut m: [[f64; 4]; 4], mut v: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let piv = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col] == 0.0 {
            return None;
        }
        m.swap(col, piv);
        v.swap(col, piv);
        for row in col + 1..4 {
            let f = m[row][col] / m[col][col];
            for k in col..4 {
                m[row][k] -= f * m[col][k];
            }
            v[row] -= f * v[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let mut s = v[row];
        for k in row + 1..4 {
            s -= m[row][k] * x[k];
        }
        x[row] = s / m[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
