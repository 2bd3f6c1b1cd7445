// The page (the paper's Fig. 10): the 3D view in the centre, the parameter panel and the motion
// sequence on the right, playback below, the 2D views under it. Every view draws the frame of the
// one playback controller (playback.js). Changing a parameter regenerates the clip at once
// (POST /api/generate); the library's error message shows next to the field.
import { ApiError, getJson, postExport, postJson } from './api.js';
import { PlaybackController } from './playback.js';
import { Views2D } from './views2d.js';
import { learnRanges, probeRequests, sliderRange } from './ranges.js';

const $ = (id) => document.getElementById(id);

// the paper's Fig. 15 (examples/fig15.json), the starting sequence
const FIG15 = [
  { motion: 'stand-up', parameters: { chair_height: 0.45 } },
  { motion: 'walk', parameters: { steps: 4, step_length: 0.65 } },
  { motion: 'squat', parameters: { hip_height: 0.45 } },
  { motion: 'crouch-walk', parameters: { steps: 4, step_length: 0.4 } },
  { motion: 'rise', parameters: {} },
];

const state = {
  motions: [],          // the schema (GET /api/motions)
  steps: structuredClone(FIG15),
  selected: 0,
  body: 'adult-male',
  fps: 60,
  insertTransitions: true,
  scene: null,          // a loaded scene file (scene mode) or null
  clip: null,
  plan: null,
  error: null,          // the last ApiError (the first step left out, or the whole request's)
  stepErrors: new Map(), // step index -> the ApiError that left it out of the drawn clip
  drawnSteps: [],       // the indices of the steps in the drawn clip
  ranges: new Map(),    // "body|motion|parameter" -> {lo, hi}: what the library says this body can do
  probing: 0,           // range probes in flight
  timings: { firstPicture: null, lastPicture: null, lastRequest: null, presented: null },
  generation: 0,        // clips drawn so far
  answers: 0,           // answers received (clips and errors)
  inFlight: false,
  pending: false,
};

const controller = new PlaybackController(1, 60);
let view3d = null;
let views2d = null;

// for the browser tests: the state and the controller
window.imhap = {
  state, controller,
  get idle() { return !state.inFlight && !state.pending && state.probing === 0; },
  get frame() { return controller.currentFrame; },
  // the curves' numbers as drawn (angles.js), for the tests
  curves() {
    const c = views2d?.curves;
    if (!c) return null;
    const plain = (o) => Object.fromEntries(Object.entries(o).map(([k, v]) => [k, Array.from(v)]));
    return { angles: plain(c.angles), com: plain(c.com) };
  },
  get views2d() { return views2d; },
  get view3d() { return view3d; },
};

function schemaOf(name) {
  return state.motions.find((m) => m.name === name);
}

function setStatus(text, error = false) {
  $('status').textContent = text;
  $('status').classList.toggle('failed', error);
  $('status').title = text;
}

// --- requests --------------------------------------------------------------------------------
function generateRequest(included = state.steps.map((_, i) => i)) {
  return {
    sequence: included.map((i) => ({ motion: state.steps[i].motion, parameters: state.steps[i].parameters })),
    body: state.body,
    fps: state.fps,
    insert_transitions: state.insertTransitions,
  };
}

// the drawn result: without the steps the library refused
function exportRequest() {
  return state.scene ? { scene: state.scene } : generateRequest(state.stepErrors.size ? state.drawnSteps : undefined);
}

