//! Shader hot reload (`--watch-shaders`): watching `shaders/*.wgsl` and building a renderer
//! from the files on disk ([`GpuRenderer::with_shader_dir`]), keeping the last good one on
//! error.
//!
//! The watcher polls the files' modification times and sizes (every 250 ms, from the event
//! loop) rather than using an OS file-notification crate: it is eight small files, polling
//! costs a few `stat` calls, needs no extra dependency or thread, and also sees editors that
//! save by writing a new file and renaming it over the old one (which inotify-style watches
//! on the old inode miss). Nothing is watched unless `--watch-shaders` is given.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use inkwash_gpu::{GpuContext, GpuError, GpuRenderer, RenderOptions};

/// How often the shader directory is polled.
pub const POLL_INTERVAL: Duration = Duration::from_millis(250);

/// The `shaders/` directory to watch: `shaders` under the current directory if it exists,
/// else the source tree's.
pub fn default_shader_dir() -> PathBuf {
    let local = PathBuf::from("shaders");
    if local.is_dir() {
        return local;
    }
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shaders"))
}

/// A renderer whose shaders are read from `dir` (`dir/*.wgsl`) instead of the copies
/// compiled into the binary; with `dir = None`, the embedded ones.
///
/// # Errors
/// [`GpuError::Shader`] with naga's rendered diagnostic (file, line, column, the source line
/// and a caret) when a file fails to compose, parse or validate; the other errors of
/// [`GpuRenderer::new`].
pub fn build_renderer(ctx: &GpuContext, opts: RenderOptions, dir: Option<&Path>) -> Result<GpuRenderer, GpuError> {
    match dir {
        None => GpuRenderer::new(ctx, opts),
        Some(dir) => renderer_with_shader_dir(ctx, opts, dir),
    }
}

/// The renderer from `dir`'s WGSL ([`GpuRenderer::with_shader_dir`]): every module is
/// composed, validated with naga and compiled, so a broken file is a [`GpuError::Shader`]
/// here and the caller keeps its last good renderer.
fn renderer_with_shader_dir(ctx: &GpuContext, opts: RenderOptions, dir: &Path) -> Result<GpuRenderer, GpuError> {
    GpuRenderer::with_shader_dir(ctx, opts, dir)
}

/// The text shown in the overlay for a failed reload: the file and naga's diagnostic.
pub fn diagnostic_text(e: &GpuError) -> String {
    match e {
        GpuError::Shader { file, message } => format!("{file}\n{message}"),
        other => other.to_string(),
    }
}

type Snapshot = Vec<(PathBuf, Option<SystemTime>, u64)>;

/// Polls a directory's `*.wgsl` files for changes.
#[derive(Debug)]
pub struct ShaderWatcher {
    dir: PathBuf,
    last: Snapshot,
    next_poll: Instant,
}

fn snapshot(dir: &Path) -> Snapshot {
    let mut v: Snapshot = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .map(|p| {
            let meta = std::fs::metadata(&p).ok();
            let mtime = meta.as_ref().and_then(|m| m.modified().ok());
            let len = meta.map_or(0, |m| m.len());
            (p, mtime, len)
        })
        .collect();
    v.sort();
    v
}

impl ShaderWatcher {
    /// Starts watching `dir` (its current state is the baseline).
    pub fn new(dir: PathBuf) -> ShaderWatcher {
        let last = snapshot(&dir);
        ShaderWatcher {
            dir,
            last,
            next_poll: Instant::now() + POLL_INTERVAL,
        }
    }

    /// The watched directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// When the next poll is due (for the event loop's wake-up).
    pub fn next_poll(&self) -> Instant {
        self.next_poll
    }

    /// Polls if due: the changed `.wgsl` files (by name), empty if none changed.
    pub fn poll(&mut self, now: Instant) -> Vec<String> {
        if now < self.next_poll {
            return Vec::new();
        }
        self.next_poll = now + POLL_INTERVAL;
        self.check()
    }

    /// Compares the directory with the last snapshot now: the changed, added or removed
    /// files, by name.
    pub fn check(&mut self) -> Vec<String> {
        let now = snapshot(&self.dir);
        if now == self.last {
            return Vec::new();
        }
        let name = |p: &Path| {
            p.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        };
        let mut changed: Vec<String> = now
            .iter()
            .filter(|e| !self.last.contains(e))
            .chain(self.last.iter().filter(|e| !now.iter().any(|n| n.0 == e.0)))
            .map(|e| name(&e.0))
            .collect();
        changed.sort();
        changed.dedup();
        self.last = now;
        changed
    }
}

/// A renderer that can be rebuilt from the shader directory, keeping the last good one.
pub struct Reloadable {
    /// The renderer in use (the last one that built).
    pub renderer: GpuRenderer,
    /// The diagnostic of the last failed build, until a build succeeds.
    pub error: Option<String>,
}

impl Reloadable {
    /// Wraps a renderer that built.
    pub fn new(renderer: GpuRenderer) -> Reloadable {
        Reloadable { renderer, error: None }
    }

