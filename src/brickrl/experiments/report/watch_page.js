// brickrl's live page: polls api/state (JSON) and draws with canvas. Every string from
// the run is data, shown with textContent only: a run directory may be anyone's.
// The page always has one question out, with the tag of what it has: the server answers
// when something changed, but not sooner than `wait` ms (the gap since the last answer).
"use strict";
const GAP_MS = {run: 1000, sweep: 500};  // at most one redraw a second while a run trains, two for a sweep
const HIDDEN_GAP_MS = 10000;             // a page nobody sees (another tab, a minimised window): rarely
const RETRY_MS = 1000;                   // the server cannot be reached: asked again this often
const STATES = ["complete", "running", "queued", "failed", "stopped"];
const COLORS = ["#2a9d3a", "#1f6fd1", "#e07b00", "#8e44ad", "#c0392b", "#16a085", "#7f8c8d", "#d4ac0d"];
const $ = id => document.getElementById(id);
const have = {gen: null, rows: 0, trace: null, mat: null, flags: null, version: null, tag: null};
const rows = [];
let kind = null, updates = 0, lastMs = null, errors = [], drawn = false, answered = -Infinity, asking = null;
window.addEventListener("error", e => errors.push("error: " + e.message));

// Written only when changed: an unchanged page costs the browser no layout or paint.
function text(id, value) {
  const e = $(id), v = value === null || value === undefined ? "" : String(value);
  if (e.textContent !== v) e.textContent = v;
}

function el(tag, value, cls) {
  const e = document.createElement(tag);
  if (value !== undefined) e.textContent = String(value);
  if (cls) e.className = cls;
  return e;
}

function legend(id, items) {
  const box = $(id);
  box.replaceChildren(...items.map(([name, color]) => { const s = el("span", name); s.style.background = color; return s; }));
}

// A chart over x (episodes): series of [x, y] drawn as lines, or as dots (dots: true).
function plot(canvas, label, series) {
  const g = canvas.getContext("2d"), w = canvas.width, h = canvas.height, pad = 34;
  g.clearRect(0, 0, w, h);
  const pts = series.flatMap(s => s.points.filter(p => p[1] !== null));
  g.fillStyle = "#333"; g.font = "12px sans-serif"; g.fillText(label, pad + 4, 12);
  if (!pts.length) { g.fillStyle = "#999"; g.fillText("nothing yet", w / 2 - 30, h / 2); return; }
  let x0 = Math.min(...pts.map(p => p[0])), x1 = Math.max(...pts.map(p => p[0]));
  let y0 = Math.min(...pts.map(p => p[1])), y1 = Math.max(...pts.map(p => p[1]));
  if (x1 === x0) x1 = x0 + 1;
  if (y1 === y0) { y1 += 1; y0 -= 1; }
  const X = x => pad + (x - x0) / (x1 - x0) * (w - pad - 8), Y = y => h - 16 - (y - y0) / (y1 - y0) * (h - 34);
  g.strokeStyle = "#ccc"; g.beginPath(); g.moveTo(pad, 16); g.lineTo(pad, h - 16); g.lineTo(w - 4, h - 16); g.stroke();
  g.fillStyle = "#666"; g.font = "10px sans-serif";
  g.fillText(fmt(y1), 2, 22); g.fillText(fmt(y0), 2, h - 18);
  g.fillText(String(x0 + 1), pad, h - 4); g.fillText(String(x1 + 1), w - 30, h - 4);
  for (const s of series) {
    const p = s.points.filter(q => q[1] !== null);
    g.strokeStyle = g.fillStyle = s.color; g.lineWidth = 1.5;
    if (s.dots) {
      p.forEach(q => { g.fillStyle = s.colorOf ? s.colorOf(q) : s.color; g.beginPath(); g.arc(X(q[0]), Y(q[1]), 3.5, 0, 2 * Math.PI); g.fill(); });
    } else {
      g.beginPath(); p.forEach((q, i) => i ? g.lineTo(X(q[0]), Y(q[1])) : g.moveTo(X(q[0]), Y(q[1]))); g.stroke();
    }
  }
}

