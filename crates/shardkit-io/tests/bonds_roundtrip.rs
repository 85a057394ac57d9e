//! Fragments and bonds → `write_gltf` → `read_fractured`: the bonds come back as
//! the same bits (see [`EXACT`]), the fragments with the triangles
//! written, and every malformed bond array fails with its typed error (never a panic).

mod common;

use common::pieces;
use serde_json::{json, Value};
use shardkit::{
    anchor_bonds, builtin, fracture, fragment_bonds, Anchor, Bond, BondOptions, Fragment, Mesh,
    Method, PlanarOptions, Plane, Sites, Solid, VoronoiOptions, WORLD,
};
use shardkit_io::{
    bonds_json, parse_bonds, read_fractured, read_gltf, write_gltf, BondsError, Fractured, Group,
    Piece, ReadErrorKind, Scene, BONDS_KEY,
};
use std::path::Path;

/// A piece without fragment record or colliders.
fn bare<'a>(name: &str, mesh: &'a Mesh) -> Piece<'a> {
    Piece {
        name: name.into(),
        mesh,
        info: None,
        colliders: Vec::new(),
    }
}

/// `cube(1)` broken by `method`.
fn broken_cube(method: &Method) -> Vec<Fragment> {
    fracture(&Solid::new(builtin::cube(1.0)).unwrap(), method).unwrap()
}

