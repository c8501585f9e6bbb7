//! The 24 problems of the CEC 2006 special session on constrained real-parameter optimization:
//! J. J. Liang, T. P. Runarsson, E. Mezura-Montes, M. Clerc, P. N. Suganthan, C. A. Coello
//! Coello and K. Deb, "Problem Definitions and Evaluation Criteria for the CEC 2006 Special
//! Session on Constrained Real-Parameter Optimization", Technical Report, 2006.
//!
//! Each problem follows the report (variables are 0-based here, `x[0]` is its `x1`), with the
//! best known `f*` and `x*` of its Table 1 and Appendix. Where the report writes an open lower
//! bound `0 < x_i` (g02, g14) or a cost undefined at `x_i = 0` (g08), the bound is closed at
//! the small positive value pymoo uses (1e-16, 1e-6, 1e-5), so that both sides of the benchmark
//! search the same box. g11 has the equality `h = x2 − x1² = 0` of the report (pymoo writes it
//! as an inequality, whose optimum is 0.75, not 0.7499). g20 has no known feasible solution:
//! its `f*` is the cost of the report's best point, which violates its constraints.

use std::f64::consts::PI;

use super::problem::Problem;

/// g01 to g24, in order.
pub(crate) const PROBLEMS: [Problem; 24] = [
    G01, G02, G03, G04, G05, G06, G07, G08, G09, G10, G11, G12, G13, G14, G15, G16, G17, G18, G19,
    G20, G21, G22, G23, G24,
];

/// g01: quadratic, 13 variables, 9 linear inequalities.
const G01: Problem = Problem {
    name: "g01",
    bounds: &[
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 1.0),
        (0.0, 100.0),
        (0.0, 100.0),
        (0.0, 100.0),
        (0.0, 1.0),
    ],
    inequalities: 9,
    equalities: 0,
    optimum: -15.0,
    feasible_known: true,
    solution: &[
        1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 1.0,
    ],
    cost: |x| {
        let a: f64 = x[..4].iter().sum();
        let b: f64 = x[..4].iter().map(|v| v * v).sum();
        let c: f64 = x[4..].iter().sum();
        5.0 * a - 5.0 * b - c
    },
    constraints: |x, g| {
        g[0] = 2.0 * x[0] + 2.0 * x[1] + x[9] + x[10] - 10.0;
        g[1] = 2.0 * x[0] + 2.0 * x[2] + x[9] + x[11] - 10.0;
        g[2] = 2.0 * x[1] + 2.0 * x[2] + x[10] + x[11] - 10.0;
        g[3] = -8.0 * x[0] + x[9];
        g[4] = -8.0 * x[1] + x[10];
        g[5] = -8.0 * x[2] + x[11];
        g[6] = -2.0 * x[3] - x[4] + x[9];
        g[7] = -2.0 * x[5] - x[6] + x[10];
        g[8] = -2.0 * x[7] - x[8] + x[11];
    },
};

/// g02: the 20-dimensional "bump", nonlinear, 2 inequalities.
const G02: Problem = Problem {
    name: "g02",
    bounds: &[(1e-16, 10.0); 20],
    inequalities: 2,
    equalities: 0,
    optimum: -0.80361910412559,
    feasible_known: true,
    solution: &[
        3.16246061572185,
        3.12833142812967,
        3.09479212988791,
        3.06145059523469,
        3.02792915885555,
        2.99382606701730,
        2.95866871765285,
        2.92184227312450,
        0.49482511456933,
        0.48835711005490,
        0.48231642711865,
        0.47664475092742,
        0.47129550835493,
        0.46623099264167,
        0.46142004984199,
        0.45683664767217,
        0.45245876903267,
        0.44826762241853,
        0.44424700958760,
        0.44038285956317,
    ],
    cost: |x| {
        let quartic: f64 = x.iter().map(|v| v.cos().powi(4)).sum();
        let product: f64 = x.iter().map(|v| v.cos().powi(2)).product();
        let weighted: f64 = x
            .iter()
            .enumerate()
            .map(|(i, v)| (i + 1) as f64 * v * v)
            .sum();
        -((quartic - 2.0 * product) / weighted.sqrt()).abs()
    },
    constraints: |x, g| {
        g[0] = 0.75 - x.iter().product::<f64>();
        g[1] = x.iter().sum::<f64>() - 7.5 * x.len() as f64;
    },
};

/// g03: `−(√n)^n Π x_i` on the unit sphere, n = 10, 1 equality.
const G03: Problem = Problem {
    name: "g03",
    bounds: &[(0.0, 1.0); 10],
    inequalities: 0,
    equalities: 1,
    optimum: -1.00050010001000,
    feasible_known: true,
    solution: &[0.31624357647283069; 10],
    cost: |x| {
        let n = x.len() as f64;
        -n.sqrt().powi(x.len() as i32) * x.iter().product::<f64>()
    },
    constraints: |x, h| {
        h[0] = x.iter().map(|v| v * v).sum::<f64>() - 1.0;
    },
};

