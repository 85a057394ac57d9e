//! The destruction world's options as plain data ([`Value`]s and typed-array contents)
//! into `shardkit_rapier`'s types: [`WorldOptions`], [`Material`], [`DecalStyle`],
//! [`Motion`], points and quaternions.
//!
//! Every number is range-checked here, before it reaches Rapier: coordinates within
//! ±[`MAX_COORDINATE`], speeds within [`MAX_SPEED`], and so on. Rapier asserts on
//! values that overflow its bounding volumes, and in wasm an assertion traps the module;
//! the ranges are wide enough for any scene measured in metres.

use crate::error::BindError;
use crate::options::{check_keys, describe, integer, number, section, wrong_type};
use crate::options::{MAX_FRAGMENTS, MAX_SAFE_INTEGER};
use crate::value::Value;
use shardkit::{
    BreakPolicy, DecompositionOptions, Fragment, GlassPattern, Mesh, PatternOptions, Solid,
};
use shardkit_rapier::{
    Breakage, Budgets, ColliderKind, DecalStyle, Material, Motion, ObjectId, TinyFragments,
    WorldOptions,
};
use std::sync::Arc;

/// The largest coordinate (in magnitude) of a position, a mesh vertex or a gravity.
pub const MAX_COORDINATE: f64 = 1e5;
/// The largest speed component of a projectile or a velocity, in units per second.
pub const MAX_SPEED: f64 = 1e4;
/// The largest impulse component and contact force of a scripted hit.
pub const MAX_FORCE: f64 = 1e12;
/// The largest fracture depth a material may allow.
pub const MAX_DEPTH: u64 = 16;

const WORLD_KEYS: &[&str] = &["gravity", "dt", "seed", "budgets", "fragmentsCollide"];
const BUDGET_KEYS: &[&str] = &[
    "fracturesPerStep",
    "maxFragments",
    "removeAfterSleep",
    "restSpeed",
    "restSpin",
    "lifetime",
    "tinyVolume",
    "tiny",
];
const MATERIAL_KEYS: &[&str] = &[
    "density",
    "strength",
    "method",
    "pieces",
    "radius",
    "axes",
    "falloff",
    "glass",
    "maxDepth",
    "minVolume",
    "minSize",
    "collider",
    "hullPoints",
    "impulseTransfer",
    "cooldown",
    "friction",
    "restitution",
    "decals",
];
const GLASS_KEYS: &[&str] = &["rays", "rings", "growth", "jitter", "seed"];
const DECAL_KEYS: &[&str] = &["size", "depth", "maxPerObject"];

/// A number option `key` of `map` in `lo..=hi`, or `None` where absent.
pub(crate) fn ranged(map: &Value, key: &str, lo: f64, hi: f64) -> Result<Option<f64>, BindError> {
    let Some(v) = map.get(key) else {
        return Ok(None);
    };
    let x = number(v, key)?;
    if x >= lo && x <= hi {
        Ok(Some(x))
    } else {
        Err(BindError::options(format!(
            "{key} must be a number from {lo} to {hi}, got {x}"
        )))
    }
}

/// Like [`ranged`], but `lo` itself is excluded.
pub(crate) fn above(map: &Value, key: &str, lo: f64, hi: f64) -> Result<Option<f64>, BindError> {
    match ranged(map, key, lo, hi)? {
        Some(x) if x == lo => Err(BindError::options(format!(
            "{key} must be more than {lo} and at most {hi}, got {x}"
        ))),
        other => Ok(other),
    }
}

/// A time limit: a number of seconds, or `false` for none.
fn optional_seconds(
    map: &Value,
    key: &str,
    lo_excluded: bool,
) -> Result<Option<Option<f32>>, BindError> {
    match map.get(key) {
        None => Ok(None),
        Some(Value::Bool(false)) => Ok(Some(None)),
        Some(_) => {
            let x = if lo_excluded {
                above(map, key, 0.0, 1e6)?
            } else {
                ranged(map, key, 0.0, 1e6)?
            };
            Ok(Some(x.map(|x| x as f32)))
        }
    }
}

pub(crate) fn object_or_null<'a>(v: &'a Value, what: &str) -> Result<&'a Value, BindError> {
    match v {
        Value::Null | Value::Map(_) => Ok(v),
        other => Err(BindError::options(format!(
            "{what} must be an object, not {}",
            other.type_name()
        ))),
    }
}

