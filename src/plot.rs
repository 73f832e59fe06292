//! A picture of the plan like the paper's Fig. 2: the top view with the footprints (one
//! colour per foot, numbered in the order they are set down), DCM, VRP, eCMP and reference;
//! beneath it, over time, the CoM and DCM heights, the VRP and eCMP heights, ω (with its
//! bounds), ω̇ and the feet's heights. The swing feet's paths are drawn in the top view, in
//! their foot's colour. Inputs held over an interval (VRP, eCMP, ω̇) are drawn as steps; every
//! chart is scaled to its data; legends stand beside the charts, off the data.

use dcm_planner::plan::Plan;
use dcm_planner::{Trajectory, TrajectoryNode};
use plotters::prelude::*;

const WIDTH: u32 = 1100;
/// Top view, then the five time charts.
const HEIGHTS: [u32; 6] = [560, 240, 240, 240, 240, 240];
/// The feet are drawn from samples this many per second.
const FEET_RATE: f64 = 200.0;
/// Room right of each chart for its legend.
const LEGEND_WIDTH: u32 = 190;

/// Colours for the feet, in the plan's order, repeating after eight.
const FEET: [RGBColor; 8] = [
    RGBColor(60, 120, 200),
    RGBColor(200, 90, 60),
    RGBColor(60, 160, 90),
    RGBColor(150, 80, 180),
    RGBColor(200, 160, 40),
    RGBColor(40, 170, 180),
    RGBColor(180, 60, 120),
    RGBColor(110, 110, 110),
];

fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    // A flat series still gets a readable axis around its value.
    let span = (hi - lo).max(1e-6 * lo.abs().max(1.0));
    (lo - pad * span)..(hi + pad * span)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Ranges for a top view with equal scales on both axes, so that footprints keep their shape.
fn equal_scales(
    xs: impl Iterator<Item = f64>,
    ys: impl Iterator<Item = f64>,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (xr, yr) = (range(xs, 0.08), range(ys, 0.15));
    let plot_w = f64::from(WIDTH - LEGEND_WIDTH - 90);
    let plot_h = f64::from(HEIGHTS[0] - 90);
    let per_px = ((xr.end - xr.start) / plot_w).max((yr.end - yr.start) / plot_h);
    let (cx, cy) = ((xr.start + xr.end) / 2.0, (yr.start + yr.end) / 2.0);
    (
        (cx - per_px * plot_w / 2.0)..(cx + per_px * plot_w / 2.0),
        (cy - per_px * plot_h / 2.0)..(cy + per_px * plot_h / 2.0),
    )
}
/// What drawing gives: `T`, or plotters' error.
type Drawn<T> = Result<T, Box<dyn std::error::Error>>;
type DrawResult = Drawn<()>;

/// A legend entry: its text, colour and mark.
type LegendEntry = (String, RGBColor, Mark);

/// A top view's chart: x and y in metres at equal scales.
type TopChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The top view's chart over the ranges of `xs` and `ys`, with its caption and mesh.
fn top_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    xs: impl Iterator<Item = f64>,
    ys: impl Iterator<Item = f64>,
) -> Drawn<TopChart<'a, 'b>> {
    let (xr, yr) = equal_scales(xs, ys);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    Ok(chart)
}

/// The closed outline of a sole's corners in the top view.
fn outline(corners: &[[f64; 3]]) -> Vec<(f64, f64)> {
    let mut poly: Vec<(f64, f64)> = corners.iter().map(|p| (p[0], p[1])).collect();
    poly.push(poly[0]);
    poly
}

/// A footprint: filled lightly in its foot's colour, outlined in it.
fn draw_footprint(chart: &mut TopChart, corners: &[[f64; 3]], color: RGBColor) -> DrawResult {
    let poly = outline(corners);
    chart.draw_series(std::iter::once(Polygon::new(
        poly.clone(),
        color.mix(0.15).filled(),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        poly,
        color.stroke_width(1),
    )))?;
    Ok(())
}

