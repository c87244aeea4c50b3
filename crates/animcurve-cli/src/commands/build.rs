//! Making new data from a clip: `fit` (and the accuracy options `compress` shares), the
//! progress bars and notes the commands share, `euler-filter`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use animcurve::{format_f64, AnyChannel, Clip};
use animcurve_io::anim;
use animcurve_io::registry::{output_format, Format};

use super::*;

/// The accuracy options `fit` and `compress` share.
#[derive(clap::Args, Debug, Clone)]
pub struct AccuracyArgs {
    /// Maximum absolute error for every channel (positions: the file's units).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "world_tolerance")]
    pub(crate) tolerance: Option<f64>,
    /// Maximum error for rotations, in degrees (a BVH's rotation channels, rotation tracks,
    /// a glTF's rotations); defaults to --tolerance.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) rotation_tolerance: Option<f64>,
    /// Sample rate for keyframe inputs (frames per second).
    #[arg(long, default_value_t = 60.0, allow_hyphen_values = true)]
    pub(crate) rate: f64,
    /// Print every channel's row, not only the summary.
    #[arg(long)]
    pub(crate) verbose: bool,
    /// On a BVH input, run the Euler filter first (no 360-degree wraps or 180-degree flips
    /// in the rotation channels; every frame's rotation kept).
    #[arg(long)]
    pub(crate) euler_filter: bool,
    /// Instead of --tolerance, for a BVH: the largest distance (file units) any joint, and
    /// any point --shell units out along a joint's local axes, may move from the source pose
    /// at any frame; each channel's tolerance is chosen to keep it, and the result measured.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["tolerance", "rotation_tolerance"])]
    pub(crate) world_tolerance: Option<f64>,
    /// With --world-tolerance: the virtual points' distance from their joint (ACL's shell).
    #[arg(long, default_value_t = 3.0, allow_hyphen_values = true)]
    pub(crate) shell: f64,
}

impl AccuracyArgs {
    /// The tolerances and the rate, checked.
    pub(crate) fn check(&self) -> Result<()> {
        let tolerance = self.tolerance.unwrap_or(0.0);
        animcurve::fit::check_accuracy(tolerance, self.rotation_tolerance, self.rate).map_err(flag_error)
    }

    /// Checked: the tolerance for a channel by name (rotations may have their own).
    pub(crate) fn tolerance_for(&self) -> Result<impl Fn(&str) -> f64 + Sync + '_> {
        self.tolerance_in(1.0)
    }

    /// [`tolerance_for`](Self::tolerance_for) with the rotation tolerance (given or not)
    /// times `unit`: `1f64.to_radians()` for a clip whose rotation channels are in radians
    /// (a glTF's rotation vectors), --rotation-tolerance being degrees.
    pub(crate) fn tolerance_in(&self, unit: f64) -> Result<impl Fn(&str) -> f64 + Sync + '_> {
        self.check()?;
        let tolerance = self.tolerance.unwrap_or(0.0);
        let rotation = self.rotation_tolerance.unwrap_or(tolerance) * unit;
        Ok(animcurve::fit::tolerance_by_name(tolerance, Some(rotation)))
    }
}

/// How `fit` keeps a BVH's joint rotations.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Rotations {
    /// As the file's Euler-angle channels, each fitted on its own (a course .anim).
    #[default]
    Euler,
    /// As one rotation per joint, within an angle: `fit` makes rotation tracks (unit
    /// quaternions; an .anim of version 2), `compress` rotation vectors.
    Quaternion,
}

/// The curve a fitted rotation track follows between its keys.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RotationCurve {
    /// The C1 rotation spline through each key with the samples' angular velocity.
    #[default]
    Spline,
    /// Slerp between keys.
    Linear,
    /// glTF's CUBICSPLINE: the components' Hermite through each key with the samples'
    /// derivative (what a glTF output holds key for key).
    Cubicspline,
    /// Per track, whichever of linear and cubicspline is smaller in a glTF (a LINEAR key
    /// is 20 bytes, a CUBICSPLINE key 52: a smooth motion takes cubics, a noisy one lines).
    Auto,
}

/// Arguments of `animcurve fit`.
#[derive(clap::Args, Debug)]
pub struct FitArgs {
    /// The input (a BVH, or any clip the project reads: .anim, glTF, .acz, .usda).
    input: PathBuf,
    /// The fitted keyframes: .anim (channels in the input's order and units), or .glb /
    /// .gltf (the input's rig as nodes, one animation).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    options: FitOptions,
}

