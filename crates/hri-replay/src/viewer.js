// The replay's viewer: inflates the inlined three.js, decodes the scene, draws the arm, its
// paths, the barrier and the human's push in 3-D, the force, B_r and C in a 2-D panel, and
// keeps both at one time. `window.replay` tells a test where it is.
const replay = (window.replay = { ready: false, errors: [] });
const status = document.getElementById("status");
// Every error and console error is counted on the page (`data-errors`), for a headless check.
const consoleError = console.error.bind(console);
console.error = (...args) => { replay.errors.push(args.map(String).join(" ")); document.body.dataset.errors = String(replay.errors.length); consoleError(...args); };
window.addEventListener("error", (e) => console.error("uncaught: " + e.message));
window.addEventListener("unhandledrejection", (e) => console.error("unhandled: " + e.reason));
document.body.dataset.errors = "0";

function fail(e) {
  status.textContent = "cannot show this replay: " + e;
  console.error(e);
}

function bytesOf(b64) {
  const s = atob(b64.trim());
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

async function inflate(b64) {
  const stream = new Blob([bytesOf(b64)]).stream().pipeThrough(new DecompressionStream("deflate-raw"));
  return new Response(stream).arrayBuffer();
}

async function moduleUrl(id, rewrite) {
  const text = new TextDecoder().decode(await inflate(document.getElementById(id).textContent));
  return URL.createObjectURL(new Blob([rewrite(text)], { type: "text/javascript" }));
}

// three.module.js imports './three.core.js', OrbitControls 'three': both pointed at the blobs.
async function loadThree() {
  const core = await moduleUrl("three-core", (t) => t);
  const main = await moduleUrl("three-module", (t) => t.replaceAll("'./three.core.js'", JSON.stringify(core)));
  const orbit = await moduleUrl("three-orbit", (t) => t.replace(/from\s*'three'/, "from " + JSON.stringify(main)));
  const THREE = await import(main);
  const { OrbitControls } = await import(orbit);
  return { THREE, OrbitControls };
}

// A case's channels: 16-bit steps per channel, summed and scaled back.
async function decode(c) {
  const bytes = new DataView(await inflate(c.data));
  const n = c.frames;
  const ch = {};
  c.channels.forEach((m, k) => {
    const a = new Float64Array(n);
    let q = 0;
    for (let i = 0; i < n; i++) {
      q = (q + bytes.getUint16(2 * (k * n + i), true)) & 0xffff;
      a[i] = m.offset + m.scale * q;
    }
    ch[m.name] = a;
  });
  return ch;
}

const COLORS = { primary: 0x1f5fbf, ghost: 0xc0392b, desired: 0x222222, reference: 0x1e8449, force: 0xc2185b, torque: 0x7b1fa2 };
const css = (c) => "#" + c.toString(16).padStart(6, "0");

function vec(THREE, ch, name, i) {
  return new THREE.Vector3(ch[name + "0"][i], ch[name + "1"][i], ch[name + "2"][i]);
}

function line(THREE, ch, name, n, color, opacity, dashed) {
  const pts = [];
  for (let i = 0; i < n; i++) pts.push(vec(THREE, ch, name, i));
  const g = new THREE.BufferGeometry().setFromPoints(pts);
  const m = dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: 0.01, gapSize: 0.008, transparent: true, opacity })
    : new THREE.LineBasicMaterial({ color, transparent: true, opacity });
  const l = new THREE.Line(g, m);
  if (dashed) l.computeLineDistances();
  return l;
}

