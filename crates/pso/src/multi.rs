//! The problem side of the multi-objective solver: several objectives, all minimized, and
//! optional inequality constraints.

use std::convert::Infallible;
use std::fmt;

use crate::Batch;

/// A problem of `M = `[`MultiFitness::objective_count`] objectives `f_1(x) … f_M(x)`, all
/// minimized, and optionally `k = `[`MultiFitness::constraint_count`] inequality constraints
/// `g_j(x) <= 0`. The user supplies it; [`crate::Mopso`] owns the loop.
///
/// Only [`MultiFitness::objective_count`] and [`MultiFitness::evaluate`] are required.
/// Override [`MultiFitness::evaluate_batch`] to evaluate several particles together (several
/// closed-loop simulations in lockstep, say).
///
/// An evaluation fails when it returns `Err` or leaves a NaN among its objective or constraint
/// values; a failed evaluation is counted ([`crate::MopsoResult::failed_evaluations`]), never
/// replaces a personal best and never enters the archive.
///
/// Closures `Fn(&[f64]) -> [f64; M]` implement this trait with `M` objectives; a closure that
/// returns a `Vec<f64>` does through [`Objectives`].
///
/// # Examples
///
/// ```
/// use std::convert::Infallible;
/// use pso::MultiFitness;
///
/// /// BNH (Binh and Korn 1997), two objectives and two constraints over [0, 5] × [0, 3].
/// struct Bnh;
/// impl MultiFitness for Bnh {
///     type Error = Infallible;
///     fn objective_count(&self) -> usize {
///         2
///     }
///     fn evaluate(&self, x: &[f64], f: &mut [f64]) -> Result<(), Infallible> {
///         f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
///         f[1] = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
///         Ok(())
///     }
///     fn constraint_count(&self) -> usize {
///         2
///     }
///     fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), Infallible> {
///         g[0] = (x[0] - 5.0).powi(2) + x[1] * x[1] - 25.0;
///         g[1] = 7.7 - (x[0] - 8.0).powi(2) - (x[1] + 3.0).powi(2);
///         Ok(())
///     }
/// }
///
/// let mut f = [0.0; 2];
/// Bnh.evaluate(&[1.0, 1.0], &mut f)?;
/// assert_eq!(f, [8.0, 32.0]);
/// // A closure returning an array is a problem too.
/// let schaffer = |x: &[f64]| [x[0] * x[0], (x[0] - 2.0) * (x[0] - 2.0)];
/// assert_eq!(schaffer.objective_count(), 2);
/// Ok::<(), Infallible>(())
/// ```
pub trait MultiFitness: Send + Sync {
    /// The error of a failed evaluation.
    type Error: std::error::Error + Send + 'static;

    /// The number `M >= 1` of objectives. The solver reads it once per run; it must not change
    /// during a run.
    fn objective_count(&self) -> usize;

    /// Writes the objective values `f_1(x) … f_M(x)` of `position` into `objectives`
    /// (`objectives.len() == objective_count()`, `position.len()` the configuration's
    /// dimension).
    ///
    /// # Errors
    /// When the objectives cannot be computed; the evaluation then counts as failed.
    fn evaluate(&self, position: &[f64], objectives: &mut [f64]) -> Result<(), Self::Error>;

    /// The number `k` of inequality constraints `g_j(x) <= 0`. Default 0 (unconstrained). Read
    /// once per run.
    fn constraint_count(&self) -> usize {
        0
    }

    /// Writes the constraint values `g_j(x)` of `position` into `values`
    /// (`values.len() == constraint_count()`). `x` is feasible when every `g_j(x) <= 0`; its
    /// violation is `Σ_j max(0, g_j(x))`. Default: writes nothing (for `k = 0`).
    ///
    /// # Errors
    /// When the constraints cannot be computed; the evaluation then counts as failed.
    fn constraints(&self, position: &[f64], values: &mut [f64]) -> Result<(), Self::Error> {
        let _ = (position, values);
        Ok(())
    }

