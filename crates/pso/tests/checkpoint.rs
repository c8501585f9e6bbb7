//! Checkpoint and resume: a run restored from the state after any generation ends bit-identical
//! to the uninterrupted run; a state of another run, or a corrupted one, is a typed error.

use std::sync::Arc;

use pso::{
    Config, Fitness, Inertia, Observer, Pso, PsoError, PsoResult, Recorder, State, StopReason,
};

use crate::common::{Snapshot, StepSchedule, on_threads};
use crate::constrained::Cumulative;
use crate::functions::rastrigin;
use crate::problems::WELDED_BEAM;

/// Keeps a clone of the state after every generation.
#[derive(Default)]
struct Saver {
    states: Vec<State>,
}

impl Observer for Saver {
    fn observe_state(&mut self, state: &State) {
        self.states.push(state.clone());
    }
}

/// Everything observable of a run, for bit-exact comparisons.
#[derive(Debug, PartialEq)]
struct Run {
    result: PsoResult,
    records: Vec<pso::GenerationRecord>,
    swarm: Snapshot,
}

fn bits(run: &Run) -> Vec<u64> {
    let mut out = vec![
        run.result.best_fitness.to_bits(),
        run.result.best_violation.to_bits(),
    ];
    out.extend(run.result.best_position.iter().map(|x| x.to_bits()));
    for r in &run.records {
        out.push(r.best_fitness.to_bits());
        out.push(r.best_violation.to_bits());
        out.push(r.mean_fitness.map_or(0, f64::to_bits));
        out.push(r.fitness_spread.map_or(0, f64::to_bits));
        out.extend(r.best_position.iter().map(|x| x.to_bits()));
    }
    for g in run.swarm.positions.iter().chain(&run.swarm.velocities) {
        out.extend(g.iter().map(|x| x.to_bits()));
    }
    out
}

/// The uninterrupted run, and the state after each of its generations.
fn uninterrupted<F: Fitness>(config: &Config, fitness: &F) -> (Run, Vec<State>) {
    let mut observers = ((Recorder::new(), Snapshot::default()), Saver::default());
    let result = Pso::new(config.clone())
        .run(fitness, &mut observers)
        .unwrap();
    let ((history, swarm), saver) = observers;
    let run = Run {
        result,
        records: history.into_records(),
        swarm,
    };
    (run, saver.states)
}

/// The run resumed from `state` (after generation `k`), glued after the first `k + 1`
/// generations of `full`.
fn resumed<F: Fitness>(config: &Config, fitness: &F, state: State, full: &Run) -> Run {
    let k = state.generation();
    let mut observers = (Recorder::new(), Snapshot::default());
    let result = Pso::new(config.clone())
        .resume(state, fitness, &mut observers)
        .unwrap();
    let (history, swarm) = observers;
    let mut records = full.records[..=k].to_vec();
    records.extend(history.into_records());
    let glue = |a: &[Vec<f64>], b: Vec<Vec<f64>>| [a[..=k].to_vec(), b].concat();
    let swarm = Snapshot {
        positions: glue(&full.swarm.positions, swarm.positions),
        velocities: glue(&full.swarm.velocities, swarm.velocities),
        personal_best_fitness: glue(
            &full.swarm.personal_best_fitness,
            swarm.personal_best_fitness,
        ),
        best_fitness: [full.swarm.best_fitness[..=k].to_vec(), swarm.best_fitness].concat(),
        best_position: glue(&full.swarm.best_position, swarm.best_position),
        inertia: [full.swarm.inertia[..=k].to_vec(), swarm.inertia].concat(),
    };
    Run {
        result,
        records,
        swarm,
    }
}

