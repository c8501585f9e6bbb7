//! Piecewise polynomial interpolants of √G(x)/x and √G(x)/G′(x) on [0, [`TABLE_END`]]: the
//! simulator's hot loop evaluates K(x) and N(x) four times per control period, and a short
//! polynomial is several times cheaper than the `exp`, `ln`, `sqrt` and divisions of the
//! closed forms.
//!
//! Both functions are even and analytic on the real line (√(G/x²) and √(G/G′²), G even with
//! G(x) = x²/8 + O(x⁴)), bounded away from 0 and growing like √x, so an interpolant in each
//! interval of width 1/16 keeps the *relative* error uniform, down to x = 0 itself. Interval i is
//! centred at i/16; on it each function is the degree-5 Chebyshev interpolant in the local
//! variable t = 16·x − i ∈ [−½, ½], stored in powers of t and evaluated by Estrin's scheme
//! (three independent mul-add pairs, then two levels, so the dependency chain is short). The
//! interpolation error is below 1e-16 relative (degree 5 at width 1/16 against 40-digit
//! values, computed when the table was designed); the samples come from [`accurate`], a long
//! Taylor series below x = 2 and the closed forms above. The unit tests hold the table to
//! `accurate` within 2e-15 relative (about 9 roundings) and to the crate's own functions within their errors.
//!
//! The table (257 intervals × 12 coefficients, 24 KiB) is built once, on first use: nothing
//! here can fail.

use std::sync::OnceLock;

use super::{sqrt_big_g, sqrt_g_over_g_prime};

/// The table covers 0 ≤ x < `TABLE_END`; past it (and for x < 0, outside the plant's domain)
/// the closed forms are used.
pub const TABLE_END: f64 = 16.0;

/// Intervals per unit of x.
const PER_UNIT: f64 = 16.0;

/// Interval centres 0, 1/16, …, 16, so that [0, 16) lies inside the intervals.
const INTERVALS: usize = 257;

/// Degree of each interpolant.
const DEGREE: usize = 5;

/// Adding this to a float s in [0, 2⁵¹) rounds s to the nearest integer n (ties to even) and
/// leaves n in the low mantissa bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²

/// Mask of the mantissa bits below 2⁵¹.
const LOW_BITS: u64 = (1 << 51) - 1;

/// Coefficients of one interval, interleaved `[k][function]`: function 0 is √G/x, function 1
/// is √G/G′, both in powers of t.
type Interval = [[f64; 2]; DEGREE + 1];

static TABLE: OnceLock<Box<[Interval; INTERVALS]>> = OnceLock::new();

