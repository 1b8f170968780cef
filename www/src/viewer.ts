// The page's renderer: three.js. `WebGPURenderer` on a device the page requests with the
// adapter's limits (the deformer computes on the same device, so frames stay on the GPU), or
// `WebGLRenderer` where WebGPU is missing. It draws what the page hands it — the loaded asset's
// meshes with their own materials and textures, or a plain mesh — the lattice gizmo's helper,
// and the overlay: lines (the surface mode's control net) and round screen-space points
// (markers), both on top of the mesh, and a red tint where the deformation folds.

import {
  BufferAttribute,
  BufferGeometry,
  CircleGeometry,
  Color,
  DirectionalLight,
  DoubleSide,
  DynamicDrawUsage,
  HemisphereLight,
  InstancedMesh,
  LineBasicMaterial,
  LineSegments,
  type Material,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  MeshPhongMaterial,
  type Object3D,
  PerspectiveCamera,
  Quaternion,
  Scene,
  SRGBColorSpace,
  type Texture,
  UnsignedByteType,
  Vector3,
  type WebGLRenderer,
} from 'three';
import type { WebGPURenderer } from 'three/webgpu';
import { RoomEnvironment } from 'three/addons/environments/RoomEnvironment.js';
import type { OrbitCamera } from './camera.js';

/** A drawn mesh and, for fold flags, the deformer vertex each of its vertices shows (null: the same index). */
export interface DrawnPart {
  mesh: Mesh;
  map: Uint32Array | null;
}

/** Display (sRGB) colour → three's working colour. */
const srgb = (r: number, g: number, b: number): Color => new Color().setRGB(r, g, b, SRGBColorSpace);

const BACKGROUND = srgb(27 / 255, 29 / 255, 34 / 255);
const FOLD = srgb(0.95, 0.18, 0.12);
const RIM = srgb(0.08, 0.09, 0.11);
/** The plain mesh's material (meshes without one of their own: OFF, STL, samples, the surface). */
// Blinn-Phong, not PBR: software rasterisers (SwiftShader, llvmpipe) shade it several times faster.
export const PLAIN = new MeshPhongMaterial({ color: srgb(0.74, 0.77, 0.82), specular: srgb(0.16, 0.16, 0.16), shininess: 48, side: DoubleSide });

// The renderers' modules, loaded when a backend is chosen: a page on WebGL2 never fetches the
// WebGPU renderer, nor the other way round (both share three's core module).
const WEBGPU_MODULE = 'three/webgpu';
const WEBGL_MODULE = 'three/webgl';

type Renderer = WebGPURenderer | WebGLRenderer;

/** Adapters that rasterise on the CPU. */
const SOFTWARE = /swiftshader|llvmpipe|lavapipe|software|cpu/i;