/// Finite coordinates within ±`limit` from a typed array of `N` numbers.
fn bounded<const N: usize>(v: &[f32], name: &str, limit: f64) -> Result<[f32; N], BindError> {
    if v.len() != N {
        return Err(BindError::options(format!(
            "{name} must hold {N} numbers, got {}",
            v.len()
        )));
    }
    let mut out = [0.0; N];
    for (k, (o, &x)) in out.iter_mut().zip(v).enumerate() {
        if !(x.is_finite() && (x as f64).abs() <= limit) {
            return Err(BindError::options(format!(
                "{name}[{k}] must be finite and within ±{limit}, got {x}"
            )));
        }
        *o = x;
    }
    Ok(out)
}

/// A position (or any point) in the world.
pub fn point(v: &[f32], name: &str) -> Result<[f32; 3], BindError> {
    bounded::<3>(v, name, MAX_COORDINATE)
}

/// A velocity.
pub fn velocity(v: &[f32], name: &str) -> Result<[f32; 3], BindError> {
    bounded::<3>(v, name, MAX_SPEED)
}

/// An impulse.
pub fn impulse(v: &[f32], name: &str) -> Result<[f32; 3], BindError> {
    bounded::<3>(v, name, MAX_FORCE)
}

/// A rotation quaternion (x, y, z, w); it is normalised by the world, so it only must not
/// be zero.
pub fn quaternion(v: &[f32], name: &str) -> Result<[f32; 4], BindError> {
    let q = bounded::<4>(v, name, 1e6)?;
    if q.iter().map(|x| (*x as f64).powi(2)).sum::<f64>() < 1e-12 {
        return Err(BindError::options(format!(
            "{name} must be a rotation quaternion (x, y, z, w), not zero"
        )));
    }
    Ok(q)
}

/// A scalar within `lo..=hi` (`lo` excluded if `open`).
pub fn scalar(x: f32, name: &str, lo: f64, hi: f64, open: bool) -> Result<f32, BindError> {
    let y = x as f64;
    let ok = x.is_finite() && y <= hi && (y > lo || (!open && y == lo));
    if ok {
        Ok(x)
    } else {
        let range = if open {
            format!("more than {lo} and at most {hi}")
        } else {
            format!("from {lo} to {hi}")
        };
        Err(BindError::options(format!(
            "{name} must be a number {range}, got {x}"
        )))
    }
}

/// An object id from JS: a positive integer.
pub fn object_id(x: f64) -> Result<ObjectId, BindError> {
    if x.fract() == 0.0 && (1.0..=MAX_SAFE_INTEGER).contains(&x) {
        Ok(ObjectId(x as u64))
    } else {
        Err(BindError::options(format!(
            "an object id must be a positive integer, got {x}"
        )))
    }
}

/// `"dynamic"` or `"fixed"`.
pub fn motion(s: &str) -> Result<Motion, BindError> {
    match s {
        "dynamic" => Ok(Motion::Dynamic),
        "fixed" => Ok(Motion::Fixed),
        other => Err(BindError::options(format!(
            "motion must be \"dynamic\" or \"fixed\", got \"{other}\""
        ))),
    }
}

/// Refuses a mesh that reaches beyond ±[`MAX_COORDINATE`].
pub fn check_extent(mesh: &Mesh, name: &str) -> Result<(), BindError> {
    let (lo, hi) = mesh.bounds();
    for c in lo.iter().chain(&hi) {
        if (*c as f64).abs() > MAX_COORDINATE {
            return Err(BindError::options(format!(
                "{name} reaches {c}, beyond the world's range of ±{MAX_COORDINATE}"
            )));
        }
    }
    Ok(())
}

