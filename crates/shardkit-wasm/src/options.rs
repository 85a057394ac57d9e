//! Fracture options, in three-pinata's vocabulary, into a [`shardkit::Method`]; a
//! solid's options (`{ weld }`) into [`shardkit::SolidOptions`].
//!
//! The names follow three-pinata's `FractureOptions` where it has one (`fractureMethod`,
//! `fragmentCount`, `seed`, `fracturePlanes`, `textureScale`, `textureOffset`,
//! `voronoiOptions`), so that its users can switch with the same options object. The
//! defaults that need the mesh (a radius of half its largest extent, the glass pattern at
//! its centre of mass) are those of the `shardkit` command line.

use crate::error::BindError;
use crate::value::Value;
use shardkit::{
    mass_properties, CapOptions, CutPoint, GlassOptions, GlassPattern, Mesh, Method, Normals,
    PatternOptions, PlanarOptions, Sites, SolidOptions, VoronoiOptions, Weld,
};

/// The most fragments (or Voronoi sites) one call may ask for.
pub const MAX_FRAGMENTS: usize = 10_000;

/// Largest integer a JS number holds exactly (`Number.MAX_SAFE_INTEGER`).
pub(crate) const MAX_SAFE_INTEGER: f64 = 9_007_199_254_740_991.0;

const TOP_KEYS: &[&str] = &[
    "fractureMethod",
    "fragmentCount",
    "seed",
    "impactPoint",
    "impactRadius",
    "fracturePlanes",
    "falloff",
    "seedPoints",
    "voronoiOptions",
    "glassOptions",
    "textureScale",
    "textureOffset",
    "maxAttempts",
];

/// The options of a solid, read when it is made (`new Solid(mesh, options)`,
/// `prepare(geometry, options)`, and the one-call `fracture`, which takes them beside the
/// fracture options).
pub const SOLID_KEYS: &[&str] = &["weld"];

/// three-pinata's `VoronoiOptions`. `useApproximation` and `approximationNeighborCount`
/// are accepted and have no effect (shardkit's cells are exact); the projection keys
/// only matter in the 2.5D mode, which is refused.
const VORONOI_KEYS: &[&str] = &[
    "mode",
    "seedPoints",
    "impactPoint",
    "impactRadius",
    "falloff",
    "useApproximation",
    "approximationNeighborCount",
    "projectionAxis",
    "projectionNormal",
];

const GLASS_KEYS: &[&str] = &[
    "rays",
    "rings",
    "growth",
    "jitter",
    "rotation",
    "paneNormal",
];

