//! A structure's options as plain data ([`Value`]s) into `shardkit_rapier`'s types: its
//! [`StructureMaterial`] (stress limits, solver settings, collider, impacts), its
//! [`Anchor`]s and the bonds given with fragments made ahead of time.
//!
//! Every number is range-checked here, as in `world_options`.

use crate::error::BindError;
use crate::options::{check_keys, describe, integer, number, point3, section, wrong_type};
use crate::value::Value;
use crate::world_options::{above, collider, object_or_null, ranged, MAX_COORDINATE, MAX_FORCE};
use shardkit::{Anchor, Bond, Plane, StressLimits, WORLD};
use shardkit_rapier::{ColliderKind, StructureMaterial};

const MATERIAL_KEYS: &[&str] = &[
    "density",
    "compression",
    "tension",
    "shear",
    "bondFriction",
    "solver",
    "collider",
    "hullPoints",
    "friction",
    "restitution",
    "impactStrength",
    "toughness",
    "impactRadius",
];
const LIMIT_KEYS: &[&str] = &["elastic", "fatal"];
const SOLVER_KEYS: &[&str] = &[
    "maxIterations",
    "tolerance",
    "areaWeighted",
    "maxBreaks",
    "wearResidual",
];
const ANCHOR_KEYS: &[&str] = &["below", "box"];
const BELOW_KEYS: &[&str] = &["point", "normal"];
const BOX_KEYS: &[&str] = &["min", "max"];
const BOND_KEYS: &[&str] = &["pieces", "area", "centroid", "normal"];
/// The largest stress limit, in pascals (diamond's strength is about 1e11).
const MAX_STRESS: f64 = 1e15;

/// A structure material: `{ density, compression, tension, shear, bondFriction, solver:
/// { maxIterations, tolerance, areaWeighted, maxBreaks, wearResidual }, collider: 'hull'
/// | 'decomposition', hullPoints, friction, restitution, impactStrength, toughness,
/// impactRadius }`, each limit `{ elastic, fatal }` in pascals, every key optional
/// (`StructureMaterial::default()`'s values: concrete).
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the option.
pub fn structure_material(v: &Value) -> Result<StructureMaterial, BindError> {
    let v = object_or_null(v, "material")?;
    check_keys(v, MATERIAL_KEYS, "")?;
    let mut m = StructureMaterial::default();
    if let Some(x) = above(v, "density", 0.0, 1e6)? {
        m.density = x;
    }
    for (key, limits) in [
        ("compression", &mut m.stress.compression),
        ("tension", &mut m.stress.tension),
        ("shear", &mut m.stress.shear),
    ] {
        if let Some(l) = section(v, key, LIMIT_KEYS)? {
            *limits = stress_limits(l, key, *limits)?;
        }
    }
    if let Some(x) = ranged(v, "bondFriction", 0.0, 100.0)? {
        m.stress.friction = x;
    }
    if let Some(s) = section(v, "solver", SOLVER_KEYS)? {
        if let Some(n) = integer(s, "maxIterations", 1, 10_000)? {
            m.solver.max_iterations = n as u32;
        }
        if let Some(x) = ranged(s, "tolerance", 0.0, 1.0)? {
            m.solver.tolerance = x;
        }
        if let Some(b) = boolean(s, "areaWeighted")? {
            m.solver.area_weighted = b;
        }
        if let Some(n) = integer(s, "maxBreaks", 0, u32::MAX as u64)? {
            m.solver.max_breaks = n as u32;
        }
        if let Some(x) = ranged(s, "wearResidual", 0.0, f64::MAX)? {
            m.solver.wear_residual = x;
        }
    }
    let default_points = match m.collider {
        ColliderKind::Hull { max_points } => max_points,
        _ => 32,
    };
    m.collider = collider(v, default_points)?;
    if let Some(x) = ranged(v, "friction", 0.0, 100.0)? {
        m.friction = x as f32;
    }
    if let Some(x) = ranged(v, "restitution", 0.0, 1.0)? {
        m.restitution = x as f32;
    }
    if let Some(x) = ranged(v, "impactStrength", 0.0, MAX_FORCE)? {
        m.impact_strength = x as f32;
    }
    if let Some(x) = above(v, "toughness", 0.0, MAX_FORCE)? {
        m.toughness = x;
    }
    if let Some(x) = ranged(v, "impactRadius", 0.0, MAX_COORDINATE)? {
        m.impact_radius = x;
    }
    Ok(m)
}

