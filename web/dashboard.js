// The comutar dashboard (docs/dashboard.md): one EventSource on /api/events, each snapshot drawn
// whole. Plain JavaScript, no library, no build step: it works offline from share/comutar/web.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const TRAIL = 120;       // poses kept per robot for its trail
const PLOT = 150;        // window samples kept per robot for the Fig. 8 plot
const COLORS = ["#2f6fdd", "#d9480f", "#2b8a3e", "#862e9c", "#e67700", "#0b7285", "#c2255c", "#5c940d"];
const trails = new Map();   // robot -> [[x, y], ...]
const windows = new Map();  // robot -> [admissible share, ...]
const colors = new Map();
let world = null;
let kindsShown = "";
let last = null;

const $ = (id) => document.getElementById(id);
function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
function svg(tag, attrs = {}) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}
function colorOf(id) {
  if (!colors.has(id)) colors.set(id, COLORS[colors.size % COLORS.length]);
  return colors.get(id);
}
const fixed = (v, n = 1) => (typeof v === "number" ? v.toFixed(n) : "?");

// ---- the map: y points up, as in the world's frame ----
function setView(bounds) {
  const [x0, x1, y0, y1] = bounds;
  const pad = 0.5;
  $("map").setAttribute("viewBox", `${x0 - pad} ${-(y1 + pad)} ${x1 - x0 + 2 * pad} ${y1 - y0 + 2 * pad}`);
}
function drawWorld() {
  const g = $("world");
  g.replaceChildren();
  if (!world) return;
  if (Array.isArray(world.bounds) && world.bounds.length === 4) {
    const [x0, x1, y0, y1] = world.bounds;
    setView(world.bounds);
    g.append(svg("rect", { x: x0, y: -y1, width: x1 - x0, height: y1 - y0, class: "wall", fill: "none",
                           stroke: "#1d2330", "stroke-width": 0.08 }));
  }
  for (const o of world.obstacles || []) {
    const attrs = { fill: "#9aa3b2", "data-obstacle": o.id || "" };
    if (o.shape === "circle") g.append(svg("circle", { ...attrs, cx: o.x, cy: -o.y, r: o.radius }));
    if (o.shape === "box") {
      const deg = -((o.theta || 0) * 180) / Math.PI;
      g.append(svg("rect", { ...attrs, x: o.x - o.length / 2, y: -o.y - o.width / 2, width: o.length, height: o.width,
                             transform: `rotate(${deg} ${o.x} ${-o.y})` }));
    }
  }
  for (const b of world.boxes || []) {
    const s = b.size || b.length || 0.4;
    g.append(svg("rect", { x: b.x - s / 2, y: -b.y - s / 2, width: s, height: s, fill: "#c9a66b", "data-box": b.id || "" }));
  }
}
// Boxes as robots see them (their box-pose producers); a world box seen live is drawn where seen.
function drawBoxes(boxes) {
  const g = $("boxes");
  g.replaceChildren();
  for (const b of boxes) {
    const deg = -((b.theta || 0) * 180) / Math.PI;
    const l = b.length || 0.4, w = b.width || 0.4;
    g.append(svg("rect", { x: b.x - l / 2, y: -b.y - w / 2, width: l, height: w, fill: "#c9a66b", stroke: "#8a6a30",
                           "stroke-width": 0.03, transform: `rotate(${deg} ${b.x} ${-b.y})`, "data-live-box": b.id }));
  }
  for (const e of document.querySelectorAll("#world [data-box]")) {
    e.style.display = boxes.some((b) => b.id === e.getAttribute("data-box")) ? "none" : "";
  }
}
function drawRegions(robots) {
  const g = $("regions");
  g.replaceChildren();
  for (const r of robots) {
    for (const res of r.resources || []) {
      const reg = res.region;
      if (!reg || !r.present) continue;
      const c = colorOf(r.id);
      if (reg.stay_in) {
        const [x0, x1, y0, y1] = reg.stay_in;
        g.append(svg("rect", { x: x0, y: -y1, width: x1 - x0, height: y1 - y0, fill: c, "fill-opacity": 0.06,
                               stroke: c, "stroke-width": 0.04, "stroke-dasharray": "0.2 0.1", "data-region": r.id }));
      }
      for (const d of reg.keep_out || []) {
        g.append(svg("circle", { cx: d.x, cy: -d.y, r: d.r, fill: "none", stroke: c, "stroke-width": 0.03,
                                 "stroke-dasharray": "0.1 0.1" }));
      }
    }
  }
}
function drawGoals(tasks) {
  const g = $("goals");
  g.replaceChildren();
  for (const t of tasks) {
    if (["completed", "failed", "cancelled"].includes(t.state)) continue;
    const p = t.params || {};
    for (const key of Object.keys(p)) {
      if (!key.endsWith("_x") || typeof p[key.slice(0, -2) + "_y"] !== "number") continue;
      const x = p[key], y = p[key.slice(0, -2) + "_y"];
      g.append(svg("path", { d: `M ${x - 0.2} ${-y} L ${x + 0.2} ${-y} M ${x} ${-y - 0.2} L ${x} ${-y + 0.2}`,
                             stroke: "#c2255c", "stroke-width": 0.06, "data-goal": `${t.id}/${key.slice(0, -2)}` }));
      const label = svg("text", { x: x + 0.25, y: -y - 0.2, "font-size": 0.35, fill: "#c2255c" });
      label.textContent = key.slice(0, -2);
      label.append(svg("title"));
      label.lastChild.textContent = `${t.id}: ${key.slice(0, -2)} (${x}, ${y})`;
      g.append(label);
    }
    if (["x0", "x1", "y0", "y1"].every((k) => typeof p[k] === "number")) {
      g.append(svg("rect", { x: p.x0, y: -p.y1, width: p.x1 - p.x0, height: p.y1 - p.y0, fill: "none", stroke: "#c2255c",
                             "stroke-width": 0.04, "data-goal": `${t.id}/area` }));
    }
  }
}
function drawRobots(robots) {
  const gr = $("robots"), gt = $("trails");
  gr.replaceChildren();
  gt.replaceChildren();
  for (const r of robots) {
    if (!r.pose) continue;
    const { x, y, theta } = r.pose;
    const trail = trails.get(r.id) || [];
    const prev = trail[trail.length - 1];
    if (r.present && (!prev || Math.hypot(prev[0] - x, prev[1] - y) > 0.02)) trail.push([x, y]);
    while (trail.length > TRAIL) trail.shift();
    trails.set(r.id, trail);
    const c = colorOf(r.id);
    for (let i = 1; i < trail.length; i++) {  // older segments fade
      gt.append(svg("line", { x1: trail[i - 1][0], y1: -trail[i - 1][1], x2: trail[i][0], y2: -trail[i][1], stroke: c,
                              "stroke-width": 0.05, "stroke-opacity": (0.7 * i) / trail.length }));
    }
    const deg = (-theta * 180) / Math.PI;
    const body = svg("g", { id: `robot-${r.id}`, class: r.present ? "robot" : "robot left",
                            transform: `translate(${x} ${-y}) rotate(${deg})`, opacity: r.present ? 1 : 0.4 });
    const radius = r.footprint_radius > 0 ? r.footprint_radius : 0.3;
    body.append(svg("circle", { r: radius, fill: c, "fill-opacity": 0.35, stroke: c, "stroke-width": 0.05 }));
    body.append(svg("path", { d: `M 0 0 L ${radius * 1.4} 0`, stroke: c, "stroke-width": 0.08 }));
    gr.append(body);
    const label = svg("text", { x: x + 0.35, y: -y + 0.5, "font-size": 0.4, fill: c });
    label.textContent = r.present ? r.id : `${r.id} (left)`;
    gr.append(label);
  }
}

