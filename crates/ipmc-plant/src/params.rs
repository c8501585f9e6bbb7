//! Table 1 of the paper and the constants derived from it.

use crate::PlantError;
use crate::model;

/// The identified physical parameters of Table 1, in SI units.
///
/// `Default` is the paper's Table 1. Table 1 labels H "the width" and W "the thickness";
/// by their values (200 µm and 10 mm) H is the strip's thickness and W its width, and
/// the fields are named that way. The model only uses the products, so the labels do not
/// change any number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// L, free length of the strip \[m\] (Table 1: 50 mm).
    pub length: f64,
    /// H, thickness of the strip \[m\] (Table 1: 200 µm).
    pub thickness: f64,
    /// W, width of the strip \[m\] (Table 1: 10 mm).
    pub width: f64,
    /// T, absolute temperature \[K\] (Table 1: 290 K).
    pub temperature: f64,
    /// Ra, electrode resistance \[Ω\] (Table 1: 18 Ω).
    pub electrode_resistance: f64,
    /// Rc, ion diffusion resistance \[Ω\] (Table 1: 60 Ω).
    pub diffusion_resistance: f64,
    /// Ye, equivalent Young modulus \[Pa\] (Table 1: 0.056 GPa).
    pub youngs_modulus: f64,
    /// α0, electromechanical coupling constant \[J/C\] (Table 1: 0.129 J/C).
    pub coupling_constant: f64,
    /// C⁻, anion concentration \[mol/m²\] as Table 1 prints it (981).
    pub anion_concentration: f64,
    /// F, Faraday constant \[C/mol\] (Table 1: 96 487).
    pub faraday: f64,
    /// R, gas constant \[J/(mol·K)\] (Table 1: 8.3143).
    pub gas_constant: f64,
    /// Ke, effective dielectric constant \[F/m\] (Table 1: 1.12e-6).
    pub dielectric_constant: f64,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            length: 50e-3,
            thickness: 200e-6,
            width: 10e-3,
            temperature: 290.0,
            electrode_resistance: 18.0,
            diffusion_resistance: 60.0,
            youngs_modulus: 0.056e9,
            coupling_constant: 0.129,
            anion_concentration: 981.0,
            faraday: 96_487.0,
            gas_constant: 8.3143,
            dielectric_constant: 1.12e-6,
        }
    }
}

impl Parameters {
    /// The parameters as `(field name, value)` pairs, in declaration order.
    #[must_use]
    pub fn named(&self) -> [(&'static str, f64); 12] {
        let mut copy = *self;
        copy.fields_mut().map(|(name, value)| (name, *value))
    }

    /// A mutable reference to the field called `name` (as in [`Parameters::named`]).
    ///
    /// Used to apply relative errors to chosen parameters by name.
    ///
    /// # Errors
    /// [`PlantError::UnknownParameter`] if no field has that name.
    pub fn field_mut(&mut self, name: &str) -> Result<&mut f64, PlantError> {
        self.fields_mut()
            .into_iter()
            .find_map(|(field, value)| (field == name).then_some(value))
            .ok_or_else(|| PlantError::UnknownParameter {
                name: name.to_owned(),
            })
    }

    /// Every field with its name, in declaration order: the one table behind
    /// [`Parameters::named`] and [`Parameters::field_mut`].
    fn fields_mut(&mut self) -> [(&'static str, &mut f64); 12] {
        [
            ("length", &mut self.length),
            ("thickness", &mut self.thickness),
            ("width", &mut self.width),
            ("temperature", &mut self.temperature),
            ("electrode_resistance", &mut self.electrode_resistance),
            ("diffusion_resistance", &mut self.diffusion_resistance),
            ("youngs_modulus", &mut self.youngs_modulus),
            ("coupling_constant", &mut self.coupling_constant),
            ("anion_concentration", &mut self.anion_concentration),
            ("faraday", &mut self.faraday),
            ("gas_constant", &mut self.gas_constant),
            ("dielectric_constant", &mut self.dielectric_constant),
        ]
    }

    /// Checks that every parameter is positive and finite.
    ///
    /// # Errors
    /// [`PlantError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PlantError> {
        for (name, value) in self.named() {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlantError::InvalidParameter { name, value });
            }
        }
        Ok(())
    }
}

/// What [`Plant::output_and_gain`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputAndGain {
    /// y = N(x) (Eq. 17).
    pub output: f64,
    /// K(x) \[1/s\] (Eq. 16).
    pub gain: f64,
    /// √G(x), for the output uncertainty Δ·√G(x) of Eq. (19).
    pub sqrt_g: f64,
}

