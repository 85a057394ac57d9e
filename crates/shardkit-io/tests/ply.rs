//! PLY in ASCII, binary little endian and binary big endian reads the same mesh, with any
//! scalar types and with properties and elements the reader skips; truncated, lying and
//! malformed bodies fail naming the element (and line). This test binary counts its
//! allocations (`Counting`) to bound what a lying header costs.

mod common;

use shardkit::{check_closed, volume};
use shardkit_io::{read_scene, ReadError, ReadErrorKind, Scene};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

fn cube() -> (Vec<[f32; 3]>, Vec<[u32; 4]>) {
    let p = (0..8)
        .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
        .collect();
    // Outward quads.
    let q = vec![
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    (p, q)
}

fn header(format: &str, with_normals: bool) -> String {
    let normals = if with_normals {
        "property float nx\nproperty float ny\nproperty float nz\n"
    } else {
        ""
    };
    format!(
        "ply\nformat {format} 1.0\ncomment made by a test\nelement vertex 8\nproperty double x\nproperty double y\n\
         property double z\n{normals}element face 6\nproperty list uchar uint vertex_indices\nend_header\n"
    )
}

#[test]
fn ascii_and_binary_ply_read_the_same_closed_cube() {
    let dir = common::scratch("ply");
    let (p, q) = cube();
    let mut ascii = header("ascii", true);
    for v in &p {
        ascii += &format!("{} {} {} 0 0 1\n", v[0], v[1], v[2]);
    }
    for f in &q {
        ascii += &format!("4 {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    let mut files = vec![("ascii.ply", ascii.into_bytes())];
    for (name, le) in [("le.ply", true), ("be.ply", false)] {
        let fmt = if le {
            "binary_little_endian"
        } else {
            "binary_big_endian"
        };
        let mut b = header(fmt, false).into_bytes();
        for v in &p {
            for c in v {
                let c = *c as f64;
                b.extend(if le { c.to_le_bytes() } else { c.to_be_bytes() });
            }
        }
        for f in &q {
            b.push(4);
            for &i in f {
                b.extend(if le { i.to_le_bytes() } else { i.to_be_bytes() });
            }
        }
        files.push((name, b));
    }
    let mut meshes = Vec::new();
    for (name, bytes) in &files {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let scene = read_scene(&path).unwrap();
        assert_eq!(scene.objects.len(), 1);
        assert_eq!(scene.objects[0].name, name.trim_end_matches(".ply"));
        let m = scene.objects[0].mesh.clone();
        assert_eq!(m.triangle_count(), 12, "{name}");
        check_closed(&m).unwrap();
        assert!((volume(&m) - 1.0).abs() < 1e-12, "{name}");
        assert_eq!(m.normals().is_some(), *name == "ascii.ply");
        meshes.push(m);
    }
    assert_eq!(meshes[1], meshes[2]);
    assert_eq!(meshes[0].positions(), meshes[1].positions());
    assert_eq!(meshes[0].triangles(), meshes[1].triangles());
    // A truncated binary file fails.
    let path = dir.join("cut.ply");
    std::fs::write(&path, &files[1].1[..files[1].1.len() - 7]).unwrap();
    let err = read_scene(&path).unwrap_err().to_string();
    assert!(err.contains("cut.ply"), "{err}");
}

#[test]
fn the_dirty_dragons_read_with_their_faults_intact() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes/dirty");
    if !dir.is_dir() {
        eprintln!("SKIP: {} absent", dir.display());
        return;
    }
    for (name, triangles) in [("dragon-res4.ply", 11102), ("dragon-res3.ply", 47794)] {
        let scene = read_scene(&dir.join(name)).unwrap();
        let m = &scene.objects[0].mesh;
        assert_eq!(m.triangle_count(), triangles, "{name}");
        // Non-manifold (duplicate faces): not closed as read.
        assert!(check_closed(m).is_err(), "{name}");
    }
}

/// A property of a generated PLY file: a scalar (type, name) or a list (count type,
/// item type, name).
enum Prop {
    S(&'static str, &'static str),
    L(&'static str, &'static str, &'static str),
}

/// An element of a generated PLY file: its name, properties and rows (one `Vec` of
/// values per property: a scalar's one value, or a list's items).
struct El {
    name: &'static str,
    props: Vec<Prop>,
    rows: Vec<Vec<Vec<f64>>>,
}

/// `v` as PLY type `ty` in binary, little endian if `le`.
fn put(b: &mut Vec<u8>, ty: &str, v: f64, le: bool) {
    macro_rules! e {
        ($t:ty) => {
            b.extend(if le {
                (v as $t).to_le_bytes().to_vec()
            } else {
                (v as $t).to_be_bytes().to_vec()
            })
        };
    }
    match ty {
        "char" | "int8" => e!(i8),
        "uchar" | "uint8" => e!(u8),
        "short" | "int16" => e!(i16),
        "ushort" | "uint16" => e!(u16),
        "int" | "int32" => e!(i32),
        "uint" | "uint32" => e!(u32),
        "float" | "float32" => e!(f32),
        "double" | "float64" => e!(f64),
        _ => panic!("no PLY type {ty}"),
    }
}

/// A PLY file of `els` in `format` (`ascii`, `binary_little_endian`, `binary_big_endian`).
fn ply(format: &str, els: &[El]) -> Vec<u8> {
    let mut h = format!("ply\nformat {format} 1.0\ncomment generated\nobj_info by tests/ply.rs\n");
    for e in els {
        h += &format!("element {} {}\n", e.name, e.rows.len());
        for p in &e.props {
            h += &match p {
                Prop::S(t, n) => format!("property {t} {n}\n"),
                Prop::L(c, t, n) => format!("property list {c} {t} {n}\n"),
            };
        }
    }
    h += "end_header\n";
    let mut b = h.into_bytes();
    let le = format == "binary_little_endian";
    for e in els {
        for row in &e.rows {
            let mut words = Vec::new();
            for (p, vals) in e.props.iter().zip(row) {
                match p {
                    Prop::S(_, _) if format == "ascii" => words.push(vals[0].to_string()),
                    Prop::S(t, _) => put(&mut b, t, vals[0], le),
                    Prop::L(_, _, _) if format == "ascii" => {
                        words.push(vals.len().to_string());
                        words.extend(vals.iter().map(|v| v.to_string()));
                    }
                    Prop::L(c, t, _) => {
                        put(&mut b, c, vals.len() as f64, le);
                        for &v in vals {
                            put(&mut b, t, v, le);
                        }
                    }
                }
            }
            if format == "ascii" {
                b.extend(words.join(" ").into_bytes());
                b.push(b'\n');
            }
        }
    }
    b
}

/// The unit cube with extra properties and elements around what the reader needs:
/// positions of type `pos`, normals, a face list of `count` and `item` types.
fn cube_elements(pos: &'static str, count: &'static str, item: &'static str) -> Vec<El> {
    let (p, q) = cube();
    let vertex = El {
        name: "vertex",
        props: vec![
            Prop::S("uchar", "red"),
            Prop::S(pos, "x"),
            Prop::S(pos, "y"),
            Prop::L("uchar", "float", "weights"),
            Prop::S(pos, "z"),
            Prop::S("float", "nx"),
            Prop::S("float", "ny"),
            Prop::S("float", "nz"),
            Prop::S("ushort", "green"),
            Prop::S("int8", "blue"),
        ],
        rows: p
            .iter()
            .enumerate()
            .map(|(i, v)| {
                vec![
                    vec![200.0],
                    vec![f64::from(v[0])],
                    vec![f64::from(v[1])],
                    vec![0.5; i % 3],
                    vec![f64::from(v[2])],
                    vec![0.0],
                    vec![0.0],
                    vec![1.0],
                    vec![65535.0],
                    vec![-128.0],
                ]
            })
            .collect(),
    };
    let edge = El {
        name: "edge",
        props: vec![Prop::S("int", "vertex1"), Prop::S("int32", "vertex2")],
        rows: vec![vec![vec![0.0], vec![1.0]], vec![vec![1.0], vec![3.0]]],
    };
    let face = El {
        name: "face",
        props: vec![
            Prop::S("char", "tag"),
            Prop::L(count, item, "vertex_indices"),
            Prop::L("uint", "double", "texcoord"),
            Prop::S("float64", "w"),
        ],
        rows: q
            .iter()
            .map(|f| {
                vec![
                    vec![-3.0],
                    f.iter().map(|&i| f64::from(i)).collect(),
                    vec![0.25; 8],
                    vec![1e300],
                ]
            })
            .collect(),
    };
    let material = El {
        name: "material",
        props: vec![Prop::L("ushort", "int8", "name"), Prop::S("uint8", "id")],
        rows: vec![vec![vec![104.0, 105.0], vec![7.0]]],
    };
    vec![vertex, edge, face, material]
}

fn read_bytes(dir: &std::path::Path, name: &str, bytes: &[u8]) -> Result<Scene, ReadError> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    read_scene(&path)
}

#[test]
fn every_scalar_type_reads_in_ascii_and_both_binary_byte_orders() {
    let dir = common::scratch("ply-types");
    let types = [
        "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64",
    ];
    let lists = [
        ("uchar", "int"),
        ("uint", "uint"),
        ("char", "uchar"),
        ("short", "ushort"),
        ("ushort", "short"),
        ("int", "int8"),
        ("uint8", "uint32"),
        ("int16", "int16"),
    ];
    let (p, _) = cube();
    for (k, pos) in types.into_iter().enumerate() {
        let (count, item) = lists[k % lists.len()];
        let els = cube_elements(pos, count, item);
        let mut first = None;
        for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let what = format!("{format} {pos} positions, list {count} {item}");
            let scene = read_bytes(&dir, &format!("cube-{k}.ply"), &ply(format, &els))
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            let m = scene.objects[0].mesh.clone();
            assert_eq!(m.triangle_count(), 12, "{what}");
            assert_eq!(m.positions(), &p[..], "{what}");
            check_closed(&m).unwrap();
            assert!((volume(&m) - 1.0).abs() < 1e-12, "{what}");
            assert_eq!(m.normals().map(|n| n[0]), Some([0.0, 0.0, 1.0]), "{what}");
            match &first {
                None => first = Some(m),
                Some(f) => assert_eq!(f, &m, "{what}"),
            }
        }
    }
}

#[test]
fn uvs_come_from_any_of_their_names_and_binary_nan_is_a_mesh_error() {
    let dir = common::scratch("ply-uvs");
    for (u, v) in [("u", "v"), ("s", "t"), ("texture_u", "texture_v")] {
        let mut els = cube_elements("float", "uchar", "int");
        els[0].props.push(Prop::S("double", u));
        els[0].props.push(Prop::S("float", v));
        for (i, row) in els[0].rows.iter_mut().enumerate() {
            row.extend([vec![i as f64 / 8.0], vec![0.5]]);
        }
        let scene = read_bytes(&dir, "uv.ply", &ply("binary_big_endian", &els)).unwrap();
        let uvs = scene.objects[0].mesh.uvs().expect(u).to_vec();
        assert_eq!(uvs[3], [3.0 / 8.0, 0.5], "{u} {v}");
    }
    let mut els = cube_elements("float", "uchar", "int");
    els[0].rows[2][1] = vec![f64::NAN];
    let err = read_bytes(&dir, "nan.ply", &ply("binary_little_endian", &els)).unwrap_err();
    assert!(matches!(err.kind(), ReadErrorKind::Mesh { .. }), "{err}");
}

#[test]
fn ascii_with_extra_elements_tabs_and_crlf_reads_and_places_its_errors() {
    let dir = common::scratch_bad("ply-ascii-extra");
    let els = cube_elements("float", "uchar", "int");
    let text = String::from_utf8(ply("ascii", &els)).unwrap();
    let crlf = text.replace('\n', "\r\n").replace(' ', " \t ");
    for (name, t) in [("plain.ply", &text), ("crlf.ply", &crlf)] {
        let scene = read_bytes(&dir, name, t.as_bytes()).unwrap();
        assert_eq!(scene.objects[0].mesh.triangle_count(), 12, "{name}");
    }
    // Lines: 4 of preamble, 11 of the vertex element, 3 of edge, 5 of face, 3 of
    // material, end_header: vertex 0 on line 28, the edges on 36 and 37, face 0 on 38.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[27 - 1], "end_header");
    let with = |line: usize, new: &str| {
        let mut l = lines.clone();
        l[line - 1] = new;
        l.join("\n") + "\n"
    };
    let face3 = "-3 4 2 6 7 8 8 0.25 0.25 0.25 0.25 0.25 0.25 0.25 0.25 1e300";
    let cases = [
        (
            with(41, face3),
            None,
            "line 41 (face 3)",
            "refers to vertex 8, but there are only 8",
        ),
        (
            with(36, "0 1.5"),
            Some(36),
            "",
            "edge 0: `1.5` is not a valid int",
        ),
        (
            with(37, "0 nan"),
            Some(37),
            "",
            "edge 1: `nan` is not a number",
        ),
        (
            with(38, "-3 9 0 1 2"),
            Some(38),
            "",
            "face 0: the line ends before",
        ),
        (
            with(44, "2 104 300 7"),
            Some(44),
            "",
            "`300` is not a valid char",
        ),
        (
            with(29, "200 1 0 1 0.5 0 0 0 1 65536 -128"),
            Some(29),
            "",
            "vertex 1: `65536` is not a valid ushort",
        ),
        (
            with(30, "200 0 1 0 0 0 0 1 5 -128 x"),
            Some(30),
            "",
            "`x` is not a number",
        ),
        (
            with(29, "200 1 0 1 0.5 0 0"),
            Some(29),
            "",
            "vertex 1: the line ends",
        ),
    ];
    for (k, (t, line, at, what)) in cases.iter().enumerate() {
        let err = read_bytes(&dir, &format!("bad-{k}.ply"), t.as_bytes()).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(what), "{k}: {msg}");
        match err.kind() {
            ReadErrorKind::Parse { line: l, .. } => assert_eq!(l, line, "{k}: {msg}"),
            ReadErrorKind::Invalid { at: a, .. } => assert_eq!(a, at, "{k}: {msg}"),
            _ => panic!("{k}: {msg}"),
        }
    }
}

