// Renders eye_view.png and side_view.png beside each report.json given, from the job's glTF
// (posture.glb), in ONE headless Chromium session: the viewer's three.js draws the scene
// (viewer/render/views.js), SwiftShader gives WebGL without a GPU or display. scripts/pictures.sh
// is the entry point (it checks the prerequisites first); mkp_study and scripts/solve.sh call it.
//
//   node scripts/render_views.mjs [options] DIR...
//   node scripts/render_views.mjs [options] --stdin
//     DIR           a directory with report.json and posture.glb (a study job, a solve's output)
//     --stdin       the directories come one a line on stdin, each drawn as soon as it arrives,
//                   until end of input (mkp_study starts the browser at its start and feeds it
//                   every job that ends, so that the pictures are drawn while other jobs run)
//     --glb FILE    the glTF to use instead of DIR/posture.glb (one DIR only; .glb or .gltf)
//     --title TEXT  the pictures' title (one DIR only; default: "<target> / <manikin>" for a
//                   study job, else the report's scene name)
//     --size WxH    pixels of each picture (default 640x480)
//     --chromium P  the browser (default: $MKP_CHROMIUM, else /usr/bin/chromium)
//     --modules D   the node_modules holding three and playwright-core (default viewer/node_modules)
//     --quiet       only the summary line
// Exit: 0 every picture written; 1 some job could not be drawn (one line each, the others are
// drawn); 2 bad input; 77 the renderer is not available here (one line "pictures skipped: why").
import { createRequire } from 'module';
import fs from 'fs';
import path from 'path';
import readline from 'readline';
import { fileURLToPath } from 'url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..');
const die = (code, msg) => { console.error(msg); process.exit(code); };
// Not an error of the input, only "no pictures": the caller goes on without them.
const skip = (why) => { console.log(`pictures skipped: ${why}`); process.exit(77); };
const usage = 'usage: render_views.mjs [--glb FILE] [--title TEXT] [--size WxH] [--chromium PATH] [--modules DIR] [--quiet] DIR... | --stdin';

const opt = { size: '640x480', chromium: process.env.MKP_CHROMIUM || '/usr/bin/chromium', modules: path.join(root, 'viewer/node_modules') };
const dirs = [];
for (let i = 2; i < process.argv.length; i++) {
  const a = process.argv[i];
  if (a === '-h' || a === '--help') {
    const text = fs.readFileSync(fileURLToPath(import.meta.url), 'utf8').split('\n');
    console.log(text.slice(0, text.findIndex((l) => l.startsWith('import'))).map((l) => l.replace(/^\/\/ ?/, '')).join('\n'));
    process.exit(0);
  }
  if (a === '--quiet') { opt.quiet = true; continue; }
  if (a === '--stdin') { opt.stdin = true; continue; }
  if (['--glb', '--title', '--size', '--chromium', '--modules'].includes(a)) {
    if (i + 1 >= process.argv.length) die(2, `render_views: ${a} needs a value\n${usage}`);
    opt[a.slice(2)] = process.argv[++i];
    continue;
  }
  if (a.startsWith('-')) die(2, `render_views: unknown option '${a}'\n${usage}`);
  dirs.push(path.resolve(a));
}
if (opt.stdin ? dirs.length : !dirs.length) die(2, usage);
if ((opt.glb || opt.title) && dirs.length !== 1) die(2, 'render_views: --glb and --title take exactly one DIR');
const size = /^(\d{2,4})x(\d{2,4})$/.exec(opt.size);
if (!size) die(2, `render_views: --size needs WxH in pixels, got '${opt.size}'`);
const [width, height] = [Number(size[1]), Number(size[2])];

/// What is missing to draw DIR, or '' (the glTF: the study's --no-gltf, solve.sh without one).
function lacks(dir, glb) {
  if (!fs.existsSync(path.join(dir, 'report.json'))) return 'no report.json';
  if (!fs.existsSync(glb)) return `no ${path.basename(glb)}`;
  return '';
}
const jobs = dirs.map((dir) => ({ dir, glb: opt.glb ? path.resolve(opt.glb) : path.join(dir, 'posture.glb') }));
for (const j of jobs) { const why = lacks(j.dir, j.glb); if (why) die(2, `render_views: ${j.dir}: ${why}`); }

if (!fs.existsSync(opt.chromium)) skip(`${opt.chromium} is missing (apt-get install chromium)`);
for (const p of ['three/build/three.module.js', 'playwright-core/package.json']) {
  if (!fs.existsSync(path.join(opt.modules, p))) skip(`${path.join(opt.modules, p.split('/')[0])} is missing (scripts/setup.sh runs npm ci in viewer/)`);
}
const require = createRequire(path.join(opt.modules, 'noop.js'));
const { chromium } = require('playwright-core');

