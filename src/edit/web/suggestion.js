// A suggestion as POST suggest?wire answers it (src/edit/wire/suggestion.rs), read and drawn:
// the region tinted on the model, every unit's outline as lines on the surface (the
// demonstrated ones in magenta, those `apply` would drop in orange). The page computes
// nothing of the pipeline; it only views the server's arrays and draws them.

import * as THREE from 'three';

const COLORS = { unit: 0x3c3246, demonstrated: 0xd0206a, dropped: 0xe66e1e };

/**
 * Reads the binary answer: the head (JSON), with each texture's `region.faces` (when sent)
 * a Uint32Array of face indices and its `outline` a Float32Array of x, y, z points.
 */
export function decodeSuggestion(buffer) {
  const words = new DataView(buffer);
  const magic = new TextDecoder().decode(new Uint8Array(buffer, 0, 8));
  if (magic !== 'TABBYSUG' || words.getUint32(8, true) !== 1) throw new Error('not a tabby suggestion');
  const length = words.getUint32(12, true);
  const head = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 16, length)));
  const data = 16 + Math.ceil(length / 4) * 4;
  for (const t of head.textures) {
    if (t.region?.faces) t.region.faces = new Uint32Array(buffer, data + t.region.faces.offset, t.region.faces.count);
    t.outline = new Float32Array(buffer, data + t.outline.offset, 3 * t.outline.count);
  }
  return head;
}

/** The `Server-Timing` of `response` as { name: milliseconds }. */
export function serverTiming(response) {
  return Object.fromEntries((response.headers.get('Server-Timing') ?? '').split(',')
    .map((m) => m.trim().match(/^(\w+);dur=([\d.]+)$/)).filter(Boolean).map((m) => [m[1], Number(m[2])]));
}

/**
 * What the page draws of suggestions: per object the region it holds (by digest, so that an
 * unchanged region is neither sent again nor rebuilt), and the outlines of the last one.
 */
export class SuggestionView {
  /** `overlay`: the group the outlines go in (world frame); `shown`: the page's objects. */
  constructor(overlay, shown) {
    this.overlay = overlay;
    this.shown = shown;
    this.regions = new Map(); // object index -> { digest, inside, outside (index attributes) }
    this.marks = []; // per demonstrated unit drawn: { k, center, normal (world), reach }
    this.materials = new THREE.LineBasicMaterial({ vertexColors: true });
  }

  /** The digests of the regions held, for the request's `have`. */
  held() { return [...this.regions.values()].map((r) => r.digest); }

  /** Removes the outlines and hides the regions. */
  clear() {
    for (const child of [...this.overlay.children]) {
      this.overlay.remove(child);
      child.geometry?.dispose();
    }
    for (const s of this.shown) {
      s.region.visible = false;
      s.mesh.geometry.setIndex(s.all);
    }
    this.marks = [];
  }

  /** Draws `head`; `lift` raises the outlines off the surface (model units). */
  draw(head, lift) {
    this.clear();
    for (const t of head.textures) {
      const s = this.shown[t.object];
      if (t.region) this.tint(s, t.object, t.region);
      this.outlines(s, t, lift, t === head.textures[0]);
    }
  }

  /**
   * Tints object `s`'s region: its faces as sent, or the ones held under that digest. The
   * region's faces are drawn in the region's colour and the model's other faces in its own,
   * so that every face is drawn once.
   */
  tint(s, object, region) {
    let held = this.regions.get(object);
    if (region.faces) {
      const all = s.all.array;
      const inRegion = new Uint8Array(s.triangles);
      for (const f of region.faces) inRegion[f] = 1;
      const inside = new Uint32Array(3 * region.faces.length);
      const outside = new Uint32Array(all.length - inside.length);
      let [i, o] = [0, 0];
      for (let f = 0; f < s.triangles; f++) {
        const [to, at] = inRegion[f] ? [inside, i] : [outside, o];
        to[at] = all[3 * f]; to[at + 1] = all[3 * f + 1]; to[at + 2] = all[3 * f + 2];
        if (inRegion[f]) i += 3; else o += 3;
      }
      held = {
        digest: region.digest,
        inside: new THREE.BufferAttribute(inside, 1),
        outside: new THREE.BufferAttribute(outside, 1),
      };
      this.regions.set(object, held);
    } else if (!held || held.digest !== region.digest) {
      throw new Error(`region ${region.digest} was not sent and is not held`);
    }
    s.region.geometry.setIndex(held.inside);
    s.mesh.geometry.setIndex(held.outside);
    s.region.visible = true;
  }

  /** The outline of every unit of texture `t` on object `s`, as one set of coloured lines. */
  outlines(s, t, lift, first) {
    const count = t.outline.length / 3;
    const positions = new Float32Array(3 * count);
    const colors = new Float32Array(3 * count);
    let segments = 0;
    for (const u of t.units) segments += u.pieces.reduce((n, p) => n + p - 1, 0);
    const index = new Uint32Array(2 * segments);
    const color = new THREE.Color();
    const matrix = s.group.matrix;
    let at = 0;
    let pair = 0;
    for (const u of t.units) {
      const key = u.dropped ? 'dropped' : u.demonstrated !== null ? 'demonstrated' : 'unit';
      color.setHex(COLORS[key]);
      const [nx, ny, nz] = u.normal.map((x) => x * lift);
      const start = at;
      for (const n of u.pieces) {
        for (let i = 0; i < n; i++, at++) {
          positions[3 * at] = t.outline[3 * at] + nx;
          positions[3 * at + 1] = t.outline[3 * at + 1] + ny;
          positions[3 * at + 2] = t.outline[3 * at + 2] + nz;
          colors[3 * at] = color.r; colors[3 * at + 1] = color.g; colors[3 * at + 2] = color.b;
          if (i + 1 < n) { index[pair++] = at; index[pair++] = at + 1; }
        }
      }
      if (u.demonstrated !== null && first) this.mark(u, matrix, t.outline, start, at, lift);
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    geometry.setIndex(new THREE.BufferAttribute(index, 1));
    const lines = new THREE.LineSegments(geometry, this.materials);
    lines.matrixAutoUpdate = false;
    lines.matrix.copy(matrix);
    this.overlay.add(lines);
  }

  /** Remembers a demonstrated unit's centre, normal and reach (world frame) for picking it. */
  mark(u, matrix, outline, start, end, lift) {
    const center = new THREE.Vector3(...u.center).applyMatrix4(matrix);
    const normal = new THREE.Vector3(...u.normal).transformDirection(matrix);
    const p = new THREE.Vector3();
    let reach = lift;
    for (let i = start; i < end; i++) {
      p.set(outline[3 * i], outline[3 * i + 1], outline[3 * i + 2]).applyMatrix4(matrix);
      reach = Math.max(reach, center.distanceTo(p));
    }
    this.marks.push({ k: u.demonstrated, center, normal, reach });
  }
}
