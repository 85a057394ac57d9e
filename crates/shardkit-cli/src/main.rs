//! `shardkit`: the command-line front end. It translates arguments and files into calls
//! of the `shardkit` and `shardkit-io` crates and prints what they return; it holds no
//! geometry of its own.

mod batch;
mod fracture_job;
mod scene;

/// `println!` that ignores a closed stdout (`shardkit ... | head`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}
pub(crate) use outln;

use clap::{Parser, Subcommand};
use fracture_job::FractureArgs;
use serde_json::{json, Value};
use shardkit::{
    builtin, check_closed, check_degenerate, inspect, plane_split, split_solids, volume,
    CutOptions, Mesh, MeshReport, Plane, RepairOptions, RepairReport, Weld,
};
use shardkit_io::{read_scene, repair_mesh, write_pieces, Group, Object, Piece, Scene};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "shardkit",
    version,
    about = "Cut, fracture, check and repair triangle meshes (OBJ, glTF/GLB, PLY)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How input meshes are welded before they are checked or broken.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct WeldArgs {
    /// Weld positions within this distance (per coordinate) instead of the default,
    /// 2 × f32 epsilon × the largest coordinate; 0 joins only equal positions.
    #[arg(
        long,
        value_name = "T",
        conflicts_with = "no_weld",
        allow_hyphen_values = true
    )]
    pub weld_tolerance: Option<f32>,
    /// Use the mesh exactly as it is: no welding of positions that differ by rounding,
    /// no removal of collapsed or duplicate triangles.
    #[arg(long)]
    pub no_weld: bool,
}

impl WeldArgs {
    /// The core's weld setting these arguments ask for.
    pub fn weld(&self) -> Result<Weld, String> {
        match (self.no_weld, self.weld_tolerance) {
            (true, _) => Ok(Weld::Off),
            (false, None) => Ok(Weld::Auto),
            (false, Some(t)) if t.is_finite() && t >= 0.0 => Ok(Weld::Within(t)),
            (false, Some(t)) => Err(format!(
                "--weld-tolerance {t}: must be a finite distance, 0 or more"
            )),
        }
    }
}

/// One line on what welding changed, or `None` if nothing.
pub(crate) fn welding_summary(r: &RepairReport) -> Option<String> {
    (!r.is_empty()).then(|| {
        format!(
            "welding joined {} points, removed {} collapsed and {} duplicate triangles, split {} slivers",
            r.points_welded, r.collapsed_removed, r.duplicates_removed, r.slivers_split
        )
    })
}

pub(crate) fn welding_json(r: &RepairReport) -> Value {
    json!({
        "points_welded": r.points_welded,
        "collapsed_removed": r.collapsed_removed,
        "duplicates_removed": r.duplicates_removed,
        "slivers_split": r.slivers_split,
    })
}

