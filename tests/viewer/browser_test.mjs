// The viewer page in headless Chromium (Debian's /usr/bin/chromium, driven by playwright-core;
// no browser is downloaded). One case per run:
//   live_arm_moves_and_select_swaps arm-sim --viewer: (a) the drawn joint angles change, and the
//                                   joint error against the scenario's set point is plotted; (b) a
//                                   law selected on the page: the controller reports the swap,
//                                   and bad input on the page gets the bridge's error; (d) a set
//                                   point, pause, step and resume from the page's controls; (e)
//                                   the page's rough edges: the selector shows the active law,
//                                   gains in their shapes, numbers near zero, plots with axes
//   replay_seek_shows_logged_state  arm-viewer --log: a seek shows the state logged at that time
//                                   (read independently with armlog csv), and a step the next
// Exit 0 pass, 1 fail, 77 skip (no chromium or no node_modules). Every wait is for a condition
// on the page, bounded by a timeout; every process started here is stopped here, by its pid.
// Wall clock (labels viewer, wallclock): the live case runs the arm in realtime; every check is a
// condition waited for (bounded, so a slow machine costs time, not a failure), none is a time.
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const [, , testCase, ...rest] = process.argv;
const opt = {};
for (let i = 0; i < rest.length; i += 2) opt[rest[i].replace(/^--/, '')] = rest[i + 1];
const CHROMIUM = '/usr/bin/chromium';
if (!existsSync(CHROMIUM)) { console.log(`skip: ${CHROMIUM} is not installed (tools/setup.sh)`); process.exit(77); }
if (!existsSync(path.join(opt.modules, 'playwright-core'))) {
  console.log(`skip: ${opt.modules}/playwright-core is missing (tools/setup.sh runs npm install)`);
  process.exit(77);
}
const { chromium } = createRequire(path.resolve(opt.modules, 'noop.js'))('playwright-core');
mkdirSync(opt.out, { recursive: true });
const children = [];
const browsers = [];

function fail(msg) { throw new Error(msg); }

// Starts a program and resolves with its URL when its banner "arm-viewer: http://..." appears.
function startServer(argv) {
  return new Promise((resolve, reject) => {
    const child = spawn(argv[0], argv.slice(1), { stdio: ['ignore', 'ignore', 'pipe'] });
    children.push(child);
    let err = '';
    child.stderr.on('data', (d) => {
      err += d.toString();
      const m = err.match(/arm-viewer: (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve({ child, url: m[1], stderr: () => err });
    });
    child.on('exit', (code) => reject(new Error(`${path.basename(argv[0])} exited (${code}) before serving:\n${err}`)));
    setTimeout(() => reject(new Error(`no viewer banner within 20 s:\n${err}`)), 20000).unref();
  });
}

// A one-link arm that keeps swinging (light damping, realtime clock), for the live cases.
function swingingScenario() {
  const file = path.join(opt.out, 'swinging_pendulum.yaml');
  writeFileSync(file, [
    'name: viewer_swinging_pendulum',
    'description: "1-DOF arm under a lightly damped PD law: it keeps swinging (viewer tests)"',
    'robot: pendulum_1dof', 'clock: realtime', 'duration: 60.0', 'initial_q: [1.0]',
    'plant:', '  motors: false', '  friction: false',
    'controller:', '  law: pd_setpoint', '  gains: {kp: 0.01, kd: 0.00002}', '  set_point: [0.0]', '',
  ].join('\n'));
  return file;
}

// The browser starts while the program under test does (both take seconds on a loaded machine).
function launchBrowser() {
  return chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox'] }).then((b) => {
    browsers.push(b);
    return b;
  });
}

async function openPage(browserPromise, url) {
  const browser = await browserPromise;
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url, { waitUntil: 'domcontentloaded' });
  await page.waitForFunction(() => window.armViewer && window.armViewer.hello !== null, null, { timeout: 15000 });
  return { browser, page, errors };
}

// (a) and (b) on one running system and one page: starting Chromium and the system is most of
// a case's time, and the viewer tests together must stay well under a minute.
async function live() {
  const launching = launchBrowser();
  const sim = await startServer([opt['arm-sim'], swingingScenario(), '--viewer', '0', '--quiet']);
  const session = await openPage(launching, sim.url);
  await liveArmMoves(session);
  await liveJointErrorPlotted(session);
  await liveSelectorAndNumbersShown(session);
  await liveSelectLawSwaps(session);
  await liveSetPointPauseStep(session);
}

