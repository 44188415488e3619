//! What every chart shares: the font, writing one drawing as SVG and PNG (atomically), the
//! provenance line (what, where, when), a colour-scaled heatmap panel with its colour bar, and
//! CSV output.
//!
//! A figure is drawn once per backend through [`Figure::draw`], generic over plotters'
//! `DrawingBackend`, so the SVG and the PNG are the same picture. PNG text needs a font file:
//! Ubuntu Light (it has the Greek letters the axes use) is registered from the bytes of
//! `epaint_default_fonts`, for both backends, so text is measured the same way in both.

use crate::error::ChartError;
use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The result of drawing: plotters' errors as text (the backend type differs per format).
pub type DrawResult = Result<(), String>;

/// The one font family every chart uses.
pub const FONT: &str = "sans-serif";

/// Registers [`FONT`] once per process.
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by epaint; failure would be a packaging
        // bug of that crate, and drawing then reports a font error per chart.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// A chart that can be drawn on any plotters backend.
pub trait Figure {
    /// Pixel size (SVG user units are the same).
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Maps any plotters drawing error to text.
pub fn de<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Writes `bytes` to `path` atomically (`specula_scene::atomic`: temporary sibling, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ChartError> {
    specula_scene::atomic::write_bytes_atomic(path, bytes).map_err(|e| ChartError::Io {
        path: path.display().to_string(),
        source: e.into_io(),
    })
}

/// Draws `fig` to `DIR/STEM.svg` and `DIR/STEM.png`; returns both paths.
pub fn save(fig: &impl Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, ChartError> {
    register_font();
    let (w, h) = fig.size();
    let svg_path = dir.join(format!("{stem}.svg"));
    let draw_err = |path: &Path| {
        let p = path.display().to_string();
        move |message: String| ChartError::Draw {
            path: p.clone(),
            message,
        }
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de).map_err(draw_err(&svg_path))?;
        fig.draw(&root).map_err(draw_err(&svg_path))?;
        root.present().map_err(de).map_err(draw_err(&svg_path))?;
    }
    write_atomic(&svg_path, svg.as_bytes())?;

    let png_path = dir.join(format!("{stem}.png"));
    let mut buf = vec![0_u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de).map_err(draw_err(&png_path))?;
        fig.draw(&root).map_err(draw_err(&png_path))?;
        root.present().map_err(de).map_err(draw_err(&png_path))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| ChartError::Draw {
        path: png_path.display().to_string(),
        message: "bitmap buffer size mismatch".into(),
    })?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| ChartError::Draw {
            path: png_path.display().to_string(),
            message: e.to_string(),
        })?;
    write_atomic(&png_path, &png)?;
    Ok(vec![svg_path, png_path])
}

/// Where and when a figure was measured; printed at the foot of every chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// CPU model name (from /proc/cpuinfo) and the number of threads used.
    pub cpu: String,
    /// GPU adapter and driver, when a GPU part ran.
    pub gpu: Option<String>,
    /// UTC date and time of the run.
    pub date: String,
    /// The command that regenerates the figure.
    pub command: String,
}

impl Provenance {
    /// The foot line: "measured on CPU …; GPU …; date; command".
    pub fn line(&self, gpu_used: bool) -> String {
        let gpu = match (&self.gpu, gpu_used) {
            (Some(g), true) => format!(" · GPU: {g}"),
            _ => String::new(),
        };
        format!(
            "Measured {} on CPU: {}{gpu} · regenerate: {}",
            self.date, self.cpu, self.command
        )
    }
}

/// The CPU model name of this machine (Linux), else the architecture.
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|n| n.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// The current UTC time as "YYYY-MM-DD HH:MM UTC" (civil date from days since the epoch by
/// H. Hinnant's `civil_from_days`).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        (rem % 3600) / 60
    )
}

/// Height of each subtitle line after the first (a `\n` in the subtitle of [`frame`]).
pub const SUBTITLE_LINE: u32 = 17;

