// swarm_view's page: a Foxglove WebSocket protocol (foxglove.websocket.v1) client that draws
// /swarm/scene (foxglove.SceneUpdate) with three.js in the frames of /swarm/tf, plots E from
// /swarm/metrics against the step and lists the events. Messages only update the latest
// state; drawing happens once per display frame, so 100 Hz of state costs one parse each.
// Replaying a finished run (swarm_view --replay), /swarm/metrics carries `replay` and the page
// shows play/pause, a seek slider and the speed, which set the server's replay/* parameters
// (setParameters, the protocol's `parameters` capability).
// <body data-drawn data-step data-replay> expose what is drawn (for automated checks).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const SUBPROTOCOL = "foxglove.websocket.v1";
const TOPICS = ["/swarm/scene", "/swarm/tf", "/swarm/metrics"];
const LINE_STRIP = 0, LINE_LOOP = 1;
const PLOT_POINTS = 5000;

// --- three.js scene (world ENU: z up) --------------------------------------------------
const container = document.getElementById("scene");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
container.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x16181d);
const camera = new THREE.PerspectiveCamera(50, 1, 0.01, 100);
camera.up.set(0, 0, 1);
camera.position.set(1.6, -1.6, 1.9);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0, 1);
scene.add(new THREE.AmbientLight(0xffffff, 0.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.2);
sun.position.set(2, -3, 5);
scene.add(sun);
const grid = new THREE.GridHelper(4, 20, 0x444444, 0x2a2a2a);
grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; ours is the ground plane x-y
scene.add(grid);
scene.add(new THREE.AxesHelper(0.3));

function resize() {
  const w = container.clientWidth, h = container.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", resize);
resize();

// Unit primitives; foxglove cylinders run along z, three's along y.
const boxGeometry = new THREE.BoxGeometry(1, 1, 1);
const sphereGeometry = new THREE.SphereGeometry(0.5, 16, 12);
const cylinderGeometry = new THREE.CylinderGeometry(0.5, 0.5, 1, 20).rotateX(Math.PI / 2);

const frames = new Map();   // frame id -> THREE.Group (world -> frame from /swarm/tf)
const objects = new Map();  // entity/primitive key -> THREE.Object3D
function frameGroup(id) {
  if (id === "world" || id === "") return scene;
  let g = frames.get(id);
  if (!g) { g = new THREE.Group(); scene.add(g); frames.set(id, g); }
  return g;
}
function colour(material, c) {
  material.color.setRGB(c.r, c.g, c.b);
  material.opacity = c.a;
  material.transparent = c.a < 1;
}
function setPose(o, p) {
  o.position.set(p.position.x, p.position.y, p.position.z);
  o.quaternion.set(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w);
}
function solid(key, geometry, parent) {
  let o = objects.get(key);
  if (!o) {
    o = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ roughness: 0.6 }));
    objects.set(key, o);
  }
  if (o.parent !== parent) parent.add(o);
  return o;
}
function line(key, type, parent) {
  let o = objects.get(key);
  const Kind = type === LINE_LOOP ? THREE.LineLoop : type === LINE_STRIP ? THREE.Line : THREE.LineSegments;
  if (o && !(o instanceof Kind && o.constructor === Kind)) { o.removeFromParent(); o.geometry.dispose(); o = null; }
  if (!o) {
    o = new Kind(new THREE.BufferGeometry(), new THREE.LineBasicMaterial());
    objects.set(key, o);
  }
  if (o.parent !== parent) parent.add(o);
  return o;
}

