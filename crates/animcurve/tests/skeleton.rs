//! Forward kinematics, worked by hand.

use animcurve::skeleton::{Joint, Skeleton, SkeletonError};
use std::f64::consts::FRAC_PI_2;

fn chain() -> Skeleton {
    Skeleton::new(vec![
        Joint {
            offset: [0.0, 1.0, 0.0],
            ..Joint::new("root", None)
        },
        Joint {
            offset: [1.0, 0.0, 0.0],
            ..Joint::new("a", Some(0))
        },
        Joint {
            offset: [0.0, 0.0, 2.0],
            limits: [(-0.5, 0.5), (-100000.0, 100000.0), (-100000.0, 100000.0)],
            ..Joint::new("b", Some(1))
        },
    ])
    .unwrap()
}

fn close(p: [f64; 3], q: [f64; 3]) -> bool {
    p.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-12)
}

#[test]
fn rotations_compose_as_t_rz_ry_rx() {
    let s = chain();
    // Root translated by (10, 0, 0); joint a turns +90 deg about y: its child offset (0, 0, 2)
    // becomes (2, 0, 0) in the root frame. Root offset (0, 1, 0) plus translation.
    let mut dofs = vec![0.0; s.dof_count()];
    dofs[0] = 10.0;
    dofs[3 + 3 + 1] = FRAC_PI_2; // joint a, y rotation
    let p = s.joint_positions(&dofs).unwrap();
    assert!(close(p[0], [10.0, 1.0, 0.0]));
    assert!(close(p[1], [11.0, 1.0, 0.0]));
    assert!(close(p[2], [13.0, 1.0, 0.0]), "{:?}", p[2]);
    // x then z on the root: Rz(90) * Rx(90) applied to a's offset (1, 0, 0): Rx leaves it, Rz sends it to (0, 1, 0).
    let mut dofs = vec![0.0; s.dof_count()];
    dofs[3] = FRAC_PI_2;
    dofs[5] = FRAC_PI_2;
    let p = s.joint_positions(&dofs).unwrap();
    assert!(close(p[1], [0.0, 2.0, 0.0]), "{:?}", p[1]);
    // And b's offset (0, 0, 2): Rx(90) sends z to -y, then Rz(90) sends -y to +x.
    assert!(close(p[2], [2.0, 2.0, 0.0]), "{:?}", p[2]);
}

#[test]
fn rotations_are_clamped_to_the_joint_limits() {
    let s = Skeleton::new(vec![
        Joint::new("root", None),
        Joint {
            offset: [0.0, 1.0, 0.0],
            limits: [(-0.5, 0.5); 3],
            ..Joint::new("a", Some(0))
        },
        Joint {
            offset: [0.0, 1.0, 0.0],
            ..Joint::new("b", Some(1))
        },
    ])
    .unwrap();
    let mut dofs = vec![0.0; s.dof_count()];
    dofs[6] = 3.0; // a's x rotation, limited to 0.5
    let p = s.joint_positions(&dofs).unwrap();
    assert!(close(p[2], [0.0, 1.0 + 0.5f64.cos(), 0.5f64.sin()]), "{:?}", p[2]);
}

#[test]
fn bad_skeletons_and_poses_are_refused() {
    assert_eq!(Skeleton::new(vec![]).unwrap_err(), SkeletonError::Empty);
    let two_roots = Skeleton::new(vec![Joint::new("a", None), Joint::new("b", None)]);
    assert_eq!(
        two_roots.unwrap_err().to_string(),
        "joint 1 ('b') is a second root; a skeleton has one"
    );
    let forward = Skeleton::new(vec![
        Joint::new("a", None),
        Joint::new("b", Some(2)),
        Joint::new("c", Some(0)),
    ]);
    assert!(matches!(forward, Err(SkeletonError::BadParent { index: 1, .. })));
    assert!(
        Skeleton::new(vec![Joint::new("a", None), Joint::new("a", Some(0))]).is_ok(),
        "names are labels"
    );
    let err = chain().joint_positions(&[0.0; 5]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the skeleton has 3 joints, so a pose needs 3 + 3 x 3 = 12 channels; found 5"
    );
}

/// The rig the course's skeleton becomes: a worked two-joint arm, the root translated and
/// both joints turned, against positions worked by hand.
#[test]
fn the_course_skeleton_as_a_rig_poses_as_worked_by_hand() {
    use animcurve::skeleton::{Joint, Skeleton};
    use std::f64::consts::FRAC_PI_2;
    let arm = Skeleton::new(vec![
        Joint::new("shoulder", None),
        Joint {
            offset: [2.0, 0.0, 0.0],
            limits: [(-0.5, 0.5); 3],
            ..Joint::new("elbow", Some(0))
        },
    ])
    .unwrap();
    let rig = arm.rig();
    assert_eq!(rig.dof_count(), 9);
    // Root at (1, 0, 0); the shoulder turns a quarter about z: the elbow is 2 up from it.
    let dofs = [1.0, 0.0, 0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 3.0];
    let p = rig.joint_positions(&dofs);
    assert!((p[0][0] - 1.0).abs() < 1e-15 && p[0][1].abs() < 1e-15);
    assert!((p[1][0] - 1.0).abs() < 1e-15 && (p[1][1] - 2.0).abs() < 1e-15, "{p:?}");
    // The skeleton's own answer is the rig's, bit for bit.
    assert_eq!(arm.joint_positions(&dofs).unwrap(), p);
    let (points, parents) = rig.stick_figure(&dofs);
    assert_eq!((points.len(), parents), (2, vec![None, Some(0)]));
}
