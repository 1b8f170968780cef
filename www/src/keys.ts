// The page's keyboard shortcuts: Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y undo and redo, Ctrl+A selects
// every node, F frames. Typing in a field is left alone. The gizmo's keys (X / Y / Z lock an
// axis, Escape cancels or clears) are LatticeControls' own. In the surface mode only undo / redo
// (of the surface's own history) and F apply.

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
  } else if (k === 'a' && (e.ctrlKey || e.metaKey) && app.deformer !== null) {
    e.preventDefault();
    app.controls?.select(Array.from({ length: app.deformer.lattice.nodeCount }, (_, i) => i));
  } else if (k === 'f' && !e.ctrlKey && !e.metaKey) {
    frameAll();
    app.redraw = true;
  }
}