function fmt(v) { return Math.abs(v) >= 1000 ? v.toFixed(0) : v.toFixed(2); }

// ---- one run ----
function drawCurves(run) {
  const train = rows.filter(r => r[1] === "train"), test = rows.filter(r => r[1] === "test");
  const success = q => q[2] === true ? "#2a9d3a" : q[2] === false ? "#c0392b" : "#e07b00";
  plot($("curve-return"), "return per episode", [
    {points: train.map(r => [r[0], r[2]]), color: "#1f6fd1"},
    {points: test.map(r => [r[0], r[2]]), color: "#e07b00", dots: true}]);
  plot($("curve-steps"), "steps per episode", [
    {points: train.map(r => [r[0], r[3]]), color: "#7f8c8d"},
    {points: test.map(r => [r[0], r[3]]), color: "#e07b00", dots: true}]);
  plot($("curve-figure"), run.figure + (run.success ? " (greedy tests: green " + run.success + ", red not)" : ""), [
    {points: train.map(r => [r[0], r[4]]), color: "#bbb"},
    {points: test.map(r => [r[0], r[4], r[5]]), color: "#e07b00", dots: true, colorOf: success}]);
  const trained = train.length;
  text("progress", trained + " of " + run.episodes + " training episodes, " + test.length + " greedy tests" +
       (train.length ? "; last return " + fmt(train[train.length - 1][2]) : ""));
}

function episodeChart(label, series, colors, strip, n) {
  const c = el("canvas"); c.width = 480; c.height = strip ? 26 : 80;
  const box = el("div"); box.append(el("div", label, "sub"), c); $("charts").append(box);
  const g = c.getContext("2d"), w = c.width, h = c.height, dx = w / Math.max(1, n - 1);
  const stride = Math.max(1, Math.floor(n / (2 * w)));  // two samples a pixel are all a canvas can show
  if (strip) {
    for (let i = 0; i < n; i += stride) {
      const a = series[0][i];
      if (a !== null) { g.fillStyle = COLORS[a % COLORS.length]; g.fillRect(i * dx, 0, Math.ceil(dx * stride), h); }
    }
    return;
  }
  const all = series.flat().filter(v => v !== null);
  if (!all.length) return;
  let lo = Math.min(...all), hi = Math.max(...all);
  if (hi === lo) { hi += 1; lo -= 1; }
  const y = v => h - 6 - (v - lo) / (hi - lo) * (h - 12);
  series.forEach((values, k) => {
    g.strokeStyle = colors[k % colors.length]; g.lineWidth = 1.2; g.beginPath();
    for (let i = 0; i < n; i += stride) {
      const v = values[i];
      if (v !== null) (i === 0 ? g.moveTo(0, y(v)) : g.lineTo(i * dx, y(v)));
    }
    g.stroke();
  });
}

const matImage = new Image();
let matSrc = null;

function drawEpisode(trace) {
  const D = trace.data, S = D.steps, N = S.action.length;
  text("episode-title", "Last recorded episode: " + trace.mode + " " + (trace.episode + 1));
  text("episode-sub", N - 1 + " steps, " + trace.outcome);
  legend("actions", D.actions.map((a, k) => [a, COLORS[k % COLORS.length]]));
  $("charts").replaceChildren();
  episodeChart("sensors: " + D.obs_names.join(", "), D.obs_names.map((_, k) => S.obs.map(o => o[k] === undefined ? null : o[k])),
               ["#1f6fd1", "#e07b00", "#16a085"], false, N);
  episodeChart("action", [S.action], null, true, N);
  episodeChart("return (cumulative reward)", [S.ret], ["#2a9d3a"], false, N);
  for (const [name, values] of Object.entries(D.truth)) episodeChart("truth: " + name, [values], ["#8e44ad"], false, N);
  const mat = $("mat");
  mat.hidden = !D.mat;
  if (D.mat) {
    const scale = 460 / Math.max(D.mat.width, D.mat.height);
    mat.width = Math.round(D.mat.width * scale); mat.height = Math.round(D.mat.height * scale);
    const draw = () => drawMat(mat, D, scale);
    matImage.onload = draw;
    if (matImage.src !== matSrc) matImage.src = matSrc; else if (matImage.complete) draw();
  }
  drawPolicy(D.policy, D.actions);
}

