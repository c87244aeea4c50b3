//! Prediction and Rice coding of grid indices: the `predictive rice` method's bit stream.
//!
//! Layout (bits least significant first): sample 0 as 32 bits; for order 3 the predictor's
//! three weights as 16 bits each (two's complement); then for each block of up to
//! 64 following samples a 5-bit Rice parameter `k` and, per sample, the zigzagged error of
//! the prediction ([`Predictor`]: order 1 `q[i-1]`; order 2 `2 q[i-1] - q[i-2]`, and `q[0]`
//! for sample 1; order 3 the weighted steps): its quotient by `2^k` in unary
//! (ones ended by a zero) and `k` low bits; a quotient of 32 or more is written as 32 ones
//! and the error's 40 bits instead.

use super::bits::{read_bits, unzigzag, zigzag, BitWriter};
use super::predictor::Predictor;

const BLOCK: usize = 64;
const ESCAPE: u64 = 32;

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn bit(&mut self) -> Result<u64, String> {
        self.take(1)
    }
    fn take(&mut self, bits: u32) -> Result<u64, String> {
        if self.pos + bits as usize > 8 * self.data.len() {
            return Err("the predictive data ends early".into());
        }
        let v = read_bits(self.data, self.pos, bits);
        self.pos += bits as usize;
        Ok(v)
    }
}

/// The cheapest Rice parameter for a block of zigzagged errors.
fn best_k(block: &[u64]) -> u32 {
    (0..=24u32)
        .min_by_key(|&k| {
            block
                .iter()
                .map(|&z| {
                    let q = z >> k;
                    if q >= ESCAPE {
                        ESCAPE + 40
                    } else {
                        q + 1 + k as u64
                    }
                })
                .sum::<u64>()
        })
        .unwrap_or(0)
}

/// Encode grid indices (each below 2^31).
pub(crate) fn encode(q: &[i64], predictor: Predictor) -> Vec<u8> {
    let mut w = BitWriter::default();
    if q.is_empty() {
        return Vec::new();
    }
    w.put(q[0] as u64, 32);
    for weight in predictor.stored() {
        w.put(weight, 16);
    }
    let errors: Vec<u64> = (1..q.len()).map(|i| zigzag(q[i] - predictor.predict(q, i))).collect();
    for block in errors.chunks(BLOCK) {
        let k = best_k(block);
        w.put(k as u64, 5);
        for &z in block {
            let quotient = z >> k;
            if quotient >= ESCAPE {
                w.ones(ESCAPE);
                w.put(z, 40);
            } else {
                w.ones(quotient);
                w.put(0, 1);
                w.put(z, k);
            }
        }
    }
    w.finish()
}

/// Decode `count` grid indices; an error (never a panic or an endless loop) for data that
/// does not hold them.
pub(crate) fn decode(data: &[u8], count: usize, order: u8) -> Result<Vec<i64>, String> {
    if count == 0 {
        return Ok(Vec::new());
    }
    // Every sample takes at least one bit: a corrupt count is refused before allocating.
    if count > 32 + 8 * data.len() {
        return Err(format!("{count} predictive samples cannot fit in {} bytes", data.len()));
    }
    let mut r = Reader { data, pos: 0 };
    let mut q = Vec::with_capacity(count);
    q.push(r.take(32)? as i64);
    let predictor = Predictor::read(order, || r.take(16))?;
    let mut k = 0;
    for i in 1..count {
        if (i - 1) % BLOCK == 0 {
            k = r.take(5)? as u32;
        }
        let mut quotient = 0u64;
        while quotient < ESCAPE && r.bit()? == 1 {
            quotient += 1;
        }
        let z = if quotient >= ESCAPE {
            r.take(40)?
        } else {
            (quotient << k) | r.take(k)?
        };
        let v = predictor
            .predict(&q, i)
            .checked_add(unzigzag(z))
            .filter(|v| v.unsigned_abs() < (1u64 << 40))
            .ok_or("a predictive sample is out of range")?;
        q.push(v);
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::super::predictor::{any_indices, any_predictor};
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn streams_give_back_the_indices(q in any_indices(), predictor in any_predictor()) {
            let data = encode(&q, predictor);
            prop_assert_eq!(decode(&data, q.len(), predictor.order()).unwrap(), q);
        }

        #[test]
        fn any_bytes_decode_or_fail_without_a_panic(data in prop::collection::vec(any::<u8>(), 0..64), count in 0usize..600, order in 1u8..=3) {
            if let Ok(q) = decode(&data, count, order) {
                prop_assert_eq!(q.len(), count);
            }
        }
    }
}
