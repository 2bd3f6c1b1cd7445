// The 3D view: the figure as shaded segments, the floor grid, the scene's obstacles and chairs, the
// CoM and foot contacts as overlays, an orbit camera (three.js from web/node_modules, served under
// /vendor/three). It draws the controller's current frame.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { bones, clipAccess, point } from './api.js';

const BACKGROUND = 0xdfe6ee;
const UP = new THREE.Vector3(0, 1, 0);

// a lit sphere, for MeshMatcapMaterial: bright toward the upper left, darker at the rim
function matcapTexture() {
  const size = 128;
  const c = document.createElement('canvas');
  c.width = c.height = size;
  const g = c.getContext('2d');
  const shade = g.createRadialGradient(size * 0.38, size * 0.3, size * 0.04, size * 0.5, size * 0.5, size * 0.52);
  shade.addColorStop(0, '#ffffff');
  shade.addColorStop(0.45, '#e4e4e4');
  shade.addColorStop(0.85, '#a6a6a6');
  shade.addColorStop(1, '#7a7a7a');
  g.fillStyle = shade;
  g.fillRect(0, 0, size, size);
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}

// a renderer, multisampled only on a hardware GPU: on a software one (SwiftShader, llvmpipe:
// headless browsers, remote desktops) multisampling triples the cost of a picture. The first
// renderer is made without it and asked; only a hardware GPU pays for a second one.
function makeRenderer(canvas) {
  const plain = new THREE.WebGLRenderer({ canvas, antialias: false });
  let name = '';
  try {
    const gl = plain.getContext();
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  } catch {
    name = '';
  }
  if (name === '' || /swiftshader|llvmpipe|softpipe|software/i.test(name)) return plain;
  plain.dispose();
  plain.forceContextLoss();
  const fresh = document.createElement('canvas');
  fresh.id = canvas.id;
  fresh.setAttribute('aria-label', canvas.getAttribute('aria-label') || '');
  canvas.replaceWith(fresh);
  return new THREE.WebGLRenderer({ canvas: fresh, antialias: true });
}

// empties a group and frees the GPU buffers of the geometries it made (the shared unit shapes
// of the figure are not in these groups)
function disposeGroup(group) {
  group.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
  group.clear();
}

// segment radius (m) by the H-Anim segment the bone belongs to
function radiusOf(segment, to) {
  if (/thigh/.test(segment)) return 0.065;
  if (/calf/.test(segment)) return 0.05;
  if (/hindfoot|middistal/.test(segment)) return 0.035;
  if (/upperarm/.test(segment)) return 0.045;
  if (/forearm/.test(segment)) return 0.038;
  if (/hand/.test(segment)) return 0.03;
  if (/skull/.test(segment)) return 0.0;  // the head is a sphere
  if (/l5/.test(segment)) return to === 'shoulder' ? 0.05 : 0.11;
  if (/pelvis/.test(segment)) return 0.09;
  return 0.07;
}

