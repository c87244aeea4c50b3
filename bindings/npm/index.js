'use strict';
// Node's entry: the WebAssembly core (loaded synchronously) and `load(path)`.
const fs = require('node:fs');
const core = require('./pkg/node/animcurve_js.js');

/** Read the file at `path` as a Clip (its content picks the format). */
function load(path) {
  return core.Clip.fromBytes(String(path), fs.readFileSync(path));
}

module.exports = { ...core, load };
