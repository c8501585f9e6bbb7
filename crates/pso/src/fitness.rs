//! The problem side: the fitness function `Fit(x)` of Algorithm 1.

use std::convert::Infallible;

/// The outcome of one fitness evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluation {
    /// The full cost `Fit(x)`.
    Complete(f64),
    /// A monotone fitness stopped early because its partial cost reached the cutoff.
    /// `lower_bound` is that partial cost: the full cost is at least this much.
    Abandoned {
        /// The partial cost when the evaluation stopped (`>= cutoff`).
        lower_bound: f64,
    },
}

impl Evaluation {
    /// The full cost, or the lower bound of an abandoned evaluation.
    #[must_use]
    pub fn value(self) -> f64 {
        match self {
            Evaluation::Complete(cost) => cost,
            Evaluation::Abandoned { lower_bound } => lower_bound,
        }
    }
}

/// A fixed batch of particles to evaluate together: their positions and cutoffs.
///
/// Batches are consecutive particles, [`crate::ConfigBuilder::batch_size`] at a time (the last
/// may be shorter), whatever the number of threads.
#[derive(Debug, Clone, Copy)]
pub struct Batch<'a> {
    positions: &'a [f64],
    dimension: usize,
    cutoffs: Option<&'a [f64]>,
}

impl<'a> Batch<'a> {
    /// A batch of `positions.len() / dimension` particles stored one after another. Without
    /// `cutoffs`, every cutoff is `+∞`.
    #[must_use]
    pub fn new(positions: &'a [f64], dimension: usize, cutoffs: Option<&'a [f64]>) -> Self {
        Batch {
            positions,
            dimension: dimension.max(1),
            cutoffs,
        }
    }
    /// Number of particles in the batch.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len() / self.dimension
    }
    /// Whether the batch is empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The positions, one slice of length `l` per particle.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = &'a [f64]> + 'a {
        self.positions.chunks_exact(self.dimension)
    }
    /// The cutoff of each particle: its personal-best cost when early abandon is on and the
    /// fitness is [`Fitness::monotone`], else `+∞` (always `+∞` in generation 0).
    pub fn cutoffs(&self) -> impl ExactSizeIterator<Item = f64> + 'a {
        let n = self.len();
        let cutoffs = self.cutoffs;
        (0..n).map(move |j| {
            cutoffs
                .and_then(|c| c.get(j).copied())
                .unwrap_or(f64::INFINITY)
        })
    }
}

/// The cost `Fit(x)` minimized by the swarm. The user supplies it; [`crate::Pso`] owns the loop.
///
/// Only [`Fitness::cost`] is required. Override [`Fitness::cost_with_cutoff`] and
/// [`Fitness::monotone`] for exact early abandon, and [`Fitness::cost_batch`] to advance several
/// particles together (e.g. several simulations in lockstep).
///
/// A NaN cost or an `Err` ranks as `+∞` and is counted, never compared.
///
/// Closures `Fn(&[f64]) -> f64 + Send + Sync` implement this trait.
///
/// # Constraints
///
/// A constrained problem also overrides [`Fitness::constraint_count`] and
/// [`Fitness::constraints`] (or, for a combined computation,
/// [`Fitness::cost_batch_with_constraints`]). Candidates are then ranked by Deb's feasibility
/// rules (see the crate documentation): feasible beats infeasible, two feasible compare by
/// cost, two infeasible by total violation and then by cost. An unconstrained fitness keeps
/// the defaults, needs no change, and allocates nothing per generation for constraints.
pub trait Fitness: Send + Sync {
    /// The error of a failed evaluation.
    type Error: std::error::Error + Send + 'static;

    /// The cost of one position (`position.len()` = the configuration's dimension).
    ///
    /// # Errors
    /// When the cost cannot be computed; the particle then ranks as `+∞`.
    fn cost(&self, position: &[f64]) -> Result<f64, Self::Error>;

    /// Whether the cost is a sum of non-negative terms, so a partial sum is a lower bound of the
    /// full cost. Only then does the solver pass finite cutoffs. Default `false`.
    fn monotone(&self) -> bool {
        false
    }

    /// The cost of one position, allowed to stop once its partial cost is `>= cutoff` and return
    /// [`Evaluation::Abandoned`] with that partial cost. The cutoff is the particle's own
    /// personal-best cost, which is replaced only by a strictly lower cost, so abandoning
    /// changes nothing in the swarm's trajectory. Default: [`Fitness::cost`], never abandoning.
    ///
    /// # Errors
    /// As [`Fitness::cost`].
    fn cost_with_cutoff(&self, position: &[f64], cutoff: f64) -> Result<Evaluation, Self::Error> {
        let _ = cutoff;
        self.cost(position).map(Evaluation::Complete)
    }

