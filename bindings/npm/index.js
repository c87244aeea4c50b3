'use strict';
// Node's entry: the WebAssembly core (loaded synchronously) and `load(path)`.
const fs = require('node:fs');
const path = require('node:path');
const core = require('./pkg/node/animcurve_js.js');

/**
 * Read the file at `path` as a Clip (its content picks the format); a `.gltf`'s buffer
 * files are read from its folder.
 */
function load(file) {
  const name = String(file);
  const bytes = fs.readFileSync(name);
  const uris = core.externalBufferUris(bytes);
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
