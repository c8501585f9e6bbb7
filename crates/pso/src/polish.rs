//! The polish of a run's best point by COBYLA (Powell 1994), NLopt 2.7.1's version as the
//! `cobyla` crate has it: linear models of the cost and of each constraint on a simplex that
//! shrinks from `ρ_beg = 10⁻³·(upper − lower)` per dimension, so that a swarm's best, already
//! in the right basin, reaches the optimum's digits.
//!
//! COBYLA sees the constraints as the solver ranks them: `−g_j/s_j >= 0` for an inequality,
//! `(δ − h_j)/s_j >= 0` and `(δ + h_j)/s_j >= 0` for an equality. Its end point can sit a
//! rounding error outside an active constraint; when the start was feasible, a bisection on
//! the segment from the start to that end point (at most [`RESTORATION`] evaluations) then
//! finds the feasible point nearest to it. The best point seen, by Deb's order, is returned.

use std::cell::{Cell, RefCell};

use crate::solver::{Ranking, better};
use crate::{Batch, Evaluation, Fitness};

/// How far inside each constraint COBYLA aims, in the units of the scaled violation, so that
/// its end point is feasible by the solver's exact rule rather than a rounding error outside.
const MARGIN: f64 = 1e-12;

/// Evaluations kept back from COBYLA for the feasibility bisection.
pub(crate) const RESTORATION: usize = 40;

/// A point with its cost, constraint values and total violation.
#[derive(Debug, Clone)]
pub(crate) struct Point {
    pub(crate) position: Vec<f64>,
    pub(crate) cost: f64,
    pub(crate) constraints: Vec<f64>,
    pub(crate) violation: f64,
}

/// What the polish found and spent.
#[derive(Debug)]
pub(crate) struct Outcome {
    /// The best point evaluated (by Deb's order), if any evaluation succeeded.
    pub(crate) best: Option<Point>,
    pub(crate) evaluations: usize,
    pub(crate) failed: usize,
}

/// Evaluates points one at a time, remembers the last one (COBYLA asks for the cost and for
/// each constraint separately at the same point) and the best one.
struct Evaluator<'a, F: ?Sized> {
    fitness: &'a F,
    ranking: &'a Ranking,
    lower: &'a [f64],
    upper: &'a [f64],
    k: usize,
    budget: usize,
    evaluations: Cell<usize>,
    failed: Cell<usize>,
    /// The last point asked for and its evaluation (`None`: failed).
    last: RefCell<Option<(Vec<f64>, Option<Point>)>>,
    best: RefCell<Option<Point>>,
}

impl<F: Fitness + ?Sized> Evaluator<'_, F> {
    /// The point at `x` (clamped to the bounds), evaluated unless it was the last one asked
    /// for or the budget is spent; `None` if its evaluation failed or was not made.
    fn point(&self, x: &[f64]) -> Option<Point> {
        if let Some((last, point)) = &*self.last.borrow()
            && last.as_slice() == x
        {
            return point.clone();
        }
        if self.evaluations.get() >= self.budget {
            return None;
        }
        let position: Vec<f64> = x
            .iter()
            .zip(self.lower.iter().zip(self.upper))
            .map(|(x, (lo, hi))| x.clamp(*lo, *hi))
            .collect();
        let point = self.evaluate(position);
        if let Some(p) = &point {
            let mut best = self.best.borrow_mut();
            let replace = best
                .as_ref()
                .is_none_or(|b| better(p.violation, p.cost, b.violation, b.cost, 0.0));
            if replace {
                *best = Some(p.clone());
            }
        }
        *self.last.borrow_mut() = Some((x.to_vec(), point.clone()));
        point
    }

    fn evaluate(&self, position: Vec<f64>) -> Option<Point> {
        self.evaluations.set(self.evaluations.get() + 1);
        let mut constraints = vec![f64::NAN; self.k];
        let mut results = [Ok(Evaluation::Complete(f64::NAN))];
        self.fitness.cost_batch_with_constraints(
            Batch::new(&position, position.len(), None),
            &mut constraints,
            &mut results,
        );
        match results {
            [Ok(Evaluation::Complete(cost))]
                if !cost.is_nan() && !constraints.iter().any(|g| g.is_nan()) =>
            {
                let violation = self.ranking.violation(&constraints);
                Some(Point {
                    position,
                    cost,
                    constraints,
                    violation,
                })
            }
            _ => {
                self.failed.set(self.failed.get() + 1);
                None
            }
        }
    }

    /// COBYLA's constraint `c >= 0` number `index` of [`Evaluator::constraint_count`].
    fn constraint(&self, x: &[f64], index: usize) -> f64 {
        let Some(point) = self.point(x) else {
            return -f64::MAX.sqrt();
        };
        let first_equality = self.k.saturating_sub(self.ranking.equalities);
        let j = if index < first_equality {
            index
        } else {
            first_equality + (index - first_equality) / 2
        };
        let g = point.constraints.get(j).copied().unwrap_or(0.0);
        let scale = self.ranking.scales.get(j).copied().unwrap_or(1.0);
        let c = if j < first_equality {
            -g
        } else if (index - first_equality).is_multiple_of(2) {
            self.ranking.tolerance - g
        } else {
            self.ranking.tolerance + g
        };
        c / scale - MARGIN
    }

    /// Inequalities once, equalities twice (`δ − h >= 0`, `δ + h >= 0`).
    fn constraint_count(&self) -> usize {
        self.k + self.ranking.equalities
    }
}

