//! The closed-loop kernels side by side: ns per control period of ISMC-RRCF by lanes in one
//! lockstep and by kernel (the scalar lockstep, the vector kernel's portable, AVX2 and
//! AVX-512 builds), the paper's tuning (a tenth of it) by batch size and kernel, and every
//! IPMC controller's tuning on the scalar lockstep and on `SimdPath::Auto`.

use std::time::Instant;

use scenarios::{
    AnyController, ControllerConfig, ControllerKind, Evaluator, InstructionSet, Scenario, SimdPath,
    TuneResult, TuneSettings, TuningFitness,
};

use crate::Error;

/// Lanes of one lockstep measured.
pub(crate) const LANES: [usize; 6] = [5, 10, 16, 20, 32, 64];

/// The kernels measured: a label and the path (a build the CPU lacks is skipped).
pub(crate) fn kernels() -> Vec<(&'static str, SimdPath)> {
    let mut kernels = vec![
        ("scalar lockstep", SimdPath::Scalar),
        ("vector, portable", SimdPath::Portable),
    ];
    for isa in [InstructionSet::Avx2, InstructionSet::Avx512] {
        if isa.is_supported() {
            kernels.push((isa.name(), SimdPath::Force(isa)));
        }
    }
    kernels
}

/// Lane `j`'s gains: `gains` with k, ξ and μ scaled by 0.85, 0.9, …, 1.15 in turn (c and δ
/// kept), so the lanes of a lockstep follow different trajectories, as a tuner's do.
pub(crate) fn spread(gains: &[f64], j: usize) -> Vec<f64> {
    let f = 1.0 + 0.05 * ((j % 7) as f64 - 3.0);
    gains
        .iter()
        .enumerate()
        .map(|(i, g)| if i < 3 { g * f } else { *g })
        .collect()
}

/// ns per control period (per lane) of `lanes` ISMC-RRCF simulations of the paper's run with
/// gains [`spread`] around `gains` in one lockstep on `path`, one thread (interleaved over the
/// kernels by the caller).
pub(crate) fn ns_per_period(
    scenario: &Scenario,
    gains: &[f64],
    lanes: usize,
    path: SimdPath,
) -> Result<f64, Error> {
    let mut sc = scenario.clone();
    sc.controller = ControllerConfig::new(ControllerKind::IsmcRrcf, gains.to_vec());
    let evaluator = sc
        .evaluator()
        .map_err(|e| Error::run("paper scenario", e))?
        .with_simd(path);
    let mut controllers: Vec<AnyController> = (0..lanes)
        .map(|j| evaluator.controller(&spread(gains, j)))
        .collect::<Result<_, _>>()
        .map_err(|e| Error::run("ismc-rrcf", e))?;
    let periods = (evaluator.closed_loop().periods() * lanes) as f64;
    let start = Instant::now();
    let runs = evaluator.evaluate_lockstep(&mut controllers, &[]);
    std::hint::black_box(runs);
    Ok(start.elapsed().as_secs_f64() * 1e9 / periods)
}

/// The IPMC's controllers, each tuned on both kernels by the bench.
pub(crate) const CONTROLLERS: [ControllerKind; 4] = [
    ControllerKind::IsmcRrcf,
    ControllerKind::IsmcRrcfAdaptive,
    ControllerKind::PiRrcf,
    ControllerKind::Pid,
];

/// The tuning of `kind` on `scenario` with `settings` on `path`, in a pool of `threads`.
pub(crate) fn tune_on(
    scenario: &Scenario,
    kind: ControllerKind,
    settings: &TuneSettings,
    path: SimdPath,
    threads: usize,
) -> Result<TuneResult, Error> {
    let (sc, evaluator) = tuning_evaluator(scenario, kind)?;
    let fitness = TuningFitness::new(evaluator.with_simd(path), settings.criterion);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::run("rayon pool", e))?;
    let full = sc.simulation.periods().unwrap_or(0) as u64;
    pool.install(|| {
        scenarios::run_swarm(kind, &fitness, settings, &mut (), full, || {
            fitness.simulated_periods()
        })
    })
    .map_err(|e| Error::run(format!("tune {}", kind.name()), e))
}

/// `scenario` with `kind` at its box's upper corner (any gains inside the box validate its
/// options; the swarm supplies its own) and its evaluator, as `scenarios::tune` builds them.
pub(crate) fn tuning_evaluator(
    scenario: &Scenario,
    kind: ControllerKind,
) -> Result<(Scenario, Evaluator), Error> {
    let mut sc = scenario.clone();
    sc.controller =
        ControllerConfig::new(kind, kind.search_bounds().iter().map(|b| b.upper).collect());
    let evaluator = sc
        .evaluator()
        .map_err(|e| Error::run("paper scenario", e))?;
    Ok((sc, evaluator))
}