function drawMat(mat, D, scale) {
  const g = mat.getContext("2d"), S = D.steps, N = S.action.length;
  const P = (x, y) => [x * scale, mat.height - y * scale];
  g.drawImage(matImage, 0, 0, mat.width, mat.height);
  if (D.beacon) { const [bx, by] = P(D.beacon[0], D.beacon[1]); g.fillStyle = "#d00"; g.beginPath(); g.arc(bx, by, 6, 0, 2 * Math.PI); g.fill(); }
  g.strokeStyle = "#e0115f"; g.lineWidth = 2; g.beginPath();
  const stride = Math.max(1, Math.floor(N / 1000));
  for (let i = 0; i < N; i += stride) { const [px, py] = P(S.x[i], S.y[i]); i ? g.lineTo(px, py) : g.moveTo(px, py); }
  const [ex, ey] = P(S.x[N - 1], S.y[N - 1]); g.lineTo(ex, ey);
  g.stroke();
  for (const [i, fill] of [[0, "rgba(120,120,120,0.35)"], [N - 1, "rgba(30,60,200,0.35)"]]) {
    const [px, py] = P(S.x[i], S.y[i]), th = S.theta[i];
    g.fillStyle = fill; g.strokeStyle = "#1e3cc8";
    g.beginPath(); g.arc(px, py, D.robot.radius * scale, 0, 2 * Math.PI); g.fill(); g.stroke();
    const [hx, hy] = P(S.x[i] + Math.cos(th) * D.robot.radius, S.y[i] + Math.sin(th) * D.robot.radius);
    g.beginPath(); g.moveTo(px, py); g.lineTo(hx, hy); g.stroke();
  }
}

function drawPolicy(grid, actions) {
  const c = $("policy");
  $("policy-title").hidden = c.hidden = !grid;
  text("policy-sub", grid ? grid.title : "");
  legend("policy-legend", grid ? actions.map((a, k) => [a, COLORS[k % COLORS.length]]).concat([["untried", "#aaa"]]) : []);
  if (!grid) return;
  const n = grid.n, size = Math.max(12, Math.floor(240 / n)), pad = 20;
  c.width = pad + n * size + 4; c.height = pad + n * size + 4;
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  grid.cells.forEach((row, r) => row.forEach((a, k) => {
    g.fillStyle = a === null ? "#ddd" : COLORS[a % COLORS.length];
    g.fillRect(pad + k * size, pad + r * size, size - 1, size - 1);
  }));
  g.fillStyle = "#333"; g.font = "11px sans-serif";
  g.fillText(grid.cols + " reading: dark .. white", pad, 12);
  g.save(); g.translate(12, pad + n * size); g.rotate(-Math.PI / 2); g.fillText(grid.rows + ": dark .. white", 0, 0); g.restore();
}

function drawFlags(flags) {
  $("flags-none").hidden = flags.length > 0;
  $("flags").replaceChildren(...flags.slice().reverse().map(f => {  // the newest first
    const li = el("li");
    li.append(el("span", f.kind, "kind"), el("span", f.mode + " episode " + (f.episode + 1) + ": " + f.explanation));
    return li;
  }));
}

function showRun(d) {
  $("run-view").hidden = false;
  if (d.gen !== have.gen) { rows.length = 0; have.gen = d.gen; have.trace = null; drawn = false; }
  if (!d.run) return;
  text("title", d.run.label);
  const changed = d.rows.length > 0 || d.from !== rows.length || !drawn;
  if (changed) { rows.length = d.from; rows.push(...d.rows); drawCurves(d.run); drawn = true; }
  have.rows = rows.length;
  if (d.mat_png) { matSrc = d.mat_png; have.mat = d.mat_key; }
  if (d.trace) { drawEpisode(d.trace); }
  if (d.trace_key) have.trace = d.trace_key;
  if (d.flags) { drawFlags(d.flags); have.flags = d.flags.length; }
}