/// Resumes from the state after generations 0, 1, the middle and the last, in process (a
/// clone) and, with the `serde` feature, through JSON; each must equal the full run.
fn check_resume<F: Fitness>(config: &Config, fitness: &F) -> Run {
    let (full, states) = uninterrupted(config, fitness);
    let last = states.len() - 1;
    assert_eq!(last, full.result.generations);
    assert_eq!(states[last].stop_reason(), Some(full.result.stop_reason));
    assert_eq!(states[last].result().as_ref(), Some(&full.result));
    for k in [0, 1, last / 2, last.saturating_sub(1), last] {
        let state = states[k].clone();
        assert_eq!(state.generation(), k);
        let again = resumed(config, fitness, state, &full);
        assert_eq!(again, full, "resumed from the clone after generation {k}");
        assert_eq!(bits(&again), bits(&full));
        #[cfg(feature = "serde")]
        {
            let json = serde_json::to_string(&states[k]).unwrap();
            let state: State = serde_json::from_str(&json).unwrap();
            // The round trip is exact: serializing again gives the same text.
            assert_eq!(serde_json::to_string(&state).unwrap(), json);
            let again = resumed(config, fitness, state, &full);
            assert_eq!(again, full, "resumed from JSON after generation {k}");
            assert_eq!(bits(&again), bits(&full));
        }
    }
    full
}

fn rastrigin_config() -> Config {
    Config::builder(vec![(-5.12, 5.12); 4])
        .swarm_size(10)
        .max_generations(40)
        .batch_size(3)
        .seed(2023)
        .build()
        .unwrap()
}

#[test]
fn resume_is_bit_identical_unconstrained() {
    let full = check_resume(&rastrigin_config(), &rastrigin);
    assert_eq!(full.result.stop_reason, StopReason::MaxGenerations);
}

#[test]
fn resume_is_bit_identical_with_the_stall_rule() {
    // The stall memory is part of the state: this run stops by it, well before G_max.
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(8)
        .max_generations(500)
        .stall(6, 1e-3)
        .seed(4)
        .build()
        .unwrap();
    let full = check_resume(&config, &rastrigin);
    assert_eq!(full.result.stop_reason, StopReason::Stalled);
}

#[test]
fn resume_is_bit_identical_with_constraints() {
    let config = Config::builder(WELDED_BEAM.bounds.iter().copied())
        .swarm_size(12)
        .max_generations(30)
        .seed(9)
        .build()
        .unwrap();
    let full = check_resume(&config, &WELDED_BEAM);
    assert!(full.records[0].best_violation > 0.0 || full.records[0].feasible > 0);
}

#[test]
fn resume_is_bit_identical_with_the_constrained_preset() {
    // Violation scales and ε(0) are part of the state, and the polish runs after the last
    // generation on every path.
    let config = Config::constrained(WELDED_BEAM.bounds.iter().copied())
        .swarm_size(12)
        .max_generations(30)
        .polish(300)
        .seed(9)
        .build()
        .unwrap();
    let full = check_resume(&config, &WELDED_BEAM);
    assert!(full.result.polish_evaluations > 0);
}

#[test]
fn resume_is_bit_identical_with_early_abandon_and_constraints() {
    let config = Config::builder(vec![(-5.12, 5.12); 3])
        .swarm_size(12)
        .max_generations(30)
        .seed(11)
        .build()
        .unwrap();
    for combined in [false, true] {
        let fitness = Cumulative {
            combined,
            ..Cumulative::default()
        };
        let full = check_resume(&config, &fitness);
        assert!(full.result.abandoned_evaluations > 0);
    }
}

#[test]
fn resume_is_bit_identical_with_a_custom_schedule() {
    let config = Config::builder(vec![(-5.12, 5.12); 2])
        .swarm_size(6)
        .max_generations(20)
        // A custom schedule, which a checkpoint stores as its table of weights.
        .inertia(Inertia::Custom(Arc::new(StepSchedule {
            at: 10,
            before: 0.9,
            after: 0.5,
        })))
        .seed(1)
        .build()
        .unwrap();
    check_resume(&config, &rastrigin);
}

#[test]
fn resume_on_another_thread_count_is_bit_identical() {
    let config = rastrigin_config();
    let (full, states) = on_threads(1, || uninterrupted(&config, &rastrigin));
    let again = on_threads(2, || {
        resumed(&config, &rastrigin, states[17].clone(), &full)
    });
    assert_eq!(again, full);
}

