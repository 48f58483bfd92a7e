// Drawing only: every matrix and direction placed here comes from the server's JSON API.
// The scene's axes are (forward, left, up), drawn with z up.
import * as THREE from './three/three.module.js';

const AXIS_COLORS = [0xd62728, 0x2ca02c, 0x1f77b4];
export const RING_COLORS = [0xe15759, 0x59a89c, 0x8c62aa];
export const PATH_COLORS = [0xff7f0e, 0x9467bd, 0x17becf];
const NOSE_COLOR = 0xffc400;
const BACKGROUND = 0xf7f8fa;
const CAMERA = { position: [3.0, -5.3, 2.8], fov: 32 };

// A 3x3 matrix (rows) as a Matrix4.
function matrix4(m) {
  return new THREE.Matrix4().set(
    m[0][0], m[0][1], m[0][2], 0,
    m[1][0], m[1][1], m[1][2], 0,
    m[2][0], m[2][1], m[2][2], 0,
    0, 0, 0, 1);
}

function place(object, m) {
  object.matrixAutoUpdate = false;
  object.matrix.copy(matrix4(m));
  object.matrixWorldNeedsUpdate = true;
}

function label(text, color) {
  const canvas = document.createElement('canvas');
  const ctx = canvas.getContext('2d');
  const font = 'bold 44px system-ui, sans-serif';
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 16;
  canvas.height = 60;
  ctx.font = font;
  ctx.fillStyle = '#' + color.toString(16).padStart(6, '0');
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 8, 31);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set(0.2 * canvas.width / canvas.height, 0.2, 1);
  sprite.renderOrder = 10;
  return sprite;
}

function arrow(direction, length, color, thin, text) {
  const group = new THREE.Group();
  const d = new THREE.Vector3(...direction);
  const helper = new THREE.ArrowHelper(d, new THREE.Vector3(), length, color, thin ? 0.1 : 0.16, thin ? 0.05 : 0.08);
  if (!thin) {
    const shaft = new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.018, length - 0.16, 10),
      new THREE.MeshBasicMaterial({ color }));
    shaft.position.y = (length - 0.16) / 2;
    helper.add(shaft);
  }
  group.add(helper);
  if (text) {
    const s = label(text, color);
    s.position.copy(d.clone().multiplyScalar(length + 0.12));
    group.add(s);
  }
  return group;
}

// The aircraft: nose along +x (forward), wings along y (left), fin up along +z.
export function makeModel(bodyAxes) {
  const model = new THREE.Group();
  const hull = new THREE.MeshLambertMaterial({ color: 0xb8c0ca });
  const trim = new THREE.MeshLambertMaterial({ color: 0x4e79a7 });
  const fuselage = new THREE.Mesh(new THREE.CylinderGeometry(0.11, 0.09, 1.3, 20), hull);
  fuselage.rotation.z = -Math.PI / 2;
  const nose = new THREE.Mesh(new THREE.ConeGeometry(0.11, 0.34, 20), new THREE.MeshBasicMaterial({ color: NOSE_COLOR }));
  nose.rotation.z = -Math.PI / 2;
  nose.position.x = 0.82;
  nose.name = 'nose';
  const wings = new THREE.Mesh(new THREE.BoxGeometry(0.42, 1.7, 0.03), trim);
  wings.position.x = 0.08;
  const tail = new THREE.Mesh(new THREE.BoxGeometry(0.22, 0.62, 0.025), trim);
  tail.position.x = -0.56;
  const fin = new THREE.Mesh(new THREE.BoxGeometry(0.24, 0.025, 0.34), trim);
  fin.position.set(-0.56, 0, 0.18);
  model.add(fuselage, nose, wings, tail, fin);
  if (bodyAxes) model.add(bodyAxes);
  return model;
}

function worldAxes(axes, length, labelled) {
  const group = new THREE.Group();
  axes.forEach((a, k) => group.add(arrow(a.direction, length, AXIS_COLORS[k], true, labelled ? a.label : '')));
  return group;
}

function lights(scene) {
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 2, 6);
  scene.add(sun);
}

function dispose(object) {
  object.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) {
      if (o.material.map) o.material.map.dispose();
      o.material.dispose();
    }
  });
}

// Turn the camera about the target by dragging, zoom with the wheel.
class Orbit {
  constructor(canvas, camera, distance, target, onChange) {
    this.camera = camera;
    this.target = new THREE.Vector3(...target);
    this.spherical = new THREE.Spherical().setFromVector3(
      new THREE.Vector3(...CAMERA.position).multiplyScalar(distance).applyQuaternion(this.zUpToYUp()));
    this.onChange = onChange;
    let last = null;
    canvas.addEventListener('pointerdown', (e) => { last = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener('pointerup', () => { last = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!last) return;
      this.spherical.theta -= (e.clientX - last[0]) * 0.01;
      this.spherical.phi = Math.min(Math.PI - 0.05, Math.max(0.05, this.spherical.phi - (e.clientY - last[1]) * 0.01));
      last = [e.clientX, e.clientY];
      this.apply();
    });
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.spherical.radius = Math.min(30, Math.max(2, this.spherical.radius * Math.exp(e.deltaY * 0.001)));
      this.apply();
    }, { passive: false });
    this.apply();
  }
  // THREE.Spherical measures phi from +y; the scene's up is +z.
  zUpToYUp() { return new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 0, 1), new THREE.Vector3(0, 1, 0)); }
  apply() {
    const offset = new THREE.Vector3().setFromSpherical(this.spherical).applyQuaternion(this.zUpToYUp().invert());
    this.camera.position.copy(this.target).add(offset);
    this.camera.up.set(0, 0, 1);
    this.camera.lookAt(this.target);
    this.onChange();
  }
}

