// macc-view: draws a Timeline (embedded as JSON in #macc-timeline) with three.js.
//
// World coordinates map to three.js as  x -> x,  z -> y (up),  y -> -z  (right-handed, so the
// picture is not mirrored); a cell (x, y, z) is the unit cube centred at
// (x + 0.5, z + 0.5, -(y + 0.5)).

const statusEl = document.getElementById("status");
const errors = window.__maccErrors;
const data = JSON.parse(document.getElementById("macc-timeline").textContent);
const [WX, WY, WZ] = data.world;
const frames = data.frames;
const makespan = data.makespan;
const robotCount = frames.length ? frames[0].robots.length : 0;
// The per-robot timeline under the 3D view (gantt.js), made once the scene exists.
let gantt = null;

const COLORS = {
  structure: 0x2f6fe0,
  scaffold: 0x9b4fd6,
  robot: 0xf2c418,
  carried: 0x2fb54a,
  ghost: 0xc9d3e6,
  edge: 0x1b2130,
  background: 0xf4f5f8,
  floor: 0xdde2ea,
  grid: 0xaab3c2,
  bounds: 0x4d5566,
  depot: 0xe4d8b6,
  depotText: 0x6b5a2c,
};

const state = {
  step: 0,
  playing: false,
  speed: 2,
  ghost: true,
  rendered: false,
  renderer: "",
  counts: {},
};

function writeStatus() {
  statusEl.textContent = JSON.stringify({
    ready: true,
    rendered: state.rendered,
    step: state.step,
    makespan,
    errors: errors.slice(),
    renderer: state.renderer,
    ...state.counts,
    gantt: gantt ? gantt.status() : null,
  });
}

function fail(message) {
  const box = document.getElementById("webgl-error");
  box.textContent = message;
  box.hidden = false;
  errors.push(message);
  state.rendered = false;
  writeStatus();
  document.body.dataset.ready = "1";
}

// ---------------------------------------------------------------- side panel

document.getElementById("title").textContent = data.name;
document.title = data.name + " — macc view";
{
  const stats = document.getElementById("stats");
  const rows = [
    ["world", `${WX} × ${WY} × ${WZ}`],
    ["robots", String(robotCount)],
    ["makespan", String(makespan)],
    ["sum of costs", String(data.sum_of_costs)],
    ["goal blocks", String(data.goal.length)],
  ];
  for (const [k, v] of rows) {
    const a = document.createElement("span");
    a.textContent = k;
    const b = document.createElement("b");
    b.textContent = v;
    b.id = "stat-" + k.replace(/ /g, "-");
    stats.append(a, b);
  }
}

const slider = document.getElementById("slider");
slider.max = String(makespan);
const playButton = document.getElementById("btn-play");

function describeRobot(r) {
  if (!r.at) return r.carrying ? `depot, L${r.carrying}` : "depot";
  const [x, y, z] = r.at;
  return `(${x},${y},${z}) r${r.rotation}` + (r.carrying ? `, L${r.carrying}` : "");
}

function updatePanel() {
  const t = state.step;
  const frame = frames[t];
  slider.value = String(t);
  document.getElementById("step-label").textContent =
    `step ${t} / ${makespan}` + (t === makespan ? " (end)" : "");
  document.getElementById("actions-head").textContent =
    t < makespan ? `Actions ${t} → ${t + 1}` : `State at ${t} (end of plan)`;
  const body = document.querySelector("#actions tbody");
  body.replaceChildren();
  frame.robots.forEach((r, i) => {
    const tr = document.createElement("tr");
    const action = t < makespan ? (frame.actions[i] ?? "") : "—";
    if (/^wait\b/.test(action) || action === "—") tr.className = "idle";
    for (const text of [`R${i}`, describeRobot(r), action]) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.append(td);
    }
    body.append(tr);
  });
  playButton.textContent = state.playing ? "pause" : "play";
  document.title = `${data.name} — step ${t} — macc view`;
}

// ---------------------------------------------------------------- three.js scene

const THREE = window.THREE;
if (!THREE) throw new Error("three.js did not load (window.THREE is missing)");

