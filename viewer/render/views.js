// Draws a job's two pictures from its posture.glb and report.json, for scripts/render_views.mjs:
//   eye view:  what the manikin sees along its line of sight (camera at final.eye_xyz looking
//              along final.gaze_dir), the target and the vision cone's footprint marked, the
//              parts that hide the target (report.cone_blocked_by) in magenta;
//   side view: the posture seen from the manikin's right, parts cut to a slab around its
//              sagittal plane so they do not hide it, with the neck angle alpha drawn and
//              labelled (and the trunk and arm angles once they leave upright).
// three.js renders the scene (WebGL, SwiftShader in headless Chromium); the marks and labels are
// drawn with the browser's 2D canvas over the rendered image. Colours are part of the contract
// with tests/render: the target is pure red (#ff0000, unlit), blocking parts magenta, and no mark
// or label uses either colour, so a test can find the target and the blockers by their pixels.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const RED = 0xff0000, MAGENTA = 0xff00ff;
const deg = (r) => (r * 180) / Math.PI, rad = (d) => (d * Math.PI) / 180;
const V = (a) => new THREE.Vector3(a[0], a[1], a[2]);
const Z = new THREE.Vector3(0, 0, 1);

const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.localClippingEnabled = true;
document.body.appendChild(renderer.domElement);
const loader = new GLTFLoader();

const materials = {
  part: new THREE.MeshLambertMaterial({ color: 0xb8bec8, side: THREE.DoubleSide, flatShading: true }),
  // Magenta times any light stays magenta (no green), so the highlight is one hue however lit.
  blocker: new THREE.MeshLambertMaterial({ color: MAGENTA, emissive: 0x700070, side: THREE.DoubleSide, flatShading: true }),
  manikin: new THREE.MeshLambertMaterial({ color: 0xe8903a, flatShading: true }),
  target: new THREE.MeshBasicMaterial({ color: RED }),
  cone: new THREE.MeshBasicMaterial({ color: 0xd02828, transparent: true, opacity: 0.22, side: THREE.DoubleSide, depthWrite: false }),
};

function lights(scene) {
  const hemi = new THREE.HemisphereLight(0xffffff, 0x9aa0a8, 1.6);
  hemi.position.set(0, 0, 1);
  scene.add(hemi);
  const sun = new THREE.DirectionalLight(0xffffff, 1.0);
  sun.position.set(0.5, -0.8, 1.2);
  scene.add(sun);
  // A lamp at the camera: an eye view mostly sees undersides, which sky light leaves dark.
  const head = new THREE.DirectionalLight(0xffffff, 1.2);
  scene.add(head, head.target);
  return head;
}

/// Points the camera lamp along the camera's view.
function aimLamp(job, camera) {
  job.lamp.position.copy(camera.position);
  job.lamp.target.position.copy(camera.getWorldDirection(new THREE.Vector3()).add(camera.position));
  job.lamp.target.updateMatrixWorld();
}

/// The blocking part's material in the eye view: magenta where it lies inside the vision cone
/// (the piece that is in the way), a pale tint elsewhere so the whole part is recognisable. A
/// large part (a fuselage skin) would otherwise fill the picture with one flat colour.
function coneBlocker(eye, axis, halfAngle) {
  const m = new THREE.MeshLambertMaterial({ color: 0xd6b4d6, side: THREE.DoubleSide, flatShading: true });
  const uniforms = { uEye: { value: eye.clone() }, uAxis: { value: axis.clone() }, uCos: { value: Math.cos(halfAngle) } };
  m.onBeforeCompile = (sh) => {
    Object.assign(sh.uniforms, uniforms);
    sh.vertexShader = sh.vertexShader
      .replace('#include <common>', '#include <common>\nvarying vec3 vConeWorld;')
      .replace('#include <project_vertex>', '#include <project_vertex>\nvConeWorld = (modelMatrix * vec4(transformed, 1.0)).xyz;');
    sh.fragmentShader = sh.fragmentShader
      .replace('#include <common>', '#include <common>\nvarying vec3 vConeWorld;\nuniform vec3 uEye;\nuniform vec3 uAxis;\nuniform float uCos;')
      .replace('vec4 diffuseColor = vec4( diffuse, opacity );',
        'bool inCone = dot(normalize(vConeWorld - uEye), uAxis) >= uCos;\nvec4 diffuseColor = vec4( inCone ? vec3(1.0, 0.0, 1.0) : diffuse, opacity );')
      .replace('vec3 totalEmissiveRadiance = emissive;', 'vec3 totalEmissiveRadiance = inCone ? vec3(0.44, 0.0, 0.44) : emissive;');
  };
  m.customProgramCacheKey = () => 'mkp-cone-blocker';
  return m;
}

