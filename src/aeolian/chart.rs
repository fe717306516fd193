//! The severity plot: stacked panels of curves against wind speed, written as plain SVG
//! (lines, polylines and horizontal text only: no clipping paths, no rotated text, so any
//! viewer and converter draws it the same). Ticks come from [`crate::plot::nice_ticks`].

use crate::plot::{escape, format_tick, nice_ticks};
use std::fmt::Write as _;

const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
];
const WIDTH: f64 = 820.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 200.0;
const PANEL: f64 = 220.0;
const GAP: f64 = 70.0;
const TOP: f64 = 60.0;

/// One curve: a configuration's values, or a limit line (`limit = true`: black, dashed).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// (x, y) in data units; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawn as a dashed black limit line.
    pub limit: bool,
}

/// One panel with its own y axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y-axis label with unit, written above the panel.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// The SVG document of `panels` stacked under `title`, sharing the x axis `x_label`.
pub fn svg(title: &str, x_label: &str, panels: &[Panel]) -> String {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let xs: Vec<f64> = panels
        .iter()
        .flat_map(|p| {
            p.curves
                .iter()
                .flat_map(|c| c.points.iter().filter(finite).map(|q| q.0))
        })
        .collect();
    let (x0, x1) = range(&xs);
    let xt = nice_ticks(x0, x1, 8);
    let (xa, xb) = (xt[0], xt[xt.len() - 1]);
    let plot_w = WIDTH - LEFT - RIGHT;
    let height = TOP + panels.len() as f64 * (PANEL + GAP) + 10.0;
    let mut o = String::new();
    let _ = writeln!(o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{height}\" viewBox=\"0 0 {WIDTH} {height}\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(
        o,
        "<rect x=\"0\" y=\"0\" width=\"{WIDTH}\" height=\"{height}\" fill=\"white\"/>"
    );
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{}</text>",
        WIDTH / 2.0,
        escape(title)
    );
    for (k, p) in panels.iter().enumerate() {
        let top = TOP + k as f64 * (PANEL + GAP);
        let ys: Vec<f64> = p
            .curves
            .iter()
            .flat_map(|c| c.points.iter().filter(finite).map(|q| q.1))
            .chain([0.0])
            .collect();
        let (y0, y1) = range(&ys);
        let yt = nice_ticks(y0, y1, 5);
        let (ya, yb) = (yt[0], yt[yt.len() - 1]);
        let sx = |x: f64| LEFT + (x - xa) / (xb - xa) * plot_w;
        let sy = |y: f64| top + PANEL - (y - ya) / (yb - ya) * PANEL;
        let _ = writeln!(
            o,
            "<text x=\"{LEFT}\" y=\"{:.1}\">{}</text>",
            top - 8.0,
            escape(&p.y_label)
        );
        let _ = writeln!(
            o,
            "<rect x=\"{LEFT}\" y=\"{top:.1}\" width=\"{plot_w:.1}\" height=\"{PANEL}\" fill=\"none\" stroke=\"black\"/>"
        );
        let ystep = yt.get(1).map_or(1.0, |v| v - yt[0]);
        for &y in &yt {
            let py = sy(y);
            let _ = writeln!(
                o,
                "<line x1=\"{LEFT}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                LEFT + plot_w,
                LEFT - 6.0,
                py + 4.0,
                format_tick(y, ystep)
            );
        }
        let xstep = xt.get(1).map_or(1.0, |v| v - xt[0]);
        for &x in &xt {
            let px = sx(x);
            let _ = writeln!(
                o,
                "<line x1=\"{px:.1}\" y1=\"{:.1}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"black\"/><text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                top + PANEL,
                top + PANEL + 5.0,
                top + PANEL + 18.0,
                format_tick(x, xstep)
            );
        }
        let _ = writeln!(
            o,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            LEFT + plot_w / 2.0,
            top + PANEL + 34.0,
            escape(x_label)
        );
        let mut color = 0;
        for (j, c) in p.curves.iter().enumerate() {
            let (stroke, dash) = if c.limit {
                ("black", " stroke-dasharray=\"6 4\"")
            } else {
                color += 1;
                (COLORS[(color - 1) % COLORS.len()], "")
            };
            let pts: Vec<String> = c
                .points
                .iter()
                .filter(finite)
                .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
                .collect();
            if !pts.is_empty() {
                let _ = writeln!(
                    o,
                    "<polyline fill=\"none\" stroke=\"{stroke}\" stroke-width=\"1.5\"{dash} points=\"{}\"/>",
                    pts.join(" ")
                );
            }
            let ly = top + 12.0 + 16.0 * j as f64;
            let lx = LEFT + plot_w + 12.0;
            let _ = writeln!(
                o,
                "<line x1=\"{lx:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{stroke}\" stroke-width=\"2\"{dash}/><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
                lx + 20.0,
                lx + 26.0,
                ly + 4.0,
                escape(&c.label)
            );
        }
    }
    o.push_str("</svg>\n");
    o
}

fn range(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chart_is_well_formed_plain_svg() {
        let p = Panel {
            y_label: "y [m] <&>".into(),
            curves: vec![
                Curve {
                    label: "a".into(),
                    points: vec![(0.5, 1.0), (1.0, f64::NAN), (7.0, 3.0)],
                    limit: false,
                },
                Curve {
                    label: "limit".into(),
                    points: vec![(0.5, 2.0), (7.0, 2.0)],
                    limit: true,
                },
            ],
        };
        let doc = svg("t", "V [m/s]", &[p.clone(), p]);
        crate::plot::check_well_formed(&doc).unwrap();
        assert!(!doc.contains("clip-path") && !doc.contains("rotate(") && !doc.contains("NaN"));
    }
}
