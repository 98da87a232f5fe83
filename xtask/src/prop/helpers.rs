//! The `helpers` property: `common.wgsl`'s exact helpers, run on the GPU one by one in a
//! compute harness over tables of inputs, against their Rust twins bit for bit.
//!
//! The passes see these helpers only through images, where many inputs never occur (a
//! `min_` of +0 and −0, a repeat-addressed texel 2²³ away, a sample at −∞, a normal-map
//! sample of exactly 0.5, whose normal 2n − 1 is zero and which `paper_light` replaces by
//! (0, 0, 1)). Each helper here
//! is exact by construction — selects, comparisons, integer arithmetic, `floor` and
//! subtractions that Sterbenz's lemma makes exact, and WGSL's correctly rounded `−` — so any
//! conforming device must return exactly the mirror's bits, and the check compares bits
//! (NaN results compare by NaN-ness: a device may change a NaN's payload).
//!
//! | entry point | helper | mirror |
//! |---|---|---|
//! | `helpers_floats` | `min_`, `max_`, `clamp01`, `clamp_param` | [`Float::min_`], [`Float::max_`], [`clamp01`], [`clamp_param`] |
//! | `helpers_texels` | `repeat_texel`, `clamp_texel` | [`repeat_texel`], [`clamp_texel`] |
//! | `helpers_bilinear` | `bilinear_setup` | [`bilinear_setup`] |
//! | `helpers_carrier` | `encode_f32_unorm8`, `decode_f32_unorm8` | their contract: each encoded byte survives a float→unorm8 conversion rounding to nearest or toward zero, and the decode of the stored bytes is the f32 itself |
//! | `helpers_paper` | `paper_light` (paper.lib.wgsl) at the zero normal | [`paper_light`], with the one contraction a GPU may make of `1 − s + s·d` |
//! | `vs_fullscreen` + `helpers_cover` | `vs_fullscreen` | its contract: the one triangle covers every pixel of a viewport as wide (and as tall) as the device allows, up to 8192 |
//!
//! The inputs are fixed tables (edges of every precondition) plus pseudo-random rows from the
//! seed; a row is one case.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use inkwash_math::common::{bilinear_setup, clamp01, clamp_param, clamp_texel, repeat_texel};
use inkwash_math::paper::paper_light;
use inkwash_math::Float;
use wgpu::util::DeviceExt as _;

use super::{Gpu, PassResult, Status};

/// The harness: `common.wgsl` and one compute entry point per table.
const HARNESS: &str = r"//#include common.wgsl
//#include paper.lib.wgsl

@group(0) @binding(0) var<storage, read> helper_in: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> helper_out: array<vec4<u32>>;

fn helper_f(u: u32) -> f32 {
    return bitcast<f32>(u);
}

fn helper_u(x: f32) -> u32 {
    return bitcast<u32>(x);
}

@fragment
fn helpers_cover() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}

@compute @workgroup_size(64)
fn helpers_floats(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&helper_in) {
        return;
    }
    let a = helper_f(helper_in[id.x].x);
    let b = helper_f(helper_in[id.x].y);
    helper_out[id.x] = vec4<u32>(helper_u(min_(a, b)), helper_u(max_(a, b)), helper_u(clamp01(a)), helper_u(clamp_param(a, b)));
}

@compute @workgroup_size(64)
fn helpers_texels(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&helper_in) {
        return;
    }
    let i = bitcast<i32>(helper_in[id.x].x);
    let n = helper_in[id.x].y;
    helper_out[id.x] = vec4<u32>(repeat_texel(i, n), clamp_texel(i, n), 0u, 0u);
}

@compute @workgroup_size(64)
fn helpers_bilinear(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&helper_in) {
        return;
    }
    let v = helper_in[id.x];
    let r = bilinear_setup(vec2<f32>(helper_f(v.x), helper_f(v.y)), vec2<f32>(helper_f(v.z), helper_f(v.z)), vec2<f32>(helper_f(v.w), helper_f(v.w)));
    helper_out[id.x] = vec4<u32>(bitcast<u32>(r.i.x), bitcast<u32>(r.i.y), helper_u(r.f.x), helper_u(r.f.y));
}

