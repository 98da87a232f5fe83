//! The viewer's parameters: [`ParamKey`] is the parameter table's key
//! (`inkwash_math::params`), with its name, label, tooltip, range, default and reset all
//! from that one declaration.

pub use inkwash_math::params::ParamKey;