    /// Tries to build a new renderer with `opts` from `dir`. On success it replaces the old
    /// one and clears the error; on failure the old one stays and the diagnostic is kept
    /// (and returned).
    pub fn rebuild(&mut self, ctx: &GpuContext, opts: RenderOptions, dir: Option<&Path>) -> Result<(), String> {
        match build_renderer(ctx, opts, dir) {
            Ok(r) => {
                self.renderer = r;
                self.error = None;
                Ok(())
            }
            Err(e) => {
                let text = diagnostic_text(&e);
                self.error = Some(text.clone());
                Err(text)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use inkwash_math::texture::ProceduralTextures;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("inkwash-viewer-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn copy_shaders(to: &Path) {
        for f in inkwash_gpu::shader::SHADER_FILES {
            std::fs::write(to.join(f.name), f.source).unwrap();
        }
    }

    #[test]
    fn watcher_sees_changed_added_and_removed_files() {
        let d = temp_dir("watch");
        copy_shaders(&d);
        let mut w = ShaderWatcher::new(d.clone());
        assert!(w.check().is_empty());
        assert!(w.poll(Instant::now()).is_empty(), "not due yet");
        let p = d.join("edge.wgsl");
        let mut text = std::fs::read_to_string(&p).unwrap();
        text.push_str("\n// edited\n");
        std::fs::write(&p, &text).unwrap();
        assert_eq!(w.check(), vec!["edge.wgsl"]);
        assert!(w.check().is_empty());
        std::fs::write(d.join("new.wgsl"), "x").unwrap();
        std::fs::write(d.join("notes.txt"), "ignored").unwrap();
        assert_eq!(w.check(), vec!["new.wgsl"]);
        std::fs::remove_file(d.join("new.wgsl")).unwrap();
        assert_eq!(w.check(), vec!["new.wgsl"]);
        assert!(w.poll(Instant::now() + POLL_INTERVAL * 2).is_empty());
        std::fs::remove_dir_all(&d).ok();
    }

    /// The hot-reload error path: a broken shader keeps the old pipeline and yields naga's
    /// diagnostic (file, line, caret); fixing it clears the error.
    #[test]
    fn broken_shader_keeps_the_last_good_renderer() {
        let Some(ctx) = inkwash_gpu::test_context("broken_shader_keeps_the_last_good_renderer") else {
            return;
        };
        let d = temp_dir("reload");
        copy_shaders(&d);
        let opts = RenderOptions {
            reuse_outputs: true,
            ..RenderOptions::default()
        };
        let mut r = Reloadable::new(build_renderer(&ctx, opts, Some(&d)).unwrap());
        let params = inkwash_math::Params::default();
        let mesh = inkwash_scene::sphere(12, 24);
        let cam = inkwash_scene::framed_camera(&mesh, 1.0);
        let raster = inkwash_math::raster::RasterParams {
            view: cam.view().as_dmat4(),
            proj: cam.proj(1.0).as_dmat4(),
            width: 48,
            height: 48,
            cull_back_faces: false,
        };
        let tris = mesh.triangles();
        let tex = ProceduralTextures::tile(params.seed);
        let good = r.renderer.render(tris, &raster, &params, &tex).unwrap().output;

        // Break edge.wgsl on its third line.
        let p = d.join("edge.wgsl");
        let original = std::fs::read_to_string(&p).unwrap();
        let mut lines: Vec<&str> = original.lines().collect();
        lines.insert(2, "fn broken( -> f32 { return 1.0; }");
        std::fs::write(&p, lines.join("\n")).unwrap();
        let e = r.rebuild(&ctx, opts, Some(&d)).unwrap_err();
        assert!(e.starts_with("shaders/edge.wgsl\n"), "{e}");
        assert!(e.contains("edge.wgsl:3:"), "names the line: {e}");
        assert!(e.contains('^'), "has a caret: {e}");
        assert_eq!(r.error.as_deref(), Some(e.as_str()));
        // The last good renderer still renders the same frame.
        let tex = ProceduralTextures::tile(params.seed);
        let again = r.renderer.render(tris, &raster, &params, &tex).unwrap().output;
        assert_eq!(again, good);

        // An error in the shared helpers is reported in common.wgsl.
        std::fs::write(&p, &original).unwrap();
        let c = d.join("common.wgsl");
        let common = std::fs::read_to_string(&c).unwrap();
        std::fs::write(&c, format!("{common}\nfn nope() -> f32 {{ return undefined_name; }}\n")).unwrap();
        let e = r.rebuild(&ctx, opts, Some(&d)).unwrap_err();
        assert!(e.contains("common.wgsl"), "{e}");
        assert!(e.contains("undefined_name"), "{e}");

        // Fixed: the rebuild succeeds and the overlay clears.
        std::fs::write(&c, &common).unwrap();
        r.rebuild(&ctx, opts, Some(&d)).unwrap();
        assert!(r.error.is_none());
        let tex = ProceduralTextures::tile(params.seed);
        assert_eq!(r.renderer.render(tris, &raster, &params, &tex).unwrap().output, good);

        // A valid edit takes effect: the files on disk are what runs.
        let copy = d.join("copy.wgsl");
        let text = std::fs::read_to_string(&copy).unwrap();
        let inverted = text.replace("vec4<f32>(clamp01_3(c), 1.0)", "vec4<f32>(1.0 - clamp01_3(c), 1.0)");
        assert_ne!(inverted, text, "copy.wgsl's output line moved; update this test");
        std::fs::write(&copy, inverted).unwrap();
        r.rebuild(&ctx, opts, Some(&d)).unwrap();
        let tex = ProceduralTextures::tile(params.seed);
        let edited = r.renderer.render(tris, &raster, &params, &tex).unwrap().output;
        let (g, e) = (good.get_pixel(0, 0).0, edited.get_pixel(0, 0).0);
        assert!(g[0] > 200 && e[0] < 55, "paper {g:?} inverted to {e:?}");
        std::fs::remove_dir_all(&d).ok();
    }
}
