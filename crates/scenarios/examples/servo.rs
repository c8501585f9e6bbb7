//! A second plant of your own: a DC servo positioning stage with Coulomb friction, two states
//! (angle θ, speed ω), a ±12 V amplifier that slews at most 200 V/s, and a friction level
//! known only to ±50 %. The reference is a step table smoothed to C², so the ISMC's
//! feed-forward gets exact derivatives. The library's state-feedback ISMC is tuned robustly
//! over eight friction samples, the library's PID nominally, and both are scored over a
//! Monte Carlo set of 64 other friction levels; one JSON object is printed.
//!
//! Run it with `cargo run --release -p ismc-rrcf-scenarios --example servo`.

use scenarios::{
    Actuator, Affine, ClosedLoop, Experiment, InputAffine, MonteCarlo, Objective, Pid, Setup,
    SimulationConfig, SmoothSteps, Spread, StateIsmc, TuneSettings, Waveform, tune_experiment,
    tune_robust_experiment,
};

/// J·ω̇ = K·(u + d) − b·ω − F_c·tanh(ω/ε), θ̇ = ω, y = θ \[rad\].
#[derive(Debug, Clone, Copy)]
struct Servo {
    /// Coulomb friction torque F_c \[N·m\].
    friction: f64,
}

/// Inertia J \[kg·m²\], viscous friction b \[N·m·s\], motor gain K \[N·m/V\], and the speed ε
/// \[rad/s\] over which the friction's sign is smoothed.
const J: f64 = 0.01;
const B: f64 = 0.02;
const K: f64 = 0.5;
const EPS: f64 = 0.05;

impl InputAffine<2> for Servo {
    type State = [f64; 2];
    fn initial_state(&self) -> [f64; 2] {
        [0.0, 0.0]
    }
    fn drift(&self, x: &[f64; 2]) -> [f64; 2] {
        [x[1], self.lie_f_n_h(x)]
    }
    fn input_field(&self, _: &[f64; 2]) -> [f64; 2] {
        [0.0, K / J]
    }
    fn output_derivatives(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }
    fn lie_f_n_h(&self, x: &[f64; 2]) -> f64 {
        (-B * x[1] - self.friction * (x[1] / EPS).tanh()) / J
    }
    fn lie_g_lie_f_n_minus_1_h(&self, _: &[f64; 2]) -> f64 {
        K / J
    }
}

#[expect(clippy::print_stdout, reason = "the example's one output line")]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let nominal = Affine(Servo { friction: 0.1 });
    let reference = SmoothSteps::new([[0.5, 1.0], [4.0, -0.5], [7.0, 0.25]], 0.15, 2)?;
    let grid = SimulationConfig::new(1e-3, 10.0)?;
    let amplifier = Actuator {
        lower: -12.0,
        upper: 12.0,
        rate_limit: 200.0,
    };
    let closed_loop = ClosedLoop::new(nominal, reference.clone(), Waveform::default(), grid)?
        .with_actuator(amplifier)?;
    let friction = Spread::uniform(0.05, 0.15)?;
    let draw = |seed, i| {
        Ok(Affine(Servo {
            friction: friction.at(seed, i),
        }))
    };
    let settings = TuneSettings {
        particles: 20,
        generations: 30,
        ..TuneSettings::default()
    };

    let ismc = Setup::new(closed_loop.clone(), StateIsmc::design(nominal, reference));
    let robust = tune_robust_experiment(
        ismc.clone(),
        ismc.family(8, 1, draw)?,
        (Objective::Worst, 1.0),
        &settings,
        &mut (),
    )?;
    // Kp \[V/rad\], Ki \[V/(rad·s)\], Kd \[V·s/rad\]: a box for this servo, not the IPMC's.
    let pid = Setup::new(closed_loop, Pid::design()).with_bounds(&[
        (0.0, 500.0),
        (0.0, 2000.0),
        (0.0, 20.0),
    ])?;
    let nominal_pid = tune_experiment(&pid, &settings, &mut ())?;

    let ismc_row = score("ismc", &robust.tuning.gains, ismc.family(64, 2, draw)?)?;
    let pid_row = score("pid", &nominal_pid.gains, pid.family(64, 2, draw)?)?;
    println!("{{{ismc_row}, {pid_row}}}");
    Ok(())
}

/// `"name": {gains, ISE percentiles, completion rate}` of `gains` over `family`.
fn score<E: Experiment + std::fmt::Debug>(
    name: &str,
    gains: &[f64],
    family: Vec<E>,
) -> Result<String, Box<dyn std::error::Error>> {
    let (_, summary) = MonteCarlo::over(family, gains, 2, name)?.run_all()?;
    let ise = summary.ise.ok_or("no Monte Carlo sample completed")?;
    Ok(format!(
        "\"{name}\": {{\"gains\": {gains:?}, \"montecarlo_ise_p50\": {:e}, \
         \"montecarlo_ise_p95\": {:e}, \"completion_rate\": {}}}",
        ise.p50, ise.p95, summary.completion_rate
    ))
}
