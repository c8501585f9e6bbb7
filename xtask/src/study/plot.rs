//! The sweep's pictures: values against U_max or σ, which are drawn as evenly spaced categories
//! (the axes hold 0 and ∞), one line per controller, log scale on y.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use scenarios::ControllerKind;

use super::compute::{Eval, KINDS, Realistic, SweepRow};
use crate::figures::data::significant;
use crate::figures::fig14::{color, plot_err};
use crate::figures::plot::register_font;
use crate::{Error, output};

/// One line of a panel: a value per category, `None` where missing (a run that did not
/// complete, or a point without a tuning).
struct Line {
    label: String,
    color: RGBColor,
    dashed: bool,
    values: Vec<Option<f64>>,
}

/// One panel: categories on x, log10 of the values on y.
struct Panel<'a> {
    caption: String,
    x_desc: &'a str,
    y_desc: &'a str,
    categories: Vec<String>,
    lines: Vec<Line>,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel<'_>,
    name: &str,
) -> Result<(), Error> {
    let err = |e: &dyn std::fmt::Display| plot_err(name, e);
    let logs: Vec<f64> = panel
        .lines
        .iter()
        .flat_map(|l| l.values.iter().flatten())
        .filter(|v| **v > 0.0 && v.is_finite())
        .map(|v| v.log10())
        .collect();
    let lo = logs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::Data(format!("{name}: nothing to draw")));
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    let (y0, y1) = (lo - pad, hi + pad);
    let n = panel.categories.len();
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 18))
        .margin(10)
        .margin_right(24)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.3..(n as f64 - 0.7), y0..y1)
        .map_err(|e| err(&e))?;
    let categories = &panel.categories;
    // The values at plotters' ticks, three significant digits (the axis is log10).
    let y_label = |v: &f64| significant(10f64.powf(*v), 3);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                categories.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_labels(8)
        .y_label_formatter(&y_label)
        .x_desc(panel.x_desc)
        .y_desc(panel.y_desc)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(|e| err(&e))?;
    for line in &panel.lines {
        let points: Vec<(f64, f64)> = line
            .values
            .iter()
            .enumerate()
            .filter_map(|(i, v)| {
                v.filter(|v| *v > 0.0 && v.is_finite())
                    .map(|v| (i as f64, v.log10()))
            })
            .collect();
        let style = line.color.stroke_width(2);
        let series = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))
                .map_err(|e| err(&e))?
        } else {
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(|e| err(&e))?
        };
        let c = line.color;
        let dashed = line.dashed;
        series.label(line.label.as_str()).legend(move |(x, y)| {
            if dashed {
                PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(2))
            } else {
                PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
            }
        });
        let marker = |p: (f64, f64)| -> DynElement<'static, DB, (f64, f64)> {
            if dashed {
                Cross::new(p, 5, c.stroke_width(2)).into_dyn()
            } else {
                Circle::new(p, 4, c.filled()).into_dyn()
            }
        };
        chart
            .draw_series(points.into_iter().map(marker))
            .map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(|e| err(&e))
}

/// `U_max` or `σ` as a category label.
fn category(v: f64, unit: &str) -> String {
    if v.is_infinite() {
        "∞ (no limit)".into()
    } else {
        format!("{v} {unit}")
    }
}

/// The rows of `kind` along one slice through the design point, in axis order.
fn slice(
    data: &Realistic,
    kind: ControllerKind,
    on_slice: impl Fn(&SweepRow) -> bool,
) -> Vec<&SweepRow> {
    data.sweep
        .iter()
        .filter(|r| r.kind == kind && on_slice(r))
        .collect()
}

/// Solid: tuned at each point; dashed: the design point's gains, for every controller.
fn lines(
    data: &Realistic,
    on_slice: &dyn Fn(&SweepRow) -> bool,
    value: &dyn Fn(&SweepRow, &Eval) -> f64,
) -> Vec<Line> {
    let mut out = Vec::new();
    for kind in KINDS {
        let rows = slice(data, kind, on_slice);
        out.push(Line {
            label: format!("{}, tuned at each point", kind.name()),
            color: color(kind),
            dashed: false,
            values: rows
                .iter()
                .map(|r| {
                    r.tuned
                        .as_ref()
                        .filter(|(_, e)| e.completed)
                        .map(|(_, e)| value(r, e))
                })
                .collect(),
        });
        out.push(Line {
            label: format!("{}, design-point gains", kind.name()),
            color: color(kind),
            dashed: true,
            values: rows
                .iter()
                .map(|r| r.design.completed.then(|| value(r, &r.design)))
                .collect(),
        });
    }
    out
}