@compute @workgroup_size(64)
fn helpers_carrier(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&helper_in) {
        return;
    }
    let v = helper_in[id.x];
    let e = encode_f32_unorm8(helper_f(v.x));
    // The stored bytes, as the Rgba8Unorm texture returns them: byte / 255, from the host.
    let loaded = vec4<f32>(helper_f(v.y), helper_f(v.z), helper_f(v.w), 0.0);
    let d = decode_f32_unorm8(loaded);
    helper_out[id.x] = vec4<u32>(helper_u(e.x), helper_u(e.w), helper_u(d), 0u);
}

@compute @workgroup_size(64)
fn helpers_paper(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&helper_in) {
        return;
    }
    let v = helper_in[id.x];
    let l = vec3<f32>(helper_f(v.x), helper_f(v.y), helper_f(v.z));
    let c = paper_light(vec3<f32>(0.5, 0.25, 0.75), vec3<f32>(0.5, 0.5, 0.5), l, helper_f(v.w));
    helper_out[id.x] = vec4<u32>(helper_u(c.x), helper_u(c.y), helper_u(c.z), 0u);
}
";

/// One table: the entry point, its input rows, and the check of one output row (`Err`: what
/// is wrong).
struct Table {
    entry: &'static str,
    rows: Vec<[u32; 4]>,
    check: fn(&[u32; 4], &[u32; 4]) -> Result<(), String>,
}

/// A small deterministic generator (splitmix64) for the pseudo-random rows.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        inkwash_math::texture::mix64(self.0)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Floats at every edge the helpers treat specially: signed zeros, the unit interval's ends
/// and their neighbours, ±PARAM_LIMIT and beyond, infinities, NaNs (quiet, signalling,
/// negative). No denormals: a device may flush a denormal operand of a comparison.
fn special_floats() -> Vec<f32> {
    let limit = inkwash_math::common::PARAM_LIMIT as f32;
    let mut v = vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        1.0f32.next_up(),
        1.0f32.next_down(),
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
        2.0,
        -2.0,
        limit,
        -limit,
        limit.next_up(),
        (-limit).next_down(),
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    v.extend(super::gen::NANS.map(f32::from_bits));
    v
}

fn same_bits(what: &str, gpu: u32, cpu: f32) -> Result<(), String> {
    let g = f32::from_bits(gpu);
    if g.to_bits() == cpu.to_bits() || (g.is_nan() && cpu.is_nan()) {
        Ok(())
    } else {
        Err(format!(
            "{what}: GPU {g:?} ({gpu:#010x}), mirror {cpu:?} ({:#010x})",
            cpu.to_bits()
        ))
    }
}

fn floats(rng: &mut Rng) -> Table {
    let s = special_floats();
    let mut rows: Vec<[u32; 4]> = Vec::new();
    for &a in &s {
        for &b in &s {
            rows.push([a.to_bits(), b.to_bits(), 0, 0]);
        }
    }
    for _ in 0..512 {
        let a = f32::from_bits(rng.next() as u32);
        let b = if rng.below(2) == 0 {
            a
        } else {
            f32::from_bits(rng.next() as u32)
        };
        let flush = |x: f32| if x.is_subnormal() { 0.0 } else { x };
        rows.push([flush(a).to_bits(), flush(b).to_bits(), 0, 0]);
    }
    Table {
        entry: "helpers_floats",
        rows,
        check: |i, o| {
            let (a, b) = (f32::from_bits(i[0]), f32::from_bits(i[1]));
            same_bits(&format!("min_({a:?}, {b:?})"), o[0], a.min_(b))?;
            same_bits(&format!("max_({a:?}, {b:?})"), o[1], a.max_(b))?;
            same_bits(&format!("clamp01({a:?})"), o[2], clamp01(a))?;
            same_bits(&format!("clamp_param({a:?}, {b:?})"), o[3], clamp_param(a, b))
        },
    }
}

