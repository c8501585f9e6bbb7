//! The physical floor of the tracking cost: what no controller can beat on a scenario's
//! nominal plant, its actuator bounds and its sampling rate.

use serde::Serialize;

use crate::{
    ClosedLoop, ContinuousPlant, Scenario, ScenarioError, Signal, StateVector, TruePlant, Waveform,
};

/// The costs of the one-step-ahead greedy controller of [`ise_floor`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Floor {
    /// Ts·Σ_k (y_k − r(t_k))², k = 0 … N−1.
    pub ise: f64,
    /// Ts·Σ_k |y_k − r(t_k)|.
    pub iae: f64,
    /// The periods whose input sat on a bound of the actuator.
    pub saturated_periods: usize,
    /// N.
    pub periods: usize,
}

/// Bisection steps on u per period: the bracket shrinks by 2⁻²⁰⁰, below an ulp of any finite
/// bracket.
const BISECTION_STEPS: usize = 200;

/// The ISE (and IAE) of the one-step-ahead greedy controller that knows the nominal plant
/// exactly and has no preview of the reference: at period k it picks the u_k in the actuator's
/// bounds \[lower, upper\] (held over the period, the scenario's RK4 steps, x(0) = 0, no
/// disturbance, no noise, no model uncertainty) that brings y_{k+1} = N(x_{k+1}) closest to
/// r(t_k).
///
/// For the IPMC, a monotone first-order plant, no input sequence within the bounds gives a
/// smaller |e_k| at any sample than this one (`docs/CONTROLLERS.md` gives the argument), so it
/// is the minimum ISE and IAE of any causal controller without preview. With unbounded input
/// it is Ts·(r(0)² + Σ Δr²), 3.0e-4 on the paper's reference. The actuator's rate limit is
/// ignored (it would break the argument). [`ise_floor_of`] is the same floor for a plant of
/// your own.
///
/// # Errors
/// The scenario's validation errors.
pub fn ise_floor(scenario: &Scenario) -> Result<Floor, ScenarioError> {
    scenario.validate()?;
    let plant = TruePlant::exact(scenario.model()?);
    let closed_loop = ClosedLoop::new(
        plant,
        scenario.reference.clone(),
        Waveform::default(),
        scenario.simulation,
    )?
    .with_actuator(scenario.actuator)?;
    ise_floor_of(&closed_loop)
}

