//! Rigs: a `.skel`, a BVH's hierarchy or a glTF's nodes, posed by any clip that drives them
//! through the core's one forward kinematics (what `animcurve pose` prints).

use animcurve_io::registry::{self, LoadedRig};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;

use crate::clips::Clip;
use crate::errors::{err, format_err};

/// A rig read from a file (`load_rig`): joints with parents, posed by clips.
#[pyclass(module = "animcurve._animcurve")]
pub(crate) struct Rig {
    pub(crate) inner: LoadedRig,
}

#[pymethods]
impl Rig {
    /// The joints' names, in pose order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.rig().joints.iter().map(|j| j.name.clone()).collect()
    }
    /// Each joint's parent index (-1 for a root).
    #[getter]
    fn parents(&self) -> Vec<i64> {
        self.inner
            .rig()
            .joints
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i64))
            .collect()
    }
    /// Every joint's world position at each time, as `clip` drives this rig: an array
    /// (times, joints, 3). A glTF binds the clip's channels by name, a skeleton or BVH by
    /// index (by rotation tracks or vectors when the clip has them).
    fn pose<'py>(&self, py: Python<'py>, clip: &Clip, times: Vec<f64>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let rig = self.inner.rig_for(&clip.inner);
        if let Some(why) = rig.clip_mismatch(&clip.inner) {
            return Err(err(why));
        }
        let joints = rig.joints.len();
        let mut pose = animcurve::Pose::for_clip(&clip.inner);
        let mut out = crate::errors::table(times.len(), joints * 3)?;
        for &t in &times {
            clip.inner.evaluate(t, &mut pose);
            for p in rig.joint_positions_with(&pose.values, &pose.rotations) {
                out.extend(p);
            }
        }
        PyArray1::from_vec(py, out).reshape([times.len(), joints, 3])
    }
    fn __repr__(&self) -> String {
        format!(
            "Rig({})",
            animcurve::format::counted(self.inner.rig().joints.len(), "joint")
        )
    }
}

/// Read a rig: a course skeleton (.skel), a BVH, a glTF or a `.usda` layer with a UsdSkel
/// skeleton, recognized by content.
#[pyfunction]
pub(crate) fn load_rig(path: std::path::PathBuf) -> PyResult<Rig> {
    Ok(Rig {
        inner: registry::load_rig(&path).map_err(format_err)?,
    })
}
