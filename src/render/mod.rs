//! The wgpu renderer: draws a [`Frame`](crate::frame::Frame) off-screen (any adapter, including
//! Mesa llvmpipe through GL or Vulkan) into an RGBA image; storyboard sheets compose several.
//!
//! Passes: a depth-only shadow pass from the key light, then lit triangles (hemisphere ambient +
//! key light with the shadow map, edges darkened towards the silhouette) and unlit lines, with
//! MSAA ×4 where the adapter allows it and supersampling otherwise. Labels, legends and figure
//! furniture are drawn into the read-back image with a real font (`figure`, `text`).

pub mod figure;
pub mod image;
pub mod mesh;
pub mod plot_png;
pub mod text;
pub mod video;
pub mod window;

use glam::{Mat4, Vec3, Vec4};

use crate::frame::Frame;
use image::Image;
use mesh::{Overlays, Vertex};

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter.
    #[error(
        "no graphics adapter found ({0}); on a machine without a GPU install Mesa (llvmpipe is used through GL, \
         or `apt-get install mesa-vulkan-drivers` for lavapipe), or set WGPU_BACKEND=gl"
    )]
    NoAdapter(String),
    /// Device creation failed.
    #[error("could not open the graphics device: {0}")]
    Device(String),
    /// Read-back failed.
    #[error("could not read the rendered image back: {0}")]
    Readback(String),
}

/// Multisampling choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Msaa {
    /// ×4 on a hardware adapter, off on a software one (where ×4 costs 2.3× the frame time).
    Auto,
    /// Off (also the deterministic mode tests use).
    Off,
    /// ×4 wherever the adapter supports it.
    X4,
}

/// A standard camera view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From the occupant's right (−y), x to the right: the view crash engineers read.
    Side,
    /// From the front (+x).
    Front,
    /// From above.
    Top,
    /// Isometric, front-right-above.
    Iso,
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "side" => Ok(Self::Side),
            "front" => Ok(Self::Front),
            "top" => Ok(Self::Top),
            "iso" => Ok(Self::Iso),
            other => Err(format!("view `{other}`: allowed side, front, top, iso")),
        }
    }
}

impl View {
    /// Unit vector from the target to the eye, and the up vector.
    fn eye_dir_up(self) -> (Vec3, Vec3) {
        match self {
            Self::Side => (-Vec3::Y, Vec3::Z),
            Self::Front => (Vec3::X, Vec3::Z),
            Self::Top => (Vec3::Z, Vec3::X),
            Self::Iso => (Vec3::new(1.0, -1.0, 0.8).normalize(), Vec3::Z),
        }
    }
}

/// Camera: a view and the region to fit (axis-aligned bounds, m), plus the app's orbit, pan
/// and zoom on top of the standard view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// View.
    pub view: View,
    /// Lower bounds of the region to show.
    pub lo: Vec3,
    /// Upper bounds.
    pub hi: Vec3,
    /// Orbit about the vertical axis, rad.
    pub yaw_rad: f32,
    /// Orbit up/down, rad.
    pub pitch_rad: f32,
    /// Zoom factor (> 1: closer).
    pub zoom: f32,
    /// Pan of the target in screen units of the fitted half-height.
    pub pan: (f32, f32),
}

fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// Right-handed orthographic projection with depth 0..1 (wgpu).
fn ortho(half_w: f32, half_h: f32, near: f32, far: f32) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(1.0 / half_w, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0 / half_h, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -1.0 / (far - near), 0.0),
        Vec4::new(0.0, 0.0, -near / (far - near), 1.0),
    )
}

impl Camera {
    /// A camera fitted to a frame.
    pub fn fit(view: View, frame: &Frame) -> Self {
        let (lo, hi) = mesh::bounds(frame);
        Self { view, lo, hi, yaw_rad: 0.0, pitch_rad: 0.0, zoom: 1.0, pan: (0.0, 0.0) }
    }

