// End-to-end test of `imdial annotate` in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core from the build tree's npm install). It ingests the bundled sample (data/sample),
// flags two dialogues, starts the real binary on a free loopback port and then, in the page:
// checks the review panel, jumps to the next flagged dialogue, sees an invalid save refused with
// the validator's message, moves a box and edits the answer, saves with LSF's Update button, checks
// the IM-Dial file on disk, and sees a stale save get 409 with a reload offer. Every request the
// page makes to a host other than 127.0.0.1 is blocked and fails the test (no CDN).
// Missing chromium, bundle or binary is a failure, never a skip.
//
// Run by ctest (tests/annotator/CMakeLists.txt). IMDIAL_ANNOTATOR_SCREENSHOT=path also writes the
// screenshot of the flagged dialogue there (docs/annotator.png was made that way).
'use strict';
const { spawn, execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

function fail(message) {
  console.error('annotator_browser: FAIL: ' + message);
  process.exit(1);
}
function check(cond, message) {
  if (!cond) throw new Error(message);
  console.log('ok: ' + message);
}

const binary = process.env.IMDIAL_BINARY;
const npmDir = process.env.IMDIAL_NPM_DIR;
const source = process.env.IMDIAL_SOURCE_DIR;
const chromiumPath = process.env.IMDIAL_CHROMIUM || '/usr/bin/chromium';
if (!binary || !fs.existsSync(binary)) fail('imdial binary not found (IMDIAL_BINARY=' + binary + ')');
if (!fs.existsSync(chromiumPath)) fail(chromiumPath + ' not found: install Debian\'s chromium (scripts/install-deps.sh)');
const bundle = path.join(npmDir || '', 'node_modules', '@heartexlabs', 'label-studio', 'build', 'static', 'js', 'main.js');
if (!fs.existsSync(bundle)) fail('Label Studio Frontend bundle not found at ' + bundle + ' (build the imdial_annotator_web target)');
let playwright;
try {
  playwright = require(path.join(npmDir, 'node_modules', 'playwright-core'));
} catch (e) {
  fail('playwright-core not installed in ' + npmDir + ': ' + e.message);
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'imdial-annotator-browser-'));
const dataset = path.join(tmp, 'sample.imdial.jsonl');
const images = path.join(source, 'data', 'sample', 'images');
// The page must work with a token: it is sent once in the URL, then by the page (header, cookie).
const token = 'e2e-' + require('crypto').randomBytes(8).toString('hex');
const auth = { 'X-Imdial-Token': token };

function readRecords() {
  return fs.readFileSync(dataset, 'utf8').split('\n').filter((l) => l).map((l) => JSON.parse(l));
}

// The sample as IM-Dial, with dialogue 0 missing its target's category (a warning) and dialogue 2
// naming its target in the utterance (an error).
function prepare() {
  execFileSync(binary, ['ingest', 'labelstudio', path.join(source, 'data', 'sample', 'labelstudio-export.json'),
    '--images', images, '--clouds', path.join(source, 'data', 'sample', 'scenes'), '--round', '-o', dataset], { stdio: ['ignore', 'inherit', 'inherit'] });
  const records = readRecords();
  check(records.length >= 3, 'the sample ingests into ' + records.length + ' dialogues');
  records[0].regions[records[0].target].category = '';
  delete records[0].regions[records[0].target].category;
  const cat2 = records[2].regions[records[2].target].category;
  check(!!cat2, 'dialogue 2 has a target category (' + cat2 + ')');
  records[2].utterance = 'Please give me the ' + cat2 + '.';
  fs.writeFileSync(dataset, records.map((r) => JSON.stringify(r)).join('\n') + '\n');
  return records;
}

function startServer() {
  return new Promise((resolve, reject) => {
    const child = spawn(binary, ['annotate', dataset, '--images', images, '--port', '0', '--token', token],
      { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    const timer = setTimeout(() => reject(new Error('the server printed no URL in 20 s: ' + out + err)), 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving at (http:\/\/127\.0\.0\.1:\d+\/)(\?token=\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, base: m[1], url: m[1] + m[2] });
      }
    });
    child.stderr.on('data', (d) => { err += d; process.stderr.write(d); });
    child.on('exit', (code) => reject(new Error('imdial annotate exited with ' + code + ': ' + err)));
  });
}