class Drawing {
  constructor(canvas, columns, distance, target) {
    this.canvas = canvas;
    this.width = canvas.width;
    this.height = canvas.height;
    this.columns = columns;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setSize(this.width, this.height, false);
    this.camera = new THREE.PerspectiveCamera(CAMERA.fov, this.width / columns / this.height, 0.1, 100);
    this.frames = 0;
    this.pending = false;
    this.orbit = new Orbit(canvas, this.camera, distance, target, () => this.request());
  }
  request() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
      this.frames += 1;
      const c = this.camera;
      this.canvas.dataset.camera = JSON.stringify({
        position: c.position.toArray(), target: this.orbit.target.toArray(), up: c.up.toArray(), fov: c.fov,
        aspect: c.aspect, viewports: this.columns,
      });
      this.canvas.dataset.frames = String(this.frames);
    });
  }
}

export class MainView extends Drawing {
  constructor(canvas) {
    super(canvas, 1, 1, [0, 0, 0.3]);  // the world axes reach higher than lower
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    lights(this.scene);
    this.world = null;
    this.model = null;
    this.rings = new THREE.Group();
    this.scene.add(this.rings);
    this.axesKey = '';
    this.showRings = true;
  }
  // view: the API's scene (matrix, axes); gimbal: its rings, or null.
  update(view, gimbal) {
    const key = JSON.stringify(view.axes);
    if (key !== this.axesKey) {
      for (const old of [this.world, this.model]) if (old) { this.scene.remove(old); dispose(old); }
      this.world = worldAxes(view.axes, 1.6, true);
      const body = new THREE.Group();
      view.axes.forEach((a, k) => body.add(arrow(a.direction, 1.3, AXIS_COLORS[k], false, 'xyz'[k] + "'")));
      this.model = makeModel(body);
      this.scene.add(this.world, this.model);
      this.axesKey = key;
    }
    place(this.model, view.matrix);
    this.drawRings(gimbal);
    this.request();
  }
  drawRings(gimbal) {
    for (const old of [...this.rings.children]) { this.rings.remove(old); dispose(old); }
    if (!gimbal || !this.showRings) return;
    gimbal.rings.forEach((ring, depth) => {
      const radius = 1.5 - 0.11 * depth;
      const color = RING_COLORS[ring.slider];
      const group = new THREE.Group();
      const material = new THREE.MeshLambertMaterial({ color });
      group.add(new THREE.Mesh(new THREE.TorusGeometry(radius, 0.022, 10, 96), material));
      const knob = new THREE.Mesh(new THREE.SphereGeometry(0.055, 14, 10), material);
      knob.position.x = radius;
      group.add(knob);
      const axle = new THREE.Mesh(new THREE.CylinderGeometry(0.008, 0.008, 2 * radius, 6),
        new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.6 }));
      axle.rotation.x = Math.PI / 2;
      group.add(axle);
      place(group, ring.placement);
      this.rings.add(group);
    });
  }
  setRings(show, gimbal) { this.showRings = show; this.drawRings(gimbal); this.request(); }
  draw() { this.renderer.render(this.scene, this.camera); }
}

// Three views side by side, one per interpolation method, on one canvas.
export class InterpView extends Drawing {
  constructor(canvas) {
    super(canvas, 3, 0.66, [0, 0, 0]);
    this.scenes = [0, 1, 2].map(() => {
      const scene = new THREE.Scene();
      scene.background = new THREE.Color(BACKGROUND);
      lights(scene);
      const sphere = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 16),
        new THREE.MeshBasicMaterial({ color: 0x9aa5b1, wireframe: true, transparent: true, opacity: 0.25 }));
      scene.add(sphere);
      return { scene, items: new THREE.Group() };
    });
    this.scenes.forEach((s) => s.scene.add(s.items));
  }
  update(data) {
    data.methods.forEach((m, k) => {
      const { items } = this.scenes[k];
      for (const old of [...items.children]) { items.remove(old); dispose(old); }
      items.add(worldAxes(data.a.axes, 1.25, false));
      const points = m.path.map((p) => new THREE.Vector3(...p));
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
        new THREE.LineBasicMaterial({ color: PATH_COLORS[k] }));
      items.add(line);
      const tube = new THREE.Mesh(new THREE.TubeGeometry(new THREE.CatmullRomCurve3(points), 4 * points.length, 0.014, 6),
        new THREE.MeshBasicMaterial({ color: PATH_COLORS[k] }));
      items.add(tube);
      for (const [end, color] of [[data.a, 0x333333], [data.b, 0x888888]]) {
        const dot = new THREE.Mesh(new THREE.SphereGeometry(0.045, 12, 8), new THREE.MeshBasicMaterial({ color }));
        dot.position.set(...end.nose);
        items.add(dot);
      }
      const model = makeModel(null);
      const scaled = new THREE.Group();
      scaled.scale.setScalar(1 / 0.99);
      scaled.add(model);
      place(model, m.matrix);
      items.add(scaled);
    });
    this.request();
  }
  draw() {
    const w = this.width / 3;
    const r = this.renderer;
    r.setScissorTest(true);
    this.scenes.forEach((s, k) => {
      r.setViewport(k * w, 0, w, this.height);
      r.setScissor(k * w, 0, w, this.height);
      r.render(s.scene, this.camera);
    });
  }
}
