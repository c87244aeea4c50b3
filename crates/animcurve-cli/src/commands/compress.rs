//! `animcurve compress`: a clip's sampled channels stored under a tolerance (`.acz`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use animcurve::{format_f64, AnyChannel};
use animcurve_io::registry::{output_format, Format};

use super::build::{load_filtered, progress_bar, AccuracyArgs, Outcome, Rotations};
use super::*;

/// Arguments of `animcurve compress`.
#[derive(clap::Args, Debug)]
pub struct CompressArgs {
    /// The input (.bvh, .anim, .acz, glTF or .usda: a glTF's or a .usda's rotation tracks
    /// are compressed as rotation vectors, sampled at --rate, each component within
    /// --rotation-tolerance / sqrt(3), so every sample's rotation is within it).
    input: PathBuf,
    /// The compressed clip (.acz; see docs/compressed-format.md).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    options: CompressOptions,
}

/// What `compress` does besides its input and output (`batch compress` takes the same).
#[derive(clap::Args, Debug, Clone)]
pub struct CompressOptions {
    /// Choose for playback speed instead of size: no resampled methods, so a player decodes
    /// each frame as one row (somewhat larger; the same tolerance).
    #[arg(long)]
    for_playback: bool,
    #[command(flatten)]
    accuracy: AccuracyArgs,
    /// A BVH's joint rotations as Euler channels, or as rotation vectors (three channels a
    /// joint, each within --rotation-tolerance / sqrt(3) degrees, so the rotation is
    /// within --rotation-tolerance degrees of every frame; `pose` and `view` play them).
    #[arg(long, value_enum, default_value_t)]
    rotations: Rotations,
}

/// The clip in `input` as [`vectors_for_acz`] makes it.
fn tracks_as_vectors(input: &Path, period: f64) -> Result<(animcurve::Clip, bool)> {
    let (clip, format) = animcurve_io::registry::load_clip_and_format(input)?;
    vectors_for_acz(input, clip, format, period)
}

/// `clip` (read from `input` as `format`) with its rotation tracks (a glTF's or a
/// `.usda`'s, whose nodes bind channels by name) as rotation vectors sampled at least
/// every `period` seconds, which an `.acz` holds; an `.anim`'s tracks (a BVH's fit, whose
/// rig binds by index) are refused. With whether it had tracks to turn.
pub(crate) fn vectors_for_acz(
    input: &Path,
    clip: animcurve::Clip,
    format: Format,
    period: f64,
) -> Result<(animcurve::Clip, bool)> {
    if clip.rotation_count() == 0 {
        return Ok((clip, false));
    }
    if !matches!(format, Format::Gltf | Format::Usda) {
        animcurve_io::acz::refuse_rotation_tracks(&input.display().to_string(), &clip)?;
    }
    let vectors = animcurve::rig::rotation_tracks_as_vectors(&clip, period)
        .map_err(|e| message(format!("{}: {e}", input.display())))?;
    Ok((vectors, true))
}

/// `animcurve compress`.
pub fn compress(args: &CompressArgs) -> Result<()> {
    print!("{}", compress_file(&args.input, &args.output, &args.options)?.text);
    Ok(())
}

/// Compress `input` into `output` (what `compress` and `batch compress` do for one file).
pub(crate) fn compress_file(input: &Path, output: &Path, options: &CompressOptions) -> Result<Outcome> {
    output_format(output, "compress", &[Format::Acz])?;
    // The accuracy arguments checked before any file is read.
    options.accuracy.check()?;
    let started = std::time::Instant::now();
    use animcurve::compress::{compress_clip_preferring, Prefer};
    let prefer = if options.for_playback {
        Prefer::Playback
    } else {
        Prefer::Size
    };
    let period = 1.0 / options.accuracy.rate;
    let mut world = None;
    let vectors = options.rotations == Rotations::Quaternion;
    let packed = if let Some(w) = options.accuracy.world_tolerance {
        let (rig, packed, _, report) = super::world::reduce_to_world(
            input,
            options.accuracy.euler_filter,
            if vectors {
                super::world::BvhRotations::Vectors
            } else {
                super::world::BvhRotations::Euler
            },
            w,
            options.accuracy.shell,
            |clip, i, t| {
                animcurve::compress::compress_channel(clip, i, t, period, prefer)
                    .map(|c| (AnyChannel::Compressed(c), ()))
            },
        )?;
        world = Some((rig, report));
        packed
    } else {
        // Whether the clip's rotation vectors were made from rotation tracks (radians).
        let (clip, from_tracks) = if vectors {
            let (_, clip, _) = super::world::load_rig_and_clip(
                input,
                options.accuracy.euler_filter,
                super::world::BvhRotations::Vectors,
                "--rotations quaternion",
            )?;
            (clip, false)
        } else if options.accuracy.euler_filter {
            (load_filtered(input, true)?, false)
        } else {
            tracks_as_vectors(input, period)?
        };
        // (A rotation vector's components each within the angle / sqrt(3): tolerance_by_name.
        // A BVH's are in its degrees, those made from rotation tracks in radians.)
        let unit = if from_tracks { 1f64.to_radians() } else { 1.0 };
        let pick = options.accuracy.tolerance_in(unit)?;
        let bar = progress_bar(clip.len(), "compressing");
        let packed = compress_clip_preferring(&clip, pick, period, prefer, |_| bar.inc(1))
            .map_err(|e| message(format!("{}: {e}", input.display())))?;
        bar.finish_and_clear();
        packed
    };
    let seconds = started.elapsed().as_secs_f64();
    animcurve_io::acz::save(output, &packed)?;
    let mut out = String::new();
    let (mut bytes, mut raw, mut samples) = (0usize, 0usize, 0usize);
    let mut worst: Option<(f64, String, f64)> = None;
    if options.accuracy.verbose {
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
        if options.accuracy.verbose {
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
        "{}, {} samples: {} bytes as f32 -> {} bytes ({:.2}x), in {:.3} s",
        animcurve::format::counted(packed.len(), "channel"),
        samples,
        raw,
        bytes,
        raw as f64 / bytes.max(1) as f64,
        seconds
    );
    if let Some((e, name, at)) = &worst {
        let _ = writeln!(out, "worst: {name}, error {} at t={}", format_f64(*e), format_f64(*at));
    }
    if let Some((rig, report)) = &world {
        super::world::world_summary(&mut out, rig, report);
    }
    // The file's own size: its descriptions are compact (format version 4), smaller than
    // the fixed 46 bytes a channel the sizes above count.
    let file_bytes = std::fs::metadata(output).map(|m| m.len()).unwrap_or(0);
    let _ = writeln!(out, "wrote {} ({file_bytes} bytes)", output.display());
    Ok(Outcome {
        text: out,
        channels: packed.len(),
        frames: samples / packed.len().max(1),
        size: bytes,
        ratio: Some(bytes as f64 / raw.max(1) as f64),
        worst,
    })
}
