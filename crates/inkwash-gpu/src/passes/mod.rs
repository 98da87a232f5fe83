//! The passes: one module per WGSL file, each with its bind group layout as data
//! ([`PassLayout`]) and the uniform blocks as `#[repr(C)]` structs.
//!
//! | module | shader | CPU mirror |
//! |---|---|---|
//! | [`geometry`] | `shaders/geometry.wgsl` | `inkwash_math::geometry` (+ `raster`) |
//! | [`wobble`] | `shaders/wobble.wgsl` | `inkwash_math::wobble` |
//! | [`edge`] | `shaders/edge.wgsl` | `inkwash_math::edge` |
//! | [`pigment`] | `shaders/pigment.wgsl` | `inkwash_math::pigment` |
//! | [`paper`] | `shaders/paper.wgsl` | `inkwash_math::paper` |
//! | [`fused`] | `shaders/fused.wgsl` | `inkwash_math::reference::post_process` |
//! | [`copy`] | `shaders/copy.wgsl` | the final clamp of `post_process` / the copy floor |
//!
//! [`LAYOUTS`] lists every layout, so the verification tooling can check naga's reflection
//! of each module against exactly what [`Pipelines`] creates.

pub mod copy;
pub mod edge;
pub mod fused;
pub mod geometry;
pub mod paper;
pub mod pigment;
pub mod wobble;

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::shader;
use inkwash_math::post::PostParams;
use inkwash_math::registry;
use std::collections::HashMap;

/// What one binding of a pass's bind group 0 is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// `var<uniform>` of a struct of `size` bytes.
    Uniform {
        /// The struct's size in bytes (WGSL layout).
        size: u64,
    },
    /// `texture_2d<f32>`, read with `textureLoad` only (unfilterable-float sample type, so
    /// `rgba32float` works without `FLOAT32_FILTERABLE`).
    Texture,
}

/// One binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BindingLayout {
    /// `@binding(N)`.
    pub binding: u32,
    /// The WGSL variable name.
    pub name: &'static str,
    /// Its type.
    pub kind: BindingKind,
}

/// A shader module's interface as the Rust side creates it: entry points, colour targets and
/// the bindings of `@group(0)` (the only group used).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassLayout {
    /// Pass name (`"wobble"`, …; `"copy"` and `"fused"` for the extra modules).
    pub name: &'static str,
    /// Shader file, e.g. `"wobble.wgsl"`.
    pub file: &'static str,
    /// Vertex entry point.
    pub vertex_entry: &'static str,
    /// Fragment entry points.
    pub fragment_entries: &'static [&'static str],
    /// Group 0, in binding order.
    pub bindings: &'static [BindingLayout],
}

/// Every module's layout, in pipeline order.
pub const LAYOUTS: &[PassLayout] = &[
    geometry::LAYOUT,
    wobble::LAYOUT,
    edge::LAYOUT,
    pigment::LAYOUT,
    paper::LAYOUT,
    fused::LAYOUT,
    copy::LAYOUT,
];

/// `PostUniforms.enabled` bit: the wobble is not the identity. WGSL: `ENABLE_WOBBLE`.
pub const ENABLE_WOBBLE: u32 = registry::WOBBLE.enable_bit;
/// `PostUniforms.enabled` bit: edge darkening is not the identity. WGSL: `ENABLE_EDGE`.
pub const ENABLE_EDGE: u32 = registry::EDGE.enable_bit;
/// `PostUniforms.enabled` bit: pigment is not the identity. WGSL: `ENABLE_PIGMENT`.
pub const ENABLE_PIGMENT: u32 = registry::PIGMENT.enable_bit;
/// `PostUniforms.enabled` bit: paper lighting is not the identity. WGSL: `ENABLE_PAPER`.
pub const ENABLE_PAPER: u32 = registry::PAPER.enable_bit;

/// The post passes' uniform block (WGSL `PostUniforms` in `common.wgsl`, 48 bytes): exactly
/// the sanitised [`PostParams<f32>`], plus the `enabled` bits.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PostUniforms {
    /// D.
    pub wobble: f32,
    /// 1 when centred.
    pub wobble_centred: u32,
    /// Edge threshold.
    pub edge_threshold: f32,
    /// Edge density.
    pub edge_density: f32,
    /// Turbulence β.
    pub turbulence_beta: f32,
    /// Dispersion β.
    pub dispersion_beta: f32,
    /// Paper strength s.
    pub paper_strength: f32,
    /// Sanitised texture scale.
    pub texture_scale: f32,
    /// Normalised paper light.
    pub paper_light: [f32; 3],
    /// `ENABLE_*` bits: which post passes run (the fused pass tests them).
    pub enabled: u32,
}