    /// Orbits the eye about the target.
    pub fn orbit(&mut self, d_yaw_rad: f32, d_pitch_rad: f32) {
        self.yaw_rad += d_yaw_rad;
        self.pitch_rad = (self.pitch_rad + d_pitch_rad).clamp(-1.5, 1.5);
    }

    /// Zooms by a factor (> 1: closer).
    pub fn zoom_by(&mut self, factor: f32) {
        self.zoom = (self.zoom * factor).clamp(0.05, 50.0);
    }

    /// Pans the target in screen units.
    pub fn pan_by(&mut self, dx: f32, dy: f32) {
        self.pan = (self.pan.0 + dx, self.pan.1 + dy);
    }

    /// Widens the region to include another frame (storyboards keep one camera).
    pub fn include(&mut self, frame: &Frame) {
        let (lo, hi) = mesh::bounds(frame);
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    /// Unit vector from the target towards the eye (the orthographic view direction reversed).
    pub fn to_eye(&self) -> Vec3 {
        let (dir0, up) = self.view.eye_dir_up();
        let side = dir0.cross(up).normalize_or_zero();
        glam::Quat::from_axis_angle(up, self.yaw_rad) * (glam::Quat::from_axis_angle(side, self.pitch_rad) * dir0)
    }

    /// Screen axes in the vehicle frame: (right, up), unit vectors.
    pub fn screen_axes(&self) -> (Vec3, Vec3) {
        let (_, up) = self.view.eye_dir_up();
        let f = -self.to_eye();
        let s = f.cross(up).normalize();
        (s, s.cross(f))
    }

    /// View-projection matrix for an image of `aspect` = width / height.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let (_, up) = self.view.eye_dir_up();
        let dir = self.to_eye();
        let center = 0.5 * (self.lo + self.hi);
        let radius = (0.5 * (self.hi - self.lo)).length().max(0.1);
        let eye = center + dir * (radius * 3.0);
        let view = look_at(eye, center, up);
        // Half extents of the region on the screen axes.
        let (mut hw, mut hh) = (0.0f32, 0.0f32);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.lo.x } else { self.hi.x },
                if i & 2 == 0 { self.lo.y } else { self.hi.y },
                if i & 4 == 0 { self.lo.z } else { self.hi.z },
            );
            let p = view.transform_point3(c);
            hw = hw.max(p.x.abs());
            hh = hh.max(p.y.abs());
        }
        let (mut hw, mut hh) = (hw * 1.08 / self.zoom, hh * 1.08 / self.zoom);
        if hw / hh < aspect {
            hw = hh * aspect;
        } else {
            hh = hw / aspect;
        }
        let pan = Mat4::from_translation(Vec3::new(-self.pan.0 * hh, -self.pan.1 * hh, 0.0));
        ortho(hw, hh, radius * 0.5, radius * 6.0) * pan * view
    }

    /// Projects a point to pixel coordinates of a `width` × `height` image.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> (f32, f32) {
        let clip = self.view_proj(width as f32 / height as f32) * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        ((ndc.x * 0.5 + 0.5) * width as f32, (0.5 - ndc.y * 0.5) * height as f32)
    }
}

/// Render settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Overlays.
    pub overlays: Overlays,
    /// Draw the time label, the caption and the tension legend.
    pub labels: bool,
    /// Supersampling of off-screen images.
    pub supersample: Supersample,
    /// Figure furniture (title, scale bar, axis triad, legend) instead of the plain labels.
    pub figure: Option<FigureText>,
}

/// What a figure says besides the picture.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct FigureText {
    /// Title line (the scene name).
    pub title: String,
    /// What a ghost drawn in the picture is (the reference run), if any.
    pub ghost: Option<String>,
}

/// Anti-aliasing by supersampling: the image is rendered `n` times larger in each direction
/// and filtered down in linear light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Supersample {
    /// ×2 where the renderer has no MSAA (every software adapter), none where it has.
    Auto,
    /// None.
    Off,
    /// ×n (clamped to 1..=4 and to the largest texture).
    X(u32),
}

