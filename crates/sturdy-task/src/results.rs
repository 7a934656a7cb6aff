//! Result files: result.json (the resolved problem, the stages, the named trajectory) and
//! trajectory.csv, written atomically.

use crate::error::TaskError;
use crate::metric::RobustnessMetric;
use crate::pipeline::{Outcome, StageReport};
use crate::schema::Task;
use crate::task::ResolvedTask;
use crate::trajectory::Trajectory;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::path::Path;
use sturdy_robust::KnotRobustness;

/// Named values, kept in order, written as a JSON object (`{"l_knee": [...], ...}`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Named<T>(pub Vec<(String, T)>);

impl<T> Named<T> {
    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The value named `name`.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

impl<T: Serialize> Serialize for Named<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Named<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Named<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of named values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Named<T>, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry()? {
                    out.push((k, v));
                }
                Ok(Named(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// The robot a result was computed for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// URDF path as resolved from the task file.
    pub urdf: String,
    /// FNV-1a 64 of its bytes.
    pub hash: String,
    /// Coordinate names (q).
    pub coordinates: Vec<String>,
    /// Velocity names (v, a).
    pub velocities: Vec<String>,
    /// Actuated coordinates (u).
    pub actuated: Vec<String>,
    /// Total mass (kg).
    pub mass: f64,
}

/// Resolved bounds (`null`: unbounded).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedBounds {
    /// Position range per coordinate.
    pub position: Named<(Option<f64>, Option<f64>)>,
    /// Symmetric velocity limit per velocity coordinate.
    pub velocity: Named<Option<f64>>,
    /// Symmetric torque limit per actuated coordinate.
    pub torque: Named<Option<f64>>,
}

/// The trajectory with named columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Columns {
    /// Knot times (s).
    pub t: Vec<f64>,
    /// Coordinates.
    pub q: Named<Vec<f64>>,
    /// Velocities.
    pub v: Named<Vec<f64>>,
    /// Accelerations.
    pub a: Named<Vec<f64>>,
    /// Torques.
    pub u: Named<Vec<f64>>,
    /// Contact forces, `<contact>.<axis>`.
    pub lambda: Named<Vec<f64>>,
    /// The components' result columns ([`crate::formulation::Component::columns`]), where they have any.
    #[serde(default, skip_serializing_if = "Named::is_empty")]
    pub components: Named<Vec<f64>>,
}

/// Everything in result.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultFile {
    /// Format tag.
    pub format: String,
    /// The task file.
    pub task_file: String,
    /// The task as read, with every default filled in (solver options included).
    pub task: Task,
    /// The robot.
    pub robot: RobotInfo,
    /// Stance flags per contact and knot.
    pub stance: Named<Vec<bool>>,
    /// Resolved bounds.
    pub bounds: ResolvedBounds,
    /// Final status: the last stage's, or `CheckFailed` where the solver converged to a
    /// trajectory that fails the independent check ([`ResultFile::check`] says which item).
    pub status: String,
    /// The independent f64 check of the trajectory ([`crate::verify()`]) against
    /// [`crate::verify::LIMITS`] (re-plans: without the roughness, a push at one knot is a spike).
    #[serde(default)]
    pub check: CheckReport,
    /// Per solver stage.
    pub stages: Vec<StageReport>,
    /// The trajectory (the last iterate, whatever the status).
    pub trajectory: Columns,
    /// Hermite-Simpson: the values at the interval midpoints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub midpoints: Option<Columns>,
    /// Tasks with a robustness term: ρ, the slack and the SUF per knot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustnessColumns>,
    /// The knots with a plastic impact (`touch_down`): the velocity arriving there is the
    /// trajectory's `v_minus.*` column, the knot's `v` the velocity after it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub impacts: Vec<usize>,
}

/// What the independent check found.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CheckReport {
    /// Every item.
    pub items: crate::Verification,
    /// The items beyond their limits (empty: passed).
    pub failed: Vec<crate::verify::CheckFailure>,
}

