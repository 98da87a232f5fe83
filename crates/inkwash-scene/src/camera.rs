//! Orbit camera with auto-framing.

use glam::{Mat4, Vec3};

use crate::{Aabb, Mesh};

/// Largest |pitch| [`OrbitCamera::orbit`] allows: just short of the poles, where the view
/// matrix would degenerate.
const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0 - 1e-4;

/// Orbit camera, right-handed, y-up, looking at `target` from
/// `eye = target + distance * (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw))`:
/// yaw 0, pitch 0 looks down -z from +z; positive yaw swings the eye toward +x, positive pitch
/// raises it. Angles are in radians.
///
/// Preconditions for meaningful matrices: `distance > 0`, `|pitch| < 90°`,
/// `0 < fov_y < 180°`, `0 < near < far`. [`OrbitCamera::orbit`], [`OrbitCamera::zoom`],
/// [`OrbitCamera::pan`] and [`OrbitCamera::frame`] maintain them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at and orbited around.
    pub target: Vec3,
    /// Distance from the eye to `target`.
    pub distance: f32,
    /// Rotation about +y, radians.
    pub yaw: f32,
    /// Elevation above the xz plane, radians.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near clip distance from the eye.
    pub near: f32,
    /// Far clip distance from the eye.
    pub far: f32,
}

impl Default for OrbitCamera {
    /// A pleasant 3/4 view of the origin: yaw 30°, pitch 20°, fov_y 35°, distance 5, clip
    /// planes 0.05..100.
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            distance: 5.0,
            yaw: 30f32.to_radians(),
            pitch: 20f32.to_radians(),
            fov_y: 35f32.to_radians(),
            near: 0.05,
            far: 100.0,
        }
    }
}