// The arm of one case: a cylinder per segment of the skeleton, a sphere per point.
function arm(THREE, c, ch, radius) {
  const group = new THREE.Group();
  const ghost = c.role === "ghost";
  const mat = new THREE.MeshStandardMaterial({
    color: ghost ? COLORS.ghost : COLORS.primary, transparent: ghost, opacity: ghost ? 0.35 : 1, depthWrite: !ghost,
  });
  const cyl = new THREE.CylinderGeometry(radius, radius, 1, 20);
  const ball = new THREE.SphereGeometry(radius * 1.3, 20, 14);
  const links = [], joints = [];
  for (let p = 0; p < c.points; p++) {
    const j = new THREE.Mesh(ball, mat);
    group.add(j);
    joints.push(j);
    if (p > 0) {
      const l = new THREE.Mesh(cyl, mat);
      group.add(l);
      links.push(l);
    }
  }
  const up = new THREE.Vector3(0, 1, 0);
  group.userData.place = (i) => {
    let prev = null;
    for (let p = 0; p < c.points; p++) {
      const v = vec(THREE, ch, "s" + p + "_", i);
      joints[p].position.copy(v);
      if (prev) {
        const d = v.clone().sub(prev), len = d.length(), l = links[p - 1];
        l.visible = len > 1e-6;
        if (l.visible) {
          l.position.copy(prev).addScaledVector(d, 0.5);
          l.quaternion.setFromUnitVectors(up, d.divideScalar(len));
          l.scale.set(1, len, 1);
        }
      }
      prev = v;
    }
  };
  return group;
}

// The description's primitives (URDF's axes: cylinders and capsules along z), each in a group
// per frame that the frame's placement moves: the base's once, a body's at every frame. A
// ghost draws its bodies' only.
function solids(THREE, c, ch) {
  const group = new THREE.Group();
  const ghost = c.role === "ghost";
  const frames = new Map();
  const frameOf = (f) => {
    if (!frames.has(f)) { const g = new THREE.Group(); group.add(g); frames.set(f, g); }
    return frames.get(f);
  };
  const geometry = (s) => {
    switch (s.kind) {
      case "box": return new THREE.BoxGeometry(s.size_m[0], s.size_m[1], s.size_m[2]);
      case "cylinder": return new THREE.CylinderGeometry(s.radius_m, s.radius_m, s.length_m, 24).rotateX(Math.PI / 2);
      case "capsule": return new THREE.CapsuleGeometry(s.radius_m, s.length_m, 8, 24).rotateX(Math.PI / 2);
      default: return new THREE.SphereGeometry(s.radius_m, 24, 16);
    }
  };
  let count = 0;
  for (const s of c.solids) {
    // The base does not move: a ghost's would cover the solid case's own.
    if (ghost && s.frame === 0) continue;
    count++;
    const rgba = s.rgba || [0.62, 0.66, 0.72, 1];
    const alpha = ghost ? 0.25 : rgba[3];
    const mat = new THREE.MeshStandardMaterial({
      color: ghost ? COLORS.ghost : new THREE.Color(rgba[0], rgba[1], rgba[2]), transparent: alpha < 1, opacity: alpha, depthWrite: alpha >= 1,
    });
    const m = new THREE.Mesh(geometry(s.shape), mat);
    m.position.set(...s.translation_m);
    m.quaternion.set(s.rotation[1], s.rotation[2], s.rotation[3], s.rotation[0]);
    frameOf(s.frame).add(m);
  }
  group.userData.count = count;
  group.userData.place = (i) => {
    for (const [f, g] of frames) {
      if (f === 0) continue;
      g.position.copy(vec(THREE, ch, "s" + f + "_", i));
      const q = (k) => ch["r" + (f - 1) + "_" + k][i];
      g.quaternion.set(q(1), q(2), q(3), q(0)).normalize();
    }
  };
  return group;
}

function arrow(THREE, color) {
  const a = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, color);
  a.userData.set = (origin, v, scale) => {
    const len = v.length() * scale;
    a.visible = len > 1e-9;
    if (!a.visible) return;
    a.position.copy(origin);
    a.setDirection(v.clone().normalize());
    a.setLength(len, Math.min(0.3 * len, 0.04), Math.min(0.15 * len, 0.02));
  };
  return a;
}

