// Undo/redo as whole snapshots: one entry per finished edit (a drag is one step however many
// frames it took). Snapshots are small (the lattice's JSON and the pins), so no diffing.

export class History<T> {
  #entries: T[];
  #index = 0;
  readonly limit: number;

  constructor(initial: T, limit = 200) {
    this.#entries = [initial];
    this.limit = limit;
  }

  get current(): T {
    return this.#entries[this.#index] as T;
  }

  get canUndo(): boolean {
    return this.#index > 0;
  }

  get canRedo(): boolean {
    return this.#index < this.#entries.length - 1;
  }

  /** Records `state` as a new step (dropping the redo branch); equal states are not recorded. */
  commit(state: T, equal: (a: T, b: T) => boolean): boolean {
    if (equal(state, this.current)) return false;
    this.#entries.length = this.#index + 1;
    this.#entries.push(state);
    if (this.#entries.length > this.limit) this.#entries.shift();
    this.#index = this.#entries.length - 1;
    return true;
  }

  undo(): T | null {
    if (!this.canUndo) return null;
    this.#index--;
    return this.current;
  }

  redo(): T | null {
    if (!this.canRedo) return null;
    this.#index++;
    return this.current;
  }

  /** Starts over from `state` (a new mesh). */
  reset(state: T): void {
    this.#entries = [state];
    this.#index = 0;
  }
}
