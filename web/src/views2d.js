// The 2D views, drawn on canvases from the same frames as the 3D view, with the projections and
// definitions of `imhap render` (src/view/render.cc, docs/render.md):
// - side view: seen from the character's right side along the heading the clip starts with
//   (horizontal = forward along the start heading, vertical = up; at heading 0 that is looking
//   along +x);
// - top view: seen from above, +x to the right and +z down (not mirrored); the hips' path in
//   orange with a ring at the start and an arrowhead at the end, the footprints, the scene, and
//   the current frame as a magenta ring with a tick the way the hips face;
// - curves: hip, knee and ankle angles (anatomical, as `imhap render --view curves`), the trunk
//   lean, and the CoM's height and forward travel along the start heading (angles.js).
// What does not change with the frame is drawn once per clip into an offscreen layer; a frame
// change copies the layer and draws the cursor on it.
import { curveValues, forwardOf } from './angles.js';
import { bones, clipAccess, point } from './api.js';

// render.cc's colours
export const COLORS = {
  left: '#2166ac', right: '#c81e2d', trunk: '#1e8246', com: '#e02020', grid: '#dcdcdc', axis: '#8f99a5',
  path: '#e67300', cursor: '#d900d9', text: '#1a1a1a', muted: '#6b6b6b', background: '#fbfcfd',
};

// small canvases drawn by the CPU: a GPU-backed 2D canvas costs more in flushes and copies than
// it saves here, and far more on a software GPU
const CANVAS = { willReadFrequently: true };

function sideOf(segment) {
  return /^l_/.test(segment) ? 'left' : /^r_/.test(segment) ? 'right' : 'trunk';
}

function clear(ctx) {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = COLORS.background;
  ctx.fillRect(0, 0, ctx.canvas.width, ctx.canvas.height);
}

// a uniform mapping that fits [u0, u1] x [v0, v1] into the canvas with a margin; `down` puts v
// growing down the canvas (the top view's z), else up (the side view's height)
function fit(canvas, u0, u1, v0, v1, down, margin = 18) {
  const w = canvas.width - 2 * margin, h = canvas.height - 2 * margin;
  const s = Math.min(w / Math.max(u1 - u0, 1e-6), h / Math.max(v1 - v0, 1e-6));
  const ox = margin + (w - s * (u1 - u0)) / 2, oy = margin + (h - s * (v1 - v0)) / 2;
  return {
    s,
    x: (u) => ox + (u - u0) * s,
    y: down ? (v) => oy + (v - v0) * s : (v) => canvas.height - (oy + (v - v0) * s),
  };
}

function layer(canvas) {
  const c = document.createElement('canvas');
  c.width = canvas.width;
  c.height = canvas.height;
  return c;
}

// "+x", "−z" when the direction is an axis, else its heading in degrees
function directionName(d) {
  for (const [v, name] of [[d[0], 'x'], [d[2], 'z']]) {
    if (Math.abs(Math.abs(v) - 1) < 1e-3) return `${v > 0 ? '+' : '−'}${name}`;
  }
  return `heading ${((Math.atan2(d[0], d[2]) * 180) / Math.PI).toFixed(0)}°`;
}

export class Views2D {
  constructor({ side, top, angles, com }) {
    this.canvases = { side, top, angles, com };
    this.clip = null;
    this.scene = null;
    this.frame = 0;
  }

  setScene(scene) {
    this.scene = scene;
  }

