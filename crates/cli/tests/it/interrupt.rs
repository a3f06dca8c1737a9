//! Ctrl-C: a long render stops promptly with exit status 130 and leaves the output as it
//! was (the old file, or none), never a truncated one; no temporary file stays behind.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::files_in;

/// Starts a render that would take minutes, waits until it reports that it is rendering,
/// sends SIGINT, and returns (exit code, seconds from the signal to the exit).
fn interrupt_render(dir: &Path, out: &str) -> (Option<i32>, f64) {
    let scene = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args(["scene", "quadrics"])
        .output()
        .unwrap();
    std::fs::write(dir.join("q.toml"), &scene.stdout).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_texfrac"))
        .args([
            "render", "q.toml", "--out", out, "--width", "4096", "--height", "4096", "--spp", "256",
        ])
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    assert!(line.contains("rendering"), "unexpected first line: {line}");
    std::thread::sleep(Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let sent = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut rest = String::new();
            let _ = std::io::Read::read_to_string(&mut err, &mut rest);
            assert!(rest.contains("interrupted"), "{rest}");
            return (status.code(), sent.elapsed().as_secs_f64());
        }
        if sent.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("the render did not stop within 20 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn sigint_keeps_the_old_output_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("out.png"), b"the old picture").unwrap();
    let (code, secs) = interrupt_render(dir.path(), "out.png");
    assert_eq!(code, Some(130));
    assert!(secs < 5.0, "took {secs:.1} s to stop");
    assert_eq!(
        std::fs::read(dir.path().join("out.png")).unwrap(),
        b"the old picture"
    );
    assert_eq!(files_in(dir.path()), ["out.png", "q.toml"]);
}

#[test]
fn sigint_without_an_old_output_leaves_none() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _) = interrupt_render(dir.path(), "new.png");
    assert_eq!(code, Some(130));
    assert_eq!(files_in(dir.path()), ["q.toml"]);
}
