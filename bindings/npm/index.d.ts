export * from './pkg/node/animcurve_js';
import { Clip } from './pkg/node/animcurve_js';
/**
 * Read the file at `path` as a Clip (its content picks the format: .anim, BVH, .acz, glTF, .usda, a .csv table);
 * `walk.glb#Run` or `walk.glb#2` picks another of a glTF's animations.
 */
export function load(path: string): Clip;
