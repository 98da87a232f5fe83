//! What the UI does besides drawing: the status line, dropped files (a mesh loads in the
//! background, a preset applies), presets from the panel, and screenshots.

use std::path::Path;
use std::sync::mpsc::{self, Receiver};
use std::time::Instant;

use anyhow::{Context as _, Result};

use super::{Model, Status};
use crate::painter::SceneMesh;
use crate::presets;

/// What a file dropped on the window is loaded as.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DropAction {
    /// An `.obj`: the new scene.
    Mesh,
    /// A `.toml`: a preset.
    Preset,
    /// Anything else: the message to show.
    Refuse(String),
}

/// Classifies a dropped file by its extension (case-insensitive).
pub fn drop_action(path: &Path) -> DropAction {
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("obj" | "gltf" | "glb") => DropAction::Mesh,
        Some("toml") => DropAction::Preset,
        _ => DropAction::Refuse(format!(
            "{}: not an .obj, .gltf or .glb scene or a .toml preset; drop one of those",
            path.display()
        )),
    }
}

/// Loads a scene on a thread; the result (or the loader's one-line error, naming the file)
/// arrives on the channel. A panic in the loader arrives as a disconnected channel.
pub fn load_in_background(spec: String) -> Receiver<Result<inkwash_scene::Mesh, String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(inkwash_scene::load_scene(&spec).map_err(|e| e.to_string()));
    });
    rx
}

/// Writes an image as an RGB PNG (its directory created if missing) atomically, through the
/// engine's [`inkwash_engine::output::write_png_atomic`] (a temporary file and a rename).
pub(super) fn write_png(
    path: &Path,
    img: &image::RgbaImage,
    level: inkwash_engine::output::PngCompression,
) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let rgb = image::DynamicImage::ImageRgba8(img.clone()).into_rgb8();
    inkwash_engine::output::write_png_atomic(path, &image::DynamicImage::ImageRgb8(rgb), level)
}

impl Model {
    pub(super) fn say(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        if error {
            eprintln!("inkwash view: {text}");
        }
        self.status = Some(Status {
            text,
            error,
            at: Instant::now(),
        });
    }

    /// A file dropped on the window: an OBJ loads as the scene (in the background), a TOML
    /// as a preset; anything else, or a failure, is an error in the status line.
    pub(super) fn dropped(&mut self, path: &Path) {
        match drop_action(path) {
            DropAction::Mesh => self.load_mesh(path.display().to_string()),
            DropAction::Preset => self.load_preset(path),
            DropAction::Refuse(why) => self.say(why, true),
        }
    }

    pub(super) fn load_mesh(&mut self, spec: String) {
        self.say(format!("loading {spec} …"), false);
        self.loading = Some((spec.clone(), load_in_background(spec)));
    }

    pub(super) fn poll_loading(&mut self) {
        let Some((spec, rx)) = &self.loading else { return };
        let result = match rx.try_recv() {
            Ok(r) => r,
            Err(mpsc::TryRecvError::Empty) => return,
            Err(mpsc::TryRecvError::Disconnected) => Err(format!("{spec}: the loader stopped unexpectedly")),
        };
        let spec = spec.clone();
        self.loading = None;
        match result {
            Ok(mesh) => {
                let tris = mesh.triangle_count();
                self.camera.set_mesh(&mesh);
                self.scene = SceneMesh::new(mesh, spec.clone());
                self.say(format!("loaded {spec} ({tris} triangles)"), false);
            }
            Err(e) => self.say(format!("could not load the mesh: {e}"), true),
        }
    }

    pub(super) fn load_preset(&mut self, path: &Path) {
        match presets::load(path) {
            Ok(p) => {
                self.ui = presets::apply(&self.ui, &p);
                let absent: Vec<&str> = (p.material.keys())
                    .filter(|n| !self.scene.mesh.materials.contains(n))
                    .map(String::as_str)
                    .collect();
                if absent.is_empty() {
                    self.say(format!("loaded preset {}", path.display()), false);
                } else {
                    let which = absent.join(", ");
                    self.say(
                        format!("loaded preset {} (this scene has no material {which})", path.display()),
                        false,
                    );
                }
            }
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }

    pub(super) fn load_shipped(&mut self, s: &presets::Shipped) {
        match presets::parse(s.text) {
            Ok(p) => {
                self.ui = presets::apply(&self.ui, &p);
                self.say(format!("preset {}", s.name), false);
            }
            Err(e) => self.say(format!("preset {}: {e}", s.name), true),
        }
    }

    /// `S`: the viewport's image (the painting or the debug view) at window resolution.
    pub(super) fn screenshot(&mut self) {
        let img = match self.painter.shown_image() {
            Ok(Some(img)) => img,
            Ok(None) => return,
            Err(e) => return self.say(format!("screenshot: {e}"), true),
        };
        self.shots += 1;
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = Path::new(&self.screenshot_dir).join(format!("inkwash-{stamp}-{}.png", self.shots));
        match write_png(&path, &img, self.png_compression) {
            Ok(()) => self.say(
                format!("wrote {} ({}×{})", path.display(), img.width(), img.height()),
                false,
            ),
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }

    /// The headless path at a chosen size.
    pub(super) fn screenshot_at_size(&mut self) {
        let (w, h) = self.shot_size;
        self.shots += 1;
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let path = Path::new(&self.screenshot_dir).join(format!("inkwash-{stamp}-{}-{w}x{h}.png", self.shots));
        let params = self.ui.effective();
        let direction = self.ui.directed(&self.scene.mesh);
        let result = self
            .painter
            .render_headless(&self.scene, &self.camera, (w, h), &params, &direction)
            .map_err(anyhow::Error::new)
            .and_then(|img| write_png(&path, &img, self.png_compression));
        match result {
            Ok(()) => self.say(format!("wrote {} ({w}×{h}, headless)", path.display()), false),
            Err(e) => self.say(format!("{e:#}"), true),
        }
    }
}
