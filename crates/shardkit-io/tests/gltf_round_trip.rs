//! OBJ → fracture → GLB/glTF → our reader: every fragment comes back closed (point
//! identity rebuilt from the GLB's split vertices), with its volume, materials and UVs.

mod common;

use common::pieces;
use shardkit::{
    builtin, check_closed, check_degenerate, fracture, volume, Fragment, Method, PlanarOptions,
    Sites, Solid, VoronoiOptions, INSIDE_MATERIAL,
};
use shardkit_io::{read_obj, read_scene, write_gltf, write_obj, Group, Piece, Scene};
use std::path::Path;

/// Reads `path` back and checks it against `frags` object by object.
fn check_read_back(path: &Path, frags: &[Fragment], with_uvs: bool) {
    let back = read_scene(path).unwrap();
    assert_eq!(back.objects.len(), frags.len(), "{}", path.display());
    assert!(back.inside.is_some(), "the inside material is marked");
    for (o, f) in back.objects.iter().zip(frags) {
        check_closed(&o.mesh).unwrap_or_else(|e| panic!("{}: {e}", o.name));
        check_degenerate(&o.mesh).unwrap();
        Solid::new(o.mesh.clone()).unwrap();
        assert_eq!(o.mesh.triangle_count(), f.mesh().triangle_count());
        assert_eq!(o.mesh.point_count(), f.mesh().point_count(), "{}", o.name);
        let (v, want) = (volume(&o.mesh), f.mass.volume);
        assert!(
            (v - want).abs() <= 1e-6 * want.abs(),
            "{}: {v} vs {want}",
            o.name
        );
        assert_eq!(o.mesh.uvs().is_some(), with_uvs);
        assert!(o.mesh.normals().is_some());
        // The same material on every triangle as before (outer groups and caps).
        assert_eq!(o.mesh.materials().len(), f.mesh().materials().len());
        let mut a: Vec<u32> = o.mesh.materials().to_vec();
        let mut b: Vec<u32> = f.mesh().materials().to_vec();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "{}", o.name);
    }
}

#[test]
fn obj_to_glb_to_reader_keeps_fragments_closed_volumes_materials_and_uvs() {
    let dir = common::scratch("round-trip");
    // Through OBJ first, as an artist's file would come.
    let obj = dir.join("torus.obj");
    let torus = builtin::torus(1.0, 0.4, 48, 24);
    write_obj(
        &obj,
        &[("torus".into(), &torus)],
        &Scene::single("torus", torus.clone()),
    )
    .unwrap();
    let scene = read_obj(&obj).unwrap();
    assert_eq!(scene.objects.len(), 1);
    let solid = Solid::new(scene.objects[0].mesh.clone()).unwrap();
    assert!(solid.mesh().uvs().is_some());
    for (name, method) in [
        (
            "planar",
            Method::Planar(PlanarOptions {
                pieces: 40,
                seed: 5,
                ..Default::default()
            }),
        ),
        (
            "voronoi",
            Method::Voronoi(VoronoiOptions {
                sites: Sites::Uniform { count: 25 },
                seed: 3,
                ..Default::default()
            }),
        ),
    ] {
        let frags = fracture(&solid, &method).unwrap();
        assert!(frags
            .iter()
            .any(|f| f.mesh().materials().contains(&INSIDE_MATERIAL)));
        for ext in ["glb", "gltf"] {
            let path = dir.join(format!("torus-{name}.{ext}"));
            let group = Group {
                name: "torus".into(),
                pieces: pieces(&frags, ext == "glb"),
                bonds: Vec::new(),
            };
            let stats = write_gltf(&path, &[group], &scene).unwrap();
            assert_eq!(
                stats.nodes,
                1 + frags.len() * if ext == "glb" { 2 } else { 1 }
            );
            assert_eq!(stats.bytes, std::fs::metadata(&path).unwrap().len());
            // Colliders are collision-only nodes: the reader leaves them out.
            check_read_back(&path, &frags, true);
        }
    }
    // Only the outputs are left: no temporaries.
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .starts_with('.')));
}

#[test]
fn bunny_fragments_at_awkward_scales_read_back_closed() {
    let dir = common::scratch("scales");
    for scale in [1e-6f32, 1.0, 1e6] {
        let bunny = builtin::bunny()
            .map_positions(|p| p.map(|c| c * scale))
            .unwrap();
        let solid = Solid::new(bunny.clone()).unwrap();
        let frags = fracture(
            &solid,
            &Method::Planar(PlanarOptions {
                pieces: 30,
                seed: 11,
                ..Default::default()
            }),
        )
        .unwrap();
        let path = dir.join(format!("bunny-{scale:e}.glb"));
        let scene = Scene::single("bunny", bunny);
        write_gltf(
            &path,
            &[Group {
                name: "bunny".into(),
                pieces: pieces(&frags, false),
                bonds: Vec::new(),
            }],
            &scene,
        )
        .unwrap();
        check_read_back(&path, &frags, true);
    }
}

