//! The `inkwash` library behind the CLI: parameters and textures from flags and files, and
//! rendering a scene or stylizing an image on the chosen backend. `xtask` (goldens) and the
//! viewer call the same functions as the CLI, so what they check is what users run.

pub mod animate;
pub mod cli;
pub mod commands;
pub mod interrupt;
pub mod memory;
pub mod output;
pub mod pipeline;
pub mod setup;
