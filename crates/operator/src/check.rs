//! The Bezout identity and the robust condition of RRCF (paper, Section 2).

use num_traits::Float;

use crate::{LipschitzEstimate, LipschitzEstimator, Norm, Operator, OperatorError, Signal};

/// The largest residual of a Bezout identity A∘N + B∘D = M over a set of quasi-states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BezoutCheck<F> {
    /// max over the signals of sup_t |A(N(w)) + B(D(w)) − M(w)|.
    pub absolute: F,
    /// max over the signals of that sup divided by sup_t |M(w)| (the absolute value if M(w) ≡ 0).
    pub relative: F,
    /// Index (into the given signals) of the signal with the largest relative residual.
    pub signal: usize,
    /// The sample of that signal where its residual is largest.
    pub sample: usize,
    /// The norm of the residual: [`Norm::Sup`].
    pub norm: Norm,
}

/// Checks A∘N + B∘D = M (the Bezout identity of Section 2) on each quasi-state in `signals`.
///
/// For M = I pass [`crate::Identity`]. The residual is exact up to rounding when the operators
/// propagate exact derivatives and the signals carry them; otherwise it includes the
/// finite-difference error of [`Signal::derivative`].
///
/// # Errors
/// [`OperatorError::NoSignals`] for an empty set, and any error of the operators.
pub fn check_bezout<F, A, N, B, D, M>(
    a: &A,
    n: &N,
    b: &B,
    d: &D,
    m: &M,
    signals: &[Signal<F>],
) -> Result<BezoutCheck<F>, OperatorError>
where
    F: Float,
    A: Operator<F> + ?Sized,
    N: Operator<F> + ?Sized,
    B: Operator<F> + ?Sized,
    D: Operator<F> + ?Sized,
    M: Operator<F> + ?Sized,
{
    let mut absolute_max = F::zero();
    let mut worst: Option<BezoutCheck<F>> = None;
    for (index, w) in signals.iter().enumerate() {
        let left = a.apply(&n.apply(w)?)?.sum(&b.apply(&d.apply(w)?)?)?;
        let target = m.apply(w)?;
        let residual = left.difference(&target)?;
        let (sample, absolute) = residual.values().iter().map(|r| r.abs()).enumerate().fold(
            (0, F::zero()),
            |best, (i, r)| if r > best.1 { (i, r) } else { best },
        );
        let scale = Norm::Sup.of(&target);
        let relative = if scale > F::zero() {
            absolute / scale
        } else {
            absolute
        };
        absolute_max = absolute_max.max(absolute);
        if worst.is_none_or(|best| relative > best.relative) {
            worst = Some(BezoutCheck {
                absolute,
                relative,
                signal: index,
                sample,
                norm: Norm::Sup,
            });
        }
    }
    let worst = worst.ok_or(OperatorError::NoSignals {
        check: "the Bezout check",
    })?;
    Ok(BezoutCheck {
        absolute: absolute_max,
        ..worst
    })
}

/// The result of [`check_robust`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobustCheck<F> {
    /// The Lipschitz estimate of (A∘(N+ΔN) − A∘N)∘M⁻¹, with its norms and worst pair.
    pub lipschitz: LipschitzEstimate<F>,
    /// Whether the estimate is below 1. The estimate is a lower bound, so `true` is necessary
    /// for the robust condition (in these norms, over this class) but does not prove it;
    /// `false` disproves it.
    pub below_one: bool,
}

/// Estimates ‖(A∘(N+ΔN) − A∘N)∘M⁻¹‖, the robust condition of RRCF (Section 2), which must be < 1.
///
/// `m_inverse` is M⁻¹; for M = I pass [`crate::Identity`], and the quantity is the Lipschitz
/// constant of A∘(N+ΔN) − A∘N (that of A∘ΔN when A is linear). The estimator's norms and the
/// generator's class of signals decide the number: see [`LipschitzEstimator`].
///
/// # Errors
/// Any error of [`LipschitzEstimator::estimate`].
pub fn check_robust<F, A, N, DN, MI, G>(
    a: &A,
    n: &N,
    delta_n: &DN,
    m_inverse: &MI,
    estimator: &LipschitzEstimator,
    generator: G,
) -> Result<RobustCheck<F>, OperatorError>
where
    F: Float,
    A: Operator<F> + ?Sized,
    N: Operator<F> + ?Sized,
    DN: Operator<F> + ?Sized,
    MI: Operator<F> + ?Sized,
    G: FnMut(usize) -> Result<Signal<F>, OperatorError>,
{
    let perturbed = a.after(n.plus(delta_n));
    let nominal = a.after(n);
    let operator = perturbed.minus(nominal).after(m_inverse);
    let lipschitz = estimator.estimate(&operator, generator)?;
    Ok(RobustCheck {
        below_one: lipschitz.estimate < F::one(),
        lipschitz,
    })
}
