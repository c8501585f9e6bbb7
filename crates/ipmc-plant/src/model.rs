//! The dimensionless model functions φ, G and G′ of Eq. (16), evaluated stably on x ≥ 0.
//!
//! Eq. (16) writes them with `x·e^{−x}/(1 − e^{−x})`, which is `φ(x) = x/(eˣ − 1)`.
//! At x = 0 every printed formula is 0/0; near 0 the differences `φ − ln φ − 1` and
//! `1 − φ` cancel catastrophically. Below [`SERIES_LIMIT`] the functions are therefore
//! evaluated from their Taylor series (radius 2π), above it from closed forms that use
//! `e^{−x}` only, so nothing overflows for large x either.

/// Below this |x| the Taylor series are used (truncation error < 1e-13 relative there).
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
        // Horner form of the series in x².
        return x2
            * (1.0 / 8.0
                + x2 * (-1.0 / 576.0
                    + x2 * (1.0 / 25920.0
                        + x2 * (-1.0 / 1_075_200.0
                            + x2 * (1.0 / 43_545_600.0 + x2 * (-691.0 / 1_207_084_032_000.0))))));
    }
    // ln φ = ln x − ln(eˣ − 1) = ln x − x − ln(1 − e^{−x}).
    let em = (-x).exp();
    let phi = x * em / (1.0 - em);
    let ln_phi = x.ln() - x - (-em).ln_1p();
    phi - ln_phi - 1.0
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
    big_g(x).sqrt() / big_g_prime(x)
}

/// √G(x) and √G(x)/G′(x) together, for the simulator's hot loop: the values of
/// `big_g(x).sqrt()` and [`sqrt_g_over_g_prime`] (to about 1e-15 relative) from one `exp`,
/// one `ln`, one `sqrt` and two divisions.
///
/// Below [`SERIES_LIMIT`] it *is* those two functions (the series, bit for bit). Above it, with
/// e = e^{−x}, t = 1 − e and q = x/t: φ = q·e, ln φ = ln q − x (one log instead of `ln x` and
/// `ln_1p(−e)`), G = φ − ln φ − 1 and G′ = (1 − φ)(x + φ − 1)/x (the `exp_m1` of [`phi`] is
/// t/e), so √G/G′ = √G · x/((1 − φ)(x + φ − 1)) with a single division, which cannot overflow
/// for large x. `exp` and `ln` are inlined polynomials (about 1 ulp), not calls into libm, so a
/// loop over several independent simulations overlaps them.
#[inline]
#[must_use]
pub fn sqrt_g_and_ratio(x: f64) -> (f64, f64) {
    if x.abs() < SERIES_LIMIT {
        return (big_g(x).sqrt(), sqrt_g_over_g_prime(x));
    }
    let e = exp_negative(-x);
    let t = 1.0 - e;
    let q = x / t;
    let phi = q * e;
    let g = phi - (ln_normal(q) - x) - 1.0;
    let sqrt_g = g.sqrt();
    (sqrt_g, sqrt_g * (x / ((1.0 - phi) * (x + phi - 1.0))))
}

