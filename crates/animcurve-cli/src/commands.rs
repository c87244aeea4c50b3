//! The subcommands. Each returns `Err` with a message meant for the user.

use animcurve::Playback;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use animcurve::skeleton::Skeleton;
use animcurve::{format::write_f64, format_f64, AnyChannel, Channel, Clip, Query, TangentRule};
use animcurve_io::anim;
use animcurve_io::registry::{output_format, Format};
use animcurve_io::table::{self, json_number};
use animcurve_io::FormatError;

/// A message for the user; the binary prints it after `animcurve: `.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// Anything else, already worded for the user.
    #[error("{0}")]
    Message(String),
}

type Result<T> = std::result::Result<T, CliError>;

fn message(text: impl Into<String>) -> CliError {
    CliError::Message(text.into())
}

/// Load any file the project reads as a clip, by its content (the registry of
/// `animcurve-io`; the extension does not matter).
pub fn load(path: &Path) -> Result<Clip> {
    Ok(animcurve_io::registry::load_clip(path)?)
}

fn distinct_rules(ch: &Channel) -> String {
    let mut seen: Vec<TangentRule> = Vec::new();
    for k in ch.keys() {
        for r in [k.rule_in, k.rule_out] {
            if !seen.contains(&r) {
                seen.push(r);
            }
        }
    }
    let names: Vec<&str> = seen.iter().map(|r| r.name()).collect();
    if names.is_empty() {
        "-".to_string()
    } else {
        names.join(",")
    }
}

fn range_text(range: Option<(f64, f64)>) -> String {
    range.map_or_else(
        || "-".to_string(),
        |(a, b)| format!("{} .. {}", format_f64(a), format_f64(b)),
    )
}

/// How a channel reads, for `info`: its key count and rules, samples, or formula.
fn channel_summary(ch: &AnyChannel) -> (usize, String) {
    match ch {
        AnyChannel::Keyframe(c) => (c.len(), distinct_rules(c)),
        AnyChannel::Raw(r) => (
            r.len(),
            format!("{}, a sample every {} s", r.interpolation(), format_f64(r.period())),
        ),
        AnyChannel::Expression(e) => (0, format!("= {}", e.source())),
        AnyChannel::Compressed(c) => (c.len(), format!("{}, {} bytes", c.method(), c.bytes())),
    }
}

/// The `info` table for a clip's channels.
pub fn info_table(clip: &Clip) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "range: {}", range_text(Some(clip.range())));
    let _ = writeln!(out, "channels: {}", clip.len());
    let width = clip.names().iter().map(|n| n.len()).max().unwrap_or(4).max(4);
    let _ = writeln!(
        out,
        "{:<7} {:<width$} {:<10} {:>5}  {:<13} {:<13} {:<18} rules",
        "channel", "name", "kind", "keys", "before", "after", "key range"
    );
    for (i, (name, ch)) in clip.names().iter().zip(clip.channels()).enumerate() {
        let (count, how) = channel_summary(ch);
        let (before, after) = ch.extrapolation();
        let _ = writeln!(
            out,
            "{:<7} {:<width$} {:<10} {:>5}  {:<13} {:<13} {:<18} {}",
            i,
            name,
            ch.kind(),
            count,
            before.name(),
            after.name(),
            range_text(ch.key_range()),
            how
        );
    }
    out
}

/// `animcurve info FILE`.
pub fn info(file: &Path) -> Result<()> {
    let clip = load(file)?;
    print!("file: {}\n{}", file.display(), info_table(&clip));
    let compressed = clip
        .channels()
        .iter()
        .filter(|c| matches!(c, AnyChannel::Compressed(_)))
        .count();
    if compressed > 0 {
        // What a player holds in memory: the channels kept compressed (animcurve::packed).
        let packed = animcurve::packed::PackedClip::new(&clip);
        println!(
            "for playback: {} bytes in memory kept compressed ({} compressed channels), {} bytes a playing instance",
            packed.bytes(),
            compressed,
            packed.instance().bytes()
        );
    }
    Ok(())
}

