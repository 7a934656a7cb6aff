//! Reading a task: parsing its RON text, loading its URDF, resolving it against the model.

use super::checks::{
    check_guess, check_numbers, knot_times, resolve_conditions, resolve_contacts, resolve_limits,
    resolve_schedule, resolve_velocities, At, Limits, Names,
};
use super::ResolvedTask;
use crate::error::TaskError;
use crate::formulation::Components;
use crate::metric::Metric;
use crate::schema::{Base, Task};
use std::path::{Path, PathBuf};
use sturdy_model::{load_urdf_file, FloatingBase, Model, ModelOptions};
use sturdy_nlp::Backend;

/// FNV-1a, 64 bits.
pub(crate) fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// Parses a task from RON text; `path` is used in messages and to resolve relative paths.
pub fn parse_task(text: &str, path: &Path) -> Result<Task, TaskError> {
    // Optional fields are written as their value (`robustness: (weight: 1.0)`), not `Some(..)`.
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options
        .from_str::<Task>(text)
        .map_err(|e| TaskError::Syntax {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
}

/// Largest task file read: a wrong path (a device, a log file) fails at once.
pub const MAX_TASK_BYTES: u64 = 16 << 20;

/// The text of the file at `path`, at most `limit` bytes, as UTF-8; a folder, a larger file or
/// another encoding is an error naming the file.
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String, TaskError> {
    use std::io::Read;
    let io = |source: std::io::Error| TaskError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other("it is a folder, not a file")));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(io(std::io::Error::other(format!(
            "larger than {} MiB (a wrong path?)",
            limit >> 20
        ))));
    }
    String::from_utf8(bytes).map_err(|_| io(std::io::Error::other("not UTF-8 text")))
}

/// Reads and resolves a task file.
pub fn load_task(path: impl AsRef<Path>) -> Result<ResolvedTask, TaskError> {
    let path = path.as_ref();
    let text = read_text(path, MAX_TASK_BYTES)?;
    let task = parse_task(&text, path)?;
    resolve(task, path)
}

/// The most knots a task may have (a limit against typos: 100 000 knots of the planar biped
/// are about four million variables).
pub const MAX_KNOTS: usize = 100_000;

/// Resolves a parsed task (from a file at `path`, or built in code with `path` naming where
/// relative paths start): loads its URDF, then [`resolve_model`].
pub fn resolve(task: Task, path: &Path) -> Result<ResolvedTask, TaskError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let urdf_path = dir.join(&task.robot.urdf);
    let floating_base = match task.robot.floating_base {
        Base::None => FloatingBase::None,
        Base::PlanarXZ => FloatingBase::PlanarXZ,
        Base::FreeFlyer => FloatingBase::FreeFlyer,
        Base::EulerZyx => FloatingBase::EulerZyx,
    };
    let options = ModelOptions {
        floating_base,
        strict: task.robot.strict,
        ..Default::default()
    };
    let model = load_urdf_file(&urdf_path, options).map_err(|source| TaskError::Model {
        path: path.to_path_buf(),
        source,
    })?;
    let urdf_hash = fnv1a(&std::fs::read(&urdf_path).unwrap_or_default());
    resolve_model(task, model, path, urdf_path, urdf_hash)
}

/// Resolves a parsed task for a robot already in memory (`task.robot` is then not read):
/// every name checked against `model` (with the closest valid names on a typo), every number
/// checked, the knot times, contacts, schedule, limits and conditions. `path` names the task in
/// messages and result files; `urdf_path` and `urdf_hash` record where the model came from.
pub fn resolve_model(
    task: Task,
    model: Model,
    path: &Path,
    urdf_path: PathBuf,
    urdf_hash: String,
) -> Result<ResolvedTask, TaskError> {
    let at = &At { path };
    if model.nq != model.nv && task.scheme == crate::schema::Scheme::HermiteSimpson {
        return Err(at.invalid(
            "scheme",
            "HermiteSimpson is not written for a free-flyer (quaternion) base: use \
             ConstantAcceleration, Trapezoidal or SecondOrderTrapezoidal, or floating_base: \
             EulerZyx"
                .into(),
        ));
    }
    check_numbers(&task, at)?;
    let times = knot_times(&task, at)?;
    let names = &Names::of(&model);
    let contacts = resolve_contacts(&task, &model, names, at)?;
    let schedule = resolve_schedule(&task, &contacts, &times, at)?;
    let limits = resolve_limits(&task, &model, names, at)?;
    let initial = resolve_conditions(&task.initial, "initial", false, names, &limits, at)?;
    let final_ = resolve_conditions(&task.final_, "final", true, names, &limits, at)?;
    let boundary_velocities = [
        resolve_velocities(&task.initial, "initial", false, names, &limits, at)?,
        resolve_velocities(&task.final_, "final", true, names, &limits, at)?,
    ];
    let track = task
        .costs
        .track
        .iter()
        .map(|t| {
            Ok((
                names.q_index(at, "costs.track", &t.joint)?,
                t.target,
                t.weight,
            ))
        })
        .collect::<Result<_, TaskError>>()?;
    check_guess(&task, names, at)?;
    let points = super::points::resolve_points(&task, &model, names, &times, at)?;
    let periodic = super::periodic::resolve_periodic(&task, names, at)?;
    let impacts = super::impacts::resolve_impacts(&task, &contacts, &schedule, &times, at)?;
    let Limits {
        q_lower,
        q_upper,
        v_limit,
        u_limit,
    } = limits;
    Ok(ResolvedTask {
        task,
        path: path.to_path_buf(),
        urdf_path,
        urdf_hash,
        contacts,
        schedule,
        times,
        q_names: names.q.clone(),
        v_names: names.v.clone(),
        actuated: model.actuated_dofs(),
        u_names: names.u.clone(),
        model,
        q_lower,
        q_upper,
        v_limit,
        u_limit,
        initial,
        final_,
        boundary_velocities,
        track,
        points,
        periodic,
        impacts,
        replan: None,
        components: Components::default(),
        objective_scale: 1.0,
        export_nlp: None,
        metric: Metric::default(),
        backend: Backend::default(),
    })
}