/// Adds 2⁵²·1.5 and subtracts it again: rounds |v| < 2⁵¹ to the nearest integer (ties to
/// even) without a call to `round`, which baseline x86-64 lacks as an instruction.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// e^y for y ≤ 0, to about 1 ulp; 0 below −708 (where e^y < 3.4e-308).
///
/// y = n·ln 2 + r with |r| ≤ ln 2 / 2 (ln 2 split in two parts, Cody–Waite), e^r from its
/// Taylor polynomial of degree 13 (truncation < 5e-18) in Estrin form, then scaled by 2ⁿ
/// through the exponent bits.
#[inline]
fn exp_negative(y: f64) -> f64 {
    const LOG2_E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    // 1/k! for k = 0 … 13.
    const C: [f64; 14] = [
        1.0,
        1.0,
        0.5,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    if y.is_nan() || y < -708.0 {
        return 0.0;
    }
    let n = (y * LOG2_E + ROUNDER) - ROUNDER;
    let r = (y - n * LN2_HI) - n * LN2_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p01 = C[0] + C[1] * r;
    let p23 = C[2] + C[3] * r;
    let p45 = C[4] + C[5] * r;
    let p67 = C[6] + C[7] * r;
    let p89 = C[8] + C[9] * r;
    let p1011 = C[10] + C[11] * r;
    let p1213 = C[12] + C[13] * r;
    let q0 = p01 + p23 * r2;
    let q1 = p45 + p67 * r2;
    let q2 = p89 + p1011 * r2;
    let low = q0 + q1 * r4;
    let high = q2 + p1213 * r4;
    let p = low + high * r8;
    // −1022 ≤ n ≤ 0 here, so the biased exponent is in 1 … 1023.
    let scale = f64::from_bits(((n as i64 + 1023) as u64) << 52);
    p * scale
}

/// ln q for a positive normal q, to about 1 ulp.
///
/// q = 2ᵏ·m with m ∈ [√½, √2), f = (m − 1)/(m + 1), ln m = 2·atanh f =
/// 2f·(1 + f²/3 + f⁴/5 + … + f²⁰/21) (truncation < 2e-19 since f² ≤ 0.0295), and
/// ln q = k·ln 2 + ln m.
#[inline]
fn ln_normal(q: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    const MANTISSA: u64 = 0x000F_FFFF_FFFF_FFFF;
    const ONE: u64 = 0x3FF0_0000_0000_0000;
    let bits = q.to_bits();
    let mut k = ((bits >> 52) & 0x7FF) as i64 - 1023;
    let mut m = f64::from_bits((bits & MANTISSA) | ONE);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        k += 1;
    }
    let f = (m - 1.0) / (m + 1.0);
    let s = f * f;
    let s2 = s * s;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let a = (1.0 + s / 3.0) + (1.0 / 5.0 + s / 7.0) * s2;
    let b = (1.0 / 9.0 + s / 11.0) + (1.0 / 13.0 + s / 15.0) * s2;
    let c = (1.0 / 17.0 + s / 19.0) + (1.0 / 21.0) * s2;
    let series = a + b * s4 + c * s8;
    let k = k as f64;
    k * LN2_HI + (2.0 * f * series + k * LN2_LO)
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
            let (g_ref, ratio_ref) = (big_g(x).sqrt(), sqrt_g_over_g_prime(x));
            for (fused, reference) in [(sqrt_g, g_ref), (ratio, ratio_ref)] {
                assert!(fused.is_finite(), "x = {x}");
                if reference == 0.0 {
                    assert_eq!(fused, 0.0, "x = {x}");
                } else {
                    let relative = (fused - reference).abs() / reference.abs();
                    assert!(
                        relative <= 1e-12,
                        "x = {x}: {fused} vs {reference} ({relative:e})"
                    );
                }
            }
            if x < SERIES_LIMIT {
                assert_eq!(
                    (sqrt_g, ratio),
                    (g_ref, ratio_ref),
                    "series below the switch"
                );
            }
        }
    }

    #[test]
    fn inlined_exp_and_ln_are_accurate() {
        let mut y = -0.5;
        while y > -708.0 {
            let (fast, libm) = (exp_negative(y), y.exp());
            assert!(
                (fast - libm).abs() <= 4e-16 * libm,
                "exp({y}): {fast} vs {libm}"
            );
            let q = -y * 1.37;
            let (fast, libm) = (ln_normal(q), q.ln());
            assert!(
                (fast - libm).abs() <= 4e-16 * libm.abs(),
                "ln({q}): {fast} vs {libm}"
            );
            y = y * 1.013 - 1e-3;
        }
        assert_eq!(exp_negative(-709.0), 0.0);
        assert_eq!(exp_negative(f64::NEG_INFINITY), 0.0);
        for q in [
            1.0,
            1.5,
            2.0,
            std::f64::consts::SQRT_2,
            1e300,
            f64::MIN_POSITIVE,
        ] {
            assert!(
                (ln_normal(q) - q.ln()).abs() <= 4e-16 * q.ln().abs().max(1.0),
                "ln({q})"
            );
        }
    }
}
