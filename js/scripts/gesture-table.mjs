// Writes LATTICE_GESTURES (dist/gestures.js) as the gesture table of README.md, between its
// `<!-- gestures -->` markers; `--check` only compares (test/gestures.test.mjs runs it).
//   node scripts/gesture-table.mjs [--check]
import { readFileSync, writeFileSync } from 'node:fs';
import { LATTICE_GESTURES } from '../dist/gestures.js';

const README = new URL('../README.md', import.meta.url);
const START = '<!-- gestures: generated from src/gestures.ts by scripts/gesture-table.mjs -->';
const END = '<!-- /gestures -->';

const cell = (s) => s.replaceAll('|', '\\|');
const mode = { nodes: 'nodes', surface: 'surface', both: 'both' };

/** The table as the README shows it. */
export function gestureTable() {
  const rows = LATTICE_GESTURES.map((g) => `| ${cell(g.gesture)} | ${mode[g.mode]} | ${cell(g.does)} | ${cell(g.why ?? '')} |`);
  return ['| gesture | mode | what it does | why |', '|---|---|---|---|', ...rows].join('\n');
}

/** README.md with the table between the markers. */
export function withTable(text) {
  const a = text.indexOf(START);
  const b = text.indexOf(END);
  if (a < 0 || b < a) throw new Error(`README.md lacks the ${START} … ${END} markers`);
  return `${text.slice(0, a + START.length)}\n${gestureTable()}\n${text.slice(b)}`;
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const text = readFileSync(README, 'utf8');
  const next = withTable(text);
  if (process.argv.includes('--check')) {
    if (next !== text) {
      console.error('README.md: the gesture table differs from src/gestures.ts; run node scripts/gesture-table.mjs');
      process.exit(1);
    }
  } else {
    writeFileSync(README, next);
  }
}
