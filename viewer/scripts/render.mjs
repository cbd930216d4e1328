// @brief Pictures of chosen frames of a .glb, taken by headless Chromium on the viewer.
// Usage: node scripts/render.mjs --url PAGE_URL --out OUT.png [--frames 0,30,60] [--size 960x720]
//        [--view clip|close]
// PAGE_URL opens the file (e.g. http://127.0.0.1:P/?file=/model.glb, as `gears render` serves
// it). One frame gives one picture; several frames give one horizontal strip, left to right.
import { renameSync, writeFileSync } from 'node:fs';
import { launch, openViewer } from './browser.mjs';

function parseArgs(argv) {
  const out = { frames: '0', size: '960x720', view: 'clip' };
  for (let i = 0; i < argv.length; i += 2) {
    const key = argv[i].replace(/^--/, '');
    if (!['url', 'out', 'frames', 'size', 'view'].includes(key) || argv[i + 1] === undefined) {
      throw new Error(`unknown or incomplete option ${argv[i]}`);
    }
    out[key] = argv[i + 1];
  }
  if (!out.url || !out.out) throw new Error('--url and --out are required');
  if (!['clip', 'close'].includes(out.view)) throw new Error(`--view must be clip or close, got ${out.view}`);
  const m = /^(\d+)x(\d+)$/.exec(out.size);
  if (!m) throw new Error(`--size must be WIDTHxHEIGHT, got ${out.size}`);
  out.width = Number(m[1]);
  out.height = Number(m[2]);
  out.frames = out.frames.split(',').map((s) => {
    if (!/^\d+$/.test(s.trim())) throw new Error(`--frames must be comma-separated frame numbers, got ${s}`);
    return Number(s);
  });
  return out;
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const url = new URL(args.url);
  url.searchParams.set('ui', '0');
  url.searchParams.set('frame', String(args.frames[0]));
  if (args.view === 'close') url.searchParams.set('view', 'close');
  const { context, close } = await launch({ width: args.width, height: args.height });
  try {
    const { page } = await openViewer(context, url.toString());
    const numFrames = await page.evaluate(() => window.gearsViewer.numFrames);
    for (const f of args.frames) {
      if (f >= numFrames) throw new Error(`frame ${f} is past the last frame (${numFrames - 1})`);
    }
    // Draw each frame and paste it into a strip on a 2-D canvas, in the page.
    const dataUrl = await page.evaluate(
      ({ frames, width, height }) => {
        const strip = document.createElement('canvas');
        strip.width = width * frames.length;
        strip.height = height;
        const ctx = strip.getContext('2d');
        const gl = document.querySelector('canvas');
        frames.forEach((f, i) => {
          window.gearsViewer.setFrame(f);
          ctx.drawImage(gl, i * width, 0, width, height);
        });
        return strip.toDataURL('image/png');
      },
      { frames: args.frames, width: args.width, height: args.height },
    );
    const png = Buffer.from(dataUrl.slice(dataUrl.indexOf(',') + 1), 'base64');
    const tmp = `${args.out}.tmp-${process.pid}`;
    writeFileSync(tmp, png);
    renameSync(tmp, args.out); // atomic: a reader never sees half a picture
    console.log(`render: wrote ${args.out} (${args.frames.length} frame(s), ${png.length} bytes)`);
  } finally {
    await close();
  }
}

main().catch((e) => {
  console.error(`render: ${e.message}`);
  process.exit(1);
});
