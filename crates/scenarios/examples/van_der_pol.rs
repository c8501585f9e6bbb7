//! Your own plant, the whole toolkit: a Van der Pol oscillator defined here, not in the
//! workspace, tracks y_d = sin t from x(0) = (2, 0) with an actuator limited to |u| ≤ 2. The
//! library's state-feedback ISMC (Eq. 7, n = 2, anti-windup on) is tuned by PSO on the ISE,
//! then run over a Monte Carlo set of ±20 % on μ; the last line printed is one JSON object.
//!
//! Run it with `cargo run --release -p ismc-rrcf-scenarios --example van_der_pol`.

use scenarios::{
    Actuator, Affine, ClosedLoop, Criterion, InputAffine, MonteCarlo, Sample, Setup,
    SimulationConfig, Sine, Spread, StateIsmc, TuneSettings, Waveform, tune_experiment,
};

/// ẋ₁ = x₂, ẋ₂ = μ(1 − x₁²)x₂ − x₁ + u + d, y = x₁: written once, for the loop and the law.
#[derive(Debug, Clone, Copy)]
struct VanDerPol(f64);

impl InputAffine<2> for VanDerPol {
    type State = [f64; 2];
    fn initial_state(&self) -> [f64; 2] {
        [2.0, 0.0]
    }
    fn drift(&self, x: &[f64; 2]) -> [f64; 2] {
        [x[1], self.lie_f_n_h(x)]
    }
    fn input_field(&self, _: &[f64; 2]) -> [f64; 2] {
        [0.0, 1.0]
    }
    fn output_derivatives(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }
    fn lie_f_n_h(&self, x: &[f64; 2]) -> f64 {
        self.0 * (1.0 - x[0] * x[0]) * x[1] - x[0]
    }
    fn lie_g_lie_f_n_minus_1_h(&self, _: &[f64; 2]) -> f64 {
        1.0
    }
}

#[expect(clippy::print_stdout, reason = "the example's one output line")]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let nominal = Affine(VanDerPol(1.0));
    let reference = Sine::new(0.0, 1.0, 1.0, 0.0)?;
    let grid = SimulationConfig::new(1e-3, 30.0)?;
    let closed_loop = ClosedLoop::new(nominal, reference, Waveform::default(), grid)?
        .with_actuator(Actuator::symmetric(2.0)?)?;
    let setup = Setup::new(closed_loop, StateIsmc::design(nominal, reference));
    // 20 particles × 40 generations on ITAE, which weighs the slow tail of the error.
    let mut settings = TuneSettings::default();
    (settings.particles, settings.generations, settings.criterion) = (20, 40, Criterion::Itae);
    let tuned = tune_experiment(&setup, &settings, &mut ())?;

    let mut samples: Vec<Sample<[f64; 2]>> = Vec::new();
    let run = setup.run(&tuned.gains, &mut samples)?;
    let last_10s = samples.iter().filter(|s| s.t >= 20.0);
    let max_abs_error_last_10s = last_10s.map(|s| s.error.abs()).fold(0.0, f64::max);

    // ±20 % on μ, sample i a pure function of (seed, i); the controller keeps μ = 1.
    let mu = Spread::uniform(0.8, 1.2)?;
    let family = setup.family(100, 7, |seed, i| Ok(Affine(VanDerPol(mu.at(seed, i)))))?;
    let (_, summary) = MonteCarlo::over(family, &tuned.gains, 7, "ismc")?.run_all()?;
    let ise = summary.ise.ok_or("no Monte Carlo sample completed")?;
    let json = serde_json::json!({
        "max_abs_error_last_10s": max_abs_error_last_10s, "peak_abs_u": run.metrics.peak_control,
        "tuned_gains": tuned.gains, "tuned_ise": run.metrics.ise, "montecarlo_ise_p50": ise.p50,
        "montecarlo_ise_p95": ise.p95, "completion_rate": summary.completion_rate,
    });
    println!("{json}");
    if max_abs_error_last_10s > 1e-5 || run.metrics.peak_control > 2.0 {
        return Err(format!("the tuned loop misses 1e-5 or |u| <= 2: {json}").into());
    }
    Ok(())
}
