//! Art direction per material: the control buffer, and how a post pass is run for the
//! materials that override one of its parameters.
//!
//! A preset's `[material."NAME"]` table sets effect parameters for the faces of material
//! NAME. The scene gives each such material a *slot* `s` (1 ≤ s ≤ [`MAX_SLOTS`], in the
//! order of the preset's tables; 0 is every other face and the paper), and the geometry pass
//! writes the slot of the winning fragment into the control buffer, one byte per pixel
//! (`r8uint` on the GPU, [`crate::raster::GBuffer::control`] here): the narrowest format
//! that carries 255 overriding materials.
//!
//! A post pass then runs as usual with the frame's parameters, and once more for each slot
//! whose parameters differ from the frame's in something the pass reads
//! ([`registry::reads_differ`]); each such run's output replaces the pass's output at the
//! pixels of its slot ([`compose_pixel`]). So a pass's output at a pixel of material M is
//! exactly what the pass computes there with M's parameters, and at every other pixel what
//! it computes with the frame's: an override changes only the pixels of its material, in the
//! output of the pass that reads it (the passes after it read that output, so one reading a
//! neighbourhood, the edge darkening or the wobble, sees the change up to its reach).
//!
//! A pass of several draws (the abstraction, the bleeding) runs all its draws per slot
//! before the composition, so a material's pixels see the whole pass with its parameters,
//! not a mixture of draws.
//!
//! Which parameters a table may set: those only post passes read
//! ([`registry::per_material`]): not the style, colour or lighting of the geometry pass
//! (the material's own `Kd` is its colour), not the seed and the texture scale (one sheet of
//! paper under the whole picture).
//!
//! GPU twin: `shaders/material.wgsl` (`fs_compose`), recorded by the frame graph's
//! `post_step`.

use crate::image::Image;
use crate::params::Params;
use crate::registry;

/// The most materials with overrides one frame can direct: the slots 1..=255 of the
/// one-byte control buffer.
pub const MAX_SLOTS: usize = 255;

/// The per-material inputs of a frame: the control buffer and the parameters of each slot.
#[derive(Clone, Copy, Debug)]
pub struct Materials<'a> {
    /// The slot of each pixel (0: the frame's parameters), as the geometry pass wrote it.
    pub control: &'a Image<u8>,
    /// The parameters of slot `s` are `params[s - 1]`: the frame's, with the material's
    /// table applied over them.
    pub params: &'a [Params],
}

impl Materials<'_> {
    /// The slots (with their parameters) whose parameters differ from `frame`'s in what
    /// `pass` reads: the runs of `pass` that [`compose_pixel`] composes.
    pub fn overriding<'p>(
        &'p self,
        pass: &'p registry::Pass,
        frame: &'p Params,
    ) -> impl Iterator<Item = (u8, &'p Params)> + 'p {
        self.params
            .iter()
            .enumerate()
            .take(MAX_SLOTS)
            .filter(move |(_, p)| registry::reads_differ(pass, frame, p))
            .map(|(i, p)| (i as u8 + 1, p))
    }
}

/// One output pixel of a pass run for slot `slot`: `material` (the pass's output with the
/// slot's parameters) where the control buffer holds `slot`, else `base` (its output so far).
///
/// See also: `fs_compose` in `shaders/material.wgsl`, which discards where this keeps `base`.
#[inline]
pub fn compose_pixel<T>(base: T, material: T, control: u8, slot: u8) -> T {
    if control == slot {
        material
    } else {
        base
    }
}

/// [`compose_pixel`] over an image: `base` takes `material`'s texels where `control` holds
/// `slot`. Precondition: the three images have the same size.
pub fn compose<T: Copy>(base: &mut Image<T>, material: &Image<T>, control: &Image<u8>, slot: u8) {
    for ((b, &m), &c) in base.data.iter_mut().zip(&material.data).zip(&control.data) {
        *b = compose_pixel(*b, m, c, slot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_takes_the_slot_only() {
        let mut base = Image::from_fn(3, 2, |x, y| (x + 10 * y) as i32);
        let material = Image::filled(3, 2, -1);
        let control = Image::from_fn(3, 2, |x, y| ((x + y) % 3) as u8);
        compose(&mut base, &material, &control, 1);
        assert_eq!(base.data, vec![0, -1, 2, -1, 11, 12]);
    }

    #[test]
    fn only_slots_that_change_a_read_are_run() {
        let frame = Params::default();
        let mut bleeding = frame;
        bleeding.bleeding = 4.0;
        let same = frame;
        let control = Image::filled(1, 1, 0u8);
        let slots = [same, bleeding];
        let m = Materials {
            control: &control,
            params: &slots,
        };
        let runs: Vec<u8> = m.overriding(&registry::BLEEDING, &frame).map(|(s, _)| s).collect();
        assert_eq!(runs, vec![2]);
        assert_eq!(m.overriding(&registry::EDGE, &frame).count(), 0);
    }
}