/// The glTF's root turns our z-up world into glTF's y-up; a parent turning it back gives our
/// world coordinates to everything below, as in report.json.
async function loadJob(url) {
  const gltf = await loader.loadAsync(url);
  const world = new THREE.Group();
  world.rotation.x = Math.PI / 2;
  world.add(gltf.scene);
  const scene = new THREE.Scene();
  scene.add(world);
  const lamp = lights(scene);
  scene.updateMatrixWorld(true);
  // The loader sanitises node names (a STEP part's "bay/rack_2/panel" loses its slashes); the
  // name as written is in userData.name.
  const nameOf = (o) => (o.userData && o.userData.name) || o.name;
  const find = (n) => { let hit = null; scene.traverse((o) => { if (!hit && nameOf(o) === n) hit = o; }); return hit; };
  const parts = find('parts'), manikin = find('manikin');
  return {
    scene,
    lamp,
    parts: parts ? parts.children.map((o) => ({ name: nameOf(o), node: o })) : [],
    members: manikin ? manikin.children.map((o) => ({ name: nameOf(o), node: o })) : [],
    target: find('target'),
    cone: find('vision_cone'),
  };
}

function setMaterial(node, material) {
  node.traverse((o) => { if (o.isMesh) o.material = material; });
}

function project(p, camera, w, h) {
  const v = p.clone().project(camera);
  return { x: (v.x + 1) * 0.5 * w, y: (1 - v.y) * 0.5 * h, front: v.z > -1 && v.z < 1 };
}

function newCanvas(w, h) {
  const c = document.createElement('canvas');
  c.width = w;
  c.height = h;
  return c;
}

/// Text with a dark halo, readable on any background.
function label(ctx, text, x, y, { size = 14, color = '#ffffff', align = 'left', bold = false } = {}) {
  ctx.font = `${bold ? 'bold ' : ''}${size}px "DejaVu Sans", sans-serif`;
  ctx.textAlign = align;
  ctx.textBaseline = 'middle';
  ctx.lineWidth = 4;
  ctx.strokeStyle = 'rgba(0,0,0,0.75)';
  ctx.strokeText(text, x, y);
  ctx.fillStyle = color;
  ctx.fillText(text, x, y);
}

/// A band with one or two lines of text; the figures a reader needs without opening report.json.
function caption(ctx, w, h, lines) {
  const lh = 18, pad = 6, bh = lines.length * lh + 2 * pad;
  ctx.fillStyle = 'rgba(20,24,30,0.72)';
  ctx.fillRect(0, h - bh, w, bh);
  lines.forEach((t, i) => label(ctx, t, 8, h - bh + pad + lh * (i + 0.5), { size: 13, bold: i === 0 }));
}

function stroke(ctx, pts, { color, width = 2, dash = [] }) {
  ctx.setLineDash(dash);
  ctx.lineWidth = width + 2;
  ctx.strokeStyle = 'rgba(0,0,0,0.6)';
  ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
  ctx.stroke();
  ctx.lineWidth = width;
  ctx.strokeStyle = color;
  ctx.stroke();
  ctx.setLineDash([]);
}

function snapshot(scene, camera, w, h) {
  renderer.setSize(w, h, false);
  renderer.render(scene, camera);
  const c = newCanvas(w, h);
  const ctx = c.getContext('2d');
  ctx.drawImage(renderer.domElement, 0, 0);
  return { c, ctx };
}

const png = (c) => c.toDataURL('image/png').split(',')[1];
const fmtDeg = (d) => `${d < 0 ? '\u2212' : ''}${Math.abs(d).toFixed(0)}\u00b0`;
const neckWord = (a) => (Math.abs(a) < 0.5 ? 'neutral' : a > 0 ? 'flexion' : 'extension');

function blockersOf(report) {
  const names = new Set(report.cone_blocked_by || []);
  const why = report.why_not;
  if (why && Array.isArray(why.blocking_parts)) {
    for (const b of why.blocking_parts) names.add(typeof b === 'string' ? b : b && b.name);
  }
  names.delete(undefined);
  return names;
}

