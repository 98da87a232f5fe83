//! Per-pass timings: GPU timestamp queries when the device has `TIMESTAMP_QUERY` (lavapipe
//! does), else the wall clock around submit-and-wait of each pass; and [`Timings`], the
//! `--timings` JSON.

use crate::context::{AdapterReport, GpuContext};
use crate::error::GpuError;
use std::collections::BTreeMap;
use std::time::Instant;

/// Timing of one pass over the frames rendered (the `passes` entries of `--timings`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PassTiming {
    /// Pass name: `geometry`, `wobble`, `edge`, `pigment`, `paper`, `fused.factors` (the
    /// split fused kernel's static factors, drawn only over tiles that do not hold them yet),
    /// `fused.wobble` (its first pass), `fused`, `output`
    /// (the float → rgba8 conversion) or `blank_paper` (the cached paper outside the painted
    /// region, rebuilt only when its inputs change).
    pub name: String,
    /// Median over the runs, in milliseconds (0 when it never ran).
    pub median_ms: f64,
    /// Fastest run.
    pub min_ms: f64,
    /// Slowest run.
    pub max_ms: f64,
    /// Frames in which it ran.
    pub runs: u32,
    /// True when it never ran because its parameters made it the identity.
    pub skipped: bool,
    /// Frames in which its cached output was reused instead (the graph's dependency
    /// tracking, with `RenderOptions::reuse_outputs`).
    pub reused: u32,
}

/// The adapter, as `--timings` reports it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct TimingAdapter {
    /// Adapter name.
    pub name: String,
    /// Backend (`vulkan`, …).
    pub backend: String,
    /// Device type (`Cpu` for lavapipe).
    pub device_type: String,
}

/// Timings accumulated over the frames since the renderer was created or
/// [`crate::GpuRenderer::reset_timings`]. Serialises to the `--timings` schema:
///
/// ```text
/// { "adapter": {"name", "backend", "device_type"}, "width", "height", "frames", "variant",
///   "passes": [{"name", "median_ms", "min_ms", "max_ms", "runs", "skipped", "reused"}],
///   "frame_median_ms", "post_median_ms", "copy_floor_median_ms",
///   "copy_floor_format_median_ms", "intermediate_format", "accuracy", "timer",
///   "painted_region": {"rect": [x0, y0, x1, y1], "tiles", "tile_size", "fraction"} | null,
///   "phases": {"adapter_device_ms", "pipelines_ms", "textures_ms", "decode_ms", "upload_ms",
///              "frames_ms", "readback_ms", "copy_floor_ms", "encode_ms", "other_ms",
///              "total_ms"} | null }
/// ```
///
/// - `frame_median_ms` is the median over frames of the GPU time from the first pass's start
///   to the last pass's end (timestamps), or of the wall time of the frame's submissions
///   (wall clock).
/// - `post_median_ms` is the median over frames of the summed time of every step after
///   geometry, up to and including the write of the 8-bit output (the blank paper in the
///   frames that rebuild it).
/// - `copy_floor_median_ms` is the fixed denominator of every ratio: a plain full-screen
///   `textureLoad` copy `Rgba8Unorm` → `Rgba8Unorm` at the frame's size, measured in the
///   same run after each frame. `copy_floor_format_median_ms` is the same copy in the
///   intermediate format. Both `null` unless `RenderOptions::measure_copy_floor`.
/// - `painted_region` is the last frame's: the tiles the post passes were restricted to
///   (`tiles`, `tile_size` px square), the smallest rectangle holding them (`rect`) and the
///   share of the frame's pixels they hold (`fraction`); `null` before the first frame, or
///   when nothing was painted. With the per-pass `skipped` and `reused` entries it shows what
///   skipping saved.
/// - `phases` is the process's wall time by phase ([`Phases`]), which the CLI fills in
///   (`null` from [`crate::GpuRenderer::timings`] itself).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Timings {
    /// The adapter used.
    pub adapter: TimingAdapter,
    /// Frame width of the last frame.
    pub width: u32,
    /// Frame height of the last frame.
    pub height: u32,
    /// Frames rendered.
    pub frames: u32,
    /// `multipass` or `fused`.
    pub variant: String,
    /// Per pass, in pipeline order.
    pub passes: Vec<PassTiming>,
    /// Median frame time.
    pub frame_median_ms: f64,
    /// Median over frames of every step after geometry, the 8-bit output's write included.
    pub post_median_ms: f64,
    /// Median of the `Rgba8Unorm` copy floor, if measured: the denominator of every ratio.
    pub copy_floor_median_ms: Option<f64>,
    /// Median of the same copy in the intermediate format, if measured.
    pub copy_floor_format_median_ms: Option<f64>,
    /// `rgba8unorm`, `rgba16float` or `rgba32float`.
    pub intermediate_format: String,
    /// The accuracy the intermediate format gives the default chain
    /// ([`crate::IntermediateFormat::accuracy`]).
    pub accuracy: String,
    /// `gpu-timestamp` or `wall-clock`.
    pub timer: String,
    /// The last frame's painted region, if any.
    pub painted_region: Option<PaintedRegion>,
    /// The process's wall time by phase, when the caller filled it in.
    pub phases: Option<Phases>,
}

