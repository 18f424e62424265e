// illum serve's page: one control per query key of /api/scene, the latest state rendered by
// /api/render (one request in flight; moves made meanwhile are folded into the next request),
// probes by /api/probe, and the overlay (probe marker, Gouraud's scan-line construction).
"use strict";

const frame = document.getElementById("frame");
const overlay = document.getElementById("overlay");
const ctx = overlay.getContext("2d");
const state = {};        // key -> value as sent in the query
const keys = {};         // key -> its entry of /api/scene
let frameCount = 0;
let inFlight = false;
let dirty = false;
let waiting = [];        // input times not yet covered by a shown frame
let probePixel = null;   // the pixel last probed, re-probed after each change
let scanlineAt = null;   // the cursor's pixel while the scan-line overlay is on
let lastProbe = null;

// What scripts and tests read: every slider-to-frame latency in ms, and the frame count.
window.illum = { latencies: [], frames: 0, lastProbe: null };

const fmt = (v, d = 3) => (Math.abs(v) >= 100 ? v.toFixed(1) : v.toFixed(d));
const vec = (v) => "(" + v.map((x) => fmt(x)).join(", ") + ")";
const grey = (v) => (v[0] === v[1] && v[1] === v[2] ? fmt(v[0]) : vec(v));

function query(extra) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state)) q.set(k, String(v));
  if (extra) for (const [k, v] of Object.entries(extra)) q.set(k, String(v));
  return q.toString();
}

function decimals(step) {
  const s = String(step);
  return s.includes(".") ? s.split(".")[1].length : 0;
}

function addSlider(entry, parent) {
  const { key, symbol, kind } = entry;
  const row = document.createElement("div");
  row.className = "row";
  row.title = entry.label;
  const id = "ctl-" + key;
  const label = document.createElement("label");
  label.htmlFor = id;
  label.textContent = symbol;
  const input = document.createElement("input");
  input.type = "range";
  input.id = id;
  input.min = kind.min;
  input.max = kind.max;
  input.step = kind.type === "integer" ? 1 : kind.step;
  input.value = entry.value;
  const out = document.createElement("output");
  out.htmlFor = id;
  const places = kind.type === "integer" ? 0 : decimals(kind.step);
  const show = () => { out.textContent = Number(input.value).toFixed(places); };
  show();
  input.addEventListener("input", () => {
    state[key] = input.value;
    show();
    changed();
  });
  row.append(label, input, out);
  const colourKey = key + "_color";
  if (keys[colourKey]) {
    const c = document.createElement("input");
    c.type = "color";
    c.id = "ctl-" + colourKey;
    c.value = "#" + keys[colourKey].value;
    c.setAttribute("aria-label", symbol + " colour");
    c.title = symbol + " colour (multiplies " + symbol + " per channel)";
    c.addEventListener("input", () => {
      state[colourKey] = c.value.slice(1);
      changed();
    });
    row.append(c);
  } else {
    row.append(document.createElement("span"));
  }
  parent.append(row);
  state[key] = entry.value;
}

function addChoice(entry, parent) {
  const row = document.createElement("div");
  row.className = "row choice";
  const name = document.createElement("span");
  name.textContent = entry.symbol;
  const group = document.createElement("div");
  group.className = "segmented";
  group.setAttribute("role", "radiogroup");
  group.setAttribute("aria-label", entry.symbol);
  for (const word of entry.kind.words) {
    const id = "ctl-" + entry.key + "-" + word;
    const input = document.createElement("input");
    input.type = "radio";
    input.name = entry.key;
    input.id = id;
    input.value = word;
    input.checked = word === entry.value;
    input.addEventListener("change", () => {
      state[entry.key] = word;
      changed();
    });
    const label = document.createElement("label");
    label.htmlFor = id;
    label.textContent = word;
    group.append(input, label);
  }
  row.append(name, group);
  parent.append(row);
  state[entry.key] = entry.value;
}

function changed() {
  waiting.push(performance.now());
  showEquation();
  requestFrame();
}