impl PostUniforms {
    /// The block for `p` with the given `ENABLE_*` bits.
    pub fn new(p: &PostParams<f32>, enabled: u32) -> Self {
        PostUniforms {
            wobble: p.wobble,
            wobble_centred: u32::from(p.wobble_centred),
            edge_threshold: p.edge_threshold,
            edge_density: p.edge_density,
            turbulence_beta: p.turbulence_beta,
            dispersion_beta: p.dispersion_beta,
            paper_strength: p.paper_strength,
            texture_scale: p.texture_scale,
            paper_light: p.paper_light,
            enabled,
        }
    }
}

/// The `ENABLE_*` bits of the passes that are not the identity under `p` (each pass's
/// [`registry::Pass::is_identity`]).
pub fn enabled_bits(p: &PostParams<f32>) -> u32 {
    registry::enabled_bits(p)
}

/// What a post step's encoder binds: its input images (in the order of the pass's declared
/// [`registry::Pass::inputs`]), the post uniforms, the effect textures and the object-space
/// pigment binding.
pub(crate) struct StepBindings<'a> {
    pub inputs: &'a [&'a wgpu::TextureView],
    pub params: &'a wgpu::Buffer,
    pub paper: &'a wgpu::TextureView,
    pub turbulence: &'a wgpu::TextureView,
    pub normals: &'a wgpu::TextureView,
    pub object: pigment::ObjectBinding<'a>,
}

/// Records one post step into a target.
pub(crate) type StepEncoder =
    fn(&mut wgpu::CommandEncoder, &mut Pipelines, &StepBindings<'_>, Target<'_>) -> Result<(), GpuError>;

/// The encoder of each post pass of the registry, by name: the one place the GPU crate
/// names the post passes. `every_post_pass_has_an_encoder` checks it against
/// [`registry::PASSES`].
pub(crate) const STEP_ENCODERS: &[(&str, StepEncoder)] = &[
    (registry::WOBBLE.name, |e, p, b, t| {
        wobble::encode(e, p, b.params, b.inputs[0], b.paper, t)
    }),
    (registry::EDGE.name, |e, p, b, t| {
        edge::encode(e, p, b.params, b.inputs[0], t)
    }),
    (registry::PIGMENT.name, |e, p, b, t| {
        let (input, wobbled) = (b.inputs[0], b.inputs[1]);
        pigment::encode(e, p, b.params, input, wobbled, b.turbulence, b.paper, b.object, t)
    }),
    (registry::PAPER.name, |e, p, b, t| {
        paper::encode(e, p, b.params, b.inputs[0], b.normals, t)
    }),
];

/// The encoder of post pass `name` (see [`STEP_ENCODERS`]).
pub(crate) fn step_encoder(name: &str) -> StepEncoder {
    STEP_ENCODERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, e)| *e)
        .unwrap_or_else(|| panic!("post pass {name} has no entry in passes::STEP_ENCODERS"))
}

/// Key of a render pipeline: module, fragment entry, target formats, culling, and the
/// `TEXTURE_SCALE_ONE` override.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct PipelineKey {
    file: &'static str,
    fragment: &'static str,
    targets: Vec<wgpu::TextureFormat>,
    depth: bool,
    cull_back_faces: bool,
    overrides: Overrides,
}

/// The pipeline-overridable constants of `common.wgsl` a pipeline is created with (part of
/// every pipeline's cache key).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Overrides {
    /// `TEXTURE_SCALE_ONE`: the sanitised texture scale is exactly 1 (single-load path).
    pub texture_scale_one: bool,
    /// `EDGE_FOUR`: the 4-neighbour edge measure.
    pub edge_four: bool,
    /// `DIRECT_OUTPUT`: the pass writes the final Rgba8Unorm output (`finish_output`).
    pub direct_output: bool,
}

