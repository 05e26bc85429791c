// The three.js view: Z-up world (the robot base frame), floor grid, base axes, workspace
// shell, the arm figures (chosen solution, 8 ghosts, measured), the target with its drag
// gizmo, and the approximate pose shown when the target is out of reach.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import { layoutLabels, leaderEnd } from './labels.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
performance.mark('ik6r:three-evaluated');

// Tessellated no finer than a joint's 20-40 px on screen needs: under software rendering every
// triangle costs, and the 16 balls of the chosen and measured arms were a sixth of a frame.
const UNIT_CYLINDER = new THREE.CylinderGeometry(1, 1, 1, 8, 1, false);
const UNIT_SPHERE = new THREE.SphereGeometry(1, 10, 6);
const Y_AXIS = new THREE.Vector3(0, 1, 0);
// The adaptive resolution (ArmView.setDragScale): the fractions of the view's own resolution a
// slow motion steps down through; a frame drawn more than MOTION_PAUSE_MS after the one before
// starts a new motion; REST_MS without a frame is a view at rest (drawn at full resolution).
const DRAG_SCALES = [1, 0.75, 0.5, 0.35];
const MOTION_PAUSE_MS = 200;
const REST_MS = 250;

// Links as cylinders between consecutive points, joints as spheres; all share unit geometry,
// placed by one instance matrix each, so a figure is one draw call for its links and one for
// its joints, and a redraw allocates nothing. Under software rendering (SwiftShader) a draw
// call costs about 0.2 ms however little it draws: drawn as one mesh a stick, the figures were
// 72 of a frame's 90 calls (bench/README.md, the page under live control).
// Ghosts draw no sticks of their own (withSticks false): GhostBands draws their links, and the
// joint balls add little to a ghost; their figures keep the points, the labels and, for a
// URDF arm, the meshes.
class ArmFigure {
  constructor(material, radius, { maxPoints = 8, withSticks = true } = {}) {
    this.group = new THREE.Group();
    this.radius = radius;
    this.material = material;
    this.linkMesh = withSticks ? new THREE.InstancedMesh(UNIT_CYLINDER, material, maxPoints - 1) : null;
    this.jointMesh = withSticks ? new THREE.InstancedMesh(UNIT_SPHERE, material, maxPoints) : null;
    for (const m of this.sticks()) {
      m.count = 0;
      // The instances move every frame; their bounding sphere would be stale.
      m.frustumCulled = false;
      m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      this.group.add(m);
    }
    this.a = new THREE.Vector3();
    this.b = new THREE.Vector3();
    this.dir = new THREE.Vector3();
    this.mid = new THREE.Vector3();
    this.scale = new THREE.Vector3();
    this.rot = new THREE.Quaternion();
    this.noRot = new THREE.Quaternion();
    this.m = new THREE.Matrix4();
  }

  // The instanced meshes of the sticks (links, then joints when drawn).
  sticks() { return this.linkMesh ? [this.linkMesh, this.jointMesh] : []; }

  // Whether any stick is drawn (not when the URDF's meshes stand in for them).
  sticksShown() { return this.sticks().some((m) => m.visible && m.count > 0); }

  // The centres of the joint balls as drawn (read back from their instance matrices).
  jointPositions() {
    if (!this.jointMesh || !this.jointMesh.visible) return [];
    const out = [];
    for (let i = 0; i < this.jointMesh.count; ++i) {
      this.jointMesh.getMatrixAt(i, this.m);
      out.push(new THREE.Vector3().setFromMatrixPosition(this.m));
    }
    return out;
  }

  setPoints(points) {
    this.points = points;
    if (this.meshFrames || !this.linkMesh) return;  // meshes drawn, or no sticks: nothing to place
    const joints = Math.min(points.length, this.jointMesh.instanceMatrix.count);
    this.scale.setScalar(this.radius * 1.35);
    for (let i = 0; i < joints; ++i) {
      this.a.fromArray(points[i]);
      this.jointMesh.setMatrixAt(i, this.m.compose(this.a, this.noRot, this.scale));
    }
    this.jointMesh.count = joints;
    this.jointMesh.instanceMatrix.needsUpdate = true;
    let n = 0;
    const max = this.linkMesh.instanceMatrix.count;
    for (let i = 0; i + 1 < points.length && n < max; ++i) {
      this.a.fromArray(points[i]);
      this.b.fromArray(points[i + 1]);
      this.dir.subVectors(this.b, this.a);
      const len = this.dir.length();
      if (!(len > 1e-9)) continue;
      this.mid.addVectors(this.a, this.b).multiplyScalar(0.5);
      this.rot.setFromUnitVectors(Y_AXIS, this.dir.multiplyScalar(1 / len));
      this.scale.set(this.radius, len, this.radius);
      this.linkMesh.setMatrixAt(n++, this.m.compose(this.mid, this.rot, this.scale));
    }
    this.linkMesh.count = n;
    this.linkMesh.instanceMatrix.needsUpdate = true;
  }

  setMaterial(material) {
    if (material === this.material) return;
    this.material = material;
    for (const m of this.sticks()) m.material = material;
    if (this.meshFrames) this.meshGroup.traverse((o) => { if (o.isMesh) o.material = material; });
  }

