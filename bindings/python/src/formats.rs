//! Files: reading by content through `animcurve-io`'s registry (the CLI's and the
//! browser's way), writing by the extension asked for.

use std::sync::Arc;

use animcurve_io::registry::{self, Format, Loaded};
use pyo3::prelude::*;

use crate::clips::Clip;
use crate::errors::{err, format_err};

/// Read a clip: .anim, .bvh, .acz, glTF (`walk.glb#Run` for one animation) or .usda,
/// recognized by content (whatever the file's name).
#[pyfunction]
pub(crate) fn load(path: std::path::PathBuf) -> PyResult<Clip> {
    // `walk.glb#Run`: one animation of a glTF, by name or index (the registry's convention).
    if !path.exists() && path.to_string_lossy().contains('#') {
        let clip = registry::load_clip(&path).map_err(format_err)?;
        return Ok(Clip {
            inner: Arc::new(clip),
            bvh: None,
        });
    }
    let loaded = registry::load(&path).map_err(format_err)?;
    let clip = loaded.to_clip(&path.display().to_string()).map_err(format_err)?;
    Ok(Clip {
        inner: Arc::new(clip),
        bvh: match loaded {
            Loaded::Bvh(b) => Some(b),
            _ => None,
        },
    })
}

/// The names of a glTF's animations, in order: what `load("walk.glb#Run")` picks (an
/// unnamed one is `animation<i>`). Read from the document alone (a `.gltf`'s separate
/// buffer files are not needed); any other file is refused.
#[pyfunction]
pub(crate) fn animation_names(path: std::path::PathBuf) -> PyResult<Vec<String>> {
    let bytes = animcurve_io::read_bytes(&path).map_err(format_err)?;
    animcurve_io::gltf::animation_names(&path.display().to_string(), &bytes).map_err(format_err)
}

/// How `Clip.save` writes what needs more than the clip.
pub(crate) struct SaveOptions<'a> {
    /// glTF: the rig whose nodes the clip moves (else a BVH clip's own hierarchy); .usda:
    /// the rig to write as a UsdSkel skeleton (else the channels as splines).
    pub rig: Option<&'a crate::rigs::Rig>,
    /// glTF: the times the animation covers (else the clip's range).
    pub range: Option<(f64, f64)>,
    /// .usda: time codes per second.
    pub time_codes_per_second: f64,
    /// .usda with a rig: the skeleton's samples per second (else the clip's own sample
    /// rate, else 30, as `convert --usd-skel`); glTF: the clip sampled at this rate into
    /// LINEAR samplers (else keys and tangents), as `convert --rate`.
    pub rate: Option<f64>,
}

impl SaveOptions<'_> {
    /// An option given for a format that does not use it, refused rather than ignored.
    fn unused_by(&self, format: Format) -> Option<&'static str> {
        let skeleton = format == Format::Usda && self.rig.is_some();
        if self.rig.is_some() && !matches!(format, Format::Gltf | Format::Usda) {
            Some("rig is for a glTF output (the nodes it moves) or a .usda one (a UsdSkel skeleton)")
        } else if self.range.is_some() && format != Format::Gltf {
            Some("range is for a glTF output (the times its animation covers)")
        } else if self.rate.is_some() && !skeleton && format != Format::Gltf {
            Some("rate is for a glTF output (LINEAR samples) or a .usda one with a rig (its skeleton's samples per second)")
        } else {
            None
        }
    }
}

/// Write `clip` to `path` in the format its extension names (.anim, .acz, .bvh, .glb,
/// .gltf, .usda). What the format leaves out or changes (an .anim the names of plain
/// channels; a glTF or .usda what its export notes, a glTF's cycles written out among
/// them; .bvh the markers) is a `UserWarning` each, the command line's notes: the file is
/// written either way.
pub(crate) fn save(clip: &Clip, path: &std::path::Path, options: &SaveOptions<'_>) -> PyResult<()> {
    let writes = [Format::Anim, Format::Acz, Format::Bvh, Format::Gltf, Format::Usda];
    let format = registry::output_format(path, "Clip.save", &writes).map_err(format_err)?;
    if let Some(why) = options.unused_by(format) {
        return Err(err(format!("Clip.save to {}: {why}", path.display())));
    }
    let mut notes = write(clip, path, options, format)?;
    notes.extend(match format {
        Format::Anim => animcurve_io::anim::names_left_out(&clip.inner),
        _ => registry::markers_left_out(&clip.inner, format),
    });
    Python::attach(|py| {
        notes.iter().try_for_each(|note| {
            let text = std::ffi::CString::new(format!("{}: {note}", path.display())).unwrap_or_default();
            PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &text, 1)
        })
    })
}

/// The writing itself, by format; the export's notes.
fn write(clip: &Clip, path: &std::path::Path, options: &SaveOptions<'_>, format: Format) -> PyResult<Vec<String>> {
    match format {
        Format::Usda => match options.rig {
            None => animcurve_io::usda::save(path, &clip.inner, options.time_codes_per_second).map_err(format_err),
            Some(rig) => {
                let fps = animcurve_io::usda::skeleton_rate(&clip.inner, options.rate);
                animcurve::fit::check_rate(fps).map_err(crate::errors::argument_err)?;
                let rig = rig.inner.rig_for(&clip.inner);
                animcurve_io::usda::save_skel(path, &rig, &clip.inner, fps, options.time_codes_per_second)
                    .map_err(format_err)?;
                Ok(Vec::new())
            }
        },
        Format::Gltf => {
            let rig = match (options.rig, &clip.bvh) {
                (Some(r), _) => r.inner.rig_for(&clip.inner),
                (None, Some(b)) => b.rig().for_clip(&clip.inner),
                (None, None) => {
                    return Err(err(
                        "a glTF moves a rig's nodes: pass rig=animcurve.load_rig(...) (a .skel, BVH, glTF or UsdSkel .usda)",
                    ))
                }
            };
            let name = path
                .file_stem()
                .map_or_else(|| "animation".to_string(), |s| s.to_string_lossy().into_owned());
            if let Some(rate) = options.rate {
                animcurve::fit::check_rate(rate).map_err(crate::errors::argument_err)?;
            }
            let options = animcurve_io::gltf::ExportOptions {
                name,
                range: options.range,
                sample_rate: options.rate,
            };
            let exported = animcurve_io::gltf::export(&rig, &clip.inner, &options).map_err(format_err)?;
            exported.save(path).map_err(format_err)?;
            Ok(exported.notes)
        }
        Format::Anim => {
            let anim = animcurve_io::anim::from_clip(&clip.inner, None)
                .map_err(|e| err(format!("{e}; fit the clip first (Clip.fit) to save it as .anim")))?;
            animcurve_io::anim::save(path, &anim).map_err(format_err)?;
            Ok(Vec::new())
        }
        Format::Acz => animcurve_io::acz::save(path, &clip.inner)
            .map_err(format_err)
            .map(|()| Vec::new()),
        _ => {
            let template = clip
                .bvh
                .as_ref()
                .ok_or_else(|| err("only a clip read from a BVH file can be written as BVH (it needs a hierarchy)"))?;
            let out = template
                .with_motion_from(&clip.inner, template.frame_time)
                .map_err(format_err)?;
            animcurve_io::bvh::save(path, &out).map_err(format_err)?;
            Ok(Vec::new())
        }
    }
}