/// The world's options: `{ gravity: [x, y, z], dt, seed, budgets: { … } }`; `Null` gives
/// every default (`WorldOptions::default()`, on one thread).
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the option.
pub fn world_options(v: &Value) -> Result<WorldOptions, BindError> {
    let v = object_or_null(v, "world options")?;
    check_keys(v, WORLD_KEYS, "")?;
    let mut o = WorldOptions {
        parallel: false,
        ..Default::default()
    };
    if let Some(g) = v.get("gravity") {
        let g = crate::options::point3(g, "gravity")?;
        if g.iter().any(|c| c.abs() > MAX_COORDINATE) {
            return Err(BindError::options(format!(
                "gravity must lie within ±{MAX_COORDINATE}"
            )));
        }
        o.gravity = g.map(|c| c as f32);
    }
    if let Some(dt) = above(v, "dt", 0.0, 1.0)? {
        o.dt = dt as f32;
    }
    if let Some(seed) = integer(v, "seed", 0, MAX_SAFE_INTEGER as u64)? {
        o.seed = seed;
    }
    if let Some(b) = section(v, "budgets", BUDGET_KEYS)? {
        o.budgets = budgets(b)?;
    }
    match v.get("fragmentsCollide") {
        None => {}
        Some(Value::Bool(b)) => o.debris.collide_with_each_other = *b,
        Some(other) => return Err(wrong_type("fragmentsCollide", "a boolean", other)),
    }
    Ok(o)
}

fn budgets(v: &Value) -> Result<Budgets, BindError> {
    let mut b = Budgets::default();
    if let Some(n) = integer(v, "fracturesPerStep", 0, 256)? {
        b.fractures_per_step = n as usize;
    }
    if let Some(n) = integer(v, "maxFragments", 0, 100_000)? {
        b.max_fragments = n as usize;
    }
    if let Some(s) = optional_seconds(v, "removeAfterSleep", false)? {
        b.remove_after_sleep = s;
    }
    if let Some(s) = optional_seconds(v, "lifetime", true)? {
        b.lifetime = s;
    }
    if let Some(x) = ranged(v, "restSpeed", 0.0, MAX_SPEED)? {
        b.rest_speed = x as f32;
    }
    if let Some(x) = ranged(v, "restSpin", 0.0, MAX_SPEED)? {
        b.rest_spin = x as f32;
    }
    if let Some(x) = ranged(v, "tinyVolume", 0.0, 1.0)? {
        b.tiny_volume = x;
    }
    match v.get("tiny") {
        None => {}
        Some(Value::String(s)) => {
            b.tiny = match s.as_str() {
                "keep" => TinyFragments::Keep,
                "merge" => TinyFragments::Merge,
                "cull" => TinyFragments::Cull,
                other => {
                    return Err(BindError::options(format!(
                        "budgets.tiny must be \"keep\", \"merge\" or \"cull\", got \"{other}\""
                    )))
                }
            }
        }
        Some(other) => return Err(wrong_type("budgets.tiny", "a string", other)),
    }
    Ok(b)
}

/// A decal style: `{ size: w | [w, h], depth, maxPerObject }` (each optional), or `true`
/// for the defaults (0.3 × 0.3, depth 0.2, 16 kept).
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the option.
pub fn decal_style(v: &Value, key: &str) -> Result<DecalStyle, BindError> {
    let mut style = DecalStyle {
        size: [0.3, 0.3],
        depth: 0.2,
        max_per_object: 16,
    };
    let map = match v {
        Value::Bool(true) | Value::Null => return Ok(style),
        m @ Value::Map(_) => m,
        other => {
            return Err(wrong_type(
                key,
                "true or { size, depth, maxPerObject }",
                other,
            ))
        }
    };
    check_keys(map, DECAL_KEYS, &format!("{key}."))?;
    match map.get("size") {
        None => {}
        Some(Value::Number(_)) => {
            let s = above(map, "size", 0.0, 1e3)?.unwrap_or(0.3);
            style.size = [s, s];
        }
        Some(v) => {
            let [w, h] = crate::options::point2(v, &format!("{key}.size"))?;
            if !(w > 0.0 && h > 0.0 && w <= 1e3 && h <= 1e3) {
                return Err(BindError::options(format!(
                    "{key}.size must be more than 0 and at most 1000, got [{w}, {h}]"
                )));
            }
            style.size = [w, h];
        }
    }
    if let Some(d) = above(map, "depth", 0.0, 1e3)? {
        style.depth = d;
    }
    if let Some(n) = integer(map, "maxPerObject", 1, 1000)? {
        style.max_per_object = n as usize;
    }
    Ok(style)
}

