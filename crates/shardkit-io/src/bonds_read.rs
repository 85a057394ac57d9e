//! Bonds from JSON: the inverse of [`crate::bonds_json`], for a group node's
//! `shardkit_bonds` and for the `bonds` of a `shardkit fracture --bonds` sidecar.

use serde_json::Value;
use shardkit::{Bond, WORLD};
use std::collections::HashMap;
use std::fmt;

/// The piece name that stands for the world (an anchor bond).
const WORLD_NAME: &str = "world";

/// What is wrong with a JSON array of bonds; `bond` is the index of the bond in it.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum BondsError {
    /// The value is not an array.
    NotAnArray,
    /// A bond is not an object.
    NotAnObject {
        /// The bond.
        bond: usize,
    },
    /// A bond lacks one of `pieces`, `area`, `centroid` and `normal`.
    MissingKey {
        /// The bond.
        bond: usize,
        /// The key.
        key: &'static str,
    },
    /// A value is not of the JSON type it must be.
    WrongType {
        /// The bond.
        bond: usize,
        /// The key, with the element where it is one of an array's (`centroid[2]`).
        field: String,
        /// What it must be.
        expected: &'static str,
    },
    /// An array has the wrong number of elements.
    WrongLength {
        /// The bond.
        bond: usize,
        /// The key.
        key: &'static str,
        /// How many it must have.
        expected: usize,
        /// How many it has.
        found: usize,
    },
    /// A number is NaN or infinite (JSON writers, serde_json's among them, write those
    /// as `null`).
    NotFinite {
        /// The bond.
        bond: usize,
        /// The key, with the element where it is one of an array's (`normal[0]`).
        field: String,
    },
    /// The area is below zero.
    NegativeArea {
        /// The bond.
        bond: usize,
        /// The area.
        area: f64,
    },
    /// A piece name is neither `"world"` nor one of the names given.
    UnknownPiece {
        /// The bond.
        bond: usize,
        /// The name.
        name: String,
    },
    /// A piece name that several pieces have (`"world"` included, where a piece has it).
    AmbiguousPiece {
        /// The bond.
        bond: usize,
        /// The name.
        name: String,
    },
    /// Both pieces are the same piece.
    SelfBond {
        /// The bond.
        bond: usize,
        /// The piece.
        name: String,
    },
    /// Both pieces are `"world"`.
    TwoWorlds {
        /// The bond.
        bond: usize,
    },
    /// `"world"` is the first piece; [`shardkit::SupportGraph`] takes it second only.
    WorldFirst {
        /// The bond.
        bond: usize,
    },
}

impl BondsError {
    /// The index of the bond at fault; `None` when the value is not an array.
    pub fn bond(&self) -> Option<usize> {
        match self {
            BondsError::NotAnArray => None,
            BondsError::NotAnObject { bond }
            | BondsError::MissingKey { bond, .. }
            | BondsError::WrongType { bond, .. }
            | BondsError::WrongLength { bond, .. }
            | BondsError::NotFinite { bond, .. }
            | BondsError::NegativeArea { bond, .. }
            | BondsError::UnknownPiece { bond, .. }
            | BondsError::AmbiguousPiece { bond, .. }
            | BondsError::SelfBond { bond, .. }
            | BondsError::TwoWorlds { bond }
            | BondsError::WorldFirst { bond } => Some(*bond),
        }
    }
}

impl fmt::Display for BondsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BondsError::NotAnArray => write!(f, "bonds: not a JSON array"),
            BondsError::NotAnObject { bond } => write!(f, "bond {bond}: not a JSON object"),
            BondsError::MissingKey { bond, key } => write!(f, "bond {bond}: no {key:?}"),
            BondsError::WrongType {
                bond,
                field,
                expected,
            } => write!(f, "bond {bond}: {field} is not {expected}"),
            BondsError::WrongLength {
                bond,
                key,
                expected,
                found,
            } => write!(
                f,
                "bond {bond}: {key} has {found} elements, expected {expected}"
            ),
            BondsError::NotFinite { bond, field } => write!(
                f,
                "bond {bond}: {field} is not a finite number (NaN and infinities are written as null)"
            ),
            BondsError::NegativeArea { bond, area } => {
                write!(f, "bond {bond}: area {area} is negative")
            }
            BondsError::UnknownPiece { bond, name } => {
                write!(f, "bond {bond}: no piece is named {name:?}")
            }
            BondsError::AmbiguousPiece { bond, name } => {
                write!(f, "bond {bond}: several pieces are named {name:?}")
            }
            BondsError::SelfBond { bond, name } => {
                write!(f, "bond {bond}: piece {name:?} is bonded to itself")
            }
            BondsError::TwoWorlds { bond } => {
                write!(f, "bond {bond}: both pieces are \"world\"")
            }
            BondsError::WorldFirst { bond } => write!(
                f,
                "bond {bond}: \"world\" is the first piece (an anchor names it second)"
            ),
        }
    }
}