/// The two copy floors measured after one frame, in ms (see [`Timings`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CopyFloors {
    /// `Rgba8Unorm` → `Rgba8Unorm`.
    pub unorm8_ms: f64,
    /// The same copy in the intermediate format.
    pub format_ms: f64,
    /// Host wall time of measuring both (submit and wait included).
    pub wall_ms: f64,
}

/// Where a renderer's host time went since it was created, in ms (never reset): the
/// renderer's share of [`Phases`].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RendererPhases {
    /// Creating shader modules and pipelines (naga's validation included), up front and on
    /// first use.
    pub pipelines_ms: f64,
    /// Uploading meshes, effect textures and `stylize` inputs, and binning a mesh's
    /// triangles into the painted tiles.
    pub upload_ms: f64,
    /// Recording, submitting and waiting for the frames, less the other phases inside them.
    pub frames_ms: f64,
    /// Mapping the read-back buffers and decoding them into images.
    pub readback_ms: f64,
    /// Measuring the copy floors (only with `RenderOptions::measure_copy_floor`).
    pub copy_floor_ms: f64,
}

/// `--timings`' `phases`: the process's wall time by phase, in ms. `total_ms` is the
/// process's wall time up to writing the timings; `other_ms` what the named phases leave of
/// it (argument parsing, scene framing, the exit path). A turntable's or batch's `encode_ms`
/// runs on the writer thread beside the frames, so there the phases may sum to more than
/// `total_ms` and `other_ms` is 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Phases {
    /// Creating the instance, adapter and device (and the renderer, less its pipelines).
    pub adapter_device_ms: f64,
    /// Creating shader modules and pipelines.
    pub pipelines_ms: f64,
    /// Generating or reading the effect textures.
    pub textures_ms: f64,
    /// Reading the inputs: the scene file, the `stylize` image, the preset.
    pub decode_ms: f64,
    /// Uploading meshes, textures and images to the device (and binning a mesh's triangles
    /// into the painted tiles).
    pub upload_ms: f64,
    /// Rendering the frames.
    pub frames_ms: f64,
    /// Reading the frames back.
    pub readback_ms: f64,
    /// Measuring the copy floors for these timings.
    pub copy_floor_ms: f64,
    /// Encoding and writing the outputs (PNGs, animations, pass dumps).
    pub encode_ms: f64,
    /// The rest of `total_ms`, never negative.
    pub other_ms: f64,
    /// The process's wall time.
    pub total_ms: f64,
}

