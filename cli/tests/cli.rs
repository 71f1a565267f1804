//! The command-line tool on bad input: a clear error naming the field, a non-zero exit, never
//! a panic.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_grindcontact")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_designations_exit_non_zero_with_the_field_named() {
    for (designation, field) in [
        ("A46I8B", "bond"),
        ("A46I8", "bond"),
        ("46I8V", "abrasive"),
        ("A46Z8V", "grade"),
        ("A4600I8V", "mesh"),
        ("A46I99V", "structure"),
        ("", "designation"),
    ] {
        let (code, stderr) = run(&["wheel", designation]);
        assert_eq!(code, 1, "{designation:?}: {stderr}");
        assert!(stderr.contains(field) && !stderr.contains("panicked"), "{designation:?}: {stderr}");
    }
}

#[test]
fn bad_loads_exit_non_zero_with_the_input_named() {
    let (code, stderr) =
        run(&["run", "--case", "A46I8V-M-10", "--wheels", "1", "--normal-force-n-per-mm=-1"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("normal_force"), "{stderr}");
    let (code, stderr) = run(&["run", "--case", "A46I8V-M-10", "--wheels", "1", "--force-ratio", "3"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("tangential_force"), "{stderr}");
    // The short names by paper symbol are accepted too.
    let (code, stderr) = run(&["run", "--case", "A46I8V-M-10", "--wheels", "1", "--fn-n-per-mm=-1"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("normal_force"), "{stderr}");
    let (code, stderr) = run(&["run", "--case", "A46I8V-M-10", "--wheels", "1", "--mu", "3"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("tangential_force"), "{stderr}");
    let (code, stderr) = run(&["run", "--case", "NOPE-1"]);
    assert_eq!(code, 1, "{stderr}");
}