function drawScene(update) {
  const used = new Set();
  let drawn = 0;
  for (const e of update.entities) {
    const parent = frameGroup(e.frame_id);
    if (/^uav_\d+$/.test(e.id)) drawn++;
    const put = (kind, list, geometry) => list.forEach((p, i) => {
      const key = `${e.id}/${kind}/${i}`;
      const o = solid(key, geometry, parent);
      setPose(o, p.pose);
      o.scale.set(p.size.x, p.size.y, p.size.z);
      colour(o.material, p.color);
      used.add(key);
    });
    put("cube", e.cubes, boxGeometry);
    put("sphere", e.spheres, sphereGeometry);
    put("cylinder", e.cylinders, cylinderGeometry);
    e.lines.forEach((l, i) => {
      const key = `${e.id}/line/${i}`;
      const o = line(key, l.type, parent);
      // setFromPoints reuses a position attribute of the old size: a new geometry when it grows.
      const pos = o.geometry.getAttribute("position");
      if (pos && pos.count !== l.points.length) { o.geometry.dispose(); o.geometry = new THREE.BufferGeometry(); }
      o.geometry.setFromPoints(l.points.map((p) => new THREE.Vector3(p.x, p.y, p.z)));
      setPose(o, l.pose);
      colour(o.material, l.color);
      used.add(key);
    });
  }
  for (const [key, o] of objects) {
    if (used.has(key)) continue;
    o.removeFromParent();
    if (o.isLine) o.geometry.dispose();
    o.material.dispose();
    objects.delete(key);
  }
  document.body.dataset.drawn = String(drawn);
}

