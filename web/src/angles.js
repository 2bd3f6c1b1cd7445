// The curves' numbers with the definitions of `imhap render --view curves` (src/view/render.cc,
// FlexionAnglesOf and DrawCurves; docs/render.md): hip flexion, knee flexion and ankle
// dorsiflexion are anatomical angles (rom.h: sign × the X angle of the local rotation's X-Z-Y
// Euler decomposition, unwrapped to the turn nearest the range-of-motion table), the trunk lean is
// vl5 → skullbase against the vertical in the plane of the hips' forward direction, and the CoM's
// forward travel is along the heading the clip starts with.
//
// The page's frames carry positions, not rotations, so the local rotations' X angles are read off
// the segments' axes. The X angle of R = Rx(a) Rz(b) Ry(c) is atan2(z, y) of R's image of +Y, so
// only each segment's +Y axis in its parent's frame is needed (every rest frame is parallel to the
// world, docs/coordinate-frames.md):
// - pelvis (sacroiliac) frame: +X from r_hip to l_hip, +Y from the sitting bones' middle to the
//   sacroiliac (both sites hang straight below it at rest);
// - foot (talocrural) frame: +Z from heel to ball (both on the floor at rest), +Y the part of
//   heel → ankle across it;
// - thigh, shank: +Y from the lower joint to the upper one; their +X is the foot's +X (knee and
//   ankle turn about their +X: pitches), made square to the segment.
// Exact for pitches; the test (web/tests/e2e.mjs) compares these with the export's rotations.

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
function unit(v) {
  const n = Math.hypot(v[0], v[1], v[2]);
  return n > 0 ? [v[0] / n, v[1] / n, v[2] / n] : [0, 0, 0];
}
// v made square to the unit vector y
function square(v, y) {
  const d = dot(v, y);
  return unit([v[0] - d * y[0], v[1] - d * y[1], v[2] - d * y[2]]);
}
const DEG = 180 / Math.PI;

// rom.cc's sign and range of each joint (AnatomicalAngleDegrees)
export const ROM = {
  hip: { sign: -1, min: -30, max: 125 },
  knee: { sign: 1, min: 0, max: 140 },
  ankle: { sign: -1, min: -50, max: 20 },
};

// sign × pitch in degrees, unwrapped to the turn nearest [min, max] (AnatomicalAngleDegrees)
export function anatomical(rom, pitchRadians) {
  const angle = rom.sign * pitchRadians * DEG;
  let best = angle, bestExcess = Infinity;
  for (const c of [angle - 360, angle, angle + 360]) {
    const excess = Math.max(rom.min - c, c - rom.max, 0);
    if (excess < bestExcess) { bestExcess = excess; best = c; }
  }
  return best;
}

// the pitch of a unit vector given in world coordinates, seen in the frame with axes Y, Z
const pitchIn = (v, Y, Z) => Math.atan2(dot(v, Z), dot(v, Y));

// the character's own forward direction from its hips (render.cc ForwardOf): left × up
export function forwardOf(lhip, rhip) {
  const lat = sub(lhip, rhip);
  const f = [-lat[2], 0, lat[0]];
  const n = Math.hypot(f[0], f[2]);
  return n < 1e-9 ? [0, 0, 1] : [f[0] / n, 0, f[2] / n];
}

export const SERIES = ['hip flexion L', 'hip flexion R', 'knee flexion L', 'knee flexion R',
  'ankle dorsiflexion L', 'ankle dorsiflexion R', 'trunk lean'];

// {name: [degrees per frame]} for SERIES, and the CoM's height and forward travel (m)
export function curveValues(clip, access) {
  const J = (n) => access.jointIndex(n), S = (n) => access.siteIndex(n);
  const idx = {
    root: J('humanoid_root'), sacro: J('sacroiliac'), vl5: J('vl5'), skull: J('skullbase'),
    lisch: S('l_ischial_tuberosity'), risch: S('r_ischial_tuberosity'),
  };
  const legs = ['l', 'r'].map((s) => ({
    hip: J(`${s}_hip`), knee: J(`${s}_knee`), ankle: J(`${s}_talocrural`), heel: S(`${s}_heel`), ball: J(`${s}_metatarsophalangeal`),
  }));
  const out = Object.fromEntries(SERIES.map((n) => [n, new Float64Array(clip.frame_count)]));
  const height = new Float64Array(clip.frame_count), forward = new Float64Array(clip.frame_count);
  const p0 = (j) => access.joint(0, j);
  const start = forwardOf(p0(legs[0].hip), p0(legs[1].hip));
  const origin = [p0(idx.root)[0], 0, p0(idx.root)[2]];
  for (let f = 0; f < clip.frame_count; f += 1) {
    const p = (j) => access.joint(f, j), s = (i) => access.site(f, i);
    // the pelvis frame
    const Xp = unit(sub(p(legs[0].hip), p(legs[1].hip)));
    const isch = s(idx.lisch).map((v, k) => (v + s(idx.risch)[k]) / 2);
    const Yp = square(sub(p(idx.sacro), isch), Xp);
    const Zp = cross(Xp, Yp);
    legs.forEach((leg, side) => {
      const L = side === 0 ? 'L' : 'R';
      const hip = p(leg.hip), knee = p(leg.knee), ankle = p(leg.ankle), heel = s(leg.heel), ball = p(leg.ball);
      const thigh = unit(sub(hip, knee)), shank = unit(sub(knee, ankle));
      const Zf = unit(sub(ball, heel));
      const Yf = square(sub(ankle, heel), Zf);
      const Xf = cross(Yf, Zf);
      const Xt = square(Xf, thigh), Zt = cross(Xt, thigh);
      const Xs = square(Xf, shank), Zs = cross(Xs, shank);
      out[`hip flexion ${L}`][f] = anatomical(ROM.hip, pitchIn(thigh, Yp, Zp));
      out[`knee flexion ${L}`][f] = anatomical(ROM.knee, pitchIn(shank, thigh, Zt));
      out[`ankle dorsiflexion ${L}`][f] = anatomical(ROM.ankle, pitchIn(Yf, shank, Zs));
    });
    const d = sub(p(idx.skull), p(idx.vl5));
    out['trunk lean'][f] = Math.atan2(dot(d, forwardOf(p(legs[0].hip), p(legs[1].hip))), d[1]) * DEG;
    const c = access.com(f);
    height[f] = c[1];
    forward[f] = dot(sub(c, origin), start);
  }
  return { angles: out, com: { 'CoM height': height, 'CoM forward': forward } };
}