impl CheckReport {
    /// Checks `tr` for `task` ([`crate::verify::LIMITS`]; without the roughness for a re-plan).
    pub fn new(task: &ResolvedTask, tr: &Trajectory) -> Self {
        let items = crate::verify(task, tr);
        let limits = crate::verify::Limits {
            roughness: crate::verify::LIMITS
                .roughness
                .filter(|_| task.replan.is_none()),
            ..crate::verify::LIMITS
        };
        let failed = items.failures(&limits);
        CheckReport { items, failed }
    }
    /// Whether every item is within its limit.
    pub fn passed(&self) -> bool {
        self.failed.is_empty()
    }
    /// `"stance_velocity 1.7e-1 > 1.0e-4, ..."`.
    pub fn failed_summary(&self) -> String {
        self.failed
            .iter()
            .map(|f| format!("{} {:.1e} > {:.1e}", f.check, f.value, f.limit))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The robustness of the trajectory per knot.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobustnessColumns {
    /// `ρ` of the robust NLP (N; its rows are smoothed, conservative by at most sqrt(ε));
    /// absent when no robust stage ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rho: Option<Vec<f64>>,
    /// The slack `s` of the robust NLP (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slack: Option<Vec<f64>>,
    /// The robustness measure ([`crate::metric::RobustnessMetric::name`]; `suf`, the SUF radius).
    #[serde(default = "suf_name")]
    pub metric: String,
    /// What it measures, with the unit ([`crate::metric::RobustnessMetric::label`]).
    #[serde(default = "suf_label")]
    pub label: String,
    /// The exact measure at the trajectory per knot: for the SUF radius the SUF magnitude
    /// `ρ` (N), from the unsmoothed cone program per knot.
    pub rho_exact: Vec<f64>,
    /// The measure's further columns, `<metric>.<column>`.
    #[serde(default, skip_serializing_if = "Named::is_empty")]
    pub columns: Named<Vec<f64>>,
    /// The SUF direction per knot, per push axis (`null` where `ρ = 0`; empty for another
    /// measure).
    pub suf_direction: Named<Vec<Option<f64>>>,
    /// The limit the SUF meets per knot (`"torque <actuator>"`, `"friction <contact> <row>"`).
    pub binding: Vec<Option<String>>,
    /// `K̄_λ` of the exact metric, `<contact>.<axis>.<push axis>` (N).
    pub kbar: Named<Vec<f64>>,
}

fn suf_name() -> String {
    crate::metric::SufRadius.name().into()
}

fn suf_label() -> String {
    crate::metric::SufRadius.label().into()
}

fn robustness_columns(task: &ResolvedTask, outcome: &Outcome) -> Option<RobustnessColumns> {
    let evaluation = outcome.metric.as_ref()?;
    let measure = &task.metric.0;
    let robust = outcome.trajectory.robust.as_ref();
    let mut columns = RobustnessColumns {
        metric: measure.name().into(),
        label: measure.label().into(),
        rho: robust.map(|r| r.rho.clone()),
        slack: robust.map(|r| r.slack.clone()),
        rho_exact: evaluation.value.clone(),
        columns: Named(
            evaluation
                .columns
                .iter()
                .map(|(n, c)| (format!("{}.{n}", measure.name()), c.clone()))
                .collect(),
        ),
        suf_direction: Named::default(),
        binding: Vec::new(),
        kbar: Named::default(),
    };
    if let Some(suf) = &evaluation.suf {
        suf_columns(task, suf, &mut columns);
    }
    Some(columns)
}

/// The SUF radius's own columns: its direction, the limit it meets, `K̄_λ`.
fn suf_columns(task: &ResolvedTask, metric: &[KnotRobustness], out: &mut RobustnessColumns) {
    let axes = sturdy_contact::force_axes(&task.model);
    let kbar_names: Vec<String> = task
        .lambda_names()
        .iter()
        .flat_map(|l| axes.iter().map(move |a| format!("{l}.{a}")))
        .collect();
    let kbar_rows: Vec<Vec<f64>> = metric.iter().map(|m| m.kbar.clone()).collect();
    *out = RobustnessColumns {
        suf_direction: Named(
            axes.iter()
                .enumerate()
                .map(|(j, a)| {
                    let col = metric
                        .iter()
                        .map(|m| m.direction.as_ref().map(|d| d[j]))
                        .collect();
                    (a.to_string(), col)
                })
                .collect(),
        ),
        binding: metric.iter().map(|m| m.binding.clone()).collect(),
        kbar: columns(&kbar_names, &kbar_rows),
        ..std::mem::take(out)
    };
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn columns(names: &[String], rows: &[Vec<f64>]) -> Named<Vec<f64>> {
    Named(
        names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), rows.iter().map(|r| r[i]).collect()))
            .collect(),
    )
}

fn named_columns(task: &ResolvedTask, tr: &Trajectory) -> Columns {
    Columns {
        t: tr.t.clone(),
        q: columns(&task.q_names, &tr.q),
        v: columns(&task.v_names, &tr.v),
        a: columns(&task.v_names, &tr.a),
        u: columns(&task.u_names, &tr.u),
        lambda: columns(&task.lambda_names(), &tr.lambda),
        components: Named(tr.columns.clone()),
    }
}

