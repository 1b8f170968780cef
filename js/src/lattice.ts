/**
 * A deformer's control lattice ({@link Lattice}), and the handle it shares with its deformer.
 *
 * @module
 */

import type { WasmDeformer } from './wasm.js';
import { IsovolError, invalidArgument } from './errors.js';
import { vec3, float64, uint32, plainObject } from './arguments.js';
import type { Vec3, PresetName, Axis, LatticeOptions, LatticeFile, Lattice } from './types.js';

/** Internal handle shared by a Deformer and its Lattice. */
export interface Core {
  call<T>(f: (raw: WasmDeformer) => T): T;
  busy(): boolean;
}

export class LatticeImpl implements Lattice {
  readonly #core: Core;
  #dims: [number, number, number] | undefined;
  #selection = new Uint32Array(0);

  constructor(core: Core) {
    this.#core = core;
  }

  #dimsNow(): [number, number, number] {
    if (this.#dims === undefined) {
      const d = this.#core.call((r) => r.latticeDims());
      this.#dims = [d[0] as number, d[1] as number, d[2] as number];
    } else {
      this.#core.call(() => undefined);
    }
    return this.#dims;
  }

  #structural(): void {
    if (this.#core.busy()) {
      throw new IsovolError('busy', 'an update() is in flight: await it before changing the lattice structure');
    }
  }

  #changed(): void {
    this.#dims = undefined;
    this.#selection = new Uint32Array(0);
  }

  get dims(): [number, number, number] {
    const d = this.#dimsNow();
    return [d[0], d[1], d[2]];
  }

  get nodeCount(): number {
    const d = this.#dimsNow();
    return d[0] * d[1] * d[2];
  }

  points(): Float64Array {
    return this.#core.call((r) => r.latticePoints());
  }

  restPoints(): Float64Array {
    return this.#core.call((r) => r.latticeRestPoints());
  }

  correctedPoints(): Float64Array {
    return this.#core.call((r) => r.correctedPoints());
  }

  setPoints(points: Float64Array | ArrayLike<number>): void {
    this.#core.call((r) => r.setLatticePoints(float64(points, 'points')));
  }

  select(nodes: Uint32Array | ArrayLike<number> | Iterable<number>): this {
    const n = this.nodeCount;
    const sel = Uint32Array.from(uint32(nodes, 'nodes'));
    const bad = sel.findIndex((k) => k >= n);
    if (bad >= 0) throw invalidArgument('nodes', `node ${sel[bad]} is out of range (lattice has ${n})`);
    this.#selection = sel;
    return this;
  }

  get selection(): Uint32Array {
    this.#core.call(() => undefined);
    return this.#selection.slice();
  }

  move(delta: Vec3, nodes?: Uint32Array | ArrayLike<number>): void {
    this.#core.call((r) => {
      const d = vec3(delta, 'delta');
      const list = nodes === undefined ? this.#selection : uint32(nodes, 'nodes');
      r.moveNodes(list, d[0] as number, d[1] as number, d[2] as number);
    });
  }

  preset(name: PresetName, axis: Axis, amount: number): void {
    this.#core.call((r) => {
      if (typeof name !== 'string') throw invalidArgument('preset', 'must be twist, bend, taper or squash');
      if (typeof axis !== 'string') throw invalidArgument('axis', 'must be x, y or z');
      if (typeof amount !== 'number') throw invalidArgument('amount', 'must be a number');
      r.preset(name, axis, amount);
    });
  }

  reset(): void {
    this.#core.call((r) => r.resetLattice());
  }

  toJSON(): LatticeFile {
    return this.#core.call((r) => JSON.parse(r.latticeJson()) as LatticeFile);
  }

  userJSON(): string {
    return this.#core.call((r) => r.latticeJson());
  }

  correctedJSON(): string {
    return this.#core.call((r) => r.correctedLatticeJson());
  }

  load(json: string | object): void {
    this.#core.call((r) => {
      this.#structural();
      let text: string;
      if (typeof json === 'string') text = json;
      else if (json !== null && typeof json === 'object') text = JSON.stringify(json);
      else throw invalidArgument('json', 'must be .lattice.json text or a parsed object');
      const before = this.#dims;
      r.setLatticeJson(text);
      this.#dims = undefined;
      const d = this.#dimsNow();
      if (before === undefined || before.some((x, i) => x !== d[i])) this.#selection = new Uint32Array(0);
    });
  }

  configure(options: LatticeOptions): void {
    this.#core.call((r) => {
      this.#structural();
      r.configure(JSON.stringify(plainObject(options, 'options')));
      this.#changed();
    });
  }

  index(i: number, j: number, k: number): number {
    const [nu, nv, nw] = this.#dimsNow();
    const check = (x: number, n: number, name: string): void => {
      if (!Number.isInteger(x) || x < 0 || x >= n) throw invalidArgument(name, `${x} is not in 0..${n - 1}`);
    };
    check(i, nu, 'i');
    check(j, nv, 'j');
    check(k, nw, 'k');
    return i + nu * (j + nv * k);
  }

  ijk(n: number): [number, number, number] {
    const [nu, nv, nw] = this.#dimsNow();
    if (!Number.isInteger(n) || n < 0 || n >= nu * nv * nw) {
      throw invalidArgument('n', `${n} is not a node index (lattice has ${nu * nv * nw})`);
    }
    return [n % nu, Math.floor(n / nu) % nv, Math.floor(n / (nu * nv))];
  }
}
