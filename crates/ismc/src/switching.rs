//! Switching functions (Eq. 7 and the boundary layer of Eq. 10), the terminal power s^{p/q}
//! and the finite reaching-time bound of Eq. (9).

use crate::IsmcError;

/// The discontinuous (or smoothed) switching term of the control law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Switching {
    /// sign(s), the discontinuous switching of Eq. (7); sign(0) = 0.
    Sign,
    /// sat(s/Δ): s/Δ inside the boundary layer |s| ≤ Δ, ±1 outside (Eq. 10).
    Saturation {
        /// Δ, the boundary-layer thickness.
        boundary_layer: f64,
    },
    /// tanh(s/ε), a smooth alternative for comparison.
    Tanh {
        /// ε, the width of the transition.
        width: f64,
    },
}

impl Switching {
    /// sat(·) with boundary layer Δ (Eq. 10), validated.
    ///
    /// # Errors
    /// [`IsmcError::InvalidBoundaryLayer`] if Δ is not positive and finite.
    pub fn saturation(boundary_layer: f64) -> Result<Self, IsmcError> {
        check_width(boundary_layer)?;
        Ok(Self::Saturation { boundary_layer })
    }

    /// tanh(s/ε), validated.
    ///
    /// # Errors
    /// [`IsmcError::InvalidBoundaryLayer`] if ε is not positive and finite.
    pub fn tanh(width: f64) -> Result<Self, IsmcError> {
        check_width(width)?;
        Ok(Self::Tanh { width })
    }

    /// Evaluates the switching function at s.
    #[inline]
    #[must_use]
    pub fn apply(self, s: f64) -> f64 {
        match self {
            Self::Sign => {
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Self::Saturation { boundary_layer } => (s / boundary_layer).clamp(-1.0, 1.0),
            Self::Tanh { width } => (s / width).tanh(),
        }
    }
}

fn check_width(w: f64) -> Result<(), IsmcError> {
    if w.is_finite() && w > 0.0 {
        Ok(())
    } else {
        Err(IsmcError::InvalidBoundaryLayer(w))
    }
}

/// The real odd power s^{p/q} = sign(s)·|s|^{p/q} of Eqs. (7) and (23), p and q odd, 0 < p < q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OddPower {
    p: u32,
    q: u32,
    exponent: f64,
}

impl OddPower {
    /// The paper's exponent 5/7.
    pub const PAPER: Self = Self {
        p: 5,
        q: 7,
        exponent: 5.0 / 7.0,
    };

    /// Validates p and q: both odd, 0 < p < q.
    ///
    /// # Errors
    /// [`IsmcError::InvalidExponent`] otherwise.
    pub fn new(p: u32, q: u32) -> Result<Self, IsmcError> {
        if p == 0 || p >= q || p.is_multiple_of(2) || q.is_multiple_of(2) {
            return Err(IsmcError::InvalidExponent { p, q });
        }
        Ok(Self {
            p,
            q,
            exponent: f64::from(p) / f64::from(q),
        })
    }

    /// p.
    #[must_use]
    pub fn p(self) -> u32 {
        self.p
    }

    /// q.
    #[must_use]
    pub fn q(self) -> u32 {
        self.q
    }

    /// sign(s)·|s|^{p/q}.
    #[inline]
    #[must_use]
    pub fn apply(self, s: f64) -> f64 {
        s.abs().powf(self.exponent).copysign(s)
    }
}

/// The finite reaching-time bound of Eq. (9):
/// `t_s < t₀ + q/(k(q−p)) · ln(k·s₀^{(q−p)/q}/μ + 1)`, with s₀ = |s(t₀)|.
///
/// With the paper's gains (k = 42.02, μ = 0.89, p/q = 5/7) and s₀ = 0.068 it is 0.2608 s (SPEC §6).
#[must_use]
pub fn reaching_time_bound(t0: f64, s0: f64, k: f64, mu: f64, power: OddPower) -> f64 {
    let (p, q) = (f64::from(power.p), f64::from(power.q));
    t0 + q / (k * (q - p)) * (k * s0.abs().powf((q - p) / q) / mu + 1.0).ln()
}