    /// Evaluates a batch of consecutive particles: particle `j` of `batch` writes its
    /// objectives to `objectives[j·M .. (j+1)·M]`, its constraints to
    /// `constraints[j·k .. (j+1)·k]` and its outcome to `results[j]`. The batches are
    /// [`crate::ConfigBuilder::batch_size`] particles (the last may be shorter) whatever the
    /// thread count; their cutoffs are all `+∞` (there is no early abandon here).
    ///
    /// The solver fills the buffers with NaN before the call, so a value left unwritten fails
    /// the evaluation. Default: [`MultiFitness::evaluate`] and then, if `k > 0`,
    /// [`MultiFitness::constraints`], particle by particle; the first `Err` is the result.
    fn evaluate_batch(
        &self,
        batch: Batch<'_>,
        objectives: &mut [f64],
        constraints: &mut [f64],
        results: &mut [Result<(), Self::Error>],
    ) {
        let n = batch.len();
        if n == 0 {
            return;
        }
        let m = objectives.len() / n;
        let k = constraints.len() / n;
        for (j, (position, result)) in batch.positions().zip(results).enumerate() {
            let Some(f) = objectives.get_mut(j * m..(j + 1) * m) else {
                return;
            };
            *result = self.evaluate(position, f);
            if result.is_ok()
                && k > 0
                && let Some(g) = constraints.get_mut(j * k..(j + 1) * k)
            {
                *result = self.constraints(position, g);
            }
        }
    }
}

impl<F, const M: usize> MultiFitness for F
where
    F: Fn(&[f64]) -> [f64; M] + Send + Sync,
{
    type Error = Infallible;

    fn objective_count(&self) -> usize {
        M
    }

    fn evaluate(&self, position: &[f64], objectives: &mut [f64]) -> Result<(), Infallible> {
        for (slot, value) in objectives.iter_mut().zip(self(position)) {
            *slot = value;
        }
        Ok(())
    }
}

/// A closure `Fn(&[f64]) -> Vec<f64>` as a [`MultiFitness`] of a declared number of
/// objectives. An evaluation returning another number of values fails with
/// [`ObjectiveCountMismatch`].
///
/// ```
/// use pso::{MultiFitness, Objectives};
///
/// let problem = Objectives::new(2, |x: &[f64]| vec![x[0], 1.0 - x[0]]);
/// let mut f = [0.0; 2];
/// problem.evaluate(&[0.25], &mut f)?;
/// assert_eq!(f, [0.25, 0.75]);
/// Ok::<(), pso::ObjectiveCountMismatch>(())
/// ```
#[derive(Clone, Copy)]
pub struct Objectives<F> {
    count: usize,
    function: F,
}

impl<F> fmt::Debug for Objectives<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Objectives")
            .field("count", &self.count)
            .finish_non_exhaustive()
    }
}

impl<F> Objectives<F>
where
    F: Fn(&[f64]) -> Vec<f64> + Send + Sync,
{
    /// The closure `function`, returning `count` objective values.
    #[must_use]
    pub fn new(count: usize, function: F) -> Self {
        Objectives { count, function }
    }
}

impl<F> MultiFitness for Objectives<F>
where
    F: Fn(&[f64]) -> Vec<f64> + Send + Sync,
{
    type Error = ObjectiveCountMismatch;

    fn objective_count(&self) -> usize {
        self.count
    }

    fn evaluate(&self, position: &[f64], objectives: &mut [f64]) -> Result<(), Self::Error> {
        let values = (self.function)(position);
        if values.len() != objectives.len() {
            return Err(ObjectiveCountMismatch {
                expected: objectives.len(),
                found: values.len(),
            });
        }
        objectives.copy_from_slice(&values);
        Ok(())
    }
}

/// The failed evaluation of an [`Objectives`] closure that returned another number of values
/// than it declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectiveCountMismatch {
    /// The declared number of objectives.
    pub expected: usize,
    /// The number of values the closure returned.
    pub found: usize,
}

impl fmt::Display for ObjectiveCountMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the objective closure returned {} values but declares {}: make Objectives::new's \
             count match the length of the closure's Vec",
            self.found, self.expected
        )
    }
}

impl std::error::Error for ObjectiveCountMismatch {}