const viewport = document.getElementById("viewport");
let renderer;
{
  const probe = document.createElement("canvas");
  const gl = probe.getContext("webgl2");
  if (!gl) {
    fail("WebGL 2 is unavailable in this browser, so the 3D view cannot be drawn.\n" +
      "Enable hardware acceleration, or run Chromium with SwiftShader (software WebGL).");
    throw new Error("WebGL 2 unavailable");
  }
  const dbg = gl.getExtension("WEBGL_debug_renderer_info");
  state.renderer = String(gl.getParameter(dbg ? dbg.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension("WEBGL_lose_context")?.loseContext();
}
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
} catch (e) {
  fail("Could not create a WebGL renderer: " + e.message);
  throw e;
}
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(COLORS.background, 1);
viewport.append(renderer.domElement);

const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 1000);

scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8a80, 1.9));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-0.45, 1.0, 0.75).multiplyScalar(WX + WY + WZ);
scene.add(sun);

/** Three.js position of the centre of world cell (x, y, z). */
function cellCentre(x, y, z) {
  return new THREE.Vector3(x + 0.5, z + 0.5, -(y + 0.5));
}

const geometries = new Map();
function boxGeometry(sx, sy, sz) {
  const key = `${sx}|${sy}|${sz}`;
  let g = geometries.get(key);
  if (!g) {
    const box = new THREE.BoxGeometry(sx, sy, sz);
    g = { box, edges: new THREE.EdgesGeometry(box) };
    geometries.set(key, g);
  }
  return g;
}

const lambert = (color) => new THREE.MeshLambertMaterial({ color });
const MATERIALS = {
  structure: lambert(COLORS.structure),
  scaffold: lambert(COLORS.scaffold),
  robot: lambert(COLORS.robot),
  carried: lambert(COLORS.carried),
  robotBar: lambert(0x3a3220),
  ghost: new THREE.MeshBasicMaterial({ color: COLORS.ghost, transparent: true, opacity: 0.35, depthWrite: false }),
  edge: new THREE.LineBasicMaterial({ color: COLORS.edge, transparent: true, opacity: 0.55 }),
  ghostEdge: new THREE.LineBasicMaterial({ color: 0x8a9ab8, transparent: true, opacity: 0.7 }),
};

/** A box with outlined edges; `size` in three.js axes, `centre` a Vector3. */
function addBox(group, size, centre, material, edgeMaterial, tag) {
  const g = boxGeometry(size[0], size[1], size[2]);
  const mesh = new THREE.Mesh(g.box, material);
  mesh.position.copy(centre);
  mesh.userData.tag = tag;
  group.add(mesh);
  if (edgeMaterial) {
    const edges = new THREE.LineSegments(g.edges, edgeMaterial);
    edges.position.copy(centre);
    group.add(edges);
  }
  return mesh;
}

/** Three.js box size of a line of `length` cells with rotation `r`, shrunk by `inset`. */
function lineSize(length, r, inset, height = 1 - inset) {
  const long = length - inset;
  const thin = 1 - inset;
  return r === 0 ? [long, height, thin] : [thin, height, long];
}

function textTexture(text, color, px = 64, bold = true) {
  const canvas = document.createElement("canvas");
  const ctx = canvas.getContext("2d");
  const font = `${bold ? "bold " : ""}${px}px "DejaVu Sans", "Liberation Sans", sans-serif`;
  ctx.font = font;
  const w = Math.ceil(ctx.measureText(text).width) + px / 2;
  canvas.width = w;
  canvas.height = Math.ceil(px * 1.3);
  ctx.font = font;
  ctx.fillStyle = color;
  ctx.textBaseline = "middle";
  ctx.textAlign = "center";
  ctx.fillText(text, w / 2, canvas.height / 2);
  const tex = new THREE.CanvasTexture(canvas);
  tex.colorSpace = THREE.SRGBColorSpace;
  tex.anisotropy = 4;
  return { tex, aspect: w / canvas.height };
}

function sprite(text, color, height) {
  const { tex, aspect } = textTexture(text, color);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true }));
  s.scale.set(height * aspect, height, 1);
  s.renderOrder = 10;
  return s;
}

// ---- static scene: floor, grid, bounds, axes, depot pad

const DEPOT_GAP = 0.6;
const depotSlotsPerRow = Math.max(1, Math.floor(WX / 1.25));
const depotRows = Math.max(1, Math.ceil(robotCount / depotSlotsPerRow));
const DEPOT_DEPTH = 0.75 + depotRows * 1.25;

