// Opens a mission report (report.html with its 3D view) in headless Chromium (Debian's
// `chromium`) from file:// and fails on any console error, uncaught exception or failed load,
// on a view that does not report ready, or on a blank canvas. Talks the DevTools protocol over
// --remote-debugging-pipe (no npm package needed).
//   node check_report.cjs REPORT_HTML [SCREENSHOT_PNG]
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const zlib = require('zlib');
const { spawn } = require('child_process');

const report = path.resolve(process.argv[2] || '');
const shotPath = process.argv[3];
if (!fs.existsSync(report)) { console.error(`FAIL: no report at ${report}`); process.exit(2); }
const chromium = process.env.POSE_CHROMIUM || '/usr/bin/chromium';
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'pose-chromium-'));
const args = ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-dev-shm-usage',
  `--user-data-dir=${profile}`, '--remote-debugging-pipe', '--window-size=1280,1200', 'about:blank'];
const browser = spawn(chromium, args, { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
let stderr = '';
browser.stderr.on('data', (d) => { stderr += d; });

const failures = [];
let nextId = 1, inbox = '';
const pending = new Map(), listeners = [];
browser.stdio[4].on('data', (chunk) => {
  inbox += chunk.toString('utf8');
  let end;
  while ((end = inbox.indexOf('\0')) >= 0) {
    const msg = JSON.parse(inbox.slice(0, end));
    inbox = inbox.slice(end + 1);
    if (msg.id && pending.has(msg.id)) {
      const { resolve, reject } = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) reject(new Error(`${msg.error.message} (${msg.error.code})`)); else resolve(msg.result);
    } else if (msg.method) {
      for (const l of listeners) l(msg);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  browser.stdio[3].write(JSON.stringify({ id, method, params, sessionId }) + '\0');
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** Decodes an 8-bit RGB or RGBA PNG (what captureScreenshot returns). */
function decodePng(buf) {
  let pos = 8, width = 0, height = 0, channels = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), type = buf.toString('ascii', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('screenshot PNG: not 8-bit non-interlaced');
      channels = { 2: 3, 6: 4 }[data[9]];
      if (!channels) throw new Error(`screenshot PNG: colour type ${data[9]}`);
    } else if (type === 'IDAT') {
      idat.push(data);
    }
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels, out = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? out[y * stride + x - channels] : 0;
      const b = y > 0 ? out[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? out[(y - 1) * stride + x - channels] : 0;
      let v = line[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      out[y * stride + x] = v & 255;
    }
  }
  return { width, height, channels, pixels: out };
}

async function main() {
  const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
  const { sessionId } = await send('Target.attachToTarget', { targetId, flatten: true });
  listeners.push((m) => {
    if (m.sessionId !== sessionId) return;
    if (m.method === 'Runtime.consoleAPICalled' && (m.params.type === 'error' || m.params.type === 'assert')) {
      failures.push('console.error: ' + m.params.args.map((a) => a.value ?? a.description).join(' '));
    } else if (m.method === 'Runtime.exceptionThrown') {
      const d = m.params.exceptionDetails;
      failures.push('uncaught: ' + (d.exception && d.exception.description ? d.exception.description : d.text));
    } else if (m.method === 'Log.entryAdded' && m.params.entry.level === 'error') {
      failures.push(`browser log: ${m.params.entry.text} ${m.params.entry.url || ''}`);
    }
  });
  await send('Runtime.enable', {}, sessionId);
  await send('Log.enable', {}, sessionId);
  await send('Page.enable', {}, sessionId);
  await send('Page.navigate', { url: 'file://' + report }, sessionId);
  const evaluate = async (expr) => (await send('Runtime.evaluate', { expression: expr, returnByValue: true, awaitPromise: true }, sessionId)).result.value;

  let status = null;
  for (let k = 0; k < 240 && !(status && (status.ready || status.error)); ++k) {
    await sleep(250);
    status = await evaluate('window.POSE_VIEW3D_STATUS || null');
  }
  if (!status || !status.ready) failures.push('the 3D view did not report ready: ' + JSON.stringify(status));
  // A suite report picks among runs: show the last one (the view is disposed and mounted again).
  const picked = await evaluate(`(() => { const p = document.getElementById('view3d-run'); if (!p || p.options.length < 2) return null;
    p.selectedIndex = p.options.length - 1; p.dispatchEvent(new Event('change')); return p.value; })()`);
  if (picked !== null) {
    await sleep(100);
    status = null;
    for (let k = 0; k < 240 && !(status && (status.ready || status.error)); ++k) {
      await sleep(250);
      status = await evaluate('window.POSE_VIEW3D_STATUS || null');
    }
    if (!status || !status.ready) failures.push(`the 3D view of ${picked} did not report ready: ` + JSON.stringify(status));
    console.log('picked run ' + picked);
  }
  // Scrub the time slider (half way, then the end) as a user would.
  const scrub = await evaluate(`(() => { const s = document.querySelector('#view3d input[type=range]'); if (!s) return 'no slider';
    s.value = s.max / 2; s.dispatchEvent(new Event('input')); s.value = s.max; s.dispatchEvent(new Event('input')); return 'ok'; })()`);
  if (scrub !== 'ok') failures.push('time slider: ' + scrub);

  // The canvas must show the scene: many colours, most pixels away from the background.
  const rect = await evaluate(`(() => { const c = document.querySelector('#view3d canvas'); if (!c) return null;
    c.scrollIntoView(); const r = c.getBoundingClientRect(); return {x: r.x + scrollX, y: r.y + scrollY, width: r.width, height: r.height}; })()`);
  if (!rect || rect.width < 100 || rect.height < 100) {
    failures.push('no canvas in #view3d: ' + JSON.stringify(rect));
  } else {
    await sleep(300);
    const shot = await send('Page.captureScreenshot', { format: 'png', clip: { ...rect, scale: 1 }, captureBeyondViewport: true }, sessionId);
    const png = Buffer.from(shot.data, 'base64');
    if (shotPath) fs.writeFileSync(shotPath, png);
    const img = decodePng(png);
    // The background is the most frequent colour; count the pixels clearly away from it.
    const n = img.width * img.height, counts = new Map();
    for (let i = 0; i < n; ++i) {
      const o = i * img.channels, rgb = (img.pixels[o] << 16) | (img.pixels[o + 1] << 8) | img.pixels[o + 2];
      counts.set(rgb, (counts.get(rgb) || 0) + 1);
    }
    let bgRgb = 0, most = -1;
    for (const [rgb, k] of counts) if (k > most) { most = k; bgRgb = rgb; }
    const bg = [bgRgb >> 16, (bgRgb >> 8) & 255, bgRgb & 255], colours = counts;
    let away = 0;
    for (let i = 0; i < n; ++i) {
      const o = i * img.channels;
      if (Math.abs(img.pixels[o] - bg[0]) + Math.abs(img.pixels[o + 1] - bg[1]) + Math.abs(img.pixels[o + 2] - bg[2]) > 30) ++away;
    }
    console.log(`canvas ${img.width} x ${img.height}: ${colours.size} colours, ${(100 * away / n).toFixed(1)} % of pixels off the background`);
    if (colours.size < 50 || away < 0.05 * n) failures.push(`blank canvas: ${colours.size} colours, ${away} of ${n} pixels drawn`);
  }
  console.log('3D view status: ' + JSON.stringify(status));
}

main()
  .catch((e) => failures.push('check_report: ' + (e.stack || e)))
  .finally(async () => {
    const exited = new Promise((r) => browser.once('exit', r));
    try { await Promise.race([send('Browser.close'), sleep(3000)]); } catch (e) { /* already gone */ }
    if (browser.exitCode === null) {
      await Promise.race([exited, sleep(5000)]);
      if (browser.exitCode === null) browser.kill('SIGKILL');
    }
    try { fs.rmSync(profile, { recursive: true, force: true, maxRetries: 5 }); } catch (e) { /* left in the temp folder */ }
    if (failures.length) {
      for (const f of failures) console.error('FAIL: ' + f);
      if (/error/i.test(stderr) && failures.some((f) => f.startsWith('check_report'))) console.error(stderr.slice(-2000));
      process.exit(1);
    }
    console.log(`report: ${report} opens without errors and draws its 3D view`);
    process.exit(0);
  });