/// Splits `root` into a title band (title + subtitle, one line per `\n`-separated part, each
/// after the first adding [`SUBTITLE_LINE`] pixels to the band), the body and a foot line;
/// draws the texts and returns the body.
pub fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    foot: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (_, h) = root.dim_in_pixel();
    let lines: Vec<&str> = subtitle.lines().collect();
    let band = 52 + SUBTITLE_LINE * lines.len().saturating_sub(1) as u32;
    let (top, rest) = root.split_vertically(band);
    let (body, bottom) = rest.split_vertically(h.saturating_sub(band + 22));
    top.draw_text(title, &(FONT, 19).into_font().color(&BLACK), (12, 6))
        .map_err(de)?;
    for (i, line) in lines.iter().enumerate() {
        top.draw_text(
            line,
            &(FONT, 13).into_font().color(&BLACK),
            (12, 31 + SUBTITLE_LINE as i32 * i as i32),
        )
        .map_err(de)?;
    }
    bottom
        .draw_text(
            foot,
            &(FONT, 11).into_font().color(&RGBColor(90, 90, 90)),
            (12, 4),
        )
        .map_err(de)?;
    Ok(body)
}

/// Draws one line of text in `area` (a panel with nothing to plot).
pub fn text_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str) -> DrawResult {
    area.draw_text(text, &(FONT, 13).into_font().color(&BLACK), (16, 8))
        .map_err(de)
}

/// A distinct colour per series index.
pub fn series_colour(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// How heatmap values map to colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Scale {
    /// Value at the bottom of the colour bar.
    pub lo: f64,
    /// Value at the top.
    pub hi: f64,
    /// Map log₁₀ of the value (values ≤ 0 take the bottom colour).
    pub log: bool,
    /// Colour-bar title, with units.
    pub label: String,
    /// Cells above this value are drawn in `over_colour` (e.g. "energy gain"), named in the
    /// bar as `over_label`.
    pub over: Option<f64>,
    pub over_label: String,
}

impl Scale {
    fn t(&self, v: f64) -> f64 {
        if self.log {
            let (lo, hi) = (self.lo.log10(), self.hi.log10());
            if v <= 0.0 {
                return 0.0;
            }
            ((v.log10() - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
        }
    }

    /// The colour of a value: viridis, red-magenta above `over`, grey for non-finite.
    pub fn colour(&self, v: f64) -> RGBColor {
        if !v.is_finite() {
            return RGBColor(120, 120, 120);
        }
        if self.over.is_some_and(|o| v > o) {
            return OVER_COLOUR;
        }
        ViridisRGB::get_color_normalized(self.t(v) as f32, 0.0, 1.0)
    }
}

/// The colour of cells past a scale's `over` threshold.
pub const OVER_COLOUR: RGBColor = RGBColor(230, 0, 120);

/// One heatmap over a log-log grid: `values[iy][ix]` on cells between `x_edges` (log₁₀) and
/// `y_edges` (log₁₀).
#[derive(Clone, Debug)]
pub struct Heatmap {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    /// Categorical axes: cell i spans [i − ½, i + ½] and is labelled `ticks.0[i]` (x) /
    /// `ticks.1[i]` (y); `None`: log₁₀ edges labelled as powers of ten.
    pub ticks: Option<(Vec<String>, Vec<String>)>,
}

fn pow10_label(v: f64) -> String {
    let r = v.round();
    if (v - r).abs() < 1e-6 {
        format!("1e{r:.0}")
    } else {
        format!("{:.2}", 10f64.powf(v))
    }
}

fn tick_label(v: f64, ticks: Option<&Vec<String>>) -> String {
    match ticks {
        None => pow10_label(v),
        Some(t) => {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 {
                t.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        }
    }
}

/// Draws `map` with its colour bar (the right 70 px of `area`).
pub fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Heatmap,
    scale: &Scale,
) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let (plot, bar) = area.split_horizontally(w.saturating_sub(78));
    let (x0, x1) = (map.x_edges[0], *map.x_edges.last().unwrap_or(&1.0));
    let (y0, y1) = (map.y_edges[0], *map.y_edges.last().unwrap_or(&1.0));
    let mut chart = ChartBuilder::on(&plot)
        .caption(&map.title, (FONT, 13))
        .margin(4)
        .x_label_area_size(34)
        .y_label_area_size(48)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(de)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&map.x_desc)
        .y_desc(&map.y_desc)
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&|v| tick_label(*v, map.ticks.as_ref().map(|t| &t.0)))
        .y_label_formatter(&|v| tick_label(*v, map.ticks.as_ref().map(|t| &t.1)))
        .label_style((FONT, 10))
        .axis_desc_style((FONT, 11))
        .draw()
        .map_err(de)?;
    let cells = map.values.iter().enumerate().flat_map(|(iy, row)| {
        row.iter().enumerate().map(move |(ix, &v)| {
            Rectangle::new(
                [
                    (map.x_edges[ix], map.y_edges[iy]),
                    (map.x_edges[ix + 1], map.y_edges[iy + 1]),
                ],
                scale.colour(v).filled(),
            )
        })
    });
    chart.draw_series(cells).map_err(de)?;
    colour_bar(&bar, scale)
}

