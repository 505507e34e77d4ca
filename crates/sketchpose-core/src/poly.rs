//! Real roots of small polynomials, isolated between the roots of the derivative.

use smallvec::SmallVec;

/// Roots, ascending, each with whether the polynomial rises through it.
pub(crate) type Roots = SmallVec<[(f64, bool); 4]>;

/// The roots in `[lo, hi]` where `p` changes sign, ascending; `p` has its coefficients in
/// ascending order (`p[i]` multiplies `x^i`) and degree at most 4.
///
/// Between consecutive roots of `p'` the polynomial is monotone, so each sign change there
/// holds exactly one root, found by Newton's method safeguarded by bisection. Roots of
/// even multiplicity (no sign change) are not reported.
pub(crate) fn sign_changes(p: &[f64], lo: f64, hi: f64) -> Roots {
    let degree = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    let p = &p[..=degree];
    let mut roots = Roots::new();
    if degree == 0 {
        return roots;
    }
    if degree == 1 {
        let root = -p[0] / p[1];
        if root > lo && root < hi {
            roots.push((root, p[1] > 0.0));
        }
        return roots;
    }
    if degree == 2 {
        // The stable pair of formulas (no cancellation).
        let disc = p[1] * p[1] - 4.0 * p[2] * p[0];
        if disc <= 0.0 {
            return roots;
        }
        let q = -0.5 * (p[1] + p[1].signum() * disc.sqrt());
        let (x0, x1) = (q / p[2], p[0] / q);
        let (x0, x1) = (x0.min(x1), x0.max(x1));
        // p rises through the larger root when it opens upwards.
        for (x, rising) in [(x0, p[2] < 0.0), (x1, p[2] > 0.0)] {
            if x > lo && x < hi {
                roots.push((x, rising));
            }
        }
        return roots;
    }
    roots.extend(isolated(p, lo, hi, |_| true));
    roots
}

/// [`sign_changes`] where `p` rises: where `p'` is the derivative of a function, its
/// minima. Only those roots are refined.
pub(crate) fn rising_roots(p: &[f64], lo: f64, hi: f64) -> Roots {
    let degree = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    if degree <= 2 {
        let mut roots = sign_changes(p, lo, hi);
        roots.retain(|r| r.1);
        return roots;
    }
    isolated(&p[..=degree], lo, hi, |rising| rising).collect()
}

/// The sign changes of `p` (degree 3 or 4, leading coefficient non-zero) in `[lo, hi]`
/// that `wanted` accepts by direction, each isolated between consecutive roots of `p'`.
fn isolated<'a>(
    p: &'a [f64],
    lo: f64,
    hi: f64,
    wanted: impl Fn(bool) -> bool + 'a,
) -> impl Iterator<Item = (f64, bool)> + 'a {
    let dp: SmallVec<[f64; 4]> = (1..p.len()).map(|i| i as f64 * p[i]).collect();
    let mut ends: SmallVec<[f64; 6]> = SmallVec::from_slice(&[lo]);
    ends.extend(sign_changes(&dp, lo, hi).iter().map(|r| r.0));
    ends.push(hi);
    (1..ends.len()).filter_map(move |i| {
        let (a, b) = (ends[i - 1], ends[i]);
        let (pa, pb) = (eval(p, a), eval(p, b));
        let rising = pb > 0.0;
        ((pa < 0.0) != (pb < 0.0) && pa != 0.0 && pb != 0.0 && wanted(rising))
            .then(|| (monotone_root(p, &dp, a, b, rising), rising))
    })
}

/// The root of `p` in `[a, b]`, where `p` is monotone and changes sign (`rising` when it
/// goes from negative to positive).
fn monotone_root(p: &[f64], dp: &[f64], mut a: f64, mut b: f64, rising: bool) -> f64 {
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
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
pub(crate) fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_roots_of_a_product_of_factors_are_found(
            mut r in prop::collection::vec(-5.0f64..5.0, 1..=4),
            scale in prop_oneof![-3.0f64..-0.1, 0.1f64..3.0],
        ) {
            r.sort_by(f64::total_cmp);
            prop_assume!(r.windows(2).all(|w| w[1] - w[0] > 1e-3));
            // Expand scale * prod (x - r_i).
            let mut p = vec![scale];
            for &root in &r {
                let mut next = vec![0.0; p.len() + 1];
                for (i, &c) in p.iter().enumerate() {
                    next[i + 1] += c;
                    next[i] -= root * c;
                }
                p = next;
            }
            let found = sign_changes(&p, -10.0, 10.0);
            prop_assert_eq!(found.len(), r.len());
            for (i, (f, t)) in found.iter().zip(&r).enumerate() {
                prop_assert!((f.0 - t).abs() < 1e-7, "{} vs {}", f.0, t);
                // The sign of p just above its largest root is the sign of `scale`.
                let above = (r.len() - 1 - i) % 2 == 0;
                prop_assert_eq!(f.1, (scale > 0.0) == above);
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
        let all: Vec<f64> = sign_changes(&p, -10.0, 10.0).iter().map(|r| r.0).collect();
        assert_eq!(all.len(), 4);
    }

    #[test]
    fn a_double_root_is_no_sign_change() {
        // (x - 1)^2 (x + 2): only -2 changes sign.
        let p = [2.0, -3.0, 0.0, 1.0];
        let found = sign_changes(&p, -10.0, 10.0);
        assert_eq!(found.len(), 1);
        assert!((found[0].0 + 2.0).abs() < 1e-12);
        assert!(found[0].1);
    }
}
