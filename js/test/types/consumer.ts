// A strict TypeScript consumer of the published types (`npm test` type-checks it with
// skipLibCheck off, so dist/*.d.ts are checked too). Lines marked @ts-expect-error must fail.
import {
  init,
  threads,
  threadsReason,
  Surface,
  type SurfaceScale,
  type SurfaceEditReport,
  type SurfaceTessellation,
  type SurfaceControlNet,
  gpuSupported,
  Deformer,
  IsovolError,
  type IsovolErrorCode,
  type DeformerOptions,
  type GpuOutputs,
  type Lattice,
  type LatticeFile,
  type Report,
  type VolumeSummary,
  type Validation,
  type Backend,
  type Take,
} from 'isovol';
import {
  createDeformer,
  IsovolGeometry,
  LatticeControls,
  LatticeHelper,
  type BakeAnimationOptions,
  type GeometryDeformerOptions,
  type LatticeAxis,
  type LatticeControlsEventMap,
  type LatticeControlsMode,
  type LatticeEditKind,
} from 'isovol/three';
import { AnimationClip, AnimationMixer, BufferGeometry, Mesh, OrthographicCamera, PerspectiveCamera, Vector3 } from 'three';

export async function plain(bytes: Uint8Array): Promise<number> {
  await init();
  await init({ wasm: new URL('https://example.com/isovol_bg.wasm') });
  const gpu: boolean = await gpuSupported();
  const options: DeformerOptions = { dims: [6, 6, 6], basis: 'bspline', degree: 3, knots: 'clamped', margin: 0.1, preserve: 'xy', backend: gpu ? 'auto' : 'cpu', name: 'a.stl' };
  const d = await Deformer.create(bytes, options);
  const b: Backend = d.backend;
  const reason: string = d.backendReason;
  const L: Lattice = d.lattice;
  const [nu, nv, nw] = L.dims;
  const n: number = L.index(nu - 1, nv - 1, nw - 1);
  const [i, j, k] = L.ijk(n);
  L.select([i, j, k]).move([0, 0.1, 0]);
  L.move(new Vector3(0, 1, 0), L.selection);
  L.preset('twist', 'z', 90);
  L.setPoints(L.points());
  const file: LatticeFile = L.toJSON();
  const json: string = L.userJSON();
  const corrected: string = L.correctedJSON();
  L.load(JSON.parse(json) as object);
  L.load(file);
  L.load(corrected);
  L.configure({ dims: 4 });
  const drag: number = d.drag([0, 0, 1], new Vector3(0, 0, 2));
  d.setDragTarget(drag, { x: 0, y: 0, z: 3 });
  d.pin([1, 0, 0]);
  d.weights({ falloff: { center: [0, 0, 0], radius: 0.5 }, fixed: [true, false] });
  d.weights();
  d.preserve = 'none';
  d.referenceVolume = 2;
  d.referenceVolume = undefined;
  await d.update();
  await d.update({ readback: false });
  const outputs: GpuOutputs | null = d.gpu;
  const current: boolean = d.positionsCurrent;
  const measured: VolumeSummary = await d.measure();
  const exact: boolean | undefined = d.report?.exact;
  const residual: number | null | undefined = d.report?.constraintResidual;
  // @ts-expect-error: unknown update option
  await d.update({ readbak: false });
  const v: VolumeSummary | null = d.volume;
  const r: Report | null = d.report;
  const stages: Array<[string, number]> | undefined = r?.stageMs;
  const val: Validation = d.validation;
  const p: Float32Array = d.positions();
  const p64: Float64Array = d.positions64();
  const nrm: Float32Array = d.normals();
  const idx: Uint32Array = d.indices();
  const glb: Uint8Array = d.export('glb');
  const jac: Float32Array = d.jacobian();
  d.dispose();
  // @ts-expect-error: not a format
  d.export('fbx');
  // @ts-expect-error: not a preset
  L.preset('spin', 'z', 1);
  // @ts-expect-error: not an axis set
  d.preserve = 'xw';
  // @ts-expect-error: backend is read-only
  d.backend = 'cpu';
  // @ts-expect-error: unknown option
  await Deformer.create(bytes, { dimz: 4 });
  // @ts-expect-error: positions required
  await Deformer.create({ indices: [0, 1, 2] });
  const arrays = await Deformer.create({ positions: new Float32Array(9), indices: [0, 1, 2] });
  arrays.dispose();
  return (v?.relativeError ?? 0) + p.length + p64.length + nrm.length + idx.length + glb.length + jac.length + val.faces + stages!.length + reason.length + b.length + (outputs?.vertexCount ?? 0) + Number(current) + measured.corrected + Number(exact) + (residual ?? 0);
}

export function codeOf(e: unknown): IsovolErrorCode | undefined {
  if (e instanceof IsovolError) {
    const c: IsovolErrorCode = e.code;
    switch (c) {
      case 'not_closed':
      case 'disposed':
      case 'busy':
      case 'gpu_unavailable':
        return c;
      default:
        return c;
    }
  }
  return undefined;
}

