//! Every kind of bad URDF gives a typed error that names the element or the file; none panics.

use sturdy_model::{
    load_urdf_file, load_urdf_str, ModelErrorKind as K, ModelOptions, ModelWarning as W,
};

const LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{LINK}</link>")
}

fn joint(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!("<robot name=\"r\">{body}</robot>")
}

fn load(xml: &str) -> sturdy_model::ModelError {
    load_urdf_str(xml, ModelOptions::default()).expect_err("must be rejected")
}

#[test]
fn a_valid_two_link_robot_loads() {
    let xml = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("j", "a", "b")
    ));
    let model = load_urdf_str(&xml, ModelOptions::default()).unwrap();
    assert_eq!(model.nv, 1);
}

#[test]
fn cycle() {
    let xml = robot(&format!(
        "{}{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("ab", "a", "b"),
        joint("bc", "b", "c"),
        joint("cb", "c", "b")
    ));
    // b has two parents here; a cycle with one parent each needs a closed loop without root:
    let e = load(&xml);
    assert!(
        matches!(e.kind, K::MultipleParents { ref link, .. } if link == "b"),
        "{e}"
    );
    let xml = robot(&format!(
        "{}{}{}{}{}{}{}",
        link("root"),
        link("b"),
        link("c"),
        link("d"),
        joint("bc", "b", "c"),
        joint("cd", "c", "d"),
        joint("db", "d", "b")
    ));
    let e = load(&xml);
    match &e.kind {
        K::Cycle { links } => {
            assert_eq!(links.len(), 3);
            assert!(links.iter().all(|l| ["b", "c", "d"].contains(&l.as_str())));
        }
        other => panic!("expected a cycle, got {other}"),
    }
    assert!(e.to_string().contains("cycle"), "{e}");
}

#[test]
fn two_roots() {
    let xml = robot(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("ab", "a", "b")
    ));
    let e = load(&xml);
    assert!(
        matches!(&e.kind, K::MultipleRoots { roots } if roots == &["a", "c"]),
        "{e}"
    );
}

#[test]
fn missing_parent_link() {
    let xml = robot(&format!("{}{}", link("b"), joint("j", "ghost", "b")));
    let e = load(&xml);
    assert!(
        matches!(&e.kind, K::MissingLink { joint, link, role: "parent" } if joint == "j" && link == "ghost"),
        "{e}"
    );
    assert!(e.to_string().contains("\"ghost\""), "{e}");
}

#[test]
fn negative_mass() {
    let xml = robot(&format!(
        r#"{}<link name="b"><inertial><mass value="-2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>{}"#,
        link("a"),
        joint("j", "a", "b")
    ));
    let e = load(&xml);
    assert!(
        matches!(&e.kind, K::NegativeMass { link, mass } if link == "b" && *mass == -2.0),
        "{e}"
    );
}

/// `robot` with link `b` given this `<inertial>` body, under a revolute joint.
fn with_inertial(inertial: &str) -> String {
    robot(&format!(
        r#"{}<link name="b"><inertial>{inertial}</inertial></link>{}"#,
        link("a"),
        joint("j", "a", "b")
    ))
}

fn strict() -> ModelOptions {
    ModelOptions {
        strict: true,
        ..Default::default()
    }
}

#[test]
fn impossible_tensors_load_with_a_warning_per_link_and_are_refused_when_strict() {
    let indefinite =
        r#"<mass value="1"/><inertia ixx="0.1" ixy="0.2" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>"#;
    let triangle =
        r#"<mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5"/>"#;
    let xml = with_inertial(indefinite);
    let model = load_urdf_str(&xml, ModelOptions::default()).unwrap();
    assert!(
        matches!(&model.warnings[..], [W::InertiaIndefinite { link, .. }] if link == "b"),
        "{:?}",
        model.warnings
    );
    let model = load_urdf_str(&with_inertial(triangle), ModelOptions::default()).unwrap();
    assert!(
        matches!(&model.warnings[..], [W::InertiaTriangleInequality { link, .. }] if link == "b"),
        "{:?}",
        model.warnings
    );
    // Two offending links: both named, in one error.
    let both = robot(&format!(
        r#"<link name="a"><inertial>{indefinite}</inertial></link><link name="b"><inertial>{triangle}</inertial></link>{}"#,
        joint("j", "a", "b")
    ));
    let loaded = load_urdf_str(&both, ModelOptions::default()).unwrap();
    assert_eq!(loaded.warnings.len(), 2);
    let e = load_urdf_str(&both, strict()).expect_err("strict");
    let text = e.to_string();
    assert!(matches!(&e.kind, K::Strict(w) if w.len() == 2), "{e}");
    assert!(
        text.contains("\"a\"") && text.contains("\"b\"") && text.contains("triangle"),
        "{text}"
    );
}

