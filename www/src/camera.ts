// Orbit camera and the little linear algebra the page needs (column-major 4×4, f64).
// Conventions: world y up, right-handed, clip z in 0..1 (the page's own picking; the viewer
// hands the same eye, target, field of view and planes to three.js).

export type V3 = [number, number, number];
export type M4 = Float64Array; // column-major: m[col * 4 + row]

export const add = (a: V3, b: V3): V3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a: V3, b: V3): V3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a: V3, s: number): V3 => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a: V3, b: V3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: V3, b: V3): V3 => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
export const len = (a: V3): number => Math.hypot(a[0], a[1], a[2]);
export const normalize = (a: V3): V3 => {
  const l = len(a);
  return l > 0 ? scale(a, 1 / l) : [0, 0, 0];
};

export function multiply(a: M4, b: M4): M4 {
  const out = new Float64Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += (a[k * 4 + r] as number) * (b[c * 4 + k] as number);
      out[c * 4 + r] = s;
    }
  }
  return out;
}

/** General 4×4 inverse (cofactors); null when singular. */
export function invert(m: M4): M4 | null {
  const a = Array.from(m);
  const [a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33] = a as [
    number, number, number, number, number, number, number, number,
    number, number, number, number, number, number, number, number,
  ];
  const b00 = a00 * a11 - a01 * a10;
  const b01 = a00 * a12 - a02 * a10;
  const b02 = a00 * a13 - a03 * a10;
  const b03 = a01 * a12 - a02 * a11;
  const b04 = a01 * a13 - a03 * a11;
  const b05 = a02 * a13 - a03 * a12;
  const b06 = a20 * a31 - a21 * a30;
  const b07 = a20 * a32 - a22 * a30;
  const b08 = a20 * a33 - a23 * a30;
  const b09 = a21 * a32 - a22 * a31;
  const b10 = a21 * a33 - a23 * a31;
  const b11 = a22 * a33 - a23 * a32;
  const det = b00 * b11 - b01 * b10 + b02 * b09 + b03 * b08 - b04 * b07 + b05 * b06;
  if (!Number.isFinite(det) || det === 0) return null;
  const d = 1 / det;
  return Float64Array.from([
    (a11 * b11 - a12 * b10 + a13 * b09) * d,
    (a02 * b10 - a01 * b11 - a03 * b09) * d,
    (a31 * b05 - a32 * b04 + a33 * b03) * d,
    (a22 * b04 - a21 * b05 - a23 * b03) * d,
    (a12 * b08 - a10 * b11 - a13 * b07) * d,
    (a00 * b11 - a02 * b08 + a03 * b07) * d,
    (a32 * b02 - a30 * b05 - a33 * b01) * d,
    (a20 * b05 - a22 * b02 + a23 * b01) * d,
    (a10 * b10 - a11 * b08 + a13 * b06) * d,
    (a01 * b08 - a00 * b10 - a03 * b06) * d,
    (a30 * b04 - a31 * b02 + a33 * b00) * d,
    (a21 * b02 - a20 * b04 - a23 * b00) * d,
    (a11 * b07 - a10 * b09 - a12 * b06) * d,
    (a00 * b09 - a01 * b07 + a02 * b06) * d,
    (a31 * b01 - a30 * b03 - a32 * b00) * d,
    (a20 * b03 - a21 * b01 + a22 * b00) * d,
  ]);
}

function transform(m: M4, p: V3, w: number): [number, number, number, number] {
  const out: [number, number, number, number] = [0, 0, 0, 0];
  for (let r = 0; r < 4; r++) {
    out[r] =
      (m[r] as number) * p[0] + (m[4 + r] as number) * p[1] + (m[8 + r] as number) * p[2] + (m[12 + r] as number) * w;
  }
  return out;
}

/** A ray in world space. */
export interface Ray {
  origin: V3;
  dir: V3;
}

/** Orbit camera: left drag orbits, pan moves the target, wheel zooms toward it. */
export class OrbitCamera {
  target: V3 = [0, 0, 0];
  yaw = 0.6;
  pitch = 0.35;
  distance = 3;
  fovY = (45 * Math.PI) / 180;
  /** Radius of what is framed; near and far planes follow it. */
  radius = 1;
  width = 1;
  height = 1;

