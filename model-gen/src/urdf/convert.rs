//! A URDF as a topology file: what [`Topology::parse`] reads when it is
//! given a URDF, and what `model-gen robot.urdf --topology` prints.
//!
//! The robot's base (the root link) is fixed to the ground, as Pinocchio's
//! `buildModelFromUrdf` without a root joint. Every other link is a body
//! whose parent is its joint's parent link:
//!
//! - `joint` = the joint's `<origin xyz>`, the parameters `<joint>_x`,
//!   `<joint>_y`, `<joint>_z`; `orientation` = its `<origin rpy>` (numbers);
//! - a revolute or continuous joint is a rotation about its `<axis>`, a
//!   prismatic one a translation along it, a fixed one neither (the link is
//!   welded to its parent);
//! - `com` = the `<inertial><origin xyz>`, the parameters `<link>_com_x`, …;
//!   `mass` = `<link>_mass`; `inertia` = `<link>_ixx`, …, in the inertial
//!   frame turned by the `<inertial><origin rpy>` (numbers). A link without
//!   `<inertial>` is a massless frame.
//!
//! So every length and mass of the URDF is a named parameter whose default is
//! the URDF's value, changeable at run time through the generated `Model`
//! (a zero stays the number 0: the structure of the robot, which the kernels
//! fold away);
//! the orientations and axes, which fix the structure of the kernels, are
//! numbers. Gravity is (0, 0, −g) with the parameter `g` = 9.81 m/s² (a URDF
//! has none; Pinocchio's default). The coordinates are the moving joints in
//! Pinocchio's order: depth-first from the root, the child joints of a link
//! in the byte order of their names (urdfdom, which Pinocchio reads URDF
//! with, keeps its joints in a `std::map`). Their limits (`<limit>`; a
//! continuous joint has no position limits) become the generated
//! `POSITION_LIMITS`, `EFFORT_LIMITS` and `VELOCITY_LIMITS`.
//!
//! Names: a URDF name need not be a Rust identifier. Each joint and link gets
//! an identifier (lower case, any other character `_`, made unique by a
//! suffix) for the generated index constants and parameters, and keeps its
//! URDF name as its `label`, which the generated `COORDINATES` and `BODIES`
//! and `model-gen eval` give.

use std::collections::HashSet;
use std::fmt::Write as _;

use super::{JointKind, Robot, parse};
use crate::error::Error;
use crate::topology::{Topology, fnv1a64};

/// Reads a URDF and turns it into a validated topology. `file` names it in
/// messages and in the generated header.
pub fn to_topology(file: &str, text: &str) -> Result<Topology, Error> {
    let robot = parse(text, file)?;
    let source = convert(&robot);
    match Topology::parse_toml(file, &source) {
        Ok(t) => Ok(Topology { source_hash: fnv1a64(text.as_bytes()), ..t }),
        Err(e) => Err(Error::Config(format!(
            "internal error: the topology made from `{file}` does not validate; please report it with the URDF\n{e}\n--- the topology ---\n{source}"
        ))),
    }
}