impl Overrides {
    fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        vec![
            (TEXTURE_SCALE_ONE, b(self.texture_scale_one)),
            ("EDGE_FOUR", b(self.edge_four)),
            ("DIRECT_OUTPUT", b(self.direct_output)),
        ]
    }
}

/// A compute module's interface as the Rust side creates it: the entry point, the bindings
/// of `@group(0)` read by it (uniforms, sampled textures) and its write-only storage
/// textures, whose format is the intermediate format (substituted into the source, see
/// [`storage_format_source`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComputeLayout {
    /// Pass name (`"fused"`).
    pub name: &'static str,
    /// Shader file, e.g. `"fused_compute.wgsl"`.
    pub file: &'static str,
    /// Compute entry point.
    pub entry: &'static str,
    /// `@workgroup_size` (x, y) of the entry point.
    pub workgroup_size: (u32, u32),
    /// Pixels per invocation (x, y): each invocation shades a block.
    pub block: (u32, u32),
    /// Uniform and sampled-texture bindings, in binding order.
    pub bindings: &'static [BindingLayout],
    /// Write-only storage textures `(binding, name)`, declared in the file as
    /// `texture_storage_2d<rgba16float, write>`.
    pub storage_textures: &'static [(u32, &'static str)],
}

/// Every compute module's layout.
pub const COMPUTE_LAYOUTS: &[ComputeLayout] = &[fused::COMPUTE_LAYOUT];

/// The storage texel format a compute module file declares; [`storage_format_source`]
/// replaces it with the intermediate format's.
pub const DECLARED_STORAGE_FORMAT: &str = "texture_storage_2d<rgba16float, write>";

/// `source` with every storage texture declared for `format` (WGSL spells the formats as
/// [`crate::IntermediateFormat::name`] does).
pub fn storage_format_source(source: &str, format: wgpu::TextureFormat) -> String {
    let name = match format {
        wgpu::TextureFormat::Rgba8Unorm => "rgba8unorm",
        wgpu::TextureFormat::Rgba32Float => "rgba32float",
        _ => "rgba16float",
    };
    source.replace(DECLARED_STORAGE_FORMAT, &format!("texture_storage_2d<{name}, write>"))
}

/// The name of the pipeline-overridable constant that selects the single-load path of the
/// repeat-addressed textures (`common.wgsl`), set when the sanitised texture scale is 1.
pub const TEXTURE_SCALE_ONE: &str = "TEXTURE_SCALE_ONE";

/// Shader modules, bind group layouts and render pipelines, created on first use and
/// cached. Every module is validated with naga (see [`shader::validate`]) before wgpu sees
/// it, so a shader error is a [`GpuError::Shader`] with a rendered diagnostic.
pub struct Pipelines {
    ctx: GpuContext,
    /// Where the WGSL comes from: `None` = the embedded copies, `Some(dir)` = `dir/*.wgsl`
    /// read at run time (hot reload, mutation testing).
    shader_dir: Option<std::path::PathBuf>,
    modules: HashMap<&'static str, wgpu::ShaderModule>,
    layouts: HashMap<&'static str, (wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    pipelines: HashMap<PipelineKey, wgpu::RenderPipeline>,
    compute_modules: HashMap<(&'static str, wgpu::TextureFormat), wgpu::ShaderModule>,
    compute_layouts: HashMap<(&'static str, wgpu::TextureFormat), (wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    compute_pipelines: HashMap<(&'static str, wgpu::TextureFormat, Overrides), wgpu::ComputePipeline>,
    /// The overrides of the pipelines handed out now: the texture scale of the frame being
    /// recorded, the renderer's edge measure, and (set around one pass) the direct output.
    overrides: Overrides,
}

impl Pipelines {
    /// An empty cache on `ctx`'s device, with shaders from `shader_dir` (or the embedded
    /// copies when `None`).
    pub fn new(ctx: &GpuContext, shader_dir: Option<std::path::PathBuf>) -> Self {
        Pipelines {
            ctx: ctx.clone(),
            shader_dir,
            modules: HashMap::new(),
            layouts: HashMap::new(),
            pipelines: HashMap::new(),
            compute_modules: HashMap::new(),
            compute_layouts: HashMap::new(),
            compute_pipelines: HashMap::new(),
            overrides: Overrides::default(),
        }
    }

