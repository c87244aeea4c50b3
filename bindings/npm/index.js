'use strict';
// Node's entry: the WebAssembly core (loaded synchronously) and `load(path)`.
const fs = require('node:fs');
const path = require('node:path');
const core = require('./pkg/node/animcurve_js.js');

/**
 * Read the file at `path` as a Clip (its content picks the format); a `.gltf`'s buffer
 * files are read from its folder. `walk.glb#Run` (a name) or `walk.glb#2` (an index)
 * picks another of a glTF's animations, when no file has that whole name (as the
 * command line reads clip paths).
 */
function load(file) {
  let name = String(file);
  let animation;
  const mark = name.lastIndexOf('#');
  if (mark >= 0 && !fs.existsSync(name)) {
    animation = name.slice(mark + 1);
    name = name.slice(0, mark);
  }
  const bytes = fs.readFileSync(name);
  const uris = core.externalBufferUris(bytes);
  if (uris.length === 0) return core.Clip.fromBytes(name, bytes, animation);
  const files = uris.map((uri) => {
    const where = path.join(path.dirname(name), decodeURIComponent(uri));
    try {
      return fs.readFileSync(where);
    } catch (e) {
      throw new Error(`${name}: its buffer file '${uri}' cannot be read (${e.message})`);
    }
  });
  return core.Clip.fromGltf(name, bytes, uris, files, animation);
}

module.exports = { ...core, load };
