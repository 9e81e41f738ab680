//! URDF: read into a tree of links and joints ([`parse`]), and turned into a
//! topology ([`to_topology`], [`convert`]).
//!
//! URDF (ROS's Unified Robot Description Format,
//! <http://wiki.ros.org/urdf/XML>) describes a tree of `<link>`s joined by
//! `<joint>`s. This reader takes what dynamics needs and ignores the rest
//! (visual and collision geometry, materials, transmissions, Gazebo tags):
//!
//! - per link its `<inertial>`: `<origin xyz rpy>` (the inertial frame in the
//!   link frame), `<mass value>`, `<inertia ixx ixy ixz iyy iyz izz>` (about
//!   the centre of mass, in the inertial frame);
//! - per joint its `type` (revolute, continuous, prismatic or fixed),
//!   `<parent link>`, `<child link>`, `<origin xyz rpy>` (the child's frame in
//!   the parent's at q = 0; rpy = roll about x, pitch about y, yaw about z,
//!   applied as R = R_z(yaw) R_y(pitch) R_x(roll)), `<axis xyz>` (default
//!   1 0 0, normalised) and `<limit lower upper effort velocity>`.
//!
//! What it refuses, each with the element and its line and column: a
//! `floating` or `planar` joint, a `<mimic>` (not an independent
//! coordinate), a zero axis, a number that does not parse or is not finite,
//! a joint naming a link that does not exist, a link with two parents, and
//! a tree with no root or more than one.

use std::collections::HashMap;

pub(crate) mod convert;
pub use convert::{convert, to_topology};

/// A place in the file: 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    /// The line, from 1.
    pub line: u32,
    /// The column, from 1.
    pub col: u32,
}

/// Why a URDF cannot be read.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{file}:{}:{}: {message}", at.line, at.col)]
pub struct UrdfError {
    /// The file, as given.
    pub file: String,
    /// Where.
    pub at: Position,
    /// What is wrong, and how to mend it.
    pub message: String,
}

/// A joint's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A hinge about the axis, within its limits.
    Revolute,
    /// A hinge about the axis without limits.
    Continuous,
    /// A slider along the axis.
    Prismatic,
    /// No motion: merged into its parent at generation time.
    Fixed,
}

/// A placement: translation and roll–pitch–yaw.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Origin {
    /// xyz \[m\].
    pub xyz: [f64; 3],
    /// rpy \[rad\].
    pub rpy: [f64; 3],
}

/// A link's mass properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// The inertial frame in the link frame.
    pub origin: Origin,
    /// The mass \[kg\].
    pub mass: f64,
    /// ixx, ixy, ixz, iyy, iyz, izz \[kg·m²\], about the CoM in the inertial frame.
    pub inertia: [f64; 6],
}

/// A link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// Its mass properties (none: massless).
    pub inertial: Option<Inertial>,
    /// Where it is in the file.
    pub at: Position,
}

/// A joint's limits.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limit {
    /// The lower position limit \[rad or m\].
    pub lower: f64,
    /// The upper position limit.
    pub upper: f64,
    /// The largest effort \[N·m or N\].
    pub effort: f64,
    /// The largest speed \[rad/s or m/s\].
    pub velocity: f64,
}

/// A joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// The parent link's index in [`Robot::links`].
    pub parent: usize,
    /// The child link's index.
    pub child: usize,
    /// The child's frame in the parent's at q = 0.
    pub origin: Origin,
    /// The unit axis, in the child's (= the joint's) frame.
    pub axis: [f64; 3],
    /// The limits, if given.
    pub limit: Option<Limit>,
    /// Where it is in the file.
    pub at: Position,
}

/// A robot: its links and joints, the tree checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// The links, in the file's order.
    pub links: Vec<Link>,
    /// The joints, in the file's order.
    pub joints: Vec<Joint>,
    /// The root link's index (the one no joint has as its child).
    pub root: usize,
}