  // The URDF's meshes in place of the sticks: `parts` are {frame, matrix, object}, each
  // object a mesh (or a group of them) placed by matrix on joint frame `frame`.
  setMeshes(parts) {
    this.meshGroup = new THREE.Group();
    this.meshFrames = [];
    for (let k = 0; k < 7; ++k) {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      this.meshFrames.push(g);
      this.meshGroup.add(g);
    }
    for (const p of parts) {
      const o = p.object.clone();
      o.matrixAutoUpdate = false;
      o.matrix.copy(p.matrix);
      o.traverse((m) => { if (m.isMesh) { m.material = this.material; m.frustumCulled = false; } });
      this.meshFrames[p.frame].add(o);
    }
    for (const m of this.sticks()) m.visible = false;
    this.group.add(this.meshGroup);
    if (this.frames) this.setFrames(this.frames);
  }

  // frames: the joint frames ({R row-major, p}) of kinematics.js armFigure.
  setFrames(frames) {
    this.frames = frames;
    if (!this.meshFrames || !frames) return;
    frames.forEach((f, k) => {
      const R = f.R;
      this.meshFrames[k].matrix.set(R[0][0], R[0][1], R[0][2], f.p[0], R[1][0], R[1][1], R[1][2], f.p[1], R[2][0], R[2][1], R[2][2], f.p[2], 0, 0, 0, 1);
      this.meshFrames[k].matrixWorldNeedsUpdate = true;
    });
  }

  set visible(v) { this.group.visible = v; }
  get visible() { return this.group.visible; }
}

// The ghosts' links as flat bands turned to the camera, three vertices across (the centre line
// denser than the edges, so a band reads as a translucent rod): four triangles a link, all
// ghosts in one draw call. Under software rendering a triangle costs by the rows it spans, and
// a long translucent cylinder of 12 triangles made the 8 ghosts a third of a frame
// (bench/README.md, the page under live control). Ghosts that draw the URDF's meshes are not
// banded: their figures draw them.
class GhostBands {
  constructor(colour, maxLinks) {
    this.colour = new THREE.Color(colour);
    this.maxLinks = maxLinks;
    this.position = new THREE.BufferAttribute(new Float32Array(maxLinks * 6 * 3), 3).setUsage(THREE.DynamicDrawUsage);
    this.rgba = new THREE.BufferAttribute(new Float32Array(maxLinks * 6 * 4), 4).setUsage(THREE.DynamicDrawUsage);
    const index = [];
    for (let k = 0; k < maxLinks; ++k) {
      const [l0, c0, r0, l1, c1, r1] = [0, 1, 2, 3, 4, 5].map((v) => 6 * k + v);
      index.push(l0, c0, l1, c0, c1, l1, c0, r0, c1, r0, r1, c1);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', this.position);
    g.setAttribute('color', this.rgba);
    g.setIndex(index);
    g.setDrawRange(0, 0);
    this.mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, transparent: true, depthWrite: false, side: THREE.DoubleSide }));
    this.mesh.frustumCulled = false;
    this.a = new THREE.Vector3();
    this.b = new THREE.Vector3();
    this.dir = new THREE.Vector3();
    this.side = new THREE.Vector3();
    this.eye = new THREE.Vector3();
  }

  // figures: the ghost ArmFigures (visible, points, radius, opacity); camera: the view's.
  update(figures, camera) {
    let n = 0;
    const p = this.position.array, c = this.rgba.array, { r, g, b } = this.colour;
    for (const fig of figures) {
      if (!fig.visible || !fig.points || fig.meshFrames) continue;
      const pts = fig.points;
      for (let i = 0; i + 1 < pts.length && n < this.maxLinks; ++i) {
        this.a.fromArray(pts[i]);
        this.b.fromArray(pts[i + 1]);
        this.dir.subVectors(this.b, this.a);
        if (!(this.dir.lengthSq() > 1e-18)) continue;
        this.eye.addVectors(this.a, this.b).multiplyScalar(0.5).sub(camera.position).negate();
        this.side.crossVectors(this.dir, this.eye);
        const len = this.side.length();
        if (!(len > 1e-12)) continue;  // the link points at the camera: nothing to draw
        this.side.multiplyScalar(fig.radius / len);
        const o = n * 18;
        for (const [k, end] of [[0, this.a], [9, this.b]]) {
          p[o + k] = end.x - this.side.x; p[o + k + 1] = end.y - this.side.y; p[o + k + 2] = end.z - this.side.z;
          p[o + k + 3] = end.x; p[o + k + 4] = end.y; p[o + k + 5] = end.z;
          p[o + k + 6] = end.x + this.side.x; p[o + k + 7] = end.y + this.side.y; p[o + k + 8] = end.z + this.side.z;
        }
        const q = n * 24, edge = fig.opacity * 0.35, centre = Math.min(1, fig.opacity * 1.25);
        for (let v = 0; v < 6; ++v) {
          c[q + 4 * v] = r; c[q + 4 * v + 1] = g; c[q + 4 * v + 2] = b;
          c[q + 4 * v + 3] = v % 3 === 1 ? centre : edge;
        }
        n += 1;
      }
    }
    this.mesh.geometry.setDrawRange(0, n * 12);
    this.position.needsUpdate = true;
    this.rgba.needsUpdate = true;
  }
}