function eyeView(job, report, w, h) {
  const f = report.final;
  const eye = V(f.eye_xyz), gaze = V(f.gaze_dir).normalize();
  const visible = report.target_visible ?? report.conditions?.target_visible ?? false;
  const blockers = visible ? new Set() : blockersOf(report);
  const target = job.target ? job.target.getWorldPosition(new THREE.Vector3()) : eye.clone().add(gaze);
  const cone = Math.max(0.5, f.cone_deg || 0);
  const toT = target.clone().sub(eye), dist = toT.length();
  const axis = toT.clone().normalize();
  const blocker = coneBlocker(eye, axis, rad(cone));
  const highlighted = [];
  for (const p of job.parts) {
    const hit = blockers.has(p.name);
    if (hit) highlighted.push(p.name);
    setMaterial(p.node, hit ? blocker : materials.part);
  }
  // The camera sits inside the head; its own members would fill the view.
  for (const m of job.members) { setMaterial(m.node, materials.manikin); m.node.visible = m.name !== 'head' && m.name !== 'neck'; }
  if (job.target) { setMaterial(job.target, materials.target); job.target.visible = true; }
  if (job.cone) job.cone.visible = false;  // seen from its apex it is only edges; its footprint is drawn
  job.scene.background = new THREE.Color(0xdde3ea);

  // Wider than the cone: its footprint fills at most half the height, with the surroundings
  // around it for context (40 deg at least: a cone the solver shrank to 1 deg would else show a
  // featureless piece of skin).
  const fov = Math.min(75, Math.max(40, 4 * cone));
  const camera = new THREE.PerspectiveCamera(fov, w / h, 0.01, 500);
  camera.position.copy(eye);
  const th = rad(f.theta_deg || 0), facing = new THREE.Vector3(-Math.sin(th), Math.cos(th), 0);
  // Looking (almost) straight up or down: the top of the picture is where the body faces.
  camera.up.copy(Math.abs(gaze.z) > 0.98 ? facing : Z);
  camera.lookAt(eye.clone().add(gaze));
  camera.updateMatrixWorld();
  aimLamp(job, camera);
  const { c, ctx } = snapshot(job.scene, camera, w, h);
  blocker.dispose();

  const u = new THREE.Vector3().crossVectors(axis, Math.abs(axis.z) < 0.9 ? Z : new THREE.Vector3(1, 0, 0)).normalize();
  const v = new THREE.Vector3().crossVectors(axis, u);
  const r = dist * Math.tan(rad(cone));
  const rim = [];
  for (let i = 0; i <= 72; i++) {
    const a = (i / 72) * 2 * Math.PI;
    rim.push(project(target.clone().addScaledVector(u, r * Math.cos(a)).addScaledVector(v, r * Math.sin(a)), camera, w, h));
  }
  const t2 = project(target, camera, w, h);
  if (t2.front) {
    stroke(ctx, rim, { color: '#ffd400', width: 2, dash: [8, 5] });
    const top = rim.reduce((a, b) => (b.y < a.y ? b : a));
    if (t2.y - top.y > 40) label(ctx, `vision cone ${fmtDeg(cone)}`, top.x + 8, Math.max(12, top.y - 10), { size: 12, color: '#ffe680' });
    // Ticks around the target, outside its sphere, so the sphere's own pixels stay red.
    const sphere = job.target ? new THREE.Box3().setFromObject(job.target).getSize(new THREE.Vector3()).x / 2 : 0.03;
    const edge = project(target.clone().addScaledVector(u, sphere), camera, w, h);
    const radiusPx = Math.max(6, Math.hypot(edge.x - t2.x, edge.y - t2.y));
    const g = radiusPx + 4, l = 12;
    for (const [dx, dy] of [[1, 0], [-1, 0], [0, 1], [0, -1]]) {
      stroke(ctx, [{ x: t2.x + dx * g, y: t2.y + dy * g }, { x: t2.x + dx * (g + l), y: t2.y + dy * (g + l) }], { color: '#ffffff', width: 2 });
    }
    label(ctx, visible ? 'target' : 'target (hidden)', t2.x + g + l + 4, t2.y - 10, { size: 13 });
    if (!visible) {
      stroke(ctx, Array.from({ length: 41 }, (_, i) => ({ x: t2.x + g * Math.cos(i * Math.PI / 20), y: t2.y + g * Math.sin(i * Math.PI / 20) })), { color: '#ffffff', width: 1.5, dash: [4, 3] });
    }
  }
  const lines = [`Eye view \u2014 ${job.title}`];
  lines.push(visible
    ? `target visible \u00b7 ${dist.toFixed(2)} m from the eyes \u00b7 neck \u03b1 ${fmtDeg(f.alpha_deg)} (${neckWord(f.alpha_deg)}) \u00b7 cone ${fmtDeg(cone)}`
    : highlighted.length ? `target hidden by ${highlighted.join(', ')} (magenta: the part inside the cone) \u00b7 cone ${fmtDeg(cone)}`
      : `target hidden \u00b7 ${dist.toFixed(2)} m from the eyes \u00b7 cone ${fmtDeg(cone)}`);
  caption(ctx, w, h, lines);
  return { png: png(c), highlighted, target_px: t2.front ? [Math.round(t2.x), Math.round(t2.y)] : null, fov_deg: fov };
}