function toolAxes(THREE, size) {
  const g = new THREE.Group();
  [0xd32f2f, 0x388e3c, 0x1976d2].forEach((color, k) => {
    const dir = new THREE.Vector3(k === 0 ? 1 : 0, k === 1 ? 1 : 0, k === 2 ? 1 : 0);
    g.add(new THREE.ArrowHelper(dir, new THREE.Vector3(), size, color, 0.25 * size, 0.12 * size));
  });
  return g;
}

function frameAt(t, times) {
  let lo = 0, hi = times.length - 1;
  if (t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

function extent(arrays) {
  let lo = Infinity, hi = -Infinity;
  for (const a of arrays) for (const v of a) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
  return [lo, hi];
}

// The 2-D panel: ‖f_H‖, B_r per axis and C over time for every case, a cursor at `t`.
function drawPanel(canvas, scene, data, t, tMax) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) { canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr); }
  const g = canvas.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  const rows = [
    { title: "‖f_H‖ (N), position rows", series: data.map((d, k) => [{ v: d.fnorm, c: k }]) },
    { title: "B_r per axis (" + (scene.cases.find((c) => c.b_r.length) || { b_r: [{ unit: "" }] }).b_r[0].unit + ")", series: data.map((d, k) => d.br.map((v, a) => ({ v, c: k, a }))) },
    { title: "C = ∫‖f_H‖² dt (N²·s)", series: data.map((d, k) => [{ v: d.ch.c, c: k }]) },
  ];
  // A run driven outside the library may carry no B_r: no row for it then.
  if (!scene.cases.some((c) => c.b_r.length)) rows.splice(1, 1);
  const rot = scene.cases.find((c) => c.b_r_rotational.length);
  if (rot) rows.splice(rows.length - 1, 0, { title: "rotational B_r per axis (" + rot.b_r_rotational[0].unit + ")", series: data.map((d, k) => d.bo.map((v, a) => ({ v, c: k, a }))) });
  const left = 54, right = 10, rowH = h / rows.length;
  rows.forEach((row, r) => {
    const top = r * rowH + 18, bottom = (r + 1) * rowH - 22, pw = w - left - right;
    const all = row.series.flat();
    const [lo, hi] = extent(all.map((s) => s.v));
    g.fillStyle = "#222"; g.font = "12px system-ui"; g.fillText(row.title, left, top - 5);
    g.strokeStyle = "#bbb"; g.strokeRect(left, top, pw, bottom - top);
    g.fillStyle = "#555"; g.font = "11px system-ui";
    const fmt = (v) => (Math.abs(v) < 1e-3 * Math.max(Math.abs(lo), Math.abs(hi)) ? "0" : String(Number(v.toPrecision(3))));
    g.fillText(fmt(hi), 4, top + 9); g.fillText(fmt(lo), 4, bottom);
    g.fillText("0 s", left, bottom + 13); g.fillText(tMax.toFixed(1) + " s", left + pw - 34, bottom + 13);
    const X = (tt) => left + (pw * tt) / tMax, Y = (v) => bottom - ((v - lo) / (hi - lo)) * (bottom - top);
    for (const s of all) {
      const d = data[s.c];
      g.strokeStyle = css(scene.cases[s.c].role === "ghost" ? COLORS.ghost : COLORS.primary);
      g.globalAlpha = s.a === undefined ? 1 : 1 - 0.25 * s.a;
      g.setLineDash(s.a ? [4 * s.a, 2] : []);
      g.beginPath();
      for (let i = 0; i < d.t.length; i++) { const x = X(d.t[i]), y = Y(s.v[i]); i ? g.lineTo(x, y) : g.moveTo(x, y); }
      g.stroke();
    }
    g.globalAlpha = 1; g.setLineDash([]);
    data.forEach((d, k) => {
      const stop = scene.cases[k].stopped;
      if (stop) { g.strokeStyle = "#b00020"; g.beginPath(); g.moveTo(X(stop.t_s), top); g.lineTo(X(stop.t_s), bottom); g.stroke(); }
    });
    g.strokeStyle = "#000"; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(X(t), top); g.lineTo(X(t), bottom); g.stroke();
    g.lineWidth = 1;
  });
  replay.cursorX = left + ((w - left - right) * t) / tMax;
}