async function requestFrame() {
  if (inFlight) {
    dirty = true;
    return;
  }
  inFlight = true;
  dirty = false;
  const covered = waiting;
  waiting = [];
  try {
    const response = await fetch("/api/frame?" + query());
    if (!response.ok) {
      const e = await response.json();
      document.getElementById("frame-info").textContent = "error: " + (e.key ? e.key + ": " : "") + e.error;
    } else {
      const bytes = await response.arrayBuffer();
      const size = new DataView(bytes, 0, 8);
      const width = size.getUint32(0, true);
      const height = size.getUint32(4, true);
      if (frame.width !== width || frame.height !== height) {
        frame.width = width;
        frame.height = height;
      }
      const pixels = new ImageData(new Uint8ClampedArray(bytes, 8, width * height * 4), width, height);
      frame.getContext("2d").putImageData(pixels, 0, 0);
      frameCount += 1;
      frame.dataset.frame = String(frameCount);
      const now = performance.now();
      for (const t of covered) window.illum.latencies.push(now - t);
      window.illum.frames = frameCount;
      const last = covered.length ? (now - covered[covered.length - 1]).toFixed(0) + " ms after the last move" : "";
      document.getElementById("frame-info").textContent =
        "frame " + frameCount + " · " + frame.width + " × " + frame.height + (last ? " · " + last : "");
      if (probePixel) probe(probePixel.x, probePixel.y).then((p) => p && showProbe(p));
    }
  } catch (err) {
    document.getElementById("frame-info").textContent = "error: " + err;
  } finally {
    inFlight = false;
    if (dirty) requestFrame();
  }
}

// ---- the equation with the current values -------------------------------------------------

function num(key) {
  return Number(state[key]);
}

function showEquation() {
  const terms = state.terms || "all";
  const on = (t) => (terms === "all" || terms === t ? "" : " off");
  const v = (key, d = 2) => '<span class="val">' + num(key).toFixed(d) + "</span>";
  const s = (t) => '<span class="sym">' + t + "</span>";
  const blinn = state.specular === "blinn";
  const spec = blinn ? "(" + s("N") + "·" + s("H") + ")" : "(" + s("R") + "·" + s("V") + ")";
  const att = keys.p ? v("il") + "&thinsp;/&thinsp;(" + s("d") + "<sup>" + v("p") + "</sup> + " + v("k") + ")" : v("il");
  document.getElementById("equation").innerHTML =
    s("I") + " = " +
    '<span class="' + on("ambient") + '">' + v("ka") + " · " + v("ia") + "</span>" +
    " + " + att + " · [ " +
    '<span class="' + on("diffuse") + '">' + v("kd") + " max(" + s("N") + "·" + s("L") + ", 0)</span>" +
    " + " +
    '<span class="' + on("specular") + '">' + v("ks") + " max" + spec + "<sup>" + v("n", 0) + "</sup></span> ]";
}

// ---- the probe ------------------------------------------------------------------------------

function row(name, value, cls) {
  return "<tr" + (cls ? ' class="' + cls + '"' : "") + "><td>" + name + "</td><td>" + value + "</td></tr>";
}

function showProbe(p) {
  window.illum.lastProbe = p;
  lastProbe = p;
  const where = document.getElementById("probe-where");
  const box = document.getElementById("probe");
  const eq = document.getElementById("equation-probe");
  where.textContent = "pixel (" + p.x + ", " + p.y + ")";
  if (!p.hit) {
    box.innerHTML = "No surface under this pixel: the background.";
    eq.textContent = "";
    drawOverlay();
    return;
  }
  const m = p.model;
  const blinn = p.specular_model === "blinn";
  let html = "<table>";
  html += row("surface point", vec(p.surface));
  html += row("shaded at (" + p.shading + ")", "P = " + vec(m.P));
  html += row("N", vec(m.N));
  html += row("V", vec(m.V));
  m.lights.forEach((l, i) => {
    const tag = m.lights.length > 1 ? " (light " + (i + 1) + ")" : "";
    if (!l.reaches) {
      html += row("light" + tag, "does not reach this point");
      return;
    }
    html += row("L" + tag, vec(l.L));
    if (blinn) html += row("H", vec(l.H));
    else html += row("R", vec(l.R));
    html += row("N·L", fmt(l.NdotL));
    html += row(blinn ? "N·H" : "R·V", fmt(blinn ? l.NdotH : l.RdotV));
    html += row("attenuation", fmt(l.attenuation, 4) + (l.distance !== null ? " at d = " + fmt(l.distance) : ""));
    html += row("diffuse", grey(l.diffuse));
    html += row("specular", grey(l.specular));
  });
  html += row("ambient Ka·Ia", grey(m.ambient));
  html += row("I (" + (p.shading === "gouraud" ? "the model here" : "the model") + ")", grey(m.I), "total");
  if (p.shading === "gouraud") html += row("I (Gouraud, interpolated)", grey(p.gouraud), "total");
  html += "</table>";
  box.classList.remove("muted");
  box.innerHTML = html;
  const l = m.lights.find((x) => x.reaches);
  if (l) {
    const mat = p.material;
    const dot = blinn ? l.NdotH : l.RdotV;
    eq.innerHTML = "here: " + fmt(m.ambient[0]) + " + " + fmt(l.attenuation, 4) + " · " + fmt(l.Il[0]) +
      " · [ " + fmt(mat.Kd[0]) + " · " + fmt(Math.max(l.NdotL, 0)) + " + " + fmt(mat.Ks[0]) + " · " +
      fmt(Math.max(dot, 0)) + "<sup>" + fmt(mat.n, 0) + "</sup> ] = " + fmt(m.I[0]) + " (red channel)";
  } else {
    eq.textContent = "here: only the ambient term, " + fmt(m.I[0]);
  }
  drawOverlay();
}

