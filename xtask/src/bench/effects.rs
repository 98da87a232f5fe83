//! The effects that are off by default: every post pass of the registry that is the
//! identity at the watercolour defaults (granulation, dry brush, …), switched on at the
//! middle of its parameters' ranges, on the default path. For each: its pass's cost as a
//! ratio to the same run's copy floor, the whole post chain's, and the default path's error
//! against the f64 reference with the effect on (the time-vs-error table's columns).

use anyhow::{bail, Result};
use inkwash_gpu::{GpuContext, GpuRenderer};
use inkwash_math::params::{ParamKey, ParamMut};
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

/// `params` with every ranged parameter that `pass` reads, and that has an identity, set to
/// its [`inkwash_math::params::ParamInfo::switched_on`] value (the middle of its range); the
/// settings as text.
pub fn switched_on(pass: &Pass, params: &Params) -> (Params, String) {
    let mut on = *params;
    let mut set = Vec::new();
    for key in pass.reads.iter().filter_map(|n| ParamKey::from_name(n)) {
        let info = key.info();
        if let (Some(value), ParamMut::F32(v)) = (info.switched_on(), key.value_mut(&mut on)) {
            *v = value;
            set.push(format!("{} = {}", info.name, *v));
        }
    }
    (on, set.join(", "))
}

/// The passes that are the identity at `params`.
pub fn off_by_default(params: &Params) -> Vec<&'static Pass> {
    let post = PostParams::<f32>::new(params);
    registry::post_passes().filter(|p| p.is_identity(&post)).collect()
}

/// Times and measures every effect that is off at `wc` on the configuration `cfg`.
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
    let raster = teapot.camera(1920, 1080, 1.0);
    let mut rows = Vec::new();
    for pass in off_by_default(wc) {
        let (params, setting) = switched_on(pass, wc);
        if pass.is_identity(&PostParams::<f32>::new(&params)) {
            bail!("bench: {setting} does not switch {} on", pass.name);
        }
        eprintln!("bench: effect {} ({setting})", pass.name);
        let mut r = [GpuRenderer::new(ctx, cfg.options())?];
        let timing = measure_interleaved(&mut r, teapot, &raster, &params, frames)?.remove(0);
        let pass_ms = timing
            .passes
            .iter()
            .find(|(n, _)| n == pass.name)
            .map_or(f64::NAN, |p| p.1);
        let refs = references(quick, |p| *p = switched_on(pass, p).0);
        let error = error_of(ctx, cfg, &refs)?;
        rows.push(EffectRow {
            pass: pass.name.to_string(),
            setting,
            timing,
            pass_ms,
            error,
        });
    }
    Ok(rows)
}
