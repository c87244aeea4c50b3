//! Bit I/O: the one writer and the one reader of every bit-packed method (fixed-width
//! fields and the Rice stream), least significant bit first.

/// Fixed-width little-endian bit packing: `count` values of `bits` bits each.
pub(crate) fn pack(values: impl Iterator<Item = u64>, bits: u8, count: usize) -> Vec<u8> {
    let mut w = BitWriter::default();
    for v in values {
        w.put(v, bits as u32);
    }
    let mut out = w.finish();
    out.resize((count * bits as usize).div_ceil(8), 0);
    out
}

/// Bits written least significant first, bytes filled in order: the one writer of every
/// bit-packed method (fixed-width values and the Rice stream).
#[derive(Default)]
pub(crate) struct BitWriter {
    out: Vec<u8>,
    acc: u64,
    filled: u32,
}

impl BitWriter {
    /// Bits written so far.
    pub(crate) fn len(&self) -> usize {
        8 * self.out.len() + self.filled as usize
    }

    /// The low `bits` bits of `value` (at most 40 at a time, so the accumulator never
    /// overflows).
    pub(crate) fn put(&mut self, value: u64, bits: u32) {
        debug_assert!(bits <= 40);
        self.acc |= (value & ((1u64 << bits) - 1)) << self.filled;
        self.filled += bits;
        while self.filled >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.filled -= 8;
        }
    }

    /// `count` one bits.
    pub(crate) fn ones(&mut self, mut count: u64) {
        while count > 0 {
            let n = count.min(32) as u32;
            self.put((1u64 << n) - 1, n);
            count -= n as u64;
        }
    }

    /// The bytes, the last one padded with zero bits.
    pub(crate) fn finish(mut self) -> Vec<u8> {
        if self.filled > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// A signed number as an unsigned one, small magnitudes small: 0, -1, 1, -2, ... as 0, 1, 2, 3.
pub(crate) fn zigzag(r: i64) -> u64 {
    ((r << 1) ^ (r >> 63)) as u64
}

/// The inverse of [`zigzag`].
pub(crate) fn unzigzag(z: u64) -> i64 {
    ((z >> 1) as i64) ^ -((z & 1) as i64)
}

/// `bits` (at most 56) bits of `data` from bit `start` on, least significant first; bits
/// past the end read as zero. The one reader of every bit-packed method.
#[inline]
pub(crate) fn read_bits(data: &[u8], start: usize, bits: u32) -> u64 {
    // One unaligned 8-byte read covers up to 56 bits at any bit offset; only the last bytes
    // of the data take the copy (a variable-length copy is a library call).
    let byte = start / 8;
    let word = match data.get(byte..byte + 8) {
        Some(eight) => u64::from_le_bytes(eight.try_into().unwrap_or([0; 8])),
        None => {
            let mut word = [0u8; 8];
            let tail = data.get(byte..).unwrap_or(&[]);
            word[..tail.len()].copy_from_slice(tail);
            u64::from_le_bytes(word)
        }
    };
    (word >> (start % 8)) & ((1u64 << bits) - 1)
}

#[inline]
pub(crate) fn unpack(data: &[u8], bits: u8, index: usize) -> u64 {
    read_bits(data, index * bits as usize, bits as u32)
}

/// A `bits`-wide two's complement field as a signed number.
pub(crate) fn signed(v: u64, bits: u8) -> i64 {
    let shift = 64 - bits as u32;
    ((v << shift) as i64) >> shift
}
