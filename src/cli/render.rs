//! `seatlab render`: simulate a scene up to the requested times and render frames or a storyboard.

use std::path::Path;

use crate::frame::Frame;
use crate::render::{Camera, Msaa, RenderOptions, Renderer, View};
use crate::scene::Scene;

/// Parses a time like `80ms`, `0.08s` or `80` (ms).
pub fn parse_time_s(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (num, scale) = if let Some(v) = t.strip_suffix("ms") {
        (v, 1e-3)
    } else if let Some(v) = t.strip_suffix('s') {
        (v, 1.0)
    } else {
        (t, 1e-3)
    };
    num.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && *v >= 0.0)
        .map(|v| v * scale)
        .ok_or_else(|| format!("time `{s}`: expected e.g. 80ms or 0.08s, at least 0"))
}

/// Parses a sheet spec `start:end:step` (each a time) into its times.
pub fn parse_sheet(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("sheet `{s}`: expected start:end:step, e.g. 0:200:40ms"));
    }
    let unit = if parts[2].ends_with('s') && !parts[2].ends_with("ms") { "s" } else { "ms" };
    let with_unit = |p: &str| if p.ends_with('s') { p.to_owned() } else { format!("{p}{unit}") };
    let (a, b, st) =
        (parse_time_s(&with_unit(parts[0]))?, parse_time_s(&with_unit(parts[1]))?, parse_time_s(parts[2])?);
    if st <= 0.0 || b < a {
        return Err(format!("sheet `{s}`: need start ≤ end and a positive step"));
    }
    let n = ((b - a) / st + 1e-9).floor() as usize + 1;
    if n > 64 {
        return Err(format!("sheet `{s}`: {n} frames, at most 64"));
    }
    Ok((0..n).map(|k| a + k as f64 * st).collect())
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once('x').ok_or_else(|| format!("size `{s}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let p = |v: &str| v.parse::<u32>().ok().filter(|v| (16..=8192).contains(v));
    match (p(w), p(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("size `{s}`: width and height in [16, 8192]")),
    }
}

use crate::run::driver::frames_at;

/// Renders one frame or a sheet to `out`; returns the adapter description.
pub fn render_to_png(
    scene: &Scene,
    path: &Path,
    times_s: &[f64],
    view: View,
    size: (u32, u32),
    msaa: Msaa,
    out: &Path,
) -> anyhow::Result<String> {
    let frames = frames_at(scene, path, times_s)?;
    frames_to_png(&frames, view, size, msaa, out)
}

/// Renders frames (one, or a sheet of several with one camera) to `out`; returns the adapter.
pub fn frames_to_png(frames: &[Frame], view: View, size: (u32, u32), msaa: Msaa, out: &Path) -> anyhow::Result<String> {
    let renderer = Renderer::new_headless(msaa)?;
    let opts = RenderOptions { width: size.0, height: size.1, ..RenderOptions::default() };
    let img = match frames {
        [] => anyhow::bail!("no frames to render"),
        [one] => renderer.render(one, &Camera::fit(view, one), &opts)?,
        _ => renderer.sheet(frames, view, &opts, frames.len().min(6))?,
    };
    img.write_png(out).map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", out.display()))?;
    Ok(format!("{} (MSAA x{})", renderer.adapter(), renderer.samples()))
}
