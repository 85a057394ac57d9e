//! `shardkit fracture DIR -o OUTDIR`: every mesh file below DIR, in parallel, with a
//! progress bar on a terminal and one plain line per file otherwise. A failed file is
//! reported and skipped; each output is written atomically; a summary table ends the
//! run, and the exit status is 1 if any file failed.

use crate::fracture_job::{run_job, FractureArgs};
use crate::{outln, print_json};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;
use shardkit_io::{remove_stale_temporaries, INPUT_EXTENSIONS};
use std::collections::{BTreeSet, HashMap};
use std::io::IsTerminal as _;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// The format of a batch's output files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputFormat {
    /// Binary glTF.
    Glb,
    /// glTF JSON with the buffer embedded.
    Gltf,
    /// Wavefront OBJ.
    Obj,
}

impl OutputFormat {
    fn extension(self) -> &'static str {
        match self {
            OutputFormat::Glb => "glb",
            OutputFormat::Gltf => "gltf",
            OutputFormat::Obj => "obj",
        }
    }
}

/// Mesh files below `dir` (sorted; hidden entries and `skip` left out).
fn mesh_files(dir: &Path, skip: &Path) -> Result<Vec<PathBuf>, String> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("{}: {e}", d.display()))?;
            let path = entry.path();
            if entry.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            if path.is_dir() {
                if path.canonicalize().ok().as_deref() != Some(skip) {
                    stack.push(path);
                }
            } else if path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .is_some_and(|e| INPUT_EXTENSIONS.contains(&e.as_str()))
            {
                found.push(path);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Output paths mirroring the inputs below `dir`: `a/b.obj` → `OUT/a/b.glb`, or
/// `OUT/a/b-obj.glb` where two inputs would share a name.
fn output_paths(files: &[PathBuf], dir: &Path, out: &Path, ext: &str) -> Vec<PathBuf> {
    let plain: Vec<PathBuf> = files
        .iter()
        .map(|f| {
            out.join(f.strip_prefix(dir).unwrap_or(f))
                .with_extension(ext)
        })
        .collect();
    let mut count: HashMap<&PathBuf, usize> = HashMap::new();
    for p in &plain {
        *count.entry(p).or_default() += 1;
    }
    files
        .iter()
        .zip(&plain)
        .map(|(f, p)| {
            if count[p] == 1 {
                return p.clone();
            }
            let stem = p.file_stem().unwrap_or_default().to_string_lossy();
            let src = f.extension().unwrap_or_default().to_string_lossy();
            p.with_file_name(format!("{stem}-{src}.{ext}"))
        })
        .collect()
}

/// One file's outcome.
struct Outcome {
    input: String,
    output: PathBuf,
    result: Result<(usize, usize, u64), String>,
    ms: f64,
}

pub fn run_batch(
    dir: &Path,
    out: &Path,
    args: &FractureArgs,
    format: OutputFormat,
    jobs: Option<usize>,
    json: bool,
) -> Result<bool, String> {
    if out.is_file() {
        return Err(format!(
            "{}: a folder input needs an output folder",
            out.display()
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let out_canon = out
        .canonicalize()
        .map_err(|e| format!("{}: {e}", out.display()))?;
    let files = mesh_files(dir, &out_canon)?;
    if files.is_empty() {
        return Err(format!(
            "{}: no .obj, .gltf, .glb or .ply files below it",
            dir.display()
        ));
    }
    let outputs = output_paths(&files, dir, out, format.extension());
    let previews: Option<Vec<PathBuf>> = args
        .preview
        .as_ref()
        .map(|p| output_paths(&files, dir, p, "png"));
    // An earlier run that was killed may have left temporaries: remove them.
    let folders: BTreeSet<&Path> = outputs.iter().filter_map(|p| p.parent()).collect();
    for f in folders {
        if f.is_dir() {
            remove_stale_temporaries(f).map_err(|e| format!("{}: {e}", f.display()))?;
        }
    }
    let bar = (std::io::stderr().is_terminal() && !json).then(|| {
        let b = ProgressBar::new(files.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40.cyan/blue}] {pos}/{len} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    });
    let done = Mutex::new(0usize);
    let total = files.len();
    let job = |k: usize| {
        let input = files[k].display().to_string();
        let start = Instant::now();
        let preview = previews.as_ref().map(|p| p[k].as_path());
        let result = panic::catch_unwind(AssertUnwindSafe(|| {
            run_job(&input, args, Some(&outputs[k]), preview)
        }))
        .unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("{input}: internal error (panic): {msg}"))
        })
        .map(|r| {
            (
                r.fragment_count(),
                r.triangle_count(),
                r.written.map_or(0, |w| w.bytes),
            )
        });
        let o = Outcome {
            input,
            output: outputs[k].clone(),
            result,
            ms: start.elapsed().as_secs_f64() * 1e3,
        };
        let line = match &o.result {
            Ok((f, _, _)) => format!(
                "ok     {} -> {} ({f} fragments, {:.0} ms)",
                o.input,
                o.output.display(),
                o.ms
            ),
            Err(e) => format!("FAILED {e}"),
        };
        let mut n = done.lock().unwrap_or_else(|e| e.into_inner());
        *n += 1;
        match &bar {
            Some(b) => {
                b.println(line);
                b.inc(1);
            }
            None if !json => eprintln!("[{}/{total}] {line}", *n),
            None => {}
        }
        o
    };
    let threads = jobs.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("--jobs {threads}: {e}"))?;
    let outcomes: Vec<Outcome> =
        pool.install(|| (0..files.len()).into_par_iter().map(job).collect());
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let failed = outcomes.iter().filter(|o| o.result.is_err()).count();
    if json {
        print_json(&json!({
            "input": dir.display().to_string(),
            "output": out.display().to_string(),
            "files": outcomes.iter().map(|o| match &o.result {
                Ok((f, t, b)) => json!({
                    "input": o.input, "ok": true, "output": o.output.display().to_string(),
                    "fragments": f, "triangles": t, "bytes": b, "ms": o.ms,
                }),
                Err(e) => json!({"input": o.input, "ok": false, "error": e, "ms": o.ms}),
            }).collect::<Vec<_>>(),
            "ok": outcomes.len() - failed,
            "failed": failed,
        }))?;
    } else {
        let width = outcomes
            .iter()
            .map(|o| o.input.len())
            .max()
            .unwrap_or(4)
            .max(4);
        outln!(
            "{:<width$}  {:<6}  {:>9}  {:>9}  {:>10}  {:>8}",
            "file",
            "status",
            "fragments",
            "triangles",
            "bytes",
            "ms"
        );
        for o in &outcomes {
            match &o.result {
                Ok((f, t, b)) => outln!(
                    "{:<width$}  {:<6}  {f:>9}  {t:>9}  {b:>10}  {:>8.0}",
                    o.input,
                    "ok",
                    o.ms
                ),
                Err(e) => {
                    let short = e.strip_prefix(&format!("{}: ", o.input)).unwrap_or(e);
                    outln!("{:<width$}  {:<6}  {short}", o.input, "FAILED")
                }
            }
        }
        outln!(
            "{} files: {} ok, {failed} failed; outputs in {}",
            outcomes.len(),
            outcomes.len() - failed,
            out.display()
        );
    }
    Ok(failed == 0)
}