// regenerates now, or right after the request in flight (only the latest edit is sent). A step
// the library refuses is left out and marked, and the others are drawn without it, so that one
// bad step does not block adding, removing or editing the others.
async function regenerate(firstAnswer = null) {
  if (state.inFlight) {
    state.pending = true;
    return;
  }
  state.inFlight = true;
  const started = performance.now();
  state.timings.lastRequest = started;
  try {
    let clip = null;
    const stepErrors = new Map();
    let included = state.steps.map((_, i) => i);
    if (state.scene) {
      const answer = await postJson('/api/plan', state.scene);
      state.plan = answer.plan;
      state.scene = answer.scene;
      clip = answer.clip;
    } else {
      while (included.length) {
        try {
          // the first picture's request went out before the page was built
          clip = firstAnswer && included.length === state.steps.length ? await firstAnswer : await postJson('/api/generate', generateRequest(included));
          firstAnswer = null;
          break;
        } catch (e) {
          if (!(e instanceof ApiError) || e.step === null || e.step < 0 || e.step >= included.length) throw e;
          // the error's step in the request -> the step in the page
          const index = included[e.step];
          const where = /^sequence\[\d+\]/;
          e.field = e.field.replace(where, `sequence[${index}]`);
          e.message = e.message.replace(where, `sequence[${index}]`);
          e.step = index;
          stepErrors.set(index, e);
          learnRanges(state, state.steps[index].motion, e.message);
          included = included.filter((i) => i !== index);
        }
      }
    }
    state.stepErrors = stepErrors;
    state.error = stepErrors.size ? stepErrors.values().next().value : null;
    if (clip) {
      state.drawnSteps = included;
      showClip(clip);
    }
    const ms = Math.round(performance.now() - started);
    if (state.error) {
      const e = state.error;
      const left = stepErrors.size > 1 ? ` (and ${stepErrors.size - 1} more step${stepErrors.size > 2 ? 's' : ''})` : '';
      setStatus(`step ${e.step + 1} (${state.steps[e.step]?.motion ?? '?'}) left out${left}: ${e.message}`, true);
    } else {
      setStatus(`${clip.motions.length} motions, ${clip.frame_count} frames, ${clip.duration.toFixed(3)} s — ${ms} ms`);
    }
  } catch (e) {
    state.error = e instanceof ApiError ? e : new ApiError(0, { error: String(e) });
    state.stepErrors = new Map();
    setStatus(`error: ${state.error.message}`, true);
  } finally {
    state.answers += 1;
    state.inFlight = false;
    showErrors();
    if (state.pending) {
      state.pending = false;
      regenerate();
    } else {
      probe();
    }
  }
}

// asks the library what this body can do with the selected step's lengths (ranges.js): one
// small request per end of each length parameter, once per body and motion, after the picture
async function probe() {
  const step = state.steps[state.selected];
  if (state.scene || !step || state.probing) return;
  const schema = schemaOf(step.motion);
  const requests = probeRequests(state, step, schema);
  if (!requests.length) return;
  state.probing += 1;
  try {
    const answers = await Promise.all(requests.map((r) => postJson('/api/generate', r.request).then(() => null, (e) => e)));
    answers.forEach((e, i) => {
      const r = requests[i];
      r.done();
      if (e instanceof ApiError) learnRanges(state, step.motion, e.message, r.body, r.name);
    });
  } finally {
    state.probing -= 1;
  }
  updateSliderRanges();
  if (state.steps[state.selected] !== step) probe();
}

// every view takes the new clip, then draws the controller's frame once
function showClip(clip) {
  const first = state.clip === null;
  state.clip = clip;
  state.generation += 1;
  state.updating = true;
  controller.setClip(clip.frame_count, clip.fps);
  state.updating = false;
  $('frame-slider').max = String(clip.frame_count - 1);
  view3d.setScene(state.scene);
  views2d.setScene(state.scene);
  view3d.setClip(clip, { reframe: first || state.reframeNext });
  state.reframeNext = false;
  views2d.setClip(clip);
  // when the picture is on the screen: two animation frames later (the frame that drew it has
  // been presented), for the timing tests
  const now = performance.now(), generation = state.generation;
  state.timings.lastPicture = now;
  if (generation === 1) performance.mark('imhap:first-drawn');
  requestAnimationFrame(() => requestAnimationFrame(() => {
    const t = performance.now();
    if (state.timings.firstPicture === null) state.timings.firstPicture = t;
    state.timings.presented = { generation, at: t };
  }));
  $('notes').textContent = clip.motions.flatMap((m) => m.notes.map((n) => `${m.name}: ${n}`)).join('\n');
  renderSequence();
  drawFrame();
}

