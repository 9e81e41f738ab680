//! The `driver-arm` command line.

use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_driver-arm");

#[test]
fn summary_lists_the_generated_model() {
    let out = Command::new(EXE).arg("summary").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("coordinates q (8): alpha1, alpha4, beta1, beta2, beta3, beta4, gamma2, gamma3"), "{text}");
    assert!(text.contains("bodies (5):"), "{text}");
    assert!(text.contains("constraint hand_r"), "{text}");
    assert!(text.contains("kernels (21):"), "{text}");
    for kernel in ["com_jacobian", "constraints_and_jacobian", "mass_matrix", "evaluate"] {
        assert!(text.contains(kernel), "{kernel} missing from\n{text}");
    }
}

#[test]
fn an_unknown_command_is_an_error_that_lists_the_commands() {
    let out = Command::new(EXE).arg("sumary").output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("summary"), "{err}");
}
