// The spherical view of a scan (seed 000 Fig 3c): its image as a texture on a sphere round the
// scanner, in the scanner frame, with the model drawn inside it, seen from the scanner. The
// texture is the scan's web-map tiles of one zoom (the stored overview's, read rather than
// rendered: tools/studio/README.md) drawn into one canvas; each vertex of the sphere takes the
// web-map pixel of its direction (index/projection.cpp web_map::PixelAt: x = (π − θ)/2π · n, y the
// Mercator of the latitude), so the tiles need no reprojection. Latitudes past the web map's
// ±85.05° stay empty, as in the image.
import * as THREE from 'three';

const MAX_LATITUDE = Math.atan(Math.sinh(Math.PI));  // 85.0511°
const SEGMENTS = [128, 64];                          // along azimuth and zenith

// The scanner-frame position of a world point: p_s = Rᵀ (p_w − t), the pose world ← scanner.
export function toScanner(pose, p) {
  const d = [p[0] - pose[3], p[1] - pose[7], p[2] - pose[11]];
  return [0, 1, 2].map((j) => pose[j] * d[0] + pose[4 + j] * d[1] + pose[8 + j] * d[2]);
}

// The web-map texture coordinates of direction (azimuth θ, zenith φ), v up (three.js' flipY).
function textureAt(azimuth, zenith) {
  const latitude = Math.max(-MAX_LATITUDE, Math.min(MAX_LATITUDE, Math.PI / 2 - zenith));
  const m = Math.log(Math.tan(Math.PI / 4 + latitude / 2));
  return [(Math.PI - azimuth) / (2 * Math.PI), 1 - (1 - m / Math.PI) / 2];
}

// A sphere of `radius` round the origin, seen from inside, its vertices' texture coordinates
// those of their directions.
function sphereGeometry(radius) {
  const [na, nz] = SEGMENTS;
  const positions = [], uvs = [], index = [];
  for (let j = 0; j <= nz; ++j) {
    const zenith = Math.PI * j / nz;
    for (let i = 0; i <= na; ++i) {
      const azimuth = Math.PI - 2 * Math.PI * i / na;  // u from 0 to 1 across the seam
      positions.push(radius * Math.sin(zenith) * Math.cos(azimuth),
                     radius * Math.sin(zenith) * Math.sin(azimuth), radius * Math.cos(zenith));
      uvs.push(...textureAt(azimuth, zenith));
    }
  }
  for (let j = 0; j < nz; ++j)
    for (let i = 0; i < na; ++i) {
      const a = j * (na + 1) + i, b = a + na + 1;
      index.push(a, b, a + 1, a + 1, b, b + 1);
    }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.setAttribute('uv', new THREE.Float32BufferAttribute(uvs, 2));
  geometry.setIndex(index);
  return geometry;
}

// The tiles of zoom `zoom` over the scan's extent drawn into one canvas of the zoom's size.
async function tileCanvas(scan, kind, zoom, run) {
  const n = 256 * 2 ** zoom;
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = n;
  const context = canvas.getContext('2d');
  const scale = 2 ** (scan.pyramid.max_zoom - zoom) * 256;
  const [x0, y0, x1, y1] = scan.pyramid.extent;
  const tiles = [];
  for (let x = Math.floor(x0 / scale); x < Math.ceil(x1 / scale); ++x)
    for (let y = Math.floor(y0 / scale); y < Math.ceil(y1 / scale); ++y) tiles.push([x, y]);
  let drawn = 0;
  await run('sphere tiles', () => Promise.all(tiles.map(async ([x, y]) => {
    const response = await fetch(`/api/tiles/${scan.id}/${kind}/${zoom}/${x}/${y}.png`);
    if (response.status === 404) return;  // no return in it
    if (!response.ok) throw new Error(`tile ${zoom}/${x}/${y}: ${response.status}`);
    context.drawImage(await createImageBitmap(await response.blob()), x * 256, y * 256);
    ++drawn;
  })));
  return {canvas, drawn};
}

// Builds the view into `scene` (cleared before): the textured sphere and the model's lines in the
// scanner frame (`api`: the page's api.js). Returns what the caller's camera needs: the sphere's radius, the direction of the
// model's middle (the scanner's x axis without a model), and the tiles and lines drawn.
export async function buildSphericalScene(scene, scan, kind, run, api) {
  const zoom = Math.min(3, scan.pyramid.max_zoom);
  const {canvas, drawn} = await tileCanvas(scan, kind, zoom, run);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  texture.magFilter = THREE.NearestFilter;
  const [bx0, by0, bz0, bx1, by1, bz1] = scan.bbox_world || [-10, -10, -10, 10, 10, 10];
  const radius = 2 * Math.hypot(bx1 - bx0, by1 - by0, bz1 - bz0);
  scene.add(new THREE.Mesh(sphereGeometry(radius), new THREE.MeshBasicMaterial(
    {map: texture, side: THREE.DoubleSide, transparent: true})));
  const answer = await run('model lines', () => api.get('/api/model/lines'));
  const material = new THREE.LineBasicMaterial({color: 0xff2828});
  let lines = 0;
  const look = [0, 0, 0];  // the model's middle, to look at first
  for (const line of answer?.polylines || []) {
    const points = line.map((p) => toScanner(scan.pose, p));
    for (const p of points) for (let a = 0; a < 3; ++a) look[a] += p[a] / points.length;
    const positions = new Float32Array(points.flat());
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    scene.add(new THREE.Line(geometry, material));
    ++lines;
  }
  const length = Math.hypot(...look);
  return {radius, tiles: drawn, zoom, lines,
          look: length > 0 ? look.map((v) => v / length) : [1, 0, 0]};
}
