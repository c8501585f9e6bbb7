//! Several simulations of one closed loop advanced in lockstep: the tuner's fast path.
//!
//! One simulation is a dependency chain: every RK4 stage waits for the previous stage's K(x).
//! Advancing several independent simulations period by period, each stage for all of them
//! before the next stage, lets the CPU overlap the chains. Each lane computes exactly what
//! [`ClosedLoop::run`] computes, in the same order, except that K(x) and N(x) come from the
//! fused [`ipmc_plant::Plant::output_and_gain`] (its interpolation table: about 1e-15 relative,
//! 2e-13 at most), and y_k = N(x_k) shares its evaluation with the first stage's K(x_k). The
//! stage loops only raise a flag when a stage state leaves the domain; the lanes are searched
//! for it only then. Finished lanes (abandoned or diverged) leave the lockstep at once, so no
//! work is spent on them.
//!
//! A structure-of-arrays layout (one `Vec<f64>` per quantity, zipped iterators) was measured
//! and dropped: 11 % more instructions than these per-lane structs (callgrind, floor loop).

use super::{Accumulator, ClosedLoop, Cutoff, Divergence, Outcome, Run, Sample, diverged};
use ipmc_plant::Plant;

use crate::{Controller, Observation, Signal};

/// One simulation's state in the lockstep.
struct Lane<'c, C> {
    /// Index into the caller's controllers.
    slot: usize,
    controller: &'c mut C,
    cutoff: Option<Cutoff>,
    acc: Accumulator,
    /// x_k.
    x: f64,
    /// y_k, the measured output.
    y: f64,
    /// u_k, held over the period.
    u: f64,
    /// K(x_k), from the output's evaluation.
    gain: f64,
    /// The RK4 slopes so far and the current stage state.
    k1: f64,
    k2: f64,
    k3: f64,
    stage: f64,
}

impl<R: Signal, D: Signal> ClosedLoop<R, D> {
    /// Runs every controller of `controllers` (each reset first) on this loop, in lockstep,
    /// and returns their runs in order; `cutoffs[i]` (missing: none) may stop run i early.
    ///
    /// Each run equals [`ClosedLoop::evaluate`] of its controller to rounding (K and N are
    /// evaluated in the fused form of `Plant::output_and_gain`); the tests hold trajectories
    /// to 1e-9 relative. Allocates per call, never per period.
    pub fn evaluate_lockstep<C: Controller>(
        &self,
        controllers: &mut [C],
        cutoffs: &[Option<Cutoff>],
    ) -> Vec<Run> {
        self.run_lockstep(controllers, cutoffs, |_, _| {})
    }

    /// As [`ClosedLoop::evaluate_lockstep`], handing every period's [`Sample`] of run i to
    /// `record(i, sample)`.
    pub fn run_lockstep<C: Controller>(
        &self,
        controllers: &mut [C],
        cutoffs: &[Option<Cutoff>],
        mut record: impl FnMut(usize, &Sample),
    ) -> Vec<Run> {
        let ts = self.config.ts;
        let substeps = self.config.substeps;
        let h = ts / f64::from(substeps);
        let half = 0.5 * h;
        let sixth = h / 6.0;
        let plant = self.plant.plant();
        let a = plant.a();
        let delta = self.plant.output_uncertainty();
        let mut runs: Vec<Option<Run>> = controllers.iter().map(|_| None).collect();
        let mut lanes: Vec<Lane<'_, C>> = controllers
            .iter_mut()
            .enumerate()
            .map(|(slot, controller)| {
                controller.reset(ts);
                Lane {
                    slot,
                    controller,
                    cutoff: cutoffs.get(slot).copied().flatten(),
                    acc: Accumulator::new(&self.onsets),
                    x: 0.0,
                    y: 0.0,
                    u: 0.0,
                    gain: 0.0,
                    k1: 0.0,
                    k2: 0.0,
                    k3: 0.0,
                    stage: 0.0,
                }
            })
            .collect();
        let mut finish = |lane: Lane<'_, C>, outcome: Outcome| {
            if let Some(run) = runs.get_mut(lane.slot) {
                *run = Some(Run {
                    outcome,
                    metrics: lane.acc.finish(ts),
                });
            }
        };

