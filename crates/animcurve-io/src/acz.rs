//! The `.acz` format: a clip of compressed channels, versioned binary (see
//! `docs/compressed-format.md`). All numbers little-endian.
//!
//! ```text
//! "ACZ1"                      magic and format version 1
//! u32 channel count, f64 range start, f64 range end
//! per channel:
//!   u16 name length, name bytes (UTF-8)
//!   f64 start, f64 period, u32 sample count
//!   u8 before, u8 after (0 constant, 1 linear, 2 cycle, 3 cycle_offset, 4 bounce)
//!   u8 method (0 constant, 1 quantize16, 2 fixed, 3 delta, 4 resampled, 5 raw32, 6 raw64,
//!              7 resampled delta, 8 predictive rice)
//!   u16 stride, u8 bits, f64 min (or first value), f64 step
//!   u32 data length, data bytes (fixed-width little-endian bit packing, or a Rice stream)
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
//! let err = animcurve_io::acz::from_bytes("x.acz", &bytes[..30]).unwrap_err();
//! // Header 24 bytes, name length 2, name 1: the start time begins at byte 27.
//! assert_eq!(err.to_string(), "x.acz: byte 27: expected the start time (8 bytes), found the end of the file");
//! ```

use std::path::Path;

use animcurve::compress::{CompressedChannel, Method};
use animcurve::{AnyChannel, Clip, Extrapolation};

use crate::{write_atomic, FormatError};

const MAGIC: &[u8; 4] = b"ACZ1";

fn mode_code(e: Extrapolation) -> u8 {
    Extrapolation::ALL.iter().position(|m| *m == e).unwrap_or(0) as u8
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
        out.push(mode_code(before));
        out.push(mode_code(after));
        out.push(method.code());
        let (stride, bits) = method.params();
        out.extend_from_slice(&stride.to_le_bytes());
        out.push(bits);
        out.extend_from_slice(&min.to_le_bytes());
        out.extend_from_slice(&step.to_le_bytes());
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(data);
    }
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

/// Read `.acz` bytes; `file` names them in errors (which give the byte offset).
pub fn from_bytes(file: &str, bytes: &[u8]) -> Result<Clip, FormatError> {
    let mut r = Reader { file, bytes, pos: 0 };
    let magic = r.take(4, "the magic 'ACZ1'")?;
    if magic != MAGIC {
        r.pos = 0;
        return Err(r.fail("the magic 'ACZ1' (an animcurve compressed clip, format version 1)"));
    }
    let count = r.u32("the channel count")?;
    let range = (r.f64("the range start")?, r.f64("the range end")?);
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
        let mode = |code: u8, r: &Reader<'_>| {
            Extrapolation::ALL
                .get(code as usize)
                .copied()
                .ok_or_else(|| r.fail("an extrapolation code 0-4"))
        };
        let before = r.u8("the before mode")?;
        let before = mode(before, &r)?;
        let after = r.u8("the after mode")?;
        let after = mode(after, &r)?;
        let at = r.pos;
        let code = r.u8("a method code")?;
        let stride = r.u16("the stride")?;
        let bits = r.u8("the bit count")?;
        let method = Method::from_code(code, stride, bits)
            .ok_or_else(|| FormatError::Unsupported(format!("{file}: byte {at}: expected a method code 0-8 with valid parameters, found code {code}, stride {stride}, bits {bits}")))?;
        let min = r.f64("the minimum")?;
        let step = r.f64("the step")?;
        let data_len = r.u32("the data length")? as usize;
        let data = r.take(data_len, "the channel data")?.to_vec();
        let c = CompressedChannel::from_parts(start, period, samples, method, min, step, data, (before, after))
            .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i} ('{name}'): {e}")))?;
        clip.push(name, c)
            .map_err(|e| FormatError::Unsupported(format!("{file}: channel {i}: {e}")))?;
    }
    if r.pos != bytes.len() {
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
