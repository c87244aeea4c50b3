//! Pictures and poses: `plot`, `pose`, `demo`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use animcurve::skeleton::Skeleton;
use animcurve::{format::write_f64, AnyChannel, Channel, Clip};
use animcurve_io::anim;
use animcurve_io::table::json_number;
use animcurve_io::FormatError;

use super::*;
use animcurve::rig::Rig;
use animcurve_io::registry::LoadedRig;

/// Arguments of `animcurve plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The file with the channel to draw (.anim, .bvh or .acz).
    input: PathBuf,
    /// The channel, by name or index, or a rotation track by name.
    #[arg(long, allow_hyphen_values = true)]
    channel: String,
    /// Another file whose same channel (by index) is drawn as samples underneath (e.g. the BVH a fit came from).
    #[arg(long)]
    samples: Option<PathBuf>,
    /// The PNG to write.
    #[arg(short, long)]
    output: PathBuf,
    /// For a rotation track: draw Euler angles in degrees of this order (XYZ ... ZYX
    /// intrinsic, xyz ... zyx extrinsic), unrolled along the curve, instead of the
    /// quaternion's w x y z.
    #[arg(long, value_name = "ORDER")]
    euler: Option<String>,
}

/// `animcurve plot` of a rotation track (`--channel` named one).
fn plot_track(args: &PlotArgs, clip: &Clip, index: usize) -> Result<()> {
    if args.samples.is_some() {
        return Err(message(format!(
            "--samples draws a scalar channel's samples; '{}' is a rotation track",
            args.channel
        )));
    }
    let view = match &args.euler {
        Some(order) => crate::plot::RotationView::Euler(euler_order(order)?),
        None => crate::plot::RotationView::Quaternion,
    };
    let title = format!("{}: {}", args.input.display(), clip.rotation_names()[index]);
    crate::plot::plot_rotation(&args.output, &title, &clip.rotations()[index], view)
        .map_err(|e| message(format!("{}: cannot draw the plot: {e}", args.output.display())))?;
    println!("wrote {}", args.output.display());
    Ok(())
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
    if let Some(animcurve::Track::Rotation(index)) = clip.track(&args.channel) {
        return plot_track(args, &clip, index);
    }
    if args.euler.is_some() {
        return Err(message(format!(
            "--euler draws a rotation track as angles; '{}' is not one of {}'s rotation tracks",
            args.channel,
            args.input.display()
        )));
    }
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
    /// The rig: a course skeleton (.skel) or a BVH (its own hierarchy), known by content.
    rig: PathBuf,
    /// The clip driving it (.anim, BVH, .acz, a fit or compress output): its channels in
    /// order are the rig's values (.skel: 0-2 root translation, then x, y, z per joint;
    /// BVH: its channels in file order).
    clip: PathBuf,
    /// The time in seconds.
    #[arg(long, allow_hyphen_values = true)]
    time: Option<String>,
    /// A file with one time per line; every output line then starts with its time:
    /// `t joint x y z`.
    #[arg(long)]
    times_file: Option<PathBuf>,
    /// Print JSON: a list of {"name", "position": [x, y, z]} (with --times-file, a list of
    /// {"time", "joints": [...]}).
    #[arg(long)]
    json: bool,
}

/// Every joint's world position on `rig` for pose values `dofs` (the clip's channels at a
/// time); too few values is an error naming `clip` (the course's own words for a skeleton).
/// `posed` is `loaded.rig()`, built once for every time.
fn rig_positions(loaded: &LoadedRig, posed: &Rig, dofs: &[f64], clip: &Path) -> Result<Vec<[f64; 3]>> {
    if let LoadedRig::Skel(s) = loaded {
        return s
            .joint_positions(dofs)
            .map_err(|e| message(format!("{}: {e}", clip.display())));
    }
    if dofs.len() < posed.dof_count() {
        return Err(message(format!(
            "{}: the BVH rig takes {} channels (its hierarchy's, in file order); found {}",
            clip.display(),
            posed.dof_count(),
            dofs.len()
        )));
    }
    Ok(posed.joint_positions(dofs))
}