/// The fragments' bonds to each other and to the ground below `y = ground`.
fn bonds_of(frags: &[Fragment], ground: f64) -> Vec<Bond> {
    let meshes: Vec<&Mesh> = frags.iter().map(Fragment::mesh).collect();
    let plane = Plane::new([0.0, ground, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let mut bonds = fragment_bonds(&meshes, &BondOptions::default());
    bonds.extend(anchor_bonds(&meshes, &[Anchor::Below(plane)]));
    bonds
}

/// The numbers of `bond`: area, centroid, normal.
fn numbers(bond: &Bond) -> [f64; 7] {
    let (c, n) = (bond.centroid, bond.normal);
    [bond.area, c[0], c[1], c[2], n[0], n[1], n[2]]
}

/// How many units in the last place `a` and `b` (finite) are apart.
fn ulps64(a: f64, b: f64) -> u64 {
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 {
            i64::MIN - i
        } else {
            i
        }
    };
    key(a).abs_diff(key(b))
}

/// shardkit-io builds serde_json with `float_roundtrip`, so that numbers come back to
/// the bit (without it, its parser reads about 30% of random bit patterns up to 2 ulps
/// off); every bond number must come back exactly.
const EXACT: u64 = 0;

/// Checks that `back` holds `want`'s bonds: the same pieces, and numbers at most `ulps`
/// apart (0: the same bits, so that `-0.0` and `0.0` differ).
fn assert_bonds(back: &[Bond], want: &[Bond], ulps: u64, what: &str) {
    assert_eq!(back.len(), want.len(), "{what}");
    let (mut worst, mut differ) = (0, 0);
    for (i, (b, w)) in back.iter().zip(want).enumerate() {
        assert_eq!(b.fragments, w.fragments, "{what}: bond {i}");
        for (x, y) in numbers(b).into_iter().zip(numbers(w)) {
            let d = ulps64(x, y);
            worst = worst.max(d);
            differ += usize::from(d > 0);
        }
    }
    assert!(
        worst <= ulps,
        "{what}: {differ} of {} numbers differ, by up to {worst} ulps (more than {ulps})",
        7 * want.len()
    );
}

/// Where `write_gltf` and a reader put `p` of a piece whose centroid is `centroid`: the
/// vertex is stored relative to the node's `f32` translation, rounded to `f32`, and the
/// reader adds the translation back and rounds again.
fn through_node(p: [f32; 3], centroid: [f64; 3]) -> [f32; 3] {
    let t = centroid.map(|c| c as f32 as f64);
    [0, 1, 2].map(|k| (((p[k] as f64 - t[k]) as f32) as f64 + t[k]) as f32)
}

/// The triangles of `mesh` as corner positions (bits) and material, sorted: the reader
/// groups triangles by material, so only their set is kept.
fn triangle_set(mesh: &Mesh, place: impl Fn([f32; 3]) -> [f32; 3]) -> Vec<([[u32; 3]; 3], u32)> {
    let pos = mesh.positions();
    let mut out: Vec<_> = mesh
        .triangles()
        .iter()
        .zip(mesh.materials())
        .map(|(t, &m)| (t.map(|i| place(pos[i as usize]).map(f32::to_bits)), m))
        .collect();
    out.sort_unstable();
    out
}

/// Checks one group read back against what was written.
fn check_group(back: &Fractured, written: &Group, frags: &[Fragment]) {
    assert_eq!(back.name, written.name);
    let names: Vec<&str> = back.pieces.iter().map(|(n, _)| n.as_str()).collect();
    let want: Vec<&str> = written.pieces.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, want, "the pieces in node order");
    assert_bonds(&back.bonds, &written.bonds, EXACT, &back.name);
    for ((name, mesh), f) in back.pieces.iter().zip(frags) {
        let centroid = f.mass.centroid;
        assert_eq!(
            triangle_set(mesh, |p| p),
            triangle_set(f.mesh(), |p| through_node(p, centroid)),
            "{name}"
        );
        // Two roundings to f32, of `p - t` and of the sum: within one f32 epsilon of
        // `|p| + |t|` of the written position.
        for (a, b) in mesh.positions().iter().zip(f.mesh().positions()) {
            for k in 0..3 {
                let (p, t) = (b[k] as f64, centroid[k] as f32 as f64);
                let bound = f32::EPSILON as f64 * (p.abs() + t.abs());
                assert!((a[k] as f64 - p).abs() <= bound, "{name}: {a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn fragments_and_bonds_come_back_from_glb_and_gltf() {
    let dir = common::scratch("bonds-round-trip");
    let planar = broken_cube(&Method::Planar(PlanarOptions {
        pieces: 6,
        seed: 3,
        ..Default::default()
    }));
    let voronoi = broken_cube(&Method::Voronoi(VoronoiOptions {
        sites: Sites::Uniform { count: 5 },
        seed: 11,
        ..Default::default()
    }));
    let planar_bonds = bonds_of(&planar, -0.3);
    let voronoi_bonds = bonds_of(&voronoi, -0.45);
    for bonds in [&planar_bonds, &voronoi_bonds] {
        assert!(bonds.iter().any(|b| b.fragments[1] == WORLD), "an anchor");
        assert!(bonds.iter().any(|b| b.fragments[1] != WORLD), "a bond");
    }
    let groups = [
        Group {
            name: "planar".into(),
            pieces: pieces(&planar, true),
            bonds: planar_bonds,
        },
        Group {
            name: "voronoi".into(),
            pieces: pieces(&voronoi, false),
            bonds: voronoi_bonds,
        },
    ];
    let scene = Scene::single("cube", builtin::cube(1.0));
    for ext in ["glb", "gltf"] {
        let path = dir.join(format!("cube.{ext}"));
        write_gltf(&path, &groups, &scene).unwrap();
        let back = read_fractured(&path).unwrap();
        assert_eq!(back.len(), 2, "{ext}");
        check_group(&back[0], &groups[0], &planar);
        check_group(&back[1], &groups[1], &voronoi);
        // The same meshes as `read_gltf`'s objects (colliders skipped by both).
        let scene = read_gltf(&path).unwrap();
        let objects: Vec<(&str, &Mesh)> = scene
            .objects
            .iter()
            .map(|o| (o.name.as_str(), &o.mesh))
            .collect();
        let pieces: Vec<(&str, &Mesh)> = back
            .iter()
            .flat_map(|g| &g.pieces)
            .map(|(n, m)| (n.as_str(), m))
            .collect();
        assert_eq!(objects.len(), pieces.len());
        for ((a, ma), (b, mb)) in objects.iter().zip(&pieces) {
            // `read_gltf` makes the second group's names unique.
            assert!(a.starts_with(b), "{a} vs {b}");
            assert_eq!(ma.positions(), mb.positions());
            assert_eq!(ma.triangles(), mb.triangles());
            assert_eq!(ma.materials(), mb.materials());
        }
    }
}

#[test]
fn bond_numbers_survive_json_within_serde_jsons_precision() {
    // Awkward values, then random bit patterns (xorshift, seeded).
    let mut values = vec![
        0.0,
        -0.0,
        0.1 + 0.2,
        1.0 / 3.0,
        std::f64::consts::PI,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -f64::MAX,
        f64::EPSILON,
        1e-300,
        123456789.12345679,
        9007199254740993.0,
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    while values.len() < 30_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let x = f64::from_bits(state);
        if x.is_finite() {
            values.push(x);
        }
    }
    let mesh = builtin::cube(1.0);
    let bonds: Vec<Bond> = values
        .chunks_exact(7)
        .map(|c| Bond {
            fragments: [0, 1],
            area: c[0].abs(),
            centroid: [c[1], c[2], c[3]],
            normal: [c[4], c[5], c[6]],
        })
        .collect();
    let group = Group {
        name: "g".into(),
        pieces: vec![bare("a", &mesh), bare("b", &mesh)],
        bonds,
    };
    // Through text, as a file holds it.
    let text = serde_json::to_string(&bonds_json(&group)).unwrap();
    let value: Value = serde_json::from_str(&text).unwrap();
    let back = parse_bonds(&value, &["a", "b"]).unwrap();
    assert_bonds(&back, &group.bonds, EXACT, "random numbers");
}

#[test]
fn a_file_without_bonds_reads_with_no_bonds() {
    let dir = common::scratch("bonds-none");
    let frags = broken_cube(&Method::Planar(PlanarOptions {
        pieces: 3,
        ..Default::default()
    }));
    let group = Group {
        name: "cube".into(),
        pieces: pieces(&frags, false),
        bonds: Vec::new(),
    };
    let path = dir.join("cube.glb");
    write_gltf(
        &path,
        std::slice::from_ref(&group),
        &Scene::single("cube", builtin::cube(1.0)),
    )
    .unwrap();
    let back = read_fractured(&path).unwrap();
    assert_eq!(back.len(), 1);
    assert!(back[0].bonds.is_empty());
    check_group(&back[0], &group, &frags);
}

/// A `.gltf` of one group of two unit cubes (the second 1 along x) bonded, edited by
/// `edit`.
fn edited_gltf(path: &Path, edit: impl FnOnce(&mut Value)) {
    let a = builtin::cube(1.0);
    let b = a.map_positions(|p| [p[0] + 1.0, p[1], p[2]]).unwrap();
    let group = Group {
        name: "g".into(),
        pieces: vec![bare("a", &a), bare("b", &b)],
        bonds: vec![Bond {
            fragments: [0, 1],
            area: 1.0,
            centroid: [0.5, 0.0, 0.0],
            normal: [1.0, 0.0, 0.0],
        }],
    };
    write_gltf(path, &[group], &Scene::single("cube", a.clone())).unwrap();
    let mut doc: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    edit(&mut doc);
    std::fs::write(path, serde_json::to_vec(&doc).unwrap()).unwrap();
}

/// The index of the (only) group node of `doc`.
fn group_node(doc: &Value) -> usize {
    doc["scenes"][0]["nodes"][0].as_u64().unwrap() as usize
}

#[test]
fn pieces_come_back_in_the_group_frame_not_the_world() {
    let dir = common::scratch("bonds-frame");
    let path = dir.join("moved.gltf");
    edited_gltf(&path, |doc| {
        let g = group_node(doc);
        doc["nodes"][g]["translation"] = json!([10.0, 0.0, 0.0]);
    });
    let back = read_fractured(&path).unwrap();
    let world = read_gltf(&path).unwrap();
    for ((_, piece), object) in back[0].pieces.iter().zip(&world.objects) {
        for (p, q) in piece.positions().iter().zip(object.mesh.positions()) {
            assert_eq!([p[0] + 10.0, p[1], p[2]], *q);
        }
    }
    let (lo, hi) = back[0].pieces[0].1.bounds();
    assert_eq!((lo, hi), ([-0.5; 3], [0.5; 3]), "the first cube as written");
}

#[test]
fn a_file_without_a_group_is_an_error() {
    let dir = common::scratch_bad("bonds-no-group");
    let path = dir.join("flat.gltf");
    // The pieces become the scene's roots; the group node is left out of the scene.
    edited_gltf(&path, |doc| {
        let g = group_node(doc);
        doc["scenes"][0]["nodes"] = doc["nodes"][g]["children"].clone();
    });
    assert_eq!(read_gltf(&path).unwrap().objects.len(), 2);
    let e = read_fractured(&path).unwrap_err();
    assert!(matches!(e.kind(), ReadErrorKind::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("no group"), "{e}");
}

#[test]
fn bad_bonds_in_a_file_name_the_file_group_and_bond() {
    let dir = common::scratch_bad("bonds-bad-file");
    let cases: [(&str, Value, BondsError); 3] = [
        (
            "unknown",
            json!({"pieces": ["a", "c"], "area": 1.0, "centroid": [0, 0, 0], "normal": [1, 0, 0]}),
            BondsError::UnknownPiece {
                bond: 1,
                name: "c".into(),
            },
        ),
        (
            "nan",
            json!({"pieces": ["a", "world"], "area": null, "centroid": [0, 0, 0], "normal": [1, 0, 0]}),
            BondsError::NotFinite {
                bond: 1,
                field: "area".into(),
            },
        ),
        (
            "not-array",
            json!({"pieces": "a"}),
            BondsError::WrongType {
                bond: 1,
                field: "pieces".into(),
                expected: "an array",
            },
        ),
    ];
    for (name, bad, want) in cases {
        let path = dir.join(format!("{name}.gltf"));
        edited_gltf(&path, |doc| {
            let g = group_node(doc);
            doc["nodes"][g]["extras"][BONDS_KEY]
                .as_array_mut()
                .unwrap()
                .push(bad);
        });
        let e = read_fractured(&path).unwrap_err();
        match e.kind() {
            ReadErrorKind::Bonds { group, error } => {
                assert_eq!(group, "g");
                assert_eq!(*error, want, "{name}");
            }
            _ => panic!("{name}: {e}"),
        }
        let message = e.to_string();
        assert!(
            message.starts_with(&path.display().to_string()) && message.contains("bond 1"),
            "{message}"
        );
    }
    // A NaN written by `write_gltf` itself (as JSON's null) is refused on reading.
    let path = dir.join("nan-written.glb");
    let mesh = builtin::cube(1.0);
    let group = Group {
        name: "g".into(),
        pieces: vec![bare("a", &mesh)],
        bonds: vec![Bond {
            fragments: [0, WORLD],
            area: 1.0,
            centroid: [0.0, f64::NAN, 0.0],
            normal: [0.0, -1.0, 0.0],
        }],
    };
    write_gltf(&path, &[group], &Scene::single("cube", mesh.clone())).unwrap();
    let e = read_fractured(&path).unwrap_err();
    assert!(
        matches!(
            e.kind(),
            ReadErrorKind::Bonds { error: BondsError::NotFinite { bond: 0, field }, .. }
                if field == "centroid[1]"
        ),
        "{e}"
    );
}

/// A well-formed bond between `a` and `b`, as JSON.
fn bond(a: &str, b: &str) -> Value {
    json!({"pieces": [a, b], "area": 0.5, "centroid": [0.0, 1.0, 2.0], "normal": [0.0, 0.0, 1.0]})
}

/// [`bond`] with `key` set to `value`, or removed if `value` is `None`.
fn with(key: &str, value: Option<Value>) -> Value {
    let mut b = bond("a", "b");
    match value {
        Some(v) => b[key] = v,
        None => {
            b.as_object_mut().unwrap().remove(key);
        }
    }
    b
}

#[test]
fn every_malformed_bond_array_gives_its_error() {
    let names = ["a", "b", "c"];
    let ok = parse_bonds(&json!([bond("a", "b"), bond("c", "world")]), &names).unwrap();
    assert_eq!(ok[0].fragments, [0, 1]);
    assert_eq!(ok[1].fragments, [2, WORLD]);
    assert_eq!(ok[1].centroid, [0.0, 1.0, 2.0]);
    assert_eq!(parse_bonds(&json!([]), &names).unwrap(), Vec::new());
    let wrong_type = |field: &str, expected| BondsError::WrongType {
        bond: 1,
        field: field.into(),
        expected,
    };
    let wrong_length = |key, found| BondsError::WrongLength {
        bond: 1,
        key,
        expected: if key == "pieces" { 2 } else { 3 },
        found,
    };
    let missing = |key| BondsError::MissingKey { bond: 1, key };
    let not_finite = |field: &str| BondsError::NotFinite {
        bond: 1,
        field: field.into(),
    };
    let cases: Vec<(Value, BondsError)> = vec![
        (json!("bonds"), BondsError::NotAnArray),
        (json!({"pieces": ["a", "b"]}), BondsError::NotAnArray),
        (json!(3), BondsError::NotAnObject { bond: 1 }),
        (with("pieces", None), missing("pieces")),
        (with("area", None), missing("area")),
        (with("centroid", None), missing("centroid")),
        (with("normal", None), missing("normal")),
        (
            bond("a", "d"),
            BondsError::UnknownPiece {
                bond: 1,
                name: "d".into(),
            },
        ),
        (
            bond("b", "b"),
            BondsError::SelfBond {
                bond: 1,
                name: "b".into(),
            },
        ),
        (bond("world", "world"), BondsError::TwoWorlds { bond: 1 }),
        (bond("world", "a"), BondsError::WorldFirst { bond: 1 }),
        (with("area", Some(json!(null))), not_finite("area")),
        (
            with("area", Some(json!(-1e-9))),
            BondsError::NegativeArea {
                bond: 1,
                area: -1e-9,
            },
        ),
        (
            with("area", Some(json!("1"))),
            wrong_type("area", "a number"),
        ),
        (
            with("centroid", Some(json!([0, null, 0]))),
            not_finite("centroid[1]"),
        ),
        (
            with("normal", Some(json!([0, 0, null]))),
            not_finite("normal[2]"),
        ),
        (
            with("normal", Some(json!([0, 0, "z"]))),
            wrong_type("normal[2]", "a number"),
        ),
        (
            with("centroid", Some(json!({"x": 0}))),
            wrong_type("centroid", "an array"),
        ),
        (
            with("pieces", Some(json!(["a"]))),
            wrong_length("pieces", 1),
        ),
        (
            with("pieces", Some(json!(["a", "b", "c"]))),
            wrong_length("pieces", 3),
        ),
        (
            with("pieces", Some(json!(["a", 1]))),
            wrong_type("pieces[1]", "a string"),
        ),
        (
            with("centroid", Some(json!([0, 0]))),
            wrong_length("centroid", 2),
        ),
        (
            with("normal", Some(json!([0, 0, 1, 0]))),
            wrong_length("normal", 4),
        ),
    ];
    for (bad, want) in cases {
        // The bad bond second, after a good one; a bad top level as it is.
        let value = if want == BondsError::NotAnArray {
            bad.clone()
        } else {
            json!([bond("a", "b"), bad])
        };
        let got = parse_bonds(&value, &names).unwrap_err();
        assert_eq!(got, want, "{value}");
        assert_eq!(got.bond(), want.bond());
        let message = got.to_string();
        assert!(
            want.bond().is_none() || message.starts_with("bond 1: "),
            "{message}"
        );
    }
    // Names that several pieces have, "world" among them, cannot be resolved.
    let twice = ["a", "b", "a", "world"];
    for (a, b, name) in [("a", "b", "a"), ("b", "world", "world")] {
        assert_eq!(
            parse_bonds(&json!([bond(a, b)]), &twice),
            Err(BondsError::AmbiguousPiece {
                bond: 0,
                name: name.into(),
            })
        );
    }
    assert!(parse_bonds(&json!([bond("b", "world")]), &["a", "b"]).is_ok());
}

#[test]
fn a_sidecar_object_parses_against_its_piece_names() {
    // `shardkit fracture --bonds` writes OUT.bonds.json as {"objects": [{"name",
    // "pieces", "bonds"}]}, with `bonds` from `bonds_json`.
    let frags = broken_cube(&Method::Planar(PlanarOptions {
        pieces: 4,
        seed: 5,
        ..Default::default()
    }));
    let group = Group {
        name: "cube".into(),
        pieces: pieces(&frags, false),
        bonds: bonds_of(&frags, -0.4),
    };
    let sidecar = json!({"objects": [{
        "name": group.name,
        "pieces": group.pieces.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
        "bonds": bonds_json(&group),
    }]});
    let text = serde_json::to_string_pretty(&sidecar).unwrap();
    let sidecar: Value = serde_json::from_str(&text).unwrap();
    let object = &sidecar["objects"][0];
    let names: Vec<&str> = object["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let back = parse_bonds(&object["bonds"], &names).unwrap();
    assert_bonds(&back, &group.bonds, EXACT, "sidecar");
}