  eye(): V3 {
    const cp = Math.cos(this.pitch);
    return add(this.target, scale([cp * Math.sin(this.yaw), Math.sin(this.pitch), cp * Math.cos(this.yaw)], this.distance));
  }

  view(): M4 {
    const eye = this.eye();
    const f = normalize(sub(this.target, eye));
    const s = normalize(cross(f, [0, 1, 0]));
    const u = cross(s, f);
    return Float64Array.from([
      s[0], u[0], -f[0], 0,
      s[1], u[1], -f[1], 0,
      s[2], u[2], -f[2], 0,
      -dot(s, eye), -dot(u, eye), dot(f, eye), 1,
    ]);
  }

  /** Near and far planes: around what is framed. */
  planes(): [number, number] {
    return [Math.max(this.distance - 4 * this.radius, this.distance * 0.01, 1e-6), this.distance + 4 * this.radius];
  }

  projection(): M4 {
    const [near, far] = this.planes();
    const f = 1 / Math.tan(this.fovY / 2);
    const aspect = this.width / Math.max(this.height, 1);
    const a = far / (near - far);
    const b = (near * far) / (near - far);
    return Float64Array.from([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, a, -1, 0, 0, b, 0]);
  }

  viewProj(): M4 {
    return multiply(this.projection(), this.view());
  }

  /** Frames a bounding box: target at its centre, the whole box in view. */
  frame(min: V3, max: V3): void {
    this.target = scale(add(min, max), 0.5);
    this.radius = Math.max(len(sub(max, min)) / 2, 1e-9);
    const fov = Math.min(this.fovY, 2 * Math.atan(Math.tan(this.fovY / 2) * (this.width / Math.max(this.height, 1))));
    this.distance = (this.radius / Math.sin(fov / 2)) * 1.05;
  }

  orbit(dxPx: number, dyPx: number): void {
    this.yaw -= (dxPx / Math.max(this.height, 1)) * Math.PI * 1.5;
    this.pitch = Math.min(1.55, Math.max(-1.55, this.pitch + (dyPx / Math.max(this.height, 1)) * Math.PI * 1.5));
  }

  pan(dxPx: number, dyPx: number): void {
    const v = this.view();
    const right: V3 = [v[0] as number, v[4] as number, v[8] as number];
    const up: V3 = [v[1] as number, v[5] as number, v[9] as number];
    const perPx = (2 * this.distance * Math.tan(this.fovY / 2)) / Math.max(this.height, 1);
    this.target = add(this.target, add(scale(right, -dxPx * perPx), scale(up, dyPx * perPx)));
  }

  zoom(wheelDelta: number): void {
    this.distance = Math.min(this.radius * 200, Math.max(this.radius * 0.05, this.distance * Math.exp(wheelDelta * 0.001)));
  }

  /** World point → CSS pixels (x right, y down) and clip w (≤ 0: behind the eye). */
  project(p: V3, vp: M4 = this.viewProj()): [number, number, number] {
    const c = transform(vp, p, 1);
    return [((c[0] / c[3]) * 0.5 + 0.5) * this.width, (1 - ((c[1] / c[3]) * 0.5 + 0.5)) * this.height, c[3]];
  }

  /** The ray through CSS pixel (x, y). */
  ray(x: number, y: number): Ray {
    const inv = invert(this.viewProj());
    const nx = (x / this.width) * 2 - 1;
    const ny = 1 - (y / this.height) * 2;
    if (inv === null) return { origin: this.eye(), dir: normalize(sub(this.target, this.eye())) };
    const a = transform(inv, [nx, ny, 0], 1);
    const b = transform(inv, [nx, ny, 1], 1);
    const pa: V3 = [a[0] / a[3], a[1] / a[3], a[2] / a[3]];
    const pb: V3 = [b[0] / b[3], b[1] / b[3], b[2] / b[3]];
    return { origin: pa, dir: normalize(sub(pb, pa)) };
  }

  /** Unit vector from the target toward the eye. */
  back(): V3 {
    return normalize(sub(this.eye(), this.target));
  }
}