/// One legend entry per foot, in its colour.
fn feet_entries(plan: &Plan) -> Vec<LegendEntry> {
    plan.feet
        .iter()
        .enumerate()
        .map(|(i, f)| (f.name.clone(), FEET[i % FEET.len()], Mark::Patch))
        .collect()
}

/// Renders the plot of `trajectory` planned for `plan` as SVG text.
pub fn svg(plan: &Plan, trajectory: &Trajectory) -> Result<String, String> {
    let mut out = String::new();
    {
        let total: u32 = HEIGHTS.iter().sum();
        let root = SVGBackend::with_string(&mut out, (WIDTH, total)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut rest = root;
        let mut areas = Vec::new();
        for h in &HEIGHTS[..HEIGHTS.len() - 1] {
            let (a, b) = rest.split_vertically(*h);
            areas.push(a);
            rest = b;
        }
        areas.push(rest);
        let t = trajectory;
        let draw = || -> DrawResult {
            top_view(&areas[0], plan, t)?;
            let line = |name, color, f: fn(&TrajectoryNode) -> f64| Series {
                name,
                color,
                f,
                held: false,
            };
            let step = |name, color, f: fn(&TrajectoryNode) -> f64| Series {
                name,
                color,
                f,
                held: true,
            };
            over_time(
                &areas[1],
                t,
                "CoM and DCM heights",
                "z [m]",
                &[
                    line("DCM z", RGBColor(0, 0, 255), |n| n.dcm[2]),
                    line("CoM z", RGBColor(230, 140, 0), |n| n.com[2]),
                ],
                &[],
            )?;
            over_time(
                &areas[2],
                t,
                "VRP and eCMP heights (held over each interval)",
                "z [m]",
                &[
                    step("VRP z", RGBColor(20, 150, 60), |n| n.vrp[2]),
                    step("eCMP z", RGBColor(200, 0, 200), |n| n.ecmp[2]),
                ],
                &[],
            )?;
            let bounds = plan
                .limits
                .omega
                .map(|[lo, hi]| vec![("ω min", lo), ("ω max", hi)])
                .unwrap_or_default();
            over_time(
                &areas[3],
                t,
                "Pendulum frequency ω",
                "ω [1/s]",
                &[line("ω", RGBColor(0, 0, 255), |n| n.omega)],
                &bounds,
            )?;
            over_time(
                &areas[4],
                t,
                "Its rate ω̇ (held over each interval)",
                "ω̇ [1/s²]",
                &[step("ω̇", RGBColor(220, 0, 0), |n| n.omega_dot)],
                &[],
            )?;
            feet_heights(&areas[5], plan, t)?;
            Ok(())
        };
        draw().map_err(|e| e.to_string())?;
        areas[0].present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn top_view(area: &Area, plan: &Plan, t: &Trajectory) -> DrawResult {
    // Every footprint with its foot's index, numbered in the order the feet are set down.
    let mut prints: Vec<(usize, f64, Vec<[f64; 3]>)> = Vec::new();
    for (i, foot) in plan.feet.iter().enumerate() {
        let sole = foot.sole.as_ref().unwrap_or(&plan.sole);
        for c in &foot.contacts {
            prints.push((i, c.activation, c.sole_corners(sole)));
        }
    }
    prints.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let xs = prints
        .iter()
        .flat_map(|(_, _, c)| c.iter().map(|p| p[0]))
        .chain(t.nodes.iter().flat_map(|n| [n.dcm[0], n.ecmp[0]]));
    let ys = prints
        .iter()
        .flat_map(|(_, _, c)| c.iter().map(|p| p[1]))
        .chain(t.nodes.iter().flat_map(|n| [n.dcm[1], n.ecmp[1]]));
    let mut chart = top_chart(
        area,
        "Top view: footprints (numbered in order), DCM, VRP and eCMP",
        xs,
        ys,
    )?;
    let mut entries = feet_entries(plan);
    for (number, (foot, _, corners)) in prints.iter().enumerate() {
        let color = FEET[foot % FEET.len()];
        draw_footprint(&mut chart, corners, color)?;
        let n = corners.len() as f64;
        let centre = (
            corners.iter().map(|p| p[0]).sum::<f64>() / n,
            corners.iter().map(|p| p[1]).sum::<f64>() / n,
        );
        chart.draw_series(std::iter::once(Text::new(
            format!("{}", number + 1),
            centre,
            ("sans-serif", 13).into_font().color(&color.mix(0.9)),
        )))?;
    }
    // Each swing's path, in its foot's colour.
    for f in 0..t.foot_count() {
        let color = FEET[f % FEET.len()];
        for swing in swing_paths(t, f) {
            let path = swing.iter().map(|(_, s)| (s.position[0], s.position[1]));
            chart.draw_series(LineSeries::new(path, color.stroke_width(1)))?;
        }
    }
    let line =
        |f: &dyn Fn(&TrajectoryNode) -> (f64, f64)| t.nodes.iter().map(f).collect::<Vec<_>>();
    let grey = RGBColor(128, 128, 128);
    let green = RGBColor(20, 150, 60);
    let blue = RGBColor(0, 0, 255);
    let magenta = RGBColor(255, 0, 255);
    chart.draw_series(LineSeries::new(
        line(&|n| (n.dcm_ref[0], n.dcm_ref[1])),
        grey.stroke_width(1),
    ))?;
    chart.draw_series(LineSeries::new(
        line(&|n| (n.dcm[0], n.dcm[1])),
        blue.stroke_width(2),
    ))?;
    // The VRP is held over each interval: it jumps at the nodes.
    chart.draw_series(LineSeries::new(
        line(&|n| (n.vrp[0], n.vrp[1])),
        green.stroke_width(2),
    ))?;
    chart.draw_series(
        t.nodes
            .iter()
            .map(|n| Circle::new((n.ecmp[0], n.ecmp[1]), 3, magenta.filled())),
    )?;
    entries.extend([
        ("DCM reference".to_string(), grey, Mark::Line(1)),
        ("DCM".to_string(), blue, Mark::Line(2)),
        ("VRP".to_string(), green, Mark::Line(2)),
        ("eCMP (ZMP)".to_string(), magenta, Mark::Dot),
    ]);
    legend(area, &entries)
}

/// Foot `foot`'s swings, each its states from lift-off to touchdown, at [`FEET_RATE`] (and at
/// both ends).
fn swing_paths(t: &Trajectory, foot: usize) -> Vec<Vec<(f64, dcm_planner::FootState)>> {
    let (t0, t1) = (t.nodes[0].t, t.nodes[t.nodes.len() - 1].t);
    let n = ((t1 - t0) * FEET_RATE).ceil().max(1.0) as usize;
    let mut swings: Vec<Vec<(f64, dcm_planner::FootState)>> = Vec::new();
    let mut last: Option<(f64, dcm_planner::FootState)> = None;
    for j in 0..=n {
        let time = (t0 + j as f64 / FEET_RATE).min(t1);
        let s = t.foot_at(foot, time);
        match (&last, s.in_contact) {
            // Lift-off: the swing starts from the contact's last instant.
            (Some(before), false) if before.1.in_contact => swings.push(vec![*before, (time, s)]),
            (_, false) => match swings.last_mut() {
                Some(swing) => swing.push((time, s)),
                None => swings.push(vec![(time, s)]),
            },
            // Touchdown: the swing ends on the contact.
            (Some(before), true) if !before.1.in_contact => {
                if let Some(swing) = swings.last_mut() {
                    swing.push((time, s));
                }
            }
            _ => {}
        }
        last = Some((time, s));
    }
    swings
}

/// Every foot's height over time, in its foot's colour (sampled at [`FEET_RATE`]).
fn feet_heights(area: &Area, plan: &Plan, t: &Trajectory) -> DrawResult {
    let (t0, t1) = (t.nodes[0].t, t.nodes[t.nodes.len() - 1].t);
    let n = ((t1 - t0) * FEET_RATE).ceil().max(1.0) as usize;
    let times: Vec<f64> = (0..=n)
        .map(|j| (t0 + j as f64 / FEET_RATE).min(t1))
        .collect();
    let heights: Vec<Vec<(f64, f64)>> = (0..t.foot_count())
        .map(|f| {
            times
                .iter()
                .map(|&time| (time, t.foot_at(f, time).position[2]))
                .collect()
        })
        .collect();
    let y_range = range(heights.iter().flatten().map(|p| p.1), 0.08);
    let digits = (2.0 - (y_range.end - y_range.start).log10())
        .ceil()
        .clamp(1.0, 12.0) as usize;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "Feet heights (swings {} m above the higher contact, apex at {} of the swing)",
                plan.swing.height, plan.swing.apex
            ),
            ("sans-serif", 17),
        )
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(32)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, y_range)?;
    let label = move |v: &f64| format!("{v:.digits$}");
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("z [m]")
        .y_label_formatter(&label)
        .draw()?;
    for (f, points) in heights.into_iter().enumerate() {
        let color = FEET[f % FEET.len()];
        chart.draw_series(LineSeries::new(points, color.stroke_width(2)))?;
    }
    let entries: Vec<LegendEntry> = feet_entries(plan)
        .into_iter()
        .map(|(name, color, _)| (name, color, Mark::Line(2)))
        .collect();
    legend(area, &entries)
}

