//! The plant side of the closed loop: what the simulator needs of any continuous-time plant,
//! and the plants this crate ships (the IPMC of Eq. 16 with its uncertainty, and a Van der Pol
//! oscillator of relative degree 2).
//!
//! The simulator is the solver and the plant is the problem, as in argmin: a user implements
//! [`ContinuousPlant`] for their own plant and [`crate::ClosedLoop`] owns the loop (zero-order
//! hold, RK4, the actuator and sensor stages, metrics and early abandon).

/// [`PlantModel::controllers`], [`PlantModel::controller`] and [`PlantModel::lockstep`] of a
/// plant, in an `impl PlantModel`: they forward to the plant's controller enum
/// (`plant_controllers!`). `vector: path` names the plant's vector kernel, which the lockstep
/// tries first (it returns `None` for a batch without a vector form).
macro_rules! controller_enum_forwarding {
    ($(vector: $vector:path)?) => {
        fn controllers() -> &'static [crate::ControllerKind] {
            Self::Controller::KINDS
        }

        fn controller(
            kind: crate::ControllerKind,
            config: &crate::ControllerConfig,
            gains: &[f64],
            nominal: Self::Nominal,
        ) -> Result<Self::Controller, crate::ScenarioError> {
            Self::Controller::build(kind, config, gains, nominal)
        }

        fn lockstep<R: crate::Signal, D: crate::Signal>(
            closed_loop: &crate::ClosedLoop<R, D, Self::Plant>,
            controllers: &mut [Self::Controller],
            cutoffs: &[Option<crate::Cutoff>],
        ) -> Vec<crate::Run> {
            $(
                if let Some(runs) = $vector(closed_loop, controllers, cutoffs) {
                    return runs;
                }
            )?
            Self::Controller::lockstep(closed_loop, controllers, cutoffs)
        }
    };
}

mod affine;
mod ipmc;
mod pendulum;

pub use self::affine::{Affine, InputAffine};
pub use self::ipmc::AnyController;
pub use self::pendulum::{Pendulum, PendulumController, PendulumParameters};

use crate::Divergence;

/// A fixed-size plant state that RK4 can combine: `f64` for a first-order plant, `[f64; N]`
/// for an n-th order one. The operations are written out so that a scalar state and a
/// one-element array give the same bits.
pub trait StateVector: Copy + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// `self + h·k`.
    #[must_use]
    fn axpy(self, h: f64, k: Self) -> Self;

    /// The RK4 combination `self + sixth·(k1 + 2·k2 + 2·k3 + k4)`, with `sixth` = h/6.
    #[must_use]
    fn rk4(self, sixth: f64, k1: Self, k2: Self, k3: Self, k4: Self) -> Self;

    /// The first non-finite component and its index, if any.
    fn first_non_finite(&self) -> Option<(usize, f64)>;

    /// The components, for recording (a trajectory CSV has one column per component).
    fn components(&self) -> impl Iterator<Item = f64>;

    /// `self` with `noise[i]` added to component i (x_i + n_i), as the sensor's state noise
    /// reaches a controller; a component without an entry in `noise` is left as it is.
    #[must_use]
    fn perturbed(self, noise: &[f64]) -> Self;
}

impl StateVector for f64 {
    #[inline]
    fn axpy(self, h: f64, k: Self) -> Self {
        self + h * k
    }

    #[inline]
    fn rk4(self, sixth: f64, k1: Self, k2: Self, k3: Self, k4: Self) -> Self {
        self + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }

    fn first_non_finite(&self) -> Option<(usize, f64)> {
        (!self.is_finite()).then_some((0, *self))
    }

    fn components(&self) -> impl Iterator<Item = f64> {
        std::iter::once(*self)
    }

    #[inline]
    fn perturbed(self, noise: &[f64]) -> Self {
        noise.first().map_or(self, |n| self + n)
    }
}

impl<const N: usize> StateVector for [f64; N] {
    #[inline]
    fn axpy(self, h: f64, k: Self) -> Self {
        let mut out = self;
        for (o, k) in out.iter_mut().zip(k) {
            *o += h * k;
        }
        out
    }

