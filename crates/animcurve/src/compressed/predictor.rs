//! How the predictive methods predict each grid index from the ones before it: the part
//! of their streams that both coders (Rice, [`super::rice`]; range, [`super::range`])
//! share.
//!
//! Orders 1 and 2 hold the value or the velocity. Order 3 is a linear prediction of the
//! next *step* from the three steps before it, with weights fitted to the channel (least
//! squares reweighted toward least absolute errors) and stored at the head of its stream:
//! on captures at 30 to 120 fps a joint's acceleration carries over from frame to frame,
//! which a constant velocity cannot see, while a fixed third-order extrapolation amplifies
//! the noise; the fitted weights sit between the two. Measured over every channel of
//! 131_01 and test_mocapbank, Rice-coded on the plain grid: 7-11 % fewer bits than order 2
//! at 0.0016 and 0.005 degrees, 7 % at 0.02. Integer arithmetic only, so every decoder
//! rebuilds the same indices.

/// The weights' fixed point: a weight `w` stands for `w / 2^WEIGHT_BITS`.
pub(crate) const WEIGHT_BITS: u32 = 10;

/// A predictive stream's predictor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Predictor {
    /// Order 1: the index before.
    Hold,
    /// Order 2: `2 q[i-1] - q[i-2]` (the index before for sample 1).
    Velocity,
    /// Order 3: `q[i-1] + round(sum_k w[k] d[i-1-k] / 2^WEIGHT_BITS)` with the steps
    /// `d[j] = q[j] - q[j-1]`, a step before sample 1 counting as 0.
    Linear([i16; 3]),
}

impl Predictor {
    /// The method's `order` parameter.
    pub(crate) fn order(self) -> u8 {
        match self {
            Predictor::Hold => 1,
            Predictor::Velocity => 2,
            Predictor::Linear(_) => 3,
        }
    }

    /// The predictor of a stream of `order`, order 3's weights read by `take16` (16 bits,
    /// two's complement, as [`stored`](Predictor::stored) gives them).
    pub(crate) fn read(order: u8, mut take16: impl FnMut() -> Result<u64, String>) -> Result<Predictor, String> {
        Ok(match order {
            1 => Predictor::Hold,
            2 => Predictor::Velocity,
            3 => {
                let mut w = [0i16; 3];
                for x in &mut w {
                    *x = take16()? as u16 as i16;
                }
                Predictor::Linear(w)
            }
            _ => return Err(format!("no predictor of order {order}")),
        })
    }

    /// What a stream stores of its predictor after its first sample: order 3's weights,
    /// 16 bits each.
    pub(crate) fn stored(self) -> impl Iterator<Item = u64> {
        let weights = match self {
            Predictor::Linear(w) => Some(w),
            _ => None,
        };
        weights.into_iter().flatten().map(|x| u64::from(x as u16))
    }

    /// The prediction of sample `i >= 1` from `q[..i]`.
    pub(crate) fn predict(self, q: &[i64], i: usize) -> i64 {
        match self {
            Predictor::Hold => q[i - 1],
            Predictor::Velocity if i >= 2 => 2 * q[i - 1] - q[i - 2],
            Predictor::Velocity => q[i - 1],
            Predictor::Linear(w) => {
                let step = |back: usize| {
                    if i > back + 1 {
                        q[i - 1 - back] - q[i - 2 - back]
                    } else {
                        0
                    }
                };
                // Indices stay below 2^40 (the decoders refuse more), so steps below 2^41
                // and each product below 2^56: no overflow.
                let sum: i64 = (0..3).map(|k| i64::from(w[k]) * step(k)).sum();
                q[i - 1] + ((sum + (1 << (WEIGHT_BITS - 1))) >> WEIGHT_BITS)
            }
        }
    }

    /// Order 3's weights for `values` sampled at equal times: the linear prediction of
    /// each step from the three before, by least squares reweighted four times toward
    /// least absolute errors (the same for any grid, as the fit does not depend on the
    /// scale); `None` for too few samples or steps that are not independent (a line, a
    /// constant).
    pub(crate) fn fitted(values: &[f64]) -> Option<Predictor> {
        let steps: Vec<f64> = values.windows(2).map(|w| w[1] - w[0]).collect();
        if steps.len() < 8 {
            return None;
        }
        // Least squares, then reweighted toward least absolute errors (what a Rice or
        // range code of the errors costs grows with their size, not its square).
        let mut weight = vec![1.0f64; steps.len()];
        let mut w = [0.0f64; 3];
        for round in 0..4 {
            let mut normal = [[0.0f64; 3]; 3];
            let mut right = [0.0f64; 3];
            for i in 3..steps.len() {
                let before = [steps[i - 1], steps[i - 2], steps[i - 3]];
                for r in 0..3 {
                    for c in 0..3 {
                        normal[r][c] += weight[i] * before[r] * before[c];
                    }
                    right[r] += weight[i] * before[r] * steps[i];
                }
            }
            match solve3(normal, right) {
                Some(x) => w = x,
                None if round == 0 => return None,
                None => break,
            }
            let misses: Vec<f64> = (3..steps.len())
                .map(|i| (steps[i] - w[0] * steps[i - 1] - w[1] * steps[i - 2] - w[2] * steps[i - 3]).abs())
                .collect();
            let typical = misses.iter().sum::<f64>() / misses.len() as f64;
            for (i, m) in (3..).zip(misses) {
                weight[i] = 1.0 / m.max(1e-3 * typical).max(f64::MIN_POSITIVE);
            }
        }
        let limit = f64::from(i16::MAX);
        let fixed = w.map(|x| (x * f64::from(1u32 << WEIGHT_BITS)).round().clamp(-limit, limit) as i16);
        Some(Predictor::Linear(fixed))
    }
}