{
  const floor = new THREE.Mesh(new THREE.PlaneGeometry(WX, WY), lambert(COLORS.floor));
  floor.rotation.x = -Math.PI / 2;
  floor.position.set(WX / 2, -0.002, -WY / 2);
  scene.add(floor);

  const pts = [];
  for (let i = 0; i <= WX; i++) pts.push(i, 0.001, 0, i, 0.001, -WY);
  for (let j = 0; j <= WY; j++) pts.push(0, 0.001, -j, WX, 0.001, -j);
  const gridGeom = new THREE.BufferGeometry();
  gridGeom.setAttribute("position", new THREE.Float32BufferAttribute(pts, 3));
  scene.add(new THREE.LineSegments(gridGeom, new THREE.LineBasicMaterial({ color: COLORS.grid })));

  const bounds = new THREE.LineSegments(
    new THREE.EdgesGeometry(new THREE.BoxGeometry(WX, WZ, WY)),
    new THREE.LineBasicMaterial({ color: COLORS.bounds, transparent: true, opacity: 0.8 }),
  );
  bounds.position.set(WX / 2, WZ / 2, -WY / 2);
  scene.add(bounds);

  // The depot: a pad outside the grid, on the world's y < 0 side, where idle robots park.
  const pad = new THREE.Mesh(new THREE.PlaneGeometry(WX, DEPOT_DEPTH), lambert(COLORS.depot));
  pad.rotation.x = -Math.PI / 2;
  pad.position.set(WX / 2, -0.002, DEPOT_GAP + DEPOT_DEPTH / 2);
  scene.add(pad);
  const { tex, aspect } = textTexture("DEPOT", "#6b5a2c", 96);
  const labelH = 0.45;
  const label = new THREE.Mesh(
    new THREE.PlaneGeometry(Math.min(labelH * aspect, WX * 0.9), labelH),
    new THREE.MeshBasicMaterial({ map: tex, transparent: true, depthWrite: false }),
  );
  label.rotation.x = -Math.PI / 2;
  label.position.set(WX / 2, 0.002, DEPOT_GAP + DEPOT_DEPTH - 0.33);
  scene.add(label);

  // A small axis gizmo at the origin: world x along three x, world y along three -z.
  const axisColor = 0x4d5566;
  const axisLen = Math.max(1.2, Math.min(WX, WY) * 0.35);
  const xArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0.01, 0.3), axisLen, axisColor, 0.3, 0.18);
  const yArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, -1), new THREE.Vector3(-0.3, 0.01, 0), axisLen, axisColor, 0.3, 0.18);
  scene.add(xArrow, yArrow);
  const ax = sprite("x", "#4d5566", 0.45);
  ax.position.set(axisLen + 0.35, 0.15, 0.3);
  const ay = sprite("y", "#4d5566", 0.45);
  ay.position.set(-0.3, 0.15, -axisLen - 0.35);
  const origin = sprite("(0,0,0)", "#4d5566", 0.32);
  origin.position.set(-0.45, 0.15, 0.55);
  scene.add(ax, ay, origin);
}

/** Where robot `i` parks on the depot pad (three.js coordinates of its cell centre). */
function depotSpot(i) {
  const row = Math.floor(i / depotSlotsPerRow);
  const col = i % depotSlotsPerRow;
  const used = Math.min(robotCount - row * depotSlotsPerRow, depotSlotsPerRow);
  const x0 = WX / 2 - (used * 1.25) / 2 + 0.625;
  return new THREE.Vector3(x0 + col * 1.25, 0.5, DEPOT_GAP + 0.1 + 0.625 + row * 1.25);
}

const labels = [];
for (let i = 0; i < robotCount; i++) {
  const s = sprite(`R${i}`, "#1d2430", 0.42);
  labels.push(s);
  scene.add(s);
}

// ---- dynamic scene, rebuilt at every step

const dynamic = new THREE.Group();
scene.add(dynamic);
const blockKey = (b) => `${b.length}|${b.length === 1 ? 0 : b.rotation}|${b.at.join(",")}`;

