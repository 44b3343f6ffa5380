//! bench.png: error against render time, log-log, one panel per case and
//! metric, one series per method family.
//!
//! Text is drawn with DejaVu Sans, compiled in (`font/`, Bitstream Vera
//! licence in `font/LICENSE-DejaVu.txt`), so the plot needs no system fonts.

use std::sync::OnceLock;

use anyhow::anyhow;
use arealight_render::SrgbImage;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::measure::Row;
use super::plan::Family;
use super::report::Report;
use super::run::CaseResult;
use super::speedup::Metric;

/// DejaVu Sans 2.37 (Debian's fonts-dejavu-core).
static FONT: &[u8] = include_bytes!("font/DejaVuSans.ttf");

/// The family name the font is registered under.
const FONT_FAMILY: &str = "sans-serif";

/// Width of one case's column of panels, and height of one panel.
const PANEL: (u32, u32) = (600, 430);

/// Height of the title band.
const TITLE_HEIGHT: u32 = 40;

/// Relative errors below this are drawn at it (a log axis has no zero).
const MIN_RELATIVE_ERROR: f64 = 1e-9;

/// Registers the compiled-in font with plotters (once per process).
pub fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("the compiled-in plot font could not be read"))
    }
}

/// The plot of `report`, as 8-bit sRGB pixels (written by the renderer's
/// PNG encoder, [`arealight_render::write_srgb_png`]).
pub fn image(report: &Report) -> anyhow::Result<SrgbImage> {
    register_font()?;
    let columns = report.cases.len().max(1) as u32;
    let (width, height) = (PANEL.0 * columns, 2 * PANEL.1 + TITLE_HEIGHT);
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    draw(report, &mut rgb, (width, height)).map_err(|e| anyhow!("drawing the plot: {e}"))?;
    Ok(SrgbImage { width, height, rgb })
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw(report: &Report, rgb: &mut [u8], size: (u32, u32)) -> DrawResult {
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE)?;
    let title = format!(
        "Error against render time ({}×{}, medians; errors against exact mode)",
        report.plan.width, report.plan.height
    );
    let root = root.titled(&title, (FONT_FAMILY, 22))?;
    let columns = report.cases.len().max(1);
    let panels = root.split_evenly((2, columns));
    for (i, case) in report.cases.iter().enumerate() {
        panel(&panels[i], case, Metric::MaxAbs)?;
        panel(&panels[columns + i], case, Metric::Rmse)?;
    }
    root.present()?;
    Ok(())
}

/// A family's look.
fn style(family: Family) -> RGBColor {
    match family {
        Family::Exact => BLACK,
        Family::Chebyshev => RGBColor(0, 150, 60),
        Family::Points => RGBColor(30, 90, 200),
        Family::MonteCarlo => RGBColor(220, 90, 20),
    }
}

/// (paired time, as the speedups take it; relative error) of a row.
fn coordinates(case: &CaseResult, row: &Row, metric: Metric, peak: f64) -> (f64, f64) {
    (
        row.paired_time_s(case.chebyshev_s()).max(1e-6),
        (metric.of(row) / peak).max(MIN_RELATIVE_ERROR),
    )
}

