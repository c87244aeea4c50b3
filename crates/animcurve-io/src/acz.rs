//! The `.acz` format: a clip of compressed channels, versioned binary (see
//! `docs/compressed-format.md`). All numbers little-endian. The file codes (methods,
//! extrapolation modes) and the byte layout live here, not in the core: the core knows
//! methods, this module knows how a file spells them.
//!
//! ```text
//! "ACZ2"                      magic and format version 2 ("ACZ1": version 1, still read)
//! u32 channel count, f64 range start, f64 range end
//! per channel:
//!   u16 name length, name bytes (UTF-8)
//!   f64 start, f64 period, u32 sample count
//!   u8 before, u8 after (0 constant, 1 linear, 2 cycle, 3 cycle_offset, 4 bounce)
//!   u8 method (0 constant, 1 quantize16, 2 fixed, 3 delta, 4 resampled, 5 raw32, 6 raw64,
//!              7 resampled delta, 8 predictive rice)
//!   u16 stride, u8 bits, f64 min (or first value), f64 step
//!   u32 data length, data bytes (fixed-width little-endian bit packing, or a Rice stream)
//! u32 CRC-32 (IEEE) of every byte before it   version 2 only
//! ```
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
//! let v1 = [b"ACZ1".as_slice(), &bytes[4..30]].concat();
//! let err = animcurve_io::acz::from_bytes("x.acz", &v1).unwrap_err();
//! assert_eq!(err.to_string(), "x.acz: byte 4: the file claims 1 channels but its 30 bytes hold at most 0");
//! let mut flipped = bytes.clone();
//! flipped[40] ^= 4;
//! let err = animcurve_io::acz::from_bytes("x.acz", &flipped).unwrap_err();
//! assert!(err.to_string().contains("checksum"), "{err}");
//! ```

use std::path::Path;

use animcurve::compress::{CompressedChannel, CompressedParts, Method};
use animcurve::{AnyChannel, Clip, Extrapolation};

use crate::{write_atomic, FormatError};

/// The magic of the version this module writes: checksummed.
const MAGIC: &[u8; 4] = b"ACZ2";
/// Version 1: the same layout without the checksum; still read.
const MAGIC_V1: &[u8; 4] = b"ACZ1";

/// Bytes before the first channel: magic, channel count, range.
pub const FILE_HEADER_BYTES: usize = 4 + 4 + 8 + 8;

/// Bytes of a channel's description besides its name and data: start, period, count,
/// before, after, method, stride, bits, min, step, data length. It is the per-channel cost
/// the core counts in [`CompressedChannel::bytes`] (so the compression ratio is the file's).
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
    }
}

/// `(stride, bits)` as stored in the file (0 where unused).
pub fn method_params(method: Method) -> (u16, u8) {
    match method {
        Method::Fixed { bits } | Method::Delta { bits } => (0, bits),
        Method::Resampled { stride, bits } | Method::ResampledDelta { stride, bits } => (stride, bits),
        Method::Quantize16 => (0, 16),
        Method::Predictive { order } => (0, order),
        _ => (0, 0),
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
        8 if bits == 1 || bits == 2 => Method::Predictive { order: bits },
        _ => return None,
    };
    (method_params(method) == (stride, bits)).then_some(method)
}

/// The file bytes for a clip whose channels are all compressed.
pub fn to_bytes(clip: &Clip) -> Result<Vec<u8>, FormatError> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(clip.len() as u32).to_le_bytes());
    out.extend_from_slice(&clip.range().0.to_le_bytes());
    out.extend_from_slice(&clip.range().1.to_le_bytes());
    for (name, ch) in clip.names().iter().zip(clip.channels()) {
        let AnyChannel::Compressed(c) = ch else {
            return Err(FormatError::Unsupported(format!(
                "channel '{name}' is {}, not compressed",
                ch.kind()
            )));
        };
        let (start, period, count, method, min, step, data) = c.parts();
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
    let checksum = crc32fast::hash(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    Ok(out)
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
    fn f64(&mut self, what: &str) -> Result<f64, FormatError> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().unwrap_or_default()))
    }
}

