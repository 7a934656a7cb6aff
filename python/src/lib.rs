//! `sturdy._sturdy`: the Python module (PyO3). Tasks load from RON files and solve with the
//! pipeline they name, as `sturdy solve` does; the solution comes back as numpy arrays beside
//! the very result.json the command line writes. A robot loads from its URDF and evaluates the
//! rigid-body algorithms on numpy arrays. The package around it is python/sturdy (docstrings,
//! type stubs).
//!
//! Errors: sturdy's own (a task file, a URDF, a solve) raise `sturdy.SturdyError` with the
//! command line's message; arrays of the wrong length or with NaN raise `ValueError`. The
//! solver's log goes to Python's `logging` (logger names are the Rust modules', `sturdy_nlp.…`).

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use sturdy_dynamics::Data;
use sturdy_model::{load_urdf_file, FloatingBase, Model, ModelOptions};
use sturdy_task::disturb::{reject, Push, PushDuration, Reaction, Strategy};
use sturdy_task::task::{parse_task, resolve};
use sturdy_task::{load_task, solve_task, ResolvedTask, ResultFile, Trajectory};

pyo3::create_exception!(
    _sturdy,
    SturdyError,
    PyException,
    "What sturdy could not use or do: a task file, a URDF, a solve. The message names the file and the place."
);

fn sturdy_error(e: impl std::fmt::Display) -> PyErr {
    SturdyError::new_err(e.to_string())
}

/// A task read from its RON file, checked and resolved (robot, contacts, schedule, bounds).
#[pyclass(module = "sturdy._sturdy", frozen)]
struct Task {
    inner: ResolvedTask,
}

#[pymethods]
impl Task {
    /// Reads and checks the task file at `path`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Task> {
        let inner = py.detach(|| load_task(&path)).map_err(sturdy_error)?;
        Ok(Task { inner })
    }
    /// Parses and checks a task from RON text, as if read from a file at `path` (relative paths
    /// in it, the URDF's, start from that file's folder; messages name it).
    #[staticmethod]
    fn from_ron(py: Python<'_>, text: &str, path: PathBuf) -> PyResult<Task> {
        let inner = py
            .detach(|| parse_task(text, &path).and_then(|t| resolve(t, &path)))
            .map_err(sturdy_error)?;
        Ok(Task { inner })
    }
    /// The task's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.task.name.clone()
    }
    /// The file it was read from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }
    /// Knot times (s).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.times)
    }
    /// Names of the configuration coordinates (the columns of `q`).
    #[getter]
    fn q_names(&self) -> Vec<String> {
        self.inner.q_names.clone()
    }
    /// Names of the velocity coordinates (the columns of `v` and `a`).
    #[getter]
    fn v_names(&self) -> Vec<String> {
        self.inner.v_names.clone()
    }
    /// Names of the actuated joints (the columns of `u`).
    #[getter]
    fn u_names(&self) -> Vec<String> {
        self.inner.u_names.clone()
    }
    /// Names of the contact points.
    #[getter]
    fn contacts(&self) -> Vec<String> {
        self.inner.contacts.iter().map(|c| c.name.clone()).collect()
    }
    /// The robot's URDF (resolved from the task file's folder).
    #[getter]
    fn urdf(&self) -> PathBuf {
        self.inner.urdf_path.clone()
    }
    /// The friction coefficient of the contacts.
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.task.friction
    }
    /// Each contact point as (name, body, position in the body's frame): the body is the URDF
    /// link it moves with (fixed links merged into their parents, as MuJoCo's URDF import does).
    #[getter]
    fn contact_points(&self) -> Vec<(String, String, [f64; 3])> {
        let model = &self.inner.model;
        self.inner
            .contacts
            .iter()
            .map(|c| {
                let (body, p) = c.on_body(model);
                let body =
                    body.map_or_else(|| "world".to_string(), |b| model.bodies[b].name.clone());
                (c.name.clone(), body, [p.x(), p.y(), p.z()])
            })
            .collect()
    }
    /// Whether each contact point is in stance at each knot: contact name to a bool array of
    /// shape (knots,).
    #[getter]
    fn stance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (c, point) in self.inner.contacts.iter().enumerate() {
            let flags: Vec<bool> = (0..self.inner.times.len())
                .map(|k| self.inner.schedule.in_stance(c, k))
                .collect();
            out.set_item(&point.name, PyArray1::from_vec(py, flags))?;
        }
        Ok(out)
    }
    /// Components of a contact force: 2 (x, z) on a planar robot, 3 in 3D.
    #[getter]
    fn force_dim(&self) -> usize {
        self.inner.force_dim()
    }
    fn __repr__(&self) -> String {
        format!(
            "Task({:?}, {} knots, {} contacts)",
            self.inner.task.name,
            self.inner.times.len(),
            self.inner.contacts.len()
        )
    }
}

