//! `seatlab render`: simulate a scene up to the requested times and render frames or a storyboard.

use std::path::Path;

use crate::criteria::ChannelTable;
use crate::frame::Frame;
use crate::render::{Camera, FigureText, Msaa, RenderOptions, Renderer, Supersample, View};
use crate::run::driver::{frames_and_table_at, frames_at};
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
    parse_times(s, 64, "sheet")
}

/// Parses `start:end:step` (each a time; a bare number takes the step's unit) into at most `max`
/// times; `what` names the option in errors.
pub fn parse_times(s: &str, max: usize, what: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("{what} `{s}`: expected start:end:step, e.g. 0:200:40ms"));
    }
    let unit = if parts[2].ends_with('s') && !parts[2].ends_with("ms") { "s" } else { "ms" };
    let with_unit = |p: &str| if p.ends_with('s') { p.to_owned() } else { format!("{p}{unit}") };
    let (a, b, st) =
        (parse_time_s(&with_unit(parts[0]))?, parse_time_s(&with_unit(parts[1]))?, parse_time_s(parts[2])?);
    if st <= 0.0 || b < a {
        return Err(format!("{what} `{s}`: need start ≤ end and a positive step"));
    }
    let n = ((b - a) / st + 1e-9).floor() as usize + 1;
    if n > max {
        return Err(format!("{what} `{s}`: {n} frames, at most {max}"));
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

/// How to draw: view, size, MSAA, supersampling, and figure furniture.
#[derive(Clone, Debug, PartialEq)]
pub struct PictureSpec {
    /// Camera view.
    pub view: View,
    /// Size of one frame, px.
    pub size: (u32, u32),
    /// MSAA choice.
    pub msaa: Msaa,
    /// Supersampling.
    pub supersample: Supersample,
    /// A figure's title and legend (one frame only).
    pub figure: Option<FigureText>,
}

/// Renders `scene` at `times_s` to `out`, with `reference`'s bodies at the same times as a
/// ghost; a figure also writes the run's plots beside it (`NAME_plots.svg`). Returns the adapter.
pub fn render_to_png(
    scene: &Scene,
    path: &Path,
    times_s: &[f64],
    reference: Option<(&Scene, &Path)>,
    spec: &PictureSpec,
    out: &Path,
) -> anyhow::Result<String> {
    let (mut frames, table) = if spec.figure.is_some() {
        let (f, t) = frames_and_table_at(scene, path, times_s)?;
        (f, Some(t))
    } else {
        (frames_at(scene, path, times_s)?, None)
    };
    if let Some((ref_scene, ref_path)) = reference {
        let ghosts = frames_at(ref_scene, ref_path, times_s)?;
        let source =
            ref_path.file_name().map_or_else(|| ref_path.display().to_string(), |n| n.to_string_lossy().into());
        frames = frames.into_iter().zip(&ghosts).map(|(f, g)| f.with_ghost(g, &source)).collect();
    }
    let adapter = frames_to_png(&frames, spec, out)?;
    if let (Some(table), Some(fig)) = (table, &spec.figure) {
        write_plots(&table, fig, times_s.first().copied(), out)?;
    }
    Ok(adapter)
}

/// Renders `scene` at `times_s` (with `reference` as a ghost) as a video to `out`; returns the
/// files written and the adapter.
pub fn render_video(
    scene: &Scene,
    path: &Path,
    times_s: &[f64],
    reference: Option<(&Scene, &Path)>,
    spec: &PictureSpec,
    video: &crate::render::video::VideoSpec,
    out: &Path,
) -> anyhow::Result<(Vec<std::path::PathBuf>, String)> {
    let mut frames = frames_at(scene, path, times_s)?;
    if let Some((ref_scene, ref_path)) = reference {
        let ghosts = frames_at(ref_scene, ref_path, times_s)?;
        let source =
            ref_path.file_name().map_or_else(|| ref_path.display().to_string(), |n| n.to_string_lossy().into());
        frames = frames.into_iter().zip(&ghosts).map(|(f, g)| f.with_ghost(g, &source)).collect();
    }
    frames_to_video(&frames, spec, video, out)
}

/// Writes `frames` as a video to `out` (one camera for all); returns the files and the adapter.
pub fn frames_to_video(
    frames: &[Frame],
    spec: &PictureSpec,
    video: &crate::render::video::VideoSpec,
    out: &Path,
) -> anyhow::Result<(Vec<std::path::PathBuf>, String)> {
    let renderer = Renderer::new_headless(spec.msaa)?;
    let opts = RenderOptions {
        width: spec.size.0,
        height: spec.size.1,
        supersample: spec.supersample,
        ..RenderOptions::default()
    };
    let written = crate::render::video::write_video(&renderer, frames, spec.view, &opts, video, out, |_, _| {})?;
    let ss = spec.supersample.factor(renderer.samples());
    Ok((written, format!("{} (MSAA x{}, supersampling x{ss})", renderer.adapter(), renderer.samples())))
}

/// The plots of a figure: `out` with `_plots.svg` in place of its extension.
pub fn plots_path(out: &Path) -> std::path::PathBuf {
    let stem = out.file_stem().map_or_else(|| "figure".into(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}_plots.svg"))
}

/// Writes the plots of `table` beside the figure `out`.
pub fn write_plots(table: &ChannelTable, fig: &FigureText, at_s: Option<f64>, out: &Path) -> anyhow::Result<()> {
    let series = crate::session::series_from(table);
    let svg = crate::plot_svg::plots_svg(&series, &fig.title, at_s.map(|t| t * 1e3), 900.0);
    let path = plots_path(out);
    std::fs::write(&path, svg).map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
}

/// Renders frames (one, or a sheet of several with one camera) to `out`; returns the adapter.
pub fn frames_to_png(frames: &[Frame], spec: &PictureSpec, out: &Path) -> anyhow::Result<String> {
    let renderer = Renderer::new_headless(spec.msaa)?;
    let opts = RenderOptions {
        width: spec.size.0,
        height: spec.size.1,
        supersample: spec.supersample,
        figure: spec.figure.clone(),
        ..RenderOptions::default()
    };
    let img = match frames {
        [] => anyhow::bail!("no frames to render"),
        [one] => renderer.render(one, &Camera::fit(spec.view, one), &opts)?,
        _ => renderer.sheet(frames, spec.view, &opts, frames.len().min(6))?,
    };
    img.write_png(out).map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", out.display()))?;
    let ss = spec.supersample.factor(renderer.samples());
    Ok(format!("{} (MSAA x{}, supersampling x{ss})", renderer.adapter(), renderer.samples()))
}