#[derive(Subcommand)]
enum Command {
    /// Cut a mesh by a plane, check every piece, and write the pieces.
    Slice {
        /// An OBJ, glTF, GLB or PLY file, or a built-in mesh: builtin:cube,
        /// builtin:sphere, builtin:torus, builtin:box-with-hole, builtin:bunny. All
        /// objects of a file are cut together.
        input: String,
        /// The plane as PX,PY,PZ,NX,NY,NZ (a point and a normal). Default: through the
        /// centre of the bounds, with normal 1,0,0.
        #[arg(long, value_parser = parse_plane, allow_hyphen_values = true)]
        plane: Option<[f64; 6]>,
        /// Output file, one object or node per piece: .obj, .glb or .gltf.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Keep each side as one piece even if it falls apart into islands.
        #[arg(long)]
        keep_islands: bool,
        /// Repair first (merge vertices, drop bad faces, orient, close holes).
        #[arg(long)]
        repair: bool,
        #[command(flatten)]
        weld: WeldArgs,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Break every object of a mesh file (or every file of a folder) into fragments.
    Fracture {
        /// A mesh file or built-in name (see `slice`), or a folder: then every OBJ,
        /// glTF, GLB and PLY file below it is fractured, in parallel, into -o's folder.
        input: String,
        #[command(flatten)]
        args: FractureArgs,
        /// Output file (.glb, .gltf or .obj), or, for a folder input, output folder.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Folder input: the format of the output files.
        #[arg(long, value_enum, default_value_t = batch::OutputFormat::Glb)]
        format: batch::OutputFormat,
        /// Folder input: how many files to fracture at once (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Print one record per fragment (per file, for a folder) as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Report closedness, orientation, volume, components and problems of a mesh.
    Validate {
        /// A mesh file or a built-in mesh name (see `slice`).
        input: String,
        /// Exit with status 1 unless every object is closed, oriented and non-degenerate.
        #[arg(long)]
        strict: bool,
        #[command(flatten)]
        weld: WeldArgs,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Merge duplicate vertices, drop degenerate and duplicate faces, orient faces
    /// coherently (outward) and close holes, then write the mesh.
    Repair {
        /// A mesh file or a built-in mesh name.
        input: String,
        /// Output file: .obj, .glb or .gltf.
        #[arg(short, long)]
        output: PathBuf,
        /// Largest hole, in boundary edges, to close.
        #[arg(long, default_value_t = 1000)]
        max_hole_edges: usize,
        #[command(flatten)]
        weld: WeldArgs,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run a named physics scene headless: bunny-drop, wall-shot, glass-pane, tower,
    /// stress. Prints each step's physics and fracture time, the counts of bodies,
    /// fragments and triangles, and a hash of the final state.
    Scene {
        /// The scene's name.
        name: String,
        /// Steps of 1/60 s to run.
        #[arg(long, default_value_t = 240)]
        steps: u64,
        /// Seed of the fractures.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Steps between a hit and its fragments, 0 to 3: with 1 to 3 the fracture is a
        /// job on other threads and the step of the hit does not wait for it.
        #[arg(long, default_value_t = 0)]
        fracture_delay: u32,
        /// Print every step as JSON.
        #[arg(long)]
        json: bool,
    },
}

fn parse_numbers<const N: usize>(s: &str, what: &str) -> Result<[f64; N], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{s}': {e}"))?;
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("'{s}': {x} is not a finite number"));
    }
    <[f64; N]>::try_from(v.as_slice()).map_err(|_| format!("'{s}': expected {N} numbers {what}"))
}

pub(crate) fn parse_point(s: &str) -> Result<[f64; 3], String> {
    parse_numbers::<3>(s, "X,Y,Z")
}

fn parse_plane(s: &str) -> Result<[f64; 6], String> {
    parse_numbers::<6>(s, "PX,PY,PZ,NX,NY,NZ")
}

/// Reads an input: a built-in mesh (one object) or any file `shardkit-io` reads.
pub(crate) fn load(input: &str) -> Result<Scene, String> {
    if let Some(name) = input.strip_prefix("builtin:") {
        let mesh = builtin::builtin(name).ok_or_else(|| {
            format!(
                "unknown built-in mesh '{name}' (known: {})",
                builtin::BUILTIN_NAMES.join(", ")
            )
        })?;
        return Ok(Scene::single(name, mesh));
    }
    read_scene(Path::new(input)).map_err(|e| e.to_string())
}

/// Repairs every object of a scene in place ([`repair_mesh`]).
pub(crate) fn repair_scene(
    input: &str,
    scene: &mut Scene,
    options: &RepairOptions,
) -> Result<Vec<shardkit_io::FullRepairReport>, String> {
    let mut reports = Vec::new();
    for o in &mut scene.objects {
        let (m, r) = repair_mesh(&o.mesh, options)
            .map_err(|e| format!("{input}: object {:?}: {e}", o.name))?;
        o.mesh = m;
        reports.push(r);
    }
    Ok(reports)
}

fn report_json(r: &MeshReport) -> Value {
    json!({
        "vertices": r.vertices,
        "points": r.points,
        "triangles": r.triangles,
        "closed": r.closed,
        "oriented": r.oriented,
        "boundary_edges": r.boundary_edges,
        "non_manifold_edges": r.non_manifold_edges,
        "inconsistent_edges": r.inconsistent_edges,
        "degenerate_triangles": r.degenerate_triangles,
        "components": r.components,
        "self_intersections": r.self_intersections,
        "volume": r.volume,
    })
}

fn problems(r: &MeshReport) -> Vec<String> {
    let mut p = Vec::new();
    if r.boundary_edges > 0 {
        p.push(format!("{} boundary edges (open)", r.boundary_edges));
    }
    if r.non_manifold_edges > 0 {
        p.push(format!("{} non-manifold edges", r.non_manifold_edges));
    }
    if r.inconsistent_edges > 0 {
        p.push(format!(
            "{} inconsistently oriented edges",
            r.inconsistent_edges
        ));
    }
    if r.degenerate_triangles > 0 {
        p.push(format!("{} degenerate triangles", r.degenerate_triangles));
    }
    if r.closed && r.volume <= 0.0 {
        p.push("faces point inward (negative volume)".into());
    }
    p
}

/// What is worth knowing but does not break the closed-mesh invariants.
fn warnings(r: &MeshReport) -> Vec<String> {
    let mut w = Vec::new();
    if r.self_intersections > 0 {
        w.push(format!(
            "{} pairs of triangles pass through each other (cuts through there are refused)",
            r.self_intersections
        ));
    }
    w
}

pub(crate) fn print_json(v: &Value) -> Result<(), String> {
    outln!(
        "{}",
        serde_json::to_string_pretty(v).map_err(|e| e.to_string())?
    );
    Ok(())
}

fn validate(input: &str, strict: bool, weld: Weld, json: bool) -> Result<bool, String> {
    // A file of several objects (pieces) is valid when every object is, as welded.
    let scene = load(input)?;
    let welded: Vec<(Mesh, RepairReport)> = scene
        .objects
        .iter()
        .map(|o| shardkit::weld(&o.mesh, weld))
        .collect();
    let reports: Vec<(String, MeshReport, Vec<String>)> = scene
        .objects
        .iter()
        .zip(&welded)
        .map(|(o, (m, _))| {
            let r = inspect(m);
            let p = problems(&r);
            (o.name.clone(), r, p)
        })
        .collect();
    let ok = reports.iter().all(|(_, _, p)| p.is_empty());
    if json {
        let objs: Vec<Value> = reports
            .iter()
            .zip(&welded)
            .map(|((n, r, p), (_, w))| {
                let mut v = report_json(r);
                v["name"] = json!(n);
                v["problems"] = json!(p);
                v["warnings"] = json!(warnings(r));
                v["welding"] = welding_json(w);
                v
            })
            .collect();
        let mut v = if objs.len() == 1 {
            objs[0].clone()
        } else {
            json!({
                "closed": reports.iter().all(|(_, r, _)| r.closed),
                "oriented": reports.iter().all(|(_, r, _)| r.oriented),
                "volume": reports.iter().map(|(_, r, _)| r.volume).sum::<f64>(),
                "components": reports.iter().map(|(_, r, _)| r.components).sum::<usize>(),
                "triangles": reports.iter().map(|(_, r, _)| r.triangles).sum::<usize>(),
                "objects": objs,
            })
        };
        v["input"] = json!(input);
        v["valid"] = json!(ok);
        v["materials"] = json!(scene.materials.iter().map(|m| &m.name).collect::<Vec<_>>());
        print_json(&v)?;
    } else {
        outln!("{input}: {} object(s)", reports.len());
        for ((n, r, probs), (_, w)) in reports.iter().zip(&welded) {
            outln!(
                "  {n}: {} vertices ({} positions), {} triangles, {} component(s)",
                r.vertices,
                r.points,
                r.triangles,
                r.components
            );
            if let Some(line) = welding_summary(w) {
                outln!("    {line}");
            }
            outln!(
                "    closed: {}, oriented: {}, volume: {:.6e}",
                yes(r.closed),
                yes(r.oriented),
                r.volume
            );
            for p in probs {
                outln!("    problem: {p}");
            }
            for w in warnings(r) {
                outln!("    warning: {w}");
            }
        }
        outln!("  {}", if ok { "no problems" } else { "problems found" });
    }
    Ok(!strict || ok)
}

fn repair(input: &str, output: &Path, options: &RepairOptions, json: bool) -> Result<bool, String> {
    let mut scene = load(input)?;
    let reports = repair_scene(input, &mut scene, options)?;
    let group = Group {
        name: "repaired".into(),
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
    write_pieces(output, &[group], &scene).map_err(|e| e.to_string())?;
    let results: Vec<(&Object, MeshReport)> = scene
        .objects
        .iter()
        .map(|o| (o, inspect(&o.mesh)))
        .collect();
    let sum = |f: fn(&shardkit_io::FullRepairReport) -> usize| reports.iter().map(f).sum::<usize>();
    if json {
        let mut v = json!({
            "input": input,
            "output": output.display().to_string(),
            "points_welded": sum(|r| r.points_welded),
            "collapsed_removed": sum(|r| r.collapsed_removed),
            "slivers_split": sum(|r| r.slivers_split),
            "vertices_merged": sum(|r| r.vertices_merged),
            "degenerate_removed": sum(|r| r.degenerate_removed),
            "duplicates_removed": sum(|r| r.duplicates_removed),
            "triangles_flipped": sum(|r| r.triangles_flipped),
            "holes_closed": sum(|r| r.holes_closed),
            "holes_left": sum(|r| r.holes_left),
            "triangles_added": sum(|r| r.triangles_added),
            "objects": results.iter().map(|(o, r)| {
                let mut v = report_json(r);
                v["name"] = json!(o.name);
                v
            }).collect::<Vec<_>>(),
        });
        if let [(_, r)] = results.as_slice() {
            v["result"] = report_json(r);
        }
        print_json(&v)?;
    } else {
        outln!(
            "{input}: welded {} points, removed {} collapsed triangles, split {} slivers, merged {} vertices, removed {} degenerate and {} duplicate triangles, flipped {}, closed {} holes ({} triangles), left {} open",
            sum(|r| r.points_welded), sum(|r| r.collapsed_removed), sum(|r| r.slivers_split),
            sum(|r| r.vertices_merged), sum(|r| r.degenerate_removed), sum(|r| r.duplicates_removed),
            sum(|r| r.triangles_flipped), sum(|r| r.holes_closed), sum(|r| r.triangles_added), sum(|r| r.holes_left)
        );
        for (o, r) in &results {
            outln!(
                "  {}: closed: {}, oriented: {}, volume {:.6e}",
                o.name,
                yes(r.closed),
                yes(r.oriented),
                r.volume
            );
        }
        outln!("  wrote {}", output.display());
    }
    Ok(true)
}

fn slice(
    input: &str,
    plane: Option<[f64; 6]>,
    output: Option<&Path>,
    keep_islands: bool,
    do_repair: bool,
    weld: Weld,
    json: bool,
) -> Result<bool, String> {
    let mut scene = load(input)?;
    if do_repair {
        let options = RepairOptions {
            weld,
            ..RepairOptions::default()
        };
        repair_scene(input, &mut scene, &options)?;
    }
    let (mesh, welding) =
        shardkit::weld(&scene.merged().map_err(|e| format!("{input}: {e}"))?, weld);
    check_closed(&mesh)
        .map_err(|e| format!("{input}: {e}; the cut needs a closed mesh (try --repair)"))?;
    check_degenerate(&mesh).map_err(|e| format!("{input}: {e} (try --repair)"))?;
    let [px, py, pz, nx, ny, nz] = plane.unwrap_or_else(|| {
        let (lo, hi) = mesh.bounds();
        let c = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
        [c[0], c[1], c[2], 1.0, 0.0, 0.0]
    });
    let plane = Plane::new([px, py, pz], [nx, ny, nz]).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let split = plane_split(&mesh, &plane, &CutOptions::default()).map_err(|e| e.to_string())?;
    let mut pieces: Vec<(String, Mesh)> = Vec::new();
    for (side, m) in [("below", split.below), ("above", split.above)] {
        let Some(m) = m else { continue };
        let parts = if keep_islands {
            vec![m]
        } else {
            split_solids(&m)
        };
        for (i, p) in parts.into_iter().enumerate() {
            pieces.push((format!("{side}_{i}"), p));
        }
    }
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let input_volume = volume(&mesh);
    let total: f64 = pieces.iter().map(|(_, p)| volume(p)).sum();
    let reports: Vec<MeshReport> = pieces.iter().map(|(_, p)| inspect(p)).collect();
    let all_ok = reports.iter().all(|r| problems(r).is_empty());
    if let Some(out) = output {
        let group = Group {
            name: "pieces".into(),
            pieces: pieces
                .iter()
                .map(|(n, m)| Piece {
                    name: n.clone(),
                    mesh: m,
                    info: None,
                    colliders: Vec::new(),
                })
                .collect(),
            bonds: Vec::new(),
        };
        write_pieces(out, &[group], &scene).map_err(|e| e.to_string())?;
    }
    let rel = (total - input_volume).abs() / input_volume.abs().max(f64::MIN_POSITIVE);
    if json {
        print_json(&json!({
            "input": input,
            "plane": [px, py, pz, nx, ny, nz],
            "cut_ms": ms,
            "welding": welding_json(&welding),
            "input_volume": input_volume,
            "pieces_volume": total,
            "volume_relative_error": rel,
            "valid": all_ok,
            "output": output.map(|o| o.display().to_string()),
            "pieces": pieces.iter().zip(&reports).map(|((n, _), r)| {
                let mut v = report_json(r);
                v["name"] = json!(n);
                v["problems"] = json!(problems(r));
                v
            }).collect::<Vec<_>>(),
        }))?;
    } else {
        outln!(
            "{input}: {} triangles cut into {} pieces in {ms:.3} ms",
            mesh.triangle_count(),
            pieces.len()
        );
        if let Some(line) = welding_summary(&welding) {
            outln!("  {line}");
        }
        for ((n, _), r) in pieces.iter().zip(&reports) {
            let pr = problems(r);
            outln!(
                "  {n}: {} triangles, volume {:.6e}, closed {}, oriented {}{}",
                r.triangles,
                r.volume,
                yes(r.closed),
                yes(r.oriented),
                if pr.is_empty() {
                    String::new()
                } else {
                    format!(", problems: {}", pr.join("; "))
                }
            );
        }
        outln!("  volume: input {input_volume:.6e}, pieces {total:.6e} (relative error {rel:.1e})");
        if let Some(o) = output {
            outln!("  wrote {}", o.display());
        }
    }
    Ok(all_ok)
}

fn run(cli: Cli) -> Result<bool, String> {
    match cli.command {
        Command::Scene {
            name,
            steps,
            seed,
            fracture_delay,
            json,
        } => {
            let report = scene::run_scene(&name, steps, seed, fracture_delay)?;
            if json {
                outln!("{report}");
            } else {
                for line in scene::text(&report, 30) {
                    outln!("{line}");
                }
            }
            Ok(true)
        }
        Command::Validate {
            input,
            strict,
            weld,
            json,
        } => validate(&input, strict, weld.weld()?, json),
        Command::Fracture {
            input,
            args,
            output,
            format,
            jobs,
            json,
        } => {
            if Path::new(&input).is_dir() {
                let out = output.ok_or("a folder input needs -o OUTDIR")?;
                batch::run_batch(Path::new(&input), &out, &args, format, jobs, json)
            } else {
                fracture_job::fracture_one(&input, &args, output.as_deref(), json)
            }
        }
        Command::Repair {
            input,
            output,
            max_hole_edges,
            weld,
            json,
        } => repair(
            &input,
            &output,
            &RepairOptions {
                max_hole_edges,
                weld: weld.weld()?,
            },
            json,
        ),
        Command::Slice {
            input,
            plane,
            output,
            keep_islands,
            repair: do_repair,
            weld,
            json,
        } => slice(
            &input,
            plane,
            output.as_deref(),
            keep_islands,
            do_repair,
            weld.weld()?,
            json,
        ),
    }
}

pub(crate) fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("shardkit: error: {e}");
            ExitCode::from(1)
        }
    }
}