/// A handle on the table, built on first use. [`crate::Plant`] keeps one, so that its hot-loop
/// evaluations read the table without the synchronisation of the `OnceLock` each time.
#[derive(Clone, Copy)]
pub(crate) struct Table(&'static [Interval; INTERVALS]);

impl Table {
    /// The table.
    pub(crate) fn get() -> Self {
        Self(TABLE.get_or_init(build))
    }

    /// √G(x) and √G(x)/G′(x) from the table, or `None` if x is outside [0, [`TABLE_END`]) or
    /// NaN.
    #[inline]
    pub(crate) fn lookup(self, x: f64) -> Option<(f64, f64)> {
        if !in_table(x) {
            return None;
        }
        let s = x * PER_UNIT;
        let rounded = s + ROUNDER;
        // Exact: `rounded − ROUNDER` is the integer nearest to s, and t = s − n ∈ [−½, ½].
        let t = s - (rounded - ROUNDER);
        let index = usize::try_from(rounded.to_bits() & LOW_BITS).ok()?;
        let c = self.0.get(index)?;
        let t2 = t * t;
        let t4 = t2 * t2;
        let mut value = [0.0; 2];
        for (f, v) in value.iter_mut().enumerate() {
            let low = c[0][f] + c[1][f] * t;
            let mid = c[2][f] + c[3][f] * t;
            let high = c[4][f] + c[5][f] * t;
            *v = (low + t2 * mid) + t4 * high;
        }
        Some((x * value[0], value[1]))
    }
}

/// The coefficients of the intervals `B` lanes were last evaluated in, kept between
/// evaluations by the lane forms ([`crate::Plant::shape_lanes`],
/// [`crate::Plant::ratio_lanes`]): a state moves little in a control period, so its next
/// evaluations (the RK4 stages, the next period's output) almost always fall in the same
/// interval, and the coefficients are then read from here rather than gathered from the
/// table, lane by lane. The values are the same bits either way.
#[derive(Debug, Clone, Copy)]
pub struct LaneIntervals<const B: usize> {
    /// Each lane's interval centre n (the interval's index as a float, exact; NaN: none
    /// yet), so that t = 16·x − n needs one subtraction once the interval is known.
    centre: [f64; B],
    /// Its coefficients, `[function][k][lane]`.
    c: [[[f64; B]; DEGREE + 1]; 2],
    /// Whether every centre is one of 1 … 255, whose intervals lie inside [0, [`TABLE_END`]):
    /// then lanes that hold their intervals are all inside the table.
    interior: bool,
}

impl<const B: usize> Default for LaneIntervals<B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const B: usize> LaneIntervals<B> {
    /// Nothing kept: the first evaluation gathers every lane.
    #[must_use]
    pub fn new() -> Self {
        Self {
            centre: [f64::NAN; B],
            c: [[[0.0; B]; DEGREE + 1]; 2],
            interior: false,
        }
    }

    /// Forgets lane `lane`'s interval (its state was replaced): the block's next evaluation
    /// gathers again. Out-of-range lanes are ignored.
    pub fn forget(&mut self, lane: usize) {
        if let Some(centre) = self.centre.get_mut(lane) {
            *centre = f64::NAN;
        }
    }

    /// Whether every lane of `p` lies in the interval kept for it (a NaN centre never does).
    /// Compared as floats, so that the check stays in vector registers.
    #[inline(always)]
    fn holds(&self, p: &LanePoints<B>) -> bool {
        all_equal(&p.centre, &self.centre)
    }
}

/// Whether x lies in the table, 0 ≤ x < [`TABLE_END`] (false for NaN).
#[inline(always)]
pub(crate) fn in_table(x: f64) -> bool {
    (0.0..TABLE_END).contains(&x)
}

/// Whether every lane's x lies in the table, four lanes (one AVX2 vector) at a time with an
/// exit at the first four with a lane outside (each four one vector test and a branch).
/// Flags kept lane by lane in a `[bool; 8]` were slower: the compiler built them bit by bit
/// in a general register. [`Table::ratio_lanes`] tests x itself, not `p.x = x` as
/// [`Table::lookup_lanes`] does with [`all_equal`]: that took 3 % more instructions at 10
/// lanes.
#[inline(always)]
fn all_in_table<const B: usize>(x: &[f64; B]) -> bool {
    for four in x.chunks(4) {
        let mut all = true;
        for &x in four {
            all &= in_table(x);
        }
        if !all {
            return false;
        }
    }
    true
}

/// Whether a and b are equal lane by lane, four lanes at a time as in [`all_in_table`]. A fold
/// over a block of 12 lanes packed the flags to bytes first, and a closure-generic form of
/// these two compiled slower for blocks of 12.
#[inline(always)]
fn all_equal<const B: usize>(a: &[f64; B], b: &[f64; B]) -> bool {
    for (a, b) in a.chunks(4).zip(b.chunks(4)) {
        let mut all = true;
        for i in 0..a.len() {
            all &= a[i] == b[i];
        }
        if !all {
            return false;
        }
    }
    true
}

/// Where `B` lanes fall in the table: x (0 outside), s = 16·x and the interval's centre n
/// (t = s − n); s and n are meaningless for a lane outside.
struct LanePoints<const B: usize> {
    x: [f64; B],
    s: [f64; B],
    centre: [f64; B],
}

#[allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
)]
impl Table {
    /// [`Table::lookup`] of `B` lanes at once, for the simulator's vector kernel: per lane
    /// √G(x) and √G(x)/G′(x), bit-identical to `lookup`, and whether every lane's x was inside
    /// the table (a lane outside, [`in_table`] false, gets the values of x = 0; the caller
    /// uses the closed forms there).
    ///
    /// Each step is the scalar step on every lane (no fused multiply-add, the same order), so
    /// the compiler can vectorize the arithmetic; the coefficients are gathered. t = s − n
    /// takes n from `kept` (the same value once the check passed), so the chain from x to t
    /// does not wait for the rounding that finds the interval.
    #[inline(always)]
    pub(crate) fn lookup_lanes<const B: usize>(
        self,
        x: &[f64; B],
        kept: &mut LaneIntervals<B>,
    ) -> ([f64; B], [f64; B], bool) {
        let points = Self::points(x);
        // p.x = x exactly for the lanes inside the table (0 for the others, where x ≠ 0).
        let inside = all_equal(&points.x, x);
        if !kept.holds(&points) {
            kept.c = [self.gather(&points, 0), self.gather(&points, 1)];
            kept.centre = points.centre;
            // Centre n holds the x with 16·x within ½ of n (ties to even: n = 1 takes
            // 1/32 < x, n = 255 takes x < 15.96875): inside the table for n in 1 … 255.
            kept.interior = points
                .centre
                .iter()
                .all(|n| (1.0..=(INTERVALS - 2) as f64).contains(n));
        }
        let t = local(&points.s, &kept.centre);
        // One loop for both interpolants and the product: with the polynomials in a loop of
        // their own, their results went through the stack and came back in odd-sized pieces
        // the stores could not forward.
        let mut sqrt_g = [0.0; B];
        let mut ratio = [0.0; B];
        for i in 0..B {
            sqrt_g[i] = points.x[i] * estrin_at(&kept.c[0], i, t[i]);
            ratio[i] = estrin_at(&kept.c[1], i, t[i]);
        }
        (sqrt_g, ratio, inside)
    }

