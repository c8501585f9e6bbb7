//! The external archive of the multi-objective solver: the non-dominated solutions found so
//! far under constrained domination, bounded by crowding distance (MOPSO-CD).

use crate::mopso::next_unit;
use crate::stream::Stream;

/// Constrained domination (Deb, Pratap, Agarwal and Meyarivan 2002, "A fast and elitist
/// multiobjective genetic algorithm: NSGA-II", IEEE TEC 6(2)) as used here: `a` dominates `b`
/// when its total violation is lower (so a feasible solution dominates every infeasible one,
/// and of two infeasible ones the less violating dominates), or, at equal violation, when it is
/// no worse in every objective and better in at least one (Pareto dominance; between two
/// feasible solutions, the plain rule).
#[inline]
pub(crate) fn dominates(a: &[f64], a_violation: f64, b: &[f64], b_violation: f64) -> bool {
    if a_violation != b_violation {
        return a_violation < b_violation;
    }
    let mut better = false;
    for (a, b) in a.iter().zip(b) {
        if a > b {
            return false;
        }
        better |= a < b;
    }
    better
}

/// Crowding distances (Deb et al. 2002) of `n` solutions whose `width` objectives are stored
/// one after another in `objectives`: per objective, the solutions sorted by it (ties by
/// index), the two ends get `+∞` and every other one adds the gap between its neighbours
/// divided by the objective's range (nothing for an objective of zero range).
pub(crate) fn crowding_distances(objectives: &[f64], width: usize) -> Vec<f64> {
    let n = objectives.len().checked_div(width).unwrap_or(0);
    let mut distance = vec![0.0; n];
    if n <= 2 {
        distance.fill(f64::INFINITY);
        return distance;
    }
    let value = |i: usize, j: usize| objectives.get(i * width + j).copied().unwrap_or(0.0);
    let mut order: Vec<usize> = (0..n).collect();
    for j in 0..width {
        order.sort_by(|&a, &b| value(a, j).total_cmp(&value(b, j)).then(a.cmp(&b)));
        let (Some(&first), Some(&last)) = (order.first(), order.last()) else {
            continue;
        };
        let range = value(last, j) - value(first, j);
        distance[first] = f64::INFINITY;
        distance[last] = f64::INFINITY;
        if !(range.is_finite() && range > 0.0) {
            continue;
        }
        for w in order.windows(3) {
            distance[w[1]] += (value(w[2], j) - value(w[0], j)) / range;
        }
    }
    distance
}

/// The indices of the `n` distances sorted by decreasing distance, ties by index: the least
/// crowded first.
pub(crate) fn least_crowded_first(distances: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..distances.len()).collect();
    order.sort_by(|&a, &b| distances[b].total_cmp(&distances[a]).then(a.cmp(&b)));
    order
}

/// How many of `n` solutions make up the least (or most) crowded tenth: `⌈n/10⌉`, at least 1
/// for a non-empty archive.
pub(crate) fn tenth(n: usize) -> usize {
    n.div_ceil(10)
}

/// The archive: solutions stored one after another (position, objectives, constraints,
/// violation), in order of arrival.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Archive {
    pub(crate) capacity: usize,
    pub(crate) dimension: usize,
    pub(crate) objective_count: usize,
    pub(crate) constraint_count: usize,
    pub(crate) positions: Vec<f64>,
    pub(crate) objectives: Vec<f64>,
    pub(crate) constraints: Vec<f64>,
    pub(crate) violations: Vec<f64>,
}

/// A candidate for the archive, borrowed from the swarm.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate<'a> {
    pub(crate) position: &'a [f64],
    pub(crate) objectives: &'a [f64],
    pub(crate) constraints: &'a [f64],
    pub(crate) violation: f64,
}

impl Archive {
    /// An empty archive.
    pub(crate) fn new(
        capacity: usize,
        dimension: usize,
        objective_count: usize,
        constraint_count: usize,
    ) -> Self {
        Archive {
            capacity,
            dimension,
            objective_count,
            constraint_count,
            positions: Vec::new(),
            objectives: Vec::new(),
            constraints: Vec::new(),
            violations: Vec::new(),
        }
    }

    /// Number of solutions held.
    pub(crate) fn len(&self) -> usize {
        self.violations.len()
    }

    /// The objectives of solution `i`.
    pub(crate) fn objectives_of(&self, i: usize) -> &[f64] {
        let m = self.objective_count;
        self.objectives.get(i * m..(i + 1) * m).unwrap_or_default()
    }

    /// The position of solution `i`.
    pub(crate) fn position_of(&self, i: usize) -> &[f64] {
        let l = self.dimension;
        self.positions.get(i * l..(i + 1) * l).unwrap_or_default()
    }

    /// The constraint values of solution `i`.
    pub(crate) fn constraints_of(&self, i: usize) -> &[f64] {
        let k = self.constraint_count;
        self.constraints.get(i * k..(i + 1) * k).unwrap_or_default()
    }