impl Supersample {
    /// The factor used for a renderer with `samples` MSAA samples.
    pub fn factor(self, samples: u32) -> u32 {
        match self {
            Self::Auto => {
                if samples > 1 {
                    1
                } else {
                    2
                }
            }
            Self::Off => 1,
            Self::X(n) => n.clamp(1, 4),
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            overlays: Overlays::default(),
            labels: true,
            supersample: Supersample::Auto,
            figure: None,
        }
    }
}

/// Colour format of off-screen images (linear values behind sRGB encoding).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const SHADOW_SIZE: u32 = 1024;
const GLOBALS_SIZE: u64 = 64 * 2 + 16 * 3;

/// Long-lived GPU state: device, pipelines, shadow map.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    samples: u32,
    color_format: wgpu::TextureFormat,
    scene_pipeline: wgpu::RenderPipeline,
    translucent_pipeline: wgpu::RenderPipeline,
    lines_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    shadow_bind_group: wgpu::BindGroup,
    shadow_view: wgpu::TextureView,
}

fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRS: [wgpu::VertexAttribute; 3] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
    wgpu::VertexBufferLayout { array_stride: 40, step_mode: wgpu::VertexStepMode::Vertex, attributes: &ATTRS }
}

impl Renderer {
    /// Opens an adapter without a window (honours `WGPU_BACKEND`).
    pub fn new_headless(msaa: Msaa) -> Result<Self, RenderError> {
        Self::with_instance(wgpu::InstanceDescriptor::new_without_display_handle_from_env(), msaa)
    }

