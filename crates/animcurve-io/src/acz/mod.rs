//! The `.acz` format: a clip of compressed channels, versioned binary (see
//! `docs/compressed-format.md`). All numbers little-endian. The file codes (methods,
//! extrapolation modes) and the byte layout live here, not in the core: the core knows
//! methods, this module knows how a file spells them.
//!
//! ```text
//! "ACZ4"                      magic and format version 4 (what is written; "ACZ3", "ACZ2", "ACZ1" read)
//! varint channel count, f64 range start, f64 range end
//! u8 flags: 1 every channel's timing shared, 2 every channel's modes shared
//! [f64 start, f64 period, varint sample count]   when shared
//! [u8 modes: before | after << 4]                when shared
//! per channel:
//!   varint bytes shared with the previous name, varint suffix length, suffix (UTF-8 whole)
//!   [f64 start, f64 period, varint count] [u8 modes]   when not shared
//!   u8 method code | 0x10 min stored | 0x20 step stored (absent: 0.0) | 0x40 both as f32
//!   [varint stride] (resampled kinds), [u8 bits] (fixed, delta, resampled kinds, predictive)
//!   [f64 or f32 min] [f64 or f32 step] varint data length, data bytes (the same in every version)
//! u32 CRC-32 (IEEE) of every byte before it
//! ```
//!
//! Version 3 is version 4 without the `f32` flag and the third predictor order. Version 2
//! lays every channel out in full (u16 name length and name, f64 start, f64 period, u32
//! count, u8 before, u8 after, u8 method, u16 stride, u8 bits, f64 min, f64 step, u32 data
//! length, data) after a u32 channel count; version 1 is version 2 without the checksum.
//! `docs/compressed-format.md` has every field.
//!
//! ```
//! use animcurve::compress::compress;
//! use animcurve::Clip;
//! let mut clip = Clip::new((0.0, 1.0));
//! clip.push("x", compress(0.0, 0.1, &[0.0, 1.0, 4.0, 9.0, 16.0, 25.0], 0.01).unwrap()).unwrap();
//! let bytes = animcurve_io::acz::to_bytes(&clip).unwrap();
//! let back = animcurve_io::acz::from_bytes("x.acz", &bytes).unwrap();
//! assert_eq!(back.channels()[0].evaluate(0.2), clip.channels()[0].evaluate(0.2));
//! // A cut file fails its checksum; as version 1 (no checksum) it says what is missing.
//! let err = animcurve_io::acz::from_bytes("x.acz", &bytes[..30]).unwrap_err();
//! assert!(err.to_string().ends_with("the file is damaged"), "{err}");
//! let v2 = animcurve_io::acz::to_bytes_v2(&clip).unwrap();
//! let v1 = [b"ACZ1".as_slice(), &v2[4..30]].concat();
//! let err = animcurve_io::acz::from_bytes("x.acz", &v1).unwrap_err();
//! assert_eq!(err.to_string(), "x.acz: byte 4: the file claims 1 channel but its 30 bytes hold at most 0");
//! let mut flipped = bytes.clone();
//! flipped[20] ^= 4;
//! let err = animcurve_io::acz::from_bytes("x.acz", &flipped).unwrap_err();
//! assert!(err.to_string().contains("checksum"), "{err}");
//! ```

use std::path::Path;

use animcurve::compress::{CompressedChannel, CompressedParts, Method};
use animcurve::{AnyChannel, Clip, Extrapolation};

use crate::{write_atomic, FormatError};

mod compact;
mod fixed;

/// The magic of the version this module writes: compact descriptions, checksummed.
const MAGIC: &[u8; 4] = b"ACZ4";
/// Version 3: version 4 without `f32` origins and steps or predictor order 3; still read.
const MAGIC_V3: &[u8; 4] = b"ACZ3";
/// Version 2: fixed-layout descriptions, checksummed; still read (and written on request).
const MAGIC_V2: &[u8; 4] = b"ACZ2";
/// Version 1: version 2's layout without the checksum; still read.
const MAGIC_V1: &[u8; 4] = b"ACZ1";

/// Bytes before the first channel in versions 1 and 2: magic, channel count, range.
pub const FILE_HEADER_BYTES: usize = 4 + 4 + 8 + 8;

/// Bytes of a channel's description in versions 1 and 2 besides its name and data: start,
/// period, count, before, after, method, stride, bits, min, step, data length. It is the
/// per-channel cost the core counts in [`CompressedChannel::bytes`]: version 3 stores the
/// same fields in fewer bytes (timing and modes once for the clip when shared, names by
/// their common prefix, lengths as varints), so its files are smaller than that count.
pub const CHANNEL_HEADER_BYTES: usize = 8 + 8 + 4 + 1 + 1 + 1 + 2 + 1 + 8 + 8 + 4;
const _: () = assert!(CHANNEL_HEADER_BYTES == animcurve::compress::DESCRIPTION_BYTES);

/// The trailing CRC-32 of version 2.
const CHECKSUM_BYTES: usize = 4;

