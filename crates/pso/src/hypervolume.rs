//! The hypervolume indicator of a set of points (minimization) against a reference point.

use crate::PsoError;

/// The exact hypervolume of `points` against `reference`, every objective minimized: the
/// Lebesgue measure of the region dominated by the points and bounded above by the reference,
/// `λ(⋃_p [p_1, r_1] × … × [p_M, r_M])`.
///
/// Only points strictly below the reference in every coordinate contribute; the others
/// (including those with a coordinate of `+∞`) are ignored, as are duplicates and dominated
/// points, whose boxes lie inside the others'. The empty set, or a set of ignored points, has
/// hypervolume 0.
///
/// One objective is the length `r − min p`; two objectives the sweep over the points sorted by
/// their first coordinate; three and more the slicing of HSO (While, Hingston, Barone and
/// Huband 2006, "A faster algorithm for calculating hypervolume", IEEE TEC 10(1)): the points
/// sorted by the last coordinate, each slab between two consecutive values of it weighed by
/// the hypervolume, one dimension lower, of the points below it. The cost grows as
/// `O(n^(M−1) log n)` for `n` points in `M ≥ 2` objectives, fine for the fronts of a swarm's
/// archive in up to four or five objectives. Ties sort by the points' order, so the result is
/// the same, bit for bit, for the same input.
///
/// # Errors
/// [`PsoError::InvalidReference`] if `reference` is empty or not finite;
/// [`PsoError::InvalidPoint`] if a point has another length, a NaN or a `−∞` coordinate.
///
/// # Examples
///
/// ```
/// // The boxes [0.25, 1] × [0.5, 1] and [0.5, 1] × [0.25, 1]; the third point is dominated.
/// let front = [[0.25, 0.5], [0.5, 0.25], [0.75, 0.75]];
/// let hv = pso::hypervolume(&front, &[1.0, 1.0])?;
/// assert_eq!(hv, 0.75 * 0.5 + 0.5 * 0.25);
/// Ok::<(), pso::PsoError>(())
/// ```
pub fn hypervolume<P: AsRef<[f64]>>(points: &[P], reference: &[f64]) -> Result<f64, PsoError> {
    if reference.is_empty() || reference.iter().any(|r| !r.is_finite()) {
        return Err(PsoError::InvalidReference {
            reference: reference.to_vec(),
        });
    }
    let dimension = reference.len();
    let mut inside: Vec<&[f64]> = Vec::with_capacity(points.len());
    for (index, point) in points.iter().enumerate() {
        let point = point.as_ref();
        if point.len() != dimension || point.iter().any(|v| v.is_nan() || *v == f64::NEG_INFINITY) {
            return Err(PsoError::InvalidPoint {
                index,
                point: point.to_vec(),
                expected: dimension,
            });
        }
        if point.iter().zip(reference).all(|(p, r)| p < r) {
            inside.push(point);
        }
    }
    Ok(volume(&mut inside, reference))
}

/// The hypervolume of `points` (each strictly below `reference`) in the first
/// `reference.len()` coordinates; reorders `points`.
fn volume(points: &mut [&[f64]], reference: &[f64]) -> f64 {
    let dimension = reference.len();
    match (points.len(), dimension) {
        (0, _) | (_, 0) => 0.0,
        (_, 1) => {
            let lowest = points.iter().fold(f64::INFINITY, |low, p| low.min(p[0]));
            reference[0] - lowest
        }
        (_, 2) => sweep(points, reference),
        _ => slice(points, reference),
    }
}

/// Two objectives: sorted by the first coordinate, each point lower in the second than all
/// before it adds the strip `[p_1, r_1] × [p_2, y)`, `y` the lowest second coordinate so far.
fn sweep(points: &mut [&[f64]], reference: &[f64]) -> f64 {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut ceiling = reference[1];
    for p in points.iter() {
        if p[1] < ceiling {
            area += (reference[0] - p[0]) * (ceiling - p[1]);
            ceiling = p[1];
        }
    }
    area
}

/// `M >= 3` objectives (HSO): sorted by the last coordinate `z`, the slab between `z_i` and
/// `z_{i+1}` (the reference's for the last point) has the cross-section of points `0 ..= i`,
/// the hypervolume of their first `M − 1` coordinates.
fn slice(points: &mut [&[f64]], reference: &[f64]) -> f64 {
    let last = reference.len() - 1;
    points.sort_by(|a, b| a[last].total_cmp(&b[last]));
    let lower = &reference[..last];
    let mut total = 0.0;
    let mut section: Vec<&[f64]> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        section.push(p);
        let top = points.get(i + 1).map_or(reference[last], |next| next[last]);
        let depth = top - p[last];
        if depth > 0.0 {
            // The points in the slab, the dominated ones of its section dropped: the
            // cross-section does not change, the lower-dimensional work shrinks.
            let mut front = non_dominated(&section, last);
            total += volume(&mut front, lower) * depth;
        }
    }
    total
}

