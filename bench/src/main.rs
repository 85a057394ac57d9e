//! `thesis-table`: reproduces the results of the thesis (section 6) on the four Stanford
//! Bunny sizes — fracture time, total vertices and total triangles for 1 to 400
//! fragments — with shardkit, and in the same run with the peers that run here
//! (three-pinata under Node, manifold3d under Python; see `bench/peers`), printing the
//! ratio. It does so for planar fracture (the thesis's method; three-pinata's `simple`,
//! manifold3d's plane splits) and for 3D Voronoi fracture (three-pinata's `voronoi`;
//! manifold3d has none). It writes the tables as Markdown beside the thesis's counts, and
//! the thesis's Figure 6.2 (time against pieces, one line per size) as SVG, once per
//! method: `figure-6-2.svg` (planar) and `figure-6-2-voronoi.svg`.
//!
//! Each shardkit case runs in a child process of its own, so that its peak resident
//! memory is its own: the working memory of a fracture (peak, less the memory after
//! loading, less the output meshes) is reported against the output's size.
//!
//! ```sh
//! cargo run --release -p shardkit-bench -- [--meshes DIR] [--sizes reduced,small,medium,large]
//!     [--pieces 1,10,50,100,200,400] [--methods planar,voronoi] [--repeat 5] [--peers]
//!     [--peer-timeout-s 60] [--out DIR]
//! ```
//!
//! A Voronoi case's time includes drawing its random sites inside the mesh (an exact
//! point-in-mesh test per draw), as the fracture call does it; that step is also timed on
//! its own, once, and shown as "sites ms". A peer case is limited to `--peer-timeout-s`
//! (loading and all its repeats together); one that ran out shows "timeout".

use serde_json::{json, Value};
use shardkit::{
    fracture_planar, fracture_voronoi, voronoi_sites, FractureError, Fragment, Mesh, PlanarOptions,
    Sites, Solid, VoronoiOptions,
};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

const SIZES: [(&str, &str); 4] = [
    ("reduced", "Reduced"),
    ("small", "Small"),
    ("medium", "Medium"),
    ("large", "Large"),
];
const PIECES: [usize; 6] = [1, 10, 50, 100, 200, 400];
/// The methods, in the order their tables are written: (name, table title).
const METHODS: [(&str, &str); 2] = [
    ("planar", "Planar fracture of the thesis bunnies"),
    ("voronoi", "3D Voronoi fracture of the thesis bunnies"),
];
/// The thesis's total vertices over all fragments (section 6), by size and pieces.
const THESIS_VERTICES: [[u64; 6]; 4] = [
    [22_688, 31_723, 54_926, 67_694, 108_478, 163_241],
    [20_569, 37_607, 69_218, 98_404, 158_111, 236_891],
    [40_552, 65_535, 105_768, 150_476, 223_624, 346_164],
    [158_505, 196_506, 265_881, 347_452, 458_298, 646_530],
];
/// The thesis's total triangles; `*` marks cells the summary flags as copying slips.
const THESIS_TRIANGLES: [[&str; 6]; 4] = [
    ["8,754", "13,870", "26,962", "34,036", "56,886", "87,458"],
    ["35,032", "44,724", "62,610", "79,058", "112,738", "156,962"],
    [
        "70,064", "84,284", "107,118", "132,434", "473,784*", "242,874",
    ],
    [
        "280,256", "301,928", "341,524", "387,736", "458,298*", "646,530*",
    ],
];

struct Args {
    meshes: PathBuf,
    sizes: Vec<String>,
    pieces: Vec<usize>,
    methods: Vec<String>,
    repeat: usize,
    peers: bool,
    peer_timeout_s: u64,
    out: PathBuf,
    /// In a child process: the mesh, the pieces and the method of its one case.
    child: Option<(PathBuf, usize, String)>,
}

