// A static server for the example page on 127.0.0.1 (GET and HEAD, nothing outside its folder):
//   node serve.mjs DIR [--port N] [--file PATH]...   each --file is served as /files/NAME too.
import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { basename, extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript',
  '.css': 'text/css', '.wasm': 'application/wasm', '.json': 'application/json', '.map': 'application/json',
  '.woff2': 'font/woff2', '.woff': 'font/woff', '.otf': 'font/otf', '.svg': 'image/svg+xml',
};

// Resolves with the listening server; its address().port is the port (0: any free one).
export function serve(dir, files = [], port = 0) {
  const root = resolve(dir);
  const extra = new Map(files.map((f) => [basename(f), resolve(f)]));
  const server = createServer((req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') return res.writeHead(405).end();
    let path;
    try {
      path = decodeURIComponent(new URL(req.url, 'http://localhost').pathname);
    } catch {
      return res.writeHead(400).end();
    }
    const file = path.startsWith('/files/') ? extra.get(path.slice(7))
      : normalize(join(root, path === '/' ? 'index.html' : path));
    if (!file || !(file === root || file.startsWith(root + sep) || [...extra.values()].includes(file)))
      return res.writeHead(404).end();
    let size;
    try {
      const s = statSync(file);
      if (!s.isFile()) throw new Error('not a file');
      size = s.size;
    } catch {
      return res.writeHead(404).end();
    }
    res.writeHead(200, { 'Content-Type': TYPES[extname(file)] || 'application/octet-stream', 'Content-Length': size });
    if (req.method === 'HEAD') return res.end();
    createReadStream(file).pipe(res);
  });
  return new Promise((done) => server.listen(port, '127.0.0.1', () => done(server)));
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const files = [];
  let port = 8080, dir = null;
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === '--port') port = Number(args[++i]);
    else if (args[i] === '--file') files.push(args[++i]);
    else dir = args[i];
  }
  if (!dir) {
    console.error('usage: node serve.mjs DIR [--port N] [--file PATH]...');
    process.exit(2);
  }
  const server = await serve(dir, files, port);
  const names = files.map((f) => `/files/${basename(f)}`);
  console.log(`serving ${dir} on http://127.0.0.1:${server.address().port}/${names.length ? `?tab=${names[0]}` : ''}`);
}
