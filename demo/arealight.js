// The demo page: loads the arealight kernel (WebAssembly, plain exports),
// keeps the settings, renders frames a few pixels at a time and handles the
// mouse. Exposes window.arealight = { ready, shade, renderFrame, ... }.

const WASM_URL = "arealight_web.wasm";
// Time spent rendering per animation frame before the page gets control
// back, ms: the page stays responsive whatever the method costs.
const BUDGET_MS = 12;
// Frames slower than this start with a coarse pass (one pixel in 4 × 4).
const COARSE_AFTER_MS = 60;

let wasm = null; // the module's exports
let settings = null; // the settings as the module holds them
let frame = { computeMs: 0, pixels: 4, done: true, scheduled: false, lastMs: null, progress: null, needsRestart: false };
const encoder = new TextEncoder();
const decoder = new TextDecoder();

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const ctx = canvas.getContext("2d");

// ---- talking to the module -------------------------------------------------

function send(text) {
  const bytes = encoder.encode(text);
  const ptr = wasm.arealight_input(bytes.length);
  new Uint8Array(wasm.memory.buffer, ptr, bytes.length).set(bytes);
  return bytes.length;
}

function reply() {
  const ptr = wasm.arealight_output_ptr();
  const len = wasm.arealight_output_len();
  return decoder.decode(new Uint8Array(wasm.memory.buffer, ptr, len));
}

function readSettings() {
  wasm.arealight_settings();
  settings = JSON.parse(reply());
}

// Sends new settings; on error the module keeps the old ones.
function configure(next) {
  if (wasm.arealight_configure(send(JSON.stringify(next))) !== 0) {
    return reply();
  }
  settings = next;
  scheduleFrame();
  return null;
}

function shade(query) {
  if (!wasm) return { error: "the kernel is not loaded yet (await arealight.ready)" };
  try {
    let text;
    if (typeof query === "string") {
      text = query;
    } else if (query !== null && typeof query === "object" && !Array.isArray(query)) {
      text = JSON.stringify(query);
    } else {
      return { error: `shade takes one arealight query object, got ${query === null ? "null" : Array.isArray(query) ? "an array" : typeof query}` };
    }
    wasm.arealight_shade(send(text));
    return JSON.parse(reply());
  } catch (e) {
    return { error: `shade: ${e}` };
  }
}

// ---- frames ----------------------------------------------------------------

function draw() {
  const w = wasm.arealight_width(), h = wasm.arealight_height();
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const css = `${w * viewScale()}px`;
  if (canvas.style.width !== css) {
    canvas.style.width = css;
    canvas.style.height = `${h * viewScale()}px`;
    labels();
  }
  const pixels = new Uint8ClampedArray(wasm.memory.buffer, wasm.arealight_pixels(), w * h * 4);
  ctx.putImageData(new ImageData(pixels, w, h), 0, 0);
}

// CSS pixels per image pixel: 256² views are shown at 2×.
function viewScale() {
  return settings.width <= 256 && settings.compare === null ? 2 : 1;
}

function scheduleFrame(coarse) {
  frame.needsRestart = true;
  frame.coarse = coarse ?? (frame.lastMs !== null && frame.lastMs > COARSE_AFTER_MS);
  frame.done = false;
  if (!frame.scheduled) {
    frame.scheduled = true;
    requestAnimationFrame(tick);
  }
}

// One animation frame's share of the current frame (one chain of these at
// a time: `frame.scheduled`).
function tick() {
  frame.scheduled = false;
  if (frame.done) return; // finished meanwhile, by renderFrame
  if (frame.needsRestart) {
    wasm.arealight_restart(frame.coarse ? 1 : 0);
    frame.needsRestart = false;
    frame.computeMs = 0;
    frame.pixels = 4; // the method may have changed: start small, then grow
  }
  const start = performance.now();
  let done = false;
  do {
    const t0 = performance.now();
    done = wasm.arealight_step(frame.pixels) === 1;
    const dt = performance.now() - t0;
    frame.computeMs += dt;
    frame.progress = JSON.parse(reply());
    // Aim at ~3 ms per call (a fine-grained budget check): the step counts
    // pixels that ran the kernel, whose cost is roughly even.
    if (frame.progress.shaded >= frame.pixels) {
      frame.pixels = Math.max(1, Math.min(1 << 20, Math.round(frame.pixels * Math.min(2, dt > 0 ? 3 / dt : 2))));
    }
  } while (!done && performance.now() - start < BUDGET_MS);
  draw();
  if (done) {
    frame.lastMs = frame.computeMs;
    frame.done = true;
  }
  status();
  if (!done) {
    frame.scheduled = true;
    requestAnimationFrame(tick);
  }
}

// Renders one whole frame now, at the current settings, and draws it:
// { ms (the kernel's render, one WebAssembly call), drawMs (to the canvas),
// width, height }. Synchronous: the page's own loop is the progressive one.
function renderFrame() {
  if (!wasm) throw new Error("the kernel is not loaded yet (await arealight.ready)");
  const t0 = performance.now();
  wasm.arealight_render_frame();
  const t1 = performance.now();
  frame.progress = JSON.parse(reply());
  frame.lastMs = t1 - t0;
  frame.needsRestart = false;
  frame.done = true;
  draw();
  status();
  return { ms: t1 - t0, drawMs: performance.now() - t1, width: wasm.arealight_width(), height: wasm.arealight_height() };
}