/// Angle of a member's long axis (its local z) from a reference, in the sagittal plane: positive
/// when it leans forward.
function sagittal(node, facing, down) {
  const q = node.getWorldQuaternion(new THREE.Quaternion());
  const a = new THREE.Vector3(0, 0, 1).applyQuaternion(q);
  if (down) a.negate();
  return deg(Math.atan2(a.dot(facing), a.z));
}

function sideView(job, report, w, h) {
  const f = report.final;
  const eye = V(f.eye_xyz), gaze = V(f.gaze_dir).normalize();
  const th = rad(f.theta_deg || 0);
  const facing = new THREE.Vector3(-Math.sin(th), Math.cos(th), 0), right = new THREE.Vector3(Math.cos(th), Math.sin(th), 0);
  const feet = new THREE.Vector3(f.x, f.y, f.z || 0);
  const visible = report.target_visible ?? report.conditions?.target_visible ?? false;
  const blockers = visible ? new Set() : blockersOf(report);

  // Parts outside a slab of +-0.6 m around the sagittal plane are cut away: from the side they
  // would hide the body (a fuselage skin between the camera and the manikin).
  const d0 = right.dot(feet), slab = 0.6;
  const clip = [new THREE.Plane(right.clone(), -d0 + slab), new THREE.Plane(right.clone().negate(), d0 + slab)];
  const ghost = materials.part.clone();
  Object.assign(ghost, { transparent: true, opacity: 0.45, depthWrite: false, clippingPlanes: clip });
  const ghostBlocker = materials.blocker.clone();
  Object.assign(ghostBlocker, { transparent: true, opacity: 0.55, depthWrite: false });
  for (const p of job.parts) setMaterial(p.node, blockers.has(p.name) ? ghostBlocker : ghost);
  for (const m of job.members) { setMaterial(m.node, materials.manikin); m.node.visible = true; }
  if (job.target) { setMaterial(job.target, materials.target); job.target.visible = true; }
  if (job.cone) { setMaterial(job.cone, materials.cone); job.cone.visible = true; }
  job.scene.background = new THREE.Color(0xf3f5f8);

  // The frame: the body, the eye and the line of sight up to the target (at most 1.5 m of it).
  const target = job.target ? job.target.getWorldPosition(new THREE.Vector3()) : eye.clone().addScaledVector(gaze, 1);
  const sight = Math.min(1.5, target.distanceTo(eye));
  const end = eye.clone().addScaledVector(target.clone().sub(eye).normalize(), sight);
  const box = new THREE.Box3();
  for (const m of job.members) box.expandByObject(m.node);
  box.expandByPoint(feet).expandByPoint(end).expandByPoint(eye.clone().addScaledVector(Z, 0.1));
  const s = (p) => p.clone().sub(feet).dot(facing);
  const corners = [];
  for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y]) for (const z of [box.min.z, box.max.z]) corners.push(new THREE.Vector3(x, y, z));
  const ss = corners.map(s), zs = corners.map((p) => p.z);
  let s0 = Math.min(...ss), s1 = Math.max(...ss), z0 = Math.min(...zs) - 0.05, z1 = Math.max(...zs);
  const cs = (s0 + s1) / 2, cz = (z0 + z1) / 2;
  let hw = ((s1 - s0) / 2) * 1.18, hh = ((z1 - z0) / 2) * 1.12 + 0.06;  // room for the caption
  if (hw / hh < w / h) hw = (hh * w) / h; else hh = (hw * h) / w;
  const camera = new THREE.OrthographicCamera(-hw, hw, hh, -hh, 0.01, 100);
  const centre = feet.clone().addScaledVector(facing, cs).setZ(cz);
  camera.position.copy(centre).addScaledVector(right, 30);
  camera.up.copy(Z);
  camera.lookAt(centre);
  camera.updateMatrixWorld();
  aimLamp(job, camera);
  const { c, ctx } = snapshot(job.scene, camera, w, h);

  // The neck angle: level line and line of sight from the eye, the arc between them, alpha.
  const P = (p) => project(p, camera, w, h);
  const e2 = P(eye), reach = Math.min(0.45, Math.max(0.25, sight));
  const level = eye.clone().addScaledVector(facing, reach);
  const lookAt = eye.clone().addScaledVector(gaze, reach);
  stroke(ctx, [e2, P(level)], { color: '#2a6fdb', width: 2, dash: [7, 5] });
  stroke(ctx, [e2, P(end)], { color: '#ffd400', width: 2.5 });
  const a0 = Math.atan2(P(level).y - e2.y, P(level).x - e2.x), a1 = Math.atan2(P(lookAt).y - e2.y, P(lookAt).x - e2.x);
  const rpx = 0.55 * Math.hypot(P(level).x - e2.x, P(level).y - e2.y);
  const arc = [];
  for (let i = 0; i <= 30; i++) {
    const a = a0 + ((a1 - a0) * i) / 30;
    arc.push({ x: e2.x + rpx * Math.cos(a), y: e2.y + rpx * Math.sin(a) });
  }
  stroke(ctx, arc, { color: '#ffffff', width: 2 });
  const mid = (a0 + a1) / 2, alpha = f.alpha_deg || 0;
  label(ctx, `\u03b1 = ${fmtDeg(alpha)} (${neckWord(alpha)})`, e2.x + (rpx + 10) * Math.cos(mid), e2.y + (rpx + 10) * Math.sin(mid) + (alpha > 0 ? 10 : -10),
    { size: 15, bold: true, align: Math.cos(mid) >= 0 ? 'left' : 'right' });
  label(ctx, 'level', P(level).x + 6, P(level).y, { size: 12, color: '#cfe0ff' });
  label(ctx, 'line of sight', P(end).x + 6, P(end).y - 12, { size: 12, color: '#ffe680' });

  // Trunk and arms: drawn and labelled once they leave upright (the posture model may bend them).
  const member = (n) => job.members.find((m) => m.name === n);
  const notes = [];
  const trunk = member('trunk'), arm = member('upper_arm_r');
  const trunkDeg = trunk ? sagittal(trunk.node, facing, false) : 0;
  const armDeg = arm ? sagittal(arm.node, facing, true) : 0;
  for (const [m, a, name] of [[trunk, trunkDeg, 'trunk'], [arm, armDeg, 'upper arm']]) {
    if (!m || Math.abs(a) < 5) continue;
    const bb = new THREE.Box3().setFromObject(m.node), len = bb.max.z - bb.min.z + 0.2;
    const o = m.node.getWorldPosition(new THREE.Vector3());
    const ax = new THREE.Vector3(0, 0, 1).applyQuaternion(m.node.getWorldQuaternion(new THREE.Quaternion()));
    stroke(ctx, [P(o.clone().addScaledVector(ax, -len / 2)), P(o.clone().addScaledVector(ax, len / 2))], { color: '#1f8f4e', width: 2 });
    label(ctx, `${name} ${fmtDeg(a)}`, P(o).x + 10, P(o).y, { size: 13 });
    notes.push(`${name} ${fmtDeg(a)} from vertical`);
  }
  const comfort = report.comfort || {};
  const lines = [`Side view \u2014 ${job.title}`];
  let l2 = `neck \u03b1 ${fmtDeg(alpha)} (${neckWord(alpha)})`;
  if (comfort.iso11226) l2 += ` \u00b7 ISO 11226 ${String(comfort.iso11226).replace(/_/g, ' ')}`;
  if (comfort.rula_neck !== undefined) l2 += ` \u00b7 RULA neck ${comfort.rula_neck}`;
  l2 += notes.length ? ` \u00b7 ${notes.join(', ')}` : ' \u00b7 trunk upright';
  lines.push(l2);
  caption(ctx, w, h, lines);
  return { png: png(c), trunk_deg: trunkDeg, upper_arm_deg: armDeg };
}

window.__views = {
  ready: true,
  /// job: { glb: URL, report: report.json's object, title, width, height }.
  async render({ glb, report, title, width = 640, height = 480 }) {
    if (!report.final || !report.final.eye_xyz || !report.final.gaze_dir) throw new Error('report.json has no final.eye_xyz/gaze_dir');
    const job = await loadJob(glb);
    job.title = title;
    const eye = eyeView(job, report, width, height);
    const side = sideView(job, report, width, height);
    // Free the job's GPU buffers before the next one: a study renders every job in this page.
    job.scene.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    renderer.renderLists.dispose();
    return { eye, side };
  },
};