    /// Opens an adapter of the given backends only: the deterministic mode tests use (one backend,
    /// bit-identical run to run).
    pub fn new_headless_on(backends: wgpu::Backends, msaa: Msaa) -> Result<Self, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        Self::with_instance(desc, msaa)
    }

    fn with_instance(desc: wgpu::InstanceDescriptor, msaa: Msaa) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        Self::for_adapter(&adapter, COLOR_FORMAT, msaa)
    }

    /// Opens a device on `adapter` drawing into `color_format` targets (a window surface's, or
    /// the off-screen RGBA format).
    pub fn for_adapter(
        adapter: &wgpu::Adapter,
        color_format: wgpu::TextureFormat,
        msaa: Msaa,
    ) -> Result<Self, RenderError> {
        let info = adapter.get_info();
        let flags = adapter.get_texture_format_features(color_format).flags;
        let samples = if msaa.wanted(&info) && flags.sample_count_supported(4) { 4 } else { 1 };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("seatlab"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self::on_device(device, queue, info, color_format, samples))
    }

    /// Builds the pipelines on a device someone else opened (the app's window device, so the
    /// viewport draws without a second device or a CPU round trip). `samples` is 1 or 4 (every
    /// WebGPU adapter supports ×4 for the formats used here).
    pub fn on_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        info: wgpu::AdapterInfo,
        color_format: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: GLOBALS_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layouts = BindLayouts::new(&device);
        let shadow_view = shadow_map(&device);
        let (bind_group, shadow_bind_group) = layouts.bind_groups(&device, &globals, &shadow_view);
        let pipelines = Pipelines::new(&device, &layouts, color_format, samples);
        Self {
            device,
            queue,
            info,
            samples,
            color_format,
            scene_pipeline: pipelines.scene,
            translucent_pipeline: pipelines.translucent,
            lines_pipeline: pipelines.lines,
            shadow_pipeline: pipelines.shadow,
            globals,
            bind_group,
            shadow_bind_group,
            shadow_view,
        }
    }

    /// The adapter in use, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Gl)`.
    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// MSAA sample count in use.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    fn buffer(&self, bytes: &[u8], usage: wgpu::BufferUsages) -> Option<wgpu::Buffer> {
        if bytes.is_empty() {
            return None;
        }
        let buf = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: bytes.len() as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&buf, 0, bytes);
        Some(buf)
    }

    /// The device (to configure a window surface with).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue (to present with).
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Encodes the passes that draw `frame` into `target` (a `color_format` view of `w` × `h`).
    pub fn encode(
        &self,
        frame: &Frame,
        camera: &Camera,
        opts: &RenderOptions,
        target: &wgpu::TextureView,
        w: u32,
        h: u32,
    ) -> wgpu::CommandEncoder {
        let geometry = mesh::build(frame, opts.overlays);
        let view_proj = camera.view_proj(w as f32 / h as f32);
        // Key light from front-left-above, fitted to the region.
        let center = 0.5 * (camera.lo + camera.hi);
        let radius = (0.5 * (camera.hi - camera.lo)).length().max(0.1) * 1.3;
        let light_dir = Vec3::new(-0.45, 0.35, -0.82).normalize();
        let light_view = look_at(center - light_dir * radius * 3.0, center, Vec3::X);
        let light_vp = ortho(radius, radius, radius, radius * 5.0) * light_view;
        let mut globals = Vec::with_capacity(GLOBALS_SIZE as usize);
        for f in view_proj.to_cols_array().iter().chain(&light_vp.to_cols_array()) {
            globals.extend_from_slice(&f.to_le_bytes());
        }
        let to_eye = camera.to_eye();
        for f in [light_dir.x, light_dir.y, light_dir.z, 0.0, 0.0015, 1.0, 0.0, 0.0, to_eye.x, to_eye.y, to_eye.z, 0.0]
        {
            globals.extend_from_slice(&f32::to_le_bytes(f));
        }
        self.queue.write_buffer(&self.globals, 0, &globals);
        let tri = self.buffer(&Vertex::bytes(&geometry.triangles), wgpu::BufferUsages::VERTEX);
        let idx_bytes: Vec<u8> = geometry.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let idx = self.buffer(&idx_bytes, wgpu::BufferUsages::INDEX);
        let n_idx = geometry.indices.len() as u32;
        // Opaque triangles first (they alone cast shadows), then the translucent ones.
        let n_opaque = geometry.opaque_indices.min(n_idx);
        let lines = self.buffer(&Vertex::bytes(&geometry.lines), wgpu::BufferUsages::VERTEX);

        let tex = |samples: u32, format: wgpu::TextureFormat, usage: wgpu::TextureUsages| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let msaa =
            (self.samples > 1).then(|| tex(self.samples, self.color_format, wgpu::TextureUsages::RENDER_ATTACHMENT));
        let depth = tex(self.samples, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
        let resolved_view = target;
        let msaa_view = msaa.as_ref().map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());

        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            if let (Some(b), Some(i)) = (&tri, &idx) {
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_bind_group(0, &self.shadow_bind_group, &[]);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..n_opaque, 0, 0..1);
            }
        }
        {
            let (view, resolve) = match &msaa_view {
                Some(m) => (m, Some(resolved_view)),
                None => (resolved_view, None),
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.93, g: 0.94, b: 0.96, a: 1.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            if let (Some(b), Some(i)) = (&tri, &idx) {
                pass.set_pipeline(&self.scene_pipeline);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..n_opaque, 0, 0..1);
                if n_opaque < n_idx {
                    pass.set_pipeline(&self.translucent_pipeline);
                    pass.draw_indexed(n_opaque..n_idx, 0, 0..1);
                }
            }
            if let Some(b) = &lines {
                pass.set_pipeline(&self.lines_pipeline);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(0..geometry.lines.len() as u32, 0..1);
            }
        }
        enc
    }

    /// Renders one frame with `camera` into an image: supersampled where asked, the head trail
    /// and contact arrows drawn as anti-aliased 2D lines over the picture; the labels (time,
    /// caption, tension legend) in a band above the picture, so they never cover it; a figure puts
    /// its title and legend in that band and the scale bar and axis triad in a band below.
    pub fn render(&self, frame: &Frame, camera: &Camera, opts: &RenderOptions) -> Result<Image, RenderError> {
        let (out_w, out_h) = (opts.width.max(16), opts.height.max(16));
        let (top, bottom) = match &opts.figure {
            Some(fig) => figure::bands_px(frame, fig, out_w, out_h),
            None if opts.labels => (figure::label_band_px(frame, out_w, out_h), 0),
            None => (0, 0),
        };
        let pic_h = out_h.saturating_sub(top + bottom).max(16);
        let mut pic = self.picture(frame, camera, opts, out_w, pic_h)?;
        figure::draw_overlay_lines(&mut pic, frame, camera, opts.overlays);
        if (top, bottom) == (0, 0) {
            return Ok(pic);
        }
        let mut img = Image::new(out_w, out_h, pic.pixel(0, 0));
        img.blit(&pic, 0, i64::from(top));
        match &opts.figure {
            Some(fig) => figure::draw_figure(&mut img, frame, camera, fig, (top, pic_h)),
            None => figure::draw_labels(&mut img, frame),
        }
        Ok(img)
    }

    /// The 3D picture alone (no 2D overlays), `w` × `h`.
    fn picture(
        &self,
        frame: &Frame,
        camera: &Camera,
        opts: &RenderOptions,
        out_w: u32,
        out_h: u32,
    ) -> Result<Image, RenderError> {
        let max_side = self.device.limits().max_texture_dimension_2d;
        let ss = opts.supersample.factor(self.samples).min((max_side / out_w.max(out_h)).max(1));
        let (w, h) = (out_w * ss, out_h * ss);
        // Trail and arrows are drawn in 2D afterwards, at the output resolution.
        let gpu_opts = RenderOptions {
            overlays: Overlays { head_trail: false, contact_forces: false, ..opts.overlays },
            ..opts.clone()
        };
        let opts = &gpu_opts;
        let resolved = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("image"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.color_format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let resolved_view = resolved.create_view(&wgpu::TextureViewDescriptor::default());
        let mut enc = self.encode(frame, camera, opts, &resolved_view, w, h);
        let row = (w * 4).div_ceil(256) * 256;
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(row * h),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(h) },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.queue.submit([enc.finish()]);
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut rgba = Vec::with_capacity((w * h * 4) as usize);
        {
            let data = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
            for y in 0..h {
                let start = (y * row) as usize;
                rgba.extend_from_slice(&data[start..start + (w * 4) as usize]);
            }
        }
        readback.unmap();
        Ok(Image { width: w, height: h, rgba }.downsample(ss))
    }

    /// Renders frames side by side (a storyboard) with one camera fitted to all of them.
    pub fn sheet(
        &self,
        frames: &[Frame],
        view: View,
        opts: &RenderOptions,
        columns: usize,
    ) -> Result<Image, RenderError> {
        let Some(first) = frames.first() else {
            return Ok(Image::new(opts.width, opts.height, [255; 4]));
        };
        let mut cam = Camera::fit(view, first);
        for f in frames {
            cam.include(f);
        }
        let cols = columns.clamp(1, frames.len());
        let rows = frames.len().div_ceil(cols);
        let mut sheet = Image::new(opts.width * cols as u32, opts.height * rows as u32, [255, 255, 255, 255]);
        for (k, f) in frames.iter().enumerate() {
            let img = self.render(f, &cam, opts)?;
            let (cx, cy) = ((k % cols) as u32 * opts.width, (k / cols) as u32 * opts.height);
            sheet.blit(&img, i64::from(cx), i64::from(cy));
        }
        Ok(sheet)
    }
}

