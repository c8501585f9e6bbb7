//! Two engineering design problems with known optima, the same definitions as `pso`'s
//! `tests/problems.rs`: the welded beam and the continuous pressure vessel.

use std::f64::consts::PI;

use super::problem::Problem;

/// The welded beam and the pressure vessel.
pub(crate) const PROBLEMS: [Problem; 2] = [WELDED_BEAM, PRESSURE_VESSEL];

/// The welded beam design problem in the version of Coello Coello (2000), "Use of a
/// self-adaptive penalty approach for engineering optimization problems", Computers in Industry
/// 41, with `J = 2·√2·h·l·(l²/12 + ((h+t)/2)²)`: `x = (h, l, t, b)`, seven inequalities (shear
/// stress, bending stress, `h <= b`, cost, `h >= 0.125`, deflection, buckling load).
const WELDED_BEAM: Problem = Problem {
    name: "welded-beam",
    bounds: &[(0.1, 2.0), (0.1, 10.0), (0.1, 10.0), (0.1, 2.0)],
    inequalities: 7,
    equalities: 0,
    optimum: 1.724852308597366,
    feasible_known: true,
    solution: &[0.20572963978, 3.47048866563, 9.03662391036, 0.20572963979],
    cost: |x| {
        let (h, l, t, b) = (x[0], x[1], x[2], x[3]);
        1.10471 * h * h * l + 0.04811 * t * b * (14.0 + l)
    },
    constraints: welded_beam_constraints,
};

/// The seven inequalities of the welded beam.
fn welded_beam_constraints(x: &[f64], g: &mut [f64]) {
    let (h, l, t, b) = (x[0], x[1], x[2], x[3]);
    let (p, length, e, shear_modulus) = (6000.0, 14.0, 30e6, 12e6);
    let (tau_max, sigma_max, delta_max) = (13600.0, 30000.0, 0.25);
    let tau_1 = p / (2f64.sqrt() * h * l);
    let moment = p * (length + l / 2.0);
    let r = (l * l / 4.0 + ((h + t) / 2.0).powi(2)).sqrt();
    let j = 2.0 * (2f64.sqrt() * h * l * (l * l / 12.0 + ((h + t) / 2.0).powi(2)));
    let tau_2 = moment * r / j;
    let tau = (tau_1 * tau_1 + 2.0 * tau_1 * tau_2 * l / (2.0 * r) + tau_2 * tau_2).sqrt();
    let sigma = 6.0 * p * length / (b * t * t);
    let delta = 4.0 * p * length.powi(3) / (e * t.powi(3) * b);
    let buckling = 4.013 * e * (t * t * b.powi(6) / 36.0).sqrt() / (length * length)
        * (1.0 - t / (2.0 * length) * (e / (4.0 * shear_modulus)).sqrt());
    g[0] = tau - tau_max;
    g[1] = sigma - sigma_max;
    g[2] = h - b;
    g[3] = 0.10471 * h * h + 0.04811 * t * b * (14.0 + l) - 5.0;
    g[4] = 0.125 - h;
    g[5] = delta - delta_max;
    g[6] = p - buckling;
}

/// Sandgren's (1990) pressure vessel, continuous variant (the thicknesses are not restricted to
/// multiples of 0.0625): `x = (T_s, T_h, R, L)`, four inequalities. The optimum lies on
/// `L = 200` with the three other constraints active, which gives it in closed form:
/// `R` the root of `π R² L + 4/3 π R³ = 1 296 000`, `T_s = 0.0193 R`, `T_h = 0.00954 R`,
/// `f* = 5885.332773616…`.
const PRESSURE_VESSEL: Problem = Problem {
    name: "pressure-vessel",
    bounds: &[(0.0, 99.0), (0.0, 99.0), (10.0, 200.0), (10.0, 200.0)],
    inequalities: 4,
    equalities: 0,
    optimum: 5885.332773616457,
    feasible_known: true,
    solution: &[
        0.7781686413751053,
        0.3846491626279018,
        40.31961872409872,
        200.0,
    ],
    cost: |x| {
        let (ts, th, r, l) = (x[0], x[1], x[2], x[3]);
        0.6224 * ts * r * l + 1.7781 * th * r * r + 3.1661 * ts * ts * l + 19.84 * ts * ts * r
    },
    constraints: |x, g| {
        let (ts, th, r, l) = (x[0], x[1], x[2], x[3]);
        g[0] = -ts + 0.0193 * r;
        g[1] = -th + 0.00954 * r;
        g[2] = -PI * r * r * l - 4.0 / 3.0 * PI * r.powi(3) + 1_296_000.0;
        g[3] = l - 240.0;
    },
};