impl OrbitCamera {
    /// Unit vector from `target` toward the eye.
    fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    /// The eye position: `target + distance * (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw))`.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.back()
    }

    /// World-to-view matrix: `Mat4::look_at_rh(eye, target, Vec3::Y)`.
    pub fn view(&self) -> Mat4 {
        // Built from the unit direction rather than `eye - target`, which loses all precision
        // for a tiny model far from the origin.
        Mat4::look_to_rh(self.eye(), -self.back(), Vec3::Y)
    }

    /// View-to-clip matrix: `Mat4::perspective_rh(fov_y, aspect, near, far)`, wgpu/D3D depth
    /// range (`near` maps to 0, `far` to 1). `aspect` is width / height; a non-positive or
    /// non-finite aspect is treated as 1.
    pub fn proj(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y, sane_aspect(aspect), self.near, self.far)
    }

    /// `proj(aspect) * view()`: world to clip space.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.proj(aspect) * self.view()
    }

    /// Frames `bounds` for a viewport of the given aspect (width / height).
    ///
    /// Keeps yaw, pitch and fov; sets `target` to the box centre and `distance` so that every
    /// corner of the box projects inside 90% of the viewport (never farther than the distance at
    /// which the bounding sphere fits with a 5% margin); sets `near`/`far` tightly around the
    /// box's depth range, so depth precision is spent on the model. Works for any finite box, from 1e-6 to 1e6 across; a degenerate (point) box is
    /// framed as a tiny sphere, a non-finite one as the unit sphere at the origin.
    pub fn frame(&mut self, bounds: Aabb, aspect: f32) {
        let aspect = sane_aspect(aspect);
        let (center, mut r) = if bounds.min.is_finite() && bounds.max.is_finite() {
            (bounds.center(), bounds.radius())
        } else {
            (Vec3::ZERO, 1.0)
        };
        if !(r.is_finite() && r > 0.0) {
            // A point: something small relative to its magnitude (f32 resolution there).
            r = (center.abs().max_element() * 1e-3).max(1e-6);
        }
        // Keep every distance below finite even for boxes near `f32::MAX` (which no loader
        // produces, see `MAX_COORDINATE`): the camera then is finite, if not useful.
        r = r.min(f32::MAX / 16.0);
        if !(self.fov_y.is_finite() && self.fov_y > 1e-3 && self.fov_y < 3.1) {
            self.fov_y = Self::default().fov_y;
        }
        if !self.pitch.is_finite() {
            self.pitch = Self::default().pitch;
        }
        if !self.yaw.is_finite() {
            self.yaw = Self::default().yaw;
        }
        self.pitch = self.pitch.clamp(-MAX_PITCH, MAX_PITCH);
        let half_v = self.fov_y * 0.5;
        let half_h = (half_v.tan() * aspect).atan();
        let half = half_v.min(half_h);
        let sphere_distance = r * 1.05 / half.sin();
        // Tighten to the box itself: for each corner c (relative to the centre) in the camera
        // basis (right, up, back), the eye must be at least `c·back + |c·right| / (m tan h)`
        // (and likewise vertically) away for the corner to project inside a fraction m of the
        // viewport. The box is convex, so framing its corners frames everything in it.
        let m = 0.9;
        let back = self.back();
        let right = Vec3::Y.cross(back).normalize_or(Vec3::X);
        let up = back.cross(right);
        let (tan_v, tan_h) = (half_v.tan() * m, half_h.tan() * m);
        let corners = if bounds.min.is_finite() && bounds.max.is_finite() && bounds.radius() > 0.0 {
            bounds.corners().map(|c| c - center)
        } else {
            [Vec3::ZERO; 8]
        };
        let box_distance = corners
            .iter()
            .map(|c| c.dot(back) + (c.dot(right).abs() / tan_h).max(c.dot(up).abs() / tan_v))
            .fold(0.0f32, f32::max);
        let distance = if box_distance > 0.0 && box_distance.is_finite() {
            box_distance.min(sphere_distance)
        } else {
            sphere_distance
        };
        let distance = distance.min(f32::MAX / 8.0);
        self.target = center;
        self.distance = distance;
        // Depth along the view axis of any point of the box is between the corners' extremes.
        let depths = corners.map(|c| distance - c.dot(back));
        let nearest = depths.iter().copied().fold(f32::INFINITY, f32::min);
        let farthest = depths.iter().copied().fold(0.0f32, f32::max);
        self.far = (distance + r * 1.01)
            .min(farthest * 1.01 + r * 0.01)
            .max(distance * 1.001);
        self.near = (nearest * 0.99 - r * 0.01).max(distance * 1e-3).min(self.far * 0.5);
    }

    /// Rotates the eye about the target: `yaw += dyaw`, `pitch += dpitch` (radians), pitch clamped
    /// to (-89°, 89°). Yaw is wrapped to (-π, π]. Non-finite deltas are ignored.
    pub fn orbit(&mut self, dyaw: f32, dpitch: f32) {
        if dyaw.is_finite() {
            let mut y = (self.yaw + dyaw).rem_euclid(std::f32::consts::TAU);
            if y > std::f32::consts::PI {
                y -= std::f32::consts::TAU;
            }
            self.yaw = y;
        }
        if dpitch.is_finite() {
            self.pitch = (self.pitch + dpitch).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// Dollies toward (`factor < 1`) or away from (`factor > 1`) the target:
    /// `distance *= factor`, kept positive. The clip planes follow, keeping the depth range they
    /// covered around the target (`far - distance`), so a framed model stays inside them.
    /// A non-positive or non-finite factor is ignored.
    pub fn zoom(&mut self, factor: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let extent = (self.far - self.distance).max(0.0);
        let d = (self.distance * factor).max(f32::MIN_POSITIVE * 1e6);
        if !d.is_finite() {
            return;
        }
        self.distance = d;
        self.set_clip(extent);
    }

    /// Moves the target (and with it the eye) in the view plane: `dx` to the right, `dy` up, in
    /// units of `distance` (so `pan(0.1, 0.0)` moves a tenth of the distance, whatever the
    /// model's size). The clip planes widen by the distance moved, so nothing framed is clipped.
    /// Non-finite arguments are ignored.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        if !(dx.is_finite() && dy.is_finite()) {
            return;
        }
        let forward = -self.back();
        let right = forward.cross(Vec3::Y).normalize_or_zero();
        let up = right.cross(forward);
        let shift = (right * dx + up * dy) * self.distance;
        if !shift.is_finite() {
            return;
        }
        self.target += shift;
        let extent = (self.far - self.distance).max(0.0) + shift.length();
        self.set_clip(extent);
    }

    /// near/far for a scene `extent` deep on each side of the target.
    fn set_clip(&mut self, extent: f32) {
        self.far = self.distance + extent;
        self.near = (self.distance - extent).max(self.distance * 1e-3);
    }
}

