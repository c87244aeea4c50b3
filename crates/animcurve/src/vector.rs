//! Vector channels: 2, 3 or 4 components (translation, scale, colour) keyed at the same
//! times, each component with its own tangents and rules. A component is an ordinary
//! keyframe [`Channel`], so every component gives exactly the scalar contract's numbers
//! (the same time mapping, extrapolation, jumps and edits).
//!
//! ```
//! use animcurve::{vector::VectorChannel, Extrapolation};
//! let v = VectorChannel::from_keys([
//!     (0.0, [0.0, 0.0, 1.0]),
//!     (1.0, [2.0, 4.0, 1.0]),
//! ])
//! .unwrap()
//! .with_extrapolation(Extrapolation::Constant, Extrapolation::Linear);
//! assert_eq!(v.len(), 2);
//! assert_eq!(v.evaluate(0.5), [1.0, 2.0, 1.0]);
//! ```

use crate::channel::{Channel, ChannelError};
use crate::extrapolation::Extrapolation;
use crate::key::Key;

/// `N` keyframe channels keyed at the same times (see the module notes).
#[derive(Clone, Debug, PartialEq)]
pub struct VectorChannel<const N: usize> {
    components: [Channel; N],
}

/// Why a vector channel was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VectorError {
    /// A component's keys were refused.
    #[error("component {component}: {error}")]
    Component {
        /// Which component (0 for x).
        component: usize,
        /// Why.
        error: ChannelError,
    },
    /// Components keyed at different times.
    #[error("component {component} has keys at other times than component 0 (key {key}: {found} against {expected})")]
    TimesDiffer {
        /// Which component.
        component: usize,
        /// Which key.
        key: usize,
        /// Component 0's time.
        expected: f64,
        /// This component's time.
        found: f64,
    },
    /// Components with different numbers of keys.
    #[error("component {component} has {found} keys, component 0 has {expected}")]
    CountsDiffer {
        /// Which component.
        component: usize,
        /// Component 0's count.
        expected: usize,
        /// This component's.
        found: usize,
    },
}

impl<const N: usize> VectorChannel<N> {
    /// Keys `(time, value)` with the default (smooth) rules on every component.
    pub fn from_keys(keys: impl IntoIterator<Item = (f64, [f64; N])>) -> Result<VectorChannel<N>, VectorError> {
        let keys: Vec<(f64, [f64; N])> = keys.into_iter().collect();
        let components = std::array::from_fn(|c| keys.iter().map(|&(t, v)| Key::new(t, v[c])).collect::<Vec<_>>());
        VectorChannel::from_component_keys(components)
    }

    /// One list of keys per component (each with its own tangents and rules), keyed at the
    /// same times.
    pub fn from_component_keys(keys: [Vec<Key>; N]) -> Result<VectorChannel<N>, VectorError> {
        let mut built: Vec<Channel> = Vec::with_capacity(N);
        for (component, k) in keys.into_iter().enumerate() {
            let ch = Channel::from_keys(k).map_err(|error| VectorError::Component { component, error })?;
            built.push(ch);
        }
        for (component, ch) in built.iter().enumerate().skip(1) {
            let first = &built[0];
            if ch.len() != first.len() {
                return Err(VectorError::CountsDiffer {
                    component,
                    expected: first.len(),
                    found: ch.len(),
                });
            }
            if let Some((key, (a, b))) = first
                .keys()
                .iter()
                .zip(ch.keys())
                .enumerate()
                .find(|(_, (a, b))| a.time != b.time)
            {
                return Err(VectorError::TimesDiffer {
                    component,
                    key,
                    expected: a.time,
                    found: b.time,
                });
            }
        }
        let components: [Channel; N] = built
            .try_into()
            .unwrap_or_else(|_| unreachable!("one channel was built per component"));
        Ok(VectorChannel { components })
    }

    /// The same channel with the given extrapolation on every component.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> VectorChannel<N> {
        for c in &mut self.components {
            c.set_extrapolation(before, after);
        }
        self
    }

    /// The components.
    pub fn components(&self) -> &[Channel; N] {
        &self.components
    }

    /// Number of keys (every component has as many).
    pub fn len(&self) -> usize {
        self.components.first().map_or(0, Channel::len)
    }

    /// True without keys.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value at `t`, component by component.
    pub fn evaluate(&self, t: f64) -> [f64; N] {
        std::array::from_fn(|c| self.components[c].evaluate(t))
    }

    /// The limit from the left at `t`.
    pub fn evaluate_left(&self, t: f64) -> [f64; N] {
        std::array::from_fn(|c| self.components[c].evaluate_left(t))
    }

    /// The derivative (per second) at `t`.
    pub fn derivative(&self, t: f64) -> [f64; N] {
        std::array::from_fn(|c| self.components[c].derivative(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::key::TangentRule;

    #[test]
    fn components_are_scalar_channels_bit_for_bit() {
        let keys = [
            (0.0, [0.0, 1.0, -2.0]),
            (0.5, [3.0, 1.0, 0.25]),
            (2.0, [1.0, -1.0, 4.0]),
        ];
        let v = VectorChannel::from_keys(keys)
            .unwrap()
            .with_extrapolation(Extrapolation::CycleOffset, Extrapolation::Bounce);
        for c in 0..3 {
            let alone = Channel::from_keys(keys.iter().map(|&(t, x)| Key::new(t, x[c])))
                .unwrap()
                .with_extrapolation(Extrapolation::CycleOffset, Extrapolation::Bounce);
            for t in [-3.3, -0.0, 0.25, 0.5, 1.7, 2.0, 5.5, f64::NAN] {
                assert_eq!(v.evaluate(t)[c].to_bits(), alone.evaluate(t).to_bits(), "{c} {t}");
                assert_eq!(v.derivative(t)[c].to_bits(), alone.derivative(t).to_bits(), "{c} {t}");
            }
        }
    }

    #[test]
    fn each_component_keeps_its_rules_and_times_must_agree() {
        let x = vec![
            Key::new(0.0, 0.0),
            Key::new(1.0, 1.0).rules(TangentRule::Flat, TangentRule::Step),
        ];
        let y = vec![Key::new(0.0, 0.0), Key::new(1.0, 1.0)];
        let v = VectorChannel::from_component_keys([x.clone(), y]).unwrap();
        assert_eq!(v.components()[0].keys()[1].rule_out, TangentRule::Step);
        let late = vec![Key::new(0.0, 0.0), Key::new(1.5, 1.0)];
        assert_eq!(
            VectorChannel::from_component_keys([x.clone(), late])
                .unwrap_err()
                .to_string(),
            "component 1 has keys at other times than component 0 (key 1: 1.5 against 1)"
        );
        let short = vec![Key::new(0.0, 0.0)];
        assert!(matches!(
            VectorChannel::from_component_keys([x, short]),
            Err(VectorError::CountsDiffer {
                component: 1,
                expected: 2,
                found: 1
            })
        ));
    }
}