/// A solved task: the trajectory at the knots, its status and the record of the solve.
#[pyclass(module = "sturdy._sturdy", frozen)]
struct Solution {
    task: Py<Task>,
    trajectory: Trajectory,
    result: ResultFile,
    converged: bool,
}

/// The named columns as a (knots, columns) array.
fn columns<'py>(
    py: Python<'py>,
    cols: &[(String, Vec<f64>)],
    knots: usize,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..knots)
        .map(|k| cols.iter().map(|(_, c)| c[k]).collect())
        .collect();
    if rows.first().is_none_or(|r| r.is_empty()) {
        return PyArray2::zeros(py, [knots, cols.len()], false);
    }
    PyArray2::from_vec2(py, &rows).expect("columns of one length")
}

#[pymethods]
impl Solution {
    /// The status as result.json has it: the last stage's (`Optimal`, `MaxIterations`, …), or
    /// `CheckFailed` where the solver converged to a trajectory that fails the physical check.
    #[getter]
    fn status(&self) -> String {
        self.result.status.clone()
    }
    /// Whether the solver converged and the trajectory passed the physical check (the command
    /// line's exit code 0).
    #[getter]
    fn success(&self) -> bool {
        self.converged && self.result.check.passed()
    }
    /// Knot times (s), shape (knots,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.result.trajectory.t)
    }
    /// Coordinates, shape (knots, nq).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let tr = &self.result.trajectory;
        columns(py, &tr.q.0, tr.t.len())
    }
    /// Velocities, shape (knots, nv).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let tr = &self.result.trajectory;
        columns(py, &tr.v.0, tr.t.len())
    }
    /// Accelerations, shape (knots, nv).
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let tr = &self.result.trajectory;
        columns(py, &tr.a.0, tr.t.len())
    }
    /// Actuated torques (N m; N for a prismatic joint), shape (knots, nu).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let tr = &self.result.trajectory;
        columns(py, &tr.u.0, tr.t.len())
    }
    /// Contact forces (N) per contact point, each of shape (knots, force_dim).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let tr = &self.result.trajectory;
        let out = PyDict::new(py);
        let mut names: Vec<&str> = Vec::new();
        for (name, _) in &tr.lambda.0 {
            let contact = name.rsplit_once('.').map_or(name.as_str(), |(c, _)| c);
            if !names.contains(&contact) {
                names.push(contact);
            }
        }
        for contact in names {
            let cols: Vec<(String, Vec<f64>)> = tr
                .lambda
                .0
                .iter()
                .filter(|(n, _)| n.rsplit_once('.').is_some_and(|(c, _)| c == contact))
                .cloned()
                .collect();
            out.set_item(contact, columns(py, &cols, tr.t.len()))?;
        }
        Ok(out)
    }
    /// The exact SUF magnitude ρ per knot (N), shape (knots,); None without a robustness term.
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        let r = self.result.robustness.as_ref()?;
        Some(PyArray1::from_slice(py, &r.rho_exact))
    }
    /// The SUF direction per knot, shape (knots, push axes), NaN where ρ = 0; None without a
    /// robustness term.
    #[getter]
    fn suf_direction<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let r = self.result.robustness.as_ref()?;
        let cols: Vec<(String, Vec<f64>)> = r
            .suf_direction
            .0
            .iter()
            .map(|(n, c)| (n.clone(), c.iter().map(|x| x.unwrap_or(f64::NAN)).collect()))
            .collect();
        Some(columns(py, &cols, r.rho_exact.len()))
    }
    /// The exact SUF radius ρ per knot (N, Eq 30) of this trajectory, whatever pipeline made it:
    /// for a plain plan, the metric its robust counterpart maximises (the `rho` getter is the
    /// robust pipeline's own).
    fn metric<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let task = &self.task.get().inner;
        let evaluation = py
            .detach(|| sturdy_task::pipeline::robustness_metric(task, &self.trajectory))
            .map_err(sturdy_error)?;
        Ok(PyArray1::from_vec(py, evaluation.value))
    }
    /// Re-plans the rest of the motion after a push on the centre of mass (Eq 37), warm-started
    /// from this solution, as `sturdy disturb` does: `force` (N; x, z planar, x, y, z in 3D)
    /// from knot `knot`, `duration` `"held"` to the end, `"knot"` at that knot only or a
    /// number of knots,
    /// `strategy` `"robust"` (with the robustness term) or `"non-robust"`, `reaction`
    /// `"next-knot"` (the push knot's torques as planned, the thesis's) or `"at-push"`. The
    /// re-planned trajectory covers knots `knot..`.
    #[pyo3(signature = (knot, force, duration = None, strategy = "robust", reaction = "next-knot"))]
    fn replan(
        &self,
        py: Python<'_>,
        knot: usize,
        force: &Bound<'_, PyAny>,
        duration: Option<&Bound<'_, PyAny>>,
        strategy: &str,
        reaction: &str,
    ) -> PyResult<Solution> {
        let task = &self.task.get().inner;
        let knots = self.trajectory.t.len();
        if knot >= knots {
            return Err(PyValueError::new_err(format!(
                "knot {knot}: the trajectory has {knots} knots"
            )));
        }
        let push = Push {
            knot,
            force: vector(force, task.force_dim(), "force")?,
            duration: push_duration(duration)?,
            reaction: match reaction {
                "next-knot" => Reaction::NextKnot,
                "at-push" => Reaction::AtPush,
                r => {
                    return Err(PyValueError::new_err(format!(
                        "reaction {r:?}: \"next-knot\" or \"at-push\""
                    )))
                }
            },
        };
        let strategy = match strategy {
            "robust" => Strategy::Robust,
            "non-robust" => Strategy::NonRobust,
            s => {
                return Err(PyValueError::new_err(format!(
                    "strategy {s:?}: \"robust\" or \"non-robust\""
                )))
            }
        };
        reset_log_levels();
        let reference = &self.trajectory;
        let replanned = py
            .detach(|| reject(task, reference, &push, strategy))
            .map_err(sturdy_error)?;
        let result = ResultFile::new(&replanned.task, &replanned.outcome);
        Ok(Solution {
            converged: replanned.outcome.converged(),
            trajectory: replanned.outcome.trajectory,
            result,
            task: Py::new(
                py,
                Task {
                    inner: replanned.task,
                },
            )?,
        })
    }
    /// The task this solution solves (for a re-plan, the re-plan's: knots from the push on).
    #[getter]
    fn task(&self, py: Python<'_>) -> Py<Task> {
        self.task.clone_ref(py)
    }
    /// result.json's text, as `sturdy solve` writes it (stages, check, bounds, every column).
    fn json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.result).map_err(sturdy_error)
    }
    /// trajectory.csv's text, as `sturdy solve` writes it.
    fn csv(&self) -> String {
        self.result.csv()
    }
    fn __repr__(&self) -> String {
        format!(
            "Solution({:?}, {}, {} knots)",
            self.result.task.name,
            self.result.status,
            self.result.trajectory.t.len()
        )
    }
}

