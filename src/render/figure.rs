//! What is drawn over a rendered picture: the time label, caption and tension legend of plain
//! images, and a figure's title, scale bar, axis triad and legend, all sized relative to the image.

use glam::Vec3;

use super::image::Image;
use super::text::{self, Align};
use super::{Camera, FigureText};
use crate::frame::{Frame, GHOST_COLOR, TENSION_SCALE_N, plate_color, tension_color_srgb8};

const INK: [u8; 4] = [20, 20, 30, 255];

/// Font size of ordinary label text for an image of this size, px.
fn base_px(width: u32, height: u32) -> f32 {
    (height.min(width * 3 / 4) as f32 / 42.0).max(9.0)
}

fn srgb8(c: [f32; 4]) -> [u8; 4] {
    let e = |v: f32| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8;
    [e(c[0]), e(c[1]), e(c[2]), 255]
}

/// Height of the label band above a plain picture (time, caption lines, tension legend), px.
pub fn label_band_px(frame: &Frame, width: u32, height: u32) -> u32 {
    let s = base_px(width, height);
    let left = text::line_height_px(1.6 * s) + frame.caption.len() as f32 * text::line_height_px(s);
    let legend = if frame.belts.is_empty() { 0.0 } else { 2.0 * text::line_height_px(s) + 0.7 * s };
    (left.max(legend) + 1.0 * s).round() as u32
}

/// Time label and caption lines top-left, with belts the tension legend top-right (the band
/// of [`label_band_px`]).
pub fn draw_labels(img: &mut Image, frame: &Frame) {
    let s = base_px(img.width, img.height);
    let pad = 0.5 * s;
    let big = 1.6 * s;
    img.text(pad, pad, &format!("t = {:.1} ms", frame.time_s * 1e3), big, Align::Left, INK);
    let mut y = pad + text::line_height_px(big);
    for line in &frame.caption {
        img.text(pad, y, line, s, Align::Left, INK);
        y += text::line_height_px(s);
    }
    if !frame.belts.is_empty() {
        let bw = (img.width as f32 * 0.25).max(6.0 * s);
        let x0 = img.width as f32 - bw - pad;
        tension_bar(img, x0, pad + text::line_height_px(s), bw, 0.7 * s, s);
    }
}

/// The belt-tension colour bar with its title above and ticks below, top-left at (x0, y0).
fn tension_bar(img: &mut Image, x0: f32, y0: f32, bw: f32, bh: f32, s: f32) {
    let n = bw.round().max(1.0) as i64;
    for i in 0..n {
        img.fill(x0 as i64 + i, y0 as i64, 1, bh.round() as i64, tension_color_srgb8(i as f32 / n as f32));
    }
    img.text(x0, y0 - text::line_height_px(s), "belt tension", s, Align::Left, INK);
    let below = y0 + bh + 0.1 * s;
    let top_kn = TENSION_SCALE_N / 1000.0;
    img.text(x0, below, "0", s, Align::Left, INK);
    img.text(x0 + 0.5 * bw, below, &format!("{:.0}", 0.5 * top_kn), s, Align::Center, INK);
    img.text(x0 + bw, below, &format!("{top_kn:.0} kN"), s, Align::Right, INK);
}

/// A length for the scale bar: the round value nearest to `target_m` among 1, 2, 5 × 10^k, m.
pub fn scale_bar_length_m(target_m: f32) -> f32 {
    let target = target_m.max(1e-4);
    let decade = 10f32.powf(target.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * decade)
        .fold(decade, |best, v| if (v.ln() - target.ln()).abs() < (best.ln() - target.ln()).abs() { v } else { best })
}

/// Pixels per metre on the screen plane of `camera` for an image of `width` × `height`.
pub fn pixels_per_m(camera: &Camera, width: u32, height: u32) -> f32 {
    let c = 0.5 * (camera.lo + camera.hi);
    let (right, _) = camera.screen_axes();
    let (x0, y0) = camera.project(c, width, height);
    let (x1, y1) = camera.project(c + right, width, height);
    ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt()
}

/// Font size of a figure's text for an image of this size, px.
fn figure_px(width: u32, height: u32) -> f32 {
    (height.min(width * 3 / 4) as f32 / 55.0).max(9.0)
}

