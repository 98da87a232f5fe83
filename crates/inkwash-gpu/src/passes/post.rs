//! The post passes, derived from the pass registry: each registered post pass's bind group
//! layout ([`layout`]) and its one encoder (`encode`). No post pass has code of its own
//! here; adding one to `inkwash_math::registry` with a `shaders/<name>.wgsl` that follows
//! the binding convention is enough (`layouts_match_naga_reflection` and `cargo xtask
//! validate` check the shader against the derived layout).
//!
//! The convention (see [`registry::Pass::binds`]): binding 0 is the post uniforms `params`,
//! binding 1 the pass's first input `input`, then `<pass>_out` for each further input (the
//! output of the pass of that name), then what the pass binds: `<name>_tex` for the effect
//! textures `paper`, `turbulence` and `normals`, for `depth` (the geometry's depth as
//! `r32float`, copied from its depth buffer by `depth.wgsl`) and for `normal` (its view-space
//! normals, the G-buffer's normal target), and for `object` the geometry's object
//! positions `object_tex` and the noise frame `object_frame` ([`pigment::ObjectUniforms`]).
//! The entry point is `fs_main`, or `fs_object` in object space for a pass that binds
//! `object`.

use super::*;
use inkwash_math::registry::Pass;
use std::sync::LazyLock;

/// What a post step binds: its input images (in the order of the pass's declared
/// [`registry::Pass::inputs`]), the post uniforms, the effect textures and the object-space
/// binding.
pub(crate) struct StepBindings<'a> {
    pub inputs: &'a [&'a wgpu::TextureView],
    pub params: &'a wgpu::Buffer,
    pub paper: &'a wgpu::TextureView,
    pub turbulence: &'a wgpu::TextureView,
    pub normals: &'a wgpu::TextureView,
    /// The depth image (`depth_tex`, `r32float`; a 1×1 placeholder of 0 with no geometry).
    pub depth: &'a wgpu::TextureView,
    /// The view-space normals (`normal_tex`, the geometry's G-buffer normal target; a 1×1
    /// placeholder of 0 without one).
    pub normal: &'a wgpu::TextureView,
    /// The run's bleeding radius (`inkwash_math::bleeding::bleeding_radius` of its
    /// parameters): the `BLEEDING_R` constant of the bleeding's pipelines, so its tap loop
    /// has constant bounds. The other passes' pipelines do not depend on it.
    pub bleeding_radius: i32,
    pub object: pigment::ObjectBinding<'a>,
}

/// The object-space binding's two resources (binding names and kinds).
const OBJECT_BINDINGS: [(&str, BindingKind); 2] = [
    ("object_tex", BindingKind::Texture),
    (
        "object_frame",
        BindingKind::Uniform {
            size: std::mem::size_of::<pigment::ObjectUniforms>() as u64,
        },
    ),
];

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The bind group layout the convention gives `pass` (see the module docs).
fn derive(pass: &Pass) -> PassLayout {
    let mut bindings = vec![POST_UNIFORMS];
    let mut push = |name: &'static str, kind: BindingKind| {
        let binding = bindings.len() as u32;
        bindings.push(BindingLayout { binding, name, kind });
    };
    for (i, input) in pass.inputs.iter().enumerate() {
        push(
            if i == 0 { "input" } else { leak(format!("{input}_out")) },
            BindingKind::Texture,
        );
    }
    // One draw of `fs_main`, or the declared steps' entries (each once).
    let mut entries = if pass.steps.is_empty() {
        vec!["fs_main"]
    } else {
        Vec::new()
    };
    for step in pass.steps {
        if !entries.contains(step) {
            entries.push(step);
        }
    }
    for bind in pass.binds {
        if *bind == "object" {
            OBJECT_BINDINGS.iter().for_each(|&(n, k)| push(n, k));
            entries.push("fs_object");
        } else {
            push(leak(format!("{bind}_tex")), BindingKind::Texture);
        }
    }
    PassLayout {
        name: pass.name,
        file: leak(format!("{}.wgsl", pass.name)),
        vertex_entry: "vs_fullscreen",
        fragment_entries: Vec::leak(entries),
        bindings: Vec::leak(bindings),
    }
}

/// Every post pass's derived layout, in registry order (built once).
pub(crate) static POST_LAYOUTS: LazyLock<Vec<PassLayout>> =
    LazyLock::new(|| registry::post_passes().map(derive).collect());

