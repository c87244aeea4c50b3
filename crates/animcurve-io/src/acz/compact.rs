//! Version 3 of `.acz`: the channels' descriptions compact (docs/compressed-format.md).
//! A capture's channels share their timing and modes, their names share prefixes (`Hips.`,
//! `LeftUpLeg.rotvec.`), and most lengths fit a byte: so version 2's 46 fixed bytes and
//! whole name per channel become about 20, which at loose tolerances is a fifth of a file.
//! The samples' data is the same bytes in every version.

use animcurve::compress::{CompressedChannel, CompressedParts};
use animcurve::{Clip, Extrapolation, Marker};

use super::{
    extrapolation_code, extrapolation_from_code, first_version, method_code, method_from_code, method_params,
    push_channel, Reader, MAGIC,
};
use crate::FormatError;

/// Flags of the clip header: every channel has the same start, period and sample count /
/// the same extrapolation modes (then stored once, not per channel).
const SHARED_TIMING: u8 = 1;
const SHARED_MODES: u8 = 2;
/// The clip's markers follow the last channel (version 4).
const MARKERS: u8 = 4;

/// The least bytes a marker takes (its name's length, its time).
const LEAST_MARKER_BYTES: usize = 1 + 8;

/// Flags of a channel's method byte (its low four bits are the method code): `min` /
/// `step` stored (absent: `+0.0`).
const HAS_MIN: u8 = 0x10;
const HAS_STEP: u8 = 0x20;
/// The stored `min` and `step` are `f32` (four bytes each), being `f32` numbers.
const SINGLE: u8 = 0x40;

/// The least bytes a channel takes (prefix, suffix length, method, data length).
const LEAST_CHANNEL_BYTES: usize = 4;

/// Append `value` as an unsigned LEB128 varint (seven bits a byte, low first).
fn varint(out: &mut Vec<u8>, mut value: u64) {
    while value >= 0x80 {
        out.push((value as u8 & 0x7f) | 0x80);
        value >>= 7;
    }
    out.push(value as u8);
}

/// A channel's timing: start and period (as bits, so `-0.0` and NaN payloads compare as
/// stored) and sample count.
fn timing(c: &CompressedChannel) -> (u64, u64, usize) {
    let (start, period, count, ..) = c.parts();
    (start.to_bits(), period.to_bits(), count)
}

/// Two modes in one byte: before in the low four bits, after in the high four.
fn modes_byte((before, after): (Extrapolation, Extrapolation)) -> u8 {
    extrapolation_code(before) | (extrapolation_code(after) << 4)
}

/// `bit` when `set`, else nothing.
fn flag(set: bool, bit: u8) -> u8 {
    if set {
        bit
    } else {
        0
    }
}

fn write_timing(out: &mut Vec<u8>, c: &CompressedChannel) {
    let (start, period, count, ..) = c.parts();
    out.extend_from_slice(&start.to_le_bytes());
    out.extend_from_slice(&period.to_le_bytes());
    varint(out, count as u64);
}