/// g04: Himmelblau's nonlinear problem, 5 variables, 6 inequalities.
const G04: Problem = Problem {
    name: "g04",
    bounds: &[
        (78.0, 102.0),
        (33.0, 45.0),
        (27.0, 45.0),
        (27.0, 45.0),
        (27.0, 45.0),
    ],
    inequalities: 6,
    equalities: 0,
    optimum: -30665.5386717834,
    feasible_known: true,
    solution: &[78.0, 33.0, 29.9952560256815985, 45.0, 36.7758129057882073],
    cost: |x| 5.3578547 * x[2] * x[2] + 0.8356891 * x[0] * x[4] + 37.293239 * x[0] - 40792.141,
    constraints: |x, g| {
        let u =
            85.334407 + 0.0056858 * x[1] * x[4] + 0.0006262 * x[0] * x[3] - 0.0022053 * x[2] * x[4];
        let v =
            80.51249 + 0.0071317 * x[1] * x[4] + 0.0029955 * x[0] * x[1] + 0.0021813 * x[2] * x[2];
        let w =
            9.300961 + 0.0047026 * x[2] * x[4] + 0.0012547 * x[0] * x[2] + 0.0019085 * x[2] * x[3];
        g[0] = u - 92.0;
        g[1] = -u;
        g[2] = v - 110.0;
        g[3] = -v + 90.0;
        g[4] = w - 25.0;
        g[5] = -w + 20.0;
    },
};

/// g05: cubic cost, 2 linear inequalities, 3 trigonometric equalities.
const G05: Problem = Problem {
    name: "g05",
    bounds: &[(0.0, 1200.0), (0.0, 1200.0), (-0.55, 0.55), (-0.55, 0.55)],
    inequalities: 2,
    equalities: 3,
    optimum: 5126.4967140071,
    feasible_known: true,
    solution: &[
        679.945148297028709,
        1026.06697600004691,
        0.118876369094410433,
        -0.39623348521517826,
    ],
    cost: |x| 3.0 * x[0] + 1e-6 * x[0].powi(3) + 2.0 * x[1] + 2e-6 / 3.0 * x[1].powi(3),
    constraints: |x, c| {
        c[0] = -x[3] + x[2] - 0.55;
        c[1] = -x[2] + x[3] - 0.55;
        c[2] = 1000.0 * (-x[2] - 0.25).sin() + 1000.0 * (-x[3] - 0.25).sin() + 894.8 - x[0];
        c[3] = 1000.0 * (x[2] - 0.25).sin() + 1000.0 * (x[2] - x[3] - 0.25).sin() + 894.8 - x[1];
        c[4] = 1000.0 * (x[3] - 0.25).sin() + 1000.0 * (x[3] - x[2] - 0.25).sin() + 1294.8;
    },
};

/// g06: cubic cost on a thin crescent, 2 inequalities.
const G06: Problem = Problem {
    name: "g06",
    bounds: &[(13.0, 100.0), (0.0, 100.0)],
    inequalities: 2,
    equalities: 0,
    optimum: -6961.81387558015,
    feasible_known: true,
    solution: &[14.09500000000000064, 0.8429607892154795668],
    cost: |x| (x[0] - 10.0).powi(3) + (x[1] - 20.0).powi(3),
    constraints: |x, g| {
        g[0] = -(x[0] - 5.0).powi(2) - (x[1] - 5.0).powi(2) + 100.0;
        g[1] = (x[0] - 6.0).powi(2) + (x[1] - 5.0).powi(2) - 82.81;
    },
};

/// g07: quadratic, 10 variables, 3 linear and 5 nonlinear inequalities.
const G07: Problem = Problem {
    name: "g07",
    bounds: &[(-10.0, 10.0); 10],
    inequalities: 8,
    equalities: 0,
    optimum: 24.3062090681,
    feasible_known: true,
    solution: &[
        2.171997834812,
        2.363679362798,
        8.773925117415,
        5.095984215855,
        0.990655966387,
        1.430578427576,
        1.321647038816,
        9.828728107011,
        8.280094195305,
        8.375923511901,
    ],
    cost: |x| {
        x[0] * x[0] + x[1] * x[1] + x[0] * x[1] - 14.0 * x[0] - 16.0 * x[1]
            + (x[2] - 10.0).powi(2)
            + 4.0 * (x[3] - 5.0).powi(2)
            + (x[4] - 3.0).powi(2)
            + 2.0 * (x[5] - 1.0).powi(2)
            + 5.0 * x[6] * x[6]
            + 7.0 * (x[7] - 11.0).powi(2)
            + 2.0 * (x[8] - 10.0).powi(2)
            + (x[9] - 7.0).powi(2)
            + 45.0
    },
    constraints: |x, g| {
        g[0] = -105.0 + 4.0 * x[0] + 5.0 * x[1] - 3.0 * x[6] + 9.0 * x[7];
        g[1] = 10.0 * x[0] - 8.0 * x[1] - 17.0 * x[6] + 2.0 * x[7];
        g[2] = -8.0 * x[0] + 2.0 * x[1] + 5.0 * x[8] - 2.0 * x[9] - 12.0;
        g[3] = 3.0 * (x[0] - 2.0).powi(2) + 4.0 * (x[1] - 3.0).powi(2) + 2.0 * x[2] * x[2]
            - 7.0 * x[3]
            - 120.0;
        g[4] = 5.0 * x[0] * x[0] + 8.0 * x[1] + (x[2] - 6.0).powi(2) - 2.0 * x[3] - 40.0;
        g[5] =
            x[0] * x[0] + 2.0 * (x[1] - 2.0).powi(2) - 2.0 * x[0] * x[1] + 14.0 * x[4] - 6.0 * x[5];
        g[6] = 0.5 * (x[0] - 8.0).powi(2) + 2.0 * (x[1] - 4.0).powi(2) + 3.0 * x[4] * x[4]
            - x[5]
            - 30.0;
        g[7] = -3.0 * x[0] + 6.0 * x[1] + 12.0 * (x[8] - 8.0).powi(2) - 7.0 * x[9];
    },
};

