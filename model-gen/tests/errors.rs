//! Every kind of mistake in a topology file gives a diagnostic with the file,
//! the line and column, what is wrong and what to write instead; never a panic.

use model_gen::{Error, Options, generate};

/// A valid two-body model; each case below breaks one thing in it.
const BASE: &str = r#"name = "arm"
coordinates = ["a", "b"]
gravity = [0, 0, "-g"]

[parameters]
l = { doc = "length", unit = "m" }
m = 1.0
g = 9.81

[inputs]
s = { doc = "target" }

[[bodies]]
name = "upper"
parent = "ground"
rotations = [["x", "a"]]
com = [0, 0, "-l/2"]
mass = "m"

[[bodies]]
name = "lower"
parent = "upper"
joint = [0, 0, "-l"]
rotations = [["y", "b"]]
com = ["l/2", 0, 0]
mass = "m"

[[points]]
name = "tip"
body = "lower"
at = ["l", 0, 0]

[[constraints]]
name = "hold"
point = "tip"
target = ["s", 0, 0]
components = "x"
"#;

/// Replaces the first occurrence of `from` in BASE (which must be there).
fn with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "the base model has no `{from}`");
    BASE.replacen(from, to, 1)
}

/// Generates `src` and returns the single diagnostic's (line, column, message, help, rendered).
fn diagnose(src: &str) -> (usize, usize, String, String, String) {
    let err = generate("models/arm.toml", src, &Options::default()).expect_err("the file has a mistake");
    let d = match &err {
        Error::Invalid(d) => d.clone(),
        other => panic!("expected a diagnostic, got {other}"),
    };
    assert!(!d.is_empty());
    let rendered = err.to_string();
    assert!(rendered.contains("--> models/arm.toml:"), "{rendered}");
    (d[0].line, d[0].column, d[0].message.clone(), d[0].help.clone().unwrap_or_default(), rendered)
}

fn line_of(src: &str, needle: &str) -> usize {
    src[..src.find(needle).expect("needle in source")].matches('\n').count() + 1
}

#[test]
fn the_base_model_is_valid() {
    generate("models/arm.toml", BASE, &Options::default()).unwrap();
}

#[test]
fn unknown_parent() {
    let src = with("parent = \"upper\"", "parent = \"uper\"");
    let (line, col, msg, help, rendered) = diagnose(&src);
    assert_eq!((line, col), (line_of(&src, "parent = \"uper\""), 10));
    assert_eq!(msg, "unknown parent `uper` of body `lower`");
    assert!(help.contains("did you mean `upper`?"), "{help}");
    assert!(rendered.contains("^^^^^^"), "{rendered}");
}

#[test]
fn cycle_of_parents() {
    let src = with("parent = \"ground\"", "parent = \"lower\"");
    let (line, _, msg, help, _) = diagnose(&src);
    assert!(msg.contains("form a cycle of parents"), "{msg}");
    assert!(msg.contains("upper") && msg.contains("lower"), "{msg}");
    assert!(help.contains("ground"), "{help}");
    assert!(line == line_of(&src, "parent = \"lower\"") || line == line_of(&src, "parent = \"upper\""));
}

#[test]
fn own_parent() {
    let src = with("parent = \"upper\"", "parent = \"lower\"");
    let (line, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the body `lower` is its own parent");
    assert_eq!(line, line_of(&src, "parent = \"lower\""));
}

#[test]
fn unknown_coordinate() {
    let src = with("[\"y\", \"b\"]", "[\"y\", \"bb\"]");
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "unknown coordinate `bb` in a rotation of body `lower`");
    assert_eq!((line, col), (line_of(&src, "\"bb\""), 20));
    assert!(help.contains("did you mean `b`?") && help.contains("coordinates"), "{help}");
}

#[test]
fn unknown_symbol_in_a_formula() {
    let src = with("com = [\"l/2\", 0, 0]", "com = [\"len/2\", 0, 0]");
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "unknown name `len` in the centre of mass");
    // The column points into the string, at the name itself.
    assert_eq!((line, col), (line_of(&src, "\"len/2\""), 9));
    assert!(help.contains("[parameters]"), "{help}");
}

