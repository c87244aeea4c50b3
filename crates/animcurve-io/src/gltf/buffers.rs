//! A glTF's buffers (the GLB's binary chunk, data URIs, files beside it) and the checks of
//! accessors and views the `gltf` crate's readers assume.

use std::path::Path;

use base64::Engine as _;

use super::refused;
use crate::FormatError;

/// Where a `.gltf`'s external buffer files (`"uri": "scene.bin"`) come from.
#[derive(Clone, Copy, Debug)]
pub enum ExternalBuffers<'a> {
    /// Nowhere: only the GLB's chunk and data URIs are read.
    None,
    /// Files in this folder (a `.gltf` read from disk).
    Folder(&'a Path),
    /// Files the caller read, as (URI as the `.gltf` spells it, bytes): where there is no
    /// file system (the npm package, a browser).
    Given(&'a [(String, Vec<u8>)]),
}

/// Where a `.gltf` in `folder` finds the external buffer it names `uri` (relative to the
/// folder, `%20` and friends decoded): what [`ExternalBuffers::Folder`] reads.
pub fn external_buffer_path(folder: &Path, uri: &str) -> std::path::PathBuf {
    folder.join(percent_decoded(uri))
}

/// The buffers a caller read itself, paired for [`ExternalBuffers::Given`]: `files[i]`
/// is the bytes of `uris[i]` (the URIs as the `.gltf` names them); a count that differs
/// is refused.
pub fn given_buffers(uris: Vec<String>, files: Vec<Vec<u8>>) -> Result<Vec<(String, Vec<u8>)>, FormatError> {
    if uris.len() != files.len() {
        return Err(FormatError::Unsupported(format!(
            "files: expected one file for each of the {} uris, found {}",
            uris.len(),
            files.len()
        )));
    }
    Ok(uris.into_iter().zip(files).collect())
}

/// Every buffer's bytes: the GLB's binary chunk, a data URI, or an external file.
pub(super) fn load_buffers(
    file: &str,
    gltf: &::gltf::Gltf,
    external: ExternalBuffers<'_>,
) -> Result<Vec<Vec<u8>>, FormatError> {
    let mut out = Vec::new();
    for buffer in gltf.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                refused(
                    file,
                    format!("buffer {i} is the GLB's binary chunk, which the file lacks"),
                )
            })?,
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| refused(file, format!("buffer {i}: a data URI must be base64 (';base64,')")))?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload)
                    .map_err(|e| refused(file, format!("buffer {i}: its data URI is not base64 ({e})")))?
            }
            ::gltf::buffer::Source::Uri(uri) => match external {
                ExternalBuffers::None => {
                    return Err(refused(
                        file,
                        format!("buffer {i} is the external file '{uri}', and no folder was given to find it in"),
                    ))
                }
                ExternalBuffers::Folder(folder) => {
                    // (`read_bytes`: a URI naming a device or a pipe is not read without bound.)
                    let path = external_buffer_path(folder, uri);
                    crate::read_bytes(&path)
                        .map_err(|e| refused(file, format!("buffer {i}: cannot read its file ({e})")))?
                }
                ExternalBuffers::Given(files) => files
                    .iter()
                    .find(|(name, _)| name == uri || *name == percent_decoded(uri))
                    .map(|(_, bytes)| bytes.clone())
                    .ok_or_else(|| {
                        let given: Vec<&str> = files.iter().map(|(name, _)| name.as_str()).collect();
                        refused(
                            file,
                            format!(
                                "buffer {i} is the external file '{uri}', which was not given (given: {})",
                                if given.is_empty() {
                                    "none".to_string()
                                } else {
                                    given.join(", ")
                                }
                            ),
                        )
                    })?,
            },
        };
        if data.len() < buffer.length() {
            return Err(refused(
                file,
                format!("buffer {i} declares {} bytes but holds {}", buffer.length(), data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// `%20` and friends in a relative URI, decoded.
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&uri[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Check that an accessor's elements lie inside its view and its view inside its buffer
/// (the reader would otherwise index past them), and, for a sparse accessor, that its
/// indices and values do too and its indices rise strictly inside the count (the
/// specification's rule; the reader would skip any after one out of order). A sparse
/// accessor may have no view: its elements are then zeros but the substituted ones.
pub(super) fn check_accessor(
    file: &str,
    accessor: &::gltf::Accessor,
    buffers: &[Vec<u8>],
    role: &str,
) -> Result<(), FormatError> {
    let i = accessor.index();
    let count = accessor.count();
    if count == 0 {
        return Err(refused(
            file,
            format!("accessor {i} ({role}) has no elements (glTF needs at least one)"),
        ));
    }
    let element = accessor.size();
    match accessor.view() {
        Some(view) => check_run(
            file,
            &view,
            buffers,
            accessor.offset(),
            count,
            element,
            &format!("accessor {i} ({role})"),
        )?,
        None if accessor.sparse().is_some() => {}
        None => {
            return Err(refused(
                file,
                format!("accessor {i} ({role}) has no buffer view and is not sparse: it holds nothing"),
            ))
        }
    }
    let Some(sparse) = accessor.sparse() else {
        return Ok(());
    };
    let at = format!("accessor {i} ({role})'s sparse");
    let n = sparse.count();
    if n == 0 || n > count {
        return Err(refused(
            file,
            format!("{at} count is {n}; it must be 1 to the accessor's count, {count}"),
        ));
    }
    let (indices, values) = (sparse.indices(), sparse.values());
    let index_size = indices.index_type().size();
    check_run(
        file,
        &indices.view(),
        buffers,
        indices.offset(),
        n,
        index_size,
        &format!("{at} indices"),
    )?;
    check_run(
        file,
        &values.view(),
        buffers,
        values.offset(),
        n,
        element,
        &format!("{at} values"),
    )?;
    let mut previous: Option<u64> = None;
    for (k, index) in sparse_indices(&sparse, buffers).into_iter().enumerate() {
        if previous.is_some_and(|p| index <= p) || index >= count as u64 {
            return Err(refused(
                file,
                format!("{at} index {k} is {index}: indices must rise strictly and stay below the count, {count}"),
            ));
        }
        previous = Some(index);
    }
    Ok(())
}

/// A sparse accessor's indices, in file order (its runs checked by [`check_accessor`]).
pub(super) fn sparse_indices(sparse: &::gltf::accessor::sparse::Sparse, buffers: &[Vec<u8>]) -> Vec<u64> {
    let indices = sparse.indices();
    let (view, size) = (indices.view(), indices.index_type().size());
    let stride = view.stride().unwrap_or(size);
    let data = &buffers[view.buffer().index()][view.offset() + indices.offset()..];
    (0..sparse.count())
        .map(|k| {
            let bytes = &data[k * stride..k * stride + size];
            // Little-endian, one to four bytes.
            bytes.iter().rev().fold(0u64, |acc, &b| (acc << 8) | u64::from(b))
        })
        .collect()
}

/// Check that `count` elements of `element` bytes from `offset` in `view` (at its stride)
/// lie inside the view, and the view inside its buffer; `what` names them in refusals.
fn check_run(
    file: &str,
    view: &::gltf::buffer::View,
    buffers: &[Vec<u8>],
    offset: usize,
    count: usize,
    element: usize,
    what: &str,
) -> Result<(), FormatError> {
    let buffer = &buffers[view.buffer().index()];
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer.len()) {
        return Err(refused(
            file,
            format!(
                "buffer view {} ({what}) runs past its buffer's {} bytes",
                view.index(),
                buffer.len()
            ),
        ));
    }
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(refused(
            file,
            format!("{what}: its view strides {stride} bytes, less than its {element}-byte elements"),
        ));
    }
    let needed = (count - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(element))
        .and_then(|x| x.checked_add(offset));
    if needed.is_none_or(|needed| needed > view.length()) {
        return Err(refused(
            file,
            format!(
                "{what}: {count} elements of {element} bytes do not fit its view of {} bytes",
                view.length()
            ),
        ));
    }
    Ok(())
}

/// The element types the specification allows for a sampler's accessors (the `gltf`
/// crate's reader assumes them; their strides are [`check_accessor`]'s).
pub(super) fn check_types(
    file: &str,
    at: &str,
    root: &::gltf::json::Root,
    sampler: &::gltf::json::animation::Sampler,
    path: &::gltf::json::validation::Checked<::gltf::json::animation::Property>,
) -> Result<(), FormatError> {
    use ::gltf::json::accessor::{ComponentType as C, Type as T};
    use ::gltf::json::animation::Property as P;
    use ::gltf::json::validation::Checked::Valid;
    let kind = |index: usize| {
        let a = &root.accessors[index];
        match (&a.component_type, &a.type_) {
            (Valid(c), Valid(t)) => Some((c.0, *t)),
            _ => None,
        }
    };
    let (input, output) = (sampler.input.value(), sampler.output.value());
    if kind(input) != Some((C::F32, T::Scalar)) {
        return Err(refused(
            file,
            format!("{at}: input accessor {input} must hold float SCALAR times"),
        ));
    }
    let integers = [C::I8, C::U8, C::I16, C::U16];
    let ok = match (path, kind(output)) {
        (Valid(P::Translation | P::Scale), Some((C::F32, T::Vec3))) => true,
        (Valid(P::Rotation), Some((c, T::Vec4))) => c == C::F32 || integers.contains(&c),
        (Valid(P::MorphTargetWeights), Some((c, T::Scalar))) => c == C::F32 || integers.contains(&c),
        _ => false,
    };
    if !ok {
        let wanted = match path {
            Valid(P::Translation | P::Scale) => "float VEC3",
            Valid(P::Rotation) => "VEC4 of floats or normalized (unsigned) bytes or shorts",
            _ => "SCALAR of floats or normalized (unsigned) bytes or shorts",
        };
        return Err(refused(
            file,
            format!("{at}: output accessor {output} must hold {wanted}"),
        ));
    }
    Ok(())
}
