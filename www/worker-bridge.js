// The worker protocol in one place (after squoosh's worker bridge, without its library). A
// worker declares one table of methods, `METHODS = {name: (msg) => result}` (www/worker.js,
// www/ngsim-worker.js), each typed by JSDoc: its request (`msg`, with the request's `id`) and
// its result. `serve` is the one dispatch: `{type, id, ...request}` in, `METHODS[type](msg)`
// run, `{type: 'result', id, result}` out, or `{type: 'error', id, error}` (an unknown type
// names itself). The page's client (www/worker-client.js) sends a request by the method's
// name and is typed from the same table: `client.request('ngsim-lane', {fileId, ...})`
// resolves to what the method returned. Progress (`progress`, `ngsim-progress`) is posted by
// the method while it runs; a message without `id` (a cancel) has no reply.

/** Results to be sent with these buffers transferred (moved, not copied). */
/** @type {WeakMap<object, ArrayBufferLike[]>} */
const TRANSFERS = new WeakMap();

/**
 * Marks `result` to be sent with `buffers` transferred; returns it unchanged.
 * @template {object} T
 * @param {T} result
 * @param {ArrayBufferLike[]} buffers
 * @returns {T}
 */
export function transfer(result, buffers) {
  TRANSFERS.set(result, buffers);
  return result;
}

/**
 * Answers one request with the method of its type: posts the result, or throws (the caller
 * posts the error in its words).
 * @param {any} scope the worker's global scope
 * @param {Record<string, (msg: any) => any>} methods
 * @param {{type: string, id?: number}} msg
 */
export async function serve(scope, methods, msg) {
  const method = Object.hasOwn(methods, msg.type) ? methods[msg.type] : undefined;
  if (!method) throw new Error(`unknown message type ${msg.type}`);
  const result = await method(msg);
  if (msg.id === undefined) return;
  const buffers = result !== null && typeof result === 'object' ? TRANSFERS.get(result) ?? [] : [];
  scope.postMessage({ type: 'result', id: msg.id, result }, buffers);
}
