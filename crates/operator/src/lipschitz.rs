//! A sampling estimator of Lipschitz constants (the operator norm ‖P‖ of the paper's Section 2).

use num_traits::Float;

use crate::signal::as_f64;
use crate::{Norm, Operator, OperatorError, Signal};

/// Estimates the Lipschitz constant
/// ‖P‖ = sup_{w≠w̃} ‖P(w) − P(w̃)‖_out / ‖w − w̃‖_in (paper, Section 2) over a class of signals.
///
/// The class is given by a generator `index → signal`; index `2p` and `2p + 1` form the p-th pair.
/// Each pair is then refined by a seeded hill climb that keeps the largest ratio found: it either
/// halves the pair's difference (w̃ ← (w + w̃)/2) or moves one signal a random fraction in (0, ½)
/// towards another generated signal. Refinement therefore stays inside the convex hull of the
/// generated signals, and the operator must accept those. Candidates closer than √ε (relative,
/// in the input norm) are skipped, so the ratio is not dominated by rounding.
///
/// **The result is a lower bound on the true constant** (up to rounding, about 1e-11 relative
/// for f64): it is the largest ratio over the pairs actually evaluated. It is deterministic for a given generator, settings and seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LipschitzEstimator {
    input_norm: Norm,
    output_norm: Norm,
    pairs: usize,
    refinement_steps: usize,
    seed: u64,
}

/// The worst pair of signals an estimate found.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstPair<F> {
    /// The first signal of the pair (after refinement).
    pub first: Signal<F>,
    /// The second signal of the pair (after refinement).
    pub second: Signal<F>,
    /// ‖first − second‖ in the input norm.
    pub input_distance: F,
    /// ‖P(first) − P(second)‖ in the output norm.
    pub output_distance: F,
    /// The generator indices the pair started from.
    pub generator_indices: (usize, usize),
}

/// The result of [`LipschitzEstimator::estimate`].
#[derive(Debug, Clone, PartialEq)]
pub struct LipschitzEstimate<F> {
    /// The largest ratio found: a lower bound on the Lipschitz constant.
    pub estimate: F,
    /// The norm on the input signals.
    pub input_norm: Norm,
    /// The norm on the output signals.
    pub output_norm: Norm,
    /// How many generated pairs were refined.
    pub pairs: usize,
    /// How many ratios were evaluated in all (initial pairs and refinement candidates).
    pub evaluations: usize,
    /// The pair that attains [`LipschitzEstimate::estimate`].
    pub worst: WorstPair<F>,
}

/// SplitMix64: a tiny seeded generator for the refinement moves.
#[derive(Debug)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1_u64 << 53) as f64
    }

    /// Uniform in 0 … n − 1 (n ≥ 1).
    fn below(&mut self, n: usize) -> usize {
        let n = n.max(1) as u64;
        usize::try_from(self.next_u64() % n).unwrap_or(0)
    }
}

struct Candidate<F> {
    first: Signal<F>,
    second: Signal<F>,
    input_distance: F,
    output_distance: F,
}

impl<F: Float> Candidate<F> {
    fn ratio(&self) -> F {
        self.output_distance / self.input_distance
    }
}

impl LipschitzEstimator {
    /// An estimator with the given norms, 32 pairs, 32 refinement steps per pair and seed 0.
    #[must_use]
    pub fn new(input_norm: Norm, output_norm: Norm) -> Self {
        Self {
            input_norm,
            output_norm,
            pairs: 32,
            refinement_steps: 32,
            seed: 0,
        }
    }

    /// Sets the number of generated pairs.
    ///
    /// # Errors
    /// [`OperatorError::InvalidParameter`] if `pairs` is 0 or so large that the `2·pairs`
    /// generated signals cannot be counted (more than `usize::MAX / 2`).
    pub fn with_pairs(mut self, pairs: usize) -> Result<Self, OperatorError> {
        if pairs == 0 || pairs > usize::MAX / 2 {
            return Err(OperatorError::InvalidParameter {
                name: "pairs",
                value: pairs as f64,
                expected: "at least one pair of signals and at most usize::MAX / 2 pairs \
                           (32 is the default)",
            });
        }
        self.pairs = pairs;
        Ok(self)
    }

    /// Sets the number of hill-climb steps per pair (0 disables refinement).
    #[must_use]
    pub fn with_refinement_steps(mut self, steps: usize) -> Self {
        self.refinement_steps = steps;
        self
    }

    /// Sets the seed of the refinement moves.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The norm on the input signals.
    #[must_use]
    pub fn input_norm(&self) -> Norm {
        self.input_norm
    }

    /// The norm on the output signals.
    #[must_use]
    pub fn output_norm(&self) -> Norm {
        self.output_norm
    }

