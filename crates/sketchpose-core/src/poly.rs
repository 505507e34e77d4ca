//! Real roots of polynomials of degree up to four, each isolated between the roots of the
//! derivative. Coefficients are in ascending order (`p[i]` multiplies `x^i`); fixed sizes
//! let the evaluations unroll.

use smallvec::SmallVec;

/// Roots, ascending, each with whether the polynomial rises through it.
pub(crate) type Roots = SmallVec<[(f64, bool); 4]>;

/// The roots of the quartic `p` in `(lo, hi)` where it rises from negative to positive,
/// ascending: where `p` is the derivative of a function, its minima. Roots of even
/// multiplicity (no sign change) are not reported.
pub(crate) fn rising_roots(p: &[f64; 5], lo: f64, hi: f64) -> Roots {
    if p[4] == 0.0 {
        let mut roots = cubic_sign_changes(&[p[0], p[1], p[2], p[3]], lo, hi);
        roots.retain(|r| r.1);
        return roots;
    }
    let dp = [p[1], 2.0 * p[2], 3.0 * p[3], 4.0 * p[4]];
    isolated(p, &dp, &cubic_roots(&dp), lo, hi, |rising| rising)
}

/// The real roots of the cubic `p` (leading coefficient non-zero), ascending, in closed
/// form (Numerical Recipes §5.6: Viète's cosines for three, Cardano's cube roots for one),
/// to rounding of their size. Quicker than refining each, and precise enough to split
/// the quartic into monotone pieces: a turning point off by rounding moves a piece's end
/// by as much, which a root could only straddle at a multiple root.
fn cubic_roots(p: &[f64; 4]) -> SmallVec<[f64; 3]> {
    let (a, b, c) = (p[2] / p[3], p[1] / p[3], p[0] / p[3]);
    let q = (a * a - 3.0 * b) / 9.0;
    let r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
    let shift = a / 3.0;
    if r * r < q * q * q {
        let theta = (r / (q * q * q).sqrt()).clamp(-1.0, 1.0).acos();
        let scale = -2.0 * q.sqrt();
        let turn = 2.0 * std::f64::consts::PI;
        let mut roots: SmallVec<[f64; 3]> = (0..3)
            .map(|k| scale * ((theta + turn * k as f64) / 3.0).cos() - shift)
            .collect();
        roots.sort_unstable_by(f64::total_cmp);
        roots
    } else {
        let big = -r.signum() * (r.abs() + (r * r - q * q * q).sqrt()).cbrt();
        let small = if big == 0.0 { 0.0 } else { q / big };
        smallvec::smallvec![big + small - shift]
    }
}

/// The roots of the cubic `p` in `(lo, hi)` where it changes sign, ascending.
pub(crate) fn cubic_sign_changes(p: &[f64; 4], lo: f64, hi: f64) -> Roots {
    if p[3] == 0.0 {
        return quadratic_sign_changes(&[p[0], p[1], p[2]], lo, hi);
    }
    let dp = [p[1], 2.0 * p[2], 3.0 * p[3]];
    let turns: SmallVec<[f64; 2]> = quadratic_sign_changes(&dp, lo, hi)
        .iter()
        .map(|r| r.0)
        .collect();
    isolated(p, &dp, &turns, lo, hi, |_| true)
}

/// The roots of the quadratic `p` in `(lo, hi)` where it changes sign, ascending.
pub(crate) fn quadratic_sign_changes(p: &[f64; 3], lo: f64, hi: f64) -> Roots {
    let mut roots = Roots::new();
    let mut keep = |x: f64, rising: bool| {
        if x > lo && x < hi {
            roots.push((x, rising));
        }
    };
    if p[2] == 0.0 {
        if p[1] != 0.0 {
            keep(-p[0] / p[1], p[1] > 0.0);
        }
        return roots;
    }
    // The stable pair of formulas (no cancellation).
    let disc = p[1] * p[1] - 4.0 * p[2] * p[0];
    if disc <= 0.0 {
        return roots;
    }
    let q = -0.5 * (p[1] + p[1].signum() * disc.sqrt());
    let (x0, x1) = (q / p[2], p[0] / q);
    // p rises through the larger root when it opens upwards.
    keep(x0.min(x1), p[2] < 0.0);
    keep(x0.max(x1), p[2] > 0.0);
    roots
}