#[test]
fn formula_syntax() {
    let src = with("\"-l/2\"", "\"-l/*2\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("expected a number or a name, found `*`"), "{msg}");
    let src = with("\"-l/2\"", "\"-l^0.5\"");
    let (_, _, msg, help, _) = diagnose(&src);
    assert!(msg.contains("not a small integer") && help.contains("sqrt"), "{msg} / {help}");
}

#[test]
fn input_in_geometry() {
    let src = with("joint = [0, 0, \"-l\"]", "joint = [0, 0, \"-s\"]");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the input `s` cannot appear in the joint point");
    assert!(help.contains("parameters"), "{help}");
}

#[test]
fn coordinate_in_a_formula() {
    let src = with("at = [\"l\", 0, 0]", "at = [\"l*a\", 0, 0]");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the coordinate `a` cannot appear in a point");
    assert!(help.contains("rotations"), "{help}");
}

#[test]
fn duplicate_names() {
    let src = with("name = \"lower\"", "name = \"upper\"");
    let (line, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "`upper` is declared twice");
    assert_eq!(line, line_of(&src, "name = \"upper\"\nparent = \"upper\""));
    assert!(help.contains(&format!("line {}", line_of(BASE, "name = \"upper\""))), "{help}");
    let src = with("g = 9.81", "g = 9.81\na = 2.0");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "`a` is declared twice");
}

#[test]
fn bad_axis() {
    let src = with("[\"x\", \"a\"]", "[\"w\", \"a\"]");
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "`w` is not an axis");
    assert_eq!((line, col), (line_of(&src, "\"w\""), 15));
    assert!(help.contains("\"x\", \"y\", \"z\" or a vector of three numbers"), "{help}");
}

#[test]
fn body_without_mass() {
    let src = with("mass = \"m\"\n\n[[bodies]]", "\n[[bodies]]");
    let (line, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the body `upper` has no mass");
    assert_eq!(line, line_of(&src, "name = \"upper\""));
    assert!(help.contains("mass = "), "{help}");
    let src = with("mass = \"m\"", "mass = -2");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the mass of body `upper` is -2");
}

#[test]
fn body_without_com() {
    let src = with("com = [0, 0, \"-l/2\"]\n", "");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the body `upper` has no `com`");
    assert!(help.contains("com = [0, 0, 0]"), "{help}");
}

#[test]
fn unused_and_reused_coordinates() {
    let src = with("coordinates = [\"a\", \"b\"]", "coordinates = [\"a\", \"b\", \"c\"]");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the coordinate `c` drives no rotation or translation");
    let src = with("[\"y\", \"b\"]", "[\"y\", \"a\"]");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.starts_with("the coordinate `a` already drives a rotation or translation"), "{msg}");
}

#[test]
fn bad_names() {
    let src = with("name = \"arm\"", "name = \"Arm-1\"");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the model name `Arm-1` is not a snake_case identifier");
    assert!(help.contains("`arm_1`"), "{help}");
    let src = with("l = { doc", "fn = { doc");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("`fn` is reserved"), "{msg}");
    let src = with("name = \"upper\"", "name = \"ground\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("`ground` is reserved"), "{msg}");
}

/// A name with nothing ASCII in it gets a suggestion that compiles, not `_`.
#[test]
fn a_non_ascii_name_gets_a_name_that_compiles() {
    let src = with("name = \"arm\"", "name = \"φ\"");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the model name `φ` is not a snake_case identifier");
    assert!(help.ends_with("for example `model_1`"), "{help}");
    let src = with("name = \"arm\"", "name = \"α_2\"");
    assert!(diagnose(&src).3.ends_with("for example `model_2`"));
}

/// Formulas past the parser's limits are diagnostics with their place in the
/// file, never a stack overflow of the generator: 10 000 nested parentheses,
/// a 200 000-term sum, 100 000 unary minuses.
#[test]
fn huge_formulas_are_refused_where_they_are() {
    for huge in
        [format!("{}l{}", "(".repeat(10_000), ")".repeat(10_000)), vec!["l"; 200_000].join("+"), format!("{}l", "-".repeat(100_000))]
    {
        let src = with("com = [\"l/2\", 0, 0]", &format!("com = [\"{huge}\", 0, 0]"));
        let (line, _, msg, help, rendered) = diagnose(&src);
        assert_eq!((line, msg.as_str()), (25, "the formula has more than 2000 tokens"));
        assert!(help.contains("[definitions]") && rendered.len() < 1000, "{} bytes", rendered.len());
    }
    let deep = with("com = [\"l/2\", 0, 0]", &format!("com = [\"{}l{}\", 0, 0]", "(".repeat(100), ")".repeat(100)));
    assert_eq!(diagnose(&deep).2, "the formula nests deeper than 64 levels here");
}