function status() {
  const p = frame.progress;
  let text;
  if (frame.done || p.done) {
    const ms = frame.lastMs;
    text = `frame ${ms.toFixed(1)} ms (${(1000 / ms).toFixed(1)} frames/s), ${canvas.width} × ${canvas.height}`;
  } else {
    const pct = Math.round((100 * p.pixels_done) / p.pixels_total);
    text = `rendering${p.coarse ? " (coarse pass)" : ""}… ${pct} %, ${frame.computeMs.toFixed(0)} ms so far`;
  }
  if (settings.compare !== null) {
    text += ` · max |ΔD| ${p.max_diffuse_difference.toExponential(2)}, max |ΔS| ${p.max_specular_difference.toExponential(2)}`;
  }
  $("status").textContent = text;
}

function labels() {
  const box = $("labels");
  box.style.width = `${canvas.width * viewScale()}px`;
  const names = settings.compare === null ? [settings.method] : [settings.method, settings.compare, "difference (luminance)"];
  box.replaceChildren(...names.map((n) => Object.assign(document.createElement("span"), { textContent: n })));
}

// ---- controls ----------------------------------------------------------------

const linear = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const encode = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);
function hexToLinear(hex) {
  return [1, 3, 5].map((i) => linear(parseInt(hex.slice(i, i + 2), 16) / 255));
}
function linearToHex(rgb) {
  return "#" + rgb.map((c) => Math.round(255 * Math.min(1, Math.max(0, encode(c)))).toString(16).padStart(2, "0")).join("");
}

let lightRadiance = 6; // scale of the light's colour
const defaultOutline = [[-1, -1], [1, -1], [1, -0.3], [-0.3, -0.3], [-0.3, 1], [-1, 1]];
let drawn = defaultOutline.slice();
let padFresh = true; // the pad shows an outline not drawn here yet: a click starts anew

function methodOf(kind, count) {
  return kind === "points" || kind === "mc" ? `${kind}:${Math.max(1, Math.round(Number(count) || 1))}` : kind;
}

// The settings the controls show, over the current ones (the light's pose
// comes from the module: drags change it there).
function fromControls() {
  const next = structuredClone(settings);
  next.exponent = Math.round(10 ** Number($("exponent").value));
  next.specular_share = Number($("ks").value);
  lightRadiance = 10 ** Number($("intensity").value) - 1;
  next.light_colour = hexToLinear($("light-colour").value).map((c) => c * lightRadiance);
  next.floor_colour = hexToLinear($("floor-colour").value);
  next.wall_colour = hexToLinear($("wall-colour").value);
  next.exposure = Number($("exposure").value);
  next.method = methodOf($("method-a").value, $("count-a").value);
  next.compare = $("compare").checked ? methodOf($("method-b").value, $("count-b").value) : null;
  next.difference_gain = Number($("gain").value);
  next.width = next.height = Number($("size").value);
  const shape = document.querySelector("input[name=shape]:checked").value;
  next.light.shape = shape === "polygon" ? { kind: "polygon", outline: drawn } : { kind: shape };
  return next;
}

function toControls() {
  $("exponent").value = Math.log10(Math.max(1, settings.exponent));
  $("ks").value = settings.specular_share;
  const peak = Math.max(...settings.light_colour, 1e-9);
  lightRadiance = peak;
  $("intensity").value = Math.log10(peak + 1);
  $("light-colour").value = linearToHex(settings.light_colour.map((c) => c / peak));
  $("floor-colour").value = linearToHex(settings.floor_colour);
  $("wall-colour").value = linearToHex(settings.wall_colour);
  $("exposure").value = settings.exposure;
  const [kind, count] = settings.method.split(":");
  $("method-a").value = kind;
  if (count) $("count-a").value = count;
  $("compare").checked = settings.compare !== null;
  if (settings.compare !== null) {
    const [k, c] = settings.compare.split(":");
    $("method-b").value = k;
    if (c) $("count-b").value = c;
  }
  $("gain").value = String(settings.difference_gain);
  $("size").value = String(settings.width);
  const shape = settings.light.shape;
  if (shape.kind === "polygon") drawn = shape.outline;
  padFresh = true;
  document.querySelector(`input[name=shape][value=${shape.kind}]`).checked = true;
  values();
}

function values() {
  $("exponent-value").textContent = String(Math.round(10 ** Number($("exponent").value)));
  const ks = Number($("ks").value);
  $("ks-value").textContent = `${ks.toFixed(2)} (k_d ${(1 - ks).toFixed(2)})`;
  $("intensity-value").textContent = (10 ** Number($("intensity").value) - 1).toFixed(2);
  $("exposure-value").textContent = `${Number($("exposure").value).toFixed(1)} stops`;
  $("pad-box").hidden = document.querySelector("input[name=shape]:checked").value !== "polygon";
  // K / N only for the sampling methods.
  for (const v of ["a", "b"]) {
    const kind = $(`method-${v}`).value;
    $(`count-${v}`).parentElement.hidden = kind !== "points" && kind !== "mc";
  }
  drawPad();
}

