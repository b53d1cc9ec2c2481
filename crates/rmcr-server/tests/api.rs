//! The API over real HTTP on 127.0.0.1: malformed and oversized requests, out-of-range
//! values, unknown names, many concurrent sessions, the session limit, exports that
//! `rmcr simulate` replays, and streamed playback. Every answer is checked.

use rmcr::models::ModelKind;
use rmcr::scenario::simulate;
use rmcr_server::{Limits, ServerConfig};
use serde_json::{Value, json};
use std::net::SocketAddr;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// `x` as it reads back from JSON: serde_json's default float parsing may round the last
/// bit, so a number compared with one parsed from an answer goes through the same text.
fn j(x: f64) -> f64 {
    serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap()
}

async fn server(limits: Limits) -> SocketAddr {
    let mut config = ServerConfig::new(None, None).unwrap();
    config.limits = limits;
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, rmcr_server::router(config)).await.unwrap() });
    addr
}

struct Answer {
    status: u16,
    head: String,
    body: Vec<u8>,
}

impl Answer {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
    /// An error answer: the status, a JSON body with a message containing `needle`.
    fn error(&self, status: u16, needle: &str) -> Value {
        assert_eq!(self.status, status, "{}", self.text());
        let v = self.json();
        let msg = v["error"].as_str().unwrap_or_else(|| panic!("no error message: {v}"));
        assert!(msg.contains(needle), "{msg:?} does not contain {needle:?}");
        v
    }
}

/// One HTTP/1.1 request on its own connection (raw, so that anything can be sent).
async fn raw(addr: SocketAddr, request: &[u8]) -> Answer {
    let mut s = TcpStream::connect(addr).await.unwrap();
    s.write_all(request).await.unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).await.unwrap();
    let split = buf.windows(4).position(|w| w == b"\r\n\r\n").expect("a header");
    let head = String::from_utf8_lossy(&buf[..split]).into_owned();
    let mut body = buf[split + 4..].to_vec();
    if head.to_ascii_lowercase().contains("transfer-encoding: chunked") {
        body = dechunk(&body);
    }
    let status = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    Answer { status, head, body }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let eol = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let n = usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + n]);
        b = &b[eol + 2 + n + 2..];
    }
}