/// g08: a multimodal trigonometric ratio, 2 inequalities.
const G08: Problem = Problem {
    name: "g08",
    bounds: &[(1e-5, 10.0), (1e-5, 10.0)],
    inequalities: 2,
    equalities: 0,
    optimum: -0.0958250414180359,
    feasible_known: true,
    solution: &[1.22797135260752599, 4.24537336612274885],
    cost: |x| {
        -(2.0 * PI * x[0]).sin().powi(3) * (2.0 * PI * x[1]).sin() / (x[0].powi(3) * (x[0] + x[1]))
    },
    constraints: |x, g| {
        g[0] = x[0] * x[0] - x[1] + 1.0;
        g[1] = 1.0 - x[0] + (x[1] - 4.0).powi(2);
    },
};

/// g09: polynomial, 7 variables, 4 inequalities.
const G09: Problem = Problem {
    name: "g09",
    bounds: &[(-10.0, 10.0); 7],
    inequalities: 4,
    equalities: 0,
    optimum: 680.630057374402,
    feasible_known: true,
    solution: &[
        2.33049949323300210,
        1.95137239646596039,
        -0.47754041766198602,
        4.36572612852776931,
        -0.62448707583702823,
        1.03813092302119347,
        1.59422663221959926,
    ],
    cost: |x| {
        (x[0] - 10.0).powi(2)
            + 5.0 * (x[1] - 12.0).powi(2)
            + x[2].powi(4)
            + 3.0 * (x[3] - 11.0).powi(2)
            + 10.0 * x[4].powi(6)
            + 7.0 * x[5] * x[5]
            + x[6].powi(4)
            - 4.0 * x[5] * x[6]
            - 10.0 * x[5]
            - 8.0 * x[6]
    },
    constraints: |x, g| {
        g[0] =
            -127.0 + 2.0 * x[0] * x[0] + 3.0 * x[1].powi(4) + x[2] + 4.0 * x[3] * x[3] + 5.0 * x[4];
        g[1] = -282.0 + 7.0 * x[0] + 3.0 * x[1] + 10.0 * x[2] * x[2] + x[3] - x[4];
        g[2] = -196.0 + 23.0 * x[0] + x[1] * x[1] + 6.0 * x[5] * x[5] - 8.0 * x[6];
        g[3] = 4.0 * x[0] * x[0] + x[1] * x[1] - 3.0 * x[0] * x[1] + 2.0 * x[2] * x[2] + 5.0 * x[5]
            - 11.0 * x[6];
    },
};

/// g10: linear cost, 8 variables, 3 linear and 3 nonlinear inequalities.
const G10: Problem = Problem {
    name: "g10",
    bounds: &[
        (100.0, 10000.0),
        (1000.0, 10000.0),
        (1000.0, 10000.0),
        (10.0, 1000.0),
        (10.0, 1000.0),
        (10.0, 1000.0),
        (10.0, 1000.0),
        (10.0, 1000.0),
    ],
    inequalities: 6,
    equalities: 0,
    optimum: 7049.24802052867,
    feasible_known: true,
    solution: &[
        579.29340269759155,
        1359.97691009458777,
        5109.97770901501008,
        182.01659025342749,
        295.60089166064103,
        217.98340973906758,
        286.41569858295981,
        395.60089165381908,
    ],
    cost: |x| x[0] + x[1] + x[2],
    constraints: |x, g| {
        g[0] = -1.0 + 0.0025 * (x[3] + x[5]);
        g[1] = -1.0 + 0.0025 * (x[4] + x[6] - x[3]);
        g[2] = -1.0 + 0.01 * (x[7] - x[4]);
        g[3] = -x[0] * x[5] + 833.33252 * x[3] + 100.0 * x[0] - 83333.333;
        g[4] = -x[1] * x[6] + 1250.0 * x[4] + x[1] * x[3] - 1250.0 * x[3];
        g[5] = -x[2] * x[7] + 1_250_000.0 + x[2] * x[4] - 2500.0 * x[4];
    },
};

/// g11: quadratic, 1 equality (the report's; `f* = 0.7499` uses its 1e-4 tolerance).
const G11: Problem = Problem {
    name: "g11",
    bounds: &[(-1.0, 1.0), (-1.0, 1.0)],
    inequalities: 0,
    equalities: 1,
    optimum: 0.7499,
    feasible_known: true,
    solution: &[-0.707036070037170616, 0.500000004333606807],
    cost: |x| x[0] * x[0] + (x[1] - 1.0).powi(2),
    constraints: |x, h| {
        h[0] = x[1] - x[0] * x[0];
    },
};