#[test]
fn node_transforms_are_applied_and_mirrors_flip_the_winding() {
    let dir = common::scratch("transforms");
    let cube = builtin::cube(1.0);
    let scene = Scene::single("cube", cube.clone());
    let path = dir.join("cube.gltf");
    let piece = Piece {
        name: "cube".into(),
        mesh: &cube,
        info: None,
        colliders: Vec::new(),
    };
    write_gltf(
        &path,
        &[Group {
            name: "g".into(),
            pieces: vec![piece],
            bonds: Vec::new(),
        }],
        &scene,
    )
    .unwrap();
    // Give the group node a mirroring scale and a quarter turn about z.
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let group = doc["scenes"][0]["nodes"][0].as_u64().unwrap() as usize;
    let h = std::f32::consts::FRAC_1_SQRT_2;
    doc["nodes"][group]["scale"] = serde_json::json!([-2.0, 1.0, 1.0]);
    doc["nodes"][group]["rotation"] = serde_json::json!([0.0, 0.0, h, h]);
    doc["nodes"][group]["translation"] = serde_json::json!([10.0, 0.0, 0.0]);
    let moved = dir.join("moved.gltf");
    std::fs::write(&moved, serde_json::to_vec(&doc).unwrap()).unwrap();
    let back = read_scene(&moved).unwrap();
    let m = &back.objects[0].mesh;
    check_closed(m).unwrap();
    // Scaled by 2 along one axis: twice the volume, still positive (outward).
    let v = volume(m);
    assert!((v - 2.0 * volume(&cube)).abs() < 1e-5, "{v}");
    let (lo, hi) = m.bounds();
    // x extent 2 (scaled) turned onto y; centred at x = 10.
    assert!((hi[1] - lo[1] - 2.0).abs() < 1e-5 && (hi[0] - lo[0] - 1.0).abs() < 1e-5);
    assert!(((hi[0] + lo[0]) * 0.5 - 10.0).abs() < 1e-5);
    // Normals follow the transform and stay unit length.
    for n in m.normals().unwrap() {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-5);
    }
}

#[test]
fn several_objects_and_materials_survive_obj_and_gltf() {
    let dir = common::scratch("objects");
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nd 0.5\n",
    )
    .unwrap();
    let mut text = String::from("mtllib m.mtl\n");
    // Two tetrahedra, the second in two materials, with vt on every corner.
    for (k, dx) in [(0, 0.0), (1, 3.0)] {
        text += &format!("o tet{k}\n");
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ] {
            text += &format!("v {} {} {}\n", p[0] + dx, p[1], p[2]);
        }
        text += "vt 0 0\nvt 1 0\nvt 0 1\n";
        let b = 4 * k + 1;
        let t = 3 * k + 1;
        text += &format!(
            "usemtl red\nf {}/{t} {}/{} {}/{}\nf {}/{t} {}/{} {}/{}\n",
            b,
            b + 2,
            t + 1,
            b + 1,
            t + 2,
            b,
            b + 1,
            t + 1,
            b + 3,
            t + 2
        );
        text += &format!(
            "usemtl {}\nf {}/{t} {}/{} {}/{}\nf {}/{t} {}/{} {}/{}\n",
            if k == 0 { "red" } else { "blue" },
            b + 1,
            b + 2,
            t + 1,
            b + 3,
            t + 2,
            b,
            b + 3,
            t + 1,
            b + 2,
            t + 2
        );
    }
    let obj = dir.join("two.obj");
    std::fs::write(&obj, text).unwrap();
    let scene = read_obj(&obj).unwrap();
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(scene.objects[0].name, "tet0");
    assert_eq!(scene.materials[0].name, "red");
    assert_eq!(scene.materials[1].base_color, [0.0, 0.0, 1.0, 0.5]);
    assert_eq!(scene.objects[1].mesh.materials(), &[0, 0, 1, 1]);
    for o in &scene.objects {
        check_closed(&o.mesh).unwrap();
        assert!(o.mesh.uvs().is_some());
    }
    let glb = dir.join("two.glb");
    let group = Group {
        name: "two".into(),
        pieces: scene
            .objects
            .iter()
            .map(|o| Piece {
                name: o.name.clone(),
                mesh: &o.mesh,
                info: None,
                colliders: Vec::new(),
            })
            .collect(),
        bonds: Vec::new(),
    };
    write_gltf(&glb, &[group], &scene).unwrap();
    let back = read_scene(&glb).unwrap();
    assert_eq!(
        back.objects
            .iter()
            .map(|o| o.name.as_str())
            .collect::<Vec<_>>(),
        ["tet0", "tet1"]
    );
    assert_eq!(back.objects[1].mesh.materials(), &[0, 0, 1, 1]);
    assert_eq!(back.materials[1].name, "blue");
    assert_eq!(back.materials[1].base_color, [0.0, 0.0, 1.0, 0.5]);
    for (a, b) in back.objects.iter().zip(&scene.objects) {
        check_closed(&a.mesh).unwrap();
        assert!((volume(&a.mesh) - volume(&b.mesh)).abs() < 1e-7);
        // UVs come back as written (v flipped to glTF's convention and back).
        let (ua, ub) = (a.mesh.uvs().unwrap(), b.mesh.uvs().unwrap());
        assert_eq!(ua.len(), ub.len());
        for (x, y) in ua.iter().zip(ub) {
            assert!(
                (x[0] - y[0]).abs() < 1e-6 && (x[1] - y[1]).abs() < 1e-6,
                "{ua:?} {ub:?}"
            );
        }
    }
}
