// Makes public/bunny.glb from the repository's assets/bunny.off with the isovol package itself
// (the one installed from the packed tarball): read the OFF, export it as binary glTF.
// Run: node scripts/make-model.mjs [out.glb]   (after installing the tarball, see README.md)
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { init, Deformer } from 'isovol';

const here = (p) => fileURLToPath(new URL(p, import.meta.url));
const src = here('../../../assets/bunny.off');
const out = process.argv[2] ?? here('../public/bunny.glb');

await init();
const d = await Deformer.create(readFileSync(src), { backend: 'cpu', name: 'bunny.off' });
const glb = d.export('glb');
d.dispose();
writeFileSync(out, glb);
console.log(`wrote ${out} (${glb.length} bytes)`);
