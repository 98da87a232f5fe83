//! The geometry pass: rasterise the mesh with a depth buffer and shade each fragment (cel
//! or ink), optionally writing the G-buffer (view-space normal + coverage, view-space
//! position + depth) for the CPU re-shade checks.
//!
//! Shader: `shaders/geometry.wgsl` (`vs_main`; `fs_main` with the G-buffer, `fs_color`
//! colour only). CPU mirror: `inkwash_math::raster::rasterize` (vertex stage, coverage,
//! interpolation) and `inkwash_math::geometry::shade` (fragment stage).

use super::{BindingKind, BindingLayout, Depth, PassLayout, Pipelines, Res, WHITE};
use crate::error::GpuError;
use inkwash_math::geometry::{paint_texture, Filter, PaintTexture, ShadeParams, Wrap, NO_TEXTURE};
use inkwash_math::params::Style;
use inkwash_math::raster::{normal_matrix, RasterParams, Triangles};
use wgpu::util::DeviceExt;

/// Bindings: `geo` (the [`GeometryUniforms`] block).
pub const LAYOUT: PassLayout = PassLayout {
    name: "geometry",
    file: "geometry.wgsl",
    vertex_entry: "vs_main",
    fragment_entries: &[
        "fs_main",
        "fs_color",
        "fs_object",
        "fs_main_object",
        "fs_control",
        "fs_uv",
        "fs_depth_split",
    ],
    bindings: &[
        BindingLayout {
            binding: 0,
            name: "geo",
            kind: BindingKind::Uniform {
                size: std::mem::size_of::<GeometryUniforms>() as u64,
            },
        },
        BindingLayout {
            binding: 1,
            name: "paint",
            kind: BindingKind::Storage,
        },
    ],
};

/// The G-buffer formats after the colour target: normal (xyz, w = coverage) and position
/// (xyz, w = depth), both `Rgba32Float` so the CPU re-shades exactly what the shader saw.
pub const GBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Vertex buffers: positions (`vec3<f32>`, location 0), normals (location 1), colours
/// (`vec4<f32>`, location 2), material control slots (`u32`, location 3), texture
/// coordinates (`vec2<f32>`, location 4) and paint textures (`u32`, location 5), one buffer
/// each, as `Triangles` holds them.
pub(crate) const VERTEX_BUFFERS: [wgpu::VertexBufferLayout<'static>; 6] = [
    vertex_buffer(&wgpu::vertex_attr_array![0 => Float32x3]),
    vertex_buffer(&wgpu::vertex_attr_array![1 => Float32x3]),
    vertex_buffer(&wgpu::vertex_attr_array![2 => Float32x4]),
    vertex_buffer(&wgpu::vertex_attr_array![3 => Uint32]),
    vertex_buffer(&wgpu::vertex_attr_array![4 => Float32x2]),
    vertex_buffer(&wgpu::vertex_attr_array![5 => Uint32]),
];

/// Words of a paint texture's header in the `paint` buffer.
const PAINT_HEADER: usize = 8;