function header(scene) {
  status.textContent = "";
  const values = document.createElement("div");
  values.className = "values";
  values.textContent = scene.header.map(([k, v]) => k + " " + v).join(" · ");
  status.appendChild(values);
  for (const c of scene.cases) {
    const d = document.createElement("div");
    if (c.stopped) {
      d.className = "stopped";
      d.textContent = c.name + ": STOPPED at t = " + c.stopped.t_s + " s: " + c.stopped.message.replace(/^t = [^:]*: /, "");
    } else {
      d.className = "completed";
      d.textContent = c.name + ": completed";
    }
    status.appendChild(d);
  }
}

function legend(scene, forceScale) {
  const el = document.getElementById("legend");
  const item = (color, text) => `<span class="swatch" style="background:${css(color)}"></span>${text}`;
  const cases = scene.cases.map((c) => item(c.role === "ghost" ? COLORS.ghost : COLORS.primary, c.name + (c.role === "ghost" ? " (ghost)" : ""))).join("");
  const n = Math.pow(10, Math.round(Math.log10(0.1 / forceScale)));
  el.innerHTML = cases + item(COLORS.desired, "desired path x_d") + item(COLORS.reference, "reference x_m" + (scene.kappa_e_m ? ", barrier κ_e = " + scene.kappa_e_m + " m" : "")) +
    item(COLORS.force, "human force f_H: " + n + " N ↦ " + (n * forceScale).toPrecision(2) + " m") +
    (scene.cases.some((c) => c.torque) ? item(COLORS.torque, "human torque (same scale, N·m)") : "") + " · positions in m, world axes (x red, y green, z blue)";
}

// Every case's channels, with the force's norm and the B_r lines the panel draws.
async function decodeAll(scene) {
  const data = [];
  for (const c of scene.cases) {
    const ch = await decode(c);
    const fnorm = ch.t.map((_, i) => Math.hypot(ch.f0[i], ch.f1[i], ch.f2[i]));
    data.push({ ch, t: ch.t, fnorm, br: c.b_r.map((b) => ch[b.channel]), bo: c.b_r_rotational.map((b) => ch[b.channel]) });
  }
  return data;
}

// The barrier: the ball ‖x − x_m‖ < κ_e around the reference (a circle on a planar task).
function barrierOf(THREE, scene) {
  const k = scene.kappa_e_m;
  if (scene.planar) {
    const ring = [];
    for (let a = 0; a <= 128; a++) ring.push(new THREE.Vector3(k * Math.cos((a * Math.PI) / 64), k * Math.sin((a * Math.PI) / 64), 0));
    return new THREE.Line(new THREE.BufferGeometry().setFromPoints(ring), new THREE.LineBasicMaterial({ color: COLORS.reference, transparent: true, opacity: 0.8 }));
  }
  const ball = new THREE.Mesh(new THREE.SphereGeometry(k, 32, 20), new THREE.MeshBasicMaterial({ color: COLORS.reference, transparent: true, opacity: 0.08, depthWrite: false }));
  ball.add(new THREE.LineSegments(new THREE.WireframeGeometry(new THREE.SphereGeometry(k, 12, 8)), new THREE.LineBasicMaterial({ color: COLORS.reference, transparent: true, opacity: 0.15 })));
  return ball;
}