/// The fracture method and its options that `options` describe for `mesh`. `Null`
/// (`undefined` in JS) gives every default: 50 Voronoi fragments, seed 0.
///
/// # Errors
/// [`crate::ErrorKind::Options`] naming the option: unknown, of the wrong type, out of
/// range, or given twice (at the top and in `voronoiOptions`).
pub fn method(options: &Value, mesh: &Mesh) -> Result<Method, BindError> {
    if !matches!(options, Value::Null | Value::Map(_)) {
        return Err(BindError::options(format!(
            "options must be an object, not {}",
            options.type_name()
        )));
    }
    if let Some(k) = options.keys().find(|k| SOLID_KEYS.contains(k)) {
        return Err(BindError::options(format!(
            "{k} is an option of the solid, which is welded once when it is made: pass it to \
             prepare(geometry, {{ {k} }}) or new Solid(mesh, {{ {k} }}), or to the one-call \
             fracture(geometry, options)"
        )));
    }
    check_keys(options, TOP_KEYS, "")?;
    let voronoi = section(options, "voronoiOptions", VORONOI_KEYS)?;
    let glass = section(options, "glassOptions", GLASS_KEYS)?;

    let method = match options.get("fractureMethod") {
        None => "voronoi".to_string(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => return Err(wrong_type("fractureMethod", "a string", v)),
    };
    let count = integer(options, "fragmentCount", 1, MAX_FRAGMENTS as u64)?.unwrap_or(50) as usize;
    let seed = integer(options, "seed", 0, MAX_SAFE_INTEGER as u64)?.unwrap_or(0);
    let caps = caps(options)?;
    let impact = either(options, voronoi, "impactPoint", point3)?;
    let radius = either(options, voronoi, "impactRadius", positive)?;
    let falloff = either(options, voronoi, "falloff", |v, k| {
        let x = number(v, k)?;
        if x >= 0.0 && x.is_finite() {
            Ok(x)
        } else {
            Err(BindError::options(format!(
                "{k} must be 0 or more and finite, got {x}"
            )))
        }
    })?;
    let seed_points = either(options, voronoi, "seedPoints", points3)?;
    let (lo, hi) = mesh.bounds();
    let size = (0..3)
        .map(|k| hi[k] as f64 - lo[k] as f64)
        .fold(0.0, f64::max);

    match method.as_str() {
        "planar" | "simple" => {
            let point = match (impact, radius) {
                (Some(point), Some(radius)) => CutPoint::NearImpact { point, radius },
                (Some(point), None) => CutPoint::Impact(point),
                (None, None) => CutPoint::Centre,
                (None, Some(_)) => {
                    return Err(BindError::options("impactRadius needs impactPoint"));
                }
            };
            let normals = match options.get("fracturePlanes") {
                None => Normals::Random,
                Some(v) => planes(v)?,
            };
            let max_attempts = integer(options, "maxAttempts", 1, 1000)?.unwrap_or(8) as u32;
            Ok(Method::Planar(PlanarOptions {
                pieces: count,
                seed,
                point,
                normals,
                caps,
                max_attempts,
                parallel: false,
            }))
        }
        "voronoi" => {
            if let Some(v) = voronoi {
                match v.get("mode") {
                    None => {}
                    Some(Value::String(m)) if m == "3D" => {}
                    Some(m) => {
                        return Err(BindError::options(format!(
                            "voronoiOptions.mode must be \"3D\" (for thin objects use \
                             fractureMethod \"glass\"), got {}",
                            describe(m)
                        )))
                    }
                }
            }
            let sites = match (seed_points, impact) {
                (Some(points), _) => Sites::Given(points),
                (None, Some(point)) => Sites::Radial {
                    count,
                    point,
                    radius: radius.unwrap_or(0.5 * size),
                    falloff: falloff.unwrap_or(1.0),
                },
                (None, None) if radius.is_some() => {
                    return Err(BindError::options("impactRadius needs impactPoint"));
                }
                (None, None) => Sites::Uniform { count },
            };
            Ok(Method::Voronoi(VoronoiOptions {
                sites,
                seed,
                caps,
                parallel: false,
            }))
        }
        "glass" => {
            let mut pattern = PatternOptions {
                seed,
                ..PatternOptions::with_sites(count)
            };
            if let Some(g) = glass {
                let limit = 4096;
                if let Some(rays) = integer(g, "rays", 1, limit)? {
                    pattern.rays = rays as u32;
                }
                if let Some(rings) = integer(g, "rings", 1, limit)? {
                    pattern.rings = rings as u32;
                }
                if let Some(v) = g.get("growth") {
                    pattern.growth = number(v, "glassOptions.growth")?;
                }
                if let Some(v) = g.get("jitter") {
                    pattern.jitter = number(v, "glassOptions.jitter")?;
                }
            }
            let pattern = GlassPattern::radial(&pattern)?;
            let rotation = match glass.and_then(|g| g.get("rotation")) {
                Some(v) => finite(v, "glassOptions.rotation")?,
                None => 0.0,
            };
            let normal = match glass.and_then(|g| g.get("paneNormal")) {
                Some(v) => Some(point3(v, "glassOptions.paneNormal")?),
                None => None,
            };
            let impact = impact.unwrap_or_else(|| mass_properties(mesh).centroid);
            Ok(Method::Glass(
                pattern,
                GlassOptions {
                    impact,
                    radius: radius.unwrap_or(0.5 * size),
                    rotation,
                    normal,
                    caps,
                    parallel: false,
                },
            ))
        }
        other => Err(BindError::options(format!(
            "fractureMethod must be \"planar\" (or \"simple\"), \"voronoi\" or \"glass\", got \"{other}\""
        ))),
    }
}

/// A solid's options: `weld` (see [`weld`]); `Null` (`undefined`) gives the defaults.
///
/// # Errors
/// [`crate::ErrorKind::Options`]: not an object, an unknown key, or a bad `weld`.
pub fn solid_options(options: &Value) -> Result<SolidOptions, BindError> {
    if !matches!(options, Value::Null | Value::Map(_)) {
        return Err(BindError::options(format!(
            "the solid's options must be an object, not {}",
            options.type_name()
        )));
    }
    check_keys(options, SOLID_KEYS, "")?;
    Ok(SolidOptions {
        weld: weld(options.get("weld"))?,
    })
}

/// The `weld` option: absent or `true` welds with the core's default tolerance
/// ([`Weld::Auto`]), `false` not at all ([`Weld::Off`]: the mesh must be a solid as it
/// is), a number of 0 or more within that absolute distance per coordinate
/// ([`Weld::Within`]; 0 joins only equal positions, `-0` and `+0` among them).
///
/// # Errors
/// [`crate::ErrorKind::Options`]: another type, or a number that is negative, NaN,
/// infinite or beyond `f32`'s range.
pub fn weld(v: Option<&Value>) -> Result<Weld, BindError> {
    match v {
        None | Some(Value::Bool(true)) => Ok(Weld::Auto),
        Some(Value::Bool(false)) => Ok(Weld::Off),
        Some(Value::Number(x)) => {
            let t = *x as f32;
            if *x >= 0.0 && t.is_finite() {
                Ok(Weld::Within(t))
            } else {
                Err(BindError::options(format!(
                    "weld must be a finite tolerance of 0 or more (or true, or false), got {x}"
                )))
            }
        }
        Some(other) => Err(wrong_type(
            "weld",
            "true, false or a tolerance (a number of 0 or more)",
            other,
        )),
    }
}

/// The options of the one-call `fracture`: the solid's ([`SOLID_KEYS`]) apart from the
/// fracture's (everything else, for [`method`]).
///
/// # Errors
/// As [`solid_options`].
pub fn split_solid_options(options: &Value) -> Result<(SolidOptions, Value), BindError> {
    let Value::Map(entries) = options else {
        return Ok((SolidOptions::default(), options.clone()));
    };
    let (solid, rest): (Vec<_>, Vec<_>) = entries
        .iter()
        .cloned()
        .partition(|(k, _)| SOLID_KEYS.contains(&k.as_str()));
    Ok((solid_options(&Value::Map(solid))?, Value::Map(rest)))
}

/// The inside faces' UV mapping: `textureScale` (a number, or `{x, y}` with `x == y`) and
/// `textureOffset` (`[u, v]` or `{x, y}`).
fn caps(options: &Value) -> Result<CapOptions, BindError> {
    let mut caps = CapOptions::default();
    if let Some(v) = options.get("textureScale") {
        let s = match v {
            Value::Number(_) => positive(v, "textureScale")?,
            _ => {
                let [x, y] = point2(v, "textureScale")?;
                if x != y {
                    return Err(BindError::options(format!(
                        "textureScale must be uniform (shardkit scales the inside UVs by one \
                         factor), got x = {x}, y = {y}"
                    )));
                }
                positive(&Value::Number(x), "textureScale")?
            }
        };
        caps.uv_scale = s as f32;
    }
    if let Some(v) = options.get("textureOffset") {
        let [u, w] = point2(v, "textureOffset")?;
        caps.uv_offset = [u as f32, w as f32];
    }
    Ok(caps)
}

/// three-pinata's `fracturePlanes: { x, y, z }` (all three booleans) as plane normals.
fn planes(v: &Value) -> Result<Normals, BindError> {
    let axis = |k: &str| match v.get(k) {
        Some(Value::Bool(b)) => Ok(*b),
        _ => Err(BindError::options(format!(
            "fracturePlanes must be {{ x, y, z }} with three booleans, got {}",
            describe(v)
        ))),
    };
    let (x, y, z) = (axis("x")?, axis("y")?, axis("z")?);
    if !(x || y || z) {
        return Err(BindError::options(
            "fracturePlanes must allow at least one of x, y and z",
        ));
    }
    Ok(Normals::Axes { x, y, z })
}

/// Refuses the keys of `options` that are not in `known` (`prefix` names the section).
pub(crate) fn check_keys(options: &Value, known: &[&str], prefix: &str) -> Result<(), BindError> {
    match options.keys().find(|k| !known.contains(k)) {
        Some(k) => Err(BindError::options(format!(
            "unknown option \"{prefix}{k}\" (known: {})",
            known.join(", ")
        ))),
        None => Ok(()),
    }
}

/// The nested options object `key`, its keys checked.
pub(crate) fn section<'a>(
    options: &'a Value,
    key: &str,
    known: &[&str],
) -> Result<Option<&'a Value>, BindError> {
    match options.get(key) {
        None => Ok(None),
        Some(v @ Value::Map(_)) => {
            check_keys(v, known, &format!("{key}."))?;
            Ok(Some(v))
        }
        Some(v) => Err(wrong_type(key, "an object", v)),
    }
}