impl Phases {
    /// The phases of a process: the renderer's `r`, the device's creation
    /// `adapter_device_ms` (which the pipelines warmed up then are taken out of: pass the
    /// pipelines' time at that moment as `warm_pipelines_ms`), and the CLI's own phases.
    pub fn new(
        r: RendererPhases,
        adapter_device_ms: f64,
        warm_pipelines_ms: f64,
        textures_ms: f64,
        decode_ms: f64,
        encode_ms: f64,
        total_ms: f64,
    ) -> Phases {
        let mut p = Phases {
            adapter_device_ms: (adapter_device_ms - warm_pipelines_ms).max(0.0),
            pipelines_ms: r.pipelines_ms,
            textures_ms,
            decode_ms,
            upload_ms: r.upload_ms,
            frames_ms: r.frames_ms.max(0.0),
            readback_ms: r.readback_ms,
            copy_floor_ms: r.copy_floor_ms,
            encode_ms,
            other_ms: 0.0,
            total_ms,
        };
        let named = p.adapter_device_ms
            + p.pipelines_ms
            + p.textures_ms
            + p.decode_ms
            + p.upload_ms
            + p.frames_ms
            + p.readback_ms
            + p.copy_floor_ms
            + p.encode_ms;
        p.other_ms = (total_ms - named).max(0.0);
        p
    }
}

/// Where the post passes drew (`RenderOptions::painted_region`; outside it is the cached
/// blank paper), as `--timings` reports it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PaintedRegion {
    /// The smallest rectangle holding the painted tiles: `[x0, y0, x1, y1]`, pixels, end
    /// exclusive.
    pub rect: [u32; 4],
    /// The painted tiles, `tile_size` px square (cut at the frame's edge).
    pub tiles: usize,
    /// [`inkwash_math::raster::TILE`].
    pub tile_size: u32,
    /// The share of the frame's pixels that the post passes shade: the painted tiles' area
    /// over the frame's (1 = the whole frame).
    pub fraction: f64,
}

impl Timings {
    /// Pretty-printed JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("timings serialise")
    }

    /// The timing of pass `name`, if it appears.
    pub fn pass(&self, name: &str) -> Option<&PassTiming> {
        self.passes.iter().find(|p| p.name == name)
    }
}

#[derive(Default, Clone, Debug)]
struct PassAcc {
    samples: Vec<f64>,
    skipped: u32,
    reused: u32,
}

/// Samples collected frame by frame.
#[derive(Default, Clone, Debug)]
pub(crate) struct TimingAccumulator {
    frames: u32,
    size: (u32, u32),
    passes: BTreeMap<&'static str, PassAcc>,
    frame: Vec<f64>,
    post: Vec<f64>,
    copy_floor: Vec<f64>,
    copy_floor_format: Vec<f64>,
    region: Option<([u32; 4], usize, u64)>,
}

/// The median of `v` (the mean of the middle two for an even count); `None` for none.
pub fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