/// The points of `points` not weakly dominated by an earlier kept one in the first
/// `dimension` coordinates (duplicates kept once).
fn non_dominated<'a>(points: &[&'a [f64]], dimension: usize) -> Vec<&'a [f64]> {
    let mut kept: Vec<&'a [f64]> = Vec::with_capacity(points.len());
    for p in points {
        let p = &p[..dimension];
        if kept.iter().any(|q| q.iter().zip(p).all(|(q, p)| q <= p)) {
            continue;
        }
        kept.retain(|q| !p.iter().zip(q.iter()).all(|(p, q)| p <= q));
        kept.push(p);
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn one_and_two_objectives_by_hand() {
        assert_eq!(hypervolume(&[[0.25], [0.5]], &[1.0]).unwrap(), 0.75);
        // A staircase under (4, 4): the strips [1,4]×[3,4], [2,4]×[2,3] and [3,4]×[1,2], 3 + 2 + 1.
        let stairs = [[2.0, 2.0], [1.0, 3.0], [3.0, 1.0]];
        assert_eq!(hypervolume(&stairs, &[4.0, 4.0]).unwrap(), 6.0);
        // One point: its box.
        assert_eq!(hypervolume(&[[0.5, 0.25]], &[1.0, 1.0]).unwrap(), 0.375);
        // Nothing, and points outside the reference (on it, beyond it, at +∞).
        let none: [[f64; 2]; 0] = [];
        assert_eq!(hypervolume(&none, &[1.0, 1.0]).unwrap(), 0.0);
        let outside = [[1.0, 0.0], [0.0, 2.0], [f64::INFINITY, 0.5]];
        assert_eq!(hypervolume(&outside, &[1.0, 1.0]).unwrap(), 0.0);
    }

    #[test]
    fn three_and_four_objectives_by_hand() {
        // [0.5,1]^3 is 1/8; [0,1]×[0.5,1]^2 and [0.5,1]×[0,1]×[0.5,1] are 1/4 each and overlap
        // in [0.5,1]^3: 3/8.
        let r = [1.0, 1.0, 1.0];
        assert_eq!(hypervolume(&[[0.5, 0.5, 0.5]], &r).unwrap(), 0.125);
        let two = [[0.0, 0.5, 0.5], [0.5, 0.0, 0.5]];
        assert_eq!(hypervolume(&two, &r).unwrap(), 0.375);
        // The unit vectors' boxes under (2, 2, 2), [1,2]×[0,2]×[0,2] and its rotations: the cube
        // [0,2]^3 but for [0,1)^3, 8 − 1.
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(hypervolume(&axes, &[2.0, 2.0, 2.0]).unwrap(), 7.0);
        // Four objectives: the four unit vectors under 2·1: 16 − 1 = 15.
        let axes4 = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        assert_eq!(hypervolume(&axes4, &[2.0; 4]).unwrap(), 15.0);
    }

    #[test]
    fn invalid_input_is_a_typed_error() {
        assert!(matches!(
            hypervolume(&[[0.0]], &[]),
            Err(PsoError::InvalidReference { .. })
        ));
        assert!(matches!(
            hypervolume(&[[0.0, 0.0]], &[1.0, f64::NAN]),
            Err(PsoError::InvalidReference { .. })
        ));
        assert!(matches!(
            hypervolume(&[vec![0.0, 0.0], vec![0.0]], &[1.0, 1.0]),
            Err(PsoError::InvalidPoint { index: 1, .. })
        ));
        assert!(matches!(
            hypervolume(&[[f64::NAN, 0.0]], &[1.0, 1.0]),
            Err(PsoError::InvalidPoint { index: 0, .. })
        ));
        assert!(matches!(
            hypervolume(&[[f64::NEG_INFINITY, 0.0]], &[1.0, 1.0]),
            Err(PsoError::InvalidPoint { index: 0, .. })
        ));
    }

    /// Points on a grid of eighths in `[0, 1]^dimension`, so that volumes are exact sums.
    fn grid_points(dimension: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        prop::collection::vec(
            prop::collection::vec((0u8..=8).prop_map(|v| f64::from(v) / 8.0), dimension),
            0..12,
        )
    }

    proptest! {
        #[test]
        fn dominated_points_change_nothing_and_more_points_never_less(
            dimension in 2usize..=4,
            seed in grid_points(4),
            extra in grid_points(4),
            shift in prop::collection::vec((0u8..=4).prop_map(|v| f64::from(v) / 8.0), 4),
        ) {
            let cut = |p: &Vec<f64>| p[..dimension].to_vec();
            let points: Vec<Vec<f64>> = seed.iter().map(cut).collect();
            let reference = vec![1.0; dimension];
            let base = hypervolume(&points, &reference).unwrap();
            prop_assert!((0.0..=1.0).contains(&base));
            // A point dominated by (or equal to) one of the set.
            if let Some(first) = points.first() {
                let mut with = points.clone();
                with.push(first.iter().zip(&shift).map(|(p, s)| p + s).collect());
                prop_assert_eq!(hypervolume(&with, &reference).unwrap(), base);
            }
            // Monotone: a superset never has less.
            let mut more = points.clone();
            more.extend(extra.iter().map(cut));
            prop_assert!(hypervolume(&more, &reference).unwrap() >= base);
            // Order does not matter (grid values: the sums are exact).
            let mut reversed = points.clone();
            reversed.reverse();
            prop_assert_eq!(hypervolume(&reversed, &reference).unwrap(), base);
        }
    }
}