/// An option that may stand at the top or in `voronoiOptions`, but not in both.
fn either<T>(
    top: &Value,
    voronoi: Option<&Value>,
    key: &str,
    parse: impl Fn(&Value, &str) -> Result<T, BindError>,
) -> Result<Option<T>, BindError> {
    let nested = voronoi.and_then(|v| v.get(key));
    match (top.get(key), nested) {
        (Some(_), Some(_)) => Err(BindError::options(format!(
            "{key} is given both at the top and in voronoiOptions"
        ))),
        (Some(v), None) => parse(v, key).map(Some),
        (None, Some(v)) => parse(v, &format!("voronoiOptions.{key}")).map(Some),
        (None, None) => Ok(None),
    }
}

pub(crate) fn describe(v: &Value) -> String {
    match v {
        Value::Number(x) => format!("{x}"),
        Value::String(s) => format!("\"{s}\""),
        Value::Bool(b) => format!("{b}"),
        other => other.type_name().to_string(),
    }
}

pub(crate) fn wrong_type(key: &str, expected: &str, found: &Value) -> BindError {
    BindError::options(format!(
        "{key} must be {expected}, got {}",
        found.type_name()
    ))
}

pub(crate) fn number(v: &Value, key: &str) -> Result<f64, BindError> {
    match v {
        Value::Number(x) => Ok(*x),
        other => Err(wrong_type(key, "a number", other)),
    }
}

