//! Plain-SVG charts, written by hand: line series and point markers on linear (or log-y)
//! axes with "nice" ticks, axis labels, a title, a legend, labelled vertical marker lines
//! (device positions, nodes, antinodes) and one or more panels stacked on a shared x axis
//! (e.g. FRF magnitude over phase).
//!
//! ```
//! use spanfe::plot::{Chart, Panel, Series};
//! let mut panel = Panel::new("w [m]");
//! panel.series.push(Series::line("mode 1", vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)]));
//! panel.marker(1.0, "robot");
//! let svg = Chart::new("Mode shapes", "x [m]").panel(panel).to_svg();
//! assert!(svg.starts_with("<?xml"));
//! spanfe::plot::check_well_formed(&svg).unwrap();
//! ```

use crate::error::{Error, InputError};
use std::fmt::Write as _;
use std::path::Path;

/// Colours given to series in turn.
const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// Point-marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A filled circle.
    Circle,
    /// A filled square.
    Square,
    /// A hollow diamond.
    Diamond,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Points joined by a line.
    Line,
    /// Markers only.
    Points(Shape),
    /// Points joined by a line, each also marked.
    LinePoints(Shape),
}

/// One data series: (x, y) pairs in data units. Non-finite points (and non-positive ones
/// on a log axis) are skipped and break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// The data.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// Colour (CSS); `None` takes the next palette colour.
    pub color: Option<String>,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            style: Style::Line,
            color: None,
        }
    }

    /// A marker-only series.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, shape: Shape) -> Series {
        Series {
            label: label.into(),
            points,
            style: Style::Points(shape),
            color: None,
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: impl Into<String>) -> Series {
        self.color = Some(color.into());
        self
    }

    /// Sets the style.
    pub fn with_style(mut self, style: Style) -> Series {
        self.style = style;
        self
    }
}

/// A labelled vertical line at `x` (data units).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Position on the x axis.
    pub x: f64,
    /// Text written along the line.
    pub label: String,
}

/// One panel: its own y axis, series and marker lines; panels share the chart's x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y-axis label with units, e.g. `RMS displacement [mm]`.
    pub y_label: String,
    /// Logarithmic y axis (decades).
    pub log_y: bool,
    /// The data.
    pub series: Vec<Series>,
    /// Vertical marker lines.
    pub markers: Vec<Marker>,
}

impl Panel {
    /// An empty linear panel.
    pub fn new(y_label: impl Into<String>) -> Panel {
        Panel {
            y_label: y_label.into(),
            log_y: false,
            series: Vec::new(),
            markers: Vec::new(),
        }
    }

    /// Adds a vertical marker line.
    pub fn marker(&mut self, x: f64, label: impl Into<String>) {
        self.markers.push(Marker {
            x,
            label: label.into(),
        });
    }
}

/// A chart: title, shared x axis, panels stacked top to bottom, one legend to the right
/// of the plotting areas.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title at the top (wrapped onto several lines when too long for the width).
    pub title: String,
    /// x-axis label with units.
    pub x_label: String,
    /// Width (px) of the chart without its legend; a legend widens the image.
    pub width: f64,
    /// Height of each panel's plotting area (px).
    pub panel_height: f64,
    /// Panels, top first.
    pub panels: Vec<Panel>,
    /// The x interval shown (data units); `None` shows all data and markers. Data outside
    /// it are cut at the plot edge.
    pub x_range: Option<(f64, f64)>,
}

const LEFT: f64 = 80.0;
const RIGHT: f64 = 24.0;
const GAP: f64 = 36.0;
const BOTTOM: f64 = 52.0;
/// Estimated advance of one character of the shipped sans-serif font, as a fraction of
/// the font size (DejaVu Sans averages about 0.55 em on mixed text; bold is wider).
const EM_REGULAR: f64 = 0.6;
const EM_BOLD: f64 = 0.66;
const LEGEND_FONT: f64 = 12.0;

/// One legend line: label, colour, drawn as a line, marker shape.
type LegendEntry = (String, String, bool, Option<Shape>);

/// Where everything goes: computed once, used by every drawing step.
struct Layout {
    title_lines: Vec<String>,
    title_size: f64,
    top: f64,
    width: f64,
    height: f64,
    legend: Vec<LegendEntry>,
    legend_width: f64,
    /// Colour of each panel's series, in order.
    colours: Vec<Vec<String>>,
}