// --- errors next to their fields ------------------------------------------------------------------
// the selected step's error under its field (or under the sequence when it names no field of
// the panel); a request-wide error (body, fps, a scene) under the sequence
function showErrors() {
  document.querySelectorAll('.field').forEach((f) => {
    f.classList.remove('invalid');
    f.querySelector('.error').textContent = '';
  });
  $('sequence-error').textContent = '';
  const e = state.scene || state.stepErrors.size === 0 ? state.error : state.stepErrors.get(state.selected);
  if (e) {
    // "sequence[2].parameters.hip_height" -> step 2, parameter hip_height
    const m = /^(?:sequence\[(\d+)\]\.)?parameters\.(.+)$/.exec(e.field);
    const field = m ? document.querySelector(`.field[data-name="${CSS.escape(m[2])}"]`) : null;
    const step = m && m[1] !== undefined ? Number(m[1]) : e.step;
    if (field && (step === null || step === state.selected)) {
      field.classList.add('invalid');
      field.querySelector('.error').textContent = e.message;
    } else {
      $('sequence-error').textContent = e.message;
    }
  } else if (state.error && state.error.step !== null && state.stepErrors.size) {
    $('sequence-error').textContent = `step ${state.error.step + 1} is left out: ${state.error.message}`;
  }
  renderSequence();
}

// --- the parameter panel ----------------------------------------------------------------------
function stepOf(spec, min, max) {
  if (spec.type === 'integer') return 1;
  const span = max - min;
  const raw = span / 200;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw) || raw;
}

function renderParameters() {
  const box = $('param-fields');
  box.textContent = '';
  const step = state.steps[state.selected];
  if (state.scene) {
    $('param-motion').textContent = '(planned from the scene)';
    const p = document.createElement('p');
    p.className = 'muted';
    p.textContent = 'The planner chose these motions and their parameters. Press "edit as sequence" to change them.';
    const b = document.createElement('button');
    b.type = 'button';
    b.id = 'edit-as-sequence';
    b.textContent = 'edit as sequence';
    b.onclick = () => {
      state.steps = (state.plan?.motions || []).map((m) => ({
        motion: m.motion,
        parameters: Object.fromEntries((m.parameters || []).map((q) => [q.name, q.choice || q.value])),
      }));
      state.scene = null;
      state.plan = null;
      state.selected = 0;
      $('save-scene').disabled = true;
      $('scene-info').textContent = '';
      renderAll();
      regenerate();
    };
    box.append(p, b);
    return;
  }
  if (!step) {
    $('param-motion').textContent = '';
    return;
  }
  const schema = schemaOf(step.motion);
  $('param-motion').textContent = `— ${step.motion} (step ${state.selected + 1})`;
  if (!schema) return;
  for (const spec of schema.parameters) {
    const field = document.createElement('div');
    field.className = 'field';
    field.dataset.name = spec.name;
    field.title = spec.description;
    const label = document.createElement('label');
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = spec.unit ? `${spec.name} (${spec.unit})` : spec.name;
    const range = document.createElement('span');
    range.className = 'range';
    range.textContent = spec.type === 'choice' ? spec.choices.join(' | ') : spec.type === 'boolean' ? 'on/off' : `[${spec.min}, ${spec.max}]`;
    label.append(name, range);
    const controls = document.createElement('div');
    controls.className = 'controls';
    const current = step.parameters[spec.name] ?? spec.default;
    const set = (value) => {
      step.parameters[spec.name] = value;
      regenerate();
    };
    if (spec.type === 'choice') {
      const select = document.createElement('select');
      select.name = spec.name;
      for (const c of spec.choices) select.add(new Option(c, c, false, c === current));
      select.onchange = () => set(select.value);
      controls.append(select);
    } else if (spec.type === 'boolean') {
      const box2 = document.createElement('input');
      box2.type = 'checkbox';
      box2.name = spec.name;
      box2.checked = Boolean(current);
      box2.onchange = () => set(box2.checked);
      controls.append(box2);
    } else {
      const slider = document.createElement('input');
      slider.type = 'range';
      setSliderRange(slider, range, step.motion, spec);
      // a null default is "auto: from the body": the slider rests mid-range, the box shows auto
      const auto = current === null || current === undefined;
      slider.value = String(auto ? (Number(slider.min) + Number(slider.max)) / 2 : current);
      slider.name = spec.name;
      slider.setAttribute('aria-label', `${spec.name} slider`);
      const number = document.createElement('input');
      number.type = 'number';
      number.step = 'any';
      number.value = auto ? '' : String(current);
      if (spec.default === null) number.placeholder = 'auto';
      number.name = spec.name;
      number.setAttribute('aria-label', spec.name);
      const unit = document.createElement('span');
      unit.className = 'muted';
      unit.textContent = spec.unit;
      slider.oninput = () => {
        number.value = slider.value;
        set(Number(slider.value));
      };
      // typed values go to the server as typed, so that the library judges them
      number.onchange = () => {
        const text = number.value.trim();
        if (text === '' && spec.default === null) {
          delete step.parameters[spec.name];
          regenerate();
          return;
        }
        if (text === '') return;
        const v = Number(text);
        if (Number.isFinite(v)) slider.value = String(v);
        set(Number.isFinite(v) ? v : text);
      };
      controls.append(slider, number, unit);
    }
    const error = document.createElement('div');
    error.className = 'error';
    error.setAttribute('role', 'alert');
    field.append(label, controls, error);
    box.append(field);
  }
}