    /// Estimates the Lipschitz constant of `op` over the signals `generator(0)`, `generator(1)`, ….
    ///
    /// # Errors
    /// Errors of the generator or the operator, grid mismatches between generated signals,
    /// [`OperatorError::NormOverflow`] if the input distance of a pair exceeds the float range,
    /// and [`OperatorError::NoDistinctPairs`] if every pair was identical.
    pub fn estimate<F, O, G>(
        &self,
        op: &O,
        mut generator: G,
    ) -> Result<LipschitzEstimate<F>, OperatorError>
    where
        F: Float,
        O: Operator<F> + ?Sized,
        G: FnMut(usize) -> Result<Signal<F>, OperatorError>,
    {
        let pool = (0..2 * self.pairs)
            .map(&mut generator)
            .collect::<Result<Vec<_>, _>>()?;
        let outputs = pool
            .iter()
            .map(|w| op.apply(w))
            .collect::<Result<Vec<_>, _>>()?;
        let mut rng = SplitMix64(self.seed);
        let mut evaluations = 0;
        let mut best: Option<(Candidate<F>, (usize, usize))> = None;
        let half = F::one() / (F::one() + F::one());
        for (p, (inputs, images)) in pool
            .chunks_exact(2)
            .zip(outputs.chunks_exact(2))
            .enumerate()
        {
            let ([w, w_tilde], [y, y_tilde]) = (inputs, images) else {
                continue;
            };
            evaluations += 1;
            let mut current = self.candidate(w.clone(), w_tilde.clone(), y, y_tilde)?;
            for _ in 0..self.refinement_steps {
                let Some(cur) = &current else { break };
                let (first, second) = match rng.below(3) {
                    0 => (
                        cur.first.clone(),
                        cur.first.linear_combination(half, &cur.second, half)?,
                    ),
                    mv => {
                        let target = pool.get(rng.below(pool.len())).unwrap_or(w);
                        let t = F::from(0.5 * rng.unit()).unwrap_or(half);
                        let toward = |s: &Signal<F>| s.linear_combination(F::one() - t, target, t);
                        if mv == 1 {
                            (cur.first.clone(), toward(&cur.second)?)
                        } else {
                            (toward(&cur.first)?, cur.second.clone())
                        }
                    }
                };
                evaluations += 1;
                let (y1, y2) = (op.apply(&first)?, op.apply(&second)?);
                if let Some(next) = self.candidate(first, second, &y1, &y2)?
                    && next.ratio() > cur.ratio()
                {
                    current = Some(next);
                }
            }
            if let Some(found) = current
                && best.as_ref().is_none_or(|(b, _)| found.ratio() > b.ratio())
            {
                best = Some((found, (2 * p, 2 * p + 1)));
            }
        }
        let (worst, generator_indices) =
            best.ok_or(OperatorError::NoDistinctPairs { pairs: self.pairs })?;
        Ok(LipschitzEstimate {
            estimate: worst.ratio(),
            input_norm: self.input_norm,
            output_norm: self.output_norm,
            pairs: self.pairs,
            evaluations,
            worst: WorstPair {
                input_distance: worst.input_distance,
                output_distance: worst.output_distance,
                first: worst.first,
                second: worst.second,
                generator_indices,
            },
        })
    }

    /// The pair's distances, or `None` if the inputs are too close to give a meaningful ratio.
    fn candidate<F: Float>(
        &self,
        first: Signal<F>,
        second: Signal<F>,
        y1: &Signal<F>,
        y2: &Signal<F>,
    ) -> Result<Option<Candidate<F>>, OperatorError> {
        let input_distance = self.input_norm.of(&first.difference(&second)?);
        if input_distance.is_infinite() {
            return Err(OperatorError::NormOverflow {
                norm: self.input_norm,
            });
        }
        let scale = self.input_norm.of(&first) + self.input_norm.of(&second);
        // Also skips a NaN distance.
        if input_distance.partial_cmp(&(F::epsilon().sqrt() * scale))
            != Some(std::cmp::Ordering::Greater)
        {
            return Ok(None);
        }
        let output_distance = self.output_norm.of(&y1.difference(y2)?);
        if !(output_distance / input_distance).is_finite() {
            return Err(OperatorError::NonFinite {
                channel: "value",
                index: 0,
                value: as_f64(output_distance / input_distance),
            });
        }
        Ok(Some(Candidate {
            first,
            second,
            input_distance,
            output_distance,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pointwise;

    fn constant(value: f64) -> Result<Signal<f64>, OperatorError> {
        Signal::new(vec![value; 4], 0.1)
    }

    #[test]
    fn linear_maps_have_their_gain() {
        let triple = Pointwise::new(|x: f64| -3.0 * x);
        let est = LipschitzEstimator::new(Norm::Sup, Norm::Sup)
            .estimate(&triple, |i| constant(i as f64))
            .unwrap();
        approx::assert_relative_eq!(est.estimate, 3.0, max_relative = 1e-9);
        assert_eq!(est.pairs, 32);
        assert_eq!(est.input_norm, Norm::Sup);
    }

    #[test]
    fn identical_pairs_are_reported() {
        let est = LipschitzEstimator::new(Norm::Sup, Norm::Sup)
            .with_pairs(2)
            .unwrap()
            .estimate(&crate::Identity, |_| constant(1.0));
        assert_eq!(est, Err(OperatorError::NoDistinctPairs { pairs: 2 }));
        assert!(
            LipschitzEstimator::new(Norm::Sup, Norm::Sup)
                .with_pairs(0)
                .is_err()
        );
    }

    #[test]
    fn splitmix_is_stable() {
        // Value stability: the refinement stream must not change silently.
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert!(r.unit() < 1.0);
    }
}