/// g12: a sphere's cost over 729 disjoint balls: feasible inside any one of them.
const G12: Problem = Problem {
    name: "g12",
    bounds: &[(0.0, 10.0); 3],
    inequalities: 1,
    equalities: 0,
    optimum: -1.0,
    feasible_known: true,
    solution: &[5.0, 5.0, 5.0],
    cost: |x| -(100.0 - (x[0] - 5.0).powi(2) - (x[1] - 5.0).powi(2) - (x[2] - 5.0).powi(2)) / 100.0,
    constraints: |x, g| {
        // The nearest centre (p, q, r) in 1..=9 per axis is the rounded coordinate, clamped.
        let nearest = |v: f64| (v.round().clamp(1.0, 9.0) - v).powi(2);
        g[0] = nearest(x[0]) + nearest(x[1]) + nearest(x[2]) - 0.0625;
    },
};

/// g13: exponential cost, 3 nonlinear equalities.
const G13: Problem = Problem {
    name: "g13",
    bounds: &[
        (-2.3, 2.3),
        (-2.3, 2.3),
        (-3.2, 3.2),
        (-3.2, 3.2),
        (-3.2, 3.2),
    ],
    inequalities: 0,
    equalities: 3,
    optimum: 0.053941514041898,
    feasible_known: true,
    solution: &[
        -1.71714224003,
        1.59572124049468,
        1.8272502406271,
        -0.763659881912867,
        -0.76365986736498,
    ],
    cost: |x| (x[0] * x[1] * x[2] * x[3] * x[4]).exp(),
    constraints: |x, h| {
        h[0] = x.iter().map(|v| v * v).sum::<f64>() - 10.0;
        h[1] = x[1] * x[2] - 5.0 * x[3] * x[4];
        h[2] = x[0].powi(3) + x[1].powi(3) + 1.0;
    },
};

/// g14: a chemical equilibrium (free energy), 10 variables, 3 linear equalities.
const G14: Problem = Problem {
    name: "g14",
    bounds: &[(1e-6, 10.0); 10],
    inequalities: 0,
    equalities: 3,
    optimum: -47.7648884594915,
    feasible_known: true,
    solution: &[
        0.0406684113216282,
        0.147721240492452,
        0.783205732104114,
        0.00141433931889084,
        0.485293636780388,
        0.000693183051556082,
        0.0274052040687766,
        0.0179509660214818,
        0.0373268186859717,
        0.0968844604336845,
    ],
    cost: |x| {
        const C: [f64; 10] = [
            -6.089, -17.164, -34.054, -5.914, -24.721, -14.986, -24.1, -10.708, -26.662, -22.179,
        ];
        let total: f64 = x.iter().sum();
        x.iter()
            .zip(C)
            .map(|(&v, c)| v * (c + (v / total).ln()))
            .sum()
    },
    constraints: |x, h| {
        h[0] = x[0] + 2.0 * x[1] + 2.0 * x[2] + x[5] + x[9] - 2.0;
        h[1] = x[3] + 2.0 * x[4] + x[5] + x[6] - 1.0;
        h[2] = x[2] + x[6] + x[7] + 2.0 * x[8] + x[9] - 1.0;
    },
};