// One case's objects: its arm, paths, barrier, arrows, tool frame and fault mark.
function caseParts(THREE, scene, c, ch, size) {
  const n = c.frames, ghost = c.role === "ghost";
  const g = new THREE.Group();
  const a = arm(THREE, c, ch, ghost ? size.radius * 0.9 : size.radius);
  g.add(a);
  const bodies = solids(THREE, c, ch);
  g.add(bodies);
  g.add(line(THREE, ch, "x", n, ghost ? COLORS.ghost : COLORS.primary, ghost ? 0.6 : 1, false));
  if (!ghost) {
    g.add(line(THREE, ch, "xd", n, COLORS.desired, 0.9, true));
    g.add(line(THREE, ch, "xr", n, COLORS.reference, 0.9, false));
  }
  const barrier = !ghost && scene.kappa_e_m ? barrierOf(THREE, scene) : null;
  if (barrier) g.add(barrier);
  const force = arrow(THREE, COLORS.force), torque = arrow(THREE, COLORS.torque);
  g.add(force); g.add(torque);
  const axes = c.rotation ? toolAxes(THREE, 0.12 * size.reach) : null;
  if (axes) g.add(axes);
  const fault = new THREE.Mesh(new THREE.SphereGeometry(size.radius * 2.5, 16, 12), new THREE.MeshBasicMaterial({ color: 0xb00020, transparent: true, opacity: 0.7 }));
  fault.visible = false;
  g.add(fault);
  return { group: g, c, ch, arm: a, bodies, force, torque, axes, fault, barrier };
}

// The world: lights, floor grid, axes, every case; sized by the arm's reach (the skeleton's
// length at the start), the force arrows by the run's largest force.
function buildWorld(THREE, scene, data) {
  const world = new THREE.Scene();
  world.background = new THREE.Color(0xf4f6f8);
  world.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(2, -3, 4);
  world.add(sun);
  const c0 = scene.cases[0], d0 = data[0].ch;
  let reach = 0;
  for (let p = 1; p < c0.points; p++) reach += vec(THREE, d0, "s" + p + "_", 0).distanceTo(vec(THREE, d0, "s" + (p - 1) + "_", 0));
  reach = reach || 1;
  const size = { reach, radius: Math.max(0.012 * reach, 0.004) };
  const grid = new THREE.GridHelper(2 * reach, 20, 0xbbbbbb, 0xdddddd);
  grid.rotation.x = Math.PI / 2; // into the x-y plane: the floor in 3-D, the arm's plane when planar
  world.add(grid);
  world.add(new THREE.AxesHelper(0.2 * reach));
  const fMax = Math.max(1e-9, ...data.map((d) => Math.max(...d.fnorm)));
  const parts = scene.cases.map((c, k) => caseParts(THREE, scene, c, data[k].ch, size));
  parts.forEach((p) => world.add(p.group));
  return { world, parts, forceScale: (0.3 * reach) / fMax };
}

// Every case at time t: the arm, its arrows, its tool frame, its barrier and fault mark.
function place(THREE, parts, t, forceScale) {
  for (const p of parts) {
    const i = frameAt(t, p.ch.t);
    p.arm.userData.place(i);
    p.bodies.userData.place(i);
    const tool = vec(THREE, p.ch, "x", i);
    p.force.userData.set(tool, vec(THREE, p.ch, "f", i), forceScale);
    if (p.c.torque) p.torque.userData.set(tool, vec(THREE, p.ch, "tq", i), forceScale);
    else p.torque.visible = false;
    if (p.axes) {
      const R = (k) => p.ch["R" + k][i];
      const m = new THREE.Matrix4().set(R(0), R(1), R(2), 0, R(3), R(4), R(5), 0, R(6), R(7), R(8), 0, 0, 0, 0, 1);
      p.axes.position.copy(tool);
      p.axes.quaternion.setFromRotationMatrix(m);
    }
    if (p.barrier) p.barrier.position.copy(vec(THREE, p.ch, "xr", i));
    p.fault.visible = !!p.c.stopped && t >= p.c.stopped.t_s - 1e-12;
    p.fault.position.copy(tool);
  }
}

