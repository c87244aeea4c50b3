//! A rig and its clip as a `UsdSkel` character: a `SkelRoot` holding a `Skeleton` (its
//! joints as paths, their rest and bind transforms) bound to a `SkelAnimation` whose
//! translations, rotations and scales are time samples, one per frame. USD splines are
//! scalar, so a skeleton's poses are samples: USD interpolates `float3` translations
//! linearly and `quatf` rotations by slerp between them. The layer says it is Y up in
//! meters (`upAxis`, `metersPerUnit`): a rig's numbers as the glTF written from it takes
//! them.

use std::fmt::Write as _;

use animcurve::rig::Rig;
use animcurve::{Clip, Pose};
use glam::{DAffine3, DMat4, DQuat, DVec3};

use super::write::{identifier, layer_header, number};
use crate::FormatError;

/// A matrix as USD writes one: rows of a row-vector matrix (glam's columns).
fn matrix(m: DMat4) -> String {
    let rows: Vec<String> = m
        .to_cols_array_2d()
        .iter()
        .map(|c| {
            format!(
                "({}, {}, {}, {})",
                number(c[0]),
                number(c[1]),
                number(c[2]),
                number(c[3])
            )
        })
        .collect();
    format!("( {} )", rows.join(", "))
}

fn list<T>(items: impl IntoIterator<Item = T>, show: impl Fn(T) -> String) -> String {
    let v: Vec<String> = items.into_iter().map(show).collect();
    format!("[{}]", v.join(", "))
}

fn vec3(v: DVec3) -> String {
    format!("({}, {}, {})", number(v.x), number(v.y), number(v.z))
}

/// The layer's text: `clip` playing `rig` sampled `fps` frames per second over the clip's
/// range, at `time_codes_per_second`.
pub fn skel_text(rig: &Rig, clip: &Clip, fps: f64, time_codes_per_second: f64) -> Result<String, FormatError> {
    if !(fps.is_finite() && fps > 0.0 && time_codes_per_second.is_finite() && time_codes_per_second > 0.0) {
        return Err(FormatError::Unsupported(format!(
            "frames and time codes per second must be numbers > 0, found {fps} and {time_codes_per_second}"
        )));
    }
    if let Some(why) = rig.clip_mismatch(clip) {
        return Err(FormatError::Unsupported(why));
    }
    let (start, end) = clip.range();
    let frames =
        animcurve::limits::samples_over(end - start, 1.0 / fps).map_err(|e| FormatError::Unsupported(e.to_string()))?;
    if frames.saturating_mul(rig.joints.len()) > animcurve::limits::MAX_BAKED_VALUES / 10 {
        return Err(FormatError::Unsupported(format!(
            "{frames} frames of {} joints is more than a skeleton animation may be written with",
            rig.joints.len()
        )));
    }
    // Joint paths: each joint's token under its parent's path.
    let mut siblings: Vec<std::collections::HashSet<String>> = vec![Default::default(); rig.joints.len() + 1];
    let mut paths: Vec<String> = Vec::with_capacity(rig.joints.len());
    for j in &rig.joints {
        let slot = j.parent.map_or(rig.joints.len(), |p| p);
        let token = identifier(&j.name, "_", &mut siblings[slot]);
        paths.push(match j.parent {
            Some(p) => format!("{}/{token}", paths[p]),
            None => token,
        });
    }
    let trs = |t: DVec3, r: DQuat, s: DVec3| DAffine3::from_scale_rotation_translation(s, r, t);
    let rest: Vec<DAffine3> = rig
        .joints
        .iter()
        .map(|j| {
            trs(
                DVec3::from_array(j.offset),
                j.rest_rotation,
                DVec3::from_array(j.rest_scale),
            )
        })
        .collect();
    let mut bind: Vec<DAffine3> = Vec::with_capacity(rest.len());
    for (j, r) in rig.joints.iter().zip(&rest) {
        bind.push(j.parent.map_or(*r, |p| bind[p] * *r));
    }
    let mut out = layer_header(
        "a rig as a UsdSkel skeleton, its clip as joint samples",
        (start, end),
        time_codes_per_second,
        // Where a layer says nothing USD takes centimetres (`metersPerUnit` 0.01): a rig
        // of meters would play a hundredth of its size in Blender. Every rig read here is
        // Y up, and its numbers are taken as meters, as the glTF written from it takes them.
        &["metersPerUnit = 1", "upAxis = \"Y\""],
    );
    let joints = list(&paths, |p| format!("\"{p}\""));
    let _ = writeln!(
        out,
        "def SkelRoot \"Character\"{}\n{{",
        super::write::markers_metadata(clip, time_codes_per_second)
    );
    let _ = writeln!(
        out,
        "    def Skeleton \"Skeleton\" (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )\n    {{"
    );
    let _ = writeln!(out, "        uniform token[] joints = {joints}");
    let _ = writeln!(
        out,
        "        uniform matrix4d[] restTransforms = {}",
        list(&rest, |m| matrix(DMat4::from(*m)))
    );
    let _ = writeln!(
        out,
        "        uniform matrix4d[] bindTransforms = {}",
        list(&bind, |m| matrix(DMat4::from(*m)))
    );
    let _ = writeln!(
        out,
        "        rel skel:animationSource = </Character/Skeleton/Animation>"
    );
    let _ = writeln!(out, "\n        def SkelAnimation \"Animation\"\n        {{");
    let _ = writeln!(out, "            uniform token[] joints = {joints}");
    let mut pose = Pose::for_clip(clip);
    let (mut translations, mut rotations, mut scales) = (String::new(), String::new(), String::new());
    let mut previous: Vec<DQuat> = vec![DQuat::IDENTITY; rig.joints.len()];
    for f in 0..frames {
        let t = start + f as f64 / fps;
        clip.evaluate(t, &mut pose);
        let code = number(t * time_codes_per_second);
        let mut ts = Vec::with_capacity(rig.joints.len());
        let mut qs = Vec::with_capacity(rig.joints.len());
        let mut ss = Vec::with_capacity(rig.joints.len());
        for (i, j) in rig.joints.iter().enumerate() {
            ts.push(vec3(rig.local_translation(j, &pose.values)));
            // Each sample in the hemisphere of the one before: slerp between them is then
            // the short way, as ours.
            let mut q = rig.local_rotation(j, &pose.values, &pose.rotations);
            if q.dot(previous[i]) < 0.0 {
                q = -q;
            }
            previous[i] = q;
            qs.push(format!(
                "({}, {}, {}, {})",
                number(q.w),
                number(q.x),
                number(q.y),
                number(q.z)
            ));
            ss.push(vec3(rig.local_scale(j, &pose.values)));
        }
        let _ = writeln!(translations, "                {code}: [{}],", ts.join(", "));
        let _ = writeln!(rotations, "                {code}: [{}],", qs.join(", "));
        let _ = writeln!(scales, "                {code}: [{}],", ss.join(", "));
    }
    for (kind, name, samples) in [
        ("float3[]", "translations", translations),
        ("quatf[]", "rotations", rotations),
        ("half3[]", "scales", scales),
    ] {
        let _ = writeln!(
            out,
            "            {kind} {name}.timeSamples = {{\n{samples}            }}"
        );
    }
    let _ = writeln!(out, "        }}\n    }}\n}}");
    Ok(out)
}
