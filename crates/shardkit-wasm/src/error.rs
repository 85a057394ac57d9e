//! The one error type of the bindings: a kind (which becomes the JS error's `name`) and the
//! message of the Rust error it came from.

use std::fmt;

/// What kind of input was wrong; the JS exception's `name` is [`ErrorKind::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The buffers do not make a mesh ([`shardkit::MeshError`], or a typed array whose
    /// length is not a multiple of its item size).
    Mesh,
    /// The mesh is not a solid: open, non-manifold, inconsistently oriented or with a
    /// degenerate triangle ([`shardkit::InvariantError`]).
    Invariant,
    /// The fracture failed ([`shardkit::FractureError`]).
    Fracture,
    /// An option is unknown, of the wrong type or out of range; or a built-in mesh name is
    /// unknown.
    Options,
    /// The destruction world refused a call ([`shardkit_rapier::WorldError`]): no object
    /// has the id, or no collider can be built for the mesh.
    World,
}

impl ErrorKind {
    /// The JS error's `name`: `MeshError`, `InvariantError`, `FractureError`,
    /// `OptionsError` or `WorldError`.
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Mesh => "MeshError",
            ErrorKind::Invariant => "InvariantError",
            ErrorKind::Fracture => "FractureError",
            ErrorKind::Options => "OptionsError",
            ErrorKind::World => "WorldError",
        }
    }
}

/// An error of the bindings, carrying the message of the Rust error it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BindError {
    /// What kind of input was wrong.
    pub kind: ErrorKind,
    /// The message: the core error's `Display`, or the binding's own for typed arrays and
    /// options.
    pub message: String,
}

impl BindError {
    /// An error of `kind` with `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> BindError {
        BindError {
            kind,
            message: message.into(),
        }
    }

    /// An [`ErrorKind::Options`] error.
    pub fn options(message: impl Into<String>) -> BindError {
        BindError::new(ErrorKind::Options, message)
    }
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for BindError {}

impl From<shardkit::MeshError> for BindError {
    fn from(e: shardkit::MeshError) -> BindError {
        BindError::new(ErrorKind::Mesh, e.to_string())
    }
}

impl From<shardkit::InvariantError> for BindError {
    fn from(e: shardkit::InvariantError) -> BindError {
        BindError::new(ErrorKind::Invariant, e.to_string())
    }
}

impl From<shardkit::FractureError> for BindError {
    fn from(e: shardkit::FractureError) -> BindError {
        BindError::new(ErrorKind::Fracture, e.to_string())
    }
}

impl From<shardkit::PlaneError> for BindError {
    fn from(e: shardkit::PlaneError) -> BindError {
        BindError::options(e.to_string())
    }
}

impl From<shardkit::CutError> for BindError {
    fn from(e: shardkit::CutError) -> BindError {
        BindError::new(ErrorKind::Fracture, e.to_string())
    }
}

impl From<shardkit_rapier::WorldError> for BindError {
    /// The world's message; the kind by its variant: a mesh that is not a solid is an
    /// [`ErrorKind::Invariant`], a bad value (bad bonds or stress settings too) an
    /// [`ErrorKind::Options`], the rest
    /// [`ErrorKind::World`].
    fn from(e: shardkit_rapier::WorldError) -> BindError {
        use shardkit_rapier::WorldError as W;
        let kind = match e {
            W::Mesh(_) => ErrorKind::Invariant,
            W::InvalidOption(_) | W::Bonds(_) | W::Stress(_) => ErrorKind::Options,
            W::NoCollider | W::UnknownObject(_) | W::UnknownStructure(_) => ErrorKind::World,
        };
        BindError::new(kind, e.to_string())
    }
}

impl From<BindError> for wasm_bindgen::JsValue {
    /// A JS `Error` whose `name` is the kind's and whose `message` is the Rust error's.
    fn from(e: BindError) -> wasm_bindgen::JsValue {
        let js = js_sys::Error::new(&e.message);
        js.set_name(e.kind.name());
        js.into()
    }
}
