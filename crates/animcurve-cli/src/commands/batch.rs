//! `animcurve batch fit|compress|convert`: one command over a motion library.
//!
//! Inputs are files, folders (searched recursively for the clips the job reads) and list
//! files (`.txt` or `.list`: one path a line, relative to the list's folder; `#` comments).
//! Each clip's output mirrors its place under the folder (or list) it came from, inside
//! `-o OUTDIR`. Clips run in parallel on every core (rayon), each read, processed,
//! written and freed in turn, so memory holds one clip per worker whatever the library's
//! size. Each clip is the single command on that file, so its output is byte for byte
//! what `animcurve fit FILE -o OUT` writes.
//!
//! `OUTDIR/batch-report.jsonl` gets one line per clip as it finishes (clip, output,
//! status, channels, frames, keys or bytes, ratio, max error and where, seconds, error);
//! `OUTDIR/batch-report.csv` is the same table, written at the end. A clip whose output is
//! newer than its input and whose last report line says `done` is skipped (`--force`
//! redoes it), so a killed run restarts where it stopped; outputs are written atomically,
//! so a kill leaves no half file. A clip that fails is reported with its error and the run
//! goes on; the exit status is the number of failed clips (at most 100).

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Instant, SystemTime};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::build::{FitOptions, Outcome};
use super::compress::CompressOptions;
use super::convert::{ConvertArgs, ConvertOptions};
use super::{message, Result};

/// The report files' names inside the output folder.
const JSONL: &str = "batch-report.jsonl";
const CSV: &str = "batch-report.csv";

/// Arguments of `animcurve batch`.
#[derive(clap::Args, Debug)]
pub struct BatchArgs {
    #[command(subcommand)]
    job: BatchJob,
}

/// What to do with every clip.
#[derive(clap::Subcommand, Debug)]
enum BatchJob {
    /// Fit keyframes to every clip (as `animcurve fit`); outputs .anim, or --to glb / gltf.
    Fit {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        options: FitOptions,
        /// The outputs' extension: anim, glb or gltf.
        #[arg(long, default_value = "anim")]
        to: String,
    },
    /// Compress every clip (as `animcurve compress`) into .acz files.
    Compress {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        options: CompressOptions,
    },
    /// Convert every clip (as `animcurve convert`) to --to's format.
    Convert {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        options: ConvertOptions,
        /// The outputs' extension: anim, glb, gltf, usda, csv, bvh or acz.
        #[arg(long)]
        to: String,
    },
}

/// What every batch job takes.
#[derive(clap::Args, Debug)]
struct Common {
    /// Clip files, folders (searched recursively) and list files (.txt, .list).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The output folder (made if missing); outputs mirror the inputs' tree inside it.
    #[arg(short, long)]
    output: PathBuf,
    /// Redo clips a previous run finished.
    #[arg(long)]
    force: bool,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
}

/// One line of the report.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Record {
    clip: String,
    output: String,
    status: String,
    channels: usize,
    frames: usize,
    size: usize,
    unit: String,
    ratio: Option<f64>,
    max_error: Option<f64>,
    worst_channel: Option<String>,
    worst_time: Option<f64>,
    seconds: f64,
    error: Option<String>,
}

/// One clip to process: where it is and where its output goes.
struct Job {
    input: PathBuf,
    output: PathBuf,
}

/// The extensions a job reads when searching folders.
fn reads(job: &BatchJob) -> &'static [&'static str] {
    match job {
        BatchJob::Fit { .. } => &["bvh", "anim", "glb", "gltf", "usda"],
        BatchJob::Compress { .. } => &["bvh", "anim", "acz", "glb", "gltf", "usda"],
        BatchJob::Convert { .. } => &["bvh", "anim", "acz", "glb", "gltf", "usda"],
    }
}

fn has_extension(path: &Path, exts: &[&str]) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| exts.iter().any(|x| x.eq_ignore_ascii_case(e)))
}

