// Draws one equilibrium to scale into an <svg>: world millimetres (y up) map to the
// viewBox (y down) as (x, -y). The view is fixed for a robot: a square around the base
// that holds every shape the robot can take (its length in every direction), so the
// picture does not jump as the robot moves.
"use strict";

const RMCR_DRAW = (() => {
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
  const f = (x) => x.toFixed(3);
  const pt = (p) => `${f(p[0])},${f(-p[1])}`;
  const rad = (d) => (d * Math.PI) / 180;

  function view(robot) {
    const r = robot.length_mm * 1.04 + 10;
    const [bx, by] = robot.base_mm;
    return { x0: bx - r, x1: bx + r, y0: by - r, y1: by + r, r, font: r * 0.032 };
  }

  function arrow(from, angleDeg, len, color, width, head) {
    const a = rad(angleDeg);
    const to = [from[0] + len * Math.cos(a), from[1] + len * Math.sin(a)];
    const h = head ?? Math.min(Math.max(len * 0.3, width * 3), len * 0.6);
    const back = [to[0] - h * Math.cos(a), to[1] - h * Math.sin(a)];
    const n = [-Math.sin(a) * h * 0.42, Math.cos(a) * h * 0.42];
    return `<line x1="${f(from[0])}" y1="${f(-from[1])}" x2="${f(back[0])}" y2="${f(-back[1])}" stroke="${color}" stroke-width="${f(width)}"/>` +
      `<polygon points="${pt(to)} ${pt([back[0] + n[0], back[1] + n[1]])} ${pt([back[0] - n[0], back[1] - n[1]])}" fill="${color}"/>`;
  }

  function text(at, s, size, anchor, cls) {
    return `<text x="${f(at[0])}" y="${f(-at[1])}" font-size="${f(size)}" text-anchor="${anchor || "start"}"${cls ? ` class="${cls}"` : ""}>${esc(s)}</text>`;
  }

  function grid(v) {
    let g = "";
    const step = v.r > 120 ? 20 : 10;
    for (let x = Math.ceil(v.x0 / step) * step; x <= v.x1; x += step) {
      g += `<line x1="${f(x)}" y1="${f(-v.y0)}" x2="${f(x)}" y2="${f(-v.y1)}" class="${x === 0 ? "axis" : "grid"}"/>`;
    }
    for (let y = Math.ceil(v.y0 / step) * step; y <= v.y1; y += step) {
      g += `<line x1="${f(v.x0)}" y1="${f(-y)}" x2="${f(v.x1)}" y2="${f(-y)}" class="${y === 0 ? "axis" : "grid"}"/>`;
    }
    return g;
  }

  /// The whole picture: robot (its `RobotView`), equilibrium, controls, tip trace.
  function draw(svg, robot, eq, controls, trace) {
    const v = view(robot);
    const fs = v.font;
    svg.setAttribute("viewBox", `${f(v.x0)} ${f(-v.y1)} ${f(v.x1 - v.x0)} ${f(v.y1 - v.y0)}`);
    let s = `<style>
      .grid{stroke:#e6e9ef;stroke-width:${f(v.r * 0.002)}} .axis{stroke:#c9ced8;stroke-width:${f(v.r * 0.004)}}
      text{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;fill:#1d2430} .dim{fill:#6b7382}
    </style>`;
    s += grid(v);
    s += `<circle cx="${f(robot.base_mm[0])}" cy="${f(-robot.base_mm[1])}" r="${f(robot.length_mm)}" fill="none" stroke="#d5dae3" stroke-dasharray="${f(fs * 0.6)} ${f(fs * 0.6)}" stroke-width="${f(v.r * 0.003)}"/>`;
    // base clamp
    const ba = rad(robot.base_angle_deg);
    const b = robot.base_mm;
    const cl = Math.max(robot.rod_diameter_mm * 1.8, 4);
    s += `<line x1="${f(b[0] - cl * Math.sin(ba))}" y1="${f(-(b[1] + cl * Math.cos(ba)))}" x2="${f(b[0] + cl * Math.sin(ba))}" y2="${f(-(b[1] - cl * Math.cos(ba)))}" stroke="#555" stroke-width="${f(robot.rod_diameter_mm * 0.6)}" stroke-linecap="round"/>`;
    // tip trace
    if (trace && trace.length > 1) {
      s += `<polyline id="trace" points="${trace.map(pt).join(" ")}" fill="none" stroke="#5b8def" stroke-opacity="0.55" stroke-width="${f(v.r * 0.005)}" stroke-linejoin="round"/>`;
    }
    // rod at its diameter, and its centreline
    const line = eq.centerline_mm.map(pt).join(" ");
    s += `<polyline id="rod" points="${line}" fill="none" stroke="#e39b5a" stroke-opacity="0.92" stroke-width="${f(robot.rod_diameter_mm)}" stroke-linecap="round" stroke-linejoin="round"/>`;
    s += `<polyline points="${line}" fill="none" stroke="#7a4a1e" stroke-width="${f(v.r * 0.0025)}"/>`;
    // module bodies to scale, their moments, names
    const byName = {};
    robot.modules.forEach((m, i) => {
      const st = eq.modules[i];
      byName[m.name] = { m, st };
      const c = st.center_mm;
      s += `<g transform="translate(${pt(c)}) rotate(${f(-st.axis_angle_deg)})"><rect x="${f(-m.length_mm / 2)}" y="${f(-m.diameter_mm / 2)}" width="${f(m.length_mm)}" height="${f(m.diameter_mm)}" rx="${f(m.diameter_mm / 2)}" fill="${m.reprogrammable ? "#9fb7d9" : "#c7ccd6"}" stroke="#2d4d7a" stroke-width="${f(v.r * 0.004)}"/></g>`;
      const len = Math.max(m.length_mm * 0.9, 5);
      const from = [c[0] - 0.5 * len * Math.cos(rad(st.moment_angle_deg)), c[1] - 0.5 * len * Math.sin(rad(st.moment_angle_deg))];
      s += arrow(from, st.moment_angle_deg, len, "#c0392b", v.r * 0.008);
      const n = rad(st.axis_angle_deg + 90);
      const off = m.diameter_mm / 2 + fs * 1.4;
      s += text([c[0] + off * Math.cos(n), c[1] + off * Math.sin(n) - fs * 0.35], m.name, fs, "middle");
    });
    // contact forces: on each body, along the line of centres, length ∝ force
    (eq.contacts || []).forEach((ct) => {
      const A = byName[ct.a], B = byName[ct.b];
      const force = `${ct.normal_force_mn.toFixed(2)} mN`;
      const len = Math.min(Math.max(2 + 1.2 * Math.sqrt(ct.normal_force_mn), 3), v.r * 0.12);
      if (A && B) {
        const ca = A.st.center_mm, cb = B.st.center_mm;
        const mid = [(ca[0] + cb[0]) / 2, (ca[1] + cb[1]) / 2];
        const ang = (Math.atan2(cb[1] - ca[1], cb[0] - ca[0]) * 180) / Math.PI;
        s += arrow(mid, ang, len, "#6a1b9a", v.r * 0.007);
        s += arrow(mid, ang + 180, len, "#6a1b9a", v.r * 0.007);
        s += text([mid[0] + fs * 0.8, mid[1] - fs * 1.6], `contact ${force}`, fs * 0.85, "start");
      } else if (A) {
        const c = A.st.center_mm;
        s += `<circle cx="${f(c[0])}" cy="${f(-c[1])}" r="${f(A.m.length_mm * 0.7)}" fill="none" stroke="#6a1b9a" stroke-width="${f(v.r * 0.005)}" stroke-dasharray="${f(fs * 0.4)} ${f(fs * 0.3)}"/>`;
        s += text([c[0] + A.m.length_mm * 0.75, c[1] - fs * 1.4], `on ${ct.b}: ${force}`, fs * 0.85, "start");
      }
    });
    // tip
    const tip = eq.tip.position_mm;
    s += `<circle id="tip" cx="${f(tip[0])}" cy="${f(-tip[1])}" r="${f(v.r * 0.012)}" fill="#1d2430"/>`;
    // field arrow, top left
    const fa = [v.x0 + fs * 4.2, v.y1 - fs * 4.2];
    const flen = fs * 5;
    const fd = controls.field_deg;
    if (controls.field_mt > 0) {
      s += arrow([fa[0] - 0.5 * flen * Math.cos(rad(fd)), fa[1] - 0.5 * flen * Math.sin(rad(fd))], fd, flen, "#1f6f3f", v.r * 0.012);
    } else {
      s += `<circle cx="${f(fa[0])}" cy="${f(-fa[1])}" r="${f(fs * 0.6)}" fill="none" stroke="#1f6f3f" stroke-width="${f(v.r * 0.006)}"/>`;
    }
    s += text([fa[0] + fs * 3.6, fa[1] + fs * 0.2], `B = ${controls.field_mt.toFixed(2)} mT`, fs * 1.1, "start");
    s += text([fa[0] + fs * 3.6, fa[1] - fs * 1.2], `at ${fd.toFixed(1)}° from +x`, fs, "start", "dim");
    // scale bar, bottom left
    const sb = [v.x0 + fs * 2, v.y0 + fs * 2.4];
    s += `<line x1="${f(sb[0])}" y1="${f(-sb[1])}" x2="${f(sb[0] + 10)}" y2="${f(-sb[1])}" stroke="#1d2430" stroke-width="${f(v.r * 0.008)}"/>`;
    s += text([sb[0] + 5, sb[1] + fs * 0.7], "10 mm", fs, "middle");
    // tip pose, bottom right
    s += text([v.x1 - fs * 1.5, v.y0 + fs * 2], `tip (${tip[0].toFixed(2)}, ${tip[1].toFixed(2)}) mm, ${eq.tip.angle_deg.toFixed(2)}°`, fs, "end");
    svg.innerHTML = s;
  }

  return { draw };
})();
