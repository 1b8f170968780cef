// Takes on the page: with Record on, every finished edit (each undo step) becomes a key of the
// lattice at its wall-clock time (or 1 s after the last); Play previews the take live on the
// page; Export animation bakes it with the npm package's `d.bakeAsync` (a progress bar while
// the samples are solved, Cancel to stop) into a glTF animation of volume-exact morph targets,
// and Save writes the `.take.json`.

import type { Take, TakeKey } from 'isovol';
import { stopBounce } from './bounce.js';
import { $, describeError, input, notice, setText } from './dom.js';
import { download } from './files.js';
import { app } from './state.js';

type Point = [number, number, number];

/** The take being recorded (or the last one): its lattice at the start and its keys. */
interface Recording {
  lattice: string;
  keys: TakeKey[];
  /** `performance.now()` at the first key. */
  t0: number;
}

let recording: Recording | null = null;
let recordingOn = false;

/** Playback: when it started and the lattice points it restores when it stops. */
let playing: { t0: number; base: Float64Array } | null = null;

const triples = (flat: Float64Array): Point[] => {
  const out: Point[] = [];
  for (let i = 0; i + 2 < flat.length; i += 3) out.push([flat[i]!, flat[i + 1]!, flat[i + 2]!]);
  return out;
};

/** Starts or stops recording; starting records the current lattice as the first key (time 0). */
export function toggleRecord(): void {
  if (app.deformer === null) return;
  stopPlay();
  recordingOn = !recordingOn;
  if (recordingOn) {
    const points = triples(app.deformer.lattice.points());
    recording = { lattice: app.deformer.lattice.userJSON(), keys: [{ time: 0, points }], t0: performance.now() };
  }
  showTake();
}

/** A lattice file's JSON without its points: its frame, basis and dimensions. */
const shape = (json: string): string => {
  const l = JSON.parse(json) as Record<string, unknown>;
  delete l.points;
  return JSON.stringify(l);
};

/** After a finished edit: one more key when recording (a re-embedded lattice ends the take). */
export function recordKey(): void {
  if (!recordingOn || recording === null || app.deformer === null) return;
  const points = triples(app.deformer.lattice.points());
  const last = recording.keys[recording.keys.length - 1]!;
  if (shape(app.deformer.lattice.userJSON()) !== shape(recording.lattice)) {
    recordingOn = false;
    notice('Recording stopped: the lattice was re-embedded (the take poses the one it started on).', 'warn');
    return showTake();
  }
  if (JSON.stringify(points) === JSON.stringify(last.points)) return;
  const time = input('record-even').checked ? last.time + 1 : Math.max((performance.now() - recording.t0) / 1000, last.time + 0.001);
  recording.keys.push({ time, points });
  showTake();
}

/** Forgets the take (a new mesh or lattice: its keys pose another one). */
export function clearTake(): void {
  stopPlay();
  recording = null;
  recordingOn = false;
  showTake();
}

/** The recorded take as the package bakes it (null: none, or a single key). */
export function recordedTake(): Take | null {
  if (recording === null || recording.keys.length < 2) return null;
  return { format: 'isovol.take', version: 1, name: `${app.meshName} take`, lattice: JSON.parse(recording.lattice) as Take['lattice'], keys: recording.keys };
}

function showTake(): void {
  const take = recording;
  const record = $<HTMLButtonElement>('record');
  record.classList.toggle('on', recordingOn);
  record.setAttribute('aria-pressed', String(recordingOn));
  record.textContent = recordingOn ? '■ Stop' : '● Record';
  const n = take?.keys.length ?? 0;
  const seconds = n > 0 ? take!.keys[n - 1]!.time : 0;
  setText('take-keys', n === 0 ? 'no take recorded' : `${n} key${n === 1 ? '' : 's'} over ${seconds.toFixed(2)} s${recordingOn ? ' · recording' : ''}`);
  const ready = recordedTake() !== null && !recordingOn;
  for (const id of ['export-animation', 'save-take', 'play-take']) $<HTMLButtonElement>(id).disabled = !ready;
  $('play-take').classList.toggle('on', playing !== null);
}

