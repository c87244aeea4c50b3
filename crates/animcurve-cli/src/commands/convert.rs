//! `animcurve convert IN OUT` (or `-o OUT`): any clip the project reads (`.anim`, BVH,
//! `.acz`, glTF and `FILE#animation`, `.usda`, `.csv`) as
//! - an `.anim` file: keyframe channels and rotation tracks as they are, sampled channels
//!   as keys at their samples (exact for linear and step samples), so a capture or a glTF
//!   animation can be edited in the viewer or read by the course's code;
//! - a glTF (`.glb`, or `.gltf` with its buffer inside): the rig's nodes and one animation
//!   (`animcurve_io::gltf::export`), the rig the input's own (BVH, glTF) or `--skel`'s.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use animcurve::{format_f64, AnyChannel, Clip};
use animcurve_io::registry::{output_format, Format};

use super::build::Outcome;
use super::*;

/// Arguments of `animcurve convert`: the output named either after the input (`convert IN
/// OUT`) or, as every other command names it, with `-o OUT`.
#[derive(clap::Args, Debug)]
pub struct ConvertCommand {
    /// The input (any format the project reads; `walk.glb#Run` picks a glTF animation).
    input: PathBuf,
    /// The output: .anim (a course file; version 2, with the channels' names, when the
    /// clip has rotation tracks, markers or weighted handles), .glb / .gltf,
    /// .usda (OpenUSD splines), or sampled at --rate: .csv, .bvh (the hierarchy of a BVH
    /// input or --skel FILE.bvh), .acz (every sample kept exactly, a glTF's rotation
    /// tracks as rotation vectors; `compress` trades accuracy for size).
    #[arg(
        value_name = "OUTPUT",
        required_unless_present = "output_flag",
        conflicts_with = "output_flag"
    )]
    output: Option<PathBuf>,
    /// The output, given as the other commands take it (the same as OUTPUT).
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    output_flag: Option<PathBuf>,
    #[command(flatten)]
    options: ConvertOptions,
}

/// One conversion: what `convert` and each clip of `batch convert` do.
#[derive(Debug)]
pub(crate) struct ConvertArgs {
    pub(crate) input: PathBuf,
    pub(crate) output: PathBuf,
    pub(crate) options: ConvertOptions,
}

/// What `convert` does besides its input and output (`batch convert` takes the same).
#[derive(clap::Args, Debug, Clone)]
pub struct ConvertOptions {
    /// Frames per second for the sampled outputs (.csv, .bvh, .acz of a keyframe clip);
    /// default: a BVH input's own frame rate (.acz: 60). For a glTF output: sample the
    /// clip into LINEAR samplers instead of keys with tangents (for importers that drop
    /// CUBICSPLINE tangents, as Blender's does).
    #[arg(long, allow_hyphen_values = true)]
    rate: Option<f64>,
    #[command(flatten)]
    gltf: GltfOutArgs,
    /// For a .usda output: the layer's time codes per second (knot times are seconds times
    /// this; USD's default).
    #[arg(long, default_value_t = animcurve_io::usda::TIME_CODES_PER_SECOND)]
    time_codes_per_second: f64,
    /// For a .usda output: the rig (the input's own, or --skel's) as a UsdSkel skeleton
    /// whose animation is sampled at --rate (default: a BVH input's frame rate, else 30),
    /// instead of the channels as splines; Y up, in meters, as a glTF output takes a rig.
    #[arg(long)]
    usd_skel: bool,
}

/// What a glTF output needs beyond the clip.
#[derive(clap::Args, Debug, Clone)]
pub struct GltfOutArgs {
    /// For a glTF output: the rig whose nodes the clip moves (.skel, BVH, glTF or UsdSkel .usda), when the
    /// input has none of its own (.anim, .acz); for a .bvh output, the BVH whose hierarchy
    /// it takes.
    #[arg(long)]
    skel: Option<PathBuf>,
    /// For a glTF output: the times the animation covers (default: the clip's range); the
    /// copies of cycling channels inside it are written out.
    #[arg(long, num_args = 2, value_names = ["START", "END"], allow_hyphen_values = true)]
    range: Option<Vec<f64>>,
}

/// The file a clip path names (`walk.glb#Run` is `walk.glb`).
fn file_of(input: &Path) -> PathBuf {
    animcurve_io::registry::clip_file(input).0
}

