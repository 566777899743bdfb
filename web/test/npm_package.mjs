// CTest `wasm_npm`: `npm pack` of the staged package (build-wasm/npm), installed offline into an
// empty folder, runs the Node example of its README on a tab and prints its notes and F1.
// Usage: node npm_package.mjs --package DIR --model baseline.fhm --tab TAB --workdir DIR
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';

const args = process.argv.slice(2);
const option = (name) => {
  const i = args.indexOf(name);
  if (i < 0 || i + 1 >= args.length) throw new Error(`missing ${name}`);
  return args[i + 1];
};
const packageDir = resolve(option('--package')), model = resolve(option('--model'));
const tab = resolve(option('--tab')), workdir = resolve(option('--workdir'));
if (!existsSync(join(packageDir, 'frethand_wasm.wasm'))) {
  console.error(`${packageDir}: no WebAssembly build; run scripts/build_wasm.sh`);
  process.exit(1);
}
rmSync(workdir, { recursive: true, force: true });
const app = join(workdir, 'app');
mkdirSync(app, { recursive: true });
const run = (command, commandArgs, cwd) =>
  execFileSync(command, commandArgs, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });

const packed = JSON.parse(run('npm', ['pack', packageDir, '--json', '--pack-destination', workdir,
  '--loglevel=error'], workdir))[0];
const files = packed.files.map((f) => f.path).sort();
const expected = ['README.md', 'frethand.d.ts', 'frethand.mjs', 'frethand_wasm.mjs', 'frethand_wasm.wasm', 'package.json'];
let failures = 0, passed = 0;
const check = (ok, text) => {
  console.log(`${ok ? 'ok' : 'FAIL'}   ${text}`);
  if (ok) ++passed;
  else ++failures;
};
check(JSON.stringify(files) === JSON.stringify(expected), `the tarball ${packed.filename} holds ${files.join(', ')}`);

writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'app', private: true, type: 'module' }));
run('npm', ['install', '--offline', '--no-audit', '--no-fund', '--loglevel=error', join(workdir, packed.filename)], app);
const readme = readFileSync(join(packageDir, 'README.md'), 'utf8');
const example = /```js\n([\s\S]*?)```/.exec(readme);
check(Boolean(example), 'the README has a js example');
writeFileSync(join(app, 'example.mjs'), example[1]);
const output = run('node', ['example.mjs', model, tab], app);
process.stdout.write(output);
const notes = /^(\d+) notes, ([\d.]+) s, tuning ((?:\d+ ?)+)$/m.exec(output);
const take = /^(\d+) frames, F1 ([\d.]+), glTF (\d+) bytes$/m.exec(output);
check(notes && Number(notes[1]) > 0, 'the example lists the notes and tuning');
check(take && Number(take[2]) > 0.5 && Number(take[3]) > 10000, 'the example performs, evaluates and exports the take');
console.log(`${passed} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
