//! The `inkwash` library behind the CLI: the engine ([`inkwash_engine`]: parameters and
//! textures from flags and files, and rendering a scene or stylizing an image on the chosen
//! backend), re-exported under its old paths, plus [`commands`], which adds `inkwash view`
//! (the viewer, `inkwash_viewer`) to the engine's `render` and `stylize`. `xtask` (goldens)
//! and the viewer call the same engine functions as the CLI, so what they check is what
//! users run.

pub use inkwash_engine::{animate, cli, interrupt, memory, output, pipeline, setup};

pub mod commands;
