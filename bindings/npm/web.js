// The browser's (and bundlers') entry: call `await init()` once before anything else
// (it fetches animcurve_js_bg.wasm beside this file, or takes `{ module_or_path }`).
export * from './pkg/web/animcurve_js.js';
export { default as init } from './pkg/web/animcurve_js.js';
