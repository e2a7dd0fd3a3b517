//! The viewport on egui's own wgpu device: a paint callback renders the frame off-screen on that
//! device (only when what it shows changed) and copies it texel for texel into egui's pass.

use eframe::egui_wgpu::{CallbackResources, CallbackTrait, RenderState, ScreenDescriptor};

use crate::frame::Frame;
use crate::render::{COLOR_FORMAT, Camera, Msaa, RenderOptions, Renderer};

/// What a picture shows besides its size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// Frame index on the timeline.
    pub frame: usize,
    /// Hash of the camera.
    pub camera: u64,
    /// Whether a reference run is drawn as a ghost.
    pub reference: bool,
    /// The viewport's generation (a new run or recording).
    pub generation: u64,
}

/// The GPU state every viewport callback shares, kept in egui-wgpu's callback resources.
struct ViewportGpu {
    renderer: Renderer,
    blit: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    picture: Option<Picture>,
}

/// The last picture rendered, and what it shows.
struct Picture {
    key: Key,
    size: [u32; 2],
    texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
}

/// Builds the viewport's renderer and blit pipeline on `rs`'s device for its target format and
/// stores them with its callback resources. Returns the adapter and MSAA in use.
pub fn install(rs: &RenderState, msaa: Msaa) -> String {
    let info = rs.adapter.get_info();
    let samples = if msaa.wanted(&info) { 4 } else { 1 };
    let renderer = Renderer::on_device(rs.device.clone(), rs.queue.clone(), info, COLOR_FORMAT, samples);
    let described = format!("{} (MSAA x{})", renderer.adapter(), renderer.samples());
    let device = &rs.device;
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("viewport blit"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        }],
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("viewport blit"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("viewport blit"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    // The picture holds linear values behind an sRGB format: an sRGB target encodes them
    // itself, a linear-format target (egui's usual choice) gets them encoded by the shader.
    let fragment = if rs.target_format.is_srgb() { "fs_linear" } else { "fs_encode" };
    let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("viewport blit"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: rs.target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    rs.renderer.write().callback_resources.insert(ViewportGpu { renderer, blit, layout, picture: None });
    described
}

/// One frame of the viewport: what to draw and where.
pub struct ViewportCallback {
    /// The frame shown.
    pub frame: Frame,
    /// The camera.
    pub camera: Camera,
    /// What the picture shows (a picture with the same key and size is reused).
    pub key: Key,
    /// The callback's rectangle, points.
    pub rect: egui::Rect,
}

impl CallbackTrait for ViewportCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        _queue: &wgpu::Queue,
        screen: &ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(gpu) = resources.get_mut::<ViewportGpu>() else { return Vec::new() };
        let px = |points: f32| ((points * screen.pixels_per_point).round() as u32).max(16);
        let size = [px(self.rect.width()), px(self.rect.height())];
        if gpu.picture.as_ref().is_some_and(|p| p.key == self.key && p.size == size) {
            return Vec::new();
        }
        let texture = match gpu.picture.take() {
            Some(p) if p.size == size => p.texture,
            _ => device.create_texture(&wgpu::TextureDescriptor {
                label: Some("viewport picture"),
                size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            }),
        };
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let opts = RenderOptions { width: size[0], height: size[1], labels: false, ..RenderOptions::default() };
        let encoder = gpu.renderer.encode(&self.frame, &self.camera, &opts, &view, size[0], size[1]);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("viewport picture"),
            layout: &gpu.layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) }],
        });
        gpu.picture = Some(Picture { key: self.key, size, texture, bind_group });
        vec![encoder.finish()]
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        let Some(picture) = resources.get::<ViewportGpu>().and_then(|g| g.picture.as_ref().map(|p| (g, p))) else {
            return;
        };
        let (gpu, picture) = picture;
        render_pass.set_pipeline(&gpu.blit);
        render_pass.set_bind_group(0, &picture.bind_group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}