// ---- a sweep ----
function showSweep(d) {
  $("sweep-view").hidden = false;
  text("title", "sweep: " + d.source);
  if (d.version === have.version || !d.runs) return;
  have.version = d.version;
  const groups = d.groups, color = k => COLORS[k % COLORS.length];
  legend("group-legend", groups.map((g, k) => [g.name + " (" + g.runs + " runs: " + counts(g.states) + ")", color(k)]));
  plot($("group-return"), "mean training return per episode", groups.map((g, k) => ({points: g.train, color: color(k)})));
  plot($("group-figure"), "mean greedy test figure (" + [...new Set(groups.map(g => g.figure))].join(", ") + ")",
       groups.map((g, k) => ({points: g.test, color: color(k), dots: true})));
  $("runs").replaceChildren(...d.runs.map(r => {
    const tr = el("tr");
    tr.append(el("td", r.id === null ? "-" : r.id), el("td", r.group), el("td", r.seed), el("td", r.status, r.status), el("td", r.episodes),
              el("td", r.last_return === null ? "-" : fmt(r.last_return)), el("td", r.error || r.run_dir || ""));
    return tr;
  }));
  const n = {};
  for (const s of STATES) n[s] = d.runs.filter(r => r.status === s).length;
  text("progress", d.runs.length + " runs: " + counts(n));
  const busy = n.running + n.queued;
  const state = busy ? "running" : n.failed || n.stopped ? "failed" : d.runs.length ? "finished" : "waiting";
  status({state: state, text: d.runs.length ? (busy ? "running" : "no run running") : "waiting for runs"});
}

// "2 complete, 1 running, 3 queued": the states a sweep's runs are in, those with none left out
// (but complete and running, always said).
function counts(n) {
  return STATES.filter(s => n[s] || s === "complete" || s === "running").map(s => n[s] + " " + s).join(", ");
}

function status(s) {
  const e = $("status");
  if (e.className !== s.state) e.className = s.state;
  text("status", s.text);
}

async function poll() {
  const gap = document.hidden ? HIDDEN_GAP_MS : GAP_MS[kind] || GAP_MS.run;
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(have)) if (v !== null) q.set(k, v);
  q.set("wait", Math.max(0, Math.round(gap - (performance.now() - answered))));
  const ask = asking = new AbortController();
  let retry = 0;
  try {
    const response = await fetch("api/state?" + q.toString(), {cache: "no-store", signal: ask.signal});
    if (!response.ok) throw new Error("the server answered " + response.status);
    const d = await response.json();
    const started = performance.now();  // the answer's drawing, not its wait
    kind = d.kind;
    text("source", d.source);
    text("error", d.error || (d.bad_lines ? d.bad_lines + " lines of the log are not episodes (skipped)" : ""));
    if (d.kind === "run") { status(d.status); showRun(d); } else showSweep(d);
    have.tag = d.tag;
    updates += 1;
    answered = performance.now();
    lastMs = answered - started;
  } catch (e) {
    if (ask.signal.aborted) return;  // asked again instead (the page was shown again)
    have.tag = null;  // answered at once when the server is back
    retry = RETRY_MS;
    const last = $("status");
    if (!/server/.test(last.textContent)) status({state: last.className || "failed", text: last.textContent +
                                                   " (the watch server has stopped: " + e.message + ")"});
  }
  asking = null;
  const report = JSON.stringify({kind: kind, rows: rows.length, gen: have.gen, status: $("status").textContent, updates: updates,
                                     version: have.version, trace: have.trace, errors: errors});
  if ($("state").value !== report) $("state").value = report;
  $("state").dataset.lastMs = lastMs;
  setTimeout(poll, retry);
}

document.addEventListener("visibilitychange", () => {  // shown again: brought up to date at once
  if (!document.hidden && asking) { asking.abort(); poll(); }
});
text("source", location.pathname);
poll();
