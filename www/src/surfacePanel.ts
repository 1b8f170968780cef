// The panel of the surface mode: the Mesh / Surface switch, examples and files in and out, the
// edit settings (scale, extent, preservation), undo / redo and clearing the pins.

import { Surface } from 'isovol';
import { $, input, select } from './dom.js';
import { download } from './files.js';
import { app } from './state.js';
import { clearPins, openSurface, setSurfaceMode, showSurfaceReadouts, surf, surfaceUndo } from './surfaceMode.js';

/** A picked or dropped `.surface.json` (opens in the surface mode). */
export function openSurfaceFile(file: File): Promise<void> {
  return openSurface(async () => Surface.load(await file.text()), file.name);
}

export function wireSurfacePanel(): void {
  $('mode-mesh').addEventListener('click', () => void setSurfaceMode(false));
  $('mode-surface').addEventListener('click', () => void setSurfaceMode(true));
  select('surface-example').addEventListener('change', () => {
    const key = select('surface-example').value;
    select('surface-example').value = '';
    // The sphere at n = 15 keeps drags interactive (its default n is the same; named for clarity).
    if (key === 'cube' || key === 'vase') void openSurface(() => Surface.example(key), key);
    else if (key === 'sphere') void openSurface(() => Surface.example('sphere', { n: 15 }), 'sphere');
  });
  const fileIn = input('surface-file');
  $('surface-open').addEventListener('click', () => fileIn.click());
  fileIn.addEventListener('change', () => {
    const f = fileIn.files?.[0];
    if (f !== undefined) void openSurfaceFile(f);
    fileIn.value = '';
  });
  // The control net drawn is the chosen scale's.
  select('surface-scale').addEventListener('change', () => (app.redraw = true));
  input('surface-preserve').addEventListener('change', showSurfaceReadouts);
  $('surface-undo').addEventListener('click', () => void surfaceUndo(false));
  $('surface-redo').addEventListener('click', () => void surfaceUndo(true));
  $('surface-clear-pins').addEventListener('click', clearPins);
  $('surface-export-json').addEventListener('click', () => {
    if (surf.surface !== null) download(surf.surface.surfaceJSON(), `${surf.name}.surface.json`, 'application/json');
  });
  $('surface-export-obj').addEventListener('click', () => {
    if (surf.surface !== null) download(surf.surface.export('obj', 6), `${surf.name}.obj`, 'application/octet-stream');
  });
}