/// g15: quadratic, 1 nonlinear and 1 linear equality.
const G15: Problem = Problem {
    name: "g15",
    bounds: &[(0.0, 10.0); 3],
    inequalities: 0,
    equalities: 2,
    optimum: 961.715022289961,
    feasible_known: true,
    solution: &[
        3.51212812611795133,
        0.216987510429556135,
        3.55217854929179921,
    ],
    cost: |x| 1000.0 - x[0] * x[0] - 2.0 * x[1] * x[1] - x[2] * x[2] - x[0] * x[1] - x[0] * x[2],
    constraints: |x, h| {
        h[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - 25.0;
        h[1] = 8.0 * x[0] + 14.0 * x[1] + 7.0 * x[2] - 56.0;
    },
};

/// g16: a process design with 17 intermediate quantities, 38 inequalities.
const G16: Problem = Problem {
    name: "g16",
    bounds: &[
        (704.4148, 906.3855),
        (68.6, 288.88),
        (0.0, 134.75),
        (193.0, 287.0966),
        (25.0, 84.1988),
    ],
    inequalities: 38,
    equalities: 0,
    optimum: -1.90515525853479,
    feasible_known: true,
    solution: &[
        705.174537070090537,
        68.5999999999999943,
        102.899999999999991,
        282.324931593660324,
        37.5841164258054832,
    ],
    cost: |x| g16(x).0,
    constraints: |x, g| g.copy_from_slice(&g16(x).1),
};

/// The cost and the 38 constraints of g16, which share their intermediate values.
fn g16(x: &[f64]) -> (f64, [f64; 38]) {
    let y1 = x[1] + x[2] + 41.6;
    let c1 = 0.024 * x[3] - 4.62;
    let y2 = 12.5 / c1 + 12.0;
    let c2 = 0.0003535 * x[0] * x[0] + 0.5311 * x[0] + 0.08705 * y2 * x[0];
    let c3 = 0.052 * x[0] + 78.0 + 0.002377 * y2 * x[0];
    let y3 = c2 / c3;
    let y4 = 19.0 * y3;
    let c4 = 0.04782 * (x[0] - y3) + 0.1956 * (x[0] - y3).powi(2) / x[1] + 0.6376 * y4 + 1.594 * y3;
    let c5 = 100.0 * x[1];
    let c6 = x[0] - y3 - y4;
    let c7 = 0.950 - c4 / c5;
    let y5 = c6 * c7;
    let y6 = x[0] - y5 - y4 - y3;
    let c8 = (y5 + y4) * 0.995;
    let y7 = c8 / y1;
    let y8 = c8 / 3798.0;
    let c9 = y7 - 0.0663 * y7 / y8 - 0.3153;
    let y9 = 96.82 / c9 + 0.321 * y1;
    let y10 = 1.29 * y5 + 1.258 * y4 + 2.29 * y3 + 1.71 * y6;
    let y11 = 1.71 * x[0] - 0.452 * y4 + 0.580 * y3;
    let c10 = 12.3 / 752.3;
    let c11 = (1.75 * y2) * (0.995 * x[0]);
    let c12 = 0.995 * y10 + 1998.0;
    let y12 = c10 * x[0] + c11 / c12;
    let y13 = c12 - 1.75 * y2;
    let y14 = 3623.0 + 64.4 * x[1] + 58.4 * x[2] + 146_312.0 / (y9 + x[4]);
    let c13 = 0.995 * y10 + 60.8 * x[1] + 48.0 * x[3] - 0.1121 * y14 - 5095.0;
    let y15 = y13 / c13;
    let y16 = 148_000.0 - 331_000.0 * y15 + 40.0 * y13 - 61.0 * y15 * y13;
    let c14 = 2324.0 * y10 - 28_740_000.0 * y2;
    let y17 = 14_130_000.0 - 1328.0 * y10 - 531.0 * y11 + c14 / c12;
    let c15 = y13 / y15 - y13 / 0.52;
    let c16 = 1.104 - 0.72 * y15;
    let c17 = y9 + x[4];
    let cost = 0.000117 * y14
        + 0.1365
        + 0.00002358 * y13
        + 0.000001502 * y16
        + 0.0321 * y12
        + 0.004324 * y5
        + 0.0001 * c15 / c16
        + 37.48 * y2 / c12
        - 0.0000005843 * y17;
    // g5 … g38: each y_i between its lower and upper limit.
    let ranges = [
        (y1, 213.1, 405.23),
        (y2, 17.505, 1053.6667),
        (y3, 11.275, 35.03),
        (y4, 214.228, 665.585),
        (y5, 7.458, 584.463),
        (y6, 0.961, 265.916),
        (y7, 1.612, 7.046),
        (y8, 0.146, 0.222),
        (y9, 107.99, 273.366),
        (y10, 922.693, 1286.105),
        (y11, 926.832, 1444.046),
        (y12, 18.766, 537.141),
        (y13, 1072.163, 3247.039),
        (y14, 8961.448, 26844.086),
        (y15, 0.063, 0.386),
        (y16, 71084.33, 140_000.0),
        (y17, 2_802_713.0, 12_146_108.0),
    ];
    let mut g = [0.0; 38];
    g[0] = 0.28 / 0.72 * y5 - y4;
    g[1] = x[2] - 1.5 * x[1];
    g[2] = 3496.0 * y2 / c12 - 21.0;
    g[3] = 110.6 + y1 - 62212.0 / c17;
    for (k, (y, lower, upper)) in ranges.into_iter().enumerate() {
        g[4 + 2 * k] = lower - y;
        g[5 + 2 * k] = y - upper;
    }
    (cost, g)
}

/// g17: a piecewise linear cost (discontinuous), 4 nonlinear equalities.
#[expect(
    clippy::approx_constant,
    reason = "the report's upper bound of x6 is 0.5236, not π/6"
)]
const G17: Problem = Problem {
    name: "g17",
    bounds: &[
        (0.0, 400.0),
        (0.0, 1000.0),
        (340.0, 420.0),
        (340.0, 420.0),
        (-1000.0, 1000.0),
        (0.0, 0.5236),
    ],
    inequalities: 0,
    equalities: 4,
    optimum: 8853.53967480648,
    feasible_known: true,
    solution: &[
        201.784467214523659,
        99.9999999999999005,
        383.071034852773266,
        420.0,
        -10.9076584514292652,
        0.0731482312084287128,
    ],
    cost: |x| {
        let f1 = if x[0] < 300.0 { 30.0 } else { 31.0 } * x[0];
        let f2 = if x[1] < 100.0 {
            28.0
        } else if x[1] < 200.0 {
            29.0
        } else {
            30.0
        } * x[1];
        f1 + f2
    },
    constraints: |x, h| {
        let a = x[2] * x[3] / 131.078;
        let b = 0.90798 / 131.078;
        h[0] = -x[0] + 300.0 - a * (1.48477 - x[5]).cos() + b * x[2] * x[2] * 1.47588_f64.cos();
        h[1] = -x[1] - a * (1.48477 + x[5]).cos() + b * x[3] * x[3] * 1.47588_f64.cos();
        h[2] = -x[4] - a * (1.48477 + x[5]).sin() + b * x[3] * x[3] * 1.47588_f64.sin();
        h[3] = 200.0 - a * (1.48477 - x[5]).sin() + b * x[2] * x[2] * 1.47588_f64.sin();
    },
};

