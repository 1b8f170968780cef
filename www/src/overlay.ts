// Builds the viewer's overlay arrays: pin and drag markers, the B-spline surface mode's control
// net (the lattice gizmo is isovol/three's LatticeHelper). Layouts match the viewer (7 floats
// per line vertex, 8 per point).

import type { V3 } from './camera.js';

export type Rgba = [number, number, number, number];

export const COLORS = {
  edge: [0.55, 0.75, 1.0, 0.45] as Rgba,
  handle: [0.92, 0.94, 0.98, 1] as Rgba,
  drag: [1.0, 0.35, 0.75, 1] as Rgba,
  pin: [0.3, 1.0, 0.6, 1] as Rgba,
};

export class Lines {
  data: number[] = [];
  segment(a: V3, b: V3, c: Rgba): void {
    this.data.push(a[0], a[1], a[2], c[0], c[1], c[2], c[3], b[0], b[1], b[2], c[0], c[1], c[2], c[3]);
  }
}

export class Points {
  data: number[] = [];
  point(p: V3, sizePx: number, c: Rgba): void {
    this.data.push(p[0], p[1], p[2], sizePx, c[0], c[1], c[2], c[3]);
  }
}

export function node(points: Float64Array, n: number): V3 {
  return [points[3 * n] as number, points[3 * n + 1] as number, points[3 * n + 2] as number];
}