async function probe(x, y) {
  const response = await fetch("/api/probe?" + query({ x, y }));
  const p = await response.json();
  if (!response.ok) {
    document.getElementById("probe").textContent = "error: " + (p.key ? p.key + ": " : "") + p.error;
    return null;
  }
  return p;
}

// ---- the overlay: probe marker and Gouraud's scan line --------------------------------------

let scanProbe = null;

function drawOverlay() {
  ctx.clearRect(0, 0, overlay.width, overlay.height);
  const sx = overlay.width / frame.width || 1;
  const sy = overlay.height / frame.height || 1;
  if (lastProbe) {
    const x = (lastProbe.x + 0.5) * sx;
    const y = (lastProbe.y + 0.5) * sy;
    ctx.strokeStyle = "#6fc3ff";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(x, y, 6, 0, 2 * Math.PI);
    ctx.moveTo(x - 11, y); ctx.lineTo(x - 4, y);
    ctx.moveTo(x + 4, y); ctx.lineTo(x + 11, y);
    ctx.moveTo(x, y - 11); ctx.lineTo(x, y - 4);
    ctx.moveTo(x, y + 4); ctx.lineTo(x, y + 11);
    ctx.stroke();
  }
  if (document.getElementById("scanline").checked && scanProbe && scanProbe.hit) {
    drawScanline(scanProbe, sx, sy);
  }
}

function mean(v) {
  return (v[0] + v[1] + v[2]) / 3;
}

// Q and R where the scan line y crosses the polygon's edges (the lecture's construction:
// I_Q = u I_A + (1 - u) I_B along an edge, then I_P = t I_Q + (1 - t) I_R across the span).
function drawScanline(p, sx, sy) {
  const corners = p.polygon;
  const y = p.y + 0.5;
  const px = p.x + 0.5;
  const hits = [];
  for (let i = 0; i < corners.length; i++) {
    const a = corners[i];
    const b = corners[(i + 1) % corners.length];
    const [ax, ay] = a.window;
    const [bx, by] = b.window;
    if ((ay <= y && by > y) || (by <= y && ay > y)) {
      const u = (by - y) / (by - ay); // weight of A
      hits.push({ x: u * ax + (1 - u) * bx, I: u * mean(a.I) + (1 - u) * mean(b.I), a: i, b: (i + 1) % corners.length, u });
    }
  }
  ctx.lineWidth = 1.5;
  ctx.strokeStyle = "rgba(242,184,75,0.95)";
  ctx.beginPath();
  corners.forEach((c, i) => {
    const [x, yy] = c.window;
    if (i === 0) ctx.moveTo(x * sx, yy * sy); else ctx.lineTo(x * sx, yy * sy);
  });
  ctx.closePath();
  ctx.stroke();
  ctx.font = "12px system-ui, sans-serif";
  const names = "ABCDEFGHIJ";
  corners.forEach((c, i) => {
    const [x, yy] = c.window;
    label(names[i % names.length] + " " + mean(c.I).toFixed(2), x * sx, yy * sy, "#f2b84b");
  });
  if (hits.length < 2) return;
  hits.sort((a, b) => a.x - b.x);
  const q = hits[0];
  const r = hits[hits.length - 1];
  ctx.strokeStyle = "rgba(111,195,255,0.9)";
  ctx.setLineDash([4, 3]);
  ctx.beginPath();
  ctx.moveTo(0, y * sy);
  ctx.lineTo(overlay.width, y * sy);
  ctx.stroke();
  ctx.setLineDash([]);
  const t = r.x === q.x ? 1 : (r.x - px) / (r.x - q.x); // weight of Q
  const ip = t * q.I + (1 - t) * r.I;
  for (const [pt, name] of [[q, "Q"], [r, "R"]]) {
    dot(pt.x * sx, y * sy, "#6fc3ff");
    label(name + " " + pt.I.toFixed(3), pt.x * sx, y * sy - 10, "#6fc3ff");
  }
  dot(px * sx, y * sy, "#ffffff");
  label("P " + ip.toFixed(3), px * sx, y * sy + 18, "#ffffff");
}

