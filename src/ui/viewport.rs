//! The 3D viewport panel: view presets, orbit/pan/zoom, belt-anchor handles dragged in the view
//! plane, the frame drawn on the app's device through an egui-wgpu paint callback, and its labels.

use egui::{Color32, RichText, Ui};
use glam::Vec3;

use super::viewport_gpu::{Key, ViewportCallback};
use super::{AppState, UiState, anchor_world, node_anchor, node_anchor_mut};
use crate::frame::Frame;
use crate::render::{Camera, Msaa, View};

pub use super::viewport_gpu::install as install_gpu;

/// The viewport's state: camera, view preset, anchor handles and their drag.
pub struct Viewport {
    /// What the paint callbacks render on (set by [`install_viewport`]); None: nothing drawn.
    gpu: Option<String>,
    /// Bumped whenever what is shown changes without the time or camera changing (a new run).
    generation: u64,
    /// Camera (None: fit to the scene on the next frame).
    pub camera: Option<Camera>,
    /// Current view preset.
    pub view: View,
    /// Belt anchor being dragged: (belt, node).
    dragging: Option<(usize, usize)>,
    /// Latest pointer position of the drag.
    drag_pos: Option<egui::Pos2>,
    /// Last image rect on screen.
    pub image_rect: egui::Rect,
    /// Screen positions of the anchor handles: ((belt, node), point).
    pub handles: Vec<((usize, usize), egui::Pos2)>,
    /// The occupant's segments coloured by their worst criterion margin instead of the livery.
    pub colour_by_margin: bool,
    /// The margins the last coloured frame showed, worst first.
    pub shown_margins: Vec<crate::session::margins::SegmentMargin>,
}

impl Default for Viewport {
    fn default() -> Self {
        Self {
            gpu: None,
            generation: 0,
            camera: None,
            view: View::Side,
            dragging: None,
            drag_pos: None,
            image_rect: egui::Rect::NOTHING,
            handles: Vec::new(),
            colour_by_margin: false,
            shown_margins: Vec::new(),
        }
    }
}

impl Viewport {
    /// The adapter the viewport renders on (or why it does not render).
    pub fn adapter(&self) -> String {
        self.gpu.clone().unwrap_or_else(|| "not drawn (no wgpu render state)".into())
    }

    /// Marks the picture stale (a new run or recording at the same time and camera).
    pub fn invalidate(&mut self) {
        self.generation += 1;
    }
}

/// Puts the viewport's renderer on the render state egui paints with (the window's, or a test
/// harness's) and remembers its adapter for the status line. `msaa` as for off-screen renders.
pub fn install_viewport(render_state: &eframe::egui_wgpu::RenderState, msaa: Msaa, viewport: &mut Viewport) {
    viewport.gpu = Some(install_gpu(render_state, msaa));
}