/// How a legend entry is marked.
#[derive(Clone, Copy)]
enum Mark {
    Line(u32),
    Patch,
    Dot,
}

/// The legend, drawn in the margin right of the chart (plotters' own legend stays inside
/// the plotting area, over the data).
fn legend(area: &Area, entries: &[LegendEntry]) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let x = w as i32 - LEGEND_WIDTH as i32 + 16;
    for (i, (name, color, mark)) in entries.iter().enumerate() {
        let y = 44 + 20 * i as i32;
        match mark {
            Mark::Line(width) => area.draw(&PathElement::new(
                vec![(x, y), (x + 22, y)],
                color.stroke_width(*width),
            ))?,
            Mark::Patch => area.draw(&Rectangle::new(
                [(x, y - 6), (x + 22, y + 6)],
                color.mix(0.4).filled(),
            ))?,
            Mark::Dot => area.draw(&Circle::new((x + 11, y), 4, color.filled()))?,
        }
        area.draw(&Text::new(
            name.clone(),
            (x + 30, y - 7),
            ("sans-serif", 14),
        ))?;
    }
    Ok(())
}

/// A value of a node to draw over time; `held` values are constant over `[t_k, t_{k+1})`.
struct Series {
    name: &'static str,
    color: RGBColor,
    f: fn(&TrajectoryNode) -> f64,
    held: bool,
}

