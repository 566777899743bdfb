// Builds the example page into OUTDIR: src/main.js bundled by esbuild (with three.js and the
// viewer's take.js/stage.js from src/viewer, whose `npm ci` provides esbuild and three), the
// frethand package's module and .wasm (NPM_DIR: build-wasm/npm of scripts/build_wasm.sh),
// alphaTab's distribution (its worker, worklet, font and soundfont, from this folder's `npm ci`)
// and the shipped Baseline model.   node build.mjs NPM_DIR OUTDIR
import { cpSync, copyFileSync, existsSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, '..', '..');
const viewer = join(root, 'src', 'viewer');
const [npmDir, out] = process.argv.slice(2).map((p) => p && resolve(p));
if (!npmDir || !out) {
  console.error('usage: node build.mjs NPM_DIR OUTDIR');
  process.exit(2);
}
for (const [path, why] of [[join(npmDir, 'frethand_wasm.wasm'), 'run scripts/build_wasm.sh'],
  [join(viewer, 'node_modules', 'esbuild'), 'npm ci in src/viewer'],
  [join(here, 'node_modules', '@coderline', 'alphatab'), 'npm ci in examples/web']]) {
  if (!existsSync(path)) {
    console.error(`${path} is missing: ${why}`);
    process.exit(1);
  }
}
const { build } = createRequire(join(viewer, 'package.json'))('esbuild');
mkdirSync(out, { recursive: true });
await build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  format: 'esm',
  target: 'es2022',
  minify: true,
  sourcemap: true,
  legalComments: 'linked',
  alias: { frethand: join(npmDir, 'frethand.mjs') },
  nodePaths: [join(viewer, 'node_modules')], // one three.js for the page and the viewer's modules
  external: ['@coderline/alphatab', 'node:*'],
  outfile: join(out, 'main.js'),
  logLevel: 'warning',
});
for (const f of ['index.html', 'style.css']) copyFileSync(join(here, f), join(out, f));
copyFileSync(join(npmDir, 'frethand_wasm.wasm'), join(out, 'frethand_wasm.wasm'));
cpSync(join(here, 'node_modules', '@coderline', 'alphatab', 'dist'), join(out, 'alphatab'), { recursive: true });
mkdirSync(join(out, 'models'), { recursive: true });
copyFileSync(join(root, 'weights_tool', 'models', 'baseline.fhm'), join(out, 'models', 'baseline.fhm'));
