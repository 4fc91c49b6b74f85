//! Test support: an independent reference for the step response of 1/(s^α + 1),
//! y(t) = 1 − E_α(−t^α), where E_α is the one-parameter Mittag-Leffler function.
//!
//! Written once and used by the core's unit tests (`core::tests`, declared `#[cfg(test)]` in
//! `core/mod.rs`) and by the C-ABI integration test `fmu/controller/tests/abi_analytic.rs` (which
//! includes this file with `#[path]`). Nothing here shares code with the controller.
//!
//! Two methods, each used where it is accurate in f64:
//!
//! - The defining power series E_α(z) = Σ_{k≥0} z^k / Γ(αk + 1). For z = −t^α its terms
//!   alternate and the largest has magnitude ≈ e^t/α, so the sum loses about log10(e^t/α)
//!   digits to cancellation; for t up to about 9 that leaves better than 1e-10. The rounding bound
//!   Σ_k |term_k|·(k + 8)·ε is computed with the sum and asserted below 1e-10, so the series
//!   refuses to answer where it would cancel catastrophically (large t).
//! - For α = 1/2 the closed form E_{1/2}(−x) = e^{x²} erfc(x) (x = √t), with e^{x²} erfc(x)
//!   from the Laplace continued fraction (Abramowitz & Stegun 7.1.14)
//!   √π e^{x²} erfc(x) = 1/(x + (1/2)/(x + (2/2)/(x + (3/2)/(x + …)))),
//!   evaluated backwards from a fixed depth and accepted only when doubling the depth changes
//!   nothing beyond 1e-15 (it converges for every x > 0, fast for x ≳ 0.5).
//!
//! Checked in this file's own tests: the two methods agree at α = 1/2, the series reproduces
//! E_1(−t) = e^{−t} and E_2(−t²) = cos t, and both reproduce the published values
//! (MATLAB `mlf`, Podlubny; `ml.m`, Garrappa) kept in [`PUBLISHED`].
#![allow(dead_code)] // the integration test uses only part of it

/// Γ(x) from the `libm` crate (a port of musl's `tgamma`), independent of the controller.
fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

/// E_α(z) by its power series Σ z^k/Γ(αk + 1), for real z and α > 0. Panics when the
/// rounding-error bound of the sum exceeds 1e-10 (too much cancellation for f64) or when
/// Γ(αk + 1) would overflow before the terms become negligible.
pub fn mittag_leffler_series(alpha: f64, z: f64) -> f64 {
    assert!(alpha > 0.0, "α = {alpha}");
    let mut sum = 0.0_f64;
    let mut abs_sum = 0.0_f64;
    let mut bound = 0.0_f64;
    let mut power = 1.0_f64; // z^k
    // Past the largest term (k ≈ |z|^{1/α}/α) the terms fall off faster than geometrically.
    let peak = z.abs().powf(1.0 / alpha) / alpha;
    let mut k = 0_u32;
    loop {
        let arg = alpha * f64::from(k) + 1.0;
        assert!(
            arg < 171.0,
            "E_{alpha}({z}): the series needs Γ beyond f64's range"
        );
        let term = power / gamma(arg);
        sum += term;
        abs_sum += term.abs();
        bound += term.abs() * (f64::from(k) + 8.0) * f64::EPSILON;
        if f64::from(k) > peak + 2.0 && term.abs() < 1e-18 * abs_sum.max(1.0) {
            break;
        }
        power *= z;
        k += 1;
    }
    assert!(
        bound < 1e-10,
        "E_{alpha}({z}): the power series cancels too much in f64 (error bound {bound:.1e})"
    );
    sum
}

/// e^{x²} erfc(x) for x ≥ 0.5, by the continued fraction of Abramowitz & Stegun 7.1.14.
pub fn erfc_scaled(x: f64) -> f64 {
    assert!(
        x >= 0.5,
        "the continued fraction is used for x ≥ 0.5 only, x = {x}"
    );
    let depth = |n: u32| {
        let mut t = x;
        for k in (1..=n).rev() {
            t = x + 0.5 * f64::from(k) / t;
        }
        1.0 / (t * std::f64::consts::PI.sqrt())
    };
    let (a, b) = (depth(2000), depth(4000));
    assert!(
        (a - b).abs() <= 1e-15 * b,
        "continued fraction not converged at x = {x}: {a} vs {b}"
    );
    b
}

/// E_{1/2}(−x) = e^{x²} erfc(x), x ≥ 0.5.
pub fn mittag_leffler_half_closed_form(x: f64) -> f64 {
    erfc_scaled(x)
}