/// The cache of Python's logger levels (pyo3-log reads them once, not at every record): reset
/// at each solve, so that a level set before it applies to it.
static LOG_LEVELS: std::sync::OnceLock<pyo3_log::ResetHandle> = std::sync::OnceLock::new();

/// Solves a task (a `Task`, or the path of its file) with the pipeline it names, as `sturdy
/// solve` does; the solver's log goes to Python's `logging`.
#[pyfunction]
fn solve(py: Python<'_>, task: &Bound<'_, PyAny>) -> PyResult<Solution> {
    let task: Py<Task> = match task.cast::<Task>() {
        Ok(t) => t.clone().unbind(),
        Err(_) => {
            let path: PathBuf = task.extract()?;
            Py::new(py, Task::load(py, path)?)?
        }
    };
    reset_log_levels();
    let resolved = &task.get().inner;
    let outcome = py.detach(|| solve_task(resolved)).map_err(sturdy_error)?;
    let result = ResultFile::new(resolved, &outcome);
    Ok(Solution {
        converged: outcome.converged(),
        trajectory: outcome.trajectory,
        result,
        task,
    })
}

fn reset_log_levels() {
    if let Some(levels) = LOG_LEVELS.get() {
        levels.reset();
    }
}

/// A robot model from its URDF, with the rigid-body algorithms on numpy arrays.
#[pyclass(module = "sturdy._sturdy", frozen)]
struct Robot {
    model: Model,
}