impl Chart {
    /// An empty chart 800 px wide, 300 px per panel.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>) -> Chart {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            width: 800.0,
            panel_height: 300.0,
            panels: Vec::new(),
            x_range: None,
        }
    }

    /// Appends a panel (builder style).
    pub fn panel(mut self, p: Panel) -> Chart {
        self.panels.push(p);
        self
    }

    /// Shows only `lo ≤ x ≤ hi` (builder style).
    pub fn with_x_range(mut self, lo: f64, hi: f64) -> Chart {
        self.x_range = Some((lo, hi));
        self
    }

    /// Total height (px), title and legend included.
    pub fn height(&self) -> f64 {
        self.layout().height
    }

    /// Total width (px), legend included.
    pub fn total_width(&self) -> f64 {
        self.layout().width
    }

    /// The plotting area of panel `k` as (left, top, right, bottom) in px: what lies
    /// inside it is data, grid and marker lines.
    pub fn plot_area(&self, k: usize) -> (f64, f64, f64, f64) {
        let top = self.layout().top + k as f64 * (self.panel_height + GAP);
        (LEFT, top, self.width - RIGHT, top + self.panel_height)
    }

    fn layout(&self) -> Layout {
        // colours: a label keeps its colour in every panel; unlabelled series take the next
        let mut by_label: Vec<(String, String)> = Vec::new();
        let mut next = 0usize;
        let mut colours = Vec::new();
        let mut legend: Vec<LegendEntry> = Vec::new();
        for p in &self.panels {
            let mut cs = Vec::new();
            for s in &p.series {
                let known = by_label
                    .iter()
                    .find(|(l, _)| !s.label.is_empty() && *l == s.label)
                    .map(|(_, c)| c.clone());
                let c = match (&s.color, known) {
                    (Some(c), _) => c.clone(),
                    (None, Some(c)) => c,
                    (None, None) => {
                        let c = PALETTE[next % PALETTE.len()].to_string();
                        next += 1;
                        c
                    }
                };
                if !s.label.is_empty() && !by_label.iter().any(|(l, _)| *l == s.label) {
                    by_label.push((s.label.clone(), c.clone()));
                }
                let (line, shape) = match s.style {
                    Style::Line => (true, None),
                    Style::Points(sh) => (false, Some(sh)),
                    Style::LinePoints(sh) => (true, Some(sh)),
                };
                let entry = (s.label.clone(), c.clone(), line, shape);
                if !s.label.is_empty() && !legend.contains(&entry) {
                    legend.push(entry);
                }
                cs.push(c);
            }
            colours.push(cs);
        }
        let longest = legend
            .iter()
            .map(|l| l.0.chars().count())
            .max()
            .unwrap_or(0);
        let legend_width = if legend.is_empty() {
            0.0
        } else {
            44.0 + EM_REGULAR * LEGEND_FONT * longest as f64
        };
        // whole pixels, so a PNG has exactly the SVG's size
        let extra = if legend.is_empty() {
            0.0
        } else {
            legend_width + 8.0
        };
        let width = (self.width + extra).ceil();
        // the title: 16 px on one line if it fits, else 14 px wrapped at spaces
        let room = width - 20.0;
        let chars = self.title.chars().count() as f64;
        let (title_size, title_lines) = if chars * EM_BOLD * 16.0 <= room {
            (16.0, vec![self.title.clone()])
        } else {
            let per_line = (room / (EM_BOLD * 14.0)).floor().max(10.0) as usize;
            (14.0, wrap(&self.title, per_line))
        };
        let top = 14.0 + 1.3 * title_size * title_lines.len() as f64 + 8.0;
        let n = self.panels.len().max(1) as f64;
        let panels_h = top + n * self.panel_height + (n - 1.0) * GAP + BOTTOM;
        let legend_h = top + 8.0 + 18.0 * legend.len() as f64 + BOTTOM;
        Layout {
            title_lines,
            title_size,
            top,
            width,
            height: panels_h.max(legend_h).ceil(),
            legend,
            legend_width,
            colours,
        }
    }

    /// The shown x interval (axis ends) and its ticks.
    fn x_axis(&self) -> ((f64, f64), Vec<f64>) {
        let xs = || {
            self.panels.iter().flat_map(|p| {
                p.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|q| q.0))
                    .chain(p.markers.iter().map(|m| m.x))
            })
        };
        let integer = xs().filter(|x| x.is_finite()).all(|x| x.fract() == 0.0);
        if let Some((a, b)) = self.x_range.filter(|(a, b)| a.is_finite() && b > a) {
            let t = axis_ticks(a, b, 8, integer);
            let inside: Vec<f64> = t
                .into_iter()
                .filter(|v| *v >= a - 1e-9 * (b - a) && *v <= b + 1e-9 * (b - a))
                .collect();
            return ((a, b), inside);
        }
        let (lo, hi) = range(xs());
        let t = axis_ticks(lo, hi, 8, integer);
        ((t[0], t[t.len() - 1]), t)
    }

    /// The complete standalone SVG document. It uses no clipping paths, masks, filters or
    /// transforms other than `translate(..) rotate(..)`, so that every common renderer
    /// draws it alike: data are cut to the plotting area here, in code.
    pub fn to_svg(&self) -> String {
        let lay = self.layout();
        let (w, h) = (lay.width, lay.height);
        let mut o = String::new();
        o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        writeln!(
            o,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">"
        )
        .unwrap();
        writeln!(o, "<title>{}</title>", escape(&self.title)).unwrap();
        writeln!(o, "<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>").unwrap();
        for (i, line) in lay.title_lines.iter().enumerate() {
            writeln!(
                o,
                "<text class=\"title\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"{}\" font-weight=\"bold\">{}</text>",
                w / 2.0,
                14.0 + lay.title_size * (1.0 + 1.3 * i as f64),
                lay.title_size,
                escape(line)
            )
            .unwrap();
        }
        let ((x0, x1), xt) = self.x_axis();
        let (pl, pr) = (LEFT, self.width - RIGHT);
        let sx = |x: f64| pl + (x - x0) / (x1 - x0) * (pr - pl);
        for (k, p) in self.panels.iter().enumerate() {
            let top = lay.top + k as f64 * (self.panel_height + GAP);
            let bot = top + self.panel_height;
            let last = k + 1 == self.panels.len();
            let axis = XAxis {
                lo: x0,
                hi: x1,
                ticks: &xt,
                px: &sx,
            };
            self.draw_panel(&mut o, p, k, (top, bot), &axis, last, &lay.colours[k]);
        }
        if !lay.legend.is_empty() {
            draw_legend(&mut o, &lay.legend, self.width, lay.top, lay.legend_width);
        }
        writeln!(
            o,
            "<text class=\"x-label\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            (pl + pr) / 2.0,
            h - 12.0,
            escape(&self.x_label)
        )
        .unwrap();
        o.push_str("</svg>\n");
        o
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_panel(
        &self,
        o: &mut String,
        p: &Panel,
        k: usize,
        (top, bot): (f64, f64),
        x: &XAxis<'_>,
        last: bool,
        colours: &[String],
    ) {
        let (pl, pr) = (LEFT, self.width - RIGHT);
        let sx = x.px;
        // y transform: data → axis units (log10 on a log axis) → px
        let ok = |y: f64| y.is_finite() && (!p.log_y || y > 0.0);
        let ax = |y: f64| if p.log_y { y.log10() } else { y };
        let shown = |xv: f64| xv >= x.lo && xv <= x.hi;
        // the y range is that of the data shown (in the x range), so a zoom rescales y
        let ys = || {
            p.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|q| shown(q.0))
                .map(|q| q.1)
                .filter(|y| ok(*y))
        };
        let (yt, labels): (Vec<f64>, Vec<String>) = if p.log_y {
            let (lo, hi) = range(ys());
            let t = log_ticks(lo, hi);
            let plain = t.iter().all(|v| (-3..=4).contains(&decade(*v)));
            let l = t.iter().map(|v| format_log(*v, plain)).collect();
            (t.iter().map(|v| v.log10()).collect(), l)
        } else {
            let integer = ys().all(|y| y.fract() == 0.0);
            let (lo, hi) = range(ys());
            let t = axis_ticks(lo, hi, 6, integer);
            let step = t[1] - t[0];
            let l = t.iter().map(|v| format_tick(*v, step)).collect();
            (t, l)
        };
        let (y0, y1) = (yt[0], yt[yt.len() - 1]);
        let sy = |a: f64| bot - (a - y0) / (y1 - y0) * (bot - top);
        let area = Rect {
            left: pl,
            top,
            right: pr,
            bottom: bot,
        };
        writeln!(o, "<g class=\"panel\" id=\"panel{k}\">").unwrap();
        // grid and ticks
        o.push_str("<g class=\"grid\" stroke=\"#e0e0e0\" stroke-width=\"1\">\n");
        for &t in x.ticks {
            writeln!(
                o,
                "<line x1=\"{x:.2}\" y1=\"{top:.2}\" x2=\"{x:.2}\" y2=\"{bot:.2}\"/>",
                x = sx(t)
            )
            .unwrap();
        }
        for &t in &yt {
            writeln!(
                o,
                "<line x1=\"{pl:.2}\" y1=\"{y:.2}\" x2=\"{pr:.2}\" y2=\"{y:.2}\"/>",
                y = sy(t)
            )
            .unwrap();
        }
        o.push_str("</g>\n");
        writeln!(
            o,
            "<rect class=\"frame\" x=\"{pl:.1}\" y=\"{top:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"black\"/>",
            pr - pl,
            bot - top
        )
        .unwrap();
        o.push_str("<g class=\"y-ticks\" text-anchor=\"end\">\n");
        for (t, l) in yt.iter().zip(&labels) {
            writeln!(
                o,
                "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
                pl - 6.0,
                sy(*t) + 4.0,
                escape(l)
            )
            .unwrap();
        }
        o.push_str("</g>\n");
        if last {
            let step = if x.ticks.len() > 1 {
                x.ticks[1] - x.ticks[0]
            } else {
                x.hi - x.lo
            };
            o.push_str("<g class=\"x-ticks\" text-anchor=\"middle\">\n");
            for &t in x.ticks {
                writeln!(
                    o,
                    "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
                    sx(t),
                    bot + 16.0,
                    escape(&format_tick(t, step))
                )
                .unwrap();
            }
            o.push_str("</g>\n");
        }
        writeln!(
            o,
            "<text class=\"y-label\" x=\"0\" y=\"0\" text-anchor=\"middle\" transform=\"translate(18 {:.1}) rotate(-90)\">{}</text>",
            (top + bot) / 2.0,
            escape(&p.y_label)
        )
        .unwrap();
        // marker lines, those in the x range
        for m in p.markers.iter().filter(|m| m.x.is_finite() && shown(m.x)) {
            let x = sx(m.x);
            writeln!(
                o,
                "<line class=\"marker\" x1=\"{x:.2}\" y1=\"{top:.2}\" x2=\"{x:.2}\" y2=\"{bot:.2}\" stroke=\"#555\" stroke-dasharray=\"5 3\"/>"
            )
            .unwrap();
            if !m.label.is_empty() {
                writeln!(
                    o,
                    "<text class=\"marker-label\" x=\"0\" y=\"0\" text-anchor=\"end\" font-size=\"10\" fill=\"#555\" transform=\"translate({:.2} {:.2}) rotate(-90)\">{}</text>",
                    x - 3.0,
                    top + 6.0,
                    escape(&m.label)
                )
                .unwrap();
            }
        }
        // series, cut to the plotting area
        o.push_str("<g class=\"data\">\n");
        for (s, c) in p.series.iter().zip(colours) {
            let px: Vec<Option<(f64, f64)>> = s
                .points
                .iter()
                .map(|&(x, y)| (x.is_finite() && ok(y)).then(|| (sx(x), sy(ax(y)))))
                .collect();
            let (line, shape) = match s.style {
                Style::Line => (true, None),
                Style::Points(sh) => (false, Some(sh)),
                Style::LinePoints(sh) => (true, Some(sh)),
            };
            if line {
                for run in area.clip_polyline(&px) {
                    let pts: Vec<String> =
                        run.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
                    writeln!(
                        o,
                        "<polyline class=\"series\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>",
                        escape(c),
                        pts.join(" ")
                    )
                    .unwrap();
                }
            }
            if let Some(sh) = shape {
                for (x, y) in px.iter().flatten().filter(|q| area.contains(**q)) {
                    shape_svg(o, sh, *x, *y, c);
                    o.push('\n');
                }
            }
        }
        o.push_str("</g>\n");
        o.push_str("</g>\n");
    }

    /// Writes the plot to `path` atomically: an SVG document, or a PNG rendered from it
    /// when the name ends in `.png`. A failure is an input error (exit code 2) naming the
    /// path.
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        write_plot(path, &self.to_svg())
    }
}