#[test]
fn constraint_mistakes() {
    let src = with("point = \"tip\"", "point = \"top\"");
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "unknown point `top` in constraint `hold`");
    assert!(help.contains("did you mean `tip`?"), "{help}");
    let src = with("components = \"x\"", "components = \"xw\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "`xw` is not a set of components");
    let src = with("target = [\"s\", 0, 0]\n", "");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the constraint `hold` has no target");
    let src = with("target = [\"s\", 0, 0]", "target = [\"s\", 0]");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "a constraint target needs three components, found 2");
}

#[test]
fn toml_syntax_and_unknown_keys() {
    let src = with("mass = \"m\"", "mass = \"m\"\nmas = 3");
    let (line, _, msg, help, _) = diagnose(&src);
    assert!(msg.contains("unknown field `mas`"), "{msg}");
    assert_eq!(line, line_of(&src, "mas = 3"));
    assert!(help.contains("spelling"), "{help}");
    let src = with("m = 1.0", "m = = 1.0");
    let (line, _, _, _, _) = diagnose(&src);
    assert_eq!(line, line_of(&src, "m = = 1.0"));
}

#[test]
fn definition_cycles() {
    let src = with("[inputs]", "[definitions]\nd1 = \"d2 + 1\"\nd2 = \"2*d1\"\n\n[inputs]");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("cycle") && msg.contains("d1") && msg.contains("d2"), "{msg}");
}

#[test]
fn several_mistakes_are_all_reported() {
    let src = with("parent = \"upper\"", "parent = \"uper\"").replacen("[\"x\", \"a\"]", "[\"q\", \"a\"]", 1);
    let err = generate("models/arm.toml", &src, &Options::default()).unwrap_err();
    assert_eq!(err.diagnostics().len(), 2);
    assert!(err.to_string().ends_with("2 errors in the topology file"));
}

#[test]
fn literal_division_by_zero_is_refused() {
    let src = with("com = [\"l/2\", 0, 0]", "com = [\"l/0\", 0, 0]");
    let err = generate("models/arm.toml", &src, &Options::default()).unwrap_err();
    let d = &err.diagnostics()[0];
    assert_eq!((d.message.as_str(), d.line, d.column), ("this formula is not a finite number: it divides by zero", 25, 9), "{err}");
    let overflow = with("com = [\"l/2\", 0, 0]", "com = [\"l*(1e308*10)\", 0, 0]");
    let err = generate("models/arm.toml", &overflow, &Options::default()).unwrap_err();
    assert!(err.to_string().contains("it evaluates to inf"), "{err}");
}

#[test]
fn garbage_never_panics() {
    // Truncations and byte flips of a valid file: every one is Ok or a diagnostic.
    for cut in (0..BASE.len()).step_by(7) {
        let _ = generate("t.toml", &BASE[..cut], &Options::default());
    }
    let bytes = BASE.as_bytes();
    for (i, flip) in (0..bytes.len()).step_by(11).zip([b'"', b'[', b'=', b'0', b'x', b'\n', b'-', b'/'].iter().cycle()) {
        let mut b = bytes.to_vec();
        b[i] = *flip;
        if let Ok(s) = String::from_utf8(b) {
            let _ = generate("t.toml", &s, &Options::default());
        }
    }
}

#[test]
fn a_documented_coordinate_is_a_table_with_name_and_doc() {
    let src = with("coordinates = [\"a\", \"b\"]", "coordinates = [{ name = \"a\", doc = \"the upper hinge\" }, \"b\"]");
    let code = generate("models/arm.toml", &src, &Options::default()).unwrap().content;
    assert!(code.contains("    /// `a`: the upper hinge\n    pub const A: usize = 0;\n"), "{code}");
    assert!(code.contains("    /// `b`.\n    pub const B: usize = 1;\n"), "{code}");
}

