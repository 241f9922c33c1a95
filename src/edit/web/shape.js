// The unit shapes the page's picker offers, as hints `element.shape` values, and the upload
// of an SVG unit (POST svg: the server checks it as `tabby apply` would and keeps it as
// `part.unit.svg` until Save writes it beside the sidecar; see src/edit/uploads.rs).

/** The shape `name` of the picker at `size` (an SVG unit: the uploaded `svgFile`, that wide). */
export function shapeOf(name, size, svgFile) {
  switch (name) {
    case 'rect': return { rect: { width: size, height: size * 0.6 } };
    case 'polygon': return { polygon: { sides: 6, diameter: size } };
    case 'star': return { star: { points: 5, outer: size, inner: size / 2 } };
    case 'svg': return { svg: { file: svgFile, width: size } };
    default: return { circle: { diameter: size } };
  }
}

/** The picker's name and size of a hints shape, or null for one it does not offer. */
export function pickerOf(shape) {
  const [name, params] = Object.entries(shape)[0];
  if (!['circle', 'rect', 'polygon', 'star', 'svg'].includes(name)) return null;
  return { name, size: params.diameter ?? params.width ?? params.outer };
}

/** Uploads the text of an SVG file; resolves with the file name the hints give it. */
export async function uploadSvg(text) {
  const response = await fetch('svg', { method: 'POST', body: text });
  const answer = await response.json();
  if (!response.ok) throw new Error(answer.error.message);
  return answer.file;
}
