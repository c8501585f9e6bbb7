//! Robust ISMC-RRCF tuning at the paper's budget (20 × 200) over 16 samples of the robust
//! scenario's uncertainty set, under an objective (the worst case, q95, mean + 1·std): with the
//! samples raced worst first (the default) and in their given order, a batch's samples after
//! the first two side by side on the vector kernel (the default, `SimdPath::Auto`) or one at a
//! time on the scalar lockstep (`SimdPath::Scalar`).

use scenarios::{
    ControllerConfig, ControllerKind, Objective, RobustSettings, SampleOrder, Scenario, SimdPath,
    TuneResult, TuneSettings, tune_robust_with_order,
};

use crate::Error;

/// Samples of the uncertainty set.
pub(crate) const SAMPLES: usize = 16;

/// The robust scenario shipped with `scenarios` (`crates/scenarios/scenarios/robust.toml`).
const ROBUST_TOML: &str = include_str!("../../../crates/scenarios/scenarios/robust.toml");

/// One robust tuning: its result and the CPU seconds it used.
pub(crate) struct RobustRun {
    pub(crate) result: TuneResult,
    pub(crate) cpu: Option<f64>,
}

/// The robust tuning under `objective` with `order` and `simd` on a pool of `threads`.
pub(crate) fn robust_tune(
    objective: Objective,
    order: SampleOrder,
    simd: SimdPath,
    threads: usize,
) -> Result<RobustRun, Error> {
    let scenario = Scenario::from_toml_str(ROBUST_TOML, "robust.toml")
        .map_err(|e| Error::run("robust.toml", e))?;
    let set = scenario
        .uncertainty_set
        .clone()
        .ok_or_else(|| Error::run("robust.toml", "no [uncertainty_set]"))?
        .with_samples(SAMPLES)
        .map_err(|e| Error::run("robust.toml", e))?;
    let robust = RobustSettings {
        set,
        objective,
        weight: 1.0,
    };
    let controller = ControllerConfig::new(ControllerKind::IsmcRrcf, Vec::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::run("rayon pool", e))?;
    let before = super::cpu_seconds();
    let result = pool
        .install(|| {
            tune_robust_with_order(
                &scenario,
                &controller,
                &robust,
                &TuneSettings::default(),
                order,
                simd,
                &mut (),
            )
        })
        .map_err(|e| Error::run("robust tuning", e))?;
    let cpu = super::cpu_seconds()
        .zip(before)
        .map(|(after, before)| after - before);
    Ok(RobustRun {
        result: result.tuning,
        cpu,
    })
}