/// Write `clip` as the glTF `output`: the nodes of `--skel`'s rig or else `input`'s own;
/// sampled at `sample_rate` into LINEAR samplers when given, else its keys. Returns the
/// lines that say what was written.
pub(crate) fn write_gltf(
    input: &Path,
    clip: &Clip,
    output: &Path,
    how: &GltfOutArgs,
    sample_rate: Option<f64>,
) -> Result<String> {
    let rig_file = how.skel.clone().unwrap_or_else(|| file_of(input));
    let rig = match animcurve_io::registry::load_rig(&rig_file) {
        Ok(r) => r.rig_for(clip),
        Err(e) if how.skel.is_none() => {
            return Err(message(format!(
                "{}: a glTF moves a rig's nodes, and this input has no rig ({e}); give one with --skel (.skel, BVH, glTF or UsdSkel .usda)",
                output.display()
            )))
        }
        Err(e) => return Err(e.into()),
    };
    let range = match how.range.as_deref() {
        Some([a, b]) => Some((*a, *b)),
        _ => None,
    };
    let name = animcurve_io::registry::clip_file(input)
        .1
        .or_else(|| input.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "animation".to_string());
    let started = std::time::Instant::now();
    let options = animcurve_io::gltf::ExportOptions {
        name,
        range,
        sample_rate,
    };
    let exported =
        animcurve_io::gltf::export(&rig, clip, &options).map_err(|e| message(format!("{}: {e}", output.display())))?;
    exported.save(output)?;
    let seconds = started.elapsed().as_secs_f64();
    let mut said = String::new();
    let mut by_kind = std::collections::BTreeMap::new();
    for s in &exported.samplers {
        let e = by_kind.entry(s.interpolation.word()).or_insert((0, 0));
        e.0 += 1;
        e.1 += s.keys;
    }
    let kinds: Vec<String> = by_kind
        .iter()
        .map(|(k, (n, keys))| format!("{n} {k} ({})", animcurve::format::counted(*keys, "key")))
        .collect();
    let _ = writeln!(
        said,
        "{}, {}: {} -> {} ({} bytes, {:.3} s)",
        animcurve::format::counted(rig.joints.len(), "node"),
        animcurve::format::counted(exported.samplers.len(), "sampler"),
        if kinds.is_empty() {
            "none".to_string()
        } else {
            kinds.join(", ")
        },
        output.display(),
        std::fs::metadata(output).map(|m| m.len()).unwrap_or(0),
        seconds
    );
    for n in &exported.notes {
        let _ = writeln!(said, "note: {n}");
    }
    Ok(said)
}

/// A `.bvh`: the channels as they are on a BVH hierarchy (the input's, or `--skel`'s)
/// when the clip is that BVH's channels; else any rig (`--skel`'s, or the input's own)
/// sampled into BVH channels ([`animcurve_io::bvh::Bvh::from_rig`]).
fn bvh_output(args: &ConvertArgs, clip: &Clip, rate: f64) -> Result<String> {
    use animcurve_io::registry::LoadedRig;
    let rig_file = args.options.gltf.skel.clone().unwrap_or_else(|| file_of(&args.input));
    let rig = animcurve_io::registry::load_rig(&rig_file).map_err(|e| {
        message(format!(
            "{}: a .bvh output needs a hierarchy: the input's own or --skel's (.skel, BVH, glTF or UsdSkel .usda): {e}",
            args.output.display()
        ))
    })?;
    if matches!(rig, LoadedRig::Bvh(_)) && clip.rotation_count() == 0 {
        return super::bake::write_samples(
            clip,
            &args.input,
            &args.output,
            Format::Bvh,
            super::Rate::from_fps(rate).map_err(flag_error)?,
            Some(&rig_file),
        );
    }
    let (bvh, notes) = animcurve_io::bvh::Bvh::from_rig(&rig.rig_for(clip), clip, 1.0 / rate)
        .map_err(|e| message(format!("{}: {e}", args.output.display())))?;
    animcurve_io::bvh::save(&args.output, &bvh)?;
    let mut said = format!(
        "{} joints, {} frames at {} fps (rotations as Zrotation Xrotation Yrotation) -> {}\n",
        bvh.joints.len(),
        bvh.frames(),
        format_f64(rate),
        args.output.display()
    );
    for n in notes {
        said.push_str(&format!("note: {n}\n"));
    }
    Ok(said)
}

