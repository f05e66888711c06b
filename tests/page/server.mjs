// A tiny static file server for the page: `./lab serve` runs it, the page tests start it
// in-process on a free port. Serves the page's own files on 127.0.0.1 only, with the right MIME
// type for .wasm (required by WebAssembly.instantiateStreaming) and no caching, so a rebuild is
// picked up on reload. Every response carries SECURITY_HEADERS: the page's
// Content-Security-Policy as a header reaches its module Web Workers too (a worker takes its
// policy from its own script's response, not from index.html's meta tag).
//
// It serves index.html and the files under www/ (www/pkg included), nothing else of the
// repository (.git, target/, node_modules/, ...): no path segment that starts with a dot, no
// file whose real path (symlinks resolved) is outside the root or not one of those. A file is
// read through the descriptor it was checked with; one removed or rewritten while served (a
// rebuild of www/pkg during a reload) gets a 404, a 500 or a cut-off response, and the server
// serves on.
//
// Hand-written rather than sirv 3 or serve-handler 6: both pipe createReadStream into the
// response with no error handler (this server's old crash), neither stops a symlinked directory
// from leading out of the root, and sirv by default lists the files once at start. Either
// would need all of this in front of it.
import { createServer } from 'node:http';
import { constants } from 'node:fs';
import { open, realpath } from 'node:fs/promises';
import { extname, join, relative, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.csv': 'text/csv; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8',
  '.ico': 'image/x-icon',
};

/** The policy of index.html's meta tag, plus what only a header can say (frame-ancestors). */
export const CSP = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self'",
  "connect-src 'self'",
  "img-src 'self' data: blob:",
  "style-src 'self'",
  "object-src 'none'",
  "base-uri 'none'",
  "form-action 'none'",
  "frame-ancestors 'none'",
].join('; ');

/** What a static host of the page should send with every file (docs/ARCHITECTURE.md, "Serving the page"). */
export const SECURITY_HEADERS = {
  'content-security-policy': CSP,
  'x-content-type-options': 'nosniff',
  'referrer-policy': 'no-referrer',
  'cross-origin-opener-policy': 'same-origin',
  'cross-origin-resource-policy': 'same-origin',
};

/** Errors that mean there is no such file (now): a 404, not a 500. */
const MISSING = new Set(['ENOENT', 'ENOTDIR', 'ELOOP']);

/** The page's files: a path ending in `/` covers the files under that folder. */
export const APP_PATHS = ['/index.html', '/www/'];
/** Where hostile.test.mjs writes the scripts it loads into the page (served only in-process). */
export const TEST_PATHS = ['/artifacts/hostile-tmp/'];

/**
 * @typedef {object} ServeOptions
 * @property {string[]} [allow] the paths served (default APP_PATHS and TEST_PATHS; the command
 *   line serves APP_PATHS only)
 * @property {(path: string, flags: number) => Promise<import('node:fs/promises').FileHandle>} [open]
 *   opens a checked file (server.test.mjs replaces it to fail at the worst moment)
 */

/** Serves `root` on 127.0.0.1:`port` (0 = any free port). Resolves to `{ url, close, requests }`;
 *  `requests` lists every path asked for (the tests check nothing unexpected was fetched).
 *  @param {string} root
 *  @param {number} [port]
 *  @param {ServeOptions} [options] */