/// Heights of a figure's bands above (title, legend) and below (scale bar, triad) the picture, px.
pub fn bands_px(frame: &Frame, fig: &FigureText, width: u32, height: u32) -> (u32, u32) {
    let s = figure_px(width, height);
    let lh = text::line_height_px(s);
    let title = if fig.title.is_empty() { 0.0 } else { text::line_height_px(1.5 * s) };
    let left = title + text::line_height_px(1.2 * s) + frame.caption.len() as f32 * lh;
    let rows = legend_entries(frame, fig).len().div_ceil(2) as f32 * lh;
    let bar = if frame.belts.is_empty() { 0.0 } else { 3.0 * lh };
    let top = left.max(rows).max(bar) + 1.6 * s;
    let bottom = 5.0 * s;
    (top.round() as u32, bottom.round() as u32)
}

/// Head trail and contact-force arrows as anti-aliased 2D lines (1 mm per 10 N) over a
/// rendered picture of `camera`.
pub fn draw_overlay_lines(img: &mut Image, frame: &Frame, camera: &Camera, overlays: super::Overlays) {
    let width_px = (img.height as f32 / 400.0).max(1.0);
    let (w, h) = (img.width, img.height);
    let at = |p: [f32; 3]| camera.project(Vec3::from_array(p), w, h);
    if overlays.head_trail {
        for w in frame.head_trail_m.windows(2) {
            img.line(at(w[0]), at(w[1]), width_px, TRAIL_INK);
        }
    }
    if overlays.contact_forces {
        for c in &frame.contacts {
            let tip = Vec3::from_array(c.point_m) + Vec3::from_array(c.force_n) * 1e-4;
            img.line(at(c.point_m), at(tip.to_array()), width_px, ARROW_INK);
        }
    }
}

const TRAIL_INK: [u8; 4] = [230, 153, 0, 255];
const ARROW_INK: [u8; 4] = [217, 26, 26, 255];

/// A figure: title, time and caption top-left, the legend in two columns and the tension bar
/// top-right (above the picture at rows `pic.0 .. pic.0 + pic.1`), the scale bar and the axis
/// triad below it.
pub fn draw_figure(img: &mut Image, frame: &Frame, camera: &Camera, fig: &FigureText, pic: (u32, u32)) {
    let s = figure_px(img.width, img.height);
    let pad = 0.8 * s;
    let big = 1.5 * s;
    let lh = text::line_height_px(s);
    let mut y = pad;
    if !fig.title.is_empty() {
        img.text(pad, y, &fig.title, big, Align::Left, INK);
        y += text::line_height_px(big);
    }
    img.text(pad, y, &format!("t = {:.1} ms", frame.time_s * 1e3), s * 1.2, Align::Left, INK);
    y += text::line_height_px(s * 1.2);
    for line in &frame.caption {
        img.text(pad, y, line, s, Align::Left, INK);
        y += lh;
    }
    // Legend: tension bar at the right edge, entries in two columns to its left.
    let mut right = img.width as f32 - pad;
    if !frame.belts.is_empty() {
        let bw = 11.0 * s;
        tension_bar(img, right - bw, pad + lh, bw, 0.7 * s, s);
        right -= bw + 2.0 * s;
    }
    let entries = legend_entries(frame, fig);
    let rows = entries.len().div_ceil(2);
    let sw = 1.6 * s;
    let col_w = |c: usize| {
        entries.iter().skip(c * rows).take(rows).map(|(_, t)| text::width_px(t, s)).fold(0.0, f32::max) + sw + 0.6 * s
    };
    let (w0, w1) = (col_w(0), col_w(1));
    for (k, (swatch, label)) in entries.iter().enumerate() {
        let (col, row) = (k / rows.max(1), k % rows.max(1));
        let x = if col == 0 { right - w1 - 1.5 * s - w0 } else { right - w1 };
        let y = pad + row as f32 * lh;
        match swatch {
            Swatch::Fill(c) => img.fill(x as i64, (y + 0.2 * lh) as i64, sw as i64, (0.6 * lh) as i64, *c),
            Swatch::Line(c) => img.line((x, y + 0.5 * lh), (x + sw, y + 0.5 * lh), (0.2 * s).max(1.5), *c),
        }
        img.text(x + sw + 0.6 * s, y, label, s, Align::Left, INK);
    }
    // Scale bar and triad in the band below the picture.
    let px_per_m = pixels_per_m(camera, img.width, pic.1);
    let bar_m = scale_bar_length_m(0.18 * img.width as f32 / px_per_m.max(1e-6));
    let bar_px = bar_m * px_per_m;
    let by = (pic.0 + pic.1) as f32 + 1.6 * s;
    let bx = pad;
    let thick = (0.25 * s).max(2.0);
    img.line((bx, by), (bx + bar_px, by), thick, INK);
    for x in [bx, bx + bar_px] {
        img.line((x, by - 0.5 * s), (x, by + 0.5 * s), thick * 0.6, INK);
    }
    let label = if bar_m >= 1.0 { format!("{bar_m:.0} m") } else { format!("{:.0} mm", bar_m * 1e3) };
    img.text(bx + 0.5 * bar_px, by + 0.5 * s, &label, s, Align::Center, INK);
    img.text(bx + bar_px + 1.0 * s, by - 0.5 * lh, "in the picture plane", 0.85 * s, Align::Left, INK);
    let triad_len = 2.6 * s;
    draw_triad(img, camera, (img.width as f32 - pad - 9.0 * s, img.height as f32 - 1.2 * s), triad_len, s);
}