/// The `paint` storage buffer of `geometry.wgsl`: a header of [`PAINT_HEADER`] words per
/// texture of `textures` (texel offset, width, height, wrap u, wrap v, filter, 0, 0), then
/// the texels of each, one rgba8 word each (r in the low byte). An invalid texture
/// ([`PaintTexture::is_valid`]) gets a header but no texels: [`vertex_textures`] never
/// points a vertex at it. At least one word (a storage binding cannot be empty).
pub fn paint_words(textures: &[PaintTexture]) -> Vec<u32> {
    let mut bytes = vec![0u8; paint_bytes(textures) as usize];
    write_paint(textures, wgpu::WriteOnly::from(&mut bytes[..]));
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// Writes the bytes of [`paint_words`] into `out` (of exactly their length), every byte: the
/// layout in one place, for the upload to write straight into the mapped buffer. A texel's
/// bytes are its word's little-endian bytes, so each texture is one copy.
fn write_paint(textures: &[PaintTexture], mut out: wgpu::WriteOnly<'_, [u8]>) {
    let headers = (PAINT_HEADER * textures.len()).max(1);
    let mut head = vec![0u32; headers];
    let mut offset = headers;
    for (i, t) in textures.iter().enumerate() {
        if !t.is_valid() {
            continue;
        }
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => 0,
            Wrap::Mirror => 1,
            Wrap::Clamp => 2,
        };
        let filter = match t.filter {
            Filter::Nearest => 0,
            Filter::Linear => 1,
        };
        head[PAINT_HEADER * i..PAINT_HEADER * i + 6].copy_from_slice(&[
            offset as u32,
            t.width,
            t.height,
            wrap(t.wrap[0]),
            wrap(t.wrap[1]),
            filter,
        ]);
        let texels: &[u8] = bytemuck::cast_slice(&t.texels);
        out.slice(4 * offset..4 * offset + texels.len()).copy_from_slice(texels);
        offset += t.texels.len();
    }
    out.slice(..4 * headers).copy_from_slice(bytemuck::cast_slice(&head));
}

/// The `paint` buffer of `textures` ([`paint_words`]), written straight into its mapping at
/// creation (no host copy of the texels); through a copy when the mapping is refused.
fn upload_paint(device: &wgpu::Device, textures: &[PaintTexture]) -> wgpu::Buffer {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("paint"),
        size: paint_bytes(textures),
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: true,
    });
    let written = match buffer.slice(..).get_mapped_range_mut() {
        Ok(mut view) => {
            // Every byte is written: the headers, then each valid texture's texels.
            write_paint(textures, view.slice(..));
            true
        }
        Err(_) => false,
    };
    buffer.unmap();
    if written {
        return buffer;
    }
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("paint"),
        contents: bytemuck::cast_slice(&paint_words(textures)),
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// The size in bytes of [`paint_words`] for `textures`, without building it.
pub fn paint_bytes(textures: &[PaintTexture]) -> u64 {
    let texels: u64 = textures
        .iter()
        .filter(|t| t.is_valid())
        .map(|t| u64::from(t.width) * u64::from(t.height))
        .sum();
    4 * ((PAINT_HEADER * textures.len()).max(1) as u64 + texels)
}

/// Each vertex's paint texture as the shader reads it: `Triangles::texture`, with an index
/// out of range or of an invalid texture made `NO_TEXTURE` (as
/// `inkwash_math::geometry::paint_texture` treats it on the CPU).
fn vertex_textures(tris: &Triangles<'_>, nv: usize) -> Vec<u32> {
    (0..nv)
        .map(|i| match tris.texture.get(i) {
            Some(&t) if paint_texture(tris.textures, t).is_some() => t,
            _ => NO_TEXTURE,
        })
        .collect()
}

/// The control buffer's format: one byte of material slot per pixel, the narrowest that
/// carries the [`inkwash_math::material::MAX_SLOTS`] slots.
pub const CONTROL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Uint;

/// A per-vertex buffer holding the one attribute `attribute`, tightly packed.
const fn vertex_buffer(attribute: &'static [wgpu::VertexAttribute; 1]) -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: attribute[0].format.size(),
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: attribute,
    }
}

/// The geometry pass's uniform block (WGSL `GeometryUniforms`, 240 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GeometryUniforms {
    /// `proj · view`, multiplied in f64, converted to f32 (as the CPU rasteriser does).
    pub view_proj: [[f32; 4]; 4],
    /// World → view.
    pub view: [[f32; 4]; 4],
    /// `raster::normal_matrix(view)` as three 16-byte-aligned columns.
    pub normal_matrix: [[f32; 4]; 3],
    /// Paint colour.
    pub color: [f32; 3],
    /// 0 = watercolour (cel), 1 = ink.
    pub style: u32,
    /// Normalised light.
    pub light: [f32; 3],
    /// Ink silhouette width.
    pub silhouette_width: f32,
    /// Cel thresholds.
    pub cel_thresholds: [f32; 3],
    /// Ink darkness.
    pub ink_darkness: f32,
    /// Cel scales.
    pub cel_scales: [f32; 4],
}