async fn call(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> Answer {
    let mut req = format!(
        "{method} {path} HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )
    .into_bytes();
    req.extend_from_slice(body);
    raw(addr, &req).await
}

async fn post(addr: SocketAddr, path: &str, body: Value) -> Answer {
    call(addr, "POST", path, body.to_string().as_bytes()).await
}

async fn session(addr: SocketAddr, model: &str) -> (String, Value) {
    let a = post(addr, "/api/sessions", json!({ "model": model })).await;
    assert_eq!(a.status, 201, "{}", a.text());
    let v = a.json();
    (v["session"].as_str().unwrap().to_string(), v)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_get_4xx_with_a_message() {
    let addr = server(Limits::default()).await;
    let (id, state) = session(addr, "pcc").await;
    assert_eq!(state["model"], "pcc");
    assert_eq!(state["controls"]["field_mt"], 4.0);
    let mv = format!("/api/sessions/{id}/move");

    call(addr, "POST", &mv, b"{\"field_mt\": ").await.error(400, "EOF");
    call(addr, "POST", &mv, b"\xff\xfe not json").await.error(400, "not what this route takes");
    post(addr, &mv, json!({ "field_tesla": 4.0 })).await.error(400, "unknown field `field_tesla`");
    post(addr, &mv, json!({ "field_mt": "four" })).await.error(400, "invalid type");
    post(addr, &mv, json!({})).await.error(422, "needs field_mt, field_deg or psi_deg");
    post(addr, &mv, json!({ "field_mt": 60.0 })).await.error(422, "field_mt = 60 is out of range");
    post(addr, &mv, json!({ "field_mt": -0.5 })).await.error(422, "out of range");
    post(addr, &mv, json!({ "field_deg": 1e300 })).await.error(422, "field_deg");
    post(addr, &mv, json!({ "psi_deg": { "MRM-9": -90.0 } }))
        .await
        .error(422, "unknown module 'MRM-9'; valid: MRM-2, MRM-1");
    post(addr, &mv, json!({ "psi_deg": { "MRM-1": -90.0, "MRM-2": 0.0 } })).await.error(422, "exactly one module");
    post(addr, &mv, json!({ "psi_deg": { "MRM-1": -90.0 }, "field_mt": 3.0 })).await.error(422, "not both");
    let big = vec![b' '; 300 * 1024];
    call(addr, "POST", &mv, &big).await.error(413, "larger than the limit of 256 KiB");
    post(addr, "/api/sessions/nope/move", json!({ "field_mt": 1.0 })).await.error(404, "no session 'nope'");
    call(addr, "GET", "/api/nothing", b"").await.error(404, "no such API route");
    assert_eq!(call(addr, "GET", &mv, b"").await.status, 405);
    post(addr, &format!("/api/sessions/{id}/model"), json!({ "model": "fem" })).await.error(422, "unknown model 'fem'");
    post(addr, &format!("/api/sessions/{id}/play"), json!({ "scenario": "mrm1-heat-cool" }))
        .await
        .error(422, "heats an SMA spring");
    post(addr, &format!("/api/sessions/{id}/play"), json!({ "scenario": "dance" }))
        .await
        .error(422, "unknown scenario 'dance'");
    // a request that is not HTTP at all
    let a = raw(addr, b"HELLO\r\n\r\n").await;
    assert_eq!(a.status, 400, "{}", a.head);

    // a broken robot file: its error names the file, the line and the key
    let toml = "name = \"broken\"\n\n[[parts]]\nkind = \"segment\"\nname = \"s\"\nlength_mm = -3.0\n";
    let robot = format!("/api/sessions/{id}/robot");
    let e = post(addr, &robot, json!({ "file_name": "/tmp/x/broken.toml", "toml": toml }))
        .await
        .error(422, "broken.toml:6");
    assert_eq!(
        (e["kind"].as_str(), e["file"].as_str(), e["line"].as_u64()),
        (Some("robot_file"), Some("broken.toml"), Some(6))
    );
    assert!(e["key"].as_str().unwrap().contains("length_mm"), "{e}");
    post(addr, &robot, json!({ "builtin": "paper-rmcr", "toml": toml })).await.error(422, "either builtin");

    // after all that the session is where it was, and still answers
    let a = call(addr, "GET", &format!("/api/sessions/{id}"), b"").await;
    assert_eq!(a.status, 200);
    assert_eq!(a.json()["equilibrium"], state["equilibrium"]);
    assert_eq!(a.json()["moves"], 0);

    // the MCR's magnets are fixed
    let (mcr, _) = session(addr, "pcc").await;
    let a = post(addr, &format!("/api/sessions/{mcr}/robot"), json!({ "builtin": "paper-mcr" })).await;
    assert_eq!((a.status, a.json()["robot"]["name"].as_str()), (200, Some("paper-mcr")));
    post(addr, &format!("/api/sessions/{mcr}/move"), json!({ "psi_deg": { "MRM-1": 10.0 } }))
        .await
        .error(422, "module 'MRM-1' is not reprogrammable");
}

fn psi_of(state: &Value, module: &str) -> f64 {
    state["controls"]["psi"].as_array().unwrap().iter().find(|p| p["module"] == module).unwrap()["psi_deg"]
        .as_f64()
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_sessions_do_not_disturb_each_other() {
    let addr = server(Limits { sessions: 40, ..Limits::default() }).await;
    let tasks: Vec<_> = (0..24)
        .map(|i| {
            tokio::spawn(async move {
                let (id, _) = session(addr, if i % 2 == 0 { "pcc" } else { "rod" }).await;
                let psi = -5.0 - i as f64;
                let a = post(addr, &format!("/api/sessions/{id}/move"), json!({ "psi_deg": { "MRM-1": psi } })).await;
                assert_eq!(a.status, 200, "{}", a.text());
                let v = a.json();
                let n = v["step"]["increments"].as_u64().unwrap();
                assert!(n == 5 + i as u64 || n == 6 + i as u64, "{n} increments for {psi}°");
                (id, psi, v["state"]["equilibrium"]["tip"].clone())
            })
        })
        .collect();
    let mut results = Vec::new();
    for t in tasks {
        results.push(t.await.unwrap());
    }
    for (id, psi, tip) in &results {
        let v = call(addr, "GET", &format!("/api/sessions/{id}"), b"").await.json();
        assert_eq!(psi_of(&v, "MRM-1"), *psi);
        assert_eq!(&v["equilibrium"]["tip"], tip);
        assert_eq!(v["moves"], 1);
    }
    // distinct psi give distinct shapes
    assert_ne!(results[0].2, results[2].2);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sessions_are_bounded() {
    let addr = server(Limits { sessions: 3, ..Limits::default() }).await;
    let mut ids = Vec::new();
    for _ in 0..3 {
        ids.push(session(addr, "pcc").await.0);
    }
    post(addr, "/api/sessions", json!({})).await.error(503, "too many sessions (3 open, the limit)");
    let a = call(addr, "DELETE", &format!("/api/sessions/{}", ids[0]), b"").await;
    assert_eq!((a.status, a.json()["closed"].as_bool()), (200, Some(true)));
    session(addr, "pcc").await;
    call(addr, "GET", &format!("/api/sessions/{}", ids[0]), b"").await.error(404, "no session");
}

/// The exported scenario, run by `rmcr simulate`'s library call, ends in the session's state.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn exported_path_replays_to_the_same_state() {
    let addr = server(Limits::default()).await;
    let (id, _) = session(addr, "rod").await;
    let mv = format!("/api/sessions/{id}/move");
    for body in [
        json!({ "psi_deg": { "MRM-1": -40.0 } }),
        json!({ "field_deg": 60.5 }),
        json!({ "field_mt": 5.25 }),
        json!({ "psi_deg": { "MRM-1": -95.0 } }),
    ] {
        assert_eq!(post(addr, &mv, body).await.status, 200);
    }
    // a move to where it already is adds nothing
    assert_eq!(post(addr, &mv, json!({ "field_mt": 5.25 })).await.json()["step"]["increments"], 0);
    let state = call(addr, "GET", &format!("/api/sessions/{id}"), b"").await.json();
    assert_eq!(state["moves"], 4);
    let a = call(addr, "GET", &format!("/api/sessions/{id}/export/scenario.toml"), b"").await;
    assert_eq!(a.status, 200);
    assert!(a.head.contains("attachment"), "{}", a.head);
    let sc = rmcr::scenario::file::from_toml_str(&a.text(), "<export>", None).unwrap();
    let sim = simulate::run(&sc, ModelKind::Rod).unwrap();
    let last = sim.frames.last().unwrap();
    let tip = &state["equilibrium"]["tip"];
    assert_eq!(tip["position_mm"][0].as_f64().unwrap(), j(last.tip.position_mm[0]));
    assert_eq!(tip["position_mm"][1].as_f64().unwrap(), j(last.tip.position_mm[1]));
    assert_eq!(tip["angle_deg"].as_f64().unwrap(), j(last.tip.angle_deg));

    let j = call(addr, "GET", &format!("/api/sessions/{id}/export/state.json"), b"").await;
    assert_eq!(j.json()["path"]["moves"].as_array().unwrap().len(), 4);
    // the library alone has no drawing: the SVG export says so (the CLI provides it)
    call(addr, "GET", &format!("/api/sessions/{id}/export/robot.svg"), b"").await.error(404, "draws no SVG");

    // switching the model follows the same path again under pcc
    let p = post(addr, &format!("/api/sessions/{id}/model"), json!({ "model": "pcc" })).await.json();
    let sim = simulate::run(&sc, ModelKind::Pcc).unwrap();
    assert_eq!(
        p["equilibrium"]["tip"]["position_mm"][0].as_f64().unwrap(),
        sim.frames.last().unwrap().tip.position_mm[0]
    );
    assert_eq!(p["moves"], 4);
}

/// Playback streams one line per frame, as many frames as `rmcr simulate` writes, and
/// ends in its final state.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn playback_streams_the_scenario_frames() {
    let addr = server(Limits::default()).await;
    let (id, _) = session(addr, "pcc").await;
    let a = post(addr, &format!("/api/sessions/{id}/play"), json!({ "scenario": "paper-sequence" })).await;
    assert_eq!(a.status, 200);
    assert!(a.head.contains("application/x-ndjson"), "{}", a.head);
    let lines: Vec<Value> = a.text().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[0]["type"], "start");
    assert_eq!(lines.last().unwrap()["type"], "end", "{}", lines.last().unwrap());
    let frames: Vec<&Value> = lines.iter().filter(|l| l["type"] == "frame").collect();
    let sim = simulate::run(&rmcr::scenario::Scenario::builtin("paper-sequence").unwrap(), ModelKind::Pcc).unwrap();
    assert_eq!(frames.len(), sim.frames.len());
    for (i, (f, s)) in frames.iter().zip(&sim.frames).enumerate().step_by(50) {
        assert_eq!(f["equilibrium"]["tip"]["position_mm"][0].as_f64().unwrap(), j(s.tip.position_mm[0]), "frame {i}");
        assert_eq!(f["step"].as_str().unwrap(), s.step);
    }
    let end = lines.last().unwrap();
    assert_eq!(end["equilibrium"]["tip"]["angle_deg"].as_f64().unwrap(), j(sim.summary.final_tip_angle_deg));
    assert_eq!(end["moves"].as_u64().unwrap() as usize, sim.steps.len());
    // the session now is the scenario's path
    let state = call(addr, "GET", &format!("/api/sessions/{id}"), b"").await.json();
    assert_eq!(state["equilibrium"], end["equilibrium"]);
}
