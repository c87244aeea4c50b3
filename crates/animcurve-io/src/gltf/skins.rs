//! A glTF's skins: joints and inverse bind matrices.

use super::buffers::check_accessor;
use super::{refused, GltfSkin};
use crate::FormatError;

/// Every skin with its joints and inverse bind matrices (a MAT4 float accessor, one per joint).
pub(super) fn skins(file: &str, gltf: &::gltf::Gltf, buffers: &[Vec<u8>]) -> Result<Vec<GltfSkin>, FormatError> {
    use ::gltf::json::accessor::{ComponentType as C, Type as T};
    use ::gltf::json::validation::Checked::Valid;
    let root = gltf.as_json();
    let mut out = Vec::new();
    for (k, skin) in root.skins.iter().enumerate() {
        let at = format!("skin {k}");
        let joints: Vec<usize> = skin.joints.iter().map(|j| j.value()).collect();
        if let Some(bad) = joints.iter().find(|&&j| j >= root.nodes.len()) {
            return Err(refused(
                file,
                format!("{at}: joint node {bad} is not in the file ({} nodes)", root.nodes.len()),
            ));
        }
        let inverse_bind_matrices = match skin.inverse_bind_matrices {
            None => vec![glam::DMat4::IDENTITY; joints.len()],
            Some(index) => {
                let index = index.value();
                let json = root
                    .accessors
                    .get(index)
                    .ok_or_else(|| refused(file, format!("{at}: accessor {index} is not in the file")))?;
                let typed = matches!((&json.component_type, &json.type_), (Valid(c), Valid(T::Mat4)) if c.0 == C::F32);
                if !typed || json.buffer_view.is_some_and(|v| v.value() >= root.buffer_views.len()) {
                    return Err(refused(
                        file,
                        format!("{at}: inverse bind matrices (accessor {index}) must be float MAT4"),
                    ));
                }
                let accessor = gltf
                    .accessors()
                    .nth(index)
                    .ok_or_else(|| refused(file, format!("{at}: accessor {index} is not in the file")))?;
                check_accessor(file, &accessor, buffers, &format!("{at}: inverse bind matrices"))?;
                let unreadable = || refused(file, format!("{at}: its inverse bind matrices cannot be read"));
                let skin = gltf.skins().nth(k).ok_or_else(unreadable)?;
                let reader = skin.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
                let matrices: Vec<glam::DMat4> = reader
                    .read_inverse_bind_matrices()
                    .ok_or_else(unreadable)?
                    .map(|m| glam::Mat4::from_cols_array_2d(&m).as_dmat4())
                    .collect();
                if matrices.len() != joints.len() {
                    return Err(refused(
                        file,
                        format!(
                            "{at}: {} inverse bind matrices for {} joints",
                            matrices.len(),
                            joints.len()
                        ),
                    ));
                }
                matrices
            }
        };
        out.push(GltfSkin {
            name: skin.name.clone().unwrap_or_else(|| format!("skin{k}")),
            joints,
            inverse_bind_matrices,
        });
    }
    Ok(out)
}
