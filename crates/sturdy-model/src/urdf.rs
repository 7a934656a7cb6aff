//! URDF -> validated kinematic tree -> [`Model`].

use crate::document;
use crate::error::{ModelError, ModelErrorKind as K, ModelWarning};
use crate::model::{
    Body, FloatingBase, Frame, FrameKind, Joint, JointKind, JointOrigin, Mimic, Model,
};
use petgraph::graph::{DiGraph, NodeIndex};
use std::collections::HashMap;
use std::path::Path;
use sturdy_spatial::{Axis, Inertia, Mat3, Vec3, SE3};

/// How to build a model from a URDF.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ModelOptions {
    /// A floating base to add under the URDF's root link.
    pub floating_base: FloatingBase,
    /// Refuse what is otherwise accepted with a warning ([`ModelWarning`]): impossible inertia
    /// tensors, joints that move no mass, mimic joints loaded as independent ones.
    pub strict: bool,
    /// Load `<mimic>` joints as independent coordinates (Pinocchio's default `buildModel`),
    /// with a warning each, instead of as dependent ones ([`crate::Joint::follows`]).
    pub independent_mimics: bool,
}

impl ModelOptions {
    /// The default options with this floating base.
    pub fn with_base(floating_base: FloatingBase) -> Self {
        ModelOptions {
            floating_base,
            ..Default::default()
        }
    }
}

/// Loads a URDF file (at most [`crate::MAX_FILE_BYTES`]).
///
/// ```
/// use sturdy_model::{load_urdf_file, ModelOptions};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf");
/// let model = load_urdf_file(path, ModelOptions::default()).unwrap();
/// assert_eq!((model.nq, model.nv), (9, 9));
/// assert!(model.is_planar());
/// assert!(model.frame_index("l_toe").is_some());
/// ```
pub fn load_urdf_file(path: impl AsRef<Path>, options: ModelOptions) -> Result<Model, ModelError> {
    let path = path.as_ref();
    let text = document::read(path).map_err(|e| ModelError::new(e).in_file(path))?;
    load_urdf_str(&text, options).map_err(|e| e.in_file(path))
}

/// Loads a URDF from a string. Warnings ([`Model::warnings`]) are also logged.
pub fn load_urdf_str(xml: &str, options: ModelOptions) -> Result<Model, ModelError> {
    let text = document::strip_comments(xml)?;
    let root = parse_xml(&text)?;
    document::check_no_xacro(&root)?;
    let raw = scan_raw_joints(&root)?;
    let robot = urdf_rs::read_from_string(&document::kinematics_only(&root))
        .map_err(|e| K::Urdf(e.to_string()))?;
    let model = build(&robot, &raw, options)?;
    if options.strict && !model.warnings.is_empty() {
        return Err(K::Strict(model.warnings).into());
    }
    for w in &model.warnings {
        log::warn!("{}: {w}", model.name);
    }
    Ok(model)
}

/// What the typed URDF parser does not tell: a joint's type as written, whether its `<limit>`
/// has an `effort` attribute (urdf-rs defaults a missing one to 0, which sturdy reads as
/// "passive"), and its `<mimic>`.
struct RawJoint {
    kind: String,
    has_effort: bool,
    mimic: Option<RawMimic>,
}

struct RawMimic {
    master: String,
    multiplier: f64,
    offset: f64,
}

fn parse_xml(text: &str) -> Result<xml::Element, K> {
    text.parse().map_err(|e| match e {
        xml::BuilderError::Parser(p) => K::Xml {
            line: p.line as usize,
            column: p.col as usize,
            message: p.msg.to_string(),
        },
        xml::BuilderError::ImproperNesting => K::Xml {
            line: 0,
            column: 0,
            message: "improperly nested elements".into(),
        },
        xml::BuilderError::NoElement => K::Xml {
            line: text.lines().count().max(1),
            column: text.lines().last().map_or(1, |l| l.len() + 1),
            message: "the document ends before its root element is closed (truncated file?)".into(),
        },
    })
}