/// The sign changes of `p` in `(lo, hi)` that `wanted` accepts by direction, given the
/// roots of its derivative `dp` (ascending; those outside are skipped): between
/// consecutive ones `p` is monotone, so each sign change holds exactly one root.
fn isolated<const N: usize, const M: usize>(
    p: &[f64; N],
    dp: &[f64; M],
    turns: &[f64],
    lo: f64,
    hi: f64,
    wanted: impl Fn(bool) -> bool,
) -> Roots {
    let mut roots = Roots::new();
    let mut a = (lo, eval(p, lo));
    let inside = turns.iter().copied().filter(|&x| x > lo && x < hi);
    for b in inside.chain([hi]) {
        let b = (b, eval(p, b));
        let rising = b.1 > 0.0;
        if (a.1 < 0.0) != (b.1 < 0.0) && a.1 != 0.0 && b.1 != 0.0 && wanted(rising) {
            roots.push((monotone_root(p, dp, a, b, rising), rising));
        }
        a = b;
    }
    roots
}

/// The root of `p` between `a` and `b` (each an abscissa with its value), where `p` is
/// monotone and changes sign (`rising` when it goes from negative to positive): Newton's
/// method from the secant point kept off the ends (next to a turning point of `p` a Newton
/// step overshoots far), safeguarded by bisection.
fn monotone_root<const N: usize, const M: usize>(
    p: &[f64; N],
    dp: &[f64; M],
    (mut a, pa): (f64, f64),
    (mut b, pb): (f64, f64),
    rising: bool,
) -> f64 {
    let mut x = a + (b - a) * (pa / (pa - pb)).clamp(0.25, 0.75);
    for _ in 0..100 {
        let v = eval(p, x);
        if v == 0.0 {
            return x;
        }
        if (v > 0.0) == rising {
            b = x;
        } else {
            a = x;
        }
        let newton = x - v / eval(dp, x);
        if (newton - x).abs() <= 1e-15 * (1.0 + x.abs()) {
            return newton.clamp(a, b);
        }
        x = if newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
    }
    x
}

/// `p(x)` by Horner's rule.
fn eval<const N: usize>(p: &[f64; N], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// `scale * prod (x - r_i)`, ascending coefficients, padded to five.
    fn from_roots(r: &[f64], scale: f64) -> [f64; 5] {
        let mut p = vec![scale];
        for &root in r {
            let mut next = vec![0.0; p.len() + 1];
            for (i, &c) in p.iter().enumerate() {
                next[i + 1] += c;
                next[i] -= root * c;
            }
            p = next;
        }
        let mut out = [0.0; 5];
        out[..p.len()].copy_from_slice(&p);
        out
    }

    proptest! {
        #[test]
        fn the_roots_of_a_product_of_factors_are_found(
            mut r in prop::collection::vec(-5.0f64..5.0, 1..=4),
            scale in prop_oneof![-3.0f64..-0.1, 0.1f64..3.0],
        ) {
            r.sort_by(f64::total_cmp);
            prop_assume!(r.windows(2).all(|w| w[1] - w[0] > 1e-3));
            let p = from_roots(&r, scale);
            // p rises through the roots with an even number of roots above it when
            // scale > 0, the others when scale < 0.
            let rising = |i: usize| (scale > 0.0) == (r.len() - 1 - i).is_multiple_of(2);
            let expected: Vec<f64> = (0..r.len()).filter(|&i| rising(i)).map(|i| r[i]).collect();
            let found = rising_roots(&p, -10.0, 10.0);
            prop_assert_eq!(found.len(), expected.len());
            for (f, t) in found.iter().zip(&expected) {
                prop_assert!((f.0 - t).abs() < 1e-7, "{} vs {}", f.0, t);
                prop_assert!(f.1);
            }
            if r.len() <= 3 {
                let found = cubic_sign_changes(&[p[0], p[1], p[2], p[3]], -10.0, 10.0);
                prop_assert_eq!(found.len(), r.len());
                for (i, (f, t)) in found.iter().zip(&r).enumerate() {
                    prop_assert!((f.0 - t).abs() < 1e-7, "{} vs {}", f.0, t);
                    prop_assert_eq!(f.1, rising(i));
                }
            }
        }
    }

    #[test]
    fn rising_roots_are_the_sign_changes_from_minus_to_plus() {
        // (x - 1)(x - 2)(x - 3)(x - 4) = x^4 - 10x^3 + 35x^2 - 50x + 24 rises through 2 and 4.
        let p = [24.0, -50.0, 35.0, -10.0, 1.0];
        let found: Vec<f64> = rising_roots(&p, -10.0, 10.0).iter().map(|r| r.0).collect();
        assert_eq!(found.len(), 2);
        assert!((found[0] - 2.0).abs() < 1e-12 && (found[1] - 4.0).abs() < 1e-12);
    }

    #[test]
    fn a_double_root_is_no_sign_change() {
        // (x - 1)^2 (x + 2): only -2 changes sign.
        let p = [2.0, -3.0, 0.0, 1.0];
        let found = cubic_sign_changes(&p, -10.0, 10.0);
        assert_eq!(found.len(), 1);
        assert!((found[0].0 + 2.0).abs() < 1e-12);
        assert!(found[0].1);
    }
}
