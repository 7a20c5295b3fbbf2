// Pixel statistics of PNG pictures, as JSON on stdout, for render_test.cpp to judge:
//   node picture_stats.mjs FILE...
// Per file: width, height, luminance variance, and the pixels of the two colours the pictures
// promise (viewer/render/views.js): the target's pure red (count, centroid) and the blocking
// parts' magenta (count).
import fs from 'fs';

import { decodePng } from '../support/png.mjs';

const out = {};
for (const file of process.argv.slice(2)) {
  const { width, height, px } = decodePng(fs.readFileSync(file));
  let n = 0, sum = 0, sum2 = 0, red = 0, rx = 0, ry = 0, magenta = 0;
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const i = (y * width + x) * 3, r = px[i], g = px[i + 1], b = px[i + 2];
      const l = 0.299 * r + 0.587 * g + 0.114 * b;
      n++; sum += l; sum2 += l * l;
      if (r > 200 && g < 50 && b < 50) { red++; rx += x; ry += y; }
      if (r > 120 && b > 120 && g < 60 && Math.abs(r - b) < 40) magenta++;
    }
  }
  const mean = sum / n;
  out[file] = { width, height, variance: sum2 / n - mean * mean, red, red_x: red ? rx / red : null, red_y: red ? ry / red : null, magenta };
}
console.log(JSON.stringify(out));