fn scan_raw_joints(root: &xml::Element) -> Result<HashMap<String, RawJoint>, K> {
    if root.name != "robot" {
        return Err(K::Urdf(format!(
            "the root element is <{}>, expected <robot>",
            root.name
        )));
    }
    for l in root.get_children("link", None) {
        if l.get_attribute("name", None).is_none_or(str::is_empty) {
            return Err(K::EmptyName("link"));
        }
    }
    let mut out = HashMap::new();
    for j in root.get_children("joint", None) {
        let name = j.get_attribute("name", None).unwrap_or("").to_string();
        if name.is_empty() {
            return Err(K::EmptyName("joint"));
        }
        let kind = j.get_attribute("type", None).unwrap_or("").to_string();
        const KNOWN: [&str; 7] = [
            "revolute",
            "continuous",
            "prismatic",
            "fixed",
            "floating",
            "planar",
            "spherical",
        ];
        if !KNOWN.contains(&kind.as_str()) {
            return Err(K::UnknownJointType {
                joint: name,
                found: kind,
            });
        }
        let has_effort = j
            .get_child("limit", None)
            .is_some_and(|l| l.get_attribute("effort", None).is_some());
        let mimic = j
            .get_child("mimic", None)
            .map(|m| raw_mimic(&name, m))
            .transpose()?;
        out.insert(
            name,
            RawJoint {
                kind,
                has_effort,
                mimic,
            },
        );
    }
    Ok(out)
}

/// `<mimic joint="..." multiplier="1" offset="0"/>`, with URDF's defaults.
fn raw_mimic(joint: &str, m: &xml::Element) -> Result<RawMimic, K> {
    let master = m.get_attribute("joint", None).unwrap_or("").to_string();
    let number = |attr: &str, default: f64| -> Result<f64, K> {
        let element = || format!("<joint name=\"{joint}\"> <mimic>");
        match m.get_attribute(attr, None) {
            None => Ok(default),
            Some(text) => match text.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(K::NonFinite {
                    element: element(),
                    what: format!("{attr}=\"{text}\""),
                }),
            },
        }
    };
    Ok(RawMimic {
        multiplier: number("multiplier", 1.0)?,
        offset: number("offset", 0.0)?,
        master,
    })
}

fn link_element(name: &str) -> String {
    format!("<link name=\"{name}\">")
}

fn finite(values: &[f64], element: impl Fn() -> String, what: &str) -> Result<(), K> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(K::NonFinite {
            element: element(),
            what: what.to_string(),
        })
    }
}

fn pose(p: &urdf_rs::Pose) -> SE3<f64> {
    SE3::new(Mat3::from_rpy(p.rpy[0], p.rpy[1], p.rpy[2]), Vec3(p.xyz.0))
}

/// The link's inertia about its own frame origin, validated; a tensor no body can have is
/// kept, with a warning.
fn link_inertia(link: &urdf_rs::Link, warnings: &mut Vec<ModelWarning>) -> Result<Inertia<f64>, K> {
    let name = &link.name;
    let inr = &link.inertial;
    let m = inr.mass.value;
    let i = &inr.inertia;
    finite(&[m], || link_element(name), "<mass value>")?;
    let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    finite(&entries, || link_element(name), "<inertia>")?;
    finite(
        &inr.origin.xyz.0,
        || link_element(name),
        "<inertial><origin xyz>",
    )?;
    finite(
        &inr.origin.rpy.0,
        || link_element(name),
        "<inertial><origin rpy>",
    )?;
    if m < 0.0 {
        return Err(K::NegativeMass {
            link: name.clone(),
            mass: m,
        });
    }
    let tensor = Mat3([
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ]);
    // Eigenvalues of the tensor scaled to unit size, so that no product overflows.
    let size = entries.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if size > 0.0 {
        let e = tensor
            .scale(1.0 / size)
            .symmetric_eigenvalues()
            .map(|x| x * size);
        // Closed-form 3x3 eigenvalues are accurate to about 1e-8 relative near a repeated
        // one (a thin rod); exported tensors carry rounding of that order too.
        let rounding = 1e-6 * e[2].abs();
        if e[0] < -rounding {
            warnings.push(ModelWarning::InertiaIndefinite {
                link: name.clone(),
                eigenvalues: e,
            });
        } else if e[0] + e[1] < e[2] - rounding {
            warnings.push(ModelWarning::InertiaTriangleInequality {
                link: name.clone(),
                principal: e,
            });
        }
    }
    let origin = pose(&inr.origin);
    let inertia = Inertia::from_com(m, origin.trans, tensor.rotate_tensor(&origin.rot));
    finite_inertia(&inertia, || link_element(name), "<inertial>")?;
    Ok(inertia)
}

