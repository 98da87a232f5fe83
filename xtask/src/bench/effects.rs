//! The effects, each alone: every parameter of a post pass that is at its identity over the
//! thesis's chain ([`thesis_base`]: the watercolour defaults with the effects beyond the
//! thesis off; granulation, dry brush, the paper colour, …), switched on at the middle of its
//! range, on the default path. For each: its pass's cost as a
//! ratio to the same run's copy floor, the whole post chain's, and the default path's error
//! against the f64 reference with the effect on (the time-vs-error table's columns).

use anyhow::{bail, Result};
use inkwash_gpu::{GpuContext, GpuRenderer};
use inkwash_math::params::{ParamKey, ParamMut, Style};
use inkwash_math::post::PostParams;
use inkwash_math::registry::{self, Pass};
use inkwash_math::Params;
use serde::{Deserialize, Serialize};

use super::config::Config;
use super::error::{error_of, references, ErrorRow};
use super::measure::{measure_interleaved, Scene, TimingRow};

/// One effect's row.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EffectRow {
    /// The pass.
    pub pass: String,
    /// The parameters set, `name = value`, comma-separated.
    pub setting: String,
    /// The frame's timing with the effect on (teapot, watercolour, 1920×1080).
    pub timing: TimingRow,
    /// The effect's own pass, median ms.
    pub pass_ms: f64,
    /// The default path's error against the f64 reference with the effect on.
    pub error: ErrorRow,
}

impl EffectRow {
    /// The pass as a ratio to the copy floor.
    pub fn pass_ratio(&self) -> f64 {
        self.pass_ms / self.timing.floor_ms
    }
}

/// `params` with the effect parameter `key` switched on: a number at its
/// [`inkwash_math::params::ParamInfo::switched_on`] value (the middle of its range), a colour
/// (the paper colour) at the middle of its range in every channel; the setting as text.
pub fn switched_on(key: ParamKey, params: &Params) -> (Params, String) {
    let mut on = *params;
    let info = key.info();
    let set = match (info.switched_on(), info.range, key.value_mut(&mut on)) {
        (Some(value), _, ParamMut::F32(v)) => {
            *v = value;
            format!("{} = {value}", info.name)
        }
        (_, Some((lo, hi)), ParamMut::Vec3(v)) => {
            *v = [0.5 * (lo + hi); 3];
            format!("{} = {},{},{}", info.name, v[0], v[1], v[2])
        }
        _ => String::new(),
    };
    (on, set)
}

/// The effects that are off at `params`: `(pass, parameter)` for every parameter a post pass
/// reads that has an identity value and is at it (a whole pass that is off, such as
/// granulation, or one effect of a pass that is on, such as the paper colour of the paper
/// pass), in pass order.
pub fn off_by_default(params: &Params) -> Vec<(&'static Pass, ParamKey)> {
    let post = PostParams::<f32>::new(params);
    registry::post_passes()
        .flat_map(|pass| {
            pass.reads
                .iter()
                .filter(|r| post.at_identity(r) == Some(true))
                .filter_map(|r| ParamKey::from_name(r))
                .map(move |key| (pass, key))
        })
        .collect()
}

/// The base every effect row is switched on over: `params` with every effect beyond the
/// thesis off, so that each row is its effect alone over the thesis's chain (the defaults now
/// bleed and granulate, which would otherwise drop those two from the table): each parameter
/// of a pass outside the fused kernel (the passes beyond the thesis) at its identity, and
/// white paper (the paper colour, the one effect inside a pass of the thesis).
pub fn thesis_base(params: &Params) -> Params {
    let mut p = *params;
    for pass in registry::post_passes().filter(|q| !q.fused) {
        for key in pass.reads.iter().filter_map(|r| ParamKey::from_name(r)) {
            if let (Some(id), ParamMut::F32(v)) = (key.info().identity, key.value_mut(&mut p)) {
                *v = id;
            }
        }
    }
    p.paper_color = [1.0; 3];
    p
}

/// Times and measures every effect that is off at `wc`'s [`thesis_base`] on the
/// configuration `cfg` (its error on the same base), then the
/// ink style's flying white (the dry brush reading the geometry's normals, on the ink
/// teapot: its row's pass reads `dry_brush (ink: flying white)`; its error column is
/// `stylize`'s, which has no normals, so the plain dry brush's).
///
/// # Errors
/// A render failure, or an effect that the middle of its ranges does not switch on.
pub(super) fn effects(
    ctx: &GpuContext,
    cfg: &Config,
    teapot: &Scene,
    wc: &Params,
    frames: u32,
    quick: bool,
) -> Result<Vec<EffectRow>> {
    let mut rows = Vec::new();
    let base = thesis_base(wc);
    for (pass, key) in off_by_default(&base) {
        rows.push(effect(ctx, cfg, teapot, &base, (pass, key, pass.name), frames, quick)?);
    }
    let ink = thesis_base(&Params::for_style(Style::Ink));
    let flying = (
        &registry::DRY_BRUSH,
        ParamKey::DryBrush,
        "dry_brush (ink: flying white)",
    );
    rows.push(effect(ctx, cfg, teapot, &ink, flying, frames, quick)?);
    Ok(rows)
}

/// One effect's row: `key` of `pass` switched on over `base`, labelled `label`.
fn effect(
    ctx: &GpuContext,
    cfg: &Config,
    teapot: &Scene,
    base: &Params,
    (pass, key, label): (&Pass, ParamKey, &str),
    frames: u32,
    quick: bool,
) -> Result<EffectRow> {
    let raster = teapot.camera(1920, 1080, 1.0);
    let (params, setting) = switched_on(key, base);
    if PostParams::<f32>::new(&params).at_identity(key.name()) != Some(false) {
        bail!("bench: {setting} does not switch {} on", key.name());
    }
    eprintln!("bench: effect {label} ({setting})");
    let mut r = [GpuRenderer::new(ctx, cfg.options())?];
    let timing = measure_interleaved(&mut r, teapot, &raster, &params, frames)?.remove(0);
    // A pass inside the fused kernel has no step of its own there: the kernel's time.
    let in_kernel = cfg.variant == inkwash_gpu::Variant::Fused
        && inkwash_math::registry::fused_passes().any(|p| p.name == pass.name);
    let step = if in_kernel { "fused" } else { pass.name };
    let pass_ms = timing.passes.iter().find(|(n, _)| n == step).map_or(f64::NAN, |p| p.1);
    // The ink row's references in ink too (the only style a post pass reads).
    let ink = base.style == Style::Ink;
    let refs = references(quick, |p| {
        *p = switched_on(key, &thesis_base(p)).0;
        if ink {
            p.style = Style::Ink;
        }
    });
    let error = error_of(ctx, cfg, &refs)?;
    Ok(EffectRow {
        pass: if in_kernel {
            format!("{label} (the fused kernel)")
        } else {
            label.to_string()
        },
        setting,
        timing,
        pass_ms,
        error,
    })
}
