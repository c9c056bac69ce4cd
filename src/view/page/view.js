// isoink view: the page. It keeps the scene as JSON, edits it (camera, layers, levels, the CT
// plane) and asks the server for frames of it: drafts (a quarter of the size, one sample, JPEG)
// while the pointer moves, the full frame (the scene's size and samples, PNG: the bits
// `isoink render` writes) when it rests. A newer frame makes older ones stale; the server
// cancels them. What Save writes is the scene of the last full frame.
"use strict";

const token = new URLSearchParams(location.search).get("t") || "";
const client = Array.from(crypto.getRandomValues(new Uint32Array(2)), (x) => x.toString(16)).join("");
const view = document.getElementById("view");
const statusLine = document.getElementById("status");
const errorBox = document.getElementById("error");

let opened = null;        // the scene as opened
let doc = null;           // the scene as edited
let goodDoc = null;       // the last scene the server rendered
let fullDoc = null;       // the scene of the last full frame (what Save writes)
let camera = null;        // the last frame's camera, resolved
let info = null;          // the last frame's info
let planeBase = null;     // the CT plane's point and normal when its offset was 0
let textures = ["none"];
let seq = 0;              // frames asked for
let inFlight = false, wanted = null, restTimer = null;
const stash = {};         // what hiding a layer removed, to bring it back

const clone = (x) => JSON.parse(JSON.stringify(x));

async function call(path, body) {
  const r = await fetch(path + "?t=" + encodeURIComponent(token), {
    method: body === undefined ? "GET" : "POST",
    headers: {"Content-Type": "application/json", "X-Isoink-Token": token},
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  return r;
}

async function errorOf(r) {
  try { return (await r.json()).error || r.statusText; } catch (e) { return r.status + " " + r.statusText; }
}

function showError(message) {
  errorBox.textContent = message;
  errorBox.hidden = false;
}
function clearError() { errorBox.hidden = true; errorBox.textContent = ""; }

// ---- frames -------------------------------------------------------------------------------

// Asks for a frame of the scene as it is now; while one is on its way, only the newest wish
// waits (drafts are not queued behind each other).
function requestFrame(draft) {
  wanted = {draft};
  if (!inFlight) sendWanted();
}

async function sendWanted() {
  if (!wanted) return;
  const {draft} = wanted;
  wanted = null;
  inFlight = true;
  const my = ++seq;
  const sent = clone(doc);
  const t0 = performance.now();
  let r = null;
  try {
    r = await call("/api/frame", {scene: sent, draft, client});
  } catch (e) {
    showError("the server does not answer: " + e);
  }
  if (r && r.status === 409) {
    // Stale: a newer frame is on its way.
  } else if (r && !r.ok) {
    showError(await errorOf(r));
    // The bad edit is taken back; the last good image stays.
    if (goodDoc) { doc = clone(goodDoc); syncControls(); }
  } else if (r) {
    const frameInfo = JSON.parse(r.headers.get("X-Isoink-Info") || "{}");
    const blob = await r.blob();
    if (my === seq || !wanted) await show(blob, frameInfo, draft, sent, my, performance.now() - t0);
  }
  inFlight = false;
  if (wanted) sendWanted();
}

function show(blob, frameInfo, draft, sent, my, ms) {
  return new Promise((resolve) => {
    const url = URL.createObjectURL(blob);
    const old = view.src;
    view.onload = () => {
      if (old && old.startsWith("blob:")) URL.revokeObjectURL(old);
      info = frameInfo;
      camera = frameInfo.camera;
      goodDoc = sent;
      if (!draft) fullDoc = sent;
      window.isoinkLast = {draft, info: frameInfo, blob, ms, seq: my, shownAt: performance.now()};
      view.dataset.seq = String(my);
      view.dataset.state = draft ? "draft" : "full";
      if (!planeBase && frameInfo.slices && frameInfo.slices.length) setPlaneBase(frameInfo.slices[0]);
      clearError();
      const render = Math.round(1000 * (frameInfo.render_seconds || 0));
      statusLine.textContent = `${frameInfo.width}×${frameInfo.height} ${draft ? "draft" : "full"} · ` +
        `${render} ms render · ${Math.round(ms)} ms in all · ${(frameInfo.mm_per_pixel || 0).toFixed(3)} mm/px`;
      resolve();
    };
    view.onerror = () => { showError("the frame could not be shown"); resolve(); };
    view.src = url;
  });
}

// The full frame once the pointer rests.
function draftThenRest() {
  requestFrame(true);
  clearTimeout(restTimer);
  restTimer = setTimeout(() => requestFrame(false), 300);
}

// ---- the camera -----------------------------------------------------------------------------

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => mul(a, 1 / Math.hypot(a[0], a[1], a[2]));

// v turned by `angle` about the unit axis k (Rodrigues).
function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1 - c)));
}

