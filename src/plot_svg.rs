//! Report plots as SVG: the app's curve groups (accelerations, upper neck, belt tensions) over
//! time, one panel per group, with axes, ticks in round steps, units, a legend and a time marker.

use std::fmt::Write as _;

use crate::session::Series;

const PALETTE: [&str; 8] = ["#1f5fbf", "#d9501e", "#2e9e44", "#8e44ad", "#c0392b", "#16a085", "#7f6000", "#555555"];

/// A round tick step giving about `target` intervals over `span`.
pub fn tick_step(span: f64, target: f64) -> f64 {
    let raw = (span / target.max(1.0)).max(1e-12);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].into_iter().map(|k| k * decade).find(|s| *s >= raw).unwrap_or(10.0 * decade)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn fmt_tick(v: f64, step: f64) -> String {
    let mut decimals = (-step.log10().floor()).max(0.0) as usize;
    let mantissa = step * 10f64.powi(decimals as i32);
    if (mantissa - mantissa.round()).abs() > 1e-6 {
        decimals += 1;
    }
    let s = format!("{v:.decimals$}");
    if s == "-0" { "0".to_owned() } else { s }
}

/// The SVG text of `series` as stacked panels `width_px` wide, with `title` above and a dashed
/// marker at `marker_ms` (the figure's instant) when given.
pub fn plots_svg(series: &Series, title: &str, marker_ms: Option<f64>, width_px: f64) -> String {
    let mut groups: Vec<&str> = Vec::new();
    for (g, _, _) in &series.curves {
        if !groups.contains(&g.as_str()) {
            groups.push(g);
        }
    }
    let panel_h = 0.42 * width_px;
    let (left, right, top, gap) = (0.09 * width_px, 0.2 * width_px, 0.07 * width_px, 0.09 * width_px);
    let height = top + groups.len() as f64 * (panel_h + gap);
    let font = 0.018 * width_px;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width_px:.0}" height="{height:.0}" viewBox="0 0 {width_px:.0} {height:.0}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif" font-size="{font:.1}">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        out,
        r#"<text x="{left:.1}" y="{:.1}" font-size="{:.1}">{}</text>"#,
        0.6 * top,
        1.3 * font,
        esc(title)
    );
    let (t0, t1) = (
        series.t_ms.first().copied().unwrap_or(0.0),
        series.t_ms.last().copied().unwrap_or(1.0).max(series.t_ms.first().copied().unwrap_or(0.0) + 1.0),
    );
    let plot_w = width_px - left - right;
    for (gi, group) in groups.iter().enumerate() {
        let y0 = top + gi as f64 * (panel_h + gap);
        let curves: Vec<&(String, String, Vec<f64>)> = series.curves.iter().filter(|(g, _, _)| g == group).collect();
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for (_, _, v) in &curves {
            for x in v.iter().filter(|x| x.is_finite()) {
                lo = lo.min(*x);
                hi = hi.max(*x);
            }
        }
        if hi - lo < 1e-9 {
            hi = lo + 1.0;
        }
        let ystep = tick_step(hi - lo, 5.0);
        let (lo, hi) = ((lo / ystep).floor() * ystep, (hi / ystep).ceil() * ystep);
        let xs = |t: f64| left + (t - t0) / (t1 - t0) * plot_w;
        let ys = |v: f64| y0 + panel_h - (v - lo) / (hi - lo) * panel_h;
        let _ = writeln!(
            out,
            r##"<rect x="{left:.1}" y="{y0:.1}" width="{plot_w:.1}" height="{panel_h:.1}" fill="none" stroke="#333" stroke-width="1"/>"##
        );
        let mut v = lo;
        while v <= hi + 1e-9 * ystep {
            let y = ys(v);
            let _ = writeln!(
                out,
                r##"<line x1="{left:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd" stroke-width="0.7"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                left + plot_w,
                left - 0.4 * font,
                y + 0.35 * font,
                fmt_tick(v, ystep)
            );
            v += ystep;
        }
        let xstep = tick_step(t1 - t0, 8.0);
        let mut t = (t0 / xstep).ceil() * xstep;
        while t <= t1 + 1e-9 {
            let x = xs(t);
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333" stroke-width="1"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                y0 + panel_h,
                y0 + panel_h + 0.4 * font,
                y0 + panel_h + 1.5 * font,
                fmt_tick(t, xstep)
            );
            t += xstep;
        }
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">time [ms]</text>"#,
            left + 0.5 * plot_w,
            y0 + panel_h + 2.8 * font
        );
        let _ = writeln!(
            out,
            r#"<text transform="translate({:.1},{:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
            left - 3.2 * font,
            y0 + 0.5 * panel_h,
            esc(group)
        );
        if lo < 0.0 && hi > 0.0 {
            let y = ys(0.0);
            let _ = writeln!(
                out,
                r##"<line x1="{left:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#888" stroke-width="1"/>"##,
                left + plot_w
            );
        }
        for (ci, (_, name, values)) in curves.iter().enumerate() {
            let color = PALETTE[ci % PALETTE.len()];
            let mut d = String::new();
            for (k, (t, v)) in series.t_ms.iter().zip(values.iter()).enumerate() {
                if v.is_finite() {
                    let _ = write!(d, "{}{:.2},{:.2} ", if k == 0 { "M" } else { "L" }, xs(*t), ys(*v));
                }
            }
            let _ = writeln!(out, r#"<path d="{}" fill="none" stroke="{color}" stroke-width="1.6"/>"#, d.trim_end());
            let ly = y0 + (ci as f64 + 0.8) * 1.5 * font;
            let lx = left + plot_w + 0.8 * font;
            let _ = writeln!(
                out,
                r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{color}" stroke-width="2.2"/><text x="{:.1}" y="{:.1}">{}</text>"#,
                lx + 1.8 * font,
                lx + 2.3 * font,
                ly + 0.35 * font,
                esc(name)
            );
        }
        if let Some(m) = marker_ms.filter(|m| (t0..=t1).contains(m)) {
            let x = xs(m);
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{y0:.1}" x2="{x:.1}" y2="{:.1}" stroke="#444" stroke-width="1" stroke-dasharray="4 3"/>"##,
                y0 + panel_h
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(tick_step(150.0, 8.0), 20.0);
        assert_eq!(tick_step(9.0, 5.0), 2.0);
        assert_eq!(tick_step(0.9, 5.0), 0.2);
        assert_eq!(fmt_tick(0.4, 0.2), "0.4");
        assert_eq!(fmt_tick(-0.0, 1.0), "0");
        assert_eq!(fmt_tick(7.5, 2.5), "7.5");
    }

    #[test]
    fn every_curve_is_a_path_with_a_legend_and_the_marker_is_drawn() {
        let series = Series {
            t_ms: (0..=150).map(f64::from).collect(),
            curves: vec![
                ("acceleration [g]".into(), "head".into(), (0..=150).map(|k| f64::from(k) * 0.3).collect()),
                ("acceleration [g]".into(), "chest".into(), (0..=150).map(|k| f64::from(k) * 0.2).collect()),
                ("belt tension [kN]".into(), "lap".into(), (0..=150).map(|k| -f64::from(k) * 0.01).collect()),
            ],
        };
        let svg = plots_svg(&series, "frontal <3pt>", Some(80.0), 800.0);
        assert_eq!(svg.matches("<path").count(), 3);
        assert!(svg.contains(">head</text>") && svg.contains(">lap</text>"));
        assert!(svg.contains("time [ms]") && svg.contains("frontal &lt;3pt&gt;"));
        assert_eq!(svg.matches("stroke-dasharray").count(), 2, "one marker per panel");
        assert!(svg.trim_end().ends_with("</svg>"));
    }
}
