//! A full disk: `specula render` whose output directory has no space left fails with one error
//! line naming the output file (PNG and EXR) and the OS reason, exit code 1, and leaves no partial or temporary
//! file (the atomic write removes its temporary). The full file system is a 64 KiB tmpfs filled
//! to the last byte; mounting needs root (CI runs as root), otherwise the test says SKIPPED.
//! Rendering needs the GPU adapter (an 8 × 8, 1 spp image: the failure is in the write after it).

use std::path::Path;
use std::process::Command;

struct Mount(std::path::PathBuf);

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn full_disk_is_a_clean_error_with_nothing_left() {
    let dir = std::env::temp_dir().join(format!("specula-full-disk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&dir)
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        std::fs::remove_dir_all(&dir).ok();
        eprintln!("SKIPPED: full disk: cannot mount a tmpfs (needs root)");
        return;
    }
    let _guard = Mount(dir.clone());
    // Fill every block: writes until ENOSPC.
    let filler = dir.join("filler");
    {
        use std::io::Write;
        let mut f = std::fs::File::create(&filler).unwrap();
        let block = [0u8; 4096];
        while f.write_all(&block).is_ok() {}
    }
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/furnace.gltf");
    for name in ["image.png", "image.exr"] {
        check_full_disk(&dir, &scene, name);
    }
}

fn check_full_disk(dir: &Path, scene: &Path, name: &str) {
    let out = dir.join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_specula"))
        .arg("render")
        .arg(scene)
        .args(["--width", "8", "--height", "8", "--spp", "1", "--out"])
        .arg(&out)
        .output()
        .expect("run specula");
    let err = String::from_utf8_lossy(&o.stderr);
    let errors: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("specula: error"))
        .collect();
    assert_eq!(o.status.code(), Some(1), "exit code; stderr: {err}");
    assert_eq!(errors.len(), 1, "one error line; stderr: {err}");
    assert!(
        errors[0].contains(name) && errors[0].contains("No space left on device"),
        "the error names the file and the reason: {}",
        errors[0]
    );
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "filler")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
