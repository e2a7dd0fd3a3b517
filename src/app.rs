//! The desktop app: eframe (winit + wgpu) around `ui::draw`, with the window's adapter shown,
//! screenshots on request, and an exit-after-N-frames mode for smoke tests under Xvfb.

use std::path::{Path, PathBuf};

use crate::scene::Scene;
use crate::ui::{AppState, UiState};

/// The eframe application.
pub struct SeatLabApp {
    /// App state.
    pub state: AppState,
    /// UI state.
    pub ui: UiState,
    frames: u32,
    exit_after_frames: Option<u32>,
    screenshot_at_exit: Option<PathBuf>,
    screenshot_pending: bool,
    screenshot_pending_since: Option<u32>,
    window_adapter: String,
}

impl eframe::App for SeatLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        crate::ui::draw(ui, &mut self.state, &mut self.ui);
        self.frames += 1;
        if let Some(n) = self.exit_after_frames {
            // Wait for the first simulation so the smoke test shows a real frame.
            if self.frames >= n && !self.state.busy() {
                match self.screenshot_at_exit.take() {
                    Some(p) => crate::ui::request_screenshot(ui.ctx(), p, self.ui.screenshot_note.clone(), true),
                    None if !self.screenshot_pending => ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close),
                    None => {}
                }
                if self.screenshot_pending_since.is_none() {
                    self.screenshot_pending_since = Some(self.frames);
                }
                // A screenshot that never arrives must not keep a smoke test open.
                if self.screenshot_pending_since.is_some_and(|f| self.frames > f + 300) {
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            ui.ctx().request_repaint();
        }
        let _ = &self.window_adapter;
    }
}

/// Opens the app on `scene_path` in a window. Returns the number of frames drawn.
pub fn run(scene_path: &Path, exit_after_frames: Option<u32>, screenshot: Option<PathBuf>) -> Result<u32, String> {
    let scene = Scene::load(scene_path).map_err(|e| e.to_string())?;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1500.0, 900.0])
            .with_title(format!("SeatLab — {}", scene.name)),
        ..Default::default()
    };
    let frames = std::sync::Arc::new(std::sync::atomic::AtomicU32::new(0));
    let counter = frames.clone();
    let path = scene_path.to_owned();
    eframe::run_native(
        "SeatLab",
        options,
        Box::new(move |cc| {
            let window_adapter = cc
                .wgpu_render_state
                .as_ref()
                .map(|rs| {
                    let i = rs.adapter.get_info();
                    format!("{} ({:?})", i.name, i.backend)
                })
                .unwrap_or_else(|| "unknown".into());
            let state = AppState::new(scene, path);
            let mut ui = UiState::default();
            if let Some(rs) = cc.wgpu_render_state.as_ref() {
                crate::ui::install_viewport(rs, crate::render::Msaa::Auto, &mut ui.viewport);
            }
            ui.window_adapter = Some(window_adapter.clone());
            Ok(Box::new(CountingApp {
                inner: SeatLabApp {
                    state,
                    ui,
                    frames: 0,
                    exit_after_frames,
                    screenshot_pending: screenshot.is_some(),
                    screenshot_at_exit: screenshot,
                    screenshot_pending_since: None,
                    window_adapter,
                },
                counter,
            }))
        }),
    )
    .map_err(|e| format!("cannot open the window: {e}"))?;
    Ok(frames.load(std::sync::atomic::Ordering::Relaxed))
}

struct CountingApp {
    inner: SeatLabApp,
    counter: std::sync::Arc<std::sync::atomic::AtomicU32>,
}

impl eframe::App for CountingApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.inner.ui(ui, frame);
        self.counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}
