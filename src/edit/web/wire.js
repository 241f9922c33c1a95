// The binary mesh of GET mesh and GET result, as src/edit/wire.rs writes it.

import * as THREE from 'three';

/** Reads GET mesh: the binary form documented in src/edit/wire.rs. */
export function decodeMesh(buffer) {
  const words = new DataView(buffer);
  const magic = new TextDecoder().decode(new Uint8Array(buffer, 0, 8));
  if (magic !== 'TABBYMSH' || words.getUint32(8, true) !== 1) throw new Error('not a tabby mesh');
  const count = words.getUint32(12, true);
  let at = 16;
  const objects = [];
  for (let i = 0; i < count; i++) {
    const v = words.getUint32(at, true);
    const t = words.getUint32(at + 4, true);
    const m = new Float32Array(buffer, at + 8, 12);
    const labelLength = words.getUint32(at + 56, true);
    const label = new TextDecoder().decode(new Uint8Array(buffer, at + 60, labelLength));
    at += 60 + Math.ceil(labelLength / 4) * 4;
    const positions = new Float32Array(buffer, at, 3 * v);
    at += 12 * v;
    const triangles = new Uint32Array(buffer, at, 3 * t);
    at += 12 * t;
    const matrix = new THREE.Matrix4().set(
      m[0], m[3], m[6], m[9], m[1], m[4], m[7], m[10], m[2], m[5], m[8], m[11], 0, 0, 0, 1);
    objects.push({ label, positions, triangles, matrix });
  }
  return objects;
}
