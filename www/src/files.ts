// Files out and the lattice file in: the deformed mesh in four formats, the lattice as
// `.lattice.json`, and such a file loaded back (one undo step).

import type { MeshFormat } from 'isovol';
import { stopBounce } from './bounce.js';
import { describeError, notice } from './dom.js';
import { syncLatticeForm } from './form.js';
import { pinsFromGizmo } from './gizmo.js';
import { commit } from './snapshots.js';
import { app } from './state.js';

/** Saves `bytes` as a download named `name`. */
export function download(bytes: Uint8Array | string, name: string, type: string): void {
  const blob = new Blob([bytes as BlobPart], { type });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

/** The deformed mesh as it will be once the pending update is in. */
export async function exportMesh(format: MeshFormat): Promise<void> {
  if (app.deformer === null) return;
  await app.whenIdle();
  try {
    download(app.deformer.export(format), `${app.meshName}-deformed.${format}`, 'application/octet-stream');
  } catch (e) {
    notice(`Export failed: ${describeError(e)}`, 'error');
  }
}

/** Loads a `.lattice.json`; a bad one leaves the lattice as it was. */
export async function loadLatticeFile(file: File): Promise<void> {
  if (app.deformer === null) return;
  try {
    const text = await file.text();
    stopBounce();
    await app.quiesce();
    app.deformer.lattice.load(text);
    app.controls?.select([]);
    await app.controls?.setPins([]);
    pinsFromGizmo();
    syncLatticeForm();
    commit();
    app.dirty = true;
    notice(`Loaded lattice ${file.name}.`);
  } catch (e) {
    notice(`Could not load lattice ${file.name}: ${describeError(e)}. The current lattice is unchanged.`, 'error');
  }
}
