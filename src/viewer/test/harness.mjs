// What the viewer's browser tests share: their `--name value` arguments, and the skip (exit 77)
// when Debian's chromium or src/viewer/node_modules is missing, before playwright-core is
// imported (browser.mjs).
import { existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

export function testArgs() {
  const args = {};
  for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
  return args;
}

// Exits 77 with the reason when the browser or the viewer's node_modules is missing.
export function requireBrowser() {
  const chromium = process.env.FRETHAND_CHROMIUM || '/usr/bin/chromium';
  if (!existsSync(chromium)) {
    console.log(`SKIPPED: ${chromium} is missing (apt-get install chromium)`);
    process.exit(77);
  }
  const here = dirname(fileURLToPath(import.meta.url));
  if (!existsSync(join(here, '..', 'node_modules', 'playwright-core'))) {
    console.log('SKIPPED: src/viewer/node_modules is missing (npm ci in src/viewer)');
    process.exit(77);
  }
}