impl TimingAccumulator {
    /// Adds one frame: per-pass durations (summed per name; every step but `geometry` is the
    /// frame's post time), the skipped and reused passes, the frame time and, optionally, the
    /// copy floors.
    pub fn add_frame(
        &mut self,
        size: (u32, u32),
        durations: &[(&'static str, f64)],
        skipped: &[&'static str],
        reused: &[&'static str],
        frame_ms: f64,
        copy_floors: Option<CopyFloors>,
    ) {
        self.frames += 1;
        self.size = size;
        let mut per: BTreeMap<&'static str, f64> = BTreeMap::new();
        for &(n, d) in durations {
            *per.entry(n).or_default() += d;
        }
        for (n, d) in per {
            self.passes.entry(n).or_default().samples.push(d);
        }
        for &n in skipped {
            self.passes.entry(n).or_default().skipped += 1;
        }
        for &n in reused {
            self.passes.entry(n).or_default().reused += 1;
        }
        self.frame.push(frame_ms);
        self.post.push(
            durations
                .iter()
                .filter(|(n, _)| *n != inkwash_math::registry::GEOMETRY.name)
                .map(|(_, d)| d)
                .sum(),
        );
        if let Some(c) = copy_floors {
            self.copy_floor.push(c.unorm8_ms);
            self.copy_floor_format.push(c.format_ms);
        }
    }

    /// Records the painted region of the frame just added (`None`: nothing painted): its
    /// bounding rectangle, its tiles and the pixels they hold.
    pub fn set_region(&mut self, region: Option<[u32; 4]>, tiles: usize, shaded: u64) {
        self.region = region.map(|r| (r, tiles, shaded));
    }

    pub fn report(
        &self,
        adapter: &AdapterReport,
        variant: &str,
        format: crate::IntermediateFormat,
        timer: &str,
    ) -> Timings {
        let passes = inkwash_math::registry::timed_steps()
            .filter_map(|name| {
                let a = self.passes.get(name)?;
                let min = a.samples.iter().copied().fold(f64::INFINITY, f64::min);
                let max = a.samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                Some(PassTiming {
                    name: name.to_string(),
                    median_ms: median(&a.samples).unwrap_or(0.0),
                    min_ms: if a.samples.is_empty() { 0.0 } else { min },
                    max_ms: if a.samples.is_empty() { 0.0 } else { max },
                    runs: a.samples.len() as u32,
                    skipped: a.samples.is_empty() && a.skipped > 0,
                    reused: a.reused,
                })
            })
            .collect();
        Timings {
            adapter: TimingAdapter {
                name: adapter.name.clone(),
                backend: adapter.backend.clone(),
                device_type: adapter.device_type.clone(),
            },
            width: self.size.0,
            height: self.size.1,
            frames: self.frames,
            variant: variant.to_string(),
            passes,
            frame_median_ms: median(&self.frame).unwrap_or(0.0),
            post_median_ms: median(&self.post).unwrap_or(0.0),
            copy_floor_median_ms: median(&self.copy_floor),
            copy_floor_format_median_ms: median(&self.copy_floor_format),
            intermediate_format: format.name().to_string(),
            accuracy: format.accuracy().to_string(),
            timer: timer.to_string(),
            painted_region: self.region.map(|(rect, tiles, shaded)| PaintedRegion {
                rect,
                tiles,
                tile_size: inkwash_math::raster::TILE,
                fraction: shaded as f64 / (f64::from(self.size.0) * f64::from(self.size.1)).max(1.0),
            }),
            phases: None,
        }
    }
}

/// Maximum timed passes per frame.
const MAX_TIMED: u32 = 32;

/// Records a frame's passes into one command encoder (timestamp mode) or submits and waits
/// for each pass separately (wall-clock mode), and reports each pass's duration.
pub(crate) struct Recorder {
    ctx: GpuContext,
    encoder: Option<wgpu::CommandEncoder>,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
    marks: Vec<(&'static str, u32)>,
    wall: Vec<(&'static str, f64)>,
    wall_frame_ms: f64,
}

/// What [`Recorder::finish`] measured.
#[derive(Default, Debug, Clone)]
pub(crate) struct Measured {
    pub durations: Vec<(&'static str, f64)>,
    pub frame_ms: f64,
}

impl Recorder {
    pub fn new(ctx: &GpuContext, timestamps: bool) -> Self {
        let queries = timestamps.then(|| {
            let qs = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * MAX_TIMED,
            });
            let size = u64::from(2 * MAX_TIMED) * 8;
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            (qs, resolve, read)
        });
        Recorder {
            ctx: ctx.clone(),
            encoder: None,
            queries,
            marks: Vec::new(),
            wall: Vec::new(),
            wall_frame_ms: 0.0,
        }
    }

    /// `gpu-timestamp` or `wall-clock`.
    pub fn timer_name(&self) -> &'static str {
        if self.queries.is_some() {
            "gpu-timestamp"
        } else {
            "wall-clock"
        }
    }

    /// Starts a new frame (clears the marks).
    pub fn begin(&mut self) {
        self.marks.clear();
        self.wall.clear();
        self.wall_frame_ms = 0.0;
    }

    /// The current command encoder (for copies between passes).
    pub fn encoder(&mut self) -> &mut wgpu::CommandEncoder {
        let ctx = &self.ctx;
        self.encoder.get_or_insert_with(|| {
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("inkwash frame"),
            })
        })
    }

    /// Records one render pass named `name`; `f` gets the encoder and the timestamp writes
    /// to put in its `RenderPassDescriptor`.
    pub fn pass<R>(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&mut wgpu::CommandEncoder, Option<wgpu::RenderPassTimestampWrites<'_>>) -> Result<R, GpuError>,
    ) -> Result<R, GpuError> {
        self.timed(name, |enc, slots| {
            let ts = slots.map(|(query_set, begin, end)| wgpu::RenderPassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(begin),
                end_of_pass_write_index: Some(end),
            });
            f(enc, ts)
        })
    }

    /// Records one compute pass named `name`, as [`Recorder::pass`] does a render pass.
    pub fn compute<R>(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites<'_>>) -> Result<R, GpuError>,
    ) -> Result<R, GpuError> {
        self.timed(name, |enc, slots| {
            let ts = slots.map(|(query_set, begin, end)| wgpu::ComputePassTimestampWrites {
                query_set,
                beginning_of_pass_write_index: Some(begin),
                end_of_pass_write_index: Some(end),
            });
            f(enc, ts)
        })
    }

    /// The timing of one pass of either kind: `f` gets the query set and the two
    /// timestamp indices while slots remain (untimed once they run out); without
    /// timestamp queries the pass is submitted alone and timed by the wall clock.
    fn timed<R>(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&mut wgpu::CommandEncoder, Option<(&wgpu::QuerySet, u32, u32)>) -> Result<R, GpuError>,
    ) -> Result<R, GpuError> {
        let index = self.marks.len() as u32;
        if let Some((qs, _, _)) = self.queries.as_ref().filter(|_| index < MAX_TIMED) {
            let qs = qs.clone();
            let r = f(self.encoder(), Some((&qs, 2 * index, 2 * index + 1)))?;
            self.marks.push((name, index));
            Ok(r)
        } else if self.queries.is_some() {
            f(self.encoder(), None) // out of query slots: untimed
        } else {
            let start = Instant::now();
            let r = f(self.encoder(), None)?;
            self.submit_and_wait()?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            self.wall.push((name, ms));
            self.wall_frame_ms += ms;
            Ok(r)
        }
    }