/// The sampled outputs: `.csv` and `.bvh` as `bake` writes them, `.acz` with every sample
/// kept exactly (tolerance 0: the compressor keeps f64 samples where it must; a glTF's or
/// a `.usda`'s rotation tracks as rotation vectors, as `compress` takes them). `source` is
/// the input's format.
fn sampled(args: &ConvertArgs, clip: &Clip, source: Format, format: Format) -> Result<String> {
    let rate = match (args.options.rate, format) {
        (Some(r), _) => r,
        (None, Format::Acz) => clip.sample_rate().unwrap_or(60.0),
        (None, _) => clip.sample_rate().ok_or_else(|| {
            message(format!(
                "{}: a {format} output samples the clip: give --rate FPS",
                args.output.display()
            ))
        })?,
    };
    super::build::check_rate(rate)?;
    if format == Format::Csv {
        return super::bake::write_samples(
            clip,
            &args.input,
            &args.output,
            format,
            super::Rate::from_fps(rate).map_err(flag_error)?,
            None,
        );
    }
    if format == Format::Bvh {
        return bvh_output(args, clip, rate);
    }
    // (Cloned only when there are tracks to turn.)
    let tracks = clip.rotation_count();
    let vectors;
    let clip = if tracks > 0 {
        vectors = super::compress::vectors_for_acz(&args.output, clip.clone(), source, 1.0 / rate)?.0;
        &vectors
    } else {
        clip
    };
    let bar = super::build::progress_bar(clip.len(), "keeping every sample");
    let packed = animcurve::compress::compress_clip_preferring(
        clip,
        |_| 0.0,
        1.0 / rate,
        animcurve::compress::Prefer::Size,
        |_| bar.inc(1),
    )
    .map_err(|e| message(format!("{}: {e}", args.input.display())))?;
    bar.finish_and_clear();
    animcurve_io::acz::save(&args.output, &packed)?;
    let keyed = clip
        .channels()
        .iter()
        .filter(|c| matches!(c, AnyChannel::Keyframe(_)))
        .count();
    let mut said = format!(
        "{}, every sample kept exactly -> {}\n",
        animcurve::format::counted(packed.len(), "channel"),
        args.output.display()
    );
    if keyed > 0 {
        said.push_str(&format!(
            "note: {keyed} keyframe channels sampled at {} fps: exact at the samples, joined by lines between\n",
            format_f64(rate)
        ));
    }
    if tracks > 0 {
        said.push_str(&format!(
            "note: {} as rotation vectors (node.rotvec.x/y/z, radians) sampled at {} fps or more: exact at the samples\n",
            animcurve::format::counted(tracks, "rotation track"),
            format_f64(rate)
        ));
    }
    Ok(said)
}

/// `animcurve convert`.
pub fn convert(command: ConvertCommand) -> Result<()> {
    let output = (command.output.or(command.output_flag))
        .ok_or_else(|| message("convert needs an output: `convert IN OUT` or `convert IN -o OUT`".to_string()))?;
    let args = ConvertArgs {
        input: command.input,
        output,
        options: command.options,
    };
    print!("{}", convert_file(&args)?.text);
    Ok(())
}