/// An extrapolation mode's code in the file: fixed numbers, not positions in a list, so
/// reordering [`Extrapolation::ALL`] cannot change the format.
pub fn extrapolation_code(e: Extrapolation) -> u8 {
    match e {
        Extrapolation::Constant => 0,
        Extrapolation::Linear => 1,
        Extrapolation::Cycle => 2,
        Extrapolation::CycleOffset => 3,
        Extrapolation::Bounce => 4,
    }
}

/// The mode a file code stands for, `None` for an unknown code.
pub fn extrapolation_from_code(code: u8) -> Option<Extrapolation> {
    Some(match code {
        0 => Extrapolation::Constant,
        1 => Extrapolation::Linear,
        2 => Extrapolation::Cycle,
        3 => Extrapolation::CycleOffset,
        4 => Extrapolation::Bounce,
        _ => return None,
    })
}

/// A method's code in the file (docs/compressed-format.md).
pub fn method_code(method: Method) -> u8 {
    match method {
        Method::Constant => 0,
        Method::Quantize16 => 1,
        Method::Fixed { .. } => 2,
        Method::Delta { .. } => 3,
        Method::Resampled { .. } => 4,
        Method::Raw32 => 5,
        Method::Raw64 => 6,
        Method::ResampledDelta { .. } => 7,
        Method::Predictive { .. } => 8,
        Method::PredictiveRange { .. } => 9,
    }
}

/// `(stride, bits)` as stored in the file (0 where unused).
pub fn method_params(method: Method) -> (u16, u8) {
    match method {
        Method::Fixed { bits } | Method::Delta { bits } => (0, bits),
        Method::Resampled { stride, bits } | Method::ResampledDelta { stride, bits } => (stride, bits),
        Method::Quantize16 => (0, 16),
        Method::Predictive { order } | Method::PredictiveRange { order } => (0, order),
        _ => (0, 0),
    }
}

/// The first format version that can store `method`: predictive range (code 9) came with
/// version 3, predictor order 3 with version 4.
pub fn first_version(method: Method) -> u8 {
    match method {
        Method::Predictive { order: 3 } | Method::PredictiveRange { order: 3 } => 4,
        Method::PredictiveRange { .. } => 3,
        _ => 1,
    }
}

/// The method from its code and parameters (`None` for an unknown code, or for
/// parameters the method does not use set to anything but what [`method_params`] writes,
/// so a file reads and writes back byte for byte).
pub fn method_from_code(code: u8, stride: u16, bits: u8) -> Option<Method> {
    let bits_ok = (1..=32).contains(&bits);
    let method = match code {
        0 => Method::Constant,
        1 => Method::Quantize16,
        2 if bits_ok => Method::Fixed { bits },
        3 if bits_ok => Method::Delta { bits },
        4 if bits_ok && stride >= 2 => Method::Resampled { stride, bits },
        5 => Method::Raw32,
        6 => Method::Raw64,
        7 if bits_ok && stride >= 2 => Method::ResampledDelta { stride, bits },
        8 if (1..=3).contains(&bits) => Method::Predictive { order: bits },
        9 if (1..=3).contains(&bits) => Method::PredictiveRange { order: bits },
        _ => return None,
    };
    (method_params(method) == (stride, bits)).then_some(method)
}

struct Reader<'a> {
    file: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn fail(&self, expected: &str) -> FormatError {
        FormatError::Unsupported(format!(
            "{}: byte {}: expected {expected}, found {}",
            self.file,
            self.pos,
            if self.pos >= self.bytes.len() {
                "the end of the file".to_string()
            } else {
                format!("{} more bytes", self.bytes.len() - self.pos)
            }
        ))
    }
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], FormatError> {
        if self.bytes.len() - self.pos < n {
            return Err(FormatError::Unsupported(format!(
                "{}: byte {}: expected {what} ({n} bytes), found the end of the file",
                self.file, self.pos
            )));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, FormatError> {
        Ok(self.take(1, what)?[0])
    }
    fn u16(&mut self, what: &str) -> Result<u16, FormatError> {
        Ok(u16::from_le_bytes(self.take(2, what)?.try_into().unwrap_or_default()))
    }
    fn u32(&mut self, what: &str) -> Result<u32, FormatError> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }
    fn f32(&mut self, what: &str) -> Result<f32, FormatError> {
        Ok(f32::from_le_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }
    fn f64(&mut self, what: &str) -> Result<f64, FormatError> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().unwrap_or_default()))
    }
    /// An unsigned LEB128 varint of at most `max`.
    fn varint(&mut self, what: &str, max: u64) -> Result<u64, FormatError> {
        let at = self.pos;
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = self.u8(what)?;
            value |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                if value > max {
                    self.pos = at;
                    return Err(self.fail(&format!("{what} (at most {max}; it reads {value})")));
                }
                return Ok(value);
            }
        }
        self.pos = at;
        Err(self.fail(&format!("{what} as a varint of at most ten bytes")))
    }
    /// A UTF-8 channel name of `len` bytes.
    fn name(&mut self, len: usize) -> Result<String, FormatError> {
        let at = self.pos;
        String::from_utf8(self.take(len, "a channel name")?.to_vec()).map_err(|_| {
            FormatError::Unsupported(format!(
                "{}: byte {at}: expected a UTF-8 channel name, found other bytes",
                self.file
            ))
        })
    }
}