/// The IPMC model of Eq. (16) with the sign of SPEC §1:
/// `ẋ = K(x)·(a·u − x) + d`, `y = N(x)`.
///
/// Built from validated [`Parameters`]; it caches the derived constants
/// a = F/(RT), b = F²C⁻/(RT·Ke), S = W·L and κ = a·S·Ye·H²·(Ra+Rc)/(3α0) (Eq. 20).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    params: Parameters,
    a: f64,
    b: f64,
    area: f64,
    kappa: f64,
    /// √(2b) / (S·Ke·b·(Ra+Rc)): K(x) = k_coeff · √G/G′.
    k_coeff: f64,
    /// 3α0·Ke·√(2b) / (a·Ye·H²): N(x) = n_coeff · √G.
    n_coeff: f64,
    /// The interpolants of [`Plant::output_and_gain`].
    table: model::Table,
}

impl Default for Plant {
    fn default() -> Self {
        Self::derive(Parameters::default())
    }
}

impl Plant {
    /// Builds the model from Table 1-style parameters.
    ///
    /// # Errors
    /// [`PlantError::InvalidParameter`] if a parameter is not positive and finite;
    /// [`PlantError::DerivedOutOfRange`] if the parameters are so extreme together that a derived
    /// constant overflows or underflows (then K(x), N(x) or L_g h would be 0, ∞ or NaN).
    pub fn new(params: Parameters) -> Result<Self, PlantError> {
        params.validate()?;
        let plant = Self::derive(params);
        for (name, value) in [
            ("a = F/(RT)", plant.a),
            ("b = F²C⁻/(RT·Ke)", plant.b),
            ("S = W·L", plant.area),
            ("κ = a·S·Ye·H²·(Ra+Rc)/(3α0)", plant.kappa),
            ("K(0) = 2√b/(S·Ke·(Ra+Rc)·b)", plant.gain_k(0.0)),
            (
                "N′(0), the coefficient of N(x)",
                plant.output_derivative(0.0),
            ),
            ("L_g h = a/κ", plant.lie_g_h()),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlantError::DerivedOutOfRange { name, value });
            }
        }
        Ok(plant)
    }

    fn derive(p: Parameters) -> Self {
        let rt = p.gas_constant * p.temperature;
        let a = p.faraday / rt;
        let b = p.faraday * p.faraday * p.anion_concentration / (rt * p.dielectric_constant);
        let area = p.width * p.length;
        let r_total = p.electrode_resistance + p.diffusion_resistance;
        let ye_h2 = p.youngs_modulus * p.thickness * p.thickness;
        let kappa = a * area * ye_h2 * r_total / (3.0 * p.coupling_constant);
        let sqrt_2b = (2.0 * b).sqrt();
        let k_coeff = sqrt_2b / (area * p.dielectric_constant * b * r_total);
        let n_coeff = 3.0 * p.coupling_constant * p.dielectric_constant * sqrt_2b / (a * ye_h2);
        Self {
            params: p,
            a,
            b,
            area,
            kappa,
            k_coeff,
            n_coeff,
            table: model::Table::get(),
        }
    }

    /// The parameters this model was built from.
    #[must_use]
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// a = F/(RT) \[1/V\].
    #[must_use]
    pub fn a(&self) -> f64 {
        self.a
    }

    /// b = F²C⁻/(RT·Ke).
    #[must_use]
    pub fn b(&self) -> f64 {
        self.b
    }

    /// S = W·L, the surface area \[m²\].
    #[must_use]
    pub fn area(&self) -> f64 {
        self.area
    }

    /// κ = a·S·Ye·H²·(Ra+Rc)/(3α0), the gain of the RRCF controller A (Eq. 20).
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// K(x) = √(2b·G(x)) / (S·Ke·b·(Ra+Rc)·G′(x)) \[1/s\], the state-dependent rate of Eq. (16).
    ///
    /// Finite for all x ≥ 0: K(0) = 2√b/(S·Ke·(Ra+Rc)·b).
    #[must_use]
    pub fn gain_k(&self, x: f64) -> f64 {
        self.k_coeff * model::sqrt_g_over_g_prime(x)
    }

    /// y = N(x) = (3α0·Ke/(a·Ye·H²))·√(2b·G(x)), the curvature output \[1/m\] (Eqs. 16, 17).
    #[must_use]
    pub fn output(&self, x: f64) -> f64 {
        self.n_coeff * model::sqrt_big_g(x)
    }

    /// N(x), K(x) and √G(x) from one fused evaluation ([`model::sqrt_g_and_ratio`]): the
    /// simulator's hot loop needs y = N(x_k) and K(x_k) of the first RK4 stage at the same x.
    /// On 0 ≤ x < [`model::TABLE_END`] it reads the interpolation table (no `exp`, `ln` or
    /// division), elsewhere the closed forms. Agrees with [`Plant::output`] and
    /// [`Plant::gain_k`] to about 1e-15 relative, 2e-13 at most just below
    /// [`model::SERIES_LIMIT`], where the table is the more exact of the two (tests hold it).
    #[inline]
    #[must_use]
    pub fn output_and_gain(&self, x: f64) -> OutputAndGain {
        let (sqrt_g, ratio) = self
            .table
            .lookup(x)
            .unwrap_or_else(|| model::closed_forms(x));
        OutputAndGain {
            output: self.n_coeff * sqrt_g,
            gain: self.k_coeff * ratio,
            sqrt_g,
        }
    }

    /// N(x) = [`Plant::output_coefficient`] · √G(x), bit for bit as [`Plant::output_and_gain`]
    /// computes it (for the lane forms, which carry each plant's coefficients per lane).
    #[must_use]
    pub fn output_coefficient(&self) -> f64 {
        self.n_coeff
    }

    /// K(x) = [`Plant::gain_coefficient`] · √G(x)/G′(x), bit for bit as
    /// [`Plant::output_and_gain`] computes it.
    #[must_use]
    pub fn gain_coefficient(&self) -> f64 {
        self.k_coeff
    }

    #[allow(
        clippy::needless_range_loop,
        reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
    )]
    /// The plant-independent part of [`Plant::output_and_gain`] for `B` states at once:
    /// `[√G(x), √G(x)/G′(x)]` per lane, bit-identical to the one-state call (whose output and
    /// gain are [`Plant::output_coefficient`] and [`Plant::gain_coefficient`] times these).
    /// The table's arithmetic runs on all lanes together (a vector kernel compiled for the CPU
    /// vectorizes it); lanes outside the table take the closed forms one by one. `kept` holds
    /// the lanes' intervals from one evaluation to the next ([`model::LaneIntervals`]; the
    /// same bits with any `kept`).
    #[inline(always)]
    #[must_use]
    pub fn shape_lanes<const B: usize>(
        &self,
        x: &[f64; B],
        kept: &mut model::LaneIntervals<B>,
    ) -> [[f64; B]; 2] {
        let (mut sqrt_g, mut ratio, inside) = self.table.lookup_lanes(x, kept);
        if !inside {
            [sqrt_g, ratio] = outside_lanes(x, [sqrt_g, ratio]);
        }
        [sqrt_g, ratio]
    }

    #[allow(
        clippy::needless_range_loop,
        reason = "lane loops index several arrays at once; the indexed form is what vectorizes"
    )]
    /// √G(x)/G′(x) of `B` states at once, the second half of [`Plant::shape_lanes`] (the RK4
    /// stages need only K: half the table's work), reading the coefficients from `kept`
    /// when every lane is in its kept interval.
    #[inline(always)]
    #[must_use]
    pub fn ratio_lanes<const B: usize>(
        &self,
        x: &[f64; B],
        kept: &model::LaneIntervals<B>,
    ) -> [f64; B] {
        let (mut ratio, inside) = self.table.ratio_lanes(x, kept);
        if !inside {
            [_, ratio] = outside_lanes(x, [[0.0; B], ratio]);
        }
        ratio
    }

    /// dN/dx, the output's sensitivity to the state. `K(x)·N′(x) = 1/κ` for every x.
    #[must_use]
    pub fn output_derivative(&self, x: f64) -> f64 {
        self.n_coeff / (2.0 * model::sqrt_g_over_g_prime(x))
    }

    /// The drift f(x) = −K(x)·x of the affine form ẋ = f(x) + g(x)·u + d (Eq. 1).
    #[must_use]
    pub fn drift(&self, x: f64) -> f64 {
        -self.gain_k(x) * x
    }

    /// The input vector field g(x) = a·K(x) of Eq. (1).
    #[must_use]
    pub fn input_gain(&self, x: f64) -> f64 {
        self.a * self.gain_k(x)
    }

    /// ẋ = K(x)·(a·u − x) + d, the right-hand side of Eq. (16) with the sign of SPEC §1.
    #[must_use]
    pub fn rhs(&self, x: f64, u: f64, d: f64) -> f64 {
        self.gain_k(x) * (self.a * u - x) + d
    }

    /// L_f h(x) = N′(x)·f(x) = −x/κ, in closed form (the K·N′ product is 1/κ).
    #[must_use]
    pub fn lie_f_h(&self, x: f64) -> f64 {
        -x / self.kappa
    }

    /// L_g h = N′(x)·g(x) = a/κ, constant, so the ISMC's equivalent control exists everywhere.
    #[must_use]
    pub fn lie_g_h(&self) -> f64 {
        self.a / self.kappa
    }

    /// Checks that a state lies in the model's domain: finite and x ≥ 0.
    ///
    /// # Errors
    /// [`PlantError::OutOfDomain`] otherwise.
    pub fn check_state(&self, x: f64) -> Result<(), PlantError> {
        if x.is_finite() && x >= 0.0 {
            Ok(())
        } else {
            Err(PlantError::OutOfDomain { value: x })
        }
    }
}