#[test]
fn start_then_steps_equal_run() {
    let config = rastrigin_config();
    let pso = Pso::new(config.clone());
    let (full, _) = uninterrupted(&config, &rastrigin);
    let mut history = Recorder::new();
    let mut state = pso.start(&rastrigin, &mut history).unwrap();
    while state.stop_reason().is_none() {
        pso.step(&mut state, &rastrigin, &mut history).unwrap();
    }
    assert_eq!(state.result().unwrap(), full.result);
    assert_eq!(history.records(), &full.records[..]);
    assert_eq!(state.best_fitness(), full.result.best_fitness);
    assert_eq!(state.best_position(), &full.result.best_position[..]);
    assert_eq!(state.evaluations(), full.result.evaluations);
    // A finished run refuses another step, and resuming it just returns the result.
    assert_eq!(
        pso.step(&mut state, &rastrigin, &mut ()),
        Err(PsoError::RunFinished { generation: 40 })
    );
    assert_eq!(pso.resume(state, &rastrigin, &mut ()).unwrap(), full.result);
}

#[test]
fn a_state_of_another_configuration_or_fitness_is_refused() {
    let config = rastrigin_config();
    let state = Pso::new(config.clone()).start(&rastrigin, &mut ()).unwrap();
    let other = |builder: pso::ConfigBuilder| Pso::new(builder.build().unwrap());
    let base = || {
        Config::builder(vec![(-5.12, 5.12); 4])
            .swarm_size(10)
            .max_generations(40)
            .batch_size(3)
            .seed(2023)
    };
    let cases = [
        (base().seed(2024), "seed"),
        (base().swarm_size(11), "swarm_size"),
        (base().max_generations(41), "max_generations"),
        (base().inertia(Inertia::Constant(0.7)), "inertia"),
        (
            base().individual_acceleration(1.3),
            "individual_acceleration (C1)",
        ),
        (base().velocity_fraction(0.2), "velocity_max"),
        (base().stall(3, 0.0), "stall"),
        (base().early_abandon(false), "early_abandon"),
    ];
    for (builder, field) in cases {
        let error = other(builder)
            .resume(state.clone(), &rastrigin, &mut ())
            .unwrap_err();
        assert_eq!(error, PsoError::CheckpointMismatch { field });
        assert!(error.to_string().contains(field), "{error}");
    }
    // The same settings built again are accepted.
    assert!(
        other(base())
            .resume(state.clone(), &rastrigin, &mut ())
            .is_ok()
    );
    // Another number of constraints.
    let error = Pso::new(config)
        .resume(state, &WELDED_BEAM, &mut ())
        .unwrap_err();
    assert_eq!(
        error,
        PsoError::CheckpointConstraints {
            saved: 0,
            fitness: 7
        }
    );
}

#[cfg(feature = "serde")]
mod serialized {
    use proptest::prelude::*;
    use serde_json::Value;

    use super::*;

    fn saved(generation: usize) -> (Config, String) {
        let config = Config::builder(WELDED_BEAM.bounds.iter().copied())
            .swarm_size(5)
            .max_generations(12)
            .seed(3)
            .build()
            .unwrap();
        let (_, states) = uninterrupted(&config, &WELDED_BEAM);
        (config, serde_json::to_string(&states[generation]).unwrap())
    }

    /// An edit of a saved state's JSON.
    type Edit = Box<dyn FnOnce(&mut Value)>;

    fn edited(json: &str, edit: impl FnOnce(&mut Value)) -> Result<State, serde_json::Error> {
        let mut value: Value = serde_json::from_str(json).unwrap();
        edit(&mut value);
        serde_json::from_value(value)
    }