fn sane_aspect(aspect: f32) -> f32 {
    if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    }
}

/// The orbit camera that looks through a perspective file camera ([`crate::FileCamera`],
/// a glTF camera node): the same eye, direction and vertical field of view, orbiting the
/// point straight ahead at the depth of `bounds`' centre (or one radius ahead, when the
/// centre is behind the camera). An orbit camera keeps +y up, so a rolled camera is
/// levelled; `None` for an orthographic camera, which an orbit camera cannot be, or one
/// looking straight up or down.
///
/// See also: `inkwash render --camera`, which renders through the file camera exactly.
pub fn looking_through(cam: &crate::FileCamera, bounds: Aabb) -> Option<OrbitCamera> {
    let crate::Projection::Perspective { yfov, znear, zfar } = cam.projection else {
        return None;
    };
    let eye = cam.world.w_axis.truncate().as_vec3();
    let forward = (-cam.world.z_axis.truncate()).normalize_or_zero().as_vec3();
    if forward == Vec3::ZERO || forward.y.abs() > 0.9999 || !eye.is_finite() {
        return None;
    }
    let radius = bounds.radius().max(1e-6);
    let depth = (bounds.center() - eye).dot(forward);
    let distance = if depth.is_finite() && depth > 1e-6 {
        depth
    } else {
        radius
    };
    let back = -forward;
    let far = zfar.map_or(((distance + 2.0 * radius) * 2.0) as f64, |f| f) as f32;
    Some(OrbitCamera {
        target: eye + forward * distance,
        distance,
        yaw: back.x.atan2(back.z),
        pitch: back.y.clamp(-1.0, 1.0).asin(),
        fov_y: yfov as f32,
        near: znear as f32,
        far,
    })
}