/// g18: the largest hexagon of diameter 1 (negative area), 9 variables, 13 inequalities.
const G18: Problem = Problem {
    name: "g18",
    bounds: &[
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (-10.0, 10.0),
        (0.0, 20.0),
    ],
    inequalities: 13,
    equalities: 0,
    optimum: -0.866025403784439,
    feasible_known: true,
    solution: &[
        -0.657776192427943163,
        -0.153418773482438542,
        0.323413871675240938,
        -0.946257611651304398,
        -0.657776194376798906,
        -0.753213434632691414,
        0.323413874123576972,
        -0.346462947962331735,
        0.59979466285217542,
    ],
    cost: |x| {
        -0.5 * (x[0] * x[3] - x[1] * x[2] + x[2] * x[8] - x[4] * x[8] + x[4] * x[7] - x[5] * x[6])
    },
    constraints: |x, g| {
        g[0] = x[2] * x[2] + x[3] * x[3] - 1.0;
        g[1] = x[8] * x[8] - 1.0;
        g[2] = x[4] * x[4] + x[5] * x[5] - 1.0;
        g[3] = x[0] * x[0] + (x[1] - x[8]).powi(2) - 1.0;
        g[4] = (x[0] - x[4]).powi(2) + (x[1] - x[5]).powi(2) - 1.0;
        g[5] = (x[0] - x[6]).powi(2) + (x[1] - x[7]).powi(2) - 1.0;
        g[6] = (x[2] - x[4]).powi(2) + (x[3] - x[5]).powi(2) - 1.0;
        g[7] = (x[2] - x[6]).powi(2) + (x[3] - x[7]).powi(2) - 1.0;
        g[8] = x[6] * x[6] + (x[7] - x[8]).powi(2) - 1.0;
        g[9] = x[1] * x[2] - x[0] * x[3];
        g[10] = -x[2] * x[8];
        g[11] = x[4] * x[8];
        g[12] = x[5] * x[6] - x[4] * x[7];
    },
};

/// g19: Colville's problem 2 (cubic), 15 variables, 5 inequalities.
const G19: Problem = Problem {
    name: "g19",
    bounds: &[(0.0, 10.0); 15],
    inequalities: 5,
    equalities: 0,
    optimum: 32.6555929502463,
    feasible_known: true,
    solution: &[
        1.66991341326291344e-17,
        3.95378229282456509e-16,
        3.94599045143233784,
        1.06036597479721211e-16,
        3.2831773458454161,
        9.99999999999999822,
        1.12829414671605333e-17,
        1.2026194599794709e-17,
        2.50706276000769697e-15,
        2.24624122987970677e-15,
        0.370764847417013987,
        0.278456024942955571,
        0.523838487672241171,
        0.388620152510322781,
        0.298156764974678579,
    ],
    cost: |x| {
        let (a, y) = x.split_at(10);
        let quadratic: f64 = (0..5)
            .map(|j| (0..5).map(|i| G19_C[i][j] * y[i] * y[j]).sum::<f64>())
            .sum();
        let cubic: f64 = (0..5).map(|j| G19_D[j] * y[j].powi(3)).sum();
        let linear: f64 = (0..10).map(|i| G19_B[i] * a[i]).sum();
        quadratic + 2.0 * cubic - linear
    },
    constraints: |x, g| {
        let (a, y) = x.split_at(10);
        for (j, gj) in g.iter_mut().enumerate() {
            let coupling: f64 = (0..5).map(|i| G19_C[i][j] * y[i]).sum();
            let linear: f64 = (0..10).map(|i| G19_A[i][j] * a[i]).sum();
            *gj = -2.0 * coupling - 3.0 * G19_D[j] * y[j] * y[j] - G19_E[j] + linear;
        }
    },
};

/// The matrix `a_ij` of g19.
const G19_A: [[f64; 5]; 10] = [
    [-16.0, 2.0, 0.0, 1.0, 0.0],
    [0.0, -2.0, 0.0, 0.4, 2.0],
    [-3.5, 0.0, 2.0, 0.0, 0.0],
    [0.0, -2.0, 0.0, -4.0, -1.0],
    [0.0, -9.0, -2.0, 1.0, -2.8],
    [2.0, 0.0, -4.0, 0.0, 0.0],
    [-1.0, -1.0, -1.0, -1.0, -1.0],
    [-1.0, -2.0, -3.0, -2.0, -1.0],
    [1.0, 2.0, 3.0, 4.0, 5.0],
    [1.0, 1.0, 1.0, 1.0, 1.0],
];
/// The vector `b_i` of g19.
const G19_B: [f64; 10] = [-40.0, -2.0, -0.25, -4.0, -4.0, -1.0, -40.0, -60.0, 5.0, 1.0];
/// The symmetric matrix `c_ij` of g19.
const G19_C: [[f64; 5]; 5] = [
    [30.0, -20.0, -10.0, 32.0, -10.0],
    [-20.0, 39.0, -6.0, -31.0, 32.0],
    [-10.0, -6.0, 10.0, -6.0, -10.0],
    [32.0, -31.0, -6.0, 39.0, -20.0],
    [-10.0, 32.0, -10.0, -20.0, 30.0],
];
/// The vector `d_j` of g19.
const G19_D: [f64; 5] = [4.0, 8.0, 10.0, 6.0, 2.0];
/// The vector `e_j` of g19.
const G19_E: [f64; 5] = [-15.0, -27.0, -36.0, -18.0, -12.0];

