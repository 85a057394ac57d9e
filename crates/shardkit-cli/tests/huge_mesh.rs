//! The corpus's largest entry (issue 7): a closed mesh of 10 million triangles (a torus),
//! made at test time as a GLB and a binary PLY in a temporary folder (180 and 190 MB, so
//! not committed), through the library (read, `Solid::new`, one planar cut into 2
//! fragments, checked), the PLY reader, and the CLI (`validate` and `fracture --pieces
//! 2`). Each stage's time and the peak memory are printed; memory must stay linear in the
//! input: the library's peak heap (a counting allocator) and the CLI's peak RSS (sampled
//! every 20 ms) at most 400 bytes per triangle (the mesh itself takes 24), the PLY
//! reader's at most 800.
//!
//! Ignored in the plain test run (about a minute on 2 cores, and 4 GB of memory at its
//! peak); `scripts/test-robustness.sh` runs it:
//! `cargo test --workspace --all-features --test huge_mesh -- --ignored --nocapture` (the
//! test profile of scripts/test.sh's build; `--release` works too).
//! `SHARDKIT_HUGE_TRIANGLES` sets another size (rounded to the torus grid).

use shardkit::{check_closed, check_degenerate, fracture_planar, volume, PlanarOptions, Solid};
use shardkit_io::read_scene;
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Most seconds one stage may take.
const TIME_LIMIT: Duration = Duration::from_secs(600);
/// Most bytes of memory per input triangle, at the peak.
const BYTES_PER_TRIANGLE: usize = 400;
/// The same for the PLY reader alone: the file's bytes (19 per triangle here) and the
/// mesh it builds; measured 50.
const PLY_BYTES_PER_TRIANGLE: usize = 120;

/// A torus of `u × v` quads: 2uv triangles, outward.
fn torus(u: usize, v: usize) -> (Vec<[f32; 3]>, Vec<u32>) {
    let (big, small) = (1.0f64, 0.35f64);
    let mut positions = Vec::with_capacity(u * v);
    for i in 0..u {
        let (sp, cp) = (std::f64::consts::TAU * i as f64 / u as f64).sin_cos();
        for j in 0..v {
            let (ss, cs) = (std::f64::consts::TAU * j as f64 / v as f64).sin_cos();
            let r = big + small * cs;
            positions.push([(r * cp) as f32, (small * ss) as f32, (-r * sp) as f32]);
        }
    }
    let at = |i: usize, j: usize| ((i % u) * v + (j % v)) as u32;
    let mut indices = Vec::with_capacity(6 * u * v);
    for i in 0..u {
        for j in 0..v {
            let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            indices.extend([q[0], q[1], q[2], q[0], q[2], q[3]]);
        }
    }
    (positions, indices)
}

/// Writes the mesh as a binary little-endian PLY.
fn write_ply(path: &Path, positions: &[[f32; 3]], indices: &[u32]) {
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    let t = indices.len() / 3;
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment issue 7: {t} triangles\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {t}\nproperty list uchar int vertex_indices\nend_header\n",
        positions.len()
    )
    .unwrap();
    for p in positions {
        for c in p {
            w.write_all(&c.to_le_bytes()).unwrap();
        }
    }
    for tri in indices.chunks_exact(3) {
        w.write_all(&[3u8]).unwrap();
        for &x in tri {
            w.write_all(&(x as i32).to_le_bytes()).unwrap();
        }
    }
    w.flush().unwrap();
}

/// Writes the mesh as a GLB: one primitive, f32 positions, u32 indices.
fn write_glb(path: &Path, positions: &[[f32; 3]], indices: &[u32]) {
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let (pos_len, idx_len) = (positions.len() * 12, indices.len() * 4);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"name":"torus"}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"buffers":[{{"byteLength":{}}}],"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}},{{"buffer":0,"byteOffset":{pos_len},"byteLength":{idx_len}}}],"accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":{lo:?},"max":{hi:?}}},{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}]}}"#,
        pos_len + idx_len,
        positions.len(),
        indices.len()
    );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let bin = pos_len + idx_len;
    let total = 12 + 8 + json.len() + 8 + bin;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap());
    for x in [
        0x4654_6c67u32,
        2,
        total as u32,
        json.len() as u32,
        0x4e4f_534a,
    ] {
        w.write_all(&x.to_le_bytes()).unwrap();
    }
    w.write_all(&json).unwrap();
    for x in [bin as u32, 0x004e_4942] {
        w.write_all(&x.to_le_bytes()).unwrap();
    }
    for p in positions {
        for c in p {
            w.write_all(&c.to_le_bytes()).unwrap();
        }
    }
    for x in indices {
        w.write_all(&x.to_le_bytes()).unwrap();
    }
    w.flush().unwrap();
}

