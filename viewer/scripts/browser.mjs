// @brief Starts Debian's Chromium through playwright-core with the flags this project uses
// (headless, no GPU, no network beyond the page's own server) and a fresh profile folder.
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const CHROMIUM = process.env.GEARS_CHROMIUM || '/usr/bin/chromium';

/// Returns {context, close}; `context` is a persistent context on a new --user-data-dir.
export async function launch({ width = 960, height = 720 } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'gears-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width, height },
    deviceScaleFactor: 1,
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      // WebGL without a GPU: Chromium's software renderer must be allowed explicitly.
      '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader',
    ],
  });
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

/// Opens `url` and waits until window.gearsViewer is ready; throws on a viewer error.
export async function openViewer(context, url, timeout = 60000) {
  const page = context.pages()[0] || (await context.newPage());
  const logs = [];
  page.on('console', (m) => logs.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
  await page.goto(url, { waitUntil: 'load', timeout });
  try {
    await page.waitForFunction(() => window.gearsViewer && window.gearsViewer.ready, null, { timeout });
  } catch (e) {
    throw new Error(`viewer did not become ready: ${e.message}\n${logs.join('\n')}`);
  }
  const error = await page.evaluate(() => window.gearsViewer.error);
  if (error) throw new Error(`viewer: ${error}\n${logs.join('\n')}`);
  return { page, logs };
}