/// Refuses an inertia whose arithmetic overflowed (a huge mass times a lever arm, say).
fn finite_inertia(
    inertia: &Inertia<f64>,
    element: impl Fn() -> String,
    what: &str,
) -> Result<(), K> {
    let mut values = vec![inertia.mass];
    values.extend(inertia.h.0);
    values.extend(inertia.rot.0.iter().flatten());
    finite(&values, element, &format!("{what} (overflows)"))
}

/// Checks the tree with petgraph: links exist, unique names, one parent each, one root, no
/// cycle. Returns the root link's index and each link's child joints in URDF order.
fn validate_tree(robot: &urdf_rs::Robot) -> Result<(usize, Vec<Vec<usize>>), K> {
    if robot.links.is_empty() {
        return Err(K::NoLinks);
    }
    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(K::DuplicateLink(l.name.clone()));
        }
    }
    let mut joint_names = HashMap::new();
    for j in &robot.joints {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(K::DuplicateJoint(j.name.clone()));
        }
    }
    let mut graph = DiGraph::<usize, usize>::new();
    let nodes: Vec<NodeIndex> = (0..robot.links.len()).map(|i| graph.add_node(i)).collect();
    let mut parents_of: Vec<Vec<String>> = vec![Vec::new(); robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let find = |link: &str, role| {
            link_index.get(link).copied().ok_or_else(|| K::MissingLink {
                joint: j.name.clone(),
                link: link.to_string(),
                role,
            })
        };
        let p = find(&j.parent.link, "parent")?;
        let c = find(&j.child.link, "child")?;
        graph.add_edge(nodes[p], nodes[c], ji);
        parents_of[c].push(j.name.clone());
        children[p].push(ji);
    }
    if let Some((c, joints)) = parents_of.iter().enumerate().find(|(_, v)| v.len() > 1) {
        return Err(K::MultipleParents {
            link: robot.links[c].name.clone(),
            joints: joints.clone(),
        });
    }
    // A cycle first: a cyclic component has no root of its own, which would otherwise be
    // reported as a confusing root count.
    if let Some(scc) = petgraph::algo::tarjan_scc(&graph)
        .into_iter()
        .find(|c| c.len() > 1 || graph.contains_edge(c[0], c[0]))
    {
        let mut links: Vec<String> = scc
            .iter()
            .map(|&n| robot.links[graph[n]].name.clone())
            .collect();
        links.reverse();
        return Err(K::Cycle { links });
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parents_of[i].is_empty())
        .collect();
    if roots.len() != 1 {
        return Err(K::MultipleRoots {
            roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
        });
    }
    Ok((roots[0], children))
}

/// The unit axis of joint `j`.
fn joint_axis(j: &urdf_rs::Joint) -> Result<Vec3<f64>, K> {
    let a = Vec3(j.axis.xyz.0);
    finite(
        &a.0,
        || format!("<joint name=\"{}\">", j.name),
        "<axis xyz>",
    )?;
    // Scaled first, so that huge components do not overflow the norm.
    let size = a.max_abs();
    let a = a.scale(if size > 0.0 { 1.0 / size } else { 0.0 });
    let n = a.norm();
    if n < 1e-12 {
        return Err(K::ZeroAxis(j.name.clone()));
    }
    Ok(a.scale(1.0 / n))
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    raw: &'a HashMap<String, RawJoint>,
    children: Vec<Vec<usize>>,
    link_index: HashMap<&'a str, usize>,
    joints: Vec<Joint>,
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    world_mass: f64,
    nq: usize,
    nv: usize,
    warnings: Vec<ModelWarning>,
}