/// Runs the CLI, sampling its peak RSS (VmHWM) every 20 ms: exit status, stderr, seconds,
/// peak KiB.
fn cli(args: &[&str]) -> (Option<i32>, String, f64, u64) {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status_path = format!("/proc/{}/status", child.id());
    let mut peak = 0u64;
    loop {
        if let Ok(s) = std::fs::read_to_string(&status_path) {
            if let Some(k) = s
                .lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|k| k.parse::<u64>().ok())
            {
                peak = peak.max(k);
            }
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            panic!("shardkit {args:?}: no exit within {TIME_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        start.elapsed().as_secs_f64(),
        peak,
    )
}

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    let s = start.elapsed();
    assert!(s < TIME_LIMIT, "{what} took {s:?}");
    eprintln!(
        "huge: {what:32} {:7.2} s   live heap {:7.1} MiB, peak so far {:7.1} MiB",
        s.as_secs_f64(),
        LIVE.load(Ordering::Relaxed) as f64 / (1 << 20) as f64,
        PEAK.load(Ordering::Relaxed) as f64 / (1 << 20) as f64
    );
    out
}

#[test]
#[ignore = "10 million triangles: run by scripts/test-robustness.sh (--ignored)"]
fn ten_million_triangles_through_the_library_and_the_cli() {
    let triangles: usize = std::env::var("SHARDKIT_HUGE_TRIANGLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    // u : v = 5 : 4, 2uv triangles.
    let v = ((triangles as f64 / 2.5).sqrt() as usize).max(3);
    let u = (triangles / (2 * v)).max(3);
    let n = 2 * u * v;
    let dir = std::env::temp_dir().join(format!("shardkit-huge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (glb, ply) = (dir.join("torus.glb"), dir.join("torus.ply"));
    timed(&format!("make and write {n} triangles"), || {
        let (positions, indices) = torus(u, v);
        write_glb(&glb, &positions, &indices);
        write_ply(&ply, &positions, &indices);
    });
    for f in [&glb, &ply] {
        eprintln!(
            "huge: {} is {} MB",
            f.display(),
            std::fs::metadata(f).unwrap().len() / 1_000_000
        );
    }

    // The library, from the GLB.
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let scene = timed("read_scene (GLB)", || read_scene(&glb).unwrap());
    let mesh = scene.objects.into_iter().next().unwrap().mesh;
    assert_eq!(mesh.triangle_count(), n);
    let solid = timed("Solid::new (closed, outward)", || Solid::new(mesh).unwrap());
    let options = PlanarOptions {
        pieces: 2,
        ..Default::default()
    };
    let frags = timed("fracture_planar, 2 pieces", || {
        fracture_planar(&solid, &options).unwrap()
    });
    timed("check the fragments", || {
        let mut total = 0.0;
        for f in &frags {
            check_closed(f.mesh()).unwrap();
            check_degenerate(f.mesh()).unwrap();
            total += f.mass.volume;
        }
        let v = volume(solid.mesh());
        assert!((total - v).abs() <= 1e-6 * v, "{total} vs {v}");
    });
    let peak = PEAK.load(Ordering::Relaxed) - base;
    drop(frags);
    drop(solid);
    eprintln!(
        "huge: library peak heap {:.1} MiB ({} bytes per triangle)",
        peak as f64 / (1 << 20) as f64,
        peak / n
    );
    assert!(
        peak <= BYTES_PER_TRIANGLE * n,
        "library peak heap {peak} bytes for {n} triangles"
    );

    // The PLY reader, alone. It used to keep every element as ply-rs-bw's map of named
    // properties, about 550 bytes per triangle at its peak; it now reads the body in one
    // pass into the mesh's arrays.
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let scene = timed("read_scene (PLY)", || read_scene(&ply).unwrap());
    assert_eq!(scene.objects[0].mesh.triangle_count(), n);
    drop(scene);
    let peak = PEAK.load(Ordering::Relaxed) - base;
    eprintln!(
        "huge: PLY reader peak heap {:.1} MiB ({} bytes per triangle)",
        peak as f64 / (1 << 20) as f64,
        peak / n
    );
    assert!(
        peak <= PLY_BYTES_PER_TRIANGLE * n,
        "PLY reader peak heap {peak} bytes"
    );

    // The CLI, on the GLB.
    let input = glb.to_str().unwrap();
    let out = dir.join("pieces.glb");
    for args in [
        vec!["validate", input],
        vec![
            "fracture",
            input,
            "-o",
            out.to_str().unwrap(),
            "--pieces",
            "2",
        ],
    ] {
        let (code, stderr, secs, kib) = cli(&args);
        eprintln!(
            "huge: shardkit {:28} {secs:7.2} s   peak RSS {:.1} MiB",
            args[0],
            kib as f64 / 1024.0
        );
        assert_eq!(code, Some(0), "shardkit {args:?}: {stderr}");
        assert!(
            (kib as usize) * 1024 <= BYTES_PER_TRIANGLE * n,
            "shardkit {}: peak RSS {kib} KiB for {n} triangles",
            args[0]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