/// A material: `{ density, strength, method: 'planar' | 'voronoi' | 'glass', pieces,
/// radius, axes: { x, y, z }, falloff, glass: { rays, rings, growth, jitter, seed },
/// maxDepth, minVolume, minSize, collider: 'hull' | 'decomposition', hullPoints,
/// impulseTransfer, cooldown, friction, restitution, decals }`, every key optional
/// (`Material::default()`'s values). `prefractured` gives the fragments of an object
/// that swaps to them (its `method` must then be absent or `'prefractured'`).
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the option; [`crate::ErrorKind::Fracture`] for a
/// glass pattern the core refuses.
pub fn material(v: &Value, prefractured: Option<Vec<Fragment>>) -> Result<Material, BindError> {
    let v = object_or_null(v, "material")?;
    check_keys(v, MATERIAL_KEYS, "")?;
    let mut m = Material::default();
    if let Some(x) = above(v, "density", 0.0, 1e6)? {
        m.density = x;
    }
    if let Some(x) = above(v, "strength", 0.0, MAX_FORCE)? {
        m.strength = x as f32;
    }
    let method = match v.get("method") {
        None => None,
        Some(Value::String(s)) => Some(s.as_str()),
        Some(other) => return Err(wrong_type("method", "a string", other)),
    };
    let pieces = integer(v, "pieces", 1, MAX_FRAGMENTS as u64)?.map(|n| n as usize);
    let radius = ranged(v, "radius", 0.0, MAX_COORDINATE)?;
    let only = |key: &str, methods: &str| -> Result<(), BindError> {
        if v.get(key).is_some() {
            Err(BindError::options(format!(
                "{key} applies to {methods} only"
            )))
        } else {
            Ok(())
        }
    };
    m.breakage = match (method, prefractured) {
        (None | Some("prefractured"), Some(fragments)) => {
            for key in ["pieces", "radius", "axes", "falloff", "glass"] {
                only(key, "the methods that fracture at run time")?;
            }
            if fragments.is_empty() {
                return Err(BindError::options("a pre-fractured object needs fragments"));
            }
            Breakage::Prefractured(Arc::new(fragments))
        }
        (Some(other), Some(_)) => {
            return Err(BindError::options(format!(
                "a pre-fractured object swaps to its given fragments: method must be \
                 \"prefractured\" or absent, got \"{other}\""
            )))
        }
        (Some("prefractured"), None) => {
            return Err(BindError::options(
                "method \"prefractured\" needs the fragments: use addPrefractured",
            ))
        }
        (Some("planar"), None) => {
            only("falloff", "method \"voronoi\"")?;
            only("glass", "method \"glass\"")?;
            Breakage::Planar {
                pieces: pieces.unwrap_or(16),
                radius: radius.unwrap_or(0.0),
                axes: match v.get("axes") {
                    None => [true; 3],
                    Some(a) => axes(a)?,
                },
            }
        }
        (None | Some("voronoi"), None) => {
            only("axes", "method \"planar\"")?;
            only("glass", "method \"glass\"")?;
            let radius = radius.unwrap_or(1.0);
            if radius == 0.0 {
                return Err(BindError::options(
                    "radius must be more than 0 for method \"voronoi\"",
                ));
            }
            Breakage::Voronoi {
                pieces: pieces.unwrap_or(16),
                radius,
                falloff: ranged(v, "falloff", 0.0, 100.0)?.unwrap_or(1.0),
            }
        }
        (Some("glass"), None) => {
            only("axes", "method \"planar\"")?;
            only("falloff", "method \"voronoi\"")?;
            let radius = radius.unwrap_or(1.0);
            if radius == 0.0 {
                return Err(BindError::options(
                    "radius must be more than 0 for method \"glass\"",
                ));
            }
            let mut pattern = PatternOptions::with_sites(pieces.unwrap_or(60));
            if let Some(g) = section(v, "glass", GLASS_KEYS)? {
                if let Some(n) = integer(g, "rays", 1, 4096)? {
                    pattern.rays = n as u32;
                }
                if let Some(n) = integer(g, "rings", 1, 4096)? {
                    pattern.rings = n as u32;
                }
                if let Some(x) = g.get("growth") {
                    pattern.growth = number(x, "glass.growth")?;
                }
                if let Some(x) = g.get("jitter") {
                    pattern.jitter = number(x, "glass.jitter")?;
                }
                if let Some(n) = integer(g, "seed", 0, MAX_SAFE_INTEGER as u64)? {
                    pattern.seed = n;
                }
            }
            Breakage::Glass {
                pattern: Arc::new(GlassPattern::radial(&pattern)?),
                radius,
            }
        }
        (Some(other), None) => {
            return Err(BindError::options(format!(
                "method must be \"planar\", \"voronoi\" or \"glass\", got \"{other}\""
            )))
        }
    };
    m.policy = BreakPolicy {
        max_depth: integer(v, "maxDepth", 0, MAX_DEPTH)?.map_or(m.policy.max_depth, |n| n as u32),
        min_volume: ranged(v, "minVolume", 0.0, f64::MAX)?.unwrap_or(m.policy.min_volume),
        min_size: ranged(v, "minSize", 0.0, MAX_COORDINATE)?.unwrap_or(m.policy.min_size),
    };
    m.collider = collider(v, 64)?;
    if let Some(x) = ranged(v, "impulseTransfer", 0.0, 10.0)? {
        m.impulse_transfer = x as f32;
    }
    if let Some(x) = ranged(v, "cooldown", 0.0, 1e3)? {
        m.cooldown = x as f32;
    }
    if let Some(x) = ranged(v, "friction", 0.0, 100.0)? {
        m.friction = x as f32;
    }
    if let Some(x) = ranged(v, "restitution", 0.0, 1.0)? {
        m.restitution = x as f32;
    }
    m.decals = match v.get("decals") {
        None | Some(Value::Bool(false)) => None,
        Some(d) => Some(decal_style(d, "decals")?),
    };
    Ok(m)
}

