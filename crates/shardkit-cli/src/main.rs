//! `shardkit`: the command-line front end. It translates arguments and files into calls
//! of the `shardkit` crate and prints what they return; it holds no geometry of its own.

mod obj;

/// `println!` that ignores a closed stdout (`shardkit ... | head`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

use clap::{Parser, Subcommand};
use serde_json::{json, Value};
use shardkit::{
    builtin, check_closed, check_degenerate, fracture, inspect, plane_split, repair, split_islands,
    volume, CutOptions, CutPoint, GlassOptions, GlassPattern, Mesh, MeshReport,
    Method as FractureMethod, Normals, PatternOptions, PlanarOptions, Plane, RepairOptions, Sites,
    Solid, VoronoiOptions,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "shardkit",
    version,
    about = "Cut, check and repair triangle meshes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Cut a mesh by a plane, check every piece, and write the pieces as OBJ objects.
    Slice {
        /// An OBJ file, or a built-in mesh: builtin:cube, builtin:sphere, builtin:torus,
        /// builtin:box-with-hole, builtin:bunny.
        input: String,
        /// The plane as PX,PY,PZ,NX,NY,NZ (a point and a normal). Default: through the
        /// centre of the bounds, with normal 1,0,0.
        #[arg(long, value_parser = parse_plane, allow_hyphen_values = true)]
        plane: Option<[f64; 6]>,
        /// Output OBJ file, one object per piece.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Keep each side as one piece even if it falls apart into islands.
        #[arg(long)]
        keep_islands: bool,
        /// Close holes and drop degenerate or duplicate faces before cutting.
        #[arg(long)]
        repair: bool,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Break a mesh into fragments and write them as OBJ objects.
    Fracture {
        /// An OBJ file or a built-in mesh name (see `slice`).
        input: String,
        /// How to break it.
        #[arg(long, value_enum, default_value_t = Method::Planar)]
        method: Method,
        /// How many fragments: at least this many for planar; the number of sites for
        /// voronoi; about this many pattern sites for glass.
        #[arg(long, default_value_t = 8)]
        pieces: usize,
        /// Seed of the random planes or sites.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Impact point X,Y,Z. Planar: cuts pass through it (or near it, with --radius).
        /// Voronoi: sites cluster within --radius of it. Glass: the pattern's centre
        /// (default: the centre of mass).
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
        impact: Option<[f64; 3]>,
        /// Planar: cuts pass within this distance of the impact point. Voronoi: sites lie
        /// within it (default: half the mesh's size). Glass: the pattern's radius
        /// (default: half the pane's size).
        #[arg(long)]
        radius: Option<f64>,
        /// Voronoi with --impact: how strongly sites cluster at the impact point (0 or more).
        #[arg(long, default_value_t = 1.0)]
        falloff: f64,
        /// Glass: the pane's normal X,Y,Z (default: its thin direction).
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
        normal: Option<[f64; 3]>,
        /// Axes the plane normals may use, e.g. "xz" for a wall standing in the xz plane.
        #[arg(long, default_value = "xyz")]
        axes: String,
        /// Close holes and drop degenerate or duplicate faces first.
        #[arg(long)]
        repair: bool,
        /// Output OBJ file, one object per fragment.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print one record per fragment and the time as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Report closedness, orientation, volume, components and problems of a mesh.
    Validate {
        /// An OBJ file or a built-in mesh name (see `slice`).
        input: String,
        /// Exit with status 1 unless the mesh is closed, oriented and non-degenerate.
        #[arg(long)]
        strict: bool,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Close holes and drop degenerate or duplicate faces, then write the mesh as OBJ.
    Repair {
        /// An OBJ file or a built-in mesh name.
        input: String,
        /// Output OBJ file.
        #[arg(short, long)]
        output: PathBuf,
        /// Largest hole, in boundary edges, to close.
        #[arg(long, default_value_t = 1000)]
        max_hole_edges: usize,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Fracture methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Method {
    /// Repeated plane cuts (thesis 3.4).
    Planar,
    /// 3D Voronoi cells of random sites inside the mesh (clustered at --impact if given).
    Voronoi,
    /// A radial and concentric glass pattern placed at the impact point, through the
    /// thickness of a thin object (thesis 4).
    Glass,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Planar => "planar",
            Method::Voronoi => "voronoi",
            Method::Glass => "glass",
        }
    }
}

/// The centre of mass of a solid.
fn solid_centre(solid: &Solid) -> [f64; 3] {
    shardkit::mass_properties(solid.mesh()).centroid
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{s}': {e}"))?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| format!("'{s}': expected 3 numbers X,Y,Z"))
}

fn parse_plane(s: &str) -> Result<[f64; 6], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{s}': {e}"))?;
    <[f64; 6]>::try_from(v.as_slice())
        .map_err(|_| format!("'{s}': expected 6 numbers PX,PY,PZ,NX,NY,NZ"))
}

fn load(input: &str) -> Result<Mesh, String> {
    if let Some(name) = input.strip_prefix("builtin:") {
        return builtin::builtin(name).ok_or_else(|| {
            format!(
                "unknown built-in mesh '{name}' (known: {})",
                builtin::BUILTIN_NAMES.join(", ")
            )
        });
    }
    obj::read_obj_merged(Path::new(input)).map_err(|e| e.to_string())
}

/// Loads an input, repaired first (holes closed, bad faces dropped) if asked.
fn load_repaired(input: &str, do_repair: bool) -> Result<Mesh, String> {
    let mesh = load(input)?;
    if !do_repair {
        return Ok(mesh);
    }
    repair(&mesh, &RepairOptions::default())
        .map(|(m, _)| m)
        .map_err(|e| format!("{input}: {e}"))
}

/// The objects of an input: a built-in mesh is one object.
fn load_objects(input: &str) -> Result<Vec<(String, Mesh)>, String> {
    if input.starts_with("builtin:") {
        return Ok(vec![(input.to_string(), load(input)?)]);
    }
    obj::read_obj(Path::new(input)).map_err(|e| e.to_string())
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

fn run(cli: Cli) -> Result<bool, String> {
    match cli.command {
        Command::Validate {
            input,
            strict,
            json,
        } => {
            // A file of several objects (pieces) is valid when every object is.
            let objects = load_objects(&input)?;
            let reports: Vec<(String, MeshReport, Vec<String>)> = objects
                .iter()
                .map(|(n, m)| {
                    let r = inspect(m);
                    let p = problems(&r);
                    (n.clone(), r, p)
                })
                .collect();
            let ok = reports.iter().all(|(_, _, p)| p.is_empty());
            if json {
                let objs: Vec<Value> = reports
                    .iter()
                    .map(|(n, r, p)| {
                        let mut v = report_json(r);
                        v["name"] = json!(n);
                        v["problems"] = json!(p);
                        v["warnings"] = json!(warnings(r));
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
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                outln!("{input}: {} object(s)", reports.len());
                for (n, r, probs) in &reports {
                    outln!(
                        "  {n}: {} vertices ({} positions), {} triangles, {} component(s)",
                        r.vertices,
                        r.points,
                        r.triangles,
                        r.components
                    );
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
        Command::Fracture {
            input,
            method,
            pieces,
            seed,
            impact,
            radius,
            falloff,
            normal,
            axes,
            repair: do_repair,
            output,
            json,
        } => {
            let mesh = load_repaired(&input, do_repair)?;
            let (lo, hi) = mesh.bounds();
            let size = (0..3)
                .map(|k| hi[k] as f64 - lo[k] as f64)
                .fold(0.0, f64::max);
            let point = match (impact, radius) {
                (Some(p), Some(r)) => CutPoint::NearImpact {
                    point: p,
                    radius: r,
                },
                (Some(p), None) => CutPoint::Impact(p),
                (None, None) => CutPoint::Centre,
                (None, Some(_)) => return Err("--radius needs --impact".into()),
            };
            if let Some(c) = axes.chars().find(|c| !"xyz".contains(*c)) {
                return Err(format!("--axes: '{c}' is not one of x, y, z"));
            }
            let normals = Normals::Axes {
                x: axes.contains('x'),
                y: axes.contains('y'),
                z: axes.contains('z'),
            };
            let solid = Solid::new(mesh).map_err(|e| {
                format!("{input}: {e}; fracture needs a closed mesh (try --repair)")
            })?;
            let how = match method {
                Method::Planar => FractureMethod::Planar(PlanarOptions {
                    pieces,
                    seed,
                    point,
                    normals,
                    ..PlanarOptions::default()
                }),
                Method::Voronoi => FractureMethod::Voronoi(VoronoiOptions {
                    sites: match impact {
                        Some(point) => Sites::Radial {
                            count: pieces,
                            point,
                            radius: radius.unwrap_or(0.5 * size),
                            falloff,
                        },
                        None => Sites::Uniform { count: pieces },
                    },
                    seed,
                    ..VoronoiOptions::default()
                }),
                Method::Glass => {
                    let pattern = GlassPattern::radial(&PatternOptions {
                        seed,
                        ..PatternOptions::with_sites(pieces)
                    })
                    .map_err(|e| format!("--pieces: {e}"))?;
                    let impact = impact.unwrap_or(solid_centre(&solid));
                    FractureMethod::Glass(
                        pattern,
                        GlassOptions {
                            impact,
                            radius: radius.unwrap_or(0.5 * size),
                            normal,
                            ..GlassOptions::default()
                        },
                    )
                }
            };
            let start = Instant::now();
            let frags = fracture(&solid, &how).map_err(|e| format!("{input}: {e}"))?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            if let Some(out) = &output {
                let names: Vec<String> =
                    (0..frags.len()).map(|i| format!("fragment_{i}")).collect();
                let refs: Vec<(String, &Mesh)> = names
                    .iter()
                    .cloned()
                    .zip(frags.iter().map(|f| f.mesh()))
                    .collect();
                obj::write_obj(out, &refs).map_err(|e| format!("{}: {e}", out.display()))?;
            }
            if json {
                let v = json!({
                    "input": input,
                    "method": method.name(),
                    "pieces_asked": pieces,
                    "seed": seed,
                    "fracture_ms": ms,
                    "output": output.as_ref().map(|o| o.display().to_string()),
                    "fragments": frags.iter().map(|f| json!({
                        "vertices": f.mesh().vertex_count(),
                        "triangles": f.mesh().triangle_count(),
                        "volume": f.mass.volume,
                        "centroid": f.mass.centroid,
                        "id": f.id,
                        "parent": f.parent,
                        "depth": f.depth,
                    })).collect::<Vec<_>>(),
                });
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                let tris: usize = frags.iter().map(|f| f.mesh().triangle_count()).sum();
                outln!(
                    "{input}: {} fragments ({tris} triangles) in {ms:.3} ms",
                    frags.len()
                );
                if let Some(o) = &output {
                    outln!("  wrote {}", o.display());
                }
            }
            Ok(true)
        }
        Command::Repair {
            input,
            output,
            max_hole_edges,
            json,
        } => {
            let mesh = load(&input)?;
            let (fixed, rep) =
                repair(&mesh, &RepairOptions { max_hole_edges }).map_err(|e| e.to_string())?;
            obj::write_obj(&output, &[("repaired".to_string(), &fixed)])
                .map_err(|e| format!("{}: {e}", output.display()))?;
            let r = inspect(&fixed);
            if json {
                let v = json!({
                    "input": input,
                    "output": output.display().to_string(),
                    "degenerate_removed": rep.degenerate_removed,
                    "duplicates_removed": rep.duplicates_removed,
                    "holes_closed": rep.holes_closed,
                    "holes_left": rep.holes_left,
                    "triangles_added": rep.triangles_added,
                    "result": report_json(&r),
                });
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                outln!(
                    "{input}: removed {} degenerate and {} duplicate triangles, closed {} holes ({} triangles), left {} open",
                    rep.degenerate_removed, rep.duplicates_removed, rep.holes_closed, rep.triangles_added, rep.holes_left
                );
                outln!(
                    "  now closed: {}, oriented: {}, volume {:.6e}; wrote {}",
                    yes(r.closed),
                    yes(r.oriented),
                    r.volume,
                    output.display()
                );
            }
            Ok(true)
        }
        Command::Slice {
            input,
            plane,
            output,
            keep_islands,
            repair: do_repair,
            json,
        } => {
            let mesh = load_repaired(&input, do_repair)?;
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
            let split =
                plane_split(&mesh, &plane, &CutOptions::default()).map_err(|e| e.to_string())?;
            let mut pieces = Vec::new();
            for (side, m) in [("below", split.below), ("above", split.above)] {
                let Some(m) = m else { continue };
                let parts = if keep_islands {
                    vec![m]
                } else {
                    split_islands(&m)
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
            if let Some(out) = &output {
                let refs: Vec<(String, &Mesh)> =
                    pieces.iter().map(|(n, m)| (n.clone(), m)).collect();
                obj::write_obj(out, &refs).map_err(|e| format!("{}: {e}", out.display()))?;
            }
            let rel = (total - input_volume).abs() / input_volume.abs().max(f64::MIN_POSITIVE);
            if json {
                let v = json!({
                    "input": input,
                    "plane": [px, py, pz, nx, ny, nz],
                    "cut_ms": ms,
                    "input_volume": input_volume,
                    "pieces_volume": total,
                    "volume_relative_error": rel,
                    "valid": all_ok,
                    "output": output.as_ref().map(|o| o.display().to_string()),
                    "pieces": pieces.iter().zip(&reports).map(|((n, _), r)| {
                        let mut v = report_json(r);
                        v["name"] = json!(n);
                        v["problems"] = json!(problems(r));
                        v
                    }).collect::<Vec<_>>(),
                });
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?
                );
            } else {
                outln!(
                    "{input}: {} triangles cut into {} pieces in {ms:.3} ms",
                    mesh.triangle_count(),
                    pieces.len()
                );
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
                outln!(
                    "  volume: input {input_volume:.6e}, pieces {total:.6e} (relative error {rel:.1e})"
                );
                if let Some(o) = &output {
                    outln!("  wrote {}", o.display());
                }
            }
            Ok(all_ok)
        }
    }
}

fn yes(b: bool) -> &'static str {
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