/// What `fit` does besides its input and output (`batch fit` takes the same).
#[derive(clap::Args, Debug, Clone)]
pub struct FitOptions {
    #[command(flatten)]
    accuracy: AccuracyArgs,
    /// A BVH's joint rotations as Euler channels or as rotation tracks (then
    /// --rotation-tolerance is the largest rotation angle, in degrees, between the fit
    /// and any frame). Default: euler for an .anim, quaternion for a glTF (whose nodes
    /// turn by quaternions). A clip with rotation tracks of its own (glTF, .anim version
    /// 2) has them fitted with quaternion and written as they are with euler.
    #[arg(long, value_enum)]
    rotations: Option<Rotations>,
    /// With --rotations quaternion: the curve between a track's keys. Default: spline for
    /// an .anim, auto for a glTF.
    #[arg(long, value_enum)]
    rotation_curve: Option<RotationCurve>,
    #[command(flatten)]
    gltf: super::convert::GltfOutArgs,
}

/// What one file's `fit`, `compress` or `convert` did: the text the command prints and
/// the figures `batch` reports.
#[derive(Clone, Debug, Default)]
pub(crate) struct Outcome {
    pub text: String,
    pub channels: usize,
    /// Samples per channel (0 when the command does not sample).
    pub frames: usize,
    /// Keys (fit) or bytes (compress, convert) written.
    pub size: usize,
    /// Kept over sampled (fit: keys / samples; compress: bytes / f32 bytes).
    pub ratio: Option<f64>,
    /// The largest error, its channel and time.
    pub worst: Option<(f64, String, f64)>,
}

/// `animcurve fit`.
pub fn fit(args: &FitArgs) -> Result<()> {
    print!("{}", fit_file(&args.input, &args.output, &args.options)?.text);
    Ok(())
}