    /// Evaluates a batch; `results[j]` receives particle `j` of the batch
    /// (`results.len() == batch.len()`). Default: [`Fitness::cost_with_cutoff`] particle by
    /// particle. A result left unwritten counts as a failed evaluation.
    fn cost_batch(&self, batch: Batch<'_>, results: &mut [Result<Evaluation, Self::Error>]) {
        for ((position, cutoff), result) in batch.positions().zip(batch.cutoffs()).zip(results) {
            *result = self.cost_with_cutoff(position, cutoff);
        }
    }

    /// The number `k` of inequality constraints `g_j(x) <= 0`, `j = 0 .. k`. Default 0: an
    /// unconstrained problem, for which the solver behaves exactly as without constraints.
    ///
    /// The solver reads it once per run; it must not change during a run.
    fn constraint_count(&self) -> usize {
        0
    }

    /// How many of the [`Fitness::constraint_count`] values are equality constraints
    /// `h(x) = 0`: the last `equality_count()` of them (default 0). An equality counts as
    /// satisfied when `|h(x)| <= δ` ([`crate::ConfigBuilder::equality_tolerance`], default
    /// 1e-4), and its violation is `max(0, |h(x)| − δ)`; the ε-constrained method
    /// ([`crate::ConfigBuilder::epsilon_level`]) relaxes the total violation further early in
    /// the run and tightens it to that rule by generation `T_c`.
    ///
    /// The solver reads it once per run; it must be `<= constraint_count()`.
    fn equality_count(&self) -> usize {
        0
    }

    /// Writes the constraint values `g_j(x)` of one position into `values`
    /// (`values.len() == constraint_count()`). A position is feasible when every `g_j(x) <= 0`;
    /// its violation is `Σ_j max(0, g_j(x))`. Default: writes nothing (for `k = 0`).
    ///
    /// A NaN constraint value fails the evaluation like a NaN cost (it ranks worst and is
    /// counted); `+∞` is allowed and ranks as infinitely infeasible.
    ///
    /// # Errors
    /// When the constraints cannot be computed; the evaluation then counts as failed.
    fn constraints(&self, position: &[f64], values: &mut [f64]) -> Result<(), Self::Error> {
        let _ = (position, values);
        Ok(())
    }

    /// Evaluates the costs and the constraints of a batch: `results[j]` receives particle `j`'s
    /// cost as in [`Fitness::cost_batch`], and `constraints[j·k .. (j+1)·k]` its constraint
    /// values (`constraints.len() == batch.len() · k` with `k = constraint_count()`).
    ///
    /// Override it when the cost and the constraints come out of the same computation (a
    /// simulation that records both an error integral and a peak). The cutoffs are exact for
    /// Deb's rules: a cutoff is finite only when the particle's personal best is feasible, and
    /// an evaluation that stops there ranks below it whatever its constraints; the constraint
    /// values of an [`Evaluation::Abandoned`] result are ignored.
    ///
    /// Default: with `k = 0`, [`Fitness::cost_batch`]; otherwise [`Fitness::cost_batch`] for
    /// the costs, then [`Fitness::constraints`] particle by particle, whose `Err` replaces the
    /// particle's result.
    fn cost_batch_with_constraints(
        &self,
        batch: Batch<'_>,
        constraints: &mut [f64],
        results: &mut [Result<Evaluation, Self::Error>],
    ) {
        self.cost_batch(batch, results);
        let n = batch.len();
        if n == 0 || constraints.is_empty() {
            return;
        }
        let k = constraints.len() / n;
        if k == 0 {
            return;
        }
        for ((position, values), result) in batch
            .positions()
            .zip(constraints.chunks_exact_mut(k))
            .zip(results)
        {
            if let Err(error) = self.constraints(position, values) {
                *result = Err(error);
            }
        }
    }
}

impl<F> Fitness for F
where
    F: Fn(&[f64]) -> f64 + Send + Sync,
{
    type Error = Infallible;

    fn cost(&self, position: &[f64]) -> Result<f64, Infallible> {
        Ok(self(position))
    }
}