#[test]
fn a_coordinate_table_names_its_mistakes_where_they_are() {
    // A name in a table is checked as a bare one, at its own span.
    let src =
        with("coordinates = [\"a\", \"b\"]", "coordinates = [{ name = \"a\" }, { name = \"b\", doc = \"lower\" }, { name = \"cc\" }]");
    let (line, col, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the coordinate `cc` drives no rotation or translation");
    assert_eq!((line, col), (line_of(&src, "\"cc\""), src.lines().nth(line - 1).unwrap().find("\"cc\"").unwrap() + 1));

    let src = with("coordinates = [\"a\", \"b\"]", "coordinates = [{ name = \"a\", unit = \"rad\" }, \"b\"]");
    let (line, _, msg, help, _) = diagnose(&src);
    assert!(msg.contains("unknown field `unit`") && msg.contains("`name`") && msg.contains("`doc`"), "{msg}");
    assert_eq!(line, line_of(&src, "unit = "));
    assert!(help.contains("remove the key"), "{help}");

    let src = with("coordinates = [\"a\", \"b\"]", "coordinates = [{ doc = \"the upper hinge\" }, \"b\"]");
    let (_, _, msg, help, _) = diagnose(&src);
    assert!(msg.contains("missing field `name`"), "{msg}");
    assert!(help.contains("add the key"), "{help}");

    let src = with("coordinates = [\"a\", \"b\"]", "coordinates = [1, \"b\"]");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("a coordinate: a name, or a table"), "{msg}");
}

#[test]
fn an_underscore_alone_is_no_name() {
    // It would be `pub const _: usize` (an unnamed constant) and `pub _: f64` (no field).
    let src = with("m = 1.0", "_ = 1.0");
    let src = src.replace("mass = \"m\"", "mass = \"_\"");
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "`_` is not an identifier and cannot name a parameter");
    assert_eq!((line, col), (line_of(&src, "_ = 1.0"), 1));
    assert!(help.contains("letter"), "{help}");
}