/// Read `.acz` bytes (version 2, checksummed, or version 1); `file` names them in errors
/// (which give the byte offset).
pub fn from_bytes(file: &str, bytes: &[u8]) -> Result<Clip, FormatError> {
    let mut r = Reader { file, bytes, pos: 0 };
    let magic = r.take(4, "the magic 'ACZ2'")?;
    let body = if magic == MAGIC {
        // The checksum first: a damaged file is named as damaged, not as odd numbers.
        if bytes.len() < FILE_HEADER_BYTES + CHECKSUM_BYTES {
            r.pos = bytes.len();
            return Err(r.fail("a file header and a checksum (28 bytes or more)"));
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
        body
    } else if magic == MAGIC_V1 {
        bytes
    } else {
        r.pos = 0;
        return Err(r.fail("the magic 'ACZ2' or 'ACZ1' (an animcurve compressed clip, format version 2 or 1)"));
    };
    r.bytes = body;
    let count = r.u32("the channel count")?;
    let range = (r.f64("the range start")?, r.f64("the range end")?);
    // Each channel takes at least its header: more channels than that cannot be there.
    let room = (body.len() - r.pos) / (2 + CHANNEL_HEADER_BYTES);
    if count as usize > room {
        return Err(FormatError::Unsupported(format!(
            "{file}: byte 4: the file claims {count} channels but its {} bytes hold at most {room}",
            bytes.len()
        )));
    }
    let mut clip = Clip::with_range(range).map_err(|e| FormatError::Unsupported(format!("{file}: byte 8: {e}")))?;
    for i in 0..count {
        let len = r.u16("a channel name length")? as usize;
        let name_at = r.pos;
        let name = String::from_utf8(r.take(len, "a channel name")?.to_vec()).map_err(|_| {
            FormatError::Unsupported(format!(
                "{file}: byte {name_at}: expected a UTF-8 channel name, found other bytes"
            ))
        })?;
        let start = r.f64("the start time")?;
        let period = r.f64("the period")?;
        let samples = r.u32("the sample count")? as usize;
        let mode =
            |code: u8, r: &Reader<'_>| extrapolation_from_code(code).ok_or_else(|| r.fail("an extrapolation code 0-4"));
        let before = r.u8("the before mode")?;
        let before = mode(before, &r)?;
        let after = r.u8("the after mode")?;
        let after = mode(after, &r)?;
        let at = r.pos;
        let code = r.u8("a method code")?;
        let stride = r.u16("the stride")?;
        let bits = r.u8("the bit count")?;
        let method = method_from_code(code, stride, bits)
            .ok_or_else(|| FormatError::Unsupported(format!("{file}: byte {at}: expected a method code 0-8 with valid parameters, found code {code}, stride {stride}, bits {bits}")))?;
        let min = r.f64("the minimum")?;
        let step = r.f64("the step")?;
        let data_len = r.u32("the data length")? as usize;
        let data = r.take(data_len, "the channel data")?.to_vec();
        let c = CompressedChannel::from_stored(CompressedParts {
            start,
            period,
            count: samples,
            method,
            min,
            step,
            data,
            extrapolation: (before, after),
        })
        .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i} ('{name}'): {e}")))?;
        clip.push(name, c)
            .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i}: {e}")))?;
    }
    if r.pos != body.len() {
        return Err(r.fail("the end of the file"));
    }
    Ok(clip)
}

/// Read an `.acz` file.
pub fn load(path: impl AsRef<Path>) -> Result<Clip, FormatError> {
    let path = path.as_ref();
    from_bytes(&path.display().to_string(), &crate::read_bytes(path)?)
}

/// Write an `.acz` file atomically.
pub fn save(path: impl AsRef<Path>, clip: &Clip) -> Result<(), FormatError> {
    write_atomic(path.as_ref(), &to_bytes(clip)?)
}
