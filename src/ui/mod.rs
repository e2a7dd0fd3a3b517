//! The desktop app's panels: 3D viewport with anchor handles, scene editor, run controls and
//! timeline, live plots with the HIC window, criteria table, files. Drawn by `draw` into any
//! `egui::Ui` — the eframe window (`crate::app`) or a test harness.

use std::collections::HashMap;

use egui::{Color32, RichText, Ui};
use glam::Vec3;

pub use crate::session::{AppState, RunResult};
pub use viewport::{Viewport, install_viewport};

mod sweep;
mod viewport;
mod viewport_gpu;

use crate::scene::{AnchorPoint, BeltNodeDesc, ContactLaw, PulseShape, Scene, SizePreset};

/// World position of a fixed belt point of belt `bi`, m (where the simulation puts it).
pub(crate) fn anchor_world(scene: &Scene, bi: usize, a: &AnchorPoint) -> Vec3 {
    let occupant = scene.belts.get(bi).map_or(0, |b| b.occupant);
    let [x, y, z] = scene.anchor_position_m(occupant, a);
    Vec3::new(x as f32, y as f32, z as f32)
}

pub(crate) fn node_anchor(node: &BeltNodeDesc) -> Option<&AnchorPoint> {
    match node {
        BeltNodeDesc::Anchor(a) | BeltNodeDesc::Retractor(a) | BeltNodeDesc::Ring { at: a, .. } => Some(a),
        _ => None,
    }
}

pub(crate) fn node_anchor_mut(node: &mut BeltNodeDesc) -> Option<&mut (f64, f64, f64)> {
    match node {
        BeltNodeDesc::Anchor(a) | BeltNodeDesc::Retractor(a) | BeltNodeDesc::Ring { at: a, .. } => match a {
            AnchorPoint::Vehicle(p) | AnchorPoint::Seat(p) => Some(p),
        },
        _ => None,
    }
}

/// A labelled number field with its unit; the text is committed on Enter or when focus leaves.
/// Returns the new value when a valid number was committed. Text that is not a number stays in
/// the field with the reason beside it (as does a value the scene refused, recorded in `errors`
/// under `key`) until it is fixed.
fn number(
    ui: &mut Ui,
    buffers: &mut HashMap<String, String>,
    errors: &mut HashMap<String, String>,
    key: &str,
    label: &str,
    value: f64,
) -> Option<f64> {
    let mut out = None;
    ui.horizontal(|ui| {
        let l = ui.label(label);
        let buf = buffers.entry(key.to_owned()).or_insert_with(|| format!("{value}"));
        let bad = errors.contains_key(key);
        let mut edit = egui::TextEdit::singleline(buf).desired_width(70.0);
        if bad {
            edit = edit.text_color(Color32::from_rgb(235, 90, 70));
        }
        let resp = ui.add(edit).labelled_by(l.id);
        if resp.lost_focus() {
            match buf.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    errors.remove(key);
                    out = Some(v);
                }
                _ => {
                    errors.insert(key.to_owned(), format!("`{}` is not a finite number", buf.trim()));
                }
            }
        }
        if !resp.has_focus()
            && out.is_none()
            && !errors.contains_key(key)
            && buf.trim().parse::<f64>().ok() != Some(value)
        {
            *buf = format!("{value}");
        }
        if let Some(e) = errors.get(key) {
            ui.colored_label(Color32::from_rgb(235, 90, 70), RichText::new(e).small());
        }
    });
    out
}

/// Sets one numeric scene field (shared by the edit, the drag handle and the what-if).
pub type Setter = crate::session::what_if::FieldSetter;

/// What the scene panel's fields did this frame: the edit, a drag of a handle, the field under the
/// pointer.
pub(crate) struct Fields<'a> {
    buffers: &'a mut HashMap<String, String>,
    errors: &'a mut HashMap<String, String>,
    edit: Option<Edit>,
    /// The key of the field that made `edit`.
    edit_key: Option<String>,
    /// A field's drag handle: (started this frame, stopped this frame).
    drag: Option<(bool, bool)>,
    /// The field under the pointer: key, label, value, setter.
    hovered: Option<(String, String, f64, Setter)>,
}

/// A number field ([`number`]) with a drag handle "<>" beside it (a drag changes the value by
/// 0.2 % of its size per pixel, at least 0.1); a committed value or a drag becomes `f.edit`.
fn field(
    ui: &mut Ui,
    f: &mut Fields<'_>,
    key: &str,
    label: &str,
    value: f64,
    set: impl Fn(&mut Scene, f64) + Send + Sync + 'static,
) {
    let set: Setter = std::sync::Arc::new(set);
    ui.horizontal(|ui| {
        if let Some(v) = number(ui, f.buffers, f.errors, key, label, value) {
            let set = set.clone();
            f.edit = Some(Box::new(move |s| set(s, v)));
            f.edit_key = Some(key.to_owned());
        }
        // Coordinate triplets (one-letter labels in a row) are dragged as handles in the viewport.
        if label.chars().count() <= 1 {
            if ui.rect_contains_pointer(ui.min_rect()) {
                f.hovered = Some((key.to_owned(), format!("belt node {key} [mm]"), value, set.clone()));
            }
            return;
        }
        let handle = ui.add(egui::Button::new("<>").small().sense(egui::Sense::click_and_drag()));
        let handle = handle.on_hover_text("drag to change; the run follows");
        if handle.dragged() || handle.drag_started() || handle.drag_stopped() {
            let step = (value.abs() * 0.002).max(0.1);
            let v = ((value + f64::from(handle.drag_delta().x) * step) * 10.0).round() / 10.0;
            if v != value {
                let set = set.clone();
                f.edit = Some(Box::new(move |s| set(s, v)));
                f.edit_key = Some(key.to_owned());
                f.buffers.remove(key);
            }
            let (started, stopped) = f.drag.unwrap_or((false, false));
            f.drag = Some((started || handle.drag_started(), stopped || handle.drag_stopped()));
        }
        if ui.rect_contains_pointer(ui.min_rect()) {
            f.hovered = Some((key.to_owned(), label.to_owned(), value, set.clone()));
        }
    });
}

/// UI-only state: text buffers of the fields, the viewport.
#[derive(Default)]
pub struct UiState {
    buffers: HashMap<String, String>,
    /// Viewport.
    pub viewport: Viewport,
    /// Wall time of the last drawn frame (for playback).
    last_time: Option<f64>,
    /// The window's own adapter (eframe), when there is a window.
    pub window_adapter: Option<String>,
    /// What the last screenshot did (filled by the screenshot callback).
    pub screenshot_note: std::sync::Arc<std::sync::Mutex<Option<String>>>,
    /// Run "what if ±δ" for the field under the pointer.
    pub what_if: bool,
    /// Why a field's text was not taken (not a number, or refused by the scene), by field key.
    field_errors: HashMap<String, String>,
    /// The window title last sent.
    title: String,
    /// The limit set the criteria table shows (None: every set that applies).
    pub limit_set: Option<String>,
    /// The channel browser's search text.
    pub channel_filter: String,
    /// The browser's plot panels: the channels ticked into each, in the order ticked (at least
    /// one panel).
    pub panels: Vec<Vec<String>>,
    /// The panel the browser's ticks go to.
    pub target_panel: usize,
    /// The video being written in the background, if one is.
    video: Option<VideoJob>,
    /// The scene panel (left) is folded away, giving its width to the viewport.
    pub hide_scene_panel: bool,
    /// The results panel (right) is folded away.
    pub hide_results_panel: bool,
}

/// A run's video written on a worker thread (its own headless renderer), with progress.
struct VideoJob {
    rx: std::sync::mpsc::Receiver<VideoMsg>,
    /// Frames written, frames.
    progress: (usize, usize),
}

enum VideoMsg {
    Progress(usize, usize),
    Done(Result<std::path::PathBuf, String>),
}

/// Size of an exported video's frames, px.
const VIDEO_SIZE: (u32, u32) = (640, 360);
/// Playback rate of an exported video, frames per second (25 frames of 2 ms: 1/20 real time).
const VIDEO_FPS: u16 = 25;
/// Time between an exported video's frames, s.
const VIDEO_STEP_S: f64 = 2e-3;

impl UiState {
    /// Writes the shown run as an animated PNG, `SCENE_video.png` beside the scene, in the
    /// background: one frame every 2 ms of the run, the viewport's view, one camera for all.
    pub fn export_video(&mut self, app: &AppState) -> Result<std::path::PathBuf, String> {
        if self.video.is_some() {
            return Err("a video is being written".into());
        }
        let Some(r) = app.result.as_ref().filter(|r| !r.frames.is_empty()) else {
            return Err("no run to export".into());
        };
        let dt = r.duration_s() / (r.frames.len().max(2) - 1) as f64;
        let stride = ((VIDEO_STEP_S / dt.max(1e-9)).round() as usize).max(1);
        let frames: Vec<crate::frame::Frame> = r.frames.iter().step_by(stride).cloned().collect();
        let path = beside_scene(&app.scene_path, "video.png");
        crate::outputs::check_file(&path).map_err(|e| format!("{}: cannot be written there: {e}", path.display()))?;
        let (tx, rx) = std::sync::mpsc::channel();
        let (view, out) = (self.viewport.view, path.clone());
        std::thread::spawn(move || {
            let write = || -> anyhow::Result<()> {
                let renderer = crate::render::Renderer::new_headless(crate::render::Msaa::Auto)?;
                let opts = crate::render::RenderOptions {
                    width: VIDEO_SIZE.0,
                    height: VIDEO_SIZE.1,
                    ..crate::render::RenderOptions::default()
                };
                let video = crate::render::video::VideoSpec {
                    format: crate::render::video::VideoFormat::AnimatedPng,
                    fps: VIDEO_FPS,
                };
                crate::render::video::write_video(&renderer, &frames, view, &opts, &video, &out, |d, n| {
                    let _ = tx.send(VideoMsg::Progress(d, n));
                })?;
                Ok(())
            };
            let r = write().map(|()| out.clone()).map_err(|e| format!("{}: {e}", out.display()));
            let _ = tx.send(VideoMsg::Done(r));
        });
        self.video = Some(VideoJob { rx, progress: (0, r.frames.len().div_ceil(stride)) });
        Ok(path)
    }