    /// Selects the pipelines for the sanitised texture scale `scale` (the single-load path
    /// of the repeat-addressed textures when it is exactly 1).
    pub fn set_texture_scale(&mut self, scale: f32) {
        self.overrides.texture_scale_one = scale == 1.0;
    }

    /// Selects the 4-neighbour (`true`) or the 8-neighbour edge measure.
    pub fn set_edge_four(&mut self, four: bool) {
        self.overrides.edge_four = four;
    }

    /// `true`: the pipelines handed out until reset write the final output directly (see
    /// `finish_output` in `fused.lib.wgsl`).
    pub(crate) fn set_direct_output(&mut self, direct: bool) {
        self.overrides.direct_output = direct;
    }

    fn overrides(&self) -> Vec<(&'static str, f64)> {
        self.overrides.constants()
    }

    fn compute_module(
        &mut self,
        file: &'static str,
        format: wgpu::TextureFormat,
    ) -> Result<wgpu::ShaderModule, GpuError> {
        if let Some(m) = self.compute_modules.get(&(file, format)) {
            return Ok(m.clone());
        }
        let caps = shader::naga_capabilities(self.ctx.device.features());
        let mut composed = match &self.shader_dir {
            None => shader::compose_builtin(file)?,
            Some(dir) => shader::compose_from_dir(dir, file)?,
        };
        // Same length per replacement is not needed: the source map only serves diagnostics,
        // and the file as written (rgba16float) is what the validation tools check.
        composed.source = storage_format_source(&composed.source, format);
        shader::validate(&composed, caps).map_err(|d| d.into_error())?;
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let m = self.ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        shader_scope(scope, file)?;
        self.compute_modules.insert((file, format), m.clone());
        Ok(m)
    }

    /// The bind group layout (group 0) and pipeline layout of compute module `layout`
    /// writing storage textures of `format`.
    pub fn compute_bind_group_layout(
        &mut self,
        layout: &ComputeLayout,
        format: wgpu::TextureFormat,
    ) -> wgpu::BindGroupLayout {
        self.compute_layouts_of(layout, format).0
    }