const t0 = Date.now();
let browser;
try {
  // SwiftShader: WebGL in software, no GPU, no display; the flags the viewer's browser test uses.
  browser = await chromium.launch({
    executablePath: opt.chromium, headless: true, timeout: 60000,
    args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--no-first-run'],
  });
} catch (e) {
  skip(`chromium did not start: ${String(e.message || e).split('\n')[0]}`);
}
const started = (Date.now() - t0) / 1000;

// Every request the page makes is answered from disk here; nothing reaches a network.
const origin = 'http://mkp-render.invalid';
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json', '.bin': 'application/octet-stream' };
const mounts = { page: path.join(root, 'viewer/render'), three: path.join(opt.modules, 'three') };
let failed = 0, drawn = 0, busy = 0;
try {
  const context = await browser.newContext({ viewport: { width, height } });
  await context.route('**/*', (route) => {
    const url = new URL(route.request().url());
    const [, mount, ...rest] = url.pathname.split('/');
    const base = url.origin === origin ? mounts[mount] : undefined;
    const file = base && path.resolve(base, decodeURIComponent(rest.join('/')));
    if (!file || !file.startsWith(base + path.sep) || !fs.existsSync(file)) return route.abort();
    return route.fulfill({ status: 200, contentType: types[path.extname(file)] || 'application/octet-stream', body: fs.readFileSync(file) });
  });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${origin}/page/views.html`);
  await page.waitForFunction(() => window.__views && window.__views.ready, null, { timeout: 30000 });
  const webgl = await page.evaluate(() => !!document.querySelector('canvas').getContext('webgl2'));
  if (!webgl) throw new Error('no WebGL in this Chromium (SwiftShader missing?)');
  const ready = (Date.now() - t0) / 1000;

  const draw = async (i, j) => {
    const t1 = Date.now();
    try {
      const why = lacks(j.dir, j.glb);
      if (why) throw new Error(why);
      mounts[`job${i}`] = path.dirname(j.glb);
      const report = JSON.parse(fs.readFileSync(path.join(j.dir, 'report.json'), 'utf8'));
      const parts = j.dir.split(path.sep);
      const title = opt.title || (parts.length >= 3 && parts[parts.length - 3] === 'jobs'
        ? `${parts[parts.length - 2]} / ${parts[parts.length - 1]}` : String(report.scene || path.basename(j.dir)));
      const glbUrl = `${origin}/job${i}/${encodeURIComponent(path.basename(j.glb))}`;
      const out = await page.evaluate((a) => window.__views.render(a), { glb: glbUrl, report, title, width, height });
      delete mounts[`job${i}`];
      // Written under a temporary name and renamed: a reader never sees half a picture.
      for (const [name, b64] of [['eye_view.png', out.eye.png], ['side_view.png', out.side.png]]) {
        const tmp = path.join(j.dir, `.${name}.tmp`);
        fs.writeFileSync(tmp, Buffer.from(b64, 'base64'));
        fs.renameSync(tmp, path.join(j.dir, name));
      }
      drawn++;
      busy += Date.now() - t1;
      if (!opt.quiet) {
        const hi = out.eye.highlighted.length ? `, hidden by ${out.eye.highlighted.join(', ')}` : '';
        console.log(`pictures: ${j.dir}: eye_view.png, side_view.png (${((Date.now() - t1) / 1000).toFixed(2)} s${hi})`);
      }
    } catch (e) {
      failed++;
      const why = errors.length ? errors.splice(0).join('; ') : String(e.message || e).split('\n')[0];
      console.error(`render_views: ${j.dir}: ${why}`);
    }
  };
  if (opt.stdin) {
    let i = 0;
    for await (const line of readline.createInterface({ input: process.stdin, crlfDelay: Infinity })) {
      const dir = line.trim();
      if (dir) await draw(i++, { dir: path.resolve(dir), glb: path.join(path.resolve(dir), 'posture.glb') });
    }
  } else {
    for (const [i, j] of jobs.entries()) await draw(i, j);
  }
  const total = (Date.now() - t0) / 1000;
  // Per job: the time spent drawing it (in --stdin mode the wall time also holds the waits).
  const n = drawn + failed, each = drawn ? busy / 1000 / drawn : 0;
  console.log(`pictures: ${drawn} of ${n} job(s) in ${total.toFixed(1)} s ` +
    `(browser ${started.toFixed(1)} s, page ${(ready - started).toFixed(1)} s, ${each.toFixed(2)} s per job)`);
} catch (e) {
  console.error(`render_views: ${String(e.message || e).split('\n')[0]}`);
  failed++;
} finally {
  await browser.close();
}
process.exit(failed ? 1 : 0);
