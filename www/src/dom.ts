// The page's document: element lookup, the notice line, the query string. Elements that never
// change are looked up once; the rest by id where they are used (ids are the page's interface
// to its HTML and to the tests).

import { IsovolError } from 'isovol';

/** The element with `id`; a missing one is a broken page, so it throws. */
export const $ = <T extends HTMLElement>(id: string): T => {
  const e = document.getElementById(id);
  if (e === null) throw new Error(`page is missing #${id}`);
  return e as T;
};
export const viewport = $<HTMLDivElement>('viewport');
export const boxEl = $<HTMLDivElement>('box');
export const noticeEl = $<HTMLDivElement>('notice');
export const statusEl = $<HTMLDivElement>('status');
export const fileInput = $<HTMLInputElement>('file');
export const latticeInput = $<HTMLInputElement>('lattice-file');
export const input = (id: string): HTMLInputElement => $<HTMLInputElement>(id);
export const select = (id: string): HTMLSelectElement => $<HTMLSelectElement>(id);

/**
 * `?backend=cpu` (CPU volume pipeline, WebGL2 drawing), `?render=webgl2|webgpu`, `?mesh=URL`
 * (the first mesh), `?test` (the test hooks).
 */
export const params = new URLSearchParams(location.search);

export function setText(id: string, text: string): void {
  $(id).textContent = text;
}

export function notice(text: string, kind: 'info' | 'warn' | 'error' = 'info'): void {
  noticeEl.textContent = text;
  noticeEl.className = text === '' ? '' : `show ${kind}`;
}

export function describeError(e: unknown): string {
  if (e instanceof IsovolError) return `${e.code}: ${e.message}`;
  return e instanceof Error ? e.message : String(e);
}
