// The report opened in a real browser: Debian's chromium driven by
// playwright-core (third_party/node; nothing downloads a browser).
//   node tests/report/browser_test.mjs --aerotune build/aerotune --out build/report-test
// For the reference design, an infeasible one and an unstable one: the page
// opens with no console error and no failed request; every figure the goal
// table links to is present and drawn; the numbers the page carries and
// shows equal `aerotune analyze --json` for the same gains to the last digit
// printed. Also --svg-dir (every figure a standalone SVG). Screenshots of
// the pages go to --out. Prints "N passed, M failed" and exits non-zero on
// any failure.
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const source = path.resolve(here, '..', '..');
const require = createRequire(path.join(source, 'third_party', 'node', 'package.json'));
const { chromium } = require('playwright-core');

const args = process.argv.slice(2);
const flag = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const aerotune = path.resolve(flag('--aerotune', path.join(source, 'build', 'aerotune')));
const out = path.resolve(flag('--out', path.join(source, 'build', 'report-test')));
const browserPath = flag('--chromium', '/usr/bin/chromium');
fs.mkdirSync(out, { recursive: true });

let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) {
    passed += 1;
  } else {
    failed += 1;
    console.log('FAIL: ' + what);
  }
  return ok;
}

function run(argv) {
  return spawnSync(aerotune, argv, { cwd: source, encoding: 'utf8', maxBuffer: 64 << 20 });
}

// The gains files of the three designs: the reference tune's, one that
// fails hard goals (roll's gains cut: too little disk margin), one whose
// loop is unstable (roll's proportional gain reversed).
const spec = 'specs/r50-inner-loop.yaml';
const reference = 'tests/fixtures/tune/r50.gains.yaml';
function variant(name, edit) {
  const text = fs.readFileSync(path.join(source, reference), 'utf8');
  const file = path.join(out, name + '.gains.yaml');
  fs.writeFileSync(file, edit(text));
  return file;
}
const infeasible = variant('infeasible', (t) => t.replace(/^  roll\.kP: .*$/m, '  roll.kP: 2').replace(/^  roll\.kD: .*$/m, '  roll.kD: 0.3'));
const unstable = variant('unstable', (t) => t.replace(/^  roll\.kP: .*$/m, '  roll.kP: -2'));

// The value at a dotted path ("loops.3.gain_margin_db") of a JSON object.
const at = (obj, p) => p.split('.').reduce((o, k) => (o === undefined ? undefined : o[k]), obj);

// The first difference between two JSON values, or null.
function difference(a, b, where) {
  if (typeof a !== typeof b || Array.isArray(a) !== Array.isArray(b) || (a === null) !== (b === null)) {
    return `${where}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`;
  }
  if (a === null || typeof a !== 'object') return a === b ? null : `${where}: ${a} vs ${b}`;
  const ka = Object.keys(a), kb = Object.keys(b);
  if (ka.join() !== kb.join()) return `${where}: keys ${ka} vs ${kb}`;
  for (const k of ka) {
    const d = difference(a[k], b[k], where + '.' + k);
    if (d) return d;
  }
  return null;
}

const launchArgs = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