/// A push's duration from Python: `"held"` (the default), `"knot"` or a number of knots >= 1.
fn push_duration(duration: Option<&Bound<'_, PyAny>>) -> PyResult<PushDuration> {
    let Some(d) = duration else {
        return Ok(PushDuration::Held);
    };
    if let Ok(n) = d.extract::<usize>() {
        if n >= 1 {
            return Ok(PushDuration::Knots(n));
        }
    } else if let Ok(s) = d.extract::<String>() {
        match s.as_str() {
            "held" => return Ok(PushDuration::Held),
            "knot" => return Ok(PushDuration::Knot),
            _ => {}
        }
    }
    Err(PyValueError::new_err(format!(
        "duration {}: \"held\", \"knot\" or a number of knots >= 1",
        d.repr()?
    )))
}

/// `x` (a numpy array, a list or a tuple of numbers) as a vector of length `n` without NaN,
/// or a ValueError naming it.
fn vector(x: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    let values: Vec<f64> = match x.extract::<PyReadonlyArray1<'_, f64>>() {
        Ok(a) => a.as_array().to_vec(),
        Err(_) => x.extract().map_err(|_| {
            PyValueError::new_err(format!("{what}: expected a 1-D array of numbers"))
        })?,
    };
    if values.len() != n {
        return Err(PyValueError::new_err(format!(
            "{what}: length {} where the robot has {n}",
            values.len()
        )));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}[{i}] is {}: not a finite number",
            values[i]
        )));
    }
    Ok(values)
}

fn matrix<'py>(
    py: Python<'py>,
    flat: &[f64],
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = flat
        .chunks(cols.max(1))
        .take(rows)
        .map(<[f64]>::to_vec)
        .collect();
    if cols == 0 || rows.is_empty() {
        return PyArray2::zeros(py, [rows.len(), cols], false);
    }
    PyArray2::from_vec2(py, &rows).expect("rows of one length")
}