/// Every clip file under `dir`, sorted (so runs and reports are in one order).
fn walk(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| message(format!("{}: cannot read the folder: {e}", dir.display())))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            walk(&p, exts, out)?;
        } else if has_extension(&p, exts) {
            out.push(p);
        }
    }
    Ok(())
}

/// The clips the inputs name, each with the folder its output path is taken relative to.
fn gather(inputs: &[PathBuf], exts: &[&str]) -> Result<Vec<(PathBuf, PathBuf)>> {
    let mut found = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut files = Vec::new();
            walk(input, exts, &mut files)?;
            found.extend(files.into_iter().map(|f| (f, input.clone())));
        } else if has_extension(input, &["txt", "list"]) {
            let text = animcurve_io::read_text(input)?;
            let base = input.parent().unwrap_or(Path::new("")).to_path_buf();
            for line in text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
            {
                let path = base.join(line);
                if path.is_dir() {
                    let mut files = Vec::new();
                    walk(&path, exts, &mut files)?;
                    found.extend(files.into_iter().map(|f| (f, base.clone())));
                } else {
                    found.push((path, base.clone()));
                }
            }
        } else if input.is_file() {
            found.push((input.clone(), input.parent().unwrap_or(Path::new("")).to_path_buf()));
        } else {
            return Err(message(format!("{}: no such file or folder", input.display())));
        }
    }
    Ok(found)
}

/// The output for `input` found under `base`: its path below `base` inside `out_dir`,
/// with the output's extension.
fn mirrored(input: &Path, base: &Path, out_dir: &Path, extension: &str) -> PathBuf {
    let relative = input
        .strip_prefix(base)
        .map(Path::to_path_buf)
        .unwrap_or_else(|_| input.file_name().map(PathBuf::from).unwrap_or_default());
    out_dir.join(relative).with_extension(extension)
}