    /// The second half of [`Table::lookup_lanes`] only: √G(x)/G′(x) per lane, and whether
    /// every lane's x was inside the table; the coefficients from `kept` if every lane is in
    /// its kept interval, else gathered (half of them, and `kept` unchanged). Lanes that hold
    /// kept intervals inside the table are inside it, unchecked.
    #[inline(always)]
    pub(crate) fn ratio_lanes<const B: usize>(
        self,
        x: &[f64; B],
        kept: &LaneIntervals<B>,
    ) -> ([f64; B], bool) {
        let points = Self::points(x);
        if kept.holds(&points) {
            let ratio = estrin(&kept.c[1], &local(&points.s, &kept.centre));
            (ratio, kept.interior || all_in_table(x))
        } else {
            let ratio = estrin(&self.gather(&points, 1), &local(&points.s, &points.centre));
            (ratio, all_in_table(x))
        }
    }

    /// The lanes' intervals and local variables, as [`Table::lookup`] computes them.
    #[inline(always)]
    fn points<const B: usize>(x: &[f64; B]) -> LanePoints<B> {
        let mut p = LanePoints {
            x: [0.0; B],
            s: [0.0; B],
            centre: [0.0; B],
        };
        for i in 0..B {
            p.x[i] = if in_table(x[i]) { x[i] } else { 0.0 };
            // From x itself, not from the selected value, so that t does not wait for the
            // test: a lane outside gets a meaningless s and n (any float, NaN included, and
            // `gather` clamps the index), and its values are replaced by the caller.
            p.s[i] = x[i] * PER_UNIT;
            // Exact: the integer nearest to s, 0 ≤ n ≤ 256 for x in [0, 16).
            p.centre[i] = (p.s[i] + ROUNDER) - ROUNDER;
        }
        p
    }

    /// The coefficients of interpolant `f` (0: √G/x, 1: √G/G′) in each lane's interval; one
    /// gather per coefficient.
    #[inline(always)]
    fn gather<const B: usize>(self, p: &LanePoints<B>, f: usize) -> [[f64; B]; DEGREE + 1] {
        let f = f.min(1);
        let mut index = [0usize; B];
        for i in 0..B {
            // n is an integer in [0, 256]: exact; the `min` only tells the compiler so.
            index[i] = (p.centre[i] as usize).min(INTERVALS - 1);
        }
        let mut c = [[0.0; B]; DEGREE + 1];
        for (k, ck) in c.iter_mut().enumerate() {
            for i in 0..B {
                ck[i] = self.0[index[i]][k][f];
            }
        }
        c
    }
}