/// A time chart of `series`, and `bounds` drawn as grey horizontal lines.
fn over_time(
    area: &Area,
    t: &Trajectory,
    caption: &str,
    y_label: &str,
    series: &[Series],
    bounds: &[(&str, f64)],
) -> DrawResult {
    let times = range(t.nodes.iter().map(|n| n.t), 0.0);
    let values = t
        .nodes
        .iter()
        .flat_map(|n| series.iter().map(move |s| (s.f)(n)))
        .chain(bounds.iter().map(|(_, v)| *v));
    let y_range = range(values, 0.08);
    // Enough digits that neighbouring ticks differ, however narrow the range.
    let digits = (2.0 - (y_range.end - y_range.start).log10())
        .ceil()
        .clamp(1.0, 12.0) as usize;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 17))
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(32)
        .y_label_area_size(90)
        .build_cartesian_2d(times, y_range)?;
    let label = move |v: &f64| format!("{v:.digits$}");
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_label)
        .y_label_formatter(&label)
        .draw()?;
    let (t0, t1) = (t.nodes[0].t, t.nodes[t.nodes.len() - 1].t);
    let mut entries = Vec::new();
    for &(name, value) in bounds {
        let grey = RGBColor(120, 120, 120);
        chart.draw_series(LineSeries::new(
            [(t0, value), (t1, value)],
            grey.stroke_width(1),
        ))?;
        entries.push((format!("{name} {value}"), grey, Mark::Line(1)));
    }
    for s in series {
        let points: Vec<(f64, f64)> = if s.held {
            t.nodes
                .windows(2)
                .flat_map(|w| [(w[0].t, (s.f)(&w[0])), (w[1].t, (s.f)(&w[0]))])
                .collect()
        } else {
            t.nodes.iter().map(|n| (n.t, (s.f)(n))).collect()
        };
        chart.draw_series(LineSeries::new(points, s.color.stroke_width(2)))?;
        entries.push((s.name.to_string(), s.color, Mark::Line(2)));
    }
    legend(area, &entries)
}

