//! Bad files give a typed error naming the file, where in it, and what was wrong:
//! never a panic or a hang.

mod common;

use base64::Engine as _;
use serde_json::json;
use shardkit::{builtin, check_closed};
use shardkit_io::{read_scene, write_gltf, Group, Piece, ReadErrorKind, Scene};
use std::path::Path;

/// A one-node glTF with `positions` and `indices` (u16) in an embedded buffer.
fn gltf_doc(positions: &[[f32; 3]], indices: &[u16]) -> serde_json::Value {
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let pos_len = bin.len();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "thing"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos_len},
            {"buffer": 0, "byteOffset": pos_len, "byteLength": indices.len() * 2}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5123, "count": indices.len(), "type": "SCALAR"}
        ]
    })
}

const TETRA: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];
const TETRA_IDX: [u16; 12] = [0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2];

fn expect_error(path: &Path, want: &[&str]) {
    let err = read_scene(path).expect_err(&path.display().to_string());
    let msg = err.to_string();
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    for w in want {
        assert!(msg.contains(w), "{}: {msg:?} lacks {w:?}", path.display());
    }
}

#[test]
fn a_hand_made_gltf_reads_and_its_broken_variants_fail_clearly() {
    let dir = common::scratch_bad("bad-gltf");
    let good = dir.join("good.gltf");
    std::fs::write(&good, gltf_doc(&TETRA, &TETRA_IDX).to_string()).unwrap();
    let scene = read_scene(&good).unwrap();
    assert_eq!(scene.objects[0].name, "thing");
    check_closed(&scene.objects[0].mesh).unwrap();
    // No material: a plain default one.
    assert_eq!(scene.materials[0].name, "default");

    let mut bad_index = TETRA_IDX;
    bad_index[4] = 9;
    let nan = [[f32::NAN, 0.0, 0.0], TETRA[1], TETRA[2], TETRA[3]];
    let mut cases: Vec<(&str, serde_json::Value, Vec<&str>)> = vec![
        (
            "index.gltf",
            gltf_doc(&TETRA, &bad_index),
            vec![
                "mesh 0 primitive 0: accessor 1 (indices)",
                "index 9 at element 4",
                "4 vertices",
            ],
        ),
        (
            "nan.gltf",
            gltf_doc(&nan, &TETRA_IDX),
            vec!["mesh 0 primitive 0", "NaN"],
        ),
    ];
    let mut long = gltf_doc(&TETRA, &TETRA_IDX);
    long["accessors"][0]["count"] = json!(1000);
    cases.push((
        "count.gltf",
        long,
        vec!["accessor 0 (POSITION)", "run past buffer view 0"],
    ));
    let mut vec2 = gltf_doc(&TETRA, &TETRA_IDX);
    vec2["accessors"][0]["type"] = json!("VEC2");
    cases.push(("vec2.gltf", vec2, vec!["accessor 0 (POSITION)", "Vec2"]));
    let mut short = gltf_doc(&TETRA, &TETRA_IDX);
    short["buffers"][0]["byteLength"] = json!(4096);
    cases.push(("short.gltf", short, vec!["buffer 0", "declares 4096 bytes"]));
    let mut dangling = gltf_doc(&TETRA, &TETRA_IDX);
    dangling["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7);
    cases.push(("dangling.gltf", dangling, vec!["POSITION"]));
    let mut cycle = gltf_doc(&TETRA, &TETRA_IDX);
    cycle["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    cases.push(("cycle.gltf", cycle, vec![]));
    let mut lines = gltf_doc(&TETRA, &TETRA_IDX);
    lines["meshes"][0]["primitives"][0]["mode"] = json!(1);
    cases.push(("lines.gltf", lines, vec!["no faces"]));
    let mut external = gltf_doc(&TETRA, &TETRA_IDX);
    external["buffers"][0]["uri"] = json!("missing.bin");
    cases.push(("external.gltf", external, vec!["buffer 0", "missing.bin"]));
    for (name, doc, want) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, doc.to_string()).unwrap();
        expect_error(&path, want);
    }

    // JSON syntax errors name the line.
    let text = serde_json::to_string_pretty(&gltf_doc(&TETRA, &TETRA_IDX)).unwrap();
    let broken = text.replacen("\"scene\": 0,", "\"scene\": 0,,", 1);
    let line = 1 + broken[..broken.find(",,").unwrap()].matches('\n').count();
    let path = dir.join("syntax.gltf");
    std::fs::write(&path, broken).unwrap();
    expect_error(&path, &[&format!("line {line}:"), "not valid glTF JSON"]);
}

