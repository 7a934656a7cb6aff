//! The task file schema (RON, read with serde; unknown fields are errors). docs/tasks.md
//! documents every field with examples.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use sturdy_contact::{Gait, StanceInterval};

/// A trajectory-optimisation task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Name, used for the default output folder.
    pub name: String,
    /// The robot.
    pub robot: Robot,
    /// Contact points (none for a fixed-base task).
    #[serde(default)]
    pub contacts: Vec<Contact>,
    /// Static friction coefficient μ of Eq 8.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// Duration (s).
    pub duration: f64,
    /// Number of knots N (the time step is `duration / (N − 1)` unless `time_steps` is given).
    pub knots: usize,
    /// Per-phase time steps: consecutive phases of `duration` seconds split into `intervals`
    /// equal steps (their durations must add up to `duration`, their intervals to N − 1).
    #[serde(default)]
    pub time_steps: Option<Vec<TimePhase>>,
    /// When each contact is in stance.
    #[serde(default)]
    pub schedule: ScheduleSpec,
    /// Collocation scheme.
    #[serde(default)]
    pub scheme: Scheme,
    /// Dynamics formulation.
    #[serde(default)]
    pub dynamics: DynamicsForm,
    /// How a stance point is kept in place ([`ContactRows`]; default `Stabilized` under the
    /// trapezoidal schemes, `Position` under Hermite-Simpson).
    #[serde(default)]
    pub contact_rows: Option<ContactRows>,
    /// Limits beyond (or instead of) the URDF's.
    #[serde(default)]
    pub bounds: Bounds,
    /// How far swing points stay above the ground.
    #[serde(default)]
    pub swing: Swing,
    /// Conditions at the first knot.
    #[serde(default)]
    pub initial: Conditions,
    /// Conditions at the last knot.
    #[serde(default, rename = "final")]
    pub final_: Conditions,
    /// Conditions and costs in task space: on a frame's point or the centre of mass, at chosen
    /// knots or times.
    #[serde(default)]
    pub points: Vec<PointTerm>,
    /// The last knot's state as the first's under a relabelling: one step of a limit cycle.
    #[serde(default)]
    pub periodic: Option<Periodic>,
    /// How a landing point meets the ground: at rest (the default) or by a plastic impact.
    #[serde(default)]
    pub touch_down: TouchDown,
    /// Cost terms and weights.
    #[serde(default)]
    pub costs: Costs,
    /// The initial guess.
    #[serde(default)]
    pub guess: Guess,
    /// Solver options (sturdy-nlp's, IPOPT names).
    #[serde(default)]
    pub solver: sturdy_nlp::Options,
    /// Robustness against pushes on the centre of mass (Eq 10-31); absent: the non-robust
    /// optimisation of Eq 9.
    #[serde(default)]
    pub robustness: Option<Robustness>,
}

/// The robustness term and how the robust trajectory is found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robustness {
    /// `w_ρ` of Eq 31a, per body weight `m g` of the radius (time-averaged as the other costs).
    #[serde(default = "one")]
    pub weight: f64,
    /// `w_s` of Eq 31a (per N² of the slack).
    #[serde(default = "default_slack_weight")]
    pub slack_weight: f64,
    /// `ε` (N²) of the smooth norm `sqrt(xᵀx + ε)` in Eq 22 and 25: each row is conservative
    /// by at most `sqrt(ε)`. Too small a value makes the curvature at the kink `1/sqrt(ε)`
    /// large where contacts unload, and the solve cycles.
    #[serde(default = "default_smoothing")]
    pub smoothing: f64,
    /// Weight (per N²) of `‖K̄_λ‖²`, which pins the directions of `K̄_λ` that the constraints
    /// leave free (the robust NLP is otherwise flat along them).
    #[serde(default = "default_kbar_regularization")]
    pub regularization: f64,
    /// How the robust trajectory is found.
    #[serde(default)]
    pub pipeline: Pipeline,
    /// Solver options of the robust stage (default: the task's, with the bound push of a warm
    /// start, 1e-6).
    #[serde(default)]
    pub solver: Option<sturdy_nlp::Options>,
}