/// A vertical colour bar with ticks in the scale's units.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scale: &Scale) -> DrawResult {
    let (lo, hi) = if scale.log {
        (scale.lo.log10(), scale.hi.log10())
    } else {
        (scale.lo, scale.hi)
    };
    let mut bar = ChartBuilder::on(area)
        .margin_top(22)
        .margin_bottom(if scale.over.is_some() { 50 } else { 38 })
        .margin_right(4)
        .y_label_area_size(40)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(de)?;
    let log = scale.log;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| {
            if log {
                pow10_label(*v)
            } else {
                format!("{v:.2}")
            }
        })
        .label_style((FONT, 9))
        .draw()
        .map_err(de)?;
    const STEPS: usize = 64;
    bar.draw_series((0..STEPS).map(|i| {
        let a = lo + (hi - lo) * i as f64 / STEPS as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / STEPS as f64;
        let mid = 0.5 * (a + b);
        let v = if log { 10f64.powf(mid) } else { mid };
        let mut s = scale.clone();
        s.over = None;
        Rectangle::new([(0.0, a), (1.0, b)], s.colour(v).filled())
    }))
    .map_err(de)?;
    let (_, h) = area.dim_in_pixel();
    area.draw_text(&scale.label, &(FONT, 10).into_font().color(&BLACK), (2, 4))
        .map_err(de)?;
    if scale.over.is_some() {
        area.draw(&Rectangle::new(
            [(4, h as i32 - 30), (14, h as i32 - 20)],
            OVER_COLOUR.filled(),
        ))
        .map_err(de)?;
        area.draw_text(
            &scale.over_label,
            &(FONT, 9).into_font().color(&BLACK),
            (17, h as i32 - 30),
        )
        .map_err(de)?;
    }
    Ok(())
}

/// A CSV table built row by row (numbers in `{:e}` so nothing is lost).
#[derive(Clone, Debug, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// Starts a table with its header.
    pub fn new(header: &[&str]) -> Self {
        Self {
            text: header.join(",") + "\n",
        }
    }

    /// Appends one row; a comma inside a text field becomes ';' (the table has no quoting).
    pub fn row(&mut self, fields: &[Field]) {
        let mut line = String::new();
        for (i, f) in fields.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            match f {
                Field::S(s) => line.push_str(&s.replace(',', ";")),
                Field::F(v) => {
                    let _ = write!(line, "{v:e}");
                }
                Field::U(v) => {
                    let _ = write!(line, "{v}");
                }
            }
        }
        self.text.push_str(&line);
        self.text.push('\n');
    }

    /// Writes the table to `DIR/STEM.csv`.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<PathBuf, ChartError> {
        let p = dir.join(format!("{stem}.csv"));
        write_atomic(&p, self.text.as_bytes())?;
        Ok(p)
    }
}

/// One CSV field.
#[derive(Clone, Debug)]
pub enum Field {
    S(String),
    F(f64),
    U(u64),
}

/// Log–log axes.
pub type LogLog = Cartesian2d<LogCoord<f64>, LogCoord<f64>>;

/// An axis label format.
pub type LabelFormat<'f> = &'f dyn Fn(&f64) -> String;

/// A log–log chart in `area` with its caption, axis titles and label formats (the grid of
/// light lines off).
pub fn log_log<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x: Range<f64>,
    y: Range<f64>,
    desc: (&str, &str),
    fmt: (LabelFormat<'_>, LabelFormat<'_>),
) -> Result<ChartContext<'a, DB, LogLog>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 14))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(x.log_scale(), y.log_scale())
        .map_err(de)?;
    chart
        .configure_mesh()
        .x_desc(desc.0)
        .y_desc(desc.1)
        .x_label_formatter(fmt.0)
        .y_label_formatter(fmt.1)
        .label_style((FONT, 10))
        .axis_desc_style((FONT, 11))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// Draws the series legend of `chart` at `position`.
pub fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, LogLog>,
    position: SeriesLabelPosition,
) -> DrawResult {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font((FONT, 10))
        .position(position)
        .draw()
        .map_err(de)
}
