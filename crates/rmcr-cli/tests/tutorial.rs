//! docs/tutorial.md, run: every `# file: NAME` TOML block is written into a fresh folder,
//! every `rmcr …` line of its `sh` blocks is run there (a `> FILE` at the end redirects
//! stdout), and its Python block is run with python3 on what they wrote.

use std::path::Path;
use std::process::Command;

/// (info string, body) of every fenced block.
fn blocks(md: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut lines = md.lines();
    while let Some(l) = lines.next() {
        if let Some(info) = l.strip_prefix("```") {
            let body: Vec<&str> = lines.by_ref().take_while(|l| !l.starts_with("```")).collect();
            out.push((info.trim().to_string(), body.join("\n") + "\n"));
        }
    }
    out
}

fn run_rmcr(dir: &Path, line: &str) {
    let (cmd, to) = match line.split_once(" > ") {
        Some((c, f)) => (c, Some(f.trim())),
        None => (line, None),
    };
    let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    let o = Command::new(env!("CARGO_BIN_EXE_rmcr")).args(&args).current_dir(dir).output().expect("run rmcr");
    assert!(o.status.success(), "{line}: {}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("warning"), "{line}: {stderr}");
    if let Some(f) = to {
        std::fs::write(dir.join(f), &o.stdout).unwrap();
    } else {
        assert!(!o.stdout.is_empty(), "{line} printed nothing");
    }
}

#[test]
fn every_command_of_the_tutorial_runs() {
    let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/tutorial.md")).unwrap();
    let dir = std::env::temp_dir().join(format!("rmcr-tutorial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let (mut files, mut commands, mut python) = (0, 0, 0);
    for (info, body) in blocks(&md) {
        match info.as_str() {
            "toml" => {
                let name =
                    body.lines().next().and_then(|l| l.strip_prefix("# file: ")).expect("a TOML block names its file");
                std::fs::write(dir.join(name.trim()), &body).unwrap();
                files += 1;
            }
            "sh" => {
                for line in body.lines().filter(|l| l.starts_with("rmcr ")) {
                    run_rmcr(&dir, line);
                    commands += 1;
                }
            }
            "python" => {
                let o = Command::new("python3").arg("-c").arg(&body).current_dir(&dir).output();
                match o {
                    Ok(o) => {
                        assert!(o.status.success(), "python: {}", String::from_utf8_lossy(&o.stderr));
                        let text = String::from_utf8_lossy(&o.stdout);
                        assert!(text.starts_with("rod "), "{text}");
                        assert!(text.contains("psi of M1 at the end: -180"), "{text}");
                        python += 1;
                    }
                    Err(e) => panic!("docs/tutorial.md's Python block needs python3: {e}"),
                }
            }
            _ => {}
        }
    }
    assert_eq!((files, python), (2, 1));
    assert!(commands >= 7, "{commands} commands");
    for f in ["out/my-robot.svg", "out/my-scenario/filmstrip.png", "out/my-scenario/tip-position.svg"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    std::fs::remove_dir_all(&dir).ok();
}
