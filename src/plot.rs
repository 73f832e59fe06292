//! A picture of the plan like the paper's Fig. 2: the top view with the footprints, DCM,
//! VRP, eCMP and reference; beneath it the heights over time; then ω and ω̇.

use dcm_planner::Trajectory;
use dcm_planner::plan::Plan;
use plotters::prelude::*;

const WIDTH: u32 = 1000;
const HEIGHTS: (u32, u32, u32) = (520, 300, 280);

fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let span = (hi - lo).max(1e-3);
    (lo - pad * span)..(hi + pad * span)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Renders the plot of `trajectory` planned for `plan` as SVG text.
pub fn svg(plan: &Plan, trajectory: &Trajectory) -> Result<String, String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (WIDTH, HEIGHTS.0 + HEIGHTS.1 + HEIGHTS.2))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, rest) = root.split_vertically(HEIGHTS.0);
        let (middle, bottom) = rest.split_vertically(HEIGHTS.1);
        top_view(&top, plan, trajectory).map_err(|e| e.to_string())?;
        heights(&middle, trajectory).map_err(|e| e.to_string())?;
        frequency(&bottom, plan, trajectory).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn top_view(area: &Area, plan: &Plan, t: &Trajectory) -> DrawResult {
    let feet: Vec<(String, Vec<[f64; 3]>)> = plan
        .contacts()
        .map(|(name, c)| (name.to_string(), c.sole_corners(&plan.sole)))
        .collect();
    let xs = feet
        .iter()
        .flat_map(|(_, c)| c.iter().map(|p| p[0]))
        .chain(t.nodes.iter().map(|n| n.dcm[0]));
    let ys = feet
        .iter()
        .flat_map(|(_, c)| c.iter().map(|p| p[1]))
        .chain(t.nodes.iter().map(|n| n.dcm[1]));
    let (mut xr, mut yr) = (range(xs, 0.08), range(ys, 0.15));
    // Equal scales on both axes so the footprints keep their shape.
    let plot_w = f64::from(WIDTH - 110);
    let plot_h = f64::from(HEIGHTS.0 - 90);
    let per_px = ((xr.end - xr.start) / plot_w).max((yr.end - yr.start) / plot_h);
    let (cx, cy) = ((xr.start + xr.end) / 2.0, (yr.start + yr.end) / 2.0);
    xr = (cx - per_px * plot_w / 2.0)..(cx + per_px * plot_w / 2.0);
    yr = (cy - per_px * plot_h / 2.0)..(cy + per_px * plot_h / 2.0);

    let mut chart = ChartBuilder::on(area)
        .caption(
            "Top view: footprints, DCM, VRP and eCMP",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .light_line_style(WHITE.mix(0.0))
        .draw()?;

    let left = RGBColor(60, 120, 200);
    let right = RGBColor(200, 90, 60);
    let mut labelled: Vec<&str> = Vec::new();
    for (name, corners) in &feet {
        let color = if name == "left" { left } else { right };
        let mut poly: Vec<(f64, f64)> = corners.iter().map(|p| (p[0], p[1])).collect();
        poly.push(poly[0]);
        let series = chart.draw_series(std::iter::once(Polygon::new(
            poly.clone(),
            color.mix(0.12).filled(),
        )))?;
        // One legend entry per foot, on its first footprint.
        if !labelled.contains(&name.as_str()) {
            labelled.push(name);
            series.label(format!("{name} foot")).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.mix(0.3).filled())
            });
        }
        chart.draw_series(std::iter::once(PathElement::new(
            poly,
            color.stroke_width(1),
        )))?;
    }
    let line = |f: &dyn Fn(&dcm_planner::TrajectoryNode) -> (f64, f64)| {
        t.nodes.iter().map(f).collect::<Vec<_>>()
    };
    chart
        .draw_series(LineSeries::new(
            line(&|n| (n.dcm_ref[0], n.dcm_ref[1])),
            BLACK.mix(0.5).stroke_width(1),
        ))?
        .label("DCM reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.5)));
    chart
        .draw_series(LineSeries::new(
            line(&|n| (n.dcm[0], n.dcm[1])),
            BLUE.stroke_width(2),
        ))?
        .label("DCM")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLUE.stroke_width(2)));
    let green = RGBColor(20, 150, 60);
    chart
        .draw_series(LineSeries::new(
            line(&|n| (n.vrp[0], n.vrp[1])),
            green.stroke_width(2),
        ))?
        .label("VRP")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], green.stroke_width(2)));
    chart
        .draw_series(
            t.nodes
                .iter()
                .map(|n| Circle::new((n.ecmp[0], n.ecmp[1]), 3, MAGENTA.filled())),
        )?
        .label("eCMP (ZMP)")
        .legend(|(x, y)| Circle::new((x + 8, y), 3, MAGENTA.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}

/// A value of a node to draw over time.
type Series = (
    &'static str,
    RGBColor,
    fn(&dcm_planner::TrajectoryNode) -> f64,
);

fn heights(area: &Area, t: &Trajectory) -> DrawResult {
    let series: [Series; 4] = [
        ("DCM z", RGBColor(0, 0, 255), |n| n.dcm[2]),
        ("VRP z", RGBColor(20, 150, 60), |n| n.vrp[2]),
        ("eCMP z", RGBColor(200, 0, 200), |n| n.ecmp[2]),
        ("CoM z", RGBColor(230, 140, 0), |n| n.com[2]),
    ];
    over_time(area, t, "Heights", "z [m]", &series, &[])
}

fn frequency(area: &Area, plan: &Plan, t: &Trajectory) -> DrawResult {
    let series: [Series; 2] = [
        ("ω", RGBColor(0, 0, 255), |n| n.omega),
        ("ω̇", RGBColor(220, 0, 0), |n| n.omega_dot),
    ];
    over_time(
        area,
        t,
        "Pendulum frequency ω and its rate ω̇",
        "ω [1/s], ω̇ [1/s²]",
        &series,
        &plan
            .limits
            .omega
            .map(|[lo, hi]| vec![("ω min", lo), ("ω max", hi)])
            .unwrap_or_default(),
    )
}

/// A time chart of `series` with a legend, and `bounds` drawn as grey horizontal lines.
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
        .flat_map(|n| series.iter().map(move |(_, _, f)| f(n)))
        .chain(bounds.iter().map(|(_, v)| *v));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(times, range(values, 0.08))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_label)
        .draw()?;
    let (t0, t1) = (t.nodes[0].t, t.nodes[t.nodes.len() - 1].t);
    for &(name, value) in bounds {
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(LineSeries::new(
                [(t0, value), (t1, value)],
                grey.stroke_width(1),
            ))?
            .label(format!("{name} {value}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], grey.stroke_width(1))
            });
    }
    for &(name, color, f) in series {
        chart
            .draw_series(LineSeries::new(
                t.nodes.iter().map(|n| (n.t, f(n))),
                color.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .position(SeriesLabelPosition::MiddleRight)
        .draw()?;
    Ok(())
}
