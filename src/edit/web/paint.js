// The brush of `tabby edit`: include and exclude strokes painted on the surface, kept in the
// hints as `"region": {"paint": {...}}` (see the README's hints section). The page records the
// brush's path and draws it; which faces a stroke covers is decided by the server
// (src/region/paint.rs), and the page shows that as the region it draws.
//
// The first stroke turns the texture's region into a paint region: an include stroke starts
// from nothing (the region is what is painted in), an exclude stroke keeps the region there
// was as the paint's `base` (the region minus what is painted out).

import * as THREE from 'three';

const COLORS = { include: 0x23a04a, exclude: 0xd8322a };

/** Adds a stroke (points in the hints' units and frame) to texture `t`'s paint region. */
export function addStroke(t, side, points, radius) {
  let region = t.region ?? 'auto';
  if (!(typeof region === 'object' && region.paint)) {
    region = { paint: side === 'exclude' ? { base: region } : {} };
  }
  (region.paint[side] ??= []).push({ points, radius });
  t.region = region;
}

/** Removes texture `t`'s paint: its region becomes the paint's base again (or `auto`). */
export function clearPaint(t) {
  if (typeof t.region === 'object' && t.region.paint) t.region = t.region.paint.base ?? 'auto';
}

/** The strokes of texture `t`: [{ side, points, radius }]. */
export function strokesOf(t) {
  const paint = typeof t.region === 'object' ? t.region.paint : null;
  if (!paint) return [];
  return ['include', 'exclude'].flatMap((side) => (paint[side] ?? []).map((s) => ({ side, ...s })));
}

/**
 * The brush: its mode and radius from the page's controls, the stroke being drawn, and the
 * drawing of every stroke of the hints as translucent spheres along its path.
 */
export class Brush {
  /**
   * `controls`: { mode: <select>, radius: <input> }; `group`: where strokes are drawn (in
   * world coordinates); `finish(side, points, radius, object)`: called with a finished
   * stroke's model-frame points and the index of the object it is on.
   */
  constructor(controls, group, finish) {
    this.controls = controls;
    this.group = group;
    this.finish = finish;
    this.stroke = null; // { side, object, points: [[x, y, z]], matrix }
    this.sphere = new THREE.IcosahedronGeometry(1, 1);
    this.materials = Object.fromEntries(Object.entries(COLORS).map(([side, color]) => [side,
      new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.35, depthWrite: false })]));
  }

  /** `include`, `exclude`, or null when the brush is off. */
  mode() { return this.controls.mode.value || null; }

  /** The brush's radius in the hints' units. */
  radius() { return Math.max(0.01, Number(this.controls.radius.value) || 1); }

  /** Starts a stroke at a surface hit (see editor.js `pick`); `matrix` places its object. */
  down(hit, matrix) {
    this.stroke = { side: this.mode(), object: hit.object, points: [hit.local], matrix };
  }

  /** Extends the stroke to a hit of the same object, once the brush has moved a third of its
   * radius (`scale`: hints length per model length). */
  move(hit, scale) {
    const s = this.stroke;
    if (!s || !hit || hit.object !== s.object) return false;
    const last = new THREE.Vector3(...s.points[s.points.length - 1]);
    if (last.distanceTo(new THREE.Vector3(...hit.local)) * scale < this.radius() / 3) return false;
    s.points.push(hit.local);
    return true;
  }

  /** Ends the stroke and hands it to `finish`; false when there was none. */
  up() {
    const s = this.stroke;
    this.stroke = null;
    if (!s) return false;
    this.finish(s.side, s.points, this.radius(), s.object);
    return true;
  }

  /**
   * Draws texture `t`'s strokes and the one being drawn: a sphere of the brush's radius at
   * every point and between points no farther apart than the radius. `matrix` places the
   * texture's object; `scale` is hints length per model length.
   */
  draw(t, matrix, scale) {
    for (const child of [...this.group.children]) {
      this.group.remove(child);
      child.dispose?.();
    }
    const strokes = strokesOf(t).map((s) => ({
      side: s.side, radius: s.radius / scale, points: s.points.map((p) => p.map((x) => x / scale)),
    }));
    if (this.stroke) {
      strokes.push({ side: this.stroke.side, radius: this.radius() / scale, points: this.stroke.points });
    }
    for (const side of Object.keys(COLORS)) {
      const centres = [];
      for (const s of strokes.filter((x) => x.side === side)) {
        const points = s.points.map((p) => new THREE.Vector3(...p));
        centres.push({ at: points[0], radius: s.radius });
        for (let i = 1; i < points.length; i++) {
          const steps = Math.ceil(points[i - 1].distanceTo(points[i]) / s.radius);
          for (let k = 1; k <= steps; k++) {
            centres.push({ at: points[i - 1].clone().lerp(points[i], k / steps), radius: s.radius });
          }
        }
      }
      if (!centres.length) continue;
      const spheres = new THREE.InstancedMesh(this.sphere, this.materials[side], centres.length);
      const place = new THREE.Matrix4();
      centres.forEach((c, i) => {
        place.makeScale(c.radius, c.radius, c.radius).setPosition(c.at);
        spheres.setMatrixAt(i, place.clone().premultiply(matrix));
      });
      spheres.renderOrder = 2;
      this.group.add(spheres);
    }
  }
}
