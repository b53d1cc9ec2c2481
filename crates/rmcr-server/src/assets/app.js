// The page's behaviour: one session per tab; every slider move is sent as one move (the
// latest value wins while a move is being followed); scenario playback reads the streamed
// frames (NDJSON) and animates them. `window.rmcr` holds the state for scripts and tests.
"use strict";

const $ = (id) => document.getElementById(id);
const rmcr = (window.rmcr = {
  session: null, state: null, info: null, trace: [], events: [], timings: [],
  inflight: false, pending: null, playing: false, lastError: null,
  idle() { return !this.inflight && !this.pending && !this.playing && this.session !== null; },
});

class ApiFailure extends Error {
  constructor(status, body) { super(body.error || `HTTP ${status}`); this.status = status; this.body = body; }
}

async function api(path, body, signal) {
  const opts = body === undefined ? { method: "GET" } : { method: "POST", body: JSON.stringify(body), headers: { "Content-Type": "application/json" } };
  if (signal) opts.signal = signal;
  const r = await fetch(path, opts);
  if (!r.ok) {
    let b; try { b = await r.json(); } catch { b = { error: `HTTP ${r.status}` }; }
    throw new ApiFailure(r.status, b);
  }
  return r;
}
const sessionPath = (p) => `/api/sessions/${rmcr.session}${p}`;

function banner(msg, kind) {
  const b = $("banner");
  if (!msg) { b.hidden = true; return; }
  b.className = "banner" + (kind === "info" ? " info" : "");
  b.textContent = msg;
  b.hidden = false;
}

function fail(e) {
  rmcr.lastError = e.body || { error: String(e) };
  if (e.status === 404 && e.body && e.body.kind === "not_found" && /session/.test(e.message)) {
    banner(`${e.message}`);
    const a = document.createElement("button");
    a.textContent = "Start a new session";
    a.onclick = () => location.reload();
    $("banner").append(" ", a);
  } else {
    banner(e.message);
  }
}

// ---- drawing and readouts ------------------------------------------------------------

function render() {
  const st = rmcr.state;
  if (!st) return;
  const eq = st.equilibrium;
  RMCR_DRAW.draw($("drawing"), st.robot, eq, st.controls, rmcr.trace);
  $("tip-x").textContent = eq.tip.position_mm[0].toFixed(3);
  $("tip-y").textContent = eq.tip.position_mm[1].toFixed(3);
  $("tip-angle").textContent = eq.tip.angle_deg.toFixed(3);
  $("eig").textContent = eq.min_eigenvalue === undefined ? "–" : eq.min_eigenvalue.toExponential(3);
  $("residual").textContent = eq.residual.toExponential(2);
  $("moves").textContent = st.moves;
  const badge = $("badge");
  const [cls, label] = !eq.converged ? ["failed", "not converged"] : eq.stable ? ["stable", "stable"] : ["unstable", "UNSTABLE"];
  badge.className = `badge ${cls}`;
  badge.textContent = label;
  badge.title = eq.min_eigenvalue === undefined ? "" : `smallest Hessian eigenvalue ${eq.min_eigenvalue.toExponential(3)} N·mm/rad²`;
  $("robot-name").textContent = st.robot.name;
  $("model").value = st.model;
  $("contacts").innerHTML = (eq.contacts || []).map((c) =>
    `<tr><td>${c.a}–${c.b}</td><td>${c.gap_mm.toFixed(4)}</td><td>${c.normal_force_mn.toFixed(3)}</td></tr>`).join("") ||
    `<tr><td colspan="3" class="muted">none</td></tr>`;
}

function fmtEvent(e) {
  const v = e.unit === "deg" ? `${e.value.toFixed(2)}°` : `${e.value.toFixed(3)} ${e.unit}`;
  const who = e.modules ? ` (${e.modules.join("–")})` : "";
  return `${e.control} = ${v}${who}`;
}

function renderEvents() {
  const rows = rmcr.events.slice(-300).reverse().map((e) =>
    `<tr data-kind="${e.kind}"><td>${e.move}</td><td class="kind">${e.kind}</td><td>${fmtEvent(e)}</td></tr>`);
  $("events").innerHTML = rows.join("");
  $("no-events").hidden = rmcr.events.length > 0;
}

// ---- controls ------------------------------------------------------------------------

function controlPair(id, label, unit, min, max, step, nmin, nmax, attrs) {
  return `<div class="control${attrs.fixed ? " fixed" : ""}">
    <label for="${id}-range">${label} <span class="unit">${unit}</span></label>
    <input id="${id}-range" type="range" min="${min}" max="${max}" step="${step}" ${attrs.data}${attrs.fixed ? " disabled" : ""}>
    <input id="${id}" type="number" min="${nmin}" max="${nmax}" step="${step}" ${attrs.data}${attrs.fixed ? " disabled" : ""}>
  </div>`;
}

