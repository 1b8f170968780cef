// The panel's controls, the hidden file inputs and the view as a drop target, each wired to
// what it does. Every finished change is one undo step (`commit`).

import { startBounce, stopBounce } from './bounce.js';
import { cancelBake, exportAnimation, saveTake, toggleRecord, togglePlay } from './take.js';
import type { V3 } from './camera.js';
import { $, describeError, fileInput, input, latticeInput, notice, select, viewport } from './dom.js';
import { download, exportMesh, loadLatticeFile } from './files.js';
import { applyFalloff, applyPreserve, latticeOptionsFromForm, selectionCenter } from './form.js';
import { pinsFromGizmo, syncGizmo } from './gizmo.js';
import { loadFile, loadSample, meshFile } from './load.js';
import { onPresetChange, onPresetInput, onPresetKind } from './presets.js';
import { commit, restore } from './snapshots.js';
import { app } from './state.js';
import { setSurfaceMode } from './surfaceMode.js';
import { openSurfaceFile } from './surfacePanel.js';

export function wirePanel(): void {
  fileInput.addEventListener('change', () => {
    const files = [...(fileInput.files ?? [])];
    const f = meshFile(files);
    if (f !== undefined) void loadFile(f, files);
    fileInput.value = '';
  });
  latticeInput.addEventListener('change', () => {
    const f = latticeInput.files?.[0];
    if (f !== undefined) void loadLatticeFile(f);
    latticeInput.value = '';
  });
  viewport.addEventListener('dragover', (e) => {
    e.preventDefault();
    viewport.classList.add('dropping');
  });
  viewport.addEventListener('dragleave', () => viewport.classList.remove('dropping'));
  viewport.addEventListener('drop', (e) => {
    e.preventDefault();
    viewport.classList.remove('dropping');
    const files = [...(e.dataTransfer?.files ?? [])];
    const f = meshFile(files);
    if (f === undefined) return;
    if (f.name.endsWith('.surface.json')) {
      void openSurfaceFile(f);
      return;
    }
    // A mesh or lattice file is for the mesh mode: the page goes back to it first.
    void setSurfaceMode(false).then(() => (f.name.endsWith('.lattice.json') ? loadLatticeFile(f) : loadFile(f, files)));
  });
  for (const id of ['preserve', 'axis-x', 'axis-y', 'axis-z', 'volume-each']) input(id).addEventListener('change', () => {
    applyPreserve();
    commit();
  });
  input('falloff').addEventListener('input', applyFalloff);
  input('falloff').addEventListener('change', commit);
  input('show-lattice').addEventListener('change', syncGizmo);
  select('mode').addEventListener('change', () => {
    app.controls?.select([]);
    syncGizmo();
  });
  $('box-mode').addEventListener('click', () => {
    const controls = app.controls;
    if (controls === null) return;
    controls.boxSelect = !controls.boxSelect;
    $('box-mode').classList.toggle('on', controls.boxSelect);
  });
  $('undo').addEventListener('click', () => void restore(app.history.undo()));
  $('redo').addEventListener('click', () => void restore(app.history.redo()));
  $('reset').addEventListener('click', async () => {
    if (app.deformer === null || app.controls === null) return;
    stopBounce();
    app.deformer.lattice.reset();
    await app.controls.setPins([]);
    pinsFromGizmo();
    commit();
    app.dirty = true;
  });
  $('apply-lattice').addEventListener('click', async () => {
    if (app.deformer === null) return;
    stopBounce();
    await app.quiesce();
    try {
      app.deformer.lattice.configure(latticeOptionsFromForm());
      app.controls?.select([]);
      await app.controls?.setPins([]);
      pinsFromGizmo();
      syncGizmo();
      applyFalloff();
      commit();
      app.dirty = true;
      notice('');
    } catch (e) {
      notice(`Lattice not changed: ${describeError(e)}`, 'error');
    }
  });
  select('preset').addEventListener('change', onPresetKind);
  input('preset-amount').addEventListener('input', onPresetInput);
  input('preset-amount').addEventListener('change', onPresetChange);
  $('bounce').addEventListener('click', () => (app.bouncing ? stopBounce() : startBounce()));
  for (const a of ['x', 'y', 'z']) {
    input(`num-${a}`).addEventListener('change', () => {
      const c = selectionCenter();
      if (c === null || app.deformer === null) return;
      const v = Number(input(`num-${a}`).value);
      if (!Number.isFinite(v)) return;
      const delta: V3 = [0, 0, 0];
      delta['xyz'.indexOf(a)] = v - (c['xyz'.indexOf(a)] as number);
      app.deformer.lattice.move(delta, app.deformer.lattice.selection);
      commit();
      app.dirty = true;
    });
  }
  for (const f of ['glb', 'obj', 'stl', 'ply'] as const) $(`export-${f}`).addEventListener('click', () => void exportMesh(f));
  $('export-lattice').addEventListener('click', () => {
    if (app.deformer !== null) download(app.deformer.lattice.userJSON(), `${app.meshName}.lattice.json`, 'application/json');
  });
  $('load-lattice').addEventListener('click', () => latticeInput.click());
  $('record').addEventListener('click', toggleRecord);
  $('play-take').addEventListener('click', togglePlay);
  $('export-animation').addEventListener('click', () => void exportAnimation());
  $('cancel-bake').addEventListener('click', cancelBake);
  $('save-take').addEventListener('click', saveTake);
  $('open').addEventListener('click', () => fileInput.click());
  select('sample').addEventListener('change', () => {
    const key = select('sample').value;
    select('sample').value = '';
    if (key !== '') void loadSample(key);
  });
  onPresetKind();
}