/// Reads the URDF `text` (from `file`, for messages).
pub fn parse(text: &str, file: &str) -> Result<Robot, UrdfError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        UrdfError { file: file.into(), at: Position { line: p.row, col: p.col }, message: format!("not well-formed XML: {e}") }
    })?;
    let r = Reader { doc: &doc, file };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(r.error(robot, format!("the root element is <{}>, not <robot>: is this a URDF?", robot.tag_name().name())));
    }
    let name = robot.attribute("name").unwrap_or("").to_owned();
    let mut links = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    for l in robot.children().filter(|n| n.has_tag_name("link")) {
        let name = r.required(l, "name")?.to_owned();
        if index.insert(name.clone(), links.len()).is_some() {
            return Err(r.error(l, format!("the link `{name}` is defined twice: give each link one <link>")));
        }
        let inertial = match l.children().find(|n| n.has_tag_name("inertial")) {
            None => None,
            Some(i) => Some(r.inertial(i)?),
        };
        links.push(Link { name, inertial, at: r.position(l) });
    }
    let mut joints = Vec::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    for j in robot.children().filter(|n| n.has_tag_name("joint")) {
        let name = r.required(j, "name")?.to_owned();
        let kind = match r.required(j, "type")? {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            other @ ("floating" | "planar") => {
                return Err(r.error(j, format!("the joint `{name}` is {other}, which model-gen does not support: give the base as a chain of prismatic and revolute joints, or fix it")));
            }
            other => {
                return Err(
                    r.error(j, format!("the joint `{name}` has the unknown type `{other}` (revolute, continuous, prismatic or fixed)"))
                );
            }
        };
        if let Some(m) = j.children().find(|n| n.has_tag_name("mimic")) {
            return Err(r.error(
                m,
                format!("the joint `{name}` mimics `{}`, which model-gen does not support (a mimic joint is not an independent coordinate): make it fixed or a joint of its own", m.attribute("joint").unwrap_or("?")),
            ));
        }
        let link = |tag: &str| -> Result<usize, UrdfError> {
            let e = j.children().find(|n| n.has_tag_name(tag)).ok_or_else(|| r.error(j, format!("the joint `{name}` has no <{tag}>")))?;
            let l = r.required(e, "link")?;
            index.get(l).copied().ok_or_else(|| r.error(e, format!("the joint `{name}` names the {tag} link `{l}`, which is not defined")))
        };
        let (parent, child) = (link("parent")?, link("child")?);
        if let Some(p) = parent_of[child] {
            return Err(r.error(
                j,
                format!(
                    "the link `{}` is the child of `{}` and of `{name}`: a URDF is a tree, each link has one parent joint",
                    links[child].name,
                    joints.iter().find(|x: &&Joint| x.child == child && x.parent == p).map_or("?", |x| x.name.as_str())
                ),
            ));
        }
        parent_of[child] = Some(parent);
        let origin = match j.children().find(|n| n.has_tag_name("origin")) {
            None => Origin::default(),
            Some(o) => r.origin(o)?,
        };
        let axis = match j.children().find(|n| n.has_tag_name("axis")) {
            None => [1.0, 0.0, 0.0],
            Some(a) => {
                let v = r.numbers::<3>(a, "xyz", Some([1.0, 0.0, 0.0]))?;
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if kind == JointKind::Fixed {
                    // A fixed joint's axis is never used (some URDFs write 0 0 0 there).
                    v
                } else if n > 0.0 {
                    [v[0] / n, v[1] / n, v[2] / n]
                } else {
                    return Err(r.error(a, format!("the joint `{name}` has the axis 0 0 0: give a direction")));
                }
            }
        };
        let limit = match j.children().find(|n| n.has_tag_name("limit")) {
            None => None,
            Some(l) => Some(Limit {
                lower: r.number(l, "lower", Some(0.0))?,
                upper: r.number(l, "upper", Some(0.0))?,
                effort: r.number(l, "effort", Some(0.0))?,
                velocity: r.number(l, "velocity", Some(0.0))?,
            }),
        };
        joints.push(Joint { name, kind, parent, child, origin, axis, limit, at: r.position(j) });
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&k| parent_of[k].is_none()).collect();
    let root = match roots[..] {
        [one] => one,
        [] => return Err(r.error(robot, "every link is some joint's child: the joints make a loop, and a URDF is a tree".into())),
        _ => {
            let names: Vec<String> = roots.iter().map(|&k| format!("`{}`", links[k].name)).collect();
            return Err(r.error(
                robot,
                format!("the links {} have no parent: a URDF has one root; join the others with a joint", names.join(", ")),
            ));
        }
    };
    Ok(Robot { name, links, joints, root })
}

/// The document and its file name, for positions and messages.
struct Reader<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
    file: &'a str,
}

impl Reader<'_, '_> {
    fn position(&self, n: roxmltree::Node) -> Position {
        let p = self.doc.text_pos_at(n.range().start);
        Position { line: p.row, col: p.col }
    }

    fn error(&self, n: roxmltree::Node, message: String) -> UrdfError {
        UrdfError { file: self.file.into(), at: self.position(n), message }
    }

    fn required<'n>(&self, n: roxmltree::Node<'n, '_>, attribute: &str) -> Result<&'n str, UrdfError> {
        n.attribute(attribute).ok_or_else(|| self.error(n, format!("<{}> has no `{attribute}`", n.tag_name().name())))
    }

    /// The attribute as a finite number (`default` if absent; required without one).
    fn number(&self, n: roxmltree::Node, attribute: &str, default: Option<f64>) -> Result<f64, UrdfError> {
        Ok(self.numbers::<1>(n, attribute, default.map(|d| [d]))?[0])
    }