impl Default for Robustness {
    fn default() -> Self {
        Robustness {
            weight: 1.0,
            slack_weight: default_slack_weight(),
            smoothing: default_smoothing(),
            regularization: default_kbar_regularization(),
            pipeline: Pipeline::default(),
            solver: None,
        }
    }
}

fn default_slack_weight() -> f64 {
    10.0
}

fn default_smoothing() -> f64 {
    10.0
}

fn default_kbar_regularization() -> f64 {
    1e-6
}

/// How the robust trajectory is found (Section II-C).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Pipeline {
    /// The thesis's three stages: the non-robust solve (Eq 9), the metric at that fixed
    /// trajectory (Eq 30, solved exactly as a cone program per knot), the robust solve
    /// (Eq 31) started from both.
    #[default]
    ThreeStage,
    /// The robust solve alone, from the task's guess (the thesis's proposed speed-up).
    Direct,
}

/// A phase of equal time steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimePhase {
    /// Duration (s).
    pub duration: f64,
    /// Number of intervals (time steps) in it.
    pub intervals: usize,
}

pub(crate) fn default_friction() -> f64 {
    0.7
}

/// The robot model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// URDF path, relative to the task file.
    pub urdf: String,
    /// Floating base added under the URDF's root link.
    #[serde(default)]
    pub floating_base: Base,
    /// Refuse the URDF where it would load with warnings (impossible inertia tensors, joints
    /// that move no mass, mimic joints, joints without an effort limit).
    #[serde(default)]
    pub strict: bool,
}

/// Floating base option (see `sturdy_model::FloatingBase`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Base {
    /// The URDF's root link is fixed (the URDF may model the base with joints itself).
    #[default]
    None,
    /// Planar x-z base: base_x, base_z, base_pitch.
    PlanarXZ,
    /// Free-flyer (quaternion): not yet supported by the transcription.
    FreeFlyer,
    /// 3D base of six scalar joints: base_x, base_y, base_z, base_yaw, base_pitch, base_roll.
    EulerZyx,
}

/// A contact point: a frame of the URDF (a link) and an offset in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Name used in outputs.
    pub name: String,
    /// URDF link (or fixed-joint child link) the point is on.
    pub frame: String,
    /// Offset in that frame (m).
    #[serde(default)]
    pub offset: [f64; 3],
}

/// The contact schedule.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum ScheduleSpec {
    /// Every contact in stance at every knot.
    #[default]
    Always,
    /// Stance intervals per contact name (contacts not listed never touch).
    #[serde(deserialize_with = "unique_keys")]
    Explicit(BTreeMap<String, Vec<StanceInterval>>),
    /// Generated from a gait description.
    Gait(Gait),
}

/// Collocation scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scheme {
    /// First-order trapezoidal (Eq 5, thesis Appendix A): `q` and `v` each by the trapezoidal
    /// rule.
    Trapezoidal,
    /// Second-order trapezoidal (thesis Appendix B): accelerations linear over an interval,
    /// `q_{k+1} = q_k + h v_k + h²/6 (2 a_k + a_{k+1})`, `v` by the trapezoidal rule.
    SecondOrderTrapezoidal,
    /// Constant acceleration over each interval (the knot's, `a_k`): `q_{k+1} = q_k + h v_k +
    /// h²/2 a_k`, `v_{k+1} = v_k + h a_k`, the dynamics at every knot. Unlike the trapezoidal
    /// rule, which only integrates `a_k + a_{k+1}` and so leaves accelerations alternating from
    /// knot to knot free (`a_k + (−1)^k δ`), every acceleration is seen by the next knot's
    /// state. The default: on the walking tasks the trapezoidal rule's forces and torques
    /// zig-zag from knot to knot (docs/decisions.md).
    #[default]
    ConstantAcceleration,
    /// Hermite-Simpson, separated form: midpoint values of every variable, Simpson quadrature
    /// and Hermite interpolation for `q` and `v`, the dynamics and contact rows at the
    /// midpoints too (M. Kelly, SIAM Review 59(4), 2017, Sec 4).
    HermiteSimpson,
}

