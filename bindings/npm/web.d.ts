export * from './pkg/web/animcurve_js';
export { default as init } from './pkg/web/animcurve_js';