    fn compute_layouts_of(
        &mut self,
        layout: &ComputeLayout,
        format: wgpu::TextureFormat,
    ) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        if let Some(l) = self.compute_layouts.get(&(layout.file, format)) {
            return l.clone();
        }
        let mut entries: Vec<wgpu::BindGroupLayoutEntry> = layout
            .bindings
            .iter()
            .map(|b| wgpu::BindGroupLayoutEntry {
                binding: b.binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: binding_type(b.kind),
                count: None,
            })
            .collect();
        entries.extend(
            layout
                .storage_textures
                .iter()
                .map(|&(binding, _)| wgpu::BindGroupLayoutEntry {
                    binding,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                }),
        );
        entries.sort_by_key(|e| e.binding);
        let bgl = self
            .ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(layout.file),
                entries: &entries,
            });
        let pl = self.ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(layout.file),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        self.compute_layouts
            .insert((layout.file, format), (bgl.clone(), pl.clone()));
        (bgl, pl)
    }

    /// The compute pipeline of `layout` writing storage textures of `format`.
    ///
    /// # Errors
    /// [`GpuError::Shader`] if the module fails to compose or validate, or wgpu rejects it.
    pub fn compute_pipeline(
        &mut self,
        layout: &ComputeLayout,
        format: wgpu::TextureFormat,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let key = (layout.file, format, self.overrides);
        if let Some(p) = self.compute_pipelines.get(&key) {
            return Ok(p.clone());
        }
        let module = self.compute_module(layout.file, format)?;
        let (_, pl) = self.compute_layouts_of(layout, format);
        let constants = self.overrides();
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let p = self
            .ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(layout.file),
                layout: Some(&pl),
                module: &module,
                entry_point: Some(layout.entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    zero_initialize_workgroup_memory: false,
                },
                cache: None,
            });
        shader_scope(scope, layout.file)?;
        self.compute_pipelines.insert(key, p.clone());
        Ok(p)
    }

    fn module(&mut self, file: &'static str) -> Result<wgpu::ShaderModule, GpuError> {
        if let Some(m) = self.modules.get(file) {
            return Ok(m.clone());
        }
        let caps = shader::naga_capabilities(self.ctx.device.features());
        let composed = match &self.shader_dir {
            None => shader::compose_and_validate(file, caps)?,
            Some(dir) => {
                let c = shader::compose_from_dir(dir, file)?;
                shader::validate(&c, caps).map_err(|d| d.into_error())?;
                c
            }
        };
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let m = self.ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        shader_scope(scope, file)?;
        self.modules.insert(file, m.clone());
        Ok(m)
    }

    /// The bind group layout of `layout` (group 0).
    pub fn bind_group_layout(&mut self, layout: &PassLayout) -> wgpu::BindGroupLayout {
        self.layouts_of(layout).0
    }

    fn layouts_of(&mut self, layout: &PassLayout) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        if let Some(l) = self.layouts.get(layout.file) {
            return l.clone();
        }
        let entries: Vec<wgpu::BindGroupLayoutEntry> = layout
            .bindings
            .iter()
            .map(|b| wgpu::BindGroupLayoutEntry {
                binding: b.binding,
                visibility: match b.kind {
                    BindingKind::Uniform { .. } => wgpu::ShaderStages::VERTEX_FRAGMENT,
                    BindingKind::Texture => wgpu::ShaderStages::FRAGMENT,
                },
                ty: binding_type(b.kind),
                count: None,
            })
            .collect();
        let bgl = self
            .ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(layout.name),
                entries: &entries,
            });
        let pl = self.ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(layout.name),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        self.layouts.insert(layout.file, (bgl.clone(), pl.clone()));
        (bgl, pl)
    }

    /// The render pipeline of `layout`'s `fragment` entry writing `targets`, with a
    /// `Depth32Float` depth test (`Less`) when `depth`, culling back faces (front = CCW) when
    /// `cull_back_faces`.
    ///
    /// # Errors
    /// [`GpuError::Shader`] if the module fails to compose or validate, or wgpu rejects it.
    pub fn pipeline(
        &mut self,
        layout: &PassLayout,
        fragment: &'static str,
        targets: &[wgpu::TextureFormat],
        depth: bool,
        cull_back_faces: bool,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let key = PipelineKey {
            file: layout.file,
            fragment,
            targets: targets.to_vec(),
            depth,
            cull_back_faces,
            overrides: self.overrides,
        };
        if let Some(p) = self.pipelines.get(&key) {
            return Ok(p.clone());
        }
        let module = self.module(layout.file)?;
        let (_, pl) = self.layouts_of(layout);
        let color_targets: Vec<Option<wgpu::ColorTargetState>> = targets
            .iter()
            .map(|&format| {
                Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })
            })
            .collect();
        let vertex_buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> = if layout.name == "geometry" {
            geometry::VERTEX_BUFFERS.iter().cloned().map(Some).collect()
        } else {
            Vec::new()
        };
        let constants = self.overrides();
        let compilation_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: true,
        };
        let scope = self.ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let p = self.ctx.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(layout.name),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(layout.vertex_entry),
                compilation_options: compilation_options.clone(),
                buffers: &vertex_buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                strip_index_format: None,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: if cull_back_faces { Some(wgpu::Face::Back) } else { None },
                unclipped_depth: false,
                polygon_mode: wgpu::PolygonMode::Fill,
                conservative: false,
            },
            depth_stencil: depth.then_some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fragment),
                compilation_options,
                targets: &color_targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        shader_scope(scope, layout.file)?;
        self.pipelines.insert(key, p.clone());
        Ok(p)
    }
}