#[test]
fn self_is_reserved() {
    let src = with("name = \"tip\"", "name = \"self\"").replace("point = \"tip\"", "point = \"self\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "`self` is reserved and cannot name a point");
}

/// BASE with a muscle from the ground over both hinges, whose path is `path`.
fn with_muscle(path: &str) -> String {
    format!("{BASE}\n[[muscles]]\nname = \"spanner\"\ndoc = \"over both hinges\"\npath = {path}\n")
}

const PATH: &str =
    r#"[{ body = "ground", at = [0, "0.1", 0] }, { body = "upper", at = [0, 0, "-l/2"] }, { body = "lower", at = ["l/3", 0, 0] }]"#;

#[test]
fn a_muscle_is_valid_and_files_without_muscles_are_unchanged() {
    let file = generate("models/arm.toml", &with_muscle(PATH), &Options::default()).unwrap();
    assert!(file.content.contains("pub const NM: usize = 1;"));
    // Deterministic: the same bytes again.
    assert_eq!(generate("models/arm.toml", &with_muscle(PATH), &Options::default()).unwrap().content, file.content);
    assert!(file.content.contains("pub const SPANNER: usize = 0;"));
    let plain = generate("models/arm.toml", BASE, &Options::default()).unwrap();
    assert!(plain.content.contains("pub const NM: usize = 0;"));
}

#[test]
fn muscle_mistakes() {
    // An unknown body, with the closest name.
    let src = with_muscle(&PATH.replace("\"lower\"", "\"lowr\""));
    let (line, col, msg, help, rendered) = diagnose(&src);
    assert_eq!(msg, "unknown body `lowr` in the path of muscle `spanner`");
    assert!(help.contains("did you mean `lower`?"), "{help}");
    let at = src.find("\"lowr\"").unwrap();
    assert_eq!((line, col), (line_of(&src, "\"lowr\""), at - src[..at].rfind('\n').unwrap()));
    assert!(rendered.contains('^'), "{rendered}");
    // Fewer than two points.
    let src = with_muscle(r#"[{ body = "upper", at = [0, 0, 0] }]"#);
    let (line, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "the path of muscle `spanner` has 1 point(s), it needs at least two");
    assert_eq!(line, line_of(&src, "path = "));
    assert!(help.contains("insertion"), "{help}");
    // A bad formula, and a coordinate in one.
    let src = with_muscle(&PATH.replace("\"l/3\"", "\"l/*3\""));
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("expected a number or a name, found `*`"), "{msg}");
    let src = with_muscle(&PATH.replace("\"l/3\"", "\"len/3\""));
    let (line, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "unknown name `len` in a path point");
    assert_eq!(line, line_of(&src, "\"len/3\""));
    let src = with_muscle(&PATH.replace("\"l/3\"", "\"l*b\""));
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the coordinate `b` cannot appear in a path point");
    // Two components.
    let src = with_muscle(&PATH.replace("[\"l/3\", 0, 0]", "[\"l/3\", 0]"));
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "a path point needs three components, found 2");
    // A duplicate name, and a name that is no identifier.
    let src = format!("{}\n[[muscles]]\nname = \"spanner\"\npath = {PATH}\n", with_muscle(PATH));
    let (line, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "`spanner` is declared twice");
    assert_eq!(line, src.matches('\n').count() - 1);
    assert!(help.contains(&format!("line {}", line_of(&src, "name = \"spanner\""))), "{help}");
    let src = with_muscle(PATH).replace("name = \"spanner\"", "name = \"Spanner\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the muscle name `Spanner` is not a snake_case identifier");
    // `after` names a rotation of the point's own body, never of another, and never on the ground.
    let src = with_muscle(&PATH.replace("{ body = \"lower\",", "{ body = \"lower\", after = \"a\","));
    let (line, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "a path point of muscle `spanner` is `after = \"a\"`, which is not a rotation of body `lower`");
    assert_eq!(line, line_of(&src, "after = "));
    assert!(help.contains("`after` names one of the rotations of body `lower`"), "{help}");
    let src = with_muscle(&PATH.replace("{ body = \"lower\",", "{ body = \"lower\", after = \"bb\","));
    let (_, _, _, help, _) = diagnose(&src);
    assert!(help.contains("did you mean `b`?"), "{help}");
    let src = with_muscle(&PATH.replace("{ body = \"ground\",", "{ body = \"ground\", after = \"a\","));
    let (_, _, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "a path point of muscle `spanner` on `ground` has `after = \"a\"`");
    assert!(help.contains("remove it"), "{help}");
    let ok = with_muscle(&PATH.replace("{ body = \"lower\",", "{ body = \"lower\", after = \"b\","));
    assert!(generate("models/arm.toml", &ok, &Options::default()).is_ok());
    // An unknown key.
    let src = with_muscle(PATH).replace("doc = \"over both hinges\"", "dock = \"over both hinges\"");
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("unknown field `dock`"), "{msg}");
}

/// The four muscle parameters, one a line, as test numbers (no physiological values).
const PARAMETERS: &str =
    "max_isometric_force = \"100*l\"\noptimal_fiber_length = \"l/4\"\ntendon_slack_length = 0.2\npennation_angle = 0.1\n";

/// BASE with the muscle of [`with_muscle`] and the parameter lines `parameters`.
fn with_parameters(parameters: &str) -> String {
    format!("{}{parameters}", with_muscle(PATH))
}

/// The (line, column) of the first `needle` in `src`, 1-based, the column counted in bytes.
fn position(src: &str, needle: &str) -> (usize, usize) {
    let at = src.find(needle).expect("needle in source");
    (line_of(src, needle), at - src[..at].rfind('\n').map_or(0, |n| n + 1) + 1)
}

#[test]
fn muscle_parameters_are_a_kernel_and_optional_as_a_group() {
    let file = generate("models/arm.toml", &with_parameters(PARAMETERS), &Options::default()).unwrap();
    assert!(file.content.contains("const HAS_MUSCLE_PARAMETERS: bool = true;"), "the trait constant");
    assert!(file.content.contains("pub fn muscle_parameters(m: &Model, out: &mut [[f64; 4]; NM])"));
    // Formulas of the parameters (`m.l`), the literal columns as written.
    let body = &file.content[file.content.find("pub fn muscle_parameters").unwrap()..];
    let body = &body[..body.find("\n    }").unwrap()];
    assert!(body.contains("m.l") && body.contains("0.2") && body.contains("0.1"), "{body}");
    // Without parameters: the kernel is there, all zeros, and the constant false.
    let plain = generate("models/arm.toml", &with_muscle(PATH), &Options::default()).unwrap();
    assert!(plain.content.contains("const HAS_MUSCLE_PARAMETERS: bool = false;"));
    assert!(plain.content.contains("pub fn muscle_parameters(_m: &Model, out: &mut [[f64; 4]; NM]) {\n        *out = [[0.0; 4]; NM];"));
    // Without muscles, vacuously true.
    let none = generate("models/arm.toml", BASE, &Options::default()).unwrap();
    assert!(none.content.contains("const HAS_MUSCLE_PARAMETERS: bool = true;"));
}