/// Polishes `start` with at most `budget` evaluations of `fitness` (see the module
/// documentation).
pub(crate) fn polish<F: Fitness + ?Sized>(
    fitness: &F,
    start: &Point,
    lower: &[f64],
    upper: &[f64],
    budget: usize,
    ranking: &Ranking,
) -> Outcome {
    let evaluator = Evaluator {
        fitness,
        ranking,
        lower,
        upper,
        k: start.constraints.len(),
        budget,
        evaluations: Cell::new(0),
        failed: Cell::new(0),
        last: RefCell::new(None),
        best: RefCell::new(None),
    };
    let reserve = RESTORATION.min(budget / 10);
    let cobyla_budget = budget - reserve;
    if cobyla_budget > evaluator.constraint_count() + 1 {
        let cost = |x: &[f64], _: &mut ()| {
            evaluator.point(x).map_or(f64::MAX.sqrt(), |p| {
                p.cost.clamp(-f64::MAX.sqrt(), f64::MAX.sqrt())
            })
        };
        let constraints: Vec<_> = (0..evaluator.constraint_count())
            .map(|index| {
                let evaluator = &evaluator;
                move |x: &[f64], _: &mut ()| evaluator.constraint(x, index)
            })
            .collect();
        let bounds: Vec<(f64, f64)> = lower.iter().copied().zip(upper.iter().copied()).collect();
        let rho: Vec<f64> = lower
            .iter()
            .zip(upper)
            .map(|(lo, hi)| 1e-3 * (hi - lo))
            .collect();
        let stop = cobyla::StopTols {
            xtol_rel: 1e-14,
            ..cobyla::StopTols::default()
        };
        let end = match cobyla::minimize(
            cost,
            &start.position,
            &bounds,
            &constraints,
            (),
            cobyla_budget,
            cobyla::RhoBeg::Set(rho),
            Some(stop),
        ) {
            Ok((_, x, _)) | Err((_, x, _)) => x,
        };
        restore(&evaluator, start, &end);
    }
    Outcome {
        best: evaluator.best.into_inner(),
        evaluations: evaluator.evaluations.get(),
        failed: evaluator.failed.get(),
    }
}

/// When COBYLA's end point is infeasible but `start` was feasible: bisection on the segment
/// from `start` (feasible, t = 0) to `end` (t = 1) for the largest feasible t, in the
/// evaluations left.
fn restore<F: Fitness + ?Sized>(evaluator: &Evaluator<'_, F>, start: &Point, end: &[f64]) {
    let end_infeasible = evaluator.point(end).is_none_or(|p| p.violation > 0.0);
    if start.violation > 0.0 || !end_infeasible || end.len() != start.position.len() {
        return;
    }
    let (mut feasible, mut infeasible) = (0.0f64, 1.0f64);
    while evaluator.evaluations.get() < evaluator.budget {
        let t = 0.5 * (feasible + infeasible);
        let x: Vec<f64> = start
            .position
            .iter()
            .zip(end)
            .map(|(a, b)| a + t * (b - a))
            .collect();
        match evaluator.point(&x) {
            Some(p) if p.violation == 0.0 => feasible = t,
            _ => infeasible = t,
        }
        if infeasible - feasible < 1e-15 {
            break;
        }
    }
}