impl<'a> Builder<'a> {
    #[allow(clippy::too_many_arguments)]
    fn add_joint(
        &mut self,
        name: String,
        kind: JointKind,
        parent: Option<usize>,
        placement: SE3<f64>,
        limits: JointLimits,
        actuated: bool,
        origin: JointOrigin,
        body_name: String,
        inertia: Inertia<f64>,
    ) -> usize {
        let (nq, nv) = (kind.nq(), kind.nv());
        let (lower, upper) = match kind {
            JointKind::FreeFlyer => {
                let mut lo = vec![f64::NEG_INFINITY; 3];
                let mut up = vec![f64::INFINITY; 3];
                lo.extend([-1.0; 4]);
                up.extend([1.0; 4]);
                (lo, up)
            }
            _ => (vec![limits.lower], vec![limits.upper]),
        };
        self.joints.push(Joint {
            name,
            kind,
            parent,
            placement,
            idx_q: self.nq,
            idx_v: self.nv,
            lower,
            upper,
            velocity_limit: vec![limits.velocity; nv],
            effort_limit: vec![if actuated { limits.effort } else { 0.0 }; nv],
            actuated,
            origin,
            follows: None,
            idx_s: self.nv,
        });
        self.bodies.push(Body {
            name: body_name,
            inertia,
        });
        self.nq += nq;
        self.nv += nv;
        self.bodies.len() - 1
    }

    /// Adds every joint below `root` (whose frame is `body`'s, None: the world), depth first in
    /// URDF order, with an explicit stack: a chain of thousands of links needs no deep call stack.
    fn visit_tree(&mut self, root: usize, body: Option<usize>) -> Result<(), K> {
        // (joint, the body its parent link is on, the parent link's placement in that body)
        let mut stack: Vec<(usize, Option<usize>, SE3<f64>)> = Vec::new();
        let at = SE3::identity();
        stack.extend(self.children[root].iter().rev().map(|&ji| (ji, body, at)));
        while let Some((ji, body, placement)) = stack.pop() {
            let child = self.link_index[self.robot.joints[ji].child.link.as_str()];
            let (body, at) = self.add_urdf_joint(ji, body, placement)?;
            stack.extend(self.children[child].iter().rev().map(|&ji| (ji, body, at)));
        }
        Ok(())
    }

    /// Adds URDF joint `ji`, whose parent link sits at `placement` in `body`; returns the body
    /// and placement of its child link.
    fn add_urdf_joint(
        &mut self,
        ji: usize,
        body: Option<usize>,
        placement: SE3<f64>,
    ) -> Result<(Option<usize>, SE3<f64>), K> {
        let robot = self.robot;
        let j = &robot.joints[ji];
        let child_link = &robot.links[self.link_index[j.child.link.as_str()]];
        let inertia = link_inertia(child_link, &mut self.warnings)?;
        let element = || format!("<joint name=\"{}\">", j.name);
        finite(&j.origin.xyz.0, element, "<origin xyz>")?;
        finite(&j.origin.rpy.0, element, "<origin rpy>")?;
        let at = placement.compose(&pose(&j.origin));
        finite(
            &at.trans.0,
            element,
            "the placement of its child (overflows)",
        )?;
        let raw_kind = self.raw.get(&j.name).map_or("", |r| r.kind.as_str());
        if raw_kind == "fixed" {
            match body {
                Some(b) => {
                    let lumped = self.bodies[b].inertia + inertia.transformed(&at);
                    finite_inertia(&lumped, element, "the inertia lumped into its parent")?;
                    self.bodies[b].inertia = lumped;
                }
                None => self.world_mass += inertia.mass,
            }
            self.frames.push(Frame {
                name: child_link.name.clone(),
                body,
                placement: at,
                kind: FrameKind::Fixed,
            });
            return Ok((body, at));
        }
        if raw_kind == "spherical" {
            return Err(K::UnsupportedJointType {
                joint: j.name.clone(),
                found: raw_kind.into(),
            });
        }
        let limits = self.limits(j, raw_kind)?;
        let axis = || joint_axis(j);
        let actuated = limits.effort > 0.0;
        let new_body = match raw_kind {
            "revolute" | "continuous" | "prismatic" => {
                let axis = Axis::from_unit(axis()?);
                let kind = match raw_kind {
                    "revolute" => JointKind::Revolute { axis },
                    "continuous" => JointKind::Continuous { axis },
                    _ => JointKind::Prismatic { axis },
                };
                self.add_joint(
                    j.name.clone(),
                    kind,
                    body,
                    at,
                    limits,
                    actuated,
                    JointOrigin::Urdf,
                    child_link.name.clone(),
                    inertia,
                )
            }
            "floating" => self.add_joint(
                j.name.clone(),
                JointKind::FreeFlyer,
                body,
                at,
                JointLimits::free(),
                false,
                JointOrigin::Urdf,
                child_link.name.clone(),
                inertia,
            ),
            "planar" => self.add_planar_joint(
                j,
                body,
                at,
                limits,
                axis()?,
                child_link.name.clone(),
                inertia,
            ),
            other => {
                return Err(K::UnknownJointType {
                    joint: j.name.clone(),
                    found: other.into(),
                })
            }
        };
        self.frames.push(Frame {
            name: child_link.name.clone(),
            body: Some(new_body),
            placement: SE3::identity(),
            kind: FrameKind::Body,
        });
        Ok((Some(new_body), SE3::identity()))
    }