    /// The attribute as `N` space-separated finite numbers.
    fn numbers<const N: usize>(&self, n: roxmltree::Node, attribute: &str, default: Option<[f64; N]>) -> Result<[f64; N], UrdfError> {
        let Some(text) = n.attribute(attribute) else {
            return default.ok_or_else(|| self.error(n, format!("<{}> has no `{attribute}`", n.tag_name().name())));
        };
        let values: Vec<&str> = text.split_whitespace().collect();
        if values.len() != N {
            return Err(self.error(n, format!("`{attribute}` of <{}> is `{text}`: give {N} numbers", n.tag_name().name())));
        }
        let mut out = [0.0; N];
        for (o, v) in out.iter_mut().zip(&values) {
            *o = v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                self.error(n, format!("`{attribute}` of <{}> holds `{v}`, which is not a finite number", n.tag_name().name()))
            })?;
        }
        Ok(out)
    }

    fn origin(&self, o: roxmltree::Node) -> Result<Origin, UrdfError> {
        Ok(Origin { xyz: self.numbers(o, "xyz", Some([0.0; 3]))?, rpy: self.numbers(o, "rpy", Some([0.0; 3]))? })
    }

    fn inertial(&self, i: roxmltree::Node) -> Result<Inertial, UrdfError> {
        let origin = match i.children().find(|n| n.has_tag_name("origin")) {
            None => Origin::default(),
            Some(o) => self.origin(o)?,
        };
        let mass_node = i.children().find(|n| n.has_tag_name("mass")).ok_or_else(|| self.error(i, "<inertial> has no <mass>".into()))?;
        let mass = self.number(mass_node, "value", None)?;
        if mass < 0.0 {
            return Err(self.error(mass_node, format!("the mass is {mass}: a mass cannot be negative")));
        }
        let inertia = match i.children().find(|n| n.has_tag_name("inertia")) {
            None => [0.0; 6],
            Some(t) => {
                let mut v = [0.0; 6];
                for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].into_iter().enumerate() {
                    v[k] = self.number(t, name, Some(0.0))?;
                }
                v
            }
        };
        Ok(Inertial { origin, mass, inertia })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LINK: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="lower"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 2 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="lower"/>
  </joint>
</robot>"#;

    #[test]
    fn a_two_link_robot_reads() {
        let r = parse(TWO_LINK, "two.urdf").unwrap();
        assert_eq!((r.name.as_str(), r.links.len(), r.joints.len(), r.root), ("two", 3, 2, 0));
        let s = &r.joints[0];
        assert_eq!((s.kind, s.parent, s.child, s.axis), (JointKind::Revolute, 0, 1, [0.0, 1.0, 0.0]));
        assert_eq!(s.origin.xyz, [0.0, 0.0, 1.0]);
        assert_eq!(s.limit, Some(Limit { lower: -1.0, upper: 1.0, effort: 10.0, velocity: 2.0 }));
        assert_eq!(r.joints[1].axis, [1.0, 0.0, 0.0], "the default axis");
        let i = r.links[1].inertial.unwrap();
        assert_eq!((i.mass, i.origin.xyz, i.inertia[5]), (2.0, [0.0, 0.0, 0.2], 0.01));
        assert_eq!(s.at, Position { line: 12, col: 3 });
    }

    #[test]
    fn what_is_not_supported_is_named_with_its_line() {
        for (from, to, says) in [
            (r#"type="continuous""#, r#"type="floating""#, "two.urdf:18:3: the joint `elbow` is floating"),
            (r#"<parent link="upper"/>"#, r#"<parent link="upper"/><mimic joint="shoulder"/>"#, "the joint `elbow` mimics `shoulder`"),
            (r#"<axis xyz="0 2 0"/>"#, r#"<axis xyz="0 0 0"/>"#, "has the axis 0 0 0"),
            (r#"<mass value="2.0"/>"#, r#"<mass value="heavy"/>"#, "two.urdf:7:7: `value` of <mass> holds `heavy`"),
            (r#"<child link="lower"/>"#, r#"<child link="lowr"/>"#, "the child link `lowr`, which is not defined"),
            (r#"<child link="lower"/>"#, r#"<child link="upper"/>"#, "the link `upper` is the child of `shoulder` and of `elbow`"),
            (r#"<link name="lower"/>"#, r#"<link name="lower"/><link name="spare"/>"#, "the links `base`, `spare` have no parent"),
            (r#"rpy="0 0 1.5707963267948966""#, r#"rpy="0 0""#, "give 3 numbers"),
        ] {
            assert!(TWO_LINK.contains(from), "{from}");
            let e = parse(&TWO_LINK.replacen(from, to, 1), "two.urdf").unwrap_err().to_string();
            assert!(e.contains(says), "{to}: {e}");
        }
        let e = parse("<robot><link name='a'></robot>", "bad.urdf").unwrap_err().to_string();
        assert!(e.starts_with("bad.urdf:1:") && e.contains("not well-formed XML"), "{e}");
    }

    /// Every URDF of the Pinocchio fixtures (example-robot-data 6.0, mimic
    /// joints fixed) reads, with one coordinate per joint Pinocchio counted.
    #[test]
    fn every_fixture_urdf_reads() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pinocchio");
        let index = std::fs::read_to_string(dir.join("index.json")).unwrap();
        let mut read = 0;
        for entry in std::fs::read_dir(dir.join("urdf")).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            let robot = parse(&text, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
            let moving = robot.joints.iter().filter(|j| j.kind != JointKind::Fixed).count();
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            let want = format!("\"fixture\": \"{stem}.json\",\n   \"coordinates\": {moving}");
            assert!(index.contains(&want), "{stem}: {moving} moving joints, not as index.json says");
            read += 1;
        }
        assert!(read >= 60, "{read} URDFs");
    }
}
