//! The two plots: `time_vs_error.png` and `scaling.png`.

use std::path::Path;

use anyhow::Result;

use super::report::{Report, Row};

/// Writes `time_vs_error.png` and `scaling.png` into `out`.
pub(super) fn plots(r: &Report, out: &Path) -> Result<()> {
    use plotters::prelude::*;
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
    {
        let path = out.join("time_vs_error.png");
        let root = BitMapBackend::new(&path, (1200, 650)).into_drawing_area();
        root.fill(&WHITE)?;
        let (plot, legend) = root.split_horizontally(820);
        let xmax = r.rows.iter().map(|x| x.timing.post_ratio()).fold(1.0f64, f64::max) * 1.1;
        let err = |x: &Row| x.error.max_unambiguous_lsb.max(0.1);
        let ymax = r.rows.iter().map(err).fold(1.0f64, f64::max) * 2.0;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                "run time against error (teapot watercolour 1920×1080)",
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax, (0.1..ymax).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("post passes / copy floor (same run)")
            .y_desc("max error vs f64, unambiguous texels (LSB, log)")
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 1.0), (xmax, 1.0)],
            BLACK.mix(0.4).stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(3.0, 0.1), (3.0, ymax)],
            BLACK.mix(0.4).stroke_width(1),
        )))?;
        for (i, row) in r.rows.iter().enumerate() {
            let p = (row.timing.post_ratio(), err(row));
            let color = if row.pareto { RED } else { BLUE };
            chart.draw_series(std::iter::once(Circle::new(p, 6, color.filled())))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{}", i + 1),
                (p.0 + xmax * 0.008, p.1 * 1.12),
                ("sans-serif", 14),
            )))?;
        }
        legend.draw(&Text::new(
            "red: Pareto front; lines: 1 LSB, 3× floor".to_string(),
            (5, 20),
            ("sans-serif", 14),
        ))?;
        for (i, row) in r.rows.iter().enumerate() {
            legend.draw(&Text::new(
                format!(
                    "{:>2}. {}{} {:.2}×, {:.2} LSB",
                    i + 1,
                    row.key,
                    if row.default { " (default)" } else { "" },
                    row.timing.post_ratio(),
                    row.error.max_unambiguous_lsb
                ),
                (5, 50 + 22 * i as i32),
                ("sans-serif", 13),
            ))?;
        }
        root.present()?;
    }
    {
        let path = out.join("scaling.png");
        let root = BitMapBackend::new(&path, (1200, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(600);
        let colors = [RED, BLUE, GREEN];
        let series: Vec<String> = {
            let mut s: Vec<String> = r.resolution.iter().map(|p| p.series.clone()).collect();
            s.dedup();
            s.sort();
            s.dedup();
            s
        };
        let by_resolution = series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let pts = r
                    .resolution
                    .iter()
                    .filter(|p| &p.series == s)
                    .map(|p| (p.x / 1e6, p.frame_ms))
                    .collect();
                (s.clone(), pts, colors[i % colors.len()])
            })
            .collect();
        line_chart(
            &left,
            "frame time against resolution",
            ("megapixels", "GPU frame ms"),
            by_resolution,
        )?;
        let of = |ms: fn(&super::measure::ScalePoint) -> f64| r.triangles.iter().map(|p| (p.x / 1e3, ms(p))).collect();
        line_chart(
            &right,
            "frame time against triangles (1280×720)",
            ("thousand triangles", "GPU ms"),
            vec![
                ("frame".to_string(), of(|p| p.frame_ms), RED),
                ("geometry pass".to_string(), of(|p| p.geometry_ms), BLUE),
            ],
        )?;
        root.present()?;
    }
    Ok(())
}

/// A labelled series of points in one colour.
type Series = (String, Vec<(f64, f64)>, plotters::style::RGBColor);

/// One line chart on `area`: each series a labelled line with dots, axes from 0 to 1.1× the
/// largest value (at least 1).
fn line_chart<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    (x_desc, y_desc): (&str, &str),
    series: Vec<Series>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let all = || series.iter().flat_map(|s| s.1.iter());
    let xmax = all().map(|p| p.0).fold(1.0f64, f64::max) * 1.1;
    let ymax = all().map(|p| p.1).fold(1.0f64, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
    chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw()?;
    for (label, pts, c) in series {
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