/// Pops a validation error scope pushed around creating a module or pipeline from
/// `shaders/<file>`; an error in it becomes [`GpuError::Shader`] naming the file.
fn shader_scope(scope: wgpu::ErrorScopeGuard, file: &str) -> Result<(), GpuError> {
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Shader {
            file: format!("shaders/{file}"),
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

/// The wgpu binding type of a uniform or sampled-texture binding.
fn binding_type(kind: BindingKind) -> wgpu::BindingType {
    match kind {
        BindingKind::Uniform { size } => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        BindingKind::Texture => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
    }
}

/// A binding's resource for [`bind_group`].
pub(crate) enum Res<'a> {
    Buffer(&'a wgpu::Buffer),
    View(&'a wgpu::TextureView),
}

/// Creates group 0 of `layout` from resources in binding order.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    bgl: &wgpu::BindGroupLayout,
    layout: &PassLayout,
    resources: &[Res<'_>],
) -> wgpu::BindGroup {
    debug_assert_eq!(resources.len(), layout.bindings.len(), "{}", layout.name);
    let entries: Vec<wgpu::BindGroupEntry<'_>> = layout
        .bindings
        .iter()
        .zip(resources)
        .map(|(b, r)| wgpu::BindGroupEntry {
            binding: b.binding,
            resource: match r {
                Res::Buffer(buf) => buf.as_entire_binding(),
                Res::View(v) => wgpu::BindingResource::TextureView(v),
            },
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(layout.name),
        layout: bgl,
        entries: &entries,
    })
}

/// Creates group 0 of compute `layout` from its bindings' resources, then its storage
/// textures', each in binding order.
pub(crate) fn compute_bind_group(
    device: &wgpu::Device,
    bgl: &wgpu::BindGroupLayout,
    layout: &ComputeLayout,
    resources: &[Res<'_>],
    storage: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    debug_assert_eq!(resources.len(), layout.bindings.len(), "{}", layout.name);
    debug_assert_eq!(storage.len(), layout.storage_textures.len(), "{}", layout.name);
    let mut entries: Vec<wgpu::BindGroupEntry<'_>> = layout
        .bindings
        .iter()
        .zip(resources)
        .map(|(b, r)| wgpu::BindGroupEntry {
            binding: b.binding,
            resource: match r {
                Res::Buffer(buf) => buf.as_entire_binding(),
                Res::View(v) => wgpu::BindingResource::TextureView(v),
            },
        })
        .collect();
    entries.extend(
        layout
            .storage_textures
            .iter()
            .zip(storage)
            .map(|(&(binding, _), v)| wgpu::BindGroupEntry {
                binding,
                resource: wgpu::BindingResource::TextureView(v),
            }),
    );
    entries.sort_by_key(|e| e.binding);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(layout.name),
        layout: bgl,
        entries: &entries,
    })
}

/// The region uniform of compute passes (`struct Region` in the compute shaders): the
/// rectangle `[origin, end)` to shade.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RegionUniforms {
    /// Top-left pixel.
    pub origin: [u32; 2],
    /// One past the bottom-right pixel.
    pub end: [u32; 2],
}

/// Where a compute pass writes: the storage view, the rectangle to shade, the uniform
/// buffer holding that rectangle ([`RegionUniforms`], written by the caller before the
/// submission), and the optional timestamp writes.
pub(crate) struct ComputeTarget<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub rect: Rect,
    pub region_ubo: &'a wgpu::Buffer,
    pub timestamps: Option<wgpu::ComputePassTimestampWrites<'a>>,
}

/// Records one compute pass of `layout` over `target.rect` (nothing for an empty one), with
/// `resources` (the bindings before the region uniform, in order) and the storage target.
pub(crate) fn compute_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    layout: &ComputeLayout,
    resources: &[Res<'_>],
    target: ComputeTarget<'_>,
) -> Result<(), GpuError> {
    let pipeline = pipes.compute_pipeline(layout, target.format)?;
    let bgl = pipes.compute_bind_group_layout(layout, target.format);
    let mut res: Vec<Res<'_>> = resources
        .iter()
        .map(|r| match r {
            Res::Buffer(b) => Res::Buffer(b),
            Res::View(v) => Res::View(v),
        })
        .collect();
    res.push(Res::Buffer(target.region_ubo));
    let bg = compute_bind_group(&pipes.ctx.device, &bgl, layout, &res, &[target.view]);
    let [x0, y0, x1, y1] = target.rect;
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(layout.name),
        timestamp_writes: target.timestamps,
    });
    if x1 > x0 && y1 > y0 {
        let (wx, wy) = layout.workgroup_size;
        let (bx, by) = layout.block;
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups((x1 - x0).div_ceil(wx * bx), (y1 - y0).div_ceil(wy * by), 1);
    }
    Ok(())
}

/// A pixel rectangle `[x0, y0, x1, y1]` (`[x0, x1) × [y0, y1)`), as
/// `inkwash_math::raster::projected_bounds` returns.
pub type Rect = [u32; 4];

/// Records one full-screen-triangle pass of `pipeline` into `target`: the target is first
/// loaded or cleared per `load`, then the triangle is drawn inside `scissor` (nothing is drawn
/// for `None`, an empty region).
#[allow(clippy::too_many_arguments)]
pub(crate) fn encode_fullscreen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    scissor: Option<Rect>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some([x0, y0, x1, y1]) = scissor {
        if x1 > x0 && y1 > y0 {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
            pass.draw(0..3, 0..1);
        }
    }
}