// the slider spans what the library says this body can do (ranges.js); the label says so
function setSliderRange(slider, label, motion, spec) {
  const r = sliderRange(state, motion, spec);
  slider.min = String(r.lo);
  slider.max = String(r.hi);
  slider.step = String(stepOf(spec, r.lo, r.hi));
  label.textContent = r.narrowed ? `${state.body}: [${r.lo}, ${r.hi}] of [${spec.min}, ${spec.max}]` : `[${spec.min}, ${spec.max}]`;
  label.title = r.narrowed ? `what the library says works for ${state.body} (the slider's range); the number field takes the whole range` : '';
  slider.closest?.('.field')?.classList.toggle('narrowed', r.narrowed);
}

function updateSliderRanges() {
  const step = state.steps[state.selected];
  const schema = step && !state.scene ? schemaOf(step.motion) : null;
  if (!schema) return;
  for (const spec of schema.parameters) {
    if (spec.type !== 'number' && spec.type !== 'integer') continue;
    const field = document.querySelector(`.field[data-name="${CSS.escape(spec.name)}"]`);
    const slider = field?.querySelector('input[type=range]');
    if (!slider) continue;
    const value = step.parameters[spec.name] ?? spec.default;
    setSliderRange(slider, field.querySelector('.range'), step.motion, spec);
    slider.value = String(value === null || value === undefined ? (Number(slider.min) + Number(slider.max)) / 2 : value);
  }
}

// --- the sequence panel -----------------------------------------------------------------------
function renderSequence() {
  const list = $('sequence-list');
  list.textContent = '';
  if (state.scene) {
    for (const m of state.plan?.motions || []) {
      const li = document.createElement('li');
      li.className = 'inserted';
      li.textContent = m.motion;
      li.title = m.reason || '';
      list.append(li);
    }
    return;
  }
  // the clip's motions beyond the steps are inserted transitions; show them in place
  const inserted = new Map();
  const drawn = state.drawnSteps.filter((i) => i < state.steps.length);
  if (state.clip && state.clip.motions.length > drawn.length) {
    let s = 0;
    for (const m of state.clip.motions) {
      if (s < drawn.length && m.name === state.steps[drawn[s]].motion) s += 1;
      else if (s < drawn.length) inserted.set(drawn[s], [...(inserted.get(drawn[s]) || []), m.name]);
    }
  }
  state.steps.forEach((step, i) => {
    for (const name of inserted.get(i) || []) {
      const li = document.createElement('li');
      li.className = 'inserted';
      li.textContent = `${name} (inserted)`;
      list.append(li);
    }
    const li = document.createElement('li');
    li.dataset.index = String(i);
    li.className = i === state.selected ? 'selected' : '';
    const label = document.createElement('span');
    label.className = 'step-motion';
    label.textContent = step.motion;
    const set = Object.keys(step.parameters);
    const detail = document.createElement('span');
    detail.className = 'muted';
    detail.textContent = set.length ? `  ${set.map((k) => `${k}=${step.parameters[k]}`).join(' ')}` : '';
    const buttons = document.createElement('span');
    buttons.className = 'step-buttons';
    const mk = (text, title, fn) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = text;
      b.title = title;
      b.onclick = (ev) => { ev.stopPropagation(); fn(); };
      return b;
    };
    buttons.append(
      mk('↑', 'move up', () => moveStep(i, -1)),
      mk('↓', 'move down', () => moveStep(i, 1)),
      mk('✕', 'remove', () => removeStep(i)),
    );
    li.append(label, detail, buttons);
    const failed = state.stepErrors.get(i);
    if (failed) {
      li.classList.add('failed');
      const err = document.createElement('span');
      err.className = 'step-error';
      err.textContent = `left out: ${failed.message}`;
      li.append(err);
    }
    li.onclick = () => {
      state.selected = i;
      renderParameters();
      showErrors();
      probe();
    };
    list.append(li);
  });
}