async function openReport(browser, name, gains, extra) {
  const html = path.join(out, name + '.html');
  fs.rmSync(html, { force: true });
  const r = run(['report', spec, '--gains', gains, '-o', html, ...(extra || [])]);
  if (!check(r.status === 0, `${name}: aerotune report exits 0 (got ${r.status}: ${r.stderr})`)) return null;
  const size = fs.statSync(html).size;
  const analyze = run(['analyze', spec, '--gains', gains, '--json']);
  check(analyze.status === 0, `${name}: aerotune analyze exits 0 (got ${analyze.status}: ${analyze.stderr})`);
  const expected = JSON.parse(analyze.stdout);

  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const page = await context.newPage();
  const errors = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('requestfailed', (q) => requests.push(q.url() + ' ' + (q.failure() || {}).errorText));
  page.on('request', (q) => { if (!q.url().startsWith('file:')) requests.push('network request ' + q.url()); });
  await page.goto('file://' + html);
  await page.waitForSelector('body[data-rendered]', { timeout: 60000 });
  check(errors.length === 0, `${name}: no console errors (${errors.join(' | ')})`);
  check(requests.length === 0, `${name}: no failed or network requests (${requests.join(' | ')})`);

  // The page's own data: its analysis is analyze --json, number for number.
  const data = await page.evaluate(() => JSON.parse(document.getElementById('aerotune-data').textContent));
  const diff = difference(data.analysis, expected, 'analysis');
  check(diff === null, `${name}: the embedded analysis equals analyze --json (${diff})`);

  // Every number shown in the tables is analyze's value, to its last digit.
  const cells = await page.$$eval('td[data-path]', (tds) => tds.map((td) => ({
    path: td.dataset.path, digits: Number(td.dataset.digits), text: td.textContent, isNull: td.dataset.null === 'true',
  })));
  let shown = 0, wrong = [];
  for (const c of cells) {
    const v = at(expected, c.path);
    if (c.isNull) {
      if (v !== null) wrong.push(`${c.path}: shows ${c.text}, analyze has ${v}`);
      continue;
    }
    shown += 1;
    if (typeof v !== 'number' || Number(c.text) !== Number(v.toPrecision(c.digits))) {
      wrong.push(`${c.path}: shows ${c.text}, analyze has ${v}`);
    }
  }
  // A stable design shows every margin; an unstable one's margins are null.
  const stable = expected.loops.some((l) => l.gain_margin_db !== null);
  check(shown > (stable ? 100 : 0) && wrong.length === 0, `${name}: ${shown} shown numbers equal analyze's (${wrong.slice(0, 5).join('; ')})`);

  // Every figure the goal table links to is present and drawn.
  const links = await page.$$eval('a.figure-link', (as) => as.map((a) => a.dataset.figure));
  check(links.length === expected.goals.length, `${name}: every goal row links to a figure (${links.length} of ${expected.goals.length})`);
  // Drawn: every panel's plot area has a size, and curves are in it.
  const figures = await page.$$eval('div.plot', (divs) => divs.map((d) => {
    const areas = [...d.querySelectorAll('.draglayer .nsewdrag')].map((r) => r.getBoundingClientRect());
    const lines = [...d.querySelectorAll('.scatterlayer .trace path.js-line, .scatterlayer .trace path.point')]
      .filter((p) => (p.getAttribute('d') || '').length > 10).length;
    return {
      id: d.dataset.figure, panels: areas.length, lines,
      width: areas.length ? Math.min(...areas.map((r) => r.width)) : 0,
      height: areas.length ? Math.min(...areas.map((r) => r.height)) : 0,
    };
  }));
  const byId = Object.fromEntries(figures.map((f) => [f.id, f]));
  for (const id of new Set(links)) {
    const f = byId[id];
    check(f && f.width > 100 && f.height > 100 && f.lines > 0,
      `${name}: figure ${id} is drawn (${f ? `${f.panels} panels, smallest ${f.width}x${f.height}, ${f.lines} paths` : 'missing'})`);
  }
  for (const p of expected.loops.map((l) => 'loop-' + l.point)) {
    check(byId[p] && byId[p].lines > 0, `${name}: Bode plot ${p} is drawn`);
  }
  // The margins written out on each Bode plot are analyze's, to the digits shown.
  const notes = await page.$$eval('div.plot', (divs) => Object.fromEntries(divs.map((d) => [d.dataset.figure,
    [...d.querySelectorAll('.annotation-text')].map((t) => t.textContent)])));
  let margins = 0;
  const missing = [];
  for (const l of expected.loops) {
    const texts = notes['loop-' + l.point] || [];
    for (const [tag, value, hz] of [['GM', l.gain_margin_db, l.gm_crossover_hz], ['PM', l.phase_margin_deg, l.pm_crossover_hz]]) {
      if (value === null) continue;
      margins += 1;
      const want = `${l.model}: ${tag} ${Number(value.toPrecision(4))} ${tag === 'GM' ? 'dB' : 'deg'} at ${Number(hz.toPrecision(4))} Hz`;
      if (!texts.includes(want)) missing.push(`${l.point}: "${want}" not in ${JSON.stringify(texts)}`);
    }
  }
  // And none written that analyze does not report (an unstable loop has none).
  const written = Object.entries(notes).filter(([id]) => id.startsWith('loop-'))
    .flatMap(([, texts]) => texts).filter((t) => / (GM|PM) /.test(t)).length;
  check((margins > 0 || !stable) && missing.length === 0 && written === margins,
    `${name}: ${margins} margins written on the Bode plots equal analyze's, ${written} written (${missing.slice(0, 3).join('; ')})`);
  await page.screenshot({ path: path.join(out, name + '.png'), fullPage: false });
  await page.locator('#goal-0').screenshot({ path: path.join(out, name + '-goal-0.png') });
  await context.close();
  return { html, size, data, page, expected, figures: byId };
}

