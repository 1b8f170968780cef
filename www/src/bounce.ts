// The Bounce button's squash-and-stretch loop: each frame re-applies a squash preset to the
// points the loop started from, and stopping puts those points back.

import { $ } from './dom.js';
import { app } from './state.js';

export function startBounce(): void {
  if (app.deformer === null) return;
  app.bouncing = true;
  app.bounceBase = app.deformer.lattice.points();
  app.bounceT0 = performance.now();
  app.frameTimes.length = 0;
  $('bounce').classList.add('on');
}

/** Ends the loop (if running) and restores the lattice it started from. */
export function stopBounce(): void {
  if (!app.bouncing || app.deformer === null) return;
  app.bouncing = false;
  app.deformer.lattice.setPoints(app.bounceBase);
  $('bounce').classList.remove('on');
  app.dirty = true;
}

/** Advances the loop to time `now` (ms, the animation frame's clock). */
export function bounceFrame(now: number): void {
  if (!app.bouncing || app.deformer === null) return;
  // Squash and stretch along y with a bounce's rhythm: |sin| keeps the contact phase short.
  const t = (now - app.bounceT0) / 1000;
  const s = 1 - 0.35 * Math.abs(Math.sin(Math.PI * 1.2 * t)) + 0.12;
  app.deformer.lattice.setPoints(app.bounceBase);
  app.deformer.lattice.preset('squash', 'y', s);
  app.dirty = true;
}