// ---- robots: actions and resource bars ----
function resourceBar(res) {
  const wrap = el("div", { class: "resource", "data-resource": res.name });
  const bar = el("div", { class: "bar" });
  if (typeof res.capacity === "number" && res.capacity > 0) {
    let left = 0;
    for (const h of res.holds || []) {
      if (typeof h.amount !== "number") continue;
      const w = Math.min(100 - left, (100 * h.amount) / res.capacity);
      const s = el("span", { class: h.teammate ? "teammate" : "", title: `${h.holder}: ${fixed(h.amount, 2)}` });
      s.style.left = `${left}%`;
      s.style.width = `${Math.max(0, w)}%`;
      bar.append(s);
      left += Math.max(0, w);
    }
    const mates = (res.holds || []).filter((h) => h.teammate).map((h) => h.holder);
    bar.append(el("em", {}, `${res.name} ${fixed(res.amount ?? 0, 1)} / ${fixed(res.capacity, 1)}` +
                            (mates.length ? ` (held by ${mates.join(", ")})` : "")));
  } else {
    bar.append(el("em", {}, `${res.name}: ${res.text || "—"}`));
  }
  wrap.append(bar);
  return wrap;
}
function drawRobotList(robots) {
  const list = $("robot-list");
  list.replaceChildren();
  if (!robots.length) list.append(el("p", { class: "empty" }, "no robot yet"));
  for (const r of robots) {
    const card = el("div", { class: r.present ? "robot-card" : "robot-card left", id: `card-${r.id}`, "data-robot": r.id });
    const h = el("h3", {}, r.id);
    h.style.color = colorOf(r.id);
    h.append(el("span", { class: r.present ? "badge" : "badge left" },
                r.present ? (r.pose ? `seen ${fixed(r.pose.age, 1)} s ago` : "present") : `left ${fixed(r.left_ago, 0)} s ago`));
    card.append(h);
    const actions = el("div", { class: "actions" });
    for (const a of r.actions || []) actions.append(el("span", { class: `badge ${a.state}`, title: a.action }, `${a.instance}: ${a.state}`));
    card.append(actions);
    for (const res of r.resources || []) card.append(resourceBar(res));
    list.append(card);
  }
}