impl std::error::Error for BondsError {}

/// The bonds of `value`, an array as [`crate::bonds_json`] writes it, with piece names
/// resolved to indices into `names` and `"world"` to [`shardkit::WORLD`]; the fragment
/// order and the normal's direction are kept as written.
///
/// Keys other than `pieces`, `area`, `centroid` and `normal` are ignored, and so are
/// names past the first `WORLD` (they cannot be addressed). The numbers are the
/// value's: serde_json writes an `f64` in the shortest text that reads back to it, but
/// without its `float_roundtrip` feature (off in this workspace) it reads that text up
/// to 2 ulps off (1 ulp for magnitudes about 1); with the feature, bit for bit.
pub fn parse_bonds(value: &Value, names: &[&str]) -> Result<Vec<Bond>, BondsError> {
    let items = value.as_array().ok_or(BondsError::NotAnArray)?;
    // Name → index, or `None` for a name that several pieces have.
    let mut index: HashMap<&str, Option<u32>> = HashMap::with_capacity(names.len());
    // Indices stop below `WORLD`: a name past that cannot be addressed.
    for (i, &name) in (0..WORLD).zip(names) {
        index
            .entry(name)
            .and_modify(|e| *e = None)
            .or_insert(Some(i));
    }
    items
        .iter()
        .enumerate()
        .map(|(bond, item)| parse_bond(bond, item, &index))
        .collect()
}

fn parse_bond(
    bond: usize,
    item: &Value,
    index: &HashMap<&str, Option<u32>>,
) -> Result<Bond, BondsError> {
    let object = item.as_object().ok_or(BondsError::NotAnObject { bond })?;
    let get = |key: &'static str| object.get(key).ok_or(BondsError::MissingKey { bond, key });
    let pieces = array::<2>(bond, "pieces", get("pieces")?)?;
    let names = pieces.each_ref().map(|v| v.as_str());
    let [Some(first), Some(second)] = names else {
        let k = names.iter().position(Option::is_none).unwrap_or(0);
        return Err(BondsError::WrongType {
            bond,
            field: format!("pieces[{k}]"),
            expected: "a string",
        });
    };
    match (first == WORLD_NAME, second == WORLD_NAME) {
        (true, true) => return Err(BondsError::TwoWorlds { bond }),
        (true, false) => return Err(BondsError::WorldFirst { bond }),
        _ => {}
    }
    if first == second {
        return Err(BondsError::SelfBond {
            bond,
            name: first.to_owned(),
        });
    }
    let resolve = |name: &str| match index.get(name) {
        Some(Some(i)) if name != WORLD_NAME => Ok(*i),
        Some(_) => Err(BondsError::AmbiguousPiece {
            bond,
            name: name.to_owned(),
        }),
        None if name == WORLD_NAME => Ok(WORLD),
        None => Err(BondsError::UnknownPiece {
            bond,
            name: name.to_owned(),
        }),
    };
    let fragments = [resolve(first)?, resolve(second)?];
    let area = number(bond, "area".to_owned(), get("area")?)?;
    if area < 0.0 {
        return Err(BondsError::NegativeArea { bond, area });
    }
    Ok(Bond {
        fragments,
        area,
        centroid: vector(bond, "centroid", get("centroid")?)?,
        normal: vector(bond, "normal", get("normal")?)?,
    })
}

/// The `N` elements of the array `value`, `key` of bond `bond`.
fn array<'a, const N: usize>(
    bond: usize,
    key: &'static str,
    value: &'a Value,
) -> Result<&'a [Value; N], BondsError> {
    let items = value.as_array().ok_or_else(|| BondsError::WrongType {
        bond,
        field: key.to_owned(),
        expected: "an array",
    })?;
    let wrong = BondsError::WrongLength {
        bond,
        key,
        expected: N,
        found: items.len(),
    };
    items.as_slice().try_into().map_err(|_| wrong)
}

/// The three finite numbers of the array `value`, `key` of bond `bond`.
fn vector(bond: usize, key: &'static str, value: &Value) -> Result<[f64; 3], BondsError> {
    let [x, y, z] = array::<3>(bond, key, value)?;
    Ok([
        number(bond, format!("{key}[0]"), x)?,
        number(bond, format!("{key}[1]"), y)?,
        number(bond, format!("{key}[2]"), z)?,
    ])
}

/// The finite number `value`, `field` of bond `bond`; `null` is a number that was not
/// finite.
fn number(bond: usize, field: String, value: &Value) -> Result<f64, BondsError> {
    match value {
        Value::Null => Err(BondsError::NotFinite { bond, field }),
        Value::Number(n) => match n.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(BondsError::NotFinite { bond, field }),
        },
        _ => Err(BondsError::WrongType {
            bond,
            field,
            expected: "a number",
        }),
    }
}