    /// The video export's progress (frames written, frames), while one runs.
    pub fn video_progress(&self) -> Option<(usize, usize)> {
        self.video.as_ref().map(|v| v.progress)
    }

    /// Takes what the video worker sent; its outcome goes to the status line when it ends.
    fn poll_video(&mut self, app: &mut AppState) {
        let Some(job) = self.video.as_mut() else { return };
        loop {
            match job.rx.try_recv() {
                Ok(VideoMsg::Progress(d, n)) => job.progress = (d, n),
                Ok(VideoMsg::Done(r)) => {
                    app.message = match r {
                        Ok(p) => format!("wrote video {}", p.display()),
                        Err(e) => format!("video failed: {e}"),
                    };
                    self.video = None;
                    return;
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => return,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    app.message = "the video worker stopped".into();
                    self.video = None;
                    return;
                }
            }
        }
    }
}

/// The scene file's name without its extension.
fn scene_stem(scene_path: &std::path::Path) -> String {
    scene_path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// An export's path beside the scene file: `SCENE_suffix`.
fn beside_scene(scene_path: &std::path::Path, suffix: &str) -> std::path::PathBuf {
    scene_path.with_file_name(format!("{}_{suffix}", scene_stem(scene_path)))
}

/// A plot's name as a file name part: lower-case letters and digits joined by `_`.
fn file_slug(name: &str) -> String {
    let slug: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    slug.split('_').filter(|w| !w.is_empty()).collect::<Vec<_>>().join("_")
}

/// Size of a plot saved as a picture, px.
const PLOT_PNG_SIZE: (u32, u32) = (1200, 700);

/// Draws `plot` (the certification pictures' layout: axes, ticks, legend) into a PNG at `path`;
/// the status line's message.
fn write_plot_png(plot: &crate::certify::Curve, path: &std::path::Path) -> String {
    if plot.series.is_empty() {
        return "nothing plotted to save".into();
    }
    let (w, h) = PLOT_PNG_SIZE;
    let prims = crate::certify::plot::layout(plot, f64::from(w), f64::from(h));
    match crate::render::plot_png::rasterize(&prims, w, h).write_png(path) {
        Ok(()) => format!("wrote {}", path.display()),
        Err(e) => format!("{}: cannot write: {e}", path.display()),
    }
}

/// What a plot says under the pointer: the nearest curve's name, its time and value; elsewhere
/// the time.
pub fn hover_readout(pos: &egui_plot::HoverPosition<'_>) -> Option<String> {
    match pos {
        egui_plot::HoverPosition::NearDataPoint { plot_name, position, .. } if !plot_name.is_empty() => {
            Some(format!("{plot_name}\nt = {:.1} ms: {}", position.x, value_text(position.y)))
        }
        egui_plot::HoverPosition::NearDataPoint { position, .. } | egui_plot::HoverPosition::Elsewhere { position } => {
            Some(format!("t = {:.1} ms", position.x))
        }
    }
}

/// A value read off a plot, to about four significant digits.
fn value_text(v: f64) -> String {
    let a = v.abs();
    let decimals = if a >= 1000.0 {
        0
    } else if a >= 100.0 {
        1
    } else if a >= 10.0 {
        2
    } else if a >= 1.0 || a == 0.0 {
        3
    } else {
        (3.0 - a.log10().floor()).min(12.0) as usize
    };
    format!("{v:.decimals$}")
}

/// Writes a window screenshot as PNG.
pub fn save_screenshot(image: &egui::ColorImage, path: &std::path::Path) -> Result<(), String> {
    let mut img = crate::render::image::Image::new(image.size[0] as u32, image.size[1] as u32, [0, 0, 0, 255]);
    for (i, c) in image.pixels.iter().enumerate() {
        img.rgba[i * 4..i * 4 + 4].copy_from_slice(&c.to_array());
    }
    img.write_png(path).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// Asks the window for a screenshot saved to `path` (closing the window afterwards if asked).
pub fn request_screenshot(
    ctx: &egui::Context,
    path: std::path::PathBuf,
    note: std::sync::Arc<std::sync::Mutex<Option<String>>>,
    close: bool,
) {
    let c = ctx.clone();
    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(egui::ScreenshotCallback::new(move |img| {
        let msg = match save_screenshot(&img, &path) {
            Ok(()) => format!("screenshot {}", path.display()),
            Err(e) => e,
        };
        if let Ok(mut n) = note.lock() {
            *n = Some(msg);
        }
        if close {
            c.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        c.request_repaint();
    })));
}

/// Draws the whole app into `ui`.
pub fn draw(ui: &mut Ui, app: &mut AppState, st: &mut UiState) {
    let ctx = ui.ctx().clone();
    if let Some(note) = st.screenshot_note.lock().ok().and_then(|mut n| n.take()) {
        app.message = note;
    }
    if app.poll() {
        st.viewport.invalidate();
    }
    let title = app.title();
    if title != st.title {
        ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
        st.title = title;
    }
    let now = ctx.input(|i| i.time);
    if let Some(last) = st.last_time {
        app.advance((now - last).clamp(0.0, 0.1));
    }
    st.last_time = Some(now);
    st.poll_video(app);
    let sweep_loading = app.sweep.as_ref().is_some_and(crate::session::sweep_view::SweepView::loading);
    if app.playing
        || app.busy()
        || st.video.is_some()
        || sweep_loading
        || app.what_if.as_ref().is_some_and(|w| !w.done())
    {
        ctx.request_repaint();
    }
    shortcuts(&ctx, app);
    egui::Panel::top("menu").show(ui, |ui| menu(ui, app, st));
    egui::Panel::bottom("timeline").show(ui, |ui| timeline(ui, app, st));
    // Side panels start at their default widths again for each scene file; on a narrow window
    // they start narrower (at most 20 % and 28 % of it), so the viewport keeps about half, and
    // either folds away from the menu.
    let file = app.scene_path.display().to_string();
    let width = ctx.content_rect().width();
    let (scene_w, results_w) = side_panel_widths(width);
    if !st.hide_scene_panel {
        egui::Panel::left(egui::IdSalt::new(("scene", &file))).resizable(true).default_size(scene_w).show(ui, |ui| {
            // Both ways: wide content scrolls instead of widening the panel.
            egui::ScrollArea::both().auto_shrink([false, false]).show(ui, |ui| scene_panel(ui, app, st));
        });
    }
    if !st.hide_results_panel {
        egui::Panel::right(egui::IdSalt::new(("results", &file))).resizable(true).default_size(results_w).show(
            ui,
            |ui| {
                egui::ScrollArea::both().auto_shrink([false, false]).show(ui, |ui| {
                    egui::CollapsingHeader::new("Channels").default_open(false).show(ui, |ui| {
                        channel_browser(ui, app, &mut st.channel_filter, &mut st.panels, &mut st.target_panel)
                    });
                    results_panel(ui, app, &mut st.limit_set);
                });
            },
        );
    }
    // The central panel's background is painted only around the viewport's picture, which covers
    // the rest: on a software rasteriser every layer of pixels costs (docs/performance.md).
    egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
        let full = ui.max_rect();
        let background = ui.painter().add(egui::Shape::Noop);
        let picture = egui::Frame::central_panel(ui.style())
            .fill(Color32::TRANSPARENT)
            .show(ui, |ui| viewport::viewport(ui, app, st))
            .inner;
        let fill = ui.visuals().panel_fill;
        let hole = picture.unwrap_or(egui::Rect::NOTHING);
        let shapes = rects_around(full, hole).map(|r| egui::Shape::rect_filled(r, 0.0, fill));
        ui.painter().set(background, egui::Shape::Vec(shapes.collect()));
    });
    sweep::sweep_window(&ctx, app);
}

/// `full` less `hole` as up to four rectangles, each reaching one point into `hole` (what is
/// drawn in `hole` covers that seam); `full` itself if `hole` is not inside it.
fn rects_around(full: egui::Rect, hole: egui::Rect) -> impl Iterator<Item = egui::Rect> {
    let inside = hole.is_positive() && full.contains_rect(hole);
    let parts = if inside {
        let (h, o) = (hole, 1.0);
        [
            egui::Rect::from_min_max(full.min, egui::pos2(full.max.x, h.min.y + o)),
            egui::Rect::from_min_max(egui::pos2(full.min.x, h.max.y - o), full.max),
            egui::Rect::from_min_max(egui::pos2(full.min.x, h.min.y), egui::pos2(h.min.x + o, h.max.y)),
            egui::Rect::from_min_max(egui::pos2(h.max.x - o, h.min.y), egui::pos2(full.max.x, h.max.y)),
        ]
    } else {
        [full, egui::Rect::NOTHING, egui::Rect::NOTHING, egui::Rect::NOTHING]
    };
    parts.into_iter().filter(|r| r.is_positive())
}

