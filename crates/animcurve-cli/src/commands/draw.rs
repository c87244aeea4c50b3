//! Pictures and poses: `plot`, `pose`, `demo`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use animcurve::skeleton::Skeleton;
use animcurve::{format::write_f64, AnyChannel, Channel, Clip};
use animcurve_io::anim;
use animcurve_io::table::json_number;
use animcurve_io::FormatError;

use super::*;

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
pub const DEMO_ANIM: &str = include_str!("../../../../testdata/demo.anim");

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
pub const DEMO_SKEL: &str = include_str!("../../../../testdata/walker.skel");
/// The bundled walk cycle.
pub const DEMO_WALK: &str = include_str!("../../../../testdata/walker.anim");
