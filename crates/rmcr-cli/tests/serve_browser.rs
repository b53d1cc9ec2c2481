//! `rmcr serve` in a real browser: headless Chromium driven over WebDriver (fantoccini and
//! chromedriver). The test starts `rmcr serve` on a free port, types MRM-1's psi in steps
//! of −10° down to −225° at 4 mT as a user would, and checks that the drawn tip moved,
//! that the event log shows the attach, and that the state the page shows is the one
//! `rmcr simulate` reaches along the same path (a scenario of those steps, and the page's
//! own exported scenario). It loads a broken robot file and reads its error (file, line,
//! key), and saves screenshots into the test output directory.
//!
//! Needs `chromium` and `chromedriver` on PATH (or RMCR_CHROMIUM / RMCR_CHROMEDRIVER):
//! `scripts/test` installs Debian's. RMCR_SKIP_BROWSER=1 skips it (not in CI: scripts/test
//! refuses). RMCR_UPDATE_SCREENSHOT=1 also writes docs/img/serve.png.

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A child process ended when the test ends, however it ends.
struct Proc(Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn on_path(env: &str, names: &[&str]) -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(env) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    names.iter().flat_map(|n| std::env::split_paths(&path).map(move |d| d.join(n))).find(|p| p.is_file())
}

fn out_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("serve_browser");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `rmcr serve --port 0`, and the URL it prints.
fn start_server() -> (Proc, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(["serve", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("rmcr serve starts");
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let url = rx.recv_timeout(Duration::from_secs(60)).expect("rmcr serve prints its URL");
    assert!(url.starts_with("http://127.0.0.1:"), "{url:?}");
    (Proc(child), url.trim().to_string())
}

fn start_driver(driver: &Path) -> (Proc, u16) {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let child = Command::new(driver)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromedriver starts");
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(30), "chromedriver did not listen on {port}");
        std::thread::sleep(Duration::from_millis(50));
    }
    (Proc(child), port)
}

async fn browser(chromium: &Path, port: u16, profile: &Path) -> Client {
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": chromium,
            "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                format!("--user-data-dir={}", profile.display()), "--window-size=1480,1000",
                "--hide-scrollbars", "--force-device-scale-factor=1",
            ],
        }),
    );
    ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{port}"))
        .await
        .expect("a WebDriver session in Chromium")
}

async fn js(c: &Client, script: &str) -> Value {
    c.execute(script, vec![]).await.unwrap_or_else(|e| panic!("{script}: {e}"))
}