export async function three(geometry: BufferGeometry): Promise<void> {
  const options: GeometryDeformerOptions = { dims: 5, normals: 'compute', preserve: 'xyz', weldTolerance: 0 };
  const g: IsovolGeometry = await createDeformer(geometry, options);
  g.lattice.preset('bend', 'y', 45);
  await g.update();
  await g.update({ renderer: undefined });
  g.apply();
  const map: Uint32Array = g.vertexMap;
  const same: BufferGeometry = g.geometry;
  g.deformer.drag([0, 0, 0], [0, 1, 0]);
  g.dispose();
  // @ts-expect-error: 'name' is for bytes only
  await createDeformer(geometry, { name: 'x.obj' });
  void map;
  void same;
}

export async function bakeInThree(mesh: Mesh): Promise<number> {
  const g = await createDeformer(mesh.geometry, { dims: 5 });
  const options: BakeAnimationOptions = { mesh, name: 'Twist', sliceMs: 10, onProgress: (p) => void p.solved, signal: new AbortController().signal };
  const take: Take = { format: 'isovol.take', version: 1, keys: [{ time: 0 }, { time: 1, presets: [{ preset: 'twist', axis: 'y', amount: 90 }] }] };
  const clip: AnimationClip = await g.bakeAnimation(take, options);
  new AnimationMixer(mesh).clipAction(clip).play();
  const baked: boolean = g.baked;
  g.clearBake();
  // @ts-expect-error: the mesh is an Object3D
  await g.bakeAnimation('{}', { mesh: 3 });
  return clip.duration + (baked ? 1 : 0);
}

export async function surfaces(): Promise<number> {
  const s: Surface = await Surface.example('sphere', { n: 20 });
  const scale: SurfaceScale = { coarseKnots: 'every:2' };
  const r: SurfaceEditReport = s.edit({ target: { patch: 'top', u: 0.5, v: 0.5 }, displacement: [0, 0, 0.1], scale, extent: { rings: 2 } });
  s.edit({ target: { controlPoint: { patch: 0, i: 3, j: 4 } }, displacement: { x: 0, y: 0, z: 0.1 }, scale: { level: 1 } });
  const t: SurfaceTessellation = s.tessellate(4);
  const uv: Float64Array = t.triangles.uv;
  const net: SurfaceControlNet = s.controlNet({ level: 0 });
  const n: number = threads() + (threadsReason().length > 0 ? 0 : 1);
  // @ts-expect-error: an unknown scale
  s.edit({ target: { patch: 0, u: 0, v: 0 }, displacement: [0, 0, 1], scale: 'coarse' });
  const bytes: Uint8Array = s.export('obj', 8);
  const text: string = s.surfaceJSON();
  s.dispose();
  return r.relativeError + uv.length + net.points.length + n + bytes.length + text.length;
}

export async function gizmo(mesh: Mesh, element: HTMLElement): Promise<void> {
  const target = await createDeformer(mesh.geometry, { dims: 5 });
  const helper = new LatticeHelper(target, { nodeSize: 12, color: 0x88aaff, showFolds: true, depthTest: false });
  mesh.add(helper);
  const camera = new PerspectiveCamera(50, 1, 0.1, 100);
  const controls = new LatticeControls(target, camera, element, { helper, keyboard: true, pickRadius: 8 });
  controls.camera = new OrthographicCamera(-1, 1, 1, -1);
  const mode: LatticeControlsMode = 'surface';
  controls.mode = mode;
  const axis: LatticeAxis = 'x';
  controls.axis = axis;
  controls.enabled = false;
  controls.boxSelect = true;
  const undo: Float64Array[] = [];
  controls.addEventListener('edit-end', (e) => {
    const kind: LatticeEditKind = e.kind;
    undo.push(e.before);
    void e.after.length;
    void kind;
  });
  controls.addEventListener('dragging-changed', (e) => {
    const dragging: boolean = e.value;
    void dragging;
  });
  controls.addEventListener('select', (e) => void e.selection.length);
  controls.addEventListener('change', () => undefined);
  controls.addEventListener('error', (e) => void e.error);
  const ev: LatticeControlsEventMap['select'] = { selection: new Uint32Array(0) };
  controls.select(ev.selection);
  const n: number = controls.pickNode(10, 10);
  const at: { x: number; y: number } | null = controls.nodeClientPosition(0);
  const hit = controls.pickSurface(5, 5);
  if (hit !== null) target.deformer.drag(hit.source, hit.point);
  await controls.update();
  await controls.clearPins();
  helper.hovered = n;
  helper.update();
  // @ts-expect-error: not a mode
  controls.mode = 'lattice';
  // @ts-expect-error: not an axis
  controls.axis = 'w';
  controls.dispose();
  helper.dispose();
  void at;
}