    fn submit_and_wait(&mut self) -> Result<(), GpuError> {
        if let Some(enc) = self.encoder.take() {
            self.ctx.queue.submit([enc.finish()]);
        }
        self.ctx.wait_idle()
    }

    /// Submits what is recorded, waits, and returns the measured durations. `readbacks` are
    /// extra buffers to map in the same wait (their copies must already be recorded).
    pub fn finish(&mut self) -> Result<Measured, GpuError> {
        let start = Instant::now();
        let n = self.marks.len() as u32;
        if let Some((qs, resolve, read)) = self.queries.clone() {
            if n > 0 {
                let enc = self.encoder();
                enc.resolve_query_set(&qs, 0..2 * n, &resolve, 0);
                enc.copy_buffer_to_buffer(&resolve, 0, &read, 0, u64::from(2 * n) * 8);
            }
            self.submit_and_wait()?;
            if n == 0 {
                return Ok(Measured {
                    durations: Vec::new(),
                    frame_ms: start.elapsed().as_secs_f64() * 1e3,
                });
            }
            let (tx, rx) = std::sync::mpsc::channel();
            read.slice(..u64::from(2 * n) * 8)
                .map_async(wgpu::MapMode::Read, move |r| {
                    let _ = tx.send(r);
                });
            self.ctx.wait_idle()?;
            rx.recv()
                .map_err(|_| GpuError::Device("timestamp map callback never ran".into()))?
                .map_err(|e| GpuError::Device(format!("mapping timestamps failed: {e}")))?;
            let ticks: Vec<u64> = {
                let view = read
                    .slice(..u64::from(2 * n) * 8)
                    .get_mapped_range()
                    .map_err(|e| GpuError::Device(format!("reading timestamps failed: {e:?}")))?;
                bytemuck::cast_slice::<u8, u64>(&view).to_vec()
            };
            read.unmap();
            let period_ns = f64::from(self.ctx.queue.get_timestamp_period());
            let ms = |t: u64| t as f64 * period_ns * 1e-6;
            let mut durations = Vec::with_capacity(n as usize);
            let (mut first, mut last) = (u64::MAX, 0u64);
            for &(name, i) in &self.marks {
                let (b, e) = (ticks[2 * i as usize], ticks[2 * i as usize + 1]);
                durations.push((name, ms(e.saturating_sub(b))));
                first = first.min(b);
                last = last.max(e);
            }
            Ok(Measured {
                durations,
                frame_ms: ms(last.saturating_sub(first)),
            })
        } else {
            self.submit_and_wait()?;
            self.wall_frame_ms += start.elapsed().as_secs_f64() * 1e3;
            Ok(Measured {
                durations: std::mem::take(&mut self.wall),
                frame_ms: self.wall_frame_ms,
            })
        }
    }