#[pymethods]
impl Robot {
    /// Loads the URDF at `urdf` with a floating base under its root link (`base`: "none",
    /// "planar", "free-flyer" or "euler-zyx"); `strict` refuses what is otherwise accepted
    /// with a warning (see `warnings`); `independent_mimics` loads `<mimic>` joints as
    /// independent coordinates (Pinocchio's default model) instead of dependent ones.
    #[new]
    #[pyo3(signature = (urdf, base = "none", strict = false, independent_mimics = false))]
    fn new(
        py: Python<'_>,
        urdf: PathBuf,
        base: &str,
        strict: bool,
        independent_mimics: bool,
    ) -> PyResult<Robot> {
        let floating_base = match base {
            "none" => FloatingBase::None,
            "planar" => FloatingBase::PlanarXZ,
            "free-flyer" => FloatingBase::FreeFlyer,
            "euler-zyx" => FloatingBase::EulerZyx,
            other => {
                return Err(PyValueError::new_err(format!(
                "base \"{other}\": expected \"none\", \"planar\", \"free-flyer\" or \"euler-zyx\""
            )))
            }
        };
        let options = ModelOptions {
            floating_base,
            strict,
            independent_mimics,
        };
        let model = py
            .detach(|| load_urdf_file(&urdf, options))
            .map_err(sturdy_error)?;
        Ok(Robot { model })
    }
    /// What the URDF says that was accepted with a warning (impossible inertia tensors, joints
    /// that move no mass, mimic joints, joints without an effort limit).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.warnings.iter().map(|w| w.to_string()).collect()
    }
    /// Number of configuration coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq
    }
    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv
    }
    /// Total mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.model.total_mass()
    }
    /// Names of the configuration coordinates.
    #[getter]
    fn q_names(&self) -> Vec<String> {
        self.model.configuration_names()
    }
    /// Names of the velocity coordinates.
    #[getter]
    fn v_names(&self) -> Vec<String> {
        self.model.velocity_names()
    }
    /// Names of the frames (links, joints, fixed frames).
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames.iter().map(|f| f.name.clone()).collect()
    }
    /// The neutral configuration, shape (nq,).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, sturdy_model::neutral(&self.model))
    }
    /// Inverse dynamics `τ = M(q) a + h(q, v)` (RNEA), shape (nv,).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, a, mut data) = self.state(q, v, a, "a")?;
        let tau = sturdy_dynamics::rnea(&self.model, &mut data, &q, &v, &a);
        Ok(PyArray1::from_slice(py, tau))
    }
    /// The joint-space mass matrix `M(q)` (CRBA), shape (nv, nv).
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, mut data) = self.configuration(q)?;
        let nv = self.model.nv;
        let mass = sturdy_dynamics::crba(&self.model, &mut data, &q);
        Ok(matrix(py, mass, nv, nv))
    }
    /// Forward dynamics `a = M(q)⁻¹ (τ − h(q, v))` (ABA), shape (nv,).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, tau, mut data) = self.state(q, v, tau, "tau")?;
        let a = sturdy_dynamics::aba(&self.model, &mut data, &q, &v, &tau);
        Ok(PyArray1::from_slice(py, a))
    }
    /// The centre of mass in world coordinates (m), shape (3,).
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, mut data) = self.configuration(q)?;
        let c = sturdy_dynamics::center_of_mass(&self.model, &mut data, &q);
        Ok(PyArray1::from_vec(py, vec![c.x(), c.y(), c.z()]))
    }
    /// The Jacobian of the centre of mass, shape (3, nv).
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, mut data) = self.configuration(q)?;
        let nv = self.model.nv;
        let mut out = vec![0.0; 3 * nv];
        sturdy_dynamics::com_jacobian(&self.model, &mut data, &q, &mut out);
        Ok(matrix(py, &out, 3, nv))
    }
    /// The world-aligned Jacobian of frame `frame` at its origin (linear rows, then angular),
    /// shape (6, nv).
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let (q, mut data) = self.configuration(q)?;
        let f = m
            .frame_index(frame)
            .ok_or_else(|| PyValueError::new_err(format!("no frame {frame:?} in the robot")))?;
        sturdy_dynamics::forward_kinematics(m, &mut data, &q);
        let mut out = vec![0.0; 6 * m.nv];
        sturdy_dynamics::frame_jacobian(m, &mut data, f, &mut out);
        Ok(matrix(py, &out, 6, m.nv))
    }
    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, nq={}, nv={})",
            self.model.name, self.model.nq, self.model.nv
        )
    }
}

/// A state checked against a robot (`q`, `v` and a velocity-sized third) with its workspace.
type State = (Vec<f64>, Vec<f64>, Vec<f64>, Data<f64>);

impl Robot {
    /// `q` checked against the model, with a workspace for it.
    fn configuration(&self, q: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Data<f64>)> {
        Ok((vector(q, self.model.nq, "q")?, Data::new(&self.model)))
    }
    /// `q`, `v` and a third vector of the velocity's size (named `what`) checked against the
    /// model, with a workspace for them.
    fn state(
        &self,
        q: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
        what: &str,
    ) -> PyResult<State> {
        let (q, data) = self.configuration(q)?;
        let nv = self.model.nv;
        Ok((q, vector(v, nv, "v")?, vector(x, nv, what)?, data))
    }
}

#[pymodule]
fn _sturdy(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The Rust `log` records go to Python's `logging`, filtered by its levels.
    if let Ok(handle) = pyo3_log::try_init() {
        let _ = LOG_LEVELS.set(handle);
    }
    m.add("SturdyError", m.py().get_type::<SturdyError>())?;
    m.add_class::<Task>()?;
    m.add_class::<Solution>()?;
    m.add_class::<Robot>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    Ok(())
}
