//! Errors of reading and writing files. Every message starts with the file's path and
//! then says where in it (line, element, accessor) and what was wrong.

use crate::bonds_read::BondsError;
use shardkit::MeshError;
use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// Why a file could not be read.
#[derive(Debug)]
pub struct ReadError {
    path: PathBuf,
    kind: ReadErrorKind,
}

/// What was wrong with a file that could not be read.
#[derive(Debug)]
#[non_exhaustive]
pub enum ReadErrorKind {
    /// The file could not be opened or read.
    Open(io::Error),
    /// Neither the extension nor the first bytes name a format this crate reads.
    UnknownFormat,
    /// The file is not UTF-8 text from this 1-based line on.
    NotText {
        /// The first line that is not valid UTF-8.
        line: usize,
    },
    /// An OBJ face refers to a vertex, texture coordinate or normal that does not exist.
    BadIndex {
        /// The 1-based line of the face.
        line: usize,
        /// `"vertex"`, `"texture coordinate"` or `"normal"`.
        what: &'static str,
        /// The index as written (1-based, or negative for relative).
        index: i64,
        /// How many of them there are (before the face, for a relative index).
        count: usize,
    },
    /// The parser of the format rejected the file.
    Parse {
        /// The 1-based line, where the parser knows it.
        line: Option<usize>,
        /// What the parser said.
        message: String,
    },
    /// A glTF or PLY part is inconsistent: `at` names it (`mesh 0 primitive 1: accessor
    /// 3 (POSITION)`, `face 12`).
    Invalid {
        /// Where in the file.
        at: String,
        /// What was wrong there.
        message: String,
    },
    /// The file has no triangles.
    NoTriangles,
    /// An object's data does not make a valid mesh (a NaN coordinate, for example).
    Mesh {
        /// The object's name.
        object: String,
        /// What `shardkit` found wrong.
        error: MeshError,
    },
    /// A group node's bonds (`extras.shardkit_bonds`) do not parse.
    Bonds {
        /// The group node's name.
        group: String,
        /// What was wrong with them, and in which bond.
        error: BondsError,
    },
}

impl ReadError {
    pub(crate) fn new(path: &Path, kind: ReadErrorKind) -> ReadError {
        ReadError {
            path: path.to_path_buf(),
            kind,
        }
    }

    pub(crate) fn invalid(path: &Path, at: impl Into<String>, message: impl Into<String>) -> Self {
        ReadError::new(
            path,
            ReadErrorKind::Invalid {
                at: at.into(),
                message: message.into(),
            },
        )
    }

    pub(crate) fn mesh(path: &Path, object: &str, error: MeshError) -> Self {
        ReadError::new(
            path,
            ReadErrorKind::Mesh {
                object: object.to_owned(),
                error,
            },
        )
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What was wrong with it.
    pub fn kind(&self) -> &ReadErrorKind {
        &self.kind
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path.display();
        match &self.kind {
            ReadErrorKind::Open(e) => write!(f, "{path}: cannot read: {e}"),
            ReadErrorKind::UnknownFormat => write!(
                f,
                "{path}: unknown format (expected .obj, .gltf, .glb or .ply)"
            ),
            ReadErrorKind::NotText { line } => {
                write!(f, "{path}: line {line}: not UTF-8 text")
            }
            ReadErrorKind::BadIndex { line, index: 0, .. } => write!(
                f,
                "{path}: line {line}: face index 0 (OBJ indices start at 1)"
            ),
            ReadErrorKind::BadIndex {
                line,
                what,
                index,
                count,
            } => write!(
                f,
                "{path}: line {line}: face refers to {what} {index}, but there are only {count}{}",
                if *index < 0 { " before it" } else { "" }
            ),
            ReadErrorKind::Parse {
                line: Some(line),
                message,
            } => write!(f, "{path}: line {line}: {message}"),
            ReadErrorKind::Parse {
                line: None,
                message,
            } => write!(f, "{path}: {message}"),
            ReadErrorKind::Invalid { at, message } => write!(f, "{path}: {at}: {message}"),
            ReadErrorKind::NoTriangles => write!(f, "{path}: no faces (no triangles to read)"),
            ReadErrorKind::Mesh { object, error } => {
                write!(f, "{path}: object {object:?}: {error}")
            }
            ReadErrorKind::Bonds { group, error } => {
                write!(f, "{path}: group {group:?}: {error}")
            }
        }
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ReadErrorKind::Open(e) => Some(e),
            ReadErrorKind::Mesh { error, .. } => Some(error),
            ReadErrorKind::Bonds { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// Why a file could not be written.
#[derive(Debug)]
pub struct WriteError {
    path: PathBuf,
    kind: WriteErrorKind,
}

/// What went wrong writing a file.
#[derive(Debug)]
#[non_exhaustive]
pub enum WriteErrorKind {
    /// The file system refused.
    Io(io::Error),
    /// The path's extension names no format this crate writes.
    UnknownFormat,
    /// There is nothing to write.
    Empty,
    /// The data does not fit the format (a buffer over 4 GiB, for example).
    TooLarge(String),
}

impl WriteError {
    pub(crate) fn new(path: &Path, kind: WriteErrorKind) -> WriteError {
        WriteError {
            path: path.to_path_buf(),
            kind,
        }
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What went wrong.
    pub fn kind(&self) -> &WriteErrorKind {
        &self.kind
    }
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path.display();
        match &self.kind {
            WriteErrorKind::Io(e) => write!(f, "{path}: cannot write: {e}"),
            WriteErrorKind::UnknownFormat => write!(
                f,
                "{path}: unknown output format (expected .glb, .gltf, .obj or .png)"
            ),
            WriteErrorKind::Empty => write!(f, "{path}: nothing to write"),
            WriteErrorKind::TooLarge(what) => write!(f, "{path}: too large: {what}"),
        }
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            WriteErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}