function buildModules(robot) {
  const lim = rmcr.info ? rmcr.info.limits.angle_deg : 720;
  $("modules").innerHTML = robot.modules.map((m) => controlPair(`psi-${m.name}`, `${m.name} psi`,
    m.reprogrammable ? `° · ${m.moment_ma_m2.toFixed(1)} mA·m²` : "° · fixed magnet", -360, 360, 1, -lim, lim,
    { data: `data-control="psi" data-module="${m.name}"`, fixed: !m.reprogrammable })).join("");
  wire($("modules"));
}

function inputsFor(control, module) {
  const sel = control === "psi" ? `[data-control="psi"][data-module="${CSS.escape(module)}"]` : `[data-control="${control}"]`;
  return document.querySelectorAll(sel);
}

function showControls(c) {
  const set = (control, module, value, digits) => inputsFor(control, module).forEach((el) => {
    if (el !== document.activeElement || el.type === "range") {
      if (rmcr.pending && rmcr.pending.control === control && rmcr.pending.module === module) return;
      el.value = Number(value.toFixed(digits));
    }
  });
  set("field_mt", null, c.field_mt, 3);
  set("field_deg", null, c.field_deg, 3);
  c.psi.forEach((p) => set("psi", p.module, p.psi_deg, 3));
}

function wire(root) {
  root.querySelectorAll("input[data-control]").forEach((el) => {
    const handler = () => {
      const v = Number(el.value);
      if (el.value === "" || !Number.isFinite(v)) return;
      inputsFor(el.dataset.control, el.dataset.module).forEach((o) => { if (o !== el) o.value = v; });
      requestMove(el.dataset.control, el.dataset.module || null, v);
    };
    el.addEventListener(el.type === "range" ? "input" : "change", handler);
  });
}

// ---- moves ---------------------------------------------------------------------------

function requestMove(control, module, value) {
  if (rmcr.playing) return;
  rmcr.pending = { control, module, value };
  if (!rmcr.inflight) sendMove();
}

async function sendMove() {
  const p = rmcr.pending;
  rmcr.pending = null;
  if (!p) return;
  rmcr.inflight = true;
  $("busy").hidden = false;
  const body = p.control === "psi" ? { psi_deg: { [p.module]: p.value } } : { [p.control]: p.value };
  const t0 = performance.now();
  try {
    const r = await (await api(sessionPath("/move"), body)).json();
    rmcr.state = r.state;
    rmcr.trace.push(...r.step.trace_mm);
    rmcr.events.push(...r.step.events.map((e) => ({ move: r.step.move, ...e })));
    render();
    if (r.step.events.length) renderEvents();
    const ms = performance.now() - t0;
    rmcr.timings.push({ ms, server_ms: r.step.solve_ms, increments: r.step.increments, control: p.control, value: p.value });
    $("timing").textContent = `${ms.toFixed(1)} ms (solve ${r.step.solve_ms.toFixed(1)} ms, ${r.step.increments} incr.)`;
    banner(null);
  } catch (e) {
    fail(e);
    if (rmcr.state) showControls(rmcr.state.controls);
  } finally {
    rmcr.inflight = false;
    $("busy").hidden = true;
    if (rmcr.pending) sendMove();
    else if (rmcr.state) showControls(rmcr.state.controls);
  }
}

function applyFull(state) {
  const rebuild = !rmcr.state || rmcr.state.robot.name !== state.robot.name ||
    JSON.stringify(rmcr.state.robot.modules) !== JSON.stringify(state.robot.modules);
  rmcr.state = state;
  rmcr.trace = state.trace_mm || [];
  rmcr.events = state.events || [];
  if (rebuild) buildModules(state.robot);
  showControls(state.controls);
  render();
  renderEvents();
}

async function whole(path, body) {
  if (rmcr.playing) return;
  try {
    applyFull(await (await api(sessionPath(path), body)).json());
    banner(null);
  } catch (e) { fail(e); if (rmcr.state) render(); }
}

// ---- playback ------------------------------------------------------------------------

let playAbort = null;

