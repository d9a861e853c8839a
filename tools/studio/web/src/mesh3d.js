// The scan's grid mesh (seed 000 §4.2) in the 3D view, streamed by blocks of the grid's tiles
// from `GET /api/mesh` (engine/mesh's CollectMesh over a cell rectangle, the mesh `asbuilt
// export-mesh --rect --frame world` writes): the blocks round the cell the scanner sees in the
// direction the camera looks, nearest first, so the mesh follows the part of the scan being
// looked at rather than loading the whole scan (200 M triangles at 100 M points). Blocks share
// their border cells, so no triangle is lost between two.
import * as THREE from 'three';

const BLOCK_TILES = 2;         // a block is BLOCK_TILES × BLOCK_TILES tiles of the grid
const RADIUS = 1;              // blocks up to this many from the centre one: 3 × 3
const BLOCK_TRIANGLES = 400000;

// One answer of /api/mesh (tools/studio/studio_mesh.hpp): "ASMS", vertices, triangles, 0, the
// origin as three float64, V × float32 xyz relative to it, V × uint8 intensity, T × 3 uint32.
export function decodeMesh(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x534d5341) throw new Error('not an /api/mesh answer');
  const nv = view.getUint32(4, true), nt = view.getUint32(8, true);
  const origin = [view.getFloat64(16, true), view.getFloat64(24, true), view.getFloat64(32, true)];
  const start = bytes.byteOffset + 40;
  const xyz = new Float32Array(bytes.buffer.slice(start, start + nv * 12));
  const intensity = bytes.subarray(40 + nv * 12, 40 + nv * 13);
  const triangles = new Uint32Array(bytes.buffer.slice(start + nv * 13, start + nv * 13 + nt * 12));
  return {origin, xyz, intensity, triangles};
}

// The grid cell (column, row) a scanner-frame direction falls in (ScanLattice::CellAt, the
// azimuth wrapped into the grid's turn).
function cellOf(scan, p) {
  const [a0, da, z0, dz] = scan.lattice;
  const azimuth = Math.atan2(p[1], p[0]), zenith = Math.acos(p[2] / Math.hypot(...p));
  let d = azimuth - a0;
  d = Math.atan2(Math.sin(d), Math.cos(d));
  let column = d / da;
  const turn = Math.abs(2 * Math.PI / da);
  column -= turn * Math.floor(column / turn);
  return [column, (zenith - z0) / dz];
}

// The cell rectangles of the blocks round the cell in world direction `direction`, nearest first;
// a wrapping grid's blocks go round its seam.
export function blocksAround(scan, direction) {
  const size = BLOCK_TILES * scan.tile_size;
  const R = scan.pose;  // world ← scanner: the scanner's direction is Rᵀ d
  const d = [0, 1, 2].map((j) => R[j] * direction[0] + R[4 + j] * direction[1] +
                                 R[8 + j] * direction[2]);
  const [column, row] = cellOf(scan, d);
  const across = Math.ceil(scan.columns / size), down = Math.ceil(scan.rows / size);
  const bc = Math.min(across - 1, Math.max(0, Math.floor(column / size)));
  const br = Math.min(down - 1, Math.max(0, Math.floor(row / size)));
  const blocks = [];
  for (let dr = -RADIUS; dr <= RADIUS; ++dr)
    for (let dc = -RADIUS; dc <= RADIUS; ++dc) {
      const r = br + dr;
      let c = bc + dc;
      if (r < 0 || r >= down) continue;
      if (c < 0 || c >= across) {
        if (!scan.azimuth_wraps || across < 2 * RADIUS + 1) continue;
        c = (c + across) % across;
      }
      blocks.push({rect: [c * size, r * size, Math.min(scan.columns, (c + 1) * size + 1),
                          Math.min(scan.rows, (r + 1) * size + 1)],
                   order: Math.abs(dr) + Math.abs(dc)});
    }
  return blocks.sort((a, b) => a.order - b.order).map((b) => b.rect);
}

// Fetches one block and returns it as a three.js mesh in the scene's frame (world − origin), shaded
// by the light and coloured by the points' intensity, with its triangle count (`api`: the page's
// api.js).
export async function fetchMeshBlock(scan, rect, origin, run, api) {
  const url = `/api/mesh?scan=${scan.id}&rect=${rect.join(',')}&max_triangles=${BLOCK_TRIANGLES}`;
  const bytes = await run('mesh', () => api.bytes(url));
  if (!bytes) return null;
  const answer = decodeMesh(bytes);
  const shift = answer.origin.map((v, a) => v - origin[a]);
  const positions = answer.xyz;
  const colours = new Float32Array(positions.length);
  for (let i = 0; i < answer.intensity.length; ++i) {
    for (let a = 0; a < 3; ++a) positions[3 * i + a] += shift[a];
    colours[3 * i] = colours[3 * i + 1] = colours[3 * i + 2] =
      0.25 + 0.75 * Math.sqrt(answer.intensity[i] / 255);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  geometry.setIndex(new THREE.BufferAttribute(answer.triangles, 1));
  geometry.computeVertexNormals();
  const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial(
    {vertexColors: true, side: THREE.DoubleSide}));
  return {mesh, triangles: answer.triangles.length / 3};
}