function moveStep(i, d) {
  const j = i + d;
  if (j < 0 || j >= state.steps.length) return;
  stepsChanged();
  [state.steps[i], state.steps[j]] = [state.steps[j], state.steps[i]];
  state.selected = j;
  renderAll();
  regenerate();
}

function removeStep(i) {
  if (state.steps.length <= 1) return;
  stepsChanged();
  state.steps.splice(i, 1);
  state.selected = Math.min(state.selected, state.steps.length - 1);
  renderAll();
  regenerate();
}

function addStep(motion) {
  stepsChanged();
  state.steps.push({ motion, parameters: {} });
  state.selected = state.steps.length - 1;
  state.reframeNext = true;
  renderAll();
  regenerate();
}

// the steps changed place: the marks of the last answer no longer fit them; the next answer
// brings its own
function stepsChanged() {
  state.stepErrors = new Map();
  state.drawnSteps = [];
  if (state.error && state.error.step !== null) state.error = null;
}

function renderAll() {
  renderParameters();
  renderSequence();
}

// --- files --------------------------------------------------------------------------------------
function download(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// a sequence file (docs/sequences.md): {body, fps, insert_transitions, sequence: [{motion, ...}]}
function sequenceFile() {
  return {
    body: state.body,
    fps: state.fps,
    insert_transitions: state.insertTransitions,
    sequence: state.steps.map((s) => ({ motion: s.motion, ...s.parameters })),
  };
}

function loadFile(text, name) {
  let data;
  try {
    data = JSON.parse(text);
  } catch (e) {
    $('sequence-error').textContent = `${name}: not JSON (${e.message})`;
    return;
  }
  if (Array.isArray(data.sequence)) {
    state.scene = null;
    state.plan = null;
    state.steps = data.sequence.map((s) => {
      const { motion, ...parameters } = s;
      return { motion, parameters };
    });
    if (typeof data.body === 'string') state.body = data.body;
    if (typeof data.fps === 'number') state.fps = data.fps;
    state.insertTransitions = Boolean(data.insert_transitions) || state.insertTransitions;
    $('scene-info').textContent = `sequence ${name}`;
    $('save-scene').disabled = true;
  } else if (data.goal || data.obstacles || data.start) {
    state.scene = data;
    $('scene-info').textContent = `scene ${name}: planned by the server`;
    $('save-scene').disabled = false;
  } else {
    $('sequence-error').textContent = `${name}: neither a sequence file (a "sequence" list) nor a scene file (a "goal")`;
    return;
  }
  state.selected = 0;
  state.reframeNext = true;
  stepsChanged();
  syncInputs();
  renderAll();
  regenerate();
}

function syncInputs() {
  $('body').value = state.body;
  $('fps').value = String(state.fps);
  $('insert-transitions').checked = state.insertTransitions;
}

// --- playback -----------------------------------------------------------------------------------
function drawFrame() {
  if (state.updating || !state.clip) return;
  const f = controller.currentFrame;
  view3d.setFrame(f);
  views2d.setFrame(f);
  $('frame-slider').value = String(f);
  $('frame-label').textContent = `frame ${f} / ${controller.frames - 1}`;
  $('time-label').textContent = `${controller.time.toFixed(3)} s`;
  $('play').textContent = controller.playing ? '❚❚ pause' : '▶ play';
}

let lastTick = null;
function tick(now) {
  if (lastTick !== null && controller.playing) controller.advance(Math.max(0, (now - lastTick) / 1000));
  lastTick = now;
  requestAnimationFrame(tick);
}

function wire() {
  controller.subscribe(() => drawFrame());
  $('play').onclick = () => controller.toggle();
  $('step-back').onclick = () => controller.step(-1);
  $('step-forward').onclick = () => controller.step(1);
  $('frame-slider').oninput = () => controller.seek(Number($('frame-slider').value));
  $('speed').onchange = () => controller.setSpeed(Number($('speed').value));
  $('loop').onchange = () => controller.setLoop($('loop').checked);
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === ' ') { controller.toggle(); e.preventDefault(); }
    if (e.key === 'ArrowRight') controller.step(1);
    if (e.key === 'ArrowLeft') controller.step(-1);
  });
  $('show-com').onchange = $('show-contacts').onchange = () => view3d.setOverlays($('show-com').checked, $('show-contacts').checked);
  $('reframe').onclick = () => { view3d.reframe(); view3d.render(); };
  $('add-step').onclick = () => addStep($('add-motion').value);
  $('body').onchange = () => { state.body = $('body').value; renderParameters(); regenerate(); };
  $('fps').onchange = () => { state.fps = Number($('fps').value); regenerate(); };
  $('insert-transitions').onchange = () => { state.insertTransitions = $('insert-transitions').checked; regenerate(); };
  $('load-file').onchange = async () => {
    const file = $('load-file').files[0];
    if (file) loadFile(await file.text(), file.name);
    $('load-file').value = '';
  };
  $('save-sequence').onclick = () => download(new Blob([JSON.stringify(sequenceFile(), null, 2)], { type: 'application/json' }), 'sequence.json');
  $('save-scene').onclick = () => state.scene && download(new Blob([JSON.stringify(state.scene, null, 2)], { type: 'application/json' }), 'scene.json');
  document.querySelectorAll('#downloads button[data-format]').forEach((b) => {
    b.onclick = async () => {
      try {
        const { blob, name } = await postExport(b.dataset.format, exportRequest());
        download(blob, name);
      } catch (e) {
        $('sequence-error').textContent = e.message;
      }
    };
  });
  window.imhap.loadFile = loadFile;
  window.imhap.addStep = addStep;
  window.imhap.exportRequest = exportRequest;
}