/// Resolve `--channel` words (a name, or an index) against a clip.
fn select_channels(clip: &Clip, words: &[String], file: &Path) -> Result<Vec<usize>> {
    if words.is_empty() {
        return Ok((0..clip.len()).collect());
    }
    let n = clip.len();
    words
        .iter()
        .map(|w| {
            if let Some(i) = clip.index_of(w) {
                return Ok(i);
            }
            match w.parse::<usize>() {
                Ok(i) if i < n => Ok(i),
                Ok(i) => Err(message(format!(
                    "--channel {i}: {} has {n} channels (0 to {})",
                    file.display(),
                    n.saturating_sub(1)
                ))),
                Err(_) => Err(message(format!(
                    "--channel {w}: {} has no channel of that name (names look like '{}'; an index works too)",
                    file.display(),
                    clip.names().first().map_or("", String::as_str)
                ))),
            }
        })
        .collect()
}

/// Arguments of `animcurve eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// The file to read (.anim).
    file: PathBuf,
    /// Comma-separated times in seconds, e.g. 0,0.5,1.25 (NaN and inf are allowed).
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    times: Vec<String>,
    /// A file with one time per line (blank lines and lines starting with # are skipped).
    #[arg(long)]
    times_file: Option<PathBuf>,
    /// A channel to print, by name or index (repeatable; all channels when absent).
    #[arg(long = "channel", allow_hyphen_values = true)]
    channels: Vec<String>,
    /// Print the derivative (value per second) instead of the value.
    #[arg(long)]
    derivative: bool,
    /// Use the limit from the left (at a jump, the earlier key).
    #[arg(long)]
    left: bool,
    /// Print JSON: {"query", "channels", "rows": [{"time", "values"}]}; non-finite numbers are null.
    #[arg(long)]
    json: bool,
}

fn parse_time(text: &str, origin: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| message(format!("{origin}: expected a time in seconds, found '{}'", text.trim())))
}

fn gather_times(args: &EvalArgs) -> Result<Vec<f64>> {
    let mut times = Vec::new();
    for (i, t) in args.times.iter().enumerate() {
        times.push(parse_time(t, &format!("--times item {}", i + 1))?);
    }
    if let Some(path) = &args.times_file {
        let text = animcurve_io::read_text(path)?;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            times.push(parse_time(line, &format!("{}:{}", path.display(), n + 1))?);
        }
    }
    if times.is_empty() {
        return Err(message("no times given: use --times 0,0.5,1 or --times-file FILE"));
    }
    Ok(times)
}

/// `animcurve eval`.
pub fn eval(args: &EvalArgs) -> Result<()> {
    let clip = load(&args.file)?;
    let times = gather_times(args)?;
    let selected = select_channels(&clip, &args.channels, &args.file)?;
    let query = match (args.derivative, args.left) {
        (false, false) => Query::Value,
        (false, true) => Query::ValueLeft,
        (true, false) => Query::Derivative,
        (true, true) => Query::DerivativeLeft,
    };
    let out = if args.json {
        table::eval_json(&clip, &selected, &times, query)
    } else {
        table::eval_text(&clip, &selected, &times, query)
    };
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(out.as_bytes())
        .and_then(|_| stdout.flush())
        .map_err(|e| message(format!("cannot write the output: {e}")))
}

/// The accuracy options `fit` and `compress` share.
#[derive(clap::Args, Debug)]
pub struct AccuracyArgs {
    /// Maximum absolute error for every channel (positions: the file's units).
    #[arg(long, allow_hyphen_values = true)]
    tolerance: f64,
    /// Maximum error for rotation channels (degrees for BVH); defaults to --tolerance.
    #[arg(long, allow_hyphen_values = true)]
    rotation_tolerance: Option<f64>,
    /// Sample rate for keyframe inputs (frames per second).
    #[arg(long, default_value_t = 60.0, allow_hyphen_values = true)]
    rate: f64,
    /// Print every channel's row, not only the summary.
    #[arg(long)]
    verbose: bool,
}

impl AccuracyArgs {
    /// Checked: the tolerance for a channel by name (rotations may have their own).
    fn tolerance_for(&self) -> Result<impl Fn(&str) -> f64 + Sync + '_> {
        animcurve::fit::check_accuracy(self.tolerance, self.rotation_tolerance, self.rate).map_err(flag_error)?;
        Ok(animcurve::fit::tolerance_by_name(
            self.tolerance,
            self.rotation_tolerance,
        ))
    }
}

