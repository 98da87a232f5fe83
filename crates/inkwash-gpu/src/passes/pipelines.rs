//! The pipeline cache: render and compute pipelines per module, entry point, target formats
//! and pipeline-overridable constants ([`Overrides`]), built from the embedded shaders or a
//! directory at run time.

use super::*;

/// A render pipeline's depth test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Depth {
    /// No depth attachment (the full-screen passes).
    Off,
    /// `Less`, writing the depth: the geometry pass.
    Less,
    /// `Equal`, not writing: the geometry's control draw, which writes the control slot
    /// exactly where the colour draw's fragment won (the same vertex stage, so the same
    /// depths).
    Equal,
}

impl Depth {
    /// The comparison and whether depth is written; `None` for no depth attachment.
    fn compare(self) -> Option<(wgpu::CompareFunction, bool)> {
        match self {
            Depth::Off => None,
            Depth::Less => Some((wgpu::CompareFunction::Less, true)),
            Depth::Equal => Some((wgpu::CompareFunction::Equal, false)),
        }
    }
}

/// Key of a render pipeline: module, fragment entry, target formats, depth test, culling,
/// and the `TEXTURE_SCALE_ONE` override.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct PipelineKey {
    file: &'static str,
    fragment: &'static str,
    targets: Vec<wgpu::TextureFormat>,
    depth: Depth,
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
    /// `FACTORS`: the fused kernel reads the precomputed static factors (`factors_at`).
    pub factors: bool,
    /// `BLEEDING_R`: the bleeding's radius (its pipelines only; 0 in every other).
    pub bleeding_radius: i32,
}

impl Overrides {
    fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        vec![
            (TEXTURE_SCALE_ONE, b(self.texture_scale_one)),
            ("EDGE_FOUR", b(self.edge_four)),
            ("DIRECT_OUTPUT", b(self.direct_output)),
            ("FACTORS", b(self.factors)),
            ("BLEEDING_R", f64::from(self.bleeding_radius)),
        ]
    }
}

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
    pub(crate) ctx: GpuContext,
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
    /// recorded and the renderer's edge measure (the direct output is passed explicitly).
    overrides: Overrides,
    /// Host time spent creating modules and pipelines so far, in ms (`--timings`'
    /// `phases.pipelines_ms`).
    created_ms: f64,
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
            created_ms: 0.0,
        }
    }

    /// Host time spent creating shader modules and pipelines so far, in ms: every cache miss
    /// of [`Pipelines::pipeline`] and [`Pipelines::compute_pipeline`], naga's validation
    /// included.
    pub fn created_ms(&self) -> f64 {
        self.created_ms
    }

    /// Runs `create` (a cache miss), adding its host time to [`Pipelines::created_ms`].
    fn timed<T>(&mut self, create: impl FnOnce(&mut Self) -> T) -> T {
        let start = std::time::Instant::now();
        let r = create(self);
        self.created_ms += start.elapsed().as_secs_f64() * 1e3;
        r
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
        let scope = shader::ShaderScopes::push(&self.ctx.device);
        let m = self.ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        scope.pop(format!("shaders/{file}"))?;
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
        let p = self.timed(|pipes| pipes.create_compute_pipeline(layout, format))?;
        self.compute_pipelines.insert(key, p.clone());
        Ok(p)
    }

    fn create_compute_pipeline(
        &mut self,
        layout: &ComputeLayout,
        format: wgpu::TextureFormat,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let module = self.compute_module(layout.file, format)?;
        let (_, pl) = self.compute_layouts_of(layout, format);
        let constants = self.overrides();
        let scope = shader::ShaderScopes::push(&self.ctx.device);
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
        scope.pop(format!("shaders/{}", layout.file))?;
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
        let scope = shader::ShaderScopes::push(&self.ctx.device);
        let m = self.ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        scope.pop(format!("shaders/{file}"))?;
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
                    BindingKind::Texture | BindingKind::Depth | BindingKind::Uint | BindingKind::Storage => {
                        wgpu::ShaderStages::FRAGMENT
                    }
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

    /// The frame's overrides: the texture scale's and the renderer's edge measure (the
    /// direct output is off; a caller that wants it passes its own to
    /// [`Pipelines::pipeline`]).
    pub fn overrides_now(&self) -> Overrides {
        self.overrides
    }

    /// The render pipeline of `layout`'s `fragment` entry writing `targets`, with the
    /// `Depth32Float` depth test `depth`, culling back faces (front = CCW) when
    /// `cull_back_faces`, under `overrides` (`None`: the frame's,
    /// [`Pipelines::overrides_now`]).
    ///
    /// # Errors
    /// [`GpuError::Shader`] if the module fails to compose or validate, or wgpu rejects it.
    pub fn pipeline(
        &mut self,
        layout: &PassLayout,
        fragment: &'static str,
        targets: &[wgpu::TextureFormat],
        depth: Depth,
        cull_back_faces: bool,
        overrides: Option<Overrides>,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        let overrides = overrides.unwrap_or(self.overrides);
        let key = PipelineKey {
            file: layout.file,
            fragment,
            targets: targets.to_vec(),
            depth,
            cull_back_faces,
            overrides,
        };
        if let Some(p) = self.pipelines.get(&key) {
            return Ok(p.clone());
        }
        let p = self.timed(|pipes| pipes.create_pipeline(layout, &key))?;
        self.pipelines.insert(key, p.clone());
        Ok(p)
    }

    fn create_pipeline(&mut self, layout: &PassLayout, key: &PipelineKey) -> Result<wgpu::RenderPipeline, GpuError> {
        let PipelineKey {
            fragment,
            targets,
            depth,
            cull_back_faces,
            overrides,
            ..
        } = key;
        let (fragment, depth, cull_back_faces) = (*fragment, *depth, *cull_back_faces);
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
        let constants = overrides.constants();
        let compilation_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: true,
        };
        let scope = shader::ShaderScopes::push(&self.ctx.device);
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
            depth_stencil: depth.compare().map(|(compare, write)| wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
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
        scope.pop(format!("shaders/{}", layout.file))?;
        Ok(p)
    }
}

/// The wgpu binding type of a binding.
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
        BindingKind::Depth => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        BindingKind::Uint => wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        BindingKind::Storage => wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
    }
}