/// The options `collider` (`'hull'`, the default, or `'decomposition'`) and `hullPoints`
/// (4 to 1024, hulls only; default `default_points`) of `v`.
pub(crate) fn collider(v: &Value, default_points: usize) -> Result<ColliderKind, BindError> {
    let hull_points = integer(v, "hullPoints", 4, 1024)?;
    let hull = || ColliderKind::Hull {
        max_points: hull_points.map_or(default_points, |n| n as usize),
    };
    match v.get("collider") {
        None => Ok(hull()),
        Some(Value::String(s)) if s == "hull" => Ok(hull()),
        Some(Value::String(s)) if s == "decomposition" => {
            if hull_points.is_some() {
                return Err(BindError::options(
                    "hullPoints applies to collider \"hull\" only",
                ));
            }
            Ok(ColliderKind::Decomposition(DecompositionOptions::default()))
        }
        Some(other) => Err(BindError::options(format!(
            "collider must be \"hull\" or \"decomposition\", got {}",
            describe(other)
        ))),
    }
}

/// `{ x, y, z }`, three booleans, at least one true.
fn axes(v: &Value) -> Result<[bool; 3], BindError> {
    let axis = |k: &str| match v.get(k) {
        Some(Value::Bool(b)) => Ok(*b),
        _ => Err(BindError::options(format!(
            "axes must be {{ x, y, z }} with three booleans, got {}",
            describe(v)
        ))),
    };
    let a = [axis("x")?, axis("y")?, axis("z")?];
    if !a.iter().any(|x| *x) {
        return Err(BindError::options(
            "axes must allow at least one of x, y and z",
        ));
    }
    Ok(a)
}