    #[inline]
    fn rk4(self, sixth: f64, k1: Self, k2: Self, k3: Self, k4: Self) -> Self {
        let mut out = self;
        for (i, o) in out.iter_mut().enumerate() {
            let (a, b, c, d) = (k1[i], k2[i], k3[i], k4[i]);
            *o += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
        out
    }

    fn first_non_finite(&self) -> Option<(usize, f64)> {
        self.iter()
            .copied()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
    }

    fn components(&self) -> impl Iterator<Item = f64> {
        self.iter().copied()
    }

    #[inline]
    fn perturbed(self, noise: &[f64]) -> Self {
        let mut out = self;
        for (o, n) in out.iter_mut().zip(noise) {
            *o += n;
        }
        out
    }
}

/// A continuous-time SISO plant ẋ = f(x, u, d), y = h(x), as the simulator integrates it.
///
/// Per control period the simulator evaluates [`ContinuousPlant::point`] at x_k once and hands
/// it to both [`ContinuousPlant::output`] (y_k) and the first RK4 stage's
/// [`ContinuousPlant::rhs`]; each later stage evaluates its own point. `Point` carries the
/// state-dependent quantities the two share (the IPMC: K(x), N(x) and √G(x) from one table
/// look-up); a plant with nothing to share uses `()`.
///
/// After every RK4 stage the simulator asks [`ContinuousPlant::in_domain`] (a cheap flag) and
/// only when it is false [`ContinuousPlant::domain_error`], which ends the run as diverged with
/// that reason. The methods are called in the inner loop: keep them allocation-free.
pub trait ContinuousPlant: Send + Sync {
    /// The state, e.g. `f64` or `[f64; 2]`.
    type State: StateVector;
    /// What one evaluation at a state gives both the output and the right-hand side.
    type Point: Copy;

    /// x(0).
    fn initial_state(&self) -> Self::State;

    /// The shared quantities at x.
    fn point(&self, x: &Self::State) -> Self::Point;

    /// The plant's true output y = h(x) (the metrics are computed on it; the controller sees it
    /// through the sensor).
    fn output(&self, x: &Self::State, at: &Self::Point) -> f64;

    /// ẋ = f(x, u, d) with the input u held and the disturbance d at the stage time.
    fn rhs(&self, x: &Self::State, at: &Self::Point, u: f64, d: f64) -> Self::State;

    /// Whether x lies in the plant's domain (the default: every component finite).
    #[inline]
    fn in_domain(&self, x: &Self::State) -> bool {
        x.first_non_finite().is_none()
    }

    /// Why x is outside the domain; called only when [`ContinuousPlant::in_domain`] is false.
    fn domain_error(&self, x: &Self::State) -> Divergence {
        match x.first_non_finite() {
            Some((component, value)) => Divergence::NonFiniteState { component, value },
            None => Divergence::OutOfDomain {
                state: x.components().collect(),
            },
        }
    }
}

/// The state type of a [`PlantModel`]'s simulated plant.
pub type StateOf<M> = <<M as PlantModel>::Plant as ContinuousPlant>::State;

/// A plant a [`crate::Scenario`] can name in its `[plant]` table: its named parameters (the
/// TOML keys and the names of `[uncertainty.relative]`), the nominal model its controllers are
/// built on, the simulated plant with the scenario's uncertainty applied, and the controllers
/// it takes (the plant's controller enum, generated by `plant_controllers!` with its lockstep
/// fast path).
///
/// One module implements it (`crates/scenarios/src/plant/pendulum.rs` for the pendulum), and
/// one line of the `plants!` list in `crates/scenarios/src/plant.rs` registers it; the
/// `match`es over [`PlantKind`] and [`PlantConfig`] are generated from that list.
pub trait PlantModel:
    Default + Clone + std::fmt::Debug + PartialEq + Send + Sync + 'static
{
    /// The plant's registered kind.
    const KIND: PlantKind;
    /// The names of its parameters, in TOML order.
    const PARAMETERS: &'static [&'static str];
    /// The model the controllers are built on (they never see the simulated plant).
    type Nominal: Copy + std::fmt::Debug + PartialEq + Send + Sync;
    /// The plant the simulator integrates.
    type Plant: ContinuousPlant + Clone + std::fmt::Debug + PartialEq;
    /// One of the controllers this plant takes, chosen at run time.
    type Controller: crate::Controller<StateOf<Self>>
        + Copy
        + std::fmt::Debug
        + PartialEq
        + Send
        + Sync;

    /// The controllers this plant takes, in registry order.
    fn controllers() -> &'static [crate::ControllerKind];

    /// The parameter called `name`, if the plant has one.
    fn parameter_mut(&mut self, name: &str) -> Option<&mut f64>;

    /// The validated nominal model.
    ///
    /// # Errors
    /// An invalid parameter.
    fn nominal(&self) -> Result<Self::Nominal, crate::ScenarioError>;

    /// The simulated plant: the nominal parameters with `uncertainty` applied.
    ///
    /// # Errors
    /// An invalid parameter or uncertainty, or an uncertainty this plant does not have.
    fn true_plant(
        &self,
        uncertainty: &crate::Uncertainty,
    ) -> Result<Self::Plant, crate::ScenarioError>;

    /// Controller `kind` with `config`'s options and `gains` on the nominal model.
    ///
    /// # Errors
    /// [`crate::ScenarioError::WrongController`] for a controller this plant does not take,
    /// otherwise the controller's own validation errors.
    fn controller(
        kind: crate::ControllerKind,
        config: &crate::ControllerConfig,
        gains: &[f64],
        nominal: Self::Nominal,
    ) -> Result<Self::Controller, crate::ScenarioError>;