fn shortcuts(ctx: &egui::Context, app: &mut AppState) {
    use egui::{Key, Modifiers};
    let typing = ctx.memory(|m| m.focused().is_some());
    ctx.input_mut(|i| {
        if i.consume_key(Modifiers::COMMAND, Key::Z) {
            app.undo();
        }
        if i.consume_key(Modifiers::COMMAND, Key::Y) {
            app.redo();
        }
        if !typing {
            if i.consume_key(Modifiers::NONE, Key::Space) {
                app.playing = !app.playing;
            }
            if i.consume_key(Modifiers::NONE, Key::ArrowRight) {
                app.step_frame(1);
            }
            if i.consume_key(Modifiers::NONE, Key::ArrowLeft) {
                app.step_frame(-1);
            }
        }
    });
}

/// Default widths of the scene and results panels in a window `width` px wide.
fn side_panel_widths(width: f32) -> (f32, f32) {
    ((0.20 * width).min(300.0), (0.28 * width).min(420.0))
}

fn menu(ui: &mut Ui, app: &mut AppState, st: &mut UiState) {
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new("SeatLab").strong());
        let mut shown = !st.hide_scene_panel;
        if ui.checkbox(&mut shown, "Scene panel").changed() {
            st.hide_scene_panel = !shown;
        }
        let mut shown = !st.hide_results_panel;
        if ui.checkbox(&mut shown, "Results panel").changed() {
            st.hide_results_panel = !shown;
        }
        ui.separator();
        let (u, r) = app.can_undo_redo();
        if ui.add_enabled(u, egui::Button::new("Undo")).clicked() {
            app.undo();
        }
        if ui.add_enabled(r, egui::Button::new("Redo")).clicked() {
            app.redo();
        }
        if ui.add_enabled(app.result.is_some(), egui::Button::new("Set reference")).clicked() {
            app.set_reference();
        }
        if ui.add_enabled(app.reference.is_some(), egui::Button::new("Clear reference")).clicked() {
            app.reference = None;
        }
        ui.separator();
        let l = ui.label("path");
        ui.add(egui::TextEdit::singleline(&mut app.path_input).desired_width(220.0).hint_text("file path"))
            .labelled_by(l.id);
        let path = std::path::PathBuf::from(app.path_input.trim());
        let have = !app.path_input.trim().is_empty();
        let mut result: Option<Result<(), String>> = None;
        if ui.add_enabled(have, egui::Button::new("Open scene")).clicked() {
            result = Some(app.open_scene(&path));
            st.viewport.camera = None;
        }
        if ui.add_enabled(have, egui::Button::new("Save scene")).clicked() {
            result = Some(app.save_scene(&path));
        }
        // Recording and opening run in the background with progress; the window stays live.
        let idle = app.task_progress().is_none();
        if ui.add_enabled(have && idle, egui::Button::new("Record MCAP")).clicked() {
            app.record_in_background(&path);
        }
        if ui.add_enabled(have && idle, egui::Button::new("Open recording")).clicked() {
            app.open_recording_in_background(&path);
            st.viewport.camera = None;
            st.viewport.invalidate();
        }
        if ui.add_enabled(have, egui::Button::new("Screenshot")).clicked() {
            request_screenshot(ui.ctx(), path.clone(), st.screenshot_note.clone(), false);
        }
        let video = match st.video_progress() {
            Some((d, n)) => format!("Video {d}/{n}"),
            None => "Export video".to_owned(),
        };
        let export = ui
            .add_enabled(app.result.is_some() && st.video_progress().is_none(), egui::Button::new(video))
            .on_hover_text("the run as an animated PNG beside the scene (SCENE_video.png), written in the background");
        if export.clicked() {
            app.message = match st.export_video(app) {
                Ok(p) => format!("writing video {}...", p.display()),
                Err(e) => e,
            };
        }
        if ui
            .add_enabled(have, egui::Button::new("Open sweep"))
            .on_hover_text("a sweep's results folder (seatlab sweep --out DIR): table, scatter, correlation heat-map")
            .clicked()
        {
            result = Some(app.open_sweep(&path));
        }
        if let Some(Err(e)) = result {
            app.message = e;
        }
    });
}

fn timeline(ui: &mut Ui, app: &mut AppState, st: &mut UiState) {
    let end_ms = app.result.as_ref().map_or(0.0, RunResult::duration_s) * 1e3;
    ui.horizontal(|ui| {
        if ui.button(if app.playing { "Pause" } else { "Play" }).clicked() {
            app.playing = !app.playing;
        }
        if ui.button("Step").clicked() {
            app.step_frame(1);
        }
        if ui.button("Restart").clicked() {
            app.time_s = 0.0;
            app.playing = true;
        }
        ui.checkbox(&mut app.looping, "loop");
        ui.add(egui::Slider::new(&mut app.speed, 0.001..=1.0).logarithmic(true).suffix("x").text("speed"));
        let mut t_ms = app.time_s * 1e3;
        if let Some(v) =
            number(ui, &mut st.buffers, &mut st.field_errors, "time", "time [ms]", (t_ms * 10.0).round() / 10.0)
        {
            app.time_s = (v * 1e-3).clamp(0.0, end_ms * 1e-3);
            app.playing = false;
        }
        let w = ui.available_width().max(100.0);
        ui.spacing_mut().slider_width = w - 80.0;
        if ui.add(egui::Slider::new(&mut t_ms, 0.0..=end_ms.max(1.0)).show_value(false).text("timeline")).changed() {
            app.time_s = t_ms * 1e-3;
            app.playing = false;
        }
    });
    let events: Vec<(f64, String)> =
        app.result.as_ref().map(|r| r.events.iter().map(|e| (e.time_s, e.text.clone())).collect()).unwrap_or_default();
    if !events.is_empty() {
        // Events on the timeline: a click seeks there.
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new("events").small());
            for (t, text) in events {
                if ui.small_button(format!("{:.1} ms {text}", t * 1e3)).clicked() {
                    app.time_s = t;
                    app.playing = false;
                }
            }
        });
    }
    ui.horizontal(|ui| {
        let adapter = st.viewport.adapter();
        if let Some((what, f)) = app.task_progress() {
            let bar = match f {
                Some(f) => egui::ProgressBar::new(f as f32).text(format!("{what} {:.0} %", f * 100.0)),
                None => egui::ProgressBar::new(0.0).animate(true).text(what.to_owned()),
            };
            ui.add(bar.desired_width(200.0));
            ui.separator();
        }
        match app.progress {
            crate::session::Progress::Idle => {}
            crate::session::Progress::Settling(f) => {
                ui.add(
                    egui::ProgressBar::new(f as f32).desired_width(160.0).text(format!("settling {:.0} %", f * 100.0)),
                );
                ui.separator();
            }
            crate::session::Progress::Crash { front_s, duration_s } => {
                let frac = (front_s / duration_s.max(1e-9)) as f32;
                ui.add(egui::ProgressBar::new(frac).desired_width(160.0).text(format!(
                    "computed {:.0} of {:.0} ms",
                    front_s * 1e3,
                    duration_s * 1e3
                )));
                ui.separator();
            }
        }
        ui.label(RichText::new(&app.message).small());
        ui.separator();
        if let Some(w) = &st.window_adapter {
            ui.label(RichText::new(format!("window: {w}")).small());
            ui.separator();
        }
        ui.label(RichText::new(format!("viewport: {adapter}")).small());
        if let Some(l) = app.last_latency_s {
            ui.separator();
            ui.label(RichText::new(format!("edit to criteria {:.2} s", l)).small());
        }
    });
}

/// Sets one field of a seat suspension.
type SetSuspension = fn(&mut crate::scene::SuspensionDesc, f64);

/// An interior plate of the scene, to edit.
fn interior_slot(s: &mut Scene, kind: crate::scene::InteriorPlate) -> Option<&mut crate::scene::PlateDesc> {
    s.interior.plate_mut(kind).as_mut()
}

/// A pending scene edit from the panel.
type Edit = Box<dyn FnOnce(&mut Scene)>;