/// `repeat_texel`'s precondition: `1 ≤ n ≤ 65536`, `|i| ≤ 2²³ + 2`.
const TEXEL_LIMIT: i32 = (1 << 23) + 2;

fn texels(rng: &mut Rng) -> Table {
    let sizes = [
        1u32, 2, 3, 5, 7, 9, 24, 63, 64, 255, 256, 1000, 4095, 4096, 65535, 65536,
    ];
    let mut rows = Vec::new();
    for &n in &sizes {
        let m = n as i64;
        let mut is: Vec<i64> = vec![0, 1, -1, 2, -2, m - 1, m, m + 1, -m + 1, -m, -m - 1];
        is.extend([TEXEL_LIMIT, -TEXEL_LIMIT, TEXEL_LIMIT - 1, -TEXEL_LIMIT + 1].map(i64::from));
        // Multiples of n and their neighbours at every scale up to the limit: where a float
        // quotient is nearest an integer.
        let mut k = 1i64;
        while k * m <= i64::from(TEXEL_LIMIT) + m {
            for d in [-1, 0, 1] {
                is.extend([k * m + d, -(k * m) + d]);
            }
            k = k * 3 + 1;
        }
        for _ in 0..64 {
            is.push(rng.below(2 * TEXEL_LIMIT as u64 + 1) as i64 - i64::from(TEXEL_LIMIT));
        }
        for i in is {
            if i.abs() <= i64::from(TEXEL_LIMIT) {
                rows.push([(i as i32) as u32, n, 0, 0]);
            }
        }
    }
    Table {
        entry: "helpers_texels",
        rows,
        check: |i, o| {
            let (x, n) = (i[0] as i32, i[1]);
            let (r, c) = (repeat_texel(x, n), clamp_texel(x, n));
            if o[0] != r {
                return Err(format!("repeat_texel({x}, {n}): GPU {}, mirror {r}", o[0]));
            }
            if o[1] != c {
                return Err(format!("clamp_texel({x}, {n}): GPU {}, mirror {c}", o[1]));
            }
            Ok(())
        },
    }
}

fn bilinear(rng: &mut Rng) -> Table {
    let lim = inkwash_math::common::COORD_LIMIT as f32;
    // The bounds the samplers use: clamp addressing's [−1, size] and repeat's ±COORD_LIMIT.
    let bounds = [(-1.0f32, 1.0f32), (-1.0, 7.0), (-1.0, 64.0), (-lim, lim)];
    let mut qs = special_floats();
    qs.extend([-1.5, -0.5, 0.25, 0.75, 1.5, 6.5, 7.25, 7.5, 7.75, 63.5, 64.5, 100.0]);
    qs.extend([
        lim,
        -lim,
        lim + 0.5,
        -lim + 0.5,
        lim.next_up(),
        (-lim).next_down(),
        1e30,
        -1e30,
    ]);
    let mut rows = Vec::new();
    for &(lo, hi) in &bounds {
        for &qx in &qs {
            let qy = qs[rng.below(qs.len() as u64) as usize];
            rows.push([qx.to_bits(), qy.to_bits(), lo.to_bits(), hi.to_bits()]);
        }
        for _ in 0..64 {
            let q = |rng: &mut Rng| {
                (rng.below(1 << 20) as f32 / 4096.0 - 128.0) * if rng.below(4) == 0 { 65536.0 } else { 1.0 }
            };
            rows.push([q(rng).to_bits(), q(rng).to_bits(), lo.to_bits(), hi.to_bits()]);
        }
    }
    Table {
        entry: "helpers_bilinear",
        rows,
        check: |i, o| {
            let [qx, qy, lo, hi] = i.map(f32::from_bits);
            let (ii, f) = bilinear_setup([qx, qy], [lo, lo], [hi, hi]);
            let what = format!("bilinear_setup(({qx:?}, {qy:?}), {lo:?}, {hi:?})");
            for k in 0..2 {
                if o[k] as i32 != ii[k] {
                    return Err(format!("{what}: i[{k}] GPU {}, mirror {}", o[k] as i32, ii[k]));
                }
                same_bits(&format!("{what}: f[{k}]"), o[2 + k], f[k])?;
            }
            Ok(())
        },
    }
}