/// The pictures of the sweep.
pub(crate) enum Sweep {
    /// ISE / floor against U_max at the design σ.
    UMax,
    /// ISE and the chattering index against σ at the design U_max.
    Sigma,
}

impl Sweep {
    fn panels(&self, data: &Realistic) -> Vec<Panel<'static>> {
        let (u_axis, sigma_axis) = &data.axes;
        let design = data.design;
        match self {
            Self::UMax => vec![Panel {
                caption: format!(
                    "ISE / physical floor against the actuator limit U_max (σ = {} 1/m, \
                     disturbed, noise seed 1)",
                    design.sigma
                ),
                x_desc: "U_max",
                y_desc: "ISE / floor",
                categories: u_axis.iter().map(|&u| category(u, "V")).collect(),
                lines: lines(data, &|r| r.point.sigma == design.sigma, &|r, e| {
                    e.ise / r.floor
                }),
            }],
            Self::Sigma => {
                let on = |r: &SweepRow| r.point.u_max == design.u_max;
                let categories: Vec<String> =
                    sigma_axis.iter().map(|&s| category(s, "1/m")).collect();
                vec![
                    Panel {
                        caption: format!(
                            "ISE against the sensor noise σ (|u| ≤ {} V, disturbed)",
                            design.u_max
                        ),
                        x_desc: "σ",
                        y_desc: "ISE",
                        categories: categories.clone(),
                        lines: lines(data, &on, &|_, e| e.ise),
                    },
                    Panel {
                        caption: format!(
                            "chattering index Σ|Δu| per second against σ (|u| ≤ {} V)",
                            design.u_max
                        ),
                        x_desc: "σ",
                        y_desc: "chattering [V/s]",
                        categories,
                        lines: lines(data, &on, &|_, e| e.chattering),
                    },
                ]
            }
        }
    }
}

