//! Post-pass parameters, converted to the computation's float type and sanitised once.
//!
//! [`PostParams`] is generated from the parameter table (`params.rs`): each row with a
//! `post` form is a field, sanitised as that form says. A pass is its identity when every
//! parameter it reads that has an identity value is at it ([`crate::registry::Pass::is_identity`]).

pub use crate::params::PostParams;