fn scene_panel(ui: &mut Ui, app: &mut AppState, st: &mut UiState) {
    let scene = app.scene.clone();
    let mut f = Fields {
        buffers: &mut st.buffers,
        errors: &mut st.field_errors,
        edit: None,
        edit_key: None,
        drag: None,
        hovered: None,
    };
    let f = &mut f;
    ui.heading(&scene.name);
    let file = app.scene_path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    ui.label(RichText::new(if app.unsaved() { format!("{file} (unsaved changes)") } else { file }).small());
    ui.checkbox(&mut st.what_if, "what if ±δ")
        .on_hover_text("the field under the pointer, run at ±1 % of its value (all cores)");
    if app.replaying.is_some() {
        ui.label(RichText::new("replaying a recording: edits re-simulate the scene").italics());
    }
    egui::CollapsingHeader::new("Occupant").default_open(true).show(ui, |ui| occupant_section(ui, &scene, f));
    egui::CollapsingHeader::new("Seat").default_open(true).show(ui, |ui| seat_section(ui, &scene, f));
    egui::CollapsingHeader::new("Belts").default_open(true).show(ui, |ui| belts_section(ui, &scene, f));
    egui::CollapsingHeader::new("Pulse").default_open(true).show(ui, |ui| pulse_section(ui, &scene, f));
    // Plates are added in front of the seated occupant (the run's first frame).
    let seated = app.result.as_ref().and_then(|r| r.frames.first());
    egui::CollapsingHeader::new("Interior").default_open(false).show(ui, |ui| interior_section(ui, &scene, seated, f));
    if !scene.airbags.is_empty() {
        egui::CollapsingHeader::new("Airbags").default_open(true).show(ui, |ui| airbag_section(ui, &scene, f));
    }
    if f.drag.is_some_and(|(started, _)| started) {
        app.begin_drag();
    }
    if let Some(e) = f.edit.take() {
        // A refused value stays in its field with the reason beside it.
        match (app.edit(e), f.edit_key.take()) {
            (Err(why), Some(k)) => {
                f.errors.insert(k, why.trim_start_matches("refused: ").to_owned());
            }
            (Ok(()), Some(k)) => {
                f.errors.remove(&k);
            }
            _ => {}
        }
    }
    if f.drag.is_some_and(|(_, stopped)| stopped) {
        app.end_drag();
    }
    if let (true, Some((key, label, value, set))) = (st.what_if, f.hovered.take()) {
        app.what_if(&key, &label, value, set);
    }
}

/// The "Occupant" section of the scene panel; a change becomes `edit`.
fn occupant_section(ui: &mut Ui, scene: &Scene, f: &mut Fields<'_>) {
    if let Some(o) = scene.occupants.first() {
        let mut size = o.size;
        egui::ComboBox::from_label("size").selected_text(format!("{size:?}")).show_ui(ui, |ui| {
            for s in [SizePreset::Female05, SizePreset::Male50, SizePreset::Male95] {
                ui.selectable_value(&mut size, s, format!("{s:?}"));
            }
        });
        if size != o.size {
            f.edit = Some(Box::new(move |s| s.occupants[0].size = size));
        }
        field(ui, f, "ua", "upper arm angle [deg]", o.posture.upper_arm_angle_deg, move |s, v| {
            s.occupants[0].posture.upper_arm_angle_deg = v
        });
        field(ui, f, "hp", "head pitch [deg]", o.posture.head_pitch_deg, move |s, v| {
            s.occupants[0].posture.head_pitch_deg = v
        });
    }
}

/// The "Seat" section of the scene panel; a change becomes `edit`.
fn seat_section(ui: &mut Ui, scene: &Scene, f: &mut Fields<'_>) {
    if let Some(seat) = &scene.seat {
        field(ui, f, "ca", "cushion angle [deg]", seat.cushion_angle_deg, move |s, v| {
            s.seat.iter_mut().for_each(|x| x.cushion_angle_deg = v)
        });
        field(ui, f, "ba", "backrest angle [deg]", seat.backrest_angle_deg, move |s, v| {
            s.seat.iter_mut().for_each(|x| x.backrest_angle_deg = v)
        });
        if let Some(h) = &seat.headrest {
            field(ui, f, "hb", "headrest backset [mm]", h.backset_mm, move |s, v| {
                s.seat.iter_mut().flat_map(|x| &mut x.headrest).for_each(|h| h.backset_mm = v)
            });
            field(ui, f, "hh", "headrest height [mm]", h.height_mm, move |s, v| {
                s.seat.iter_mut().flat_map(|x| &mut x.headrest).for_each(|h| h.height_mm = v)
            });
            field(ui, f, "ht", "headrest tilt [deg]", h.tilt_deg, move |s, v| {
                s.seat.iter_mut().flat_map(|x| &mut x.headrest).for_each(|h| h.tilt_deg = v)
            });
            if let ContactLaw::Linear { stiffness_n_per_m, .. } = h.law {
                field(ui, f, "hk", "headrest stiffness [N/m]", stiffness_n_per_m, move |s, v| {
                    for h in s.seat.iter_mut().flat_map(|x| &mut x.headrest) {
                        if let ContactLaw::Linear { stiffness_n_per_m, .. } = &mut h.law {
                            *stiffness_n_per_m = v;
                        }
                    }
                });
            }
        }
        match &seat.suspension {
            Some(sp) => {
                let fields: [(&str, &str, f64, SetSuspension); 4] = [
                    ("sk", "suspension stiffness [N/m]", sp.stiffness_n_per_m, |d, v| d.stiffness_n_per_m = v),
                    ("sc", "suspension damping [N*s/m]", sp.damping_n_s_per_m, |d, v| d.damping_n_s_per_m = v),
                    ("sd", "suspension stroke down [mm]", sp.stroke_mm.0, |d, v| d.stroke_mm.0 = v),
                    ("su", "suspension stroke up [mm]", sp.stroke_mm.1, |d, v| d.stroke_mm.1 = v),
                ];
                for (id, label, value, set) in fields {
                    field(ui, f, id, label, value, move |s, v| {
                        for d in s.seat.iter_mut().flat_map(|x| &mut x.suspension) {
                            set(d, v);
                        }
                    });
                }
            }
            None => {
                ui.label(RichText::new("no suspension (seat fixed to the vehicle)").small());
            }
        }
    } else {
        ui.label("no seat");
    }
}

/// The "Belts" section of the scene panel; a change becomes `edit`.
fn belts_section(ui: &mut Ui, scene: &Scene, f: &mut Fields<'_>) {
    for (bi, belt) in scene.belts.iter().enumerate() {
        ui.label(RichText::new(format!("{} ({} parts)", belt.name, belt.part_names.len())).strong());
        field(
            ui,
            f,
            &format!("bs{bi}"),
            &format!("{} stiffness scale [-]", belt.name),
            belt.stiffness_scale,
            move |s, v| s.belts[bi].stiffness_scale = v,
        );
        if let Some(r) = &belt.retractor {
            if let Some(p) = &r.pretensioner {
                field(
                    ui,
                    f,
                    &format!("pf{bi}"),
                    &format!("{} pretensioner limit [N]", belt.name),
                    p.force_limit_n,
                    move |s, v| {
                        if let Some(p) = s.belts[bi].retractor.as_mut().and_then(|r| r.pretensioner.as_mut()) {
                            p.force_limit_n = v;
                        }
                    },
                );
            }
            if let Some(st) = r.load_limiter.first() {
                field(
                    ui,
                    f,
                    &format!("ll{bi}"),
                    &format!("{} load limiter [N]", belt.name),
                    st.force_n,
                    move |s, v| {
                        if let Some(st) = s.belts[bi].retractor.as_mut().and_then(|r| r.load_limiter.first_mut()) {
                            st.force_n = v;
                        }
                    },
                );
            }
        }
        for (ni, node) in belt.path.iter().enumerate() {
            if let Some(a) = node_anchor(node) {
                let (AnchorPoint::Vehicle(p) | AnchorPoint::Seat(p)) = a;
                let frame = if matches!(a, AnchorPoint::Seat(_)) { "seat" } else { "vehicle" };
                // The point's name above its three fields: the panel stays narrow.
                ui.label(format!("{} (node {ni}, {frame}) [mm]", node_role(belt, ni)));
                ui.horizontal(|ui| {
                    for (axis, v) in ["x", "y", "z"].into_iter().zip([p.0, p.1, p.2]) {
                        field(ui, f, &format!("a{bi}.{ni}.{axis}"), axis, v, move |s, nv| {
                            if let Some(p) = node_anchor_mut(&mut s.belts[bi].path[ni]) {
                                match axis {
                                    "x" => p.0 = nv,
                                    "y" => p.1 = nv,
                                    _ => p.2 = nv,
                                }
                            }
                        });
                    }
                });
            }
        }
    }
}

/// What a fixed belt node is: the retractor, an anchor, or a slip ring — a D-ring when it sits
/// in the upper half of the belt's fixed points, else a buckle.
fn node_role(belt: &crate::scene::BeltDesc, ni: usize) -> &'static str {
    let z = |n: &BeltNodeDesc| node_anchor(n).map(|(AnchorPoint::Vehicle(p) | AnchorPoint::Seat(p))| p.2);
    let zs: Vec<f64> = belt.path.iter().filter_map(z).collect();
    let mid =
        0.5 * (zs.iter().copied().fold(f64::INFINITY, f64::min) + zs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    match belt.path.get(ni) {
        Some(BeltNodeDesc::Retractor(_)) => "retractor",
        Some(BeltNodeDesc::Anchor(_)) => "anchor",
        Some(n @ BeltNodeDesc::Ring { .. }) if z(n).is_some_and(|v| v > mid) => "D-ring",
        Some(BeltNodeDesc::Ring { .. } | BeltNodeDesc::BodyRing { .. }) => "buckle",
        _ => "point",
    }
}

