//! One fracture job: read an input, break each of its objects, write the fragments and
//! a preview. Used by `shardkit fracture FILE` and by each file of a batch.

use crate::{load, outln, parse_point, print_json, repair_scene};
use serde_json::{json, Value};
use shardkit::{
    fracture, fragment_bonds, Bond, BondOptions, CutPoint, Fragment, GlassOptions, GlassPattern,
    Method as FractureMethod, Normals, PatternOptions, PlanarOptions, Sites, Solid, VoronoiOptions,
};
use shardkit_io::{
    bonds_json, write_pieces, write_preview, FragmentInfo, Group, Piece, PreviewOptions,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Fracture methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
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

/// How to break each object, and what to write besides the fragments.
#[derive(Clone, Debug, clap::Args)]
pub struct FractureArgs {
    /// How to break it.
    #[arg(long, value_enum, default_value_t = Method::Planar)]
    pub method: Method,
    /// How many fragments per object: at least this many for planar; the number of
    /// sites for voronoi; about this many pattern sites for glass.
    #[arg(long, default_value_t = 8)]
    pub pieces: usize,
    /// Seed of the random planes or sites.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Impact point X,Y,Z. Planar: cuts pass through it (or near it, with --radius).
    /// Voronoi: sites cluster within --radius of it. Glass: the pattern's centre
    /// (default: the centre of mass).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub impact: Option<[f64; 3]>,
    /// Planar: cuts pass within this distance of the impact point. Voronoi: sites lie
    /// within it (default: half the mesh's size). Glass: the pattern's radius
    /// (default: half the pane's size).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Voronoi with --impact: how strongly sites cluster at the impact point (0 or more).
    #[arg(long, default_value_t = 1.0)]
    pub falloff: f64,
    /// Glass: the pane's normal X,Y,Z (default: its thin direction).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub normal: Option<[f64; 3]>,
    /// Axes the plane normals may use, e.g. "xz" for a wall standing in the xz plane.
    #[arg(long, default_value = "xyz")]
    pub axes: String,
    /// Repair first (merge vertices, drop bad faces, orient, close holes).
    #[arg(long)]
    pub repair: bool,
    #[command(flatten)]
    pub weld: crate::WeldArgs,
    /// Break all objects of the file as one solid instead of each on its own.
    #[arg(long)]
    pub merge: bool,
    /// Density for the mass written in each fragment's glTF extras.
    #[arg(long, default_value_t = 1.0)]
    pub density: f64,
    /// Write each fragment's convex hull as a collider mesh (glTF output).
    #[arg(long)]
    pub colliders: bool,
    /// Most points of each collider hull.
    #[arg(long, default_value_t = 64)]
    pub hull_points: usize,
    /// Find the bonds between fragments (shared cap area, centroid, normal) and write them
    /// into each object's glTF node `extras` (`shardkit_bonds`) and into OUTPUT.bonds.json.
    #[arg(long)]
    pub bonds: bool,
    /// Write an exploded preview PNG here (for a folder input: a folder of PNGs).
    #[arg(long)]
    pub preview: Option<PathBuf>,
}

/// What a job made.
pub struct JobResult {
    /// Each object's name and fragments.
    pub objects: Vec<(String, Vec<Fragment>)>,
    /// Time spent checking (welding and validating) the input as a `Solid`, in ms.
    pub check_ms: f64,
    /// Time spent breaking the checked solids, in ms (the check not included).
    pub fracture_ms: f64,
    /// Each object's bonds (empty unless `--bonds`).
    pub bonds: Vec<Vec<Bond>>,
    /// Time spent finding bonds, in ms.
    pub bonds_ms: f64,
    /// Time spent writing the output file, in ms.
    pub write_ms: f64,
    /// The output file's size and node count.
    pub written: Option<shardkit_io::WriteStats>,
}

impl JobResult {
    pub fn fragment_count(&self) -> usize {
        self.objects.iter().map(|(_, f)| f.len()).sum()
    }

    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .flat_map(|(_, f)| f)
            .map(|f| f.mesh().triangle_count())
            .sum()
    }
}

