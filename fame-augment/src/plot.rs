//! The report's figure and table: accuracy against the number of added shapes (the
//! paper's data-augmentation figure), as an SVG with one panel per task and test set, and
//! the same figures as a Markdown table.

use std::fmt::Write;

use crate::Task;
use crate::experiment::{Extra, Report, Spread, Summary};

const PANEL_W: f64 = 360.0;
const PANEL_H: f64 = 240.0;
const MARGIN_L: f64 = 56.0;
const MARGIN_T: f64 = 34.0;
const MARGIN_B: f64 = 44.0;
const GAP: f64 = 24.0;

/// Colour, dash attribute and legend name of the FAME and the jitter series.
const SERIES: [(&str, &str, &str); 2] = [
    ("#1f5fbf", "", "FAME hybrids"),
    (
        "#d9772b",
        r#" stroke-dasharray="6 4""#,
        "jittered real shapes",
    ),
];

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The rows of one task and added source, ordered by the number added, the real shapes
/// alone first.
fn series(report: &Report, task: Task, extra: Extra) -> Vec<&Summary> {
    let mut rows: Vec<&Summary> = report
        .summary
        .iter()
        .filter(|s| s.task == task && (s.extra == extra || s.extra == Extra::None))
        .collect();
    rows.sort_by_key(|s| s.added);
    rows
}