/// The "Pulse" section of the scene panel: the shape (a change keeps Δv and duration), each
/// shape's numbers, a table pulse's rows (added and removed), a CSV pulse's path; a change
/// becomes `edit`.
fn pulse_section(ui: &mut Ui, scene: &Scene, f: &mut Fields<'_>) {
    let now = crate::session::pulse_shape_name(&scene.pulse.shape);
    let mut chosen = now;
    egui::ComboBox::from_label("pulse shape").selected_text(now).show_ui(ui, |ui| {
        for name in crate::session::PULSE_SHAPES {
            ui.selectable_value(&mut chosen, name, name);
        }
    });
    if chosen != now {
        match crate::session::pulse_as(scene, chosen) {
            Ok(shape) => {
                f.edit = Some(Box::new(move |s| s.pulse.shape = shape));
                f.edit_key = Some("pulse_shape".into());
            }
            Err(e) => {
                if chosen == "CSV file" {
                    f.buffers.insert("pcsv_wanted".into(), String::new());
                    f.buffers.insert("pcsv".into(), String::new());
                }
                f.errors.insert("pulse_shape".into(), e);
            }
        }
    } else if let Some(e) = f.errors.get("pulse_shape").filter(|_| now != "CSV file").cloned() {
        // (for "CSV file": until a file is typed below)
        ui.colored_label(Color32::from_rgb(235, 90, 70), RichText::new(e).small());
    }
    // Each number of the shape: (key, label, value, setter of the shape).
    type SetShape = fn(&mut PulseShape, f64);
    let numbers: Vec<(&str, &str, f64, SetShape)> = match scene.pulse.shape {
        PulseShape::HalfSine { delta_v_kmh, duration_ms } | PulseShape::Parabolic { delta_v_kmh, duration_ms } => vec![
            ("pdv", "Δv [km/h]", delta_v_kmh, |p, v| {
                if let PulseShape::HalfSine { delta_v_kmh, .. } | PulseShape::Parabolic { delta_v_kmh, .. } = p {
                    *delta_v_kmh = v;
                }
            }),
            ("pdt", "duration [ms]", duration_ms, |p, v| {
                if let PulseShape::HalfSine { duration_ms, .. } | PulseShape::Parabolic { duration_ms, .. } = p {
                    *duration_ms = v;
                }
            }),
        ],
        PulseShape::Constant { decel_g, duration_ms } => vec![
            ("pcg", "deceleration [g]", decel_g, |p, v| {
                if let PulseShape::Constant { decel_g, .. } = p {
                    *decel_g = v;
                }
            }),
            ("pdt", "duration [ms]", duration_ms, |p, v| {
                if let PulseShape::Constant { duration_ms, .. } = p {
                    *duration_ms = v;
                }
            }),
        ],
        PulseShape::Triangle { peak_g, peak_ms, duration_ms } => vec![
            ("ptg", "peak [g]", peak_g, |p, v| {
                if let PulseShape::Triangle { peak_g, .. } = p {
                    *peak_g = v;
                }
            }),
            ("ptp", "peak at [ms]", peak_ms, |p, v| {
                if let PulseShape::Triangle { peak_ms, .. } = p {
                    *peak_ms = v;
                }
            }),
            ("pdt", "duration [ms]", duration_ms, |p, v| {
                if let PulseShape::Triangle { duration_ms, .. } = p {
                    *duration_ms = v;
                }
            }),
        ],
        PulseShape::Trapezoid { plateau_g, rise_ms, plateau_ms, fall_ms } => vec![
            ("pzg", "plateau [g]", plateau_g, |p, v| {
                if let PulseShape::Trapezoid { plateau_g, .. } = p {
                    *plateau_g = v;
                }
            }),
            ("pzr", "rise [ms]", rise_ms, |p, v| {
                if let PulseShape::Trapezoid { rise_ms, .. } = p {
                    *rise_ms = v;
                }
            }),
            ("pzp", "plateau [ms]", plateau_ms, |p, v| {
                if let PulseShape::Trapezoid { plateau_ms, .. } = p {
                    *plateau_ms = v;
                }
            }),
            ("pzf", "fall [ms]", fall_ms, |p, v| {
                if let PulseShape::Trapezoid { fall_ms, .. } = p {
                    *fall_ms = v;
                }
            }),
        ],
        _ => Vec::new(),
    };
    for (key, label, value, set) in numbers {
        field(ui, f, key, label, value, move |s, v| set(&mut s.pulse.shape, v));
    }
    if let PulseShape::Table(points) = &scene.pulse.shape {
        pulse_table(ui, f, points);
    }
    // A CSV pulse's file; also shown when "CSV file" was chosen for another shape (no file yet).
    let csv_path = match &scene.pulse.shape {
        PulseShape::Csv(path) => Some(path.display().to_string()),
        _ if f.buffers.contains_key("pcsv_wanted") => Some(String::new()),
        _ => None,
    };
    if let Some(shown) = csv_path {
        ui.horizontal(|ui| {
            let l = ui.label("pulse file");
            let buf = f.buffers.entry("pcsv".into()).or_insert_with(|| shown.clone());
            let resp = ui
                .add(egui::TextEdit::singleline(buf).desired_width(200.0).hint_text("time_s,decel_g CSV"))
                .labelled_by(l.id);
            if resp.lost_focus() && !buf.trim().is_empty() && buf.trim() != shown {
                let p = std::path::PathBuf::from(buf.trim());
                let mut probe = scene.clone();
                probe.pulse.shape = PulseShape::Csv(p.clone());
                // The file is read now: one that cannot be read stays in the field with why.
                match crate::session::pulse_preview(&probe, 2) {
                    Some(_) => {
                        f.errors.remove("pcsv");
                        f.errors.remove("pulse_shape");
                        f.buffers.remove("pcsv_wanted");
                        f.edit = Some(Box::new(move |s| s.pulse.shape = PulseShape::Csv(p)));
                    }
                    None => {
                        f.errors.insert("pcsv".into(), format!("{}: not a readable time_s,decel_g CSV", p.display()));
                    }
                }
            }
        });
        if let Some(e) = f.errors.get("pcsv") {
            ui.colored_label(Color32::from_rgb(235, 90, 70), RichText::new(e).small());
        }
    }
    if let Some((pts, dv_kmh, peak)) = crate::session::pulse_preview(scene, 200) {
        ui.label(format!("Δv {dv_kmh:.1} km/h, peak {peak:.1} g"));
        egui_plot::Plot::new("pulse_preview").height(90.0).allow_drag(false).allow_zoom(false).show(ui, |pu| {
            pu.line(egui_plot::Line::new("decel [g]", pts));
        });
    }
    field(ui, f, "dur", "simulated duration [ms]", scene.simulation.duration_ms, move |s, v| {
        s.simulation.duration_ms = v
    });
}

/// A table pulse's rows: time and deceleration of each point, a row removed by the "−" before it, one
/// added after the last by "+ row".
fn pulse_table(ui: &mut Ui, f: &mut Fields<'_>, points: &[(f64, f64)]) {
    ui.label(RichText::new("points (time [ms], deceleration [g])").small());
    for (i, &(t, a)) in points.iter().enumerate() {
        ui.horizontal(|ui| {
            // The remove button first: a narrow panel clips the row's end.
            if ui.small_button("−").on_hover_text(format!("remove point {i}")).clicked() {
                f.edit = Some(Box::new(move |s| {
                    if let PulseShape::Table(p) = &mut s.pulse.shape {
                        if i < p.len() {
                            p.remove(i);
                        }
                    }
                }));
            }
            field(ui, f, &format!("pt{i}.t"), &format!("t{i}"), t, move |s, v| {
                if let PulseShape::Table(p) = &mut s.pulse.shape {
                    if let Some(x) = p.get_mut(i) {
                        x.0 = v;
                    }
                }
            });
            field(ui, f, &format!("pt{i}.g"), &format!("g{i}"), a, move |s, v| {
                if let PulseShape::Table(p) = &mut s.pulse.shape {
                    if let Some(x) = p.get_mut(i) {
                        x.1 = v;
                    }
                }
            });
        });
    }
    if ui.small_button("+ row").on_hover_text("a point 10 ms after the last, at 0 g").clicked() {
        f.edit = Some(Box::new(|s| {
            if let PulseShape::Table(p) = &mut s.pulse.shape {
                let t = p.last().map_or(0.0, |x| x.0 + 10.0);
                p.push((t, 0.0));
            }
        }));
    }
}

/// The "Airbags" section of the scene panel: fire time (or the sensor's delay), each vent's
/// area, the inflator's scale; a change becomes `edit`.
fn airbag_section(ui: &mut Ui, scene: &Scene, f: &mut Fields<'_>) {
    use crate::scene::AirbagTrigger;
    for (k, a) in scene.airbags.iter().enumerate() {
        ui.label(RichText::new(format!("airbag {}", a.name)).strong());
        match a.trigger {
            AirbagTrigger::Time(ms) => field(ui, f, &format!("aft{k}"), "fire time [ms]", ms, move |s, v| {
                if let Some(a) = s.airbags.get_mut(k) {
                    a.trigger = AirbagTrigger::Time(v);
                }
            }),
            AirbagTrigger::Sensor { g, delay_ms } => {
                field(ui, f, &format!("asg{k}"), "sensor threshold [g]", g, move |s, v| {
                    if let Some(a) = s.airbags.get_mut(k) {
                        a.trigger = AirbagTrigger::Sensor { g: v, delay_ms };
                    }
                });
                field(ui, f, &format!("asd{k}"), "fire delay after threshold [ms]", delay_ms, move |s, v| {
                    if let Some(a) = s.airbags.get_mut(k) {
                        a.trigger = AirbagTrigger::Sensor { g, delay_ms: v };
                    }
                });
            }
        }
        for (j, vent) in a.vents.iter().enumerate() {
            field(ui, f, &format!("av{k}_{j}"), &format!("vent {} area [mm²]", j + 1), vent.area_mm2, move |s, v| {
                if let Some(vent) = s.airbags.get_mut(k).and_then(|a| a.vents.get_mut(j)) {
                    vent.area_mm2 = v;
                }
            });
        }
        field(ui, f, &format!("ais{k}"), "inflator scale", a.inflator.scale, move |s, v| {
            if let Some(a) = s.airbags.get_mut(k) {
                a.inflator.scale = v;
            }
        });
    }
}