    /// Submits what is recorded without waiting (readback copies are then mapped by the
    /// caller).
    pub fn submit(&mut self) {
        if let Some(enc) = self.encoder.take() {
            self.ctx.queue.submit([enc.finish()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_follows_the_schema() {
        let mut acc = TimingAccumulator::default();
        acc.add_frame(
            (64, 32),
            &[("geometry", 1.0), ("paper", 2.0), ("output", 0.5)],
            &["wobble"],
            &[],
            4.0,
            Some(CopyFloors {
                unorm8_ms: 0.25,
                format_ms: 1.0,
                wall_ms: 2.0,
            }),
        );
        acc.add_frame(
            (64, 32),
            &[("geometry", 3.0), ("paper", 4.0), ("output", 0.5)],
            &["wobble"],
            &[],
            8.0,
            Some(CopyFloors {
                unorm8_ms: 0.75,
                format_ms: 2.0,
                wall_ms: 3.0,
            }),
        );
        let adapter = AdapterReport {
            name: "llvmpipe".into(),
            backend: "vulkan".into(),
            device_type: "Cpu".into(),
            driver: "llvmpipe".into(),
            driver_info: "Mesa".into(),
        };
        let t = acc.report(
            &adapter,
            "multipass",
            crate::IntermediateFormat::Rgba16Float,
            "gpu-timestamp",
        );
        let v: serde_json::Value = serde_json::from_str(&t.to_json()).unwrap();
        assert_eq!(v["adapter"]["name"], "llvmpipe");
        assert_eq!(v["adapter"]["backend"], "vulkan");
        assert_eq!(v["adapter"]["device_type"], "Cpu");
        assert_eq!(v["width"], 64);
        assert_eq!(v["height"], 32);
        assert_eq!(v["frames"], 2);
        assert_eq!(v["variant"], "multipass");
        assert_eq!(v["frame_median_ms"], 6.0);
        // Every step but geometry is post time: 2.5 and 4.5 ms.
        assert_eq!(v["post_median_ms"], 3.5);
        assert_eq!(v["copy_floor_median_ms"], 0.5);
        assert_eq!(v["copy_floor_format_median_ms"], 1.5);
        assert!(v["phases"].is_null());
        assert_eq!(v["intermediate_format"], "rgba16float");
        assert!(v["accuracy"].as_str().unwrap().contains("1.2 LSB"));
        let names: Vec<&str> = v["passes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["geometry", "wobble", "paper", "output"]);
        let w = &v["passes"][1];
        assert_eq!((w["skipped"].as_bool(), w["runs"].as_u64()), (Some(true), Some(0)));
        let g = &v["passes"][0];
        assert_eq!(
            (g["median_ms"].as_f64(), g["min_ms"].as_f64(), g["max_ms"].as_f64()),
            (Some(2.0), Some(1.0), Some(3.0))
        );
        assert_eq!(g["runs"], 2);
        assert_eq!(g["skipped"], false);
    }

    #[test]
    fn phases_take_the_warm_up_pipelines_out_of_the_device_and_leave_the_rest_as_other() {
        let r = RendererPhases {
            pipelines_ms: 30.0,
            upload_ms: 5.0,
            frames_ms: 40.0,
            readback_ms: 2.0,
            copy_floor_ms: 3.0,
        };
        let p = Phases::new(r, 100.0, 25.0, 7.0, 11.0, 13.0, 250.0);
        assert_eq!(p.adapter_device_ms, 75.0);
        assert_eq!(p.pipelines_ms, 30.0);
        // 250 − (75 + 30 + 7 + 11 + 5 + 40 + 2 + 3 + 13)
        assert_eq!(p.other_ms, 64.0);
        // Overlapping phases (a writer thread) never make `other` negative.
        assert_eq!(Phases::new(r, 100.0, 25.0, 7.0, 11.0, 200.0, 250.0).other_ms, 0.0);
    }
}