/// Convert one file (what `convert` and `batch convert` do).
pub(crate) fn convert_file(args: &ConvertArgs) -> Result<Outcome> {
    let mut said = String::new();
    let writes = [
        Format::Anim,
        Format::Gltf,
        Format::Usda,
        Format::Csv,
        Format::Bvh,
        Format::Acz,
    ];
    let format = output_format(&args.output, "convert", &writes)?;
    let (clip, source) = animcurve_io::registry::load_clip_and_format(&args.input)?;
    if matches!(format, Format::Csv | Format::Bvh | Format::Acz) {
        said.push_str(&sampled(args, &clip, source, format)?);
        return Ok(outcome(said, &clip, &args.output, format));
    }
    if format == Format::Gltf {
        args.options.rate.map(super::build::check_rate).transpose()?;
        said.push_str(&write_gltf(
            &args.input,
            &clip,
            &args.output,
            &args.options.gltf,
            args.options.rate,
        )?);
        if let Some(rate) = args.options.rate {
            let _ = writeln!(
                said,
                "note: sampled at {} fps into LINEAR samplers: exact at the samples, joined by lines (rotations slerped) between",
                format_f64(rate)
            );
        }
        return Ok(outcome(said, &clip, &args.output, format));
    }
    if args.options.rate.is_some() && !args.options.usd_skel {
        return Err(message(
            "--rate is for the sampled outputs (.csv, .bvh, .acz, a glTF, .usda with --usd-skel)".to_string(),
        ));
    }
    if args.options.gltf.range.is_some() || (args.options.gltf.skel.is_some() && !args.options.usd_skel) {
        return Err(message(
            "--range is for a glTF output (.glb or .gltf), --skel for a glTF, .bvh or --usd-skel output".to_string(),
        ));
    }
    if format == Format::Usda && args.options.usd_skel {
        let rig_file = args.options.gltf.skel.clone().unwrap_or_else(|| file_of(&args.input));
        let rig = animcurve_io::registry::load_rig(&rig_file)
            .map_err(|e| message(format!("--usd-skel needs a rig, the input's own or --skel's: {e}")))?
            .rig_for(&clip);
        let fps = animcurve_io::usda::skeleton_rate(&clip, args.options.rate);
        super::build::check_rate(fps)?;
        animcurve_io::usda::save_skel(&args.output, &rig, &clip, fps, args.options.time_codes_per_second)
            .map_err(|e| message(format!("{}: {e}", args.output.display())))?;
        let _ = writeln!(
            said,
            "{} as a UsdSkel skeleton, sampled at {} fps -> {}",
            animcurve::format::counted(rig.joints.len(), "joint"),
            format_f64(fps),
            args.output.display()
        );
        return Ok(outcome(said, &clip, &args.output, format));
    }
    if args.options.usd_skel {
        return Err(message("--usd-skel is for a .usda output".to_string()));
    }
    if format == Format::Usda {
        let notes = animcurve_io::usda::save(&args.output, &clip, args.options.time_codes_per_second)
            .map_err(|e| message(format!("{}: {e}", args.output.display())))?;
        let _ = writeln!(
            said,
            "{} as splines, {} as quaternion samples, {} time codes per second -> {}",
            animcurve::format::counted(clip.len(), "channel"),
            animcurve::format::counted(clip.rotation_count(), "rotation track"),
            format_f64(args.options.time_codes_per_second),
            args.output.display()
        );
        for n in notes.iter().take(5) {
            let _ = writeln!(said, "note: {n}");
        }
        if notes.len() > 5 {
            let _ = writeln!(said, "note: and {} more the same way", notes.len() - 5);
        }
        return Ok(outcome(said, &clip, &args.output, format));
    }
    let mut out = Clip::with_range(clip.range()).map_err(|e| message(e.to_string()))?;
    let mut notes: Vec<String> = Vec::new();
    let mut sampled = 0;
    for (name, ch) in clip.names().iter().zip(clip.channels()) {
        let (keys, note) = animcurve_io::keyframes::as_keyframes(ch)
            .map_err(|e| message(format!("{}: channel '{name}' {e}", args.input.display())))?;
        if !matches!(ch, AnyChannel::Keyframe(_)) {
            sampled += 1;
        }
        if let Some(note) = note {
            notes.push(format!("{name}: {note}"));
        }
        out.push(name.clone(), keys).map_err(|e| message(e.to_string()))?;
    }
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        out.push_rotation(name.clone(), track.clone())
            .map_err(|e| message(e.to_string()))?;
    }
    out.keep_markers_of(&clip);
    animcurve_io::anim::save_clip(&args.output, &out)?;
    let _ = writeln!(
        said,
        "{} ({sampled} from samples), {} -> {}",
        animcurve::format::counted(out.len(), "channel"),
        animcurve::format::counted(out.rotation_count(), "rotation track"),
        args.output.display()
    );
    for n in notes.iter().take(5) {
        let _ = writeln!(said, "note: {n}");
    }
    if notes.len() > 5 {
        let _ = writeln!(said, "note: and {} more channels the same way", notes.len() - 5);
    }
    said.push_str(&super::build::note_line(animcurve_io::anim::names_left_out(&out)));
    Ok(outcome(said, &clip, &args.output, format))
}

/// A conversion's outcome: what it said (with a note when `format` holds no markers), the
/// clip's tracks and the bytes written.
fn outcome(mut text: String, clip: &Clip, output: &Path, format: Format) -> Outcome {
    text.push_str(&super::build::markers_left_out(clip, format));
    Outcome {
        text,
        channels: clip.len() + clip.rotation_count(),
        size: std::fs::metadata(output).map(|m| m.len() as usize).unwrap_or(0),
        ..Outcome::default()
    }
}