/// The "Interior" section of the scene panel; a change becomes `edit`.
fn interior_section(ui: &mut Ui, scene: &Scene, seated: Option<&crate::frame::Frame>, f: &mut Fields<'_>) {
    for (k, (kind, plate)) in scene.interior.plates().into_iter().enumerate() {
        let name = kind.label();
        let front = seated.and_then(|fr| front_point_m(fr, kind.faces_segments()));
        let Some(p) = plate else {
            ui.horizontal(|ui| {
                ui.label(format!("{name}: none"));
                if ui
                    .small_button(format!("add {name}"))
                    .on_hover_text("a plate ahead of the seat, to move from there")
                    .clicked()
                {
                    let plate = kind.default_plate(scene, front);
                    f.edit = Some(Box::new(move |s| *s.interior.plate_mut(kind) = Some(plate)));
                }
            });
            continue;
        };
        ui.horizontal(|ui| {
            ui.label(RichText::new(name).strong());
            if ui.small_button(format!("remove {name}")).clicked() {
                f.edit = Some(Box::new(move |s| *s.interior.plate_mut(kind) = None));
            }
        });
        field(ui, f, &format!("ix{k}"), &format!("{name} centre x [mm]"), p.center_mm.0, move |s, v| {
            interior_slot(s, kind).into_iter().for_each(|p| p.center_mm.0 = v)
        });
        field(ui, f, &format!("iz{k}"), &format!("{name} centre z [mm]"), p.center_mm.2, move |s, v| {
            interior_slot(s, kind).into_iter().for_each(|p| p.center_mm.2 = v)
        });
        field(ui, f, &format!("il{k}"), &format!("{name} half length [mm]"), p.half_length_mm, move |s, v| {
            interior_slot(s, kind).into_iter().for_each(|p| p.half_length_mm = v)
        });
        field(ui, f, &format!("iw{k}"), &format!("{name} half width [mm]"), p.half_width_mm, move |s, v| {
            interior_slot(s, kind).into_iter().for_each(|p| p.half_width_mm = v)
        });
        if let ContactLaw::Linear { stiffness_n_per_m, .. } = p.law {
            field(ui, f, &format!("ik{k}"), &format!("{name} stiffness [N/m]"), stiffness_n_per_m, move |s, v| {
                if let Some(p) = interior_slot(s, kind) {
                    if let ContactLaw::Linear { stiffness_n_per_m, .. } = &mut p.law {
                        *stiffness_n_per_m = v;
                    }
                }
            });
        }
    }
}

/// The most forward point (largest x) of the bodies named `segments` (any occupant's) in
/// `frame`, vehicle frame, m: the centre plus the body's reach along x; y and z averaged over them.
fn front_point_m(frame: &crate::frame::Frame, segments: &[&str]) -> Option<[f64; 3]> {
    let fronts: Vec<Vec3> = frame
        .bodies
        .iter()
        .filter(|b| segments.iter().any(|s| b.name == *s || b.name.ends_with(&format!(".{s}"))))
        .map(|b| {
            let q = glam::Quat::from_array(b.rotation_xyzw);
            let d = q.inverse() * Vec3::X;
            let a = Vec3::from_array(b.semi_axes_m);
            // Support of an ellipsoid along x (a superellipsoid reaches a little further).
            let reach = (a * d).length();
            Vec3::from_array(b.center_m) + Vec3::X * reach
        })
        .collect();
    if fronts.is_empty() {
        return None;
    }
    let n = fronts.len() as f32;
    let x = fronts.iter().map(|p| p.x).fold(f32::MIN, f32::max);
    let (y, z) = (fronts.iter().map(|p| p.y).sum::<f32>() / n, fronts.iter().map(|p| p.z).sum::<f32>() / n);
    Some([f64::from(x), f64::from(y), f64::from(z)])
}

/// The channel browser: every channel of the run, found by words of its name, ISO code or unit,
/// ticked into any of several plot panels (one time axis and cursor for all), the reference
/// run's same channels dashed in the same colour; a click on a panel seeks there; each panel
/// exports as CSV and PNG beside the scene.
fn channel_browser(
    ui: &mut Ui,
    app: &mut AppState,
    filter: &mut String,
    panels: &mut Vec<Vec<String>>,
    target: &mut usize,
) {
    let Some(table) = app.result.as_ref().and_then(|r| r.table.as_ref()) else {
        ui.label("no channel table for this run (an opened recording: `seatlab replay` exports its channels)");
        return;
    };
    if panels.is_empty() {
        panels.push(Vec::new());
    }
    *target = (*target).min(panels.len() - 1);
    let dummy = crate::run::dummy_of(&app.scene);
    let iso =
        |name: &str| dummy.and_then(|d| crate::run::iso_mme::iso_channel(name, d)).map(|c| c.code).unwrap_or_default();
    ui.horizontal(|ui| {
        let l = ui.label("channel search");
        ui.add(egui::TextEdit::singleline(filter).hint_text("head acc, airbag, N*m, HEAD0000").desired_width(180.0))
            .labelled_by(l.id);
    });
    // Which panel the ticks go to; panels added and removed.
    ui.horizontal_wrapped(|ui| {
        ui.label("ticks go to");
        for k in 0..panels.len() {
            ui.selectable_value(target, k, format!("panel {}", k + 1));
        }
        if ui.small_button("+ panel").clicked() {
            panels.push(Vec::new());
            *target = panels.len() - 1;
        }
        if panels.len() > 1 && ui.small_button(format!("remove panel {}", *target + 1)).clicked() {
            panels.remove(*target);
            *target = target.saturating_sub(1);
        }
    });
    let words: Vec<String> = filter.split_whitespace().map(str::to_lowercase).collect();
    let matches: Vec<usize> = (0..table.names.len())
        .filter(|&i| {
            let n = &table.names[i];
            let hay = format!("{} {} {}", n, iso(n), crate::channels::unit_of(n)).to_lowercase();
            words.iter().all(|w| hay.contains(w.as_str()))
        })
        .collect();
    ui.label(format!("{} of {} channels", matches.len(), table.names.len()));
    let plotted = &mut panels[*target];
    // A tree by body part or element (the name's first word: head, thorax, joint, belt,
    // contact, airbag, …); searching opens every branch that matches.
    let mut groups: Vec<(&str, Vec<usize>)> = Vec::new();
    for &i in &matches {
        let part = table.names[i].split('.').next().unwrap_or("");
        match groups.iter_mut().find(|(g, _)| *g == part) {
            Some((_, v)) => v.push(i),
            None => groups.push((part, vec![i])),
        }
    }
    let searching = !words.is_empty();
    egui::ScrollArea::vertical().id_salt("channel_list").max_height(220.0).show(ui, |ui| {
        for (part, members) in &groups {
            let ticked = members.iter().filter(|&&i| plotted.contains(&table.names[i])).count();
            let title = if ticked > 0 {
                format!("{part} ({}, {ticked} ticked)", members.len())
            } else {
                format!("{part} ({})", members.len())
            };
            let mut header = egui::CollapsingHeader::new(title).id_salt(("channel_group", *part));
            if searching {
                header = header.open(Some(true));
            }
            header.show(ui, |ui| {
                for &i in members.iter().take(400) {
                    let name = &table.names[i];
                    let mut on = plotted.contains(name);
                    let code = iso(name);
                    let label = format!(
                        "{name} [{}]{}",
                        crate::channels::unit_of(name),
                        if code.is_empty() { String::new() } else { format!("  {code}") }
                    );
                    if ui.checkbox(&mut on, label).changed() {
                        if on {
                            plotted.push(name.clone());
                        } else {
                            plotted.retain(|p| p != name);
                        }
                    }
                }
            });
        }
    });
    let step = (1e-3 / table.dt_s).round().max(1.0) as usize;
    let curve = |t: &crate::criteria::ChannelTable, name: &str| -> Option<Vec<[f64; 2]>> {
        let col = t.get(name)?;
        Some(col.iter().enumerate().step_by(step).map(|(k, v)| [(t.t0_s + k as f64 * t.dt_s) * 1e3, *v]).collect())
    };
    let reference = app.reference.as_ref().and_then(|r| r.table.as_ref());
    let mut seek_ms = None;
    let mut message = None;
    for (k, plotted) in panels.iter_mut().enumerate() {
        if plotted.is_empty() {
            continue;
        }
        ui.label(RichText::new(format!("panel {}", k + 1)).strong());
        let legend: Vec<(String, Color32, bool)> = plotted
            .iter()
            .enumerate()
            .flat_map(|(c, name)| {
                let unit = crate::channels::unit_of(name);
                let mut v = vec![(format!("{name} [{unit}]"), curve_colour(c), false)];
                if reference.is_some_and(|t| t.get(name).is_some()) {
                    v.push((format!("{name} (ref)"), curve_colour(c), true));
                }
                v
            })
            .collect();
        legend_row(ui, &legend);
        // One time axis and cursor for every panel; the wheel scrolls the panel (Ctrl+wheel
        // zooms, drag pans, double-click restores).
        egui_plot::Plot::new(format!("channel_browser_plot_{k}"))
            .height(170.0)
            .x_grid_spacer(egui_plot::uniform_grid_spacer(axis_grid))
            .y_grid_spacer(egui_plot::uniform_grid_spacer(axis_grid))
            .x_axis_label("time [ms]")
            .allow_scroll(false)
            .link_axis(egui::Id::unique("channel_panels"), [true, false])
            .link_cursor(egui::Id::unique("channel_panels"), [true, false])
            .label_formatter(hover_readout)
            .show(ui, |pu| {
                if pu.response().clicked() {
                    seek_ms = pu.pointer_coordinate().map(|p| p.x);
                }
                for (c, name) in plotted.iter().enumerate() {
                    let unit = crate::channels::unit_of(name);
                    if let Some(pts) = curve(table, name) {
                        pu.line(egui_plot::Line::new(format!("{name} [{unit}]"), pts).color(curve_colour(c)));
                    }
                    if let Some(pts) = reference.and_then(|t| curve(t, name)) {
                        pu.line(
                            egui_plot::Line::new(format!("{name} (ref)"), pts)
                                .color(curve_colour(c))
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                    }
                }
                pu.vline(egui_plot::VLine::new("", app.time_s * 1e3).color(NOW_COLOUR));
            });
        ui.horizontal(|ui| {
            let n = k + 1;
            if ui.button(format!("Clear panel {n}")).clicked() {
                plotted.clear();
            }
            let suffix = if k == 0 { String::new() } else { format!("_{n}") };
            if ui.button(format!("Export panel {n} CSV")).clicked() {
                let path = beside_scene(&app.scene_path, &format!("channels{suffix}.csv"));
                message = Some(match crate::session::write_channels_csv(table, plotted, &path) {
                    Ok(()) => format!("wrote {}", path.display()),
                    Err(e) => format!("{}: {e}", path.display()),
                });
            }
            if ui.button(format!("Export panel {n} PNG")).clicked() {
                let path = beside_scene(&app.scene_path, &format!("channels{suffix}.png"));
                let mut series = Vec::new();
                for name in plotted.iter() {
                    let unit = crate::channels::unit_of(name);
                    for (t, label) in [(Some(table), format!("{name} [{unit}]")), (reference, format!("{name} (ref)"))]
                    {
                        if let Some(pts) = t.and_then(|t| curve(t, name)) {
                            series.push((
                                label,
                                pts.iter().map(|p| p[0]).collect(),
                                pts.iter().map(|p| p[1]).collect(),
                            ));
                        }
                    }
                }
                let plot = crate::certify::Curve {
                    title: format!("{}: channels, panel {n}", scene_stem(&app.scene_path)),
                    x_label: "time [ms]".into(),
                    y_label: "value (unit per curve)".into(),
                    series,
                    boxes: Vec::new(),
                };
                message = Some(write_plot_png(&plot, &path));
            }
        });
    }
    let end_s = table.dt_s * table.columns.first().map_or(0, Vec::len) as f64;
    if let Some(m) = message {
        app.message = m;
    }
    if let Some(t) = seek_ms {
        app.time_s = (t * 1e-3).clamp(0.0, end_s);
        app.playing = false;
    }
}

/// The colour of a plot's `k`-th curve (its reference run's curve takes the same, dashed).
fn curve_colour(k: usize) -> Color32 {
    const PALETTE: [Color32; 8] = [
        Color32::from_rgb(70, 140, 230),
        Color32::from_rgb(230, 90, 70),
        Color32::from_rgb(120, 200, 80),
        Color32::from_rgb(200, 110, 220),
        Color32::from_rgb(240, 180, 40),
        Color32::from_rgb(60, 200, 200),
        Color32::from_rgb(240, 130, 180),
        Color32::from_rgb(170, 150, 110),
    ];
    PALETTE[k % PALETTE.len()]
}

/// Grid steps giving about four labelled lines over the visible range whatever the plot's
/// height: the largest step 1, 2 or 5 × 10^k, then its half (or 2/5) and its tenth.
fn nice_steps(range: f64) -> [f64; 3] {
    let raw = (range.abs() / 4.0).max(1e-12);
    let pow = 10f64.powf(raw.log10().floor());
    let major = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * pow).find(|s| *s >= raw).unwrap_or(10.0 * pow);
    let mid = if (major / pow - 2.0).abs() < 1e-9 { major / 2.0 } else { major / 5.0 };
    [major, mid, major / 10.0]
}