/// The SVG figure: accuracy (mean ± one standard deviation over seeds) against the number
/// of shapes added to the real training shapes, FAME hybrids against jittered copies, for
/// partial and whole test shapes.
pub fn svg(report: &Report) -> String {
    let tasks: Vec<Task> = report.tasks.iter().map(|t| t.task).collect();
    type Figure = fn(&Summary) -> Spread;
    let rows: [(&str, Figure); 2] = [
        ("partial test shapes", |s| s.partial_accuracy),
        ("whole test shapes", |s| s.whole_accuracy),
    ];
    let width = MARGIN_L + tasks.len() as f64 * (PANEL_W + GAP + MARGIN_L);
    let height = rows.len() as f64 * (PANEL_H + MARGIN_T + MARGIN_B) + 60.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (r, (row_name, figure)) in rows.iter().enumerate() {
        for (c, &task) in tasks.iter().enumerate() {
            let x0 = MARGIN_L + c as f64 * (PANEL_W + GAP + MARGIN_L);
            let y0 = MARGIN_T + r as f64 * (PANEL_H + MARGIN_T + MARGIN_B);
            let fame = series(report, task, Extra::Fame);
            let jitter = series(report, task, Extra::Jitter);
            let all: Vec<&Summary> = fame.iter().chain(&jitter).copied().collect();
            if all.is_empty() {
                continue;
            }
            let max_x = all.iter().map(|s| s.added).max().unwrap_or(1).max(1) as f64;
            let lo = all
                .iter()
                .map(|s| figure(s).mean - figure(s).std)
                .fold(f64::INFINITY, f64::min);
            let hi = all
                .iter()
                .map(|s| figure(s).mean + figure(s).std)
                .fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = (
                ((lo * 100.0 - 1.0) / 2.0).floor() * 2.0,
                ((hi * 100.0 + 1.0) / 2.0).ceil() * 2.0,
            );
            let px = |x: f64| x0 + x / max_x * PANEL_W;
            let py = |y: f64| y0 + PANEL_H - (y * 100.0 - lo) / (hi - lo).max(1e-9) * PANEL_H;
            let _ = writeln!(
                out,
                r#"<text x="{:.1}" y="{:.1}" font-weight="bold">{}: {}</text>"#,
                x0,
                y0 - 12.0,
                escape(task.category()),
                escape(row_name)
            );
            let _ = writeln!(
                out,
                r##"<rect x="{x0:.1}" y="{y0:.1}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="#888"/>"##
            );
            // y grid every 2 points (or 5 when the range is large)
            let step = if hi - lo > 20.0 { 5.0 } else { 2.0 };
            let mut y = (lo / step).ceil() * step;
            while y <= hi + 1e-9 {
                let yy = py(y / 100.0);
                let _ = writeln!(
                    out,
                    r##"<line x1="{x0:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{y:.0} %</text>"##,
                    x0 + PANEL_W,
                    x0 - 6.0,
                    yy + 4.0
                );
                y += step;
            }
            let mut xs: Vec<usize> = all.iter().map(|s| s.added).collect();
            xs.sort_unstable();
            xs.dedup();
            for x in xs {
                let xx = px(x as f64);
                let _ = writeln!(
                    out,
                    r##"<line x1="{xx:.1}" y1="{:.1}" x2="{xx:.1}" y2="{:.1}" stroke="#888"/><text x="{xx:.1}" y="{:.1}" text-anchor="middle">{x}</text>"##,
                    y0 + PANEL_H,
                    y0 + PANEL_H + 4.0,
                    y0 + PANEL_H + 17.0
                );
            }
            let _ = writeln!(
                out,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">shapes added to {} real training shapes</text>"#,
                x0 + PANEL_W / 2.0,
                y0 + PANEL_H + 34.0,
                report.tasks[c].train.len()
            );
            for (rows, (colour, dash, _), dx) in
                [(&fame, SERIES[0], -3.0), (&jitter, SERIES[1], 3.0)]
            {
                let points: Vec<(f64, Spread)> = rows
                    .iter()
                    .map(|s| (px(s.added as f64) + dx, figure(s)))
                    .collect();
                let path: Vec<String> = points
                    .iter()
                    .map(|(x, s)| format!("{x:.1},{:.1}", py(s.mean)))
                    .collect();
                let _ = writeln!(
                    out,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>"#,
                    path.join(" ")
                );
                for (x, s) in &points {
                    let _ = writeln!(
                        out,
                        r#"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="{colour}"/><circle cx="{x:.1}" cy="{:.1}" r="3.5" fill="{colour}"/>"#,
                        py(s.mean - s.std),
                        py(s.mean + s.std),
                        py(s.mean)
                    );
                }
            }
        }
    }
    // One legend for every panel, under them.
    let ly = height - 38.0;
    for (i, (colour, dash, name)) in SERIES.iter().enumerate() {
        let lx = MARGIN_L + 200.0 * i as f64;
        let _ = writeln!(
            out,
            r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{colour}" stroke-width="2"{dash}/><circle cx="{:.1}" cy="{ly:.1}" r="3.5" fill="{colour}"/><text x="{:.1}" y="{:.1}">{name}</text>"#,
            lx + 30.0,
            lx + 15.0,
            lx + 36.0,
            ly + 4.0
        );
    }
    let _ = writeln!(
        out,
        r##"<text x="{MARGIN_L}" y="{:.1}" fill="#555">per-point label accuracy, mean ± one standard deviation over {} seeds (fame-augment experiment)</text>"##,
        height - 12.0,
        report.config.seeds.len()
    );
    out.push_str("</svg>\n");
    out
}

fn pct(s: Spread) -> String {
    format!("{:.1} ± {:.1}", 100.0 * s.mean, 100.0 * s.std)
}

/// The summary as a Markdown table: one row per task, added source and share, with
/// accuracy and mIoU (percent, mean ± standard deviation over seeds) on partial and whole
/// test shapes.
pub fn markdown(report: &Report) -> String {
    let mut out = String::from(
        "| task | added | shapes added | partial: accuracy | partial: mIoU | whole: accuracy | whole: mIoU |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for task in report.tasks.iter().map(|t| t.task) {
        let mut rows: Vec<&Summary> = report.summary.iter().filter(|s| s.task == task).collect();
        rows.sort_by_key(|s| (s.extra, s.added));
        for s in rows {
            let extra = match s.extra {
                Extra::None => "none (real shapes only)",
                Extra::Fame => "FAME hybrids",
                Extra::Jitter => "jittered real shapes",
            };
            let _ = writeln!(
                out,
                "| {task} | {extra} | {} ({:.0} %) | {} | {} | {} | {} |",
                s.added,
                100.0 * s.fraction,
                pct(s.partial_accuracy),
                pct(s.partial_miou),
                pct(s.whole_accuracy),
                pct(s.whole_miou)
            );
        }
    }
    out
}
