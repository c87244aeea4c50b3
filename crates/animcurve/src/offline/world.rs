//! A tolerance in world space for a whole clip: what engine users mean by "lossless
//! enough". Every joint's position, and a virtual point `shell` units out along each of the
//! joint's local axes (ACL's error metric, which sees a joint's own rotation even where no
//! child shows it), must stay within the tolerance of the source pose at every frame, in
//! the file's units.
//!
//! The channels are reduced (fitted or compressed) one by one, so the world tolerance is
//! turned into one tolerance per channel: a joint's rotation error `d` (radians) moves the
//! points it carries by at most `d` times its *reach* (the farthest of its descendants'
//! points, over the frames), and errors add up along a chain. The first allocation splits
//! the tolerance evenly over the longest chain (each Euler angle a third of its joint's
//! share, each rotation-vector component its share over sqrt(3), positions and scales a
//! share each), a bound that holds with room to spare; then one scale over all channel
//! tolerances is searched (doubling, then bisecting) for the largest at which the reduced
//! clip still keeps every point within the tolerance, and then each joint's channels are
//! loosened on their own while it still does, then each channel alone, every try
//! *measured* at every frame through the rig's forward kinematics. The result is that
//! measured bound, never an estimate: the report names the worst joint and frame.

use glam::{DAffine3, DVec3};

use crate::clip::{AnyChannel, Clip, Pose};
use crate::rig::{Motion, Rig};

/// One try of the search: the reduced channels (with their reports), the tolerances they
/// were reduced with, and the worst point measured.
type Attempt<X> = (Vec<(AnyChannel, X)>, Vec<f64>, WorldError);

/// The distance from the source pose of the worst point, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldError {
    /// The largest distance (file units) of a joint or a virtual point from its place in
    /// the source pose.
    pub error: f64,
    /// The joint it belongs to.
    pub joint: usize,
    /// The frame time.
    pub time: f64,
}

/// What a reduction under a world tolerance achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldReport {
    /// The tolerance asked for.
    pub tolerance: f64,
    /// The virtual points' distance from their joint.
    pub shell: f64,
    /// The worst point of the result, measured at every frame.
    pub worst: WorldError,
    /// The tolerance each channel was reduced with (the clip's channel order).
    pub channel_tolerances: Vec<f64>,
    /// How many reductions the search made.
    pub rounds: usize,
}

/// Why a reduction under a world tolerance could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldToleranceError<E> {
    /// The tolerance or shell is not a positive finite number.
    #[error(
        "the world tolerance and the shell distance must be positive finite numbers, found {tolerance} and {shell}"
    )]
    BadTolerance {
        /// The tolerance.
        tolerance: f64,
        /// The shell distance.
        shell: f64,
    },
    /// The clip does not drive the rig (too few channels, or rotation tracks).
    #[error("the clip has {}; the rig binds {needed} Euler channel values (world tolerance works on Euler channels)", crate::rig::channels_and_tracks(*found, *rotations))]
    NotTheRigsClip {
        /// The rig's scalar values.
        needed: usize,
        /// The clip's channels.
        found: usize,
        /// The clip's rotation tracks.
        rotations: usize,
    },
    /// Even the tightest channel tolerances tried do not keep the bound (a reduction that
    /// cannot get close enough, e.g. a channel that cannot be reduced at all).
    #[error("no channel tolerances kept every point within {tolerance}: the tightest tried left {} at joint {} at t={}", worst.error, worst.joint, worst.time)]
    NotReached {
        /// The tolerance.
        tolerance: f64,
        /// The best attempt's worst point.
        worst: WorldError,
    },
    /// The reduction itself failed.
    #[error("{0}")]
    Reduce(E),
}

/// Every joint's world matrix for `clip` at `t`.
fn posed(rig: &Rig, clip: &Clip, t: f64, pose: &mut Pose) -> Vec<DAffine3> {
    clip.evaluate(t, pose);
    rig.world_matrices_with(&pose.values, &pose.rotations)
}

/// The four points of a joint: its origin and `shell` along each local axis.
fn points(m: &DAffine3, shell: f64) -> [DVec3; 4] {
    [
        m.translation,
        m.transform_point3(DVec3::X * shell),
        m.transform_point3(DVec3::Y * shell),
        m.transform_point3(DVec3::Z * shell),
    ]
}

/// The worst distance, over `times`, of any joint's points posed by `candidate` from the
/// same points posed by `reference` (both driving `rig`).
pub fn world_error(rig: &Rig, reference: &Clip, candidate: &Clip, times: &[f64], shell: f64) -> WorldError {
    let (mut a, mut b) = (Pose::for_clip(reference), Pose::for_clip(candidate));
    let mut worst = WorldError {
        error: 0.0,
        joint: 0,
        time: times.first().copied().unwrap_or(0.0),
    };
    for &t in times {
        let (ma, mb) = (posed(rig, reference, t, &mut a), posed(rig, candidate, t, &mut b));
        for (j, (x, y)) in ma.iter().zip(&mb).enumerate() {
            for (p, q) in points(x, shell).iter().zip(points(y, shell)) {
                let e = p.distance(q);
                // NaN is the worst of all.
                if e > worst.error || (e.is_nan() && !worst.error.is_nan()) {
                    worst = WorldError {
                        error: e,
                        joint: j,
                        time: t,
                    };
                }
            }
        }
    }
    worst
}