/// Arguments of `animcurve fit`.
#[derive(clap::Args, Debug)]
pub struct FitArgs {
    /// The input (.bvh or .anim).
    input: PathBuf,
    /// The fitted keyframes (.anim; channels in the input's order and units).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    accuracy: AccuracyArgs,
}

/// `animcurve fit`.
pub fn fit(args: &FitArgs) -> Result<()> {
    output_format(&args.output, "fit", &[Format::Anim])?;
    let tolerance_for = args.accuracy.tolerance_for()?;
    let clip = load(&args.input)?;
    let bar = progress_bar(clip.len(), "fitting");
    let started = std::time::Instant::now();
    let (fitted, reports) = animcurve::fit::fit_clip(&clip, tolerance_for, 1.0 / args.accuracy.rate, |_| bar.inc(1))
        .map_err(|e| message(format!("{}: {e}", args.input.display())))?;
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let channels: Vec<Channel> = fitted
        .channels()
        .iter()
        .filter_map(|c| c.as_keyframe().cloned())
        .collect();
    anim::save(
        &args.output,
        &animcurve_io::anim::AnimFile {
            range: Some(fitted.range()),
            channels,
        },
    )?;
    let samples: usize = reports.iter().map(|r| r.samples).sum();
    let keys: usize = reports.iter().map(|r| r.keys).sum();
    let worst = reports.iter().zip(clip.names()).max_by(|a, b| {
        (a.0.max_error / a.0.tolerance.max(1e-300)).total_cmp(&(b.0.max_error / b.0.tolerance.max(1e-300)))
    });
    let mut out = String::new();
    if args.accuracy.verbose {
        let _ = writeln!(
            out,
            "{:<32} {:>8} {:>7} {:>8} {:>12} {:>10}",
            "channel", "samples", "keys", "% kept", "max error", "tolerance"
        );
        for (name, r) in clip.names().iter().zip(&reports) {
            let _ = writeln!(
                out,
                "{:<32} {:>8} {:>7} {:>7.2}% {:>12.6} {:>10}",
                name,
                r.samples,
                r.keys,
                r.key_percent(),
                r.max_error,
                format_f64(r.tolerance)
            );
        }
    }
    let _ = writeln!(
        out,
        "{} channels, {} samples -> {} keys ({:.2}% kept), {} jumps kept, in {:.3} s ({:.2} M samples/s)",
        reports.len(),
        samples,
        keys,
        if samples > 0 {
            100.0 * keys as f64 / samples as f64
        } else {
            0.0
        },
        reports.iter().map(|r| r.jumps).sum::<usize>(),
        seconds,
        samples as f64 / seconds.max(1e-9) / 1e6
    );
    if let Some((r, name)) = worst {
        let _ = writeln!(
            out,
            "worst: {name}, error {} at t={} (tolerance {})",
            format_f64(r.max_error),
            format_f64(r.worst_time),
            format_f64(r.tolerance)
        );
    }
    let _ = writeln!(out, "wrote {}", args.output.display());
    print!("{out}");
    Ok(())
}

/// A bad accuracy argument, named as the command line spells it (`--rotation-tolerance`).
fn flag_error(e: animcurve::fit::BadArgument) -> CliError {
    message(format!("--{}: {}", e.name.replace('_', "-"), e.message()))
}

fn check_rate(rate: f64) -> Result<()> {
    animcurve::fit::check_rate(rate).map_err(flag_error)
}

