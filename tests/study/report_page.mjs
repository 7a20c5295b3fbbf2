// Opens a study's report.html in headless Chromium (playwright-core, Debian's chromium) from the
// file system, with the network cut off, and checks the page. Exit 0: every check passed; 1: a
// check failed; 77: Chromium could not start (the C++ driver turns that into a skip).
//   node report_page.mjs --page FILE --chromium PATH --modules DIR --profile DIR
//                        --targets A,B,... --manikins M1,M2,...
import { createRequire } from 'module';
import path from 'path';
import { pathToFileURL } from 'url';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const require = createRequire(path.join(args.modules, 'noop.js'));
const { chromium } = require('playwright-core');

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}

let context;
try {
  context = await chromium.launchPersistentContext(args.profile, {
    executablePath: args.chromium, headless: true, offline: true,
    args: ['--no-sandbox', '--disable-gpu', '--allow-file-access-from-files'],
  });
} catch (e) {
  console.error(`chromium did not start: ${e.message.split('\n')[0]}`);
  process.exit(77);
}
const page = await context.newPage();
const foreign = [];
page.on('request', (r) => { if (!r.url().startsWith('file:')) foreign.push(r.url()); });
await page.goto(pathToFileURL(args.page).href, { waitUntil: 'load' });
// Lazy images below the fold load once scrolled into view.
await page.evaluate(() => window.scrollTo(0, document.body.scrollHeight));
await page.waitForTimeout(300);

const targets = args.targets.split(','), manikins = args.manikins.split(',');
const info = await page.evaluate(() => {
  const rows = [...document.querySelectorAll('#results tbody tr')];
  return {
    title: document.querySelector('h1')?.textContent ?? '',
    header: [...document.querySelectorAll('#results thead th')].map((th) => th.textContent),
    rows: rows.map((tr) => ({
      target: tr.dataset.target,
      cells: [...tr.querySelectorAll('td')].map((td) => ({
        manikin: td.dataset.manikin, cls: td.className, text: td.textContent,
        color: getComputedStyle(td).backgroundColor,
      })),
    })),
    images: [...document.querySelectorAll('#results img')].map((img) => ({ alt: img.alt, src: img.src, ok: img.complete && img.naturalWidth > 0 })),
    summary: [...document.querySelectorAll('#summary li')].map((li) => li.textContent),
  };
});
check(info.title.startsWith('Study: '), `title '${info.title}'`);
check(info.rows.length === targets.length, `one row per target (${info.rows.length} of ${targets.length})`);
info.rows.forEach((row, i) => {
  check(row.target === targets[i], `row ${i} is target ${targets[i]} (${row.target})`);
  check(row.cells.length === manikins.length, `row ${row.target}: a cell per manikin (${row.cells.length})`);
  row.cells.forEach((cell, j) => {
    check(cell.manikin === manikins[j], `cell ${row.target}/${manikins[j]} present (${cell.manikin})`);
    check(['acceptable', 'uncomfortable', 'not_solved'].includes(cell.cls), `cell ${row.target}/${cell.manikin} has a verdict (${cell.cls})`);
    check(cell.color !== 'rgba(0, 0, 0, 0)' && cell.color !== 'rgb(255, 255, 255)', `cell ${row.target}/${cell.manikin} coloured (${cell.color})`);
  });
});
check(info.rows.find((r) => r.target === 'behind_wall')?.cells.every((c) => c.cls === 'not_solved' && c.text.includes('max ticks')), 'behind_wall: not solved, with its reason');
// A top view, an eye view and a side view per job (the study ran with its pictures).
for (const alt of ['top view', 'eye view', 'side view']) {
  const imgs = info.images.filter((i) => i.alt === alt);
  check(imgs.length === targets.length * manikins.length, `a ${alt} per job (${imgs.length})`);
}
check(info.images.every((i) => i.ok), 'every picture loaded from the job directories');
check(info.summary.some((s) => s.startsWith('No manikin of the family can see: behind_wall')), 'summary names the target nobody sees');
check(info.summary.some((s) => s.startsWith('Worst comfort per target')), 'summary gives the worst comfort');
check(foreign.length === 0, `no request leaves the file system (${foreign.join(' ')})`);
await context.close();
process.exit(failures ? 1 : 0);