  setClip(clip) {
    this.clip = clip;
    const a = clipAccess(clip);
    this.access = a;
    this.bones = bones(clip);
    const { angles, com } = curveValues(clip, a);
    this.curves = { angles, com };
    // the side view's axes: forward along the start heading from the root of frame 0 (StartAxes)
    const lhip = a.jointIndex('l_hip'), rhip = a.jointIndex('r_hip'), root = a.jointIndex('humanoid_root');
    this.forward = forwardOf(a.joint(0, lhip), a.joint(0, rhip));
    const r0 = a.joint(0, root);
    this.origin = [r0[0], 0, r0[2]];
    const fw = this.forward, o = this.origin;
    this.project = (p) => [(p[0] - o[0]) * fw[0] + (p[2] - o[2]) * fw[2], p[1]];
    // extents over the whole clip
    let u0 = 0, u1 = 0, y1 = 0;
    let x0 = Infinity, x1 = -Infinity, z0 = Infinity, z1 = -Infinity;
    const J = clip.skeleton.joints.length;
    for (let f = 0; f < clip.frame_count; f += 1) {
      for (let j = 0; j < J; j += 1) {
        const p = a.joint(f, j);
        const u = this.project(p)[0];
        u0 = Math.min(u0, u); u1 = Math.max(u1, u); y1 = Math.max(y1, p[1]);
        x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); z0 = Math.min(z0, p[2]); z1 = Math.max(z1, p[2]);
      }
      y1 = Math.max(y1, a.site(f, a.siteIndex('skull_tip'))[1]);
    }
    for (const ob of this.scene?.obstacles || []) {
      const r = Math.hypot(ob.size[0], ob.size[2]) / 2;
      x0 = Math.min(x0, ob.center[0] - r); x1 = Math.max(x1, ob.center[0] + r);
      z0 = Math.min(z0, ob.center[2] - r); z1 = Math.max(z1, ob.center[2] + r);
    }
    for (const c of this.scene?.chairs || []) {
      x0 = Math.min(x0, c.position[0] - 0.4); x1 = Math.max(x1, c.position[0] + 0.4);
      z0 = Math.min(z0, c.position[1] - 0.4); z1 = Math.max(z1, c.position[1] + 0.4);
    }
    for (const c of this.scene ? [] : clip.chairs) {
      const u = this.project(c.seat_front)[0];
      u0 = Math.min(u0, u - c.depth); u1 = Math.max(u1, u + c.depth);
      x0 = Math.min(x0, c.seat_front[0] - c.depth); x1 = Math.max(x1, c.seat_front[0] + c.depth);
      z0 = Math.min(z0, c.seat_front[2] - c.depth); z1 = Math.max(z1, c.seat_front[2] + c.depth);
    }
    this.sideMap = fit(this.canvases.side, u0 - 0.3, u1 + 0.3, 0, y1 + 0.1, false);
    this.topMap = fit(this.canvases.top, x0 - 0.4, x1 + 0.4, z0 - 0.4, z1 + 0.4, true);
    this.sideLayers = new Map();  // motion index -> the side view's faint keyframe figures
    this.topLayer = this.drawTopLayer();
    this.angleLayer = this.drawCurvesLayer(this.canvases.angles, Object.entries(angles), 'deg');
    this.comLayer = this.drawCurvesLayer(this.canvases.com, Object.entries(com), 'm');
    // drawn by the next setFrame (the page draws every view once per new clip)
  }

  drawAll(frame) {
    this.frame = frame;
    if (!this.clip) return;
    this.drawSide();
    this.drawTop();
    this.drawCursor(this.canvases.angles, this.angleLayer);
    this.drawCursor(this.canvases.com, this.comLayer);
  }

  setFrame(frame) {
    this.drawAll(frame);
  }

  figure(ctx, m, f, alpha) {
    ctx.globalAlpha = alpha;
    ctx.lineCap = 'round';
    // the far (left) side first, as render.cc does
    for (const pass of ['left', 'trunk', 'right']) {
      for (const b of this.bones) {
        const side = sideOf(b.segment);
        if (side !== pass) continue;
        const [px, py] = this.project(point(this.access, f, b.from)), [qx, qy] = this.project(point(this.access, f, b.to));
        ctx.strokeStyle = COLORS[side];
        ctx.lineWidth = alpha < 1 ? 1.5 : 3;
        ctx.beginPath();
        ctx.moveTo(m.x(px), m.y(py));
        ctx.lineTo(m.x(qx), m.y(qy));
        ctx.stroke();
      }
    }
    ctx.globalAlpha = 1;
  }

  sideLayer(motion) {
    if (this.sideLayers.has(motion)) return this.sideLayers.get(motion);
    const canvas = layer(this.canvases.side), ctx = canvas.getContext('2d', CANVAS);
    clear(ctx);
    const m = this.sideMap;
    ctx.strokeStyle = COLORS.axis;
    ctx.beginPath(); ctx.moveTo(0, m.y(0)); ctx.lineTo(canvas.width, m.y(0)); ctx.stroke();
    // the scene's obstacles seen from the side: their extent along the start heading
    for (const o of this.scene?.obstacles || []) {
      const yaw = ((o.yaw || 0) * Math.PI) / 180, c = Math.cos(yaw), s = Math.sin(yaw);
      const us = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([i, k]) => {
        const dx = (i * o.size[0]) / 2, dz = (k * o.size[2]) / 2;
        return this.project([o.center[0] + dx * c + dz * s, 0, o.center[2] - dx * s + dz * c])[0];
      });
      const lo = Math.min(...us), hi = Math.max(...us), yy = o.center[1] - o.size[1] / 2;
      ctx.fillStyle = o.kind === 'overhead' ? 'rgba(107,143,168,0.35)' : 'rgba(140,122,102,0.25)';
      ctx.fillRect(m.x(lo), m.y(yy + o.size[1]), (hi - lo) * m.s, o.size[1] * m.s);
    }
    // chairs: the seat from the floor to its height over its extent along the start heading
    const seats = this.scene
      ? (this.scene.chairs || []).map((c) => {
        const f = ((c.facing || 0) * Math.PI) / 180, d = c.seat_depth ?? 0.42, w = c.seat_width ?? 0.45;
        return { cx: c.position[0], cz: c.position[1], f, d, w, h: c.seat_height ?? 0.45 };
      })
      : this.clip.chairs.map((c) => ({ cx: c.seat_front[0] - (Math.sin(c.facing) * c.depth) / 2, cz: c.seat_front[2] - (Math.cos(c.facing) * c.depth) / 2,
        f: c.facing, d: c.depth, w: c.width, h: c.seat_front[1] }));
    for (const c of seats) {
      const cs = Math.cos(c.f), sn = Math.sin(c.f);
      const us = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([i, k]) => {
        const dx = (i * c.w) / 2, dz = (k * c.d) / 2;
        return this.project([c.cx + dx * cs + dz * sn, 0, c.cz - dx * sn + dz * cs])[0];
      });
      const lo = Math.min(...us), hi = Math.max(...us);
      ctx.fillStyle = '#d9d5d0'; ctx.strokeStyle = '#6e6760';
      ctx.fillRect(m.x(lo), m.y(c.h), (hi - lo) * m.s, c.h * m.s);
      ctx.strokeRect(m.x(lo), m.y(c.h), (hi - lo) * m.s, c.h * m.s);
    }
    for (const k of this.clip.keyframes) if (k.motion === motion) this.figure(ctx, m, k.frame, 0.22);
    ctx.fillStyle = '#333';
    ctx.font = '10px sans-serif';
    this.sideLabel = `forward (start heading) →  up ↑  seen from the right, looking along ${directionName([this.forward[2], 0, -this.forward[0]])}`;
    ctx.fillText(this.sideLabel, 6, 12);
    this.sideLayers.set(motion, canvas);
    return canvas;
  }

  drawSide() {
    const canvas = this.canvases.side, ctx = canvas.getContext('2d', CANVAS);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.sideLayer(this.clip.frames.motion[this.frame]), 0, 0);
    const m = this.sideMap;
    this.figure(ctx, m, this.frame, 1);
    const [u, v] = this.project(this.access.com(this.frame));
    ctx.fillStyle = COLORS.com;
    ctx.beginPath(); ctx.arc(m.x(u), m.y(v), 4, 0, 2 * Math.PI); ctx.fill();
    ctx.setLineDash([3, 3]); ctx.strokeStyle = COLORS.com;
    ctx.beginPath(); ctx.moveTo(m.x(u), m.y(v)); ctx.lineTo(m.x(u), m.y(0)); ctx.stroke();
    ctx.setLineDash([]);
  }

  drawTopLayer() {
    const canvas = layer(this.canvases.top), ctx = canvas.getContext('2d', CANVAS);
    clear(ctx);
    const m = this.topMap;
    const X = (x) => m.x(x), Z = (z) => m.y(z);
    // the grid every metre, labelled along the top and left edges
    ctx.strokeStyle = COLORS.grid;
    ctx.fillStyle = COLORS.muted;
    ctx.font = '9px sans-serif';
    ctx.lineWidth = 1;
    const xs = [Math.ceil((0 - m.x(0)) / m.s), Math.floor((canvas.width - m.x(0)) / m.s)];
    const zs = [Math.ceil((0 - m.y(0)) / m.s), Math.floor((canvas.height - m.y(0)) / m.s)];
    for (let x = xs[0]; x <= xs[1]; x += 1) {
      ctx.beginPath(); ctx.moveTo(X(x), 0); ctx.lineTo(X(x), canvas.height); ctx.stroke();
      ctx.fillText(String(x), X(x) + 2, 26);
    }
    for (let z = zs[0]; z <= zs[1]; z += 1) {
      ctx.beginPath(); ctx.moveTo(0, Z(z)); ctx.lineTo(canvas.width, Z(z)); ctx.stroke();
      ctx.fillText(String(z), 2, Z(z) - 2);
    }
    const rect = (cx, cz, w, d, yaw, fill, stroke, dashed = false) => {
      const c = Math.cos(yaw), s = Math.sin(yaw);
      const corners = [[-w / 2, -d / 2], [w / 2, -d / 2], [w / 2, d / 2], [-w / 2, d / 2]].map(([u, v]) => [cx + u * c + v * s, cz - u * s + v * c]);
      ctx.beginPath();
      corners.forEach(([x, z], i) => (i ? ctx.lineTo(X(x), Z(z)) : ctx.moveTo(X(x), Z(z))));
      ctx.closePath();
      ctx.fillStyle = fill; ctx.fill();
      ctx.strokeStyle = stroke;
      if (dashed) ctx.setLineDash([6, 4]);
      ctx.stroke();
      ctx.setLineDash([]);
    };
    const obstacles = this.scene?.obstacles || [];
    for (const o of obstacles) {
      if (o.kind !== 'overhead') rect(o.center[0], o.center[2], o.size[0], o.size[2], ((o.yaw || 0) * Math.PI) / 180, 'rgba(168,168,168,0.8)', '#585858');
    }
    for (const c of this.scene?.chairs || []) {
      rect(c.position[0], c.position[1], c.seat_width ?? 0.45, c.seat_depth ?? 0.42, ((c.facing || 0) * Math.PI) / 180, '#d9d5d0', '#6e6760');
    }
    if (!this.scene) {
      for (const c of this.clip.chairs) {
        const cx = c.seat_front[0] - (Math.sin(c.facing) * c.depth) / 2, cz = c.seat_front[2] - (Math.cos(c.facing) * c.depth) / 2;
        rect(cx, cz, c.width, c.depth, c.facing, '#d9d5d0', '#6e6760');
      }
    }
    // footprints (render.cc Footprints): each run of frames with the heel or toe planted, at its
    // first frame with both planted (else its middle frame), heel to toe tip
    const a = this.access, n = this.clip.frame_count;
    const breadth = this.clip.skeleton.foot_breadth || 0.09;
    for (const [side, color, fill] of [['l', COLORS.left, 'rgba(33,102,172,0.3)'], ['r', COLORS.right, 'rgba(200,30,45,0.3)']]) {
      const heel = a.siteIndex(`${side}_heel`), toe = a.siteIndex(`${side}_toe_tip`);
      let start = -1;
      for (let f = 0; f <= n; f += 1) {
        const planted = f < n && (a.contact(f, heel) || a.contact(f, toe));
        if (planted && start < 0) start = f;
        if (!planted && start >= 0) {
          let pick = Math.floor((start + f - 1) / 2);
          for (let g = start; g < f; g += 1) if (a.contact(g, heel) && a.contact(g, toe)) { pick = g; break; }
          const h = a.site(pick, heel), t = a.site(pick, toe);
          const hx = X(h[0]), hz = Z(h[2]), tx = X(t[0]), tz = Z(t[2]);
          const len = Math.hypot(tx - hx, tz - hz);
          if (len > 1e-6) {
            const sx = (-(tz - hz) / len) * 0.5 * breadth * m.s, sz = ((tx - hx) / len) * 0.5 * breadth * m.s;
            ctx.beginPath();
            ctx.moveTo(hx + 0.7 * sx, hz + 0.7 * sz); ctx.lineTo(tx + sx, tz + sz);
            ctx.lineTo(tx - sx, tz - sz); ctx.lineTo(hx - 0.7 * sx, hz - 0.7 * sz);
            ctx.closePath();
            ctx.fillStyle = fill; ctx.fill();
            ctx.strokeStyle = color; ctx.lineWidth = 1.2; ctx.stroke();
            ctx.lineWidth = 1;
          }
          start = -1;
        }
      }
    }
    for (const o of obstacles) {
      if (o.kind === 'overhead') rect(o.center[0], o.center[2], o.size[0], o.size[2], ((o.yaw || 0) * Math.PI) / 180, 'rgba(96,96,112,0.12)', '#606070', true);
    }
    // the hips' path, a ring at the start and an arrowhead at the end the way the hips face
    const root = a.jointIndex('humanoid_root');
    ctx.strokeStyle = COLORS.path; ctx.lineWidth = 2; ctx.lineCap = 'round'; ctx.lineJoin = 'round';
    ctx.beginPath();
    for (let f = 0; f < n; f += 1) {
      const p = a.joint(f, root);
      if (f) ctx.lineTo(X(p[0]), Z(p[2])); else ctx.moveTo(X(p[0]), Z(p[2]));
    }
    ctx.stroke();
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = COLORS.text; ctx.fillStyle = COLORS.text;
    const s0 = a.joint(0, root);
    ctx.beginPath(); ctx.arc(X(s0[0]), Z(s0[2]), 5, 0, 2 * Math.PI); ctx.stroke();
    const e = a.joint(n - 1, root), f = this.facing(n - 1);
    const ex = X(e[0]), ez = Z(e[2]);
    ctx.beginPath();
    ctx.moveTo(ex + 12 * f[0], ez + 12 * f[1]);
    ctx.lineTo(ex - 4 * f[1], ez + 4 * f[0]);
    ctx.lineTo(ex + 4 * f[1], ez - 4 * f[0]);
    ctx.closePath(); ctx.fill();
    ctx.lineWidth = 1;
    for (const o of obstacles) {
      ctx.fillStyle = '#333';
      ctx.fillText(o.name || '', X(o.center[0]), Z(o.center[2]));
    }
    ctx.fillStyle = '#333';
    ctx.font = '10px sans-serif';
    ctx.fillText('from above: x →   z ↓', 6, 12);
    return canvas;
  }

  // the way the hips face in frame f, as a canvas direction (x right, z down)
  facing(f) {
    const a = this.access;
    return forwardOf(a.joint(f, a.jointIndex('l_hip')), a.joint(f, a.jointIndex('r_hip'))).filter((_, i) => i !== 1);
  }

  drawTop() {
    const canvas = this.canvases.top, ctx = canvas.getContext('2d', CANVAS);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.topLayer, 0, 0);
    const m = this.topMap, a = this.access;
    const p = a.joint(this.frame, a.jointIndex('humanoid_root'));
    const f = this.facing(this.frame);
    const x = m.x(p[0]), z = m.y(p[2]);
    ctx.strokeStyle = COLORS.cursor; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(x, z, 7, 0, 2 * Math.PI); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x + 7 * f[0], z + 7 * f[1]); ctx.lineTo(x + 16 * f[0], z + 16 * f[1]); ctx.stroke();
    ctx.lineWidth = 1;
  }

  drawCurvesLayer(canvas, series, unit) {
    const out = layer(canvas), ctx = out.getContext('2d', CANVAS);
    clear(ctx);
    out.cursor = null;
    const n = this.clip.frame_count;
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of series) for (const x of v) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
    if (hi - lo < 1e-6) { lo -= 1; hi += 1; }
    const pad = (hi - lo) * 0.08;
    lo -= pad; hi += pad;
    const L = 36, R = 8, T = 30, B = 18;
    const w = canvas.width - L - R, h = canvas.height - T - B;
    const X = (f) => L + (n > 1 ? (f / (n - 1)) * w : 0);
    const Y = (v) => T + h - ((v - lo) / (hi - lo)) * h;
    out.cursor = { X, T, h };
    ctx.strokeStyle = COLORS.axis;
    ctx.strokeRect(L, T, w, h);
    ctx.fillStyle = '#555';
    ctx.font = '10px sans-serif';
    ctx.fillText(`${hi.toFixed(unit === 'deg' ? 0 : 2)} ${unit}`, 2, T + 8);
    ctx.fillText(`${lo.toFixed(unit === 'deg' ? 0 : 2)}`, 2, T + h);
    if (lo < 0 && hi > 0) {
      ctx.strokeStyle = '#d0d5db';
      ctx.beginPath(); ctx.moveTo(L, Y(0)); ctx.lineTo(L + w, Y(0)); ctx.stroke();
    }
    // keyframes
    let lastLine = -Infinity, lastLabel = -Infinity;
    for (const k of this.clip.keyframes) {
      const x = X(k.frame);
      if (x - lastLine >= 3) {
        ctx.strokeStyle = '#b7c0ca'; ctx.setLineDash([2, 3]);
        ctx.beginPath(); ctx.moveTo(x, T); ctx.lineTo(x, T + h); ctx.stroke();
        ctx.setLineDash([]);
        lastLine = x;
      }
      const width = ctx.measureText(k.name).width;
      if (x - lastLabel >= width + 4) {
        ctx.fillStyle = '#7a8592';
        ctx.fillText(k.name, x + 1, T + h + 12);
        lastLabel = x;
      }
    }
    // render.cc's colours: left solid, right dashed
    const palette = { hip: '#1f77b4', knee: '#2ca02c', ankle: '#9467bd', trunk: '#8c564b', 'CoM height': '#d62728', 'CoM forward': '#17becf' };
    let lx = L + 2, ly = 10;
    series.forEach(([name, v]) => {
      const colour = palette[name.split(' ')[0]] || palette[name] || '#333';
      const dashed = / R$/.test(name);
      ctx.strokeStyle = colour;
      ctx.lineWidth = 1.3;
      ctx.setLineDash(dashed ? [5, 3] : []);
      ctx.beginPath();
      v.forEach((x, f) => (f ? ctx.lineTo(X(f), Y(x)) : ctx.moveTo(X(f), Y(x))));
      ctx.stroke();
      // legend
      const label = name.replace('dorsiflexion', 'dorsifl.');
      const width = ctx.measureText(label).width + 24;
      if (lx + width > canvas.width) { lx = L + 2; ly += 11; }
      ctx.beginPath(); ctx.moveTo(lx, ly - 3); ctx.lineTo(lx + 14, ly - 3); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = colour;
      ctx.fillText(label, lx + 17, ly);
      lx += width;
    });
    ctx.lineWidth = 1;
    ctx.setLineDash([]);
    return out;
  }

  drawCursor(canvas, source) {
    const ctx = canvas.getContext('2d', CANVAS);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(source, 0, 0);
    const { X, T, h } = source.cursor, x = X(this.frame);
    ctx.strokeStyle = COLORS.cursor;
    ctx.beginPath(); ctx.moveTo(x, T); ctx.lineTo(x, T + h); ctx.stroke();
  }
}