/// How the stance points are held (Eq 7a, 7b).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactRows {
    /// The thesis's position rows alone: each stance point's height is 0 and its place is held
    /// from knot to knot. Under the trapezoidal rule its velocity then alternates in sign from
    /// knot to knot (the rule's ringing on index-3 constraints), and so do its forces.
    Position,
    /// The position rows, zero stance-point velocities at every stance knot, and a correction
    /// `Gᵀμ` along the held directions in each stance interval's q defect (Gear, Gupta and
    /// Leimkuhler's stabilisation, J. Comput. Appl. Math. 12, 1985): positions and velocities
    /// both exact at the knots, without over-determining the motion (μ is 0 for the exact
    /// trajectory and of the order of the scheme's error otherwise). Trapezoidal schemes only.
    Stabilized,
}

/// How the dynamics enter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum DynamicsForm {
    /// Implicit inverse dynamics: `RNEA(q, v, a) = Sᵀu + Σ J_cᵀ λ_c` at every knot.
    #[default]
    Inverse,
    /// Forward dynamics as the thesis (Eq 2-3): `a = ABA(q, v, u, λ)` at every knot.
    Forward,
}

/// Limits. Position, velocity and torque limits default to the URDF's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Position ranges per coordinate name, replacing the URDF's.
    #[serde(default, deserialize_with = "unique_keys")]
    pub position: BTreeMap<String, (f64, f64)>,
    /// Symmetric velocity limits per coordinate name, replacing the URDF's.
    #[serde(default, deserialize_with = "unique_keys")]
    pub velocity: BTreeMap<String, f64>,
    /// Symmetric torque limits per actuated joint, replacing the URDF's effort.
    #[serde(default, deserialize_with = "unique_keys")]
    pub torque: BTreeMap<String, f64>,
    /// Every torque limit times this (after the overrides).
    #[serde(default = "one")]
    pub torque_scale: f64,
    /// Whether the URDF's velocity limits apply.
    #[serde(default = "yes")]
    pub urdf_velocity_limits: bool,
}

fn one() -> f64 {
    1.0
}
fn yes() -> bool {
    true
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            position: BTreeMap::new(),
            velocity: BTreeMap::new(),
            torque: BTreeMap::new(),
            torque_scale: 1.0,
            urdf_velocity_limits: true,
        }
    }
}

/// The height a contact point keeps above the ground while it swings: at every swing knot
/// but its lift-off and touch-down knots (the swing knots next to a stance knot, where it only
/// stays above the ground), at least `clearance`, and `apex · 4s(1 − s)` where `s ∈ (0, 1)` is
/// the knot's place in its swing phase when that is higher (0: no apex).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Swing {
    /// Least height (m) over the ground.
    #[serde(default = "default_clearance")]
    pub clearance: f64,
    /// Height (m) asked for in the middle of a swing phase.
    #[serde(default)]
    pub apex: f64,
}

fn default_clearance() -> f64 {
    0.005
}

impl Default for Swing {
    fn default() -> Self {
        Swing {
            clearance: default_clearance(),
            apex: 0.0,
        }
    }
}

/// Conditions at the first or last knot.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conditions {
    /// All velocities zero.
    #[serde(default)]
    pub at_rest: bool,
    /// Per coordinate name.
    #[serde(default, deserialize_with = "unique_keys")]
    pub joints: BTreeMap<String, Condition>,
    /// Per velocity name (not with `at_rest`, which sets them all): a gait's boundary
    /// velocities, prescribed or bounded.
    #[serde(default, deserialize_with = "unique_keys")]
    pub velocities: BTreeMap<String, Condition>,
}

