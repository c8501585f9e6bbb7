//! The dimensionless model functions φ, G and G′ of Eq. (16), evaluated stably on x ≥ 0.
//!
//! Eq. (16) writes them with `x·e^{−x}/(1 − e^{−x})`, which is `φ(x) = x/(eˣ − 1)`.
//! At x = 0 every printed formula is 0/0; near 0 the differences `φ − ln φ − 1` and
//! `1 − φ` cancel catastrophically. Below [`SERIES_LIMIT`] the functions are therefore
//! evaluated from their Taylor series (radius 2π), above it from closed forms that use
//! `e^{−x}` only, so nothing overflows for large x either. These are the reference forms; the
//! simulator's fused [`sqrt_g_and_ratio`] reads an interpolation table of them instead
//! (`model/table.rs`, [`TABLE_END`]).

mod table;

pub use table::{LaneIntervals, TABLE_END};
pub(crate) use table::{Table, in_table};

/// Below this |x| the Taylor series are used (truncation error at most 2e-13 relative, at the
/// switch: 1.8e-13 in √G/G′ against 40-digit values).
pub const SERIES_LIMIT: f64 = 0.5;

/// φ(x) = x / (eˣ − 1), with φ(0) = 1.
///
/// Evaluated as `x·e^{−x} / (1 − e^{−x})`, which never overflows for x ≥ 0.
#[must_use]
pub fn phi(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        // x/(eˣ−1) = 1 − x/2 + x²/12 − …
        return 1.0 - 0.5 * x;
    }
    x / x.exp_m1()
}

/// G(x) = φ − ln φ − 1, the normalized free-energy term under the square roots of Eqs. (16)–(19).
///
/// Series near 0: G(x) = x²/8 − x⁴/576 + x⁶/25920 − x⁸/1075200 + x¹⁰/43545600 − 691x¹²/1207084032000.
#[must_use]
pub fn big_g(x: f64) -> f64 {
    if x.abs() < SERIES_LIMIT {
        let x2 = x * x;
        return x2 * series_g_over_x2(x2);
    }
    // ln φ = ln x − ln(eˣ − 1) = ln x − x − ln(1 − e^{−x}).
    let em = (-x).exp();
    let phi = x * em / (1.0 - em);
    let ln_phi = x.ln() - x - (-em).ln_1p();
    phi - ln_phi - 1.0
}

/// √G(x), without the underflow of `big_g(x).sqrt()` below |x| ≈ 1e-154 (where x² underflows):
/// below [`SERIES_LIMIT`] it is |x|·√(G/x²) from the series.
#[must_use]
pub fn sqrt_big_g(x: f64) -> f64 {
    if x.abs() < SERIES_LIMIT {
        return x.abs() * series_g_over_x2(x * x).sqrt();
    }
    big_g(x).sqrt()
}

/// G(x)/x² from the series, in Horner form in x².
#[inline]
fn series_g_over_x2(x2: f64) -> f64 {
    1.0 / 8.0
        + x2 * (-1.0 / 576.0
            + x2 * (1.0 / 25920.0
                + x2 * (-1.0 / 1_075_200.0
                    + x2 * (1.0 / 43_545_600.0 + x2 * (-691.0 / 1_207_084_032_000.0)))))
}

/// G′(x) = (1 − 1/φ)·φ′(x) = (1 − φ)(x + φ − 1)/x, the derivative of [`big_g`].
///
/// Series near 0: G′(x) = x/4 − x³/144 + x⁵/4320 − x⁷/134400 + x⁹/4354560 − 691x¹¹/100590336000.
#[must_use]
pub fn big_g_prime(x: f64) -> f64 {
    if x.abs() < SERIES_LIMIT {
        let x2 = x * x;
        return x
            * (1.0 / 4.0
                + x2 * (-1.0 / 144.0
                    + x2 * (1.0 / 4320.0
                        + x2 * (-1.0 / 134_400.0
                            + x2 * (1.0 / 4_354_560.0 + x2 * (-691.0 / 100_590_336_000.0))))));
    }
    let p = phi(x);
    (1.0 - p) * (x + p - 1.0) / x
}

/// √G(x)/G′(x), the ratio that K(x) needs, finite at x = 0 where it tends to 1/√8 · 4 = √2.
///
/// Near 0 the ratio is computed from the series without dividing two small numbers.
#[must_use]
pub fn sqrt_g_over_g_prime(x: f64) -> f64 {
    if x.abs() < 1e-150 {
        return std::f64::consts::SQRT_2;
    }
    sqrt_big_g(x) / big_g_prime(x)
}

