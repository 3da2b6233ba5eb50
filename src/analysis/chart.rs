//! Line charts written as SVG and PNG with plotters: one chart, several labelled curves, linear
//! or log-log axes. Text is drawn with a TrueType font read at run time (DejaVu Sans from Debian's
//! `fonts-dejavu-core`, installed by `tools/ensure-deps.sh`; `GLINT_CHART_FONT` overrides the
//! path), so no system font library is linked.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Where the chart font is looked for when `GLINT_CHART_FONT` is not set.
pub const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
const FAMILY: &str = "sans-serif";
const SIZE: (u32, u32) = (900, 600);

/// One labelled curve: (x, y) points in drawing order.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A chart: title, axis labels, axis scales and curves.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Both axes logarithmic (non-positive values are left out); else both linear.
    pub log_log: bool,
    pub series: Vec<Series>,
}

/// Registers the chart font once per process.
fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let path = std::env::var_os("GLINT_CHART_FONT")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(DEFAULT_FONT));
        let bytes = std::fs::read(&path).map_err(|e| {
            format!(
                "{}: chart font not readable ({e}); install fonts-dejavu-core \
                 (tools/ensure-deps.sh) or set GLINT_CHART_FONT to a .ttf file",
                path.display()
            )
        })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font(FAMILY, FontStyle::Normal, bytes)
            .map_err(|_| format!("{}: not a TrueType font", path.display()))
    })
    .clone()
}

/// The plotting range of one axis: the data's extent, padded (multiplicatively on a log axis).
fn extent(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (lo, hi) = if hi / lo < 1.0001 {
            (lo / 2.0, hi * 2.0)
        } else {
            (lo, hi)
        };
        (lo / 1.15, hi * 1.15)
    } else {
        let pad = if hi > lo {
            0.04 * (hi - lo)
        } else {
            0.5 * hi.abs().max(1.0)
        };
        (lo - pad, hi + pad)
    }
}

fn draw<DB, XR, YR>(root: DrawingArea<DB, Shift>, chart: &Chart, x: XR, y: YR, log: bool) -> Result<(), String>
where
    DB: DrawingBackend,
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: ValueFormatter<f64>,
    YR::CoordDescType: ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("chart {:?}: {e}", chart.title);
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(&chart.title, (FAMILY, 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .y_label_formatter(&|v: &f64| format_tick(*v))
        .x_label_formatter(&|v: &f64| format_tick(*v))
        .draw()
        .map_err(e)?;
    for (i, s) in chart.series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(a, b)| a.is_finite() && b.is_finite() && (!log || (*a > 0.0 && *b > 0.0)))
            .collect();
        // The first curve wider, so a second one that coincides with it leaves it visible.
        let style = ShapeStyle::from(&colour).stroke_width(if i == 0 { 4 } else { 2 });
        c.draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(e)?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        if log {
            c.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(e)?;
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}

/// Tick label: plain for moderate magnitudes, scientific otherwise.
fn format_tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn draw_on<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &Chart) -> Result<(), String> {
    let xs = chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (x0, x1) = extent(xs, chart.log_log);
    let (y0, y1) = extent(ys, chart.log_log);
    if chart.log_log {
        draw(root, chart, (x0..x1).log_scale(), (y0..y1).log_scale(), true)
    } else {
        draw(root, chart, x0..x1, y0..y1, false)
    }
}

/// Writes `stem.svg` and `stem.png`. Returns the two paths.
pub fn write_chart(chart: &Chart, stem: &Path) -> Result<[PathBuf; 2], String> {
    ensure_font()?;
    let svg_path = stem.with_extension("svg");
    let png_path = stem.with_extension("png");
    let mut svg = String::new();
    draw_on(SVGBackend::with_string(&mut svg, SIZE).into_drawing_area(), chart)?;
    std::fs::write(&svg_path, svg).map_err(|e| format!("{}: {e}", svg_path.display()))?;
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw_on(BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area(), chart)?;
    write_png_rgb8(&png_path, SIZE, &rgb)?;
    Ok([svg_path, png_path])
}

fn write_png_rgb8(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> Result<(), String> {
    let fail = |e: String| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| fail(e.to_string()))?;
    writer.write_image_data(rgb).map_err(|e| fail(e.to_string()))?;
    writer.finish().map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_extent_pads_multiplicatively_and_skips_non_positive() {
        let (lo, hi) = extent([0.0, -1.0, 1e-3, 1e-1].into_iter(), true);
        assert!((lo - 1e-3 / 1.15).abs() < 1e-12 && (hi - 0.115).abs() < 1e-12);
        let (lo, hi) = extent([2.0, 4.0].into_iter(), false);
        assert!((lo - 1.92).abs() < 1e-12 && (hi - 4.08).abs() < 1e-12);
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = crate::test_dir::TempDir::new("chart");
        let chart = Chart {
            title: "test".into(),
            x_label: "spp".into(),
            y_label: "relMSE".into(),
            log_log: true,
            series: vec![Series {
                label: "a".into(),
                points: vec![(1.0, 1.0), (10.0, 0.1), (100.0, 0.01)],
            }],
        };
        let [svg, png] = write_chart(&chart, &dir.join("c")).unwrap();
        let s = std::fs::read_to_string(&svg).unwrap();
        assert!(s.starts_with("<svg") && s.contains("relMSE"));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
