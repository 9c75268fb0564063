//! A small plotting helper: stacked panels of (x, y) series, written as PNG or SVG by the
//! output file's extension. Text uses the bundled DejaVu Sans (no system font needed).
//!
//! ```ignore
//! let panel = Panel::new("spectrum", "xi", "|alpha_hat|")
//!     .with(Series::line("agrawal", points));
//! let png = render_plot(Path::new("out.png"), &[panel], (900, 400))?;
//! ```

use crate::error::{CliError, CliResult};
use photonlab_app::output::{OutFile, Outputs};
use photonlab_flutter::{Code, ReverseEngineered};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::OnceLock;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A polyline through the points.
    Line,
    /// A piecewise-constant function: `y_i` on `[x_i, x_{i+1})` (the last step has the
    /// width of the one before).
    Steps,
    /// Vertical stems from 0 to each `y_i`, with a dot on top.
    Stems,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend text (empty: no legend entry).
    pub label: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// How to draw them.
    pub style: SeriesStyle,
}

impl Series {
    /// A polyline.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Line,
        }
    }

    /// A step function.
    pub fn steps(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Steps,
        }
    }

    /// A stem plot.
    pub fn stems(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Stems,
        }
    }
}

/// One chart: a title, axis labels and series sharing the axes.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The chart's title.
    pub title: String,
    /// The x-axis label.
    pub x_label: String,
    /// The y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Whether the y axis always includes 0 (a flat modulus then looks flat, not like noise).
    pub y_from_zero: bool,
}

impl Panel {
    /// An empty panel.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            y_from_zero: false,
        }
    }

    /// Makes the y axis include 0.
    pub fn with_zero(mut self) -> Self {
        self.y_from_zero = true;
        self
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
}

fn register_font() -> CliResult {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(CliError::Failed("cannot load the bundled plot font".into()))
    }
}

/// Renders `panels` stacked vertically as the bytes of a `.png` or `.svg` file (by `path`'s
/// extension), `size` = (width, height of one panel) in pixels.
pub fn render_plot(path: &Path, panels: &[Panel], size: (u32, u32)) -> CliResult<Vec<u8>> {
    if panels.is_empty() {
        return Err(CliError::usage("nothing to plot"));
    }
    register_font()?;
    let (w, ph) = (size.0.max(200), size.1.max(150));
    let h = ph * panels.len() as u32;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let fail = |e: String| CliError::Failed(format!("cannot draw {}: {e}", path.display()));
    Ok(match ext.as_str() {
        "png" => {
            let mut buf = vec![255u8; (w as usize) * (h as usize) * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                draw(&root, panels).map_err(fail)?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            encode_png(&buf, w, h)?
        }
        "svg" => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                draw(&root, panels).map_err(fail)?;
                root.present().map_err(|e| fail(e.to_string()))?;
            }
            svg.into_bytes()
        }
        _ => {
            return Err(CliError::usage(format!(
                "cannot plot to {}: the file name must end in .png or .svg",
                path.display()
            )))
        }
    })
}

/// Renders a plot into a planned output file.
pub fn write_plot(
    outputs: &Outputs,
    file: OutFile,
    path: &Path,
    panels: &[Panel],
    size: (u32, u32),
) -> CliResult {
    Ok(outputs.write(file, &render_plot(path, panels, size)?)?)
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> CliResult<Vec<u8>> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| CliError::Failed(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(x, y) in s
            .points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
        {
            xs = (xs.0.min(x), xs.1.max(x));
            ys = (ys.0.min(y), ys.1.max(y));
        }
        if s.style != SeriesStyle::Line {
            ys = (ys.0.min(0.0), ys.1.max(0.0));
        }
        if s.style == SeriesStyle::Steps && s.points.len() >= 2 {
            let n = s.points.len();
            xs.1 =
                xs.1.max(s.points[n - 1].0 + (s.points[n - 1].0 - s.points[n - 2].0));
        }
    }
    if panel.y_from_zero && ys.0.is_finite() {
        ys = (ys.0.min(0.0), ys.1.max(0.0));
    }
    let pad = |(lo, hi): (f64, f64), frac: f64| {
        if !(lo.is_finite() && hi.is_finite()) {
            (0.0, 1.0)
        } else if hi - lo < 1e-300 {
            (lo - 0.5, hi + 0.5)
        } else {
            let d = (hi - lo) * frac;
            (lo - d, hi + d)
        }
    };
    (pad(xs, 0.0), pad(ys, 0.06))
}

