//! Versions 1 and 2 of `.acz`: every channel's description in a fixed layout (46 bytes
//! besides its name and data). Read for files written before version 3; written on
//! request ([`super::to_bytes_v2`]) for readers that know no later version.

use animcurve::compress::{CompressedChannel, CompressedParts};
use animcurve::Clip;

use super::{
    extrapolation_code, extrapolation_from_code, first_version, method_code, method_from_code, method_params,
    push_channel, Reader, CHANNEL_HEADER_BYTES, MAGIC_V2,
};
use crate::FormatError;

/// Version 2's bytes before the checksum.
pub(super) fn write(range: (f64, f64), channels: &[(&str, &CompressedChannel)]) -> Result<Vec<u8>, FormatError> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC_V2);
    out.extend_from_slice(&(channels.len() as u32).to_le_bytes());
    out.extend_from_slice(&range.0.to_le_bytes());
    out.extend_from_slice(&range.1.to_le_bytes());
    for (name, c) in channels {
        let (start, period, count, method, min, step, data) = c.parts();
        if first_version(method) > 2 {
            return Err(FormatError::Unsupported(format!(
                "channel '{name}' is stored as {method}, which format version 2 has no code for (write version {})",
                first_version(method)
            )));
        }
        let name_bytes = name.as_bytes();
        if name_bytes.len() > u16::MAX as usize {
            return Err(FormatError::Unsupported(format!(
                "channel name longer than 65535 bytes: '{name}'"
            )));
        }
        out.extend_from_slice(&(name_bytes.len() as u16).to_le_bytes());
        out.extend_from_slice(name_bytes);
        out.extend_from_slice(&start.to_le_bytes());
        out.extend_from_slice(&period.to_le_bytes());
        out.extend_from_slice(&(count as u32).to_le_bytes());
        let (before, after) = c.extrapolation();
        out.push(extrapolation_code(before));
        out.push(extrapolation_code(after));
        out.push(method_code(method));
        let (stride, bits) = method_params(method);
        out.extend_from_slice(&stride.to_le_bytes());
        out.push(bits);
        out.extend_from_slice(&min.to_le_bytes());
        out.extend_from_slice(&step.to_le_bytes());
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(data);
    }
    Ok(out)
}

/// The clip after the magic (and before any checksum) of a version 1 or 2 file.
pub(super) fn read_body(r: &mut Reader<'_>) -> Result<Clip, FormatError> {
    let file = r.file;
    let count = r.u32("the channel count")?;
    let range = (r.f64("the range start")?, r.f64("the range end")?);
    // Each channel takes at least its header: more channels than that cannot be there.
    let room = (r.bytes.len() - r.pos) / (2 + CHANNEL_HEADER_BYTES);
    if count as usize > room {
        return Err(FormatError::Unsupported(format!(
            "{file}: byte 4: the file claims {} but its {} bytes hold at most {room}",
            animcurve::format::counted(count as usize, "channel"),
            r.bytes.len()
        )));
    }
    let mut clip = Clip::with_range(range).map_err(|e| FormatError::Unsupported(format!("{file}: byte 8: {e}")))?;
    for i in 0..count as usize {
        let len = r.u16("a channel name length")? as usize;
        let name = r.name(len)?;
        let start = r.f64("the start time")?;
        let period = r.f64("the period")?;
        let samples = r.u32("the sample count")? as usize;
        let mode =
            |code: u8, r: &Reader<'_>| extrapolation_from_code(code).ok_or_else(|| r.fail("an extrapolation code 0-4"));
        let before = r.u8("the before mode")?;
        let before = mode(before, r)?;
        let after = r.u8("the after mode")?;
        let after = mode(after, r)?;
        let at = r.pos;
        let code = r.u8("a method code")?;
        let stride = r.u16("the stride")?;
        let bits = r.u8("the bit count")?;
        let method = method_from_code(code, stride, bits)
            .filter(|&m| first_version(m) <= 2)
            .ok_or_else(|| FormatError::Unsupported(format!("{file}: byte {at}: expected a method code 0-8 with valid parameters (predictor order 1 or 2), found code {code}, stride {stride}, bits {bits}")))?;
        let min = r.f64("the minimum")?;
        let step = r.f64("the step")?;
        let data_len = r.u32("the data length")? as usize;
        let data = r.take(data_len, "the channel data")?.to_vec();
        let parts = CompressedParts {
            start,
            period,
            count: samples,
            method,
            min,
            step,
            data,
            extrapolation: (before, after),
        };
        push_channel(file, &mut clip, i, name, parts)?;
    }
    Ok(clip)
}