export async function startServer(root, port = 0, { allow = [...APP_PATHS, ...TEST_PATHS], open: openFile = open } = {}) {
  const base = await realpath(resolve(root));
  /** @type {string[]} */
  const requests = [];
  /** @param {string} path '/'-separated, from the root */
  const allowed = (path) =>
    !path.split('/').some((s) => s.startsWith('.')) &&
    allow.some((p) => (p.endsWith('/') ? path.startsWith(p) && path.length > p.length : path === p));

  /** @param {import('node:http').IncomingMessage} req @param {import('node:http').ServerResponse} res */
  async function serve(req, res) {
    /** @param {number} code @param {string} text @param {Record<string, string>} [extra] */
    const reply = (code, text, extra = {}) => {
      res.writeHead(code, { ...SECURITY_HEADERS, 'content-type': 'text/plain; charset=utf-8', 'cache-control': 'no-cache', ...extra });
      res.end(req.method === 'HEAD' ? undefined : `${text}\n`);
    };
    const raw = (req.url ?? '').split(/[?#]/, 1)[0];
    if (!raw.startsWith('/')) {
      requests.push(raw);
      return reply(400, 'bad request');
    }
    // Each segment decoded on its own: an encoded '/' cannot join or split segments.
    let segments;
    try {
      segments = raw.split('/').slice(1).map(decodeURIComponent);
    } catch {
      requests.push(raw);
      return reply(400, 'bad request: malformed percent-encoding');
    }
    const path = `/${segments.join('/')}`;
    requests.push(path);
    if (segments.some((s) => /[/\\\0]/.test(s))) return reply(400, 'bad request');
    if (req.method !== 'GET' && req.method !== 'HEAD') return reply(405, 'method not allowed', { allow: 'GET, HEAD' });
    const wanted = path === '/' ? '/index.html' : path;
    if (segments.slice(0, -1).includes('') || !allowed(wanted)) return reply(404, `not found: ${path}`);

    let real;
    try {
      real = await realpath(join(base, ...wanted.split('/')));
    } catch (e) {
      if (MISSING.has(e.code)) return reply(404, `not found: ${path}`);
      throw e;
    }
    const inside = relative(base, real);
    if (inside === '..' || inside.startsWith(`..${sep}`) || resolve(base, inside) !== real || !allowed(`/${inside.split(sep).join('/')}`)) {
      return reply(403, `forbidden: ${path}`);
    }

    // O_NOFOLLOW: the checked name cannot have become a symlink since; O_NONBLOCK: a FIFO
    // does not hang the open (it is refused below as not a file).
    let fh;
    try {
      fh = await openFile(real, constants.O_RDONLY | constants.O_NOFOLLOW | constants.O_NONBLOCK);
    } catch (e) {
      if (MISSING.has(e.code)) return reply(404, `not found: ${path}`);
      throw e;
    }
    let size;
    let stream;
    try {
      const stat = await fh.stat();
      if (!stat.isFile()) return reply(404, `not a file: ${path}`);
      size = stat.size;
      if (req.method === 'HEAD' || size === 0) {
        res.writeHead(200, fileHeaders(real, size)).end();
        return;
      }
      // Read through the descriptor just checked, no further than the size announced.
      stream = fh.createReadStream({ start: 0, end: size - 1 });
    } finally {
      if (!stream) await fh.close();
    }
    // The headers wait for the first chunk, so a file that cannot be read answers 500; a file
    // cut short after that (rewritten while served) cuts the response off.
    let sent = 0;
    res.on('close', () => stream.destroy());
    stream.on('error', (e) => fail(res, e));
    stream.on('data', (chunk) => {
      if (!res.headersSent) res.writeHead(200, fileHeaders(real, size));
      sent += chunk.length;
      if (!res.write(chunk)) {
        stream.pause();
        res.once('drain', () => stream.resume());
      }
    });
    stream.on('end', () => (sent === size ? res.end() : fail(res, new Error(`${path} changed while served`))));
  }

  const server = createServer((req, res) => {
    serve(req, res).catch((e) => fail(res, e));
  });
  return new Promise((ok, reject) => {
    server.once('error', reject);
    server.listen(port, '127.0.0.1', () => {
      const address = server.address();
      const actual = typeof address === 'object' && address ? address.port : port;
      ok({
        url: `http://127.0.0.1:${actual}/`,
        requests,
        close: () => new Promise((done) => server.close(done)),
      });
    });
  });
}

/** @param {string} file @param {number} size */
function fileHeaders(file, size) {
  return {
    ...SECURITY_HEADERS,
    'content-type': TYPES[extname(file).toLowerCase()] ?? 'application/octet-stream',
    'content-length': String(size),
    'cache-control': 'no-cache',
  };
}

/** A failure while serving: 500 if nothing was sent yet, else the response is cut off.
 *  @param {import('node:http').ServerResponse} res @param {Error & { code?: string }} e */
function fail(res, e) {
  if (res.headersSent || res.destroyed) {
    res.destroy();
    return;
  }
  res.writeHead(500, { ...SECURITY_HEADERS, 'content-type': 'text/plain; charset=utf-8', 'cache-control': 'no-cache' });
  res.end(`internal error: ${e.code ?? e.message}\n`);
}

// `node server.mjs ROOT [PORT]`
if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const root = process.argv[2] ?? '.';
  const port = Number(process.argv[3] ?? process.env.PORT ?? 8080);
  startServer(root, port, { allow: APP_PATHS }).then(
    ({ url }) => console.log(`Platoon Lab: ${url}   (serving ${resolve(root)}; Ctrl-C stops)`),
    (e) => {
      console.error(`cannot serve on port ${port}: ${e.message}`);
      process.exit(1);
    },
  );
}
