// Keyboard shortcuts: Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y undo and redo, X / Y / Z lock an axis
// (again to unlock), Esc clears, Ctrl+A selects all, F frames. Typing in a field is left alone.
// In the surface mode only undo / redo (of the surface's own history) and F apply.

import { setText } from './dom.js';
import { syncNumeric } from './form.js';
import { restore } from './snapshots.js';
import { app } from './state.js';
import { frameSurface, surf, surfaceUndo } from './surfaceMode.js';
import { frameAll } from './view.js';

export function onKey(e: KeyboardEvent): void {
  const target = e.target as HTMLElement | null;
  if (target !== null && (target.tagName === 'INPUT' || target.tagName === 'SELECT') && (target as HTMLInputElement).type !== 'checkbox' && (target as HTMLInputElement).type !== 'range') return;
  const k = e.key.toLowerCase();
  if (surf.active) {
    // The surface mode has its own history; the lattice's keys do not apply to it.
    if ((e.ctrlKey || e.metaKey) && (k === 'z' || k === 'y')) {
      e.preventDefault();
      void surfaceUndo(e.shiftKey || k === 'y');
    } else if (k === 'f') frameSurface();
    return;
  }
  if ((e.ctrlKey || e.metaKey) && k === 'z') {
    e.preventDefault();
    void restore(e.shiftKey ? app.history.redo() : app.history.undo());
  } else if ((e.ctrlKey || e.metaKey) && k === 'y') {
    e.preventDefault();
    void restore(app.history.redo());
  } else if (k === 'x' || k === 'y' || k === 'z') {
    const a = 'xyz'.indexOf(k);
    app.axisLock = app.axisLock === a ? -1 : a;
    setText('axis-lock', app.axisLock < 0 ? 'free (view plane)' : `locked to ${k.toUpperCase()}`);
    app.redraw = true;
  } else if (k === 'escape') {
    app.axisLock = -1;
    setText('axis-lock', 'free (view plane)');
    app.selection.clear();
    syncNumeric();
    app.redraw = true;
  } else if (k === 'a' && (e.ctrlKey || e.metaKey) && app.deformer !== null) {
    e.preventDefault();
    app.selection = new Set(Array.from({ length: app.deformer.lattice.nodeCount }, (_, i) => i));
    syncNumeric();
    app.redraw = true;
  } else if (k === 'f') {
    frameAll();
    app.redraw = true;
  }
}