#[test]
fn truncated_and_garbled_glb_files_fail_clearly() {
    let dir = common::scratch_bad("bad-glb");
    let cube = builtin::cube(1.0);
    let good = dir.join("cube.glb");
    let piece = Piece {
        name: "c".into(),
        mesh: &cube,
        info: None,
        colliders: Vec::new(),
    };
    write_gltf(
        &good,
        &[Group {
            name: "g".into(),
            pieces: vec![piece],
            bonds: Vec::new(),
        }],
        &Scene::single("c", cube.clone()),
    )
    .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    for cut in [3, 12, 20, bytes.len() / 2, bytes.len() - 4] {
        let path = dir.join(format!("cut-{cut}.glb"));
        std::fs::write(&path, &bytes[..cut]).unwrap();
        expect_error(&path, &[]);
    }
    // A byte flipped in every position of the JSON chunk's first 200 bytes: an error or
    // a scene, never a panic.
    for k in 20..220.min(bytes.len()) {
        let mut b = bytes.clone();
        b[k] ^= 0x5a;
        let path = dir.join("flip.glb");
        std::fs::write(&path, &b).unwrap();
        let _ = read_scene(&path);
    }
    let empty = dir.join("empty.glb");
    std::fs::write(&empty, b"").unwrap();
    expect_error(&empty, &[]);
    let unknown = dir.join("mesh.xyz");
    std::fs::write(&unknown, b"hello").unwrap();
    let err = read_scene(&unknown).unwrap_err();
    assert!(matches!(err.kind(), ReadErrorKind::UnknownFormat), "{err}");
    // Sniffed by content when the extension is unknown.
    let renamed = dir.join("cube.bin3d");
    std::fs::copy(&good, &renamed).unwrap();
    assert_eq!(read_scene(&renamed).unwrap().objects.len(), 1);
}

#[test]
fn bad_ply_files_fail_clearly() {
    let dir = common::scratch_bad("bad-ply");
    let header = |v: usize, f: usize| {
        format!(
            "ply\nformat ascii 1.0\nelement vertex {v}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {f}\nproperty list uchar int vertex_indices\nend_header\n"
        )
    };
    let verts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "index.ply",
            header(4, 2) + verts + "3 0 2 1\n3 0 1 99\n",
            vec![
                "line 15 (face 1)",
                "refers to vertex 99, but there are only 4",
            ],
        ),
        (
            "negative.ply",
            header(4, 1) + verts + "3 0 -2 1\n",
            vec!["line 14 (face 0)", "vertex -2"],
        ),
        (
            "two.ply",
            header(4, 1) + verts + "2 0 1\n",
            vec!["face 0", "has 2 vertices"],
        ),
        (
            "garbage.ply",
            header(4, 1) + "0 0 0\n1 banana 0\n0 1 0\n0 0 1\n3 0 1 2\n",
            vec!["line 11", "not a valid PLY"],
        ),
        (
            "truncated.ply",
            header(4, 4) + verts + "3 0 2 1\n",
            vec!["truncated"],
        ),
        (
            "huge.ply",
            header(4_000_000_000_000, 1) + verts,
            vec!["header", "truncated"],
        ),
        (
            "nan.ply",
            header(4, 1) + "nan 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n",
            vec!["line 10", "not a valid PLY", "nan"],
        ),
        ("noface.ply", header(4, 0) + verts, vec!["no faces"]),
        (
            "notply.ply",
            "solid cube\nfacet\n".to_string(),
            vec!["not a valid PLY"],
        ),
    ];
    for (name, text, want) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let start = std::time::Instant::now();
        expect_error(&path, want);
        assert!(start.elapsed().as_secs() < 5, "{name} took too long");
    }
}

#[test]
fn obj_files_that_tobj_rejects_name_the_line() {
    let dir = common::scratch_bad("bad-obj-lines");
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: Vec<(&str, String, usize, &str)> = vec![
        (
            "v.obj",
            format!("{tri}v 1 banana 0\nf 1 2 3\n"),
            4,
            "position parse",
        ),
        (
            "f.obj",
            format!("# a triangle\n{tri}\nf 1 2 3\nf 1 x 3\n"),
            7,
            "face parse",
        ),
        (
            "f-slashes.obj",
            format!("{tri}vt 0 0\nvn 0 0 1\nf 1/1/1/1 2/1/1 3/1/1\n"),
            6,
            "face parse",
        ),
        ("vt.obj", format!("{tri}vt 0.5\nf 1 2 3\n"), 4, "texcoord"),
        ("vn.obj", format!("vn 0 0 one\n{tri}f 1 2 3\n"), 1, "normal"),
        ("w.obj", format!("{tri}v 0 0 1 0\nf 1 2 3\n"), 4, "by zero"),
        (
            "rgb.obj",
            format!("v 0 0 0 1 1\n{tri}f 1 2 3\n"),
            1,
            "color",
        ),
        (
            "usemtl.obj",
            format!("{tri}usemtl\nf 1 2 3\n"),
            4,
            "material",
        ),
        ("empty-f.obj", format!("{tri}f 1 2 3\nf\n"), 5, ""),
        // Colours on the first vertex only: the face's second corner has none.
        (
            "colors.obj",
            "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            4,
            "",
        ),
        // A face of object `a` refers to vertices that come after `a` ends.
        (
            "forward.obj",
            format!("o a\nf 1 2 3\no b\n{tri}f 1 2 3\n"),
            2,
            "",
        ),
    ];
    for (name, text, line, what) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let err = read_scene(&path).expect_err(name);
        let msg = err.to_string();
        assert!(
            matches!(err.kind(), ReadErrorKind::Parse { line: Some(l), .. } if l == line),
            "{name}: {msg}"
        );
        assert!(
            msg.contains(&format!("line {line}: not a valid OBJ file")),
            "{name}: {msg}"
        );
        assert!(msg.contains(what), "{name}: {msg}");
    }
}
