/**
 * One update at a time, the newest wanted: what {@link LatticeControls} runs a target's
 * `update()` through. A pointer move can come every few milliseconds while a frame takes
 * longer; asks made while one runs are merged into one more, which starts from the newest
 * lattice, so a slow frame never builds a backlog.
 *
 * @module
 */

/** Runs `step` one at a time while it is wanted (see the module docs). */
export class UpdateQueue {
  readonly #step: () => Promise<void>;
  readonly #live: () => boolean;
  #wanted = false;
  #running: Promise<void> | null = null;

  /** `step`: one update (it handles its own errors); `live`: false once the owner or its deformer is gone. */
  constructor(step: () => Promise<void>, live: () => boolean) {
    this.#step = step;
    this.#live = live;
  }

  /** Asks for one more update; resolves when none is wanted or running any more. */
  ask(): Promise<void> {
    this.#wanted = true;
    this.#running ??= this.#drain();
    return this.#running;
  }

  /** Whether an update runs or is wanted. */
  get busy(): boolean {
    return this.#running !== null;
  }

  /** Resolves when no update runs or is wanted (without asking for one). */
  idle(): Promise<void> {
    return this.#running ?? Promise.resolve();
  }

  async #drain(): Promise<void> {
    try {
      while (this.#wanted && this.#live()) {
        this.#wanted = false;
        await this.#step();
      }
    } finally {
      this.#running = null;
    }
  }
}
