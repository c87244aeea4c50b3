'use strict';
// Node's entry: the WebAssembly core (loaded synchronously) and `load(path)`.
const fs = require('node:fs');
const path = require('node:path');
const core = require('./pkg/node/animcurve_js.js');

/** The files a `.gltf` (JSON) names for its buffers; none for any other content. */
function externalBuffers(bytes) {
  const start = bytes.findIndex((b) => b !== 0x20 && b !== 0x0a && b !== 0x0d && b !== 0x09 && b !== 0xef && b !== 0xbb && b !== 0xbf);
  if (start < 0 || bytes[start] !== 0x7b) return [];
  try {
    const buffers = JSON.parse(bytes.subarray(start).toString('utf8')).buffers;
    if (!Array.isArray(buffers)) return [];
    return buffers.map((b) => b && b.uri).filter((u) => typeof u === 'string' && !u.startsWith('data:'));
  } catch {
    return []; // not JSON: the core says what it is
  }
}

/**
 * Read the file at `path` as a Clip (its content picks the format); a `.gltf`'s buffer
 * files are read from its folder.
 */
function load(file) {
  const name = String(file);
  const bytes = fs.readFileSync(name);
  const uris = externalBuffers(bytes);
  if (uris.length === 0) return core.Clip.fromBytes(name, bytes);
  const files = uris.map((uri) => {
    const where = path.join(path.dirname(name), decodeURIComponent(uri));
    try {
      return fs.readFileSync(where);
    } catch (e) {
      throw new Error(`${name}: its buffer file '${uri}' cannot be read (${e.message})`);
    }
  });
  return core.Clip.fromGltf(name, bytes, uris, files);
}

module.exports = { ...core, load };