/// t = s − n per lane, as [`Table::lookup`] computes it.
#[allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
)]
#[inline(always)]
fn local<const B: usize>(s: &[f64; B], centre: &[f64; B]) -> [f64; B] {
    let mut t = [0.0; B];
    for i in 0..B {
        t[i] = s[i] - centre[i];
    }
    t
}

/// An interpolant with coefficients `c` at the lanes' local variables `t`, by Estrin's
/// scheme as in [`Table::lookup`].
#[allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
)]
#[inline(always)]
fn estrin<const B: usize>(c: &[[f64; B]; DEGREE + 1], t: &[f64; B]) -> [f64; B] {
    let mut v = [0.0; B];
    for i in 0..B {
        v[i] = estrin_at(c, i, t[i]);
    }
    v
}

/// Lane `i` of [`estrin`].
#[inline(always)]
fn estrin_at<const B: usize>(c: &[[f64; B]; DEGREE + 1], i: usize, t: f64) -> f64 {
    let t2 = t * t;
    let t4 = t2 * t2;
    let low = c[0][i] + c[1][i] * t;
    let mid = c[2][i] + c[3][i] * t;
    let high = c[4][i] + c[5][i] * t;
    (low + t2 * mid) + t4 * high
}

/// Every handle points to the one table.
impl PartialEq for Table {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Table")
    }
}

/// [`Table::lookup`] on the shared table.
#[inline]
pub(crate) fn lookup(x: f64) -> Option<(f64, f64)> {
    Table::get().lookup(x)
}

/// Below this |x| the table is sampled from the long series of [`accurate`].
const LONG_SERIES_LIMIT: f64 = 2.0;

/// Terms of the long series.
const TERMS: usize = 24;

/// B₂ₙ/(2n)! for n = 1, …, [`TERMS`]: exact fractions up to n = 7, then
/// (−1)ⁿ⁺¹·2ζ(2n)/(2π)²ⁿ with ζ(2n) summed to 20 terms (error below 1e-20).
fn bernoulli_over_factorial() -> [f64; TERMS] {
    let mut c = [0.0; TERMS];
    let exact = [
        1.0 / 12.0,
        -1.0 / 720.0,
        1.0 / 30_240.0,
        -1.0 / 1_209_600.0,
        1.0 / 47_900_160.0,
        -691.0 / 1_307_674_368_000.0,
        1.0 / 74_724_249_600.0,
    ];
    for (n, cn) in c.iter_mut().enumerate() {
        *cn = match exact.get(n) {
            Some(&value) => value,
            None => {
                let two_n = 2 * (n as i32 + 1);
                let zeta: f64 = (1..=20).rev().map(|k| f64::from(k).powi(-two_n)).sum();
                let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
                sign * 2.0 * zeta / std::f64::consts::TAU.powi(two_n)
            }
        };
    }
    c
}

/// The two tabulated functions at |x| (both are even), √G(x)/|x| and √G(x)/|G′(x)|, as
/// accurately as f64 allows: below [`LONG_SERIES_LIMIT`] from the Taylor series
/// G(x) = Σ B₂ₙ(2n+1)/(2n·(2n)!)·x²ⁿ and G′(x) = Σ B₂ₙ(2n+1)/(2n)!·x²ⁿ⁻¹ (from
/// φ = Σ Bₙxⁿ/n! and ln φ = −x/2 − Σ B₂ₙx²ⁿ/(2n·(2n)!)), whose terms alternate and fall by a
/// factor (x/2π)² at least, so they sum to about one rounding; above it from the closed forms
/// [`sqrt_big_g`] and [`sqrt_g_over_g_prime`], which no longer cancel much there (about 1e-15).
/// The crate's short series (6 terms, to 2e-13 at x = ½) and the closed form just above ½
/// (about 1e-14) are less accurate than this, so the table is sampled here instead.
fn accurate(x: f64, series: &[f64; TERMS]) -> [f64; 2] {
    let x = x.abs();
    if x >= LONG_SERIES_LIMIT {
        return [sqrt_big_g(x) / x, sqrt_g_over_g_prime(x)];
    }
    let x2 = x * x;
    let (mut g_over_x2, mut g_prime_over_x) = (0.0, 0.0);
    for (n, c) in series.iter().enumerate().rev() {
        let two_n = 2.0 * (n as f64 + 1.0);
        g_over_x2 = g_over_x2 * x2 + c * (two_n + 1.0) / two_n;
        g_prime_over_x = g_prime_over_x * x2 + c * (two_n + 1.0);
    }
    let f1 = g_over_x2.sqrt();
    [f1, f1 / g_prime_over_x]
}