fn carrier(rng: &mut Rng) -> Table {
    let mut xs: Vec<u32> = special_floats().iter().map(|v| v.to_bits()).collect();
    xs.extend([
        0x0000_00ffu32,
        0xff00_0000,
        0x00ff_00ff,
        0x8000_0001,
        0x7f7f_ffff,
        0x0000_0001,
    ]);
    // Every byte in every lane.
    xs.extend((0..=255u32).map(|b| b * 0x0101_0101));
    for _ in 0..1024 {
        xs.push(rng.next() as u32);
    }
    let rows = xs
        .into_iter()
        .map(|u| {
            // The bytes the texture holds, loaded as byte / 255 (the unorm8 → float
            // conversion, exact to the nearest f32); the fourth byte is checked through the
            // encode alone.
            let b = |k: u32| (f32::from(((u >> (8 * k)) & 255) as u8) / 255.0).to_bits();
            [u, b(0), b(1), b(2)]
        })
        .collect();
    Table {
        entry: "helpers_carrier",
        rows,
        check: |i, o| {
            let u = i[0];
            for (lane, k) in [(0usize, 0u32), (1, 3)] {
                let byte = f64::from((u >> (8 * k)) & 255);
                let v = f64::from(f32::from_bits(o[lane])) * 255.0;
                if v.round() != byte || v.floor() != byte {
                    return Err(format!(
                        "encode_f32_unorm8({:#010x}) byte {k}: {v} × 1/255 does not store byte {byte} under both roundings",
                        u
                    ));
                }
            }
            // Bytes 0..2 from the host, byte 3 as 0: the decode is u with its top byte cleared.
            let want = u & 0x00ff_ffff;
            if o[2] != want {
                return Err(format!(
                    "decode_f32_unorm8 of the bytes of {:#010x} (top byte 0): GPU {:#010x}, want {want:#010x}",
                    u, o[2]
                ));
            }
            Ok(())
        },
    }
}

/// `paper_light` at the zero normal: a normal-map sample of (0.5, 0.5, 0.5), whose
/// 2n − 1 is exactly 0, so `normalize_or` returns its fallback (0, 0, 1) and everything after
/// it is exact but `k = 1 − s + s·d`, which a GPU may contract into one FMA: the result is the
/// mirror's bits or those of the contracted `k`. Colour (0.5, 0.25, 0.75); light directions
/// with every component nonzero (each of the fallback's components then shows), strengths
/// in (0, 1]. The passes reach the fallback only at a half-way mix of texels 0 and 255.
fn paper(rng: &mut Rng) -> Table {
    let mut rows = Vec::new();
    let strengths = [0.25f32, 0.5, 0.7, 1.0];
    let mut dirs: Vec<[f32; 3]> = vec![[0.6, 0.0, 0.8], [0.0, 0.6, 0.8], [0.48, 0.6, 0.64], [-0.48, -0.6, 0.64]];
    for _ in 0..60 {
        let c =
            |rng: &mut Rng| (rng.below(1 << 16) as f32 + 1.0) / 65537.0 * if rng.below(2) == 0 { -1.0 } else { 1.0 };
        dirs.push([c(rng), c(rng), c(rng).abs()]);
    }
    for l in &dirs {
        for &s in &strengths {
            rows.push([l[0].to_bits(), l[1].to_bits(), l[2].to_bits(), s.to_bits()]);
        }
    }
    Table {
        entry: "helpers_paper",
        rows,
        check: |i, o| {
            let [lx, ly, lz, s] = i.map(f32::from_bits);
            let c = [0.5f32, 0.25, 0.75];
            let mirror = paper_light(c, [0.5f32; 3], [lx, ly, lz], s);
            // With 1 − s + s·d contracted: d = max(l · (0, 0, 1), 0) = max(lz, 0) exactly.
            let k = s.mul_add(lz.max(0.0), 1.0 - s);
            let fused = c.map(|v| clamp01(v * k));
            for ch in 0..3 {
                let g = f32::from_bits(o[ch]);
                if g.to_bits() != mirror[ch].to_bits() && g.to_bits() != fused[ch].to_bits() {
                    return Err(format!(
                        "paper_light(c, (0.5, 0.5, 0.5), ({lx:?}, {ly:?}, {lz:?}), {s:?})[{ch}]: GPU {g:?}, mirror {:?} (contracted {:?})",
                        mirror[ch], fused[ch]
                    ));
                }
            }
            Ok(())
        },
    }
}