async function liveArmMoves({ page, errors }) {
  await page.waitForFunction(() => window.armViewer.drawn && window.armViewer.drawn.frames, null, { timeout: 15000 });
  const first = await page.evaluate(() => window.armViewer.drawn);
  // The drawing taken in the same evaluation that saw the angle move: read afterwards, a swinging
  // arm may already be back near q0 on a loaded machine.
  const second = await (await page.waitForFunction((q0) => {
    const d = window.armViewer.drawn;
    return Math.abs(d.q[0] - q0) > 0.05 ? JSON.parse(JSON.stringify(d)) : null;
  }, first.q[0], { timeout: 15000 })).jsonValue();
  // The drawing moved with the angle: the end effector's drawn position changed.
  const ee = (d) => d.frames[d.frames.length - 1];
  const moved = Math.hypot(ee(first)[0] - ee(second)[0], ee(first)[1] - ee(second)[1], ee(first)[2] - ee(second)[2]);
  if (!(moved > 1e-3)) fail(`the joint angle changed (${first.q[0]} -> ${second.q[0]}) but the drawn end effector did not move`);
  if (!(second.t > first.t)) fail(`sim time did not advance: ${first.t} -> ${second.t}`);
  await page.waitForFunction(() => window.armViewer.framesDrawn > 2, null, { timeout: 10000 });
  await page.screenshot({ path: path.join(opt.out, 'live_arm_moves.png') });
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(a) drawn q changed ${first.q[0].toFixed(4)} -> ${second.q[0].toFixed(4)} rad (t ${first.t.toFixed(3)} -> ${second.t.toFixed(3)} s); end effector moved ${moved.toFixed(4)} m`);
}

// The set point comes from the scenario file (never on ARM_REFERENCE): the joint error is
// q - q_d with q_d from the controller's LYAPUNOV report, plotted. The scenario's q_d is 0, so
// the plotted error must equal the drawn q exactly (both are the same double from one state).
async function liveJointErrorPlotted({ page, errors }) {
  await page.waitForFunction(() => {
    const d = window.armViewer.plotted('error');
    return d && d[1].filter((v) => v !== null).length > 10;
  }, null, { timeout: 15000 });
  const s = await page.evaluate(() => window.armViewer.state);
  if (!Array.isArray(s.joint_error) || s.joint_error[0] !== s.q[0] - 0.0) {
    fail(`joint error ${JSON.stringify(s.joint_error)} is not q - q_d = ${s.q[0]} - 0`);
  }
  const d = await page.evaluate(() => window.armViewer.plotted('error'));
  const shown = d[1].filter((v) => v !== null);
  const span = Math.max(...shown) - Math.min(...shown);
  if (!(span > 0.01)) fail(`the plotted joint error does not follow the swing (span ${span} rad)`);
  await page.screenshot({ path: path.join(opt.out, 'live_joint_error_plotted.png') });
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(a') joint error plotted from the scenario's set point: ${shown.length} points, span ${span.toFixed(4)} rad`);
}