/// Results by (method, mesh size, pieces).
type Results = BTreeMap<(String, String, usize), Value>;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        meshes: repo_root().join("../shared/meshes"),
        sizes: SIZES.iter().map(|s| s.0.to_string()).collect(),
        pieces: PIECES.to_vec(),
        methods: METHODS.iter().map(|m| m.0.to_string()).collect(),
        repeat: 5,
        peers: false,
        peer_timeout_s: 60,
        out: repo_root().join("target/thesis-table"),
        child: None,
    };
    let mut it = std::env::args().skip(1);
    let mut child_mesh = None;
    let mut child_pieces = None;
    let mut child_method = None;
    while let Some(k) = it.next() {
        let mut val = || it.next().ok_or_else(|| format!("{k} needs a value"));
        match k.as_str() {
            "--meshes" => a.meshes = PathBuf::from(val()?),
            "--sizes" => a.sizes = val()?.split(',').map(str::to_string).collect(),
            "--pieces" => {
                a.pieces = val()?
                    .split(',')
                    .map(|x| x.parse().map_err(|e| format!("--pieces {x}: {e}")))
                    .collect::<Result<_, _>>()?
            }
            "--methods" => a.methods = val()?.split(',').map(str::to_string).collect(),
            "--repeat" => a.repeat = val()?.parse().map_err(|e| format!("--repeat: {e}"))?,
            "--peers" => a.peers = true,
            "--peer-timeout-s" => {
                a.peer_timeout_s = val()?
                    .parse()
                    .map_err(|e| format!("--peer-timeout-s: {e}"))?
            }
            "--out" => a.out = PathBuf::from(val()?),
            "--child-mesh" => child_mesh = Some(PathBuf::from(val()?)),
            "--child-pieces" => child_pieces = Some(val()?.parse().map_err(|e| format!("{e}"))?),
            "--child-method" => child_method = Some(val()?),
            "--bench" => {} // passed by `cargo bench`
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if let Some(m) = a
        .methods
        .iter()
        .find(|m| !METHODS.iter().any(|k| k.0 == m.as_str()))
    {
        return Err(format!("--methods {m}: planar or voronoi"));
    }
    if a.methods.is_empty() {
        return Err("--methods is empty".into());
    }
    if let (Some(m), Some(p)) = (child_mesh, child_pieces) {
        let method = child_method.unwrap_or_else(|| "planar".into());
        if !METHODS.iter().any(|k| k.0 == method) {
            return Err(format!("--child-method {method}: planar or voronoi"));
        }
        a.child = Some((m, p, method));
    }
    if a.repeat == 0 {
        return Err("--repeat must be at least 1".into());
    }
    if a.peer_timeout_s == 0 {
        return Err("--peer-timeout-s must be at least 1".into());
    }
    Ok(a)
}

use shardkit_bench::load_obj as load;

/// A value from /proc/self/status in KiB (Linux), or 0 elsewhere.
fn status_kib(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn mesh_bytes(m: &Mesh) -> u64 {
    let v = m.vertex_count() as u64;
    let mut b = v * (12 + 4) + m.triangle_count() as u64 * (12 + 4);
    if m.normals().is_some() {
        b += v * 12;
    }
    if m.uvs().is_some() {
        b += v * 8;
    }
    b
}

/// One case, in this (child) process: prints one JSON line.
/// The global allocator, counting the bytes in use and their peak, so that a fracture's
/// heap (its output and its working memory) is measured exactly rather than read from
/// the process's resident size, whose high-water mark the mesh's loading sets.
struct Counting;

static HEAP_NOW: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
static HEAP_PEAK: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        use std::sync::atomic::Ordering::Relaxed;
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { std::alloc::System.alloc(layout) };
        if !p.is_null() {
            let now = HEAP_NOW.fetch_add(layout.size(), Relaxed) + layout.size();
            HEAP_PEAK.fetch_max(now, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.dealloc(ptr, layout) };
        HEAP_NOW.fetch_sub(layout.size(), std::sync::atomic::Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn run_case(mesh_path: &Path, pieces: usize, method: &str, repeat: usize) -> Result<(), String> {
    // Checked once, as at asset load; the frame that breaks it only fractures.
    let solid =
        Solid::new(load(mesh_path)?).map_err(|e| format!("{}: {e}", mesh_path.display()))?;
    // One core, as the thesis's targets are stated.
    let planar = PlanarOptions {
        pieces,
        seed: 1,
        parallel: false,
        ..Default::default()
    };
    let sites = Sites::Uniform { count: pieces };
    let voronoi = VoronoiOptions {
        sites: sites.clone(),
        seed: 1,
        parallel: false,
        ..Default::default()
    };
    let fracture_with = |parallel: bool| -> Result<Vec<Fragment>, FractureError> {
        if method == "voronoi" {
            fracture_voronoi(
                &solid,
                &VoronoiOptions {
                    parallel,
                    ..voronoi.clone()
                },
            )
        } else {
            fracture_planar(&solid, &PlanarOptions { parallel, ..planar })
        }
    };
    let fracture = || fracture_with(false);
    let before = status_kib("VmRSS:");
    use std::sync::atomic::Ordering::Relaxed;
    let heap_before = HEAP_NOW.load(Relaxed);
    HEAP_PEAK.store(heap_before, Relaxed);
    let t = Instant::now();
    let frags = fracture().map_err(|e| e.to_string())?;
    let first = t.elapsed().as_secs_f64() * 1e3;
    let peak = status_kib("VmHWM:");
    let heap_peak = HEAP_PEAK.load(Relaxed) - heap_before;
    let heap_output = HEAP_NOW.load(Relaxed).saturating_sub(heap_before);
    let out_bytes: u64 = frags.iter().map(|f| mesh_bytes(f.mesh())).sum();
    let mut times = vec![first];
    for _ in 1..repeat {
        let t = Instant::now();
        let f = fracture().map_err(|e| e.to_string())?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(f);
    }
    times.sort_by(f64::total_cmp);
    // The same with the `parallel` option (a round's pieces on several threads).
    let mut parallel_times = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let t = Instant::now();
        let f = fracture_with(true).map_err(|e| e.to_string())?;
        parallel_times.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(f);
    }
    parallel_times.sort_by(f64::total_cmp);
    let copy_ms = copy_time_ms(out_bytes as usize);
    // Working memory: the heap's peak during the fracture beyond what its output holds.
    let working_kib = (heap_peak.saturating_sub(heap_output) / 1024) as u64;
    let mut line = json!({
        "peer": "shardkit",
        "method": method,
        "pieces": pieces,
        "median_ms": times[times.len() / 2],
        "min_ms": times[0],
        "parallel_median_ms": parallel_times[parallel_times.len() / 2],
        "threads": std::thread::available_parallelism().map_or(1, |n| n.get()),
        "copy_ms": copy_ms,
        "fragments": frags.len(),
        "vertices": frags.iter().map(|f| f.mesh().vertex_count()).sum::<usize>(),
        "positions": frags.iter().map(|f| f.mesh().point_count()).sum::<usize>(),
        "triangles": frags.iter().map(|f| f.mesh().triangle_count()).sum::<usize>(),
        "volume": frags.iter().map(|f| f.mass.volume).sum::<f64>(),
        "max_rss_kb": peak,
        "rss_before_kb": before,
        "output_kib": out_bytes / 1024,
        "heap_output_kib": heap_output / 1024,
        "heap_peak_kib": heap_peak / 1024,
        "working_kib": working_kib,
    });
    if method == "voronoi" {
        // The site draw inside the fracture call, on its own, once (after the peak was
        // read, so that it does not touch it).
        let t = Instant::now();
        let s = voronoi_sites(solid.mesh(), &sites, 1).map_err(|e| e.to_string())?;
        line["sites_ms"] = json!(t.elapsed().as_secs_f64() * 1e3);
        line["sites"] = json!(s.len());
    }
    println!("{line}");
    Ok(())
}

/// The median time, in ms, of copying `bytes` bytes once from one buffer to another
/// (both touched before): the floor under any fracture that writes that much output.
fn copy_time_ms(bytes: usize) -> f64 {
    let src: Vec<u8> = (0..bytes).map(|i| i as u8).collect();
    let mut dst = vec![1u8; bytes];
    let mut times: Vec<f64> = (0..9)
        .map(|_| {
            let t = Instant::now();
            dst.copy_from_slice(std::hint::black_box(&src));
            std::hint::black_box(&dst);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn spawn_case(mesh: &Path, pieces: usize, method: &str, repeat: usize) -> Value {
    let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("thesis-table"));
    let out = Command::new(exe)
        .args(["--child-mesh", &mesh.display().to_string()])
        .args(["--child-pieces", &pieces.to_string()])
        .args(["--child-method", method])
        .args(["--repeat", &repeat.to_string()])
        .output();
    match out {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout)
            .lines()
            .last()
            .and_then(|l| serde_json::from_str(l).ok())
            .unwrap_or_else(|| json!({"error": "no output"})),
        Ok(o) => json!({"error": String::from_utf8_lossy(&o.stderr).trim().to_string()}),
        Err(e) => json!({"error": e.to_string()}),
    }
}

/// Runs a peer script; returns its JSON lines keyed by (our method, mesh size, pieces),
/// the peers' `simple` being our `planar`.
fn run_peer(cmd: &mut Command, what: &str) -> Results {
    let mut map = BTreeMap::new();
    match cmd.output() {
        Ok(o) => {
            for l in String::from_utf8_lossy(&o.stdout).lines() {
                let Ok(v) = serde_json::from_str::<Value>(l) else {
                    continue;
                };
                let (Some(mesh), Some(p)) = (v["mesh"].as_str(), v["pieces"].as_u64()) else {
                    continue;
                };
                let method = match v["method"].as_str().unwrap_or("simple") {
                    "simple" => "planar",
                    m => m,
                }
                .to_string();
                let size = mesh.trim_start_matches("bunny-").to_string();
                map.insert((method, size, p as usize), v);
            }
            if map.is_empty() {
                eprintln!(
                    "{what}: no results ({})",
                    String::from_utf8_lossy(&o.stderr).trim()
                );
            }
        }
        Err(e) => eprintln!("{what}: not run: {e}"),
    }
    map
}

fn ms(v: &Value) -> Option<f64> {
    v.get("median_ms").and_then(Value::as_f64)
}

fn cell(v: Option<&Value>) -> String {
    match v {
        Some(v) if v.get("error").is_some() => {
            let e = v["error"].as_str().unwrap_or("");
            if e.starts_with("timeout") {
                "timeout".into()
            } else {
                "error".into()
            }
        }
        Some(v) => ms(v).map_or("—".into(), |m| format!("{m:.1}")),
        None => "—".into(),
    }
}

fn ratio(peer: Option<&Value>, ours: &Value) -> String {
    match (peer.and_then(ms), ms(ours)) {
        // A peer case that took no measurable time (manifold3d's 1 piece does no cut).
        (Some(p), Some(o)) if o > 0.0 && p >= 0.05 => {
            let r = p / o;
            if r < 10.0 {
                format!("{r:.2}×")
            } else {
                format!("{r:.0}×")
            }
        }
        _ => "—".into(),
    }
}

/// The thesis's Figure 6.2 for one method: time against pieces, one line per size,
/// shardkit solid and three-pinata dashed.
fn svg(
    title: &str,
    method: &str,
    results: &Results,
    pinata: &Results,
    sizes: &[String],
    pieces: &[usize],
) -> String {
    let get = |map: &Results, size: &str, p: usize| {
        map.get(&(method.to_string(), size.to_string(), p))
            .and_then(ms)
    };
    let (w, h, m) = (760.0, 440.0, 80.0);
    let all: Vec<f64> = results
        .iter()
        .chain(pinata.iter())
        .filter(|((m, _, _), _)| m == method)
        .filter_map(|(_, v)| ms(v))
        .filter(|&x| x > 0.0)
        .collect();
    let (lo, hi) = (
        all.iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
            .max(1e-3)
            .log10()
            .floor(),
        all.iter()
            .cloned()
            .fold(0.0, f64::max)
            .max(1e-2)
            .log10()
            .ceil(),
    );
    let pmax = *pieces.iter().max().unwrap_or(&1) as f64;
    let x = |p: usize| m + (w - 2.0 * m) * (p as f64) / pmax;
    let y = |t: f64| h - m - (h - 2.0 * m) * ((t.max(1e-3).log10() - lo) / (hi - lo).max(1.0));
    let colors = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a"];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"20\" text-anchor=\"middle\">{}</text>\n",
        w / 2.0,
        escape(title)
    );
    let _ = writeln!(
        s,
        "<line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>",
        h - m,
        w - m,
        h - m
    );
    let _ = writeln!(
        s,
        "<line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>",
        h - m
    );
    for &p in pieces {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{p}</text>",
            x(p),
            h - m + 16.0
        );
    }
    let mut e = lo;
    while e <= hi {
        let t = 10f64.powf(e);
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{t} ms</text>",
            m - 4.0,
            y(t) + 4.0
        );
        let _ = writeln!(
            s,
            "<line x1=\"{m}\" y1=\"{0:.1}\" x2=\"{1}\" y2=\"{0:.1}\" stroke=\"#ddd\"/>",
            y(t),
            w - m
        );
        e += 1.0;
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">pieces</text>",
        w / 2.0,
        h - 20.0
    );
    for (i, size) in sizes.iter().enumerate() {
        let c = colors[i % colors.len()];
        for (map, dash) in [(results, ""), (pinata, " stroke-dasharray=\"6 4\"")] {
            let pts: Vec<String> = pieces
                .iter()
                .filter_map(|&p| get(map, size, p).map(|t| format!("{:.1},{:.1}", x(p), y(t))))
                .collect();
            if pts.len() > 1 {
                let _ = writeln!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2\"{dash}/>", pts.join(" "));
            }
        }
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" fill=\"{c}\">{size}</text>",
            w - m + 4.0,
            m + 16.0 * i as f64
        );
    }
    s.push_str("</svg>\n");
    s
}