// The scene's camera made explicit from the last frame's, so edits move it from where it is.
function explicitCamera() {
  const c = {projection: camera.projection, eye: camera.eye, target: camera.target, up: camera.up};
  if (camera.projection === "orthographic") c.height_mm = camera.height_mm;
  else c.fov_deg = camera.fov_deg;
  return c;
}

function frame_axes() {
  const forward = norm(sub(camera.target, camera.eye));
  const right = norm(cross(forward, camera.up));
  const up = cross(right, forward);
  return {forward, right, up};
}

// Millimetres per displayed pixel at the target.
function mmPerScreenPixel() {
  const shown = view.getBoundingClientRect().height || 1;
  return (info.mm_per_pixel || 1) * (info.height || shown) / shown;
}

function orbit(dx, dy) {
  const {right, up} = frame_axes();
  let offset = sub(camera.eye, camera.target);
  let newUp = up;
  const yaw = -dx * 0.01, pitch = -dy * 0.01;
  offset = rotate(offset, up, yaw);
  const right2 = rotate(right, up, yaw);
  offset = rotate(offset, right2, pitch);
  newUp = rotate(newUp, right2, pitch);
  camera = Object.assign({}, camera, {eye: add(camera.target, offset), up: newUp});
  doc.camera = explicitCamera();
}

function pan(dx, dy) {
  const {right, up} = frame_axes();
  const s = mmPerScreenPixel();
  const shift = add(mul(right, -dx * s), mul(up, dy * s));
  camera = Object.assign({}, camera, {eye: add(camera.eye, shift), target: add(camera.target, shift)});
  doc.camera = explicitCamera();
}

function zoom(factor) {
  if (camera.projection === "orthographic") {
    camera = Object.assign({}, camera, {height_mm: camera.height_mm * factor});
  } else {
    camera = Object.assign({}, camera, {eye: add(camera.target, mul(sub(camera.eye, camera.target), factor))});
  }
  doc.camera = explicitCamera();
}

let drag = null;
view.addEventListener("pointerdown", (e) => {
  if (!camera) return;
  drag = {x: e.clientX, y: e.clientY, pan: e.shiftKey};
  view.setPointerCapture(e.pointerId);
  view.classList.add("dragging");
  e.preventDefault();
});
view.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  if (dx === 0 && dy === 0) return;
  if (drag.pan) pan(dx, dy); else orbit(dx, dy);
  window.isoinkMoveAt = performance.now();
  draftThenRest();
});
const endDrag = (e) => {
  if (!drag) return;
  drag = null;
  window.isoinkUpAt = performance.now();
  view.classList.remove("dragging");
  clearTimeout(restTimer);
  requestFrame(false);
};
view.addEventListener("pointerup", endDrag);
view.addEventListener("pointercancel", endDrag);
view.addEventListener("wheel", (e) => {
  if (!camera) return;
  e.preventDefault();
  zoom(Math.exp(e.deltaY * 0.0015));
  draftThenRest();
}, {passive: false});

document.querySelectorAll("#views button[data-view]").forEach((b) => b.addEventListener("click", () => {
  const c = {view: b.dataset.view, projection: (opened.camera && opened.camera.projection) || "perspective"};
  if (opened.camera && opened.camera.fit) c.fit = opened.camera.fit;
  doc.camera = c;
  planeBase = null;
  requestFrame(false);
}));
document.getElementById("reset").addEventListener("click", () => {
  doc.camera = clone(opened.camera || {});
  if (!opened.camera) delete doc.camera;
  planeBase = null;
  requestFrame(false);
});

// ---- layers ---------------------------------------------------------------------------------

function isodoseSets() {
  if (!doc.isodoses) return [];
  return Array.isArray(doc.isodoses) ? doc.isodoses : [doc.isodoses];
}

// The set's levels as objects (a bare number becomes {"percent": p}); the defaults written out.
function levelsOf(set, k, layers) {
  if (!set.levels) set.levels = layers.filter((l) => l.role === "isodose" && l.set === k).map((l) => l.percent);
  set.levels = set.levels.map((v) => (typeof v === "object" && v !== null ? v : {percent: v}));
  return set.levels;
}

function levelObject(layer) {
  const sets = isodoseSets();
  const set = sets[layer.set];
  if (!set) return null;
  return levelsOf(set, layer.set, currentLayers).find((v) => v.percent === layer.percent) || null;
}

function structureStyle(name) {
  doc.structures.style = doc.structures.style || {};
  doc.structures.style[name] = doc.structures.style[name] || {};
  return doc.structures.style[name];
}

