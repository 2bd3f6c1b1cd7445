// The page's reading of the library's range messages (web/src/ranges.js), on messages the library
// gives (imhap generate … --body child, issue 12's item 18). Prints "ranges: N passed, M failed".
import { learnRanges, probeRequests, rangesInMessage, sliderRange } from '../src/ranges.js';

const schema = (name, params) => ({ name, parameters: params.map(([p, unit, min, max]) => ({ name: p, type: 'number', unit, min, max })) });
const walk = schema('walk', [['steps', '', 1, 200], ['step_length', 'm', 0.05, 1.5], ['step_height', 'm', 0.02, 0.5], ['forward_angle', 'deg', 0, 45]]);
const crouch = schema('crouch-walk', [['steps', '', 1, 200], ['step_length', 'm', 0.05, 1.2], ['hip_height', 'm', 0.1, 1.5]]);
const standUp = schema('stand-up', [['chair_height', 'm', 0.15, 1.2], ['shank_angle', 'deg', -15, 20], ['pelvis_advance', 'm', 0, 0.3]]);
walk.parameters[0].type = crouch.parameters[0].type = 'integer';

const cases = [
  [walk, 'walk: step_length = 1.4 m is too long for legs of L = 0.637 m (hip to heel): the legs would open beyond 120 deg; for this body step_length works at some lengths between [0.27, 0.58] m with the other parameters as given',
    [['step_length', 0.27, 0.58]]],
  [crouch, 'crouch-walk: the left leg cannot reach its foot in the start step (hip_height 0.55 m, step_length 1.1 m); at this hip_height step_length works within [0.05, 0.38] m with the other parameters as given',
    [['step_length', 0.05, 0.38]]],
  [crouch, 'crouch-walk: the crouch is the squat\'s bottom, and hip_height = 1.2 m is not below the standing hip height of 0.636 m; for this body hip_height must be within [0.179, 0.626] m (with the other parameters as given)',
    [['hip_height', 0.179, 0.626]]],
  [standUp, 'stand-up: chair_height = 1.1 m is too high for this body: the seated thighs would slope 90 deg (at most 45); with shank_angle 5 deg chair_height must be within [0.074, 0.490] m',
    [['chair_height', 0.074, 0.49]]],
  [standUp, 'stand-up: the centre of mass cannot reach the K2 target (k2_com_target = 0) while seated: with the pelvis slid 0.067 m and the trunk leaning 27.2 deg (the most the hip and lumbar limits allow, at most 89) it stays 0.012 m behind, so standing up needs momentum; with the other parameters as given, chair_height within [0.17, 0.48] m works for this body',
    [['chair_height', 0.17, 0.48]]],
  // the whole range, and a message that names no range: nothing
  [walk, 'walk: step_length = 1.6 m is outside [0.05, 1.5] m', []],
  [walk, 'walk: the right leg cannot reach its foot in P3 K2-K3 (step_height 0.5 m, step_length 0.65 m); no step_length works for this body with the other parameters as given', []],
  // a sequence step's message keeps its prefix
  [walk, 'sequence[1]: walk: the right leg cannot reach its foot in P3 K2-K3 (step_height 0.08 m, step_length 1.5 m); for this body step_length works at some lengths between [0.39, 0.85] m with the other parameters as given',
    [['step_length', 0.39, 0.85]]],
];

let passed = 0, failed = 0;
const check = (name, ok, detail) => {
  if (ok) passed += 1; else { failed += 1; console.log(`FAIL ${name}: ${detail}`); }
};
for (const [s, message, want] of cases) {
  const got = rangesInMessage(message, s).map((r) => [r.name, r.lo, r.hi]);
  check(message.slice(0, 60), JSON.stringify(got) === JSON.stringify(want), `got ${JSON.stringify(got)}, want ${JSON.stringify(want)}`);
}

// the state: a probe counts only for its parameter and narrows the other end's; a refused step
// replaces; the slider is the whole range narrowed, per body
const state = { body: 'child', motions: [walk, standUp], ranges: new Map() };
learnRanges(state, 'stand-up', cases[3][1], 'child', 'chair_height');
learnRanges(state, 'stand-up', cases[4][1], 'child', 'chair_height');
learnRanges(state, 'stand-up', 'stand-up: …; for this body pelvis_advance must be within [0, 0.01] m', 'child', 'chair_height');
const chair = standUp.parameters[0], pelvis = standUp.parameters[2];
let r = sliderRange(state, 'stand-up', chair);
check('probes intersect', r.lo === 0.17 && r.hi === 0.48 && r.narrowed, JSON.stringify(r));
r = sliderRange(state, 'stand-up', pelvis);
check('a probe of chair_height says nothing of pelvis_advance', r.lo === 0 && r.hi === 0.3 && !r.narrowed, JSON.stringify(r));
learnRanges(state, 'stand-up', 'sequence[0]: stand-up: …; chair_height within [0.2, 0.3] m works for this body', 'child');
r = sliderRange(state, 'stand-up', chair);
check('a refused step replaces', r.lo === 0.2 && r.hi === 0.3, JSON.stringify(r));
state.body = 'adult-male';
r = sliderRange(state, 'stand-up', chair);
check('per body', r.lo === 0.15 && r.hi === 1.2 && !r.narrowed, JSON.stringify(r));
learnRanges(state, 'walk', cases[0][1], 'adult-male', 'step_length');
r = sliderRange(state, 'walk', { ...walk.parameters[1], min: 0.3 });
check('narrowed within the whole range', r.lo === 0.3 && r.hi === 0.58, JSON.stringify(r));

// probes: both ends of each length, walks at most 2 steps, once
const probes = probeRequests(state, { motion: 'walk', parameters: { steps: 4, step_length: 0.6 } }, walk);
const asked = probes.map((p) => `${p.name}=${p.request.parameters[p.name]} steps=${p.request.parameters.steps}`);
check('probe requests', JSON.stringify(asked) === JSON.stringify(['step_length=0.05 steps=2', 'step_length=1.5 steps=2', 'step_height=0.02 steps=2', 'step_height=0.5 steps=2']), JSON.stringify(asked));
probes.forEach((p) => p.done());
check('probes once', probeRequests(state, { motion: 'walk', parameters: {} }, walk).length === 0, 'asked again');

console.log(`ranges: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