/// Periodicity: `q_N[i] = ±q_0[P(i)] + shift_i` and `v_N[j] = ±v_0[P(j)]` for every coordinate,
/// where `P` swaps the paired coordinates (left and right) and `±` is `−` for the flipped ones.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// Which coordinates trade places.
    #[serde(default)]
    pub swap: Swap,
    /// Coordinates whose sign the relabelling flips (a mirror's roll and yaw in 3D).
    #[serde(default)]
    pub flip: Vec<String>,
    /// Coordinates left out of the position rows (their velocities stay periodic): the
    /// distance a walk travels, when it is free.
    #[serde(default)]
    pub free: Vec<String>,
    /// Position offsets `q_N[i] − q_0[P(i)]` (a step's length).
    #[serde(default, deserialize_with = "unique_keys")]
    pub shift: BTreeMap<String, f64>,
}

/// How a point that touches down meets the ground.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum TouchDown {
    /// The velocity is continuous: a landing point arrives at rest (its place held from the
    /// touch-down knot on).
    #[default]
    Continuous,
    /// Every touch-down of the schedule is a plastic impact (docs/equations.md, Eq I): the
    /// velocity jumps from `v⁻` to `v⁺ = v_k` by `M (v⁺ − v⁻) = Σ Jᵀ Λ`, the points in stance
    /// at rest after it, each impulse `Λ` in its friction cone.
    Impact,
    /// Plastic impacts at these touch-downs only (the others continuous).
    ImpactAt(Vec<ImpactAt>),
}

/// One touch-down that is a plastic impact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactAt {
    /// The contact point that touches down.
    pub contact: String,
    /// Its touch-down knot: `Knot(k)`, `Time(t)` (the nearest knot) or `End`.
    pub at: When,
}

/// The coordinate pairs of a [`Periodic`] relabelling.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Swap {
    /// None: the last state equals the first.
    #[default]
    Nothing,
    /// Every pair of names that differ by a leading `l_`/`r_` (or `left_`/`right_`).
    LeftRight,
    /// These pairs of coordinate names.
    Pairs(Vec<(String, String)>),
}

/// A condition on one coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Condition {
    /// Exactly this value.
    Value(f64),
    /// Within `[lower, upper]`.
    Range(f64, f64),
    /// At the last knot: the value at the first knot plus this (e.g. the upper body 6 cm
    /// forward: `"base_x": Relative(0.06)`).
    Relative(f64),
}

/// A condition or cost in task space: one world component of a point's position or velocity,
/// or a frame's tilt, at the knots `at` names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointTerm {
    /// The point: the centre of mass, or a point of a frame (a URDF link).
    pub point: Point,
    /// The point in the frame's coordinates (m); zero for the CoM.
    #[serde(default)]
    pub offset: [f64; 3],
    /// What is measured.
    pub quantity: PointQuantity,
    /// The world axis of a position or velocity (none for a tilt).
    #[serde(default)]
    pub axis: Option<WorldAxis>,
    /// The knots.
    pub at: When,
    /// The condition at each of those knots (a tilt's in radians).
    #[serde(default)]
    pub condition: Option<Condition>,
    /// A cost `weight · (value − target)²` at each of those knots, time-weighted as the other
    /// running costs (a tilt's target in radians, the cost on its cosine).
    #[serde(default)]
    pub cost: Option<PointCost>,
}

/// The point of a [`PointTerm`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Point {
    /// The robot's centre of mass.
    Com,
    /// A frame (a URDF link), with the term's offset.
    Frame(String),
}

/// What a [`PointTerm`] measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PointQuantity {
    /// World position (m) along the axis.
    Position,
    /// World velocity (m/s) along the axis.
    Velocity,
    /// The angle between the frame's z axis and the world's (rad): 0 upright.
    Tilt,
}