/// √G(x) and √G(x)/G′(x) together, for the simulator's hot loop: the values of
/// [`sqrt_big_g`] and [`sqrt_g_over_g_prime`] (to their own errors, 2e-13 relative at
/// most, just below [`SERIES_LIMIT`]; elsewhere 2e-15) without
/// `exp` or `ln` on the plant's operating range.
///
/// On 0 ≤ x < [`TABLE_END`] they come from a table of degree-5 interpolants of √G/x and
/// √G/G′ on intervals of width 1/16 (one rounding add, a load and two short polynomials;
/// see `model/table.rs`). Elsewhere (x ≥ [`TABLE_END`], x < 0 outside the plant's domain, NaN)
/// they come from the closed forms: below [`SERIES_LIMIT`] in magnitude the series, bit for bit
/// as [`sqrt_big_g`] and [`sqrt_g_over_g_prime`]; above it, with e = e^{−x}, t = 1 − e and
/// q = x/t: φ = q·e, ln φ = ln q − x (one log instead of `ln x` and `ln_1p(−e)`),
/// G = φ − ln φ − 1 and G′ = (1 − φ)(x + φ − 1)/x, so √G/G′ = √G · x/((1 − φ)(x + φ − 1))
/// with a single division, which cannot overflow for large x.
#[inline]
#[must_use]
pub fn sqrt_g_and_ratio(x: f64) -> (f64, f64) {
    table::lookup(x).unwrap_or_else(|| closed_forms(x))
}

/// [`sqrt_g_and_ratio`] outside the table.
pub(crate) fn closed_forms(x: f64) -> (f64, f64) {
    if x.abs() < SERIES_LIMIT {
        return (sqrt_big_g(x), sqrt_g_over_g_prime(x));
    }
    let e = (-x).exp();
    let t = 1.0 - e;
    let q = x / t;
    let phi = q * e;
    let g = phi - (q.ln() - x) - 1.0;
    let sqrt_g = g.sqrt();
    (sqrt_g, sqrt_g * (x / ((1.0 - phi) * (x + phi - 1.0))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn series_and_closed_form_agree_at_the_switch() {
        let below = SERIES_LIMIT * (1.0 - 1e-12);
        let above = SERIES_LIMIT * (1.0 + 1e-12);
        assert_relative_eq!(big_g(below), big_g(above), max_relative = 1e-11);
        assert_relative_eq!(big_g_prime(below), big_g_prime(above), max_relative = 1e-11);
    }

    #[test]
    fn values_at_zero_are_the_limits() {
        assert_eq!(phi(0.0), 1.0);
        assert_eq!(big_g(0.0), 0.0);
        assert_eq!(big_g_prime(0.0), 0.0);
        assert_relative_eq!(sqrt_g_over_g_prime(0.0), std::f64::consts::SQRT_2);
    }

    #[test]
    fn forty_digit_reference_values() {
        // mpmath, 80 digits.
        assert_relative_eq!(
            big_g(0.3),
            0.011_235_965_564_114_093_78,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g_prime(0.3),
            0.074_813_060_877_275_809_33,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g(0.7),
            0.060_837_645_674_471_577_95,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g_prime(0.7),
            0.172_656_357_026_003_262_6,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g(700.0),
            692.448_919_664_956_595_3,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g_prime(700.0),
            0.998_571_428_571_428_571_4,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            big_g(1e-3),
            1.249_999_982_638_889_3e-7,
            max_relative = 1e-12
        );
    }

    #[test]
    fn fused_form_matches_the_separate_functions() {
        let mut xs = vec![
            0.0,
            1e-300,
            1e-200,
            1e-150,
            1e-100,
            1e-8,
            1e-3,
            0.1,
            SERIES_LIMIT * (1.0 - 1e-15),
            SERIES_LIMIT,
            SERIES_LIMIT * (1.0 + 1e-15),
            0.500_000_1,
            0.7,
            1.0,
            2.0,
            10.0,
            36.0,
            40.0,
            100.0,
            700.0,
            745.0,
            800.0,
            1e6,
            1e300,
        ];
        // A dense sweep over the operating range and past the switch.
        xs.extend((1..=20_000).map(|i| f64::from(i) * 1e-3));
        for x in xs {
            let (sqrt_g, ratio) = sqrt_g_and_ratio(x);
            let (g_ref, ratio_ref) = (sqrt_big_g(x), sqrt_g_over_g_prime(x));
            for (fused, reference) in [(sqrt_g, g_ref), (ratio, ratio_ref)] {
                assert!(fused.is_finite(), "x = {x}");
                if reference == 0.0 {
                    assert_eq!(fused, 0.0, "x = {x}");
                } else {
                    let relative = (fused - reference).abs() / reference.abs();
                    // The references' own error: 1.8e-13 just below the switch (series
                    // truncation), where the table is exact to 2e-15.
                    assert!(
                        relative <= 2e-13,
                        "x = {x}: {fused} vs {reference} ({relative:e})"
                    );
                }
            }
            if !(0.0..TABLE_END).contains(&x) && x.abs() < SERIES_LIMIT {
                assert_eq!(
                    (sqrt_g, ratio),
                    (g_ref, ratio_ref),
                    "series outside the table"
                );
            }
        }
    }
}