/// `s` with the characters XML gives a meaning escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("thesis-table: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some((mesh, pieces, method)) = &args.child {
        return match run_case(mesh, *pieces, method, args.repeat) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("{e}");
                ExitCode::from(1)
            }
        };
    }
    if !args.meshes.is_dir() {
        println!(
            "SKIP: {} is absent: no bunny to fracture",
            args.meshes.display()
        );
        return ExitCode::SUCCESS;
    }
    // The methods asked, in the order of their tables.
    let methods: Vec<(&str, &str)> = METHODS
        .iter()
        .copied()
        .filter(|(m, _)| args.methods.iter().any(|a| a == m))
        .collect();
    let asked = |m: &str| methods.iter().any(|k| k.0 == m);
    let mut ours = Results::new();
    for size in &args.sizes {
        let path = args.meshes.join(format!("bunny-{size}.obj"));
        if !path.is_file() {
            eprintln!("SKIP: {} absent", path.display());
            continue;
        }
        for &(method, _) in &methods {
            for &p in &args.pieces {
                let v = spawn_case(&path, p, method, args.repeat);
                eprintln!("shardkit {method} bunny-{size} {p}: {v}");
                ours.insert((method.to_string(), size.clone(), p), v);
            }
        }
    }
    let list = |v: &[usize]| {
        v.iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let timeout_ms = (args.peer_timeout_s * 1000).to_string();
    let (mut pinata, mut manifold) = (Results::new(), Results::new());
    if args.peers {
        let peers = repo_root().join("bench/peers");
        let pinata_methods: Vec<&str> = methods
            .iter()
            .map(|&(m, _)| if m == "planar" { "simple" } else { m })
            .collect();
        pinata = run_peer(
            Command::new("node")
                .arg(peers.join("three-pinata.mjs"))
                .args(["--meshes", &args.meshes.display().to_string()])
                .args(["--sizes", &args.sizes.join(",")])
                .args(["--pieces", &list(&args.pieces)])
                .args(["--methods", &pinata_methods.join(",")])
                .args(["--repeat", "3", "--timeout-ms", &timeout_ms]),
            "three-pinata",
        );
        // manifold3d has planar fracture only.
        if asked("planar") {
            manifold = run_peer(
                Command::new("python3")
                    .arg(peers.join("manifold.py"))
                    .args(["--meshes", &args.meshes.display().to_string()])
                    .args(["--sizes", &args.sizes.join(",")])
                    .args(["--pieces", &list(&args.pieces)])
                    .args(["--repeat", "3", "--timeout-ms", &timeout_ms]),
                "manifold3d",
            );
        }
    }

    // In the thesis's order of sizes, then pieces.
    let rank = |s: &str| {
        SIZES
            .iter()
            .position(|(k, _)| *k == s)
            .unwrap_or(SIZES.len())
    };
    let thesis = |p: usize| PIECES.iter().position(|&q| q == p);
    let field = |v: Option<&Value>, k: &str| {
        v.and_then(|v| v.get(k))
            .map_or("—".into(), |x| x.to_string())
    };
    let mut md = String::new();
    for &(method, title) in &methods {
        let voronoi = method == "voronoi";
        let _ = write!(md, "{}# {title}\n\n", if md.is_empty() { "" } else { "\n" });
        let _ = writeln!(
            md,
            "Median time (ms) over the repeats; ratio = peer time / shardkit time, same run. \
             A peer case is limited to {} s (loading and all its repeats together). \
             Working / output: the heap's peak during the fracture beyond the heap its \
             fragments hold, over the latter (counted by the runner's allocator); peak RSS \
             is the whole process's, mesh loading included. Parallel: the same fracture \
             with the `parallel` option on ({} threads here), and peer time over it. Copy: \
             the time of copying the fragments' bytes once in the same process; × copy is \
             shardkit's single-threaded time over it (the distance from the limit).\n",
            args.peer_timeout_s,
            std::thread::available_parallelism().map_or(1, |n| n.get())
        );
        if voronoi {
            md.push_str(
                "shardkit's time includes drawing the random sites inside the mesh (an exact \
                 point-in-mesh test per draw); \"sites ms\" is that step alone, timed once. \
                 three-pinata draws its sites in the bounding box, so cells outside the bunny \
                 give no fragment.\n\n",
            );
            md.push_str("| mesh | pieces | shardkit ms | sites ms | three-pinata ms | ratio | parallel ms | ratio | fragments | three-pinata fragments | peak RSS MiB | working / output | copy ms | × copy |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        } else {
            md.push_str("| mesh | pieces | shardkit ms | three-pinata ms | ratio | manifold3d ms | ratio | parallel ms | three-pinata ratio | manifold3d ratio | fragments | peak RSS MiB | working / output | copy ms | × copy |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        }
        let mut rows: Vec<_> = ours.iter().filter(|((m, _, _), _)| m == method).collect();
        rows.sort_by_key(|((_, size, p), _)| (rank(size), *p));
        for (key, v) in rows {
            let (_, size, p) = key;
            let work = match (v["working_kib"].as_f64(), v["heap_output_kib"].as_f64()) {
                (Some(w), Some(o)) if o > 0.0 => format!("{:.2}", w / o),
                _ => "—".into(),
            };
            let frags = field(Some(v), "fragments");
            // The parallel run as a row of its own for `cell` and `ratio`.
            let par = v
                .get("parallel_median_ms")
                .map(|t| json!({ "median_ms": t }));
            let par_cell = par.as_ref().map_or("—".into(), |p| cell(Some(p)));
            let par_ratio =
                |peer: Option<&Value>| par.as_ref().map_or("—".into(), |p| ratio(peer, p));
            let (copy, to_copy) = match (v["copy_ms"].as_f64(), ms(v)) {
                (Some(c), Some(t)) if c > 0.0 => (format!("{c:.3}"), format!("{:.0}×", t / c)),
                _ => ("—".into(), "—".into()),
            };
            let rss = v["max_rss_kb"].as_f64().unwrap_or(0.0) / 1024.0;
            if voronoi {
                let sites = v["sites_ms"]
                    .as_f64()
                    .map_or("—".into(), |t| format!("{t:.1}"));
                let pf = pinata
                    .get(key)
                    .and_then(|v| v["fragments"].as_u64())
                    .map_or("—".into(), |n| n.to_string());
                let _ = writeln!(
                    md,
                    "| bunny-{size} | {p} | {} | {sites} | {} | {} | {par_cell} | {} | {frags} | {pf} | {rss:.1} | {work} | {copy} | {to_copy} |",
                    cell(Some(v)),
                    cell(pinata.get(key)),
                    ratio(pinata.get(key), v),
                    par_ratio(pinata.get(key)),
                );
            } else {
                let _ = writeln!(
                    md,
                    "| bunny-{size} | {p} | {} | {} | {} | {} | {} | {par_cell} | {} | {} | {frags} | {rss:.1} | {work} | {copy} | {to_copy} |",
                    cell(Some(v)),
                    cell(pinata.get(key)),
                    ratio(pinata.get(key), v),
                    cell(manifold.get(key)),
                    ratio(manifold.get(key), v),
                    par_ratio(pinata.get(key)),
                    par_ratio(manifold.get(key)),
                );
            }
        }
        let counts = |title: &str, cell: &dyn Fn(usize, usize, Option<&Value>) -> String| {
            let mut t = format!("\n## {title}\n\n| mesh |");
            for p in &args.pieces {
                let _ = write!(t, " {p} |");
            }
            let _ = writeln!(t, "\n|---|{}", "---|".repeat(args.pieces.len()));
            for (si, (size, label)) in SIZES.iter().enumerate() {
                if !args.sizes.iter().any(|s| s == size) {
                    continue;
                }
                let _ = write!(t, "| {label} |");
                for &p in &args.pieces {
                    let v = ours.get(&(method.to_string(), size.to_string(), p));
                    let _ = write!(t, " {} |", cell(si, p, v));
                }
                t.push('\n');
            }
            t
        };
        let (vertices_title, triangles_title) = if voronoi {
            (
                "3D Voronoi: total vertices over all fragments: render vertices (unique \
                 positions) vs the thesis's counts, which are for its planar method (for \
                 reference only)",
                "3D Voronoi: total triangles over all fragments vs the thesis's counts, which \
                 are for its planar method (for reference only; * flagged as slips)",
            )
        } else {
            (
                "Total vertices over all fragments: render vertices (unique positions) vs the \
                 thesis",
                "Total triangles over all fragments vs the thesis (* flagged as slips)",
            )
        };
        md.push_str(&counts(vertices_title, &|si, p, v| {
            let th = thesis(p).map_or("—".into(), |i| THESIS_VERTICES[si][i].to_string());
            format!(
                "{} ({}) vs {th}",
                field(v, "vertices"),
                field(v, "positions")
            )
        }));
        md.push_str(&counts(triangles_title, &|si, p, v| {
            let th = thesis(p).map_or("—", |i| THESIS_TRIANGLES[si][i]);
            format!("{} vs {th}", field(v, "triangles"))
        }));
    }
    println!("{md}");
    let mut written = vec!["thesis-table.md".to_string()];
    let mut figures = Vec::new();
    for &(method, _) in &methods {
        let (file, title) = if method == "voronoi" {
            (
                "figure-6-2-voronoi.svg",
                "3D Voronoi fracture time against pieces (as thesis Fig. 6.2): shardkit solid, three-pinata dashed",
            )
        } else {
            (
                "figure-6-2.svg",
                "Fracture time against pieces (thesis Fig. 6.2): shardkit solid, three-pinata dashed",
            )
        };
        figures.push((
            file,
            svg(title, method, &ours, &pinata, &args.sizes, &args.pieces),
        ));
        written.push(file.to_string());
    }
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(&args.out)?;
        std::fs::write(args.out.join("thesis-table.md"), &md)?;
        for (file, text) in &figures {
            std::fs::write(args.out.join(file), text)?;
        }
        Ok(())
    };
    if let Err(e) = write() {
        eprintln!("thesis-table: cannot write {}: {e}", args.out.display());
        return ExitCode::from(1);
    }
    println!("wrote {}: {}", args.out.display(), written.join(", "));
    if ours.values().any(|v| v.get("error").is_some()) {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