    /// Offers `candidate`: it is refused if a member dominates it or has the same objectives
    /// and violation; otherwise the members it dominates leave and it joins. If the archive
    /// then holds more than its capacity, one solution drawn uniformly (with `rng`, the
    /// solver's stream) from the most crowded tenth ([`tenth`]) of the crowding distances
    /// leaves, which may be the candidate itself. Returns whether the candidate joined.
    pub(crate) fn offer(&mut self, candidate: Candidate<'_>, rng: &mut Stream) -> bool {
        let v = candidate.violation;
        for i in 0..self.len() {
            let (f, fv) = (self.objectives_of(i), self.violations[i]);
            if dominates(f, fv, candidate.objectives, v) || (fv == v && f == candidate.objectives) {
                return false;
            }
        }
        let mut i = 0;
        while i < self.len() {
            if dominates(
                candidate.objectives,
                v,
                self.objectives_of(i),
                self.violations[i],
            ) {
                self.remove(i);
            } else {
                i += 1;
            }
        }
        self.positions.extend_from_slice(candidate.position);
        self.objectives.extend_from_slice(candidate.objectives);
        self.constraints.extend_from_slice(candidate.constraints);
        self.violations.push(v);
        if self.len() > self.capacity {
            let distances = crowding_distances(&self.objectives, self.objective_count);
            let order = least_crowded_first(&distances);
            let crowded = tenth(order.len());
            let pick = ((next_unit(rng) * crowded as f64) as usize).min(crowded - 1);
            let victim = order[order.len() - 1 - pick];
            self.remove(victim);
            return victim != self.len();
        }
        true
    }

    /// Removes solution `i`, keeping the others in order.
    fn remove(&mut self, i: usize) {
        let (l, m, k) = (self.dimension, self.objective_count, self.constraint_count);
        self.positions.drain(i * l..(i + 1) * l);
        self.objectives.drain(i * m..(i + 1) * m);
        self.constraints.drain(i * k..(i + 1) * k);
        self.violations.remove(i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constrained_domination() {
        // Feasible beats infeasible whatever the objectives; less violation beats more.
        assert!(dominates(&[9.0, 9.0], 0.0, &[0.0, 0.0], 0.5));
        assert!(dominates(&[9.0, 9.0], 0.25, &[0.0, 0.0], 0.5));
        assert!(!dominates(&[0.0, 0.0], 0.5, &[9.0, 9.0], 0.25));
        // Pareto at equal violation.
        assert!(dominates(&[1.0, 2.0], 0.0, &[1.0, 3.0], 0.0));
        assert!(!dominates(&[1.0, 2.0], 0.0, &[1.0, 2.0], 0.0));
        assert!(!dominates(&[1.0, 2.0], 0.0, &[2.0, 1.0], 0.0));
    }

    #[test]
    fn crowding_distance_by_hand() {
        // Four points on a line: the ends +∞, the inner ones (gap between neighbours) / range
        // summed over both objectives.
        let f = [0.0, 3.0, 1.0, 2.0, 2.0, 1.0, 3.0, 0.0];
        let d = crowding_distances(&f, 2);
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[3], f64::INFINITY);
        assert_eq!(d[1], 2.0 / 3.0 + 2.0 / 3.0);
        assert_eq!(d[2], 2.0 / 3.0 + 2.0 / 3.0);
        assert_eq!(least_crowded_first(&d), vec![0, 3, 1, 2]);
        assert_eq!(crowding_distances(&[1.0, 2.0], 2), vec![f64::INFINITY]);
        assert_eq!(tenth(0), 0);
        assert_eq!(tenth(1), 1);
        assert_eq!(tenth(10), 1);
        assert_eq!(tenth(11), 2);
    }

    #[test]
    fn offer_keeps_the_non_dominated_within_capacity() {
        let mut rng = Stream::new(0, u64::MAX, 0);
        let mut archive = Archive::new(3, 1, 2, 0);
        let offer = |archive: &mut Archive, rng: &mut Stream, f: [f64; 2], v: f64| {
            archive.offer(
                Candidate {
                    position: &[f[0]],
                    objectives: &f,
                    constraints: &[],
                    violation: v,
                },
                rng,
            )
        };
        assert!(offer(&mut archive, &mut rng, [1.0, 1.0], 0.5));
        // Feasible replaces infeasible.
        assert!(offer(&mut archive, &mut rng, [2.0, 2.0], 0.0));
        assert_eq!(archive.len(), 1);
        assert!(!offer(&mut archive, &mut rng, [2.0, 2.0], 0.0));
        assert!(!offer(&mut archive, &mut rng, [3.0, 2.0], 0.0));
        assert!(offer(&mut archive, &mut rng, [1.0, 3.0], 0.0));
        assert!(offer(&mut archive, &mut rng, [3.0, 1.0], 0.0));
        assert_eq!(archive.len(), 3);
        // A fourth non-dominated point: one of the most crowded tenth (one solution, the
        // middle one, [2, 2], or the newcomer) leaves.
        offer(&mut archive, &mut rng, [2.5, 1.5], 0.0);
        assert_eq!(archive.len(), 3);
        // A point dominating everything leaves alone.
        assert!(offer(&mut archive, &mut rng, [0.0, 0.0], 0.0));
        assert_eq!(archive.objectives, vec![0.0, 0.0]);
        assert_eq!(archive.position_of(0), &[0.0]);
    }
}
