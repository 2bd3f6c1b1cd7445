// End-to-end tests of the page in real headless Chromium (Debian's chromium, driven by
// playwright-core). Starts the server, loads the page and checks what a user sees and does.
//   node web/tests/e2e.mjs --server BIN [--server-arg ARG ...] [--web-dir DIR] [--chromium PATH] [--artifacts DIR]
//                          [--imhap BIN (for `imhap render`; default the server)] [--accept-encoding VALUE]
//                          [--budget-scale N (the timing budgets times N)]
// BIN is a program that serves the web app on a free port and prints "... http://HOST:PORT/"
// (tests/view/serve_host, or `imhap serve --port 0`). Prints "e2e: N passed, M failed".
import { spawn, spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { decodePng, differingPixels, nonBackgroundPixels } from './png.mjs';
import { largestDifferences, referenceCurves } from './curves_ref.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const args = { server: null, imhap: null, serverArgs: [], webDir: resolve(here, '..'), chromium: '/usr/bin/chromium', artifacts: resolve('web-e2e') };
for (let i = 2; i < process.argv.length; i += 1) {
  const a = process.argv[i], v = process.argv[i + 1];
  if (a === '--server') { args.server = v; i += 1; }
  else if (a === '--server-arg') { args.serverArgs.push(v); i += 1; }
  else if (a === '--imhap') { args.imhap = v; i += 1; }
  else if (a === '--accept-encoding') { args.acceptEncoding = v; i += 1; }
  else if (a === '--budget-scale') { args.budgetScale = Number(v); i += 1; }
  else if (a === '--web-dir') { args.webDir = v; i += 1; }
  else if (a === '--chromium') { args.chromium = v; i += 1; }
  else if (a === '--artifacts') { args.artifacts = v; i += 1; }
  else { console.error(`e2e: unknown argument ${a}`); process.exit(2); }
}
if (!args.server) { console.error('e2e: --server BIN is required'); process.exit(2); }
args.imhap ||= args.server;  // `imhap render`, for the pictures the page's views are compared with
mkdirSync(args.artifacts, { recursive: true });
const sourceDir = resolve(args.webDir, '..');

function startServer() {
  return new Promise((resolveUrl, reject) => {
    const serverArgs = args.serverArgs.length ? args.serverArgs : ['--port', '0', '--web-dir', args.webDir];
    const child = spawn(args.server, serverArgs, { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server printed no URL: ${out}`)), 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /(http:\/\/[^\s]+\/)/.exec(out);
      if (m) { clearTimeout(timer); resolveUrl({ child, url: m[1] }); }
    });
    child.on('exit', (code) => reject(new Error(`server exited (${code}): ${out}`)));
  });
}

const results = [];
const JSON_POST = { 'Content-Type': 'application/json' };  // the server serves JSON posts only
// the judged budgets (issue 12): first picture, a parameter change to a new 3D picture, the
// office plan; measured in the page (performance.now(): from the navigation's start, and from the
// change to the drawn picture)
// (--budget-scale N multiplies them: a sanitizer build's server is slower)
const scale = Number.isFinite(args.budgetScale) && args.budgetScale > 0 ? args.budgetScale : 1;
const BUDGET = { firstPicture: 1500 * scale, parameterChange: 150 * scale, officePlan: 300 * scale };
const timings = {};
const median = (v) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
async function check(name, fn) {
  const started = Date.now();
  try {
    await fn();
    results.push({ name, ok: true });
    console.log(`PASS ${name} (${Date.now() - started} ms)`);
  } catch (e) {
    results.push({ name, ok: false, error: e });
    console.log(`FAIL ${name}: ${e && e.stack ? e.stack : e}`);
  }
}
function assert(cond, message) {
  if (!cond) throw new Error(message);
}

const { child, url } = await startServer();
let browser;
try {
  browser = await chromium.launch({
    executablePath: args.chromium,
    headless: true,
    args: ['--no-sandbox', '--use-gl=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    // playwright gives the browser a fresh empty profile (--user-data-dir) of its own

  });
  // --accept-encoding (off by default, for trying the page against a server that compresses
  // slowly): the Accept-Encoding the browser sends
  const context = await browser.newContext({ viewport: { width: 1400, height: 1100 }, acceptDownloads: true,
    ...(args.acceptEncoding ? { extraHTTPHeaders: { 'Accept-Encoding': args.acceptEncoding } } : {}) });
  const page = await context.newPage();
  const consoleErrors = [];
  const outside = [];
  // Chromium logs every failed fetch as a console error. Expected 4xx answers: those to the
  // invalid values the tests type (`provoked`) and to the page's range probes (single-motion
  // requests, ranges.js: a value at the end of a length's whole range that this body cannot do);
  // any other is an error
  let provoked = false;
  let expected4xx = 0, api4xxLogged = 0;
  page.on('response', (r) => {
    if (!r.url().startsWith(`${url}api/`) || r.status() < 400 || r.status() >= 500) return;
    let probe = false;
    try { probe = !('sequence' in JSON.parse(r.request().postData() || '{}')); } catch { probe = false; }
    if (provoked || probe) expected4xx += 1;
  });
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (m.location().url.startsWith(`${url}api/`) && /status of 4\d\d/.test(m.text())) api4xxLogged += 1;
    else consoleErrors.push(`${m.text()} (${m.location().url})`);
  });
  const unexpectedErrors = () => [...consoleErrors, ...(api4xxLogged > expected4xx ? [`${api4xxLogged - expected4xx} unexpected 4xx API answers`] : [])];
  page.on('pageerror', (e) => consoleErrors.push(`pageerror: ${e.message}`));
  page.on('request', (r) => { if (!r.url().startsWith(url) && !r.url().startsWith('data:') && !r.url().startsWith('blob:')) outside.push(r.url()); });

  const idle = () => page.waitForFunction(() => window.imhap && window.imhap.ready && window.imhap.idle, null, { timeout: 30000 });
  const generation = () => page.evaluate(() => window.imhap.state.answers);
  const afterChange = async (before) => {
    await page.waitForFunction((g) => window.imhap.state.answers > g, before, { timeout: 30000 });
    await idle();
  };
  const shot3d = async (name) => {
    const png = await page.locator('#view3d').screenshot({ path: join(args.artifacts, `${name}.png`) });
    return decodePng(png);
  };
  const canvasData = (id) => page.evaluate((i) => document.getElementById(i).toDataURL(), id);
  const setRange = (selector, value) => page.locator(selector).evaluate((el, v) => {
    el.value = String(v);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, value);

  await check('the page loads with no console errors', async () => {
    await page.goto(url);
    await idle();
    await page.waitForFunction(() => window.imhap.state.timings.firstPicture !== null);
    timings.firstPicture = await page.evaluate(() => window.imhap.state.timings.firstPicture);
    await page.screenshot({ path: join(args.artifacts, 'page-loaded.png'), fullPage: true });
    const motions = await page.locator('#add-motion option').count();
    const api = await (await fetch(`${url}api/motions`)).json();
    assert(motions === api.length, `the motion list has ${motions} entries, the API ${api.length}`);
    const clip = await page.evaluate(() => ({ frames: window.imhap.state.clip.frame_count, motions: window.imhap.state.clip.motions.length }));
    assert(clip.frames > 1 && clip.motions === 5, `the Fig. 15 clip: ${JSON.stringify(clip)}`);
    assert(unexpectedErrors().length === 0, `console errors: ${unexpectedErrors().join(' | ')}`);
    assert(outside.length === 0, `requests outside the server: ${outside.join(', ')}`);
  });

  await check('the parameter panel comes from the schema, with units and ranges', async () => {
    const api = await (await fetch(`${url}api/motions`)).json();
    const standUp = api.find((m) => m.name === 'stand-up');
    const names = await page.locator('#param-fields .field').evaluateAll((els) => els.map((e) => e.dataset.name));
    assert(JSON.stringify(names) === JSON.stringify(standUp.parameters.map((p) => p.name)), `fields ${names}`);
    const spec = standUp.parameters.find((p) => p.name === 'chair_height');
    const slider = page.locator('.field[data-name="chair_height"] input[type=range]');
    const lo = Number(await slider.getAttribute('min')), hi = Number(await slider.getAttribute('max'));
    assert(lo >= spec.min && hi <= spec.max && lo < hi, `slider range [${lo}, ${hi}] is not within the whole range [${spec.min}, ${spec.max}]`);
    const label = await page.locator('.field[data-name="chair_height"] label').innerText();
    assert(label.includes(`(${spec.unit})`) && label.includes(String(spec.max)), `label ${label}`);
  });

  let first3d;
  await check('the 3D canvas is not blank', async () => {
    first3d = await shot3d('view3d-initial');
    const { count, total } = nonBackgroundPixels(first3d);
    assert(count > total * 0.02, `only ${count} of ${total} pixels differ from the background`);
    // the figure itself: hide it and the picture changes
    await page.evaluate(() => { document.querySelector('#show-com').click(); });
    const noCom = await shot3d('view3d-no-com');
    assert(differingPixels(first3d, noCom) > 20, 'the CoM overlay toggles');
    await page.evaluate(() => { document.querySelector('#show-com').click(); });
  });

  await check('moving a slider regenerates: the figure and the curves change', async () => {
    await page.evaluate(() => window.imhap.controller.seek(0));
    const before3d = await shot3d('slider-before');
    const beforeCurves = await canvasData('angle-curves');
    const beforeSide = await canvasData('side-view');
    const beforeValue = await page.evaluate(() => window.imhap.state.steps[0].parameters.chair_height);
    const g = await generation();
    const box = await page.locator('.field[data-name="chair_height"] input[type=range]').boundingBox();
    await page.mouse.click(box.x + box.width * 0.3, box.y + box.height / 2);  // another chair height
    await afterChange(g);
    const after = await page.evaluate(() => ({ v: window.imhap.state.steps[0].parameters.chair_height, error: window.imhap.state.error && window.imhap.state.error.message,
      recorded: window.imhap.state.clip.motions[0].parameters.find((p) => p.name === 'chair_height').value }));
    assert(!after.error, `error: ${after.error}`);
    assert(after.v !== beforeValue && Math.abs(after.recorded - after.v) < 1e-9, `chair_height ${beforeValue} -> ${after.v} (clip says ${after.recorded})`);
    const number = await page.locator('.field[data-name="chair_height"] input[type=number]').inputValue();
    assert(Number(number) === after.v, `the number field shows ${number}`);
    const after3d = await shot3d('slider-after');
    const changed = differingPixels(before3d, after3d);
    assert(changed > 100, `the 3D view changed in only ${changed} pixels`);
    assert((await canvasData('angle-curves')) !== beforeCurves, 'the joint-angle curves did not change');
    assert((await canvasData('side-view')) !== beforeSide, 'the side view did not change');
  });


  await check(`the first picture comes in under ${BUDGET.firstPicture} ms (median of 3 loads, each with an empty cache)`, async () => {
    const loads = [timings.firstPicture];
    for (let i = 0; i < 2; i += 1) {
      const fresh = await browser.newContext({ viewport: { width: 1400, height: 1100 },
        ...(args.acceptEncoding ? { extraHTTPHeaders: { 'Accept-Encoding': args.acceptEncoding } } : {}) });
      const p = await fresh.newPage();
      await p.goto(url);
      await p.waitForFunction(() => window.imhap && window.imhap.state.timings.firstPicture !== null, null, { timeout: 30000 });
      loads.push(await p.evaluate(() => window.imhap.state.timings.firstPicture));
      await fresh.close();
    }
    timings.firstPictures = loads;
    assert(loads.every(Number.isFinite), `no first picture time: ${loads}`);
    console.log(`  first picture ${loads.map((t) => t.toFixed(0)).join(', ')} ms after the navigation started (median ${median(loads).toFixed(0)})`);
    assert(median(loads) < BUDGET.firstPicture, `first picture after ${median(loads).toFixed(0)} ms`);
  });

  await check(`a parameter change draws a new 3D picture in under ${BUDGET.parameterChange} ms (median of 7)`, async () => {
    await page.locator('#sequence-list li[data-index]').first().click();
    await idle();
    const spent = [];
    for (let i = 0; i < 7; i += 1) {
      const before = await page.evaluate(() => window.imhap.state.generation);
      const value = i % 2 ? 0.45 : 0.47;
      await page.locator('.field[data-name="chair_height"] input[type=range]').evaluate((el, v) => {
        el.value = String(v);
        window.__changedAt = performance.now();
        el.dispatchEvent(new Event('input', { bubbles: true }));
      }, value);
      await page.waitForFunction((g) => window.imhap.state.generation > g && window.imhap.idle &&
        window.imhap.state.timings.presented?.generation === window.imhap.state.generation, before, { timeout: 30000 });
      const r = await page.evaluate(() => ({ ms: window.imhap.state.timings.presented.at - window.__changedAt, error: window.imhap.state.error?.message,
        value: window.imhap.state.clip.motions[0].parameters.find((p) => p.name === 'chair_height').value }));
      assert(!r.error && Math.abs(r.value - value) < 1e-9, `change ${i}: ${JSON.stringify(r)}`);
      spent.push(r.ms);
    }
    timings.parameterChange = spent;
    console.log(`  parameter change to picture: ${spent.map((t) => t.toFixed(0)).join(', ')} ms (median ${median(spent).toFixed(0)})`);
    assert(median(spent) < BUDGET.parameterChange, `median ${median(spent).toFixed(0)} ms`);
  });

  await check('play, pause, step and jump land on the requested frame', async () => {
    const frames = await page.evaluate(() => window.imhap.controller.frames);
    await page.evaluate(() => window.imhap.controller.seek(0));
    await page.click('#play');
    await page.waitForFunction(() => window.imhap.controller.currentFrame > 20, null, { timeout: 10000 });
    await page.click('#play');  // pause
    const paused = await page.evaluate(() => ({ playing: window.imhap.controller.playing, frame: window.imhap.controller.currentFrame }));
    assert(!paused.playing && paused.frame > 20, `after pause: ${JSON.stringify(paused)}`);
    await page.waitForTimeout(300);
    assert((await page.evaluate(() => window.imhap.controller.currentFrame)) === paused.frame, 'the frame moved while paused');
    const target = Math.floor(frames * 0.6);
    await setRange('#frame-slider', target);
    assert((await page.evaluate(() => window.imhap.frame)) === target, 'the jump did not land');
    assert((await page.locator('#frame-label').innerText()) === `frame ${target} / ${frames - 1}`, 'the frame label');
    await page.click('#step-forward');
    await page.click('#step-forward');
    await page.click('#step-back');
    const stepped = await page.evaluate(() => window.imhap.frame);
    assert(stepped === target + 1, `stepped to ${stepped}, expected ${target + 1}`);
    assert((await page.locator('#frame-slider').inputValue()) === String(target + 1), 'the frame slider follows');
    await page.selectOption('#speed', '2');
    assert((await page.evaluate(() => window.imhap.controller.speed)) === 2, 'speed');
    await page.screenshot({ path: join(args.artifacts, 'playback-jumped.png'), fullPage: true });
  });

  await check('the sequence panel adds a crouch-walk and the top view shows it', async () => {
    const pathLength = () => page.evaluate(() => {
      const c = window.imhap.state.clip, j = c.frames.joints, n = c.skeleton.joints.length;
      let len = 0;
      for (let f = 1; f < c.frame_count; f += 1) len += Math.hypot(j[f * n * 3] - j[(f - 1) * n * 3], j[f * n * 3 + 2] - j[(f - 1) * n * 3 + 2]);
      return len;
    });
    const beforeLen = await pathLength();
    const beforeTop = await canvasData('top-view');
    const beforeItems = await page.locator('#sequence-list li[data-index]').count();
    const g = await generation();
    await page.selectOption('#add-motion', 'crouch-walk');
    await page.click('#add-step');
    await afterChange(g);
    const items = await page.locator('#sequence-list li[data-index]').count();
    assert(items === beforeItems + 1, `${items} steps`);
    const last = await page.locator('#sequence-list li[data-index] .step-motion').last().innerText();
    assert(last === 'crouch-walk', `last step ${last}`);
    const motions = await page.evaluate(() => window.imhap.state.clip.motions.map((m) => m.name));
    assert(motions[motions.length - 1] === 'crouch-walk', `clip motions ${motions}`);
    const afterLen = await pathLength();
    assert(afterLen > beforeLen + 0.3, `the hips' path ${beforeLen.toFixed(3)} -> ${afterLen.toFixed(3)} m`);
    assert((await canvasData('top-view')) !== beforeTop, 'the top view did not change');
    await page.locator('#top-view').screenshot({ path: join(args.artifacts, 'top-view-crouch-walk.png') });
    // reorder and remove work too
    const g2 = await generation();
    await page.locator('#sequence-list li[data-index]').last().locator('button[title="remove"]').click();
    await afterChange(g2);
    assert((await page.locator('#sequence-list li[data-index]').count()) === beforeItems, 'remove');
  });

  await check('an invalid value shows the library error next to the field', async () => {
    await page.locator('#sequence-list li[data-index]').first().click();
    const request = await page.evaluate(() => {
      const steps = structuredClone(window.imhap.state.steps);
      steps[0].parameters.chair_height = 5;
      return { sequence: steps, body: window.imhap.state.body, fps: window.imhap.state.fps, insert_transitions: true };
    });
    const expected = await (await fetch(`${url}api/generate`, { method: 'POST', headers: JSON_POST, body: JSON.stringify(request) })).json();
    const number = page.locator('.field[data-name="chair_height"] input[type=number]');
    provoked = true;
    await number.fill('5');
    await number.press('Enter');
    await page.waitForFunction(() => window.imhap.state.error, null, { timeout: 10000 });
    await idle();
    const text = await page.locator('.field[data-name="chair_height"] .error').innerText();
    assert(text === expected.error && text.includes('chair_height'), `shown "${text}", the API says "${expected.error}"`);
    assert(await page.locator('.field[data-name="chair_height"]').evaluate((e) => e.classList.contains('invalid')), 'the field is marked');
    await page.screenshot({ path: join(args.artifacts, 'invalid-value.png'), fullPage: true });
    await number.fill('0.45');
    await number.press('Enter');
    await page.waitForFunction(() => !window.imhap.state.error, null, { timeout: 10000 });
    assert((await page.locator('.field[data-name="chair_height"] .error').innerText()) === '', 'the error is cleared');
  });

  await check('downloads BVH, glTF and JSON', async () => {
    for (const [format, test] of [['bvh', (b) => b.toString('latin1', 0, 9) === 'HIERARCHY'], ['glb', (b) => b.toString('latin1', 0, 4) === 'glTF'],
      ['json', (b) => Array.isArray(JSON.parse(b.toString('utf8')).frames)]]) {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click(`#downloads button[data-format="${format}"]`)]);
      const file = join(args.artifacts, download.suggestedFilename());
      await download.saveAs(file);
      assert(test(readFileSync(file)), `${format}: ${download.suggestedFilename()} is not a ${format} file`);
    }
  });


  // --- the views and the curves against `imhap render` (the same clip: the page's export) ----------
  const render = (clipFile, out, ...opts) => {
    const r = spawnSync(args.imhap, ['render', clipFile, '-o', out, ...opts], { encoding: 'utf8', timeout: 60000 });
    assert(r.status === 0, `imhap render ${opts.join(' ')}: exit ${r.status}: ${r.stderr}`);
    return decodePng(readFileSync(out));
  };
  // the mean pixel of the pixels within `tol` of a colour
  const centroid = (img, [R, G, B], tol) => {
    let x = 0, y = 0, n = 0;
    const p = img.pixels;
    for (let i = 0; i < p.length; i += 4) {
      if (Math.abs(p[i] - R) <= tol && Math.abs(p[i + 1] - G) <= tol && Math.abs(p[i + 2] - B) <= tol) {
        const k = i / 4;
        x += k % img.width; y += Math.floor(k / img.width); n += 1;
      }
    }
    return { x: x / n, y: y / n, n };
  };
  const canvasPng = async (id) => decodePng(Buffer.from((await canvasData(id)).split(',')[1], 'base64'));
  const exportClip = async (name) => {
    const request = await page.evaluate(() => window.imhap.exportRequest());
    const answer = await fetch(`${url}api/export?format=json`, { method: 'POST', headers: JSON_POST, body: JSON.stringify(request) });
    assert(answer.ok, `export: ${answer.status}`);
    const file = join(args.artifacts, name);
    writeFileSync(file, Buffer.from(await answer.arrayBuffer()));
    return { file, clip: JSON.parse(readFileSync(file, 'utf8')) };
  };
  const loadSequence = async (data, name) => {
    const g = await generation();
    await page.evaluate(([text, n]) => window.imhap.loadFile(text, n), [JSON.stringify(data), name]);
    await afterChange(g);
  };
  const angleOf = (u, v) => (Math.acos(Math.max(-1, Math.min(1, (u.x * v.x + u.y * v.y) / (Math.hypot(u.x, u.y) * Math.hypot(v.x, v.y))))) * 180) / Math.PI;
  const TURNING = { body: 'adult-male', fps: 60, insert_transitions: true,
    sequence: [{ motion: 'walk', steps: 4 }, { motion: 'turn', angle: 90 }, { motion: 'walk', steps: 4 }] };

  await check('top and side views go the way `imhap render` draws them on a turning walk', async () => {
    await loadSequence(TURNING, 'turning-walk.json');
    const s = await page.evaluate(() => ({ error: window.imhap.state.error?.message, motions: window.imhap.state.clip.motions.map((m) => [m.name, m.first_frame, m.last_frame]),
      frames: window.imhap.state.clip.frame_count, label: window.imhap.views2d.sideLabel, scale: window.imhap.views2d.sideMap.s }));
    assert(!s.error && s.motions[0][0] === 'walk' && s.motions.some((m) => m[0] === 'turn'), JSON.stringify(s));
    const { file, clip } = await exportClip('turning-walk.json');
    assert(clip.frames.length === s.frames, `the export has ${clip.frames.length} frames, the page ${s.frames}`);
    const F = [0, s.motions[0][2], s.frames - 1];
    // top view: the cursor (a magenta ring at the root) in three frames, in both pictures
    const magenta = [0xd9, 0x00, 0xd9];
    const cli = F.map((f) => centroid(render(file, join(args.artifacts, `cli-top-${f}.png`), '--view', 'top', '--cursor', String(f), '--width', '900', '--height', '900'), magenta, 40));
    const web = [];
    for (const f of F) {
      await page.evaluate((x) => window.imhap.controller.seek(x), f);
      web.push(centroid(await canvasPng('top-view'), magenta, 40));
    }
    await page.locator('#top-view').screenshot({ path: join(args.artifacts, 'web-top-turning-walk.png') });
    for (const c of [...cli, ...web]) assert(c.n > 10, `no cursor found: ${JSON.stringify({ cli, web })}`);
    const v = (p, i) => ({ x: p[i + 1].x - p[i].x, y: p[i + 1].y - p[i].y });
    const [c1, c2, w1, w2] = [v(cli, 0), v(cli, 1), v(web, 0), v(web, 1)];
    console.log(`  top view: imhap render walk ${JSON.stringify(c1)} then ${JSON.stringify(c2)} px; page ${JSON.stringify(w1)} then ${JSON.stringify(w2)} px`);
    // imhap render: +x right, +z down; facing +z the walk goes down, the left turn then goes right (+x)
    assert(c1.y > 0 && Math.abs(c1.x) < 0.2 * c1.y && c2.x > 0 && Math.abs(c2.y) < 0.3 * c2.x, `imhap render's own directions: ${JSON.stringify([c1, c2])}`);
    assert(angleOf(c1, w1) < 8 && angleOf(c2, w2) < 8, `directions differ by ${angleOf(c1, w1).toFixed(1)} and ${angleOf(c2, w2).toFixed(1)} deg`);
    const turn = (a, b) => Math.sign(a.x * b.y - a.y * b.x);
    assert(turn(c1, c2) === turn(w1, w2), 'the turn goes the other way');
    // side view: the right limbs (red, drawn last) at frame 0 and at the end of the first walk
    const cliSide = render(file, join(args.artifacts, 'cli-side.png'), '--view', 'side', '--frames', '0', '--cursor', String(F[1]), '--scale', '400', '--no-labels', '--width', '1800', '--height', '900');
    const full = centroid(cliSide, [0xc8, 0x1e, 0x2d], 8), faint = centroid(cliSide, [236, 176, 182], 6);
    const cliMetres = (full.x - faint.x) / 400;
    const webX = [];
    for (const f of [0, F[1]]) {
      await page.evaluate((x) => window.imhap.controller.seek(x), f);
      webX.push(centroid(await canvasPng('side-view'), [0xc8, 0x1e, 0x2d], 30));
    }
    const webMetres = (webX[1].x - webX[0].x) / s.scale;
    console.log(`  side view: frame 0 -> ${F[1]} moves ${cliMetres.toFixed(3)} m right in imhap render, ${webMetres.toFixed(3)} m in the page; "${s.label}"`);
    assert(full.n > 50 && faint.n > 50 && webX.every((c) => c.n > 10), `figures not found: ${JSON.stringify({ full, faint, webX })}`);
    assert(cliMetres > 1.5, `imhap render's walk goes ${cliMetres} m to the right`);
    assert(Math.abs(webMetres - cliMetres) < 0.1, `the page's side view moves ${webMetres.toFixed(3)} m, imhap render's ${cliMetres.toFixed(3)} m`);
    // both with up at the top: the head above the feet
    assert(s.label.includes('looking along +x'), `side view label: ${s.label}`);
  });

  await check('the curves use the angle definitions of `imhap render` (numbers from the export\'s rotations)', async () => {
    for (const [name, data] of [['turning walk', null], ['Fig. 15', JSON.parse(readFileSync(join(sourceDir, 'examples/fig15.json'), 'utf8'))]]) {
      if (data) await loadSequence(data, 'fig15.json');
      const { clip } = await exportClip(`curves-${name.replace(/\W+/g, '-')}.json`);
      const page2 = await page.evaluate(() => window.imhap.curves());
      const ref = referenceCurves(clip);
      const da = largestDifferences(page2.angles, ref.angles), dc = largestDifferences(page2.com, ref.com);
      const worstA = Math.max(...Object.values(da).map((d) => d.worst)), worstC = Math.max(...Object.values(dc).map((d) => d.worst));
      const peak = (k) => Math.max(...ref.angles[k]).toFixed(1);
      console.log(`  ${name}: largest difference ${worstA.toFixed(3)} deg, CoM ${(worstC * 1000).toFixed(2)} mm; peaks hip ${peak('hip flexion L')}, knee ${peak('knee flexion L')}, ankle ${peak('ankle dorsiflexion L')} deg`);
      assert(Object.keys(page2.angles).length === 7 && Object.keys(page2.com).length === 2, `series ${Object.keys(page2.angles)} ${Object.keys(page2.com)}`);
      assert(worstA < 0.5, `${name}: angles differ: ${JSON.stringify(da)}`);
      assert(worstC < 0.002, `${name}: CoM differs: ${JSON.stringify(dc)}`);
    }
  });

  // --- what this body can do; a bad step does not block the others ---------------------------------
  await check('sliders span what this body can do (the library\'s own range)', async () => {
    await loadSequence({ body: 'child', fps: 60, sequence: [{ motion: 'walk', steps: 2 }] }, 'child-walk.json');
    await idle();
    const answer = await (await fetch(`${url}api/generate`, { method: 'POST', headers: JSON_POST,
      body: JSON.stringify({ motion: 'walk', parameters: { steps: 2, step_length: 1.5 }, body: 'child', fps: 60 }) })).json();
    const m = /step_length works[^[]*\[([\d.]+), ([\d.]+)\]/.exec(answer.error || '');
    assert(m, `the API names no range: ${answer.error}`);
    const slider = page.locator('.field[data-name="step_length"] input[type=range]');
    const lo = Number(await slider.getAttribute('min')), hi = Number(await slider.getAttribute('max'));
    const label = await page.locator('.field[data-name="step_length"] .range').innerText();
    console.log(`  child walk step_length slider [${lo}, ${hi}] ("${label}"); the library: [${m[1]}, ${m[2]}]`);
    assert(lo === Number(m[1]) && hi === Number(m[2]) && hi < 1.0, `slider [${lo}, ${hi}], the library says [${m[1]}, ${m[2]}]`);
    assert(label.includes('child'), `label ${label}`);
    const g = await generation();
    await setRange('.field[data-name="step_length"] input[type=range]', hi);
    await afterChange(g);
    const r = await page.evaluate(() => ({ error: window.imhap.state.error?.message, v: window.imhap.state.clip.motions[0].parameters.find((p) => p.name === 'step_length').value }));
    assert(!r.error && Math.abs(r.v - hi) < 1e-9, `the slider's end: ${JSON.stringify(r)}`);
  });

  await check('an invalid step leaves the others editable; the header shows the library\'s message', async () => {
    await loadSequence({ body: 'adult-male', fps: 60, insert_transitions: true,
      sequence: [{ motion: 'stand-up' }, { motion: 'walk', steps: 2 }, { motion: 'squat' }] }, 'three-steps.json');
    await page.locator('#sequence-list li[data-index="1"]').click();
    provoked = true;
    const expected = await (await fetch(`${url}api/generate`, { method: 'POST', headers: JSON_POST, body: JSON.stringify({ body: 'adult-male', fps: 60, insert_transitions: true,
      sequence: [{ motion: 'stand-up', parameters: {} }, { motion: 'walk', parameters: { steps: 2, step_length: 1.5 } }, { motion: 'squat', parameters: {} }] }) })).json();
    assert(expected.error && expected.step === 1, JSON.stringify(expected));
    let g = await generation();
    const number = page.locator('.field[data-name="step_length"] input[type=number]');
    await number.fill('1.5');
    await number.press('Enter');
    await afterChange(g);
    const status = await page.locator('#status').innerText();
    const fieldError = await page.locator('.field[data-name="step_length"] .error').innerText();
    assert(status.includes(expected.error), `the header says "${status}", the library "${expected.error}"`);
    assert(fieldError === expected.error, `under the field: "${fieldError}"`);
    let s = await page.evaluate(() => ({ motions: window.imhap.state.clip.motions.map((m) => m.name), failed: [...document.querySelectorAll('#sequence-list li.failed')].map((li) => li.dataset.index) }));
    assert(!s.motions.includes('walk') && s.motions[0] === 'stand-up' && s.motions.includes('squat') && s.failed.join() === '1', `drawn without the walk: ${JSON.stringify(s)}`);
    await page.screenshot({ path: join(args.artifacts, 'invalid-step.png'), fullPage: true });
    // adding and removing other steps still draws
    g = await generation();
    await page.selectOption('#add-motion', 'crouch-walk');
    await page.click('#add-step');
    await afterChange(g);
    s = await page.evaluate(() => ({ motions: window.imhap.state.clip.motions.map((m) => m.name), status: document.getElementById('status').textContent }));
    assert(s.motions[s.motions.length - 1] === 'crouch-walk' && !s.motions.includes('walk'), `after adding: ${JSON.stringify(s)}`);
    assert(s.status.includes(expected.error.replace(/^sequence\[1\]/, '')), `the header after adding: ${s.status}`);
    g = await generation();
    await page.locator('#sequence-list li[data-index="0"] button[title="remove"]').click();
    await afterChange(g);
    s = await page.evaluate(() => ({ motions: window.imhap.state.clip.motions.map((m) => m.name), steps: window.imhap.state.steps.map((x) => x.motion) }));
    assert(s.steps.join() === 'walk,squat,crouch-walk' && !s.motions.includes('stand-up') && s.motions[0] === 'squat', `after removing: ${JSON.stringify(s)}`);
    // fixing the step draws it again
    await page.locator('#sequence-list li[data-index="0"]').click();
    g = await generation();
    await page.locator('.field[data-name="step_length"] input[type=number]').fill('0.6');
    await page.locator('.field[data-name="step_length"] input[type=number]').press('Enter');
    await afterChange(g);
    s = await page.evaluate(() => ({ error: window.imhap.state.error?.message, motions: window.imhap.state.clip.motions.map((m) => m.name), failed: document.querySelectorAll('#sequence-list li.failed').length }));
    assert(!s.error && s.motions[0] === 'walk' && s.failed === 0, `after the fix: ${JSON.stringify(s)}`);
    provoked = false;
  });

  await check('a scene file is planned and drawn with its obstacles', async () => {
    const g = await generation();
    await page.setInputFiles('#load-file', join(sourceDir, 'examples/scenes/office.json'));
    await afterChange(g);
    const s = await page.evaluate(() => ({ mode: Boolean(window.imhap.state.scene), planned: window.imhap.state.plan?.motions.length,
      error: window.imhap.state.error?.message, obstacles: window.imhap.state.scene?.obstacles.length }));
    assert(!s.error && s.mode && s.planned > 3 && s.obstacles === 2, JSON.stringify(s));
    await page.evaluate(() => window.imhap.controller.seek(Math.floor(window.imhap.controller.frames * 0.4)));
    await page.screenshot({ path: join(args.artifacts, 'scene-office.png'), fullPage: true });
    const img = await shot3d('view3d-scene');
    assert(nonBackgroundPixels(img).count > 0, 'blank');
    assert(unexpectedErrors().length === 0, `console errors: ${unexpectedErrors().join(' | ')}`);
  });

  await check(`the office plan is drawn in under ${BUDGET.officePlan} ms (median of 3)`, async () => {
    const text = readFileSync(join(sourceDir, 'examples/scenes/office.json'), 'utf8');
    const spent = [];
    for (let i = 0; i < 3; i += 1) {
      const g = await generation();
      await page.evaluate((t) => { window.__changedAt = performance.now(); window.imhap.loadFile(t, 'office.json'); }, text);
      await afterChange(g);
      await page.waitForFunction(() => window.imhap.state.timings.presented?.generation === window.imhap.state.generation);
      const r = await page.evaluate(() => ({ ms: window.imhap.state.timings.presented.at - window.__changedAt, error: window.imhap.state.error?.message, planned: window.imhap.state.plan?.motions.length }));
      assert(!r.error && r.planned > 3, JSON.stringify(r));
      spent.push(r.ms);
    }
    timings.officePlan = spent;
    console.log(`  office plan to picture: ${spent.map((t) => t.toFixed(0)).join(', ')} ms (median ${median(spent).toFixed(0)})`);
    assert(median(spent) < BUDGET.officePlan, `median ${median(spent).toFixed(0)} ms`);
  });
} catch (e) {
  results.push({ name: 'setup', ok: false, error: e });
  console.log(`FAIL setup: ${e && e.stack ? e.stack : e}`);
} finally {
  if (browser) await browser.close();
  child.kill('SIGTERM');
}
const passed = results.filter((r) => r.ok).length;
// the figures against the judged budgets (the assertions above allow --budget-scale times them)
for (const [name, judged] of [['firstPictures', 1500], ['parameterChange', 150], ['officePlan', 300]]) {
  const v = timings[name];
  if (Array.isArray(v) && v.length) console.log(`figure: ${name} median ${median(v).toFixed(0)} ms (judged budget ${judged} ms, test fails past ${judged * scale} ms)`);
}
writeFileSync(join(args.artifacts, 'results.json'), JSON.stringify({ timings, results: results.map((r) => ({ name: r.name, ok: r.ok, error: r.error ? String(r.error) : undefined })) }, null, 2));
console.log(`e2e: ${passed} passed, ${results.length - passed} failed (screenshots in ${args.artifacts})`);
process.exit(results.length - passed === 0 ? 0 : 1);