function dot(x, y, colour) {
  ctx.fillStyle = colour;
  ctx.beginPath();
  ctx.arc(x, y, 3.5, 0, 2 * Math.PI);
  ctx.fill();
}

function label(text, x, y, colour) {
  ctx.fillStyle = "rgba(10,12,16,0.75)";
  const w = ctx.measureText(text).width + 8;
  ctx.fillRect(x + 6, y - 13, w, 17);
  ctx.fillStyle = colour;
  ctx.fillText(text, x + 10, y);
}

// ---- mouse: click probes, drag moves the light ----------------------------------------------

function pixelOf(event) {
  const rect = frame.getBoundingClientRect();
  const x = Math.floor(((event.clientX - rect.left) / rect.width) * frame.width);
  const y = Math.floor(((event.clientY - rect.top) / rect.height) * frame.height);
  return { x: Math.max(0, Math.min(frame.width - 1, x)), y: Math.max(0, Math.min(frame.height - 1, y)) };
}

let drag = null;
const box = document.getElementById("frame-box");
box.addEventListener("mousedown", (e) => {
  drag = { x: e.clientX, y: e.clientY, moved: false, lx: num("lx"), ly: num("ly") };
  e.preventDefault();
});
window.addEventListener("mousemove", (e) => {
  if (drag && keys.lx) {
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
    if (drag.moved) {
      setSlider("lx", drag.lx + dx * 0.03);
      setSlider("ly", drag.ly - dy * 0.03);
      changed();
    }
  }
});
window.addEventListener("mouseup", async (e) => {
  const d = drag;
  drag = null;
  if (d && !d.moved) {
    probePixel = pixelOf(e);
    const p = await probe(probePixel.x, probePixel.y);
    if (p) showProbe(p);
  }
});
let scanBusy = false;
box.addEventListener("mousemove", async (e) => {
  if (!document.getElementById("scanline").checked || drag || scanBusy) return;
  scanBusy = true;
  const at = pixelOf(e);
  try {
    scanProbe = await probe(at.x, at.y);
    drawOverlay();
  } finally {
    scanBusy = false;
  }
});
document.getElementById("scanline").addEventListener("change", drawOverlay);

function setSlider(key, value) {
  const input = document.getElementById("ctl-" + key);
  const k = keys[key].kind;
  const v = Math.max(k.min, Math.min(k.max, value));
  input.value = (Math.round(v / k.step) * k.step).toFixed(decimals(k.step));
  state[key] = input.value;
  const out = input.parentElement.querySelector("output");
  if (out) out.textContent = Number(input.value).toFixed(decimals(k.step));
}

// ---- start ----------------------------------------------------------------------------------

async function start() {
  const scene = await (await fetch("/api/scene")).json();
  document.getElementById("scene-name").textContent = scene.name;
  for (const entry of scene.keys) keys[entry.key] = entry;
  for (const entry of scene.keys) {
    const parent = document.getElementById("group-" + entry.group);
    if (entry.kind.type === "colour") {
      state[entry.key] = entry.value;
      continue;
    }
    if (entry.key === "width" || entry.key === "height") {
      state[entry.key] = entry.value;
      continue;
    }
    if (entry.kind.type === "choice") addChoice(entry, parent);
    else addSlider(entry, parent);
  }
  showEquation();
  requestFrame();
}

start();