async function play() {
  if (rmcr.playing || rmcr.inflight) return;
  const name = $("scenario").value;
  rmcr.playing = true;
  playAbort = new AbortController();
  setPlaying(true);
  const queue = [];
  let done = false, animating = false, frames = 0;
  const step = () => {
    const speed = Number($("speed").value);
    let last = null;
    for (let k = 0; k < speed && queue.length; k++) {
      const item = queue.shift();
      if (item.type === "frame") {
        last = item; frames++;
        rmcr.trace.push(item.equilibrium.tip.position_mm);
        if (rmcr.trace.length > 20000) rmcr.trace.shift();
      } else if (item.type === "event") {
        rmcr.events.push({ move: item.event.move, ...item.event });
        renderEvents();
      } else if (item.type === "start") {
        rmcr.trace = []; rmcr.events = []; renderEvents();
        rmcr.state = { ...rmcr.state, robot: item.robot, model: item.model };
        buildModules(item.robot);
      } else if (item.type === "error") {
        fail({ message: item.error, body: item });
      } else if (item.type === "end") {
        applyFull(item);
        $("play-status").textContent = `${name}: ${frames} frames`;
      }
      if (item.type === "frame") $("play-status").textContent = `${item.step} · frame ${frames}`;
    }
    if (last) {
      rmcr.state = { ...rmcr.state, equilibrium: last.equilibrium, controls: last.controls };
      showControls(last.controls);
      render();
    }
    if (queue.length || !done) requestAnimationFrame(step);
    else { animating = false; finish(); }
  };
  const finish = () => { rmcr.playing = false; setPlaying(false); };
  try {
    const r = await api(sessionPath("/play"), { scenario: name }, playAbort.signal);
    const reader = r.body.getReader();
    const dec = new TextDecoder();
    let buf = "";
    for (;;) {
      const { value, done: end } = await reader.read();
      if (end) break;
      buf += dec.decode(value, { stream: true });
      let i;
      while ((i = buf.indexOf("\n")) >= 0) {
        const lineText = buf.slice(0, i);
        buf = buf.slice(i + 1);
        if (lineText.trim()) queue.push(JSON.parse(lineText));
      }
      if (!animating) { animating = true; requestAnimationFrame(step); }
    }
    done = true;
    if (!animating) finish();
  } catch (e) {
    done = true; queue.length = 0;
    if (e.name === "AbortError") {
      banner("Playback stopped: the session keeps the steps completed.", "info");
      try { applyFull(await (await api(sessionPath(""))).json()); } catch (e2) { fail(e2); }
    } else fail(e);
    if (!animating) finish();
  }
}

function setPlaying(on) {
  $("play").disabled = on; $("stop").disabled = !on;
  document.querySelectorAll("#controls input, #reset, #model, #robot-builtin").forEach((el) => {
    if (el.closest(".control.fixed")) return;
    el.disabled = on;
  });
}

// ---- robot files ---------------------------------------------------------------------

async function loadRobotFile(file) {
  const box = $("robot-error");
  box.hidden = true;
  const text = await file.text();
  try {
    applyFull(await (await api(sessionPath("/robot"), { file_name: file.name, toml: text })).json());
    banner(`Loaded ${file.name}.`, "info");
  } catch (e) {
    const b = e.body || {};
    const where = [b.file, b.line ? `line ${b.line}` : null, b.key ? `key ${b.key}` : null].filter(Boolean).join(", ");
    box.textContent = (where ? `${where}\n` : "") + e.message;
    box.hidden = false;
    rmcr.lastError = b;
  }
}

// ---- start ---------------------------------------------------------------------------

async function start() {
  try {
    rmcr.info = await (await api("/api/info")).json();
    $("scenario").innerHTML = rmcr.info.scenarios.map((s) => `<option>${s.name}</option>`).join("");
    $("robot-builtin").innerHTML = `<option value="">built-in robot…</option>` + rmcr.info.robots.map((r) => `<option>${r}</option>`).join("");
    $("field-mt").max = rmcr.info.limits.field_mt;
    const state = await (await api("/api/sessions", {})).json();
    rmcr.session = state.session;
    for (const [id, file] of [["export-json", "state.json"], ["export-svg", "robot.svg"], ["export-toml", "scenario.toml"]]) {
      $(id).href = sessionPath(`/export/${file}`);
    }
    $("export-svg").hidden = !rmcr.info.svg_export;
    applyFull(state);
  } catch (e) { fail(e); }
}

wire($("controls"));
$("reset").onclick = () => whole("/reset", {});
$("model").onchange = (ev) => whole("/model", { model: ev.target.value });
$("robot-builtin").onchange = (ev) => { if (ev.target.value) whole("/robot", { builtin: ev.target.value }); ev.target.value = ""; };
$("robot-file").onchange = (ev) => { if (ev.target.files[0]) loadRobotFile(ev.target.files[0]); ev.target.value = ""; };
$("play").onclick = play;
$("stop").onclick = () => playAbort && playAbort.abort();
window.addEventListener("pagehide", () => { if (rmcr.session) navigator.sendBeacon(sessionPath("/close")); });
start();