/// `{ elastic, fatal }` over `base`: both in `0..=MAX_STRESS`, fatal at least elastic.
fn stress_limits(v: &Value, key: &str, base: StressLimits) -> Result<StressLimits, BindError> {
    let within = |e: BindError| BindError::options(format!("{key}.{}", e.message));
    let elastic = ranged(v, "elastic", 0.0, MAX_STRESS)
        .map_err(within)?
        .unwrap_or(base.elastic);
    let fatal = ranged(v, "fatal", 0.0, MAX_STRESS)
        .map_err(within)?
        .unwrap_or(base.fatal.max(elastic));
    if fatal < elastic {
        return Err(BindError::options(format!(
            "{key}.fatal ({fatal}) must be at least {key}.elastic ({elastic})"
        )));
    }
    Ok(StressLimits { elastic, fatal })
}

fn boolean(map: &Value, key: &str) -> Result<Option<bool>, BindError> {
    match map.get(key) {
        None => Ok(None),
        Some(Value::Bool(b)) => Ok(Some(*b)),
        Some(other) => Err(wrong_type(key, "a boolean", other)),
    }
}

/// Anchor volumes: a list of `{ below: { point, normal } }` (everything on the side that
/// `normal` points away from) and `{ box: { min, max } }`, in the structure's frame.
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the anchor and its option.
pub fn anchors(v: Option<&Value>) -> Result<Vec<Anchor>, BindError> {
    let items = match v {
        None | Some(Value::Null) => return Ok(Vec::new()),
        Some(Value::List(items)) => items,
        Some(other) => return Err(wrong_type("anchors", "an array", other)),
    };
    items
        .iter()
        .enumerate()
        .map(|(i, a)| anchor(a, &format!("anchors[{i}]")))
        .collect()
}

fn anchor(v: &Value, name: &str) -> Result<Anchor, BindError> {
    if !matches!(v, Value::Map(_)) {
        return Err(wrong_type(name, "an object", v));
    }
    check_keys(v, ANCHOR_KEYS, &format!("{name}."))?;
    let below = section(v, "below", BELOW_KEYS)?;
    let boxed = section(v, "box", BOX_KEYS)?;
    match (below, boxed) {
        (Some(b), None) => {
            let point = required(b, "point", name, "below")?;
            let normal = required(b, "normal", name, "below")?;
            let plane = Plane::new(point, normal).map_err(|e| {
                BindError::options(format!("{name}.below: {e} (normal {normal:?})"))
            })?;
            Ok(Anchor::Below(plane))
        }
        (None, Some(b)) => {
            let min = required(b, "min", name, "box")?;
            let max = required(b, "max", name, "box")?;
            if (0..3).any(|k| min[k] > max[k]) {
                return Err(BindError::options(format!(
                    "{name}.box: min {min:?} must not exceed max {max:?}"
                )));
            }
            Ok(Anchor::Box { min, max })
        }
        _ => Err(BindError::options(format!(
            "{name} must have exactly one of below and box"
        ))),
    }
}

/// The point `key` of an anchor's section, within ±`MAX_COORDINATE`.
fn required(v: &Value, key: &str, name: &str, kind: &str) -> Result<[f64; 3], BindError> {
    let full = format!("{name}.{kind}.{key}");
    let p = point3(
        v.get(key)
            .ok_or_else(|| BindError::options(format!("{full} is missing")))?,
        &full,
    )?;
    if p.iter().any(|x| x.abs() > MAX_COORDINATE) {
        return Err(BindError::options(format!(
            "{full} must be within ±{MAX_COORDINATE}, got {p:?}"
        )));
    }
    Ok(p)
}

