// The page's static server (server.mjs) against a root laid out like the repository, with
// symlinks out of it, dotfiles, build folders, traversal and files that fail while served.
// No browser: raw HTTP requests, so the path reaches the server exactly as written.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, symlinkSync, truncateSync, unlinkSync, writeFileSync } from 'node:fs';
import { open } from 'node:fs/promises';
import { Agent, request } from 'node:http';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { APP_PATHS, SECURITY_HEADERS, startServer } from './server.mjs';

const HERE = dirname(fileURLToPath(import.meta.url));
const WASM = Buffer.from([0, 0x61, 0x73, 0x6d, 1, 0, 0, 0]);
const BIG = 1 << 20;
const SECRET = 'root:x:0:0:secret';

let root, outside, server;
/** @param {string} rel @param {string | Buffer} content */
const put = (rel, content) => {
  mkdirSync(dirname(join(root, rel)), { recursive: true });
  writeFileSync(join(root, rel), content);
};

before(async () => {
  root = mkdtempSync(join(tmpdir(), 'server-root-'));
  outside = mkdtempSync(join(tmpdir(), 'server-outside-'));
  writeFileSync(join(outside, 'secret.txt'), SECRET);
  put('index.html', '<!doctype html><title>lab</title>');
  put('www/a.js', 'export const a = 1;\n');
  put('www/empty.js', '');
  put('www/.hidden.js', SECRET);
  put('www/pkg/x.wasm', WASM);
  put('www/big.bin', Buffer.alloc(BIG, 7));
  put('.git/config', SECRET);
  put('.env', SECRET);
  put('target/release/bin', SECRET);
  put('node_modules/x/index.js', SECRET);
  put('src/lib.rs', SECRET);
  put('tests/x.mjs', SECRET);
  put('python/x.py', SECRET);
  put('assets/fonts/f.ttf', SECRET);
  put('artifacts/other.txt', SECRET);
  put('artifacts/hostile-tmp/probe.js', 'self.postMessage(1);\n');
  symlinkSync('a.js', join(root, 'www/alias.js'));
  symlinkSync(join(outside, 'secret.txt'), join(root, 'www/leak.txt'));
  symlinkSync(outside, join(root, 'www/ext'));
  symlinkSync('../.git/config', join(root, 'www/git-link'));
  symlinkSync('../target', join(root, 'www/target-link'));
  symlinkSync('loop', join(root, 'www/loop'));
  execFileSync('mkfifo', [join(root, 'www/fifo')]);
  server = await startServer(root, 0);
});

after(async () => {
  await server?.close();
  rmSync(root, { recursive: true, force: true });
  rmSync(outside, { recursive: true, force: true });
});

/**
 * One request with `path` sent as written (no client-side normalisation).
 * @param {string} path
 * @param {{ method?: string, url?: string, agent?: Agent | false }} [opts] a keep-alive `agent`
 *   waits for the body's announced length (it gives up after 2 s)
 * @returns {Promise<{ status: number, headers: import('node:http').IncomingHttpHeaders, body: Buffer, complete: boolean }>}
 */
function get(path, { method = 'GET', url = server.url, agent = false } = {}) {
  const { port } = new URL(url);
  return new Promise((resolve, reject) => {
    const req = request({ host: '127.0.0.1', port, path, method, agent }, (res) => {
      /** @type {Buffer[]} */
      const chunks = [];
      const timer = setTimeout(() => req.destroy(new Error(`${path}: no end of the response after 2 s`)), 2000);
      res.on('data', (c) => chunks.push(c));
      res.on('error', () => {});
      res.on('close', () => {
        clearTimeout(timer);
        resolve({ status: res.statusCode ?? 0, headers: res.headers, body: Buffer.concat(chunks), complete: res.complete });
      });
    });
    req.on('error', reject);
    req.end();
  });
}

/** @param {import('node:http').IncomingHttpHeaders} headers @param {string} what */
function assertSecurityHeaders(headers, what) {
  for (const [k, v] of Object.entries(SECURITY_HEADERS)) assert.equal(headers[k], v, `${what}: ${k}`);
  assert.equal(headers['cache-control'], 'no-cache', `${what}: cache-control`);
}

/** The server still serves after a bad case. */
async function assertAlive() {
  const res = await get('/www/a.js');
  assert.equal(res.status, 200);
  assert.equal(res.body.toString(), 'export const a = 1;\n');
}

test('listens on 127.0.0.1 only', () => {
  assert.match(server.url, /^http:\/\/127\.0\.0\.1:\d+\/$/);
});