/// Per channel, the tolerance that keeps the points within `tolerance` by the chain bound
/// (see the module notes), from the joints' reach over `times`.
fn first_allocation(rig: &Rig, clip: &Clip, times: &[f64], tolerance: f64, shell: f64) -> (Vec<f64>, Vec<f64>) {
    let n = rig.joints.len();
    // Each joint's chain of rotating ancestors, itself included.
    let rotates = |j: usize| {
        rig.joints[j]
            .channels
            .iter()
            .any(|b| matches!(b.motion, Motion::Rotate(_) | Motion::RotationVector(_)))
    };
    let mut depth = vec![0usize; n];
    for j in 0..n {
        depth[j] = rig.joints[j].parent.map_or(0, |p| depth[p])
            + usize::from(
                rotates(j)
                    || rig.joints[j]
                        .channels
                        .iter()
                        .any(|b| matches!(b.motion, Motion::Translate(_))),
            );
    }
    let chain = depth.iter().copied().max().unwrap_or(1).max(1) as f64;
    // Reach: the farthest point a joint carries (its descendants' points), over the frames.
    let mut reach = vec![shell; n];
    let mut pose = Pose::for_clip(clip);
    let step = (times.len() / 200).max(1);
    for &t in times.iter().step_by(step) {
        let world = posed(rig, clip, t, &mut pose);
        for d in 0..n {
            let carried = points(&world[d], shell);
            let mut a = Some(d);
            while let Some(j) = a {
                let origin = world[j].translation;
                for p in &carried {
                    reach[j] = reach[j].max(origin.distance(*p));
                }
                a = rig.joints[j].parent;
            }
        }
    }
    // Between sampled frames a reach can be a little longer: leave room.
    let share = tolerance / chain;
    let mut out = vec![f64::INFINITY; clip.len()];
    for (j, joint) in rig.joints.iter().enumerate() {
        for b in &joint.channels {
            let t = match b.motion {
                // Three angles compose to at most their sum.
                Motion::Rotate(_) => {
                    let radians = share / (1.25 * reach[j]) / 3.0;
                    if rig.degrees {
                        radians.to_degrees()
                    } else {
                        radians
                    }
                }
                // |d| <= sqrt(3) * the largest component error (the exp map is 1-Lipschitz).
                Motion::RotationVector(_) => {
                    let radians = share / (1.25 * reach[j]) / 3f64.sqrt();
                    if rig.degrees {
                        radians.to_degrees()
                    } else {
                        radians
                    }
                }
                Motion::Translate(_) => share / 3f64.sqrt(),
                // A scale error e moves a carried point by e times its distance.
                Motion::Scale(_) => share / (1.25 * reach[j]) / 3f64.sqrt(),
                Motion::Orient => continue,
            };
            if let Some(slot) = out.get_mut(b.dof) {
                *slot = slot.min(t);
            }
        }
    }
    // Channels the rig does not read cannot move a point: the loosest tolerance given.
    let loosest = out.iter().copied().filter(|t| t.is_finite()).fold(tolerance, f64::max);
    for t in &mut out {
        if !t.is_finite() {
            *t = loosest;
        }
    }
    (out, reach)
}