async function main() {
  const original = prepare();
  const { child, base, url } = await startServer();
  const profile = path.join(tmp, 'profile');
  const context = await playwright.chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1200, height: 820 },
  });
  const blocked = [];
  const pageErrors = [];
  try {
    await context.route('**/*', (route) => {
      const u = new URL(route.request().url());
      if (u.hostname === '127.0.0.1') return route.continue();
      blocked.push(u.href);
      return route.abort();
    });
    const page = context.pages()[0] || (await context.newPage());
    page.on('pageerror', (e) => pageErrors.push(e.message));
    const loaded = async (index) => {
      await page.waitForFunction((i) => window.imdialAnnotator && window.imdialAnnotator.loaded &&
        window.imdialAnnotator.index === i && document.querySelector('#ls img'), index, { timeout: 30000 });
      await page.waitForTimeout(500);
    };
    const banner = async (kind) => {
      await page.waitForSelector('#banner.' + kind, { timeout: 10000 });
      return page.textContent('#banner');
    };

    const denied = await fetch(base + 'api/dataset');
    check(denied.status === 401, 'without the token the API answers 401');
    await page.goto(url + '#0');
    await loaded(0);
    check((await page.textContent('#findings')).includes('target-category-missing'),
      'the review panel lists dialogue 0\'s finding');

    // Next flagged: dialogue 2 (1 has no findings).
    await page.click('#next-flagged');
    await loaded(2);
    const panel = await page.textContent('#findings');
    check(panel.includes('names-category'), 'next flagged jumps to dialogue 2, whose names-category error is listed');
    const shot = path.join(tmp, 'annotator.png');
    await page.screenshot({ path: shot });
    check(fs.statSync(shot).size > 10000, 'screenshot of the flagged dialogue taken');
    if (process.env.IMDIAL_ANNOTATOR_SCREENSHOT) fs.copyFileSync(shot, process.env.IMDIAL_ANNOTATOR_SCREENSHOT);

    const replaceAnswer = async (from, to) => {
      const row = page.locator('[data-testid=textarea-region]', { hasText: from });
      await row.locator('.anticon-delete').click();
      const input = page.locator('textarea[name=answer1]');
      await input.click();
      await page.keyboard.type(to);
      await page.keyboard.press('Shift+Enter');
      await page.waitForSelector('[data-testid=textarea-region]:has-text("' + to + '")', { timeout: 5000 });
    };
    // Saving it with its utterance unfixed is refused with the validator's message; the file keeps its bytes.
    const before = fs.readFileSync(dataset, 'utf8');
    await replaceAnswer(original[2].rounds[0].answer, original[2].rounds[0].answer + ' Really.');
    await page.click('button[aria-label=submit]');
    check((await banner('error')).includes('names-category'), 'an invalid save is refused with the validator\'s message');
    check(fs.readFileSync(dataset, 'utf8') === before, 'the refused save left the file alone');

    // Back to dialogue 0: move its first R0 box, edit the answer, save with Update.
    await page.click('#prev-flagged');
    await loaded(0);
    const geo = await page.evaluate(() => {
      const ls = window.imdialAnnotator.ls;
      const rects = ls.store.annotationStore.selected.serializeAnnotation().filter((r) => r.type === 'rectanglelabels');
      const img = document.querySelector('#ls img').getBoundingClientRect();
      // The point of the first box (region 0's R0 box) farthest from every other box, so the
      // click lands on it and not on another box or an edge.
      const W = img.width, H = img.height;
      const rectPx = (r) => [r.value.x / 100 * W, r.value.y / 100 * H, (r.value.x + r.value.width) / 100 * W, (r.value.y + r.value.height) / 100 * H];
      const dist = (q, px, py) => {
        const ddx = Math.max(q[0] - px, 0, px - q[2]);
        const ddy = Math.max(q[1] - py, 0, py - q[3]);
        return Math.hypot(ddx, ddy);
      };
      const first = rectPx(rects[0]);
      const others = rects.slice(1).map(rectPx);
      let best = null;
      for (let fy = 0.05; fy < 0.96; fy += 0.05)
        for (let fx = 0.05; fx < 0.96; fx += 0.05) {
          const px = first[0] + fx * (first[2] - first[0]);
          const py = first[1] + fy * (first[3] - first[1]);
          const edge = Math.min(px - first[0], first[2] - px, py - first[1], first[3] - py);
          const score = Math.min(edge, ...others.map((q) => dist(q, px, py)));
          if (!best || score > best.score) best = { score, px, py };
        }
      if (best && best.score > 6)
        return { x: img.x + best.px, y: img.y + best.py, scale: W / rects[0].original_width };
      return null;
    });
    check(geo !== null, 'found a point of dialogue 0\'s first box not covered by another box');
    const dx = 30;
    const dy = 15;
    await page.mouse.click(geo.x, geo.y);
    await page.mouse.move(geo.x, geo.y);
    await page.mouse.down();
    for (let i = 1; i <= 10; ++i) await page.mouse.move(geo.x + dx * i / 10, geo.y + dy * i / 10);
    await page.mouse.up();
    await page.waitForTimeout(300);

    const newAnswer = 'Yes, exactly that one (checked in the annotator).';
    await replaceAnswer(original[0].rounds[0].answer, newAnswer);
    await page.click('button[aria-label=submit]');
    check((await banner('ok')).includes('Saved'), 'Update saves dialogue 0');

    const after = readRecords();
    check(after.length === original.length, 'the file still has ' + original.length + ' dialogues');
    const r0 = after[0];
    check(r0.rounds[0].answer === newAnswer, 'the new answer is in the file');
    const b0 = original[0].regions[0].box;
    const b1 = r0.regions[0].box;
    const want = dx / geo.scale;
    // Konva starts a drag only after a few pixels, so the box moves somewhat less than the mouse.
    const mx = b1[0] - b0[0];
    const my = b1[1] - b0[1];
    check(mx >= 5 && mx <= want + 2 && my >= 2 && my <= dy / geo.scale + 2,
      'region 0 moved right and down (' + mx + ', ' + my + ' px; mouse ' + want.toFixed(1) + ', ' + (dy / geo.scale).toFixed(1) + '): ' +
      JSON.stringify(b0) + ' -> ' + JSON.stringify(b1));
    check(Math.abs((b1[2] - b1[0]) - (b0[2] - b0[0])) <= 1, 'the moved box kept its width');
    for (let i = 1; i < after.length; ++i)
      if (i !== 2 && JSON.stringify(after[i]) !== JSON.stringify(original[i])) throw new Error('dialogue ' + i + ' changed');
    check(true, 'no other dialogue changed');

    // A second client saves dialogue 0 first; the page's next save is stale: 409 and a reload offer.
    const rec = await (await fetch(base + 'api/records/0', { headers: auth })).json();
    const q = original[0].rounds[0].question;
    const other = JSON.stringify(rec.task.annotations[0].result).replace(JSON.stringify(q), JSON.stringify('Is it this one?'));
    const res = await fetch(base + 'api/records/0', { method: 'POST', headers: Object.assign({ 'Content-Type': 'application/json' }, auth),
      body: '{"revision":' + JSON.stringify(rec.revision) + ',"result":' + other + '}' });
    check(res.status === 200, 'the second client saves dialogue 0');
    const onDisk = fs.readFileSync(dataset, 'utf8');
    await replaceAnswer(newAnswer, 'No, the other one.');
    await page.click('button[aria-label=submit]');
    check((await banner('conflict')).includes('reload'), 'the stale save gets 409 and the page says so');
    check(await page.isVisible('#reload'), 'the page offers to reload');
    check(fs.readFileSync(dataset, 'utf8') === onDisk, 'the stale save did not touch the file');
    check(readRecords()[0].rounds[0].question === 'Is it this one?', 'the second client\'s edit is kept');
    await page.click('#reload');
    await loaded(0);
    check((await page.textContent('#ls')).includes('Is it this one?'), 'reload shows the current version');

    check(blocked.length === 0, 'no request left 127.0.0.1' + (blocked.length ? ': ' + blocked.join(', ') : ''));
    check(pageErrors.length === 0, 'no page errors' + (pageErrors.length ? ': ' + pageErrors.join('; ') : ''));
  } finally {
    await context.close();
    child.kill('SIGTERM');
  }
}

main().then(() => {
  fs.rmSync(tmp, { recursive: true, force: true });
  console.log('annotator_browser: all checks passed');
}, (e) => fail(e.stack || String(e)));