fn method_for(args: &FractureArgs, solid: &Solid) -> Result<FractureMethod, String> {
    let (lo, hi) = solid.mesh().bounds();
    let size = (0..3)
        .map(|k| hi[k] as f64 - lo[k] as f64)
        .fold(0.0, f64::max);
    let point = match (args.impact, args.radius) {
        (Some(p), Some(r)) => CutPoint::NearImpact {
            point: p,
            radius: r,
        },
        (Some(p), None) => CutPoint::Impact(p),
        (None, None) => CutPoint::Centre,
        (None, Some(_)) => return Err("--radius needs --impact".into()),
    };
    if let Some(c) = args.axes.chars().find(|c| !"xyz".contains(*c)) {
        return Err(format!("--axes: '{c}' is not one of x, y, z"));
    }
    let normals = Normals::Axes {
        x: args.axes.contains('x'),
        y: args.axes.contains('y'),
        z: args.axes.contains('z'),
    };
    Ok(match args.method {
        Method::Planar => FractureMethod::Planar(PlanarOptions {
            pieces: args.pieces,
            seed: args.seed,
            point,
            normals,
            ..PlanarOptions::default()
        }),
        Method::Voronoi => FractureMethod::Voronoi(VoronoiOptions {
            sites: match args.impact {
                Some(point) => Sites::Radial {
                    count: args.pieces,
                    point,
                    radius: args.radius.unwrap_or(0.5 * size),
                    falloff: args.falloff,
                },
                None => Sites::Uniform { count: args.pieces },
            },
            seed: args.seed,
            ..VoronoiOptions::default()
        }),
        Method::Glass => {
            let pattern = GlassPattern::radial(&PatternOptions {
                seed: args.seed,
                ..PatternOptions::with_sites(args.pieces)
            })
            .map_err(|e| format!("--pieces: {e}"))?;
            let impact = args
                .impact
                .unwrap_or(shardkit::mass_properties(solid.mesh()).centroid);
            FractureMethod::Glass(
                pattern,
                GlassOptions {
                    impact,
                    radius: args.radius.unwrap_or(0.5 * size),
                    normal: args.normal,
                    ..GlassOptions::default()
                },
            )
        }
    })
}

/// Breaks `input`'s objects, writes `output` (if any) and the preview (to `preview`).
pub fn run_job(
    input: &str,
    args: &FractureArgs,
    output: Option<&Path>,
    preview: Option<&Path>,
) -> Result<JobResult, String> {
    if !(args.density.is_finite() && args.density > 0.0) {
        return Err(format!("--density {}: must be positive", args.density));
    }
    let weld = args.weld.weld()?;
    let mut scene = load(input)?;
    if args.repair {
        let options = shardkit::RepairOptions {
            weld,
            ..shardkit::RepairOptions::default()
        };
        repair_scene(input, &mut scene, &options)?;
    }
    let targets: Vec<(String, shardkit::Mesh)> = if args.merge && scene.objects.len() > 1 {
        let name = Path::new(input)
            .file_stem()
            .map_or("merged".into(), |s| s.to_string_lossy().into_owned());
        vec![(name, scene.merged().map_err(|e| format!("{input}: {e}"))?)]
    } else {
        scene
            .objects
            .iter()
            .map(|o| (o.name.clone(), o.mesh.clone()))
            .collect()
    };
    let single = targets.len() == 1;
    let (mut check_ms, mut fracture_ms) = (0.0, 0.0);
    let mut objects = Vec::new();
    let (mut bonds, mut bonds_ms) = (Vec::new(), 0.0);
    for (name, mesh) in targets {
        let start = Instant::now();
        let solid = Solid::with_options(mesh, &shardkit::SolidOptions { weld }).map_err(|e| {
            let what = if single {
                String::new()
            } else {
                format!(" object {name:?}:")
            };
            format!(
                "{input}:{what} {e}; fracture needs a closed mesh ({})",
                if args.repair {
                    "even after --repair"
                } else {
                    "try --repair"
                }
            )
        })?;
        check_ms += start.elapsed().as_secs_f64() * 1e3;
        let how = method_for(args, &solid)?;
        let start = Instant::now();
        let frags = fracture(&solid, &how);
        fracture_ms += start.elapsed().as_secs_f64() * 1e3;
        let frags = frags.map_err(|e| {
            let what = if single {
                String::new()
            } else {
                format!(" object {name:?}:")
            };
            format!("{input}:{what} {e}")
        })?;
        if args.bonds {
            let start = Instant::now();
            let meshes: Vec<&shardkit::Mesh> = frags.iter().map(Fragment::mesh).collect();
            bonds.push(fragment_bonds(&meshes, &BondOptions::default()));
            bonds_ms += start.elapsed().as_secs_f64() * 1e3;
        } else {
            bonds.push(Vec::new());
        }
        objects.push((name, frags));
    }
    let piece_name = |object: &str, i: usize| {
        if single {
            format!("fragment_{i}")
        } else {
            format!("{object}_fragment_{i}")
        }
    };
    let mut write_ms = 0.0;
    let mut written = None;
    if let Some(out) = output {
        let mut groups = Vec::new();
        for ((name, frags), object_bonds) in objects.iter().zip(&bonds) {
            let mut pieces = Vec::new();
            for (i, f) in frags.iter().enumerate() {
                let colliders = if args.colliders {
                    let what = |e: &dyn std::fmt::Display| {
                        format!("{input}: the collider of {}: {e}", piece_name(name, i))
                    };
                    let hull = f.convex_hull(args.hull_points).map_err(|e| what(&e))?;
                    vec![hull.to_mesh().map_err(|e| what(&e))?]
                } else {
                    Vec::new()
                };
                pieces.push(Piece {
                    name: piece_name(name, i),
                    mesh: f.mesh(),
                    info: Some(FragmentInfo {
                        volume: f.mass.volume,
                        mass: f.mass.volume * args.density,
                        centroid: f.mass.centroid,
                        depth: f.depth,
                        id: f.id,
                        parent: f.parent,
                    }),
                    colliders,
                });
            }
            groups.push(Group {
                name: name.clone(),
                pieces,
                bonds: object_bonds.clone(),
            });
        }
        let t = Instant::now();
        written = Some(write_pieces(out, &groups, &scene).map_err(|e| e.to_string())?);
        if args.bonds {
            write_bonds_sidecar(out, &groups)?;
        }
        write_ms = t.elapsed().as_secs_f64() * 1e3;
    }
    if let Some(png) = preview {
        let meshes: Vec<&shardkit::Mesh> = objects
            .iter()
            .flat_map(|(_, f)| f)
            .map(|f| f.mesh())
            .collect();
        write_preview(png, &meshes, &scene, &PreviewOptions::default())
            .map_err(|e| e.to_string())?;
    }
    Ok(JobResult {
        objects,
        check_ms,
        fracture_ms,
        bonds,
        bonds_ms,
        write_ms,
        written,
    })
}

