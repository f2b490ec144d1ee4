//! Figures with plotters: stacked line-chart panels, written as PNG and SVG.

use anyhow::{Context, Result, anyhow};
use hri_output::RunOutputs;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// One line of a panel.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Colour.
    pub color: RGBColor,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Dashed line.
    pub dashed: bool,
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

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (xmin, xmax, ymin, ymax) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(xmin..xmax, ymin..ymax)
        .map_err(|e| anyhow!("chart: {e}"))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label)
        .y_desc(panel.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| anyhow!("mesh: {e}"))?;
    for s in &panel.series {
        let color = s.color;
        let style = ShapeStyle::from(&color).stroke_width(2);
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
                .map_err(|e| anyhow!("series: {e}"))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(|e| anyhow!("series: {e}"))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| anyhow!("legend: {e}"))?;
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("fill: {e}"))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| anyhow!("present: {e}"))?;
    Ok(())
}

/// Write `stem.png` and `stem.svg` with the panels stacked vertically, as outputs of the run.
pub fn figure(outputs: &RunOutputs, stem: &str, panels: &[Panel]) -> Result<()> {
    register_fonts();
    let height = 380 * panels.len() as u32;
    let size = if panels.len() == 1 && panels[0].equal_axes {
        (720, 720)
    } else {
        (1000, height)
    };
    let png = format!("{stem}.png");
    let svg = format!("{stem}.svg");
    // The bitmap encoder writes to a path (it picks the format by the extension, which the
    // temporary file keeps); the SVG is drawn into a string.
    outputs.write_via(&png, |tmp| {
        draw_all(BitMapBackend::new(tmp, size).into_drawing_area(), panels)
            .map_err(|e| std::io::Error::other(Box::<dyn std::error::Error + Send + Sync>::from(e)))
    })?;
    let mut text = String::new();
    draw_all(
        SVGBackend::with_string(&mut text, size).into_drawing_area(),
        panels,
    )
    .with_context(|| format!("drawing {svg}"))?;
    outputs.write(&svg, |w| w.write_all(text.as_bytes()))?;
    Ok(())
}