/// Version 3's bytes before the checksum.
pub(super) fn write(range: (f64, f64), channels: &[(&str, &CompressedChannel)], markers: &[Marker]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    varint(&mut out, channels.len() as u64);
    out.extend_from_slice(&range.0.to_le_bytes());
    out.extend_from_slice(&range.1.to_le_bytes());
    let first = channels.first().map(|(_, c)| *c);
    let all = |same: &dyn Fn(&CompressedChannel, &CompressedChannel) -> bool| {
        first.is_some_and(|f| channels.iter().all(|(_, c)| same(f, c)))
    };
    let shared_timing = all(&|a, b| timing(a) == timing(b));
    let shared_modes = all(&|a, b| a.extrapolation() == b.extrapolation());
    out.push(
        flag(shared_timing, SHARED_TIMING) | flag(shared_modes, SHARED_MODES) | flag(!markers.is_empty(), MARKERS),
    );
    if let Some(f) = first {
        if shared_timing {
            write_timing(&mut out, f);
        }
        if shared_modes {
            out.push(modes_byte(f.extrapolation()));
        }
    }
    let mut previous: &[u8] = &[];
    for (name, c) in channels {
        let name = name.as_bytes();
        let prefix = previous.iter().zip(name).take_while(|(a, b)| a == b).count();
        varint(&mut out, prefix as u64);
        varint(&mut out, (name.len() - prefix) as u64);
        out.extend_from_slice(&name[prefix..]);
        previous = name;
        if !shared_timing {
            write_timing(&mut out, c);
        }
        if !shared_modes {
            out.push(modes_byte(c.extrapolation()));
        }
        let (.., method, min, step, data) = c.parts();
        let (has_min, has_step) = (min.to_bits() != 0, step.to_bits() != 0);
        let single = [min, step]
            .iter()
            .all(|&x| f64::from(x as f32).to_bits() == x.to_bits());
        let (code, (stride, bits)) = (method_code(method), method_params(method));
        out.push(code | flag(has_min, HAS_MIN) | flag(has_step, HAS_STEP) | flag(single, SINGLE));
        if uses_stride(code) {
            varint(&mut out, stride as u64);
        }
        if uses_bits(code) {
            out.push(bits);
        }
        for (stored, x) in [(has_min, min), (has_step, step)] {
            match (stored, single) {
                (false, _) => {}
                (true, true) => out.extend_from_slice(&(x as f32).to_le_bytes()),
                (true, false) => out.extend_from_slice(&x.to_le_bytes()),
            }
        }
        varint(&mut out, data.len() as u64);
        out.extend_from_slice(data);
    }
    if !markers.is_empty() {
        varint(&mut out, markers.len() as u64);
        for m in markers {
            varint(&mut out, m.name.len() as u64);
            out.extend_from_slice(m.name.as_bytes());
            out.extend_from_slice(&m.time.to_le_bytes());
        }
    }
    out
}

/// Whether method `code` stores its bit count (fixed, delta, resampled, resampled delta,
/// predictive rice and range: their order; quantize16's is 16 by definition).
fn uses_bits(code: u8) -> bool {
    matches!(code, 2 | 3 | 4 | 7 | 8 | 9)
}

/// Whether method `code` stores a stride (resampled, resampled delta).
fn uses_stride(code: u8) -> bool {
    matches!(code, 4 | 7)
}

/// A timing read from the file: start, period, sample count.
fn read_timing(r: &mut Reader<'_>) -> Result<(f64, f64, usize), FormatError> {
    let start = r.f64("the start time")?;
    let period = r.f64("the period")?;
    // The core refuses counts past its limit with the channel named; this only keeps
    // the number in range of the platform.
    let count = r.varint("the sample count", u32::MAX as u64)? as usize;
    Ok((start, period, count))
}

/// Two extrapolation modes from their byte.
fn read_modes(r: &mut Reader<'_>) -> Result<(Extrapolation, Extrapolation), FormatError> {
    let byte = r.u8("the extrapolation modes")?;
    match (extrapolation_from_code(byte & 0x0f), extrapolation_from_code(byte >> 4)) {
        (Some(before), Some(after)) => Ok((before, after)),
        _ => {
            r.pos -= 1;
            Err(r.fail("two extrapolation codes 0-4 (before in the low four bits, after in the high four)"))
        }
    }
}