/// Draws the viewport panel; returns the picture's rectangle, if there is a frame to show.
pub(super) fn viewport(ui: &mut Ui, app: &mut AppState, st: &mut UiState) -> Option<egui::Rect> {
    view_presets(ui, &mut st.viewport);
    let Some(mut frame) = app.display_frame() else {
        ui.centered_and_justified(|ui| ui.label(if app.busy() { "simulating..." } else { "no frame" }));
        return None;
    };
    let margins = if st.viewport.colour_by_margin {
        tint_by_margin(app, st.limit_set.as_deref(), &mut frame)
    } else {
        Vec::new()
    };
    let avail = ui.available_size();
    let size = [(avail.x.max(64.0)) as u32, (avail.y.max(64.0)) as u32];
    let vp = &mut st.viewport;
    // Fitted with a margin: nothing touches the viewport's edge.
    let cam = *vp.camera.get_or_insert_with(|| {
        let mut c = Camera::fit(vp.view, &frame);
        c.zoom = 0.9;
        c
    });
    let (resp, painter) = ui.allocate_painter(avail, egui::Sense::click_and_drag());
    vp.image_rect = resp.rect;
    let project = |p: Vec3| {
        let (x, y) = cam.project(p, size[0], size[1]);
        resp.rect.min + egui::vec2(x, y)
    };
    vp.handles.clear();
    for (bi, belt) in app.scene.belts.iter().enumerate() {
        for (ni, node) in belt.path.iter().enumerate() {
            if let Some(a) = node_anchor(node) {
                vp.handles.push(((bi, ni), project(anchor_world(&app.scene, bi, a))));
            }
        }
    }
    if resp.drag_started() {
        if let Some(p) = ui.input(|i| i.pointer.press_origin()) {
            vp.dragging = vp.handles.iter().find(|(_, h)| h.distance(p) < 10.0).map(|(k, _)| *k);
            if vp.dragging.is_some() {
                app.begin_drag();
            }
        }
    }
    if let Some(p) = resp.interact_pointer_pos() {
        vp.drag_pos = Some(p);
    }
    if resp.dragged() && vp.dragging.is_none() {
        orbit_or_pan(vp, &resp, size);
    }
    // The anchor follows the pointer while dragged; the run follows at the pace runs finish.
    if resp.dragged() && resp.drag_delta() != egui::Vec2::ZERO {
        if let (Some(handle), Some(at)) = (vp.dragging, vp.drag_pos) {
            drop_anchor(app, handle, at, &project);
        }
    }
    if resp.drag_stopped() {
        if let (Some(handle), Some(end)) = (vp.dragging.take(), vp.drag_pos.take()) {
            drop_anchor(app, handle, end, &project);
            app.end_drag();
        }
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            if let Some(c) = &mut vp.camera {
                c.zoom_by((-scroll * 0.002).exp());
            }
        }
    }
    let cam_now = vp.camera.unwrap_or(cam);
    let key = picture_key(app, vp.generation, &cam_now);
    painter.add(eframe::egui_wgpu::Callback::new_paint_callback(
        resp.rect,
        ViewportCallback { frame: frame.clone(), camera: cam_now, key, rect: resp.rect },
    ));
    labels(&painter, resp.rect, &frame);
    if vp.colour_by_margin {
        margin_legend(&painter, resp.rect, &margins);
    }
    vp.shown_margins = margins;
    handles(&painter, vp);
    Some(resp.rect)
}

/// Colours the shown occupant's segments by their worst criterion margin against the limit set
/// the criteria table shows (`limit_set`; None: every set that applies), segments no criterion
/// bears on grey; returns the margins, worst first.
fn tint_by_margin(
    app: &AppState,
    limit_set: Option<&str>,
    frame: &mut Frame,
) -> Vec<crate::session::margins::SegmentMargin> {
    use crate::session::margins::{margin_color, segment_margins};
    let Some(r) = app.result.as_ref() else { return Vec::new() };
    let Some(report) = r.report.as_ref().or_else(|| app.previous.as_ref().and_then(|p| p.report.as_ref())) else {
        return Vec::new();
    };
    let margins = segment_margins(report, limit_set);
    // With several occupants the bodies are `name.segment`; the report is the shown occupant's.
    let prefix = (r.occupants.len() > 1).then(|| r.occupants.get(app.occupant).map(|o| format!("{}.", o.name)));
    let prefix = prefix.flatten();
    let tints: Vec<(String, [f32; 4])> = frame
        .bodies
        .iter()
        .filter(|b| !b.name.starts_with("ref:"))
        .filter_map(|b| {
            let seg = match &prefix {
                Some(p) => b.name.strip_prefix(p.as_str())?,
                None => b.name.as_str(),
            };
            if !crate::anthropometry::SEGMENT_NAMES.contains(&seg) {
                return None;
            }
            let c =
                margins.iter().find(|m| m.segment == seg).map_or([0.55, 0.55, 0.57, 1.0], |m| margin_color(m.ratio));
            Some((b.name.clone(), c))
        })
        .collect();
    frame.tints = tints;
    margins
}

