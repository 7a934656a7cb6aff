//! Tasks built in code: [`TaskBuilder`] starts from the same defaults as a task file and
//! takes the robot as a URDF file or as a [`Model`] already in memory.
//!
//! ```
//! use sturdy_task::schema::{Condition, Conditions};
//! use sturdy_task::TaskBuilder;
//!
//! let model = sturdy_model::load_urdf_file(
//!     "../../robots/planar_biped.urdf",
//!     sturdy_model::ModelOptions::with_base(sturdy_model::FloatingBase::None),
//! )
//! .unwrap();
//! let task = TaskBuilder::new("stand", 1.0, 21)
//!     .model(model)
//!     .contacts(&["l_heel", "l_toe", "r_heel", "r_toe"])
//!     .initial(Conditions { at_rest: true, ..Default::default() })
//!     .final_(Conditions {
//!         at_rest: true,
//!         joints: [("base_x".to_string(), Condition::Relative(0.03))].into(),
//!         ..Default::default()
//!     })
//!     .build()
//!     .unwrap();
//! assert_eq!(task.contacts.len(), 4);
//! // Names are checked as in a file, with the closest valid ones on a typo.
//! let typo = TaskBuilder::new("stand", 1.0, 21).urdf("../../robots/planar_biped.urdf").contacts(&["l_heal"]).build();
//! assert!(typo.unwrap_err().to_string().contains("l_heel"));
//! ```

use crate::error::TaskError;
use crate::schema::*;
use crate::task::{fnv1a, resolve, resolve_model, ResolvedTask};
use std::path::{Path, PathBuf};
use sturdy_model::Model;

/// A task in code, resolved by [`TaskBuilder::build`] exactly as a task file is.
#[derive(Clone, Debug)]
pub struct TaskBuilder {
    task: Task,
    model: Option<Model>,
}

impl TaskBuilder {
    /// A task of `knots` knots over `duration` seconds, every other field at the default a task
    /// file has (docs/tasks.md), and no robot yet.
    pub fn new(name: &str, duration: f64, knots: usize) -> TaskBuilder {
        TaskBuilder {
            task: Task {
                name: name.into(),
                robot: Robot {
                    urdf: String::new(),
                    floating_base: Base::default(),
                    strict: false,
                },
                contacts: Vec::new(),
                friction: default_friction(),
                duration,
                knots,
                time_steps: None,
                schedule: ScheduleSpec::default(),
                scheme: Scheme::default(),
                dynamics: DynamicsForm::default(),
                contact_rows: None,
                bounds: Bounds::default(),
                swing: Swing::default(),
                initial: Conditions::default(),
                final_: Conditions::default(),
                points: Vec::new(),
                periodic: None,
                touch_down: TouchDown::default(),
                costs: Costs::default(),
                guess: Guess::default(),
                solver: sturdy_nlp::Options::default(),
                robustness: None,
            },
            model: None,
        }
    }

    /// The robot from a URDF file (relative to the working directory), its floating base as
    /// [`TaskBuilder::floating_base`] sets (none by default: the URDF's own joints).
    pub fn urdf(mut self, path: impl AsRef<Path>) -> TaskBuilder {
        self.task.robot.urdf = path.as_ref().display().to_string();
        self.model = None;
        self
    }

    /// The floating base added under the URDF's root link.
    pub fn floating_base(mut self, base: Base) -> TaskBuilder {
        self.task.robot.floating_base = base;
        self
    }

    /// The robot as a model built or loaded in memory.
    pub fn model(mut self, model: Model) -> TaskBuilder {
        self.model = Some(model);
        self
    }

    /// Contact points at the origins of `frames`, named after them.
    pub fn contacts(mut self, frames: &[&str]) -> TaskBuilder {
        self.task.contacts.extend(frames.iter().map(|&f| Contact {
            name: f.into(),
            frame: f.into(),
            offset: [0.0; 3],
        }));
        self
    }

    /// A contact point `name` at `offset` in `frame`.
    pub fn contact(mut self, name: &str, frame: &str, offset: [f64; 3]) -> TaskBuilder {
        self.task.contacts.push(Contact {
            name: name.into(),
            frame: frame.into(),
            offset,
        });
        self
    }

    /// Any other field of the task, set on the [`Task`] itself.
    pub fn with(mut self, edit: impl FnOnce(&mut Task)) -> TaskBuilder {
        edit(&mut self.task);
        self
    }

    /// The friction coefficient.
    pub fn friction(self, mu: f64) -> TaskBuilder {
        self.with(|t| t.friction = mu)
    }

    /// Which contacts are in stance when.
    pub fn schedule(self, schedule: ScheduleSpec) -> TaskBuilder {
        self.with(|t| t.schedule = schedule)
    }

    /// Conditions at the first knot.
    pub fn initial(self, conditions: Conditions) -> TaskBuilder {
        self.with(|t| t.initial = conditions)
    }

    /// Conditions at the last knot.
    pub fn final_(self, conditions: Conditions) -> TaskBuilder {
        self.with(|t| t.final_ = conditions)
    }

    /// The cost weights.
    pub fn costs(self, costs: Costs) -> TaskBuilder {
        self.with(|t| t.costs = costs)
    }

    /// The starting trajectory.
    pub fn guess(self, guess: Guess) -> TaskBuilder {
        self.with(|t| t.guess = guess)
    }

    /// The solver options.
    pub fn solver(self, options: sturdy_nlp::Options) -> TaskBuilder {
        self.with(|t| t.solver = options)
    }

    /// The robustness term (the robust pipeline).
    pub fn robustness(self, robustness: Robustness) -> TaskBuilder {
        self.with(|t| t.robustness = Some(robustness))
    }

    /// Resolves the task as [`crate::load_task`] does a file's; errors name the task as
    /// `<name>`.
    pub fn build(self) -> Result<ResolvedTask, TaskError> {
        let place = PathBuf::from(format!("<{}>", self.task.name));
        match self.model {
            Some(model) => {
                let hash = fnv1a(format!("{model:?}").as_bytes());
                resolve_model(self.task, model, &place, PathBuf::from("(in memory)"), hash)
            }
            None if self.task.robot.urdf.is_empty() => Err(TaskError::Invalid {
                path: place,
                place: "robot".into(),
                message: "no robot: give TaskBuilder::urdf or TaskBuilder::model".into(),
            }),
            // Relative to the working directory: `resolve` starts at the task path's folder.
            None => resolve(self.task, &Path::new(".").join(place)),
        }
    }
}