/// The shared x axis as a panel draws it: shown interval, ticks and data → px map.
struct XAxis<'a> {
    lo: f64,
    hi: f64,
    ticks: &'a [f64],
    px: &'a dyn Fn(f64) -> f64,
}

/// The legend: a framed list to the right of the plotting areas, beside the top panel.
fn draw_legend(o: &mut String, legend: &[LegendEntry], chart_width: f64, top: f64, bw: f64) {
    let bh = 8.0 + 18.0 * legend.len() as f64;
    let (bx, by) = (chart_width - RIGHT + 16.0, top);
    o.push_str("<g class=\"legend\">\n");
    writeln!(
        o,
        "<rect x=\"{bx:.1}\" y=\"{by:.1}\" width=\"{bw:.1}\" height=\"{bh:.1}\" fill=\"white\" stroke=\"#999\"/>"
    )
    .unwrap();
    for (i, (label, c, line, shape)) in legend.iter().enumerate() {
        let y = by + 17.0 + 18.0 * i as f64;
        if *line {
            writeln!(
                o,
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{}\" stroke-width=\"2\"/>",
                bx + 6.0,
                y - 4.0,
                bx + 30.0,
                y - 4.0,
                escape(c)
            )
            .unwrap();
        }
        if let Some(sh) = shape {
            shape_svg(o, *sh, bx + 18.0, y - 4.0, c);
            o.push('\n');
        }
        writeln!(
            o,
            "<text x=\"{:.1}\" y=\"{y:.1}\">{}</text>",
            bx + 38.0,
            escape(label)
        )
        .unwrap();
    }
    o.push_str("</g>\n");
}