#[test]
fn truncated_binary_bodies_fail_at_the_element_they_end_in() {
    let dir = common::scratch_bad("ply-truncated");
    for format in ["binary_little_endian", "binary_big_endian"] {
        let bytes = ply(format, &cube_elements("double", "uchar", "int"));
        let body = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap()
            + 11;
        for cut in body..bytes.len() {
            let err = read_bytes(&dir, "cut.ply", &bytes[..cut]).unwrap_err();
            let msg = err.to_string();
            assert!(
                msg.contains("cut.ply") && msg.contains("truncated"),
                "{cut}: {msg}"
            );
        }
        // The last byte of the last face's last property: the header's counts still fit.
        let err = read_bytes(&dir, "cut.ply", &bytes[..bytes.len() - 13]).unwrap_err();
        assert!(
            matches!(err.kind(), ReadErrorKind::Parse { line: None, .. }),
            "{err}"
        );
        assert!(
            err.to_string().contains("face 5: the file ends inside it"),
            "{err}"
        );
    }
}

#[test]
fn list_lengths_past_the_end_fail_without_reading_on() {
    let dir = common::scratch_bad("ply-list-past-end");
    let mut els = cube_elements("float", "uint", "int");
    els[2].rows[1][1] = vec![0.0; 3];
    let mut bytes = ply("binary_big_endian", &els);
    // Face 1's length (after its char tag) becomes 1e9.
    let body = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let vertex_bytes: usize = els[0]
        .rows
        .iter()
        .map(|r| 1 + 3 * 4 + 1 + 4 * r[3].len() + 12 + 2 + 1)
        .sum();
    let face0 = 1 + 4 + 16 + 4 + 64 + 8;
    let at = body + vertex_bytes + 16 + face0 + 1;
    assert_eq!(bytes[at..at + 4], 3u32.to_be_bytes());
    bytes[at..at + 4].copy_from_slice(&1_000_000_000u32.to_be_bytes());
    let err = read_bytes(&dir, "long.ply", &bytes).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("face 1: a list of 1000000000 ints runs past the end"),
        "{msg}"
    );
    // A skipped list too.
    let mut els = cube_elements("float", "uchar", "int");
    els[3].rows[0][0] = vec![1.0; 3];
    let mut bytes = ply("binary_little_endian", &els);
    let n = bytes.len();
    bytes[n - 1 - 2 - 3..n - 1 - 3].copy_from_slice(&60000u16.to_le_bytes());
    let msg = read_bytes(&dir, "long2.ply", &bytes)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("material 0: a list of 60000 chars runs past"),
        "{msg}"
    );
}