/// Fit `input` into `output` (what `fit` and `batch fit` do for one file).
pub(crate) fn fit_file(input: &Path, output: &Path, options: &FitOptions) -> Result<Outcome> {
    let format = output_format(output, "fit", &[Format::Anim, Format::Gltf])?;
    let tolerance_for = options.accuracy.tolerance_for()?;
    let to_gltf = format == Format::Gltf;
    let quaternions = options
        .rotations
        .unwrap_or(if to_gltf && options.accuracy.world_tolerance.is_none() {
            Rotations::Quaternion
        } else {
            Rotations::Euler
        })
        == Rotations::Quaternion;
    // A BVH's Euler channels become one rotation track per joint; a clip with tracks of
    // its own (glTF, .anim version 2) has those sampled, then fitted.
    let tracks_from_bvh = || {
        super::world::load_rig_and_clip(
            input,
            options.accuracy.euler_filter,
            super::world::BvhRotations::Tracks,
            "--rotations quaternion",
        )
        .map(|(_, tracks, _)| tracks)
    };
    let period = 1.0 / options.accuracy.rate;
    let clip = if quaternions && is_bvh(input) {
        tracks_from_bvh()?
    } else {
        let own = load_filtered(input, options.accuracy.euler_filter)?;
        if quaternions && own.rotation_count() == 0 && options.rotations.is_some() {
            // Asked for tracks it neither has nor can make: the refusal says why.
            tracks_from_bvh()?
        } else if quaternions {
            tracks_sampled(&own, period).map_err(|e| message(format!("{}: {e}", input.display())))?
        } else {
            own
        }
    };
    let started = std::time::Instant::now();
    let mut world = None;
    let (fitted, reports) = if let Some(w) = options.accuracy.world_tolerance {
        if quaternions {
            return Err(message(
                "--world-tolerance works on a BVH's Euler channels; use it with --rotations euler".to_string(),
            ));
        }
        let (rig, fitted, reports, report) = super::world::reduce_to_world(
            input,
            options.accuracy.euler_filter,
            super::world::BvhRotations::Euler,
            w,
            options.accuracy.shell,
            |clip, i, t| {
                animcurve::fit::fit_channel(clip, i, t, period).map(|(ch, report)| (AnyChannel::Keyframe(ch), report))
            },
        )?;
        world = Some((rig, report));
        (fitted, reports)
    } else {
        let bar = progress_bar(clip.len() + clip.rotation_count(), "fitting");
        let fitted = animcurve::fit::fit_clip(&clip, tolerance_for, period, |_| bar.inc(1))
            .map_err(|e| message(format!("{}: {e}", input.display())))?;
        bar.finish_and_clear();
        fitted
    };
    let bar = progress_bar(clip.rotation_count(), "fitting rotation tracks");
    let (fitted, rotation_reports) = if quaternions {
        let degrees = options
            .accuracy
            .rotation_tolerance
            .or(options.accuracy.tolerance)
            .unwrap_or(0.0);
        let curve = options.rotation_curve.unwrap_or(if to_gltf {
            RotationCurve::Auto
        } else {
            RotationCurve::Spline
        });
        use animcurve::rotation::RotationInterpolation as How;
        let fit = |how: How| {
            animcurve::fit::fit_rotation_tracks(&fitted, degrees.to_radians(), how, |_| bar.inc(1))
                .map_err(|e| message(format!("{}: {e}", input.display())))
        };
        match curve {
            RotationCurve::Spline => fit(How::Spline)?,
            RotationCurve::Linear => fit(How::Linear)?,
            RotationCurve::Cubicspline => fit(How::CubicSpline)?,
            RotationCurve::Auto => {
                bar.set_length(2 * clip.rotation_count() as u64);
                animcurve_io::gltf::export::fit_rotations_for_gltf(&fitted, degrees.to_radians(), |_| bar.inc(1))
                    .map_err(|e| message(format!("{}: {e}", input.display())))?
            }
        }
    } else {
        (fitted, Vec::new())
    };
    let seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let written = if format == Format::Gltf {
        super::convert::write_gltf(input, &fitted, output, &options.gltf, None)?
    } else {
        anim::save_clip(output, &fitted)?;
        format!(
            "wrote {}\n{}",
            output.display(),
            note_line(anim::names_left_out(&fitted))
        )
    };
    let totals = animcurve::fit::FitReport::totals(&reports);
    let (samples, keys) = (totals.samples, totals.keys);
    let worst = totals.worst.map(|i| (&reports[i], &clip.names()[i]));
    let mut out = String::new();
    if options.accuracy.verbose {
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
        "{}, {} samples -> {} ({:.2}% kept), {} kept, in {:.3} s ({:.2} M samples/s)",
        animcurve::format::counted(reports.len(), "channel"),
        samples,
        animcurve::format::counted(keys, "key"),
        if samples > 0 {
            100.0 * keys as f64 / samples as f64
        } else {
            0.0
        },
        animcurve::format::counted(reports.iter().map(|r| r.jumps).sum::<usize>(), "jump"),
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
    if quaternions && !rotation_reports.is_empty() {
        rotation_fit_summary(&mut out, &fitted, &rotation_reports, options.accuracy.verbose);
    } else if fitted.rotation_count() > 0 {
        let _ = writeln!(
            out,
            "note: {} written unchanged (--rotations quaternion fits rotation tracks too)",
            animcurve::format::counted(fitted.rotation_count(), "rotation track")
        );
    }
    if let Some((rig, report)) = &world {
        super::world::world_summary(&mut out, rig, report);
    }
    out.push_str(&written);
    let rotation_keys: usize = rotation_reports.iter().map(|r| r.keys).sum();
    let rotation_samples: usize = rotation_reports.iter().map(|r| r.samples).sum();
    Ok(Outcome {
        text: out,
        channels: reports.len() + rotation_reports.len(),
        frames: reports
            .iter()
            .map(|r| r.samples)
            .chain(rotation_reports.iter().map(|r| r.samples))
            .max()
            .unwrap_or(0),
        size: keys + rotation_keys,
        ratio: Some((keys + rotation_keys) as f64 / (samples + rotation_samples).max(1) as f64),
        worst: worst.map(|(r, name)| (r.max_error, name.clone(), r.worst_time)),
    })
}

/// The rotation tracks' rows (with `verbose`) and summary lines of `fit`.
fn rotation_fit_summary(
    out: &mut String,
    fitted: &Clip,
    reports: &[animcurve::rotation::RotationFitReport],
    verbose: bool,
) {
    let names = fitted.rotation_names();
    if verbose {
        let _ = writeln!(
            out,
            "{:<32} {:>8} {:>7} {:>8} {:>12} {:>10}",
            "rotation track", "samples", "keys", "% kept", "max deg", "tolerance"
        );
        for (name, r) in names.iter().zip(reports) {
            let _ = writeln!(
                out,
                "{:<32} {:>8} {:>7} {:>7.2}% {:>12.6} {:>10}",
                name,
                r.samples,
                r.keys,
                100.0 * r.keys as f64 / r.samples.max(1) as f64,
                r.max_error.to_degrees(),
                format_f64(r.tolerance.to_degrees())
            );
        }
    }
    let samples: usize = reports.iter().map(|r| r.samples).sum();
    let keys: usize = reports.iter().map(|r| r.keys).sum();
    let _ = writeln!(
        out,
        "{}, {samples} rotations -> {} ({:.2}% kept)",
        animcurve::format::counted(reports.len(), "rotation track"),
        animcurve::format::counted(keys, "key"),
        100.0 * keys as f64 / samples.max(1) as f64
    );
    if let Some((r, name)) = reports
        .iter()
        .zip(names)
        .max_by(|a, b| a.0.max_error.total_cmp(&b.0.max_error))
    {
        let _ = writeln!(
            out,
            "worst rotation: {name}, {} degrees at t={} (tolerance {} degrees)",
            format_f64(r.max_error.to_degrees()),
            format_f64(r.worst_time),
            format_f64(r.tolerance.to_degrees())
        );
    }
}

/// A bad accuracy argument, named as the command line spells it (`--rotation-tolerance`).
pub(crate) fn flag_error(e: animcurve::fit::BadArgument) -> CliError {
    message(format!("--{}: {}", e.name.replace('_', "-"), e.message()))
}

pub(crate) fn check_rate(rate: f64) -> Result<()> {
    animcurve::fit::check_rate(rate).map_err(flag_error)
}

/// Set while `batch` runs: its own bar counts clips, so the single commands' bars hide.
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

pub(crate) fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}

