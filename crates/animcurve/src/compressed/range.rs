//! The `predictive range` method's stream: the same grid indices and predictions as
//! `predictive rice` ([`super::rice`]), their errors coded by an adaptive binary range
//! coder (the one LZMA uses: 32-bit range, 11-bit probabilities) instead of Rice codes.
//!
//! Why: on captures most errors are 0 and most others 1 or 2 (zigzagged: +-1), which a
//! Rice code spends 1, 2 and 3 bits on whatever their frequencies; an adaptive coder spends
//! about their information, and keyed by the previous error (runs of zeros, bursts of
//! turns) less again. Measured on 131_01 compressed under a world tolerance of 0.1053: the
//! Rice streams take 102,280 bits where the errors' entropy given the previous error is
//! 81,191.
//!
//! Layout: sample 0 as 32 direct bits (and for order 3 the predictor's three weights, 16
//! direct bits each, as in `predictive rice`), then per further sample its zigzagged error `z`
//! (see `docs/compressed-format.md`) as `z + 1` in Elias gamma: its bit length `n` as
//! `n - 1` ones and a zero (no zero when `n` is 48), each with the probability of its place
//! `length[c][i]`, then, for `n >= 2`, the first bit below the leading one with probability
//! `top[c][n]` and the `n - 2` bits after it direct (at one half). The context `c` is the
//! bit length of the error before, at most 5 (0 for the first). Every probability starts
//! at one half and moves a sixteenth of the way to each bit coded; bits are coded as in
//! LZMA's range coder (bound `(range >> 11) p`, renormalized a byte at a time below
//! `2^24`, five bytes flushed at the end).

use super::bits::{unzigzag, zigzag};
use super::predictor::Predictor;

/// Bits of a probability (of a zero bit, out of `1 << PROB_BITS`).
const PROB_BITS: u32 = 11;
const ONE_HALF: u16 = 1 << (PROB_BITS - 1);
/// How fast a probability follows the bits: a `1 / 2^ADAPT` of the way each time.
const ADAPT: u32 = 4;
/// Below this the range is renormalized by a byte.
const TOP: u32 = 1 << 24;
/// The longest Elias-gamma length (a zigzagged error below `2^48`).
const MAX_LENGTH: usize = 48;
/// Contexts: the bit length of the error before, up to this.
const CONTEXTS: usize = 6;

/// The adaptive probabilities of one stream, per context: each bit of the length's unary
/// prefix, and the top bit of the mantissa for each length.
struct Model {
    length: [[u16; MAX_LENGTH]; CONTEXTS],
    /// Indexed by the length itself (2 to `MAX_LENGTH`).
    top: [[u16; MAX_LENGTH + 1]; CONTEXTS],
}

impl Model {
    fn new() -> Model {
        Model {
            length: [[ONE_HALF; MAX_LENGTH]; CONTEXTS],
            top: [[ONE_HALF; MAX_LENGTH + 1]; CONTEXTS],
        }
    }
}

/// The context an error gives the next one: its bit length, capped.
fn context(z: u64) -> usize {
    ((64 - z.leading_zeros()) as usize).min(CONTEXTS - 1)
}

/// Move `p` toward the bit just coded.
fn adapt(p: &mut u16, bit: bool) {
    if bit {
        *p -= *p >> ADAPT;
    } else {
        *p += ((1 << PROB_BITS) - *p) >> ADAPT;
    }
}

#[derive(Default)]
struct Encoder {
    low: u64,
    range: u32,
    cache: u8,
    pending: u64,
    out: Vec<u8>,
}

impl Encoder {
    fn new() -> Encoder {
        Encoder {
            range: u32::MAX,
            pending: 1,
            ..Encoder::default()
        }
    }