/// A constraint function of a [`Problem`].
type ConstraintFn = Box<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// A fitness made of closures: a cost, inequality constraints `g(x) <= 0` and equality
/// constraints `h(x) = 0`, in the order they are added (the inequalities first in
/// [`Fitness::constraints`], then the equalities).
///
/// ```
/// use pso::{Config, Problem, Pso};
///
/// // Minimize x + y on the unit circle, with x >= 0.2.
/// let problem = Problem::new(|x: &[f64]| x[0] + x[1])
///     .inequality(|x: &[f64]| 0.2 - x[0])
///     .equality(|x: &[f64]| x[0] * x[0] + x[1] * x[1] - 1.0);
/// let config = Config::constrained([(-2.0, 2.0), (-2.0, 2.0)]).seed(1).build()?;
/// let result = Pso::new(config).minimize(&problem)?;
/// let exact = 0.2 - (1.0f64 - 0.04).sqrt();
/// assert!(result.best_feasible);
/// assert!(result.best_fitness < exact + 1e-3);
/// Ok::<(), pso::PsoError>(())
/// ```
pub struct Problem<C> {
    cost: C,
    inequalities: Vec<ConstraintFn>,
    equalities: Vec<ConstraintFn>,
}

impl<C> std::fmt::Debug for Problem<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("inequalities", &self.inequalities.len())
            .field("equalities", &self.equalities.len())
            .finish_non_exhaustive()
    }
}

impl<C: Fn(&[f64]) -> f64 + Send + Sync> Problem<C> {
    /// A problem with the cost `cost` and no constraints yet.
    pub fn new(cost: C) -> Self {
        Problem {
            cost,
            inequalities: Vec::new(),
            equalities: Vec::new(),
        }
    }
    /// Adds the inequality constraint `g(x) <= 0`.
    #[must_use]
    pub fn inequality(mut self, g: impl Fn(&[f64]) -> f64 + Send + Sync + 'static) -> Self {
        self.inequalities.push(Box::new(g));
        self
    }
    /// Adds the equality constraint `h(x) = 0`, satisfied when `|h(x)| <= δ`.
    #[must_use]
    pub fn equality(mut self, h: impl Fn(&[f64]) -> f64 + Send + Sync + 'static) -> Self {
        self.equalities.push(Box::new(h));
        self
    }
}

impl<C: Fn(&[f64]) -> f64 + Send + Sync> Fitness for Problem<C> {
    type Error = Infallible;

    fn cost(&self, position: &[f64]) -> Result<f64, Infallible> {
        Ok((self.cost)(position))
    }
    fn constraint_count(&self) -> usize {
        self.inequalities.len() + self.equalities.len()
    }
    fn equality_count(&self) -> usize {
        self.equalities.len()
    }
    fn constraints(&self, position: &[f64], values: &mut [f64]) -> Result<(), Infallible> {
        for (value, g) in values
            .iter_mut()
            .zip(self.inequalities.iter().chain(&self.equalities))
        {
            *value = g(position);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problem_orders_inequalities_before_equalities() {
        let problem = Problem::new(|x: &[f64]| x[0])
            .equality(|x: &[f64]| x[0] - 3.0)
            .inequality(|x: &[f64]| x[0] - 1.0)
            .inequality(|x: &[f64]| -x[0]);
        assert_eq!(problem.constraint_count(), 3);
        assert_eq!(problem.equality_count(), 1);
        let mut g = [0.0; 3];
        problem.constraints(&[2.0], &mut g).unwrap();
        assert_eq!(g, [1.0, -2.0, -1.0]);
        assert_eq!(problem.cost(&[2.0]), Ok(2.0));
    }

    #[test]
    fn batch_splits_positions_and_defaults_cutoffs_to_infinity() {
        let positions = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let batch = Batch::new(&positions, 2, None);
        assert_eq!(batch.len(), 3);
        let rows: Vec<&[f64]> = batch.positions().collect();
        assert_eq!(rows, vec![&[1.0, 2.0][..], &[3.0, 4.0], &[5.0, 6.0]]);
        assert!(batch.cutoffs().all(|c| c == f64::INFINITY));
        let cutoffs = [0.5, 1.5, 2.5];
        let batch = Batch::new(&positions, 2, Some(&cutoffs));
        assert_eq!(batch.cutoffs().collect::<Vec<_>>(), cutoffs);
    }

    #[test]
    fn default_batch_evaluates_each_particle() {
        let sum = |x: &[f64]| x.iter().sum::<f64>();
        let positions = [1.0, 2.0, 3.0, 4.0];
        let mut results = vec![Ok(Evaluation::Complete(f64::NAN)); 2];
        sum.cost_batch(Batch::new(&positions, 2, None), &mut results);
        assert_eq!(
            results,
            vec![Ok(Evaluation::Complete(3.0)), Ok(Evaluation::Complete(7.0))]
        );
    }
}