/// Splits `text` at spaces into lines of at most `per_line` characters (a longer word
/// stands alone on its line).
fn wrap(text: &str, per_line: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > per_line {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

/// An axis-aligned rectangle in px (y grows downwards).
#[derive(Debug, Clone, Copy)]
struct Rect {
    left: f64,
    top: f64,
    right: f64,
    bottom: f64,
}

impl Rect {
    /// Inside or on the edge (a quarter pixel of slack for rounding).
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        let e = 0.25;
        x >= self.left - e && x <= self.right + e && y >= self.top - e && y <= self.bottom + e
    }

    /// The part of the segment p→q inside the rectangle (Liang–Barsky), if any.
    fn clip_segment(&self, p: (f64, f64), q: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (den, num) in [
            (-dx, p.0 - self.left),
            (dx, self.right - p.0),
            (-dy, p.1 - self.top),
            (dy, self.bottom - p.1),
        ] {
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        (t0 <= t1).then(|| {
            let at = |t: f64| (p.0 + t * dx, p.1 + t * dy);
            (
                if t0 > 0.0 { at(t0) } else { p },
                if t1 < 1.0 { at(t1) } else { q },
            )
        })
    }

    /// The visible runs of a polyline whose gaps (`None`) break it: each run is cut where
    /// it leaves the rectangle and starts again where it comes back.
    fn clip_polyline(&self, pts: &[Option<(f64, f64)>]) -> Vec<Vec<(f64, f64)>> {
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        let mut flush = |cur: &mut Vec<(f64, f64)>| {
            if cur.len() > 1 {
                runs.push(std::mem::take(cur));
            }
            cur.clear();
        };
        for w in pts.windows(2) {
            match (w[0], w[1]) {
                (Some(p), Some(q)) => match self.clip_segment(p, q) {
                    Some((a, b)) => {
                        if cur.last() != Some(&a) {
                            flush(&mut cur);
                            cur.push(a);
                        }
                        cur.push(b);
                    }
                    None => flush(&mut cur),
                },
                _ => flush(&mut cur),
            }
        }
        flush(&mut cur);
        runs
    }
}

/// Ticks for a linear axis: [`nice_ticks`], with a step of at least 1 on an axis whose
/// values are all whole numbers (mode numbers, counts).
fn axis_ticks(lo: f64, hi: f64, target: usize, integer: bool) -> Vec<f64> {
    let t = nice_ticks(lo, hi, target);
    if !integer || t.len() < 2 || t[1] - t[0] >= 1.0 {
        return t;
    }
    let (mut a, mut b) = (lo.floor(), hi.ceil());
    if b <= a {
        (a, b) = (a - 1.0, b + 1.0);
    }
    (a as i64..=b as i64).map(|i| i as f64).collect()
}

/// The shipped font (DejaVu Sans, cut to the characters plots use; licence beside it),
/// so PNG output looks the same on machines without system fonts.
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans-subset.ttf");

/// Renders an SVG document to PNG bytes with the shipped font as every family.
pub fn render_png(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options {
        font_family: "DejaVu Sans".into(),
        ..usvg::Options::default()
    };
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    db.set_serif_family("DejaVu Sans");
    db.set_monospace_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| format!("cannot read the SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("cannot make a {}×{} image", size.width(), size.height()))?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| format!("cannot encode the PNG: {e}"))
}

/// Writes a plot to `path` atomically: the SVG as is, or rendered to PNG when the name
/// ends in `.png` (case-insensitive). A failure is an input error (exit code 2) naming
/// the path.
pub fn write_plot(path: &Path, svg: &str) -> Result<(), Error> {
    let fail = |why: String| {
        Error::Input(InputError::new(
            path.display().to_string(),
            "",
            format!("cannot write the plot: {why}"),
        ))
    };
    let png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let bytes = if png {
        render_png(svg).map_err(fail)?
    } else {
        svg.as_bytes().to_vec()
    };
    crate::report::write_atomic(path, &bytes).map_err(|e| fail(e.to_string()))
}

/// Checks a `--plot` target before the computation: it must end in `.svg` or `.png` and
/// its directory must exist. The error (exit code 2) names the option.
pub fn check_target(path: &str) -> Result<(), Error> {
    let bad = |reason: String| Error::Input(InputError::new("command line", "--plot", reason));
    let p = Path::new(path);
    let lower = path.to_ascii_lowercase();
    if !(lower.ends_with(".svg") || lower.ends_with(".png")) || p.file_name().is_none() {
        return Err(bad(format!(
            "expected a FILE.svg or FILE.png (got '{path}')"
        )));
    }
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(bad(format!(
            "cannot write '{path}': no directory '{}'",
            dir.display()
        )));
    }
    Ok(())
}

/// One point marker. It carries no `class` attribute: ImageMagick's own SVG reader turns
/// each into a nested drawing context and gives up after a few hundred of them.
fn shape_svg(o: &mut String, sh: Shape, x: f64, y: f64, c: &str) {
    let c = escape(c);
    match sh {
        Shape::Circle => write!(
            o,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3.5\" fill=\"{c}\"/>"
        ),
        Shape::Square => write!(
            o,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"7\" height=\"7\" fill=\"{c}\"/>",
            x - 3.5,
            y - 3.5
        ),
        Shape::Diamond => write!(
            o,
            "<polygon points=\"{x:.2},{:.2} {:.2},{y:.2} {x:.2},{:.2} {:.2},{y:.2}\" fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"/>",
            y - 4.5,
            x + 4.5,
            y + 4.5,
            x - 4.5
        ),
    }
    .unwrap();
}

/// Thins a long series to at most about `max` points for drawing, keeping each bucket's
/// smallest and largest y (in time order) so peaks survive; short series come back as is.
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let max = max.max(4);
    if points.len() <= max {
        return points.to_vec();
    }
    let buckets = max / 2;
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for chunk in points.chunks(per) {
        let by_y = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
        let lo = chunk.iter().enumerate().min_by(|a, b| by_y(&a.1, &b.1));
        let hi = chunk.iter().enumerate().max_by(|a, b| by_y(&a.1, &b.1));
        if let (Some((i, a)), Some((j, b))) = (lo, hi) {
            match i.cmp(&j) {
                std::cmp::Ordering::Less => out.extend([*a, *b]),
                std::cmp::Ordering::Greater => out.extend([*b, *a]),
                std::cmp::Ordering::Equal => out.push(*a),
            }
        }
    }
    if let (Some(l), Some(o)) = (points.last(), out.last()) {
        if l != o {
            out.push(*l);
        }
    }
    out
}

/// Smallest and largest finite value; (0, 1) for none.
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if lo > hi {
        (0.0, 1.0)
    } else {
        (lo, hi)
    }
}