pub(crate) fn finite(v: &Value, key: &str) -> Result<f64, BindError> {
    let x = number(v, key)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(BindError::options(format!("{key} must be finite, got {x}")))
    }
}

pub(crate) fn positive(v: &Value, key: &str) -> Result<f64, BindError> {
    let x = number(v, key)?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(BindError::options(format!(
            "{key} must be positive and finite, got {x}"
        )))
    }
}

/// The integer option `key` of `map`, in `min..=max`.
pub(crate) fn integer(
    map: &Value,
    key: &str,
    min: u64,
    max: u64,
) -> Result<Option<u64>, BindError> {
    let Some(v) = map.get(key) else {
        return Ok(None);
    };
    let x = number(v, key)?;
    if x.fract() == 0.0 && x >= min as f64 && x <= max as f64 {
        Ok(Some(x as u64))
    } else {
        Err(BindError::options(format!(
            "{key} must be an integer from {min} to {max}, got {x}"
        )))
    }
}

/// The finite coordinates of a point: `[a, b, …]` or `{ x, y, … }`.
pub(crate) fn coordinates<const N: usize>(v: &Value, key: &str) -> Result<[f64; N], BindError> {
    const NAMES: [&str; 3] = ["x", "y", "z"];
    let bad = || {
        BindError::options(format!(
            "{key} must be {N} finite numbers, as [{}] or {{ {} }}",
            NAMES[..N].join(", "),
            NAMES[..N].join(", ")
        ))
    };
    let mut out = [0.0; N];
    for (k, c) in out.iter_mut().enumerate() {
        let item = match v {
            Value::List(items) if items.len() == N => &items[k],
            Value::Map(_) => v.get(NAMES[k]).ok_or_else(bad)?,
            _ => return Err(bad()),
        };
        *c = match item {
            Value::Number(x) if x.is_finite() => *x,
            _ => return Err(bad()),
        };
    }
    Ok(out)
}

