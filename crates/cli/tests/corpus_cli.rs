//! Every file of the malformed-input corpus (`crates/scene/tests/data/bad/`) run through
//! `specula render` and `specula raster` (scenes as the SCENE argument, environment maps as
//! `--env`): exit code 1,
//! one `specula: error:` line naming the file, the item and the rule (the substrings
//! `bad_cases.rs` lists), no panic, and no file left in the output directory. Then the faults:
//! a path that is a directory, no read permission, an output in a missing or read-only
//! directory. All of these fail before any GPU work, so they need no adapter.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../scene/tests/data/bad_cases.rs"]
mod bad_cases;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scene/tests/data/bad")
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("specula-corpus-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The subcommands that load a scene and write an image (one loader, two renderers).
const SUBCOMMANDS: [&str; 2] = ["render", "raster"];

/// Runs `specula SUB ARGS`; returns (exit code, stderr).
fn specula(sub: &str, args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    run(Command::new(env!("CARGO_BIN_EXE_specula")), sub, args)
}

fn run(mut cmd: Command, sub: &str, args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let o = cmd.arg(sub).args(args).output().expect("run specula");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `specula SUB ARGS` as a user whose permission bits are enforced: this process itself if
/// it is not root, else `setpriv` to uid/gid 65534 (nobody) when it is installed. `None`:
/// neither is possible (the caller says the case is skipped).
fn specula_unprivileged(
    sub: &str,
    dir: &Path,
    args: &[&std::ffi::OsStr],
) -> Option<(Option<i32>, String)> {
    if permissions_enforced(dir) {
        return Some(specula(sub, args));
    }
    let mut cmd = Command::new("setpriv");
    cmd.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(env!("CARGO_BIN_EXE_specula"));
    let ok = Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", "true"])
        .status()
        .is_ok_and(|s| s.success());
    ok.then(|| run(cmd, sub, args))
}

fn files_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// Asserts a clean failure: exit code 1 (not a panic's 101 or a signal), every needle in the
/// message, exactly one error line and nothing else on stderr.
fn assert_fails(what: &str, code: Option<i32>, err: &str, needles: &[&str]) -> Vec<String> {
    let mut problems = Vec::new();
    if code != Some(1) {
        problems.push(format!(
            "{what}: exit code {code:?}, expected 1; stderr: {err}"
        ));
    }
    for n in needles {
        if !err.contains(n) {
            problems.push(format!("{what}: message lacks {n:?}: {err}"));
        }
    }
    let lines: Vec<&str> = err.lines().collect();
    if lines.len() != 1 || !lines[0].starts_with("specula: error: ") {
        problems.push(format!(
            "{what}: expected one `specula: error:` line, got {lines:?}"
        ));
    }
    problems
}

#[test]
fn every_corpus_file_fails_cleanly_through_the_cli() {
    let out_dir = scratch("corpus");
    let out = out_dir.join("out.exr");
    let mut problems = Vec::new();
    for (sub, (file, needles)) in SUBCOMMANDS
        .iter()
        .flat_map(|s| bad_cases::CASES.iter().map(move |c| (*s, c)))
    {
        let path = corpus().join(file);
        let scene = matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("gltf" | "glb")
        );
        let (code, err) = if scene {
            specula(sub, &[path.as_os_str(), "--out".as_ref(), out.as_os_str()])
        } else {
            specula(
                sub,
                &[
                    "--env".as_ref(),
                    path.as_os_str(),
                    "--out".as_ref(),
                    out.as_os_str(),
                ],
            )
        };
        let mut needles = needles.to_vec();
        needles.push(file);
        problems.extend(assert_fails(&format!("{sub} {file}"), code, &err, &needles));
        let left = files_in(&out_dir);
        if !left.is_empty() {
            problems.push(format!(
                "{sub} {file}: left {left:?} in the output directory"
            ));
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
    std::fs::remove_dir_all(out_dir).ok();
}

/// Are permission bits enforced for this process? (Not for root, which CI runs as.)
fn permissions_enforced(dir: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    let probe = dir.join("probe");
    std::fs::write(&probe, b"x").expect("probe");
    std::fs::set_permissions(&probe, std::fs::Permissions::from_mode(0o000)).expect("chmod");
    let enforced = std::fs::read(&probe).is_err();
    std::fs::remove_file(&probe).expect("remove probe");
    enforced
}

#[test]
fn faults_name_the_path_and_leave_nothing() {
    for sub in SUBCOMMANDS {
        faults_of(sub);
    }
}

fn faults_of(sub: &str) {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch(&format!("faults-{sub}"));
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    // Writable by the unprivileged user of the permission cases below.
    std::fs::set_permissions(&out_dir, std::fs::Permissions::from_mode(0o777)).unwrap();
    let out = out_dir.join("image.png");
    let mut problems = Vec::new();

    // The scene or the environment path is a directory.
    let a_dir = dir.join("a_directory.gltf");
    std::fs::create_dir_all(&a_dir).unwrap();
    let (code, err) = specula(sub, &[a_dir.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    problems.extend(assert_fails(
        &format!("{sub}: scene is a directory"),
        code,
        &err,
        &["a_directory.gltf", "cannot read", "directory"],
    ));
    let env_dir = dir.join("sky.hdr");
    std::fs::create_dir_all(&env_dir).unwrap();
    let (code, err) = specula(
        sub,
        &[
            "--env".as_ref(),
            env_dir.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
    );
    problems.extend(assert_fails(
        &format!("{sub}: env is a directory"),
        code,
        &err,
        &["sky.hdr"],
    ));

    // The output is in a missing directory, or is a directory.
    let missing = dir.join("no/such/dir/image.png");
    let (code, err) = specula(sub, &["--out".as_ref(), missing.as_os_str()]);
    problems.extend(assert_fails(
        &format!("{sub}: output in a missing directory"),
        code,
        &err,
        &["no/such/dir/image.png", "cannot write"],
    ));
    let (code, err) = specula(sub, &["--out".as_ref(), out_dir.as_os_str()]);
    problems.extend(assert_fails(
        &format!("{sub}: output is a directory"),
        code,
        &err,
        &[out_dir.to_str().unwrap()],
    ));

    // No read permission on the scene; a read-only output directory. As root, run as nobody
    // (the binary and the scratch directories are world-readable; the cases rely only on the
    // permission bits set here).
    let locked = dir.join("locked.gltf");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/furnace.gltf"),
        &locked,
    )
    .unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    let ro = dir.join("read_only");
    std::fs::create_dir_all(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let ro_out = ro.join("image.png");
    let cases: [(&str, Vec<&std::ffi::OsStr>, Vec<&str>); 2] = [
        (
            "unreadable scene",
            vec![locked.as_os_str(), "--out".as_ref(), out.as_os_str()],
            vec!["locked.gltf", "ermission denied"],
        ),
        (
            "read-only output directory",
            vec!["--out".as_ref(), ro_out.as_os_str()],
            vec!["read_only/image.png", "cannot write", "ermission denied"],
        ),
    ];
    for (what, args, needles) in cases {
        match specula_unprivileged(sub, &dir, &args) {
            Some((code, err)) => problems.extend(assert_fails(
                &format!("{sub}: {what}"),
                code,
                &err,
                &needles,
            )),
            None => eprintln!(
                "SKIPPED: {sub}: {what}: permission bits are not enforced for this process (root) and setpriv is unavailable"
            ),
        }
    }
    if !files_in(&ro).is_empty() {
        problems.push(format!(
            "{sub}: read-only directory got {:?}",
            files_in(&ro)
        ));
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    let left = files_in(&out_dir);
    if !left.is_empty() {
        problems.push(format!("{sub}: left {left:?} in the output directory"));
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
    std::fs::remove_dir_all(dir).ok();
}