/// The topology file of a robot, as TOML text (see the module docs).
pub fn convert(robot: &Robot) -> String {
    let mut names = Names::default();
    let model = names.unique(&identifier(&robot.name, "robot"));
    let link_ids: Vec<String> = robot.links.iter().map(|l| names.unique_body(&identifier(&l.name, "link"))).collect();
    let order = depth_first(robot);
    let joint_ids: Vec<String> = robot.joints.iter().map(|j| names.unique(&identifier(&j.name, "joint"))).collect();

    let mut out = String::new();
    let _ = writeln!(out, "# Made by model-gen from the URDF robot `{}`; see model_gen::urdf.", robot.name);
    let _ = writeln!(out, "name = {}", quote(&model));
    let _ = writeln!(out, "doc = {}", quote(&format!("The URDF robot `{}`, its base fixed.", robot.name)));
    out.push_str("coordinates = [\n");
    for &j in &order {
        let joint = &robot.joints[j];
        if joint.kind == JointKind::Fixed {
            continue;
        }
        let kind = match joint.kind {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            _ => "prismatic",
        };
        let _ = write!(out, "    {{ name = {}{}, doc = \"{kind} joint\"", quote(&joint_ids[j]), label(&joint_ids[j], &joint.name));
        if let Some(l) = joint.limit {
            if joint.kind != JointKind::Continuous && l.lower <= l.upper && !(l.lower == 0.0 && l.upper == 0.0) {
                let _ = write!(out, ", lower = {}, upper = {}", num(l.lower), num(l.upper));
            }
            for (key, v) in [("effort", l.effort), ("velocity", l.velocity)] {
                if v > 0.0 {
                    let _ = write!(out, ", {key} = {}", num(v));
                }
            }
        }
        out.push_str(" },\n");
    }
    out.push_str("]\ngravity = [0, 0, \"-");
    let g = names.unique("g");
    out.push_str(&g);
    out.push_str("\"]\n\n[parameters]\n");
    let _ = writeln!(out, "{g} = {{ doc = \"gravity (a URDF has none; Pinocchio's default)\", unit = \"m/s^2\", default = 9.81 }}");
    let mut w = Writer { names, params: out, bodies: String::new() };
    let root = &robot.links[robot.root];
    w.link(
        robot,
        robot.root,
        &link_ids[robot.root],
        format!("doc = \"the base (the URDF's root link `{}`), fixed\"\nparent = \"ground\"\n", root.name),
    );
    for &j in &order {
        let joint = &robot.joints[j];
        let id = &joint_ids[j];
        let mut head = String::new();
        let _ = writeln!(head, "doc = {}", quote(&format!("after joint `{}`", joint.name)));
        let _ = writeln!(head, "parent = {}", quote(&link_ids[joint.parent]));
        let xyz: Vec<String> = (0..3)
            .map(|k| {
                w.param(format!("{id}_{}", XYZ[k]), format!("joint `{}` origin {} (URDF)", joint.name, XYZ[k]), "m", joint.origin.xyz[k])
            })
            .collect();
        let _ = writeln!(head, "joint = [{}]", list(&xyz));
        if joint.origin.rpy != [0.0; 3] {
            let _ = writeln!(head, "orientation = [{}]", joint.origin.rpy.map(num).join(", "));
        }
        let step = format!("[[[{}], {}]]", joint.axis.map(num).join(", "), quote(id));
        match joint.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let _ = writeln!(head, "rotations = {step}");
            }
            JointKind::Prismatic => {
                let _ = writeln!(head, "translations = {step}");
            }
            JointKind::Fixed => {}
        }
        w.link(robot, joint.child, &link_ids[joint.child], head);
    }
    let Writer { params: mut out, bodies, .. } = w;
    out.push_str(&bodies);
    out
}

const XYZ: [&str; 3] = ["x", "y", "z"];

/// The file as it is written: the parameters' table and the bodies after it.
struct Writer {
    names: Names,
    params: String,
    bodies: String,
}

impl Writer {
    /// Declares a parameter with its URDF value as the default; its unique
    /// name. A zero is no parameter but the number 0: a structural zero of
    /// the robot (an axis-aligned offset, a principal inertia frame), which
    /// the kernels then do not compute with.
    fn param(&mut self, name: String, doc: String, unit: &str, v: f64) -> String {
        if v == 0.0 {
            return "0".to_owned();
        }
        let name = self.names.unique(&name);
        let _ = writeln!(self.params, "{name} = {{ doc = {}, unit = \"{unit}\", default = {} }}", quote(&doc), num(v));
        name
    }

