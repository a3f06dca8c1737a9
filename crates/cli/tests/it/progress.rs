//! Progress of long steps: a scene that takes over a second to read shows a spinner on a
//! terminal, and nothing under `--quiet` or when stderr is a pipe. The scene comes from
//! standard input a second and a half late, and `script` (util-linux, in every Debian)
//! gives the command a terminal.

use std::path::Path;
use std::process::Command;

const SPINNER: &str = "<stdin>: reading the scene (1s)";

/// Renders `scene.toml` in `dir` to `out`, fed to standard input after a pause, with
/// `extra` arguments: on a terminal when `tty`, else with stderr a pipe. Returns stderr (on a
/// terminal, all the command wrote).
fn render_slowly(dir: &Path, tty: bool, extra: &str, out: &str) -> String {
    let bin = env!("CARGO_BIN_EXE_texfrac");
    let pipeline = format!(
        "(sleep 1.5; cat scene.toml) | '{bin}' render - --out {out} --width 8 --height 8 {extra}"
    );
    let o = if tty {
        Command::new("script")
            .args(["-qefc", &pipeline, "/dev/null"])
            .current_dir(dir)
            .output()
    } else {
        Command::new("sh")
            .args(["-c", &pipeline])
            .current_dir(dir)
            .output()
    }
    .expect("sh and script run");
    assert!(o.status.success(), "{pipeline}: {o:?}");
    let all = [o.stdout, o.stderr].concat();
    String::from_utf8_lossy(&all).into_owned()
}

#[test]
fn slow_reading_shows_progress_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    let scene = texfrac_scene::figure("quadrics").unwrap().toml;
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    let runs = [(true, ""), (true, "--quiet"), (false, "")];
    let dir = dir.path();
    let outputs: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = runs
            .iter()
            .enumerate()
            .map(|(k, &(tty, extra))| {
                s.spawn(move || render_slowly(dir, tty, extra, &format!("o{k}.png")))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(outputs[0].contains(SPINNER), "terminal: {:?}", outputs[0]);
    assert!(
        !outputs[1].contains("reading the scene"),
        "--quiet: {:?}",
        outputs[1]
    );
    assert!(
        !outputs[2].contains("reading the scene"),
        "pipe: {:?}",
        outputs[2]
    );
    assert!(
        outputs[2].contains("wrote o2.png"),
        "pipe: {:?}",
        outputs[2]
    );
}