/// The last report line of each clip a previous run wrote.
fn previous(report: &Path) -> HashMap<String, Record> {
    let Ok(text) = std::fs::read_to_string(report) else {
        return HashMap::new();
    };
    text.lines()
        .filter_map(|l| serde_json::from_str::<Record>(l).ok())
        .map(|r| (r.clip.clone(), r))
        .collect()
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// `animcurve batch`: returns the number of clips that failed.
pub fn batch(args: &BatchArgs) -> Result<usize> {
    let (common, extension) = match &args.job {
        BatchJob::Fit { common, to, .. } => (common, to.trim_start_matches('.').to_ascii_lowercase()),
        BatchJob::Compress { common, .. } => (common, "acz".to_string()),
        BatchJob::Convert { common, to, .. } => (common, to.trim_start_matches('.').to_ascii_lowercase()),
    };
    let allowed: &[&str] = match &args.job {
        BatchJob::Fit { .. } => &["anim", "glb", "gltf"],
        BatchJob::Compress { .. } => &["acz"],
        BatchJob::Convert { .. } => &["anim", "glb", "gltf", "usda", "csv", "bvh", "acz"],
    };
    if !allowed.contains(&extension.as_str()) {
        return Err(message(format!(
            "--to: expected one of {}, found '{extension}'",
            allowed.join(", ")
        )));
    }
    // The output folder may sit inside an input folder: its files are not inputs.
    let out_canonical = std::fs::canonicalize(&common.output).ok();
    let found: Vec<(PathBuf, PathBuf)> = gather(&common.inputs, reads(&args.job))?
        .into_iter()
        .filter(|(f, _)| {
            let inside = |o: &PathBuf| std::fs::canonicalize(f).is_ok_and(|c| c.starts_with(o));
            !out_canonical.as_ref().is_some_and(inside)
        })
        .collect();
    if found.is_empty() {
        return Err(message(format!(
            "no clips found in the inputs (looking for .{} files)",
            reads(&args.job).join(", .")
        )));
    }
    let out_dir = &common.output;
    std::fs::create_dir_all(out_dir)
        .map_err(|e| message(format!("{}: cannot make the folder: {e}", out_dir.display())))?;
    let mut jobs: Vec<Job> = Vec::new();
    let mut seen: HashMap<PathBuf, PathBuf> = HashMap::new();
    for (input, base) in found {
        let output = mirrored(&input, &base, out_dir, &extension);
        if let Some(other) = seen.insert(output.clone(), input.clone()) {
            if other != input {
                return Err(message(format!(
                    "{} and {} would both write {}; give them from folders that keep them apart",
                    other.display(),
                    input.display(),
                    output.display()
                )));
            }
            continue;
        }
        jobs.push(Job { input, output });
    }
    let report_path = out_dir.join(JSONL);
    let mut records = previous(&report_path);
    let done_before = |job: &Job| -> bool {
        let Some(r) = records.get(&job.input.display().to_string()) else {
            return false;
        };
        match (modified(&job.output), modified(&job.input)) {
            (Some(out), Some(inp)) => r.status == "done" && out >= inp,
            _ => false,
        }
    };
    let (todo, skipped): (Vec<&Job>, Vec<&Job>) = jobs.iter().partition(|j| common.force || !done_before(j));
    let report = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&report_path)
        .map_err(|e| message(format!("{}: cannot open the report: {e}", report_path.display())))?;
    let report = Mutex::new(report);
    super::build::set_quiet(true);
    let bar = indicatif::ProgressBar::new(todo.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "batch {bar:40} {pos}/{len} clips, {elapsed_precise} elapsed, {eta} left {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let started = Instant::now();
    let run = |job: &&Job| -> Record {
        let clip_started = Instant::now();
        let outcome =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| one(&args.job, &job.input, &job.output)))
                .unwrap_or_else(|_| {
                    Err(message(
                        "internal error while processing this clip (see the line above)",
                    ))
                });
        let mut record = Record {
            clip: job.input.display().to_string(),
            output: job.output.display().to_string(),
            seconds: clip_started.elapsed().as_secs_f64(),
            unit: if matches!(args.job, BatchJob::Fit { .. }) {
                "keys"
            } else {
                "bytes"
            }
            .to_string(),
            ..Record::default()
        };
        match outcome {
            Ok(o) => {
                record.status = "done".to_string();
                record.channels = o.channels;
                record.frames = o.frames;
                record.size = o.size;
                record.ratio = o.ratio;
                if let Some((e, channel, t)) = o.worst {
                    (record.max_error, record.worst_channel, record.worst_time) = (Some(e), Some(channel), Some(t));
                }
            }
            Err(e) => {
                record.status = "failed".to_string();
                record.error = Some(e.to_string());
            }
        }
        if let Ok(line) = serde_json::to_string(&record) {
            if let Ok(mut file) = report.lock() {
                // One line a clip, flushed at once: a killed run keeps what it finished.
                let _ = writeln!(file, "{line}").and_then(|_| file.flush());
            }
        }
        bar.inc(1);
        record
    };
    let threads = common.jobs.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| message(format!("--jobs {threads}: cannot start the workers: {e}")))?;
    let finished: Vec<Record> = pool.install(|| todo.par_iter().map(run).collect());
    bar.finish_and_clear();
    super::build::set_quiet(false);
    let seconds = started.elapsed().as_secs_f64();
    for r in &finished {
        records.insert(r.clip.clone(), r.clone());
    }
    // The CSV: every clip of this run's inputs, with its latest line.
    let rows: Vec<&Record> = jobs
        .iter()
        .filter_map(|j| records.get(&j.input.display().to_string()))
        .collect();
    animcurve_io::write_atomic(&out_dir.join(CSV), csv(&rows).as_bytes())?;
    print!("{}", summary(&finished, skipped.len(), seconds, &out_dir.join(CSV)));
    Ok(finished.iter().filter(|r| r.status == "failed").count())
}