fn step_path(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut path = Vec::with_capacity(points.len() * 2 + 1);
    for (i, &(x, y)) in points.iter().enumerate() {
        let next = match points.get(i + 1) {
            Some(&(nx, _)) => nx,
            None if i > 0 => x + (x - points[i - 1].0),
            None => x + 1.0,
        };
        path.push((x, y));
        path.push((next, y));
    }
    path
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, panels: &[Panel]) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let ((x0, x1), (y0, y1)) = bounds(panel);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FAMILY, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let mut legend = false;
        for (i, s) in panel.series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let style = ShapeStyle::from(color).stroke_width(2);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let anno = match s.style {
                SeriesStyle::Line => chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?,
                SeriesStyle::Steps => chart
                    .draw_series(LineSeries::new(step_path(&pts), style))
                    .map_err(err)?,
                SeriesStyle::Stems => {
                    chart
                        .draw_series(
                            pts.iter()
                                .map(|&(x, y)| PathElement::new(vec![(x, 0.0), (x, y)], style)),
                        )
                        .map_err(err)?;
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(err)?
                }
            };
            if !s.label.is_empty() {
                legend = true;
                anno.label(s.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 18, y)],
                        ShapeStyle::from(color).stroke_width(2),
                    )
                });
            }
        }
        if legend {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font((FAMILY, 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The two panels of a code's plot: its gain over time (steps and stems) and
/// `|alpha_hat(v xi)|` on the band (`spectrum` from `photonlab_flutter::spectrum::abs_spectrum`). Shared with the demo.
pub fn code_panels(name: &str, code: &Code, velocity: f64, spectrum: &[(f64, f64)]) -> Vec<Panel> {
    let coeffs: Vec<(f64, f64)> = code
        .coeffs()
        .iter()
        .enumerate()
        .map(|(k, &c)| (k as f64 * code.dt(), c))
        .collect();
    let code_panel = Panel::new(
        format!("code {name} (L = {}, dt = {})", code.len(), code.dt()),
        "t (time units)",
        "gain alpha(t)",
    )
    .with(Series::steps("alpha(t)", coeffs.clone()))
    .with(Series::stems(
        "alpha_k",
        coeffs
            .iter()
            .map(|&(t, c)| (t + 0.5 * code.dt(), c))
            .collect(),
    ));
    let ft_panel = Panel::new(
        format!("|alpha_hat(v xi)| at v = {velocity}"),
        "xi",
        "|alpha_hat(v xi)|",
    )
    .with(Series::line("", spectrum.to_vec()))
    // From 0: how far |α̂| stays from zero is what invertibility and the SNR depend on, and
    // an autoscaled axis makes a flat spectrum (sinc) look like noise.
    .with_zero();
    vec![code_panel, ft_panel]
}

/// The density plot's panels: rho(v) and log(1 + rho(v)) (thesis Fig. A.21). Shared with the demo.
pub fn density_panels(name: &str, dt: f64, r: &ReverseEngineered) -> Vec<Panel> {
    // A few thousand points draw the curve exactly; the density grid can be much finer.
    let step = (r.velocities.len() / 4000).max(1);
    let pts: Vec<(f64, f64)> = r
        .velocities
        .iter()
        .zip(&r.density)
        .step_by(step)
        .map(|(&v, &d)| (v, d))
        .collect();
    let log: Vec<(f64, f64)> = pts.iter().map(|&(v, d)| (v, d.ln_1p())).collect();
    let panel = Panel::new(
        format!("density for which {name} (dt = {dt}) is optimal (Algorithm 1, VII.5)"),
        "v (pixels per time unit)",
        "rho(v)",
    )
    .with(Series::line("rho(v)", pts));
    let log_panel = Panel::new("log(1 + rho(v)) (thesis Fig. A.21)", "v", "log(1 + rho)")
        .with(Series::line("", log));
    vec![panel, log_panel]
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn png_and_svg() {
        let p = Panel::new("t", "x", "y")
            .with(Series::line("a", vec![(0.0, 1.0), (1.0, 2.0), (2.0, 0.5)]))
            .with(Series::steps("b", vec![(0.0, 1.0), (1.0, -1.0)]))
            .with(Series::stems("", vec![(0.5, 0.3)]));
        let bytes = render_plot(Path::new("a.png"), &[p.clone(), p.clone()], (400, 300)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let img = image::load_from_memory(&bytes).unwrap();
        assert_eq!((img.width(), img.height()), (400, 600));
        let svg = render_plot(Path::new("a.svg"), std::slice::from_ref(&p), (400, 300)).unwrap();
        let text = String::from_utf8(svg).unwrap();
        assert!(text.contains("<svg") && text.contains("polyline"));
        assert!(render_plot(Path::new("a.jpg"), &[p], (400, 300)).is_err());
        assert_eq!(
            step_path(&[(0.0, 1.0), (1.0, 2.0)]),
            vec![(0.0, 1.0), (1.0, 1.0), (1.0, 2.0), (2.0, 2.0)]
        );
    }
}
