// The page's curves (web/src/angles.js, from positions rounded to 0.1 mm as /api/generate sends
// them) against `imhap render`'s definitions computed from the clip's local rotations
// (curves_ref.mjs), on clips `imhap generate` writes: Fig. 15, and a walk, a left turn and a walk
// with pelvic rotation, list and sway (3D hips).
//   node web/tests/curves_cases.mjs --imhap BIN --source DIR --out DIR
// Prints "curves: N passed, M failed".
import { spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { curveValues } from '../src/angles.js';
import { largestDifferences, referenceCurves } from './curves_ref.mjs';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
if (!args.imhap || !args.source || !args.out) { console.error('curves: --imhap BIN --source DIR --out DIR'); process.exit(2); }
mkdirSync(args.out, { recursive: true });

const turning = join(args.out, 'turning-walk-sequence.json');
writeFileSync(turning, JSON.stringify({ body: 'adult-male', fps: 60, insert_transitions: true, sequence: [
  { motion: 'walk', steps: 4 }, { motion: 'turn', angle: 90 },
  { motion: 'walk', steps: 4, pelvic_rotation: 8, pelvic_list: 4, lateral_sway: 0.03 }] }));
let passed = 0, failed = 0;
for (const [name, sequence] of [['fig15', join(args.source, 'examples/fig15.json')], ['turning-walk', turning]]) {
  const out = join(args.out, `${name}.json`);
  const r = spawnSync(args.imhap, ['generate', '--sequence', sequence, '-o', out], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) { console.log(`FAIL ${name}: imhap generate exit ${r.status}: ${r.stderr}`); failed += 1; continue; }
  const c = JSON.parse(readFileSync(out, 'utf8'));
  const J = c.skeleton.joints.map((j) => j.name), S = c.skeleton.sites.map((s) => s.name);
  const round = (v) => Math.round(v * 1e4) / 1e4;
  const access = {
    joint: (f, j) => c.frames[f].positions[J[j]].map(round), site: (f, s) => c.frames[f].positions[S[s]].map(round),
    com: (f) => c.frames[f].com.map(round), jointIndex: (n) => J.indexOf(n), siteIndex: (n) => S.indexOf(n),
  };
  const page = curveValues({ frame_count: c.frames.length }, access);
  const ref = referenceCurves(c);
  const da = largestDifferences(page.angles, ref.angles), dc = largestDifferences(page.com, ref.com);
  const worstA = Math.max(...Object.values(da).map((d) => d.worst)), worstC = Math.max(...Object.values(dc).map((d) => d.worst));
  const ok = Object.keys(da).length === 7 && worstA < 0.2 && worstC < 0.001;
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}: ${c.frames.length} frames, largest difference ${worstA.toFixed(3)} deg, CoM ${(worstC * 1000).toFixed(3)} mm${ok ? '' : ` ${JSON.stringify({ da, dc })}`}`);
  if (ok) passed += 1; else failed += 1;
}
console.log(`curves: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
