// The gesture table: LATTICE_GESTURES is well formed and README.md shows exactly it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { LATTICE_GESTURES } from 'isovol/three';
import { withTable } from '../scripts/gesture-table.mjs';

test('every gesture has a unique id, a mode, and says what it does', () => {
  const ids = LATTICE_GESTURES.map((g) => g.id);
  assert.equal(new Set(ids).size, ids.length, 'ids are unique');
  for (const g of LATTICE_GESTURES) {
    assert.match(g.id, /^[a-z-]+$/);
    assert.ok(['nodes', 'surface', 'both'].includes(g.mode), g.id);
    assert.ok(g.gesture.length > 0 && g.does.length > 0, g.id);
  }
  assert.ok(Object.isFrozen(LATTICE_GESTURES));
});

test('README.md shows the gesture table as src/gestures.ts defines it', () => {
  const text = readFileSync(new URL('../README.md', import.meta.url), 'utf8');
  assert.equal(withTable(text), text, 'run node scripts/gesture-table.mjs');
});