// (e) Before anyone picks a law, the selector shows the active one (the registry's first name
// is another law, so Select would swap it in). The scenario's kd = 2e-5 is a per-joint gain:
// shown as a vector of dof = 1 values in significant digits, not rounded to 0. Every plot has
// a labelled time axis and a labelled value axis, both with tick texts, no two alike.
async function liveSelectorAndNumbersShown({ page, errors }) {
  await page.waitForFunction(() => window.armViewer.status && window.armViewer.status.law === 'pd_setpoint', null, { timeout: 15000 });
  const laws = await page.evaluate(() => window.armViewer.hello.laws.map((l) => l.name));
  const selected = await page.inputValue('#law-select');
  if (selected !== 'pd_setpoint') fail(`the selector shows '${selected}', the active law is pd_setpoint (laws: ${laws.join(', ')})`);
  const gainsShown = await page.textContent('#status-params');
  if (!gainsShown.includes('kp=[0.01]') || !gainsShown.includes('kd=[2e-5]')) {
    fail(`the gains line '${gainsShown}' does not show kp=[0.01] kd=[2e-5] (per-joint, dof 1)`);
  }
  // The form starts from the gains in use (String(2e-5) is JavaScript's own text for it).
  const form = [await page.inputValue('#gains input[data-gain="kp"]'), await page.inputValue('#gains input[data-gain="kd"]')];
  if (form[0] !== '0.01' || form[1] !== '0.00002') fail(`the gain inputs show ${form.join(', ')}, not the gains in use 0.01, 0.00002`);
  // The page's formatting of values the live arm does not produce: exact texts.
  const texts = await page.evaluate(() => [window.armViewer.num(1.2e-5), window.armViewer.num(-0.000123456),
    window.armViewer.num(0), window.armViewer.num(123.456), window.armViewer.num(2.5e7),
    window.armViewer.gainText({ name: 'kp', shape: 'diagonal', values: [1, 2, 3, 4, 5, 6, 7] })]);
  const want = ['1.2e-5', '-1.23e-4', '0', '123', '2.5e7', 'kp=diag(1, 2, 3, 4, 5, 6, 7)'];
  if (JSON.stringify(texts) !== JSON.stringify(want)) fail(`formatted ${JSON.stringify(texts)}, want ${JSON.stringify(want)}`);
  await page.waitForFunction(() => {
    const a = window.armViewer.axes();
    return Object.keys(a).length === 5 && Object.values(a).every((ax) => ax.every((x) => x.ticks.length >= 2));
  }, null, { timeout: 15000 });
  const axes = await page.evaluate(() => window.armViewer.axes());
  for (const [name, [x, y]] of Object.entries(axes)) {
    if (x.label !== 't [s sim]') fail(`plot ${name}: time axis label '${x.label}'`);
    if (!y.label) fail(`plot ${name}: no value axis label`);
    for (const ax of [x, y]) {
      if (new Set(ax.ticks).size !== ax.ticks.length) fail(`plot ${name}: axis '${ax.label}' ticks repeat: ${ax.ticks.join(', ')}`);
    }
  }
  await page.screenshot({ path: path.join(opt.out, 'live_selector_and_numbers.png'), fullPage: true });
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(e) selector shows ${selected}; gains '${gainsShown}'; ${Object.keys(axes).length} plots with labelled axes (V ticks: ${axes.v[1].ticks.join(', ')})`);
}

async function liveSelectLawSwaps({ page, errors }) {
  await page.waitForFunction(() => window.armViewer.status && window.armViewer.status.law === 'pd_setpoint', null, { timeout: 15000 });
  const before = await page.evaluate(() => window.armViewer.status.swaps);
  // Bad input first: a gain that is not a number, then a command the bridge does not know.
  await page.selectOption('#law-select', 'pd_gravity');
  await page.fill('#gains input[data-gain="kp"]', 'lots');
  await page.click('#law-apply');
  await page.waitForFunction(() => window.armViewer.replies.some((r) => !r.ok && /gain 'kp'/.test(r.error)), null, { timeout: 10000 });
  await page.evaluate(() => window.armViewer.send({ cmd: 'teleport' }));
  await page.waitForFunction(() => window.armViewer.replies.some((r) => !r.ok && /unknown command 'teleport'/.test(r.error)), null, { timeout: 10000 });
  if (!(await page.textContent('#messages')).includes("unknown command 'teleport'")) fail('the bridge\'s error is not shown on the page');
  // Now a good selection, from the page's controls.
  await page.fill('#gains input[data-gain="kp"]', '0.02');
  await page.fill('#gains input[data-gain="kd"]', '0.003');
  await page.click('#law-apply');
  await page.waitForFunction((n) => {
    const s = window.armViewer.status;
    return s && s.law === 'pd_gravity' && s.swaps > n && s.last_request_sender_id === window.armViewer.hello.session &&
      s.last_request_result === 'accepted';
  }, before, { timeout: 15000 });
  const shown = await page.textContent('#status-law');
  const swaps = await page.textContent('#status-swaps');
  if (shown !== 'pd_gravity') fail(`the status shows law '${shown}'`);
  // pd_gravity's gains are matrices: kp = 0.02 I is shown as its diagonal (dof = 1 value).
  await page.waitForFunction(() => document.getElementById('status-params').textContent.includes('kp=diag(0.02)'), null, { timeout: 10000 })
    .catch(async () => fail(`the gains line shows '${await page.textContent('#status-params')}', not kp=diag(0.02)`));
  if ((await page.inputValue('#law-select')) !== 'pd_gravity') fail('the selector does not show the new active law');
  await page.screenshot({ path: path.join(opt.out, 'live_select_law_swaps.png') });
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(b) swap reported: law ${shown}, swaps ${before} -> ${swaps}; bad inputs answered with errors`);
}

// The page's set point goes out as armctl's one-knot ARM_REFERENCE: the joint error is then
// q - 0.2 exactly (both sides subtract the same doubles). Pause holds the plant's step count,
// Step N advances it by exactly N, Resume runs it on.
async function liveSetPointPauseStep({ page, errors }) {
  await page.fill('#set-point-q', '0.2');
  await page.click('#set-point-send');
  await page.waitForFunction(() => {
    const s = window.armViewer.state;
    return s && Array.isArray(s.joint_error) && s.joint_error[0] === s.q[0] - 0.2;
  }, null, { timeout: 15000 });
  await page.click('#sim-pause');
  await page.waitForFunction(() => window.armViewer.state.paused, null, { timeout: 10000 });
  const held = await page.evaluate(() => window.armViewer.state.step);
  await page.waitForTimeout(300);
  const still = await page.evaluate(() => window.armViewer.state.step);
  if (still !== held) fail(`paused, but the plant stepped from ${held} to ${still}`);
  await page.fill('#sim-step-n', '25');
  await page.click('#sim-step');
  await page.waitForFunction((n) => window.armViewer.state.step >= n, held + 25, { timeout: 10000 });
  await page.waitForTimeout(300);
  const stepped = await page.evaluate(() => window.armViewer.state.step);
  if (stepped !== held + 25) fail(`Step 25 from step ${held} gave step ${stepped}`);
  await page.click('#sim-resume');
  await page.waitForFunction((n) => !window.armViewer.state.paused && window.armViewer.state.step > n + 50, stepped, { timeout: 10000 });
  await page.screenshot({ path: path.join(opt.out, 'live_set_point_pause_step.png') });
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(d) set point 0.2 from the page: error = q - 0.2; paused at step ${held}, Step 25 gave ${stepped}, resumed`);
}

