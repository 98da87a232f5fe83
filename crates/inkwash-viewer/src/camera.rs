//! The orbit-camera controller: mouse and keys to [`OrbitCamera`] moves, and the camera's
//! [`RasterParams`] for a viewport.
//!
//! Until the user moves it, the camera is exactly the one `inkwash render` frames for the
//! same size (`framed_camera`), and it is re-framed when the viewport's shape changes; so
//! the viewer's first frame is the headless render of the same parameters.

use inkwash_math::raster::RasterParams;
use inkwash_scene::{framed_camera, Aabb, Mesh, OrbitCamera};

/// Radians of orbit per pixel of drag.
pub const ORBIT_PER_PIXEL: f32 = 0.008;
/// Zoom factor per point of scroll: `exp(-ZOOM_PER_POINT · scroll)`.
pub const ZOOM_PER_POINT: f32 = 0.0015;

/// The camera and what the user has done to it.
#[derive(Clone, Debug)]
pub struct CameraController {
    /// The camera.
    pub camera: OrbitCamera,
    /// The scene's bounds (for framing and the clip planes).
    pub bounds: Aabb,
    /// True once the user has orbited, zoomed or panned (then resizes keep the camera).
    pub touched: bool,
    aspect: f32,
}

fn aspect_of(width: u32, height: u32) -> f32 {
    width.max(1) as f32 / height.max(1) as f32
}

impl CameraController {
    /// The camera `inkwash render` uses for `mesh` at `width × height`.
    pub fn new(mesh: &Mesh, width: u32, height: u32) -> CameraController {
        let aspect = aspect_of(width, height);
        CameraController {
            camera: framed_camera(mesh, aspect),
            bounds: mesh.bounds(),
            touched: false,
            aspect,
        }
    }

    /// A new mesh: framed afresh (the camera is untouched again).
    pub fn set_mesh(&mut self, mesh: &Mesh) {
        self.bounds = mesh.bounds();
        self.camera = framed_camera(mesh, self.aspect);
        self.touched = false;
    }

    /// The viewport changed size: an untouched camera is re-framed for the new shape (as the
    /// headless render would frame it); a touched one is kept.
    pub fn resize(&mut self, width: u32, height: u32) {
        let aspect = aspect_of(width, height);
        if aspect == self.aspect {
            return;
        }
        self.aspect = aspect;
        if !self.touched {
            let (yaw, pitch) = (self.camera.yaw, self.camera.pitch);
            self.camera = OrbitCamera {
                yaw,
                pitch,
                ..OrbitCamera::default()
            };
            self.camera.frame(self.bounds, aspect);
        }
    }

    /// `F`: frames the scene from the current direction.
    pub fn frame(&mut self) {
        self.camera.frame(self.bounds, self.aspect);
    }

    /// A drag of `(dx, dy)` pixels with the left button: orbits (right swings the model
    /// right, down tips its top toward you).
    pub fn orbit_drag(&mut self, dx: f32, dy: f32) {
        if dx == 0.0 && dy == 0.0 {
            return;
        }
        self.camera.orbit(-dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL);
        self.touch();
    }

    /// A drag of `(dx, dy)` pixels with the right button (or shift): pans, so that the point
    /// under the cursor follows it, in a viewport `viewport_height` pixels high.
    pub fn pan_drag(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        if dx == 0.0 && dy == 0.0 {
            return;
        }
        let per_pixel = 2.0 * (self.camera.fov_y * 0.5).tan() / viewport_height.max(1.0);
        self.camera.pan(-dx * per_pixel, dy * per_pixel);
        self.touch();
    }

    /// Scrolling by `points` (positive = away from you, toward the screen): zooms in.
    pub fn scroll(&mut self, points: f32) {
        if points == 0.0 || !points.is_finite() {
            return;
        }
        self.zoom((-points * ZOOM_PER_POINT).exp());
    }

    /// Multiplies the distance by `factor` (< 1 zooms in).
    pub fn zoom(&mut self, factor: f32) {
        if factor == 1.0 {
            return;
        }
        self.camera.zoom(factor);
        self.touch();
    }

    /// Marks the camera as moved and widens its clip planes to the scene's bounding sphere,
    /// so that no view direction clips the model (as turntables do).
    fn touch(&mut self) {
        self.touched = true;
        let c = &mut self.camera;
        let r = self.bounds.radius();
        let to_center = (self.bounds.center() - c.eye()).length();
        if r.is_finite() && r > 0.0 && to_center.is_finite() {
            c.far = c.far.max(to_center + r * 1.01);
            c.near = c
                .near
                .min((to_center - r * 1.01).max(c.distance * 1e-3))
                .max(c.distance * 1e-4);
        }
    }

    /// The raster parameters for a `width × height` viewport (no back-face culling, as the
    /// CLI).
    pub fn raster(&self, width: u32, height: u32) -> RasterParams {
        let aspect = aspect_of(width, height);
        RasterParams {
            view: self.camera.view().as_dmat4(),
            proj: self.camera.proj(aspect).as_dmat4(),
            width,
            height,
            cull_back_faces: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn untouched_camera_is_the_cli_camera_at_every_size() {
        let mesh = inkwash_scene::teapot(4);
        let mut c = CameraController::new(&mesh, 640, 480);
        for (w, h) in [(640, 480), (300, 700), (1280, 720)] {
            c.resize(w, h);
            let want = framed_camera(&mesh, w as f32 / h as f32);
            assert_eq!(c.camera, want, "{w}×{h}");
            let r = c.raster(w, h);
            assert_eq!(r.view, want.view().as_dmat4());
            assert_eq!(r.proj, want.proj(w as f32 / h as f32).as_dmat4());
            assert!(!r.cull_back_faces);
        }
    }

    #[test]
    fn orbit_pan_zoom_and_frame() {
        let mesh = inkwash_scene::sphere(8, 16);
        let mut c = CameraController::new(&mesh, 400, 400);
        let start = c.camera;
        c.orbit_drag(100.0, 0.0);
        assert!(c.touched);
        assert!((c.camera.yaw - (start.yaw - 0.8)).abs() < 1e-5);
        c.orbit_drag(0.0, 50.0);
        assert!(c.camera.pitch > start.pitch);
        // The whole sphere stays inside the clip planes from any direction.
        let r = mesh.bounds().radius();
        assert!(c.camera.far >= c.camera.distance + r && c.camera.near <= c.camera.distance - r);
        // A touched camera survives a resize.
        let before = c.camera;
        c.resize(800, 400);
        assert_eq!(c.camera, before);
        c.scroll(100.0);
        assert!(c.camera.distance < before.distance);
        c.scroll(-100.0);
        assert!((c.camera.distance - before.distance).abs() < 1e-4 * before.distance);
        c.pan_drag(40.0, 0.0, 400.0);
        assert!(c.camera.target != before.target);
        c.frame();
        assert!((c.camera.target - mesh.bounds().center()).length() < 1e-5);
        // A new mesh is framed from scratch.
        c.set_mesh(&inkwash_scene::torus(8, 8, 1.0, 0.3));
        assert!(!c.touched);
    }
}