    /// A planar joint with normal `n`: two translations spanning the plane, then the rotation
    /// about `n`, through massless intermediate bodies; returns the child link's body.
    #[allow(clippy::too_many_arguments)]
    fn add_planar_joint(
        &mut self,
        j: &urdf_rs::Joint,
        body: Option<usize>,
        at: SE3<f64>,
        limits: JointLimits,
        n: Vec3<f64>,
        child_name: String,
        inertia: Inertia<f64>,
    ) -> usize {
        let actuated = limits.effort > 0.0;
        let helper = if n.0[2].abs() < 0.9 {
            Vec3::new(0.0, 0.0, 1.0)
        } else {
            Vec3::new(1.0, 0.0, 0.0)
        };
        let t1 = n.cross(&helper);
        let t1 = t1.scale(1.0 / t1.norm());
        let t2 = t1.cross(&n);
        let origin = JointOrigin::PlanarExpansion(j.name.clone());
        let free = JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            ..limits
        };
        let b1 = self.add_joint(
            format!("{}_t1", j.name),
            JointKind::Prismatic {
                axis: Axis::from_unit(t1),
            },
            body,
            at,
            free,
            actuated,
            origin.clone(),
            format!("{}_t1_link", j.name),
            Inertia::zero(),
        );
        let b2 = self.add_joint(
            format!("{}_t2", j.name),
            JointKind::Prismatic {
                axis: Axis::from_unit(t2),
            },
            Some(b1),
            SE3::identity(),
            free,
            actuated,
            origin.clone(),
            format!("{}_t2_link", j.name),
            Inertia::zero(),
        );
        self.add_joint(
            format!("{}_rot", j.name),
            JointKind::Continuous {
                axis: Axis::from_unit(n),
            },
            Some(b2),
            SE3::identity(),
            free,
            actuated,
            origin,
            child_name,
            inertia,
        )
    }

    /// The floating base's joints under the root link (massless intermediate bodies, the root
    /// link's inertia on the last); `None`: the root is fixed to the world, its mass the world's.
    fn add_floating_base(
        &mut self,
        base: FloatingBase,
        root_link: &urdf_rs::Link,
        root_inertia: Inertia<f64>,
    ) -> Option<usize> {
        let axis = |index: usize| Axis::Principal { index, sign: 1.0 };
        let chain: Vec<(&str, JointKind)> = match base {
            FloatingBase::None => {
                self.world_mass += root_inertia.mass;
                self.frames.push(Frame {
                    name: root_link.name.clone(),
                    body: None,
                    placement: SE3::identity(),
                    kind: FrameKind::Root,
                });
                return None;
            }
            FloatingBase::PlanarXZ => vec![
                ("base_x", JointKind::Prismatic { axis: axis(0) }),
                ("base_z", JointKind::Prismatic { axis: axis(2) }),
                ("base_pitch", JointKind::Continuous { axis: axis(1) }),
            ],
            FloatingBase::EulerZyx => vec![
                ("base_x", JointKind::Prismatic { axis: axis(0) }),
                ("base_y", JointKind::Prismatic { axis: axis(1) }),
                ("base_z", JointKind::Prismatic { axis: axis(2) }),
                ("base_yaw", JointKind::Continuous { axis: axis(2) }),
                ("base_pitch", JointKind::Continuous { axis: axis(1) }),
                ("base_roll", JointKind::Continuous { axis: axis(0) }),
            ],
            FloatingBase::FreeFlyer => vec![("root_joint", JointKind::FreeFlyer)],
        };
        let mut parent = None;
        let last = chain.len() - 1;
        for (i, (name, kind)) in chain.into_iter().enumerate() {
            let (child, inertia) = if i == last {
                (root_link.name.clone(), root_inertia)
            } else {
                (format!("{name}_link"), Inertia::zero())
            };
            parent = Some(self.add_joint(
                name.into(),
                kind,
                parent,
                SE3::identity(),
                JointLimits::free(),
                false,
                JointOrigin::FloatingBase,
                child,
                inertia,
            ));
        }
        parent
    }

    fn limits(&mut self, j: &urdf_rs::Joint, raw_kind: &str) -> Result<JointLimits, K> {
        let l = &j.limit;
        let el = || format!("<joint name=\"{}\"> <limit>", j.name);
        let has_effort = self.raw.get(&j.name).is_some_and(|r| r.has_effort);
        if raw_kind == "floating" {
            return Ok(JointLimits::free());
        }
        if !has_effort {
            self.warnings
                .push(ModelWarning::NoEffortLimit(j.name.clone()));
        }
        finite(&[l.effort], el, "effort")?;
        if l.effort < 0.0 {
            return Err(K::NegativeLimit {
                joint: j.name.clone(),
                what: "effort",
                value: l.effort,
            });
        }
        if l.velocity.is_nan() || l.velocity < 0.0 {
            return Err(K::NegativeLimit {
                joint: j.name.clone(),
                what: "velocity",
                value: l.velocity,
            });
        }
        let velocity = if l.velocity == 0.0 {
            f64::INFINITY
        } else {
            l.velocity
        };
        let (lower, upper) = if raw_kind == "continuous" || raw_kind == "planar" {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            if l.lower.is_nan() || l.upper.is_nan() {
                return Err(K::NonFinite {
                    element: el(),
                    what: "lower/upper".into(),
                });
            }
            if l.lower > l.upper {
                return Err(K::InvalidLimits {
                    joint: j.name.clone(),
                    lower: l.lower,
                    upper: l.upper,
                });
            }
            (l.lower, l.upper)
        };
        Ok(JointLimits {
            lower,
            upper,
            velocity,
            effort: l.effort,
        })
    }
}