    /// The runs of `controllers` in lockstep on `closed_loop`, monomorphized on the concrete
    /// controller type when they share one kind.
    fn lockstep<R: crate::Signal, D: crate::Signal>(
        closed_loop: &crate::ClosedLoop<R, D, Self::Plant>,
        controllers: &mut [Self::Controller],
        cutoffs: &[Option<crate::Cutoff>],
    ) -> Vec<crate::Run>;

    /// The runs of lanes that differ only in their plant (lane i on `plants[i]`, `groups[i]`
    /// its candidate), side by side, if the plant has a form that runs them so (`None` by
    /// default: the caller runs them plant by plant).
    fn lockstep_plants<R: crate::Signal, D: crate::Signal>(
        closed_loop: &crate::ClosedLoop<R, D, Self::Plant>,
        plants: &[Self::Plant],
        groups: &[usize],
        controllers: &mut [Self::Controller],
        cutoffs: &[Option<crate::Cutoff>],
    ) -> Option<Vec<crate::Run>> {
        let _ = (closed_loop, plants, groups, controllers, cutoffs);
        None
    }
}

/// Code generic over the plant, run on the plant of a scenario ([`PlantConfig::visit`]): the
/// one `match` over the plants is generated, so a caller writes its code once.
pub trait PlantVisitor {
    /// What the visit returns.
    type Output;

    /// The visit, with the scenario's plant parameters.
    fn visit<M: PlantModel>(self, model: &M) -> Self::Output;
}

/// The one list of plants: `Variant(Type) = "name"` with its doc line. `Type` implements
/// [`PlantModel`].
macro_rules! plants {
    ($($(#[doc = $doc:literal])* $variant:ident($ty:ty) = $name:literal,)*) => {
        /// Which plant a scenario simulates, by the name of `[plant] kind` in TOML.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum PlantKind {
            $($(#[doc = $doc])* $variant,)*
        }

        impl PlantKind {
            named_variants!(
                "plant", " (the first is the default)", "in TOML";
                $($variant = $name),*
            );

            /// Its parameters' names ([`PlantModel::PARAMETERS`]).
            #[must_use]
            pub fn parameters(self) -> &'static [&'static str] {
                match self {
                    $(Self::$variant => <$ty as PlantModel>::PARAMETERS,)*
                }
            }

            /// The controllers it takes ([`PlantModel::controllers`]).
            #[must_use]
            pub fn controllers(self) -> &'static [crate::ControllerKind] {
                match self {
                    $(Self::$variant => <$ty as PlantModel>::controllers(),)*
                }
            }

            /// The plant with its default parameters.
            #[must_use]
            pub fn default_config(self) -> PlantConfig {
                match self {
                    $(Self::$variant => PlantConfig::$variant(<$ty>::default()),)*
                }
            }
        }

        /// The `[plant]` table: which plant, with its nominal parameters.
        #[derive(Clone, PartialEq)]
        #[non_exhaustive]
        pub enum PlantConfig {
            $($(#[doc = $doc])* $variant($ty),)*
        }

        /// The parameters' own `Debug`: the type names the plant, and the fingerprints of
        /// runs and checkpoints made before plants were selectable stay the same.
        impl std::fmt::Debug for PlantConfig {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                match self {
                    $(Self::$variant(model) => model.fmt(f),)*
                }
            }
        }

        impl PlantConfig {
            /// Which plant this is.
            #[must_use]
            pub fn kind(&self) -> PlantKind {
                match self {
                    $(Self::$variant(_) => PlantKind::$variant,)*
                }
            }

            /// Runs `visitor` on the plant's parameters, monomorphized on the plant's type.
            pub fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output {
                match self {
                    $(Self::$variant(model) => visitor.visit(model),)*
                }
            }

            /// The parameter called `name`, if the plant has one.
            pub fn parameter_mut(&mut self, name: &str) -> Option<&mut f64> {
                match self {
                    $(Self::$variant(model) => model.parameter_mut(name),)*
                }
            }

            /// The parameters as `M`, if this is plant `M`.
            #[must_use]
            pub fn get<M: PlantModel>(&self) -> Option<&M> {
                match self {
                    $(Self::$variant(model) => (model as &dyn std::any::Any).downcast_ref::<M>(),)*
                }
            }

            /// The parameters as `M`, mutably, if this is plant `M`.
            pub fn get_mut<M: PlantModel>(&mut self) -> Option<&mut M> {
                match self {
                    $(Self::$variant(model) => {
                        (model as &mut dyn std::any::Any).downcast_mut::<M>()
                    })*
                }
            }
        }

        $(impl From<$ty> for PlantConfig {
            fn from(model: $ty) -> Self {
                Self::$variant(model)
            }
        })*
    };
}

plants! {
    /// The IPMC actuator of Eq. (16), Table 1 parameters (the default).
    Ipmc(ipmc_plant::Parameters) = "ipmc",
    /// The damped pendulum of relative degree 2 ([`Pendulum`]).
    Pendulum(PendulumParameters) = "pendulum",
}

impl Default for PlantConfig {
    /// The IPMC with Table 1.
    fn default() -> Self {
        Self::Ipmc(ipmc_plant::Parameters::default())
    }
}