/// The floor of [`ise_floor`] for the plant, reference, grid and actuator bounds of any
/// closed loop whose plant has a scalar state (its disturbance, sensor and rate limit are
/// ignored).
///
/// It is a floor, the least ISE and IAE of any causal controller without preview, where the
/// argument of [`ise_floor`] holds: a first-order plant (the compiler holds the state to
/// `f64`) whose output one period ahead, y_{k+1}, does not decrease as the held input u_k
/// increases, on the whole actuator range. For a plant that falls outside, it is the cost of
/// the greedy controller only. Inputs that take a step out of the plant's domain count as
/// undershooting the reference.
///
/// # Errors
/// [`ScenarioError::InvalidHorizon`] if the greedy input itself leaves the plant's domain.
pub fn ise_floor_of<R, D, P>(closed_loop: &ClosedLoop<R, D, P>) -> Result<Floor, ScenarioError>
where
    R: Signal,
    D: Signal,
    P: ContinuousPlant<State = f64>,
{
    let plant = closed_loop.plant();
    let grid = *closed_loop.config();
    let periods = closed_loop.periods();
    let ts = grid.ts;
    let h = ts / f64::from(grid.substeps);
    let (lower, upper) = (closed_loop.actuator().lower, closed_loop.actuator().upper);
    let reference = closed_loop.reference();
    let step = |x: f64, u: f64| -> Option<f64> {
        let mut x = x;
        for _ in 0..grid.substeps {
            let k1 = plant.rhs(&x, &plant.point(&x), u, 0.0);
            let x2 = x.axpy(0.5 * h, k1);
            if !plant.in_domain(&x2) {
                return None;
            }
            let k2 = plant.rhs(&x2, &plant.point(&x2), u, 0.0);
            let x3 = x.axpy(0.5 * h, k2);
            if !plant.in_domain(&x3) {
                return None;
            }
            let k3 = plant.rhs(&x3, &plant.point(&x3), u, 0.0);
            let x4 = x.axpy(h, k3);
            if !plant.in_domain(&x4) {
                return None;
            }
            let k4 = plant.rhs(&x4, &plant.point(&x4), u, 0.0);
            x = x.rk4(h / 6.0, k1, k2, k3, k4);
            if !plant.in_domain(&x) {
                return None;
            }
        }
        Some(x)
    };
    // y_{k+1} − r for input u; a step that leaves the domain (x < 0) counts as −∞.
    let miss = |x: f64, u: f64, r: f64| -> f64 {
        step(x, u).map_or(f64::NEG_INFINITY, |next| {
            plant.output(&next, &plant.point(&next)) - r
        })
    };
    let (mut e2, mut abs_e, mut saturated) = (0.0, 0.0, 0);
    let mut x = plant.initial_state();
    for k in 0..periods {
        let t = k as f64 * ts;
        let r = reference.value(t);
        let e = plant.output(&x, &plant.point(&x)) - r;
        e2 += e * e;
        abs_e += e.abs();
        // The bracket: the bounds, or (unbounded) doubled from ±1 until it holds the target.
        let mut lo = if lower.is_finite() { lower } else { -1.0 };
        let mut hi = if upper.is_finite() { upper } else { 1.0 };
        while upper.is_infinite() && miss(x, hi, r) < 0.0 && hi < f64::MAX / 4.0 {
            hi *= 2.0;
        }
        while lower.is_infinite() && miss(x, lo, r) > 0.0 && lo > -f64::MAX / 4.0 {
            lo *= 2.0;
        }
        let u = if miss(x, hi, r) <= 0.0 {
            saturated += usize::from(upper.is_finite());
            hi
        } else if miss(x, lo, r) >= 0.0 {
            saturated += usize::from(lower.is_finite());
            lo
        } else {
            for _ in 0..BISECTION_STEPS {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if miss(x, mid, r) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            // The closer of the two ends.
            if miss(x, hi, r).abs() <= miss(x, lo, r).abs() {
                hi
            } else {
                lo
            }
        };
        x = step(x, u).ok_or(ScenarioError::InvalidHorizon(grid.horizon))?;
    }
    Ok(Floor {
        ise: e2 * ts,
        iae: abs_e * ts,
        saturated_periods: saturated,
        periods,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Actuator;

    const PINNED_12S: f64 = 0.001_410_159_284_677_044_3;

    #[test]
    fn unbounded_input_gives_the_sampling_floor() {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 12.0;
        let floor = ise_floor(&scenario).unwrap();
        // y_0 = 0, then y_k = r(t_{k−1}): e = −0.2 at k = 0 and −0.3 at the step at 10 s.
        let expected = 1e-3 * (0.04 + 0.09);
        assert!((floor.ise - expected).abs() < 1e-12 * expected, "{floor:?}");
        assert!((floor.iae - 1e-3 * 0.5).abs() < 1e-12, "{floor:?}");
        assert_eq!(floor.saturated_periods, 0);
    }

    #[test]
    fn a_voltage_limit_raises_the_floor() {
        let mut scenario = Scenario::paper();
        scenario.simulation.horizon = 12.0;
        let free = ise_floor(&scenario).unwrap();
        scenario.actuator = Actuator::symmetric(2.0).unwrap();
        let limited = ise_floor(&scenario).unwrap();
        assert!(limited.ise > 2.0 * free.ise, "{limited:?} vs {free:?}");
        assert!(limited.saturated_periods > 0);
        scenario.actuator = Actuator::symmetric(0.5).unwrap();
        assert!(ise_floor(&scenario).unwrap().ise > limited.ise);
    }

    #[test]
    fn the_realistic_scenario_file_and_its_floor() {
        let text = include_str!("../scenarios/realistic.toml");
        let mut scenario = Scenario::from_toml_str(text, "realistic.toml").unwrap();
        assert_eq!(scenario.actuator, Actuator::symmetric(2.0).unwrap());
        assert_eq!(scenario.sensor.noise, 1e-3);
        assert!(scenario.disturbed);
        // Everything else is the paper's scenario.
        let paper = Scenario::paper();
        assert_eq!(
            (&scenario.plant, &scenario.reference, &scenario.controller),
            (&paper.plant, &paper.reference, &paper.controller)
        );
        scenario.simulation.horizon = 12.0;
        let floor = ise_floor(&scenario).unwrap();
        // Seeded exact-value regression (the full 50 s: `scenarios floor --scenario
        // crates/scenarios/scenarios/realistic.toml`).
        assert!(
            (floor.ise - PINNED_12S).abs() < 1e-12 * PINNED_12S,
            "{floor:?}"
        );
    }
}