#[derive(Clone, Copy)]
struct JointLimits {
    lower: f64,
    upper: f64,
    velocity: f64,
    effort: f64,
}

impl JointLimits {
    fn free() -> Self {
        JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: 0.0,
        }
    }
}

fn build(
    robot: &urdf_rs::Robot,
    raw: &HashMap<String, RawJoint>,
    options: ModelOptions,
) -> Result<Model, K> {
    let (root, children) = validate_tree(robot)?;
    let link_index = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut b = Builder {
        robot,
        raw,
        children,
        link_index,
        joints: Vec::new(),
        bodies: Vec::new(),
        frames: Vec::new(),
        world_mass: 0.0,
        nq: 0,
        nv: 0,
        warnings: Vec::new(),
    };
    let root_link = &robot.links[root];
    let root_inertia = link_inertia(root_link, &mut b.warnings)?;
    let root_body = b.add_floating_base(options.floating_base, root_link, root_inertia);
    if let Some(rb) = root_body {
        b.frames.push(Frame {
            name: root_link.name.clone(),
            body: Some(rb),
            placement: SE3::identity(),
            kind: FrameKind::Body,
        });
    }
    b.visit_tree(root, root_body)?;
    let mut names = std::collections::HashSet::new();
    if let Some(j) = b.joints.iter().find(|j| !names.insert(j.name.as_str())) {
        return Err(K::DuplicateJoint(j.name.clone()));
    }
    let mut warnings = std::mem::take(&mut b.warnings);
    let mut model = Model::assemble(
        robot.name.clone(),
        b.joints,
        b.bodies,
        b.frames,
        root_link.name.clone(),
        b.world_mass,
    );
    if !model.total_mass().is_finite() {
        return Err(K::NonFinite {
            element: format!("<robot name=\"{}\">", model.name),
            what: "the total mass (overflows)".into(),
        });
    }
    // The mass each joint moves, children before parents (bodies are in depth-first order).
    let mut moved: Vec<f64> = model.bodies.iter().map(|b| b.inertia.mass).collect();
    for i in (0..model.nbodies()).rev() {
        if let Some(p) = model.joints[i].parent {
            moved[p] += moved[i];
        }
    }
    for (j, m) in model.joints.iter().zip(&moved) {
        if *m <= 0.0 {
            warnings.push(ModelWarning::MasslessSubtree(j.name.clone()));
        }
    }
    model.mimics = mimics(
        &model,
        robot,
        raw,
        options.independent_mimics,
        &mut warnings,
    );
    if !options.independent_mimics {
        crate::mimic::fold(&mut model, &mut warnings);
    }
    model.warnings = warnings;
    log::debug!(
        "loaded {}: {} bodies, nq = {}, nv = {}, planar = {}",
        model.name,
        model.nbodies(),
        model.nq,
        model.nv,
        model.is_planar()
    );
    Ok(model)
}

