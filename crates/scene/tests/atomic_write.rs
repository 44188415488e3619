//! `specula_scene::atomic::write_atomic` under SIGKILL: a child process (this test binary,
//! re-run on its ignored `child_writer` test) rewrites a 24 MiB file over and over, each version
//! one repeated byte; the parent kills it at spread-out moments and checks the file each time:
//! full length and a single byte value, i.e. the old file or one complete new version, never a
//! mix or a truncation.

use specula_scene::atomic::write_atomic;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const SIZE: usize = 24 << 20;
const ENV: &str = "SPECULA_ATOMIC_CHILD_TARGET";

fn check(path: &Path, round: usize) {
    let data = std::fs::read(path).expect("the file must exist");
    assert_eq!(data.len(), SIZE, "round {round}: truncated file");
    let first = data[0];
    assert!(
        data.iter().all(|&b| b == first),
        "round {round}: a mix of two versions"
    );
}

/// The child: rewrites the target forever (until killed), version k filled with byte k.
#[test]
#[ignore = "child process of atomic_write_survives_sigkill"]
fn child_writer() {
    let Some(target) = std::env::var_os(ENV).map(PathBuf::from) else {
        return;
    };
    let mut version = 1u8;
    loop {
        let buf = vec![version; SIZE];
        write_atomic(&target, |tmp| std::fs::write(tmp, &buf)).expect("write");
        version = version.wrapping_add(1).max(1);
    }
}

#[test]
fn atomic_write_survives_sigkill() {
    let dir = std::env::temp_dir().join(format!("specula-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("big.bin");
    std::fs::write(&target, vec![0u8; SIZE]).unwrap();
    // Kill moments from 5 to 320 ms: before the first rename, during later writes and renames.
    for (round, ms) in [5u64, 20, 45, 80, 130, 200, 320].into_iter().enumerate() {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "child_writer", "--ignored", "--test-threads=1"])
            .env(ENV, &target)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("spawn the child writer");
        std::thread::sleep(Duration::from_millis(ms));
        child.kill().expect("SIGKILL");
        let status = child.wait().unwrap();
        assert!(
            !status.success(),
            "the child must have been killed, not finished"
        );
        check(&target, round);
    }
    // Killed writers may leave their hidden temporaries; the target is never one of them.
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn failed_writer_leaves_the_old_file_and_no_temporary() {
    let dir = std::env::temp_dir().join(format!("specula-atomic-fail-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("keep.txt");
    std::fs::write(&target, b"old").unwrap();
    let r = write_atomic(&target, |tmp| {
        std::fs::write(tmp, b"partial")?;
        Err(std::io::Error::other("disk full"))
    });
    assert!(r.unwrap_err().to_string().contains("disk full"));
    assert_eq!(std::fs::read(&target).unwrap(), b"old");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}