#[test]
fn point_masses_and_rounding_level_tensors_load_without_warning() {
    // A point mass off the joint axis (Kelly's cart-pole pole) and a thin rod.
    let point = r#"<origin xyz="0 0 -1"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#;
    let model = load_urdf_str(&with_inertial(point), strict()).unwrap();
    assert!((model.total_mass() - 2.0).abs() < 1e-12);
    let rod = r#"<mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0"/>"#;
    load_urdf_str(&with_inertial(rod), strict()).unwrap();
    // Exported meshes' tensors: eigenvalues of ±4e-22 beside 3e-6 are rounding.
    let rounding = r#"<mass value="1e-3"/><inertia ixx="1e-6" ixy="4e-22" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>"#;
    assert!(load_urdf_str(&with_inertial(rounding), strict()).is_ok());
}

#[test]
fn unknown_joint_type() {
    let xml = robot(&format!(
        r#"{}{}<joint name="j" type="ball"><parent link="a"/><child link="b"/></joint>"#,
        link("a"),
        link("b")
    ));
    let e = load(&xml);
    assert!(
        matches!(&e.kind, K::UnknownJointType { joint, found } if joint == "j" && found == "ball"),
        "{e}"
    );
}

#[test]
fn a_joint_without_effort_limit_is_passive_with_a_warning() {
    let xml = robot(&format!(
        r#"{}{}<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1"/></joint>"#,
        link("a"),
        link("b")
    ));
    let model = load_urdf_str(&xml, ModelOptions::default()).unwrap();
    assert!(!model.joints[0].actuated);
    assert!(matches!(&model.warnings[..], [W::NoEffortLimit(j)] if j == "j"));
    assert!(matches!(
        load_urdf_str(&xml, strict()).unwrap_err().kind,
        K::Strict(_)
    ));
    // effort="0" is the explicit way to say "passive".
    let xml = xml.replace("velocity=\"1\"", "effort=\"0\" velocity=\"1\"");
    let model = load_urdf_str(&xml, ModelOptions::default()).unwrap();
    assert!(!model.joints[0].actuated);
}

#[test]
fn truncated_xml() {
    let full = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("j", "a", "b")
    ));
    let cut = &full[..full.len() / 2];
    let e = load(cut);
    assert!(matches!(e.kind, K::Xml { .. }), "{e}");
    assert!(e.to_string().contains("malformed XML"), "{e}");
}

#[test]
fn a_path_that_does_not_exist_is_named() {
    let e =
        load_urdf_file("/no/such/robot.urdf", ModelOptions::default()).expect_err("missing file");
    assert!(matches!(e.kind, K::Io(_)), "{e}");
    assert!(e.to_string().starts_with("/no/such/robot.urdf: "), "{e}");
}