pub(crate) fn point3(v: &Value, key: &str) -> Result<[f64; 3], BindError> {
    coordinates::<3>(v, key)
}

pub(crate) fn point2(v: &Value, key: &str) -> Result<[f64; 2], BindError> {
    coordinates::<2>(v, key)
}

/// Voronoi sites: a flat list of numbers (x, y, z, x, y, z, …) or a list of points.
fn points3(v: &Value, key: &str) -> Result<Vec<[f64; 3]>, BindError> {
    let Value::List(items) = v else {
        return Err(wrong_type(key, "an array", v));
    };
    let flat = items.iter().all(|i| matches!(i, Value::Number(_)));
    let points: Vec<[f64; 3]> = if flat {
        if items.len() % 3 != 0 {
            return Err(BindError::options(format!(
                "{key} holds {} numbers, not a multiple of 3",
                items.len()
            )));
        }
        items
            .chunks_exact(3)
            .map(|c| point3(&Value::List(c.to_vec()), key))
            .collect::<Result<_, _>>()?
    } else {
        items
            .iter()
            .map(|p| point3(p, key))
            .collect::<Result<_, _>>()?
    };
    if points.is_empty() || points.len() > MAX_FRAGMENTS {
        return Err(BindError::options(format!(
            "{key} must hold 1 to {MAX_FRAGMENTS} points, got {}",
            points.len()
        )));
    }
    Ok(points)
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

    fn s(x: &str) -> Value {
        Value::String(x.into())
    }

    fn n(x: f64) -> Value {
        Value::Number(x)
    }

    fn list(xs: &[f64]) -> Value {
        Value::List(xs.iter().map(|&x| n(x)).collect())
    }

    fn cube() -> Mesh {
        shardkit::builtin::cube(2.0)
    }

    fn err(options: &Value) -> String {
        let e = method(options, &cube()).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Options, "{e}");
        e.message
    }

    #[test]
    fn defaults_are_three_pinatas() {
        let Method::Voronoi(o) = method(&Value::Null, &cube()).unwrap() else {
            panic!("not voronoi");
        };
        assert_eq!(o.sites, Sites::Uniform { count: 50 });
        assert_eq!(o.seed, 0);
        assert!(!o.parallel);
    }

    #[test]
    fn planar_with_impact_and_planes() {
        let options = map(&[
            ("fractureMethod", s("simple")),
            ("fragmentCount", n(12.0)),
            ("seed", n(9.0)),
            (
                "impactPoint",
                map(&[("x", n(0.1)), ("y", n(0.2)), ("z", n(0.3))]),
            ),
            ("impactRadius", n(0.25)),
            (
                "fracturePlanes",
                map(&[
                    ("x", Value::Bool(true)),
                    ("y", Value::Bool(false)),
                    ("z", Value::Bool(true)),
                ]),
            ),
            ("textureScale", map(&[("x", n(2.0)), ("y", n(2.0))])),
            ("textureOffset", list(&[0.5, 0.25])),
        ]);
        let Method::Planar(o) = method(&options, &cube()).unwrap() else {
            panic!("not planar");
        };
        assert_eq!((o.pieces, o.seed), (12, 9));
        assert_eq!(
            o.point,
            CutPoint::NearImpact {
                point: [0.1, 0.2, 0.3],
                radius: 0.25
            }
        );
        assert_eq!(
            o.normals,
            Normals::Axes {
                x: true,
                y: false,
                z: true
            }
        );
        assert_eq!(o.caps.uv_scale, 2.0);
        assert_eq!(o.caps.uv_offset, [0.5, 0.25]);
        assert_eq!(o.caps.material, shardkit::INSIDE_MATERIAL);
    }

    #[test]
    fn voronoi_radial_defaults_to_half_the_size() {
        let options = map(&[
            ("fractureMethod", s("voronoi")),
            ("fragmentCount", n(7.0)),
            (
                "voronoiOptions",
                map(&[("mode", s("3D")), ("impactPoint", list(&[0.0, 0.5, 0.0]))]),
            ),
        ]);
        let Method::Voronoi(o) = method(&options, &cube()).unwrap() else {
            panic!("not voronoi");
        };
        assert_eq!(
            o.sites,
            Sites::Radial {
                count: 7,
                point: [0.0, 0.5, 0.0],
                radius: 1.0,
                falloff: 1.0
            }
        );
    }

    #[test]
    fn seed_points_flat_or_as_points() {
        let flat = map(&[("seedPoints", list(&[0.0, 0.0, 0.0, 0.5, 0.5, 0.5]))]);
        let points = map(&[(
            "voronoiOptions",
            map(&[(
                "seedPoints",
                Value::List(vec![list(&[0.0, 0.0, 0.0]), list(&[0.5, 0.5, 0.5])]),
            )]),
        )]);
        for o in [flat, points] {
            let Method::Voronoi(v) = method(&o, &cube()).unwrap() else {
                panic!("not voronoi");
            };
            assert_eq!(v.sites, Sites::Given(vec![[0.0; 3], [0.5; 3]]));
        }
        assert!(err(&map(&[("seedPoints", list(&[0.0, 1.0]))])).contains("multiple of 3"));
    }

    #[test]
    fn glass_defaults_to_the_centre_of_mass() {
        let options = map(&[
            ("fractureMethod", s("glass")),
            ("fragmentCount", n(30.0)),
            (
                "glassOptions",
                map(&[("rays", n(8.0)), ("rotation", n(0.5))]),
            ),
        ]);
        let Method::Glass(pattern, o) = method(&options, &cube()).unwrap() else {
            panic!("not glass");
        };
        assert!(pattern.points().len() > 8);
        assert_eq!(o.radius, 1.0);
        assert_eq!(o.rotation, 0.5);
        assert!(o.impact.iter().all(|c| c.abs() < 1e-9), "{:?}", o.impact);
    }

    #[test]
    fn bad_options_name_the_option() {
        assert!(err(&n(3.0)).contains("options must be an object"));
        assert!(
            err(&map(&[("fragmentcount", n(3.0))])).contains("unknown option \"fragmentcount\"")
        );
        assert!(
            err(&map(&[("fragmentCount", n(0.0))])).contains("fragmentCount must be an integer")
        );
        assert!(err(&map(&[("fragmentCount", n(2.5))])).contains("fragmentCount"));
        assert!(err(&map(&[("fragmentCount", n(1e9))])).contains("10000"));
        assert!(err(&map(&[("fragmentCount", s("8"))])).contains("must be a number, got a string"));
        assert!(err(&map(&[("seed", n(-1.0))])).contains("seed"));
        assert!(err(&map(&[("fractureMethod", s("shatter"))])).contains("\"shatter\""));
        assert!(err(&map(&[("impactPoint", list(&[0.0, f64::NAN, 0.0]))])).contains("impactPoint"));
        assert!(err(&map(&[("impactPoint", list(&[0.0, 0.0]))])).contains("3 finite numbers"));
        assert!(err(&map(&[("impactRadius", n(1.0))])).contains("needs impactPoint"));
        assert!(err(&map(&[("impactRadius", n(-1.0))])).contains("positive"));
        let twice = map(&[
            ("impactPoint", list(&[0.0; 3])),
            ("voronoiOptions", map(&[("impactPoint", list(&[0.0; 3]))])),
        ]);
        assert!(err(&twice).contains("both"));
        let mode = map(&[("voronoiOptions", map(&[("mode", s("2.5D"))]))]);
        assert!(err(&mode).contains("\"2.5D\""));
        let planes = map(&[
            ("fractureMethod", s("planar")),
            ("fracturePlanes", map(&[("x", Value::Bool(false))])),
        ]);
        assert!(err(&planes).contains("three booleans"));
        let none = map(&[
            ("fractureMethod", s("planar")),
            (
                "fracturePlanes",
                map(&[
                    ("x", Value::Bool(false)),
                    ("y", Value::Bool(false)),
                    ("z", Value::Bool(false)),
                ]),
            ),
        ]);
        assert!(err(&none).contains("at least one"));
        let scale = map(&[("textureScale", list(&[1.0, 2.0]))]);
        assert!(err(&scale).contains("uniform"));
        let nested = map(&[("glassOptions", map(&[("ray", n(3.0))]))]);
        assert!(err(&nested).contains("\"glassOptions.ray\""));
    }

    #[test]
    fn weld_is_true_false_or_a_tolerance() {
        assert_eq!(weld(None).unwrap(), Weld::Auto);
        assert_eq!(weld(Some(&Value::Bool(true))).unwrap(), Weld::Auto);
        assert_eq!(weld(Some(&Value::Bool(false))).unwrap(), Weld::Off);
        assert_eq!(weld(Some(&n(0.0))).unwrap(), Weld::Within(0.0));
        assert_eq!(weld(Some(&n(1e-3))).unwrap(), Weld::Within(1e-3));
        let options = solid_options(&map(&[("weld", n(0.5))])).unwrap();
        assert_eq!(options.weld, Weld::Within(0.5));
        assert_eq!(
            solid_options(&Value::Null).unwrap(),
            SolidOptions::default()
        );
        assert_eq!(
            solid_options(&map(&[("weld", Value::Null)])).unwrap().weld,
            Weld::Auto
        );
    }

    #[test]
    fn bad_weld_values_name_the_option() {
        let bad = |v: Value| {
            let e = solid_options(&map(&[("weld", v)])).unwrap_err();
            assert_eq!(e.kind, ErrorKind::Options, "{e}");
            e.message
        };
        assert_eq!(
            bad(n(-1.0)),
            "weld must be a finite tolerance of 0 or more (or true, or false), got -1"
        );
        assert!(bad(n(f64::NAN)).ends_with("got NaN"));
        assert!(bad(n(f64::INFINITY)).ends_with("got inf"));
        assert!(bad(n(1e300)).contains("finite tolerance"));
        assert_eq!(
            bad(s("auto")),
            "weld must be true, false or a tolerance (a number of 0 or more), got a string"
        );
        assert!(bad(list(&[0.0])).ends_with("got an array"));
        let e = solid_options(&map(&[("wield", n(0.0))])).unwrap_err();
        assert!(
            e.message.contains("unknown option \"wield\" (known: weld)"),
            "{e}"
        );
        let e = solid_options(&n(1.0)).unwrap_err();
        assert!(e.message.contains("must be an object"), "{e}");
    }

    #[test]
    fn weld_belongs_to_the_solid_not_to_its_fracture() {
        let e = err(&map(&[("weld", Value::Bool(false))]));
        assert!(e.starts_with("weld is an option of the solid"), "{e}");
        assert!(e.contains("prepare(geometry, { weld })"), "{e}");
        let (solid, rest) =
            split_solid_options(&map(&[("weld", n(0.25)), ("fractureMethod", s("planar"))]))
                .unwrap();
        assert_eq!(solid.weld, Weld::Within(0.25));
        assert_eq!(rest, map(&[("fractureMethod", s("planar"))]));
        assert!(matches!(method(&rest, &cube()), Ok(Method::Planar(_))));
        let (solid, rest) = split_solid_options(&Value::Null).unwrap();
        assert_eq!((solid, rest), (SolidOptions::default(), Value::Null));
        assert!(split_solid_options(&map(&[("weld", n(-2.0))])).is_err());
    }

    #[test]
    fn null_values_count_as_absent() {
        let options = map(&[("seed", Value::Null), ("impactPoint", Value::Null)]);
        assert!(matches!(method(&options, &cube()), Ok(Method::Voronoi(_))));
    }

    #[test]
    fn glass_pattern_errors_are_fracture_errors() {
        let options = map(&[
            ("fractureMethod", s("glass")),
            ("glassOptions", map(&[("growth", n(-1.0))])),
        ]);
        let e = method(&options, &cube()).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Fracture);
        assert!(e.message.contains("growth"), "{e}");
    }
}
