//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while loading or checking a scene.
///
/// Every message names the file (as given by the caller) and the problem, with the offending
/// values and, where there is one, the 1-based line number, e.g.
/// `ogre.obj: face 12 (line 57) references vertex 99 but the file has 40 vertices`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The file could not be read (missing, a directory, no permission, ...).
    #[error("{}: cannot read: {reason}", .file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The operating system's explanation, e.g. "No such file or directory".
        reason: String,
    },
    /// The file holds nothing but whitespace.
    #[error("{}: file is empty", .file.display())]
    Empty {
        /// The file.
        file: PathBuf,
    },
    /// The file parses but holds no polygon with three or more corners.
    #[error("{}: no faces", .file.display())]
    NoFaces {
        /// The file.
        file: PathBuf,
    },
    /// A face refers (with a positive, absolute index) to an element the file does not have.
    #[error(
        "{}: face {face} (line {line}) references {what} {index} but the file has {}",
        .file.display(), counted(*.count, .what)
    )]
    IndexOutOfRange {
        /// The file.
        file: PathBuf,
        /// 1-based number of the face (counting `f` lines).
        face: usize,
        /// 1-based line number.
        line: usize,
        /// "vertex", "texture coordinate" or "normal".
        what: &'static str,
        /// The index as written in the file.
        index: i64,
        /// How many elements of that kind the file defines.
        count: usize,
    },
    /// A face refers, with a negative (relative) index, to before the first element.
    #[error(
        "{}: face {face} (line {line}) references {what} {index} (relative) but only {} {}",
        .file.display(), counted(*.count, .what), if *.count == 1 { "precedes it" } else { "precede it" }
    )]
    RelativeIndexOutOfRange {
        /// The file.
        file: PathBuf,
        /// 1-based number of the face (counting `f` lines).
        face: usize,
        /// 1-based line number.
        line: usize,
        /// "vertex", "texture coordinate" or "normal".
        what: &'static str,
        /// The (negative) index as written in the file.
        index: i64,
        /// How many elements of that kind precede the face.
        count: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error(
        "{}: vertex {vertex} (line {line}) has a non-finite coordinate ({}, {}, {})",
        .file.display(), .position[0], .position[1], .position[2]
    )]
    NonFinite {
        /// The file.
        file: PathBuf,
        /// 1-based vertex number (the index a face would use).
        vertex: usize,
        /// 1-based line number.
        line: usize,
        /// The position as parsed.
        position: [f32; 3],
    },
    /// A vertex coordinate is finite but beyond [`crate::MAX_COORDINATE`] in magnitude: too large
    /// for the `f32` camera and renderers to frame.
    #[error(
        "{}: vertex {vertex} (line {line}) has a coordinate beyond ±{limit:e} ({}, {}, {}): \
         too large to frame and render",
        .file.display(), short(.position[0]), short(.position[1]), short(.position[2])
    )]
    CoordinateTooLarge {
        /// The file.
        file: PathBuf,
        /// 1-based vertex number (the index a face would use).
        vertex: usize,
        /// 1-based line number.
        line: usize,
        /// The position as written (parsed in `f64`, so values beyond the `f32` range show).
        position: [f64; 3],
        /// The bound, [`crate::MAX_COORDINATE`].
        limit: f64,
    },
    /// Every triangle has zero area (all vertices identical, or collinear): nothing to draw.
    #[error(
        "{}: {} zero area (all vertices coincide or are collinear): nothing to draw",
        .file.display(),
        if *.triangles == 1 { "the only triangle has".to_string() } else { format!("all {} triangles have", .triangles) }
    )]
    AllDegenerate {
        /// The file.
        file: PathBuf,
        /// How many triangles the file has (after triangulating its polygons).
        triangles: usize,
    },
    /// A line that cannot be parsed.
    #[error("{}: line {line}: {problem}: `{text}`", .file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        problem: String,
        /// The line itself (trimmed, shortened when very long).
        text: String,
    },
    /// Any other problem with the file's contents (reported by the OBJ parser without a location).
    #[error("{}: {problem}", .file.display())]
    Malformed {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A [`crate::Mesh`] breaks its invariants (see [`crate::Mesh::validate`]).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
}

/// "1 vertex", "40 vertices", "2 normals", "0 texture coordinates".
fn counted(n: usize, what: &str) -> String {
    match (n, what) {
        (1, _) => format!("1 {what}"),
        (_, "vertex") => format!("{n} vertices"),
        _ => format!("{n} {what}s"),
    }
}

/// A coordinate for a message: plain when moderate, scientific when huge (`1e38`, not 39 digits).
fn short(x: f64) -> String {
    if x.abs() >= 1e7 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