/// Records a render pass that only clears `view` to `color`.
pub(crate) fn clear(encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView, color: wgpu::Color) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(color),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
}

/// Pure white, the blank paper the intermediates are cleared to.
pub(crate) const WHITE: wgpu::Color = wgpu::Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};

/// Where a pass writes: the view, its format, how it starts (load or clear), the scissor
/// (the painted region; `None` draws nothing) and the optional timestamp writes.
pub(crate) struct Target<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub load: wgpu::LoadOp<wgpu::Color>,
    pub scissor: Option<Rect>,
    pub timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
}

impl<'a> Target<'a> {
    /// The whole of `image` as the target, loaded with `load`, drawn inside `scissor`.
    pub fn of(
        image: &'a crate::resources::GpuImage,
        load: wgpu::LoadOp<wgpu::Color>,
        scissor: Option<Rect>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
    ) -> Self {
        Target {
            view: &image.view,
            format: image.format,
            load,
            scissor,
            timestamps,
        }
    }
}

/// Records a full-screen post pass of `layout` (entry `fragment`) with `resources` bound in
/// binding order.
pub(crate) fn post_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    layout: &PassLayout,
    fragment: &'static str,
    resources: &[Res<'_>],
    target: Target<'_>,
) -> Result<(), GpuError> {
    let pipeline = pipes.pipeline(layout, fragment, &[target.format], false, false)?;
    let bgl = pipes.bind_group_layout(layout);
    let bg = bind_group(&pipes.ctx.device, &bgl, layout, resources);
    encode_fullscreen(
        encoder,
        layout.name,
        &pipeline,
        &bg,
        target.view,
        target.load,
        target.scissor,
        target.timestamps,
    );
    Ok(())
}

/// The post passes' uniform binding (binding 0 of every post pass).
pub(crate) const POST_UNIFORMS: BindingLayout = BindingLayout {
    binding: 0,
    name: "params",
    kind: BindingKind::Uniform {
        size: std::mem::size_of::<PostUniforms>() as u64,
    },
};