/// Escapes `& < > " '` for XML text and attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// The "nice" step (1, 2 or 5 × 10ᵏ) giving about `target` intervals over `span`.
fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Evenly spaced ticks at multiples of a nice step (1, 2 or 5 × 10ᵏ), about `target`
/// intervals, the first ≤ `lo` and the last ≥ `hi`: they cover the data range. A zero
/// range is widened (by 1, or 10 % of the value).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let (mut lo, mut hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo, hi) = (lo - d, hi + d);
    }
    let step = nice_step(hi - lo, target);
    // snap to the grid with a small tolerance so 0.30000000000000004 stays on 0.3
    let eps = 1e-9;
    let a = (lo / step + eps).floor() as i64;
    let b = (hi / step - eps).ceil() as i64;
    (a..=b.max(a + 1))
        .map(|i| {
            let v = i as f64 * step;
            if v.abs() < 1e-12 * step {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// Ticks of a log axis (data values, not logarithms): whole decades from below `lo` to
/// above `hi` (> 0), with 2 and 5 between them when the range spans two decades or less,
/// every other decade or sparser when it spans more than ten.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (lo, hi) = if lo > 0.0 && hi >= lo && hi.is_finite() {
        (lo, hi)
    } else {
        (1.0, 10.0)
    };
    let a = (lo.log10() + 1e-9).floor() as i32;
    let mut b = (hi.log10() - 1e-9).ceil() as i32;
    if b <= a {
        b = a + 1;
    }
    let decades = b - a;
    let mut out = Vec::new();
    if decades <= 2 {
        for k in a..b {
            for m in [1.0, 2.0, 5.0] {
                out.push(m * 10f64.powi(k));
            }
        }
        out.push(10f64.powi(b));
    } else {
        let every = (decades as f64 / 10.0).ceil() as i32;
        let mut k = a;
        while k < b {
            out.push(10f64.powi(k));
            k += every;
        }
        out.push(10f64.powi(k));
    }
    out
}

/// A tick label for `v` on a grid of `step`: as many decimals as the step needs, or
/// scientific notation for very small or large numbers.
pub fn format_tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let ks = (step.abs().log10() + 1e-9).floor() as i32;
    let big = v.abs().max(step.abs());
    if (1e-3..1e6).contains(&big) && ks >= -4 {
        let decimals = (-ks).max(0) as usize;
        return format!("{v:.decimals$}");
    }
    let kv = (v.abs().log10() + 1e-9).floor() as i32;
    let digits = (kv - ks).max(0) as usize;
    let s = format!("{v:.digits$e}");
    trim_mantissa(&s)
}

fn decade(v: f64) -> i32 {
    (v.log10() + 1e-9).floor() as i32
}