test('the page\'s files: 200 with their bytes, MIME type, length, security headers and no caching', async () => {
  /** @type {[string, string, string | Buffer][]} */
  const cases = [
    ['/', 'text/html; charset=utf-8', '<!doctype html><title>lab</title>'],
    ['/index.html', 'text/html; charset=utf-8', '<!doctype html><title>lab</title>'],
    ['/www/a.js', 'text/javascript; charset=utf-8', 'export const a = 1;\n'],
    ['/www/a.js?instance=3#x', 'text/javascript; charset=utf-8', 'export const a = 1;\n'],
    ['/www/%61.js', 'text/javascript; charset=utf-8', 'export const a = 1;\n'],
    // A symlink that stays among the page's files is followed.
    ['/www/alias.js', 'text/javascript; charset=utf-8', 'export const a = 1;\n'],
    ['/www/pkg/x.wasm', 'application/wasm', WASM],
    ['/www/empty.js', 'text/javascript; charset=utf-8', ''],
  ];
  for (const [path, type, content] of cases) {
    const res = await get(path);
    assert.equal(res.status, 200, path);
    assert.equal(res.headers['content-type'], type, path);
    assert.deepEqual(res.body, Buffer.from(content), path);
    assert.equal(res.headers['content-length'], String(Buffer.from(content).length), path);
    assertSecurityHeaders(res.headers, path);
  }
  const big = await get('/www/big.bin');
  assert.equal(big.status, 200);
  assert.equal(big.headers['content-type'], 'application/octet-stream');
  assert.ok(big.complete && big.body.equals(Buffer.alloc(BIG, 7)), 'a 1 MiB file arrives whole');
  // The in-process default also serves hostile.test.mjs's probe scripts.
  assert.equal((await get('/artifacts/hostile-tmp/probe.js')).status, 200);
});

test('refused: symlinks out of the root, dotfiles, build folders, traversal, bad encoding, other methods', async () => {
  /** @type {[string, number][]} */
  const cases = [
    // Real path outside the root, or inside it but not one of the page's files.
    ['/www/leak.txt', 403],
    ['/www/ext/secret.txt', 403],
    ['/www/git-link', 403],
    ['/www/target-link/release/bin', 403],
    // Not among the page's files.
    ['/.git/config', 404],
    ['/.git/', 404],
    ['/.env', 404],
    ['/www/.hidden.js', 404],
    ['/target/release/bin', 404],
    ['/node_modules/x/index.js', 404],
    ['/src/lib.rs', 404],
    ['/tests/x.mjs', 404],
    ['/python/x.py', 404],
    ['/assets/fonts/f.ttf', 404],
    ['/artifacts/other.txt', 404],
    ['/www/', 404],
    ['/www//a.js', 404],
    ['/www/missing.js', 404],
    ['/www/pkg', 404],
    ['/www/a.js/x', 404],
    ['/www/fifo', 404],
    ['/www/loop', 404],
    // Traversal, plain and encoded: a '..' segment is a dot segment.
    ['/www/../.git/config', 404],
    ['/www/../target/release/bin', 404],
    ['/www/%2e%2e/.git/config', 404],
    ['/www/%2E%2E/%2Egit/config', 404],
    ['/www/%2e%2e/%2e%2e/etc/passwd', 404],
    // An encoded separator, NUL or malformed percent-encoding.
    ['/www/..%2f.git%2fconfig', 400],
    ['/www%2f..%2ftarget/release/bin', 400],
    ['/www/..%5c.git%5cconfig', 400],
    ['/www/a.js%00', 400],
    ['/%zz', 400],
    ['/www/%E0%A4%A', 400],
    ['http://127.0.0.1/www/a.js', 400],
  ];
  for (const [path, status] of cases) {
    const res = await get(path);
    assert.equal(res.status, status, path);
    assertSecurityHeaders(res.headers, path);
    assert.ok(!res.body.toString().includes(SECRET), `${path}: nothing of the file`);
    await assertAlive();
  }
  const post = await get('/www/a.js', { method: 'POST' });
  assert.equal(post.status, 405);
  assert.equal(post.headers.allow, 'GET, HEAD');
  assertSecurityHeaders(post.headers, 'POST');
  assert.ok(server.requests.includes('/%zz') && server.requests.includes('/www/../.git/config'), 'refused requests are recorded too');
});