/// The margin colours' legend (bottom left) and the three worst segments.
fn margin_legend(painter: &egui::Painter, rect: egui::Rect, margins: &[crate::session::margins::SegmentMargin]) {
    let ink = Color32::from_rgb(20, 20, 30);
    let s = (rect.width().min(rect.height()) / 50.0).clamp(10.0, 18.0);
    let pad = 0.6 * s;
    let (bw, bh) = ((rect.width() * 0.25).clamp(60.0, 200.0), 0.8 * s);
    let x0 = rect.min.x + pad;
    let y0 = rect.max.y - bh - 1.6 * s - pad;
    for i in 0..bw as usize {
        let [r, g, b, _] = crate::session::margins::margin_color(f64::from(i as f32 / bw));
        let srgb = |v: f32| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8;
        let x = x0 + i as f32;
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(x, y0), egui::pos2(x + 1.0, y0 + bh)),
            0.0,
            Color32::from_rgb(srgb(r), srgb(g), srgb(b)),
        );
    }
    let small = egui::FontId::proportional(0.9 * s);
    let mut y = y0 - 2.0;
    painter.text(
        egui::pos2(x0, y),
        egui::Align2::LEFT_BOTTOM,
        "worst criterion / limit (grey: none)",
        small.clone(),
        ink,
    );
    for m in margins.iter().take(3) {
        y -= 1.2 * s;
        let line = format!("{} {:.2}: {}", m.segment, m.ratio, m.criterion);
        painter.text(egui::pos2(x0, y), egui::Align2::LEFT_BOTTOM, line, small.clone(), ink);
    }
    painter.text(egui::pos2(x0, y0 + bh + 2.0), egui::Align2::LEFT_TOP, "0", small.clone(), ink);
    painter.text(egui::pos2(x0 + 0.8 * bw, y0 + bh + 2.0), egui::Align2::CENTER_TOP, "0.8", small.clone(), ink);
    painter.text(egui::pos2(x0 + bw, y0 + bh + 2.0), egui::Align2::RIGHT_TOP, "≥1", small, ink);
}

fn view_presets(ui: &mut Ui, vp: &mut Viewport) {
    ui.horizontal(|ui| {
        for (v, name) in [(View::Side, "side"), (View::Front, "front"), (View::Top, "top"), (View::Iso, "iso")] {
            if ui.selectable_label(vp.view == v, name).clicked() {
                vp.view = v;
                vp.camera = None;
                vp.invalidate();
            }
        }
        if ui
            .checkbox(&mut vp.colour_by_margin, "colour by criterion margin")
            .on_hover_text("each segment in the colour of its worst criterion's value / limit")
            .changed()
        {
            vp.invalidate();
        }
        ui.label(RichText::new("drag: orbit , right-drag: pan , wheel: zoom , circles: belt anchors (drag)").small());
    });
}

fn orbit_or_pan(vp: &mut Viewport, resp: &egui::Response, size: [u32; 2]) {
    let d = resp.drag_delta();
    let Some(c) = &mut vp.camera else { return };
    if resp.dragged_by(egui::PointerButton::Secondary) {
        c.pan_by(-d.x / size[0] as f32, d.y / size[1] as f32);
    } else {
        c.orbit(-d.x * 0.01, d.y * 0.01);
    }
}

/// Moves a dragged anchor in the view plane: solves the pixel displacement for the two world
/// axes that move it most on screen (snapped to 1 mm).
fn drop_anchor(app: &mut AppState, (bi, ni): (usize, usize), end: egui::Pos2, project: &dyn Fn(Vec3) -> egui::Pos2) {
    let Some(a) = app.scene.belts.get(bi).and_then(|b| b.path.get(ni)).and_then(node_anchor) else { return };
    let w = anchor_world(&app.scene, bi, a);
    let p0 = project(w);
    let axes = [Vec3::X, Vec3::Y, Vec3::Z].map(|ax| project(w + ax * 0.01) - p0);
    let mut order = [0usize, 1, 2];
    order.sort_by(|i, j| axes[*j].length().total_cmp(&axes[*i].length()));
    let (i, j) = (order[0], order[1]);
    let (a1, a2) = (axes[i], axes[j]);
    let det = a1.x * a2.y - a1.y * a2.x;
    if det.abs() <= 1e-6 {
        return;
    }
    let dp = end - p0;
    let s1 = (dp.x * a2.y - dp.y * a2.x) / det * 10.0;
    let s2 = (a1.x * dp.y - a1.y * dp.x) / det * 10.0;
    let (s1, s2) = (f64::from(s1), f64::from(s2));
    // Snapped to whole millimetres on the two axes of the view plane; the third stays.
    let _ = app.edit(move |s| {
        if let Some(p) = node_anchor_mut(&mut s.belts[bi].path[ni]) {
            for (axis, delta) in [(i, s1), (j, s2)] {
                let c = match axis {
                    0 => &mut p.0,
                    1 => &mut p.1,
                    _ => &mut p.2,
                };
                *c = (*c + delta).round();
            }
        }
    });
}

