// The gizmo's flat-array geometry (isovol/three: raycastTriangles, pointOnTriangle,
// closestOnLine, rayPlane, inRectangle) against answers worked out by hand.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { closestOnLine, inRectangle, pointOnTriangle, rayPlane, raycastTriangles } from 'isovol/three';

// Two triangles facing +z: one at z = 0, one nearer the eye at z = 1 (shifted in x).
const positions = [0, 0, 0, 2, 0, 0, 0, 2, 0, 5, 0, 1, 7, 0, 1, 5, 2, 1];
const indices = [0, 1, 2, 3, 4, 5];

test('a ray hits the nearest triangle in front of it, from either side, with its barycentric weights', () => {
  const down = raycastTriangles([0.5, 0.5, 3], [0, 0, -1], positions, indices);
  assert.deepEqual(down, { face: 0, t: 3, u: 0.25, v: 0.25 });
  const up = raycastTriangles([0.5, 0.5, -3], [0, 0, 1], positions, indices);
  assert.equal(up.face, 0, 'back side hit too');
  assert.equal(raycastTriangles([0.5, 0.5, -3], [0, 0, -1], positions, indices), null, 'behind the origin: no hit');
  assert.equal(raycastTriangles([1.5, 1.5, 3], [0, 0, -1], positions, indices), null, 'outside the triangle');
  // Both triangles on one ray: the nearer (z = 1) one.
  const both = [0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 1, 2, 0, 1, 0, 2, 1];
  assert.equal(raycastTriangles([0.5, 0.5, 3], [0, 0, -1], both, indices).face, 1);
  // The rest point the hit shows: the same weights on other positions.
  const rest = positions.map((x) => 10 * x);
  assert.deepEqual(pointOnTriangle(down, indices, rest), [5, 5, 0]);
});

test('closestOnLine is the foot on the line of the common perpendicular; rayPlane meets a plane ahead; inRectangle keeps what is inside', () => {
  // The ray runs along y at x = 3, z = 1; the line is the x axis: closest at x = 3.
  assert.equal(closestOnLine([3, -5, 1], [0, 1, 0], [0, 0, 0], [1, 0, 0]), 3);
  assert.ok(Number.isNaN(closestOnLine([0, 1, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0])), 'parallel');
  assert.deepEqual(rayPlane([0, 0, 5], [0, 0, -1], [0, 0, 2], [0, 0, 1]), [0, 0, 2]);
  assert.equal(rayPlane([0, 0, 5], [0, 0, 1], [0, 0, 2], [0, 0, 1]), null, 'behind');
  assert.equal(rayPlane([0, 0, 5], [1, 0, 0], [0, 0, 2], [0, 0, 1]), null, 'parallel');
  assert.deepEqual(inRectangle([1, 1, 5, 5, 3, 2, NaN, NaN, 0, 0], 4, 0, 0, 4), [0, 2, 4]);
});
