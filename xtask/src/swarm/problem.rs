//! One constrained benchmark problem, the feasibility rule of CEC 2006, and the adapter that
//! hands a problem to `pso` as a [`pso::Fitness`].

use std::convert::Infallible;

/// The CEC 2006 rule for equality constraints: `h(x) = 0` is satisfied when `|h(x)| <= 1e-4`.
pub(crate) const EQUALITY_TOLERANCE: f64 = 1e-4;

/// A constrained minimization problem: minimize `cost(x)` inside the bounds subject to
/// `g_j(x) <= 0`, `j = 0 .. inequalities`, and `h_k(x) = 0`, `k = 0 .. equalities`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Problem {
    /// The short name used in the tables and by the Python reference (`g01` … `g24`,
    /// `welded-beam`, `pressure-vessel`).
    pub(crate) name: &'static str,
    /// The box `[lower, upper]` of each variable.
    pub(crate) bounds: &'static [(f64, f64)],
    /// The number of inequality constraints `g_j(x) <= 0`.
    pub(crate) inequalities: usize,
    /// The number of equality constraints `h_k(x) = 0`.
    pub(crate) equalities: usize,
    /// The best known cost `f*` with every digit its source gives.
    pub(crate) optimum: f64,
    /// Whether a feasible solution is known (false for g20 only: its `optimum` is the cost of
    /// the best known slightly infeasible point).
    pub(crate) feasible_known: bool,
    /// The best known solution `x*` (CEC 2006 report or pymoo), for the test of the definition.
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "read by the test of the definitions")
    )]
    pub(crate) solution: &'static [f64],
    /// The cost.
    pub(crate) cost: fn(&[f64]) -> f64,
    /// Writes the inequality values `g_j(x)` and then the equality values `h_k(x)` into a slice
    /// of length `inequalities + equalities`.
    pub(crate) constraints: fn(&[f64], &mut [f64]),
}

impl Problem {
    /// The number of variables.
    pub(crate) fn dimension(&self) -> usize {
        self.bounds.len()
    }

    /// The raw constraint values at `x`: the `g_j` first, then the `h_k`.
    pub(crate) fn constraint_values(&self, x: &[f64]) -> Vec<f64> {
        let mut values = vec![0.0; self.inequalities + self.equalities];
        (self.constraints)(x, &mut values);
        values
    }

    /// Whether `x` is feasible by the CEC 2006 rule: every `g_j(x) <= 0` and every
    /// `|h_k(x)| <= 1e-4` ([`EQUALITY_TOLERANCE`]); a NaN constraint is infeasible.
    pub(crate) fn is_feasible(&self, x: &[f64]) -> bool {
        let values = self.constraint_values(x);
        let (g, h) = values.split_at(self.inequalities);
        g.iter().all(|&v| v <= 0.0) && h.iter().all(|&v| v.abs() <= EQUALITY_TOLERANCE)
    }

    /// The largest excess of a constraint at `x`: `max(0, g_j(x), |h_k(x)| − 1e-4)` (NaN when
    /// a constraint is NaN). Zero exactly when [`Problem::is_feasible`] holds.
    pub(crate) fn violation(&self, x: &[f64]) -> f64 {
        let values = self.constraint_values(x);
        let (g, h) = values.split_at(self.inequalities);
        g.iter()
            .copied()
            .chain(h.iter().map(|v| v.abs() - EQUALITY_TOLERANCE))
            .fold(
                0.0,
                |worst: f64, v| if v.is_nan() { f64::NAN } else { worst.max(v) },
            )
    }

    /// `|f − f*| <= 1e-6·|f*|` (absolute 1e-6 when `f* = 0`).
    pub(crate) fn within(&self, f: f64) -> bool {
        let scale = if self.optimum == 0.0 {
            1.0
        } else {
            self.optimum.abs()
        };
        (f - self.optimum).abs() <= 1e-6 * scale
    }
}

/// A [`Problem`] as `pso` sees it: the inequalities `g_j`, then the equalities `h_k` as
/// `pso`'s equality constraints (`Fitness::equality_count`), satisfied at `|h_k| <= 1e-4`,
/// `pso`'s default tolerance and the CEC 2006 rule.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AsFitness<'a>(pub(crate) &'a Problem);

impl pso::Fitness for AsFitness<'_> {
    type Error = Infallible;

    fn cost(&self, x: &[f64]) -> Result<f64, Infallible> {
        Ok((self.0.cost)(x))
    }

    fn constraint_count(&self) -> usize {
        self.0.inequalities + self.0.equalities
    }

    fn equality_count(&self) -> usize {
        self.0.equalities
    }

    fn constraints(&self, x: &[f64], values: &mut [f64]) -> Result<(), Infallible> {
        (self.0.constraints)(x, values);
        Ok(())
    }
}