impl GeometryUniforms {
    /// The block for a camera and sanitised shading parameters.
    pub fn new(raster: &RasterParams, s: &ShadeParams<f32>) -> Self {
        let to_f = |m: glam::DMat4| m.to_cols_array_2d().map(|c| c.map(|v| v as f32));
        let n = normal_matrix(raster.view).to_cols_array_2d();
        let col = |c: [f64; 3]| [c[0] as f32, c[1] as f32, c[2] as f32, 0.0];
        GeometryUniforms {
            view_proj: to_f(raster.proj * raster.view),
            view: to_f(raster.view),
            normal_matrix: [col(n[0]), col(n[1]), col(n[2])],
            color: s.color,
            style: match s.style {
                Style::Watercolour => 0,
                Style::Ink => 1,
            },
            light: s.light,
            silhouette_width: s.silhouette_width,
            cel_thresholds: s.cel_thresholds,
            ink_darkness: s.ink_darkness,
            cel_scales: s.cel_scales,
        }
    }
}

/// A mesh uploaded to the GPU.
pub(crate) struct GpuMesh {
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub colors: wgpu::Buffer,
    /// The control slot of each vertex as a `u32` (0 where `Triangles::control` has none).
    pub control: wgpu::Buffer,
    /// Texture coordinates ((0, 0) where `Triangles::uvs` has none).
    pub uvs: wgpu::Buffer,
    /// Each vertex's paint texture ([`vertex_textures`]).
    pub texture: wgpu::Buffer,
    /// The paint textures ([`paint_words`]).
    pub paint: wgpu::Buffer,
    /// Some vertex has a paint texture: a G-buffer frame then also writes the uv.
    pub textured: bool,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
}

impl GpuMesh {
    /// Uploads `tris`, keeping only the triangles the CPU rasteriser can draw: whole
    /// triangles whose three indices are in range of all three vertex slices (so the GPU never
    /// reads a vertex out of bounds) and whose positions are finite (the CPU drops a triangle
    /// with a non-finite clip coordinate; what a GPU does with one is undefined).
    pub fn upload(device: &wgpu::Device, tris: &Triangles<'_>) -> Self {
        let nv = tris.positions.len().min(tris.normals.len()).min(tris.colors.len());
        let mut indices = Vec::with_capacity(tris.indices.len() / 3 * 3);
        let finite = |i: u32| tris.positions[i as usize].iter().all(|c| c.is_finite());
        for t in tris.indices.chunks_exact(3) {
            if t.iter().all(|&i| (i as usize) < nv) && t.iter().all(|&i| finite(i)) {
                indices.extend_from_slice(t);
            }
        }
        let texture = vertex_textures(tris, nv);
        let textured = texture.iter().any(|&t| t != NO_TEXTURE);
        let buffer = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            // wgpu buffers must not be empty; pad to 16 bytes.
            let padded;
            let contents = if bytes.is_empty() {
                padded = [0u8; 16];
                &padded[..]
            } else {
                bytes
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        GpuMesh {
            positions: buffer(
                "positions",
                bytemuck::cast_slice(&tris.positions[..nv]),
                wgpu::BufferUsages::VERTEX,
            ),
            normals: buffer(
                "normals",
                bytemuck::cast_slice(&tris.normals[..nv]),
                wgpu::BufferUsages::VERTEX,
            ),
            colors: buffer(
                "colors",
                bytemuck::cast_slice(&tris.colors[..nv]),
                wgpu::BufferUsages::VERTEX,
            ),
            control: buffer(
                "control",
                bytemuck::cast_slice(
                    &(0..nv)
                        .map(|i| u32::from(tris.control.get(i).copied().unwrap_or(0)))
                        .collect::<Vec<u32>>(),
                ),
                wgpu::BufferUsages::VERTEX,
            ),
            uvs: buffer(
                "uvs",
                bytemuck::cast_slice(
                    &(0..nv)
                        .map(|i| tris.uvs.get(i).copied().unwrap_or([0.0; 2]))
                        .collect::<Vec<_>>(),
                ),
                wgpu::BufferUsages::VERTEX,
            ),
            texture: buffer("texture", bytemuck::cast_slice(&texture), wgpu::BufferUsages::VERTEX),
            paint: upload_paint(device, tris.textures),
            textured,
            indices: buffer("indices", bytemuck::cast_slice(&indices), wgpu::BufferUsages::INDEX),
            index_count: indices.len() as u32,
        }
    }
}

/// The geometry pass's targets.
pub(crate) struct GeometryTargets<'a> {
    pub color: &'a wgpu::TextureView,
    pub color_format: wgpu::TextureFormat,
    /// Normal and position targets (the G-buffer), when wanted.
    pub gbuffer: Option<(&'a wgpu::TextureView, &'a wgpu::TextureView)>,
    /// The object-space position target (`GBUFFER_FORMAT`; xyz, w = coverage), for
    /// `--pigment-space object`.
    pub object: Option<&'a wgpu::TextureView>,
    /// The control buffer target ([`CONTROL_FORMAT`]), when a material is directed.
    pub control: Option<&'a wgpu::TextureView>,
    /// The uv target ([`GBUFFER_FORMAT`]; uv, texture index or −1, w = coverage), with the G-buffer of a
    /// textured mesh.
    pub uv: Option<&'a wgpu::TextureView>,
    /// The split depth target (`Rgba16Float`, [`super::copy::DepthCopy::SplitF16`]), on
    /// devices that cannot copy the depth buffer into `R32Float`.
    pub split_depth: Option<&'a wgpu::TextureView>,
    pub depth: &'a wgpu::TextureView,
    pub timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
}

