//! Figures with plotters: stacked line-chart panels, written as PNG and SVG.

use anyhow::{Context, Result, anyhow};
use hri_output::RunOutputs;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous (measured quantities: the actual `x`, forces).
    Solid,
    /// Long dashes (the plan `x_d`).
    Dashed,
    /// Short dashes (the reference model's `x_m`).
    Dotted,
}

/// One line of a panel.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Colour.
    pub color: RGBColor,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// How the line is drawn.
    pub stroke: Stroke,
}

/// One chart of a figure.
pub struct Panel<'a> {
    /// Chart caption.
    pub title: String,
    /// X-axis label with unit.
    pub x_label: &'a str,
    /// Y-axis label with unit.
    pub y_label: &'a str,
    /// The lines.
    pub series: Vec<Series<'a>>,
    /// Equal scaling of both axes (for paths in the plane).
    pub equal_axes: bool,
}

/// The same panel from `t0` on (the start-up transient sets the scale of the whole run, so the
/// settled behaviour gets a panel of its own).
pub fn after(p: &Panel<'static>, t0: f64) -> Panel<'static> {
    Panel {
        title: format!("{}, after t = {t0} s", p.title),
        x_label: p.x_label,
        y_label: p.y_label,
        series: p
            .series
            .iter()
            .map(|s| Series {
                label: s.label,
                color: s.color,
                points: s.points.iter().copied().filter(|&(t, _)| t >= t0).collect(),
                stroke: s.stroke,
            })
            .collect(),
        equal_axes: p.equal_axes,
    }
}

pub const BLACK_: RGBColor = RGBColor(0, 0, 0);
pub const RED_: RGBColor = RGBColor(200, 30, 30);
pub const BLUE_: RGBColor = RGBColor(30, 70, 200);
pub const GREEN_: RGBColor = RGBColor(20, 140, 60);
pub const ORANGE_: RGBColor = RGBColor(230, 120, 0);
pub const PURPLE_: RGBColor = RGBColor(120, 40, 160);

static FONTS: Once = Once::new();

fn register_fonts() {
    FONTS.call_once(|| {
        // plotters' ab_glyph backend has no system fonts: register the embedded DejaVu Sans.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

fn bounds(panel: &Panel) -> (f64, f64, f64, f64) {
    let mut xmin = f64::INFINITY;
    let mut xmax = f64::NEG_INFINITY;
    let mut ymin = f64::INFINITY;
    let mut ymax = f64::NEG_INFINITY;
    for s in &panel.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xmin = xmin.min(x);
                xmax = xmax.max(x);
                ymin = ymin.min(y);
                ymax = ymax.max(y);
            }
        }
    }
    if !xmin.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = (hi - lo).abs().max(1e-9 * hi.abs().max(1.0)).max(1e-12);
        (lo - 0.05 * d, hi + 0.05 * d)
    };
    let (xmin, xmax) = if panel.equal_axes {
        pad(xmin, xmax)
    } else {
        (xmin, xmax.max(xmin + 1e-12))
    };
    let (ymin, ymax) = pad(ymin, ymax);
    if panel.equal_axes {
        let cx = 0.5 * (xmin + xmax);
        let cy = 0.5 * (ymin + ymax);
        let h = 0.5 * (xmax - xmin).max(ymax - ymin);
        return (cx - h, cx + h, cy - h, cy + h);
    }
    (xmin, xmax, ymin, ymax)
}

/// Tick labels for an axis spanning `range`: as many decimals as a tenth of the range needs,
/// and never a "-0".
fn tick_format(range: f64) -> impl Fn(&f64) -> String {
    let step = (range / 10.0).abs().max(1e-300);
    let decimals = (-step.log10()).ceil().clamp(0.0, 9.0) as usize;
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        match s.strip_prefix('-') {
            Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => s,
        }
    }
}

/// Width of the legend beside each chart (px at scale 1).
const LEGEND_W: f64 = 170.0;