    /// The body of link `l`: `head` (its doc, parent and joint), then its mass properties.
    fn link(&mut self, robot: &Robot, l: usize, id: &str, head: String) {
        let link = &robot.links[l];
        let _ = writeln!(self.bodies, "\n[[bodies]]\nname = {}", quote(id));
        if link.name != id {
            let _ = writeln!(self.bodies, "label = {}", quote(&link.name));
        }
        self.bodies.push_str(&head);
        let Some(i) = &link.inertial else {
            self.bodies.push_str("com = [0, 0, 0]\nmass = 0\n");
            return;
        };
        let what = |q: &str| format!("{q} of link `{}` (URDF)", link.name);
        let com: Vec<String> = (0..3)
            .map(|k| self.param(format!("{id}_com_{}", XYZ[k]), what(&format!("centre of mass {}", XYZ[k])), "m", i.origin.xyz[k]))
            .collect();
        let mass = self.param(format!("{id}_mass"), what("mass"), "kg", i.mass);
        // URDF's order ixx, ixy, ixz, iyy, iyz, izz; the topology's xx, yy, zz, xy, xz, yz.
        let inertia: Vec<String> = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
            .iter()
            .zip(i.inertia)
            .map(|(key, v)| self.param(format!("{id}_{key}"), what(&format!("inertia {key} about the centre of mass")), "kg m^2", v))
            .collect();
        let b = &mut self.bodies;
        let _ = writeln!(b, "com = [{}]\nmass = {}", list(&com), quote(&mass));
        let [xx, xy, xz, yy, yz, zz] = [0, 1, 2, 3, 4, 5].map(|k| quote(&inertia[k]));
        let _ = write!(b, "inertia = {{ xx = {xx}, yy = {yy}, zz = {zz}, xy = {xy}, xz = {xz}, yz = {yz}");
        if i.origin.rpy != [0.0; 3] {
            let _ = write!(b, ", rpy = [{}]", i.origin.rpy.map(num).join(", "));
        }
        b.push_str(" }\n");
    }
}

/// The joints depth-first from the root, a link's child joints in the byte
/// order of their names (Pinocchio's order of the coordinates).
fn depth_first(robot: &Robot) -> Vec<usize> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        children[joint.parent].push(j);
    }
    for c in &mut children {
        c.sort_by(|&a, &b| robot.joints[a].name.as_bytes().cmp(robot.joints[b].name.as_bytes()));
    }
    let mut order = Vec::with_capacity(robot.joints.len());
    let mut stack: Vec<usize> = children[robot.root].iter().rev().copied().collect();
    while let Some(j) = stack.pop() {
        order.push(j);
        stack.extend(children[robot.joints[j].child].iter().rev());
    }
    order
}

/// The identifiers given so far: coordinates and parameters share one
/// namespace, bodies have their own.
#[derive(Default)]
struct Names {
    taken: HashSet<String>,
    bodies: HashSet<String>,
}

impl Names {
    fn unique(&mut self, base: &str) -> String {
        Self::take(&mut self.taken, base)
    }

    fn unique_body(&mut self, base: &str) -> String {
        Self::take(&mut self.bodies, base)
    }

    fn take(set: &mut HashSet<String>, base: &str) -> String {
        let mut name = base.to_owned();
        let mut k = 2;
        while set.contains(&name) || name == "ground" {
            name = format!("{base}_{k}");
            k += 1;
        }
        set.insert(name.clone());
        name
    }
}

/// A snake_case identifier for a URDF name: lower case, any character but a
/// letter, digit or `_` as `_`; prefixed by `kind` when it would start with a
/// digit, be empty, `_` alone or a Rust keyword.
fn identifier(name: &str, kind: &str) -> String {
    let mut id: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if id.is_empty() || id == "_" || id.starts_with(|c: char| c.is_ascii_digit()) || crate::topology::is_keyword(&id) {
        id = format!("{kind}_{id}");
    }
    id
}