/// Runs one table on the device; the output rows.
fn run_table(ctx: &inkwash_gpu::GpuContext, module: &wgpu::ShaderModule, t: &Table) -> Result<Vec<[u32; 4]>, String> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(t.entry),
        layout: None,
        module,
        entry_point: Some(t.entry),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        cache: None,
    });
    let bytes: Vec<u8> = t.rows.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    let size = bytes.len() as u64;
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("helpers in"),
        contents: &bytes,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("helpers out"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("helpers readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("helpers"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("helpers") });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(t.entry),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((t.rows.len() as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&output, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(format!("error: renderer: {}: {e}", t.entry));
    }
    let bytes = inkwash_gpu::readback::read_buffer(device, &staging)
        .map_err(|e| format!("reading the helpers' readback: {e}"))?;
    let out = bytes
        .chunks_exact(16)
        .map(|c| std::array::from_fn(|k| u32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]])))
        .collect();
    Ok(out)
}

/// `vs_fullscreen`'s contract: drawn into a `w × h` target cleared to 0, its triangle (with
/// `helpers_cover`, which writes 1) leaves no pixel unwritten. The number of unwritten
/// pixels and the first of them.
fn cover(
    ctx: &inkwash_gpu::GpuContext,
    module: &wgpu::ShaderModule,
    (w, h): (u32, u32),
) -> Result<(u64, Option<(u32, u32)>), String> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("helpers cover"),
        layout: None,
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("helpers_cover"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let target = ctx.texture_2d(
        "helpers cover",
        (w, h),
        format,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let view = target.create_view(&wgpu::TextureViewDescriptor::default());
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("helpers cover"),
    });
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("helpers cover"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.draw(0..3, 0..1);
    }
    ctx.queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(format!("error: renderer: vs_fullscreen: {e}"));
    }
    let img = inkwash_gpu::readback::read_rgba8_texture(device, &ctx.queue, &target)
        .map_err(|e| format!("reading the coverage back: {e}"))?;
    let mut missed = 0u64;
    let mut first = None;
    for (x, y, px) in img.enumerate_pixels() {
        if px.0[0] != 255 {
            missed += 1;
            first.get_or_insert((x, y));
        }
    }
    Ok((missed, first))
}

/// The harness composed with `common.wgsl` from `shader_dir` (mutation testing) or the
/// embedded shaders.
fn harness_source(shader_dir: Option<&Path>) -> Result<String, String> {
    let lookup = |name: &str| -> Option<String> {
        if name == "helpers_harness.wgsl" {
            return Some(HARNESS.to_string());
        }
        match shader_dir {
            Some(d) => std::fs::read_to_string(d.join(name)).ok(),
            None => inkwash_gpu::shader::builtin_source(name).map(str::to_string),
        }
    };
    inkwash_gpu::shader::compose("helpers_harness.wgsl", &lookup)
        .map(|c| c.source)
        .map_err(|e| format!("error: renderer: composing the helpers' harness: {e}"))
}