fn progress_bar(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{what} {{bar:40}} {{pos}}/{{len}} channels {{elapsed_precise}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Arguments of `animcurve compress`.
#[derive(clap::Args, Debug)]
pub struct CompressArgs {
    /// The input (.bvh, .anim or .acz).
    input: PathBuf,
    /// The compressed clip (.acz; see docs/compressed-format.md).
    #[arg(short, long)]
    output: PathBuf,
    /// Choose for playback speed instead of size: no resampled methods, so a player decodes
    /// each frame as one row (somewhat larger; the same tolerance).
    #[arg(long)]
    for_playback: bool,
    #[command(flatten)]
    accuracy: AccuracyArgs,
}

/// `animcurve compress`.
pub fn compress(args: &CompressArgs) -> Result<()> {
    output_format(&args.output, "compress", &[Format::Acz])?;
    let tolerance_for = args.accuracy.tolerance_for()?;
    let clip = load(&args.input)?;
    let bar = progress_bar(clip.len(), "compressing");
    let started = std::time::Instant::now();
    use animcurve::compress::{compress_clip_preferring, Prefer};
    let prefer = if args.for_playback {
        Prefer::Playback
    } else {
        Prefer::Size
    };
    let packed = compress_clip_preferring(&clip, tolerance_for, 1.0 / args.accuracy.rate, prefer, |_| bar.inc(1))
        .map_err(|e| message(format!("{}: {e}", args.input.display())))?;
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    animcurve_io::acz::save(&args.output, &packed)?;
    let mut out = String::new();
    let (mut bytes, mut raw, mut samples) = (0usize, 0usize, 0usize);
    let mut worst: Option<(f64, String, f64)> = None;
    if args.accuracy.verbose {
        let _ = writeln!(
            out,
            "{:<32} {:<22} {:>8} {:>7} {:>12} {:>10}",
            "channel", "method", "bytes", "ratio", "max error", "at t"
        );
    }
    for (name, ch) in packed.names().iter().zip(packed.channels()) {
        let AnyChannel::Compressed(c) = ch else { continue };
        let r = c.report();
        let at = c.timing().0 + r.worst_sample as f64 * c.timing().1;
        bytes += r.bytes;
        raw += r.raw_f32_bytes;
        samples += c.len();
        if worst.as_ref().is_none_or(|w| r.max_error > w.0) {
            worst = Some((r.max_error, name.clone(), at));
        }
        if args.accuracy.verbose {
            let _ = writeln!(
                out,
                "{:<32} {:<22} {:>8} {:>6.2}x {:>12.6} {:>10}",
                name,
                r.method.to_string(),
                r.bytes,
                r.ratio(),
                r.max_error,
                format_f64(at)
            );
        }
    }
    let _ = writeln!(
        out,
        "{} channels, {} samples: {} bytes as f32 -> {} bytes ({:.2}x), in {:.3} s",
        packed.len(),
        samples,
        raw,
        bytes,
        raw as f64 / bytes.max(1) as f64,
        seconds
    );
    if let Some((e, name, at)) = worst {
        let _ = writeln!(out, "worst: {name}, error {} at t={}", format_f64(e), format_f64(at));
    }
    let _ = writeln!(out, "wrote {}", args.output.display());
    print!("{out}");
    Ok(())
}

/// Arguments of `animcurve bake`.
#[derive(clap::Args, Debug)]
pub struct BakeArgs {
    /// The input (.anim, .bvh or .acz).
    input: PathBuf,
    /// Frames per second.
    #[arg(long, allow_hyphen_values = true)]
    rate: f64,
    /// The output: .csv (time, then one column per channel) or .bvh (needs --like).
    #[arg(short, long)]
    output: PathBuf,
    /// A BVH whose hierarchy the output takes (its channels, in order, are the input's).
    #[arg(long)]
    like: Option<PathBuf>,
}

/// `animcurve bake`.
pub fn bake(args: &BakeArgs) -> Result<()> {
    check_rate(args.rate)?;
    let format = output_format(&args.output, "bake", &[Format::Csv, Format::Bvh])?;
    let clip = load(&args.input)?;
    match format {
        Format::Csv => {
            let baked = animcurve::baked::BakedClip::bake(&clip, args.rate)
                .map_err(|e| message(format!("{}: {e}", args.input.display())))?;
            // Values straight from the channels (the baked f32 block is for playback).
            let out = table::baked_csv(&clip, args.rate, baked.frames());
            animcurve_io::write_atomic(&args.output, out.as_bytes())?;
            println!(
                "{} frames x {} channels at {} fps; wrote {}",
                baked.frames(),
                clip.len(),
                format_f64(args.rate),
                args.output.display()
            );
        }
        _ => {
            let like = args
                .like
                .as_ref()
                .ok_or_else(|| message("a .bvh output needs --like FILE.bvh to give its hierarchy"))?;
            let template = animcurve_io::bvh::load(like)?;
            // The input's channels in order become the template's channels in order.
            let names = template.channel_names();
            if names.len() != clip.len() {
                return Err(message(format!(
                    "{} has {} channels but {} has {}",
                    like.display(),
                    names.len(),
                    args.input.display(),
                    clip.len()
                )));
            }
            let mut renamed = Clip::new(clip.range());
            for (n, ch) in names.iter().zip(clip.channels()) {
                let _ = renamed.push(n.clone(), ch.clone());
            }
            let out = template.with_motion_from(&renamed, 1.0 / args.rate)?;
            animcurve_io::bvh::save(&args.output, &out)?;
            println!(
                "{} frames x {} channels at {} fps; wrote {}",
                out.frames(),
                out.channel_count(),
                format_f64(args.rate),
                args.output.display()
            );
        }
    }
    Ok(())
}

/// Arguments of `animcurve plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The file with the channel to draw (.anim, .bvh or .acz).
    input: PathBuf,
    /// The channel, by name or index.
    #[arg(long, allow_hyphen_values = true)]
    channel: String,
    /// Another file whose same channel (by index) is drawn as samples underneath (e.g. the BVH a fit came from).
    #[arg(long)]
    samples: Option<PathBuf>,
    /// The PNG to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// `animcurve plot`.
pub fn plot(args: &PlotArgs) -> Result<()> {
    if !args.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(message(format!(
            "{}: plot writes .png pictures; name the output with that extension",
            args.output.display()
        )));
    }
    let clip = load(&args.input)?;
    let index = select_channels(&clip, std::slice::from_ref(&args.channel), &args.input)?[0];
    let ch = &clip.channels()[index];
    let samples: Option<Vec<(f64, f64)>> = match &args.samples {
        Some(path) => {
            let other = load(path)?;
            let src = other
                .channels()
                .get(index)
                .ok_or_else(|| message(format!("{} has no channel {index}", path.display())))?;
            let (start, period, count) = match src {
                AnyChannel::Raw(r) => (r.start(), r.period(), r.len()),
                AnyChannel::Compressed(c) => (c.timing().0, c.timing().1, c.len()),
                _ => {
                    return Err(message(format!(
                        "{}: channel {index} is not sampled (expected a .bvh or .acz)",
                        path.display()
                    )))
                }
            };
            Some(
                (0..count)
                    .map(|i| start + i as f64 * period)
                    .map(|t| (t, src.evaluate(t)))
                    .collect(),
            )
        }
        None => None,
    };
    let title = format!("{}: {}", args.input.display(), clip.names()[index]);
    crate::plot::plot_any(&args.output, &title, ch, samples.as_deref())
        .map_err(|e| message(format!("{}: cannot draw the plot: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
}

/// Arguments of `animcurve pose`.
#[derive(clap::Args, Debug)]
pub struct PoseArgs {
    /// The skeleton (.skel).
    skel: PathBuf,
    /// The animation driving it (.anim): channels 0-2 root translation, then x, y, z per joint.
    anim: PathBuf,
    /// The time in seconds.
    #[arg(long, allow_hyphen_values = true)]
    time: String,
    /// Print JSON: a list of {"name", "position": [x, y, z]}.
    #[arg(long)]
    json: bool,
}

/// World positions of every joint of `skeleton` driven by `anim` at `t`.
pub fn posed_joints(skeleton: &Skeleton, clip: &Clip, t: f64, anim_name: &Path) -> Result<Vec<[f64; 3]>> {
    let dofs: Vec<f64> = clip.channels().iter().map(|c| c.evaluate(t)).collect();
    skeleton
        .joint_positions(&dofs)
        .map_err(|e| message(format!("{}: {e}", anim_name.display())))
}

/// `animcurve pose SKEL ANIM --time T`.
pub fn pose(args: &PoseArgs) -> Result<()> {
    let skeleton = animcurve_io::skel::load(&args.skel)?;
    let anim = load(&args.anim)?;
    let t = parse_time(&args.time, "--time")?;
    let positions = posed_joints(&skeleton, &anim, t, &args.anim)?;
    let mut out = String::new();
    if args.json {
        out.push('[');
        for (i, (j, p)) in skeleton.joints().iter().zip(&positions).enumerate() {
            let name = serde_json::to_string(&j.name).unwrap_or_default();
            let _ = write!(out, "{}{{\"name\":{name},\"position\":[", if i > 0 { "," } else { "" });
            for (k, v) in p.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                json_number(&mut out, *v);
            }
            out.push_str("]}");
        }
        out.push_str("]\n");
    } else {
        for (j, p) in skeleton.joints().iter().zip(&positions) {
            out.push_str(&j.name);
            for v in p {
                out.push(' ');
                write_f64(&mut out, *v);
            }
            out.push('\n');
        }
    }
    print!("{out}");
    Ok(())
}

/// The bundled example clip, written by this project (`testdata/demo.anim`).
pub const DEMO_ANIM: &str = include_str!("../../../testdata/demo.anim");

/// The names the demo gives its channels.
pub const DEMO_NAMES: [&str; 4] = ["height", "forward", "squash", "spin"];

/// `animcurve demo`: a summary table and a PNG plot of the bundled example.
pub fn demo(out_dir: &Path) -> Result<()> {
    let anim = anim::parse("testdata/demo.anim (bundled)", DEMO_ANIM).map_err(FormatError::from)?;
    std::fs::create_dir_all(out_dir)
        .map_err(|e| message(format!("{}: cannot create the output folder: {e}", out_dir.display())))?;
    println!("animcurve demo: the bundled example clip (testdata/demo.anim)\n");
    println!(
        "{:<8} {:>4}  {:<13} {:<13} {:<28} {:>9} {:>9} {:>9}",
        "channel", "keys", "before", "after", "rules", "v(-0.5)", "v(0.25)", "v(2.75)"
    );
    for (name, ch) in DEMO_NAMES.iter().zip(&anim.channels) {
        let v = |t: f64| format!("{:.4}", ch.evaluate(t));
        println!(
            "{:<8} {:>4}  {:<13} {:<13} {:<28} {:>9} {:>9} {:>9}",
            name,
            ch.len(),
            ch.before().name(),
            ch.after().name(),
            distinct_rules(ch),
            v(-0.5),
            v(0.25),
            v(2.75)
        );
    }
    let png: PathBuf = out_dir.join("demo_curves.png");
    let named: Vec<(&str, &Channel)> = DEMO_NAMES.iter().copied().zip(&anim.channels).collect();
    crate::plot::plot_channels(
        &png,
        "animcurve demo: keys, tangent handles, extrapolation (dashed)",
        &named,
    )
    .map_err(|e| message(format!("{}: cannot draw the plot: {e}", png.display())))?;
    println!("\nwrote {}", png.display());

    // The project's own rig, walking: a contact sheet of one cycle.
    let skeleton = animcurve_io::skel::parse("testdata/walker.skel (bundled)", DEMO_SKEL).map_err(FormatError::from)?;
    let walk = animcurve_io::anim_to_clip(
        &anim::parse("testdata/walker.anim (bundled)", DEMO_WALK).map_err(FormatError::from)?,
    );
    let mut poses = Vec::new();
    for frame in 0..12 {
        let t = frame as f64 / 12.0;
        poses.push((t, posed_joints(&skeleton, &walk, t, Path::new("testdata/walker.anim"))?));
    }
    let sheet = out_dir.join("demo_walk_contact_sheet.png");
    crate::plot::contact_sheet(
        &sheet,
        "walker.skel + walker.anim: one walk cycle, 12 frames",
        &skeleton,
        &poses,
    )
    .map_err(|e| message(format!("{}: cannot draw the contact sheet: {e}", sheet.display())))?;
    println!(
        "walker: {} joints, {} channels; wrote {}",
        skeleton.joints().len(),
        walk.len(),
        sheet.display()
    );
    Ok(())
}

/// The bundled rig (`testdata/walker.skel`) and its walk (`testdata/walker.anim`).
pub const DEMO_SKEL: &str = include_str!("../../../testdata/walker.skel");
/// The bundled walk cycle.
pub const DEMO_WALK: &str = include_str!("../../../testdata/walker.anim");