/// One clip through the single command.
fn one(job: &BatchJob, input: &Path, output: &Path) -> Result<Outcome> {
    if let Some(dir) = output.parent() {
        std::fs::create_dir_all(dir).map_err(|e| message(format!("{}: cannot make the folder: {e}", dir.display())))?;
    }
    match job {
        BatchJob::Fit { options, .. } => super::build::fit_file(input, output, options),
        BatchJob::Compress { options, .. } => super::compress::compress_file(input, output, options),
        BatchJob::Convert { options, .. } => super::convert::convert_file(&ConvertArgs {
            input: input.to_path_buf(),
            output: output.to_path_buf(),
            options: options.clone(),
        }),
    }
}

fn csv(rows: &[&Record]) -> String {
    let mut out = String::from(
        "clip,output,status,channels,frames,size,unit,ratio,max_error,worst_channel,worst_time,seconds,error\n",
    );
    let num = |x: Option<f64>| x.map(animcurve::format_f64).unwrap_or_default();
    for r in rows {
        let fields = [
            r.clip.clone(),
            r.output.clone(),
            r.status.clone(),
            r.channels.to_string(),
            r.frames.to_string(),
            r.size.to_string(),
            r.unit.clone(),
            num(r.ratio),
            num(r.max_error),
            r.worst_channel.clone().unwrap_or_default(),
            num(r.worst_time),
            format!("{:.3}", r.seconds),
            r.error.clone().unwrap_or_default(),
        ];
        for (i, f) in fields.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            animcurve_io::table::csv_field(&mut out, f);
        }
        out.push('\n');
    }
    out
}

/// The table printed at the end.
fn summary(finished: &[Record], skipped: usize, seconds: f64, csv_path: &Path) -> String {
    use std::fmt::Write as _;
    let done: Vec<&Record> = finished.iter().filter(|r| r.status == "done").collect();
    let failed: Vec<&Record> = finished.iter().filter(|r| r.status == "failed").collect();
    let samples: usize = done.iter().map(|r| r.frames * r.channels).sum();
    let size: usize = done.iter().map(|r| r.size).sum();
    let unit = done.first().map_or("keys", |r| r.unit.as_str());
    let mut out = String::new();
    let _ = writeln!(out, "{:<10} {:>8}", "clips", "count");
    let _ = writeln!(out, "{:<10} {:>8}", "done", done.len());
    let _ = writeln!(out, "{:<10} {:>8}", "skipped", skipped);
    let _ = writeln!(out, "{:<10} {:>8}", "failed", failed.len());
    let _ = writeln!(
        out,
        "{} samples -> {size} {unit} in {:.3} s ({:.2} clips/s, {:.2} M samples/s)",
        samples,
        seconds,
        done.len() as f64 / seconds.max(1e-9),
        samples as f64 / seconds.max(1e-9) / 1e6
    );
    if let Some(w) = done
        .iter()
        .filter(|r| r.max_error.is_some())
        .max_by(|a, b| a.max_error.unwrap_or(0.0).total_cmp(&b.max_error.unwrap_or(0.0)))
    {
        let _ = writeln!(
            out,
            "largest error: {} in {} ({} at t={})",
            animcurve::format_f64(w.max_error.unwrap_or(0.0)),
            w.clip,
            w.worst_channel.as_deref().unwrap_or("?"),
            animcurve::format_f64(w.worst_time.unwrap_or(0.0))
        );
    }
    for r in failed.iter().take(10) {
        let _ = writeln!(out, "failed: {}: {}", r.clip, r.error.as_deref().unwrap_or(""));
    }
    if failed.len() > 10 {
        let _ = writeln!(out, "failed: and {} more (see the report)", failed.len() - 10);
    }
    let _ = writeln!(out, "report: {}", csv_path.display());
    out
}