impl Msaa {
    /// Whether ×4 is wanted on this adapter (before asking whether it supports it).
    pub fn wanted(self, info: &wgpu::AdapterInfo) -> bool {
        match self {
            Self::Off => false,
            Self::X4 => true,
            Self::Auto => info.device_type != wgpu::DeviceType::Cpu,
        }
    }
}

/// The bind group layouts: the lit pass's (globals, shadow map, comparison sampler) and the
/// shadow pass's (globals).
struct BindLayouts {
    scene: wgpu::BindGroupLayout,
    shadow: wgpu::BindGroupLayout,
}

const UNIFORM_ENTRY: wgpu::BindGroupLayoutEntry = wgpu::BindGroupLayoutEntry {
    binding: 0,
    visibility: wgpu::ShaderStages::VERTEX.union(wgpu::ShaderStages::FRAGMENT),
    ty: wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    },
    count: None,
};

impl BindLayouts {
    fn new(device: &wgpu::Device) -> Self {
        let scene = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[
                UNIFORM_ENTRY,
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let shadow = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow"),
            entries: &[UNIFORM_ENTRY],
        });
        Self { scene, shadow }
    }

    /// The lit pass's and the shadow pass's bind groups.
    fn bind_groups(
        &self,
        device: &wgpu::Device,
        globals: &wgpu::Buffer,
        shadow_view: &wgpu::TextureView,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let scene = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &self.scene,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(shadow_view) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&sampler) },
            ],
        });
        let shadow = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &self.shadow,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        (scene, shadow)
    }
}

