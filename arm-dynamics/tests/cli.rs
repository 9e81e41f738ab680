//! The `driver-arm` command line: every command, its files and its errors.

use std::path::PathBuf;
use std::process::Command;

mod common;
use common::{EXE, run, status, stderr, stdout};

fn scratch(name: &str) -> PathBuf {
    common::scratch_for("cli", name)
}

fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn summary_lists_the_generated_model() {
    let out = run(&["summary"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("coordinates q (8): alpha1, alpha4, beta1, beta2, beta3, beta4, gamma2, gamma3"), "{text}");
    assert!(text.contains("bodies (5):") && text.contains("constraint hand_r") && text.contains("kernels (35):"), "{text}");
    for kernel in ["com_jacobian", "constraints_and_jacobian", "mass_matrix", "statics", "evaluate"] {
        assert!(text.contains(kernel), "{kernel} missing from\n{text}");
    }
}

#[test]
fn an_unknown_command_is_an_error_that_lists_the_commands() {
    let out = run(&["sumary"]);
    assert_eq!(status(&out), 2, "a usage error");
    assert!(stderr(&out).contains("summary"), "{}", stderr(&out));
}

/// Each kind of failure has its status (the table of `--help`): 2 the
/// command line, 1 a file or value, 3 a computation with no answer, 4 an
/// output that cannot be written.
#[test]
fn exit_statuses_follow_the_kind_of_error() {
    let dir = scratch("status");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"l2": -0.3}"#).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let under_file = file.join("x.csv");
    let (missing_json, missing_csv) = (dir.join("missing.json"), dir.join("missing.csv"));
    let cases: [(&[&str], i32, &str); 13] = [
        (&["sweep", "--nope"], 2, "unexpected argument '--nope'"),
        (&["sweep", "--step", "abc"], 2, "invalid value 'abc'"),
        (&["eval", "--swa", "0"], 2, "--q"),
        (&["sweep", "--step", "0"], 1, "--step must be a positive number of degrees, found 0"),
        (&["sweep", "--params", bad.to_str().unwrap()], 1, "the parameter `l2` is -0.3"),
        (&["params", "--params", missing_json.to_str().unwrap()], 1, "cannot read the parameters"),
        (&["eval", "--q", "0.1,0.2", "--swa", "0"], 1, "--q needs the 8 coordinates, found 2"),
        (&["rig", "--duration", "0.0105"], 1, "whole number of steps"),
        (&["frf", missing_csv.to_str().unwrap()], 1, "cannot read"),
        (&["rig", "--swa", "170"], 3, "no static posture"),
        (&["manoeuvre", "--amplitude", "150"], 3, "out of the hands' reach"),
        (&["sweep", "--from", "0", "--to", "1", "--out", under_file.to_str().unwrap()], 4, "cannot write `"),
        (&["study", "--out", under_file.to_str().unwrap()], 4, "cannot write `"),
    ];
    for (args, code, says) in cases {
        let out = run(args);
        assert_eq!(status(&out), code, "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    for args in [&["--help"][..], &["rig", "--help"]] {
        let out = run(args);
        assert_eq!(status(&out), 0);
        assert!(stdout(&out).contains("Exit status:\n  0  done\n  1  bad input") && stdout(&out).contains("4  output"), "{}", stdout(&out));
    }
}

/// Messages that say what is really wrong: the rule broken, not a neighbour's
/// (a step cap said as such, a duration not blamed on the step, no "bad run
/// options"), an empty log and one without excitation said as such, a huge
/// bad cell cut to its start, a frequency the samples cannot show refused.
#[test]
fn messages_name_the_rule_that_is_broken() {
    let dir = scratch("messages");
    let (empty, flat, big) = (dir.join("empty.csv"), dir.join("flat.csv"), dir.join("big.csv"));
    std::fs::write(&empty, "").unwrap();
    let rows: String = (0..20_000).map(|i| format!("{},0,0,{},0\n", i as f64 * 1e-3, (i as f64 * 0.01).sin())).collect();
    std::fs::write(&flat, format!("t,m_dist,m_driver,theta,omega\n{rows}")).unwrap();
    std::fs::write(&big, format!("t,m_dist,m_driver,theta,omega\n0,{},0,0,0\n", "x".repeat(1_000_000))).unwrap();
    let cases: [(&[&str], &str); 9] = [
        (&["figures", "--step", "1e-5"], "is 1.200e7 angles; a figure draws at most 10⁶: use a larger --step"),
        (&["rig", "--duration", "0"], "--duration is 0: give a positive number of seconds"),
        (&["rig", "--dt", "0"], "--dt is 0: give a positive step in seconds"),
        (&["rig", "--dt", "1e-9"], "more than 10⁸: use a larger --dt"),
        (&["rig", "--f-end", "600"], "--f-end 600 Hz is not below the Nyquist frequency 500 Hz"),
        (&["manoeuvre", "--frequency", "60"], "--frequency 60 Hz is not below the Nyquist frequency 50 Hz"),
        (&["frf", empty.to_str().unwrap()], "is empty: a log starts with a header line"),
        (&["frf", flat.to_str().unwrap()], "is 0 N·m at every sample, so there is no excitation"),
        (&["frf", big.to_str().unwrap()], "`xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx…` is not a number"),
    ];
    for (args, says) in cases {
        let out = run(&[args, &["--out", dir.join("out").to_str().unwrap()]].concat());
        assert_eq!(status(&out), 1, "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says) && stderr(&out).len() < 400, "{args:?}: {}", stderr(&out));
    }
}

/// The defaults `--help` shows are written as the options take them.
#[test]
fn the_help_shows_defaults_the_parser_accepts() {
    for (command, shown) in [
        ("rig", "[default: 20,10,15]"),
        ("rig", "[default: 1,0.5,0.8]"),
        ("stiffness", "[default: 20,10,15]"),
        ("frf", "[default: 0.5,20]"),
    ] {
        let help = stdout(&run(&[command, "--help"]));
        assert!(help.contains(shown), "{command} --help: {shown} in\n{help}");
    }
    let listed = run(&["stiffness", "--from", "0", "--to", "0", "--stiffness", "20,10,15", "--damping", "1,0.5,0.8"]);
    let default = run(&["stiffness", "--from", "0", "--to", "0"]);
    assert!(listed.status.success(), "{}", stderr(&listed));
    assert_eq!(listed.stdout, default.stdout);
    let band = run(&["frf", "--band", "0.5,20", "--segment", "x"]);
    assert_eq!(status(&band), 2, "only the segment is wrong: {}", stderr(&band));
}

/// `--x -1` is `--x=-1` for numeric options, lists included (the unit tests
/// of `cli::args` walk every option; these run the commands).
#[test]
fn negative_values_in_the_space_form() {
    let spaced = run(&["manoeuvre", "--amplitude", "-45", "--duration", "0.5", "--alpha1", "-10"]);
    let joined = run(&["manoeuvre", "--amplitude=-45", "--duration", "0.5", "--alpha1=-10"]);
    assert!(spaced.status.success(), "{}", stderr(&spaced));
    assert_eq!(spaced.stdout, joined.stdout);
    let theta: Vec<f64> = stdout(&spaced).lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert!((theta[50] + 45f64.to_radians()).abs() < 1e-12, "at t = 0.5 s the wheel is at −45°: {}", theta[50]);
    let out = run(&["sweep", "--step", "-1"]);
    assert_eq!(status(&out), 1, "-1 reaches the check as the value of --step: {}", stderr(&out));
    assert!(stderr(&out).contains("found -1"), "{}", stderr(&out));
    let spaced = run(&["stiffness", "--from", "-10", "--to", "10", "--step", "10", "--stiffness", "-1,10,15"]);
    assert_eq!(status(&spaced), 1, "{}", stderr(&spaced));
    assert!(stderr(&spaced).contains("the stiffness of joint beta1 is -1"), "{}", stderr(&spaced));
    let spaced = run(&["stiffness", "--from", "-10", "--to", "10", "--step", "10"]);
    let joined = run(&["stiffness", "--from=-10", "--to=10", "--step=10"]);
    assert!(spaced.status.success() && stdout(&spaced).lines().count() == 1 + 3 * 3, "{}", stderr(&spaced));
    assert_eq!(spaced.stdout, joined.stdout);
}

#[test]
fn sweep_writes_the_csv_of_the_spec() {
    let out = run(&["sweep", "--alpha1", "-20", "--alpha4", "20", "--from", "-2", "--to", "2", "--step", "0.5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 10, "header and 9 rows");
    assert!(lines[0].starts_with("swa_deg,m_str,alpha1,alpha4,beta1") && lines[0].ends_with("elbow_l_Mz"));
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first.len(), 42);
    assert_eq!((first[0], first[1]), (-2.0, -0.1), "SWA and M_str = 3 N·m × (−2°/60°)");
    assert!((first[2] + 20f64.to_radians()).abs() < 1e-15);
    let zero: Vec<f64> = lines[5].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!((zero[0], zero[1]), (0.0, 0.0));
}

#[test]
fn unreachable_angles_get_no_row_and_are_named() {
    let dir = scratch("unreach");
    let file = dir.join("far.csv");
    let out = run(&["sweep", "--from", "95", "--to", "105", "--step", "1", "--out", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("unreachable") && err.contains("105°"), "{err}");
    let csv = std::fs::read_to_string(&file).unwrap();
    let rows = csv.lines().count() - 1;
    assert!((1..11).contains(&rows), "some angles solved, the others named: {rows} rows\n{err}");
    assert_eq!(entries(&dir), ["far.csv"], "no partial file left");
}

#[test]
fn params_round_trip_through_a_file() {
    let dir = scratch("params");
    let out = run(&["params"]);
    assert!(out.status.success());
    let json = stdout(&out);
    for name in [
        "\"l1\"",
        "\"c_sw\"",
        "\"n_sw\"",
        "\"alpha1_deg\": -20.0",
        "\"M_max\": 3.0",
        "\"theta_max_deg\": 60.0",
        "\"r_sw\": 0.19",
        "\"g\": 9.81",
    ] {
        assert!(json.contains(name), "{name} in\n{json}");
    }
    let edited = json.replace("\"alpha1_deg\": -20.0", "\"alpha1_deg\": -10.0");
    let file = dir.join("p.json");
    std::fs::write(&file, &edited).unwrap();
    let back = run(&["params", "--params", file.to_str().unwrap()]);
    assert!(back.status.success(), "{}", stderr(&back));
    assert_eq!(stdout(&back).trim(), edited.trim());
    let sweep = run(&["sweep", "--params", file.to_str().unwrap(), "--from", "0", "--to", "0"]);
    let row: Vec<f64> = stdout(&sweep).lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((row[2] + 10f64.to_radians()).abs() < 1e-15, "α1 from the file");
}

/// `params` → `--params` gives the same bytes back, for the defaults and for
/// a rescaled driver whose every value has many digits.
#[test]
fn params_round_trip_byte_for_byte() {
    let dir = scratch("params-bytes");
    let scaled = dir.join("scaled.json");
    std::fs::write(&scaled, r#"{"body_mass_kg": 91.37, "stature_m": 1.9031, "alpha4_deg": 13.3}"#).unwrap();
    for (k, args) in [vec!["params"], vec!["params", "--params", scaled.to_str().unwrap()]].iter().enumerate() {
        let first = run(args);
        assert!(first.status.success(), "{}", stderr(&first));
        let file = dir.join(format!("p{k}.json"));
        std::fs::write(&file, &first.stdout).unwrap();
        let back = run(&["params", "--params", file.to_str().unwrap()]);
        assert!(back.status.success(), "{}", stderr(&back));
        assert_eq!(stdout(&back), stdout(&first), "{args:?}");
    }
}

/// A misspelt name is refused with the name meant; a name given twice is refused.
#[test]
fn a_misspelt_or_repeated_name_is_refused() {
    let dir = scratch("params-names");
    let file = dir.join("p.json");
    for (json, says) in [
        ("{\n  \"m_max\": 2\n}", "p.json:2:3: `m_max` is not a parameter (did you mean `M_max`?)"),
        ("{\"alpha1\": -10}", "(did you mean `alpha1_deg`?)"),
        ("{\"l2\": 0.3, \"l2\": 0.31}", "`l2` is given twice; keep one of them"),
        ("{\"l2\": \"0.3\"}", "`l2` must be a number, found \"0.3\"; write, for example, \"l2\": 0.32922"),
    ] {
        std::fs::write(&file, json).unwrap();
        let out = run(&["params", "--params", file.to_str().unwrap()]);
        assert_eq!(status(&out), 1, "{json}");
        assert!(stderr(&out).contains(says) && stdout(&out).is_empty(), "{json}: {}", stderr(&out));
    }
}

#[test]
fn a_bad_parameter_file_is_an_error_naming_the_value() {
    let dir = scratch("badparams");
    let file = dir.join("p.json");
    std::fs::write(&file, r#"{"l2": -0.3}"#).unwrap();
    let out = run(&["sweep", "--params", file.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("p.json: the parameter `l2` is -0.3") && stdout(&out).is_empty(), "{}", stderr(&out));
    std::fs::write(&file, r#"{"shoulder": 1}"#).unwrap();
    let out = run(&["params", "--params", file.to_str().unwrap()]);
    assert!(!out.status.success() && stderr(&out).contains("`shoulder` is not a parameter; the names are l1"), "{}", stderr(&out));
}

#[test]
fn eval_gives_the_kernels_of_the_worked_values() {
    let worked: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/worked-values.json")).unwrap(),
    )
    .unwrap();
    let e = &worked["eval"];
    let join = |v: &serde_json::Value| v.as_array().unwrap().iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
    let (q, qd) = (join(&e["q"]), join(&e["qdot"]));
    let out = run(&["eval", "--q", &q, "--qdot", &qd, "--swa", "30"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let got: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    for key in ["x", "T", "g_conv", "hands", "C", "C_q", "C_conv", "Mbar", "tau_static"] {
        let want: Vec<f64> = match &e["result"][key] {
            serde_json::Value::Array(a) if a.first().is_some_and(|r| r.is_array()) => {
                a.iter().flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap())).collect()
            }
            v => v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect(),
        };
        let have: Vec<f64> = got[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(have.len(), want.len(), "{key}");
        let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (h, w) in have.iter().zip(&want) {
            assert!((h - w).abs() <= 1e-12 * (w.abs() + scale), "{key}: {h} vs {w}");
        }
    }
    let short = run(&["eval", "--q", "0.1,0.2", "--swa", "0"]);
    assert!(!short.status.success() && stderr(&short).contains("--q needs the 8 coordinates, found 2"), "{}", stderr(&short));
}

#[test]
fn study_writes_three_csvs_and_the_table() {
    let dir = scratch("study");
    let out = run(&["study", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    for f in ["alpha_0_0.csv", "alpha_-10_10.csv", "alpha_-20_20.csv", "findings.txt"] {
        assert!(dir.join(f).exists(), "{f}");
        assert!(text.contains(f), "the command names {f}:\n{text}");
    }
    let rows = std::fs::read_to_string(dir.join("alpha_-20_20.csv")).unwrap().lines().count();
    assert_eq!(rows, 122, "header and −60°…60° in 1° steps");
    assert!(text.contains("reach on the branch") && text.contains("peak |τ|") && text.contains("slope"), "{text}");
}

#[test]
fn manoeuvre_writes_its_csv_and_stops_where_the_reach_ends() {
    let dir = scratch("manoeuvre");
    let path = dir.join("m.csv");
    let out =
        run(&["manoeuvre", "--amplitude", "30", "--frequency", "1", "--duration", "0.5", "--dt", "0.01", "--out", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,theta,alpha1,") && header.contains(",tau_static_beta1,") && header.ends_with(",f_lh_z"), "{header}");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 51);
    assert!(rows.iter().all(|r| r.len() == header.split(',').count() && r.iter().all(|v| v.is_finite())));
    // θ at t = 0.25 s is the amplitude.
    assert!((rows[25][1] - 30f64.to_radians()).abs() < 1e-12);

    let bad = dir.join("bad.csv");
    let out = run(&["manoeuvre", "--amplitude", "150", "--out", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("out of the hands' reach") && stderr(&out).contains("at t = "), "{}", stderr(&out));
    assert!(!bad.exists() && !dir.join("bad.csv.partial").exists(), "no partial file is left");
}

#[test]
fn rig_writes_a_rig_log() {
    let dir = scratch("rig");
    let path = dir.join("rig.csv");
    let out = run(&["rig", "--swa", "-45", "--duration", "0.5", "--out", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("largest constraint residual"), "{}", stderr(&out));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,m_dist,m_driver,theta,omega"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 501);
    for (k, r) in rows.iter().enumerate() {
        assert!((r[0] - k as f64 * 1e-3).abs() < 1e-12, "uniform time");
    }
    assert!((rows[0][3] + 45f64.to_radians()).abs() < 1e-12, "starts at the held angle");
    assert!(rows.iter().any(|r| r[3] != rows[0][3]), "the wheel moves");

    for (args, says) in [
        (vec!["rig", "--stiffness", "1,2"], "three values"),
        (vec!["rig", "--stiffness", "10,-1,5"], "stiffness of joint"),
        (vec!["rig", "--j-str", "0"], "wheel inertia"),
        (vec!["rig", "--swa", "170"], "no static posture"),
        (vec!["rig", "--duration", "0.0105"], "whole number of steps"),
    ] {
        let out = run(&args);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
}

/// `rig --method adams` and `adams-bashforth`: the log of the default
/// method to 1e-9 rad and N·m (all three at 1 ms are within 2e-10 of the
/// converged sweep, `rig_partitioned.rs`), the local-error estimate
/// reported; --order checked, and refused for the FMU.
#[test]
fn rig_takes_the_adams_methods() {
    let dir = scratch("rig-adams");
    let log = |method: &[&str]| {
        let path = dir.join(format!("{}.csv", method.join("_")));
        let out = run(&[&["rig", "--swa", "30", "--duration", "0.5", "--out", path.to_str().unwrap()], method].concat());
        assert!(out.status.success(), "{method:?}: {}", stderr(&out));
        let text = std::fs::read_to_string(&path).unwrap();
        let rows: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        (rows, stderr(&out))
    };
    let (rk4, said) = log(&["--method", "rk4"]);
    assert!(!said.contains("local-error estimate"), "{said}");
    for method in [&["--method", "adams"][..], &["--method", "adams-bashforth", "--order", "8"]] {
        let (rows, said) = log(method);
        assert!(said.contains("largest local-error estimate"), "{method:?}: {said}");
        assert_eq!(rows.len(), rk4.len());
        for (a, b) in rows.iter().zip(&rk4) {
            assert!((a[2] - b[2]).abs() < 1e-9 && (a[3] - b[3]).abs() < 1e-9, "{method:?} at t = {}: {a:?} vs {b:?}", a[0]);
        }
    }
    // A variant has more than one degree of freedom: its partitioned methods pivot for their independent coordinates.
    for method in ["partitioned", "adams"] {
        let path = dir.join(format!("free-abduction-{method}.csv"));
        let out = run(&["rig", "--model", "free-abduction", "--method", method, "--duration", "0.05", "--out", path.to_str().unwrap()]);
        assert!(out.status.success(), "{method}: {}", stderr(&out));
    }
    let fmu = dir.join("adams.fmu");
    for (args, says) in [
        (vec!["rig", "--method", "adams", "--order", "9"], "--order is 9: give an order from 1 to 8"),
        (vec!["rig", "--method", "adams", "--order", "0"], "--order is 0: give an order from 1 to 8"),
        (vec!["rig", "--order", "4"], "--order is the order of --method adams or adams-bashforth"),
        (vec!["fmu", "--method", "adams", "--out", fmu.to_str().unwrap()], "a multistep method's history straddles"),
    ] {
        let out = run(&args);
        assert_eq!(status(&out), 1, "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    assert!(!fmu.exists(), "no FMU written");
}

/// `rig --model`: the eight-hinge log's columns, then the angle of each
/// coordinate that log lacks; the log starts at the held angle in the
/// equilibrium posture `sweep --model` gives there (the same law and
/// springs), and the wheel moves. `--model eight-hinge` is the default's log,
/// byte for byte. An arm with no equilibrium at the angle (no springs on its
/// hinges and clavicles) is a failed computation naming the angle.
#[test]
fn rig_model_logs_the_extra_coordinates() {
    let dir = scratch("rig-model");
    let path = dir.join("girdle.csv");
    let out = run(&["rig", "--model", "girdle", "--swa", "30", "--duration", "0.05", "--out", path.to_str().unwrap()]);
    assert_eq!(status(&out), 0, "{}", stderr(&out));
    assert!(stderr(&out).contains("50 steps of 0.001 s") && stderr(&out).contains("wrote 51 rows"), "{}", stderr(&out));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,m_dist,m_driver,theta,omega,q_alpha1,q_alpha4,q_clav_prot_r,q_clav_elev_r,q_clav_prot_l,q_clav_elev_l")
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 51);
    assert!(rows.iter().all(|r| r.len() == 11));
    assert!((rows[0][3] - 30f64.to_radians()).abs() < 1e-12, "starts at the held angle");
    assert!(rows.iter().any(|r| r[3] != rows[0][3]), "the wheel moves");
    let sweep = run(&["sweep", "--model", "girdle", "--from", "30", "--to", "30"]);
    let eq: Vec<f64> = stdout(&sweep).lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // The sweep's columns: swa_deg, m_str, then the twelve coordinates in q order.
    for (col, k) in [(5, 0), (6, 1), (7, 8), (8, 9), (9, 10), (10, 11)] {
        assert!((rows[0][col] - eq[2 + k]).abs() < 1e-9, "column {col}: {} vs the sweep's {}", rows[0][col], eq[2 + k]);
    }
    assert!(rows[0][7].abs() > 1e-2, "the right clavicle has moved off its rest at 30°");

    let wrist = run(&["rig", "--model", "wrist", "--method", "midpoint", "--duration", "0.02", "--dt", "0.002"]);
    assert_eq!(status(&wrist), 0, "{}", stderr(&wrist));
    let text = stdout(&wrist);
    assert_eq!(
        text.lines().next(),
        Some("t,m_dist,m_driver,theta,omega,q_alpha1,q_alpha4,q_wrist_flex_r,q_wrist_dev_r,q_wrist_flex_l,q_wrist_dev_l")
    );
    assert_eq!(text.lines().count(), 1 + 11);

    let default = run(&["rig", "--swa", "10", "--duration", "0.05"]);
    let named = run(&["rig", "--swa", "10", "--duration", "0.05", "--model", "eight-hinge", "--posture-law", "rest"]);
    assert_eq!(status(&named), 0, "{}", stderr(&named));
    assert_eq!(default.stdout, named.stdout, "the eight-hinge log does not depend on the redundant models' options");

    let limp = run(&["rig", "--model", "girdle", "--swa", "45", "--stiffness", "0,0,0", "--girdle-stiffness", "0,0", "--duration", "0.01"]);
    assert_eq!(status(&limp), 3, "{}", stderr(&limp));
    assert!(stderr(&limp).contains("no equilibrium posture at the rig's angle 45°"), "{}", stderr(&limp));
    let bad = run(&["rig", "--model", "wrist", "--wrist-stiffness", "5"]);
    assert_eq!(status(&bad), 1, "{}", stderr(&bad));
    assert!(stderr(&bad).contains("--wrist-stiffness takes two values"), "{}", stderr(&bad));
}

#[test]
fn stiffness_writes_the_admittance_against_swa() {
    let out = run(&["stiffness", "--from", "-90", "--to", "90", "--step", "45"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(arm_dynamics::experiments::stiffness::HEADER));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 15, "3 shoulder settings × 5 angles");
    for r in &rows {
        assert!(r.iter().all(|v| v.is_finite()), "{r:?}");
        let (j, c, f) = (r[3], r[5], r[9]);
        let want = (c / (j + 0.03)).sqrt() / std::f64::consts::TAU;
        assert!((f - want).abs() < 1e-12 * want, "f_n = √(c/J_tot)/2π");
    }
}

/// `--joints constant` is the default, today's table to the byte; `--joints
/// muscles` gives the same columns from the muscles' K and B, and names the
/// angles where the muscles cannot hold the arm.
#[test]
fn stiffness_joints_constant_is_the_default_and_muscles_give_their_own() {
    let bare = run(&["stiffness", "--from", "0", "--to", "45", "--step", "45"]);
    let constant = run(&["stiffness", "--from", "0", "--to", "45", "--step", "45", "--joints", "constant"]);
    assert!(bare.status.success(), "{}", stderr(&bare));
    assert_eq!(stdout(&bare), stdout(&constant));
    let muscles = run(&["stiffness", "--from", "0", "--to", "90", "--step", "45", "--joints", "muscles"]);
    assert_eq!(status(&muscles), 0, "{}", stderr(&muscles));
    let text = stdout(&muscles);
    let mut lines = text.lines();
    assert_eq!(lines.next(), stdout(&bare).lines().next(), "the same header");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    // Three settings × three angles, but at (−20°, 20°) and 90° the muscles cannot hold γ3.
    assert_eq!(rows.len(), 8, "{text}");
    assert!(
        stderr(&muscles).contains("shoulders (-20°, 20°), SWA 90°: no row") && stderr(&muscles).contains("gamma3"),
        "{}",
        stderr(&muscles)
    );
    let default_rows: Vec<Vec<f64>> = stdout(&bare).lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    for r in &rows {
        let (j, c, f) = (r[3], r[5], r[9]);
        assert!((f - (c / (j + 0.03)).sqrt() / std::f64::consts::TAU).abs() < 1e-12 * f);
        // The same arm (J_arm) as with constant joints, stiffer joints (c_joints).
        if let Some(d) = default_rows.iter().find(|d| d[0] == r[0] && d[2] == r[2]) {
            assert_eq!(d[3], r[3], "J_arm does not depend on the joints");
            assert!(r[6] > d[6], "c_joints {} from the muscles, {} constant", r[6], d[6]);
        }
    }
    let bad = run(&["stiffness", "--joints", "muscles", "--cocontraction", "-0.1"]);
    assert_eq!(status(&bad), 1, "{}", stderr(&bad));
}

/// `sweep --model free-abduction`: the same columns; the abductions move off
/// their locked values away from SWA 0, while the elbows do not — the elbow
/// angle is fixed by the shoulder–hand distance alone, which neither model
/// changes (a closed-form check of the redundant posture).
#[test]
fn sweep_model_free_abduction_moves_the_shoulders_not_the_elbows() {
    let grid = ["--from", "-90", "--to", "90", "--step", "30"];
    let eight = run(&[&["sweep"][..], &grid].concat());
    let free = run(&[&["sweep", "--model", "free-abduction"][..], &grid].concat());
    assert_eq!(status(&free), 0, "{}", stderr(&free));
    let (e, f) = (stdout(&eight), stdout(&free));
    assert_eq!(e.lines().next(), f.lines().next(), "the same header");
    let rows = |t: &str| -> Vec<Vec<f64>> { t.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect() };
    let (e, f) = (rows(&e), rows(&f));
    assert_eq!(e.len(), 7);
    assert_eq!(f.len(), 7);
    // Columns: swa_deg, m_str, alpha1, alpha4, beta1, beta2, beta3, …
    for (a, b) in e.iter().zip(&f) {
        assert_eq!(a[0], b[0]);
        for elbow in [5, 6] {
            assert!((a[elbow] - b[elbow]).abs() < 1e-10, "SWA {}: elbow {} vs {}", a[0], a[elbow], b[elbow]);
        }
        if a[0] == 0.0 {
            assert!((a[2] - b[2]).abs() < 1e-13 && (a[3] - b[3]).abs() < 1e-13);
        } else {
            assert!((a[2] - b[2]).abs() > 1e-3 || (a[3] - b[3]).abs() > 1e-3, "SWA {}: the abductions stay locked", a[0]);
        }
    }
}

/// `sweep --model girdle` and `wrist`: every coordinate and its torque; at
/// SWA 0 the posture and the eight hinges' torques are the eight-hinge
/// sweep's (the new joints at rest, where the variants are the eight-hinge
/// model), away from it the new joints move.
#[test]
fn sweep_model_variants_write_every_coordinate() {
    let eight = run(&["sweep", "--from", "0", "--to", "60", "--step", "60"]);
    let e: Vec<Vec<f64>> = stdout(&eight).lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    for (model, new) in [
        ("girdle", ["clav_prot_r", "clav_elev_r", "clav_prot_l", "clav_elev_l"]),
        ("wrist", ["wrist_flex_r", "wrist_dev_r", "wrist_flex_l", "wrist_dev_l"]),
    ] {
        let out = run(&["sweep", "--model", model, "--from", "0", "--to", "60", "--step", "60"]);
        assert_eq!(status(&out), 0, "{}", stderr(&out));
        let text = stdout(&out);
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        assert_eq!(header.len(), 2 + 2 * 12, "{header:?}");
        assert_eq!(&header[2..10], &["alpha1", "alpha4", "beta1", "beta2", "beta3", "beta4", "gamma2", "gamma3"]);
        assert_eq!(&header[10..14], &new);
        assert_eq!(header[14], "tau_alpha1");
        let rows: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        assert_eq!(rows.len(), 2);
        // The eight-hinge sweep: swa, m_str, q (8), τ (8), reactions.
        for k in 0..8 {
            assert!((rows[0][2 + k] - e[0][2 + k]).abs() < 1e-12, "{model}: q[{k}] at 0");
            assert!((rows[0][14 + k] - e[0][10 + k]).abs() < 1e-9, "{model}: τ[{k}] at 0: {} vs {}", rows[0][14 + k], e[0][10 + k]);
        }
        assert!(rows[0][10..14].iter().all(|v| *v == 0.0), "{model}: the new joints rest at 0");
        assert!(rows[1][10..14].iter().any(|v| v.abs() > 1e-3), "{model}: the new joints move at 60");
    }
}

/// An output path is written through what it points at: a symbolic link
/// stays a link to the new file, a device stays a device; a path that is one
/// of the run's inputs (the parameter file, however named) is refused before
/// it is touched; a closed pipe ends the command quietly with status 141.
#[cfg(unix)]
#[test]
fn outputs_are_written_through_links_and_devices_never_over_an_input() {
    use std::os::unix::fs::{FileTypeExt, symlink};
    let dir = scratch("outputs");
    std::fs::write(dir.join("real.csv"), "old").unwrap();
    symlink("real.csv", dir.join("link.csv")).unwrap();
    symlink("/dev/null", dir.join("null")).unwrap();
    let sweep = |out: &std::path::Path| run(&["sweep", "--from", "0", "--to", "0", "--out", out.to_str().unwrap()]);
    let via_link = sweep(&dir.join("link.csv"));
    assert_eq!(status(&via_link), 0, "{}", stderr(&via_link));
    assert!(std::fs::symlink_metadata(dir.join("link.csv")).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(dir.join("real.csv")).unwrap().starts_with("swa_deg,"));
    for device in [dir.join("null"), PathBuf::from("/dev/null")] {
        let o = sweep(&device);
        assert_eq!(status(&o), 0, "{}", stderr(&o));
    }
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    let mut names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["link.csv", "null", "real.csv"], "nothing left beside them");

    let params = dir.join("p.json");
    std::fs::write(&params, "{\"M_max\": 4.0}").unwrap();
    let same = run(&[
        "sweep",
        "--params",
        params.to_str().unwrap(),
        "--from",
        "0",
        "--to",
        "0",
        "--out",
        dir.join(".").join("p.json").to_str().unwrap(),
    ]);
    assert_eq!(status(&same), 4, "{}", stderr(&same));
    assert!(stderr(&same).contains("is a file this run reads: write the result to another path"), "{}", stderr(&same));
    assert_eq!(std::fs::read_to_string(&params).unwrap(), "{\"M_max\": 4.0}", "the input is untouched");

    // A reader that closes at once: the sweep's rows meet a closed pipe.
    let mut child = Command::new(EXE)
        .args(["sweep", "--from", "-90", "--to", "90", "--step", "0.01"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let closed = child.wait_with_output().unwrap();
    assert_eq!((status(&closed), stderr(&closed)), (141, String::new()), "quietly");
}

/// A bad option is refused once, before any work, and leaves an existing
/// output alone; a run whose every angle fails is no success: it exits 3,
/// says why each failed, and writes no file.
#[test]
fn a_run_with_no_result_is_an_error_and_writes_nothing() {
    let dir = scratch("no-result");
    let s = dir.join("s.csv");
    std::fs::write(&s, "kept").unwrap();
    let bad = run(&["stiffness", "--j-str", "0", "--from", "0", "--to", "0", "--out", s.to_str().unwrap()]);
    assert_eq!(status(&bad), 1, "{}", stderr(&bad));
    assert_eq!(stderr(&bad).matches("J_str").count(), 1, "said once: {}", stderr(&bad));
    assert_eq!(std::fs::read_to_string(&s).unwrap(), "kept");
    for (args, why) in [
        (&["sweep", "--from", "100", "--to", "110", "--step", "5"][..], "unreachable"),
        (&["stiffness", "--from", "130", "--to", "140", "--step", "10"][..], "130"),
        (&["muscles", "--from", "130", "--to", "140", "--step", "10"][..], "130"),
        (&["thesis-stiffness", "--from", "130", "--to", "140", "--step", "10"][..], "130"),
    ] {
        let out = dir.join("f.csv");
        let o = run(&[args, &["--out", out.to_str().unwrap()]].concat());
        assert_eq!(status(&o), 3, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("no result to write") && stderr(&o).contains(why), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}: no file");
        assert_eq!(entries(&dir), ["s.csv"], "{args:?}: no partial file left either");
    }
}

/// `study --model girdle`: per setting the CSV of `sweep --model girdle` at
/// that setting (the same bytes), and a table that names every coordinate
/// with the range it moves through; `--reach-step` sets the reach's grid.
#[test]
fn study_model_girdle_writes_the_variant_sweeps_and_their_table() {
    let dir = scratch("study-girdle");
    let out = run(&["study", "--model", "girdle", "--step", "30", "--reach-step", "10", "--out", dir.to_str().unwrap()]);
    assert_eq!(status(&out), 0, "{}", stderr(&out));
    let table = std::fs::read_to_string(dir.join("findings.txt")).unwrap();
    assert_eq!(stdout(&out).lines().next(), table.lines().next(), "the table on the terminal too");
    for name in ["clav_prot_r", "clav_elev_l", "beta2", "range over the sweep [deg]", "reach over ±180°"] {
        assert!(table.contains(name), "{name} in\n{table}");
    }
    for (a1, a4) in [("0", "0"), ("-10", "10"), ("-20", "20")] {
        let csv = std::fs::read_to_string(dir.join(format!("alpha_{a1}_{a4}.csv"))).unwrap();
        let sweep = run(&["sweep", "--model", "girdle", "--alpha1", a1, "--alpha4", a4, "--from", "-60", "--to", "60", "--step", "30"]);
        assert_eq!(csv, stdout(&sweep), "setting ({a1}, {a4})");
        assert_eq!(csv.lines().count(), 6);
    }
    let bad = run(&["study", "--model", "girdle", "--reach-step", "0", "--out", dir.to_str().unwrap()]);
    assert_eq!((status(&bad), stderr(&bad).contains("--reach-step must be a positive number")), (1, true), "{}", stderr(&bad));
}

/// `figures --model wrist`: the model's figures under their own names, the
/// eight-hinge model's figures refused by name with the list of the model's.
#[test]
fn figures_model_wrist_draws_its_own_figures() {
    let dir = scratch("figures-wrist");
    let out = run(&[
        "figures",
        "--model",
        "wrist",
        "--only",
        "joint_angles",
        "--from",
        "-30",
        "--to",
        "30",
        "--step",
        "30",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(status(&out), 0, "{}", stderr(&out));
    for ext in ["png", "svg"] {
        let file = dir.join(format!("joint_angles_wrist.{ext}"));
        assert!(std::fs::metadata(&file).map(|m| m.len() > 1000).unwrap_or(false), "{}", file.display());
    }
    assert!(!dir.join("joint_angles.png").exists(), "the eight-hinge file name is left alone");
    let svg = std::fs::read_to_string(dir.join("joint_angles_wrist.svg")).unwrap();
    assert!(svg.contains("wrist_flex_r") && svg.contains("wrist_dev_l"), "every coordinate in the legend");
    let refused = run(&["figures", "--model", "wrist", "--only", "arm_3d", "--out", dir.to_str().unwrap()]);
    assert_eq!(status(&refused), 1);
    assert!(
        stderr(&refused).contains("no figure `arm_3d` for --model wrist; its figures are: joint_angles, joint_torques"),
        "{}",
        stderr(&refused)
    );
}

/// `stiffness --model free-abduction`: the same columns, every angle of the
/// thesis's range reached, the same arm as the eight-hinge one at SWA 0 to
/// within the abductions' own compliance, softer at the wheel at 90°; the
/// rest law runs too, and the muscles (`--joints muscles`) with the same columns.
#[test]
fn stiffness_model_free_abduction_condenses_the_free_shoulders() {
    let eight = run(&["stiffness", "--from", "0", "--to", "90", "--step", "45"]);
    let free = run(&["stiffness", "--from", "0", "--to", "90", "--step", "45", "--model", "free-abduction"]);
    assert_eq!(status(&free), 0, "{}", stderr(&free));
    let (e, f) = (stdout(&eight), stdout(&free));
    let header = f.lines().next().unwrap();
    assert!(header.starts_with(e.lines().next().unwrap()), "the eight-hinge columns first: {header}");
    assert!(header.ends_with(",q_alpha1_deg,q_alpha4_deg,v_alpha1,v_alpha4,v_beta1,v_beta2,v_beta3,v_beta4,v_gamma2,v_gamma3"), "{header}");
    let rows = |t: &str| -> Vec<Vec<f64>> { t.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect() };
    let (e, f) = (rows(&e), rows(&f));
    assert_eq!(f.len(), 9);
    for (a, b) in e.iter().zip(&f) {
        assert_eq!((a[0], a[2]), (b[0], b[2]));
        let (c8, c) = (a[5], b[5]);
        if b[2] == 0.0 {
            assert!((c - c8).abs() < 0.01 * c8 && c < c8, "SWA 0: {c} vs {c8}");
        }
        if b[2] == 90.0 {
            assert!(c < 0.7 * c8, "SWA 90: c_arm {c} free vs {c8} locked");
        }
    }
    let rest = run(&["stiffness", "--from", "0", "--to", "45", "--step", "45", "--model", "free-abduction", "--posture-law", "rest"]);
    assert_eq!(status(&rest), 0, "{}", stderr(&rest));
    let muscles = run(&["stiffness", "--from", "0", "--to", "45", "--step", "45", "--model", "free-abduction", "--joints", "muscles"]);
    assert_eq!(status(&muscles), 0, "{}", stderr(&muscles));
    assert_eq!(stdout(&muscles).lines().next(), Some(header));
}

/// `stiffness --model girdle --joints muscles`: the variant's columns, one row
/// per setting and angle or a failure on standard error naming it; the
/// posture is the springs' (the same equilibrium angles as with constant
/// joints, to the byte), the linearisation the muscles' (another c_joints).
#[test]
fn stiffness_model_girdle_with_the_muscles() {
    let args = ["stiffness", "--model", "girdle", "--from", "0", "--to", "10", "--step", "10"];
    let constant = run(&args);
    let muscles = run(&[&args[..], &["--joints", "muscles"]].concat());
    assert_eq!(status(&constant), 0, "{}", stderr(&constant));
    assert_eq!(status(&muscles), 0, "{}", stderr(&muscles));
    let (c, m) = (stdout(&constant), stdout(&muscles));
    let header: Vec<&str> = m.lines().next().unwrap().split(',').collect();
    assert_eq!(c.lines().next(), m.lines().next(), "the same columns");
    let rows = |t: &str| -> Vec<Vec<f64>> { t.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect() };
    let (c, m) = (rows(&c), rows(&m));
    assert_eq!(c.len(), 6, "3 settings × 2 angles with constant joints");
    let failed = stderr(&muscles).lines().filter(|l| l.contains(": no row: ")).count();
    assert_eq!(m.len() + failed, 6, "a row or a named failure per setting and angle: {}", stderr(&muscles));
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for r in &m {
        let d = c.iter().find(|d| d[0] == r[0] && d[2] == r[2]).expect("the same setting and angle");
        for name in ["q_alpha1_deg", "q_clav_prot_r_deg", "q_clav_elev_l_deg"] {
            assert_eq!(r[col(name)], d[col(name)], "{name}: the posture is the springs'");
        }
        assert!((r[col("c_joints")] - d[col("c_joints")]).abs() > 1e-3 * d[col("c_joints")], "the muscles' c_joints {r:?}");
        let (j, c, f) = (r[3], r[5], r[9]);
        assert!(c > 0.0 && (f - (c / (j + 0.03)).sqrt() / std::f64::consts::TAU).abs() < 1e-12 * f);
    }
}

/// `thesis-stiffness`: the documented columns, one row per setting and angle,
/// no NaN anywhere, an empty cell only for a K that is not reported, and
/// c_joints (the rig's, K = diag(K_tangent)) equal to c_thesis_defined.
#[test]
fn thesis_stiffness_writes_the_estimate_against_swa() {
    let out = run(&["thesis-stiffness", "--from", "-90", "--to", "90", "--step", "45"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let mut lines = text.lines();
    let header = arm_dynamics::experiments::thesis_stiffness::header();
    assert_eq!(lines.next(), Some(header.as_str()));
    let names: Vec<&str> = header.split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 15, "3 shoulder settings × 5 angles");
    let col = |r: &Vec<&str>, name: &str| -> f64 { r[names.iter().position(|n| *n == name).unwrap()].parse().unwrap() };
    for r in &rows {
        assert_eq!(r.len(), names.len());
        for (n, v) in names.iter().zip(r) {
            if v.is_empty() {
                assert!(n.starts_with("k_secant_") || n.starts_with("k_tangent_"), "{n} is empty");
            } else {
                assert!(v.parse::<f64>().unwrap().is_finite(), "{n} = {v}");
            }
        }
        let (c, want) = (col(r, "c_joints"), col(r, "c_thesis_defined"));
        assert!((c - want).abs() < 1e-12 * want.abs().max(1.0), "{c} vs {want}");
    }
}

#[test]
fn frf_identifies_rig_logs_and_writes_tables_and_plots() {
    let dir = scratch("frf");
    let mut logs = Vec::new();
    for swa in ["0", "45"] {
        let path = dir.join(format!("rig_{swa}.csv"));
        let out = run(&["rig", "--swa", swa, "--duration", "10", "--out", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", stderr(&out));
        logs.push(path);
    }
    let results = dir.join("out");
    let out = run(&["frf", logs[0].to_str().unwrap(), logs[1].to_str().unwrap(), "--out", results.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("J_arm") && text.contains("rig_45_bode.png") && text.contains("fits.csv"), "{text}");
    for file in [
        "rig_0_frf.csv",
        "rig_0_fit.json",
        "rig_0_bode.png",
        "rig_0_bode.svg",
        "rig_45_fit.json",
        "fits.csv",
        "bode_all.png",
        "bode_all.svg",
    ] {
        assert!(results.join(file).exists(), "{file} missing");
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(results.join("rig_45_fit.json")).unwrap()).unwrap();
    let lin = arm_dynamics::experiments::rig::Rig { swa_deg: 45.0, ..Default::default() }
        .admittance(&arm_dynamics::model::posture::Arm::new(arm_dynamics::model::params::Params::default()))
        .unwrap();
    let c = json["c_arm"].as_f64().unwrap();
    assert!((c - lin.c_arm).abs() < 0.05 * lin.c_arm, "c_arm {c} against the linearised {}", lin.c_arm);
    assert!(json["sigma_c_arm"].as_f64().unwrap() > 0.0 && json["f_n_hz"].as_f64().unwrap() > 1.0);
    let table = std::fs::read_to_string(results.join("fits.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "header and one row per log:\n{table}");
    let frf = std::fs::read_to_string(results.join("rig_0_frf.csv")).unwrap();
    assert!(frf.starts_with(
        "freq_hz,gain_db,phase_deg,coherence,model_gain_db,model_phase_deg,used,angle_gain_db,angle_phase_deg,angle_coherence\n"
    ));
    let png = std::fs::read(results.join("bode_all.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    // Bad logs: each a clear error, and nothing written for them.
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    let gap = bad.join("gap.csv");
    std::fs::write(&gap, "t,m_dist,theta,omega\n0,0,0,0\n0.001,0,0,0\n0.003,0,0,0\n0.004,0,0,0\n").unwrap();
    let short = bad.join("short.csv");
    std::fs::write(&short, "t,m_dist,theta,omega\n0,0,0,0\n0.001,1,0,0\n0.002,0,0,0\n").unwrap();
    for (args, says) in [
        (vec!["frf", gap.to_str().unwrap()], "line 4"),
        (vec!["frf", short.to_str().unwrap(), "--out", bad.join("o").to_str().unwrap()], "fewer than one segment"),
        (vec!["frf", logs[0].to_str().unwrap(), "--torque", "m_motor"], "no column `m_motor`"),
        (vec!["frf", logs[0].to_str().unwrap(), "--band", "5,1"], "--band 5,1: the band must be positive with LO < HI"),
    ] {
        let out = run(&args);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    assert!(!bad.join("o").join("short_frf.csv").exists());
}

/// Every figure: written as PNG and SVG, a valid PNG of a sensible size, not
/// blank; `--only` draws one; an unknown name lists the figures.
#[test]
fn figures_draws_the_whole_set() {
    let dir = scratch("figures");
    let out = run(&["figures", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    for name in arm_dynamics::figures::NAMES {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{name}.{ext}"));
            assert!(path.exists() && text.contains(&path.display().to_string()), "{name}.{ext} missing from\n{text}");
        }
        let img = image::open(dir.join(format!("{name}.png"))).unwrap_or_else(|e| panic!("{name}.png: {e}")).to_rgb8();
        let (w, h) = img.dimensions();
        assert!(w >= 800 && h >= 500, "{name}: {w} × {h}");
        // Not blank: a good share of the pixels are neither white nor near it.
        let inked = img.pixels().filter(|p| p.0.iter().any(|&c| c < 200)).count();
        assert!(inked > (w * h) as usize / 100, "{name}: only {inked} drawn pixels");
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{name}.svg");
    }
    assert!(!std::fs::read_dir(&dir).unwrap().any(|e| e.unwrap().file_name().to_string_lossy().contains("partial")));

    let one = scratch("figures-one");
    let out = run(&["figures", "--only", "stiffness", "--out", one.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_dir(&one).unwrap().count(), 2);

    let out = run(&["figures", "--only", "nope", "--out", one.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("no figure `nope`") && stderr(&out).contains("joint_angles"), "{}", stderr(&out));
}

#[test]
fn figures_say_which_angles_are_left_out() {
    let dir = scratch("figures-reach");
    let out = run(&["figures", "--only", "joint_angles", "--from", "-120", "--to", "120", "--step", "10", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    // α = ∓20° reaches ±98.5°: ±100°…±120° have no posture.
    assert!(err.contains("shoulders (-20°, 20°): unreachable") && err.contains("100°"), "{err}");
}

/// `muscles --swa DEG --json`: the keys of the contract, every muscle once, and Σ r F = τ.
#[test]
fn muscles_json_keeps_its_contract() {
    let o = run(&["muscles", "--swa", "30", "--json"]);
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["q", "tau", "objective", "muscles"] {
        assert!(v.get(key).is_some(), "no `{key}`");
    }
    let q: Vec<f64> = serde_json::from_value(v["q"].clone()).unwrap();
    let tau: Vec<f64> = serde_json::from_value(v["tau"].clone()).unwrap();
    assert_eq!((q.len(), tau.len()), (8, 8));
    let muscles = v["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 38);
    let mut sum = [0.0; 8];
    for m in muscles {
        for key in ["name", "arm", "length", "moment_arms", "active_force_at_full_activation", "passive_force", "activation", "force"] {
            assert!(m.get(key).is_some(), "muscle without `{key}`: {m}");
        }
        assert!(["r", "l"].contains(&m["arm"].as_str().unwrap()));
        let r: Vec<f64> = serde_json::from_value(m["moment_arms"].clone()).unwrap();
        assert_eq!(r.len(), 8);
        for (s, r) in sum.iter_mut().zip(&r) {
            *s += r * m["force"].as_f64().unwrap();
        }
    }
    // The free joints (β1, β2, β3, β4, γ2, γ3: indices 2..8) are held exactly.
    for j in 2..8 {
        assert!((sum[j] - tau[j]).abs() < 1e-8 * (1.0 + tau[j].abs()), "joint {j}: {} vs {}", sum[j], tau[j]);
    }
    // The same numbers as the CSV row at that angle.
    let csv = run(&["muscles", "--swa", "30"]);
    let text = stdout(&csv);
    let mut lines = text.lines();
    let (header, row) = (lines.next().unwrap(), lines.next().unwrap());
    let at = header.split(',').position(|h| h == "activation_bic_long_r").unwrap();
    let from_json = muscles.iter().find(|m| m["name"] == "bic_long_r").unwrap()["activation"].as_f64().unwrap();
    assert_eq!(row.split(',').nth(at).unwrap().parse::<f64>().unwrap(), from_json);
}

#[test]
fn muscles_options_are_checked() {
    assert_eq!(status(&run(&["muscles", "--json"])), 2, "--json needs --swa");
    let o = run(&["muscles", "--swa", "0", "--cocontraction", "1.5"]);
    assert_eq!(status(&o), 1);
    assert!(stderr(&o).contains("--cocontraction is 1.5"), "{}", stderr(&o));
    let o = run(&["muscles", "--swa", "0", "--exponent", "1"]);
    assert_eq!(status(&o), 1);
    // An angle the muscles cannot hold is a failed computation naming the joint.
    let o = run(&["muscles", "--swa", "90"]);
    assert_eq!(status(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot produce the torque about gamma"), "{}", stderr(&o));
}

/// SIGINT (Ctrl-C) and SIGTERM while a long rig run writes its file: the
/// partial file is removed, no target appears, and the status is 130. The
/// real binary, a real signal (the `kill` command).
#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_nothing_and_exits_130() {
    for signal in ["-INT", "-TERM"] {
        let dir = scratch(&format!("interrupt{signal}"));
        let log = dir.join("long.csv");
        // 10⁷ samples: minutes, even in a release build.
        let mut child = Command::new(EXE)
            .args(["rig", "--duration", "10000", "--dt", "0.001", "--out", log.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        while !entries(&dir).iter().any(|n| n.ends_with(".partial")) {
            assert!(started.elapsed().as_secs() < 120, "no partial file after two minutes");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        // Rows are being written.
        std::thread::sleep(std::time::Duration::from_millis(300));
        let partial = entries(&dir);
        assert_eq!(partial.len(), 1, "{partial:?}");
        assert!(
            partial[0].starts_with(".long.csv.driver-arm-") && partial[0].ends_with(&format!("-{}.partial", child.id())),
            "{partial:?}"
        );
        assert!(std::fs::metadata(dir.join(&partial[0])).unwrap().len() > 0, "the run is writing");
        let kill = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
        assert!(kill.success());
        let status = child.wait().unwrap();
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(130), "{signal}: {status:?}\n{err}");
        assert_eq!(entries(&dir), Vec::<String>::new(), "{signal}: neither the partial file nor the target");
    }
}

/// A partial file left by a process that was killed (SIGKILL: no handler
/// runs) says what it is, and the next run to the same target removes it;
/// a partial file of a process still alive stays.
#[cfg(target_os = "linux")]
#[test]
fn a_leftover_of_a_killed_run_is_removed_by_the_next() {
    let dir = scratch("leftover");
    let log = dir.join("long.csv");
    let mut child = Command::new(EXE)
        .args(["rig", "--duration", "10000", "--dt", "0.001", "--out", log.to_str().unwrap()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while entries(&dir).is_empty() {
        assert!(started.elapsed().as_secs() < 120, "no partial file after two minutes");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let left = entries(&dir);
    assert_eq!(left, [format!(".long.csv.driver-arm-{}.partial", child.id())], "SIGKILL leaves the partial file");
    let alive = format!(".long.csv.driver-arm-{}.partial", std::process::id());
    std::fs::write(dir.join(&alive), "another run's").unwrap();
    let o = run(&["sweep", "--from", "0", "--to", "1", "--out", log.to_str().unwrap()]);
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    assert_eq!(entries(&dir), [alive, "long.csv".to_owned()], "the dead run's leftover is gone, the live one's stays");
}

/// With standard error closed (`2>&-`) or a pipe whose reader is gone, a run
/// still ends with its own status, not a panic (101): a failing run its
/// error's, a good run 0 with its file.
#[cfg(unix)]
#[test]
fn a_closed_standard_error_does_not_panic() {
    let dir = scratch("closed-stderr");
    let file = dir.join("s.csv");
    let closed = |args: &[&str]| Command::new("sh").arg("-c").arg("exec \"$0\" \"$@\" 2>&-").arg(EXE).args(args).output().unwrap();
    let gone = |args: &[&str]| {
        let mut child =
            Command::new(EXE).args(args).stderr(std::process::Stdio::piped()).stdout(std::process::Stdio::null()).spawn().unwrap();
        drop(child.stderr.take());
        child.wait().unwrap().code()
    };
    for (args, want) in [
        (vec!["sweep", "--step", "0"], 1),
        (vec!["sweep", "--from", "100", "--to", "110", "--step", "5", "--out", file.to_str().unwrap()], 3),
        (vec!["sweep", "--from", "0", "--to", "2", "--out", file.to_str().unwrap()], 0),
        (vec!["stiffness", "--from", "85", "--to", "120", "--step", "5", "--out", file.to_str().unwrap()], 0),
    ] {
        assert_eq!(closed(&args).status.code(), Some(want), "{args:?} 2>&-");
        assert_eq!(gone(&args), Some(want), "{args:?} 2>(closed pipe)");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap().lines().next(), Some(STIFFNESS_HEADER));
}

const STIFFNESS_HEADER: &str = "alpha1_deg,alpha4_deg,swa_deg,j_arm,b_arm,c_arm,c_joints,c_gravity,c_preload,f_n_hz,zeta";

/// A run that would be absurdly long says so before it starts, with the
/// option to change (here it then stops at once: its output is a directory).
#[test]
fn an_absurd_run_is_said_before_it_starts() {
    let dir = scratch("absurd");
    let o = run(&["rig", "--duration", "100000", "--dt", "0.001", "--out", dir.to_str().unwrap()]);
    assert_eq!(status(&o), 4, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.starts_with("warning: 1.000e8 samples: this run will take about "), "{err}");
    assert!(err.contains("GB; use a larger --dt or a shorter --duration to make it smaller"), "{err}");
    let o = run(&["rig", "--duration", "10", "--dt", "0.001", "--out", dir.to_str().unwrap()]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

/// Failures are said bounded: a sweep of many angles past the reach names
/// them as runs and the first reason, in a few lines, however many.
#[test]
fn many_failures_are_said_in_a_few_lines() {
    let dir = scratch("many-failures");
    let file = dir.join("s.csv");
    let o = run(&["stiffness", "--from", "60", "--to", "180", "--step", "1", "--out", file.to_str().unwrap()]);
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert!(lines.len() <= 22, "{err}");
    assert!(lines[20].starts_with("… and ") && lines[20].ends_with(" in all)"), "{err}");
    let o = run(&["sweep", "--from", "-180", "--to", "180", "--step", "0.01", "--out", file.to_str().unwrap()]);
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.starts_with("unreachable (") && err.lines().count() == 3, "{err}");
}