impl ResultFile {
    /// The result file of a solved (or failed) task.
    pub fn new(task: &ResolvedTask, outcome: &Outcome) -> ResultFile {
        let tr = &outcome.trajectory;
        let check = CheckReport::new(task, tr);
        ResultFile {
            format: "sturdy-result-1".into(),
            task_file: task.path.display().to_string(),
            task: task.task.clone(),
            robot: RobotInfo {
                urdf: task.urdf_path.display().to_string(),
                hash: task.urdf_hash.clone(),
                coordinates: task.q_names.clone(),
                velocities: task.v_names.clone(),
                actuated: task.u_names.clone(),
                mass: task.model.total_mass(),
            },
            stance: Named(
                task.contacts
                    .iter()
                    .enumerate()
                    .map(|(c, p)| (p.name.clone(), task.schedule.stance[c].clone()))
                    .collect(),
            ),
            bounds: ResolvedBounds {
                position: Named(
                    task.q_names
                        .iter()
                        .enumerate()
                        .map(|(i, n)| {
                            (
                                n.clone(),
                                (finite(task.q_lower[i]), finite(task.q_upper[i])),
                            )
                        })
                        .collect(),
                ),
                velocity: Named(
                    task.v_names
                        .iter()
                        .zip(&task.v_limit)
                        .map(|(n, &l)| (n.clone(), finite(l)))
                        .collect(),
                ),
                torque: Named(
                    task.u_names
                        .iter()
                        .zip(&task.u_limit)
                        .map(|(n, &l)| (n.clone(), finite(l)))
                        .collect(),
                ),
            },
            status: if outcome.converged() && !check.passed() {
                "CheckFailed".into()
            } else {
                format!("{:?}", outcome.status)
            },
            check,
            stages: outcome.stages.clone(),
            trajectory: named_columns(task, tr),
            midpoints: tr.midpoints.as_ref().map(|m| named_columns(task, m)),
            robustness: robustness_columns(task, outcome),
            impacts: task.impacts.iter().map(|i| i.knot).collect(),
        }
    }

    /// The trajectory as CSV: `t`, then `q.<name>`, `v.<name>`, `a.<name>`, `u.<name>`,
    /// `lambda.<contact>.<axis>`, the components' columns, the robustness columns; one row a
    /// knot.
    pub fn csv(&self) -> String {
        let tr = &self.trajectory;
        let mut header = vec!["t".to_string()];
        let mut cols: Vec<&Vec<f64>> = vec![&tr.t];
        for (prefix, named) in [
            ("q", &tr.q),
            ("v", &tr.v),
            ("a", &tr.a),
            ("u", &tr.u),
            ("lambda", &tr.lambda),
        ] {
            for (n, c) in &named.0 {
                header.push(format!("{prefix}.{n}"));
                cols.push(c);
            }
        }
        for (n, c) in &tr.components.0 {
            header.push(n.clone());
            cols.push(c);
        }
        let mut extra: Vec<Vec<f64>> = Vec::new();
        if let Some(r) = &self.robustness {
            for (name, col) in [("rho", &r.rho), ("slack", &r.slack)] {
                if let Some(c) = col {
                    header.push(name.into());
                    extra.push(c.clone());
                }
            }
            header.push("rho_exact".into());
            extra.push(r.rho_exact.clone());
            for (name, col) in &r.columns.0 {
                header.push(name.clone());
                extra.push(col.clone());
            }
            for (axis, col) in &r.suf_direction.0 {
                header.push(format!("suf.{axis}"));
                extra.push(col.iter().map(|x| x.unwrap_or(f64::NAN)).collect());
            }
        }
        cols.extend(extra.iter());
        let mut s = header.join(",");
        s.push('\n');
        for k in 0..tr.t.len() {
            let row: Vec<String> = cols.iter().map(|c| format!("{}", c[k])).collect();
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s
    }
}

/// The trajectory of an earlier result.json, checked against the task's coordinates and knots.
pub fn read_trajectory(path: &Path, task: &ResolvedTask) -> Result<Trajectory, TaskError> {
    let invalid = |message: String| TaskError::Invalid {
        path: task.path.clone(),
        place: "guess.Result".into(),
        message,
    };
    // A result of 100 000 knots is some hundred MB.
    let text = crate::task::read_text(path, 1 << 30)?;
    let r: ResultFile = serde_json::from_str(&text).map_err(|e| TaskError::Syntax {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let n = task.times.len();
    if r.trajectory.t.len() != n {
        return Err(invalid(format!(
            "{} has {} knots, the task {n}",
            path.display(),
            r.trajectory.t.len()
        )));
    }
    let rows = |named: &Named<Vec<f64>>,
                names: &[String],
                what: &str|
     -> Result<Vec<Vec<f64>>, TaskError> {
        let mut out = vec![vec![0.0; names.len()]; n];
        for (i, name) in names.iter().enumerate() {
            let col = named.get(name).ok_or_else(|| {
                invalid(format!(
                    "{} has no {what} column \"{name}\"",
                    path.display()
                ))
            })?;
            for k in 0..n {
                out[k][i] = col[k];
            }
        }
        Ok(out)
    };
    Ok(Trajectory {
        t: task.times.clone(),
        q: rows(&r.trajectory.q, &task.q_names, "q")?,
        v: rows(&r.trajectory.v, &task.v_names, "v")?,
        a: rows(&r.trajectory.a, &task.v_names, "a")?,
        u: rows(&r.trajectory.u, &task.u_names, "u")?,
        lambda: rows(&r.trajectory.lambda, &task.lambda_names(), "lambda")?,
        midpoints: None,
        robust: None,
        correction: None,
        columns: r.trajectory.components.0.clone(),
    })
}