/// Renders a simulation (`dcm-plan simulate`): the top view with the footprints (planned, and
/// where step adjustment moved one, the landed one outlined), the CoM and
/// the measured DCM, the applied eCMP and, where it had to move into the support, the
/// commanded one; beneath it, over time, the DCM error and `λ`, with the replans as vertical
/// lines; when step timing moved a time, each foot's time on the ground as planned and as
/// landed.
pub fn simulation_svg(
    plan: &Plan,
    sim: &dcm_planner::simulation::Simulation,
    pushes: &[dcm_planner::simulation::Push],
) -> Result<String, String> {
    let retimed = plan.contacts().zip(&sim.footholds).any(|((_, c), f)| {
        (f.activation - c.activation).abs() > 1e-9 || (f.deactivation - c.deactivation).abs() > 1e-9
    });
    let timeline = if retimed { HEIGHTS[1] } else { 0 };
    let mut out = String::new();
    {
        let root =
            SVGBackend::with_string(&mut out, (WIDTH, HEIGHTS[0] + 2 * HEIGHTS[1] + timeline))
                .into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, rest) = root.split_vertically(HEIGHTS[0]);
        let (middle, rest) = rest.split_vertically(HEIGHTS[1]);
        let (bottom, last) = rest.split_vertically(HEIGHTS[1]);
        let draw = || -> DrawResult {
            if retimed {
                contact_timeline(&last, plan, sim, pushes)?;
            }
            simulation_top(&top, plan, sim, pushes)?;
            let replans: Vec<f64> = sim.rows.iter().filter(|r| r.replan).map(|r| r.t).collect();
            let push_times: Vec<f64> = pushes.iter().map(|p| p.t).collect();
            simulation_chart(
                &middle,
                sim,
                "DCM error ‖ξ − ξ_ref‖",
                "error [m]",
                |r| (r.dcm - r.dcm_ref).norm(),
                &replans,
                &push_times,
            )?;
            simulation_chart(
                &bottom,
                sim,
                "Force per unit mass and length λ",
                "λ [1/s²]",
                |r| r.lambda,
                &replans,
                &push_times,
            )?;
            Ok(())
        };
        draw().map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

fn simulation_top(
    area: &Area,
    plan: &Plan,
    sim: &dcm_planner::simulation::Simulation,
    pushes: &[dcm_planner::simulation::Push],
) -> DrawResult {
    let prints: Vec<(usize, Vec<[f64; 3]>)> = plan
        .feet
        .iter()
        .enumerate()
        .flat_map(|(i, f)| {
            let sole = f.sole.as_ref().unwrap_or(&plan.sole);
            f.contacts.iter().map(move |c| (i, c.sole_corners(sole)))
        })
        .collect();
    let landed = landed_footprints(plan, sim);
    let xs = prints
        .iter()
        .chain(&landed)
        .flat_map(|(_, c)| c.iter().map(|p| p[0]))
        .chain(sim.rows.iter().map(|r| r.com.x));
    let ys = prints
        .iter()
        .chain(&landed)
        .flat_map(|(_, c)| c.iter().map(|p| p[1]))
        .chain(sim.rows.iter().map(|r| r.com.y));
    let mut chart = top_chart(
        area,
        "Simulation, top view: CoM, measured DCM, applied and commanded eCMP",
        xs,
        ys,
    )?;
    let mut entries = feet_entries(plan);
    for (foot, corners) in &prints {
        draw_footprint(&mut chart, corners, FEET[foot % FEET.len()])?;
    }
    for (foot, corners) in &landed {
        chart.draw_series(std::iter::once(PathElement::new(
            outline(corners),
            FEET[foot % FEET.len()].stroke_width(3),
        )))?;
    }
    if !landed.is_empty() {
        entries.push((
            "landed (stepped)".to_string(),
            RGBColor(80, 80, 80),
            Mark::Line(3),
        ));
    }
    entries.extend(draw_simulated_motion(&mut chart, sim)?);
    entries.extend(draw_pushes(&mut chart, sim, pushes)?);
    legend(area, &entries)
}

/// Where step adjustment moved a contact: its landed footprint, with its foot.
fn landed_footprints(
    plan: &Plan,
    sim: &dcm_planner::simulation::Simulation,
) -> Vec<(usize, Vec<[f64; 3]>)> {
    plan.contact_ids()
        .into_iter()
        .zip(&sim.footholds)
        // Moved, not merely within the solver's tolerance of where it was written.
        .filter(|(id, f)| {
            let written = plan.contact(*id).position;
            (0..3).any(|i| (f.position[i] - written[i]).abs() > 1e-6)
        })
        .map(|(id, f)| {
            let foot = &plan.feet[id.foot];
            let moved = dcm_planner::plan::Contact {
                position: f.position,
                ..plan.contact(id).clone()
            };
            (
                id.foot,
                moved.sole_corners(foot.sole.as_ref().unwrap_or(&plan.sole)),
            )
        })
        .collect()
}

/// The CoM and measured DCM as lines, the applied eCMP as dots and, where it differs, the
/// commanded one as crosses; their legend entries.
fn draw_simulated_motion(
    chart: &mut TopChart,
    sim: &dcm_planner::simulation::Simulation,
) -> Drawn<Vec<LegendEntry>> {
    let (orange, blue, magenta, red) = (
        RGBColor(230, 140, 0),
        RGBColor(0, 0, 255),
        RGBColor(255, 0, 255),
        RGBColor(220, 0, 0),
    );
    chart.draw_series(LineSeries::new(
        sim.rows.iter().map(|r| (r.com.x, r.com.y)),
        orange.stroke_width(2),
    ))?;
    chart.draw_series(LineSeries::new(
        sim.rows.iter().map(|r| (r.dcm.x, r.dcm.y)),
        blue.stroke_width(1),
    ))?;
    chart.draw_series(
        sim.rows
            .iter()
            .step_by(10)
            .map(|r| Circle::new((r.ecmp.x, r.ecmp.y), 2, magenta.filled())),
    )?;
    chart.draw_series(
        sim.rows
            .iter()
            .step_by(10)
            .filter(|r| (r.ecmp_commanded - r.ecmp).norm() > 1e-4)
            .map(|r| {
                Cross::new(
                    (r.ecmp_commanded.x, r.ecmp_commanded.y),
                    3,
                    red.stroke_width(1),
                )
            }),
    )?;
    Ok(vec![
        ("CoM".to_string(), orange, Mark::Line(2)),
        ("DCM (measured)".to_string(), blue, Mark::Line(1)),
        ("eCMP applied".to_string(), magenta, Mark::Dot),
        ("eCMP commanded".to_string(), red, Mark::Line(1)),
    ])
}

/// Each push as an arrow from the CoM where it struck, 0.2 s of its velocity long; its
/// legend entry.
fn draw_pushes(
    chart: &mut TopChart,
    sim: &dcm_planner::simulation::Simulation,
    pushes: &[dcm_planner::simulation::Push],
) -> Drawn<Vec<LegendEntry>> {
    let black = RGBColor(0, 0, 0);
    for p in pushes {
        if let Some(r) = sim.rows.iter().find(|r| r.t >= p.t - 1e-9) {
            let (a, b) = (
                (r.com.x, r.com.y),
                (r.com.x + 0.2 * p.velocity.x, r.com.y + 0.2 * p.velocity.y),
            );
            chart.draw_series(std::iter::once(PathElement::new(
                vec![a, b],
                black.stroke_width(3),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(b, 4, black.filled())))?;
        }
    }
    Ok(vec![("push (0.2 s)".to_string(), black, Mark::Line(3))])
}

/// Each foot's time on the ground, one row per foot: as planned (filled) and as landed
/// (outlined), the pushes as vertical lines.
fn contact_timeline(
    area: &Area,
    plan: &Plan,
    sim: &dcm_planner::simulation::Simulation,
    pushes: &[dcm_planner::simulation::Push],
) -> DrawResult {
    let times = range(sim.rows.iter().map(|r| r.t), 0.0);
    let feet = plan.feet.len();
    let mut chart = ChartBuilder::on(area)
        .caption("Feet on the ground: planned and landed", ("sans-serif", 17))
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(32)
        .y_label_area_size(90)
        .build_cartesian_2d(times.clone(), -0.5..feet as f64 - 0.5)?;
    let name = |v: &f64| {
        let i = v.round();
        match plan.feet.get(i as usize) {
            Some(f) if (v - i).abs() < 1e-9 && i >= 0.0 => f.name.clone(),
            _ => String::new(),
        }
    };
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_labels(feet)
        .y_label_formatter(&name)
        .disable_y_mesh()
        .draw()?;
    // Only what falls inside the simulated time (a run that fell ends early).
    let span = |on: f64, off: f64| {
        (on < times.end && off > times.start).then(|| (on.max(times.start), off.min(times.end)))
    };
    for (id, f) in plan.contact_ids().into_iter().zip(&sim.footholds) {
        let (c, y, color) = (plan.contact(id), id.foot as f64, FEET[id.foot % FEET.len()]);
        if let Some((on, off)) = span(c.activation, c.deactivation) {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(on, y - 0.3), (off, y + 0.3)],
                color.mix(0.35).filled(),
            )))?;
        }
        if let Some((on, off)) = span(f.activation, f.deactivation) {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(on, y - 0.22), (off, y + 0.22)],
                color.stroke_width(2),
            )))?;
        }
    }
    let black = RGBColor(0, 0, 0);
    for p in pushes.iter().filter(|p| times.contains(&p.t)) {
        chart.draw_series(LineSeries::new(
            [(p.t, -0.5), (p.t, feet as f64 - 0.5)],
            black.stroke_width(2),
        ))?;
    }
    let grey = RGBColor(80, 80, 80);
    legend(
        area,
        &[
            ("planned".to_string(), grey, Mark::Patch),
            ("landed".to_string(), grey, Mark::Line(2)),
            ("pushes".to_string(), black, Mark::Line(2)),
        ],
    )
}

