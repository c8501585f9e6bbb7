//! The closed loop's one kernel: several simulations of one loop advanced in lockstep.
//!
//! One simulation is a dependency chain: every RK4 stage waits for the previous stage's
//! right-hand side. Advancing several independent simulations period by period, each stage
//! for all of them before the next stage, lets the CPU overlap the chains. Each lane computes
//! exactly what it would compute alone, in the same order, so a lane's trajectory does not
//! depend on the other lanes: [`ClosedLoop::run`] is this kernel with one lane. y_k shares the
//! plant's [`ContinuousPlant::point`] evaluation with the first stage's right-hand side. The
//! stage loops only raise a flag when a stage state leaves the domain; the lanes are searched
//! for it only then. Finished lanes (abandoned or diverged) leave the lockstep at once, so no
//! work is spent on them.
//!
//! The kernel is monomorphized over the plant, the controller and the stages: with an ideal
//! actuator and sensor (the paper's setting) it is instantiated without them.
//!
//! A structure-of-arrays layout (one `Vec<f64>` per quantity, zipped iterators) was measured
//! and dropped: 11 % more instructions than these per-lane structs (callgrind, floor loop).

use super::{
    Accumulator, ClosedLoop, Cutoff, Divergence, Outcome, Run, Sample, collect_runs, diverged,
};

use crate::{ContinuousPlant, Controller, Observation, Signal, StateVector};

/// One simulation's state in the lockstep.
struct Lane<'c, C, X, Pt> {
    /// Index into the caller's controllers.
    slot: usize,
    controller: &'c mut C,
    cutoff: Option<Cutoff>,
    acc: Accumulator,
    /// x_k.
    x: X,
    /// y_k, the true output.
    y: f64,
    /// u_k as applied, held over the period (u_{−1} = 0 before the first).
    u: f64,
    /// The plant's point at x_k, shared by the output and the first stage.
    point: Pt,
    /// The RK4 slopes so far and the current stage state.
    k1: X,
    k2: X,
    k3: X,
    stage: X,
}

impl<R: Signal, D: Signal, P: ContinuousPlant> ClosedLoop<R, D, P> {
    /// Runs every controller of `controllers` (each reset first) on this loop, in lockstep,
    /// and returns their runs in order; `cutoffs[i]` (missing: none) may stop run i early.
    ///
    /// Each run is bit-identical to [`ClosedLoop::evaluate`] of its controller. Allocates per
    /// call, never per period.
    pub fn evaluate_lockstep<C: Controller<P::State>>(
        &self,
        controllers: &mut [C],
        cutoffs: &[Option<Cutoff>],
    ) -> Vec<Run> {
        self.run_lockstep(controllers, cutoffs, |_, _| {})
    }

    /// As [`ClosedLoop::evaluate_lockstep`], handing every period's [`Sample`] of run i to
    /// `record(i, sample)`.
    pub fn run_lockstep<C: Controller<P::State>>(
        &self,
        controllers: &mut [C],
        cutoffs: &[Option<Cutoff>],
        record: impl FnMut(usize, &Sample<P::State>),
    ) -> Vec<Run> {
        if self.actuator.is_ideal() && self.sensor.is_ideal() {
            self.kernel::<false, C>(controllers, cutoffs, record)
        } else {
            self.kernel::<true, C>(controllers, cutoffs, record)
        }
    }

    /// The kernel; `STAGES` is false only for an ideal actuator and sensor (the stages are
    /// then compiled out: clipping to ±∞ and adding no noise would give the same bits).
    #[inline]
    fn kernel<const STAGES: bool, C: Controller<P::State>>(
        &self,
        controllers: &mut [C],
        cutoffs: &[Option<Cutoff>],
        mut record: impl FnMut(usize, &Sample<P::State>),
    ) -> Vec<Run> {
        let ts = self.config.ts;
        let substeps = self.config.substeps;
        let (h, half) = self.config.stage_steps();
        let sixth = h / 6.0;
        let plant = &self.plant;
        let x0 = plant.initial_state();
        let point0 = plant.point(&x0);
        let mut runs: Vec<Option<Run>> = controllers.iter().map(|_| None).collect();
        let mut lanes: Vec<Lane<'_, C, P::State, P::Point>> = controllers
            .iter_mut()
            .enumerate()
            .map(|(slot, controller)| {
                controller.reset(ts);
                Lane {
                    slot,
                    controller,
                    cutoff: cutoffs.get(slot).copied().flatten(),
                    acc: Accumulator::new(&self.onsets),
                    x: x0,
                    y: 0.0,
                    u: 0.0,
                    point: point0,
                    k1: x0,
                    k2: x0,
                    k3: x0,
                    stage: x0,
                }
            })
            .collect();
        let mut finish = |lane: Lane<'_, C, P::State, P::Point>, outcome: Outcome| {
            if let Some(run) = runs.get_mut(lane.slot) {
                *run = Some(Run {
                    outcome,
                    metrics: lane.acc.finish(ts),
                });
            }
        };