#[test]
fn errors_from_a_file_name_the_file() {
    let dir = std::env::temp_dir().join(format!("sturdy-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("two_roots.urdf");
    std::fs::write(&path, robot(&format!("{}{}", link("a"), link("b")))).unwrap();
    let e = load_urdf_file(&path, ModelOptions::default()).expect_err("two roots");
    assert_eq!(e.path.as_deref(), Some(path.as_path()));
    assert!(
        e.to_string()
            .contains("two_roots.urdf: the kinematic tree must have exactly one root"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn more_bad_values() {
    let dup = robot(&format!("{}{}", link("a"), link("a")));
    assert!(matches!(load(&dup).kind, K::DuplicateLink(ref l) if l == "a"));
    let nan = robot(&format!(
        r#"{}<link name="b"><inertial><mass value="nan"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>{}"#,
        link("a"),
        joint("j", "a", "b")
    ));
    let e = load(&nan);
    assert!(matches!(e.kind, K::NonFinite { .. } | K::Urdf(_)), "{e}");
    let zero_axis = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("j", "a", "b").replace("0 1 0", "0 0 0")
    ));
    assert!(matches!(load(&zero_axis).kind, K::ZeroAxis(ref j) if j == "j"));
    let limits = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("j", "a", "b").replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"")
    ));
    assert!(matches!(load(&limits).kind, K::InvalidLimits { .. }));
    let massless = robot(&format!(
        "{}<link name=\"b\"/>{}",
        link("a"),
        joint("j", "a", "b")
    ));
    let model = load_urdf_str(&massless, ModelOptions::default()).unwrap();
    assert!(matches!(&model.warnings[..], [W::MasslessSubtree(j)] if j == "j"));
    assert!(matches!(
        load_urdf_str(&massless, strict()).unwrap_err().kind,
        K::Strict(_)
    ));
    let not_robot = "<model name=\"x\"></model>";
    assert!(matches!(load(not_robot).kind, K::Urdf(_)));
    assert!(matches!(
        load("<robot name=\"empty\"></robot>").kind,
        K::NoLinks | K::Urdf(_)
    ));
}

#[test]
fn comments_with_double_dashes_are_read_as_urdfdom_reads_them() {
    let xml = robot(&format!(
        "<!-- links -- and joints --->{}{}<!--{}-->{}",
        link("a"),
        link("b"),
        link("c"),
        joint("j", "a", "b")
    ));
    let model = load_urdf_str(&xml, strict()).unwrap();
    assert_eq!(
        model.frames.len(),
        2,
        "the commented-out link c is not read"
    );
}

#[test]
fn xacro_leftovers_say_to_run_xacro() {
    let two = format!("{}{}{}", link("a"), link("b"), joint("j", "a", "b"));
    let element = format!(
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="l" value="1"/>{two}</robot>"#
    );
    let substitution = robot(&two).replace("0 1 0", "0 ${y} 0");
    for xml in [element, substitution] {
        let e = load(&xml);
        assert!(matches!(e.kind, K::Xacro(_)), "{e}");
        assert!(e.to_string().contains("expand the file first"), "{e}");
    }
}

