// A TypeScript consumer of the npm package: `tsc --noEmit` (make embed-test) fails when
// the published types (index.d.ts and the generated ones) do not describe this use.
import { Channel, Clip, CompiledClip, CompiledMixer, Cursor, Key, Marker, Player, animationNames, load, version } from 'animcurve';

const ch: Channel = new Channel();
const index: number = ch.insertKey(0, 0);
ch.insertKey(1, 2);
ch.setRules(index, 'flat', 'flat');
ch.setHandle(0, 'out', 0, 0.5);
ch.setHandle(1, 'in', 0, undefined);
ch.setExtrapolation('cycle', 'cycle_offset');
ch.setAntiRegression('keep_ratio');
const value: number = ch.evaluate(0.25) + ch.evaluateLeft(1) + ch.derivative(0.5) + ch.derivativeLeft(1);
const many: Float64Array = ch.evaluateMany(Float64Array.of(0, 0.5), 'derivative');
const cursor: Cursor = new Cursor();
const played: number = ch.sample(cursor, 0.5);
const key: Key = ch.key(0);
const weight: number | undefined = key.weightOut;
const rule: string = key.ruleIn;
const range: Float64Array | undefined = ch.keyRange;

const clip: Clip = load('walk.anim');
const separate: Clip = Clip.fromGltf('walk.gltf', new Uint8Array(), ['walk.bin'], [new Uint8Array()]);
const run: Clip = Clip.fromGltf('walk.gltf', new Uint8Array(), ['walk.bin'], [new Uint8Array()], 'Run');
const picked: Clip = Clip.fromBytes('walk.glb', new Uint8Array(), 'Run');
const animations: string[] = animationNames('walk.glb', new Uint8Array());
const names: string[] = clip.names;
const pose: Float64Array = clip.evaluate(0.5);
const rotations: Float64Array = clip.evaluateRotations(0.5);
const markers: Marker[] = clip.markers;
const player: Player = clip.player(1, 'loop');
const crossed: Marker[] = player.advanceWithEvents(1 / 60);
const root: Float64Array = player.advanceWithRoot(1 / 60, ['hips.Xposition', '', '', '']);
const now: number = player.clipTime;
const compiled: CompiledClip = clip.compile();
const fast: Float32Array = compiled.pose(0.5);
const turns: Float64Array = player.rotations();
const mixer: CompiledMixer = new CompiledMixer(compiled);
const layer: number = mixer.addLayer(compiled) + mixer.addLayer(compiled.instance(), 'additive');
mixer.setWeight(1, 0.5);
mixer.setMask(1, Float64Array.of(1), new Float64Array(0));
mixer.setReferenceTime(1, 0);
const blended: Float32Array = mixer.pose(Float64Array.of(0.25, 0.5));
const text: string = version();

export const used = [separate, run, picked, animations, value, many, played, weight, rule, range, names, pose, rotations, markers, crossed, root, now, fast, turns, layer, blended, text];
