//! The macros behind the `post` forms of the parameter table (`params!` in `params.rs`):
//! `post_params!` builds `PostParams`, its sanitising, identity tests, cache-key words and
//! uniform values from the rows that have a `post` form; the small macros map one form.

/// The post passes' parameters, from the rows of the [`params!`] table that have a `post`
/// form (a tt-muncher: it keeps those rows, with their sanitised type, and drops the
/// `post -` ones). The forms: `(clamp v)` a free parameter clamped to `±PARAM_LIMIT`, NaN →
/// `v`, and `v` is the identity value of the passes that read it; `raw` converted as it is
/// (NaN stays NaN); `switch` a boolean; `style` the painting style (a `u32` in the
/// uniforms: 1 for ink); `direction` normalised (zero or NaN → the default
/// direction); `colour` a colour clamped to \[0,1\] per channel (NaN → 1), whose identity
/// is white; `scale` the sanitised texture scale.
macro_rules! post_params {
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; -) $($rest:tt)*) => {
        post_params! { [$($kept)*] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; (clamp $v:expr)) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [F]; (clamp $v))] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; raw) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [F]; raw)] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; switch) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [bool]; switch)] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; style) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [Style]; style)] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; direction) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [[F; 3]]; direction)] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; colour) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [[F; 3]]; colour)] $($rest)* }
    };
    ([$($kept:tt)*] ($(#[doc = $doc:literal])*; $field:ident; scale) $($rest:tt)*) => {
        post_params! { [$($kept)* ($(#[doc = $doc])*; $field; [F]; scale)] $($rest)* }
    };
    ([$( ($(#[doc = $doc:literal])*; $field:ident; [$($ty:tt)*]; $kind:tt) )*]) => {
        /// The post passes' parameters in float type `F`, sanitised once, declared by the
        /// `post` forms of the parameter table: free parameters clamped to `±PARAM_LIMIT`
        /// (NaN → identity value), the paper light normalised (zero/NaN → (0,0,1)), the
        /// texture scale sanitised. The GPU uniform blocks carry exactly these values.
        #[derive(Clone, Copy, Debug)]
        pub struct PostParams<F> {
            $( $(#[doc = $doc])* pub $field: $($ty)*, )*
        }

        impl<F: Float> PostParams<F> {
            /// Converts and sanitises `p`.
            pub fn new(p: &Params) -> Self {
                PostParams { $( $field: post_value!($kind, p.$field), )* }
            }

            /// Whether the post parameter `name` is at its identity value; `None` for one
            /// that has none (a threshold, a switch, a direction, the texture scale).
            pub fn at_identity(&self, name: &str) -> Option<bool> {
                $( if name == stringify!($field) {
                    return post_at_identity!($kind, self.$field);
                } )*
                None
            }
        }

        /// The post parameters as the GPU's uniform block carries them, in table order:
        /// `(name, kind)` (the GPU crate lays them out and writes the WGSL struct).
        pub const POST_UNIFORM_FIELDS: &[(&str, UniformKind)] = &[
            $( (stringify!($field), post_uniform_kind!($kind)), )*
        ];

        impl PostParams<f32> {
            /// The values of [`POST_UNIFORM_FIELDS`], in its order.
            pub fn uniform_values(&self) -> Vec<UniformValue> {
                vec![ $( post_uniform!($kind, self.$field), )* ]
            }

            /// Appends the cache-key words of the post parameter `name` (its sanitised
            /// value's bits, in `f32`); false when `name` is not a post parameter.
            pub fn words(&self, name: &str, out: &mut Vec<u64>) -> bool {
                $( if name == stringify!($field) {
                    post_words!($kind, self.$field, out);
                    return true;
                } )*
                false
            }
        }

        impl Params {
            /// The identity parameters of every post pass (each `(clamp v)` parameter at
            /// its `v`: D = 0, d_edge = 1, β = 0, s = 0; the paper colour white), keeping the
            /// shading parameters.
            /// With these the post chain returns its input.
            pub fn with_identity_post(self) -> Params {
                let mut p = self;
                $( post_identity!($kind, p, $field); )*
                p
            }
        }
    };
}

/// The WGSL type of a post parameter in the uniform block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UniformKind {
    /// `f32`.
    F32,
    /// `u32` (a switch: 0 or 1).
    U32,
    /// `vec3<f32>`.
    Vec3,
}

/// A post parameter's value in the uniform block (see [`UniformKind`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UniformValue {
    /// An `f32`.
    F32(f32),
    /// A `u32`.
    U32(u32),
    /// A `vec3<f32>`.
    Vec3([f32; 3]),
}

/// The identity value of a `post` form (`Some(v)` for `(clamp v)`).
macro_rules! identity_of {
    ((clamp $v:expr)) => {
        Some($v)
    };
    ($other:tt) => {
        None
    };
}

/// The uniform kind of a `post` form.
macro_rules! post_uniform_kind {
    (switch) => {
        UniformKind::U32
    };
    (style) => {
        UniformKind::U32
    };
    (direction) => {
        UniformKind::Vec3
    };
    (colour) => {
        UniformKind::Vec3
    };
    ($kind:tt) => {
        UniformKind::F32
    };
}

/// The uniform value of a `post` form's sanitised `f32` value.
macro_rules! post_uniform {
    (switch, $x:expr) => {
        UniformValue::U32(u32::from($x))
    };
    (style, $x:expr) => {
        UniformValue::U32(u32::from($x == Style::Ink))
    };
    (direction, $x:expr) => {
        UniformValue::Vec3($x)
    };
    (colour, $x:expr) => {
        UniformValue::Vec3($x)
    };
    ($kind:tt, $x:expr) => {
        UniformValue::F32($x)
    };
}

/// The sanitised value of a `post` form (see [`post_params!`]).
macro_rules! post_value {
    ((clamp $v:expr), $x:expr) => {
        clamp_param(F::from_f32($x), F::from_f64($v))
    };
    (raw, $x:expr) => {
        F::from_f32($x)
    };
    (switch, $x:expr) => {
        $x
    };
    (style, $x:expr) => {
        $x
    };
    (direction, $x:expr) => {
        normalize_or($x.map(F::from_f32), DEFAULT_DIRECTION.map(F::from_f64))
    };
    (colour, $x:expr) => {
        sanitize_colour($x.map(F::from_f32))
    };
    (scale, $x:expr) => {
        sanitize_texture_scale(F::from_f32($x))
    };
}

/// Whether a `post` form's value is at its identity (`None`: the form has none).
macro_rules! post_at_identity {
    ((clamp $v:expr), $x:expr) => {
        Some($x == F::from_f64($v))
    };
    (colour, $x:expr) => {
        Some($x.iter().all(|&c| c == F::ONE))
    };
    ($kind:ident, $x:expr) => {
        None
    };
}

/// Sets a `(clamp v)` parameter to its identity value `v` and a `colour` to white; nothing for
/// the other forms.
macro_rules! post_identity {
    ((clamp $v:expr), $p:ident, $field:ident) => {
        $p.$field = $v;
    };
    (colour, $p:ident, $field:ident) => {
        $p.$field = [1.0; 3];
    };
    ($kind:ident, $p:ident, $field:ident) => {};
}

/// The cache-key words of a `post` form's value.
macro_rules! post_words {
    (switch, $x:expr, $out:ident) => {
        $out.push(u64::from($x))
    };
    (style, $x:expr, $out:ident) => {
        $out.push(u64::from($x == Style::Ink))
    };
    (direction, $x:expr, $out:ident) => {
        $out.extend($x.map(|c| u64::from(c.to_bits())))
    };
    (colour, $x:expr, $out:ident) => {
        $out.extend($x.map(|c| u64::from(c.to_bits())))
    };
    ($kind:tt, $x:expr, $out:ident) => {
        $out.push(u64::from($x.to_bits()))
    };
}
