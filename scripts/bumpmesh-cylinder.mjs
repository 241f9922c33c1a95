// Drives BumpMesh's own export pipeline (its public `js/` modules, from a local checkout
// given on the command line; nothing of it lives in this repository) on one model, with the
// settings that make its job the same as tabby's fill of a cylinder's side:
//
//   - cylindrical projection (mapping mode 3) about the model's bounding-box centre, its
//     tile snapped to a whole number of tiles around the circumference, as its editor does
//     with "seamless wrap" on (scale = C / round(C / tile), C = 2π·r, r = half the box's
//     larger horizontal side), the same scale along the axis ("lock scale");
//   - the top and bottom caps masked (angle limits of 5°), so only the side is textured;
//   - its displacement `gray · amplitude` along the smooth normal (symmetric displacement
//     off), the refine length and triangle budget given.
//
// It writes the displaced mesh as a binary STL and prints, on one line each,
// `BUMPMESH tris=N` and `MAPPING {json}` (the numbers the projection used), for the
// deviation script (scripts/deviation.py) to rebuild the surface BumpMesh meant to make.
//
//   node bumpmesh-cylinder.mjs BUMPMESH_DIR model.stl image.gray tile depth refine maxTris out.stl
//
// `image.gray` is `columns rows\n` followed by one byte per pixel, rows from the top.
import { readFileSync, writeFileSync } from 'fs';
import { join } from 'path';
import { pathToFileURL } from 'url';

const [dir, stlPath, grayPath, tileArg, depthArg, refineArg, maxArg, outPath] = process.argv.slice(2);
if (!outPath) {
  console.error('usage: node bumpmesh-cylinder.mjs DIR model.stl image.gray tile depth refine maxTris out.stl');
  process.exit(2);
}
const load = (rel) => import(pathToFileURL(join(dir, rel)).href);
const { THREE } = await load('js/threeCompat.js');
const { runExportPipeline } = await load('js/exportPipeline.js');
const { buildFaceWeights } = await load('js/exclusion.js');

function readStl(path) {
  const b = readFileSync(path);
  const n = b.readUInt32LE(80);
  const pos = new Float32Array(n * 9);
  let o = 84;
  for (let i = 0; i < n; i++) {
    o += 12;
    for (let v = 0; v < 9; v++) { pos[i * 9 + v] = b.readFloatLE(o); o += 4; }
    o += 2;
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.computeVertexNormals();
  return g;
}

function readGray(path) {
  const b = readFileSync(path);
  const end = b.indexOf(10);
  const [width, height] = b.toString('ascii', 0, end).split(' ').map(Number);
  const gray = b.subarray(end + 1, end + 1 + width * height);
  if (gray.length !== width * height) throw new Error(`${path}: ${gray.length} pixels, not ${width}×${height}`);
  const data = new Uint8ClampedArray(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    data[4 * i] = data[4 * i + 1] = data[4 * i + 2] = gray[i];
    data[4 * i + 3] = 255;
  }
  return { data, width, height };
}

// The angle mask of its own bench: faces within the limits of straight down or up are
// excluded (weight 1), so their vertices do not move.
function faceWeights(geometry, settings) {
  const weights = buildFaceWeights(geometry, new Set(), false);
  const p = geometry.attributes.position;
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  for (let t = 0; t < p.count / 3; t++) {
    a.fromBufferAttribute(p, 3 * t); b.fromBufferAttribute(p, 3 * t + 1); c.fromBufferAttribute(p, 3 * t + 2);
    const n = new THREE.Vector3().crossVectors(b.clone().sub(a), c.clone().sub(a));
    const area = n.length();
    const nz = area > 1e-12 ? n.z / area : 0;
    const angle = Math.acos(Math.abs(nz)) * 180 / Math.PI;
    const limit = nz < 0 ? settings.bottomAngleLimit : settings.topAngleLimit;
    if (limit > 0 && angle <= limit) weights[3 * t] = weights[3 * t + 1] = weights[3 * t + 2] = 1;
  }
  return weights;
}

const geometry = readStl(stlPath);
geometry.computeBoundingBox();
const bb = geometry.boundingBox;
const bounds = {
  min: bb.min.clone(), max: bb.max.clone(),
  size: new THREE.Vector3().subVectors(bb.max, bb.min),
  center: new THREE.Vector3().addVectors(bb.min, bb.max).multiplyScalar(0.5),
};
const radius = Math.max(bounds.size.x, bounds.size.y) * 0.5;
const circumference = 2 * Math.PI * radius;
const tiles = Math.max(1, Math.round(circumference / +tileArg));
const scale = circumference / tiles;
const settings = {
  mappingMode: 3, scaleU: scale, scaleV: scale, amplitude: +depthArg, textureHeight: 0.5,
  invertDisplacement: false, offsetU: 0, offsetV: 0, rotation: 0,
  refineLength: +refineArg, maxTriangles: +maxArg, lockScale: true,
  bottomAngleLimit: 5, topAngleLimit: 5, mappingBlend: 1, seamBandWidth: 0.5,
  textureSmoothing: 0, blendNormalSmoothing: 32, capAngle: 20, boundaryFalloff: 0,
  symmetricDisplacement: false, noDownwardZ: false, smoothBottom: true,
  harvestFlatFaces: true, harvestTol: 0.005, snapSeamlessWrap: true,
  cylinderCenterX: null, cylinderCenterY: null, cylinderRadius: null,
  regularizeEnabled: true, regularizeAspectThreshold: 5, regularizeSlack: 3.0,
  regularizeAggressiveSlack: 8.0, regularizeExtremeAspect: 8,
  regularizeNormalDeg: 15, regularizeAggressiveNormalDeg: 25, regularizeSecondPassMul: 1.1,
};
const image = readGray(grayPath);
const result = await runExportPipeline({
  positions: geometry.attributes.position.array,
  faceWeights: faceWeights(geometry, settings),
  imageData: image,
  imgWidth: image.width,
  imgHeight: image.height,
  settings,
  bounds,
  regularizeOpts: {
    aspectThreshold: settings.regularizeAspectThreshold,
    slack: settings.regularizeSlack,
    aggressiveSlack: settings.regularizeAggressiveSlack,
    extremeSliverAspect: settings.regularizeExtremeAspect,
    maxNormalDeltaCos: Math.cos(settings.regularizeNormalDeg * Math.PI / 180),
    aggressiveNormalDeltaCos: Math.cos(settings.regularizeAggressiveNormalDeg * Math.PI / 180),
  },
  mode: 'export',
}, () => {});

const positions = result.positions;
const triangles = positions.length / 9;
const out = Buffer.alloc(84 + 50 * triangles);
out.writeUInt32LE(triangles, 80);
for (let t = 0; t < triangles; t++) {
  const o = 84 + 50 * t + 12;
  for (let k = 0; k < 9; k++) out.writeFloatLE(positions[9 * t + k], o + 4 * k);
}
writeFileSync(outPath, out);
console.log(`BUMPMESH tris=${triangles}`);
console.log('MAPPING ' + JSON.stringify({
  mode: 'cylindrical', center: [bounds.center.x, bounds.center.y], min_z: bounds.min.z,
  radius, circumference, tiles, tile: scale, amplitude: settings.amplitude,
  symmetric: settings.symmetricDisplacement, refine: settings.refineLength,
}));