/// A log range around `values` with a margin factor on each side.
fn range(values: impl Iterator<Item = f64>, margin: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || hi <= 0.0 {
        return 1e-3..1.0;
    }
    lo / margin..hi * margin
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    case: &CaseResult,
    metric: Metric,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let peak = case.peak.max(f64::MIN_POSITIVE);
    let target = match metric {
        Metric::MaxAbs => case.targets.max_abs,
        Metric::Rmse => case.targets.rmse,
    } / peak;
    let shown: Vec<&Row> = case
        .rows
        .iter()
        .filter(|r| r.family != Family::Exact)
        .collect();
    let exact_s = case
        .family_rows(Family::Exact)
        .next()
        .map(|r| r.paired_time_s(case.chebyshev_s()));
    let diffuse_only_s = case.diffuse_only_ratio() * case.chebyshev_s();
    let x = range(
        shown
            .iter()
            .map(|r| coordinates(case, r, metric, peak).0)
            .chain(exact_s)
            .chain([diffuse_only_s]),
        1.6,
    );
    let y = range(
        shown
            .iter()
            .map(|r| coordinates(case, r, metric, peak).1)
            .chain([target]),
        2.5,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} — {} / peak", case.case.name(), metric.label()),
            (FONT_FAMILY, 18),
        )
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x.clone().log_scale(), y.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("render time [s] (each row scaled by the Chebyshev renders timed with it)")
        .y_desc(format!("{} / peak", metric.label()))
        .x_label_formatter(&|v| significant(*v))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_labels(8)
        .max_light_lines(1)
        .label_style((FONT_FAMILY, 13))
        .draw()?;
    // The equal-quality target.
    let (a, b) = ((x.start, target), (x.end, target));
    dashed_line(
        &mut chart,
        [a, b],
        (8, 5),
        BLACK.mix(0.6),
        "equal-quality target",
    )?;
    // The reference's own time: exact mode has no error to plot.
    if let Some(t) = exact_s {
        let ends = [(t, y.start), (t, y.end)];
        dashed_line(
            &mut chart,
            ends,
            (3, 4),
            BLACK.to_rgba(),
            "exact mode's time (the reference)",
        )?;
    }
    // What D alone costs: no analytic render can be faster.
    let (t, grey) = (diffuse_only_s, RGBColor(120, 120, 120).to_rgba());
    let label = "Lambert's D alone (S not computed)";
    dashed_line(&mut chart, [(t, y.start), (t, y.end)], (2, 3), grey, label)?;
    for family in [Family::Points, Family::MonteCarlo] {
        family_series(&mut chart, case, family, metric, peak)?;
    }
    if let Some(row) = case.chebyshev() {
        let at = coordinates(case, row, metric, peak);
        let colour = style(Family::Chebyshev);
        chart
            .draw_series([Circle::new(at, 7, colour.filled())])?
            .label("Chebyshev (the paper's method)")
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT_FAMILY, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()?;
    Ok(())
}

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<
        plotters::coord::combinators::LogCoord<f64>,
        plotters::coord::combinators::LogCoord<f64>,
    >,
>;

/// A labelled dashed line between `ends`, `dash` = (dash, gap) in pixels.
fn dashed_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    ends: [(f64, f64); 2],
    dash: (u32, u32),
    colour: RGBAColor,
    label: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(DashedLineSeries::new(
            ends,
            dash.0,
            dash.1,
            colour.stroke_width(1),
        ))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
    Ok(())
}

fn family_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    case: &CaseResult,
    family: Family,
    metric: Metric,
    peak: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let rows: Vec<&Row> = case.family_rows(family).collect();
    if rows.is_empty() {
        return Ok(());
    }
    let colour = style(family);
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| coordinates(case, r, metric, peak))
        .collect();
    let name = match family {
        Family::Points => "point lights (K)",
        Family::MonteCarlo => "Monte Carlo (N)",
        Family::Exact | Family::Chebyshev => family.label(),
    };
    chart
        .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    let labels = rows.iter().zip(&points).map(|(r, &p)| {
        EmptyElement::at(p)
            + Text::new(
                r.parameter.map_or(String::new(), |k| k.to_string()),
                (5, -15),
                (FONT_FAMILY, 11).into_font().color(&colour),
            )
    });
    chart.draw_series(labels)?;
    Ok(())
}

/// `v` with two significant digits, without exponent for times in
/// 1 ms – 1000 s.
fn significant(v: f64) -> String {
    if !(1e-3..1e3).contains(&v) {
        return format!("{v:.1e}");
    }
    let decimals = (1.0 - v.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_labels_have_two_significant_digits() {
        assert_eq!(significant(0.0123), "0.012");
        assert_eq!(significant(0.5), "0.50");
        assert_eq!(significant(3.0), "3.0");
        assert_eq!(significant(42.0), "42");
        assert_eq!(significant(2e-4), "2.0e-4");
    }

    #[test]
    fn the_compiled_in_font_registers() {
        register_font().unwrap();
    }
}