/// Read `.acz` bytes (version 4, 3, 2 or 1); `file` names them in errors (which give the
/// byte offset).
pub fn from_bytes(file: &str, bytes: &[u8]) -> Result<Clip, FormatError> {
    let mut r = Reader { file, bytes, pos: 0 };
    let magic: [u8; 4] = r.take(4, "the magic 'ACZ4'")?.try_into().unwrap_or_default();
    let magic = &magic;
    let compact = magic == MAGIC || magic == MAGIC_V3;
    let checksummed = compact || magic == MAGIC_V2;
    if !checksummed && magic != MAGIC_V1 {
        r.pos = 0;
        return Err(r.fail(
            "the magic 'ACZ4', 'ACZ3', 'ACZ2' or 'ACZ1' (an animcurve compressed clip, format version 4, 3, 2 or 1)",
        ));
    }
    if checksummed {
        // The checksum first: a damaged file is named as damaged, not as odd numbers.
        if bytes.len() < 4 + CHECKSUM_BYTES {
            r.pos = bytes.len();
            return Err(r.fail("a file header and a checksum"));
        }
        let (body, tail) = bytes.split_at(bytes.len() - CHECKSUM_BYTES);
        let stored = u32::from_le_bytes(tail.try_into().unwrap_or_default());
        let computed = crc32fast::hash(body);
        if stored != computed {
            return Err(FormatError::Unsupported(format!(
                "{file}: byte {}: the checksum is {stored:08x} but the data gives {computed:08x}: the file is damaged",
                body.len()
            )));
        }
        r.bytes = body;
    }
    let clip = if compact {
        compact::read_body(&mut r, if magic == MAGIC { 4 } else { 3 })?
    } else {
        fixed::read_body(&mut r)?
    };
    if r.pos != r.bytes.len() {
        return Err(r.fail("the end of the file"));
    }
    Ok(clip)
}

/// A channel from its stored parts, pushed onto `clip`; errors name channel `i`.
fn push_channel(
    file: &str,
    clip: &mut Clip,
    i: usize,
    name: String,
    parts: CompressedParts,
) -> Result<(), FormatError> {
    let c = CompressedChannel::from_stored(parts)
        .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i} ('{name}'): {e}")))?;
    clip.push(name, c)
        .map(|_| ())
        .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i}: {e}")))
}

/// The refusal of compressing (or writing as `.acz`) a clip with rotation tracks, which
/// would be lost: compression holds scalar channels. `what` names the file or the call.
pub fn refuse_rotation_tracks(what: &str, clip: &Clip) -> Result<(), FormatError> {
    match clip.rotation_count() {
        0 => Ok(()),
        n => Err(FormatError::Unsupported(format!(
            "{what}: compression holds scalar channels and this clip has {} (.anim, glTF and .usda keep them; an .acz takes a glTF's or a .usda's as rotation vectors, and a BVH's with `compress --rotations quaternion`)",
            animcurve::format::counted(n, "rotation track")
        ))),
    }
}

/// Every channel of `clip` as its compressed form, or which one is not.
fn compressed_channels(clip: &Clip) -> Result<Vec<(&str, &CompressedChannel)>, FormatError> {
    refuse_rotation_tracks("an .acz file", clip)?;
    clip.names()
        .iter()
        .zip(clip.channels())
        .map(|(name, ch)| match ch {
            AnyChannel::Compressed(c) => Ok((name.as_str(), c)),
            _ => Err(FormatError::Unsupported(format!(
                "channel '{name}' is {}, not compressed",
                ch.kind()
            ))),
        })
        .collect()
}

/// The file bytes (version 4) for a clip whose channels are all compressed.
pub fn to_bytes(clip: &Clip) -> Result<Vec<u8>, FormatError> {
    let mut out = compact::write(clip.range(), &compressed_channels(clip)?, clip.markers());
    let checksum = crc32fast::hash(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    Ok(out)
}

/// The file bytes in version 2's fixed layout (what readers before version 3 read); an
/// error for a channel stored by a method version 2 has no code for.
pub fn to_bytes_v2(clip: &Clip) -> Result<Vec<u8>, FormatError> {
    let mut out = fixed::write(clip.range(), &compressed_channels(clip)?)?;
    let checksum = crc32fast::hash(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    Ok(out)
}

/// Read an `.acz` file (any version).
pub fn load(path: impl AsRef<Path>) -> Result<Clip, FormatError> {
    let path = path.as_ref();
    from_bytes(&path.display().to_string(), &crate::read_bytes(path)?)
}

/// Write an `.acz` file (version 4) atomically.
pub fn save(path: impl AsRef<Path>, clip: &Clip) -> Result<(), FormatError> {
    write_atomic(path.as_ref(), &to_bytes(clip)?)
}