        // The sensor's state noise, `dim` values a period (empty without it, and never read
        // without the stages). Tested lane by lane: a kernel instance of its own (a const
        // parameter, as `STAGES`) changed how the compiler inlined the other instances, and
        // cost runs without state noise up to 14 % more instructions (callgrind); this test
        // costs about 1 % with the stages and nothing without them.
        let state_noise: &[f64] = if STAGES { &self.state_noise } else { &[] };
        let dim = self.state_components;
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
                lane.point = plant.point(&lane.x);
                lane.y = plant.output(&lane.x, &lane.point);
            }
            let noise = if STAGES {
                self.noise.get(k).copied().unwrap_or(0.0)
            } else {
                0.0
            };
            let mut i = 0;
            while let Some(lane) = lanes.get_mut(i) {
                let y = lane.y;
                // A y_k that is not finite ends the lane before its controller sees it and the
                // period counts.
                let ended = if y.is_finite() {
                    let e = y - r;
                    let measured = if STAGES {
                        self.sensor.measure(y, noise)
                    } else {
                        y
                    };
                    let state = if state_noise.is_empty() {
                        lane.x
                    } else {
                        // Period k's values start at k·dim; `perturbed` reads the first dim.
                        lane.x
                            .perturbed(state_noise.get(k * dim..).unwrap_or_default())
                    };
                    let (lower, upper) = if STAGES {
                        self.actuator.limits(lane.u, ts)
                    } else {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    };
                    let obs = Observation {
                        t,
                        reference: r,
                        output: measured,
                        state,
                        applied: lane.u,
                        lower_limit: lower,
                        upper_limit: upper,
                    };
                    match lane.controller.control(&obs) {
                        Err(reason) => Some(diverged(t, reason)),
                        Ok(action) if !action.u.is_finite() => {
                            Some(diverged(t, Divergence::Control { u: action.u }))
                        }
                        Ok(action) => {
                            let command = action.u;
                            // lower ≤ upper by the actuator's validation (and u_{k−1} within them).
                            let u = if STAGES {
                                command.max(lower).min(upper)
                            } else {
                                command
                            };
                            lane.u = u;
                            record(
                                lane.slot,
                                &Sample {
                                    t,
                                    reference: r,
                                    output: y,
                                    measured,
                                    command,
                                    input: u,
                                    error: e,
                                    surface: action.surface,
                                    state: lane.x,
                                },
                            );
                            lane.acc.add(t, r, e, u);
                            lane.cutoff.and_then(|cutoff| {
                                let partial = lane.acc.partial(cutoff.criterion) * ts;
                                (partial > cutoff.limit).then_some(Outcome::Abandoned {
                                    t,
                                    lower_bound: partial,
                                })
                            })
                        }
                    }
                } else {
                    Some(diverged(t, Divergence::NonFiniteOutput { value: y }))
                };
                match ended {
                    Some(outcome) => finish(lanes.swap_remove(i), outcome),
                    None => i += 1,
                }
            }
            // The plant: `substeps` RK4 steps with u held, each stage for every lane before
            // the next stage, every stage state checked against the plant's domain.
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
                    if j > 0 {
                        lane.point = plant.point(&lane.x);
                    }
                    lane.k1 = plant.rhs(&lane.x, &lane.point, lane.u, d1);
                    lane.stage = lane.x.axpy(half, lane.k1);
                    outside |= !plant.in_domain(&lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let at = plant.point(&lane.stage);
                    lane.k2 = plant.rhs(&lane.stage, &at, lane.u, d2);
                    lane.stage = lane.x.axpy(half, lane.k2);
                    outside |= !plant.in_domain(&lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let at = plant.point(&lane.stage);
                    lane.k3 = plant.rhs(&lane.stage, &at, lane.u, d2);
                    lane.stage = lane.x.axpy(h, lane.k3);
                    outside |= !plant.in_domain(&lane.stage);
                }
                retire_outside_domain(&mut lanes, &mut finish, plant, outside, t_end);
                let mut outside = false;
                for lane in &mut lanes {
                    let at = plant.point(&lane.stage);
                    let k4 = plant.rhs(&lane.stage, &at, lane.u, d4);
                    lane.stage = lane.x.rk4(sixth, lane.k1, lane.k2, lane.k3, k4);
                    outside |= !plant.in_domain(&lane.stage);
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
        collect_runs(runs, ts)
    }
}

/// If `outside` (a stage loop saw a state outside the domain), ends, as diverged at `t`, every
/// lane whose stage state left the plant's domain, with the plant's reason.
#[inline]
fn retire_outside_domain<'c, C, P: ContinuousPlant>(
    lanes: &mut Vec<Lane<'c, C, P::State, P::Point>>,
    finish: &mut impl FnMut(Lane<'c, C, P::State, P::Point>, Outcome),
    plant: &P,
    outside: bool,
    t: f64,
) {
    if !outside {
        return;
    }
    let mut i = 0;
    while let Some(lane) = lanes.get(i) {
        if plant.in_domain(&lane.stage) {
            i += 1;
        } else {
            let reason = plant.domain_error(&lane.stage);
            finish(lanes.swap_remove(i), diverged(t, reason));
        }
    }
}
