//! User passes: the public hook for adding a pass to the frame graph.
//!
//! A [`CustomPass`] is a full-screen WGSL fragment shader that the graph runs after the post
//! chain (after paper lighting, or the fused pass), before the final clamp to 8 bits. It is a
//! function of one input handle returning its output handle, like every built-in pass; several
//! run in the order they were added ([`crate::GpuRenderer::add_pass`]).
//!
//! The shader's interface:
//!
//! ```wgsl
//! //#include common.wgsl            // vs_fullscreen, fragment_pixel and every helper
//! @group(0) @binding(0) var input: texture_2d<f32>;   // the chain's output so far
//! @fragment
//! fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> { … }
//! ```
//!
//! It is composed (the `//#include` of `common.wgsl` resolved) and validated with naga when
//! created, so an error is a [`GpuError::Shader`] with a rendered diagnostic. While any user
//! pass is installed the post passes run over the whole image (no painted-region scissor), so
//! the pass sees, and may change, every pixel. A user pass has no CPU mirror: the reference
//! renderer does not run it.
//!
//! See `examples/custom_pass.rs` in the workspace root.

use crate::error::GpuError;
use crate::shader;

/// A compiled user pass (see the [module docs](self)).
pub struct CustomPass {
    pub(crate) name: String,
    pub(crate) id: u64,
    pub(crate) pipeline: wgpu::RenderPipeline,
    pub(crate) layout: wgpu::BindGroupLayout,
    pub(crate) format: wgpu::TextureFormat,
}

impl std::fmt::Debug for CustomPass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CustomPass")
            .field("name", &self.name)
            .field("format", &self.format)
            .finish()
    }
}

impl CustomPass {
    /// Compiles `wgsl` (the interface of the [module docs](self)) for `renderer`'s device and
    /// intermediate format. `name` labels it in diagnostics (`name.wgsl`).
    ///
    /// # Errors
    /// [`GpuError::Shader`] if the source does not compose, does not validate, or lacks the
    /// interface.
    pub fn new(renderer: &crate::GpuRenderer, name: &str, wgsl: &str) -> Result<CustomPass, GpuError> {
        let ctx = renderer.context();
        let file = format!("{name}.wgsl");
        let lookup = |n: &str| {
            if n == file {
                Some(wgsl.to_string())
            } else {
                shader::builtin_source(n).map(str::to_string)
            }
        };
        let composed = shader::compose(&file, &lookup)?;
        shader::validate(&composed, shader::naga_capabilities(ctx.device.features())).map_err(|d| d.into_error())?;
        let device = &ctx.device;
        let scope = shader::ShaderScopes::push(device);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(&file),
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
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(&file),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let format = renderer.options().intermediate_format.wgpu();
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&file),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_fullscreen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        scope.pop(file)?;
        Ok(CustomPass {
            name: name.to_string(),
            id: crate::resources::fingerprint(wgsl.as_bytes()),
            pipeline,
            layout,
            format,
        })
    }

    /// The name it was created with.
    pub fn name(&self) -> &str {
        &self.name
    }
}