fn simulation_chart(
    area: &Area,
    sim: &dcm_planner::simulation::Simulation,
    caption: &str,
    y_label: &str,
    f: impl Fn(&dcm_planner::simulation::SimulationRow) -> f64,
    replans: &[f64],
    pushes: &[f64],
) -> DrawResult {
    let times = range(sim.rows.iter().map(|r| r.t), 0.0);
    let y = range(sim.rows.iter().map(&f), 0.08);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 17))
        .margin(10)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(32)
        .y_label_area_size(90)
        .build_cartesian_2d(times, y.clone())?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_label)
        .draw()?;
    let grey = RGBColor(170, 170, 170);
    for &t in replans {
        chart.draw_series(LineSeries::new(
            [(t, y.start), (t, y.end)],
            grey.mix(0.5).stroke_width(1),
        ))?;
    }
    let black = RGBColor(0, 0, 0);
    for &t in pushes {
        chart.draw_series(LineSeries::new(
            [(t, y.start), (t, y.end)],
            black.stroke_width(2),
        ))?;
    }
    let blue = RGBColor(0, 0, 255);
    chart.draw_series(LineSeries::new(
        sim.rows.iter().map(|r| (r.t, f(r))),
        blue.stroke_width(2),
    ))?;
    legend(
        area,
        &[
            (y_label.to_string(), blue, Mark::Line(2)),
            ("replans".to_string(), grey, Mark::Line(1)),
            ("pushes".to_string(), black, Mark::Line(2)),
        ],
    )
}
