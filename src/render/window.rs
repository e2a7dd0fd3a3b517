//! A window that plays a run's frames with the renderer (winit + a wgpu surface): space pauses,
//! ←/→ step, 1–4 pick the side/front/top/iso view, drag orbits, the wheel zooms.

use std::sync::Arc;
use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use super::{Camera, Msaa, RenderOptions, Renderer, View};
use crate::frame::Frame;

struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
}

struct App {
    frames: Vec<Frame>,
    /// Frames still being computed arrive here (a streamed run); None once complete.
    incoming: Option<std::sync::mpsc::Receiver<Result<Frame, String>>>,
    title: String,
    camera: Camera,
    position: f64,
    playback: f64,
    paused: bool,
    last: Instant,
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    exit_after: Option<u32>,
    drawn: u32,
    gpu: Option<Gpu>,
    error: Option<String>,
}

impl App {
    /// Takes the frames computed since the last draw.
    fn take_incoming(&mut self) {
        let Some(rx) = &self.incoming else { return };
        loop {
            match rx.try_recv() {
                Ok(Ok(f)) => {
                    self.camera.include(&f);
                    self.frames.push(f);
                }
                Ok(Err(e)) => {
                    eprintln!("warning: {e}");
                    self.incoming = None;
                    return;
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => return,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.incoming = None;
                    return;
                }
            }
        }
    }

    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let attrs = Window::default_attributes()
            .with_title(self.title.clone())
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0));
        let window = Arc::new(event_loop.create_window(attrs).map_err(|e| e.to_string())?);
        let desc =
            wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(event_loop.owned_display_handle()));
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window.clone()).map_err(|e| e.to_string())?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| e.to_string())?;
        let caps = surface.get_capabilities(&adapter);
        let format = caps.formats.iter().copied().find(wgpu::TextureFormat::is_srgb).or(caps.formats.first().copied());
        let format = format.ok_or("the window surface offers no format")?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or("the window surface is not supported by the adapter")?;
        config.format = format;
        let renderer = Renderer::for_adapter(&adapter, format, Msaa::Auto).map_err(|e| e.to_string())?;
        surface.configure(renderer.device(), &config);
        println!("window on {} (MSAA x{})", renderer.adapter(), renderer.samples());
        self.gpu = Some(Gpu { window, surface, config, renderer });
        Ok(())
    }

    fn draw(&mut self) -> Result<(), String> {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.take_incoming();
        let n = self.frames.len();
        if !self.paused && n > 1 {
            // While frames are still computed, play up to the solver's front and wait there.
            self.position = if self.incoming.is_some() {
                (self.position + dt * self.playback).min((n - 1) as f64)
            } else {
                (self.position + dt * self.playback) % n as f64
            };
        }
        let Some(gpu) = &mut self.gpu else { return Ok(()) };
        let frame = &self.frames[(self.position as usize).min(n.saturating_sub(1))];
        let texture = match gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                gpu.surface.configure(gpu.renderer.device(), &gpu.config);
                return Err(format!("surface texture unavailable: {other:?}"));
            }
        };
        let view = texture.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let opts =
            RenderOptions { width: gpu.config.width, height: gpu.config.height, labels: false, ..Default::default() };
        let enc = gpu.renderer.encode(frame, &self.camera, &opts, &view, gpu.config.width, gpu.config.height);
        gpu.renderer.queue().submit([enc.finish()]);
        gpu.window.set_title(&format!("{} — t = {:.1} ms", self.title, frame.time_s * 1e3));
        gpu.renderer.queue().present(texture);
        self.drawn += 1;
        gpu.window.request_redraw();
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            if let Err(e) = self.init(event_loop) {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(gpu) = &mut self.gpu {
                    gpu.config.width = size.width.max(1);
                    gpu.config.height = size.height.max(1);
                    gpu.surface.configure(gpu.renderer.device(), &gpu.config);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw() {
                    eprintln!("warning: {e}");
                }
                if self.exit_after.is_some_and(|n| self.drawn >= n) {
                    event_loop.exit();
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let n = self.frames.len() as f64;
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Space) => self.paused = !self.paused,
                    Key::Named(NamedKey::ArrowRight) => self.position = (self.position.floor() + 1.0) % n,
                    Key::Named(NamedKey::ArrowLeft) => self.position = (self.position.floor() - 1.0 + n) % n,
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) => {
                        let view = match c {
                            "1" => Some(View::Side),
                            "2" => Some(View::Front),
                            "3" => Some(View::Top),
                            "4" => Some(View::Iso),
                            _ => None,
                        };
                        if let Some(v) = view {
                            self.camera.view = v;
                            self.camera.yaw_rad = 0.0;
                            self.camera.pitch_rad = 0.0;
                        }
                    }
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                self.drag = (state == ElementState::Pressed).then_some(self.cursor);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((x0, y0)) = self.drag {
                    self.camera.orbit(-((position.x - x0) * 0.01) as f32, ((position.y - y0) * 0.01) as f32);
                    self.drag = Some(self.cursor);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                self.camera.zoom_by(1.1f32.powf(lines));
            }
            _ => {}
        }
    }
}

/// Opens a window playing `frames` (one per millisecond) at 1/20 of real time until it is
/// closed, or for `exit_after` drawn frames (smoke tests).
pub fn play(frames: Vec<Frame>, title: &str, exit_after: Option<u32>) -> Result<u32, String> {
    run_window(frames, None, title, exit_after)
}

/// Opens a window playing frames as they are computed (`incoming`, one per millisecond; an
/// `Err` ends the stream with a warning): at 1/20 of real time, or at the solver's pace where
/// that is slower. Fails without a window when the stream ends before its first frame.
pub fn play_stream(
    incoming: std::sync::mpsc::Receiver<Result<Frame, String>>,
    title: &str,
    exit_after: Option<u32>,
) -> Result<u32, String> {
    let first = match incoming.recv() {
        Ok(Ok(f)) => f,
        Ok(Err(e)) => return Err(e),
        Err(_) => return Err("the run ended before its first frame".into()),
    };
    run_window(vec![first], Some(incoming), title, exit_after)
}

fn run_window(
    frames: Vec<Frame>,
    incoming: Option<std::sync::mpsc::Receiver<Result<Frame, String>>>,
    title: &str,
    exit_after: Option<u32>,
) -> Result<u32, String> {
    let Some(first) = frames.first() else { return Err("no frames to show".into()) };
    let mut camera = Camera::fit(View::Side, first);
    for f in &frames {
        camera.include(f);
    }
    let event_loop =
        EventLoop::new().map_err(|e| format!("cannot open a window ({e}); use `seatlab render` without a display"))?;
    let mut app = App {
        frames,
        incoming,
        title: title.to_owned(),
        camera,
        position: 0.0,
        playback: 50.0,
        paused: false,
        last: Instant::now(),
        drag: None,
        cursor: (0.0, 0.0),
        exit_after,
        drawn: 0,
        gpu: None,
        error: None,
    };
    event_loop.run_app(&mut app).map_err(|e| e.to_string())?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(app.drawn),
    }
}