function ghostMaterial(colour, opacity) {
  return new THREE.MeshLambertMaterial({ color: colour, transparent: true, opacity, depthWrite: false });
}

// The measured arm is an outline: the back faces of a figure a little thicker than the
// chosen one, unlit. Where the two agree (at rest, or live once the arm has caught up) it
// is an orange rim around the blue arm and hides none of it (its front faces are not
// drawn); where they differ it is a flat translucent orange silhouette, unlike any shaded
// figure.
function outlineMaterial(colour, opacity) {
  return new THREE.MeshBasicMaterial({ color: colour, side: THREE.BackSide, transparent: true, opacity, depthWrite: false });
}

// Sizes and colours of the figures; the legend in index.html (css .sw) uses the same colours.
const CHOSEN_RADIUS = 0.022;
const MEASURED_RADIUS = 0.033;   // the rim is this less the chosen radius, 3-4 px at the default framing
const GHOST_RADIUS = 0.012;
const CHOSEN_COLOUR = 0x1f8fff, CHOSEN_EMISSIVE = 0x0b3470;  // saturated, lit from inside a little
const MEASURED_COLOUR = 0xff8a1f;
const GHOST_COLOUR = 0xcfd8e3;
// An invalid slot drawn in the chosen one's place (the nearest approximation out of reach):
// a red wire cage, nothing like the solid blue of a valid chosen arm.
const INVALID_COLOUR = 0xff4d3a;

// Camera presets: the direction from the framed centre to the camera (Z up). front: from +x
// (the side the arm reaches to), side: from -y (the arm's profile, x to the right), top: from
// above (x to the right, y up; a hair off the pole so the orbit keeps its up), iso: front-right
// and above, the default and the reset.
export const CAMERA_PRESETS = { iso: [1, -1.1, 0.75], front: [1, 0, 0], side: [0, -1, 0], top: [0, -0.001, 1] };