/// An axis grid from [`nice_steps`]: labelled lines on a small plot (egui_plot's default
/// 10× steps leave a 130 px plot with only "0").
fn axis_grid(input: egui_plot::GridInput) -> [f64; 3] {
    nice_steps(input.bounds.1 - input.bounds.0)
}

/// The time cursor's colour (not a curve's).
const NOW_COLOUR: Color32 = Color32::from_gray(200);

/// A plot's legend as a row above it (outside the curves): a coloured line, dashed for a
/// reference curve, and the name.
fn legend_row(ui: &mut Ui, entries: &[(String, Color32, bool)]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        for (name, colour, dashed) in entries {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(18.0, 10.0), egui::Sense::hover());
            let y = rect.center().y;
            let stroke = egui::Stroke::new(2.0, *colour);
            if *dashed {
                for k in 0..3 {
                    let x = rect.left() + 7.0 * k as f32;
                    ui.painter().line_segment([egui::pos2(x, y), egui::pos2(x + 4.0, y)], stroke);
                }
            } else {
                ui.painter().line_segment([egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)], stroke);
            }
            ui.label(RichText::new(name).small());
            ui.add_space(6.0);
        }
    });
}

fn results_panel(ui: &mut Ui, app: &mut AppState, chosen_set: &mut Option<String>) {
    // With several occupants: whose plots and criteria are shown.
    let names: Vec<String> =
        app.result.as_ref().map(|r| r.occupants.iter().map(|o| o.name.clone()).collect()).unwrap_or_default();
    if names.len() > 1 {
        let mut k = app.occupant.min(names.len() - 1);
        egui::ComboBox::from_label("occupant shown").selected_text(names[k].as_str()).show_ui(ui, |ui| {
            for (i, n) in names.iter().enumerate() {
                ui.selectable_value(&mut k, i, n.as_str());
            }
        });
        if k != app.occupant {
            app.select_occupant(k);
        }
    }
    let Some(r) = &app.result else {
        ui.label(if app.busy() { "simulating..." } else { "no run" });
        return;
    };
    if let Some(e) = &r.error {
        ui.colored_label(Color32::from_rgb(220, 80, 60), e);
    }
    let t_ms = app.time_s * 1e3;
    let hic = r.hic_window_ms();
    let mut groups: Vec<&str> = Vec::new();
    for (g, _, _) in &r.series.curves {
        if !groups.contains(&g.as_str()) {
            groups.push(g);
        }
    }
    let mut seek_ms: Option<f64> = None;
    for g in groups {
        ui.horizontal(|ui| {
            ui.label(RichText::new(g).strong());
            if ui.small_button("CSV").on_hover_text("save this plot's curves beside the scene").clicked() {
                let path = beside_scene(&app.scene_path, &format!("{}.csv", file_slug(g)));
                app.message = match crate::session::write_series_csv(&r.series, g, &path) {
                    Ok(()) => format!("wrote {}", path.display()),
                    Err(e) => format!("{}: {e}", path.display()),
                };
            }
            if ui.small_button("PNG").on_hover_text("save this plot as a picture beside the scene").clicked() {
                let path = beside_scene(&app.scene_path, &format!("{}.png", file_slug(g)));
                let series = r
                    .series
                    .curves
                    .iter()
                    .filter(|(cg, _, _)| cg == g)
                    .map(|(_, name, ys)| (name.clone(), r.series.t_ms.clone(), ys.clone()))
                    .collect();
                let plot = crate::certify::Curve {
                    title: format!("{}: {g}", scene_stem(&app.scene_path)),
                    x_label: "time [ms]".into(),
                    y_label: g.to_owned(),
                    series,
                    boxes: Vec::new(),
                };
                app.message = write_plot_png(&plot, &path);
            }
        });
        // The legend above the plot, not over its curves; each reference curve dashed in its
        // curve's colour.
        let names: Vec<&String> = r.series.curves.iter().filter(|(cg, _, _)| cg == g).map(|(_, n, _)| n).collect();
        let mut legend: Vec<(String, Color32, bool)> =
            names.iter().enumerate().map(|(c, n)| ((*n).clone(), curve_colour(c), false)).collect();
        if app.reference.as_ref().is_some_and(|refr| refr.series.curves.iter().any(|(cg, _, _)| cg == g)) {
            legend.push(("dashed: reference".into(), Color32::from_gray(160), true));
        }
        let hic_band = hic.filter(|_| g.starts_with("acceleration"));
        if let Some((a, b)) = hic_band {
            legend.push((format!("HIC15 window {a:.1}–{b:.1} ms (shaded)"), Color32::from_rgb(200, 120, 120), false));
        }
        legend_row(ui, &legend);
        // The wheel scrolls the panel, not the plot (Ctrl+wheel zooms, drag pans, double-click
        // restores); a click seeks the run to that time.
        let plot = egui_plot::Plot::new(format!("plot_{g}"))
            .height(130.0)
            .x_grid_spacer(egui_plot::uniform_grid_spacer(axis_grid))
            .y_grid_spacer(egui_plot::uniform_grid_spacer(axis_grid))
            .x_axis_label("time [ms]")
            .allow_scroll(false)
            .link_cursor(egui::Id::unique("standard_plots"), [true, false])
            .label_formatter(hover_readout);
        plot.show(ui, |pu| {
            if pu.response().clicked() {
                seek_ms = pu.pointer_coordinate().map(|p| p.x);
            }
            if let Some((a, b)) = hic_band {
                pu.span(egui_plot::Span::new("", a..=b).fill(Color32::from_rgba_unmultiplied(200, 120, 120, 40)));
            }
            let colour = |name: &str| names.iter().position(|n| n.as_str() == name).map_or(Color32::GRAY, curve_colour);
            for (cg, name, ys) in &r.series.curves {
                if cg == g {
                    let pts: Vec<[f64; 2]> = r.series.t_ms.iter().zip(ys).map(|(t, y)| [*t, *y]).collect();
                    pu.line(egui_plot::Line::new(name.clone(), pts).color(colour(name)));
                }
            }
            if let Some(refr) = &app.reference {
                for (cg, name, ys) in &refr.series.curves {
                    if cg == g {
                        let pts: Vec<[f64; 2]> = refr.series.t_ms.iter().zip(ys).map(|(t, y)| [*t, *y]).collect();
                        pu.line(
                            egui_plot::Line::new(format!("{name} (ref)"), pts)
                                .color(colour(name))
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                    }
                }
            }
            // Events as thin unnamed lines; the timeline lists them.
            for e in &r.events {
                pu.vline(egui_plot::VLine::new("", e.time_s * 1e3).color(Color32::from_gray(140)).width(0.5));
            }
            pu.vline(egui_plot::VLine::new("", t_ms).color(NOW_COLOUR));
        });
    }
    if let Some(t) = seek_ms {
        app.time_s = (t * 1e-3).clamp(0.0, r.duration_s());
        app.playing = false;
        return;
    }
    ui.label(RichText::new("Injury criteria").strong());
    // A streaming run has no criteria yet: the previous finished run's stand in, marked.
    let shown = if r.streaming {
        ui.label(RichText::new("computing: the criteria of the previous run until this one ends").italics());
        app.previous.as_ref().and_then(|p| p.report.as_ref())
    } else {
        r.report.as_ref()
    };
    let what_if = app.what_if.as_ref().filter(|w| w.of_scene(&app.scene));
    let sens = what_if.map(crate::session::what_if::WhatIf::sensitivities).unwrap_or_default();
    if let Some(w) = what_if {
        let state = if w.done() { String::new() } else { " (running)".to_owned() };
        ui.label(format!("what if {} ± {:.3}{state}: change per unit in the last column", w.label, w.delta));
        if let Some(e) = &w.refused {
            ui.colored_label(Color32::from_rgb(220, 80, 60), e);
        }
    }
    if let Some(rep) = shown {
        let reference = app.reference.as_ref().and_then(|r| r.report.as_ref());
        // The sets that apply to this dummy and impact (the report holds only those).
        let mut sets: Vec<&str> = Vec::new();
        for r in &rep.rows {
            if let Some(set) = r.limit_set.as_deref() {
                if !sets.contains(&set) {
                    sets.push(set);
                }
            }
        }
        if chosen_set.as_deref().is_some_and(|c| !sets.contains(&c)) {
            *chosen_set = None;
        }
        egui::ComboBox::from_label("shown limit set")
            .selected_text(chosen_set.clone().unwrap_or_else(|| format!("all that apply ({})", sets.len())))
            .show_ui(ui, |ui| {
                ui.selectable_value(chosen_set, None, "all that apply");
                for set in &sets {
                    ui.selectable_value(chosen_set, Some((*set).to_owned()), *set);
                }
            });
        egui::Grid::new("criteria").striped(true).show(ui, |ui| {
            for h in ["criterion", "value", "limit set", "limit", ""] {
                ui.label(RichText::new(h).strong());
            }
            if reference.is_some() {
                ui.label(RichText::new("reference").strong());
            }
            if !sens.is_empty() {
                ui.label(RichText::new("per unit").strong());
            }
            ui.end_row();
            for (i, row) in rep.rows.iter().enumerate() {
                if chosen_set.is_some() && row.limit_set.is_some() && row.limit_set != *chosen_set {
                    continue;
                }
                ui.label(row.display_name());
                ui.label(format!("{:.3} {}", row.value, row.unit));
                // Unverified limits starred, as in the CLI.
                let star = if row.limit_verified() { "" } else { "*" };
                ui.label(format!("{}{star}", row.limit_set.as_deref().unwrap_or(""))).on_hover_text(
                    if star.is_empty() {
                        ""
                    } else {
                        "limit not verified in a source read (assets/criteria/limits.csv)"
                    },
                );
                ui.label(row.limit.map(|l| format!("{l:.3}")).unwrap_or_default());
                match row.pass {
                    Some(true) => ui.colored_label(Color32::from_rgb(60, 170, 80), "pass"),
                    Some(false) => ui.colored_label(Color32::from_rgb(220, 60, 50), "FAIL"),
                    None => ui.label(""),
                };
                if let Some(refr) = reference {
                    let same =
                        refr.rows.get(i).filter(|x| x.criterion == row.criterion && x.limit_set == row.limit_set);
                    // Larger is worse for every criterion: lower than the reference is better.
                    match same {
                        Some(x) => {
                            let d = row.value - x.value;
                            let pct = if x.value.abs() > 1e-12 {
                                format!(", {:+.1} %", 100.0 * d / x.value.abs())
                            } else {
                                String::new()
                            };
                            let text = format!("ref {:.3} ({d:+.3}{pct})", x.value);
                            let color = if d < 0.0 {
                                Color32::from_rgb(60, 170, 80)
                            } else if d > 0.0 {
                                Color32::from_rgb(220, 60, 50)
                            } else {
                                ui.visuals().text_color()
                            };
                            ui.colored_label(color, text);
                        }
                        None => {
                            ui.label("");
                        }
                    }
                }
                if let Some(x) = sens.get(i).filter(|x| x.criterion == row.criterion && x.limit_set == row.limit_set) {
                    ui.label(format!("{:+.4} {}", x.per_unit, x.unit));
                }
                ui.end_row();
            }
        });
        if rep.rows.iter().any(|r| !r.limit_verified()) {
            ui.label(RichText::new("* limit not verified in a source read (see assets/criteria/limits.csv)").small());
        }
        for (k, why) in &rep.not_evaluated {
            ui.label(RichText::new(format!("not evaluated: {k}: {why}")).small());
        }
    } else {
        ui.label("no criteria (no occupant, or the run ended before any sample)");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_steps_give_about_four_labelled_lines() {
        assert_eq!(nice_steps(8.8), [5.0, 1.0, 0.5]);
        assert_eq!(nice_steps(60.0), [20.0, 10.0, 2.0]);
        assert_eq!(nice_steps(2.5), [1.0, 0.2, 0.1]);
        for range in [0.003, 0.7, 8.8, 60.0, 1234.0, 9e5] {
            let [major, _, minor] = nice_steps(range);
            let lines = range / major;
            assert!((1.5..=4.0).contains(&lines), "{range}: {lines} lines");
            assert!((major / minor - 10.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_value_read_off_a_plot_has_about_four_significant_digits() {
        assert_eq!(value_text(8721.126), "8721");
        assert_eq!(value_text(-123.456), "-123.5");
        assert_eq!(value_text(42.345), "42.34");
        assert_eq!(value_text(1.23456), "1.235");
        assert_eq!(value_text(0.0354321), "0.03543");
        assert_eq!(value_text(0.0), "0.000");
    }

    #[test]
    fn the_hover_readout_names_the_curve_its_time_and_value() {
        let near = egui_plot::HoverPosition::NearDataPoint {
            plot_name: "belt.lap [kN]",
            position: egui_plot::PlotPoint::new(43.25, 8.7211),
            index: 432,
        };
        assert_eq!(hover_readout(&near).as_deref(), Some("belt.lap [kN]\nt = 43.2 ms: 8.721"));
        let off = egui_plot::HoverPosition::Elsewhere { position: egui_plot::PlotPoint::new(80.0, 1.0) };
        assert_eq!(hover_readout(&off).as_deref(), Some("t = 80.0 ms"));
    }

    #[test]
    fn the_central_background_covers_everything_but_the_picture() {
        let full = egui::Rect::from_min_max(egui::pos2(300.0, 30.0), egui::pos2(1100.0, 850.0));
        let hole = egui::Rect::from_min_max(egui::pos2(310.0, 60.0), egui::pos2(1090.0, 840.0));
        let parts: Vec<egui::Rect> = rects_around(full, hole).collect();
        assert_eq!(parts.len(), 4);
        // Every point of `full` is in a part or in the hole; a point well inside the hole in none.
        for x in (300..1100).step_by(7) {
            for y in (30..850).step_by(7) {
                let p = egui::pos2(x as f32 + 0.5, y as f32 + 0.5);
                let covered = parts.iter().any(|r| r.contains(p));
                assert!(covered || hole.contains(p), "{p:?} uncovered");
                assert!(!covered || !hole.shrink(1.0).contains(p), "{p:?} painted under the picture");
            }
        }
        let area: f32 = parts.iter().map(|r| r.area()).sum();
        // The parts overlap only in the four seam corners (11 x 1 points each here).
        assert!(area <= full.area() - hole.shrink(1.0).area() + 44.0, "the parts overlap: {area}");
        // No picture (still simulating): the whole panel.
        assert_eq!(rects_around(full, egui::Rect::NOTHING).collect::<Vec<_>>(), vec![full]);
    }
}