#[test]
fn muscle_parameter_mistakes() {
    // One key missing: the muscle and the key are named, at the muscle's name.
    let src = with_parameters(&PARAMETERS.replace("tendon_slack_length = 0.2\n", ""));
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "muscle `spanner` gives 3 of its four parameters: `tendon_slack_length` missing");
    assert_eq!((line, col), position(&src, "\"spanner\""));
    assert!(help.contains("or none"), "{help}");
    // Parameters for one muscle and not another: the other is named.
    let src = format!("{}\n[[muscles]]\nname = \"bare\"\npath = {PATH}\n", with_parameters(PARAMETERS));
    let (line, col, msg, help, _) = diagnose(&src);
    assert_eq!(msg, "muscle `bare` has no `max_isometric_force` (nor the other muscle parameters), but muscle `spanner` has them");
    assert_eq!((line, col), position(&src, "\"bare\""));
    assert!(
        help.contains("add `max_isometric_force`, `optimal_fiber_length`, `tendon_slack_length`, `pennation_angle` to muscle `bare`"),
        "{help}"
    );
    // A literal that is not positive, where the number is.
    for (from, to, msg) in [
        (
            "tendon_slack_length = 0.2",
            "tendon_slack_length = 0",
            "`tendon_slack_length` of muscle `spanner` is 0, it must be positive and finite",
        ),
        (
            "max_isometric_force = \"100*l\"",
            "max_isometric_force = -5",
            "`max_isometric_force` of muscle `spanner` is -5, it must be positive and finite",
        ),
        (
            "optimal_fiber_length = \"l/4\"",
            "optimal_fiber_length = \"-0.1\"",
            "`optimal_fiber_length` of muscle `spanner` is -0.1, it must be positive and finite",
        ),
        (
            "max_isometric_force = \"100*l\"",
            "max_isometric_force = nan",
            "`max_isometric_force` of muscle `spanner` is NaN, it must be positive and finite",
        ),
        ("pennation_angle = 0.1", "pennation_angle = 1.6", "`pennation_angle` of muscle `spanner` is 1.6, it must be in [0, π/2)"),
        ("pennation_angle = 0.1", "pennation_angle = -0.1", "`pennation_angle` of muscle `spanner` is -0.1, it must be in [0, π/2)"),
    ] {
        let src = with_parameters(&PARAMETERS.replace(from, to));
        let (line, col, got, _, rendered) = diagnose(&src);
        assert_eq!(got, msg);
        // At the number: two bytes after the `=` of its line.
        let (eq_line, eq_col) = position(&src, &to[to.find("= ").unwrap()..]);
        assert_eq!((line, col), (eq_line, eq_col + 2), "{rendered}");
    }
    // A zero pennation is fine; a formula is not judged (the consumer validates it).
    generate("models/arm.toml", &with_parameters(&PARAMETERS.replace("pennation_angle = 0.1", "pennation_angle = 0")), &Options::default())
        .unwrap();
    generate("models/arm.toml", &with_parameters(&PARAMETERS.replace("\"l/4\"", "\"-l/4\"")), &Options::default()).unwrap();
    // A name the parameters may not use, and a wrong type.
    let src = with_parameters(&PARAMETERS.replace("\"l/4\"", "\"a*l\""));
    let (line, _, msg, _, _) = diagnose(&src);
    assert_eq!(msg, "the coordinate `a` cannot appear in a muscle parameter");
    assert_eq!(line, line_of(&src, "\"a*l\""));
    let src = with_parameters(&PARAMETERS.replace("\"100*l\"", "\"s\""));
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("`s`") && msg.contains("muscle parameter"), "{msg}");
    let src = with_parameters(&PARAMETERS.replace("pennation_angle = 0.1", "pennation = 0.1"));
    let (_, _, msg, _, _) = diagnose(&src);
    assert!(msg.contains("unknown field `pennation`"), "{msg}");
}
