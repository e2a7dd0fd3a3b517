//! What a UI frame costs on this machine's adapter, part by part: the app's frame while playing (layout, then egui's render with the viewport, read back), with panels hidden on request, and a blank harness painting N full-window layers (`ui_frame_parts [--no-scene-panel] [--no-results-panel] [--layers N]`).

use std::path::Path;
use std::time::Instant;

use seatlab::render::Msaa;
use seatlab::scene::Scene;
use seatlab::ui::{AppState, UiState, draw, install_viewport};

const SIZE: egui::Vec2 = egui::vec2(1500.0, 900.0);

fn render_state() -> eframe::egui_wgpu::RenderState {
    egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--layers") {
        let n: usize = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(1);
        layers(n);
        return;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/frontal_50m_3pt.ron");
    let scene = Scene::load(&path).expect("default scene");
    let mut a = AppState::new(scene, path);
    a.wait();
    a.playing = true;
    a.speed = 0.05;
    let mut st = UiState::default();
    st.hide_scene_panel = args.iter().any(|a| a == "--no-scene-panel");
    st.hide_results_panel = args.iter().any(|a| a == "--no-results-panel");
    let rs = render_state();
    println!("adapter: {:?} {}", rs.adapter.get_info().backend, rs.adapter.get_info().name);
    install_viewport(&rs, Msaa::Auto, &mut st.viewport);
    let mut h = egui_kittest::Harness::builder()
        .with_size(SIZE)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, s: &mut (AppState, UiState)| draw(ui, &mut s.0, &mut s.1), (a, st));
    h.step();
    let (mut step_s, mut render_s, frames) = (0.0, 0.0, 30);
    for k in 0..frames + 10 {
        // One run millisecond per frame, as `benches/app.rs` does: every frame re-renders the viewport.
        let t = h.state().0.time_s;
        h.state_mut().0.time_s = if t > 0.149 { 0.0 } else { t + 0.001 };
        let t0 = Instant::now();
        h.step();
        let t1 = Instant::now();
        h.render().expect("the window renders");
        if k >= 10 {
            step_s += (t1 - t0).as_secs_f64();
            render_s += t1.elapsed().as_secs_f64();
        }
    }
    let out = h.output();
    let tess = h.ctx.tessellate(out.shapes.clone(), h.ctx.pixels_per_point());
    let (mut v, mut i) = (0, 0);
    for p in &tess {
        if let egui::epaint::Primitive::Mesh(m) = &p.primitive {
            v += m.vertices.len();
            i += m.indices.len();
        }
    }
    println!("egui: {} primitives, {v} vertices, {} triangles", tess.len(), i / 3);
    let n = f64::from(frames);
    println!("frame while playing: step {:.1} ms, render {:.1} ms", step_s / n * 1e3, render_s / n * 1e3);
}

/// A blank harness of the same size that paints `n` translucent full-window rectangles.
fn layers(n: usize) {
    let rs = render_state();
    let mut h = egui_kittest::Harness::builder()
        .with_size(SIZE)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui(move |ui| {
            for k in 0..n {
                let c = egui::Color32::from_rgba_unmultiplied(100, (k * 20) as u8, 50, 128);
                ui.painter().rect_filled(egui::Rect::from_min_size(egui::Pos2::ZERO, SIZE), 0.0, c);
            }
        });
    h.step();
    h.render().expect("renders");
    let t0 = Instant::now();
    for _ in 0..20 {
        h.step();
        h.render().expect("renders");
    }
    println!("{n} full-window layers: {:.1} ms a frame", t0.elapsed().as_secs_f64() / 20.0 * 1e3);
}