/// g20: linear cost, 24 variables, 6 inequalities and 14 equalities; no feasible solution is
/// known (the report's best point, kept as `solution`, violates them).
const G20: Problem = Problem {
    name: "g20",
    bounds: &[(0.0, 10.0); 24],
    inequalities: 6,
    equalities: 14,
    optimum: 0.2049794002,
    feasible_known: false,
    solution: &[
        1.28582343498528086e-18,
        4.83460302526130664e-34,
        0.0,
        0.0,
        6.30459929660781851e-18,
        7.57192526201145068e-34,
        5.03350698372840437e-34,
        9.28268079616618064e-34,
        0.0,
        1.76723384525547359e-17,
        3.55686101822965701e-34,
        2.99413850083471346e-34,
        0.158143376337580827,
        2.29601774161699833e-19,
        1.06106938611042947e-18,
        1.31968344319506391e-18,
        0.530902525044209539,
        0.0,
        2.89148310257773535e-18,
        3.34892126180666159e-18,
        0.0,
        0.310999974151577319,
        5.41244666317833561e-05,
        4.84993165246959553e-16,
    ],
    cost: |x| x.iter().zip(G20_A).map(|(v, a)| a * v).sum(),
    constraints: g20_constraints,
};

/// The cost coefficients `a_i` of g20.
const G20_A: [f64; 24] = [
    0.0693, 0.0577, 0.05, 0.2, 0.26, 0.55, 0.06, 0.1, 0.12, 0.18, 0.1, 0.09, 0.0693, 0.0577, 0.05,
    0.2, 0.26, 0.55, 0.06, 0.1, 0.12, 0.18, 0.1, 0.09,
];
/// The molar masses `b_i` of g20.
const G20_B: [f64; 24] = [
    44.094, 58.12, 58.12, 137.4, 120.9, 170.9, 62.501, 84.94, 133.425, 82.507, 46.07, 60.097,
    44.094, 58.12, 58.12, 137.4, 120.9, 170.9, 62.501, 84.94, 133.425, 82.507, 46.07, 60.097,
];

/// The 6 inequalities and 14 equalities of g20.
fn g20_constraints(x: &[f64], c: &mut [f64]) {
    const C: [f64; 12] = [
        123.7, 31.7, 45.7, 14.7, 84.7, 27.7, 49.7, 7.1, 2.1, 17.7, 0.85, 0.64,
    ];
    const D: [f64; 12] = [
        31.244, 36.12, 34.784, 92.7, 82.7, 91.6, 56.708, 82.7, 80.8, 64.517, 49.4, 49.1,
    ];
    const E: [f64; 6] = [0.1, 0.3, 0.4, 0.3, 0.6, 0.3];
    let k = 0.7302 * 530.0 * (14.7 / 40.0);
    let total: f64 = x.iter().sum();
    for i in 0..3 {
        c[i] = (x[i] + x[i + 12]) / (total + E[i]);
    }
    for i in 3..6 {
        c[i] = (x[i + 3] + x[i + 15]) / (total + E[i]);
    }
    let first: f64 = (0..12).map(|j| x[j] / G20_B[j]).sum();
    let second: f64 = (12..24).map(|j| x[j] / G20_B[j]).sum();
    for i in 0..12 {
        c[6 + i] = x[i + 12] / (G20_B[i + 12] * second) - C[i] * x[i] / (40.0 * G20_B[i] * first);
    }
    c[18] = total - 1.0;
    c[19] = (0..12).map(|i| x[i] / D[i]).sum::<f64>() + k * second - 1.671;
}

/// g21: linear cost, 7 variables, 1 inequality and 5 equalities.
const G21: Problem = Problem {
    name: "g21",
    bounds: &[
        (0.0, 1000.0),
        (0.0, 40.0),
        (0.0, 40.0),
        (100.0, 300.0),
        (6.3, 6.7),
        (5.9, 6.4),
        (4.5, 6.25),
    ],
    inequalities: 1,
    equalities: 5,
    optimum: 193.724510070035,
    feasible_known: true,
    solution: &[
        193.724510070034967,
        5.56944131553368433e-27,
        17.3191887294084914,
        100.047897801386839,
        6.68445185362377892,
        5.99168428444264833,
        6.21451648886070451,
    ],
    cost: |x| x[0],
    constraints: |x, c| {
        c[0] = -x[0] + 35.0 * x[1].powf(0.6) + 35.0 * x[2].powf(0.6);
        c[1] = -300.0 * x[2] + 7500.0 * x[4] - 7500.0 * x[5] - 25.0 * x[3] * x[4]
            + 25.0 * x[3] * x[5]
            + x[2] * x[3];
        c[2] = 100.0 * x[1] + 155.365 * x[3] + 2500.0 * x[6]
            - x[1] * x[3]
            - 25.0 * x[3] * x[6]
            - 15536.5;
        c[3] = -x[4] + (-x[3] + 900.0).ln();
        c[4] = -x[5] + (x[3] + 300.0).ln();
        c[5] = -x[6] + (-2.0 * x[3] + 700.0).ln();
    },
};

