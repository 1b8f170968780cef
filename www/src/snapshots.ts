// Undo steps as snapshots (see history.ts): what one holds (the user lattice's JSON, the pins,
// preservation and falloff), recording one after each finished edit, and restoring one.

import { stopBounce } from './bounce.js';
import type { V3 } from './camera.js';
import { $, input } from './dom.js';
import { applyFalloff, applyPreserve, preserveState, syncLatticeForm } from './form.js';
import { syncGizmo } from './gizmo.js';
import { recordKey } from './take.js';
import { type Snapshot, app } from './state.js';

/** The current edit state. */
export function snapshot(): Snapshot {
  return {
    lattice: app.deformer?.lattice.userJSON() ?? '',
    pins: app.pins.map((p) => ({ source: [...p.source] as V3, vertex: p.vertex })),
    preserve: preserveState(),
    falloff: input('falloff').value,
  };
}

/** Records the current state as an undo step (unless nothing changed). */
export function commit(): void {
  if (app.deformer === null) return;
  app.history.commit(
    snapshot(),
    (a, b) => a.lattice === b.lattice && a.preserve === b.preserve && a.falloff === b.falloff && JSON.stringify(a.pins) === JSON.stringify(b.pins),
  );
  recordKey();
  updateHistoryButtons();
}

/** Restores run one after another, so that quick undos land in the order they were asked. */
let restoring: Promise<void> = Promise.resolve();

/** Brings back snapshot `s` (an undo or redo; null: nothing to go back to). */
export function restore(s: Snapshot | null): Promise<void> {
  restoring = restoring.then(() => restoreNow(s)).catch(() => undefined);
  return restoring;
}

async function restoreNow(s: Snapshot | null): Promise<void> {
  if (s === null || app.deformer === null) return;
  stopBounce();
  await app.quiesce();
  const before = app.deformer.lattice.dims.join('x');
  app.deformer.lattice.load(s.lattice);
  if (app.deformer.lattice.dims.join('x') !== before) {
    app.controls?.select([]);
    syncGizmo();
  }
  app.pins = s.pins.map((p) => ({ source: [...p.source] as V3, vertex: p.vertex }));
  await app.controls?.setPins(app.pins.map((p) => p.source));
  const [on, axes, scope] = s.preserve.split(':') as [string, string, string | undefined];
  input('preserve').checked = on === 'on' && app.closed;
  input('volume-each').checked = scope === 'each';
  for (const a of ['x', 'y', 'z']) input(`axis-${a}`).checked = axes.includes(a);
  applyPreserve();
  input('falloff').value = s.falloff;
  applyFalloff();
  syncLatticeForm();
  app.dirty = true;
  updateHistoryButtons();
}

/** Undo and Redo enabled when there is a step to go to. */
export function updateHistoryButtons(): void {
  $<HTMLButtonElement>('undo').disabled = !app.history.canUndo;
  $<HTMLButtonElement>('redo').disabled = !app.history.canRedo;
}
