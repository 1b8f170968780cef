// Built-in sample meshes besides the embedded bunny: closed, consistently oriented, generated
// on the page (no download), sized to try the speed at 100K vertices.

export interface SampleMesh {
  positions: Float64Array;
  indices: Uint32Array;
}

/** A closed UV sphere of radius 1: `rings × segments + 2` vertices, outward-facing triangles. */
export function uvSphere(rings: number, segments: number): SampleMesh {
  const positions = new Float64Array(3 * (rings * segments + 2));
  positions.set([0, 1, 0], 0);
  for (let r = 1; r <= rings; r++) {
    const th = (Math.PI * r) / (rings + 1);
    for (let s = 0; s < segments; s++) {
      const ph = (2 * Math.PI * s) / segments;
      positions.set([Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)], 3 * (1 + (r - 1) * segments + s));
    }
  }
  const south = 1 + rings * segments;
  positions.set([0, -1, 0], 3 * south);
  const id = (r: number, s: number): number => 1 + (r - 1) * segments + (s % segments);
  const tri: number[] = [];
  for (let s = 0; s < segments; s++) tri.push(0, id(1, s + 1), id(1, s));
  for (let r = 1; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      tri.push(id(r, s), id(r, s + 1), id(r + 1, s + 1), id(r, s), id(r + 1, s + 1), id(r + 1, s));
    }
  }
  for (let s = 0; s < segments; s++) tri.push(south, id(rings, s), id(rings, s + 1));
  return { positions, indices: Uint32Array.from(tri) };
}

/** A closed torus in the xz-plane (major radius 1, minor `minor`): `ring × tube` vertices. */
export function torus(ring: number, tube: number, minor = 0.35): SampleMesh {
  const positions = new Float64Array(3 * ring * tube);
  for (let i = 0; i < ring; i++) {
    const u = (2 * Math.PI * i) / ring;
    for (let j = 0; j < tube; j++) {
      const v = (2 * Math.PI * j) / tube;
      const r = 1 + minor * Math.cos(v);
      positions.set([r * Math.cos(u), minor * Math.sin(v), r * Math.sin(u)], 3 * (i * tube + j));
    }
  }
  const id = (i: number, j: number): number => (i % ring) * tube + (j % tube);
  const tri: number[] = [];
  for (let i = 0; i < ring; i++) {
    for (let j = 0; j < tube; j++) {
      // Outward normals: (u, v) runs counter-clockwise seen from outside.
      tri.push(id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i + 1, j));
    }
  }
  return { positions, indices: Uint32Array.from(tri) };
}

/** The samples offered on the page, by option value. */
export const SAMPLES: Record<string, { label: string; make: () => SampleMesh }> = {
  'sphere-100k': { label: 'UV sphere, 100,002 vertices', make: () => uvSphere(250, 400) },
  'torus-40k': { label: 'torus, 40,000 vertices', make: () => torus(400, 100) },
};
