// The panel's form and the deformer: settings read from the controls and applied (lattice
// options, preservation, falloff), and the controls brought in line with the state.

import type { V3 } from './camera.js';
import { describeError, input, notice, select, setText } from './dom.js';
import { app } from './state.js';

/** The lattice asked for by the Lattice section (dims, basis and degree, knots). */
export function latticeOptionsFromForm(): { dims: [number, number, number]; basis: 'bspline' | 'bernstein'; degree?: number; knots: 'uniform' | 'clamped' } {
  const dims: [number, number, number] = [
    Number(input('dim-u').value),
    Number(input('dim-v').value),
    Number(input('dim-w').value),
  ];
  const basis = select('basis').value;
  const knots = select('knots').value === 'clamped' ? 'clamped' : 'uniform';
  if (basis === 'bernstein') return { dims, basis: 'bernstein', knots };
  return { dims, basis: 'bspline', degree: Number(basis.replace('bspline', '')), knots };
}

/** Whether drags move the surface (else the lattice's control points). */
export function surfaceMode(): boolean {
  return select('mode').value === 'surface';
}

/** The preservation controls as one string, e.g. `on:xz` (a snapshot field). */
export function preserveState(): string {
  const scope = input('volume-each').checked ? 'each' : 'total';
  return `${input('preserve').checked ? 'on' : 'off'}:${['x', 'y', 'z'].filter((a) => input(`axis-${a}`).checked).join('')}:${scope}`;
}

/** Preservation on/off and its axes, from the controls (off on a mesh that is not closed). */
export function applyPreserve(): void {
  if (app.deformer === null) return;
  const on = input('preserve').checked && app.closed;
  const axes = ['x', 'y', 'z'].filter((a) => input(`axis-${a}`).checked).join('');
  try {
    app.deformer.preserve = (on && axes !== '' ? axes : 'none') as never;
    app.deformer.volumeScope = input('volume-each').checked ? 'each' : 'total';
  } catch (e) {
    notice(describeError(e), 'error');
  }
  app.dirty = true;
}

/** The falloff slider's node weights, centred on the last drag (else the selection, the view). */
export function applyFalloff(): void {
  if (app.deformer === null) return;
  const r = Number(input('falloff').value);
  setText('falloff-value', r > 0 ? `${r.toFixed(2)} × diagonal` : 'off (global)');
  if (r > 0) {
    const c = app.falloffCenter ?? selectionCenter() ?? app.camera.target;
    app.deformer.weights({ falloff: { center: c, radius: r * app.restDiagonal } });
  } else {
    app.deformer.weights({});
  }
  app.dirty = true;
}

/** Centre of the selected control points (null without a selection). */
export function selectionCenter(): V3 | null {
  const d = app.deformer;
  const sel = d?.lattice.selection;
  if (d === null || sel === undefined || sel.length === 0) return null;
  const pts = d.lattice.points();
  const c: V3 = [0, 0, 0];
  for (const n of sel) for (let a = 0; a < 3; a++) c[a] = (c[a] as number) + (pts[3 * n + a] as number) / sel.length;
  return c;
}

/** The selection's centre in the numeric fields (not the one being typed in) and its count. */
export function syncNumeric(): void {
  const c = selectionCenter();
  const count = app.deformer?.lattice.selection.length ?? 0;
  for (const [a, id] of ['x', 'y', 'z'].entries()) {
    const el = input(`num-${id}`);
    el.disabled = c === null;
    if (document.activeElement !== el) el.value = c === null ? '' : (c[a] as number).toPrecision(6);
  }
  setText('selection', count === 0 ? 'no control points selected' : `${count} control point${count === 1 ? '' : 's'} selected`);
}

/** The dims fields from the current lattice (after an undo or a loaded lattice). */
export function syncLatticeForm(): void {
  if (app.deformer === null) return;
  const [u, v, w] = app.deformer.lattice.dims;
  input('dim-u').value = String(u);
  input('dim-v').value = String(v);
  input('dim-w').value = String(w);
}
