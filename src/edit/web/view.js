// The model as the page shows it: each object shaded on its plate, with the mesh that draws its
// region (sharing its vertices), the bed under them, and the applied result read back.

import * as THREE from 'three';

const COLORS = { model: 0xc4c4be, region: 0x78aae6, bed: 0x8a8a80, result: 0xd8b46a };

/**
 * Adds `objects` (as wire.js reads them) to `scene`, with the bed under them. Returns their
 * box and, per object, { label, group, mesh, geometry, region, triangles, all } (`all`: the
 * index of every face, which the mesh draws while no region is shown).
 */
export function addModel(scene, objects) {
  const box = new THREE.Box3();
  const added = [];
  for (const o of objects) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(o.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(o.triangles, 1));
    geometry.computeVertexNormals();
    geometry.computeBoundingBox();
    const surface = (color) => new THREE.MeshLambertMaterial({
      color, flatShading: o.triangles.length < 600000,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    const material = surface(COLORS.model);
    const mesh = new THREE.Mesh(geometry, material);
    const group = new THREE.Group();
    group.matrixAutoUpdate = false;
    group.matrix.copy(o.matrix);
    group.add(mesh);
    scene.add(group);
    group.updateMatrixWorld(true);
    box.union(geometry.boundingBox.clone().applyMatrix4(o.matrix));
    const region = new THREE.Mesh(new THREE.BufferGeometry(), surface(COLORS.region));
    region.geometry.setAttribute('position', geometry.getAttribute('position'));
    region.geometry.setAttribute('normal', geometry.getAttribute('normal'));
    region.visible = false;
    group.add(region);
    added.push({
      label: o.label, group, mesh, geometry, region, triangles: o.triangles.length / 3, all: geometry.index,
    });
  }
  markBed(scene, box);
  return { box, added };
}

/** The bed: the plane z = lowest point of the plate, under the model, with a grid. */
function markBed(scene, box) {
  const size = box.getSize(new THREE.Vector3());
  const centre = box.getCenter(new THREE.Vector3());
  const side = 1.4 * Math.max(size.x, size.y, 1);
  const grid = new THREE.GridHelper(side, 10, COLORS.bed, 0xbdbdb4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(centre.x, centre.y, box.min.z - 1e-3 * side);
  scene.add(grid);
  const plate = new THREE.Mesh(new THREE.PlaneGeometry(side, side),
    new THREE.MeshBasicMaterial({ color: 0xdddcd4, transparent: true, opacity: 0.5, side: THREE.DoubleSide }));
  plate.position.copy(grid.position).setZ(grid.position.z - 1e-3 * side);
  scene.add(plate);
}

/** The applied model (`objects` as wire.js reads them) as one group, placed on the plate. */
export function modelOf(objects) {
  const group = new THREE.Group();
  for (const o of objects) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(o.positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(o.triangles, 1));
    geometry.computeVertexNormals();
    const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ color: COLORS.result, flatShading: true }));
    mesh.matrixAutoUpdate = false;
    mesh.matrix.copy(o.matrix);
    group.add(mesh);
  }
  return group;
}