#[test]
fn mimic_joints_load_as_dependent_coordinates_or_independent_ones_with_a_warning() {
    let xml = robot(&format!(
        r#"{}{}{}{}<joint name="k" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/><mimic joint="j" multiplier="-2" offset="0.5"/></joint>"#,
        link("a"),
        link("b"),
        link("c"),
        joint("j", "a", "b")
    ));
    // Dependent (Pinocchio's mimic joints): k has no coordinate, q_k = −2 q_j + 0.5.
    let model = load_urdf_str(&xml, ModelOptions::default()).unwrap();
    assert_eq!((model.nq, model.nv), (1, 1));
    assert_eq!(model.mimics.len(), 1);
    let m = model.mimics[0];
    assert_eq!(
        (m.joint, m.master, m.multiplier, m.offset),
        (1, 0, -2.0, 0.5)
    );
    let follows = model.joints[1].follows.expect("k follows j");
    assert_eq!(
        (follows.joint, follows.multiplier, follows.offset),
        (0, -2.0, 0.5)
    );
    assert_eq!(
        (
            model.joints[1].idx_q,
            model.joints[1].idx_v,
            model.joints[1].idx_s
        ),
        (0, 0, 1)
    );
    assert_eq!(model.configuration_names(), vec!["j".to_string()]);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert!(load_urdf_str(&xml, strict()).is_ok());
    // Independent (Pinocchio's default model): a coordinate each, with a warning; strict refuses.
    let independent = ModelOptions {
        independent_mimics: true,
        ..Default::default()
    };
    let model = load_urdf_str(&xml, independent).unwrap();
    assert_eq!(model.nv, 2);
    assert!(matches!(&model.warnings[..], [W::MimicIndependent { joint, .. }] if joint == "k"));
    let e = load_urdf_str(
        &xml,
        ModelOptions {
            strict: true,
            ..independent
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("independent"), "{e}");
    // One that names a joint the robot does not have: ignored, said so; refused when strict.
    let ghost = xml.replace(r#"<mimic joint="j""#, r#"<mimic joint="ghost""#);
    let model = load_urdf_str(&ghost, ModelOptions::default()).unwrap();
    assert!(model.mimics.is_empty());
    assert!(
        matches!(&model.warnings[..], [W::MimicIgnored { master, .. }] if master == "ghost"),
        "{:?}",
        model.warnings
    );
    let e = load_urdf_str(&ghost, strict()).unwrap_err();
    assert!(e.to_string().contains("no such joint"), "{e}");
    let nan = xml.replace("multiplier=\"-2\"", "multiplier=\"nan\"");
    assert!(matches!(load(&nan).kind, K::NonFinite { .. }));
}

/// A chain of `n` revolute links.
fn chain(n: usize) -> String {
    let mut body = link("l0");
    for i in 1..n {
        body += &link(&format!("l{i}"));
        body += &joint(&format!("j{i}"), &format!("l{}", i - 1), &format!("l{i}"));
    }
    robot(&body)
}

#[test]
fn a_ten_thousand_link_chain_loads_on_the_default_stack() {
    // On a thread with 2 MiB of stack (the default of Rust threads): recursion per link
    // would overflow it.
    let xml = chain(10_000);
    let model = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || load_urdf_str(&xml, ModelOptions::default()))
        .unwrap()
        .join()
        .expect("no stack overflow")
        .unwrap();
    assert_eq!(model.nv, 9_999);
    assert_eq!(model.subtree_end[0], 9_999);
}

#[test]
fn deep_nesting_is_refused_before_parsing() {
    let deep = format!(
        "<robot name=\"r\">{}{}{}</robot>",
        link("a"),
        "<x>".repeat(20_000),
        "</x>".repeat(20_000)
    );
    let e = load(&deep);
    assert!(e.to_string().contains("nested more than 256 deep"), "{e}");
}

#[test]
fn overflowing_numbers_are_refused_or_read_scale_free() {
    // A huge axis is a direction, not an overflow to a zero axis.
    let axis = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("j", "a", "b").replace("0 1 0", "1e300 1e300 0")
    ));
    let model = load_urdf_str(&axis, ModelOptions::default()).unwrap();
    let u = model.joints[0].kind.axis().unwrap().unit();
    assert!((u.0[0] - 0.5f64.sqrt()).abs() < 1e-15 && (u.0[1] - u.0[0]).abs() < 1e-15);
    // A huge inertia is checked as a tensor (here: a valid one), not lost to overflow.
    let huge = r#"<mass value="1"/><inertia ixx="1e155" ixy="0" ixz="0" iyy="1e155" iyz="0" izz="3e155"/>"#;
    let model = load_urdf_str(&with_inertial(huge), ModelOptions::default()).unwrap();
    assert!(matches!(
        &model.warnings[..],
        [W::InertiaTriangleInequality { .. }]
    ));
    // Masses whose sum overflows.
    let heavy = robot(&format!(
        r#"<link name="a"/>{}{}"#,
        r#"<link name="b"><inertial><mass value="1.7e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
        joint("j", "a", "b")
    ));
    let heavy = heavy.replace("</robot>", &format!(
        r#"<link name="c"><inertial><mass value="1.7e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>{}</robot>"#,
        joint("k", "b", "c")
    ));
    let e = load(&heavy);
    assert!(matches!(e.kind, K::NonFinite { .. }), "{e}");
    assert!(e.to_string().contains("overflows"), "{e}");
}

#[test]
fn empty_names_are_refused() {
    let xml = robot(&format!("{}{}{}", link("a"), link(""), joint("j", "a", "")));
    assert!(matches!(load(&xml).kind, K::EmptyName("link")));
    let xml = robot(&format!(
        "{}{}{}",
        link("a"),
        link("b"),
        joint("", "a", "b")
    ));
    assert!(matches!(load(&xml).kind, K::EmptyName("joint")));
}

#[test]
fn devices_folders_and_huge_files_are_refused_without_reading_them_whole() {
    if std::path::Path::new("/dev/zero").exists() {
        let e = load_urdf_file("/dev/zero", ModelOptions::default()).unwrap_err();
        assert!(matches!(e.kind, K::TooLarge { .. }), "{e}");
        assert!(
            e.to_string().starts_with("/dev/zero: larger than 64 MiB"),
            "{e}"
        );
    }
    let e = load_urdf_file(std::env::temp_dir(), ModelOptions::default()).unwrap_err();
    assert!(e.to_string().contains("a folder"), "{e}");
}