/// Bonds given with `fragments` fragments: a list of `{ pieces: [i, j], area, centroid,
/// normal }` (as in `shardkit fracture --bonds`'s sidecar, by index), `j` may be
/// `"world"` (an anchor); `None` where absent (the world finds them from the caps).
/// The support graph checks areas and normals.
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the bond and its option.
pub fn bonds(v: Option<&Value>, fragments: usize) -> Result<Option<Vec<Bond>>, BindError> {
    let items = match v {
        None | Some(Value::Null) => return Ok(None),
        Some(Value::List(items)) => items,
        Some(other) => return Err(wrong_type("bonds", "an array", other)),
    };
    let piece = |v: &Value, name: &str, world: bool| -> Result<u32, BindError> {
        match v {
            Value::String(s) if world && s == "world" => Ok(WORLD),
            Value::Number(x) if x.fract() == 0.0 && *x >= 0.0 && *x < fragments as f64 => {
                Ok(*x as u32)
            }
            other => Err(BindError::options(format!(
                "{name} must be a fragment index from 0 to {}{}, got {}",
                fragments.saturating_sub(1),
                if world { " or \"world\"" } else { "" },
                describe(other)
            ))),
        }
    };
    let mut out = Vec::with_capacity(items.len());
    for (i, b) in items.iter().enumerate() {
        let name = format!("bonds[{i}]");
        if !matches!(b, Value::Map(_)) {
            return Err(wrong_type(&name, "an object", b));
        }
        check_keys(b, BOND_KEYS, &format!("{name}."))?;
        let get = |key: &str| {
            b.get(key)
                .ok_or_else(|| BindError::options(format!("{name}.{key} is missing")))
        };
        let pieces = match get("pieces")? {
            Value::List(p) if p.len() == 2 => [
                piece(&p[0], &format!("{name}.pieces[0]"), false)?,
                piece(&p[1], &format!("{name}.pieces[1]"), true)?,
            ],
            other => return Err(wrong_type(&format!("{name}.pieces"), "two pieces", other)),
        };
        out.push(Bond {
            fragments: pieces,
            area: number(get("area")?, &format!("{name}.area"))?,
            centroid: point3(get("centroid")?, &format!("{name}.centroid"))?,
            normal: point3(get("normal")?, &format!("{name}.normal"))?,
        });
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;

    fn parse(json: &str) -> Value {
        fn convert(v: serde_json::Value) -> Value {
            match v {
                serde_json::Value::Null => Value::Null,
                serde_json::Value::Bool(b) => Value::Bool(b),
                serde_json::Value::Number(n) => Value::Number(n.as_f64().unwrap()),
                serde_json::Value::String(s) => Value::String(s),
                serde_json::Value::Array(a) => Value::List(a.into_iter().map(convert).collect()),
                serde_json::Value::Object(o) => {
                    Value::Map(o.into_iter().map(|(k, v)| (k, convert(v))).collect())
                }
            }
        }
        convert(serde_json::from_str(json).unwrap())
    }

    #[test]
    fn an_empty_material_is_concrete() {
        assert_eq!(
            structure_material(&Value::Null).unwrap(),
            StructureMaterial::default()
        );
    }

    #[test]
    fn material_keys_reach_the_structure_material() {
        let m = structure_material(&parse(
            r#"{"density": 1800, "tension": {"elastic": 2e4, "fatal": 3e4}, "bondFriction": 0.7,
                "solver": {"maxIterations": 12, "maxBreaks": 2, "areaWeighted": false},
                "hullPoints": 16, "impactStrength": 6e4, "toughness": 8000, "impactRadius": 0.6}"#,
        ))
        .unwrap();
        assert_eq!(m.density, 1800.0);
        assert_eq!(
            m.stress.tension,
            StressLimits {
                elastic: 2e4,
                fatal: 3e4
            }
        );
        assert_eq!(m.stress.friction, 0.7);
        assert_eq!(m.solver.max_iterations, 12);
        assert_eq!(m.solver.max_breaks, 2);
        assert!(!m.solver.area_weighted);
        assert_eq!(m.collider, ColliderKind::Hull { max_points: 16 });
        assert_eq!(m.impact_strength, 6e4);
        assert_eq!(m.toughness, 8000.0);
        assert_eq!(m.impact_radius, 0.6);
    }

    #[test]
    fn bad_material_options_are_named() {
        for (json, says) in [
            (r#"{"densty": 1}"#, "densty"),
            (r#"{"density": 0}"#, "density"),
            (
                r#"{"tension": {"elastic": 5, "fatal": 4}}"#,
                "tension.fatal",
            ),
            (r#"{"shear": {"elastic": -1}}"#, "elastic"),
            (r#"{"solver": {"maxIterations": 0}}"#, "maxIterations"),
            (r#"{"solver": {"areaWeighted": 1}}"#, "areaWeighted"),
            (r#"{"toughness": 0}"#, "toughness"),
            (
                r#"{"collider": "decomposition", "hullPoints": 8}"#,
                "hullPoints",
            ),
        ] {
            let e = structure_material(&parse(json)).unwrap_err();
            assert_eq!(e.kind, ErrorKind::Options, "{json}");
            assert!(e.to_string().contains(says), "{json}: {e}");
        }
    }

    #[test]
    fn anchors_are_planes_and_boxes() {
        let a = anchors(Some(&parse(
            r#"[{"below": {"point": [0, 0.1, 0], "normal": [0, 2, 0]}},
                {"box": {"min": [-1, -1, -1], "max": [1, 0, 1]}}]"#,
        )))
        .unwrap();
        assert_eq!(a.len(), 2);
        let Anchor::Below(plane) = &a[0] else {
            panic!("{a:?}")
        };
        assert_eq!(plane.normal(), [0.0, 1.0, 0.0]);
        assert!(matches!(a[1], Anchor::Box { max, .. } if max == [1.0, 0.0, 1.0]));
        for (json, says) in [
            (
                r#"[{"below": {"point": [0, 0, 0], "normal": [0, 0, 0]}}]"#,
                "anchors[0].below",
            ),
            (
                r#"[{"box": {"min": [0, 1, 0], "max": [1, 0, 1]}}]"#,
                "must not exceed",
            ),
            (r#"[{"below": {"normal": [0, 1, 0]}}]"#, "point is missing"),
            (r#"[{}]"#, "exactly one"),
            (r#"{"box": 1}"#, "anchors must be an array"),
        ] {
            let e = anchors(Some(&parse(json))).unwrap_err();
            assert!(e.to_string().contains(says), "{json}: {e}");
        }
    }

    #[test]
    fn bonds_name_fragments_by_index_or_the_world() {
        let b = bonds(
            Some(&parse(
                r#"[{"pieces": [0, 1], "area": 0.5, "centroid": [0, 0, 0], "normal": [1, 0, 0]},
                    {"pieces": [1, "world"], "area": 0.25, "centroid": [0, -1, 0], "normal": [0, -1, 0]}]"#,
            )),
            2,
        )
        .unwrap()
        .unwrap();
        assert_eq!(b[0].fragments, [0, 1]);
        assert_eq!(b[1].fragments, [1, WORLD]);
        assert_eq!(b[1].area, 0.25);
        assert!(bonds(None, 2).unwrap().is_none());
        for json in [
            r#"[{"pieces": [0, 2], "area": 1, "centroid": [0, 0, 0], "normal": [1, 0, 0]}]"#,
            r#"[{"pieces": ["world", 1], "area": 1, "centroid": [0, 0, 0], "normal": [1, 0, 0]}]"#,
            r#"[{"pieces": [0, 1], "centroid": [0, 0, 0], "normal": [1, 0, 0]}]"#,
        ] {
            let e = bonds(Some(&parse(json)), 2).unwrap_err();
            assert_eq!(e.kind, ErrorKind::Options, "{json}");
        }
    }
}