function buildStep(t) {
  dynamic.clear();
  const frame = frames[t];
  const counts = { blockMeshes: 0, ghostMeshes: 0, robotMeshes: 0, carriedMeshes: 0, robotsInWorld: 0 };
  const present = new Set();
  for (const b of frame.blocks) {
    present.add(blockKey(b));
    const material = b.kind === "scaffold" ? MATERIALS.scaffold : MATERIALS.structure;
    addBox(dynamic, lineSize(b.length, b.rotation, 0.04), cellCentre(...b.at), material, MATERIALS.edge, "block");
    counts.blockMeshes++;
  }
  if (state.ghost) {
    for (const b of data.goal) {
      if (present.has(blockKey(b))) continue;
      addBox(dynamic, lineSize(b.length, b.rotation, 0.02), cellCentre(...b.at), MATERIALS.ghost, MATERIALS.ghostEdge, "ghost");
      counts.ghostMeshes++;
    }
  }
  frame.robots.forEach((r, i) => {
    const centre = r.at ? cellCentre(...r.at) : depotSpot(i);
    if (r.at) counts.robotsInWorld++;
    addBox(dynamic, [0.84, 0.84, 0.84], centre, MATERIALS.robot, MATERIALS.edge, "robot");
    // A dark bar on top along the driving axis (x when r = 0, y when r = 1).
    const bar = r.rotation === 0 ? [0.84, 0.06, 0.16] : [0.16, 0.06, 0.84];
    addBox(dynamic, bar, centre.clone().add(new THREE.Vector3(0, 0.45, 0)), MATERIALS.robotBar, null, "robot-bar");
    counts.robotMeshes++;
    let top = centre.y + 0.5;
    if (r.carrying) {
      const c = centre.clone().add(new THREE.Vector3(0, 1, 0));
      addBox(dynamic, lineSize(r.carrying, r.rotation, 0.14, 0.8), c, MATERIALS.carried, MATERIALS.edge, "carried");
      counts.carriedMeshes++;
      top = c.y + 0.4;
    }
    labels[i].position.set(centre.x, top + 0.35, centre.z);
  });
  let meshes = 0;
  scene.traverse((o) => { if (o.isMesh) meshes++; });
  counts.meshCount = meshes;
  state.counts = counts;
}

// ---------------------------------------------------------------- camera: orbit, pan, zoom

const worldMin = new THREE.Vector3(0, 0, -WY);
const worldMax = new THREE.Vector3(WX, WZ, DEPOT_GAP + DEPOT_DEPTH);
const home = {
  target: new THREE.Vector3().addVectors(worldMin, worldMax).multiplyScalar(0.5),
  theta: -0.5, // azimuth around the up axis; 0 = looking from the depot side
  phi: 0.95, // angle from straight up
};
home.target.y = WZ * 0.3;
const orbit = { target: home.target.clone(), theta: home.theta, phi: home.phi, radius: 10 };

function fitRadius() {
  const r = worldMin.distanceTo(worldMax) / 2;
  const vHalf = THREE.MathUtils.degToRad(camera.fov / 2);
  const hHalf = Math.atan(Math.tan(vHalf) * camera.aspect);
  return (r / Math.sin(Math.min(vHalf, hHalf))) * 1.02;
}

function applyCamera() {
  const { target, theta, phi, radius } = orbit;
  camera.position.set(
    target.x + radius * Math.sin(phi) * Math.sin(theta),
    target.y + radius * Math.cos(phi),
    target.z + radius * Math.sin(phi) * Math.cos(theta),
  );
  camera.lookAt(target);
}

function resetView() {
  orbit.target.copy(home.target);
  orbit.theta = home.theta;
  orbit.phi = home.phi;
  orbit.radius = fitRadius();
  applyCamera();
  requestRender();
}

{
  const canvas = renderer.domElement;
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    try {
      canvas.setPointerCapture(e.pointerId);
    } catch {
      // Not an active pointer (e.g. a synthetic event): dragging still works without capture.
    }
    drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey };
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const scale = (orbit.radius * 2 * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2))) / canvas.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
      orbit.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
    } else {
      orbit.theta -= dx * 0.008;
      orbit.phi = THREE.MathUtils.clamp(orbit.phi - dy * 0.008, 0.05, Math.PI / 2 - 0.02);
    }
    applyCamera();
    requestRender();
  });
  const end = (e) => {
    drag = null;
    if (canvas.hasPointerCapture(e.pointerId)) canvas.releasePointerCapture(e.pointerId);
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const fit = fitRadius();
    orbit.radius = THREE.MathUtils.clamp(orbit.radius * Math.exp(e.deltaY * 0.0015), fit * 0.08, fit * 6);
    applyCamera();
    requestRender();
  }, { passive: false });
  canvas.addEventListener("dblclick", resetView);
}

