// @brief Browser test of the viewer on a served .glb: it loads, the timeline moves the hand,
// and screenshots are not blank and differ between two frames. Prints a JSON report of what
// it measured (for the C++ test to check against the file's known contents) and exits
// non-zero on the first failed check.
// Usage: node scripts/browser_test.mjs --url PAGE_URL [--out-dir DIR]
import { inflateSync } from 'node:zlib';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { launch, openViewer } from './browser.mjs';

/// Decodes an 8-bit RGB/RGBA non-interlaced PNG (what Chromium writes) to {width, height, rgba}.
export function decodePng(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) throw new Error('not a PNG');
  let pos = 8;
  let width = 0, height = 0, colorType = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos);
    const type = buf.toString('latin1', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      colorType = data[9];
      if (data[8] !== 8 || data[12] !== 0 || (colorType !== 2 && colorType !== 6)) {
        throw new Error('unsupported PNG layout');
      }
    } else if (type === 'IDAT') idat.push(data);
    pos += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const out = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? line[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      let p;
      if (filter === 0) p = 0;
      else if (filter === 1) p = a;
      else if (filter === 2) p = b;
      else if (filter === 3) p = (a + b) >> 1;
      else {
        const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      line[i] = (line[i] + p) & 0xff;
    }
    for (let x = 0; x < width; x++) {
      for (let k = 0; k < 3; k++) out[(y * width + x) * 4 + k] = line[x * bpp + k];
      out[(y * width + x) * 4 + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    prev = line;
  }
  return { width, height, rgba: out };
}

/// Fraction of pixels that differ from `bg` by more than 24 in any channel.
function foreground(img, bg) {
  let n = 0;
  for (let i = 0; i < img.rgba.length; i += 4) {
    if (Math.max(...[0, 1, 2].map((k) => Math.abs(img.rgba[i + k] - bg[k]))) > 24) n++;
  }
  return n / (img.width * img.height);
}

/// Fraction of pixels that differ between two pictures of the same size.
function difference(a, b) {
  let n = 0;
  for (let i = 0; i < a.rgba.length; i += 4) {
    if (Math.max(...[0, 1, 2].map((k) => Math.abs(a.rgba[i + k] - b.rgba[i + k]))) > 24) n++;
  }
  return n / (a.width * a.height);
}

function check(cond, message) {
  if (!cond) throw new Error(message);
}

async function main() {
  const argv = process.argv.slice(2);
  const arg = (name) => {
    const i = argv.indexOf(`--${name}`);
    return i >= 0 ? argv[i + 1] : undefined;
  };
  const url = arg('url');
  const outDir = arg('out-dir');
  check(url, 'usage: browser_test.mjs --url PAGE_URL [--out-dir DIR]');
  const report = {};
  const { context, close } = await launch({ width: 640, height: 480 });
  try {
    // 1. With the UI: the page loads the file; the timeline slider moves the hand.
    const { page } = await openViewer(context, url);
    const v = await page.evaluate(() => {
      const g = window.gearsViewer;
      return { numFrames: g.numFrames, fps: g.fps, hands: g.hands(), objects: g.objects(),
               markers: g.markers(), figures: Object.keys(g.figures()) };
    });
    Object.assign(report, v);
    check(v.numFrames > 1 && v.hands.length > 0, `expected an animated hand, got ${JSON.stringify(v)}`);
    const hand = v.hands[0];
    const last = v.numFrames - 1;
    const atFrame = async (f) => {
      // Drive the real control: set the slider and fire its input event, as a drag does.
      await page.evaluate((n) => {
        const el = document.getElementById('timeline');
        el.value = String(n);
        el.dispatchEvent(new Event('input', { bubbles: true }));
      }, f);
      return page.evaluate(([name, object]) => {
        const g = window.gearsViewer;
        return { frame: g.frame, vertex0: g.handVertex(name, 0), box: g.handBox(name),
                 object: g.objectPosition(object),
                 label: document.getElementById('frame-label').textContent };
      }, [hand, v.objects[0]]);
    };
    report.first = await atFrame(0);
    report.last = await atFrame(last);
    // The camera frames the whole clip: every frame's meshes are in the picture, and the clip
    // as a whole covers a good part of it (not a speck in a wide view).
    const rects = [];
    for (const f of [0, Math.floor(last / 2), last]) {
      rects.push(await page.evaluate((n) => { window.gearsViewer.setFrame(n);
                                              return window.gearsViewer.screenRect(); }, f));
    }
    report.screenRects = rects;
    check(rects.every((r) => r.min.every((x) => x >= -1) && r.max.every((x) => x <= 1)),
          `content leaves the picture: ${JSON.stringify(rects)}`);
    const span = (i) => Math.max(...rects.map((r) => r.max[i])) - Math.min(...rects.map((r) => r.min[i]));
    report.coverage = (span(0) * span(1)) / 4;  // of the picture's area, by the clip's rectangle
    check(report.coverage > 0.25, `the clip covers too little of the picture (${report.coverage})`);
    // The close-up of the shown frame (the "frame" button, key f) fills more of the picture
    // with its meshes, still all in view; "clip" (key c) gives the clip's view back.
    const area = (r) => ((r.max[0] - r.min[0]) * (r.max[1] - r.min[1])) / 4;
    const fit = (id) => page.evaluate((button) => {
      document.getElementById(button).click();
      return window.gearsViewer.screenRect();
    }, id);
    const closeRect = await fit('fit-frame');
    const clipRect = await fit('fit-clip');
    report.closeUp = { clip: area(rects[2]), close: area(closeRect) };
    check(closeRect.min.every((x) => x >= -1) && closeRect.max.every((x) => x <= 1),
          `the close-up leaves the picture: ${JSON.stringify(closeRect)}`);
    // Fitted to the frame's meshes alone, they are larger than in the clip's view. (This clip
    // travels little, so not by much: 1.06x, with the last frame's box where it is; before the
    // viewer held the mixer at the clip's end, the last frame showed the first frame's box.)
    check(area(closeRect) > 1.02 * area(rects[2]), `the close-up is no closer: ${JSON.stringify(report.closeUp)}`);
    check(Math.abs(area(clipRect) - area(rects[2])) < 1e-6, 'the clip view did not come back');
    check(report.first.frame === 0 && report.last.frame === last, 'the timeline did not set the frame');
    check(report.last.label.startsWith(`${last} /`), `frame label is "${report.last.label}"`);
    const moved = Math.hypot(...report.first.vertex0.map((x, i) => x - report.last.vertex0[i]));
    report.vertexMoved = moved;
    check(moved > 1e-4, `hand vertex 0 did not move between frame 0 and ${last} (${moved} m)`);

    // Play advances time by itself.
    await page.evaluate(() => { window.gearsViewer.setFrame(0); window.gearsViewer.play(); });
    await page.waitForFunction(() => window.gearsViewer.frame > 0, null, { timeout: 10000 });
    await page.evaluate(() => window.gearsViewer.pause());

    // 2. Without the UI: screenshots of two frames are not blank and differ.
    const shots = [];
    for (const f of [0, last]) {
      const u = new URL(url);
      u.searchParams.set('ui', '0');
      u.searchParams.set('frame', String(f));
      const { page: p } = await openViewer(context, u.toString());
      const png = await p.screenshot({ type: 'png' });
      if (outDir) writeFileSync(join(outDir, `viewer_frame_${f}.png`), png);
      shots.push(decodePng(png));
    }
    const bg = [0xf2, 0xf2, 0xf0];
    report.foreground = shots.map((s) => foreground(s, bg));
    report.difference = difference(shots[0], shots[1]);
    check(shots[0].width === 640 && shots[0].height === 480, 'screenshot has the wrong size');
    check(report.foreground.every((f) => f > 0.002), `a screenshot is blank: ${report.foreground}`);
    check(report.difference > 0.0005, `frames 0 and ${last} look the same (${report.difference})`);
    report.ok = true;
  } finally {
    console.log(JSON.stringify(report));
    await close();
  }
}

main().catch((e) => {
  console.error(`browser_test: ${e.message}`);
  process.exit(1);
});
