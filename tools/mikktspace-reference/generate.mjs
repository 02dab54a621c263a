// Runs the reference MikkTSpace implementation (npm "mikktspace", a WebAssembly build of
// gltf-rs/mikktspace, the Rust port of Mikkelsen's mikktspace.c) on indexed meshes and writes a
// fixture with each mesh plus the reference tangent of every triangle corner.
//
//   node generate.mjs MESHES.json OUT.json
//
// MESHES.json: {"meshes": [{"name", "note", "positions": [x,y,z,...], "normals": [...],
//                           "uvs": [u,v,...], "indices": [...]}, ...]}   (skin_mikktspace_meshes)
// OUT.json:    the same meshes, each with "tangents": [x,y,z,w, ...], one vec4 per entry of
//              "indices" (corner c of triangle f is entry 3f + c), xyz rounded to 7 significant
//              digits, w exactly +1 or -1.
import { readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
// The CommonJS entry point: Node's ES-module loader does not import .wasm directly.
const { generateTangents } = require('mikktspace');
const mikktspaceVersion = require('mikktspace/package.json').version;

const [input, output] = process.argv.slice(2);
if (!input || !output) {
  console.error('usage: node generate.mjs MESHES.json OUT.json');
  process.exit(2);
}

const round7 = (x) => {
  const r = Number(x.toPrecision(7));
  return r === 0 ? 0 : r; // no -0
};

const { meshes } = JSON.parse(readFileSync(input, 'utf8'));
const lines = [];
for (const mesh of meshes) {
  const { positions, normals, uvs, indices } = mesh;
  const vertexCount = positions.length / 3;
  if (normals.length !== 3 * vertexCount || uvs.length !== 2 * vertexCount || indices.length % 3 !== 0)
    throw new Error(`${mesh.name}: inconsistent stream sizes`);
  // De-index: MikkTSpace wants one entry per triangle corner and welds identical
  // (position, normal, uv) corners itself.
  const corners = indices.length;
  const p = new Float32Array(3 * corners), n = new Float32Array(3 * corners), t = new Float32Array(2 * corners);
  indices.forEach((v, c) => {
    if (!(v >= 0 && v < vertexCount)) throw new Error(`${mesh.name}: index ${c} out of range`);
    for (let k = 0; k < 3; ++k) {
      p[3 * c + k] = positions[3 * v + k];
      n[3 * c + k] = normals[3 * v + k];
    }
    for (let k = 0; k < 2; ++k) t[2 * c + k] = uvs[2 * v + k];
  });
  const tangents = generateTangents(p, n, t);
  if (tangents.length !== 4 * corners) throw new Error(`${mesh.name}: reference returned ${tangents.length} floats`);
  const out = [];
  for (let c = 0; c < corners; ++c) {
    for (let k = 0; k < 3; ++k) out.push(round7(tangents[4 * c + k]));
    out.push(tangents[4 * c + 3] < 0 ? -1 : 1);
  }
  lines.push(JSON.stringify({ ...mesh, tangents: out }));
  console.error(`${mesh.name.padEnd(16)} ${String(vertexCount).padStart(5)} vertices ${String(corners / 3).padStart(5)} triangles`);
}
const header = JSON.stringify({
  generator: `tools/mikktspace-reference/generate.mjs, npm mikktspace ${mikktspaceVersion} (gltf-rs/mikktspace in WebAssembly)`,
  tangents: 'one vec4 per index (triangle corner): MikkTSpace tangent xyz (7 significant digits), w = handedness +1/-1',
});
writeFileSync(output, `${header.slice(0, -1)},\n"meshes": [\n${lines.join(',\n')}\n]}\n`);