impl Drawing for Sweep {
    fn size(&self) -> (u32, u32) {
        match self {
            Self::UMax => (1200, 700),
            Self::Sigma => (1200, 1200),
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        data: &Realistic,
        name: &str,
    ) -> Result<(), Error> {
        root.fill(&WHITE).map_err(|e| plot_err(name, &e))?;
        let panels = self.panels(data);
        let areas = root.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(&panels) {
            draw_panel(area, panel, name)?;
        }
        Ok(())
    }
}

/// The ε-constraint front of ISMC-RRCF: ISE / floor against the chattering index, both on log
/// scales, with the unconstrained optimum and the paper's gains marked.
pub(crate) struct Pareto;

impl Drawing for Pareto {
    fn size(&self) -> (u32, u32) {
        (1200, 760)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        data: &Realistic,
        name: &str,
    ) -> Result<(), Error> {
        let err = |e: &dyn std::fmt::Display| plot_err(name, e);
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let floor = data.floor.ise;
        let point = |e: &Eval| {
            (e.completed && e.chattering > 0.0 && e.ise > 0.0)
                .then(|| (e.chattering.log10(), (e.ise / floor).log10()))
        };
        let front: Vec<(f64, f64)> = data
            .pareto
            .iter()
            .filter(|p| p.feasible())
            .filter_map(|p| point(&p.eval))
            .collect();
        let (tuned, paper) = (point(&data.pareto_marks.0), point(&data.pareto_marks.1));
        let mopso: Vec<(f64, f64)> = data
            .mopso
            .points
            .iter()
            .filter_map(|(_, e)| point(e))
            .collect();
        // The boundary layers at the design point: the tuned gains with each fixed Δ, and
        // the adaptive layer tuned there.
        let layers = data
            .layer_cases
            .iter()
            .find(|c| c.setting.starts_with("realistic"));
        let fixed: Vec<(f64, (f64, f64))> = layers
            .map(|c| {
                c.fixed
                    .iter()
                    .filter_map(|(d, e)| point(e).map(|p| (*d, p)))
                    .collect()
            })
            .unwrap_or_default();
        let adaptive = layers.and_then(|c| point(&c.adaptive));
        let all: Vec<(f64, f64)> = front
            .iter()
            .copied()
            .chain(mopso.iter().copied())
            .chain(tuned)
            .chain(paper)
            .chain(fixed.iter().map(|f| f.1))
            .chain(adaptive)
            .collect();
        let fold = |f: fn(f64, f64) -> f64, start: f64, pick: fn(&(f64, f64)) -> f64| {
            all.iter().map(pick).fold(start, f)
        };
        let (x0, x1) = (
            fold(f64::min, f64::INFINITY, |p| p.0),
            fold(f64::max, f64::NEG_INFINITY, |p| p.0),
        );
        let (y0, y1) = (
            fold(f64::min, f64::INFINITY, |p| p.1),
            fold(f64::max, f64::NEG_INFINITY, |p| p.1),
        );
        if !(x0.is_finite() && y0.is_finite()) {
            return Err(Error::Data(format!("{name}: no completed run to draw")));
        }
        let pad = |lo: f64, hi: f64| ((hi - lo) * 0.08).max(0.02);
        let (px, py) = (pad(x0, x1), pad(y0, y1));
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "ISMC-RRCF at |u| ≤ {} V, σ = {} 1/m: the ε-constraint front, one MOPSO \
                     run, fixed and adaptive boundary layers",
                    data.design.u_max, data.design.sigma
                ),
                ("sans-serif", 20),
            )
            .margin(12)
            .margin_right(28)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
            .map_err(|e| err(&e))?;
        let label = |v: &f64| significant(10f64.powf(*v), 3);
        chart
            .configure_mesh()
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&label)
            .y_label_formatter(&label)
            .x_desc("chattering index Σ|Δu| per second [V/s] (log)")
            .y_desc("ISE / physical floor (log)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(|e| err(&e))?;
        let blue = color(ControllerKind::IsmcRrcf);
        chart
            .draw_series(LineSeries::new(front.clone(), blue.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label("front: tuned with chattering ≤ ε, ε = 2 … 500 V/s")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2))
            });
        chart
            .draw_series(front.iter().map(|&p| Circle::new(p, 5, blue.filled())))
            .map_err(|e| err(&e))?;
        let orange = RGBColor(230, 120, 0);
        chart
            .draw_series(
                mopso
                    .iter()
                    .map(|&p| Circle::new(p, 4, orange.stroke_width(2))),
            )
            .map_err(|e| err(&e))?
            .label(format!(
                "one MOPSO-CD run ({} evaluations)",
                data.mopso.evaluations
            ))
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, orange.stroke_width(2)));
        if let Some(p) = tuned {
            chart
                .draw_series([TriangleMarker::new(p, 9, RGBColor(214, 39, 40).filled())])
                .map_err(|e| err(&e))?
                .label("unconstrained optimum")
                .legend(|(x, y)| {
                    TriangleMarker::new((x + 9, y), 7, RGBColor(214, 39, 40).filled())
                });
        }
        let grey = RGBColor(110, 110, 110);
        if !fixed.is_empty() {
            chart
                .draw_series(fixed.iter().map(|&(d, p)| {
                    EmptyElement::at(p)
                        + Rectangle::new([(-5, -5), (5, 5)], grey.filled())
                        + Text::new(format!("Δ = {d}"), (8, -16), ("sans-serif", 14).into_font())
                }))
                .map_err(|e| err(&e))?
                .label("tuned gains, fixed Δ = 0.005, 0.05, 0.5, 2")
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 4, y - 4), (x + 12, y + 4)], grey.filled())
                });
        }
        if let Some(p) = adaptive {
            let purple = color(ControllerKind::IsmcRrcfAdaptive);
            chart
                .draw_series([Circle::new(p, 7, purple.stroke_width(3))])
                .map_err(|e| err(&e))?
                .label("adaptive Δ (ismc-rrcf-adaptive, tuned)")
                .legend(move |(x, y)| Circle::new((x + 9, y), 5, purple.stroke_width(2)));
        }
        if let Some(p) = paper {
            chart
                .draw_series([Cross::new(p, 8, BLACK.stroke_width(3))])
                .map_err(|e| err(&e))?
                .label("the paper's gains")
                .legend(|(x, y)| Cross::new((x + 9, y), 6, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(|e| err(&e))
    }
}

/// A picture of the study.
pub(crate) trait Drawing {
    /// Its size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws it on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        data: &Realistic,
        name: &str,
    ) -> Result<(), Error>;
}

/// Writes `picture` of `data` as `{stem}.svg` and `{stem}.png` into `dir`, each atomically.
pub(crate) fn save(
    picture: &impl Drawing,
    dir: &Path,
    stem: &str,
    data: &Realistic,
) -> Result<(), Error> {
    register_font()?;
    let size = picture.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        picture.draw(&root, data, stem)?;
        root.present().map_err(|e| plot_err(stem, &e))?;
    }
    output::write_bytes(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    output::replace_with(&dir.join(format!("{stem}.png")), |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        picture.draw(&root, data, stem)?;
        root.present().map_err(|e| plot_err(stem, &e))
    })
}