// Where a layer's opacity and texture are written in the scene.
function layerTarget(layer) {
  if (layer.role === "isodose") return levelObject(layer);
  if (layer.role === "structure" && layer.name) return structureStyle(layer.name);
  return doc.surfaces ? doc.surfaces[layer.index] : null;
}

function setVisible(layer, visible) {
  const key = layerKey(layer);
  if (layer.role === "isodose") {
    const set = isodoseSets()[layer.set];
    const levels = levelsOf(set, layer.set, currentLayers);
    if (!visible) {
      const i = levels.findIndex((v) => v.percent === layer.percent);
      if (i >= 0) stash[key] = levels.splice(i, 1)[0];
    } else if (stash[key]) {
      levels.push(stash[key]);
      levels.sort((a, b) => (b.percent || 0) - (a.percent || 0));
      delete stash[key];
    }
  } else if (layer.role === "structure" && layer.name) {
    const ex = doc.structures.exclude || [];
    doc.structures.exclude = visible ? ex.filter((n) => n !== layer.name) : ex.concat([layer.name]);
    if (!doc.structures.exclude.length) delete doc.structures.exclude;
  } else {
    // A surface of the scene's own list is made fully transparent (its lines stay).
    const s = doc.surfaces[layer.index];
    if (!visible) { stash[key] = {opacity: s.opacity, texture: s.texture}; s.opacity = 0; delete s.texture; }
    else if (stash[key]) { Object.assign(s, stash[key]); delete stash[key]; }
  }
}

let currentLayers = [];
const hidden = new Set();

function layerKey(l) { return l.role + ":" + (l.name || (l.role === "isodose" ? l.percent + "@" + l.set : l.index)); }

function renderLayers(layers) {
  currentLayers = layers.concat(hiddenLayers());
  const box = document.getElementById("layers");
  box.textContent = "";
  const groups = [["isodose", "Isodose levels"], ["structure", "Structures"], ["surface", "Surfaces"]];
  for (const [role, title] of groups) {
    const ls = currentLayers.filter((l) => l.role === role);
    if (!ls.length) continue;
    const g = document.createElement("div");
    g.className = "group";
    g.textContent = title;
    box.appendChild(g);
    for (const l of ls) box.appendChild(layerRow(l));
  }
}

const hiddenRows = {};
function hiddenLayers() { return Object.values(hiddenRows); }

function layerRow(l) {
  const row = document.createElement("div");
  row.className = "layer";
  row.dataset.layer = layerKey(l);
  const box = document.createElement("input");
  box.type = "checkbox";
  box.checked = !hidden.has(layerKey(l));
  box.setAttribute("aria-label", "Show " + (l.label || l.volume));
  box.addEventListener("change", () => {
    setVisible(l, box.checked);
    if (box.checked) { hidden.delete(layerKey(l)); delete hiddenRows[layerKey(l)]; }
    else { hidden.add(layerKey(l)); hiddenRows[layerKey(l)] = l; }
    requestFrame(false);
  });
  const sw = document.createElement("span");
  sw.className = "swatch";
  const srgb = (c) => Math.round(255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055));
  sw.style.background = `rgb(${l.color.map(srgb).join(",")})`;
  const name = document.createElement("span");
  name.className = "name";
  name.textContent = l.label || l.volume;
  const controls = document.createElement("div");
  controls.className = "controls";
  const op = document.createElement("input");
  op.type = "range"; op.min = "0"; op.max = "1"; op.step = "0.05"; op.value = String(l.opacity);
  op.setAttribute("aria-label", "Opacity of " + (l.label || l.volume));
  op.addEventListener("input", () => {
    const t = layerTarget(l);
    if (t) { t.opacity = Number(op.value); draftThenRest(); }
  });
  const tex = document.createElement("select");
  tex.setAttribute("aria-label", "Texture of " + (l.label || l.volume));
  for (const t of textures) {
    const o = document.createElement("option");
    o.value = o.textContent = t;
    tex.appendChild(o);
  }
  tex.value = l.texture;
  const original = layerTarget(l) && layerTarget(l).texture ? clone(layerTarget(l).texture) : null;
  tex.addEventListener("change", () => {
    const t = layerTarget(l);
    if (!t) return;
    if (tex.value === "none") delete t.texture;
    else if (original && original.type === tex.value) t.texture = clone(original);
    else t.texture = {type: tex.value};
    requestFrame(false);
  });
  controls.append(op, tex);
  row.append(box, sw, name, controls);
  return row;
}

async function refreshLayers() {
  const r = await call("/api/layers", {scene: doc});
  if (r.ok) renderLayers((await r.json()).layers);
}

// ---- lines, levels, the CT plane ------------------------------------------------------------