/// The PNG is drawn at this many times its size and averaged down: anti-aliased lines and text.
const SUPERSAMPLE: u32 = 2;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    k: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * k).round() as i32;
    let (w, _) = area.dim_in_pixel();
    // The legend stands beside the chart, never on the data.
    let (chart_area, legend_area) = area.split_horizontally(w as i32 - px(LEGEND_W));
    let (xmin, xmax, ymin, ymax) = bounds(panel);
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&panel.title, ("sans-serif", px(20.0)))
        .margin_top(px(10.0))
        .margin_bottom(px(6.0))
        .margin_left(px(8.0))
        // Room for the last tick label of the x axis.
        .margin_right(px(28.0))
        .x_label_area_size(px(44.0))
        .y_label_area_size(px(72.0))
        .build_cartesian_2d(xmin..xmax, ymin..ymax)
        .map_err(|e| anyhow!("chart: {e}"))?;
    let x_fmt = tick_format(xmax - xmin);
    let y_fmt = tick_format(ymax - ymin);
    chart
        .configure_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(panel.x_label)
        .y_desc(panel.y_label)
        .label_style(("sans-serif", px(14.0)))
        .axis_desc_style(("sans-serif", px(15.0)))
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(px(1.0).max(1) as u32))
        .light_line_style(RGBColor(240, 240, 240).stroke_width(px(1.0).max(1) as u32))
        .axis_style(BLACK.stroke_width(px(1.0).max(1) as u32))
        .draw()
        .map_err(|e| anyhow!("mesh: {e}"))?;
    let width = px(1.2).max(1) as u32;
    for s in &panel.series {
        let style = ShapeStyle::from(&s.color).stroke_width(width);
        let points = s.points.iter().copied();
        match s.stroke {
            Stroke::Solid => chart
                .draw_series(LineSeries::new(points, style))
                .map(|_| ()),
            Stroke::Dashed => chart
                .draw_series(DashedLineSeries::new(points, px(9.0), px(5.0), style))
                .map(|_| ()),
            Stroke::Dotted => chart
                .draw_series(DashedLineSeries::new(points, px(3.0), px(3.0), style))
                .map(|_| ()),
        }
        .map_err(|e| anyhow!("series: {e}"))?;
    }
    draw_legend(&legend_area, panel, k)
}

/// The legend beside a chart: a sample of each line's stroke and its label.
fn draw_legend<DB: DrawingBackend>(
    legend_area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    k: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * k).round() as i32;
    let font = ("sans-serif", px(14.0)).into_font().color(&BLACK);
    for (i, s) in panel.series.iter().enumerate() {
        let y = px(48.0 + 22.0 * i as f64);
        let (x0, x1) = (px(6.0), px(36.0));
        let style = ShapeStyle::from(&s.color).stroke_width(px(2.0).max(1) as u32);
        let dash = match s.stroke {
            Stroke::Solid => None,
            Stroke::Dashed => Some((9.0, 5.0)),
            Stroke::Dotted => Some((3.0, 3.0)),
        };
        match dash {
            None => legend_area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], style))
                .map_err(|e| anyhow!("legend: {e}"))?,
            Some((on, off)) => {
                let mut x = x0;
                while x < x1 {
                    let end = (x + px(on)).min(x1);
                    legend_area
                        .draw(&PathElement::new(vec![(x, y), (end, y)], style))
                        .map_err(|e| anyhow!("legend: {e}"))?;
                    x = end + px(off);
                }
            }
        }
        legend_area
            .draw(&Text::new(s.label, (px(44.0), y - px(8.0)), font.clone()))
            .map_err(|e| anyhow!("legend: {e}"))?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    k: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("fill: {e}"))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p, k)?;
    }
    root.present().map_err(|e| anyhow!("present: {e}"))?;
    Ok(())
}

/// Write `stem.png` and `stem.svg` with the panels stacked vertically, as outputs of the run.
pub fn figure(outputs: &RunOutputs, stem: &str, panels: &[Panel]) -> Result<()> {
    register_fonts();
    let height = 380 * panels.len() as u32;
    let (w, h) = if panels.len() == 1 && panels[0].equal_axes {
        (720 + LEGEND_W as u32, 720)
    } else if panels.iter().all(|p| p.equal_axes) {
        // Projections of a path, one above the other, each square.
        (520 + LEGEND_W as u32, 520 * panels.len() as u32)
    } else {
        (1000 + LEGEND_W as u32, height)
    };
    let png = format!("{stem}.png");
    let svg = format!("{stem}.svg");
    // The PNG: drawn at SUPERSAMPLE times the size, then averaged down.
    let (bw, bh) = (w * SUPERSAMPLE, h * SUPERSAMPLE);
    let mut big = vec![255u8; (bw * bh * 3) as usize];
    draw_all(
        BitMapBackend::with_buffer(&mut big, (bw, bh)).into_drawing_area(),
        panels,
        f64::from(SUPERSAMPLE),
    )
    .with_context(|| format!("drawing {png}"))?;
    let big = image::RgbImage::from_raw(bw, bh, big).context("the bitmap buffer")?;
    let small = image::imageops::resize(&big, w, h, image::imageops::FilterType::Triangle);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image::DynamicImage::ImageRgb8(small)
        .write_to(&mut bytes, image::ImageOutputFormat::Png)
        .with_context(|| format!("encoding {png}"))?;
    outputs.write(&png, |wr| wr.write_all(bytes.get_ref()))?;
    let mut text = String::new();
    draw_all(
        SVGBackend::with_string(&mut text, (w, h)).into_drawing_area(),
        panels,
        1.0,
    )
    .with_context(|| format!("drawing {svg}"))?;
    outputs.write(&svg, |wr| wr.write_all(text.as_bytes()))?;
    Ok(())
}