/// Joint positions of a rig driven by a clip of rotation tracks (the rig's Euler
/// rotations read as one track per rotating joint, in joint order).
fn track_positions(posed: &Rig, pose: &animcurve::Pose, clip: &Path) -> Result<Vec<[f64; 3]>> {
    if posed.layout_mismatch(pose.values.len(), pose.rotations.len()).is_some() {
        return Err(message(format!(
            "{}: with rotation tracks the rig takes {} (its translations, then one track per rotating joint, in joint order); found {}",
            clip.display(),
            animcurve::rig::channels_and_tracks(posed.dof_count(), posed.rotation_count()),
            animcurve::rig::channels_and_tracks(pose.values.len(), pose.rotations.len())
        )));
    }
    Ok(posed.joint_positions_with(&pose.values, &pose.rotations))
}

/// World positions of every joint of `skeleton` driven by `anim` at `t`.
pub fn posed_joints(skeleton: &Skeleton, clip: &Clip, t: f64, anim_name: &Path) -> Result<Vec<[f64; 3]>> {
    let dofs: Vec<f64> = clip.channels().iter().map(|c| c.evaluate(t)).collect();
    skeleton
        .joint_positions(&dofs)
        .map_err(|e| message(format!("{}: {e}", anim_name.display())))
}

fn joints_json(out: &mut String, names: &[String], positions: &[[f64; 3]]) {
    out.push('[');
    for (i, (name, p)) in names.iter().zip(positions).enumerate() {
        let name = serde_json::to_string(name).unwrap_or_default();
        let _ = write!(out, "{}{{\"name\":{name},\"position\":[", if i > 0 { "," } else { "" });
        for (k, v) in p.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            json_number(out, *v);
        }
        out.push_str("]}");
    }
    out.push(']');
}

/// `animcurve pose RIG CLIP --time T` (or `--times-file F`).
pub fn pose(args: &PoseArgs) -> Result<()> {
    let rig = animcurve_io::registry::load_rig(&args.rig)?;
    let clip = load(&args.clip)?;
    let single: Vec<String> = args.time.iter().cloned().collect();
    let times = times_from(
        &single,
        &|_| "--time".to_string(),
        "--time T",
        args.times_file.as_deref(),
    )?;
    let each_line_timed = args.times_file.is_some();
    // By rotation tracks or rotation vectors when the clip has them (Rig::for_clip).
    let tracks = clip.rotation_count() > 0
        || animcurve::rig::is_rotation_vector_clip(&clip)
        || matches!(rig, LoadedRig::Gltf(_) | LoadedRig::Usda { .. });
    let posed = rig.rig_for(&clip);
    let names: Vec<String> = posed.joints.iter().map(|j| j.name.clone()).collect();
    let mut cursors = vec![animcurve::Cursor::default(); clip.len()];
    let mut pose = animcurve::Pose::for_clip(&clip);
    let mut out = String::new();
    if args.json && each_line_timed {
        out.push('[');
    }
    for (n, &t) in times.iter().enumerate() {
        // Cursors made for this clip: the length always matches.
        let _ = clip.evaluate_with(t, &mut cursors, &mut pose);
        let positions = if tracks {
            track_positions(&posed, &pose, &args.clip)?
        } else {
            rig_positions(&rig, &posed, &pose.values, &args.clip)?
        };
        if args.json {
            if each_line_timed {
                out.push_str(if n > 0 { ",{\"time\":" } else { "{\"time\":" });
                json_number(&mut out, t);
                out.push_str(",\"joints\":");
                joints_json(&mut out, &names, &positions);
                out.push('}');
            } else {
                joints_json(&mut out, &names, &positions);
            }
            continue;
        }
        for (name, p) in names.iter().zip(&positions) {
            if each_line_timed {
                write_f64(&mut out, t);
                out.push(' ');
            }
            out.push_str(name);
            for v in p {
                out.push(' ');
                write_f64(&mut out, *v);
            }
            out.push('\n');
        }
    }
    if args.json {
        if each_line_timed {
            out.push(']');
        }
        out.push('\n');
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