/// The key light's shadow map.
fn shadow_map(device: &wgpu::Device) -> wgpu::TextureView {
    let shadow_tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shadow map"),
        size: wgpu::Extent3d { width: SHADOW_SIZE, height: SHADOW_SIZE, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    shadow_tex.create_view(&wgpu::TextureViewDescriptor::default())
}

/// The pipelines: lit triangles, the same translucent (no depth writes: airbags drawn last),
/// unlit lines, shadow depth.
struct Pipelines {
    scene: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    shadow: wgpu::RenderPipeline,
}

fn depth_state(bias: bool) -> wgpu::DepthStencilState {
    depth_state_writing(bias, true)
}

fn depth_state_writing(bias: bool, write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: wgpu::StencilState::default(),
        bias: if bias {
            wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 }
        } else {
            wgpu::DepthBiasState::default()
        },
    }
}

impl Pipelines {
    fn new(device: &wgpu::Device, layouts: &BindLayouts, color_format: wgpu::TextureFormat, samples: u32) -> Self {
        let shader = |name: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            })
        };
        let scene_sm = shader("scene", include_str!("../../shaders/scene.wgsl"));
        let lines_sm = shader("lines", include_str!("../../shaders/lines.wgsl"));
        let shadow_sm = shader("shadow", include_str!("../../shaders/shadow.wgsl"));
        let pl = |l: &wgpu::BindGroupLayout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: None,
                bind_group_layouts: &[Some(l)],
                immediate_size: 0,
            })
        };
        let scene_pl = pl(&layouts.scene);
        let shadow_pl = pl(&layouts.shadow);
        let color_target = [Some(wgpu::ColorTargetState {
            format: color_format,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let ms = wgpu::MultisampleState { count: samples, mask: !0, alpha_to_coverage_enabled: false };
        let color_pipeline =
            |label: &str, module: &wgpu::ShaderModule, topology: wgpu::PrimitiveTopology, write: bool| {
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&scene_pl),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some("vs_main"),
                        compilation_options: Default::default(),
                        buffers: &[Some(vertex_layout())],
                    },
                    primitive: wgpu::PrimitiveState { topology, ..Default::default() },
                    depth_stencil: Some(depth_state_writing(false, write)),
                    multisample: ms,
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some("fs_main"),
                        compilation_options: Default::default(),
                        targets: &color_target,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
        let shadow = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&shadow_pl),
            vertex: wgpu::VertexState {
                module: &shadow_sm,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(vertex_layout())],
            },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() },
            depth_stencil: Some(depth_state(true)),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        Self {
            scene: color_pipeline("scene", &scene_sm, wgpu::PrimitiveTopology::TriangleList, true),
            translucent: color_pipeline("translucent", &scene_sm, wgpu::PrimitiveTopology::TriangleList, false),
            lines: color_pipeline("lines", &lines_sm, wgpu::PrimitiveTopology::LineList, true),
            shadow,
        }
    }
}