        'periods: for k in 0..self.periods {
            if lanes.is_empty() {
                break;
            }
            // k < 2³² is exact in f64.
            let t = k as f64 * ts;
            let r = self.reference.value(t);
            if !r.is_finite() {
                for lane in lanes.drain(..) {
                    finish(lane, diverged(t, Divergence::Reference { value: r }));
                }
                break;
            }
            // Outputs first, for all lanes (independent chains the CPU overlaps), then control,
            // metrics and cutoff, lane by lane (each a chain that starts from y).
            for lane in &mut lanes {
                let f = plant.output_and_gain(lane.x);
                lane.y = if delta == 0.0 {
                    f.output
                } else {
                    f.output + delta * f.sqrt_g
                };
                lane.gain = f.gain;
            }
            let mut i = 0;
            while let Some(lane) = lanes.get_mut(i) {
                let y = lane.y;
                let e = y - r;
                let obs = Observation {
                    t,
                    reference: r,
                    output: y,
                    state: lane.x,
                };
                let ended = match lane.controller.control(&obs) {
                    Err(reason) => Some(diverged(t, reason)),
                    Ok(action) if !action.u.is_finite() => {
                        Some(diverged(t, Divergence::Control { u: action.u }))
                    }
                    Ok(action) => {
                        let u = action.u;
                        lane.u = u;
                        record(
                            lane.slot,
                            &Sample {
                                t,
                                reference: r,
                                output: y,
                                input: u,
                                error: e,
                                surface: action.surface,
                                state: lane.x,
                            },
                        );
                        lane.acc.add(t, e, u);
                        lane.cutoff.and_then(|cutoff| {
                            let partial = lane.acc.partial(cutoff.criterion) * ts;
                            (partial > cutoff.limit).then_some(Outcome::Abandoned {
                                t,
                                lower_bound: partial,
                            })
                        })
                    }
                };
                match ended {
                    Some(outcome) => finish(lanes.swap_remove(i), outcome),
                    None => i += 1,
                }
            }
            // The plant: `substeps` RK4 steps with u held, each stage for every lane before
            // the next stage, every stage state checked as in `ClosedLoop::rk4`.
            for j in 0..substeps {
                let t0 = t + f64::from(j) * h;
                let d1 = self.disturbance.value(t0);
                let d2 = self.disturbance.value(t0 + half);
                let d4 = self.disturbance.value(t0 + h);
                if let Some(value) = [d1, d2, d4].into_iter().find(|d| !d.is_finite()) {
                    for lane in lanes.drain(..) {
                        finish(lane, diverged(t0 + h, Divergence::Disturbance { value }));
                    }
                    break 'periods;
                }
                let t_end = t0 + h;
                let mut outside = false;
                for lane in &mut lanes {
                    let gain = if j == 0 {
                        lane.gain
                    } else {
                        plant.output_and_gain(lane.x).gain
                    };
                    lane.k1 = gain * (a * lane.u - lane.x) + d1;
                    lane.stage = lane.x + half * lane.k1;
                    outside |= !in_domain(lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let gain = plant.output_and_gain(lane.stage).gain;
                    lane.k2 = gain * (a * lane.u - lane.stage) + d2;
                    lane.stage = lane.x + half * lane.k2;
                    outside |= !in_domain(lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let gain = plant.output_and_gain(lane.stage).gain;
                    lane.k3 = gain * (a * lane.u - lane.stage) + d2;
                    lane.stage = lane.x + h * lane.k3;
                    outside |= !in_domain(lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let gain = plant.output_and_gain(lane.stage).gain;
                    let k4 = gain * (a * lane.u - lane.stage) + d4;
                    lane.stage = lane.x + sixth * (lane.k1 + 2.0 * lane.k2 + 2.0 * lane.k3 + k4);
                    outside |= !in_domain(lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                for lane in &mut lanes {
                    lane.x = lane.stage;
                }
            }
        }
        for lane in lanes {
            finish(lane, Outcome::Completed);
        }
        runs.into_iter()
            .map(|run| {
                run.unwrap_or_else(|| Run {
                    outcome: Outcome::Completed,
                    metrics: Accumulator::new(&[]).finish(ts),
                })
            })
            .collect()
    }
}

/// x ≥ 0 and finite: [`Plant::check_state`] without building its error, for the stage loops.
#[inline]
fn in_domain(x: f64) -> bool {
    (0.0..=f64::MAX).contains(&x)
}

/// If `outside` (a stage loop saw a state outside the domain), ends, as diverged at `t`, every
/// lane whose stage state left the domain x ≥ 0 or is not finite ([`Plant::check_state`], as
/// `ClosedLoop::rk4` checks it).
#[inline]
fn retire_outside_domain<'c, C>(
    lanes: &mut Vec<Lane<'c, C>>,
    finish: &mut impl FnMut(Lane<'c, C>, Outcome),
    plant: &Plant,
    outside: bool,
    t: f64,
) {
    if !outside {
        return;
    }
    let mut i = 0;
    while let Some(lane) = lanes.get(i) {
        match plant.check_state(lane.stage) {
            Ok(()) => i += 1,
            Err(e) => finish(lanes.swap_remove(i), diverged(t, Divergence::State(e))),
        }
    }
}