/// `a x = b` by Gaussian elimination with partial pivoting; `None` when `a` is
/// (nearly) singular.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for col in 0..3 {
        let pivot = (col..3).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let rest: f64 = (row + 1..3).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Every predictor, for property tests of the streams.
#[cfg(test)]
pub(crate) fn any_predictor() -> impl proptest::strategy::Strategy<Value = Predictor> {
    use proptest::prelude::*;
    prop_oneof![
        Just(Predictor::Hold),
        Just(Predictor::Velocity),
        any::<[i16; 3]>().prop_map(Predictor::Linear),
        // Weights near what captures fit (a step carried over, slightly damped).
        (1000i16..3000, -2000i16..0, -500i16..500).prop_map(|(a, b, c)| Predictor::Linear([a, b, c])),
    ]
}

/// Grid indices as captures give them (mostly small steps, some large, within the
/// encoders' 2^31), for property tests of the streams.
#[cfg(test)]
pub(crate) fn any_indices() -> impl proptest::strategy::Strategy<Value = Vec<i64>> {
    use proptest::prelude::*;
    let steps = prop::collection::vec(
        prop_oneof![4 => Just(0i64), 2 => -2i64..=2, 1 => -100_000i64..100_000],
        0..400,
    );
    (0i64..(1 << 31), steps).prop_map(|(start, steps)| {
        let mut q = vec![start];
        for s in steps {
            let last = *q.last().unwrap_or(&0);
            q.push((last + s).clamp(0, (1 << 31) - 1));
        }
        q
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_one_and_two_hold_the_value_and_the_velocity() {
        let q = [10, 13, 19];
        assert_eq!(Predictor::Hold.predict(&q, 2), 13);
        assert_eq!(Predictor::Velocity.predict(&q, 1), 10);
        assert_eq!(Predictor::Velocity.predict(&q, 2), 16);
    }

    #[test]
    fn the_linear_prediction_by_hand() {
        // Steps 3, 6, 10 (newest last); weights 2, -1, 0.5 (in 1/1024): 2*10 - 6 + 1.5
        // = 15.5, rounded half up to 16, on top of 29.
        let q = [10, 13, 19, 29];
        let p = Predictor::Linear([2048, -1024, 512]);
        assert_eq!(p.predict(&q, 4), 29 + 16);
        // Steps before sample 1 count as zero: sample 2 sees only the step 3.
        assert_eq!(p.predict(&q, 2), 13 + 6);
        assert_eq!(p.predict(&q, 1), 10);
        // Rounding of a negative half: -2.5 rounds to -2 (half up).
        let down = Predictor::Linear([-1280, 0, 0]);
        assert_eq!(down.predict(&[0, 2], 2), 2 - 2);
    }

    #[test]
    fn the_fit_recovers_a_recurrence() {
        // Steps that follow d[i] = 1.5 d[i-1] - 0.7 d[i-2] + 0.1 d[i-3] exactly (roots 0.5,
        // 0.72 and 0.28, all three modes excited by the first steps).
        let mut d = vec![1.0, -0.5, 0.25];
        for i in 3..60 {
            d.push(1.5 * d[i - 1] - 0.7 * d[i - 2] + 0.1 * d[i - 3]);
        }
        let mut values = vec![0.0];
        for s in &d {
            values.push(values.last().unwrap() + s);
        }
        let Some(Predictor::Linear(w)) = Predictor::fitted(&values) else {
            panic!("no fit")
        };
        assert_eq!(w, [1536, -717, 102]);
        // A line has constant steps: the three before are not independent.
        let line: Vec<f64> = (0..50).map(|i| 2.0 * i as f64).collect();
        assert_eq!(Predictor::fitted(&line), None);
        assert_eq!(Predictor::fitted(&[0.0; 5]), None);
    }
}