/// The `<mimic>` joints that follow a one-degree-of-freedom joint of the robot; the others
/// (following a fixed joint, say, in a reduced model) are ignored with a warning, and those of
/// fixed joints without one (they stay fixed).
fn mimics(
    model: &Model,
    robot: &urdf_rs::Robot,
    raw: &HashMap<String, RawJoint>,
    independent: bool,
    warnings: &mut Vec<ModelWarning>,
) -> Vec<Mimic> {
    let mut out = Vec::new();
    for j in &robot.joints {
        let Some(m) = raw.get(&j.name).and_then(|r| r.mimic.as_ref()) else {
            continue;
        };
        let one_dof = |name: &str| {
            model
                .joint_index(name)
                .filter(|&i| model.joints[i].nv() == 1)
        };
        if one_dof(&j.name).is_none() && raw.get(&j.name).is_some_and(|r| r.kind == "fixed") {
            continue; // a fixed joint stays fixed, whatever it follows
        }
        let why = if m.master == j.name {
            Some("a joint cannot follow itself")
        } else if !robot.joints.iter().any(|k| k.name == m.master) {
            Some("the robot has no such joint")
        } else if one_dof(&j.name).is_none() {
            Some("this joint is fixed, or not a one-degree-of-freedom joint")
        } else if one_dof(&m.master).is_none() {
            Some("the joint it follows is fixed, or not a one-degree-of-freedom joint")
        } else {
            None
        };
        let (Some(joint), Some(master), None) = (one_dof(&j.name), one_dof(&m.master), why) else {
            warnings.push(ModelWarning::MimicIgnored {
                joint: j.name.clone(),
                master: m.master.clone(),
                why: why.unwrap_or_default(),
            });
            continue;
        };
        if independent {
            warnings.push(ModelWarning::MimicIndependent {
                joint: j.name.clone(),
                master: m.master.clone(),
                multiplier: m.multiplier,
                offset: m.offset,
            });
        }
        out.push(Mimic {
            joint,
            master,
            multiplier: m.multiplier,
            offset: m.offset,
        });
    }
    out
}
