// Test meshes for the browser test, made here: a welded cube surface of n x n quads per side
// (two triangles each), with Gaussian noise. Its 8 corners and 12 edges are the
// features the page colours. Returns positions and triangles.
export function noisyCube(n, sigma, seed = 1) {
  let s = seed >>> 0;
  const uniform = () => ((s = (s * 1664525 + 1013904223) >>> 0) + 0.5) / 4294967296;
  const gauss = () => Math.sqrt(-2 * Math.log(uniform())) * Math.cos(2 * Math.PI * uniform());
  const ids = new Map(), positions = [], triangles = [];
  const vertex = (p) => {
    const key = p.join(',');
    if (!ids.has(key)) {
      ids.set(key, positions.length);
      const h = 2 / n;  // the edge length
      positions.push(p.map((c) => -1 + c * h + gauss() * sigma * h));
    }
    return ids.get(key);
  };
  for (let axis = 0; axis < 3; ++axis) {
    const u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (const side of [0, n]) {
      for (let i = 0; i < n; ++i) {
        for (let j = 0; j < n; ++j) {
          const at = (a, b) => {
            const p = [0, 0, 0];
            p[axis] = side;
            p[u] = a;
            p[v] = b;
            return vertex(p);
          };
          const q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
          // u x v is +axis: counter-clockwise seen from outside on the far side, reversed on the near one
          if (side === n) triangles.push([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
          else triangles.push([q[0], q[2], q[1]], [q[0], q[3], q[2]]);
        }
      }
    }
  }
  return { positions, triangles };
}

const lines = (rows, f) => rows.map(f).join('\n');
const xyz = (p) => p.map((c) => c.toFixed(6)).join(' ');

// The same mesh as OFF, ASCII PLY and OBJ text.
export function toOff({ positions, triangles }) {
  return `OFF\n${positions.length} ${triangles.length} 0\n${lines(positions, xyz)}\n${lines(triangles, (t) => `3 ${t.join(' ')}`)}\n`;
}
export function toPly({ positions, triangles }) {
  return `ply\nformat ascii 1.0\nelement vertex ${positions.length}\nproperty float x\nproperty float y\nproperty float z\n` +
    `element face ${triangles.length}\nproperty list uchar int vertex_indices\nend_header\n` +
    `${lines(positions, xyz)}\n${lines(triangles, (t) => `3 ${t.join(' ')}`)}\n`;
}
export function toObj({ positions, triangles }) {
  return `${lines(positions, (p) => `v ${xyz(p)}`)}\n${lines(triangles, (t) => `f ${t.map((i) => i + 1).join(' ')}`)}\n`;
}