/** The WebGL2 renderer's name (unmasked where the browser tells it), from a throwaway context. */
function webglRendererName(): string {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (gl === null) throw new Error('webgl2: no context');
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  const name = debug !== null ? String(gl.getParameter(debug.UNMASKED_RENDERER_WEBGL)) : String(gl.getParameter(gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return name;
}

// The few WebGPU members the page uses itself (no @webgpu/types).
/** A `GpuDevice`. */
export type GpuDevice = { readonly lost: Promise<unknown> };
interface GpuAdapter {
  readonly limits: object;
  readonly features: Iterable<string>;
  readonly info: { vendor: string; architecture: string; description: string };
  requestDevice(descriptor: { requiredFeatures: string[]; requiredLimits: Record<string, number> }): Promise<GpuDevice>;
}

/** What a fold tint replaced on a mesh, to put back. */
interface Untinted {
  colors: BufferAttribute | null;
  vertexColors: boolean[];
}

export class Viewer {
  readonly backend: 'webgpu' | 'webgl2';
  readonly adapter: string;
  readonly renderer: Renderer;
  /**
   * Drawing-buffer pixels per canvas pixel: 1, or ½ on a software rasteriser (SwiftShader,
   * llvmpipe), whose cost grows with the pixels shaded on the CPU.
   */
  readonly resolution: number;
  /** Set when the renderer's device or context is lost (the page opens a new viewer). */
  lost = false;
  readonly #scene = new Scene();
  readonly #camera = new PerspectiveCamera();
  readonly #device: GpuDevice | undefined;
  #content: Object3D | null = null;
  #gizmo: Object3D | null = null;
  #parts: DrawnPart[] = [];
  #plain: Mesh | null = null;
  readonly #untinted = new Map<Mesh, Untinted>();
  readonly #lines: LineSegments;
  readonly #faintLines: LineSegments;
  #rims: InstancedMesh;
  #cores: InstancedMesh;
  #points = new Float32Array(0);
  /** Prefilters a scene into an environment map on this renderer (its backend's PMREMGenerator). */
  readonly #prefilter: (scene: Scene) => Texture;

  private constructor(
    renderer: Renderer,
    backend: 'webgpu' | 'webgl2',
    adapter: string,
    device: GpuDevice | undefined,
    prefilter: (scene: Scene) => Texture,
  ) {
    this.renderer = renderer;
    this.#prefilter = prefilter;
    this.backend = backend;
    this.adapter = adapter;
    this.resolution = SOFTWARE.test(adapter) ? 0.5 : 1;
    this.#device = device;
    this.#scene.background = BACKGROUND;
    // A sky/ground fill, a headlight that follows the camera, and a key light from above.
    this.#scene.add(new HemisphereLight(0xffffff, 0x50545c, 1.1));
    const head = new DirectionalLight(0xffffff, 1.3);
    head.position.set(0, 0, 1);
    this.#camera.add(head);
    this.#scene.add(this.#camera);
    const key = new DirectionalLight(0xffffff, 0.9);
    key.position.set(0.35, 0.85, 0.4);
    this.#scene.add(key);
    const lineMaterial = (opacity: number): LineBasicMaterial =>
      new LineBasicMaterial({ vertexColors: true, depthTest: false, depthWrite: false, transparent: true, opacity });
    this.#lines = new LineSegments(new BufferGeometry(), lineMaterial(1));
    this.#faintLines = new LineSegments(new BufferGeometry(), lineMaterial(0.45));
    for (const l of [this.#faintLines, this.#lines]) {
      l.frustumCulled = false;
      l.renderOrder = 10;
      this.#scene.add(l);
    }
    [this.#rims, this.#cores] = this.#discs(64);
  }

  /** Opens `backend` on `canvas`; throws where it is not available. */
  static async create(canvas: HTMLCanvasElement, backend: 'webgpu' | 'webgl2'): Promise<Viewer> {
    if (backend === 'webgpu') {
      const gpu = (navigator as { gpu?: { requestAdapter(): Promise<GpuAdapter | null> } }).gpu;
      if (gpu === undefined) throw new Error('webgpu: navigator.gpu is missing');
      const adapter = await gpu.requestAdapter();
      if (adapter === null) throw new Error('webgpu: no adapter');
      // The deformer's compute pipeline runs on this device too: ask for what the adapter has.
      const requiredLimits: Record<string, number> = {};
      for (const k in adapter.limits) {
        const v = (adapter.limits as unknown as Record<string, unknown>)[k];
        if (typeof v === 'number') requiredLimits[k] = v;
      }
      const device = await adapter.requestDevice({ requiredFeatures: [...adapter.features], requiredLimits });
      const { WebGPURenderer, PMREMGenerator } = (await import(WEBGPU_MODULE)) as typeof import('three/webgpu');
      const info = adapter.info;
      const name = [info.vendor, info.architecture, info.description].filter((s) => s !== '').join(' ') || 'WebGPU adapter';
      // No MSAA on a software adapter: it would multiply the rasteriser's work on the CPU.
      // Nor a half-float output buffer there: the sRGB output pass reads 8-bit colour as well.
      const software = SOFTWARE.test(name);
      const renderer = new WebGPURenderer({ canvas, device: device as never, antialias: !software, ...(software ? { outputBufferType: UnsignedByteType } : {}) });
      await renderer.init();
      const viewer = new Viewer(renderer, 'webgpu', name, device, (scene) => new PMREMGenerator(renderer).fromScene(scene, 0.04).texture);
      void device.lost.then(() => {
        viewer.lost = true;
      });
      return viewer;
    }
    const { WebGLRenderer, PMREMGenerator } = (await import(WEBGL_MODULE)) as typeof import('three');
    const name = webglRendererName();
    const renderer = new WebGLRenderer({ canvas, antialias: !SOFTWARE.test(name) });
    const viewer = new Viewer(renderer, 'webgl2', name, undefined, (scene) => new PMREMGenerator(renderer).fromScene(scene, 0.04).texture);
    canvas.addEventListener('webglcontextlost', () => {
      viewer.lost = true;
    });
    return viewer;
  }

  /** The WebGPU device drawn on (undefined on WebGL2). */
  gpuDevice(): GpuDevice | undefined {
    return this.#device;
  }

  /** The canvas's size in device pixels (the drawing buffer is that × {@link Viewer.resolution}). */
  resize(width: number, height: number): void {
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(Math.max(1, Math.round(width * this.resolution)), Math.max(1, Math.round(height * this.resolution)), false);
  }

  /** Draws `root` (its meshes are `parts`) instead of what was drawn; the caller owns both. */
  setContent(root: Object3D, parts: DrawnPart[]): void {
    this.#clearTint();
    if (this.#content !== null) this.#scene.remove(this.#content);
    this.#content = root;
    this.#parts = parts;
    this.#scene.add(root);
    this.#lightMetals(root);
  }

  /**
   * Gives the scene an environment map (three's `RoomEnvironment`, prefiltered once) when `root`
   * has a metal/roughness material, as glTF assets do: lights alone leave a metal with nothing
   * to reflect, and it draws almost black. Plain meshes (Blinn-Phong) never pay for it.
   */
  #lightMetals(root: Object3D): void {
    if (this.#scene.environment !== null) return;
    let pbr = false;
    root.traverse((o) => {
      const m = (o as Partial<Mesh>).material;
      for (const x of Array.isArray(m) ? m : m !== undefined ? [m] : []) if ((x as { isMeshStandardMaterial?: boolean }).isMeshStandardMaterial === true) pbr = true;
    });
    if (!pbr) return;
    const room = new RoomEnvironment();
    this.#scene.environment = this.#prefilter(room);
    // The page's lights stay on (a dielectric keeps its look); the room adds what metals reflect.
    this.#scene.environmentIntensity = 0.6;
    room.dispose();
  }

  /** Draws a plain mesh of these arrays (the viewer's own; replaces what was drawn). */
  setMesh(positions: Float32Array, normals: Float32Array, indices: Uint32Array): void {
    const g = new BufferGeometry();
    g.setAttribute('position', new BufferAttribute(Float32Array.from(positions), 3).setUsage(DynamicDrawUsage));
    g.setAttribute('normal', new BufferAttribute(Float32Array.from(normals), 3).setUsage(DynamicDrawUsage));
    g.setIndex(new BufferAttribute(Uint32Array.from(indices), 1));
    const old = this.#plain;
    this.#plain = new Mesh(g, PLAIN);
    this.#plain.frustumCulled = false;
    this.setContent(this.#plain, [{ mesh: this.#plain, map: null }]);
    old?.geometry.dispose();
  }

  /** New positions and normals for the plain mesh (same vertex count). */
  updateMesh(positions: Float32Array, normals: Float32Array): void {
    if (this.#plain === null) return;
    const g = this.#plain.geometry;
    for (const [name, values] of [['position', positions], ['normal', normals]] as const) {
      const a = g.getAttribute(name) as BufferAttribute;
      (a.array as Float32Array).set(values.subarray(0, a.array.length));
      a.needsUpdate = true;
    }
  }

  /** Per deformer vertex, 1 where the deformation folds (drawn red); empty clears the tint. */
  setFlags(flags: Uint8Array): void {
    if (!flags.some((f) => f !== 0)) return this.#clearTint();
    // A material shared by several meshes reads colours on all of them: tint every part.
    for (const { mesh, map } of this.#parts) {
      const g = mesh.geometry;
      const count = (g.getAttribute('position') as BufferAttribute).count;
      const materials = Array.isArray(mesh.material) ? mesh.material : [mesh.material];
      if (!this.#untinted.has(mesh)) {
        const own = g.getAttribute('color') as BufferAttribute | undefined;
        const colors = own !== undefined && own.count === count && own.itemSize >= 3 ? own : null;
        this.#untinted.set(mesh, { colors, vertexColors: materials.map((m) => m.vertexColors) });
        const base = new BufferAttribute(new Float32Array(4 * count).fill(1), 4);
        if (colors !== null) for (let v = 0; v < count; v++) base.setXYZW(v, colors.getX(v), colors.getY(v), colors.getZ(v), colors.itemSize === 4 ? colors.getW(v) : 1);
        g.setAttribute('color', base);
        for (const m of materials) {
          m.vertexColors = true;
          m.needsUpdate = true;
        }
      }
      const saved = this.#untinted.get(mesh)!;
      const attr = g.getAttribute('color') as BufferAttribute;
      for (let v = 0; v < count; v++) {
        const w = map === null ? v : (map[v] as number);
        if (flags[w] === 1) attr.setXYZ(v, FOLD.r, FOLD.g, FOLD.b);
        else if (saved.colors !== null) attr.setXYZ(v, saved.colors.getX(v), saved.colors.getY(v), saved.colors.getZ(v));
        else attr.setXYZ(v, 1, 1, 1);
      }
      attr.needsUpdate = true;
    }
  }

  #clearTint(): void {
    for (const [mesh, saved] of this.#untinted) {
      if (saved.colors !== null) mesh.geometry.setAttribute('color', saved.colors);
      else mesh.geometry.deleteAttribute('color');
      const materials = Array.isArray(mesh.material) ? mesh.material : [mesh.material];
      materials.forEach((m: Material, i) => {
        m.vertexColors = saved.vertexColors[i] ?? false;
        m.needsUpdate = true;
      });
    }
    this.#untinted.clear();
  }

  /** Overlay line segments: 7 floats per vertex (x, y, z, r, g, b, a; display colours). */
  setLines(data: Float32Array): void {
    const opaque: number[][] = [[], []];
    const faint: number[][] = [[], []];
    const c = new Color();
    for (let i = 0; i + 13 < data.length; i += 14) {
      const out = (data[i + 6] as number) < 1 ? faint : opaque;
      for (const o of [i, i + 7]) {
        out[0]!.push(data[o] as number, data[o + 1] as number, data[o + 2] as number);
        c.setRGB(data[o + 3] as number, data[o + 4] as number, data[o + 5] as number, SRGBColorSpace);
        out[1]!.push(c.r, c.g, c.b);
      }
    }
    for (const [line, [p, col]] of [[this.#lines, opaque], [this.#faintLines, faint]] as const) {
      // Reuse the buffers while they are large enough (most redraws only move the points).
      let position = line.geometry.getAttribute('position') as BufferAttribute | undefined;
      if (position === undefined || position.array.length < p!.length) {
        line.geometry.dispose();
        const capacity = Math.max(p!.length, 2 * (position?.array.length ?? 0), 64);
        const g = new BufferGeometry();
        g.setAttribute('position', new BufferAttribute(new Float32Array(capacity), 3).setUsage(DynamicDrawUsage));
        g.setAttribute('color', new BufferAttribute(new Float32Array(capacity), 3).setUsage(DynamicDrawUsage));
        line.geometry = g;
        position = g.getAttribute('position') as BufferAttribute;
      }
      const color = line.geometry.getAttribute('color') as BufferAttribute;
      (position.array as Float32Array).set(p!);
      (color.array as Float32Array).set(col!);
      position.needsUpdate = true;
      color.needsUpdate = true;
      line.geometry.setDrawRange(0, p!.length / 3);
      line.visible = p!.length > 0;
    }
  }

  /** Overlay points: 8 floats each (x, y, z, diameter in CSS pixels, r, g, b, a; display colours). */
  setPoints(data: Float32Array): void {
    const n = Math.floor(data.length / 8);
    if (n > this.#rims.instanceMatrix.count) {
      for (const m of [this.#rims, this.#cores]) {
        this.#scene.remove(m);
        m.dispose();
      }
      [this.#rims, this.#cores] = this.#discs(Math.max(n, 2 * this.#rims.instanceMatrix.count));
    }
    this.#points = data.slice(0, 8 * n);
    const c = new Color();
    for (let i = 0; i < n; i++) {
      c.setRGB(data[8 * i + 4] as number, data[8 * i + 5] as number, data[8 * i + 6] as number, SRGBColorSpace);
      this.#cores.setColorAt(i, c);
      this.#rims.setColorAt(i, RIM);
    }
    for (const m of [this.#rims, this.#cores]) {
      m.count = n;
      if (m.instanceColor !== null) m.instanceColor.needsUpdate = true;
    }
  }

  /** Two instanced disc meshes (dark rims under coloured cores) with room for `capacity` points. */
  #discs(capacity: number): [InstancedMesh, InstancedMesh] {
    const make = (order: number): InstancedMesh => {
      const m = new InstancedMesh(new CircleGeometry(1, 20), new MeshBasicMaterial({ depthTest: false, depthWrite: false, transparent: true }), capacity);
      m.count = 0;
      m.frustumCulled = false;
      m.renderOrder = order;
      m.setColorAt(0, RIM);
      this.#scene.add(m);
      return m;
    };
    return [make(11), make(12)];
  }

  /** The three.js camera drawn with (the page's orbit camera, set by {@link Viewer.setCamera}). */
  get camera(): PerspectiveCamera {
    return this.#camera;
  }

  /** Draws `gizmo` (the lattice helper) in the scene instead of the one drawn; `null` removes it. */
  setGizmo(gizmo: Object3D | null): void {
    if (this.#gizmo === gizmo) return;
    if (this.#gizmo !== null) this.#scene.remove(this.#gizmo);
    this.#gizmo = gizmo;
    if (gizmo !== null) this.#scene.add(gizmo);
  }

  /** The page's orbit camera, as three's camera. */
  setCamera(cam: OrbitCamera): void {
    const c = this.#camera;
    const [near, far] = cam.planes();
    c.fov = (cam.fovY * 180) / Math.PI;
    c.aspect = cam.width / Math.max(cam.height, 1);
    c.near = near;
    c.far = far;
    c.updateProjectionMatrix();
    c.position.set(...cam.eye());
    c.up.set(0, 1, 0);
    c.lookAt(...cam.target);
    c.updateMatrixWorld();
  }

  /** Draws a frame. */
  render(): boolean {
    this.#layoutPoints();
    this.renderer.render(this.#scene, this.#camera);
    return true;
  }

  /** Places the point discs facing the camera at their size in pixels. */
  #layoutPoints(): void {
    const n = this.#rims.count;
    if (n === 0) return;
    const c = this.#camera;
    // Sizes are CSS pixels, whatever the drawing buffer's resolution.
    const height = Math.max(this.renderer.domElement.clientHeight, 1);
    const perPxAtUnit = (2 * Math.tan(((c.fov * Math.PI) / 180) / 2)) / height;
    const view = c.matrixWorldInverse;
    const p = new Vector3();
    const s = new Vector3();
    const m = new Matrix4();
    const q = new Quaternion().copy(c.quaternion);
    for (let i = 0; i < n; i++) {
      p.set(this.#points[8 * i] as number, this.#points[8 * i + 1] as number, this.#points[8 * i + 2] as number);
      const depth = Math.max(-p.clone().applyMatrix4(view).z, c.near);
      const r = 0.5 * (this.#points[8 * i + 3] as number) * perPxAtUnit * depth;
      this.#rims.setMatrixAt(i, m.compose(p, q, s.setScalar(r)));
      this.#cores.setMatrixAt(i, m.compose(p, q, s.setScalar(0.72 * r)));
    }
    this.#rims.instanceMatrix.needsUpdate = true;
    this.#cores.instanceMatrix.needsUpdate = true;
  }

  /** Frees the renderer (what was handed to it stays the caller's). */
  dispose(): void {
    this.#clearTint();
    this.#scene.environment?.dispose();
    this.renderer.dispose();
  }
}
