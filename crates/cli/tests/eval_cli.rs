//! `specula eval` on good and bad input: one output line per input line, errors on their own
//! line naming the field and range, the tool goes on, and the exit status reports failures.

use std::io::Write;
use std::process::{Command, Stdio};

fn eval(input: &str) -> (Vec<serde_json::Value>, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_specula"))
        .arg("eval")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn specula");
    let mut stdin = child.stdin.take().expect("stdin");
    let input = input.to_string();
    let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()).expect("write"));
    let out = child.wait_with_output().expect("wait");
    feeder.join().expect("feeder");
    let lines = String::from_utf8(out.stdout)
        .expect("utf8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("every output line is JSON"))
        .collect();
    (lines, out.status.success())
}

#[test]
fn good_lines_exit_zero_and_normalise_directions() {
    let (out, ok) = eval(concat!(
        r#"{"material":{"bsdf":"diffuse","reflectance":[0.2,0.4,0.6]},"wo":[0,0,5],"wi":[1,1,1]}"#,
        "\n",
        r#"{"material":{"bsdf":"conductor","alpha":0},"wo":[0,0,1],"wi":[0,0,1]}"#,
        "\n"
    ));
    assert!(ok);
    assert_eq!(out.len(), 2);
    let f = out[0]["f"].as_array().unwrap();
    // f32 output of ρ/π ≈ 0.127 and cos/π ≈ 0.18: 1 ulp ≈ 1.5e-8, so 1e-7 is a few ulps
    // (printed with enough digits to round-trip).
    assert!((f[1].as_f64().unwrap() - 0.4 / std::f64::consts::PI).abs() < 1e-7);
    let pdf = out[0]["pdf"].as_f64().unwrap();
    assert!((pdf - (1.0 / 3f64.sqrt()) / std::f64::consts::PI).abs() < 1e-7);
    // a delta lobe: f = 0 and pdf = 0
    assert_eq!(out[1]["pdf"].as_f64().unwrap(), 0.0);
}

#[test]
fn bad_lines_get_errors_and_the_tool_goes_on() {
    let input = [
        r#"{"material":{"alpha":-0.5},"wo":[0,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"roughness":0.5},"wo":[0,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"int_ior":0},"wo":[0,0,1],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,0],"wi":[0,0,1]}"#,
        r#"{"material":{"bsdf":"diffuse"},"wo":[0,0,1]}"#,
        "not json",
        r#"{"material":{"reflectance":[1,2,3]},"wo":[0,0,1],"wi":[0,0,1]}"#,
    ]
    .join("\n");
    let (out, ok) = eval(&input);
    assert!(!ok, "a failed line must make the exit status non-zero");
    assert_eq!(out.len(), 8);
    let err = |i: usize| {
        out[i]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("line {i}: {}", out[i]))
            .to_string()
    };
    assert!(
        err(0).contains("`alpha`") && err(0).contains("0 ≤ alpha"),
        "{}",
        err(0)
    );
    assert!(
        out[1]["f"].is_array(),
        "a good line between bad ones is still evaluated"
    );
    assert!(err(2).contains("unknown field `roughness`"));
    assert!(err(3).contains("`int_ior`") && err(3).contains("0.001 ≤ value ≤ 100"));
    assert!(err(4).contains("`wo`") && err(4).contains("length > 0"));
    assert!(err(5).contains("wi"));
    assert!(err(6).starts_with("line 7"));
    assert!(err(7).contains("`reflectance`") && err(7).contains("0 ≤ reflectance ≤ 1"));
}