/// Fragments made ahead of time, in the object's frame, as depth-1 fragments of it.
///
/// The core has no public constructor of fragments from meshes yet (its `Lineage` is
/// crate-private), so each is a [`Fragment::whole`] marked as depth 1: its id and parent
/// stay [`shardkit::ROOT_ID`], which the world uses only to seed fractures that
/// pre-fractured fragments never undergo.
pub fn prefractured_fragments(solids: Vec<Solid>) -> Result<Vec<Fragment>, BindError> {
    solids
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            check_extent(s.mesh(), &format!("fragment {i}"))?;
            Ok(Fragment {
                depth: 1,
                ..Fragment::whole(s)
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;

    fn map(entries: &[(&str, Value)]) -> Value {
        Value::Map(
            entries
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
        )
    }

    fn n(x: f64) -> Value {
        Value::Number(x)
    }

    fn s(x: &str) -> Value {
        Value::String(x.into())
    }

    fn material_err(v: &Value) -> String {
        let e = material(v, None).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Options, "{e}");
        e.message
    }

    #[test]
    fn world_defaults_run_on_one_thread() {
        let o = world_options(&Value::Null).unwrap();
        assert!(!o.parallel);
        assert_eq!(o.budgets, Budgets::default());
        let o = world_options(&map(&[
            ("gravity", Value::List(vec![n(0.0), n(-1.0), n(0.0)])),
            ("dt", n(0.01)),
            ("seed", n(7.0)),
            (
                "budgets",
                map(&[
                    ("fracturesPerStep", n(1.0)),
                    ("maxFragments", n(50.0)),
                    ("removeAfterSleep", Value::Bool(false)),
                    ("lifetime", n(3.0)),
                    ("tiny", s("cull")),
                ]),
            ),
        ]))
        .unwrap();
        assert_eq!((o.gravity, o.dt, o.seed), ([0.0, -1.0, 0.0], 0.01, 7));
        assert_eq!(o.budgets.fractures_per_step, 1);
        assert_eq!(o.budgets.max_fragments, 50);
        assert_eq!(o.budgets.remove_after_sleep, None);
        assert_eq!(o.budgets.lifetime, Some(3.0));
        assert_eq!(o.budgets.tiny, TinyFragments::Cull);
    }

    #[test]
    fn bad_world_options_name_the_option() {
        let err = |v: Value| world_options(&v).unwrap_err().message;
        assert!(err(n(1.0)).contains("world options must be an object"));
        assert!(err(map(&[("dt", n(0.0))])).contains("dt must be more than 0"));
        assert!(err(map(&[("gravty", n(0.0))])).contains("unknown option \"gravty\""));
        assert!(err(map(&[(
            "gravity",
            Value::List(vec![n(1e9), n(0.0), n(0.0)])
        )]))
        .contains("gravity must lie within"));
        assert!(err(map(&[("budgets", map(&[("tiny", s("drop"))]))])).contains("\"drop\""));
        assert!(err(map(&[("budgets", map(&[("maxFragment", n(1.0))]))]))
            .contains("unknown option \"budgets.maxFragment\""));
        assert!(err(map(&[("budgets", map(&[("lifetime", n(0.0))]))])).contains("lifetime"));
    }

    #[test]
    fn materials_of_each_method() {
        let m = material(&Value::Null, None).unwrap();
        assert!(matches!(m.breakage, Breakage::Voronoi { pieces: 16, .. }));
        let m = material(
            &map(&[
                ("method", s("planar")),
                ("pieces", n(8.0)),
                ("radius", n(0.1)),
                (
                    "axes",
                    map(&[
                        ("x", Value::Bool(true)),
                        ("y", Value::Bool(false)),
                        ("z", Value::Bool(true)),
                    ]),
                ),
                ("strength", n(2000.0)),
                ("maxDepth", n(1.0)),
                ("minSize", n(0.05)),
                ("decals", map(&[("size", n(0.5)), ("maxPerObject", n(4.0))])),
            ]),
            None,
        )
        .unwrap();
        let Breakage::Planar {
            pieces,
            radius,
            axes,
        } = m.breakage
        else {
            panic!("not planar");
        };
        assert_eq!((pieces, radius, axes), (8, 0.1, [true, false, true]));
        assert_eq!(
            (m.strength, m.policy.max_depth, m.policy.min_size),
            (2000.0, 1, 0.05)
        );
        assert_eq!(
            m.decals,
            Some(DecalStyle {
                size: [0.5, 0.5],
                depth: 0.2,
                max_per_object: 4
            })
        );
        let m = material(
            &map(&[
                ("method", s("glass")),
                ("radius", n(0.6)),
                ("glass", map(&[("rays", n(10.0)), ("rings", n(3.0))])),
                ("collider", s("decomposition")),
            ]),
            None,
        )
        .unwrap();
        assert!(matches!(m.breakage, Breakage::Glass { radius, .. } if radius == 0.6));
        assert!(matches!(m.collider, ColliderKind::Decomposition(_)));
        let cube = Solid::new(shardkit::builtin::cube(1.0)).unwrap();
        let f = prefractured_fragments(vec![cube]).unwrap();
        assert_eq!(f[0].depth, 1);
        let m = material(&map(&[("method", s("prefractured"))]), Some(f)).unwrap();
        assert!(matches!(m.breakage, Breakage::Prefractured(ref f) if f.len() == 1));
    }

    #[test]
    fn bad_materials_name_the_option() {
        assert!(material_err(&n(3.0)).contains("material must be an object"));
        assert!(material_err(&map(&[("densty", n(1.0))])).contains("unknown option \"densty\""));
        assert!(material_err(&map(&[("density", n(0.0))])).contains("density must be more than 0"));
        assert!(material_err(&map(&[("strength", n(f64::NAN))])).contains("strength"));
        assert!(material_err(&map(&[("method", s("shatter"))])).contains("\"shatter\""));
        assert!(material_err(&map(&[("method", s("prefractured"))])).contains("addPrefractured"));
        assert!(material_err(&map(&[("pieces", n(0.0))])).contains("pieces must be an integer"));
        assert!(material_err(&map(&[("radius", n(0.0))])).contains("more than 0"));
        assert!(
            material_err(&map(&[("axes", map(&[("x", Value::Bool(true))]))]))
                .contains("applies to method \"planar\" only")
        );
        let no_axes = map(&[
            ("method", s("planar")),
            (
                "axes",
                map(&[
                    ("x", Value::Bool(false)),
                    ("y", Value::Bool(false)),
                    ("z", Value::Bool(false)),
                ]),
            ),
        ]);
        assert!(material_err(&no_axes).contains("at least one"));
        assert!(material_err(&map(&[("maxDepth", n(99.0))])).contains("maxDepth"));
        assert!(material_err(&map(&[("collider", s("sphere"))])).contains("\"sphere\""));
        assert!(material_err(&map(&[("decals", n(2.0))])).contains("decals must be true or"));
        assert!(material_err(&map(&[("decals", map(&[("sise", n(2.0))]))]))
            .contains("unknown option \"decals.sise\""));
        let e = material(
            &map(&[
                ("method", s("glass")),
                ("glass", map(&[("growth", n(-1.0))])),
            ]),
            None,
        )
        .unwrap_err();
        assert_eq!(e.kind, ErrorKind::Fracture);
        let cube = Solid::new(shardkit::builtin::cube(1.0)).unwrap();
        let f = prefractured_fragments(vec![cube]).unwrap();
        let e = material(&map(&[("method", s("planar"))]), Some(f.clone())).unwrap_err();
        assert!(e
            .message
            .contains("method must be \"prefractured\" or absent"));
        let e = material(&map(&[("pieces", n(3.0))]), Some(f)).unwrap_err();
        assert!(e.message.contains("pieces applies to"));
    }

    #[test]
    fn points_ids_and_quaternions_are_checked() {
        assert_eq!(point(&[1.0, 2.0, 3.0], "p").unwrap(), [1.0, 2.0, 3.0]);
        assert!(point(&[1.0, 2.0], "p")
            .unwrap_err()
            .message
            .contains("3 numbers, got 2"));
        assert!(point(&[1.0, f32::NAN, 3.0], "p")
            .unwrap_err()
            .message
            .contains("p[1] must be finite"));
        assert!(point(&[1e30, 0.0, 0.0], "p").is_err());
        assert!(quaternion(&[0.0; 4], "q")
            .unwrap_err()
            .message
            .contains("not zero"));
        assert_eq!(object_id(3.0).unwrap(), ObjectId(3));
        for bad in [0.0, -1.0, 1.5, f64::NAN, 1e300] {
            assert!(object_id(bad).is_err(), "{bad}");
        }
        assert!(motion("floating")
            .unwrap_err()
            .message
            .contains("\"floating\""));
        assert!(scalar(0.0, "radius", 0.0, 1.0, true).is_err());
        assert!(scalar(0.0, "force", 0.0, 1.0, false).is_ok());
        let far = shardkit::builtin::cube(1.0)
            .map_positions(|p| [p[0] * 1e6, p[1], p[2]])
            .unwrap();
        assert!(check_extent(&far, "the mesh")
            .unwrap_err()
            .message
            .contains("beyond"));
    }
}
