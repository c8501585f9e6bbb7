//! The "true" plant of a run, which may differ from the model the controllers use: the
//! output uncertainty ΔN of Eq. (19) and relative errors on Table 1 parameters.

use std::collections::BTreeMap;

use ipmc_plant::{Parameters, Plant, model};

use crate::ScenarioError;

/// How the simulated plant differs from the controller's nominal model.
///
/// The default is no uncertainty (the true plant is the model).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Uncertainty {
    /// Δ of Eq. (19): the measured output is y = N(x) + Δ·√G(x) (SPEC §2 uses Δ = 0.05).
    pub output: f64,
    /// Relative errors by Table 1 field name ([`Parameters::named`]): `{"youngs_modulus": 0.1}`
    /// makes the true Ye 1.1 times the model's.
    pub relative: BTreeMap<String, f64>,
}

impl Uncertainty {
    /// The true plant for a nominal parameter set.
    ///
    /// # Errors
    /// [`ScenarioError::InvalidUncertainty`] for a non-finite Δ or a relative error that is not
    /// finite and > −1; [`ScenarioError::Plant`] for an unknown parameter name.
    pub fn true_plant(&self, nominal: &Parameters) -> Result<TruePlant, ScenarioError> {
        if !self.output.is_finite() {
            return Err(ScenarioError::InvalidUncertainty {
                name: "output".to_owned(),
                value: self.output,
            });
        }
        let mut params = *nominal;
        for (name, &rel) in &self.relative {
            let field = params.field_mut(name)?;
            if !(rel.is_finite() && rel > -1.0) {
                return Err(ScenarioError::InvalidUncertainty {
                    name: name.clone(),
                    value: rel,
                });
            }
            *field *= 1.0 + rel;
        }
        Ok(TruePlant {
            plant: Plant::new(params)?,
            output_uncertainty: self.output,
        })
    }
}

/// The plant the simulator integrates: Eq. (16) with its own parameters, and the measured
/// output y = N(x) + Δ·√G(x) (Eqs. 17, 19).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruePlant {
    plant: Plant,
    output_uncertainty: f64,
}

impl TruePlant {
    /// A plant without output uncertainty.
    #[must_use]
    pub fn exact(plant: Plant) -> Self {
        Self {
            plant,
            output_uncertainty: 0.0,
        }
    }

    /// The state equation's plant.
    #[must_use]
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Δ of Eq. (19).
    #[must_use]
    pub fn output_uncertainty(&self) -> f64 {
        self.output_uncertainty
    }

    /// The measured output y = N(x) + Δ·√G(x).
    #[inline]
    #[must_use]
    pub fn measure(&self, x: f64) -> f64 {
        let y = self.plant.output(x);
        if self.output_uncertainty == 0.0 {
            y
        } else {
            y + self.output_uncertainty * model::sqrt_big_g(x)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn relative_errors_scale_by_name() {
        let u = Uncertainty {
            output: 0.05,
            relative: BTreeMap::from([("youngs_modulus".to_owned(), 0.1)]),
        };
        let p = u.true_plant(&Parameters::default()).unwrap();
        assert_relative_eq!(p.plant().params().youngs_modulus, 0.056e9 * 1.1);
        assert_relative_eq!(
            p.measure(1.0),
            Plant::default().output(1.0) * (1.0 / 1.1) + 0.05 * model::big_g(1.0).sqrt(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn bad_uncertainty_is_named() {
        let unknown = Uncertainty {
            output: 0.0,
            relative: BTreeMap::from([("youngs".to_owned(), 0.1)]),
        };
        assert!(matches!(
            unknown.true_plant(&Parameters::default()),
            Err(ScenarioError::Plant(
                ipmc_plant::PlantError::UnknownParameter { .. }
            ))
        ));
        let minus_one = Uncertainty {
            output: 0.0,
            relative: BTreeMap::from([("width".to_owned(), -1.0)]),
        };
        assert_eq!(
            minus_one.true_plant(&Parameters::default()),
            Err(ScenarioError::InvalidUncertainty {
                name: "width".to_owned(),
                value: -1.0
            })
        );
        let nan = Uncertainty {
            output: f64::NAN,
            ..Uncertainty::default()
        };
        assert!(nan.true_plant(&Parameters::default()).is_err());
    }
}