async function replaySeekShowsLoggedState() {
  const launching = launchBrowser();
  // A short lockstep run, logged; then read back by armlog (independently of the viewer).
  const log = path.join(opt.out, 'replay_pendulum.lcm');
  const scenario = path.join(path.dirname(path.dirname(path.dirname(new URL(import.meta.url).pathname))),
    'launch', 'scenarios', 'pd_setpoint_pendulum.yaml');
  const run = spawnSync(opt['arm-sim'], [scenario, '--log', log, '--quiet'], { encoding: 'utf8' });
  if (run.status !== 0) fail(`arm-sim failed: ${run.stderr}`);
  const csv = spawnSync(opt.armlog, ['csv', log, '--channel', 'pendulum_1dof/ARM_STATE', '--fields', 'sim_utime,q[0]'], { encoding: 'utf8' });
  if (csv.status !== 0) fail(`armlog csv failed: ${csv.stderr}`);
  const rows = csv.stdout.trim().split('\n').slice(1).map((l) => l.split(',').map(Number));
  const T = 1.2345;  // [s] sim time to seek to
  const at = rows.filter((r) => r[0] <= T * 1e6).pop();
  const next = rows[rows.indexOf(at) + 1];
  const viewerProc = await startServer([opt['arm-viewer'], '--log', log, '--port', '0']);
  const { page, errors } = await openPage(launching, viewerProc.url);
  await page.waitForFunction(() => window.armViewer.replay !== null, null, { timeout: 10000 });
  await page.fill('#seek-t', String(T));
  await page.click('#seek-button');
  await page.waitForFunction((t) => window.armViewer.drawn && Math.abs(window.armViewer.drawn.t - t) < 1e-9, at[0] * 1e-6, { timeout: 10000 });
  const drawn = await page.evaluate(() => window.armViewer.drawn);
  if (Math.abs(drawn.q[0] - at[1]) > 1e-12 * Math.max(1, Math.abs(at[1]))) fail(`q at ${T} s: page ${drawn.q[0]}, log ${at[1]}`);
  const text = await page.textContent('#state-t');
  if (text !== (at[0] * 1e-6).toFixed(6)) fail(`the page shows t = ${text}, the log ${at[0] * 1e-6}`);
  await page.screenshot({ path: path.join(opt.out, 'replay_seek.png') });
  // One step on: the next logged state.
  await page.click('#replay-step');
  await page.waitForFunction((t) => Math.abs(window.armViewer.drawn.t - t) < 1e-9, next[0] * 1e-6, { timeout: 10000 });
  const stepped = await page.evaluate(() => window.armViewer.drawn.q[0]);
  if (Math.abs(stepped - next[1]) > 1e-12 * Math.max(1, Math.abs(next[1]))) fail(`after a step: page ${stepped}, log ${next[1]}`);
  if (errors.length) fail(`page errors: ${errors.join('; ')}`);
  console.log(`(c) seek to ${T} s showed the state logged at ${(at[0] * 1e-6).toFixed(6)} s (q = ${at[1]}); a step showed ${(next[0] * 1e-6).toFixed(6)} s`);
}

const cases = {
  live_arm_moves_and_select_swaps: live,
  replay_seek_shows_logged_state: replaySeekShowsLoggedState,
};
let rc = 0;
try {
  if (!cases[testCase]) fail(`unknown case '${testCase}'; cases: ${Object.keys(cases).join(', ')}`);
  await cases[testCase]();
  console.log(`${testCase}: passed (screenshots in ${opt.out})`);
} catch (e) {
  console.log(`${testCase}: FAILED: ${e.message}`);
  rc = 1;
} finally {
  for (const b of browsers) await b.close().catch(() => {});
  for (const c of children) if (c.exitCode === null) c.kill('SIGTERM');
}
process.exit(rc);