document.getElementById("lines").addEventListener("change", (e) => {
  if (!e.target.checked) {
    stash.lines = {lines: doc.lines, outlines: doc.structures ? doc.structures.outlines : undefined};
    delete doc.lines;
    if (doc.structures) doc.structures.outlines = false;
  } else if (stash.lines) {
    if (stash.lines.lines !== undefined) doc.lines = stash.lines.lines;
    if (doc.structures) {
      if (stash.lines.outlines === undefined) delete doc.structures.outlines;
      else doc.structures.outlines = stash.lines.outlines;
    }
    delete stash.lines;
  }
  requestFrame(false);
});

function levelsText() {
  const sets = isodoseSets();
  if (!sets.length) return "";
  return levelsOf(sets[0], 0, currentLayers).map((v) => v.percent !== undefined ? v.percent : v.gy + " Gy").join(", ");
}

document.getElementById("apply-levels").addEventListener("click", async () => {
  const sets = isodoseSets();
  if (!sets.length) return;
  const old = levelsOf(sets[0], 0, currentLayers);
  const text = document.getElementById("levels").value;
  // Numbers as numbers; anything else goes as typed, for the parser to name.
  sets[0].levels = text.split(/[,\s]+/).filter((t) => t.length).map((t) => {
    const p = Number(t.replace("\u2212", "-"));
    if (!Number.isFinite(p)) return t;
    const kept = old.find((v) => v.percent === p);
    return kept ? kept : {percent: p};
  });
  await sendAndRefresh();
});

async function sendAndRefresh() {
  requestFrame(false);
  // Once the frame is back (good or refused), the layer list follows the scene.
  const wait = () => new Promise((res) => setTimeout(res, 50));
  while (inFlight || wanted) await wait();
  await refreshLayers();
}

function setPlaneBase(slice) {
  const n = {axial: [0, 0, 1], coronal: [0, 1, 0], sagittal: [1, 0, 0]}[slice.orientation] || [0, 0, 1];
  const offset = Number(document.getElementById("plane-offset").value);
  planeBase = {through: sub(slice.through, mul(n, offset)), normal: n};
  document.getElementById("window").value = typeof slice.window === "string" && slice.window !== "explicit" ? slice.window : "soft_tissue";
}

document.getElementById("plane-offset").addEventListener("input", (e) => {
  const mm = Number(e.target.value);
  document.getElementById("plane-mm").textContent = mm + " mm";
  if (!doc.slices || !doc.slices.length || !planeBase) return;
  doc.slices[0].through = add(planeBase.through, mul(planeBase.normal, mm));
  draftThenRest();
});
document.getElementById("window").addEventListener("change", (e) => {
  if (!doc.slices || !doc.slices.length) return;
  doc.slices[0].window = e.target.value;
  requestFrame(false);
});

// ---- save and export ------------------------------------------------------------------------

function download(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

document.getElementById("save").addEventListener("click", async () => {
  const saved = document.getElementById("saved");
  saved.textContent = "";
  const r = await call("/api/save", {scene: fullDoc || doc});
  if (!r.ok) { showError(await errorOf(r)); return; }
  if ((r.headers.get("Content-Type") || "").startsWith("application/json") && !r.headers.get("Content-Disposition")) {
    const j = await r.json();
    saved.textContent = "saved to " + j.saved;
    saved.dataset.path = j.saved;
  } else {
    download(await r.blob(), "view.json");
    saved.textContent = "downloaded view.json";
  }
});

document.getElementById("export").addEventListener("click", async () => {
  const format = document.getElementById("export-format").value;
  const width = Number(document.getElementById("export-width").value);
  const height = Number(document.getElementById("export-height").value);
  statusLine.textContent = `exporting ${width}×${height} ${format}…`;
  const r = await call("/api/export", {scene: fullDoc || doc, format, width, height});
  if (!r.ok) { showError(await errorOf(r)); return; }
  download(await r.blob(), "view." + format);
  statusLine.textContent = `exported view.${format}`;
});

// ---- start ----------------------------------------------------------------------------------

function syncControls() {
  document.getElementById("levels").value = levelsText();
  document.getElementById("levels-section").hidden = !isodoseSets().length;
  document.getElementById("plane-section").hidden = !(doc.slices && doc.slices.length);
}

(async function start() {
  const r = await call("/api/scene");
  if (!r.ok) { showError(await errorOf(r)); return; }
  const j = await r.json();
  opened = j.scene;
  doc = clone(opened);
  textures = j.textures || textures;
  renderLayers(j.layers);
  syncControls();
  const image = doc.image || {};
  document.getElementById("export-width").value = image.width || 800;
  document.getElementById("export-height").value = image.height || image.width || 800;
  requestFrame(false);
})();
