// Shared set-up for the page tests: the static server and Debian's Chromium through
// playwright-core, with the flags this machine needs, recording console errors and every
// request that leaves the page's origin.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer } from './server.mjs';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const ARTIFACTS = join(ROOT, 'artifacts');

export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--disable-dev-shm-usage',
];

/** Starts the server and a browser. `lab.open(hash)` gives a fresh page with its records. */
export async function startLab({ extraArgs = [] } = {}) {
  const server = await startServer(ROOT, 0);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: [...CHROMIUM_ARGS, ...extraArgs],
  });
  mkdirSync(ARTIFACTS, { recursive: true });
  const origin = new URL(server.url).origin;
  return {
    server,
    browser,
    async open(hash = '', { viewport = { width: 1600, height: 1000 } } = {}) {
      const context = await browser.newContext({ viewport, acceptDownloads: true });
      const page = await context.newPage();
      const errors = [];
      const foreign = [];
      page.on('console', (msg) => {
        if (msg.type() === 'error') errors.push(msg.text());
      });
      page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
      context.on('request', (req) => {
        const url = req.url();
        if (!url.startsWith(origin) && !url.startsWith('blob:') && !url.startsWith('data:')) {
          foreign.push(url);
        }
      });
      const t0 = Date.now();
      await page.goto(`${server.url}index.html${hash}`);
      return { page, context, errors, foreign, t0 };
    },
    async close() {
      await browser.close();
      await server.close();
    },
  };
}

export function screenshotPath(name) {
  return join(ARTIFACTS, `${name}.png`);
}