    /// Emit the top byte of `low`, holding back bytes a carry may still reach.
    fn shift_low(&mut self) {
        if (self.low as u32) < 0xFF00_0000 || (self.low >> 32) != 0 {
            let carry = (self.low >> 32) as u8;
            let mut byte = self.cache;
            loop {
                self.out.push(byte.wrapping_add(carry));
                byte = 0xFF;
                self.pending -= 1;
                if self.pending == 0 {
                    break;
                }
            }
            self.cache = (self.low >> 24) as u8;
        }
        self.pending += 1;
        self.low = (self.low & 0x00FF_FFFF) << 8;
    }

    fn normalize(&mut self) {
        while self.range < TOP {
            self.range <<= 8;
            self.shift_low();
        }
    }

    fn bit(&mut self, p: &mut u16, bit: bool) {
        let bound = (self.range >> PROB_BITS) * u32::from(*p);
        if bit {
            self.low += u64::from(bound);
            self.range -= bound;
        } else {
            self.range = bound;
        }
        adapt(p, bit);
        self.normalize();
    }

    /// The low `count` bits of `value`, high first, each at one half.
    fn direct(&mut self, value: u64, count: u32) {
        for i in (0..count).rev() {
            self.range >>= 1;
            if (value >> i) & 1 == 1 {
                self.low += u64::from(self.range);
            }
            self.normalize();
        }
    }

    fn finish(mut self) -> Vec<u8> {
        for _ in 0..5 {
            self.shift_low();
        }
        self.out
    }
}

struct Decoder<'a> {
    data: &'a [u8],
    pos: usize,
    code: u32,
    range: u32,
}

impl Decoder<'_> {
    fn new(data: &[u8]) -> Result<Decoder<'_>, String> {
        let mut d = Decoder {
            data,
            pos: 0,
            code: 0,
            range: u32::MAX,
        };
        for _ in 0..5 {
            d.code = (d.code << 8) | u32::from(d.byte()?);
        }
        Ok(d)
    }

    fn byte(&mut self) -> Result<u8, String> {
        let b = *self.data.get(self.pos).ok_or("the predictive data ends early")?;
        self.pos += 1;
        Ok(b)
    }

    fn normalize(&mut self) -> Result<(), String> {
        while self.range < TOP {
            self.range <<= 8;
            self.code = (self.code << 8) | u32::from(self.byte()?);
        }
        Ok(())
    }

    fn bit(&mut self, p: &mut u16) -> Result<bool, String> {
        let bound = (self.range >> PROB_BITS) * u32::from(*p);
        let bit = self.code >= bound;
        if bit {
            self.code -= bound;
            self.range -= bound;
        } else {
            self.range = bound;
        }
        adapt(p, bit);
        self.normalize()?;
        Ok(bit)
    }

    fn direct(&mut self, count: u32) -> Result<u64, String> {
        let mut value = 0u64;
        for _ in 0..count {
            self.range >>= 1;
            let bit = self.code >= self.range;
            if bit {
                self.code -= self.range;
            }
            value = (value << 1) | u64::from(bit);
            self.normalize()?;
        }
        Ok(value)
    }
}

/// Encode grid indices (each below 2^31) with `predictor`.
pub(crate) fn encode(q: &[i64], predictor: Predictor) -> Vec<u8> {
    if q.is_empty() {
        return Vec::new();
    }
    let (mut e, mut m) = (Encoder::new(), Model::new());
    e.direct(q[0] as u64, 32);
    for weight in predictor.stored() {
        e.direct(weight, 16);
    }
    let mut c = 0;
    for i in 1..q.len() {
        let z = zigzag(q[i] - predictor.predict(q, i));
        // z + 1 in Elias gamma: its bit length n as n - 1 ones and a zero, then its n - 1
        // bits below the leading one, the first of them modelled.
        let v = z + 1;
        let n = 64 - v.leading_zeros() as usize;
        for length in &mut m.length[c][..n - 1] {
            e.bit(length, true);
        }
        if n < MAX_LENGTH {
            e.bit(&mut m.length[c][n - 1], false);
        }
        if n >= 2 {
            e.bit(&mut m.top[c][n], (v >> (n - 2)) & 1 == 1);
            e.direct(v, n as u32 - 2);
        }
        c = context(z);
    }
    e.finish()
}

