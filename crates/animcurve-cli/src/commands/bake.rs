//! `animcurve bake`: a clip sampled at a frame rate as a `.csv` table or a `.bvh` (what
//! `convert` writes for those outputs too).

use std::path::{Path, PathBuf};

use animcurve::{format_f64, Clip};
use animcurve_io::registry::{output_format, Format};
use animcurve_io::table;

use super::build::markers_left_out;
use super::*;

/// Arguments of `animcurve bake`.
#[derive(clap::Args, Debug)]
pub struct BakeArgs {
    /// The input (any clip the project reads; `walk.glb#Run` picks a glTF animation).
    input: PathBuf,
    /// Frames per second: a number (frame f at f / rate), or an exact ratio such as
    /// 30000/1001 or the words ntsc, ntsc24, ntsc60, film, pal (frame f at f den / num).
    #[arg(long, allow_hyphen_values = true)]
    rate: super::Rate,
    /// The output: .csv (time, then one column per channel) or .bvh (needs --like).
    #[arg(short, long)]
    output: PathBuf,
    /// A BVH whose hierarchy the output takes (its channels, in order, are the input's).
    #[arg(long)]
    like: Option<PathBuf>,
}

/// `animcurve bake`.
pub fn bake(args: &BakeArgs) -> Result<()> {
    let format = output_format(&args.output, "bake", &[Format::Csv, Format::Bvh])?;
    let clip = load(&args.input)?;
    print!(
        "{}{}",
        write_samples(
            &clip,
            &args.input,
            &args.output,
            format,
            args.rate,
            args.like.as_deref()
        )?,
        markers_left_out(&clip, format)
    );
    Ok(())
}

/// `clip` sampled at `rate` frames per second as a `.csv` table or a `.bvh` with `like`'s
/// hierarchy (its channels, in order, are the clip's); returns the line that says so.
pub(crate) fn write_samples(
    clip: &Clip,
    input: &Path,
    output: &Path,
    format: Format,
    exact: super::Rate,
    like: Option<&Path>,
) -> Result<String> {
    let rate = exact.fps();
    if clip.rotation_count() > 0 {
        return Err(message(format!(
            "{}: {} holds scalar channels and this clip has {} (an .anim, .glb or .usda keeps them)",
            output.display(),
            format,
            animcurve::format::counted(clip.rotation_count(), "rotation track")
        )));
    }
    if format == Format::Csv {
        let baked =
            animcurve::baked::BakedClip::bake(clip, rate).map_err(|e| message(format!("{}: {e}", input.display())))?;
        // Values straight from the channels (the baked f32 block is for playback).
        let start = clip.range().0;
        let out = table::baked_csv_at(clip, baked.frames(), |f| exact.frame_time(start, f as i64));
        animcurve_io::write_atomic(output, out.as_bytes())?;
        return Ok(format!(
            "{} frames x {} at {} fps; wrote {}\n",
            baked.frames(),
            animcurve::format::counted(clip.len(), "channel"),
            exact.label(),
            output.display()
        ));
    }
    let like = like.ok_or_else(|| message("a .bvh output needs --like FILE.bvh to give its hierarchy"))?;
    let template = animcurve_io::bvh::load(like)?;
    // The input's channels in order become the template's channels in order.
    let names = template.channel_names();
    if names.len() != clip.len() {
        return Err(message(format!(
            "{} has {} but {} has {}",
            like.display(),
            animcurve::format::counted(names.len(), "channel"),
            input.display(),
            animcurve::format::counted(clip.len(), "channel")
        )));
    }
    let mut renamed = Clip::new(clip.range());
    for (n, ch) in names.iter().zip(clip.channels()) {
        let _ = renamed.push(n.clone(), ch.clone());
    }
    let out = template.with_motion_from(&renamed, 1.0 / rate)?;
    animcurve_io::bvh::save(output, &out)?;
    Ok(format!(
        "{} frames x {} at {} fps; wrote {}\n",
        out.frames(),
        animcurve::format::counted(out.channel_count(), "channel"),
        format_f64(rate),
        output.display()
    ))
}