/** The bake running now (Cancel aborts it). */
let baking: AbortController | null = null;

/** Bakes the recorded take and downloads it as `<mesh>-take.glb`, with a progress bar. */
export async function exportAnimation(): Promise<void> {
  const take = recordedTake();
  if (take === null || app.deformer === null || baking !== null) return;
  stopPlay();
  await app.whenIdle();
  const bar = $<HTMLProgressElement>('bake-progress');
  const cancel = $<HTMLButtonElement>('cancel-bake');
  const exportButton = $<HTMLButtonElement>('export-animation');
  baking = new AbortController();
  bar.hidden = false;
  bar.removeAttribute('value');
  cancel.hidden = false;
  exportButton.disabled = true;
  setText('take-status', `baking ${take.keys.length} keys…`);
  try {
    const bytes = await app.deformer.bakeAsync(take, {
      signal: baking.signal,
      onProgress: ({ solved, planned }) => {
        bar.max = planned;
        bar.value = solved;
        setText('take-status', `solving sample ${solved} of ${planned}…`);
      },
    });
    const r = app.deformer.bakeReport!;
    download(bytes, `${app.meshName}-take.glb`, 'model/gltf-binary');
    setText(
      'take-status',
      `baked ${r.samples} samples in ${(r.solveMs + r.measureMs + r.writeMs).toFixed(0)} ms · volume ${r.worstSampleError.toExponential(1)} at samples, ${r.worstBlendError.toExponential(1)} between`,
    );
  } catch (e) {
    if (baking.signal.aborted) {
      setText('take-status', 'bake cancelled');
    } else {
      setText('take-status', '');
      notice(`Export animation failed: ${describeError(e)}`, 'error');
    }
  } finally {
    baking = null;
    bar.hidden = true;
    cancel.hidden = true;
    exportButton.disabled = recordedTake() === null;
  }
}

/** Stops the bake running now, if one is. */
export function cancelBake(): void {
  baking?.abort(new DOMException('the bake was cancelled', 'AbortError'));
}

/** Downloads the recorded take as `.take.json`. */
export function saveTake(): void {
  const take = recordedTake();
  if (take !== null) download(JSON.stringify(take), `${app.meshName}.take.json`, 'application/json');
}

/** Plays the take on the page (live, looping) or stops it. */
export function togglePlay(): void {
  if (playing !== null) return stopPlay();
  if (recordedTake() === null || app.deformer === null) return;
  stopBounce();
  playing = { t0: performance.now(), base: app.deformer.lattice.points() };
  app.playing = true;
  showTake();
}

/** Ends playback (if any) and puts the lattice back. */
export function stopPlay(): void {
  if (playing === null) return;
  app.deformer?.lattice.setPoints(playing.base);
  playing = null;
  app.playing = false;
  app.dirty = true;
  showTake();
}

/** Advances playback to `now` (ms): the keys' points interpolated linearly, looping. */
export function playFrame(now: number): void {
  const take = recordedTake();
  if (playing === null || take === null || app.deformer === null) return;
  const keys = take.keys;
  const end = keys[keys.length - 1]!.time;
  const t = ((now - playing.t0) / 1000) % end;
  let k = 0;
  while (k + 2 < keys.length && keys[k + 1]!.time <= t) k++;
  const [a, b] = [keys[k]!, keys[k + 1]!];
  const s = Math.min(Math.max((t - a.time) / (b.time - a.time), 0), 1);
  const flat = new Float64Array(3 * a.points!.length);
  a.points!.forEach((p, i) => {
    for (let c = 0; c < 3; c++) flat[3 * i + c] = p[c]! + (b.points![i]![c]! - p[c]!) * s;
  });
  app.deformer.lattice.setPoints(flat);
  app.dirty = true;
}