// ---------------------------------------------------------------- rendering and playback

function resize() {
  const w = Math.max(1, viewport.clientWidth);
  const h = Math.max(1, viewport.clientHeight);
  renderer.setSize(w, h, true);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

function renderNow() {
  renderer.render(scene, camera);
  const gl = renderer.getContext();
  if (gl.isContextLost()) {
    fail("The WebGL context was lost.");
    return;
  }
  state.rendered = true;
  writeStatus();
}

let renderQueued = false;
function requestRender() {
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(() => {
    renderQueued = false;
    renderNow();
  });
}

function setStep(t) {
  const n = Math.round(Number(t));
  if (!Number.isFinite(n)) throw new Error(`setStep: not a step: ${t}`);
  state.step = Math.min(Math.max(n, 0), makespan);
  buildStep(state.step);
  updatePanel();
  if (gantt) gantt.setStep(state.step);
  renderNow();
  return state.step;
}

// Playback advances one step per 1/speed seconds on a timer (each step renders at once).
let playTimer = null;
function scheduleTick() {
  clearTimeout(playTimer);
  playTimer = setTimeout(() => {
    if (!state.playing) return;
    if (state.step >= makespan) {
      setPlaying(false);
      return;
    }
    setStep(state.step + 1);
    if (state.step >= makespan) setPlaying(false);
    else scheduleTick();
  }, 1000 / state.speed);
}

function setPlaying(on) {
  state.playing = on && makespan > 0;
  if (state.playing) {
    if (state.step >= makespan) setStep(0);
    scheduleTick();
  } else {
    clearTimeout(playTimer);
  }
  updatePanel();
}

document.getElementById("btn-first").addEventListener("click", () => setStep(0));
document.getElementById("btn-back").addEventListener("click", () => setStep(state.step - 1));
document.getElementById("btn-fwd").addEventListener("click", () => setStep(state.step + 1));
document.getElementById("btn-last").addEventListener("click", () => setStep(makespan));
playButton.addEventListener("click", () => setPlaying(!state.playing));
slider.addEventListener("input", () => setStep(slider.value));
document.getElementById("speed").addEventListener("change", (e) => {
  state.speed = Number(e.target.value);
  if (state.playing) scheduleTick();
});
state.speed = Number(document.getElementById("speed").value);
document.getElementById("ghost-toggle").addEventListener("change", (e) => {
  state.ghost = e.target.checked;
  setStep(state.step);
});
window.addEventListener("keydown", (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== "range") return;
  if (e.target instanceof HTMLSelectElement) return;
  const keys = {
    ArrowRight: () => setStep(state.step + 1),
    ArrowLeft: () => setStep(state.step - 1),
    Home: () => setStep(0),
    End: () => setStep(makespan),
    " ": () => setPlaying(!state.playing),
  };
  const f = keys[e.key];
  if (f) {
    e.preventDefault();
    f();
  }
});
window.addEventListener("resize", () => {
  if (gantt) gantt.redraw();
  resize();
  orbit.radius = Math.min(orbit.radius, fitRadius() * 6);
  requestRender();
});

function stepFromHash() {
  const m = /(?:^#|&)step=(-?\d+)/.exec(location.hash);
  return m ? Number(m[1]) : 0;
}
window.addEventListener("hashchange", () => setStep(stepFromHash()));

window.maccView = {
  setStep,
  get step() { return state.step; },
  frames,
  timeline: data,
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  resetView,
  /** The camera's orbit: azimuth `theta`, polar angle `phi`, distance `radius`, `target`. */
  orbit: () => ({ theta: orbit.theta, phi: orbit.phi, radius: orbit.radius, target: orbit.target.toArray() }),
};

gantt = window.maccGantt(document.getElementById("gantt"), data, (t) => setStep(t));
resize();
orbit.radius = fitRadius();
applyCamera();
setStep(stepFromHash());
document.body.dataset.ready = "1";
document.title = `${data.name} — step ${state.step} — macc view`;
writeStatus();