/// The long side of the viewports `vs_fullscreen` must cover (or the device's limit): a
/// triangle short of the viewport's corners by a factor 1 + ε misses the edge pixels once
/// the side exceeds about 1/ε.
const COVER_SIDE: u32 = 8192;

/// The tables for `seed`, in the order they run.
fn tables(seed: u64) -> [Table; 5] {
    let mut rng = Rng(seed);
    [
        floats(&mut rng),
        texels(&mut rng),
        bilinear(&mut rng),
        carrier(&mut rng),
        paper(&mut rng),
    ]
}

/// The kinds of case (`floats`, `texels`, `bilinear`, `carrier`, `paper`, `cover`) and how many rows
/// each table holds for `seed` (two viewports for `cover`): what a passing run must report
/// in its `by_kind`.
pub fn table_sizes(seed: u64) -> Vec<(String, u32)> {
    let mut v: Vec<(String, u32)> = tables(seed).iter().map(|t| (kind(t), t.rows.len() as u32)).collect();
    // And the two viewports of the coverage check.
    v.push(("cover".to_string(), 2));
    v
}

fn kind(t: &Table) -> String {
    t.entry.trim_start_matches("helpers_").to_string()
}

/// Runs every table: one case per row.
pub(super) fn run(gpu: &Gpu, seed: u64) -> PassResult {
    let start = Instant::now();
    let tables = tables(seed);
    let fail = |msg: String, by_kind: Vec<(String, u32)>, cases: u32| PassResult {
        pass: "helpers".to_string(),
        cases,
        texels: u64::from(cases),
        by_kind,
        status: Status::Fail(format!("prop helpers: FAILED (seed {seed})\n{msg}")),
        elapsed: start.elapsed(),
        token: None,
    };
    let source = match harness_source(gpu.shader_dir()) {
        Ok(s) => s,
        Err(e) => return fail(e, Vec::new(), 0),
    };
    let ctx = gpu.context();
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("helpers harness"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return fail(format!("error: renderer: the helpers' harness: {e}"), Vec::new(), 0);
    }
    let mut by_kind = Vec::new();
    let mut cases = 0u32;
    for t in &tables {
        let out = match run_table(ctx, &module, t) {
            Ok(o) => o,
            Err(e) => return fail(e, by_kind, cases),
        };
        let mut bad = String::new();
        let mut n_bad = 0;
        for (i, o) in t.rows.iter().zip(&out) {
            if let Err(e) = (t.check)(i, o) {
                n_bad += 1;
                if n_bad <= 8 {
                    let _ = writeln!(bad, "  {e}");
                }
            }
        }
        if n_bad > 0 {
            return fail(
                format!(
                    "{}: {n_bad} of {} rows differ from the mirror:\n{bad}",
                    t.entry,
                    t.rows.len()
                ),
                by_kind,
                cases,
            );
        }
        cases += t.rows.len() as u32;
        by_kind.push((kind(t), t.rows.len() as u32));
    }
    let side = ctx.device.limits().max_texture_dimension_2d.min(COVER_SIDE);
    for size in [(side, 2), (2, side)] {
        match cover(ctx, &module, size) {
            Ok((0, _)) => {}
            Ok((missed, first)) => {
                return fail(
                    format!(
                    "vs_fullscreen: {missed} of the {} pixels of a {}×{} viewport not covered (the first at {first:?})",
                    u64::from(size.0) * u64::from(size.1),
                    size.0,
                    size.1
                ),
                    by_kind,
                    cases,
                )
            }
            Err(e) => return fail(e, by_kind, cases),
        }
    }
    cases += 2;
    by_kind.push(("cover".to_string(), 2));
    PassResult {
        pass: "helpers".to_string(),
        cases,
        texels: u64::from(cases),
        by_kind,
        status: Status::Pass,
        elapsed: start.elapsed(),
        token: None,
    }
}