/// The unit-step response of 1/(s^α + 1): y(t) = 1 − E_α(−t^α), t > 0. α = 1/2 by the erfc
/// closed form (t ≥ 0.25), every other α by the power series (t up to about 9).
pub fn step_response(alpha: f64, t: f64) -> f64 {
    assert!(t > 0.0, "t = {t}");
    let e = if alpha == 0.5 {
        mittag_leffler_half_closed_form(t.sqrt())
    } else {
        mittag_leffler_series(alpha, -t.powf(alpha))
    };
    1.0 - e
}

/// The times at which the step response is tabulated, s.
pub const TIMES: [f64; 4] = [0.5, 1.0, 2.0, 5.0];

/// Published values of 1 − E_α(−t^α) at [`TIMES`], 8 decimals (MATLAB `mlf` by I. Podlubny
/// and `ml.m` by R. Garrappa agree on them). Used only to check this module; the tests
/// compare the controller with [`step_response`].
pub const PUBLISHED: [(f64, [f64; 4]); 3] = [
    (0.5, [0.47684342, 0.57241642, 0.66379600, 0.76767371]),
    (0.8, [0.43768025, 0.61305142, 0.77645317, 0.91217257]),
    (1.2, [0.33726907, 0.63648740, 0.96799791, 1.05266064]),
];

/// The reference table: (α, [y(t) for t in TIMES]) for α = 0.5, 0.8, 1.2, computed.
pub fn table() -> Vec<(f64, [f64; 4])> {
    PUBLISHED
        .iter()
        .map(|&(alpha, _)| (alpha, TIMES.map(|t| step_response(alpha, t))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_erfc_closed_form_agree_at_one_half() {
        // Up to t = 5 the series' rounding error is below ~1e-12 (largest term ≈ e^t).
        for t in [0.25_f64, 0.5, 1.0, 2.0, 3.0, 5.0] {
            let series = mittag_leffler_series(0.5, -t.sqrt());
            let closed = mittag_leffler_half_closed_form(t.sqrt());
            assert!(
                (series - closed).abs() < 1e-11,
                "t = {t}: series {series} vs e^x² erfc(x) {closed}"
            );
        }
    }

    #[test]
    fn erfc_matches_libm() {
        // libm's erfc (musl, after Sun's fdlibm) is accurate to about 1 ulp; e^{x²} is
        // applied to it, so compare relatively.
        for x in [0.5, 0.75, 1.0, 1.5, 2.0, 2.25, 3.0, 5.0] {
            let ours = erfc_scaled(x);
            let libm_value = (x * x).exp() * libm::erfc(x);
            assert!(
                (ours / libm_value - 1.0).abs() < 1e-13,
                "x = {x}: {ours} vs {libm_value}"
            );
        }
    }

    #[test]
    fn series_reproduces_the_integer_order_closed_forms() {
        // E_1(−t) = e^{−t}; E_2(−t²) = cos t. The tolerance covers the series' rounding
        // (its largest terms are ≈ e^t, ≈ 8100 at t = 9).
        for t in [0.1_f64, 0.5, 1.0, 2.0, 5.0, 9.0] {
            let tol = 1e-15 * t.exp() * 20.0;
            assert!(
                (mittag_leffler_series(1.0, -t) - (-t).exp()).abs() < tol,
                "t = {t}"
            );
            assert!(
                (mittag_leffler_series(2.0, -t * t) - t.cos()).abs() < tol,
                "t = {t}"
            );
        }
    }

    #[test]
    #[should_panic(expected = "cancels too much")]
    fn series_refuses_large_arguments() {
        mittag_leffler_series(0.8, -(40.0_f64.powf(0.8)));
    }

    #[test]
    fn computed_values_reproduce_the_published_table() {
        let mut worst = 0.0_f64;
        for ((alpha, computed), (_, published)) in table().iter().zip(PUBLISHED) {
            for ((t, c), p) in TIMES.iter().zip(computed).zip(published) {
                let d = (c - p).abs();
                println!("α = {alpha}, t = {t}: computed {c:.11}, published {p:.8}, |Δ| {d:.1e}");
                worst = worst.max(d);
            }
        }
        println!("largest deviation from the published values: {worst:.2e}");
        // The published values are rounded to 8 decimals: |Δ| ≤ 5e-9 plus our error.
        assert!(worst < 6e-9, "{worst:e}");
    }
}