/// A double-quoted string that TOML (a basic string) and JSON both read as `s`:
/// `"` and `\` escaped, and every control character (TOML's rule, which
/// covers JSON's U+0000–U+001F) as `\uXXXX`.
pub(crate) fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A number as TOML reads it back to the same f64 (Rust's shortest round-trip form).
fn num(v: f64) -> String {
    format!("{v:?}")
}

/// `, label = "…"` when the URDF name is not the identifier.
fn label(id: &str, name: &str) -> String {
    if id == name { String::new() } else { format!(", label = {}", quote(name)) }
}

fn list(names: &[String]) -> String {
    names.iter().map(|n| quote(n)).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::{identifier, to_topology};
    use crate::topology::{Direction, Motion};

    const TWO: &str = r#"<robot name="Two-Link">
  <link name="base"/>
  <link name="Upper Arm"><inertial><origin xyz="0 0 -0.2" rpy="0 0.1 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial></link>
  <link name="slide"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <link name="tool0"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="Upper Arm"/>
    <origin xyz="0 0 1" rpy="0 0 1.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="2" effort="50" velocity="3"/></joint>
  <joint name="b_slide" type="prismatic"><parent link="Upper Arm"/><child link="slide"/>
    <origin xyz="0 0 -0.4"/><axis xyz="0 0 -2"/><limit lower="0" upper="0.1" effort="100" velocity="1"/></joint>
  <joint name="a_tool" type="fixed"><parent link="Upper Arm"/><child link="tool0"/><origin xyz="0.1 0 0"/></joint>
</robot>"#;

    #[test]
    fn a_small_robot_becomes_a_topology() {
        let t = to_topology("two.urdf", TWO).unwrap();
        assert_eq!(t.name, "two_link");
        let labels: Vec<&str> = t.coordinates.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["shoulder", "b_slide"]);
        let bodies: Vec<&str> = t.bodies.iter().map(|b| b.label.as_str()).collect();
        // Depth-first, the children of `Upper Arm` by name: `a_tool` before `b_slide`.
        assert_eq!(bodies, ["base", "Upper Arm", "tool0", "slide"]);
        assert_eq!(t.bodies[1].name, "upper_arm");
        assert_eq!(t.bodies[1].steps[0].axis, Direction::Axis(crate::topology::Axis::Y));
        let slide = &t.bodies[3].steps[0];
        assert_eq!((slide.motion, slide.axis), (Motion::Translation, Direction::Unit([0.0, 0.0, -1.0])));
        assert!(t.bodies[2].steps.is_empty(), "a fixed joint welds");
        assert_eq!((t.coordinates[0].limits.lower, t.coordinates[0].limits.upper, t.coordinates[0].limits.effort), (-1.0, 2.0, 50.0));
        let params: Vec<&str> = t.parameters.iter().map(|p| p.name.as_str()).collect();
        for p in ["g", "upper_arm_mass", "upper_arm_com_z", "upper_arm_iyy", "shoulder_z", "b_slide_z", "a_tool_x"] {
            assert!(params.contains(&p), "{p} in {params:?}");
        }
        let mass = t.parameters.iter().find(|p| p.name == "upper_arm_mass").unwrap();
        assert_eq!(mass.default, Some(2.0));
        assert_eq!(t.source_hash, crate::topology::fnv1a64(TWO.as_bytes()));
    }

    #[test]
    fn names_become_identifiers() {
        assert_eq!(identifier("FL_HAA", "joint"), "fl_haa");
        assert_eq!(identifier("2dof", "joint"), "joint_2dof");
        assert_eq!(identifier("type", "link"), "link_type");
        assert_eq!(identifier("a-b.c", "link"), "a_b_c");
    }

    #[test]
    fn a_refused_element_keeps_its_line() {
        let bad = TWO.replace(r#"type="prismatic""#, r#"type="floating""#);
        let e = to_topology("two.urdf", &bad).unwrap_err().to_string();
        assert!(e.starts_with("error: two.urdf:9:3: the joint `b_slide` is floating"), "{e}");
    }
}