/// Records the geometry pass: colour cleared to white (blank paper), normal to 0 (w = 0:
/// not covered), position to (0, 0, 0, 1) (w = depth 1.0), object position to 0 (w = 0: not
/// covered), depth to 1.0; then the mesh. The fragment entry follows the targets:
/// `fs_color`, `fs_main` (G-buffer), `fs_object` (object position), `fs_main_object` (both);
/// then the control draw (`fs_control`), the uv draw (`fs_uv`) and the split depth draw
/// (`fs_depth_split`, cleared to depth 1) where they have targets.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    uniforms: &wgpu::Buffer,
    mesh: &GpuMesh,
    cull_back_faces: bool,
    t: GeometryTargets<'_>,
) -> Result<(), GpuError> {
    let g = GBUFFER_FORMAT;
    let (fragment, formats) = match (t.gbuffer.is_some(), t.object.is_some()) {
        (true, false) => ("fs_main", vec![t.color_format, g, g]),
        (false, false) => ("fs_color", vec![t.color_format]),
        (false, true) => ("fs_object", vec![t.color_format, g]),
        (true, true) => ("fs_main_object", vec![t.color_format, g, g, g]),
    };
    let pipeline = pipes.pipeline(&LAYOUT, fragment, &formats, Depth::Less, cull_back_faces, None)?;
    let bgl = pipes.bind_group_layout(&LAYOUT);
    let bg = super::bind_group(
        &pipes.ctx.device,
        &bgl,
        &LAYOUT,
        &[Res::Buffer(uniforms), Res::Buffer(&mesh.paint)],
    );
    let attach = |view, clear| {
        Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        })
    };
    let mut colors = vec![attach(t.color, WHITE)];
    if let Some((normal, position)) = t.gbuffer {
        colors.push(attach(normal, wgpu::Color::TRANSPARENT));
        colors.push(attach(
            position,
            wgpu::Color {
                r: 0.0,
                g: 0.0,
                b: 0.0,
                a: 1.0,
            },
        ));
    }
    if let Some(object) = t.object {
        colors.push(attach(object, wgpu::Color::TRANSPARENT));
    }
    // The later draws (control, uv) each draw the mesh again over the colour draw's depth
    // (test `Equal`, no write), writing what the fragment that won each pixel carries. Draws
    // of their own, since their targets do not fit beside the G-buffer's within the
    // colour-attachment bytes per sample (16 + 2·16 of 48 with rgba32float). The first draw
    // opens the timestamps and the last closes them.
    let far = wgpu::Color {
        r: 1.0,
        g: 0.0,
        b: 0.0,
        a: 1.0,
    };
    let none = wgpu::Color::TRANSPARENT;
    let later: Vec<(&str, &wgpu::TextureView, wgpu::TextureFormat, wgpu::Color)> = [
        t.control.map(|v| ("fs_control", v, CONTROL_FORMAT, none)),
        t.uv.map(|v| ("fs_uv", v, GBUFFER_FORMAT, none)),
        t.split_depth
            .map(|v| ("fs_depth_split", v, super::copy::DepthCopy::SplitF16.format(), far)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let n = later.len();
    // A draw between the first and the last writes none (wgpu refuses timestamp writes
    // with neither index).
    let ts = |i: usize| {
        t.timestamps
            .as_ref()
            .map(|ts| wgpu::RenderPassTimestampWrites {
                query_set: ts.query_set,
                beginning_of_pass_write_index: if i == 0 { ts.beginning_of_pass_write_index } else { None },
                end_of_pass_write_index: if i == n { ts.end_of_pass_write_index } else { None },
            })
            .filter(|w| w.beginning_of_pass_write_index.is_some() || w.end_of_pass_write_index.is_some())
    };
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("geometry"),
        color_attachments: &colors,
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: t.depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: ts(0),
        occlusion_query_set: None,
        multiview_mask: None,
    });
    draw_mesh(&mut pass, &pipeline, &bg, mesh);
    drop(pass);
    for (i, (entry, view, format, clear)) in later.into_iter().enumerate() {
        let pipeline = pipes.pipeline(&LAYOUT, entry, &[format], Depth::Equal, cull_back_faces, None)?;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(entry),
            color_attachments: &[attach(view, clear)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: t.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: ts(i + 1),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        draw_mesh(&mut pass, &pipeline, &bg, mesh);
    }
    Ok(())
}