/// A world axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WorldAxis {
    /// Forward.
    X,
    /// Left.
    Y,
    /// Up.
    Z,
}

/// The knots of a [`PointTerm`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum When {
    /// The first knot.
    Start,
    /// The last knot.
    End,
    /// Every knot.
    All,
    /// Knot `k` (from 0).
    Knot(usize),
    /// The knot nearest this time (s).
    Time(f64),
    /// Every knot with a time in `[start, end]` (s).
    Between(f64, f64),
}

/// The cost of a [`PointTerm`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointCost {
    /// The value aimed at.
    pub target: f64,
    /// Weight per squared unit of the quantity.
    pub weight: f64,
}

/// Cost terms of the objective, each dimensionless and averaged over the knots as Eq 9a:
/// `Σ_k ω_k (w_u Σ (u_j/ū_j)² + w_λ ‖λ‖²/(m g)² + w_a ‖a‖²/g² + Σ w_j (q_j − target_j)²)`
/// with `ū_j` the torque limits (docs/tasks.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Costs {
    /// `w_u`: joint torques.
    #[serde(default = "one")]
    pub torque: f64,
    /// `w_λ`: contact forces.
    #[serde(default)]
    pub force: f64,
    /// `w_a`: generalised accelerations (regularisation).
    #[serde(default)]
    pub acceleration: f64,
    /// Weight of the torques' change from knot to knot relative to their limits,
    /// `Σ_k (h_k / T) Σ_j ((u_{j,k+1} − u_{j,k}) / ū_j)²`.
    #[serde(default)]
    pub torque_rate: f64,
    /// The same for the contact forces relative to `m g`, over the intervals a contact spends
    /// in stance.
    #[serde(default)]
    pub force_rate: f64,
    /// `w_Λ`: the impulses of plastic impacts ([`TouchDown`]), each costing what it would as a
    /// force spread over the interval before the impact, `w_Λ (h/T) |Λ/(h m g)|²`. Default:
    /// `force`'s weight: as the force cost settles the split of a force between two points of
    /// one foot, this one settles the split of an impulse, which is free otherwise.
    #[serde(default)]
    pub impulse: Option<f64>,
    /// Tracking of coordinate targets.
    #[serde(default)]
    pub track: Vec<Track>,
}

impl Default for Costs {
    fn default() -> Self {
        Costs {
            torque: 1.0,
            force: 0.0,
            acceleration: 0.0,
            torque_rate: 0.0,
            force_rate: 0.0,
            impulse: None,
            track: Vec::new(),
        }
    }
}

/// `weight · (q_joint − target)²` at every knot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    /// Coordinate name.
    pub joint: String,
    /// Target value.
    pub target: f64,
    /// Weight.
    pub weight: f64,
}

/// The initial guess.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Guess {
    /// All coordinates 0, the weight shared by the contacts in stance.
    #[default]
    Neutral,
    /// Key poses, interpolated linearly in time (coordinates not named are 0); velocities
    /// follow the interpolation, torques 0, the weight shared by the contacts in stance.
    Poses(Vec<Pose>),
    /// An earlier result.json (path relative to the task file), with the same knots.
    Result(String),
}

/// A key pose of the guess.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Time (s).
    pub time: f64,
    /// Coordinate values by name.
    #[serde(deserialize_with = "unique_keys")]
    pub joints: BTreeMap<String, f64>,
}

/// Reads a map whose keys must each appear once: serde's maps keep the last of repeated keys
/// without a word, and a name written twice in a task file is a typo.
fn unique_keys<'de, D, V>(deserializer: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a map from names")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((key, value)) = map.next_entry::<String, V>()? {
                if out.contains_key(&key) {
                    return Err(serde::de::Error::custom(format!("\"{key}\" appears twice")));
                }
                out.insert(key, value);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_map(Unique(std::marker::PhantomData))
}