// the first picture: the schema, the presets and the Fig. 15 clip are asked for at once, while
// three.js (the 3D view's module, loaded on its own) is still arriving
async function main() {
  const first = postJson('/api/generate', generateRequest());
  first.then(() => performance.mark('imhap:first-answer'), () => {});  // errors are handled below
  // the 3D view (three.js) is made, and its shaders compiled, as soon as its module is in
  const view3dMade = import('./view3d.js').then(({ View3D }) => {
    performance.mark('imhap:three-loaded');
    view3d = new View3D($('view3d'));
    performance.mark('imhap:view3d-made');
  });
  views2d = new Views2D({ side: $('side-view'), top: $('top-view'), angles: $('angle-curves'), com: $('com-curves') });
  const [motions, bodies] = await Promise.all([getJson('/api/motions'), getJson('/api/bodies')]);
  state.motions = motions;
  for (const m of motions) $('add-motion').add(new Option(m.name, m.name));
  for (const b of bodies) $('body').add(new Option(`${b.name} (${b.stature} m)`, b.name));
  syncInputs();
  renderAll();
  await view3dMade;
  wire();
  await regenerate(first);
  requestAnimationFrame(tick);
  window.imhap.ready = true;
}

main().catch((e) => {
  setStatus(`failed to start: ${e.message}`);
  console.error(e);
});