/// Waits until `script` returns true.
async fn until(c: &Client, script: &str, what: &str) {
    let t0 = Instant::now();
    while js(c, script).await != Value::Bool(true) {
        let err = js(c, "return window.rmcr ? window.rmcr.lastError : null").await;
        assert!(t0.elapsed() < Duration::from_secs(120), "timed out waiting for {what}; last error {err}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Types `value` into the number input `id` and leaves it (a `change` event).
async fn type_into(c: &Client, id: &str, value: &str) {
    let el = c.find(Locator::Id(id)).await.unwrap();
    el.clear().await.unwrap();
    el.send_keys(&format!("{value}\u{E004}")).await.unwrap();
}

/// `rmcr simulate FILE --json`.
fn simulate(path: &Path) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_rmcr")).arg("simulate").arg(path).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn page_follows_mrm1_to_its_attach_in_chromium() {
    if std::env::var_os("RMCR_SKIP_BROWSER").is_some() {
        eprintln!("SKIPPED the browser test (RMCR_SKIP_BROWSER is set); CI runs it");
        return;
    }
    let (Some(chromium), Some(driver)) =
        (on_path("RMCR_CHROMIUM", &["chromium", "chromium-browser"]), on_path("RMCR_CHROMEDRIVER", &["chromedriver"]))
    else {
        panic!(
            "the browser test needs chromium and chromedriver: run scripts/test (it installs Debian's chromium and \
             chromium-driver), or set RMCR_CHROMIUM / RMCR_CHROMEDRIVER, or RMCR_SKIP_BROWSER=1 to skip it"
        );
    };
    let out = out_dir();
    let profile = out.join("profile");
    let _ = std::fs::remove_dir_all(&profile);
    let (_server, url) = start_server();
    let (_driver, port) = start_driver(&driver);
    let c = browser(&chromium, port, &profile).await;
    c.goto(&url).await.unwrap();
    until(&c, "return !!(window.rmcr && window.rmcr.idle() && window.rmcr.state)", "the first state").await;
    let tip0 = js(&c, "return window.rmcr.state.equilibrium.tip.position_mm").await;

    // psi of MRM-1: 0 → −225° in steps of −10° (the last −5°), at 4 mT along +y
    let values: Vec<f64> = (1..=22).map(|k| -10.0 * k as f64).chain([-225.0]).collect();
    for v in &values {
        type_into(&c, "psi-MRM-1", &format!("{v}")).await;
        until(&c, &format!("return window.rmcr.idle() && window.rmcr.state.moves > 0 && window.rmcr.state.controls.psi.find(p => p.module === 'MRM-1').psi_deg === {v:?}"), &format!("psi {v}")).await;
    }
    let state = js(&c, "return window.rmcr.state").await;
    assert_eq!(state["moves"].as_u64(), Some(values.len() as u64), "one move per step typed");

    // the drawn tip moved
    let drawn = js(&c, "const t = document.getElementById('tip'); return [Number(t.getAttribute('cx')), -Number(t.getAttribute('cy'))]").await;
    let tip = &state["equilibrium"]["tip"]["position_mm"];
    let moved = ((tip[0].as_f64().unwrap() - tip0[0].as_f64().unwrap()).powi(2)
        + (tip[1].as_f64().unwrap() - tip0[1].as_f64().unwrap()).powi(2))
    .sqrt();
    assert!(moved > 30.0, "the tip moved {moved} mm");
    for i in 0..2 {
        assert!((drawn[i].as_f64().unwrap() - tip[i].as_f64().unwrap()).abs() < 1e-3, "drawn {drawn} vs {tip}");
    }

    // the event log shows the attach, at its control value
    let rows = c.find_all(Locator::Css("#events tr[data-kind=attach]")).await.unwrap();
    assert!(!rows.is_empty(), "an attach row in the event log");
    let row = rows[0].text().await.unwrap();
    assert!(row.contains("attach") && row.contains("psi MRM-1 = -21"), "{row}");

    // the same path as a scenario: rmcr simulate reaches the state the page shows
    let steps: String = values
        .iter()
        .enumerate()
        .map(|(i, v)| format!("[[steps]]\nname = \"s{i}\"\nreprogram = {{ module = \"MRM-1\", to_deg = {v:?} }}\n"))
        .collect();
    let file = out.join("same-path.toml");
    std::fs::write(
        &file,
        format!("robot = \"paper-rmcr\"\nmodel = \"rod\"\n[field]\nmagnitude_mt = 4.0\nangle_deg = 90.0\n{steps}"),
    )
    .unwrap();
    let sim = simulate(&file);
    let last = sim["frames"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(state["equilibrium"]["tip"]["position_mm"], last["tip"]["position_mm"]);
    assert_eq!(state["equilibrium"]["tip"]["angle_deg"], last["tip"]["angle_deg"]);
    for (m, f) in state["equilibrium"]["modules"].as_array().unwrap().iter().zip(last["modules"].as_array().unwrap()) {
        assert_eq!(m["center_mm"], f["center_mm"]);
    }
    let page_events = js(&c, "return window.rmcr.events.map(e => [e.kind, e.value])").await;
    let sim_events: Vec<Value> =
        sim["events"].as_array().unwrap().iter().map(|e| json!([e["kind"], e["value"]])).collect();
    assert_eq!(page_events.as_array().unwrap(), &sim_events);
    // ... and the readouts print it
    let shown = c.find(Locator::Id("tip-angle")).await.unwrap().text().await.unwrap();
    let angle = last["tip"]["angle_deg"].as_f64().unwrap();
    assert!((shown.parse::<f64>().unwrap() - angle).abs() <= 0.0005 + 1e-9, "{shown} vs {angle}");

    // the page's own export of its slider history replays to the same state
    let exported = c
        .execute_async(
            "const done = arguments[arguments.length - 1]; fetch(document.getElementById('export-toml').href).then(r => r.text()).then(done)",
            vec![],
        )
        .await
        .unwrap();
    let file = out.join("exported.toml");
    std::fs::write(&file, exported.as_str().unwrap()).unwrap();
    let sim2 = simulate(&file);
    assert_eq!(sim2["frames"].as_array().unwrap().last().unwrap()["tip"], last["tip"]);

    // speed: request + redraw of the 10° steps, as the page measured them
    let timings = js(&c, "return window.rmcr.timings").await;
    // every step but the last is 10° (10 increments, or 11 where 10° / 1° rounds up, as in simulate)
    let ten: Vec<&Value> = timings.as_array().unwrap().iter().filter(|t| t["value"] != -225.0).collect();
    let ms: Vec<f64> = ten.iter().map(|t| t["ms"].as_f64().unwrap()).collect();
    let server: Vec<f64> = ten.iter().map(|t| t["server_ms"].as_f64().unwrap()).collect();
    let worst = ms.iter().copied().fold(0.0, f64::max);
    eprintln!(
        "serve_browser: 10° psi step (rod, paper robot, {} build): request + redraw median {:.1} ms, max {:.1} ms over {} steps (server solve median {:.1} ms)",
        if cfg!(debug_assertions) { "debug" } else { "release" },
        median(ms.clone()),
        worst,
        ms.len(),
        median(server)
    );
    assert_eq!(ms.len(), 22);

    let png = c.screenshot().await.unwrap();
    std::fs::write(out.join("serve.png"), &png).unwrap();
    if std::env::var_os("RMCR_UPDATE_SCREENSHOT").is_some() {
        std::fs::write(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/img/serve.png"), &png).unwrap();
    }

    // a broken robot file: its error, by file, line and key
    let broken = out.join("broken.toml");
    std::fs::write(&broken, "name = \"broken\"\n\n[[parts]]\nkind = \"segment\"\nname = \"s\"\nlength_mm = -3.0\n")
        .unwrap();
    let input = c.find(Locator::Id("robot-file")).await.unwrap();
    input.send_keys(&broken.display().to_string()).await.unwrap();
    until(&c, "return !document.getElementById('robot-error').hidden", "the robot file's error").await;
    let error = c.find(Locator::Id("robot-error")).await.unwrap().text().await.unwrap();
    assert!(error.contains("broken.toml") && error.contains("line 6") && error.contains("length_mm"), "{error}");
    // the session keeps its robot
    assert_eq!(js(&c, "return window.rmcr.state.robot.name").await, "paper-rmcr");
    std::fs::write(out.join("serve-robot-error.png"), c.screenshot().await.unwrap()).unwrap();
    eprintln!("serve_browser: screenshots in {}", out.display());
    c.close().await.unwrap();
}