/// What the picture depends on besides its size: the frame shown, the camera, the ghost, the run.
fn picture_key(app: &AppState, generation: u64, camera: &Camera) -> Key {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!("{camera:?}").hash(&mut h);
    Key {
        frame: (app.time_s / crate::session::FRAME_STEP_S).round() as usize,
        camera: h.finish(),
        reference: app.reference.is_some(),
        generation,
    }
}

/// The time label, the caption and the belt-tension legend (what off-screen renders draw into
/// their pixels), drawn by egui over the picture.
/// Time, caption and tension legend over the picture, sized to the viewport (text 1/50 of the
/// smaller side, 10 to 18 px; the legend a quarter of the width, at most 200 px).
fn labels(painter: &egui::Painter, rect: egui::Rect, frame: &Frame) {
    let ink = Color32::from_rgb(20, 20, 30);
    let s = (rect.width().min(rect.height()) / 50.0).clamp(10.0, 18.0);
    let pad = 0.6 * s;
    let at = |x: f32, y: f32| rect.min + egui::vec2(x, y);
    painter.text(
        at(pad, pad),
        egui::Align2::LEFT_TOP,
        format!("t = {:.1} ms", frame.time_s * 1e3),
        egui::FontId::proportional(1.5 * s),
        ink,
    );
    for (k, line) in frame.caption.iter().enumerate() {
        let y = pad + 1.9 * s + 1.3 * s * k as f32;
        painter.text(at(pad, y), egui::Align2::LEFT_TOP, line, egui::FontId::proportional(s), ink);
    }
    if frame.belts.is_empty() {
        return;
    }
    let (bw, bh) = ((rect.width() * 0.25).clamp(60.0, 200.0), 0.8 * s);
    let x0 = rect.max.x - bw - pad;
    let y0 = rect.max.y - bh - 1.6 * s - pad;
    let steps = bw as usize;
    for i in 0..steps {
        let [r, g, b, _] = crate::frame::tension_color_srgb8(i as f32 / bw);
        let x = x0 + i as f32;
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(x, y0), egui::pos2(x + 1.0, y0 + bh)),
            0.0,
            Color32::from_rgb(r, g, b),
        );
    }
    let small = egui::FontId::proportional(0.9 * s);
    painter.text(egui::pos2(x0, y0 - 2.0), egui::Align2::LEFT_BOTTOM, "belt tension", small.clone(), ink);
    painter.text(egui::pos2(x0, y0 + bh + 2.0), egui::Align2::LEFT_TOP, "0", small.clone(), ink);
    let top = format!("{:.0} kN", crate::frame::TENSION_SCALE_N / 1000.0);
    painter.text(egui::pos2(x0 + bw, y0 + bh + 2.0), egui::Align2::RIGHT_TOP, top, small, ink);
}

fn handles(painter: &egui::Painter, vp: &Viewport) {
    for ((bi, ni), p) in &vp.handles {
        let active = vp.dragging == Some((*bi, *ni));
        painter.circle_stroke(
            *p,
            6.0,
            egui::Stroke::new(2.0, if active { Color32::YELLOW } else { Color32::from_rgb(240, 240, 255) }),
        );
    }
    if let (Some(_), Some(p)) = (vp.dragging, vp.drag_pos) {
        painter.circle_filled(p, 4.0, Color32::YELLOW);
    }
}
