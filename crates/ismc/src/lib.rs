//! Finite-time integral sliding mode control (ISMC) for affine SISO plants, the paper's Section 3
//! (Eqs. 2–10) and its first-order IPMC form (Section 5, Eqs. 22–23).
//!
//! This crate provides the integral sliding surface of Eq. (2) with a Routh–Hurwitz check of the
//! whole sliding dynamics (δ included), the finite-time control law of Eq. (7) for a plant of any
//! relative degree n, the switching functions of Eqs. (7) and (10), the finite reaching-time
//! bound of Eq. (9), anti-windup by conditional integration for a saturating actuator, and the
//! relative-degree-1 law of Eqs. (22)–(23) with the five gains the paper tunes by PSO, as the
//! n = 1 case of the same implementation. The controller never integrates a plant and never
//! does I/O.
//!
//! # Brief overview
//!
//! - [`AffinePlant<N>`](AffinePlant) is the problem side: the user's plant of relative degree `N`
//!   supplies y, ẏ, …, y^{(n−1)}, L_f^n h and L_g L_f^{n−1} h at its state (Eq. 6).
//! - [`SlidingSurface<N>`](SlidingSurface) is Eq. (2) with a top coefficient c_n (the c of
//!   Eq. 22; 1 by default), s = Σ_{i<n} c_i e_i + c_n e_n + δ∫e₁. It refuses coefficients
//!   whose sliding dynamics are not Hurwitz (for δ > 0: c_nλⁿ + … + c₁λ + δ) and reports the
//!   offending root.
//! - [`ReachingLaw`] is k·s + ξ·sw(s) + μ·s^{p/q} from [`ReachingGains`] (k, ξ, μ), a
//!   [`Switching`] function (sign, sat(Δ) of Eq. 10, tanh; widths are validated
//!   [`BoundaryLayer`]s) and an [`OddPower`] p/q; [`reaching_time_bound`] is Eq. (9).
//!   [`OddPower::apply`] is table-driven, within 1 ulp of libm's `powf` at about half its cost
//!   (the terminal term is evaluated once per control period in a tuning).
//!   [`AdaptiveBoundaryLayer`] is a companion of sat(s/Δ): a thickness Δ(t) that evolves by
//!   Slotine's balance condition Δ̇ + λΔ = k(x_d) (Slotine & Li 1991, §7.2) within
//!   [Δ_min, Δ_max], stepped exactly once per period beside the error integral.
//! - [`Ismc<N>`](Ismc) is the controller of Eq. (7); [`Ismc::step`] owns the error integral
//!   (rectangle rule, as SPEC §4) and returns a [`ControlOutput`] (u and s);
//!   [`Ismc::step_with_anti_windup`] freezes the integral while u is outside [`InputLimits`] and
//!   integrating would push it further out. [`Ismc::set_integral`] and
//!   [`Ismc::start_on_surface`] set the integral. The law returns a finite u or a typed error:
//!   a non-finite state, reference or integral, an input gain that is zero, not finite or too
//!   small to divide by ([`IsmcError::InputGainTooSmall`]: c_n·L_g L_f^{n−1} h must be a
//!   normal `f64`), or a numerator that overflows; an error leaves the integral as it was.
//!   [`Reference`] carries y_d and the derivatives Eq. (7) needs.
//! - [`IsmcGains`] (k, ξ, μ, c, δ, [`IsmcGains::PAPER`]) and [`FirstOrderIsmc`] are Eqs. (22)–(23)
//!   for the IPMC of sibling crate `ipmc-plant` (L_f h = −x/κ, L_g h = a/κ): `FirstOrderIsmc`
//!   wraps [`Ismc<1>`](Ismc) with c_n = c, and its `numerator`/`denominator` split is the fast
//!   path for a constant L_g h. `scenarios` runs the closed loop and `pso` tunes the gains.
//!   [`IsmcError`] is the one error type.
//!
//! # `no_std` and the cost of a control period
//!
//! The default `std` feature can be turned off (`default-features = false`): the crate is then
//! `#![no_std]` and needs no allocator, for a controller on a microcontroller. Its float
//! functions (powf, tanh, ln, ln_1p) then come from the `libm` crate, and a non-Hurwitz surface
//! is refused by the same Routh–Hurwitz test, as [`IsmcError::RouthHurwitzRefused`] (or
//! [`IsmcError::RouthHurwitzNotComputable`]): locating the offending root for `NotHurwitz` and
//! `SlidingDynamicsNotHurwitz`, and the `Vec` of coefficients those and `RootsNotComputable`
//! carry, need `std`. `cargo build -p ismc-rrcf-ismc --no-default-features` builds it so (also
//! for `--target thumbv7em-none-eabihf`).
//!
//! A control period allocates nothing in either build. On the machine of the last measurement
//! (x86-64, two cores shared with other builds at a load of about 9, so read it as an upper
//! bound and an order of magnitude),
//! `cargo bench -p ismc-rrcf-ismc --bench control_period -- --quick` gave
//! 52 ns (51.8–53.9) for [`FirstOrderIsmc::numerator`] (the paper's gains, sat(Δ)) and
//! 68 ns (66.2–68.0) for a whole [`Ismc::step`] of a double integrator (n = 2); the terminal power
//! alone is in `cargo bench -p ismc-rrcf-ismc --bench odd_power -- --quick`.
//!
//! `docs/ISMC.md` derives Eq. (23) from Eq. (7) and compares Eq. (9) with SPEC §6; the example
//! `relative_degree_2` runs a pendulum (`cargo run -p ismc --example relative_degree_2`).
//!
//! # Example
//!
//! ```
//! use ismc::{
//!     AffinePlant, FirstOrderIsmc, InputLimits, Ismc, IsmcError, IsmcGains, OddPower,
//!     ReachingGains, ReachingLaw, Reference, SlidingSurface, Switching,
//! };
//!
//! // Eq. (23) with the paper's gains at the first control period of SPEC §4: x = 0, r = 0.2.
//! let (kappa, a) = (9.033_307_101, 40.017_054_12);
//! let law = FirstOrderIsmc::new(IsmcGains::PAPER, Switching::saturation(0.05)?, OddPower::PAPER);
//! let (x, r) = (0.0, 0.2);
//! let e1 = x - r; // y = N(0) = 0
//! let s = law.surface(e1, 0.0);
//! let u = law.control(-x / kappa, a / kappa, e1, s)?;
//! assert!(u > 0.0);
//! // The same u from the numerator and the denominator c·L_g h, validated once.
//! let scale = -1.0 / law.denominator(a / kappa)?;
//! assert!((law.numerator(-x / kappa, e1, s) * scale - u).abs() <= 1e-15 * u);
//!
//! // Any plant of relative degree n: a double integrator ÿ = u (n = 2).
//! struct DoubleIntegrator;
//! impl AffinePlant<2> for DoubleIntegrator {
//!     type State = [f64; 2];
//!     fn output_derivatives(&self, x: &[f64; 2]) -> [f64; 2] { *x }
//!     fn lie_f_n_h(&self, _: &[f64; 2]) -> f64 { 0.0 }
//!     fn lie_g_lie_f_n_minus_1_h(&self, _: &[f64; 2]) -> f64 { 1.0 }
//! }
//! // s = 2·e₁ + e₂ + 0.5·∫e₁; on s = 0, λ² + 2λ + 0.5 is Hurwitz.
//! let surface = SlidingSurface::new(&[2.0], 0.5)?;
//! let gains = ReachingGains::new(4.0, 0.5, 1.0)?; // k, ξ, μ
//! let reaching = ReachingLaw::new(gains, Switching::saturation(0.01)?, OddPower::PAPER);
//! let mut ismc = Ismc::new(surface, reaching);
//! let (mut x, dt) = ([1.0, 0.0], 1e-3);
//! let s0 = ismc.sliding_variable(&DoubleIntegrator, &x, &Reference::constant(0.0), 0.0);
//! let bound = reaching.time_bound(0.0, s0)?; // Eq. (9)
//! // An actuator limited to |u| ≤ 5: the integral is conditioned while u is clamped.
//! let limits = InputLimits::symmetric(5.0)?;
//! for _ in 0..3000 {
//!     let out = ismc.step_with_anti_windup(&DoubleIntegrator, &x, &Reference::constant(0.0), dt, limits)?;
//!     let u = limits.clamp(out.u);
//!     // Exact zero-order-hold step of ÿ = u.
//!     x = [x[0] + dt * x[1] + 0.5 * dt * dt * u, x[1] + dt * u];
//! }
//! let s = ismc.sliding_variable(&DoubleIntegrator, &x, &Reference::constant(0.0), ismc.integral());
//! assert!(bound < 3.0 && s.abs() < 1e-3);
//!
//! // A NaN state is refused, and the integral is kept.
//! let before = ismc.integral();
//! let nan = ismc.step(&DoubleIntegrator, &[f64::NAN, 0.0], &Reference::constant(0.0), dt);
//! assert!(matches!(nan, Err(IsmcError::NonFiniteInput { .. })));
//! assert_eq!(ismc.integral(), before);
//!
//! // Non-Hurwitz coefficients are refused: λ² − λ + 1 has roots ½ ± i√3/2 ...
//! assert!(SlidingSurface::<3>::new(&[1.0, -1.0], 0.0).is_err());
//! // ... and so is a δ that destabilizes the sliding dynamics: λ³ + λ² + λ + 5.
//! assert!(matches!(
//!     SlidingSurface::<3>::new(&[1.0, 1.0], 5.0),
//!     Err(IsmcError::SlidingDynamicsNotHurwitz { .. })
//! ));
//! Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

mod adaptive;
mod controller;
mod error;
mod gains;
mod limits;
mod math;
mod plant;
mod power;
mod surface;
mod switching;

pub use crate::adaptive::AdaptiveBoundaryLayer;
pub use crate::controller::{ControlOutput, Ismc, ReachingLaw};
pub use crate::error::IsmcError;
pub use crate::gains::{FirstOrderIsmc, IsmcGains, ReachingGains};
pub use crate::limits::InputLimits;
pub use crate::plant::{AffinePlant, Reference};
pub use crate::surface::SlidingSurface;
pub use crate::switching::{BoundaryLayer, OddPower, Switching, reaching_time_bound};

/// What the unit tests share.
#[cfg(test)]
mod test_support {
    use proptest::prelude::ProptestConfig;

    /// The unit tests' proptest configuration: seeded, so a failure reproduces on every run
    /// and needs no persistence file.
    pub(crate) fn seeded() -> ProptestConfig {
        ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(20_230_816),
            failure_persistence: None,
            ..ProptestConfig::default()
        }
    }
}