/// Chebyshev interpolation of [`accurate`] on every interval, converted to powers of t.
fn build() -> Box<[Interval; INTERVALS]> {
    const NODES: usize = DEGREE + 1;
    // T_k(2t) in powers of t, by T_{k+1}(u) = 2u·T_k(u) − T_{k−1}(u) with u = 2t: integer
    // coefficients, exact in f64.
    let mut basis = [[0.0f64; NODES]; NODES];
    basis[0][0] = 1.0;
    basis[1][1] = 2.0;
    for k in 1..DEGREE {
        for j in 0..NODES {
            let shifted = if j == 0 { 0.0 } else { 4.0 * basis[k][j - 1] };
            basis[k + 1][j] = shifted - basis[k - 1][j];
        }
    }
    let series = bernoulli_over_factorial();
    // Chebyshev nodes on t ∈ [−½, ½] and the angles that give T_k at them.
    let angles: Vec<f64> = (0..NODES)
        .map(|j| std::f64::consts::PI * (j as f64 + 0.5) / NODES as f64)
        .collect();
    let mut table = Box::new([[[0.0; 2]; NODES]; INTERVALS]);
    for (i, interval) in table.iter_mut().enumerate() {
        *interval = {
            let centre = i as f64;
            let samples: Vec<[f64; 2]> = angles
                .iter()
                .map(|angle| accurate((centre + 0.5 * angle.cos()) / PER_UNIT, &series))
                .collect();
            let mut interval = [[0.0; 2]; NODES];
            for f in 0..2 {
                for (k, polynomial) in basis.iter().enumerate() {
                    let scale = if k == 0 { 1.0 } else { 2.0 } / NODES as f64;
                    let chebyshev: f64 = samples
                        .iter()
                        .zip(&angles)
                        .map(|(sample, angle)| sample[f] * (k as f64 * angle).cos())
                        .sum::<f64>()
                        * scale;
                    for (row, coefficient) in interval.iter_mut().zip(polynomial) {
                        row[f] += chebyshev * coefficient;
                    }
                }
            }
            interval
        };
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest relative deviation of the table from `exact` on `xs`, per function.
    fn worst(xs: impl Iterator<Item = f64>, exact: impl Fn(f64) -> [f64; 2]) -> [f64; 2] {
        let mut worst = [0.0f64; 2];
        for x in xs {
            let (sqrt_g, ratio) = lookup(x).expect("inside the table");
            let [f1, f2] = exact(x);
            for (w, (value, exact)) in worst.iter_mut().zip([(sqrt_g, f1 * x), (ratio, f2)]) {
                if exact != 0.0 {
                    *w = w.max((value - exact).abs() / exact);
                }
            }
        }
        worst
    }

    /// Dense, off the nodes and across every interval boundary.
    fn dense() -> impl Iterator<Item = f64> {
        (0..1_600_000).map(|i| f64::from(i) * 1e-5 + 3.3e-7)
    }

    #[test]
    fn the_table_matches_the_accurate_functions_to_a_few_roundings() {
        let series = bernoulli_over_factorial();
        let [g, ratio] = worst(dense(), |x| accurate(x, &series));
        // Measured: 1.6e-15 at most (x = 9.2 and 2.03, where the closed forms are the samples).
        assert!(g < 2e-15 && ratio < 2e-15, "{g:e} {ratio:e}");
    }

    #[test]
    fn the_table_matches_the_crates_closed_forms_and_series_within_their_errors() {
        let [g, ratio] = worst(dense(), |x| [sqrt_big_g(x) / x, sqrt_g_over_g_prime(x)]);
        // The 6-term series is good to 2e-13 just below ½, the closed form to 1e-14 above.
        assert!(g < 2e-13 && ratio < 2e-13, "{g:e} {ratio:e}");
        let far = dense().filter(|&x| x > LONG_SERIES_LIMIT);
        let [g, ratio] = worst(far, |x| [sqrt_big_g(x) / x, sqrt_g_over_g_prime(x)]);
        assert!(g < 2e-15 && ratio < 2e-15, "{g:e} {ratio:e}");
    }

    #[test]
    fn the_long_series_agrees_with_forty_digit_values() {
        // mpmath, 40 digits: √G(x)/x and √G(x)/G′(x).
        let series = bernoulli_over_factorial();
        for (x, f1, f2) in [
            (0.5, 0.352_942_444_379_566_678_3, 1.421_560_112_538_812_645),
            (1.5, 0.348_251_383_119_010_734_7, 1.478_977_694_203_930_473),
            (
                1.999,
                0.344_419_117_235_760_395_7,
                1.527_196_188_529_135_357,
            ),
        ] {
            let [a1, a2] = accurate(x, &series);
            assert!(
                (a1 - f1).abs() < 4e-16 * f1 && (a2 - f2).abs() < 4e-16 * f2,
                "x = {x}"
            );
        }
    }

    #[test]
    fn near_zero_the_table_keeps_full_relative_accuracy() {
        let series = bernoulli_over_factorial();
        let xs = (0..=300).map(|i| 10f64.powf(-f64::from(i)));
        let [g, ratio] = worst(xs, |x| accurate(x, &series));
        assert!(g < 1e-15 && ratio < 1e-15, "{g:e} {ratio:e}");
        let (g0, ratio0) = lookup(0.0).expect("inside");
        assert_eq!(g0, 0.0);
        assert!((ratio0 - std::f64::consts::SQRT_2).abs() < 1e-15);
    }

    #[test]
    fn lanes_are_bit_identical_to_single_lookups() {
        let table = Table::get();
        // Lanes outside the table (16, −0.1, NaN, ±∞, ±1e300) beside lanes inside it.
        let xs = [
            0.0,
            1e-300,
            0.03125,
            f64::INFINITY,
            0.5,
            2.0 - 1e-16,
            9.2,
            -1e300,
            15.999,
            16.0,
            -0.1,
            f64::NAN,
            3.7,
            1e300,
            f64::NEG_INFINITY,
        ];
        // One `kept` throughout: every chunk but the first starts from another chunk's
        // intervals, and the ratio is read from the kept coefficients or gathered.
        let mut kept = LaneIntervals::new();
        for chunk in xs.chunks(4) {
            let mut x = [0.0; 4];
            x[..chunk.len()].copy_from_slice(chunk);
            let (stale, stale_inside) = table.ratio_lanes(&x, &kept);
            let (g, ratio, inside) = table.lookup_lanes(&x, &mut kept);
            let (fresh, fresh_inside) = table.ratio_lanes(&x, &kept);
            assert_eq!(stale.map(f64::to_bits), ratio.map(f64::to_bits));
            assert_eq!(fresh.map(f64::to_bits), ratio.map(f64::to_bits));
            let every = x.iter().all(|&x| table.lookup(x).is_some());
            assert_eq!((inside, stale_inside, fresh_inside), (every, every, every));
            for i in 0..4 {
                match table.lookup(x[i]) {
                    Some((g1, r1)) => {
                        assert!(in_table(x[i]), "x = {}", x[i]);
                        assert_eq!(
                            (g[i].to_bits(), ratio[i].to_bits()),
                            (g1.to_bits(), r1.to_bits())
                        );
                    }
                    None => assert!(!in_table(x[i]), "x = {}", x[i]),
                }
            }
        }
        // Nearby points share their interval (the kept coefficients are read), far ones do
        // not (gathered again).
        let mut kept = LaneIntervals::new();
        for x in dense().step_by(997) {
            for x in [x, x + 1e-9, x * (1.0 + 1e-12)] {
                let (g, ratio, _) = table.lookup_lanes(&[x], &mut kept);
                assert_eq!(Some((g[0], ratio[0])), table.lookup(x), "x = {x}");
                let (ratio, _) = table.ratio_lanes(&[x + 1e-10], &kept);
                assert_eq!(
                    Some(ratio[0]),
                    table.lookup(x + 1e-10).map(|v| v.1),
                    "x = {x}"
                );
            }
        }
        // A forgotten lane is gathered again.
        let mut kept = LaneIntervals::new();
        let (_, before, _) = table.lookup_lanes(&[3.0, 3.0], &mut kept);
        kept.forget(1);
        kept.forget(7);
        assert!(kept.centre[1].is_nan());
        let (_, after, _) = table.lookup_lanes(&[3.0, 3.0], &mut kept);
        assert_eq!(before.map(f64::to_bits), after.map(f64::to_bits));
    }

    #[test]
    fn outside_the_table_there_is_no_value() {
        for x in [-1e-300, -0.1, TABLE_END, 1e6, f64::INFINITY, f64::NAN] {
            assert_eq!(lookup(x), None, "x = {x}");
        }
        assert!(lookup(TABLE_END * (1.0 - f64::EPSILON)).is_some());
    }

    #[test]
    fn the_interpolants_are_continuous_across_interval_boundaries() {
        for i in 1..INTERVALS - 1 {
            let boundary = (i as f64 + 0.5) / PER_UNIT;
            let below = lookup(boundary * (1.0 - 1e-15)).expect("inside");
            let above = lookup(boundary * (1.0 + 1e-15)).expect("inside");
            for (b, a) in [(below.0, above.0), (below.1, above.1)] {
                assert!((b - a).abs() <= 4e-14 * a, "x = {boundary}: {b} vs {a}");
            }
        }
    }

    #[test]
    fn ratios_in_kept_intervals_inside_the_table_skip_the_check_and_only_those() {
        // Centres 1 … 255 are inside [0, 16) however x lies in them; centre 0 holds x < 0 and
        // centre 256 x ≥ 16 too (16·x = 0.5 and 255.5 round to the even 0 and 256), so a
        // kept interval there must not skip the check.
        let table = Table::get();
        let below = |v: f64| f64::from_bits(v.to_bits() - 1);
        let above = |v: f64| f64::from_bits(v.to_bits() + 1);
        let interior = [above(1.0 / 32.0), 3.0, 7.5, below(255.5 / 16.0)];
        for x in [
            interior,
            [1.0 / 32.0, 3.0, 7.5, 9.0],
            [-0.01, 3.0, 7.5, 9.0],
            [3.0, 255.5 / 16.0, 7.5, 9.0],
            [3.0, 7.5, below(16.0), 9.0],
            [3.0, 7.5, 16.0, 9.0],
        ] {
            let every = x.iter().all(|&x| table.lookup(x).is_some());
            let (_, gathered) = table.ratio_lanes(&x, &LaneIntervals::new());
            assert_eq!(gathered, every, "{x:?}: gathered");
            let mut kept = LaneIntervals::new();
            let (g, ratio, inside) = table.lookup_lanes(&x, &mut kept);
            assert_eq!(kept.interior, x == interior, "{x:?}");
            let (fresh, fresh_inside) = table.ratio_lanes(&x, &kept);
            assert_eq!((inside, fresh_inside), (every, every), "{x:?}");
            for i in 0..4 {
                if let Some((g1, r1)) = table.lookup(x[i]) {
                    assert_eq!(g[i].to_bits(), g1.to_bits(), "x = {}", x[i]);
                    assert_eq!(ratio[i].to_bits(), r1.to_bits(), "x = {}", x[i]);
                    assert_eq!(fresh[i].to_bits(), r1.to_bits(), "x = {}", x[i]);
                }
            }
        }
    }
}
