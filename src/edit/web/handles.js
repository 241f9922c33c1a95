// On-screen handles of the selected demonstrated unit: a ring with a round knob that turns the
// unit about its normal, and a square knob that scales it. Both lie in the unit's tangent
// plane; a drag follows the pointer's ray into that plane. The turn is the angle swept about
// the centre, counter-clockwise seen from outside (the hints' sense of `rotation`); the scale
// is the ratio of the pointer's distance from the centre to the knob's. The page turns them
// into the demonstrated unit's `rotation` and `scale` in the hints; nothing else is computed.

import * as THREE from 'three';

const COLORS = { rotate: 0x1f7ae0, scale: 0x1aa35a };

/** The handles: `scene` holds them (world frame), drawn over the model. */
export class Handles {
  constructor(scene) {
    this.group = new THREE.Group();
    this.group.renderOrder = 10;
    scene.add(this.group);
    this.unit = null; // { k, center, normal, reach, t1, t2, radius }
    this.drag = null; // { kind, start (Vector3 in the plane), knobAt }
    const material = (color) => new THREE.MeshBasicMaterial({ color, depthTest: false, transparent: true });
    this.rotateKnob = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), material(COLORS.rotate));
    this.scaleKnob = new THREE.Mesh(new THREE.BoxGeometry(1.4, 1.4, 1.4), material(COLORS.scale));
    this.ring = new THREE.LineLoop(new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color: COLORS.rotate, depthTest: false, transparent: true }));
    for (const o of [this.ring, this.rotateKnob, this.scaleKnob]) {
      o.renderOrder = 10;
      this.group.add(o);
    }
    this.group.visible = false;
  }

  /** Shows the handles on `mark` ({ k, center, normal, reach }, world frame), or hides them. */
  show(mark) {
    this.drag = null;
    if (!mark) {
      this.unit = null;
      this.group.visible = false;
      return;
    }
    const n = mark.normal.clone().normalize();
    const axis = Math.abs(n.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
    const t1 = axis.addScaledVector(n, -axis.dot(n)).normalize();
    const t2 = new THREE.Vector3().crossVectors(n, t1);
    const radius = 1.6 * mark.reach;
    this.unit = { ...mark, normal: n, t1, t2, radius };
    const ring = [];
    for (let i = 0; i < 64; i++) {
      const a = (2 * Math.PI * i) / 64;
      ring.push(this.at(radius * Math.cos(a), radius * Math.sin(a)));
    }
    this.ring.geometry.dispose();
    this.ring.geometry = new THREE.BufferGeometry().setFromPoints(ring);
    const knob = 0.16 * radius;
    this.rotateKnob.scale.setScalar(knob);
    this.scaleKnob.scale.setScalar(knob);
    this.place(0, 1);
    this.group.visible = true;
  }

  /** The world point at (a, b) in the tangent plane's frame (t1, t2) about the centre. */
  at(a, b) {
    const u = this.unit;
    return u.center.clone().addScaledVector(u.t1, a).addScaledVector(u.t2, b);
  }

  /** The knobs for a turn of `degrees` and a scale `factor` of the one shown. */
  place(degrees, factor) {
    const { radius } = this.unit;
    const a = THREE.MathUtils.degToRad(degrees);
    this.rotateKnob.position.copy(this.at(radius * Math.cos(a), radius * Math.sin(a)));
    const s = 0.7 * radius * factor;
    this.scaleKnob.position.copy(this.at(s * Math.cos(a - Math.PI / 4), s * Math.sin(a - Math.PI / 4)));
  }

  /** The world point where `ray` meets the tangent plane, or null. */
  onPlane(ray) {
    const u = this.unit;
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(u.normal, u.center);
    return ray.intersectPlane(plane, new THREE.Vector3());
  }

  /** Starts a drag if `raycaster` hits a knob: true when it did. */
  grab(raycaster) {
    if (!this.unit) return false;
    const hit = raycaster.intersectObjects([this.rotateKnob, this.scaleKnob], false)[0];
    if (!hit) return false;
    const kind = hit.object === this.rotateKnob ? 'rotate' : 'scale';
    const start = this.onPlane(raycaster.ray) ?? hit.object.position.clone();
    this.drag = { kind, start, degrees: 0, factor: 1 };
    return true;
  }

  /**
   * Follows a drag to `raycaster`'s ray: { kind, degrees, factor } swept since the grab, or
   * null when the ray misses the plane.
   */
  move(raycaster) {
    const d = this.drag;
    const p = d && this.onPlane(raycaster.ray);
    if (!p) return null;
    const u = this.unit;
    const [from, to] = [d.start, p].map((q) => q.clone().sub(u.center));
    if (d.kind === 'rotate') {
      const angle = (q) => Math.atan2(q.dot(u.t2), q.dot(u.t1));
      let degrees = THREE.MathUtils.radToDeg(angle(to) - angle(from));
      degrees = ((degrees + 540) % 360) - 180;
      d.degrees = degrees;
    } else {
      d.factor = Math.max(0.05, to.length() / Math.max(1e-12, from.length()));
    }
    this.place(d.degrees, d.factor);
    return { kind: d.kind, degrees: d.degrees, factor: d.factor };
  }

  /** Ends a drag: what it swept, or null when none was going on. */
  release() {
    const d = this.drag;
    this.drag = null;
    return d && { kind: d.kind, degrees: d.degrees, factor: d.factor };
  }

  /**
   * The world point to drag a knob to for a turn of `degrees` (kind `rotate`) or a scale
   * `factor` (kind `scale`), from where it is now.
   */
  target(kind, amount) {
    const { radius } = this.unit;
    if (kind === 'rotate') {
      const a = THREE.MathUtils.degToRad(amount);
      return this.at(radius * Math.cos(a), radius * Math.sin(a));
    }
    const s = 0.7 * radius * amount;
    return this.at(s * Math.cos(-Math.PI / 4), s * Math.sin(-Math.PI / 4));
  }
}
