//! The line plot every figure is made of.

use plotters::prelude::*;

/// The figures' size (pixels).
pub(crate) const SIZE: (u32, u32) = (900, 520);
/// The series' colours, in turn.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// What plotters' drawing can fail with.
pub type Error = Box<dyn std::error::Error>;

/// Line plot of named series over time; `shade` marks time intervals (stance) per series
/// group as a light band under the curves.
pub fn line_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    t: &[f64],
    series: &[(String, &Vec<f64>)],
    shade: &[(f64, f64)],
) -> Result<String, Error> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let (mut lo, mut hi) = series
            .iter()
            .flat_map(|(_, v)| v.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let (lo, hi) = (lo - pad, hi + pad);
        let t_end = t.last().copied().unwrap_or(1.0);
        let t_start = t.first().copied().unwrap_or(0.0).min(0.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t_start..t_end, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for &(a, b) in shade {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, lo), (b, hi)],
                RGBColor(200, 200, 200).mix(0.35).filled(),
            )))?;
        }
        for (i, (name, v)) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(v.iter().copied()),
                    color.stroke_width(2),
                ))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}
