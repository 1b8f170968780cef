// Builds the viewer's overlay arrays: lattice edges and handles, the move widget, drag and pin
// markers. Layouts match the viewer (7 floats per line vertex, 8 per point).

import { type V3, add, scale } from './camera.js';

export type Rgba = [number, number, number, number];

export const COLORS = {
  edge: [0.55, 0.75, 1.0, 0.45] as Rgba,
  handle: [0.92, 0.94, 0.98, 1] as Rgba,
  selected: [1.0, 0.72, 0.15, 1] as Rgba,
  hovered: [0.55, 0.95, 1.0, 1] as Rgba,
  axes: [
    [0.95, 0.3, 0.3, 1],
    [0.35, 0.9, 0.35, 1],
    [0.35, 0.55, 1.0, 1],
  ] as Rgba[],
  axisActive: [1, 1, 0.3, 1] as Rgba,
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

/** Lattice edges along i, j and k between neighbouring control points. */
export function latticeEdges(lines: Lines, points: Float64Array, dims: [number, number, number]): void {
  const [nu, nv, nw] = dims;
  const id = (i: number, j: number, k: number): number => i + nu * (j + nv * k);
  for (let k = 0; k < nw; k++) {
    for (let j = 0; j < nv; j++) {
      for (let i = 0; i < nu; i++) {
        const p = node(points, id(i, j, k));
        if (i + 1 < nu) lines.segment(p, node(points, id(i + 1, j, k)), COLORS.edge);
        if (j + 1 < nv) lines.segment(p, node(points, id(i, j + 1, k)), COLORS.edge);
        if (k + 1 < nw) lines.segment(p, node(points, id(i, j, k + 1)), COLORS.edge);
      }
    }
  }
}

/** Handle size in pixels: smaller for dense lattices so they stay clickable apart. */
export function handleSize(nodeCount: number): number {
  return nodeCount > 4000 ? 6 : nodeCount > 1000 ? 8 : 11;
}

/** The move widget: three axis arrows of `length` from `center`; `active` axis highlighted. */
export function moveWidget(lines: Lines, points: Points, center: V3, length: number, active: number): void {
  for (let a = 0; a < 3; a++) {
    const dir: V3 = [0, 0, 0];
    dir[a] = 1;
    const tip = add(center, scale(dir, length));
    const c = a === active ? COLORS.axisActive : (COLORS.axes[a] as Rgba);
    lines.segment(center, tip, c);
    points.point(tip, 12, c);
  }
}