/// Decode `count` grid indices; an error (never a panic or an endless loop) for data that
/// does not hold them.
pub(crate) fn decode(data: &[u8], count: usize, order: u8) -> Result<Vec<i64>, String> {
    if count == 0 {
        return Ok(Vec::new());
    }
    // A zero error costs at least 0.0106 bits (a probability stops adapting 15/2048 short
    // of 1): at most 100 samples a byte, which bounds the count before allocating.
    if count > 32 + 100 * 8 * data.len() {
        return Err(format!("{count} predictive samples cannot fit in {} bytes", data.len()));
    }
    let (mut d, mut m) = (Decoder::new(data)?, Model::new());
    let mut q = Vec::with_capacity(count);
    q.push(d.direct(32)? as i64);
    let predictor = Predictor::read(order, || d.direct(16))?;
    let mut c = 0;
    for i in 1..count {
        let mut n = 1;
        while n < MAX_LENGTH && d.bit(&mut m.length[c][n - 1])? {
            n += 1;
        }
        let v = if n >= 2 {
            let top = u64::from(d.bit(&mut m.top[c][n])?);
            (1u64 << (n - 1)) | (top << (n - 2)) | d.direct(n as u32 - 2)?
        } else {
            1
        };
        let z = v - 1;
        let v = predictor
            .predict(&q, i)
            .checked_add(unzigzag(z))
            .filter(|v| v.unsigned_abs() < (1u64 << 40))
            .ok_or("a predictive sample is out of range")?;
        q.push(v);
        c = context(z);
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn streams_decode_to_what_was_encoded(
            q in super::super::predictor::any_indices(),
            predictor in super::super::predictor::any_predictor(),
        ) {
            let order = predictor.order();
            let data = encode(&q, predictor);
            prop_assert_eq!(decode(&data, q.len(), order).unwrap(), q.clone());
            // Cut short: an error or other numbers, never a panic.
            for cut in [0, data.len() / 2, data.len().saturating_sub(1)] {
                let _ = decode(&data[..cut], q.len(), order);
            }
        }
    }

    #[test]
    fn errors_cost_about_their_information() {
        // Errors 0 nine times in ten, else +1 or -1 alike, independent: entropy
        // H = -(0.9 log2 0.9 + 0.1 log2 0.1) + 0.1 (the sign) = 0.569 bits a sample. Rice
        // spends at least one bit on each; the adaptive coder comes within a tenth of H.
        let mut x = 7u64;
        let mut q = vec![1000i64];
        for _ in 0..20_000 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = (x >> 33) % 20;
            let step = match r {
                0 => 1,
                1 => -1,
                _ => 0,
            };
            q.push(q.last().unwrap() + step);
        }
        let bits = 8.0 * encode(&q, Predictor::Hold).len() as f64 / 20_000.0;
        let entropy = -(0.9f64 * 0.9f64.log2() + 0.1 * 0.1f64.log2()) + 0.1;
        assert!(bits < 1.1 * entropy, "{bits} bits a sample against {entropy}");
        assert!(8 * super::super::rice::encode(&q, Predictor::Hold).len() > 20_000);
        assert_eq!(decode(&encode(&q, Predictor::Hold), q.len(), 1).unwrap(), q);
    }

    proptest! {
        #[test]
        fn any_bytes_decode_or_fail_without_a_panic(data in prop::collection::vec(any::<u8>(), 0..64), count in 0usize..3000, order in 1u8..=3) {
            if let Ok(q) = decode(&data, count, order) {
                prop_assert_eq!(q.len(), count);
            }
        }
    }

    #[test]
    fn a_corrupt_count_is_refused_before_allocating() {
        let e = decode(&[0; 5], usize::MAX / 2, 2).unwrap_err();
        assert!(e.contains("cannot fit"), "{e}");
    }
}
