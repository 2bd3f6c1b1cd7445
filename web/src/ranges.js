// What this body can do: the slider ranges of the parameter panel. `/api/motions` gives each
// parameter's whole range, the same for every body, and the API has no per-body ranges. The
// library does say them in its messages when a value does not work for the body, e.g.
//   "walk: step_length = 1.4 m is too long for legs of L = 0.637 m (hip to heel): ...; for this
//    body step_length works at some lengths between [0.27, 0.58] m with the other parameters as given"
// So the page learns them from its requests: after a picture it asks once per body and motion
// for each length parameter (unit m: the ones that scale with the body) at both ends of its whole
// range (a small single-motion request), and every refused step teaches the range its message
// names. A slider then spans what works; the number field still takes any value, for the library
// to judge.

const BRACKET = /\[(-?\d+(?:\.\d+)?), (-?\d+(?:\.\d+)?)\]/g;

const key = (body, motion, name) => `${body}|${motion}|${name}`;

function lastWord(text, word) {
  const re = new RegExp(`(^|[^A-Za-z0-9_])${word}(?![A-Za-z0-9_])`, 'g');
  let at = -1, m;
  while ((m = re.exec(text))) at = m.index + m[1].length;
  return at;
}

// the ranges a library message names: [{name, lo, hi}] for the motion's number parameters; a range
// counts when the parameter is the last one named before it and "within" or "between" comes in
// between (so "is outside [0.05, 1.5]", the whole range, does not)
export function rangesInMessage(message, schema) {
  const names = schema.parameters.filter((p) => p.type === 'number' || p.type === 'integer').map((p) => p.name);
  const out = [];
  for (const clause of message.split(';')) {
    for (const m of clause.matchAll(BRACKET)) {
      const before = clause.slice(0, m.index);
      let best = null, at = -1;
      for (const n of names) {
        const i = lastWord(before, n);
        if (i > at) { at = i; best = n; }
      }
      if (!best || !/\b(within|between)\b/.test(before.slice(at))) continue;
      const lo = Number(m[1]), hi = Number(m[2]);
      if (Number.isFinite(lo) && Number.isFinite(hi) && lo <= hi) out.push({ name: best, lo, hi });
    }
  }
  return out;
}

// records the ranges of a message about `motion` for `body`; a refused step's message replaces
// what was known (it is the range with the step's other parameters as they are now). A probe's
// message counts only for the probed parameter (`only`; any other range it names is for the
// probe's value, not the step's), and narrows what the probe at the other end found
export function learnRanges(state, motion, message, body = state.body, only = null) {
  const schema = state.motions.find((m) => m.name === motion);
  if (!schema || !message) return;
  const intersect = only !== null;
  for (const { name, lo, hi } of rangesInMessage(message, schema)) {
    if (only !== null && name !== only) continue;
    const k = key(body, motion, name);
    const old = state.ranges.get(k);
    if (intersect && old && Math.max(old.lo, lo) <= Math.min(old.hi, hi)) {
      state.ranges.set(k, { lo: Math.max(old.lo, lo), hi: Math.min(old.hi, hi) });
    } else {
      state.ranges.set(k, { lo, hi });
    }
  }
}

// the slider's range: the whole range, narrowed to what the library says this body can do
export function sliderRange(state, motion, spec) {
  const r = state.ranges.get(key(state.body, motion, spec.name));
  if (!r) return { lo: spec.min, hi: spec.max, narrowed: false };
  const lo = Math.max(spec.min, r.lo), hi = Math.min(spec.max, r.hi);
  if (!(lo < hi)) return { lo: spec.min, hi: spec.max, narrowed: false };
  return { lo, hi, narrowed: lo > spec.min || hi < spec.max };
}

// the probes not yet sent for this body and the step's motion: [{request, done}]
export function probeRequests(state, step, schema) {
  if (!schema) return [];
  state.probed ||= new Set();
  const out = [];
  const body = state.body;
  for (const spec of schema.parameters) {
    if (spec.type !== 'number' || spec.unit !== 'm') continue;
    for (const end of ['min', 'max']) {
      const k = `${key(body, step.motion, spec.name)}|${end}`;
      if (state.probed.has(k)) continue;
      const parameters = { ...step.parameters, [spec.name]: spec[end] };
      // two steps hold every phase of a walk (the library's own range scans use two)
      if (schema.parameters.some((p) => p.name === 'steps')) parameters.steps = Math.min(Number(parameters.steps ?? 2), 2);
      out.push({
        request: { motion: step.motion, parameters, body, fps: state.fps },
        body,
        name: spec.name,
        done: () => state.probed.add(k),
      });
    }
  }
  return out;
}
