export * from './pkg/node/animcurve_js';
import { Clip } from './pkg/node/animcurve_js';
/** Read the file at `path` as a Clip (its content picks the format: .anim, BVH, .acz, glTF, .usda). */
export function load(path: string): Clip;