/// A log-axis label: plain decimals when `plain`, else `1e-6` style.
fn format_log(v: f64, plain: bool) -> String {
    if plain {
        let decimals = (-decade(v)).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        trim_mantissa(&format!("{v:.0e}"))
    }
}

fn trim_mantissa(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        _ => s.to_string(),
    }
}

/// A minimal well-formedness check of an XML document as this module writes it: every
/// opened element closes in order, there is one root element, attribute quotes balance,
/// and every `&` starts a known entity. Returns the first problem found.
pub fn check_well_formed(doc: &str) -> Result<(), String> {
    let mut stack: Vec<&str> = Vec::new();
    let mut roots = 0;
    let mut rest = doc;
    let mut offset = 0;
    loop {
        let Some(open) = rest.find('<') else {
            check_text(rest, offset)?;
            break;
        };
        check_text(&rest[..open], offset)?;
        if stack.is_empty() && !rest[..open].trim().is_empty() {
            return Err(format!("text outside the root element at byte {offset}"));
        }
        let tag_start = open + 1;
        // find the closing '>' outside quotes
        let bytes = rest.as_bytes();
        let mut i = tag_start;
        let mut quote: Option<u8> = None;
        while i < bytes.len() {
            match (quote, bytes[i]) {
                (None, b'"') | (None, b'\'') => quote = Some(bytes[i]),
                (Some(q), c) if c == q => quote = None,
                (None, b'>') => break,
                (None, b'<') => return Err(format!("'<' inside a tag at byte {}", offset + i)),
                _ => {}
            }
            i += 1;
        }
        if i >= bytes.len() {
            return Err(format!("unterminated tag at byte {}", offset + open));
        }
        let tag = &rest[tag_start..i];
        check_text(tag, offset + tag_start)?;
        if let Some(pi) = tag.strip_prefix('?') {
            if !pi.ends_with('?') {
                return Err(format!("bad processing instruction at byte {offset}"));
            }
        } else if let Some(name) = tag.strip_prefix('/') {
            let name = name.trim();
            match stack.pop() {
                Some(top) if top == name => {}
                Some(top) => {
                    return Err(format!(
                        "</{name}> closes <{top}> at byte {}",
                        offset + open
                    ))
                }
                None => return Err(format!("</{name}> with nothing open")),
            }
        } else {
            let name = tag
                .split(|c: char| c.is_whitespace() || c == '/')
                .next()
                .unwrap_or("");
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '-' || c == ':' || c == '_')
            {
                return Err(format!(
                    "bad element name '{name}' at byte {}",
                    offset + open
                ));
            }
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        offset += i + 1;
        rest = &rest[i + 1..];
    }
    if let Some(top) = stack.last() {
        return Err(format!("<{top}> never closed"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(())
}

fn check_text(s: &str, offset: usize) -> Result<(), String> {
    for (i, _) in s.match_indices('&') {
        let tail = &s[i..];
        if !["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
            .iter()
            .any(|e| tail.starts_with(e))
        {
            return Err(format!("bare '&' at byte {}", offset + i));
        }
    }
    Ok(())
}

/// A heat map of `z[j][i]` over the grid `xs[i]` × `ys[j]` (cells centred on the grid
/// points), with a colour bar from the smallest to the largest finite value; `NaN` cells
/// are left blank. Returns a standalone SVG.
pub fn heatmap_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    value_label: &str,
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
) -> String {
    let (w, h) = (760.0, 520.0);
    let (left, right, top, bottom) = (80.0, 150.0, 50.0, 60.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let finite = z.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (lo.min(0.0), lo.max(0.0) + 1.0)
    };
    // a perceptually ordered ramp (dark blue → teal → yellow), interpolated linearly
    let ramp = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let colour = |v: f64| {
        let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0) * (ramp.len() - 1) as f64;
        let i = (t.floor() as usize).min(ramp.len() - 2);
        let f = t - i as f64;
        let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
        format!(
            "#{:02x}{:02x}{:02x}",
            mix(ramp[i].0, ramp[i + 1].0),
            mix(ramp[i].1, ramp[i + 1].1),
            mix(ramp[i].2, ramp[i + 1].2)
        )
    };
    let edges = |v: &[f64]| -> Vec<f64> {
        let n = v.len();
        if n == 1 {
            return vec![v[0] - 0.5, v[0] + 0.5];
        }
        let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
        e.extend(v.windows(2).map(|p| 0.5 * (p[0] + p[1])));
        e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
        e
    };
    let (ex, ey) = (edges(xs), edges(ys));
    let (x0, x1, y0, y1) = (ex[0], ex[ex.len() - 1], ey[0], ey[ey.len() - 1]);
    let px = |x: f64| left + (x - x0) / (x1 - x0) * pw;
    let py = |y: f64| top + ph - (y - y0) / (y1 - y0) * ph;
    let mut s = format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n");
    s.push_str(&format!(
        "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    ));
    s.push_str(&format!(
        "<text x=\"{}\" y=\"28\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
        left,
        escape(title)
    ));
    s.push_str("<g class=\"data\">\n");
    for (j, row) in z.iter().enumerate().take(ys.len()) {
        for (i, v) in row.iter().enumerate().take(xs.len()) {
            if !v.is_finite() {
                continue;
            }
            let (a, b) = (px(ex[i]), px(ex[i + 1]));
            let (c, d) = (py(ey[j + 1]), py(ey[j]));
            s.push_str(&format!(
                "<rect x=\"{a:.2}\" y=\"{c:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>\n",
                (b - a).max(0.1),
                (d - c).max(0.1),
                colour(*v)
            ));
        }
    }
    s.push_str("</g>\n");
    s.push_str(&format!("<rect class=\"frame\" x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>\n"));
    for t in nice_ticks(x0, x1, 6)
        .into_iter()
        .filter(|t| *t >= x0 && *t <= x1)
    {
        let step = (x1 - x0) / 6.0;
        s.push_str(&format!(
            "<text x=\"{:.2}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
            px(t),
            top + ph + 18.0,
            escape(&format_tick(t, step))
        ));
    }
    for t in nice_ticks(y0, y1, 6)
        .into_iter()
        .filter(|t| *t >= y0 && *t <= y1)
    {
        let step = (y1 - y0) / 6.0;
        s.push_str(&format!(
            "<text x=\"{}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>\n",
            left - 6.0,
            py(t) + 4.0,
            escape(&format_tick(t, step))
        ));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
        left + pw / 2.0,
        h - 18.0,
        escape(x_label)
    ));
    s.push_str(&format!("<text x=\"0\" y=\"0\" text-anchor=\"middle\" transform=\"translate(18 {}) rotate(-90)\">{}</text>\n", top + ph / 2.0, escape(y_label)));
    // colour bar
    let (bx, bw) = (left + pw + 30.0, 18.0);
    for k in 0..50 {
        let v = lo + (hi - lo) * (k as f64 + 0.5) / 50.0;
        let y = top + ph - ph * (k as f64 + 1.0) / 50.0;
        s.push_str(&format!(
            "<rect x=\"{bx}\" y=\"{y:.2}\" width=\"{bw}\" height=\"{:.2}\" fill=\"{}\"/>\n",
            ph / 50.0 + 0.5,
            colour(v)
        ));
    }
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">{}</text>\n",
        bx + bw + 4.0,
        top + 10.0,
        escape(&format!("{hi:.4e}"))
    ));
    s.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">{}</text>\n",
        bx + bw + 4.0,
        top + ph,
        escape(&format!("{lo:.4e}"))
    ));
    s.push_str(&format!("<text x=\"0\" y=\"0\" text-anchor=\"middle\" transform=\"translate({} {}) rotate(-90)\">{}</text>\n", bx + bw + 60.0, top + ph / 2.0, escape(value_label)));
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_chart() -> Chart {
        let mut a = Panel::new("|w| [m]");
        a.log_y = true;
        a.series.push(Series::line(
            "probe <1> & \"2\"",
            (1..50)
                .map(|i| (i as f64, 1e-5 * (1.0 + i as f64)))
                .collect(),
        ));
        a.marker(10.0, "robot's spot");
        let mut b = Panel::new("phase [°]");
        b.series.push(
            Series::points(
                "pts",
                vec![(1.0, -90.0), (20.0, 0.0), (49.0, 180.0)],
                Shape::Diamond,
            )
            .with_style(Style::LinePoints(Shape::Square)),
        );
        Chart::new("FRF & phase", "f [Hz]").panel(a).panel(b)
    }

    #[test]
    fn svg_is_well_formed_and_escaped() {
        let chart = sample_chart();
        let svg = chart.to_svg();
        check_well_formed(&svg).unwrap();
        // 800 px of panels plus the legend beside them
        let w = chart.total_width();
        assert!(w > 800.0 && w == w.round(), "{w}");
        assert!(svg.contains(&format!("width=\"{w}\"")));
        assert!(svg.contains(&format!("viewBox=\"0 0 {w} ")));
        assert!(svg.contains("font-family=\"sans-serif\""));
        assert!(svg.contains("probe &lt;1&gt; &amp; &quot;2&quot;"));
        assert!(svg.contains("robot&apos;s spot"));
        assert_eq!(svg.matches("<g class=\"panel\"").count(), 2);
        assert!(svg.matches("<polyline").count() >= 2);
    }

    #[test]
    fn the_checker_catches_broken_documents() {
        assert!(check_well_formed("<svg><g></svg>").is_err());
        assert!(check_well_formed("<svg><g></g>").is_err());
        assert!(check_well_formed("<svg>a & b</svg>").is_err());
        assert!(check_well_formed("<svg/><svg/>").is_err());
        assert!(check_well_formed("<svg a=\"x>y\"><g/></svg>").is_ok());
        assert!(check_well_formed("<?xml version=\"1.0\"?>\n<svg><text>&lt;</text></svg>").is_ok());
    }

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        for &(lo, hi) in &[
            (0.0, 7.32),
            (-0.93, 1.0),
            (3.4, 3.41),
            (1e-7, 3.3e-6),
            (12.0, 987.0),
            (5.0, 5.0),
            (-180.0, 180.0),
        ] {
            let t = nice_ticks(lo, hi, 6);
            assert!(t.len() >= 2, "{lo}..{hi}: {t:?}");
            assert!(t[0] <= lo && *t.last().unwrap() >= hi, "{lo}..{hi}: {t:?}");
            assert!(t.len() <= 13, "{lo}..{hi}: {t:?}");
            let step = t[1] - t[0];
            let m = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0, 10.0].iter().any(|n| (m - n).abs() < 1e-9),
                "step {step}"
            );
            for w in t.windows(2) {
                assert!(((w[1] - w[0]) - step).abs() < 1e-9 * step);
            }
            for v in &t {
                assert!(
                    (v / step - (v / step).round()).abs() < 1e-6,
                    "{v} off grid {step}"
                );
            }
        }
        assert_eq!(
            nice_ticks(0.0, 7.32, 8),
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
        );
    }

    #[test]
    fn log_ticks_are_decades_covering_the_range() {
        let t = log_ticks(3e-7, 2e-3);
        assert_eq!(t.first().copied(), Some(1e-7));
        assert!((t.last().unwrap() / 1e-2 - 1.0).abs() < 1e-12);
        let t = log_ticks(2.5, 40.0);
        assert!(t.contains(&5.0) && t.contains(&20.0));
        assert!(t[0] <= 2.5 && *t.last().unwrap() >= 40.0);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(format_tick(0.5, 0.5), "0.5");
        assert_eq!(format_tick(3.0, 1.0), "3");
        assert_eq!(format_tick(0.25, 0.05), "0.25");
        assert_eq!(format_tick(2e-6, 1e-6), "2e-6");
        assert_eq!(format_tick(2.5e-6, 5e-7), "2.5e-6");
        assert_eq!(format_log(1e-6, false), "1e-6");
        assert_eq!(format_log(0.02, true), "0.02");
        assert_eq!(format_log(0.001, false), "1e-3");
    }

    #[test]
    fn decimation_keeps_the_peaks_and_the_ends() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| {
                let t = i as f64 * 1e-4;
                (t, (2.0 * std::f64::consts::PI * 7.0 * t).sin() * (1.0 + t))
            })
            .collect();
        let d = decimate(&pts, 2000);
        assert!(d.len() <= 2001, "{}", d.len());
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        let peak = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(peak(&d), peak(&pts));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        assert_eq!(decimate(&pts[..10], 2000), pts[..10].to_vec());
    }

    #[test]
    fn segments_are_cut_exactly_at_the_plot_edges() {
        let r = Rect {
            left: 10.0,
            top: 0.0,
            right: 20.0,
            bottom: 10.0,
        };
        // y = x/2 from (0, 0) to (40, 20) enters at x = 10 (y 5) and leaves at y = 10 (x 20)
        let (a, b) = r.clip_segment((0.0, 0.0), (40.0, 20.0)).unwrap();
        assert!(
            (a.0 - 10.0).abs() < 1e-12 && (a.1 - 5.0).abs() < 1e-12,
            "{a:?}"
        );
        assert!(
            (b.0 - 20.0).abs() < 1e-12 && (b.1 - 10.0).abs() < 1e-12,
            "{b:?}"
        );
        assert!(r.clip_segment((0.0, 20.0), (40.0, 20.0)).is_none());
        assert_eq!(
            r.clip_segment((12.0, 1.0), (18.0, 9.0)),
            Some(((12.0, 1.0), (18.0, 9.0)))
        );
        // out and back in: two runs, each ending on the edge it crosses
        let pts = [(12.0, 5.0), (15.0, 15.0), (18.0, 5.0), (19.0, 6.0)].map(Some);
        let runs = r.clip_polyline(&pts);
        assert_eq!(runs.len(), 2, "{runs:?}");
        assert!((runs[0][1].1 - 10.0).abs() < 1e-12 && (runs[0][1].0 - 13.5).abs() < 1e-12);
        assert!((runs[1][0].0 - 16.5).abs() < 1e-12 && (runs[1][0].1 - 10.0).abs() < 1e-12);
        assert_eq!(runs[1].len(), 3);
        // a gap breaks the line
        let runs = r.clip_polyline(&[
            Some((11.0, 1.0)),
            None,
            Some((12.0, 2.0)),
            Some((13.0, 3.0)),
        ]);
        assert_eq!(runs, vec![vec![(12.0, 2.0), (13.0, 3.0)]]);
    }

    #[test]
    fn whole_number_axes_get_whole_number_ticks() {
        let t = axis_ticks(1.0, 4.0, 8, true);
        assert_eq!(t, vec![1.0, 2.0, 3.0, 4.0]);
        assert!(nice_ticks(1.0, 4.0, 8).contains(&1.5));
        assert_eq!(axis_ticks(3.0, 3.0, 8, true), vec![2.0, 3.0, 4.0]);
        assert_eq!(axis_ticks(0.0, 40.0, 8, true), nice_ticks(0.0, 40.0, 8));
        let mut p = Panel::new("f [Hz]");
        p.series
            .push(Series::line("f", vec![(1.0, 3.4), (2.0, 6.8), (3.0, 10.2)]));
        let svg = Chart::new("t", "mode n").panel(p).to_svg();
        let labels: Vec<&str> = svg
            .split("<g class=\"x-ticks\"")
            .nth(1)
            .unwrap()
            .split("</g>")
            .next()
            .unwrap()
            .split("\">")
            .skip(1)
            .map(|t| &t[..t.find('<').unwrap()])
            .filter(|t| !t.trim().is_empty())
            .collect();
        assert_eq!(labels, vec!["1", "2", "3"]);
    }

    #[test]
    fn long_titles_wrap_within_the_width() {
        assert_eq!(wrap("a bb ccc", 4), vec!["a bb", "ccc"]);
        assert_eq!(
            wrap("averyveryverylongword x", 5),
            vec!["averyveryverylongword", "x"]
        );
        let title = "Final bench with the robot of Table 3.1: shortening of the loop at the antinode of the fourth mode under a 383 g mass";
        let c = Chart::new(title, "x [m]").panel(Panel::new("y"));
        let svg = c.to_svg();
        let lines: Vec<&str> = svg
            .split("<text class=\"title\"")
            .skip(1)
            .map(|t| &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()])
            .collect();
        assert!(lines.len() >= 2, "{lines:?}");
        assert_eq!(lines.join(" "), title);
        let w = c.total_width();
        for l in &lines {
            assert!(l.chars().count() as f64 * EM_BOLD * 14.0 <= w - 20.0, "{l}");
        }
        // the plot area moves down to make room
        assert!(c.plot_area(0).1 > Chart::new("t", "x").panel(Panel::new("y")).plot_area(0).1);
    }

    #[test]
    fn bad_targets_are_refused() {
        assert!(check_target("no/such/dir/x.svg").is_err());
        assert!(check_target("x.png").is_ok());
        assert!(check_target("x.pdf").is_err());
        assert!(check_target("x.svg").is_ok());
    }
}