pub(crate) fn progress_bar(len: usize, what: &str) -> indicatif::ProgressBar {
    if QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{what} {{bar:40}} {{pos}}/{{len}} channels {{elapsed_precise}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A `note:` line for what a save left out, or nothing.
pub(crate) fn note_line(note: Option<String>) -> String {
    note.map_or_else(String::new, |note| format!("note: {note}\n"))
}

/// The note for a clip's markers written as `format`, when it holds none, or nothing.
pub(crate) fn markers_left_out(clip: &Clip, format: Format) -> String {
    note_line(animcurve_io::registry::markers_left_out(clip, format))
}

/// `clip` with each rotation track replaced by its samples every `period` seconds over its
/// key range, and at its keys: a track's keys are not samples (a glTF's cubic spline bends
/// between them), and the rotation fit holds the angle at the samples it is given, as a
/// keyframe channel is sampled at the fit's rate.
fn tracks_sampled(clip: &Clip, period: f64) -> std::result::Result<Clip, String> {
    let mut out = clip.clone();
    for (i, (name, track)) in clip.rotation_names().iter().zip(clip.rotations()).enumerate() {
        let Some((start, end)) = track.key_range() else {
            continue;
        };
        let count = animcurve::limits::samples_over(end - start, period).map_err(|e| format!("{name}: {e}"))?;
        let mut times: Vec<f64> = (0..count)
            .map(|k| start + k as f64 * period)
            .filter(|&t| t < end)
            .chain(track.times().iter().copied())
            .collect();
        times.sort_by(f64::total_cmp);
        // A grid time on a key (0.05 s keys, 60 fps samples) is the key, not a sliver.
        times.dedup_by(|later, earlier| *later - *earlier <= period * 1e-6);
        let values = times.iter().map(|&t| track.evaluate(t)).collect();
        let (before, after) = track.extrapolation();
        let sampled = animcurve::rotation::RotationChannel::new(times, values).map_err(|e| format!("{name}: {e}"))?;
        out.replace_rotation(i, sampled.with_extrapolation(before, after));
    }
    Ok(out)
}

/// Whether the clip file at `path` (a `#name` suffix aside) is a BVH, by the start of
/// its content (the file is parsed once, after).
fn is_bvh(path: &Path) -> bool {
    use std::io::Read;
    let (file, _) = animcurve_io::registry::clip_file(path);
    let mut start = Vec::new();
    let read = std::fs::File::open(file).and_then(|f| f.take(1 << 16).read_to_end(&mut start));
    read.is_ok() && animcurve_io::registry::detect(&start) == Some(Format::Bvh)
}

/// A clip to fit or compress: a BVH input Euler-filtered first when asked.
pub(crate) fn load_filtered(path: &Path, euler_filter: bool) -> Result<Clip> {
    if !euler_filter {
        return load(path);
    }
    match animcurve_io::registry::load(path)? {
        animcurve_io::registry::Loaded::Bvh(mut b) => {
            b.euler_filter();
            Ok(b.to_clip().map_err(|e| message(format!("{}: {e}", path.display())))?)
        }
        other => Err(message(format!(
            "--euler-filter: {} is {}, not BVH (the filter works on a BVH's rotation channels)",
            path.display(),
            other.format()
        ))),
    }
}

/// Arguments of `animcurve euler-filter`.
#[derive(clap::Args, Debug)]
pub struct EulerFilterArgs {
    /// The BVH to filter.
    input: PathBuf,
    /// The filtered BVH (the same hierarchy and frames).
    #[arg(short, long)]
    output: PathBuf,
}

/// `animcurve euler-filter IN.bvh -o OUT.bvh`.
pub fn euler_filter(args: &EulerFilterArgs) -> Result<()> {
    output_format(&args.output, "euler-filter", &[Format::Bvh])?;
    let mut b = match animcurve_io::registry::load(&args.input)? {
        animcurve_io::registry::Loaded::Bvh(b) => b,
        other => {
            return Err(message(format!(
                "{}: euler-filter reads BVH, this is {}",
                args.input.display(),
                other.format()
            )))
        }
    };
    let changed = b.euler_filter();
    animcurve_io::bvh::save(&args.output, &b)?;
    println!(
        "{changed} of {} angles changed ({} frames); wrote {}",
        b.data.len(),
        b.frames(),
        args.output.display()
    );
    Ok(())
}