function applyControls() {
  values();
  const error = configure(fromControls());
  $("message").textContent = error ?? "";
  labels();
}

// Merges `patch` into the settings (for scripts and tests): {} or {error}.
function set(patch) {
  const next = { ...structuredClone(settings), ...patch };
  if (patch.light) next.light = { ...settings.light, ...patch.light };
  const error = configure(next);
  if (error) return { error };
  toControls();
  labels();
  return {};
}

// ---- drawing pad for the polygon light ---------------------------------------

function drawPad() {
  const pad = $("pad"), g = pad.getContext("2d"), s = pad.width;
  const at = ([u, v]) => [((u + 1) / 2) * s, ((1 - v) / 2) * s];
  g.clearRect(0, 0, s, s);
  g.strokeStyle = "#444";
  g.strokeRect(s / 2, 0, 0, s);
  g.strokeRect(0, s / 2, s, 0);
  if (drawn.length === 0) return;
  g.beginPath();
  drawn.forEach((p, i) => (i ? g.lineTo(...at(p)) : g.moveTo(...at(p))));
  if (drawn.length >= 3) g.closePath();
  g.fillStyle = "rgba(255, 230, 160, 0.3)";
  if (drawn.length >= 3) g.fill();
  g.strokeStyle = "#fe9";
  g.stroke();
}

$("pad").addEventListener("click", (e) => {
  const r = $("pad").getBoundingClientRect();
  if (drawn.length >= 24 || padFresh) drawn = [];
  padFresh = false;
  const u = (2 * (e.clientX - r.left)) / r.width - 1;
  const v = 1 - (2 * (e.clientY - r.top)) / r.height;
  drawn = [...drawn, [Math.max(-1, Math.min(1, u)), Math.max(-1, Math.min(1, v))]];
  drawPad();
  if (drawn.length >= 3) applyControls();
  else $("message").textContent = `${drawn.length} of at least 3 vertices`;
});
$("pad-clear").addEventListener("click", () => {
  drawn = [];
  drawPad();
  $("message").textContent = "click on the pad to add vertices";
});

// ---- mouse on the image --------------------------------------------------------

let drag = null;

// The pointer in view pixel coordinates (views repeat side by side).
function viewPoint(e) {
  const r = canvas.getBoundingClientRect();
  const x = ((e.clientX - r.left) / r.width) * canvas.width;
  const y = ((e.clientY - r.top) / r.height) * canvas.height;
  return [x % settings.width, y];
}

function dragMode(e) {
  if (e.button === 2 || e.ctrlKey || (e.buttons & 2)) return 2;
  if (e.shiftKey) return 1;
  if (e.altKey) return 3;
  return Number(document.querySelector("input[name=drag]:checked").value);
}

canvas.addEventListener("pointerdown", (e) => {
  canvas.setPointerCapture(e.pointerId);
  canvas.classList.add("dragging");
  drag = { mode: dragMode(e), last: viewPoint(e) };
  e.preventDefault();
});
canvas.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const p = viewPoint(e);
  if (wasm.arealight_drag(drag.mode, drag.last[0], drag.last[1], p[0], p[1]) === 1) {
    readSettings();
    scheduleFrame(true);
  }
  drag.last = p;
});
const endDrag = () => {
  if (!drag) return;
  drag = null;
  canvas.classList.remove("dragging");
  scheduleFrame(); // refine at full resolution
};
canvas.addEventListener("pointerup", endDrag);
canvas.addEventListener("pointercancel", endDrag);
canvas.addEventListener("contextmenu", (e) => e.preventDefault());
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  if (wasm.arealight_scale_light(Math.exp(-0.001 * e.deltaY)) === 1) {
    readSettings();
    scheduleFrame(true);
  }
}, { passive: false });

// ---- start -------------------------------------------------------------------

async function load() {
  let instance;
  try {
    ({ instance } = await WebAssembly.instantiateStreaming(fetch(WASM_URL), {}));
  } catch (e) {
    // Servers that do not send application/wasm: compile from bytes.
    const bytes = await (await fetch(WASM_URL)).arrayBuffer();
    ({ instance } = await WebAssembly.instantiate(bytes, {}));
  }
  wasm = instance.exports;
  readSettings();
  toControls();
  for (const el of document.querySelectorAll("#controls input, #controls select")) {
    el.addEventListener(el.type === "range" ? "input" : "change", applyControls);
  }
  labels();
  scheduleFrame();
}

const ready = load().catch((e) => {
  $("status").textContent = `could not load the kernel: ${e}`;
  throw e;
});

window.arealight = {
  ready,
  shade,
  renderFrame,
  settings: () => structuredClone(settings),
  set,
  lightOnScreen: () => {
    wasm.arealight_light_on_screen();
    return JSON.parse(reply());
  },
};