/// The derived layout of post pass `pass`.
pub fn layout(pass: &Pass) -> &'static PassLayout {
    POST_LAYOUTS
        .iter()
        .find(|l| l.name == pass.name)
        .unwrap_or_else(|| panic!("{} is not a registered post pass", pass.name))
}

/// The fragment entry `pass` runs: `fs_object` in object space for a pass that binds
/// `object`, else `fs_main`.
pub(crate) fn entry(pass: &Pass, object_space: bool) -> &'static str {
    if object_space && pass.binds.contains(&"object") {
        "fs_object"
    } else {
        "fs_main"
    }
}

/// The resources of one draw of `pass`, in the order of its derived [`layout`], with `input`
/// as its first input.
fn resources<'a>(pass: &Pass, b: &StepBindings<'a>, input: &'a wgpu::TextureView) -> Vec<Res<'a>> {
    let mut resources = vec![Res::Buffer(b.params), Res::View(input)];
    resources.extend(b.inputs[1..].iter().map(|v| Res::View(v)));
    for bind in pass.binds {
        match *bind {
            "paper" => resources.push(Res::View(b.paper)),
            "turbulence" => resources.push(Res::View(b.turbulence)),
            "normals" => resources.push(Res::View(b.normals)),
            "depth" => resources.push(Res::View(b.depth)),
            "normal" => resources.push(Res::View(b.normal)),
            "object" => resources.extend([Res::View(b.object.position), Res::Buffer(b.object.frame)]),
            other => panic!("{}: unknown binding {other:?} in registry::Pass::binds", pass.name),
        }
    }
    resources
}

/// Records post pass `pass` with `b` into `target`: the resources bound in the order of its
/// derived [`layout`]. A pass of several [`Pass::steps`] draws each step in turn, into
/// `scratch[0]`, `scratch[1]`, `scratch[0]`, … (each starting with its load op, drawn inside
/// the target's scissor) and the last into `target`, every draw reading the one before it as
/// its `input`; the timestamps open on the first draw and close on the last.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipes: &mut Pipelines,
    pass: &Pass,
    b: &StepBindings<'_>,
    target: Target<'_>,
    scratch: &[(crate::resources::GpuImage, wgpu::LoadOp<wgpu::Color>)],
) -> Result<(), GpuError> {
    debug_assert_eq!(b.inputs.len(), pass.inputs.len(), "{}", pass.name);
    let overrides = (pass.name == inkwash_math::registry::BLEEDING.name).then(|| super::Overrides {
        bleeding_radius: b.bleeding_radius,
        ..pipes.overrides_now()
    });
    if pass.steps.is_empty() {
        let entry = entry(pass, b.object.object_space);
        return post_pass(
            encoder,
            pipes,
            layout(pass),
            entry,
            &resources(pass, b, b.inputs[0]),
            target,
            overrides,
        );
    }
    assert!(
        scratch.len() >= (pass.steps.len() - 1).min(2),
        "{}: {} steps need {} scratch images",
        pass.name,
        pass.steps.len(),
        (pass.steps.len() - 1).min(2)
    );
    let last = pass.steps.len() - 1;
    let mut input = b.inputs[0];
    for (i, &step) in pass.steps.iter().enumerate() {
        let timestamps = target.timestamps.as_ref().map(|t| wgpu::RenderPassTimestampWrites {
            query_set: t.query_set,
            beginning_of_pass_write_index: t.beginning_of_pass_write_index.filter(|_| i == 0),
            end_of_pass_write_index: t.end_of_pass_write_index.filter(|_| i == last),
        });
        let timestamps =
            timestamps.filter(|t| t.beginning_of_pass_write_index.is_some() || t.end_of_pass_write_index.is_some());
        let t = if i == last {
            Target {
                view: target.view,
                format: target.format,
                load: target.load,
                scissor: target.scissor,
                timestamps,
            }
        } else {
            let (img, load) = &scratch[i % 2];
            Target::of(img, *load, target.scissor, timestamps)
        };
        post_pass(
            encoder,
            pipes,
            layout(pass),
            step,
            &resources(pass, b, input),
            t,
            overrides,
        )?;
        if i < last {
            input = &scratch[i % 2].0.view;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bind_is_known() {
        for pass in registry::post_passes() {
            for bind in pass.binds {
                assert!(
                    ["paper", "turbulence", "normals", "depth", "normal", "object"].contains(bind),
                    "{}: unknown bind {bind:?}",
                    pass.name
                );
            }
        }
    }
}
