/**
 * The lattice gizmo's gestures, as data: what each pointer and key gesture of
 * {@link LatticeControls} does. The table is the documentation (the package README prints it)
 * and the test plan: the demo page's and the example app's end-to-end suites each run every row
 * and fail on a row they do not cover. `why` says which habit a row follows where there was a
 * choice: three.js users work beside `OrbitControls` and `TransformControls`.
 *
 * @module
 */

/** One gesture of {@link LATTICE_GESTURES}. */
export interface LatticeGesture {
  /** A stable name (the end-to-end suites key their checks by it). */
  readonly id: string;
  /** The controls' mode it applies in. */
  readonly mode: 'nodes' | 'surface' | 'both';
  /** What the user does. */
  readonly gesture: string;
  /** What happens. */
  readonly does: string;
  /** Why, where a habit was chosen over another. */
  readonly why?: string;
}

/** Every gesture of {@link LatticeControls}, in the order the README lists them. */
export const LATTICE_GESTURES: readonly LatticeGesture[] = Object.freeze([
  { id: 'click-node', mode: 'nodes', gesture: 'Click a node', does: 'Selects it (only it).' },
  { id: 'shift-click-node', mode: 'nodes', gesture: 'Shift-click a node', does: 'Adds it to the selection, or removes it.' },
  {
    id: 'drag-node',
    mode: 'nodes',
    gesture: 'Drag a node',
    does: 'Moves the selection (the node joins it first) in the view plane through the selection’s centre.',
  },
  {
    id: 'axis-key',
    mode: 'nodes',
    gesture: 'X, Y or Z, then drag a node',
    does: 'Locks drags to that lattice axis (the point on the axis nearest the pointer’s ray); the same key again unlocks.',
  },
  {
    id: 'drag-arrow',
    mode: 'nodes',
    gesture: 'Drag an arrow of the selection',
    does: 'Moves the selection along that lattice axis only (the arrows are drawn while nodes are selected).',
    why: 'TransformControls’ translate arrows.',
  },
  {
    id: 'ctrl-drag-empty',
    mode: 'nodes',
    gesture: 'Ctrl/⌘-drag from empty space',
    does: 'Selects the nodes inside the box; with Shift too, adds them. `boxSelect = true` does the same for the next drag (touch).',
  },
  {
    id: 'shift-drag-empty',
    mode: 'nodes',
    gesture: 'Shift-drag from empty space',
    does: 'Left to the camera controls (OrbitControls pans).',
    why: 'OrbitControls pans on Shift-drag, so box selection is Ctrl/⌘ (the gizmo takes that drag before OrbitControls sees it).',
  },
  { id: 'drag-empty', mode: 'both', gesture: 'Drag from empty space', does: 'Left to the camera controls (OrbitControls orbits).' },
  {
    id: 'click-empty',
    mode: 'nodes',
    gesture: 'Click empty space',
    does: 'Clears the selection (a Shift-click keeps it).',
  },
  {
    id: 'escape',
    mode: 'both',
    gesture: 'Escape',
    does: 'During a drag, cancels it (the lattice goes back); otherwise clears the selection and the axis lock.',
    why: 'As in editors: Escape undoes what is in progress, and otherwise clears.',
  },
  {
    id: 'drag-surface',
    mode: 'surface',
    gesture: 'Drag a point of the mesh',
    does: 'The grabbed surface point follows the pointer exactly (the paper’s point constraint), in the view plane, or along the locked axis by the same rule as node drags; on release the corrected lattice becomes the lattice.',
    why: 'One axis rule for nodes and surface points.',
  },
  { id: 'shift-click-surface', mode: 'surface', gesture: 'Shift-click the mesh', does: 'Pins that surface point where it is; later drags keep it there.' },
]);