// The camera frames every path and the arm's start: their bounding box's centre, from a
// distance that holds the box (from above on a planar task).
function camera3(THREE, scene, data) {
  const box = new THREE.Box3();
  scene.cases.forEach((c, k) => {
    const ch = data[k].ch;
    for (let i = 0; i < c.frames; i += Math.max(1, Math.floor(c.frames / 500))) {
      for (const name of ["x", "xd"]) box.expandByPoint(vec(THREE, ch, name, i));
    }
    for (let p = 0; p < c.points; p++) box.expandByPoint(vec(THREE, ch, "s" + p + "_", 0));
  });
  const target = box.getCenter(new THREE.Vector3());
  const r = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01 * r, 100 * r);
  const dir = scene.planar ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(1.2, -1.4, 0.8).normalize();
  camera.up.set(0, scene.planar ? 1 : 0, scene.planar ? 0 : 1);
  camera.position.copy(target).addScaledVector(dir, 2.6 * r);
  return { camera, target };
}

// What a headless check reads of the page, on its <body>.
function report(scene, parts) {
  document.body.dataset.time = String(replay.time);
  document.body.dataset.solids = String(parts.reduce((n, p) => n + p.bodies.userData.count, 0));
  document.body.dataset.cursorX = String(replay.cursorX);
  document.body.dataset.stopped = scene.cases.filter((c) => c.stopped).map((c) => c.name + "@" + c.stopped.t_s).join(";");
  document.body.dataset.loadMs = String(Math.round(performance.now()));
  document.body.dataset.ready = "1";
}

async function main() {
  const scene = JSON.parse(document.getElementById("scene").textContent);
  const { THREE, OrbitControls } = await loadThree();
  header(scene);
  const data = await decodeAll(scene);
  const tMax = Math.max(...data.map((d) => d.t[d.t.length - 1]));
  const view = document.getElementById("view"), panel = document.getElementById("panel");
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  const { world, parts, forceScale } = buildWorld(THREE, scene, data);
  const { camera, target } = camera3(THREE, scene, data);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(target);
  controls.update();
  legend(scene, forceScale);
  const render = () => renderer.render(world, camera);

  const slider = document.getElementById("slider"), timeLabel = document.getElementById("time");
  const play = document.getElementById("play"), speed = document.getElementById("speed");
  const steps = Math.max(...scene.cases.map((c) => c.frames)) - 1;
  slider.max = String(steps);
  let t = 0, playing = false, last = null;
  function show(tt) {
    t = Math.min(Math.max(tt, 0), tMax);
    place(THREE, parts, t, forceScale);
    timeLabel.textContent = "t = " + t.toFixed(2) + " s / " + tMax.toFixed(1) + " s";
    slider.value = String(Math.round((t / tMax) * steps));
    drawPanel(panel, scene, data, t, tMax);
    replay.time = t;
  }
  function resize() {
    renderer.setSize(view.clientWidth, view.clientHeight);
    camera.aspect = view.clientWidth / Math.max(view.clientHeight, 1);
    camera.updateProjectionMatrix();
    drawPanel(panel, scene, data, t, tMax);
  }
  function setPlaying(on) { playing = on; last = null; play.textContent = on ? "pause" : "play"; }
  function frame(now) {
    if (playing) {
      if (last !== null) {
        const next = t + ((now - last) / 1000) * Number(speed.value);
        show(next);
        if (next >= tMax) setPlaying(false);
      }
      last = now;
    }
    render();
    requestAnimationFrame(frame);
  }
  play.addEventListener("click", () => { if (!playing && t >= tMax) show(0); setPlaying(!playing); });
  slider.addEventListener("input", () => show((Number(slider.value) / steps) * tMax));
  controls.addEventListener("change", render);
  window.addEventListener("resize", resize);
  resize();
  show(0);
  render();
  requestAnimationFrame(frame);
  Object.assign(replay, { ready: true, tMax, frames: steps + 1, setTime: (tt) => { show(tt); render(); return replay.cursorX; } });
  // `#t=<s>` in the address opens the replay at that time (a link to an instant, a headless
  // screenshot of it), by moving the slider there as a hand would.
  const at = /[#&]t=([0-9.eE+-]+)/.exec(location.hash);
  if (at) {
    slider.value = String(Math.round((Math.min(Math.max(Number(at[1]), 0), tMax) / tMax) * steps));
    slider.dispatchEvent(new Event("input"));
    render();
  }
  report(scene, parts);
}

main().catch(fail);