function applyTransforms(tf) {
  const live = new Set();
  for (const t of tf.transforms) {
    const g = frameGroup(t.child_frame_id);
    g.position.set(t.translation.x, t.translation.y, t.translation.z);
    g.quaternion.set(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
    g.visible = true;
    live.add(t.child_frame_id);
  }
  for (const [id, g] of frames) if (!live.has(id)) g.visible = false;
}

// --- E versus step plot and events -------------------------------------------------------
const plot = document.getElementById("plot");
const plotCtx = plot.getContext("2d");
const series = [];  // [step, E]
function drawPlot() {
  const w = plot.width, h = plot.height, pad = 28;
  plotCtx.fillStyle = "#0e0f12";
  plotCtx.fillRect(0, 0, w, h);
  plotCtx.fillStyle = "#aaa";
  plotCtx.fillText("E [m] vs step", pad, 12);
  if (series.length < 2) return;
  const s0 = series[0][0], s1 = series[series.length - 1][0];
  const emax = Math.max(1e-3, ...series.map((p) => p[1]));
  const x = (s) => pad + (w - pad - 6) * (s - s0) / Math.max(s1 - s0, 1);
  const y = (e) => h - 16 - (h - 36) * e / emax;
  plotCtx.strokeStyle = "#333";
  plotCtx.beginPath(); plotCtx.moveTo(pad, y(0)); plotCtx.lineTo(w - 6, y(0)); plotCtx.stroke();
  plotCtx.fillText(emax.toFixed(3), 0, y(emax) + 4);
  plotCtx.fillText("0", 8, y(0) + 4);
  plotCtx.fillText(String(s0), pad, h - 2);
  plotCtx.fillText(String(s1), w - 40, h - 2);
  plotCtx.strokeStyle = "#4fc3f7";
  plotCtx.beginPath();
  series.forEach(([s, e], i) => (i ? plotCtx.lineTo(x(s), y(e)) : plotCtx.moveTo(x(s), y(e))));
  plotCtx.stroke();
}
const eventsBox = document.getElementById("events");
function addEvent(text, cls) {
  const div = document.createElement("div");
  div.textContent = text;
  if (cls) div.className = cls;
  eventsBox.prepend(div);
}
let lastEventNumber = 0;
function onMetrics(m) {
  if (series.length && m.step < series[series.length - 1][0]) series.length = 0;  // restarted
  if (m.swarm_error_m !== null) series.push([m.step, m.swarm_error_m]);
  if (series.length > PLOT_POINTS) series.splice(0, series.length - PLOT_POINTS);
  // Events are numbered; each message repeats the newest ones. Numbers that start over
  // (a new swarm_view, a replay's seek) list them again.
  const newest = m.events.length ? m.events[m.events.length - 1].n : 0;
  if (newest < lastEventNumber) lastEventNumber = 0;
  for (const e of m.events) {
    if (e.n > lastEventNumber) { lastEventNumber = e.n; addEvent(e.text); }
  }
  const f = (v) => (v === null ? "n/a" : v.toFixed(4) + " m");
  document.getElementById("hud").textContent =
    `step ${m.step}   t ${m.time_s.toFixed(2)} s   live ${m.live}\nE ${f(m.swarm_error_m)}   slot error ${f(m.slot_error_m)}`;
  document.body.dataset.step = String(m.step);
  if (m.replay) showReplay(m.replay);
}

// --- replay controls ---------------------------------------------------------------------
const replayBar = document.getElementById("replay");
const playButton = document.getElementById("replay-play");
const seekSlider = document.getElementById("replay-seek");
const speedSelect = document.getElementById("replay-speed");
let replayState = null;
let seeking = false;  // the user holds the slider: do not move it under them
function setParameters(params) {
  if (sock && sock.readyState === WebSocket.OPEN)
    sock.send(JSON.stringify({ op: "setParameters", parameters: params, id: "page" }));
}
function showReplay(r) {
  replayState = r;
  replayBar.hidden = false;
  playButton.textContent = r.playing ? "pause" : "play";
  seekSlider.min = String(r.first_step);
  seekSlider.max = String(r.last_step);
  if (!seeking) seekSlider.value = String(r.step);
  if (document.activeElement !== speedSelect) speedSelect.value = String(r.speed);
  document.body.dataset.replay = r.playing ? "playing" : "paused";
}
playButton.addEventListener("click", () => {
  if (replayState) setParameters([{ name: "replay/playing", value: !replayState.playing }]);
});
seekSlider.addEventListener("pointerdown", () => { seeking = true; });
seekSlider.addEventListener("pointerup", () => { seeking = false; });
seekSlider.addEventListener("input", () => setParameters([{ name: "replay/step", value: Number(seekSlider.value) }]));
speedSelect.addEventListener("change", () => setParameters([{ name: "replay/speed", value: Number(speedSelect.value) }]));

// --- the protocol ------------------------------------------------------------------------
let latest = { scene: null, tf: null, plot: false, dirty: false };
let sock = null;
function connect(port) {
  const ws = new WebSocket(`ws://${location.hostname}:${port}/`, [SUBPROTOCOL]);
  sock = ws;
  ws.binaryType = "arraybuffer";
  const topicOf = new Map();  // subscription id -> topic
  const decoder = new TextDecoder();
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") {
      const m = JSON.parse(ev.data);
      if (m.op === "advertise") {
        const subs = m.channels.filter((c) => TOPICS.includes(c.topic))
                                .map((c, i) => { topicOf.set(i, c.topic); return { id: i, channelId: c.id }; });
        ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      } else if (m.op === "status") {
        addEvent(`server: ${m.message}`, "status");
      }
      return;
    }
    const view = new DataView(ev.data);
    if (view.getUint8(0) !== 0x01) return;  // Message Data only
    const topic = topicOf.get(view.getUint32(1, true));
    const msg = JSON.parse(decoder.decode(new Uint8Array(ev.data, 13)));
    if (topic === "/swarm/scene") latest.scene = msg;
    else if (topic === "/swarm/tf") latest.tf = msg;
    else if (topic === "/swarm/metrics") { onMetrics(msg); latest.plot = true; }
    latest.dirty = true;
  };
  ws.onopen = () => addEvent(`connected to ws://${location.hostname}:${port}/`);
  ws.onclose = () => {
    addEvent("disconnected; retrying", "status");
    setTimeout(() => connect(port), 1000);
  };
}

function frame() {
  if (latest.dirty) {
    latest.dirty = false;
    if (latest.tf) applyTransforms(latest.tf);
    if (latest.scene) drawScene(latest.scene);
    if (latest.plot) drawPlot();
    latest.plot = false;
  }
  controls.update();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

fetch("/config.json").then((r) => r.json()).then((c) => connect(c.wsPort));