/// Draws `mesh` (when it has triangles) with `pipeline` and the geometry bind group.
fn draw_mesh(pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline, bg: &wgpu::BindGroup, mesh: &GpuMesh) {
    if mesh.index_count > 0 {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bg, &[]);
        pass.set_vertex_buffer(0, mesh.positions.slice(..));
        pass.set_vertex_buffer(1, mesh.normals.slice(..));
        pass.set_vertex_buffer(2, mesh.colors.slice(..));
        pass.set_vertex_buffer(3, mesh.control.slice(..));
        pass.set_vertex_buffer(4, mesh.uvs.slice(..));
        pass.set_vertex_buffer(5, mesh.texture.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paint buffer's layout: headers, then each valid texture's texels at its offset;
    /// `paint_bytes` is its size without building it.
    #[test]
    fn paint_words_lay_out_headers_then_texels() {
        let t = |w: u32, h: u32, n: usize| PaintTexture {
            width: w,
            height: h,
            texels: (0..n).map(|i| [i as u8, 1, 2, 3]).collect(),
            wrap: [Wrap::Mirror, Wrap::Clamp],
            filter: Filter::Nearest,
        };
        let textures = [t(2, 1, 2), t(1, 1, 0), t(1, 2, 2)];
        let words = paint_words(&textures);
        assert_eq!(words.len() as u64 * 4, paint_bytes(&textures));
        assert_eq!(&words[0..8], &[24, 2, 1, 1, 2, 0, 0, 0]);
        assert_eq!(&words[8..16], &[0; 8], "the invalid texture has an empty header");
        assert_eq!(&words[16..22], &[26, 1, 2, 1, 2, 0]);
        assert_eq!(words[24], u32::from_le_bytes([0, 1, 2, 3]));
        assert_eq!(words.len(), 28);
        assert_eq!(paint_words(&[]), vec![0], "never empty");
        assert_eq!(paint_bytes(&[]), 4);
    }
}