// playwright gives every launch a new, empty profile directory of its own.
const browser = await chromium.launch({ executablePath: browserPath, headless: true, args: launchArgs });
try {
  // The reference design: feasible, under 3 MB, with the records shown too.
  const sweep = path.join(out, 'sweep.csv');
  fs.writeFileSync(sweep, fs.readFileSync(path.join(here, 'fixtures', 'sweep.csv')));
  const sim = path.join(out, 'doublet.csv');
  const s = run(['simulate', spec, '--gains', reference, '--manoeuvre', 'doublet', '--axis', 'roll', '--amplitude-deg', '15', '--duration', '4', '-o', sim]);
  check(s.status === 0, 'simulate writes the doublet record (' + s.stderr + ')');
  const ref = await openReport(browser, 'reference', reference);
  if (ref) {
    check(ref.size < 3e6, `reference report under 3 MB (${ref.size} bytes)`);
    check(ref.data.analysis.feasible === true, 'reference design is feasible');
  }
  const records = await openReport(browser, 'records', reference, ['--sweep', sweep, '--simulation', sim]);
  if (records) {
    check(records.size < 3e6, `reference report with a sweep and a doublet under 3 MB (${records.size} bytes)`);
    for (const id of ['sweep-0', 'simulation-0']) check(records.figures[id] && records.figures[id].lines > 0, `records: figure ${id} is drawn`);
  }
  // An infeasible design: opens, the verdict and the goal table say what fails.
  const bad = await openReport(browser, 'infeasible', infeasible);
  if (bad) {
    check(bad.data.analysis.feasible === false, 'infeasible design is reported infeasible');
    const failing = bad.data.analysis.goals.filter((g) => g.hard && !g.met).length;
    check(failing > 0, `infeasible: ${failing} hard goal rows fail`);
  }
  const bad2 = await openReport(browser, 'unstable', unstable);
  if (bad2) {
    const models = bad2.data.analysis.models.filter((m) => !m.stable).length;
    check(models > 0, `unstable: ${models} model(s) reported unstable`);
  }
  // Verdict lines, seen by a person: read them from the pages.
  for (const [name, want] of [['infeasible', /INFEASIBLE/], ['unstable', /unstable on/]]) {
    const context = await browser.newContext();
    const page = await context.newPage();
    await page.goto('file://' + path.join(out, name + '.html'));
    await page.waitForSelector('body[data-rendered]', { timeout: 60000 });
    const verdict = await page.textContent('#verdict');
    check(want.test(verdict), `${name}: the verdict says what fails ("${verdict}")`);
    await context.close();
  }
} finally {
  await browser.close();
}

// --svg-dir: each figure a standalone SVG, the same figures as the page.
{
  const dir = path.join(out, 'svg');
  fs.rmSync(dir, { recursive: true, force: true });
  const html = path.join(out, 'svg-report.html');
  const r = run(['report', spec, '--gains', reference, '-o', html, '--svg-dir', dir]);
  if (check(r.status === 0, `report --svg-dir exits 0 (${r.stderr})`)) {
    const files = fs.readdirSync(dir).filter((f) => f.endsWith('.svg'));
    const data = JSON.parse(run(['report', spec, '--gains', reference, '-o', path.join(out, 'svg-report2.html'), '--json']).stdout);
    check(files.length === data.figures.length, `one SVG per figure (${files.length} of ${data.figures.length})`);
    for (const f of files) {
      const text = fs.readFileSync(path.join(dir, f), 'utf8');
      if (!check(text.startsWith('<svg') && text.includes('</svg>') && text.length > 2000, `${f} is a standalone SVG`)) break;
    }
  }
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