    #[test]
    fn a_config_round_trips_exactly_and_is_validated() {
        let config = rastrigin_config();
        let json = serde_json::to_string(&config).unwrap();
        let back: Config = serde_json::from_str(&json).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), json);
        let mut value: Value = serde_json::from_str(&json).unwrap();
        value["swarm_size"] = 0.into();
        let error = serde_json::from_value::<Config>(value).unwrap_err();
        assert!(error.to_string().contains("swarm size m is 0"), "{error}");
    }

    #[test]
    fn corrupted_states_are_typed_errors() {
        let (_, json) = saved(4);
        let cases: [(&str, Edit); 9] = [
            ("format", Box::new(|v| v["format"] = 99.into())),
            (
                "positions",
                Box::new(|v| {
                    v["positions"].as_array_mut().unwrap().pop();
                }),
            ),
            ("global best", Box::new(|v| v["global_index"] = 4.into())),
            ("generation", Box::new(|v| v["generation"] = 13.into())),
            ("evaluations", Box::new(|v| v["evaluations"] = 7.into())),
            (
                "outside the bounds",
                Box::new(|v| {
                    v["positions"][0] = 5.0f64.to_bits().into();
                }),
            ),
            (
                "violation",
                Box::new(|v| {
                    v["best_violation"][0] = (-1.0f64).to_bits().into();
                }),
            ),
            (
                "personal best constraints",
                Box::new(|v| {
                    v["constraint_count"] = 6.into();
                }),
            ),
            (
                "lower bounds",
                Box::new(|v| {
                    v["config"]["lower"].as_array_mut().unwrap().pop();
                }),
            ),
        ];
        for (what, edit) in cases {
            let error = edited(&json, edit).unwrap_err().to_string();
            assert!(
                error.contains("checkpoint is invalid") && error.contains(what),
                "{what}: {error}"
            );
        }
        // Not JSON of a state at all.
        assert!(serde_json::from_str::<State>(&json[..json.len() / 2]).is_err());
        assert!(serde_json::from_str::<State>("{\"format\": 1}").is_err());
        let unknown = edited(&json, |v| v["extra"] = 1.into()).unwrap_err();
        assert!(unknown.to_string().contains("unknown field"), "{unknown}");
    }

    #[test]
    fn the_saved_stream_positions_are_what_resumes_exactly() {
        // Shifting one particle's stream by one f64 draw (two words) changes the resumed run:
        // the streams are really restored from the checkpoint, not re-derived.
        let config = rastrigin_config();
        let (full, states) = uninterrupted(&config, &rastrigin);
        let json = serde_json::to_string(&states[5]).unwrap();
        let value: Value = serde_json::from_str(&json).unwrap();
        let word = value["stream_positions"][0].as_u64().unwrap();
        // Particle 0 drew 2·4 + 2·4 words at generation 0, then 2·2·4 per generation.
        assert_eq!(word, 2 * 8 + 5 * 16);
        let shifted = edited(&json, |v| v["stream_positions"][0] = (word + 2).into()).unwrap();
        assert_ne!(resumed(&config, &rastrigin, shifted, &full), full);
        let same = edited(&json, |_| {}).unwrap();
        assert_eq!(resumed(&config, &rastrigin, same, &full), full);
    }

    #[test]
    fn a_saved_state_refuses_another_configuration() {
        let (config, json) = saved(2);
        let state: State = serde_json::from_str(&json).unwrap();
        let other = Pso::new(
            Config::builder(WELDED_BEAM.bounds.iter().copied())
                .swarm_size(5)
                .max_generations(12)
                .seed(4)
                .build()
                .unwrap(),
        );
        assert_eq!(
            other
                .resume(state.clone(), &WELDED_BEAM, &mut ())
                .unwrap_err(),
            PsoError::CheckpointMismatch { field: "seed" }
        );
        assert!(
            Pso::new(config)
                .resume(state, &WELDED_BEAM, &mut ())
                .is_ok()
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 200,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0xC0FFEE),
            ..ProptestConfig::default()
        })]

        /// Any single-byte corruption of a saved state is refused with an error, or gives a
        /// state that resumes (or is refused) without panicking.
        #[test]
        fn byte_corruption_never_panics(index in any::<proptest::sample::Index>(), byte in 0u8..128) {
            let (config, json) = saved(3);
            let mut bytes = json.into_bytes();
            let i = index.index(bytes.len());
            bytes[i] = byte;
            if let Ok(text) = String::from_utf8(bytes)
                && let Ok(state) = serde_json::from_str::<State>(&text)
            {
                let _ = Pso::new(config).resume(state, &WELDED_BEAM, &mut ());
            }
        }
    }
}