// ---- tasks ----
function token() { return $("token").value.trim(); }
async function call(method, url, body) {
  const headers = { "Content-Type": "application/json" };
  if (token()) headers.Authorization = `Bearer ${token()}`;
  const res = await fetch(url, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await res.json().catch(() => ({}));
  if (!res.ok) throw new Error(data.error || `HTTP ${res.status}`);
  return data;
}
// Rows are kept and updated in place (a button replaced five times a second would lose clicks).
function drawTasks(tasks) {
  const body = document.querySelector("#task-table tbody");
  const seen = new Set();
  for (const t of tasks) {
    seen.add(`task-${t.id}`);
    let row = document.getElementById(`task-${t.id}`);
    if (!row) {
      row = el("tr", { id: `task-${t.id}` });
      for (let i = 0; i < 6; i++) row.append(el("td"));
      body.append(row);
    }
    row.setAttribute("data-state", t.state);
    const [id, kind, st, coalition, progress, action] = row.children;
    id.replaceChildren(document.createTextNode(t.id));
    const hist = el("ul", { class: "history" });
    for (const s of (t.history || []).slice(-4)) hist.append(el("li", {}, `t=${fixed(s.t)} ${s.what}${s.detail ? ": " + s.detail : ""}`));
    id.append(hist);
    kind.textContent = t.kind;
    st.replaceChildren(el("span", { class: `badge state-${t.state}` }, t.state));
    if (t.reason) st.append(el("div", { class: "history" }, t.reason));
    coalition.textContent = (t.coalition || []).join(", ");
    const share = Math.max(0, Math.min(1, t.progress || 0));
    const bar = el("div", { class: "bar" });
    const fill = el("span");
    fill.style.width = `${Math.round(100 * share)}%`;
    bar.append(fill, el("em", {}, `${Math.round(100 * share)} %`));
    progress.replaceChildren(bar);
    const final = ["completed", "failed", "cancelled"].includes(t.state);
    if (final) action.replaceChildren();
    else if (!action.firstChild) {
      const b = el("button", { type: "button", class: "cancel", "data-task": t.id }, "Cancel");
      b.onclick = () => call("DELETE", `/api/tasks/${encodeURIComponent(t.id)}`).then(
          () => say(`${t.id} cancelled`, true), (e) => say(e.message, false));
      action.append(b);
    }
  }
  for (const row of [...body.children]) if (!seen.has(row.id)) row.remove();
}
function say(text, ok) {
  const r = $("form-result");
  r.textContent = text;
  r.className = ok ? "ok" : "error";
}
function drawForm(kinds) {
  const key = JSON.stringify(kinds);
  if (key === kindsShown) return;  // do not reset what the user is typing
  kindsShown = key;
  const select = $("task-kind");
  const chosen = select.value;
  select.replaceChildren();
  for (const k of Object.keys(kinds)) select.append(el("option", { value: k }, k));
  if (chosen && kinds[chosen]) select.value = chosen;
  drawParams(kinds);
}
function drawParams(kinds) {
  const box = $("task-params");
  box.replaceChildren();
  for (const p of kinds[$("task-kind").value] || []) {
    const numeric = p.type === "number" || p.type === "integer";
    const input = el("input", { name: p.name, "data-type": p.type, type: numeric ? "number" : p.type === "boolean" ? "checkbox" : "text",
                                step: p.type === "integer" ? "1" : "any" });
    if (typeof p.min === "number") input.min = p.min;
    if (typeof p.max === "number") input.max = p.max;
    const label = el("label", {}, p.name);
    label.append(input);
    box.append(label);
  }
}
function formTask() {
  const task = { kind: $("task-kind").value, params: {} };
  if ($("task-id").value.trim()) task.id = $("task-id").value.trim();
  for (const input of $("task-params").querySelectorAll("input")) {
    const type = input.dataset.type;
    if (type === "boolean") task.params[input.name] = input.checked;
    else if (input.value === "") continue;  // the action's default
    else task.params[input.name] = type === "number" || type === "integer" ? Number(input.value) : input.value;
  }
  return task;
}

// ---- auctions: each round's bids and refusals, and the winner's coalition as a graph ----
// Which member feeds which: each member's inputs, from its robot's state, whose source is
// another member of the coalition ("<robot>/<instance>/<port>").
function coalitionEdges(members, robots) {
  const byId = new Map(robots.map((r) => [r.id, r]));
  const edges = [];
  for (const m of members) {
    const [robot, instance] = m.split("/");
    const action = ((byId.get(robot) || {}).actions || []).find((a) => a.instance === instance);
    for (const input of (action && action.inputs) || []) {
      const from = input.source.split("/").slice(0, 2).join("/");
      if (members.includes(from) && from !== m) edges.push({ from, to: m, port: input.port });
    }
  }
  return edges;
}
const roundEdges = new Map();  // a round's edges as seen while it ran (inputs go when it ends)
function coalitionGraph(key, members, robots) {
  const seen = roundEdges.get(key) || new Map();
  for (const e of coalitionEdges(members, robots)) seen.set(`${e.from}>${e.to}`, e);
  roundEdges.set(key, seen);
  const edges = [...seen.values()];
  const level = new Map(members.map((m) => [m, 0]));  // producers left, consumers right
  for (let pass = 0; pass < members.length; pass++) {
    for (const e of edges) level.set(e.to, Math.max(level.get(e.to), level.get(e.from) + 1));
  }
  const columns = [];
  for (const m of members) (columns[level.get(m)] = columns[level.get(m)] || []).push(m);
  const rows = Math.max(1, ...columns.map((c) => (c ? c.length : 0)));
  const w = 140, h = 26, at = new Map();
  const width = Math.max(1, columns.length) * w, height = rows * h + 4;
  const g = svg("svg", { class: "coalition", viewBox: `0 0 ${width} ${height}`, width, height,
                         "data-members": members.join(" ") });
  columns.forEach((col, x) => (col || []).forEach((m, y) => at.set(m, [x * w + 4, y * h + 4])));
  for (const e of edges) {
    const [x1, y1] = at.get(e.from), [x2, y2] = at.get(e.to);
    g.append(svg("line", { x1: x1 + 96, y1: y1 + 9, x2: x2 - 4, y2: y2 + 9, stroke: "#6a7282", "stroke-width": 1,
                           "data-edge": `${e.from}>${e.to}` }));
    g.append(svg("polygon", { points: `${x2},${y2 + 9} ${x2 - 5},${y2 + 6} ${x2 - 5},${y2 + 12}`, fill: "#6a7282" }));
    const port = svg("text", { x: (x1 + 96 + x2) / 2 - 8, y: (y1 + y2) / 2 + 6, fill: "#6a7282" });
    port.textContent = e.port;
    g.append(port);
  }
  for (const [m, [x, y]] of at) {
    const c = colorOf(m.split("/")[0]);
    g.append(svg("rect", { x, y, width: 96, height: 18, rx: 3, fill: c, "fill-opacity": 0.15, stroke: c }));
    const t = svg("text", { x: x + 4, y: y + 12.5, fill: "#1d2330" });
    t.textContent = m;
    g.append(t);
  }
  return g;
}
function drawAuctions(auctions, robots) {
  const list = $("auction-list");
  for (const a of auctions) {  // note what feeds what while the round's coalition runs
    if (a.winner) coalitionGraph(`${a.task}@${a.t}`, a.winner.coalition, robots);
  }
  const edges = [...roundEdges.values()].reduce((n, m) => n + m.size, 0);
  const key = JSON.stringify(auctions.map((a) => [a.t, a.task])) + edges;
  if (list.dataset.key === key) return;  // unchanged: keep the reader's scroll
  list.dataset.key = key;
  list.replaceChildren();
  if (!auctions.length) list.append(el("p", { class: "empty" }, "no round yet"));
  for (const a of auctions.slice(0, 12)) {
    const round = el("div", { class: "round", "data-task": a.task });
    const joint = a.round_tasks > 1 ? `, a joint round of ${a.round_tasks}` : "";
    round.append(el("h3", {}, `t=${fixed(a.t)} ${a.task} (${a.kind}): ${a.bids.length} bid(s), ${a.messages} messages${joint}`));
    const table = el("table");
    for (const b of a.bids) {
      const won = a.winner && a.winner.bidder === b.bidder && a.winner.instance === b.instance;
      const row = el("tr", { class: won ? "won" : "" });
      row.append(el("td", {}, `${b.bidder}/${b.instance}`), el("td", {}, fixed(b.cost, 2)), el("td", {}, won ? "won" : ""));
      table.append(row);
    }
    round.append(table);
    for (const r of a.refusals) round.append(el("p", { class: "refusal" }, r));
    if (a.winner) round.append(coalitionGraph(`${a.task}@${a.t}`, a.winner.coalition, robots));
    else round.append(el("p", { class: "refusal" }, "no winner"));
    list.append(round);
  }
}

// ---- Fig. 8: the admissible share of each robot's dynamic window ----
function drawWindows(robots) {
  const plot = $("window-plot"), legend = $("window-legend");
  plot.replaceChildren();
  legend.replaceChildren();
  for (const [y, label] of [[2, "all admissible"], [118, "none"]]) {
    plot.append(svg("line", { x1: 0, y1: y, x2: 300, y2: y, stroke: "#d5d9e0", "stroke-width": 0.5 }));
    const t = svg("text", { x: 2, y: y === 2 ? 10 : 115, "font-size": 7, fill: "#6a7282" });
    t.textContent = label;
    plot.append(t);
  }
  for (const r of robots) {
    if (!r.window || !r.present) continue;
    const w = r.window;
    const series = windows.get(r.id) || [];
    series.push(w.sampled > 0 ? w.admissible / w.sampled : 0);
    while (series.length > PLOT) series.shift();
    windows.set(r.id, series);
    const pts = series.map((v, i) => `${(300 * i) / (PLOT - 1)},${118 - 116 * v}`).join(" ");
    plot.append(svg("polyline", { points: pts, fill: "none", stroke: colorOf(r.id), "stroke-width": 1.5, "data-robot": r.id }));
    const item = el("span", { class: "badge" }, `${r.id}: ${w.admissible}/${w.sampled} admissible`);
    item.style.color = colorOf(r.id);
    legend.append(item);
  }
}

function draw(s) {
  last = s;
  $("dispatcher").textContent = `${s.dispatcher.id} (${s.dispatcher.active ? "active" : "standby"})`;
  $("clock").textContent = `t = ${fixed(s.t)} s`;
  if (!world) {  // without a world file, frame what is there
    const xs = [], ys = [];
    for (const r of s.robots) if (r.pose) { xs.push(r.pose.x); ys.push(r.pose.y); }
    if (xs.length) setView([Math.min(...xs) - 3, Math.max(...xs) + 3, Math.min(...ys) - 3, Math.max(...ys) + 3]);
  }
  drawRegions(s.robots);
  drawBoxes(s.boxes || []);
  drawGoals(s.tasks);
  drawRobots(s.robots);
  drawRobotList(s.robots);
  drawTasks(s.tasks);
  drawForm(s.kinds || {});
  drawAuctions(s.auctions || [], s.robots);
  drawWindows(s.robots);
}

function connect() {
  const events = new EventSource("/api/events");
  events.addEventListener("snapshot", (e) => {
    $("link").textContent = "live";
    $("link").className = "up";
    draw(JSON.parse(e.data));
  });
  events.onerror = () => {  // EventSource reconnects by itself
    $("link").textContent = "reconnecting";
    $("link").className = "down";
  };
}

$("task-kind").addEventListener("change", () => drawParams(last ? last.kinds || {} : {}));
$("submit-form").addEventListener("submit", (e) => {
  e.preventDefault();
  call("POST", "/api/tasks", formTask()).then((r) => say(`${r.id} submitted`, true), (err) => say(err.message, false));
});
$("token").value = sessionStorage.getItem("comutar-token") || "";
$("token").addEventListener("change", () => sessionStorage.setItem("comutar-token", token()));
fetch("/api/world").then((r) => (r.ok ? r.json() : null)).then((w) => { world = w; drawWorld(); }).catch(() => {});
connect();
