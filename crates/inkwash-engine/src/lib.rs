//! # inkwash-engine
//!
//! The engine behind the `inkwash` CLI, the viewer and `xtask`: parameters and textures from
//! flags and files ([`setup`], with the one preset parser), rendering a scene or stylizing an
//! image on the chosen backend ([`pipeline`]), writing outputs atomically ([`output`],
//! [`animate`]), and the `render` and `stylize` subcommands ([`commands`]). `xtask` (goldens)
//! and the viewer call the same functions as the CLI, so what they check is what users run.
//!
//! No window code: the viewer (`inkwash-viewer`) depends on this crate, not the other way.

pub mod animate;
pub mod cli;
pub mod commands;
pub mod interrupt;
pub mod memory;
pub mod output;
pub mod pipeline;
pub mod setup;
pub mod texture_cache;