/// The closed forms for the lanes outside the table (rare: the state left [0, 16)), out of
/// line so that the vector loop stays small (the values in and out by value, so that the hot
/// path need not keep them in memory for it): inlined, one copy per lane of `exp`, `ln` and
/// `sqrt` spread the hot loop's code over more than the instruction cache holds.
#[cold]
#[inline(never)]
fn outside_lanes<const B: usize>(
    x: &[f64; B],
    [mut sqrt_g, mut ratio]: [[f64; B]; 2],
) -> [[f64; B]; 2] {
    for i in 0..B {
        if !model::in_table(x[i]) {
            (sqrt_g[i], ratio[i]) = model::closed_forms(x[i]);
        }
    }
    [sqrt_g, ratio]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn fused_output_and_gain_match() {
        let p = Plant::default();
        for x in [
            0.0,
            1e-300,
            1e-8,
            0.3,
            0.5,
            0.500_000_1,
            1.0,
            3.7,
            10.0,
            40.0,
            700.0,
        ] {
            let f = p.output_and_gain(x);
            assert_relative_eq!(f.output, p.output(x), max_relative = 1e-12);
            assert_relative_eq!(f.gain, p.gain_k(x), max_relative = 1e-12);
            assert_relative_eq!(f.sqrt_g, model::sqrt_big_g(x), max_relative = 1e-12);
        }
    }

    #[test]
    fn lanes_match_one_state_calls_bit_for_bit() {
        let p = Plant::default();
        let x = [0.0, 1e-8, 0.5, 3.7, 15.9, 16.0, 40.0, 700.0];
        let mut kept = model::LaneIntervals::new();
        let [sqrt_g, ratio] = p.shape_lanes(&x, &mut kept);
        let (n, k) = (p.output_coefficient(), p.gain_coefficient());
        assert_eq!(
            p.ratio_lanes(&x, &kept).map(f64::to_bits),
            ratio.map(f64::to_bits)
        );
        for (i, &x) in x.iter().enumerate() {
            let f = p.output_and_gain(x);
            let ratio_alone = p.ratio_lanes(&[x], &model::LaneIntervals::new())[0];
            assert_eq!(ratio_alone.to_bits(), ratio[i].to_bits(), "x = {x}");
            assert_eq!(
                [n * sqrt_g[i], k * ratio[i], sqrt_g[i]].map(f64::to_bits),
                [f.output, f.gain, f.sqrt_g].map(f64::to_bits),
                "x = {x}"
            );
        }
    }

    #[test]
    fn spec_spot_values() {
        let p = Plant::default();
        assert_relative_eq!(p.a(), 40.017_054_12, max_relative = 1e-9);
        assert_relative_eq!(p.b(), 3.381_932_247e15, max_relative = 1e-9);
        assert_relative_eq!(p.kappa(), 9.033_307_101, max_relative = 1e-9);
        assert_relative_eq!(p.gain_k(1.0), 0.803_578_151_184, max_relative = 1e-9);
        assert_relative_eq!(p.gain_k(10.0), 1.601_583_450_7, max_relative = 1e-9);
        assert_relative_eq!(p.output(1.0), 0.139_642_492_554, max_relative = 1e-9);
        assert_relative_eq!(p.output(10.0), 1.029_200_892_63, max_relative = 1e-9);
        assert_relative_eq!(p.output(40.0), 2.363_137_835_74, max_relative = 1e-9);
        assert_relative_eq!(p.gain_k(0.0), 0.787_344_711_218_463_8, max_relative = 1e-12);
        assert_eq!(p.output(0.0), 0.0);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let params = Parameters {
            youngs_modulus: f64::NAN,
            ..Parameters::default()
        };
        let err = Plant::new(params).unwrap_err();
        assert!(matches!(
            err,
            PlantError::InvalidParameter {
                name: "youngs_modulus",
                ..
            }
        ));
    }
}
