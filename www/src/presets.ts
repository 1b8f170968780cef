// The Presets section: twist, bend, taper and squash along an axis, with an amount slider.

import type { PresetName } from 'isovol';
import { stopBounce } from './bounce.js';
import { input, select, setText } from './dom.js';
import { commit } from './snapshots.js';
import { app } from './state.js';

// Slider moves re-apply the preset to the points it started from (points only: a structural
// `load` would have to wait for the update in flight).
export function onPresetInput(): void {
  if (app.deformer === null) return;
  stopBounce();
  app.presetBase ??= app.deformer.lattice.points();
  const name = select('preset').value as PresetName;
  const amount = Number(input('preset-amount').value);
  setText('preset-value', presetLabel(name, amount));
  app.deformer.lattice.setPoints(app.presetBase);
  app.deformer.lattice.preset(name, select('preset-axis').value as 'x' | 'y' | 'z', amount);
  app.dirty = true;
}

/** The slider let go: one undo step for the whole slide. */
export function onPresetChange(): void {
  app.presetBase = null;
  commit();
}

const presetRanges: Record<PresetName, [number, number, number, number]> = {
  // min, max, step, neutral
  twist: [-180, 180, 1, 0],
  bend: [-120, 120, 1, 0],
  taper: [0.2, 2, 0.01, 1],
  squash: [0.3, 2.5, 0.01, 1],
};

function presetLabel(name: PresetName, amount: number): string {
  return name === 'twist' || name === 'bend' ? `${amount.toFixed(0)}°` : `× ${amount.toFixed(2)}`;
}

/** Another preset picked (or a new lattice): the slider's range, at the neutral amount. */
export function onPresetKind(): void {
  const name = select('preset').value as PresetName;
  const [min, max, step, neutral] = presetRanges[name];
  const el = input('preset-amount');
  Object.assign(el, { min: String(min), max: String(max), step: String(step) });
  el.value = String(neutral);
  app.presetBase = null;
  setText('preset-value', presetLabel(name, neutral));
}