/// The clip after the magic (and before the checksum) of a version 4 or 3 file.
pub(super) fn read_body(r: &mut Reader<'_>, version: u8) -> Result<Clip, FormatError> {
    let file = r.file;
    let count_at = r.pos;
    let count = r.varint("the channel count", u32::MAX as u64)? as usize;
    let range = (r.f64("the range start")?, r.f64("the range end")?);
    let flags_at = r.pos;
    let flags = r.u8("the clip's flags")?;
    let known = if version >= 4 {
        SHARED_TIMING | SHARED_MODES | MARKERS
    } else {
        SHARED_TIMING | SHARED_MODES
    };
    if flags & !known != 0 {
        r.pos = flags_at;
        return Err(r.fail(if version >= 4 {
            "clip flags 0-7 (shared timing 1, shared modes 2, markers 4)"
        } else {
            "clip flags 0-3 (shared timing 1, shared modes 2)"
        }));
    }
    let shared_timing = if flags & SHARED_TIMING != 0 {
        Some(read_timing(r)?)
    } else {
        None
    };
    let shared_modes = if flags & SHARED_MODES != 0 {
        Some(read_modes(r)?)
    } else {
        None
    };
    let room = (r.bytes.len() - r.pos) / LEAST_CHANNEL_BYTES;
    if count > room {
        return Err(FormatError::Unsupported(format!(
            "{file}: byte {count_at}: the file claims {} but its {} bytes hold at most {room}",
            animcurve::format::counted(count, "channel"),
            r.bytes.len()
        )));
    }
    let mut clip = Clip::with_range(range).map_err(|e| FormatError::Unsupported(format!("{file}: byte 5: {e}")))?;
    let mut previous: Vec<u8> = Vec::new();
    for i in 0..count {
        let prefix_at = r.pos;
        let prefix = r.varint("the length of the name's prefix", previous.len() as u64)? as usize;
        let suffix = r.varint("the length of the name's suffix", (r.bytes.len() - r.pos) as u64)? as usize;
        let mut name = previous[..prefix].to_vec();
        name.extend_from_slice(r.take(suffix, "the rest of a channel name")?);
        let text = String::from_utf8(name.clone()).map_err(|_| {
            FormatError::Unsupported(format!(
                "{file}: byte {prefix_at}: expected a UTF-8 channel name, found other bytes"
            ))
        })?;
        previous = name;
        let (start, period, samples) = match shared_timing {
            Some(t) => t,
            None => read_timing(r)?,
        };
        let modes = match shared_modes {
            Some(m) => m,
            None => read_modes(r)?,
        };
        let at = r.pos;
        let byte = r.u8("a method byte")?;
        let code = byte & 0x0f;
        let known = if version >= 4 { 0x7f } else { 0x3f };
        if byte & !known != 0 {
            r.pos = at;
            return Err(r.fail(if version >= 4 {
                "a method byte (code in the low four bits, 0x10 min, 0x20 step, 0x40 both f32)"
            } else {
                "a method byte (code in the low four bits, 0x10 min, 0x20 step)"
            }));
        }
        let stride = if uses_stride(code) {
            r.varint("the stride", u16::MAX as u64)? as u16
        } else {
            0
        };
        let bits = if uses_bits(code) {
            r.u8("the bit count")?
        } else if code == 1 {
            16 // quantize16's width, by definition
        } else {
            0
        };
        let method = method_from_code(code, stride, bits)
            .filter(|&m| first_version(m) <= version)
            .ok_or_else(|| {
                FormatError::Unsupported(format!(
                    "{file}: byte {at}: expected a method code 0-9 with valid parameters (in version {version}), found code {code}, stride {stride}, bits {bits}"
                ))
            })?;
        let mut stored = |flag: u8, what: &str| match (byte & flag != 0, byte & SINGLE != 0) {
            (false, _) => Ok(0.0),
            (true, true) => r.f32(what).map(f64::from),
            (true, false) => r.f64(what),
        };
        let min = stored(HAS_MIN, "the minimum")?;
        let step = stored(HAS_STEP, "the step")?;
        let data_len = r.varint("the data length", (r.bytes.len() - r.pos) as u64)? as usize;
        let data = r.take(data_len, "the channel data")?.to_vec();
        let parts = CompressedParts {
            start,
            period,
            count: samples,
            method,
            min,
            step,
            data,
            extrapolation: modes,
        };
        push_channel(file, &mut clip, i, text, parts)?;
    }
    if flags & MARKERS != 0 {
        read_markers(r, &mut clip)?;
    }
    Ok(clip)
}

/// The markers after the channels: a count, then each name (length, UTF-8) and time, in
/// time order (so that each goes in at the end: a hostile order cannot make reading
/// quadratic), each within the clip's range.
fn read_markers(r: &mut Reader<'_>, clip: &mut Clip) -> Result<(), FormatError> {
    let room = (r.bytes.len() - r.pos) / LEAST_MARKER_BYTES;
    let count = r.varint("the marker count", room as u64)? as usize;
    let mut previous = f64::NEG_INFINITY;
    for _ in 0..count {
        let at = r.pos;
        let len = r.varint("the length of a marker's name", (r.bytes.len() - r.pos) as u64)? as usize;
        let name = String::from_utf8(r.take(len, "a marker's name")?.to_vec()).map_err(|_| {
            FormatError::Unsupported(format!(
                "{}: byte {at}: expected a UTF-8 marker name, found other bytes",
                r.file
            ))
        })?;
        let time_at = r.pos;
        let time = r.f64("a marker's time")?;
        let refused =
            |why: String| FormatError::Unsupported(format!("{}: byte {time_at}: marker '{name}': {why}", r.file));
        if time < previous {
            return Err(refused(format!(
                "expected markers in time order, found {time} after {previous}"
            )));
        }
        previous = time;
        clip.add_marker(name.clone(), time)
            .map_err(|e| refused(e.to_string()))?;
    }
    Ok(())
}