/// Reduce `clip` (driving `rig` by Euler channels) with per-channel tolerances chosen so
/// that every joint and virtual point stays within `tolerance` of the source pose at every
/// one of `times` (the source's frames): `reduce(i, t)` fits or compresses channel `i`
/// with tolerance `t`, giving the channel and whatever else the reduction reports.
/// Returns the reduced clip, each channel's report, and the measured worst point.
///
/// The search: one scale over the first allocation (tightened by fours until it holds,
/// doubled while it holds, then bisected), then joint by joint, from the farthest-reaching,
/// each joint's channels loosened by 2, 1.4, 1.2 while the whole pose still holds, then
/// each channel alone by 1.5 when it still does.
pub fn reduce_within_world_tolerance<X: Send + Clone, E: Send>(
    rig: &Rig,
    clip: &Clip,
    times: &[f64],
    tolerance: f64,
    shell: f64,
    reduce: impl Fn(usize, f64) -> Result<(AnyChannel, X), E> + Sync,
    progress: impl Fn(usize) + Sync,
) -> Result<(Clip, Vec<X>, WorldReport), WorldToleranceError<E>> {
    use rayon::prelude::*;
    if !(tolerance.is_finite() && tolerance > 0.0 && shell.is_finite() && shell > 0.0) {
        return Err(WorldToleranceError::BadTolerance { tolerance, shell });
    }
    if clip.rotation_count() > 0 || clip.len() < rig.dof_count() || rig.rotation_count() > 0 {
        return Err(WorldToleranceError::NotTheRigsClip {
            needed: rig.dof_count(),
            found: clip.len(),
            rotations: clip.rotation_count(),
        });
    }
    let (base, reach) = first_allocation(rig, clip, times, tolerance, shell);
    let mut rounds = 0;
    let holds = |w: &WorldError| w.error <= tolerance;
    let build = |channels: &[(AnyChannel, X)]| -> Clip {
        let mut out = Clip::new(clip.range());
        for (name, (ch, _)) in clip.names().iter().zip(channels) {
            // Names come from a clip: unique.
            let _ = out.push(name.clone(), ch.clone());
        }
        out.keep_markers_of(clip);
        out
    };
    // Every channel at `tolerances`, in parallel.
    let reduce_all = |tolerances: &[f64]| -> Result<Vec<(AnyChannel, X)>, WorldToleranceError<E>> {
        tolerances
            .par_iter()
            .enumerate()
            .map(|(i, &t)| reduce(i, t).map_err(WorldToleranceError::Reduce))
            .collect()
    };
    // A try counted and measured: channels reduced at `tolerances`, and their worst point.
    let measured = |channels: Vec<(AnyChannel, X)>, tolerances: Vec<f64>, rounds: &mut usize| -> Attempt<X> {
        *rounds += 1;
        progress(*rounds);
        let worst = world_error(rig, clip, &build(&channels), times, shell);
        (channels, tolerances, worst)
    };
    let attempt = |tolerances: Vec<f64>, rounds: &mut usize| {
        let channels = reduce_all(&tolerances)?;
        Ok::<Attempt<X>, WorldToleranceError<E>>(measured(channels, tolerances, rounds))
    };
    let scaled = |s: f64| base.iter().map(|t| t * s).collect::<Vec<f64>>();
    // One scale: tightened until it holds (it does unless a channel cannot get near its
    // tolerance at all), doubled while it holds, then bisected in log scale.
    let (mut lo, mut best) = (1.0, attempt(scaled(1.0), &mut rounds)?);
    let mut tightened = 0;
    while !holds(&best.2) {
        tightened += 1;
        if tightened > 6 {
            return Err(WorldToleranceError::NotReached {
                tolerance,
                worst: best.2,
            });
        }
        lo /= 4.0;
        best = attempt(scaled(lo), &mut rounds)?;
    }
    let mut hi = None;
    for _ in 0..8 {
        let next = attempt(scaled(lo * 2.0), &mut rounds)?;
        if holds(&next.2) {
            lo *= 2.0;
            best = next;
        } else {
            hi = Some(lo * 2.0);
            break;
        }
    }
    if let Some(mut hi) = hi {
        for _ in 0..3 {
            let mid = (lo * hi).sqrt();
            let next = attempt(scaled(mid), &mut rounds)?;
            if holds(&next.2) {
                lo = mid;
                best = next;
            } else {
                hi = mid;
            }
        }
    }
    // `dofs` loosened by `factor` when the whole pose still holds (whether it did).
    let loosen = |best: &mut Attempt<X>, dofs: &[usize], factor: f64, rounds: &mut usize| {
        let (channels, tolerances, _) = &*best;
        let mut loose = tolerances.clone();
        let mut trial = channels.clone();
        let redone: Vec<Result<(AnyChannel, X), E>> = dofs.par_iter().map(|&d| reduce(d, loose[d] * factor)).collect();
        for (&d, r) in dofs.iter().zip(redone) {
            loose[d] *= factor;
            trial[d] = r.map_err(WorldToleranceError::Reduce)?;
        }
        let tried = measured(trial, loose, rounds);
        let held = holds(&tried.2);
        if held {
            *best = tried;
        }
        Ok::<_, WorldToleranceError<E>>(held)
    };
    let mut order: Vec<usize> = (0..rig.joints.len()).collect();
    order.sort_by(|a, b| reach[*b].total_cmp(&reach[*a]));
    let dofs_of = |j: usize| -> Vec<usize> {
        rig.joints[j]
            .channels
            .iter()
            .map(|b| b.dof)
            .filter(|&d| d < clip.len())
            .collect()
    };
    // Joint by joint: loosen one joint's channels while the pose holds.
    for &j in &order {
        let mine = dofs_of(j);
        if mine.is_empty() {
            continue;
        }
        for factor in [2.0, 1.4, 1.2] {
            if loosen(&mut best, &mine, factor, &mut rounds)? {
                break;
            }
        }
    }
    // Then channel by channel: a joint's components need not move together (1-2.5 % fewer
    // bytes on 131_01 and test_mocapbank under ACL's errors, for a round a channel; 1.5
    // did better than 1.3 or 2).
    for &j in &order {
        for d in dofs_of(j) {
            loosen(&mut best, &[d], 1.5, &mut rounds)?;
        }
    }
    let (channels, channel_tolerances, worst) = best;
    let reduced = build(&channels);
    Ok((
        reduced,
        channels.into_iter().map(|(_, x)| x).collect(),
        WorldReport {
            tolerance,
            shell,
            worst,
            channel_tolerances,
            rounds,
        },
    ))
}
