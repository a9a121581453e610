// The preview page: shows each image the server announces on /events, sends the controls and
// the mouse's camera moves, and overlays scene errors on the last good image.
"use strict";
const canvas = document.getElementById("image");
const context = canvas.getContext("2d");
const errorBox = document.getElementById("error");
const statusText = document.getElementById("status");
const progress = document.getElementById("progress");
const cameraLine = document.getElementById("camera-line");
const stats = document.getElementById("stats");
let newest = 0;       // the id of the newest image asked for
window.lucentFrame = null; // the last image shown (its event), for tests

function post(path, body) {
  return fetch(path, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
}

// Camera requests go one after another, each once the last is answered: sent side by side, a
// drag's last draft could reach the server after the refine that follows it, and the view was
// then left at the draft's coarse image.
let cameraQueue = Promise.resolve();
function postCamera(body) {
  const next = () => post("/camera", body);
  cameraQueue = cameraQueue.then(next, next);
  return cameraQueue;
}

function show(frame) {
  newest = frame.id;
  const image = new Image();
  image.onload = () => {
    if (frame.id !== newest) return; // a newer one is on its way
    canvas.width = image.naturalWidth;
    canvas.height = image.naturalHeight;
    context.drawImage(image, 0, 0);
    window.lucentFrame = frame;
    canvas.dataset.frame = frame.id;
    canvas.dataset.final = frame.final;
  };
  image.src = "/frame.png?id=" + frame.id;
  errorBox.hidden = true;
  cameraLine.value = frame.camera;
  progress.value = frame.samples / frame.spp;
  statusText.textContent = frame.final
    ? `done: ${frame.width} x ${frame.height}, ${frame.samples} spp`
    : `${frame.width} x ${frame.height}, ${frame.samples} of ${frame.spp} spp`;
  stats.replaceChildren(...Object.entries(frame.stats || {})
    .filter(([k]) => /rays|hits|tests/.test(k))
    .map(([k, v]) => { const row = document.createElement("tr"); row.innerHTML = "<td></td><td></td>";
      row.cells[0].textContent = k.replaceAll("_", " "); row.cells[1].textContent = v; return row; }));
}

const events = new EventSource("/events");
events.onopen = () => { statusText.textContent = "connected"; };
events.onerror = () => { statusText.textContent = "disconnected: retrying"; };
events.onmessage = (message) => {
  const event = JSON.parse(message.data);
  if (event.kind === "frame") show(event);
  else if (event.kind === "progress") progress.value = event.fraction;
  else if (event.kind === "error") { errorBox.textContent = event.message; errorBox.hidden = false; statusText.textContent = "scene error"; }
};

// The settings: any change restarts the render with all of them.
const controlIds = ["scale", "spp", "integrator", "aov", "exposure", "tonemap"];
function controls() {
  const value = (id) => document.getElementById(id).value;
  const number = (id) => value(id) === "" ? null : Number(value(id));
  return { scale: number("scale"), spp: number("spp"), integrator: value("integrator") || null,
           aov: value("aov") || null, exposure: number("exposure"), tonemap: value("tonemap") || null };
}
for (const id of controlIds) document.getElementById(id).addEventListener("change", () => post("/controls", controls()));

document.getElementById("reset-camera").onclick = () => postCamera({ op: "reset" });
document.getElementById("copy-camera").onclick = async () => {
  cameraLine.select();
  try { await navigator.clipboard.writeText(cameraLine.value); statusText.textContent = "camera line copied"; }
  catch { document.execCommand && document.execCommand("copy"); }
};

// The mouse and touch: drags orbit (pan with shift, the right button or two fingers), the wheel
// and pinches zoom. Moves are sent at most every 40 ms as drafts; letting go refines.
const pointers = new Map();
let pending = null, timer = null, pinch = null;
function send(op) {
  if (pending && pending.op === op.op && op.op !== "zoom") { for (const k of ["yaw", "pitch", "dx", "dy"]) if (k in op) pending[k] += op[k]; }
  else if (pending && pending.op === "zoom" && op.op === "zoom") pending.factor *= op.factor;
  else { flush(); pending = op; }
  if (!timer) timer = setTimeout(flush, 40);
}
function flush() {
  clearTimeout(timer); timer = null;
  if (pending) { postCamera({ ...pending, draft: true }); pending = null; }
}
canvas.addEventListener("contextmenu", (e) => e.preventDefault());
canvas.addEventListener("pointerdown", (e) => {
  canvas.setPointerCapture(e.pointerId);
  pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 });
});
canvas.addEventListener("pointermove", (e) => {
  const p = pointers.get(e.pointerId);
  if (!p) return;
  const w = canvas.clientWidth || 1, h = canvas.clientHeight || 1;
  const dx = e.clientX - p.x, dy = e.clientY - p.y;
  p.x = e.clientX; p.y = e.clientY;
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    const distance = Math.hypot(a.x - b.x, a.y - b.y);
    if (pinch) send({ op: "zoom", factor: pinch / Math.max(distance, 1) });
    pinch = distance;
    send({ op: "pan", dx: dx / w / 2, dy: dy / w / 2 });
  } else if (p.pan) send({ op: "pan", dx: dx / w, dy: dy / w });
  else send({ op: "orbit", yaw: -dx / w * Math.PI, pitch: dy / h * Math.PI / 2 });
});
function release(e) {
  if (!pointers.delete(e.pointerId)) return;
  pinch = null;
  if (pointers.size === 0) { flush(); postCamera({ op: "refine" }); }
}
canvas.addEventListener("pointerup", release);
canvas.addEventListener("pointercancel", release);
let wheelTimer = null;
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  send({ op: "zoom", factor: Math.exp(e.deltaY * 0.001) });
  clearTimeout(wheelTimer);
  wheelTimer = setTimeout(() => { flush(); postCamera({ op: "refine" }); }, 250);
}, { passive: false });