export class ArmView {
  constructor(container) {
    this.container = container;
    // The canvas gets its size before the context: resizing it later reallocates the
    // drawing buffer and waits for the GPU process.
    const pixelRatio = Math.min(window.devicePixelRatio || 1, 1.5);
    const canvas = document.createElement('canvas');
    canvas.width = Math.floor(Math.max(1, container.clientWidth) * pixelRatio);
    canvas.height = Math.floor(Math.max(1, container.clientHeight) * pixelRatio);
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(pixelRatio);
    this.basePixelRatio = pixelRatio;
    // Adaptive resolution while the view keeps changing (noteDragFrame): DRAG_SCALES of
    // basePixelRatio.
    this.dragScale = 1;
    this.dragFrames = new Float64Array(8);
    this.dragFrameCount = 0;
    this.restScale = 1;  // the scale the last motion ended at
    this.lastRenderAt = -Infinity;
    this.renderer.setClearColor(0x1b1f24);
    container.appendChild(this.renderer.domElement);
    // The slot labels: HTML boxes over the canvas, placed by layoutLabels (web/js/labels.js)
    // so that none covers another, each with a leader line to its slot's wrist.
    this.labelLayer = document.createElement('div');
    this.labelLayer.className = 'label-layer';
    this.leaders = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
    this.leaders.setAttribute('class', 'leaders');
    this.leaders.setAttribute('aria-hidden', 'true');
    this.labelLayer.appendChild(this.leaders);
    container.appendChild(this.labelLayer);
    this.labelEntries = [];  // {el, line, anchor (Vector3), shown}; the chosen one first
    this.projected = new THREE.Vector3();

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 50);
    this.camera.position.set(1.6, -1.5, 1.1);
    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.target.set(0.3, 0, 0.35);
    this.orbit.update();

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -1, 3);
    this.scene.add(sun);

    const grid = new THREE.GridHelper(2, 20, 0x50565e, 0x343a40);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in XZ; the floor is XY here
    this.scene.add(grid);
    const axes = new THREE.AxesHelper(0.25);
    this.scene.add(axes);

    // Hidden until setSolid/setMeasured give them points: unplaced, every link is the unit
    // cylinder (1 m radius) at the origin.
    this.validMaterial = new THREE.MeshLambertMaterial({ color: CHOSEN_COLOUR, emissive: CHOSEN_EMISSIVE });
    this.invalidMaterial = new THREE.MeshBasicMaterial({ color: INVALID_COLOUR, wireframe: true, transparent: true, opacity: 0.9 });
    this.solid = new ArmFigure(this.validMaterial, CHOSEN_RADIUS);
    this.solid.visible = false;
    this.solidValid = true;
    this.scene.add(this.solid.group);
    this.chosenLabel = this.addLabel('ghost-label chosen-label');
    this.chosenLabelEl = this.chosenLabel.el;
    this.measured = new ArmFigure(outlineMaterial(MEASURED_COLOUR, 0.55), MEASURED_RADIUS);
    this.measured.visible = false;
    this.scene.add(this.measured.group);
    this.ghosts = [];
    for (let i = 0; i < 8; ++i) {
      const fig = new ArmFigure(ghostMaterial(GHOST_COLOUR, 0.3), GHOST_RADIUS, { withSticks: false });
      fig.opacity = 0.3;  // of its band (GhostBands), and of its meshes (ghostMaterial)
      fig.label = this.addLabel('ghost-label');
      fig.labelEl = fig.label.el;
      fig.visible = false;
      this.ghosts.push(fig);
      this.scene.add(fig.group);
    }
    this.ghostBands = new GhostBands(GHOST_COLOUR, 8 * 7);
    this.scene.add(this.ghostBands.mesh);

    this.target = new THREE.Group();
    this.target.add(new THREE.AxesHelper(0.12));
    this.scene.add(this.target);
    // The drag gizmo comes with addGizmo(), after the arm's first frame: building its
    // handles and compiling their shaders is a third of the start-up under SwiftShader.
    this.gizmo = null;
    this.gizmoMode = 'translate';
    this.dragging = false;

    this.approx = new THREE.Group();
    this.approx.add(new THREE.AxesHelper(0.09));
    const approxDot = new THREE.Mesh(UNIT_SPHERE, new THREE.MeshBasicMaterial({ color: 0xff4d4d }));
    approxDot.scale.setScalar(0.018);
    this.approx.add(approxDot);
    this.approx.visible = false;
    this.scene.add(this.approx);
    this.approxLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineDashedMaterial({ color: 0xff4d4d, dashSize: 0.02, gapSize: 0.015 }));
    this.approxLine.visible = false;
    this.scene.add(this.approxLine);

    this.shell = new THREE.Group();
    this.scene.add(this.shell);

    this.dirty = true;
    this.orbit.addEventListener('change', () => { this.dirty = true; });
    this.orbit.addEventListener('start', () => { this.framed = false; this.preset = null; });
    this.size = null;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  addLabel(className) {
    const el = document.createElement('div');
    el.className = className;
    el.hidden = true;
    this.labelLayer.appendChild(el);
    const line = document.createElementNS('http://www.w3.org/2000/svg', 'line');
    this.leaders.appendChild(line);
    const entry = { el, line, anchor: new THREE.Vector3(), shown: false, text: '', short: '', size: null, shortSize: null, isShort: false };
    this.labelEntries.push(entry);
    return entry;
  }

  // text: the label; short: what it shrinks to when the view has no room for all the labels.
  setLabel(entry, shown, anchor, text, short = text) {
    entry.shown = shown;
    if (!shown) return;
    entry.anchor.fromArray(anchor);
    if (entry.text !== text || entry.short !== short) {
      entry.text = text; entry.short = short || text;
      entry.size = null; entry.shortSize = null;
      entry.el.textContent = entry.isShort ? entry.short : text;
      entry.el.title = text;
    }
  }

  // Places the shown labels on screen (after the camera moved or the figures changed).
  layoutLabels() {
    const { w, h } = this.size;
    const items = [];
    // Kept clear: the view's own tools and status overlay (children of the container). Their
    // boxes are read only after one of them changed size (a ResizeObserver): reading them on
    // every frame forced a layout of the whole page per frame while the panels' texts change.
    if (!this.overlayBoxes) {
      const box = this.container.getBoundingClientRect();
      const els = [...this.container.querySelectorAll(':scope > .view-top > *, :scope > .legend, :scope > #banner')];
      if (!this.overlayObserver) {
        this.overlayObserver = new ResizeObserver(() => { this.overlayBoxes = null; this.dirty = true; });
        for (const el of els) this.overlayObserver.observe(el);
        this.overlayObserver.observe(this.container);
      }
      this.overlayBoxes = els.filter((el) => !el.hidden).map((el) => el.getBoundingClientRect()).filter((r) => r.width > 0)
        .map((r) => ({ x: r.left - box.left, y: r.top - box.top, w: r.width, h: r.height }));
    }
    const obstacles = this.overlayBoxes.slice();
    // The chosen arm is kept clear too (boxes every 10 px along its projected links: a
    // straight line projects to a straight line): the labels go beside it.
    if (this.solid.visible && this.solid.points) {
      const scr = this.solid.points.map((p) => {
        this.projected.fromArray(p).project(this.camera);
        return this.projected.z > -1 && this.projected.z < 1 ? [(this.projected.x + 1) / 2 * w, (1 - this.projected.y) / 2 * h] : null;
      });
      for (let i = 0; i + 1 < scr.length; ++i) {
        const a = scr[i], b = scr[i + 1];
        if (!a || !b) continue;
        const n = Math.max(1, Math.ceil(Math.hypot(b[0] - a[0], b[1] - a[1]) / 10));
        for (let k = 0; k <= n; ++k) {
          const x = a[0] + (b[0] - a[0]) * k / n, y = a[1] + (b[1] - a[1]) * k / n;
          obstacles.push({ x: x - 8, y: y - 8, w: 16, h: 16 });
        }
      }
    }
    this.labelEntries.forEach((e, id) => {
      let show = e.shown;
      if (show) {
        this.projected.copy(e.anchor).project(this.camera);
        show = this.projected.z > -1 && this.projected.z < 1;
      }
      if (e.el.hidden === show) e.el.hidden = !show;
      e.line.style.display = show ? '' : 'none';
      if (!show) return;
      items.push({ id, ax: (this.projected.x + 1) / 2 * w, ay: (1 - this.projected.y) / 2 * h });
    });
    // Full texts where they all fit; else the short ones (index, ✕, chosen / NOT VALID; the
    // full text is the label's title, and the table has it all).
    const sized = (short) => items.map((it) => {
      const e = this.labelEntries[it.id];
      const key = short ? 'shortSize' : 'size';
      if (!e[key]) {
        e.el.textContent = short ? e.short : e.text;
        e[key] = { w: e.el.offsetWidth, h: e.el.offsetHeight };
      }
      if (e.isShort !== short || e.el.textContent !== (short ? e.short : e.text)) e.el.textContent = short ? e.short : e.text;
      e.isShort = short;
      e.el.classList.toggle('short', short);
      return { ...it, w: e[key].w, h: e[key].h };
    });
    // A phone-sized view starts short: full labels there would cover most of the arm.
    const narrow = w < 480;
    let placed = layoutLabels(sized(narrow), { w, h }, obstacles);
    this.labelsShort = narrow || placed.crowded;
    if (placed.crowded && !narrow) placed = layoutLabels(sized(true), { w, h }, obstacles);
    for (const p of placed) {
      const e = this.labelEntries[p.id];
      e.el.style.transform = `translate(${p.x.toFixed(1)}px, ${p.y.toFixed(1)}px)`;
      e.placed = p;
      const end = leaderEnd(p, p.ax, p.ay);
      const long = Math.hypot(end.x - p.ax, end.y - p.ay) > 4;
      e.line.style.display = long ? '' : 'none';
      if (long) {
        e.line.setAttribute('x1', p.ax.toFixed(1)); e.line.setAttribute('y1', p.ay.toFixed(1));
        e.line.setAttribute('x2', end.x.toFixed(1)); e.line.setAttribute('y2', end.y.toFixed(1));
      }
      e.line.setAttribute('class', `leader${e === this.chosenLabel ? ' chosen' : ''}${e.el.classList.contains('invalid') ? ' invalid' : ''}`);
    }
  }

  // Creates the TransformControls on the target (once); returns it.
  addGizmo() {
    if (this.gizmo) return this.gizmo;
    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setSize(0.8);
    this.gizmo.setMode(this.gizmoMode);
    this.gizmo.attach(this.target);
    this.scene.add(this.gizmo.getHelper());
    // While a handle is dragged, the others are not drawn (as in Blender): the translate
    // gizmo is 18 draw calls, a fifth of a frame under software rendering, and the handles
    // not in use are no help mid-drag. TransformControlsGizmo sets every handle's visibility
    // in its updateMatrixWorld, so the others are hidden right after it.
    const handles = this.gizmo._gizmo;
    if (handles && handles.gizmo) {
      const update = handles.updateMatrixWorld.bind(handles);
      handles.updateMatrixWorld = (force) => {
        update(force);
        if (!this.dragging || !this.gizmo.axis) return;
        for (const h of handles.gizmo[this.gizmo.mode].children) if (h.name !== this.gizmo.axis) h.visible = false;
      };
    }
    this.gizmo.addEventListener('dragging-changed', (e) => {
      this.dragging = e.value;
      this.dragFrameCount = 0;
      // Released: at rest at once; grabbed: the scale the last motion ended at.
      if (!e.value) this.rest(); else this.setDragScale(this.restScale);
      this.orbit.enabled = !e.value;
    });
    this.gizmo.addEventListener('change', () => { this.dirty = true; });
    this.dirty = true;
    return this.gizmo;
  }

  // Only on a real change of size: a resize reallocates the drawing buffer and waits for
  // the GPU process, and the ResizeObserver's first call repeats the constructor's.
  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    if (this.size && this.size.w === w && this.size.h === h) return;
    this.size = { w, h };
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = `${w}px`;
    this.renderer.domElement.style.height = `${h}px`;
    this.leaders.setAttribute('width', String(w));
    this.leaders.setAttribute('height', String(h));
    this.camera.aspect = w / h;
    this.applyViewOffset();
    // A rotated phone or a folded panel: the preset's framing, fitted to the new shape.
    if (this.framed) this.frameArm(null, this.preset);
    this.dirty = true;
  }

  // Whether all the points project inside the view (with a small margin).
  pointsInView(points) {
    this.camera.updateMatrixWorld();
    const q = new THREE.Vector3();
    return points.every((p) => {
      q.set(p[0], p[1], p[2]).project(this.camera);
      return q.z > -1 && q.z < 1 && Math.abs(q.x) <= 0.97 && Math.abs(q.y) <= 0.97;
    });
  }

  measureInsets() {
    const box = this.container.getBoundingClientRect();
    // The tools and the status headline (its detail lines come and go: not framed around).
    const tools = this.container.querySelector(':scope > .view-top > .view-tools');
    const legend = this.container.querySelector(':scope > .legend');
    const t = tools ? tools.getBoundingClientRect().bottom - box.top + 40 : 0;
    const lr = legend ? legend.getBoundingClientRect() : null;
    const b = lr && lr.height > 0 ? box.bottom - lr.top : 0;
    this.insets = { top: Math.max(0, Math.min(t, box.height / 2)), bottom: Math.max(0, Math.min(b, box.height / 4)) };
    this.applyViewOffset();
  }

  applyViewOffset() {
    const { w, h } = this.size;
    const dy = ((this.insets ? this.insets.top - this.insets.bottom : 0) / 2);
    if (Math.abs(dy) < 0.5) this.camera.clearViewOffset();
    else this.camera.setViewOffset(w, h, 0, -dy, w, h);
    this.camera.updateProjectionMatrix();
  }

  // Frames the given points (the arm's joints, the target) from one of the preset directions:
  // the view is about the arm, not the reach sphere (which would leave it a few % of the
  // screen). points: [[x, y, z], ...]; keeps them as the subject of later presets and resets.
  frameArm(points, preset = 'iso') {
    if (points && points.length) this.subject = points.map((p) => p.slice());
    const pts = this.subject;
    if (!pts || !pts.length) return;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const p of pts) for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
    const c = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
    let r = 0.12;
    for (const p of pts) r = Math.max(r, c.distanceTo(new THREE.Vector3(p[0], p[1], p[2])));
    const dir = new THREE.Vector3(...(CAMERA_PRESETS[preset] || CAMERA_PRESETS.iso)).normalize();
    // The tools and the status overlay cover the top of the view (on a phone a third of it),
    // the legend its bottom: the arm is framed in the band between them (the camera's centre
    // is moved down by half the difference).
    this.measureInsets();
    const { top, bottom } = this.insets;
    const h = this.size.h;
    const yc = (bottom - top) / h, band = Math.max(0.3, 1 - (top + bottom) / h);
    // The sphere about the points fits the narrower of the two fields of view.
    const vfov = THREE.MathUtils.degToRad(this.camera.fov);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    let dist = (r * 1.08) / Math.sin(Math.min(vfov, hfov) / 2);
    this.orbit.target.copy(c);
    this.camera.position.copy(c).addScaledVector(dir, dist);
    this.camera.lookAt(c);
    // The sphere is loose for a long thin arm: centre the points' projection in the band and
    // come closer until they span 78 % of it (a few steps: the projection scales about as
    // 1 / distance).
    const q = new THREE.Vector3(), right = new THREE.Vector3(), up = new THREE.Vector3();
    for (let step = 0; step < 10; ++step) {
      this.camera.updateMatrixWorld();
      let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      for (const p of pts) {
        q.set(p[0], p[1], p[2]).project(this.camera);
        x0 = Math.min(x0, q.x); x1 = Math.max(x1, q.x); y0 = Math.min(y0, q.y); y1 = Math.max(y1, q.y);
      }
      if (!Number.isFinite(x0)) break;
      const halfH = dist * Math.tan(vfov / 2), halfW = halfH * this.camera.aspect;
      right.setFromMatrixColumn(this.camera.matrixWorld, 0);
      up.setFromMatrixColumn(this.camera.matrixWorld, 1);
      c.addScaledVector(right, ((x0 + x1) / 2) * halfW).addScaledVector(up, ((y0 + y1) / 2 - yc) * halfH);
      const m = Math.max((x1 - x0) / 2, (y1 - y0) / 2 / band);
      const k = m > 0 ? Math.min(2, Math.max(0.5, m / 0.78)) : 1;
      dist = Math.max(r * 1.05, dist * k);
      this.orbit.target.copy(c);
      this.camera.position.copy(c).addScaledVector(dir, dist);
      this.camera.lookAt(c);
      if (Math.abs(k - 1) < 0.01 && Math.abs((x0 + x1) / 2) < 0.01 && Math.abs((y0 + y1) / 2 - yc) < 0.01) break;
    }
    this.camera.near = Math.max(0.005, dist / 100);
    this.camera.far = dist * 30;
    this.camera.updateProjectionMatrix();
    this.orbit.update();
    this.preset = preset;
    this.framed = true;  // until the operator orbits: a resize frames the same way again
    this.dirty = true;
  }

  // Outer and inner reach spheres about the shoulder (GET /robot "workspace"), drawn as a
  // few latitude and meridian circles: a full wireframe sphere over the whole view costs
  // more per frame than the arms. The framing stays on the arm (frameArm).
  setWorkspace(ws) {
    this.shell.clear();
    if (!ws || !Number.isFinite(ws.reach_max)) return;
    const c = ws.center || { x: 0, y: 0, z: 0 };
    const sphere = (r, colour, opacity) => {
      const pts = [];
      const n = 96;
      const ring = (lat) => {
        const z = r * Math.sin(lat), rr = r * Math.cos(lat);
        for (let i = 0; i < n; ++i) {
          const a = (2 * Math.PI * i) / n, b = (2 * Math.PI * (i + 1)) / n;
          pts.push(rr * Math.cos(a), rr * Math.sin(a), z, rr * Math.cos(b), rr * Math.sin(b), z);
        }
      };
      const meridian = (lon) => {
        for (let i = 0; i < n; ++i) {
          const a = (2 * Math.PI * i) / n, b = (2 * Math.PI * (i + 1)) / n;
          pts.push(r * Math.cos(a) * Math.cos(lon), r * Math.cos(a) * Math.sin(lon), r * Math.sin(a),
            r * Math.cos(b) * Math.cos(lon), r * Math.cos(b) * Math.sin(lon), r * Math.sin(b));
        }
      };
      for (const lat of [-60, -30, 0, 30, 60]) ring((lat * Math.PI) / 180);
      for (const lon of [0, 45, 90, 135]) meridian((lon * Math.PI) / 180);
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
      const lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity, depthWrite: false }));
      lines.position.set(c.x, c.y, c.z);
      return lines;
    };
    this.shell.add(sphere(ws.reach_max, 0x5f8fbf, 0.22));
    if (Number.isFinite(ws.reach_min) && ws.reach_min > 0) this.shell.add(sphere(ws.reach_min, 0xbf6f5f, 0.4));
    this.camera.far = Math.max(this.camera.far, ws.reach_max * 20);
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  setTargetPose(pose) {
    this.target.position.set(pose.position.x, pose.position.y, pose.position.z);
    this.target.quaternion.set(pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w);
    this.dirty = true;
  }

  targetPose() {
    const p = this.target.position, q = this.target.quaternion;
    return { position: { x: p.x, y: p.y, z: p.z }, orientation: { x: q.x, y: q.y, z: q.z, w: q.w } };
  }

  // points: the chosen slot's link points (null hides it); valid false draws the invalid
  // cage; label: the chosen slot's label (none before the first IK reply: the home arm).
  setSolid(points, { valid = true, label = '', short = label, frames = null } = {}) {
    this.solid.visible = Boolean(points);
    this.solidValid = valid;
    this.solid.setMaterial(valid ? this.validMaterial : this.invalidMaterial);
    if (points) this.solid.setPoints(points);
    if (frames) this.solid.setFrames(frames);
    this.setLabel(this.chosenLabel, Boolean(points && label), points && points[Math.max(0, points.length - 3)], label, short);
    this.chosenLabelEl.classList.toggle('invalid', !valid);
    this.dirty = true;
  }

  setMeasured(points, frames = null) {
    this.measured.visible = Boolean(points);
    if (points) this.measured.setPoints(points);
    if (frames) this.measured.setFrames(frames);
    this.dirty = true;
  }

  // ghosts: 8 entries of {points, label, valid, chosen} or null (slot not drawn).
  setGhosts(ghosts) {
    ghosts.forEach((g, i) => {
      const fig = this.ghosts[i];
      fig.visible = Boolean(g) && !g.chosen;
      this.setLabel(fig.label, fig.visible, g && g.points[Math.max(0, g.points.length - 3)], g ? g.label : '', g ? g.short : '');
      if (!g) return;
      if (g.chosen) fig.labelEl.textContent = g.label;  // read by the tests; the chosen label shows it
      fig.setPoints(g.points);
      if (g.frames) fig.setFrames(g.frames);
      fig.opacity = g.valid ? 0.3 : 0.1;
      fig.material.opacity = fig.opacity;
      fig.labelEl.classList.toggle('invalid', !g.valid);
    });
    this.dirty = true;
  }

  // The URDF's meshes (GET /robot "meshes": frame, position, row-major rotation, scale, url),
  // each file fetched once with three's loader for its kind (STL, glTF/GLB, COLLADA; loaded
  // only when an arm has meshes), then drawn by every figure in the figure's own material:
  // blue chosen, orange measured outline, light ghosts, the red cage for an invalid slot.
  // Resolves to how many were drawn; a file that fails is left out.
  async loadMeshes(meshes) {
    const byUrl = new Map();
    const loadOne = async (url) => {
      const ext = url.split('?')[0].split('.').pop().toLowerCase();
      if (ext === 'stl') {
        const { STLLoader } = await import('three/addons/loaders/STLLoader.js');
        return new THREE.Mesh(await new STLLoader().loadAsync(url), this.validMaterial);
      }
      if (ext === 'glb' || ext === 'gltf') {
        const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
        return (await new GLTFLoader().loadAsync(url)).scene;
      }
      if (ext === 'dae') {
        const { ColladaLoader } = await import('three/addons/loaders/ColladaLoader.js');
        return (await new ColladaLoader().loadAsync(url)).scene;
      }
      throw new Error(`${url}: not STL, glTF or COLLADA`);
    };
    const parts = [];
    for (const m of meshes) {
      if (!byUrl.has(m.url)) byUrl.set(m.url, loadOne(m.url).catch(() => null));
      const object = await byUrl.get(m.url);
      if (!object || !(m.frame >= 0 && m.frame <= 6)) continue;
      const r = m.rotation, p = m.position, s = m.scale || [1, 1, 1];
      const matrix = new THREE.Matrix4().set(r[0], r[1], r[2], p[0], r[3], r[4], r[5], p[1], r[6], r[7], r[8], p[2], 0, 0, 0, 1)
        .multiply(new THREE.Matrix4().makeScale(s[0], s[1], s[2]));
      parts.push({ frame: m.frame, matrix, object });
    }
    if (parts.length === 0) return 0;
    for (const fig of [this.solid, this.measured, ...this.ghosts]) fig.setMeshes(parts);
    this.meshCount = parts.length;
    this.dirty = true;
    return parts.length;
  }

  // The reachability map (GET /api/v1/reachability points: x, y, z, fraction, manipulability),
  // drawn as the slice through the target: the layer of voxels at the target's height, each a
  // square coloured by the fraction of orientations solved there, blue (hue 240) for few, red
  // (hue 0) for all. The layer follows the target (render()).
  setReachability(points, voxel) {
    if (this.reach) { this.scene.remove(this.reach); this.reach.geometry.dispose(); }
    this.reachPoints = points;
    this.reachVoxel = voxel;
    this.reachLayer = null;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(points.length * 3), 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(points.length * 3), 3));
    g.setDrawRange(0, 0);
    this.reach = new THREE.Points(g, new THREE.PointsMaterial({ size: voxel * 0.8, vertexColors: true, transparent: true, opacity: 0.75, depthWrite: false }));
    this.reach.frustumCulled = false;
    this.reach.visible = false;
    this.scene.add(this.reach);
    this.dirty = true;
    return points.length;
  }

  // Fills the slice for the target's height when it moved to another layer; returns its size.
  updateReachSlice() {
    if (!this.reach || !this.reach.visible) return 0;
    const layer = Math.round(this.target.position.z / this.reachVoxel);
    if (layer === this.reachLayer) return this.reach.geometry.drawRange.count;
    this.reachLayer = layer;
    const pos = this.reach.geometry.attributes.position, col = this.reach.geometry.attributes.color;
    const c = new THREE.Color();
    let n = 0;
    for (const p of this.reachPoints) {
      if (Math.abs(p[2] - this.target.position.z) > this.reachVoxel / 2) continue;
      pos.setXYZ(n, p[0], p[1], p[2]);
      c.setHSL((240 * (1 - Math.min(1, Math.max(0, p[3])))) / 360, 0.9, 0.5);
      col.setXYZ(n, c.r, c.g, c.b);
      n += 1;
    }
    this.reach.geometry.setDrawRange(0, n);
    pos.needsUpdate = true;
    col.needsUpdate = true;
    this.reachSliceZ = n > 0 ? this.target.position.z : null;
    return n;
  }

  showReachability(on) {
    if (!this.reach) return;
    this.reach.visible = on;
    this.reachLayer = null;
    this.updateReachSlice();
    this.dirty = true;
  }

  setApproximate(pose, from) {
    const show = Boolean(pose);
    this.approx.visible = show;
    this.approxLine.visible = show && Boolean(from);
    if (show) {
      this.approx.position.set(pose.position.x, pose.position.y, pose.position.z);
      this.approx.quaternion.set(pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w);
      if (from) {
        this.approxLine.geometry.setFromPoints([new THREE.Vector3(from.position.x, from.position.y, from.position.z), this.approx.position.clone()]);
        this.approxLine.computeLineDistances();
      }
    }
    this.dirty = true;
  }

  setGizmoMode(mode) {
    this.gizmoMode = mode;
    if (this.gizmo) this.gizmo.setMode(mode);
    this.dirty = true;
  }

  // Where drawing is slow (a software renderer: SwiftShader on a shared 2-core machine drew this
  // scene at about 24 fps, bound by the pixels it fills, 45 fps at half the resolution), a view
  // that keeps changing (a gizmo, slider or orbit drag, a jog, an arm moved by another client)
  // and cannot keep 50 fps draws at a lower resolution until it comes to rest: each 8 frames in
  // a row whose median interval is over 20 ms take the next step down (DRAG_SCALES). At rest
  // (settle) it draws once more at the full resolution; the next motion starts at the scale the
  // last one ended at (a slow machine stays slow), without 8 slow frames to find out again.
  // A GPU never steps down.
  setDragScale(k) {
    if (k === this.dragScale) return;
    this.dragScale = k;
    this.renderer.setPixelRatio(this.basePixelRatio * k);  // three resizes the drawing buffer itself
    this.dirty = true;
  }

  noteDragFrame(now) {
    const dt = now - this.lastRenderAt;
    this.lastRenderAt = now;
    // A frame after a pause starts a new run: a pause is not a slow frame.
    if (dt > MOTION_PAUSE_MS) { this.dragFrameCount = 0; return; }
    if (this.dragFrameCount === 0 && this.restScale < this.dragScale) this.setDragScale(this.restScale);
    this.dragFrames[this.dragFrameCount++ % 8] = dt;
    const step = DRAG_SCALES.indexOf(this.dragScale);
    if (this.dragFrameCount < 8 || this.dragFrameCount % 8 !== 0 || step < 0 || step + 1 >= DRAG_SCALES.length) return;
    const sorted = Array.from(this.dragFrames).sort((a, b) => a - b);
    if ((sorted[3] + sorted[4]) / 2 > 20) this.setDragScale(DRAG_SCALES[step + 1]);
  }

  // Called on every animation frame: once nothing has been drawn for REST_MS (and no gizmo
  // handle is held), the view is at rest.
  settle(now) {
    if (!this.dragging && now - this.lastRenderAt >= REST_MS) this.rest();
  }

  // At rest: drawn again at the full resolution, the scale reached kept for the next motion.
  rest() {
    if (this.dragScale === 1) return;
    this.restScale = this.dragScale;
    this.setDragScale(1);
  }

  render() {
    this.noteDragFrame(performance.now());
    this.updateReachSlice();
    this.ghostBands.update(this.ghosts, this.camera);
    this.renderer.render(this.scene, this.camera);
    this.layoutLabels();
    this.dirty = false;
  }
}