/// [`OrbitCamera::default`] framed on `mesh.bounds()` for the given aspect (width / height).
pub fn framed_camera(mesh: &Mesh, aspect: f32) -> OrbitCamera {
    let mut camera = OrbitCamera::default();
    camera.frame(mesh.bounds(), aspect);
    camera
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4Swizzles;

    /// NDC of a world point.
    fn ndc(vp: Mat4, p: Vec3) -> (Vec3, f32) {
        let c = vp * p.extend(1.0);
        (c.xyz() / c.w, c.w)
    }

    fn assert_framed(cam: &OrbitCamera, b: Aabb, aspect: f32) {
        let vp = cam.view_proj(aspect);
        for corner in b.corners() {
            let (n, w) = ndc(vp, corner);
            assert!(w > 0.0, "{corner} behind the eye, {cam:?}");
            assert!(
                n.x.abs() <= 1.0 && n.y.abs() <= 1.0 && n.z > 0.0 && n.z < 1.0,
                "corner {corner} -> ndc {n}, box {b:?}, aspect {aspect}, {cam:?}"
            );
        }
        let (c, _) = ndc(vp, b.center());
        assert!(c.x.abs() < 1e-3 && c.y.abs() < 1e-3, "centre -> {c}");
    }

    #[test]
    fn frame_fits_boxes_of_every_scale_and_aspect() {
        for scale in [1e-6f32, 1e-3, 1.0, 1e3, 1e6] {
            for offset in [Vec3::ZERO, Vec3::new(1.0, -2.0, 0.5) * scale] {
                for aspect in [16.0 / 9.0, 1.0, 0.3, 4.0] {
                    for (yaw, pitch) in [(0.0, 0.0), (0.5, 0.35), (-2.0, -1.2), (3.0, 1.5)] {
                        let b = Aabb {
                            min: offset - Vec3::new(1.0, 0.5, 2.0) * scale,
                            max: offset + Vec3::new(1.5, 0.25, 0.1) * scale,
                        };
                        let mut cam = OrbitCamera {
                            yaw,
                            pitch,
                            ..OrbitCamera::default()
                        };
                        cam.frame(b, aspect);
                        assert_framed(&cam, b, aspect);
                        assert!(cam.near > 0.0 && cam.near < cam.far);
                        // Never farther than the bounding-sphere fit (5% margin) ...
                        let half_v = cam.fov_y / 2.0;
                        let half = half_v.min((half_v.tan() * aspect).atan());
                        let sphere = b.radius() / half.sin();
                        assert!(cam.distance < 1.06 * sphere);
                        // ... and tight: some corner reaches 90% of the viewport (or the
                        // sphere fit was the tighter one).
                        let vp = cam.view_proj(aspect);
                        let reach = b
                            .corners()
                            .iter()
                            .map(|&c| ndc(vp, c).0.truncate().abs().max_element())
                            .fold(0.0f32, f32::max);
                        assert!(reach > 0.89 || cam.distance > 1.04 * sphere, "reach {reach}, {cam:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn frame_stays_finite_for_boxes_up_to_f32_max() {
        for extent in [1e18f32, 1e30, 1e38, f32::MAX] {
            for aspect in [1.0, 1e-5, 1e5] {
                let b = Aabb {
                    min: Vec3::splat(-extent),
                    max: Vec3::splat(extent),
                };
                let mut cam = OrbitCamera::default();
                cam.frame(b, aspect);
                let fields = [cam.distance, cam.near, cam.far, cam.target.x, cam.eye().x];
                assert!(fields.iter().all(|v| v.is_finite()), "{extent} {aspect}: {cam:?}");
                assert!(0.0 < cam.near && cam.near < cam.far, "{extent} {aspect}: {cam:?}");
            }
        }
        // Within the loader's bound the view-projection is finite and frames the box.
        let b = Aabb {
            min: Vec3::splat(-crate::MAX_COORDINATE as f32),
            max: Vec3::splat(crate::MAX_COORDINATE as f32),
        };
        let mut cam = OrbitCamera::default();
        cam.frame(b, 4.0 / 3.0);
        assert!(cam.view_proj(4.0 / 3.0).is_finite());
        assert_framed(&cam, b, 4.0 / 3.0);
    }

    #[test]
    fn frame_handles_degenerate_boxes() {
        let mut cam = OrbitCamera::default();
        let point = Aabb {
            min: Vec3::splat(2.0),
            max: Vec3::splat(2.0),
        };
        cam.frame(point, 1.5);
        assert!(cam.distance > 0.0 && cam.near > 0.0 && cam.far > cam.near);
        assert_framed(&cam, point, 1.5);
        let nan = Aabb {
            min: Vec3::splat(f32::NAN),
            max: Vec3::ONE,
        };
        cam.frame(nan, f32::NAN);
        assert_eq!(cam.target, Vec3::ZERO);
        assert!(cam.view_proj(1.0).is_finite());
    }

    #[test]
    fn eye_view_proj_sanity() {
        let cam = OrbitCamera {
            target: Vec3::new(1.0, 2.0, 3.0),
            distance: 10.0,
            yaw: 0.0,
            pitch: 0.0,
            ..OrbitCamera::default()
        };
        assert!((cam.eye() - Vec3::new(1.0, 2.0, 13.0)).length() < 1e-5);
        let v = cam.view();
        let expected = Mat4::look_at_rh(cam.eye(), cam.target, Vec3::Y);
        assert!(v.abs_diff_eq(expected, 1e-5));
        // Target on the -z axis of view space at the distance.
        let t = v.transform_point3(cam.target);
        assert!((t - Vec3::new(0.0, 0.0, -10.0)).length() < 1e-5);
        let p = cam.proj(2.0);
        assert!(p.abs_diff_eq(Mat4::perspective_rh(cam.fov_y, 2.0, cam.near, cam.far), 0.0));
        // Near plane -> depth 0, far plane -> 1, +x of the world is right on screen.
        let vp = cam.view_proj(2.0);
        let (n, _) = ndc(vp, cam.eye() - Vec3::Z * cam.near);
        assert!(n.z.abs() < 1e-5, "{n}");
        let (f, _) = ndc(vp, cam.eye() - Vec3::Z * cam.far);
        assert!((f.z - 1.0).abs() < 1e-5, "{f}");
        let (r, _) = ndc(vp, cam.target + Vec3::X);
        assert!(r.x > 0.0 && r.y.abs() < 1e-6);
        let (u, _) = ndc(vp, cam.target + Vec3::Y);
        assert!(u.y > 0.0);

        // yaw 90° puts the eye on +x; pitch 90°-ish above.
        let side = OrbitCamera {
            yaw: std::f32::consts::FRAC_PI_2,
            ..cam
        };
        assert!((side.eye() - Vec3::new(11.0, 2.0, 3.0)).length() < 1e-4);
        let d = OrbitCamera::default();
        assert!((d.yaw.to_degrees() - 30.0).abs() < 1e-4);
        assert!((d.pitch.to_degrees() - 20.0).abs() < 1e-4);
        assert!((d.fov_y.to_degrees() - 35.0).abs() < 1e-4);
    }

    #[test]
    fn orbit_zoom_pan() {
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let mut cam = OrbitCamera::default();
        cam.frame(b, 1.0);
        let before = cam;
        cam.orbit(0.3, 10.0);
        assert!(cam.pitch < 89f32.to_radians() && cam.pitch > 88.9f32.to_radians());
        assert!((cam.yaw - (before.yaw + 0.3)).abs() < 1e-6);
        assert!(cam.view_proj(1.0).is_finite());
        cam.orbit(0.0, -100.0);
        assert!(cam.pitch > -89f32.to_radians());
        cam.orbit(100.0, f32::NAN);
        assert!(cam.yaw.abs() <= std::f32::consts::PI);
        assert_eq!(cam.distance, before.distance);
        assert_framed(&cam, b, 1.0);

        let mut cam = before;
        cam.zoom(0.5);
        assert!((cam.distance - before.distance * 0.5).abs() < 1e-5);
        cam.zoom(0.0);
        cam.zoom(-1.0);
        cam.zoom(f32::INFINITY);
        assert!((cam.distance - before.distance * 0.5).abs() < 1e-5);
        cam.zoom(4.0);
        // Zoomed out: everything still inside the clip range.
        assert_framed(&cam, b, 1.0);
        for _ in 0..200 {
            cam.zoom(1e-3);
        }
        assert!(cam.distance > 0.0 && cam.near > 0.0 && cam.near < cam.far);

        let mut cam = before;
        cam.pan(0.1, 0.0);
        let moved = cam.target - before.target;
        assert!((moved.length() - 0.1 * before.distance).abs() < 1e-4);
        // Right on screen.
        let (r, _) = ndc(before.view_proj(1.0), before.target + moved);
        assert!(r.x > 0.0 && r.y.abs() < 1e-5, "{r}");
        cam.pan(0.0, 0.1);
        let (u, _) = ndc(before.view_proj(1.0), cam.target);
        assert!(u.y > 0.0, "{u}");
        assert_eq!(cam.distance, before.distance);
        // Depth range still covers the box.
        for c in b.corners() {
            let (n, _) = ndc(cam.view_proj(1.0), c);
            assert!(n.z > 0.0 && n.z < 1.0);
        }
    }

    #[test]
    fn framed_camera_uses_default_angles() {
        let m = crate::sphere(8, 8);
        let cam = framed_camera(&m, 16.0 / 9.0);
        let d = OrbitCamera::default();
        assert_eq!((cam.yaw, cam.pitch, cam.fov_y), (d.yaw, d.pitch, d.fov_y));
        assert_framed(&cam, m.bounds(), 16.0 / 9.0);
    }

    #[test]
    fn looking_through_a_file_camera_keeps_its_view() {
        let eye = glam::DVec3::new(4.0, 3.0, -4.0);
        let world = glam::DMat4::look_at_rh(eye, glam::DVec3::ZERO, glam::DVec3::Y).inverse();
        let cam = crate::FileCamera {
            name: "view".into(),
            world,
            projection: crate::Projection::Perspective {
                yfov: 0.6,
                znear: 0.1,
                zfar: Some(50.0),
            },
        };
        let bounds = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let o = looking_through(&cam, bounds).unwrap();
        let want = world.inverse().as_mat4();
        assert!(o.view().abs_diff_eq(want, 1e-5), "{:?} vs {want:?}", o.view());
        assert!(
            (o.target - Vec3::ZERO).length() < 1e-5,
            "it orbits the box centre ahead"
        );
        assert_eq!((o.fov_y, o.near, o.far), (0.6, 0.1, 50.0));
        let ortho = crate::FileCamera {
            projection: crate::Projection::Orthographic {
                ymag: 1.0,
                znear: 0.0,
                zfar: 10.0,
            },
            ..cam
        };
        assert!(looking_through(&ortho, bounds).is_none());
    }
}