/// Vehicle axes x (red), y (green), z (blue) as the camera sees them; an axis along the view is
/// a ring marked "into page" or "out of page".
fn draw_triad(img: &mut Image, camera: &Camera, origin: (f32, f32), len: f32, s: f32) {
    let (right, up) = camera.screen_axes();
    let to_eye = camera.to_eye();
    let axes =
        [("x", Vec3::X, [200, 30, 30, 255]), ("y", Vec3::Y, [30, 150, 40, 255]), ("z", Vec3::Z, [40, 70, 210, 255])];
    for (name, axis, color) in axes {
        let (dx, dy) = (axis.dot(right), -axis.dot(up));
        let tip = (origin.0 + dx * len, origin.1 + dy * len);
        if dx.hypot(dy) < 0.2 {
            let r = 0.35 * s;
            for k in 0..24 {
                let (a0, a1) = (k as f32 / 24.0 * std::f32::consts::TAU, (k + 1) as f32 / 24.0 * std::f32::consts::TAU);
                img.line(
                    (origin.0 + r * a0.cos(), origin.1 + r * a0.sin()),
                    (origin.0 + r * a1.cos(), origin.1 + r * a1.sin()),
                    0.15 * s,
                    color,
                );
            }
            let into = if axis.dot(to_eye) < 0.0 { "into page" } else { "out of page" };
            img.text(origin.0 - 0.7 * s, origin.1 - 0.5 * s, &format!("{name} {into}"), 0.85 * s, Align::Right, color);
            continue;
        }
        img.line(origin, tip, (0.18 * s).max(1.5), color);
        let (ux, uy) = (dx / dx.hypot(dy), dy / dx.hypot(dy));
        for side in [-1.0f32, 1.0] {
            let back = (tip.0 - ux * 0.5 * s - side * uy * 0.3 * s, tip.1 - uy * 0.5 * s + side * ux * 0.3 * s);
            img.line(tip, back, (0.15 * s).max(1.2), color);
        }
        let at = (tip.0 + ux * 0.5 * s, tip.1 + uy * 0.5 * s - 0.6 * s);
        img.text(at.0, at.1, name, s, Align::Center, color);
    }
}

fn legend_entries(frame: &Frame, fig: &FigureText) -> Vec<(Swatch, String)> {
    let mut entries: Vec<(Swatch, String)> = Vec::new();
    if !frame.bodies.is_empty() {
        entries.push((Swatch::Fill(srgb8(crate::frame::HEAD_COLOR)), "Hybrid III head (CG target)".to_owned()));
    }
    if let Some(g) = &fig.ghost {
        entries.push((Swatch::Fill(srgb8(GHOST_COLOR)), format!("ghost: {g}")));
    }
    if !frame.plates.is_empty() {
        entries.push((Swatch::Fill(srgb8(plate_color("cushion"))), "seat foam, headrest".to_owned()));
        entries.push((Swatch::Fill(srgb8(plate_color("floor"))), "floor, interior".to_owned()));
    }
    if !frame.hardware.is_empty() {
        entries
            .push((Swatch::Fill(srgb8(crate::frame::HARDWARE_COLOR)), "retractor, D-ring, buckle, anchors".to_owned()));
    }
    if !frame.contacts.is_empty() {
        entries.push((Swatch::Line(ARROW_INK), "contact force, 1 mm per 10 N".to_owned()));
    }
    if frame.head_trail_m.len() > 1 {
        entries.push((Swatch::Line(TRAIL_INK), "head centre path".to_owned()));
    }
    entries
}

enum Swatch {
    Fill([u8; 4]),
    Line([u8; 4]),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bar_lengths_are_round() {
        for (target, want) in [(0.19, 0.2), (0.4, 0.5), (0.13, 0.1), (0.8, 1.0), (0.031, 0.02), (3.4, 5.0)] {
            let got = scale_bar_length_m(target);
            assert!((got - want).abs() < 1e-5 * want, "{target} m -> {got} m, want {want} m");
        }
    }
}