/// A `texture_2d<f32>` binding.
pub(crate) const fn texture(binding: u32, name: &'static str) -> BindingLayout {
    BindingLayout {
        binding,
        name,
        kind: BindingKind::Texture,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_post_pass_has_an_encoder() {
        let names: Vec<_> = registry::post_passes().map(|p| p.name).collect();
        let encoders: Vec<_> = STEP_ENCODERS.iter().map(|(n, _)| *n).collect();
        assert_eq!(
            names, encoders,
            "passes::STEP_ENCODERS must list the registry's post passes, in order"
        );
    }

    #[test]
    fn uniform_sizes_match_wgsl() {
        assert_eq!(std::mem::size_of::<PostUniforms>(), 48);
        assert_eq!(std::mem::size_of::<geometry::GeometryUniforms>(), 240);
    }

    /// The reflection check in miniature: every binding the Rust side creates exists in the
    /// module with the same group/binding and name, every global of the module is declared
    /// here, and every entry point named here exists.
    #[test]
    fn layouts_match_naga_reflection() {
        let caps = shader::naga_capabilities(wgpu::Features::TIMESTAMP_QUERY);
        for layout in LAYOUTS {
            let c = shader::compose_builtin(layout.file).unwrap();
            let (module, _) = shader::validate(&c, caps).unwrap_or_else(|d| panic!("{}", d.rendered));
            let mut globals: Vec<(u32, String, bool)> = module
                .global_variables
                .iter()
                .filter_map(|(_, g)| {
                    let rb = g.binding.as_ref()?;
                    assert_eq!(rb.group, 0, "{}: {:?}", layout.file, g.name);
                    let is_uniform = g.space == naga::AddressSpace::Uniform;
                    Some((rb.binding, g.name.clone().unwrap_or_default(), is_uniform))
                })
                .collect();
            globals.sort();
            let mut ours: Vec<(u32, String, bool)> = layout
                .bindings
                .iter()
                .map(|b| {
                    (
                        b.binding,
                        b.name.to_string(),
                        matches!(b.kind, BindingKind::Uniform { .. }),
                    )
                })
                .collect();
            ours.sort();
            assert_eq!(globals, ours, "{}: naga (left) vs Rust layout (right)", layout.file);
            let entries: Vec<&str> = module.entry_points.iter().map(|e| e.name.as_str()).collect();
            assert!(entries.contains(&layout.vertex_entry), "{}: {entries:?}", layout.file);
            for f in layout.fragment_entries {
                assert!(entries.contains(f), "{}: {f} not in {entries:?}", layout.file);
            }
        }
    }

    /// The same reflection check for the compute modules: sampled bindings, the region
    /// uniform and the storage textures, and the entry point.
    #[test]
    fn compute_layouts_match_naga_reflection() {
        let caps = shader::naga_capabilities(wgpu::Features::TIMESTAMP_QUERY);
        for layout in COMPUTE_LAYOUTS {
            let c = shader::compose_builtin(layout.file).unwrap();
            assert!(c.source.contains(DECLARED_STORAGE_FORMAT), "{}", layout.file);
            let (module, _) = shader::validate(&c, caps).unwrap_or_else(|d| panic!("{}", d.rendered));
            let mut globals: Vec<(u32, String)> = module
                .global_variables
                .iter()
                .filter_map(|(_, g)| Some((g.binding.as_ref()?.binding, g.name.clone().unwrap_or_default())))
                .collect();
            globals.sort();
            let mut ours: Vec<(u32, String)> = layout
                .bindings
                .iter()
                .map(|b| (b.binding, b.name.to_string()))
                .chain(layout.storage_textures.iter().map(|&(b, n)| (b, n.to_string())))
                .collect();
            ours.sort();
            assert_eq!(globals, ours, "{}", layout.file);
            let ep = module
                .entry_points
                .iter()
                .find(|e| e.name == layout.entry)
                .unwrap_or_else(|| panic!("{}: no {}", layout.file, layout.entry));
            assert_eq!(
                (ep.workgroup_size[0], ep.workgroup_size[1]),
                layout.workgroup_size,
                "{}",
                layout.file
            );
            for f in [wgpu::TextureFormat::Rgba8Unorm, wgpu::TextureFormat::Rgba32Float] {
                let mut v = c.clone();
                v.source = storage_format_source(&c.source, f);
                shader::validate(&v, caps).unwrap_or_else(|d| panic!("{f:?}: {}", d.rendered));
            }
        }
    }

    /// `repeat_texel` in common.wgsl avoids integer division: two reductions by a float
    /// quotient, then one fix-up each way. Replayed here in f32 with every quotient perturbed
    /// by up to ±3 ULP (Vulkan allows 2.5 ULP for division), it equals `rem_euclid` for
    /// |i| ≤ 2^23 + 2 and every texture size tried up to 65536.
    #[test]
    fn repeat_texel_without_division_is_exact() {
        fn div(a: i32, m: i32, ulps: i32) -> i32 {
            let q = a as f32 / m as f32;
            let q = if q == 0.0 {
                q
            } else {
                f32::from_bits((q.to_bits() as i32 + ulps) as u32)
            };
            q.floor() as i32
        }
        fn wgsl_repeat(i: i32, n: u32, (u0, u1): (i32, i32)) -> u32 {
            let m = n as i32;
            let r0 = i - div(i, m, u0) * m;
            let r1 = r0 - div(r0, m, u1) * m;
            let r2 = if r1 < 0 { r1 + m } else { r1 };
            (if r2 >= m { r2 - m } else { r2 }) as u32
        }
        let lim = (1 << 23) + 2;
        let mut is: Vec<i32> = (-600..600).collect();
        for k in 0..2000 {
            let v = (k * 4201) % lim;
            is.extend([v, -v, lim - k, -(lim - k)]);
        }
        for n in (1..=70).chain([127, 255, 256, 1000, 1023, 1920, 4096, 8191, 8192, 16384, 65535, 65536]) {
            for &i in &is {
                for ulps in [(-3, -3), (-3, 3), (0, 0), (3, -3), (3, 3), (-1, 1)] {
                    assert_eq!(
                        wgsl_repeat(i, n, ulps),
                        i.rem_euclid(n as i32) as u32,
                        "i {i} n {n} ulps {ulps:?}"
                    );
                }
            }
        }
    }
}
