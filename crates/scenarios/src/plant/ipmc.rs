//! The IPMC of Eq. (16) as the simulator integrates it: [`TruePlant`], the model with its own
//! parameters and the output uncertainty ΔN of Eq. (19); the plant of a scenario's
//! `[plant]` table with Table 1 parameters ([`PlantModel`] for `ipmc_plant::Parameters`) and
//! its controllers ([`AnyController`]).

use ipmc_plant::{OutputAndGain, Parameters, Plant};

use crate::controller::plant_controllers;
use crate::{
    AdaptiveIsmcRrcf, ContinuousPlant, Divergence, IsmcRrcf, PiRrcf, Pid, PlantKind, PlantModel,
    ScenarioError, TruePlant, Uncertainty,
};

plant_controllers! {
    /// One of the IPMC's controllers, chosen at run time (from the command line or a scenario
    /// file). Dispatch is a `match`, not a trait object; a tuning loop runs the concrete type
    /// (the crate's lockstep dispatch).
    pub enum AnyController for Parameters {
        /// ISMC-RRCF, gains k, ξ, μ, c, δ (Eqs. 22–23).
        IsmcRrcf(IsmcRrcf),
        /// PI-RRCF, gains Kp, Ki.
        PiRrcf(PiRrcf),
        /// PID, gains Kp, Ki, Kd.
        Pid(Pid),
        /// ISMC-RRCF with an adaptive boundary layer, gains k, ξ, μ, c, δ, λ.
        IsmcRrcfAdaptive(AdaptiveIsmcRrcf),
    }
}

/// The IPMC: Table 1 parameters by field name ([`Parameters::named`]), the controllers'
/// model `ipmc_plant::Plant`, the simulated [`TruePlant`] with ΔN and relative errors.
impl PlantModel for Parameters {
    const KIND: PlantKind = PlantKind::Ipmc;
    const PARAMETERS: &'static [&'static str] = &[
        "length",
        "thickness",
        "width",
        "temperature",
        "electrode_resistance",
        "diffusion_resistance",
        "youngs_modulus",
        "coupling_constant",
        "anion_concentration",
        "faraday",
        "gas_constant",
        "dielectric_constant",
    ];
    type Nominal = Plant;
    type Plant = TruePlant;
    type Controller = AnyController;

    controller_enum_forwarding!(vector: crate::simulate::vector_lockstep);

    fn lockstep_plants<R: crate::Signal, D: crate::Signal>(
        closed_loop: &crate::ClosedLoop<R, D, TruePlant>,
        plants: &[TruePlant],
        groups: &[usize],
        controllers: &mut [AnyController],
        cutoffs: &[Option<crate::Cutoff>],
    ) -> Option<Vec<crate::Run>> {
        crate::simulate::lockstep_plants(closed_loop, plants, groups, controllers, cutoffs)
    }

    fn parameter_mut(&mut self, name: &str) -> Option<&mut f64> {
        self.field_mut(name).ok()
    }

    fn nominal(&self) -> Result<Plant, ScenarioError> {
        Ok(Plant::new(*self)?)
    }

    fn true_plant(&self, uncertainty: &Uncertainty) -> Result<TruePlant, ScenarioError> {
        uncertainty.true_plant(self)
    }
}

impl ContinuousPlant for TruePlant {
    type State = f64;
    type Point = OutputAndGain;

    /// x(0) = 0 (SPEC §4).
    fn initial_state(&self) -> f64 {
        0.0
    }

    /// K(x), N(x) and √G(x) from one look-up of the plant's interpolation table
    /// ([`ipmc_plant::Plant::output_and_gain`], about 1e-15 of the closed forms).
    #[inline]
    fn point(&self, x: &f64) -> OutputAndGain {
        self.plant().output_and_gain(*x)
    }

    /// y = N(x) + Δ·√G(x) (Eqs. 17, 19).
    #[inline]
    fn output(&self, _x: &f64, at: &OutputAndGain) -> f64 {
        let delta = self.output_uncertainty();
        if delta == 0.0 {
            at.output
        } else {
            at.output + delta * at.sqrt_g
        }
    }

    /// ẋ = K(x)·(a·u − x) + d (Eq. 16 with the sign of SPEC §1).
    #[inline]
    fn rhs(&self, x: &f64, at: &OutputAndGain, u: f64, d: f64) -> f64 {
        at.gain * (self.plant().a() * u - x) + d
    }

    /// x ≥ 0 and finite (SPEC §1).
    #[inline]
    fn in_domain(&self, x: &f64) -> bool {
        (0.0..=f64::MAX).contains(x)
    }

    fn domain_error(&self, x: &f64) -> Divergence {
        match self.plant().check_state(*x) {
            Err(e) => Divergence::State(e),
            Ok(()) => Divergence::NonFiniteState {
                component: 0,
                value: *x,
            },
        }
    }
}