test('HEAD: the headers of GET, no body', async () => {
  const res = await get('/www/pkg/x.wasm', { method: 'HEAD' });
  assert.equal(res.status, 200);
  assert.equal(res.headers['content-type'], 'application/wasm');
  assert.equal(res.headers['content-length'], String(WASM.length));
  assert.equal(res.body.length, 0);
  assertSecurityHeaders(res.headers, 'HEAD');
  const refused = await get('/.git/config', { method: 'HEAD' });
  assert.equal(refused.status, 404);
  assert.equal(refused.body.length, 0);
  await assertAlive();
});

/** A second server on the same root that opens files with `openFile` instead of fs.promises.open. */
async function withOpen(/** @type {(path: string, flags: number) => Promise<any>} */ openFile, /** @type {(s: Awaited<ReturnType<typeof startServer>>) => Promise<void>} */ body) {
  const s = await startServer(root, 0, { open: openFile });
  try {
    await body(s);
  } finally {
    await s.close();
  }
}

test('a file removed between the check and the open: 404, and the server serves on', async () => {
  await withOpen(async (path, flags) => {
    if (path.endsWith('gone.js')) unlinkSync(path);
    return open(path, flags);
  }, async (s) => {
    put('www/gone.js', 'x');
    const res = await get('/www/gone.js', { url: s.url });
    assert.equal(res.status, 404);
    assertSecurityHeaders(res.headers, 'removed');
    assert.equal((await get('/www/a.js', { url: s.url })).status, 200);
  });
});

test('a file that cannot be read: 500 before any byte, and the server serves on', async () => {
  // Opened write-only: every read fails (EBADF) once the stream starts.
  await withOpen(async (path, flags) => open(path, path.endsWith('a.js') ? 'a' : flags), async (s) => {
    const res = await get('/www/a.js', { url: s.url });
    assert.equal(res.status, 500);
    assert.equal(res.body.toString(), 'internal error: EBADF\n');
    assertSecurityHeaders(res.headers, '500');
    assert.equal((await get('/index.html', { url: s.url })).status, 200);
  });
  await assertAlive();
});

test('a file cut short while served (a rebuild): 500 if nothing was sent, else the response is cut off', async () => {
  let cutTo = 0;
  // After the size is taken, the file shrinks, as when www/pkg is rewritten during a reload.
  const shrinking = async (/** @type {string} */ path, /** @type {number} */ flags) => {
    const fh = await open(path, flags);
    return new Proxy(fh, {
      get(target, key) {
        if (key === 'stat' && path.endsWith('big.bin')) {
          return async () => {
            const stat = await target.stat();
            truncateSync(path, cutTo);
            return stat;
          };
        }
        const value = Reflect.get(target, key);
        return typeof value === 'function' ? value.bind(target) : value;
      },
    });
  };
  await withOpen(shrinking, async (s) => {
    cutTo = 0;
    const empty = await get('/www/big.bin', { url: s.url });
    assert.equal(empty.status, 500);
    assert.equal(empty.body.toString(), 'internal error: /www/big.bin changed while served\n');
    put('www/big.bin', Buffer.alloc(BIG, 7));
    cutTo = 100_000;
    // Over a kept-alive connection: a response merely ended short would leave the client
    // waiting for the rest; cut off, the connection closes.
    const agent = new Agent({ keepAlive: true });
    const cut = await get('/www/big.bin', { url: s.url, agent });
    agent.destroy();
    assert.equal(cut.status, 200);
    assert.equal(cut.headers['content-length'], String(BIG));
    assert.equal(cut.complete, false, 'the response ends before its announced length');
    assert.equal(cut.body.length, cutTo);
    assert.equal((await get('/www/a.js', { url: s.url })).status, 200);
  });
  put('www/big.bin', Buffer.alloc(BIG, 7));
});

test('the command line serves the page\'s files only', async () => {
  assert.deepEqual(APP_PATHS, ['/index.html', '/www/']);
  const child = spawn(process.execPath, [join(HERE, 'server.mjs'), root, '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  try {
    const url = await new Promise((resolve, reject) => {
      let out = '';
      child.stdout.on('data', (d) => {
        out += d;
        const m = out.match(/Platoon Lab: (http:\/\/127\.0\.0\.1:\d+\/)/);
        if (m) resolve(m[1]);
      });
      child.on('exit', (code) => reject(new Error(`server exited with ${code}: ${out}`)));
    });
    const page = await get('/www/pkg/x.wasm', { url });
    assert.equal(page.status, 200);
    assert.equal(page.headers['content-type'], 'application/wasm');
    assertSecurityHeaders(page.headers, 'CLI');
    assert.equal((await get('/artifacts/hostile-tmp/probe.js', { url })).status, 404);
    assert.equal((await get('/www/leak.txt', { url })).status, 403);
  } finally {
    child.kill();
  }
});