export class View3D {
  constructor(canvas) {
    this.renderer = makeRenderer(canvas);
    this.canvas = canvas = this.renderer.domElement;
    this.renderer.setPixelRatio(1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
    this.camera.position.set(3.5, 2.2, 4.5);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0.9, 0);
    this.controls.addEventListener('change', () => this.render());

    this.body = new THREE.Group();
    this.sceneObjects = new THREE.Group();
    this.overlays = new THREE.Group();
    this.scene.add(this.body, this.sceneObjects, this.overlays);
    // shaded by a matcap (a lit sphere drawn once, below) rather than by lights: the same look
    // of light from above and in front, with a shader a software GPU compiles and runs quickly
    const matcap = matcapTexture();
    this.materials = {
      left: new THREE.MeshMatcapMaterial({ matcap, color: 0x3b6fb6 }),
      right: new THREE.MeshMatcapMaterial({ matcap, color: 0xc0573a }),
      trunk: new THREE.MeshMatcapMaterial({ matcap, color: 0x8a94a3 }),
      head: new THREE.MeshMatcapMaterial({ matcap, color: 0xe0b694 }),
      com: new THREE.MeshMatcapMaterial({ matcap, color: 0xe02020 }),
      contact: new THREE.MeshMatcapMaterial({ matcap, color: 0x1e9e4a }),
      blocking: new THREE.MeshMatcapMaterial({ matcap, color: 0x8c7a66 }),
      overhead: new THREE.MeshMatcapMaterial({ matcap, color: 0x6b8fa8, transparent: true, opacity: 0.75 }),
      chair: new THREE.MeshMatcapMaterial({ matcap, color: 0x9a6a3a }),
      // the floor: unlit (it covers most of the picture, the cheapest shader)
      floor: new THREE.MeshBasicMaterial({ color: 0xc8d0d9 }),
      // the grid's and the CoM line's: the same shader (a software GPU compiles each one it meets)
      line: new THREE.LineBasicMaterial({ vertexColors: true }),
    };
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(60, 60), this.materials.floor);
    floor.rotation.x = -Math.PI / 2;
    floor.position.y = -0.001;
    this.scene.add(floor);
    this.grid = new THREE.GridHelper(40, 80, 0x7b8794, 0xa9b3be);
    this.grid.material = this.materials.line;
    this.scene.add(this.grid);
    this.unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 14);
    this.unitSphere = new THREE.SphereGeometry(1, 16, 12);
    this.contactDisc = new THREE.CylinderGeometry(0.04, 0.04, 0.006, 16);
    this.shape = null;
    this.clipChairs = new THREE.Group();
    // compile and link the shaders now, while the first clip is on its way (the scene's
    // translucent material waits for a scene)
    const warm = new THREE.Group();
    for (const m of Object.values(this.materials)) {
      if (m.isMeshMatcapMaterial && !m.transparent) warm.add(new THREE.Mesh(this.unitSphere, m));
    }
    warm.add(new THREE.Mesh(this.unitSphere, this.materials.floor));
    this.scene.add(warm);
    this.renderer.compile(this.scene, this.camera);
    this.scene.remove(warm);
    this.showCom = true;
    this.showContacts = true;
    this.clip = null;
    this.frame = 0;
    this.tmp = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
    this.resize();
    new ResizeObserver(() => { this.resize(); this.render(); }).observe(canvas);
  }

  resize() {
    const w = this.canvas.clientWidth || 640, h = this.canvas.clientHeight || 400;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // the figure's meshes are made once and moved every frame; a new clip of the same skeleton
  // (every parameter change) reuses them, so nothing is allocated per clip or per frame but the
  // clip's own chairs
  setClip(clip, { reframe = false } = {}) {
    this.clip = clip;
    this.access = clipAccess(clip);
    const shape = `${clip.skeleton.joints.join(',')}|${clip.skeleton.sites.join(',')}|${clip.skeleton.parents.join(',')}`;
    // the clip's own chairs (stand-up, sit-down) when no scene is drawn
    disposeGroup(this.clipChairs);
    if (shape !== this.shape) {
      this.shape = shape;
      this.buildFigure(clip);
    }
    if (!this.sceneData) {
      for (const c of clip.chairs) this.clipChairs.add(this.chairMesh(c.seat_front, c.depth, c.width, c.facing, c.seat_front[1], 0.4));
    }
    if (reframe) this.reframe();
    // drawn by the next setFrame (the page draws every view once per new clip)
  }

  buildFigure(clip) {
    this.bones = bones(clip);
    this.body.clear();
    this.meshes = this.bones.map((b) => {
      const side = /^l_/.test(b.segment) ? 'left' : /^r_/.test(b.segment) ? 'right' : 'trunk';
      const name = clip.skeleton.joints[b.to.joint] ?? clip.skeleton.sites[b.to.site];
      const r = radiusOf(b.segment, /shoulder/.test(name) ? 'shoulder' : '');
      const bone = new THREE.Mesh(this.unitCylinder, this.materials[side]);
      const cap = new THREE.Mesh(this.unitSphere, this.materials[side]);
      bone.userData.radius = r;
      cap.scale.setScalar(r);
      bone.visible = cap.visible = r > 0;
      this.body.add(bone, cap);
      return { bone, cap, bone_def: b };
    });
    this.head = new THREE.Mesh(this.unitSphere, this.materials.head);
    this.body.add(this.head);
    this.overlays.clear();
    this.comMarker = new THREE.Mesh(this.unitSphere, this.materials.com);
    this.comMarker.scale.setScalar(0.035);
    const line = new THREE.BufferGeometry();
    line.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(6), 3));
    line.setAttribute('color', new THREE.Float32BufferAttribute([0.88, 0.13, 0.13, 0.88, 0.13, 0.13], 3));
    this.comLine = new THREE.Line(line, this.materials.line);
    this.comLine.frustumCulled = false;
    this.overlays.add(this.comMarker, this.comLine);
    this.contactMarkers = clip.skeleton.sites.map(() => {
      const m = new THREE.Mesh(this.contactDisc, this.materials.contact);
      this.overlays.add(m);
      return m;
    });
    this.clipChairs = new THREE.Group();
    this.overlays.add(this.clipChairs);
  }

  chairMesh(front, depth, width, facing, seatHeight, backHeight) {
    // front: [x, y, z] of the seat's front edge middle; a seated person faces `facing`
    const g = new THREE.Group();
    const seat = new THREE.Mesh(new THREE.BoxGeometry(width, seatHeight, depth), this.materials.chair);
    seat.position.set(0, seatHeight / 2, -depth / 2);
    g.add(seat);
    if (backHeight > 0) {
      const back = new THREE.Mesh(new THREE.BoxGeometry(width, backHeight, 0.04), this.materials.chair);
      back.position.set(0, seatHeight + backHeight / 2, -depth + 0.02);
      g.add(back);
    }
    g.position.set(front[0], 0, front[2]);
    g.rotation.y = facing;
    return g;
  }

  // the scene file's obstacles and chairs (docs/scenes.md; angles in degrees)
  setScene(scene) {
    if (scene === this.sceneData) return;
    this.sceneData = scene;
    disposeGroup(this.sceneObjects);
    if (!scene) return;
    for (const o of scene.obstacles || []) {
      const m = new THREE.Mesh(new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]), this.materials[o.kind === 'overhead' ? 'overhead' : 'blocking']);
      m.position.set(o.center[0], o.center[1], o.center[2]);
      m.rotation.y = ((o.yaw || 0) * Math.PI) / 180;
      this.sceneObjects.add(m);
    }
    for (const c of scene.chairs || []) {
      const facing = ((c.facing || 0) * Math.PI) / 180;
      const depth = c.seat_depth ?? 0.42, width = c.seat_width ?? 0.45;
      const front = [c.position[0] + Math.sin(facing) * depth / 2, 0, c.position[1] + Math.cos(facing) * depth / 2];
      this.sceneObjects.add(this.chairMesh(front, depth, width, facing, c.seat_height ?? 0.45, c.back_height ?? 0.4));
    }
  }

  reframe() {
    if (!this.clip) return;
    const box = new THREE.Box3();
    const root = this.access.jointIndex('humanoid_root');
    for (let f = 0; f < this.clip.frame_count; f += 1) box.expandByPoint(new THREE.Vector3(...this.access.joint(f, root)));
    if (this.sceneData) box.expandByObject(this.sceneObjects);
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const reach = Math.max(2.0, size.x, size.z) * 0.85;
    // look across the longer side of the motion, a little from above
    const across = size.z >= size.x ? new THREE.Vector3(1, 0, 0.35) : new THREE.Vector3(0.35, 0, 1);
    across.normalize();
    this.controls.target.set(centre.x, 0.7, centre.z);
    this.camera.position.set(centre.x + across.x * reach, 0.7 + reach * 0.5, centre.z + across.z * reach);
    this.controls.update();
  }

  setOverlays(com, contacts) {
    this.showCom = com;
    this.showContacts = contacts;
    this.setFrame(this.frame);
  }

  setFrame(frame) {
    this.frame = frame;
    if (!this.clip) return;
    const a = this.access;
    const up = UP, p = this.tmp[0], q = this.tmp[1], d = this.tmp[2];
    for (const { bone, cap, bone_def: b } of this.meshes) {
      p.fromArray(point(a, frame, b.from));
      q.fromArray(point(a, frame, b.to));
      d.subVectors(q, p);
      const len = d.length();
      const r = bone.userData.radius;
      bone.position.copy(p).addScaledVector(d, 0.5);
      bone.scale.set(r, Math.max(len, 1e-6), r);
      if (len > 1e-9) bone.quaternion.setFromUnitVectors(up, d.normalize());
      cap.position.copy(q);
    }
    const skull = a.jointIndex('skullbase'), tip = a.siteIndex('skull_tip');
    const s = p.fromArray(a.joint(frame, skull)), t = q.fromArray(a.site(frame, tip));
    this.head.position.copy(s).lerp(t, 0.55);
    this.head.scale.setScalar(Math.max(0.05, s.distanceTo(t) * 0.55));
    const c = a.com(frame);
    this.comMarker.position.set(c[0], c[1], c[2]);
    const line = this.comLine.geometry.attributes.position;
    line.setXYZ(0, c[0], c[1], c[2]);
    line.setXYZ(1, c[0], 0.002, c[2]);
    line.needsUpdate = true;
    this.comMarker.visible = this.comLine.visible = this.showCom;
    this.contactMarkers.forEach((m, i) => {
      const planted = this.showContacts && a.contact(frame, i);
      m.visible = planted;
      if (planted) {
        const p = a.site(frame, i);
        m.position.set(p[0], 0.004, p[2]);
      }
    });
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}