/// g22: linear cost, 22 variables, 1 inequality and 19 equalities.
const G22: Problem = Problem {
    name: "g22",
    bounds: &[
        (0.0, 20000.0),
        (0.0, 1e6),
        (0.0, 1e6),
        (0.0, 1e6),
        (0.0, 4e7),
        (0.0, 4e7),
        (0.0, 4e7),
        (100.0, 299.99),
        (100.0, 399.99),
        (100.01, 300.0),
        (100.0, 400.0),
        (100.0, 600.0),
        (0.0, 500.0),
        (0.0, 500.0),
        (0.0, 500.0),
        (0.01, 300.0),
        (0.01, 400.0),
        (-4.7, 6.25),
        (-4.7, 6.25),
        (-4.7, 6.25),
        (-4.7, 6.25),
        (-4.7, 6.25),
    ],
    inequalities: 1,
    equalities: 19,
    optimum: 236.430975504001,
    feasible_known: true,
    solution: &[
        236.430975504001054,
        135.82847151732463,
        204.818152544824585,
        6446.54654059436416,
        3007540.83940215595,
        4074188.65771341929,
        32918270.5028952882,
        130.075408394314167,
        170.817294970528621,
        299.924591605478554,
        399.258113423595205,
        330.817294971142758,
        184.51831230897065,
        248.64670239647424,
        127.658546694545862,
        269.182627528746707,
        160.000016724090955,
        5.29788288102680571,
        5.13529735903945728,
        5.59531526444068827,
        5.43444479314453499,
        5.07517453535834395,
    ],
    cost: |x| x[0],
    constraints: g22_constraints,
};

/// The inequality and the 19 equalities of g22.
fn g22_constraints(x: &[f64], c: &mut [f64]) {
    c[0] = -x[0] + x[1].powf(0.6) + x[2].powf(0.6) + x[3].powf(0.6);
    c[1] = x[4] - 100_000.0 * x[7] + 1e7;
    c[2] = x[5] + 100_000.0 * x[7] - 100_000.0 * x[8];
    c[3] = x[6] + 100_000.0 * x[8] - 5e7;
    c[4] = x[4] + 100_000.0 * x[9] - 3.3e7;
    c[5] = x[5] + 100_000.0 * x[10] - 4.4e7;
    c[6] = x[6] + 100_000.0 * x[11] - 6.6e7;
    c[7] = x[4] - 120.0 * x[1] * x[12];
    c[8] = x[5] - 80.0 * x[2] * x[13];
    c[9] = x[6] - 40.0 * x[3] * x[14];
    c[10] = x[7] - x[10] + x[15];
    c[11] = x[8] - x[11] + x[16];
    c[12] = -x[17] + (x[9] - 100.0).ln();
    c[13] = -x[18] + (-x[7] + 300.0).ln();
    c[14] = -x[19] + x[15].ln();
    c[15] = -x[20] + (-x[8] + 400.0).ln();
    c[16] = -x[21] + x[16].ln();
    c[17] = -x[7] - x[9] + x[12] * x[17] - x[12] * x[18] + 400.0;
    c[18] = x[7] - x[8] - x[10] + x[13] * x[19] - x[13] * x[20] + 400.0;
    c[19] = x[8] - x[11] - 4.60517 * x[14] + x[14] * x[21] + 100.0;
}

/// g23: Haverly's pooling problem, 9 variables, 2 inequalities and 4 equalities.
const G23: Problem = Problem {
    name: "g23",
    bounds: &[
        (0.0, 300.0),
        (0.0, 300.0),
        (0.0, 100.0),
        (0.0, 200.0),
        (0.0, 100.0),
        (0.0, 300.0),
        (0.0, 100.0),
        (0.0, 200.0),
        (0.01, 0.03),
    ],
    inequalities: 2,
    equalities: 4,
    optimum: -400.055099999999,
    feasible_known: true,
    solution: &[
        0.00510000000000259465,
        99.9947000000000514,
        9.01920162996045897e-18,
        99.9999000000000535,
        0.000100000000027086086,
        2.75700683389584542e-14,
        99.9999999999999574,
        200.0,
        0.0100000100000100008,
    ],
    cost: |x| -9.0 * x[4] - 15.0 * x[7] + 6.0 * x[0] + 16.0 * x[1] + 10.0 * (x[5] + x[6]),
    constraints: |x, c| {
        c[0] = x[8] * x[2] + 0.02 * x[5] - 0.025 * x[4];
        c[1] = x[8] * x[3] + 0.02 * x[6] - 0.015 * x[7];
        c[2] = x[0] + x[1] - x[2] - x[3];
        c[3] = 0.03 * x[0] + 0.01 * x[1] - x[8] * (x[2] + x[3]);
        c[4] = x[2] + x[5] - x[4];
        c[5] = x[3] + x[6] - x[7];
    },
};

/// g24: linear cost, 2 polynomial inequalities (a disconnected feasible region).
const G24: Problem = Problem {
    name: "g24",
    bounds: &[(0.0, 3.0), (0.0, 4.0)],
    inequalities: 2,
    equalities: 0,
    optimum: -5.50801327159536,
    feasible_known: true,
    solution: &[2.32952019747762, 3.17849307411774],
    cost: |x| -x[0] - x[1],
    constraints: |x, g| {
        g[0] = -2.0 * x[0].powi(4) + 8.0 * x[0].powi(3) - 8.0 * x[0] * x[0] + x[1] - 2.0;
        g[1] = -4.0 * x[0].powi(4) + 32.0 * x[0].powi(3) - 88.0 * x[0] * x[0] + 96.0 * x[0] + x[1]
            - 36.0;
    },
};
