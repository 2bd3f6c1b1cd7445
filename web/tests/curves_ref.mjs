// The curves of `imhap render --view curves`, computed from an imhap JSON clip (the export, with
// the local rotations) the way src/view/render.cc does: FlexionAnglesOf (rom.h's
// AnatomicalAngleDegrees of each local rotation: sign × atan2(R(2,1), R(1,1)), unwrapped to the
// range-of-motion table), the trunk lean against the hips' forward direction, and the CoM's
// height and travel along the start heading. The browser test compares the page's numbers with
// these.
import { ROM, SERIES, anatomical, forwardOf } from '../src/angles.js';

// PitchOf (rom.cc): R = Rx(a) Rz(b) Ry(c); a = atan2(R(2,1), R(1,1)) from the quaternion [x, y, z, w]
export function pitchOf([x, y, z, w]) {
  const r21 = 2 * (y * z + w * x);
  const r11 = 1 - 2 * (x * x + z * z);
  return Math.atan2(r21, r11);
}

export function referenceCurves(clipJson) {
  const frames = clipJson.frames;
  const out = Object.fromEntries(SERIES.map((n) => [n, []]));
  const com = { 'CoM height': [], 'CoM forward': [] };
  const f0 = frames[0].positions;
  const start = forwardOf(f0.l_hip, f0.r_hip);
  const origin = [f0.humanoid_root[0], 0, f0.humanoid_root[2]];
  for (const fr of frames) {
    const r = fr.rotations, p = fr.positions;
    for (const [s, L] of [['l', 'L'], ['r', 'R']]) {
      out[`hip flexion ${L}`].push(anatomical(ROM.hip, pitchOf(r[`${s}_hip`])));
      out[`knee flexion ${L}`].push(anatomical(ROM.knee, pitchOf(r[`${s}_knee`])));
      out[`ankle dorsiflexion ${L}`].push(anatomical(ROM.ankle, pitchOf(r[`${s}_talocrural`])));
    }
    const d = [0, 1, 2].map((k) => p.skullbase[k] - p.vl5[k]);
    const fwd = forwardOf(p.l_hip, p.r_hip);
    out['trunk lean'].push((Math.atan2(d[0] * fwd[0] + d[1] * fwd[1] + d[2] * fwd[2], d[1]) * 180) / Math.PI);
    com['CoM height'].push(fr.com[1]);
    com['CoM forward'].push((fr.com[0] - origin[0]) * start[0] + (fr.com[2] - origin[2]) * start[2]);
  }
  return { angles: out, com };
}

// the largest difference per series between two {name: numbers} maps
export function largestDifferences(a, b) {
  const out = {};
  for (const name of Object.keys(b)) {
    let worst = 0, at = -1;
    const x = a[name], y = b[name];
    if (!x || x.length !== y.length) { out[name] = { worst: Infinity, at: -1 }; continue; }
    for (let i = 0; i < y.length; i += 1) {
      const d = Math.abs(x[i] - y[i]);
      if (!(d <= worst)) { worst = d; at = i; }
    }
    out[name] = { worst, at };
  }
  return out;
}