/// Counts the bytes allocated on each thread, for `a_lying_header_allocates_little`.
struct Counting;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

fn count_alloc(grow: usize, shrink: usize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get().saturating_sub(shrink).saturating_add(grow);
        live.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

// SAFETY: every call goes to `System`; the counting touches only const-initialised
// thread-locals without destructors, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            count_alloc(layout.size(), 0);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            count_alloc(layout.size(), 0);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        count_alloc(0, layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            count_alloc(new_size, layout.size());
        }
        p
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// The most bytes live on this thread at once during `f`, above those live before.
fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(before));
    let r = f();
    (r, PEAK.with(Cell::get) - before)
}

#[test]
fn a_lying_header_allocates_little() {
    let dir = common::scratch_bad("ply-lying");
    // A million faces claimed, of at least one byte each (their list lengths), and a
    // million zero bytes there: the counts pass the size check, and the first face (of
    // no vertices) fails.
    let faces = 1_000_000;
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n\
         property float y\nproperty float z\nelement face {faces}\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    b.resize(b.len() + 12 * 1000 + faces, 0);
    let path = dir.join("lying.ply");
    std::fs::write(&path, &b).unwrap();
    let (result, peak) = peak_during(|| read_scene(&path));
    let msg = result.unwrap_err().to_string();
    assert!(msg.contains("face 0: has 0 vertices"), "{msg}");
    // The file's bytes, and index buffers for the triangles that many bytes can hold.
    assert!(
        peak < 2 * b.len() + (1 << 16),
        "{peak} bytes allocated for a file of {}",
        b.len()
    );
    // And a whole mesh: about the file's bytes and the mesh's own.
    let els = cube_elements("double", "uchar", "int");
    let bytes = ply("binary_little_endian", &els);
    let (scene, peak) = peak_during(|| read_bytes(&dir, "cube.ply", &bytes));
    assert_eq!(scene.unwrap().objects[0].mesh.triangle_count(), 12);
    assert!(peak < 64 * 1024, "{peak}");
}