/// Where `--bonds` writes the bonds beside `output`: `output` with `.bonds.json` added.
pub fn bonds_sidecar(output: &Path) -> PathBuf {
    let mut name = output.as_os_str().to_owned();
    name.push(".bonds.json");
    PathBuf::from(name)
}

/// Writes each group's pieces and bonds to [`bonds_sidecar`]`(output)`.
fn write_bonds_sidecar(output: &Path, groups: &[Group]) -> Result<(), String> {
    let objects: Vec<Value> = groups
        .iter()
        .map(|g| {
            json!({
                "name": g.name,
                "pieces": g.pieces.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
                "bonds": bonds_json(g),
            })
        })
        .collect();
    let path = bonds_sidecar(output);
    let text = serde_json::to_string_pretty(&json!({ "objects": objects }))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The JSON record of a finished job.
pub fn job_json(input: &str, args: &FractureArgs, output: Option<&Path>, r: &JobResult) -> Value {
    let single = r.objects.len() == 1;
    json!({
        "input": input,
        "method": args.method.name(),
        "pieces_asked": args.pieces,
        "seed": args.seed,
        "objects": r.objects.len(),
        "check_ms": r.check_ms,
        "fracture_ms": r.fracture_ms,
        "write_ms": r.write_ms,
        "bonds": args.bonds.then(|| r.bonds.iter().map(Vec::len).sum::<usize>()),
        "bonds_ms": args.bonds.then_some(r.bonds_ms),
        "output": output.map(|o| o.display().to_string()),
        "output_bytes": r.written.map(|w| w.bytes),
        "output_nodes": r.written.map(|w| w.nodes),
        "preview": args.preview.as_ref().map(|p| p.display().to_string()),
        "fragments": r.objects.iter().flat_map(|(name, frags)| {
            frags.iter().enumerate().map(move |(i, f)| json!({
                "object": name,
                "name": if single { format!("fragment_{i}") } else { format!("{name}_fragment_{i}") },
                "vertices": f.mesh().vertex_count(),
                "triangles": f.mesh().triangle_count(),
                "volume": f.mass.volume,
                "centroid": f.mass.centroid,
                "id": f.id,
                "parent": f.parent,
                "depth": f.depth,
            }))
        }).collect::<Vec<_>>(),
    })
}

/// `shardkit fracture FILE`: one job, printed.
pub fn fracture_one(
    input: &str,
    args: &FractureArgs,
    output: Option<&Path>,
    json: bool,
) -> Result<bool, String> {
    let r = run_job(input, args, output, args.preview.as_deref())?;
    if json {
        print_json(&job_json(input, args, output, &r))?;
    } else {
        outln!(
            "{input}: {} fragments of {} object(s) ({} triangles) in {:.3} ms (input checked in {:.3} ms)",
            r.fragment_count(),
            r.objects.len(),
            r.triangle_count(),
            r.fracture_ms,
            r.check_ms
        );
        if let (Some(o), Some(w)) = (output, r.written) {
            outln!(
                "  wrote {} ({} bytes, {} nodes) in {:.3} ms",
                o.display(),
                w.bytes,
                w.nodes,
                r.write_ms
            );
        }
        if args.bonds {
            outln!(
                "  {} bonds in {:.3} ms{}",
                r.bonds.iter().map(Vec::len).sum::<usize>(),
                r.bonds_ms,
                output.map_or(String::new(), |o| format!(
                    ", written to {}",
                    bonds_sidecar(o).display()
                ))
            );
        }
        if let Some(p) = &args.preview {
            outln!("  preview {}", p.display());
        }
    }
    Ok(true)
}
