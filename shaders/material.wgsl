// material.wgsl: art direction per material. A post pass run with a directed material's
// parameters replaces the pass's output at the pixels of that material: this draw, over the
// pass's output (load op `Load`), writes `input` (the run's output) where the control buffer
// holds `slot` and discards everywhere else.
// Mirror of `inkwash_math::material::compose_pixel` (which keeps `base` where this discards).
// Rust side: `inkwash_gpu::passes::material`.

//#include common.wgsl

struct MaterialSlot {
    // x: the slot composed (1..=255); y, z, w: 0.
    slot: vec4<u32>,
}

// The pass's output with the material's parameters.
@group(0) @binding(0) var input: texture_2d<f32>;
// The geometry's control buffer (r8uint): each pixel's material slot, 0 for none.
@group(0) @binding(1) var control: texture_2d<u32>;
@group(0) @binding(2) var<uniform> material: MaterialSlot;

@fragment
fn fs_compose(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pix = fragment_pixel(position);
    if textureLoad(control, pix, 0).r != material.slot.x {
        discard;
    }
    return textureLoad(input, pix, 0);
}