/// The big file of `generate_big_ply` and `read_big_ply`: `SHARDKIT_BIG_PLY`, else
/// `/tmp/shardkit-10m.ply`.
fn big_ply_path() -> std::path::PathBuf {
    std::env::var_os("SHARDKIT_BIG_PLY")
        .map(Into::into)
        .unwrap_or_else(|| "/tmp/shardkit-10m.ply".into())
}

/// Writes a closed UV sphere of 10 000 000 triangles as binary little-endian PLY, for
/// measuring the reader (`read_big_ply`): `cargo test -p shardkit-io --test ply --
/// --ignored generate_big_ply`.
#[test]
#[ignore = "writes a 190 MB file; run by hand to measure the PLY reader"]
fn generate_big_ply() {
    use std::io::Write as _;
    let (rings, segments) = (2001u32, 2500u32);
    let vertices = 2 + (rings - 1) * segments;
    let triangles = 2 * segments * (rings - 1);
    let path = big_ply_path();
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\nproperty float x\n\
         property float y\nproperty float z\nelement face {triangles}\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .unwrap();
    let mut put = |p: [f64; 3]| {
        for c in p {
            w.write_all(&(c as f32).to_le_bytes()).unwrap();
        }
    };
    put([0.0, 0.0, 1.0]);
    for r in 1..rings {
        let theta = std::f64::consts::PI * f64::from(r) / f64::from(rings);
        for s in 0..segments {
            let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
            put([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
        }
    }
    put([0.0, 0.0, -1.0]);
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let south = vertices - 1;
    let mut tri = |a: u32, b: u32, c: u32| {
        w.write_all(&[3]).unwrap();
        for i in [a, b, c] {
            w.write_all(&i.to_le_bytes()).unwrap();
        }
    };
    for s in 0..segments {
        tri(0, ring(1, s), ring(1, s + 1));
        tri(south, ring(rings - 1, s + 1), ring(rings - 1, s));
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b) = (ring(r, s), ring(r, s + 1));
            let (c, d) = (ring(r + 1, s), ring(r + 1, s + 1));
            tri(a, c, d);
            tri(a, d, b);
        }
    }
    w.flush().unwrap();
}

/// Reads the file of `generate_big_ply` and prints how long it took (run under
/// `/usr/bin/time -v` for the peak memory).
#[test]
#[ignore = "needs the file of generate_big_ply"]
fn read_big_ply() {
    let path = big_ply_path();
    let start = std::time::Instant::now();
    let scene = read_scene(&path).unwrap();
    let m = &scene.objects[0].mesh;
    println!(
        "{}: {} triangles, {} vertices in {:.2} s",
        path.display(),
        m.triangle_count(),
        m.positions().len(),
        start.elapsed().as_secs_f64()
    );
    assert_eq!(m.triangle_count(), 10_000_000);
}
