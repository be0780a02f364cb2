// Rotation of real spherical-harmonic coefficients in shvis' convention (docs/conventions.md):
// flat index i = l(l+1) + m, real orthonormal SH with the Condon-Shortley phase, polar axis +Z.
// rotateSH(coeffs, R) returns the coefficients of g(w) = f(R^T w): the function turned by R,
// as shvis.sh.rotate and Environment.rotated do.
//
// The per-band blocks come from Ivanic and Ruedenberg's recursion (J. Phys. Chem. 1996, with
// the 1998 errata), written for the basis without the phase (Y_1,-1 ~ y, Y_1,0 ~ z,
// Y_1,1 ~ x); our coefficients differ from those by (-1)^|m|, so each block B becomes S B S
// with S = diag((-1)^|m|).

/** Right-handed rotation by `degrees` about +Y (shvis' yaw), row-major 3 x 3. */
export function yawMatrix(degrees) {
  const a = (degrees * Math.PI) / 180;
  const c = Math.cos(a);
  const s = Math.sin(a);
  return [
    [c, 0, s],
    [0, 1, 0],
    [-s, 0, c],
  ];
}

/** Blocks of R for bands 0..lmax: blocks[l][l + m][l + n], our (Condon-Shortley) convention. */
export function rotationBlocks(R, lmax) {
  const blocks = [[[1]]];
  if (lmax < 1) return blocks;
  const axes = [1, 2, 0]; // band 1 in the phase-free basis: (y, z, x) for m = -1, 0, 1
  const r1 = axes.map((i) => axes.map((j) => R[i][j]));
  const plain = [[[1]], r1];
  for (let l = 2; l <= lmax; l += 1) plain.push(nextBlock(r1, plain[l - 1], l));
  for (let l = 1; l <= lmax; l += 1) {
    blocks.push(
      plain[l].map((row, i) => row.map((v, j) => (((i - l) + (j - l)) % 2 === 0 ? v : -v))),
    );
  }
  return blocks;
}

/** Band l's block from band 1's (r1) and band l-1's (prev), phase-free basis. */
function nextBlock(r1, prev, l) {
  const at1 = (i, j) => r1[i + 1][j + 1];
  const atPrev = (i, j) => prev[i + l - 1][j + l - 1];
  const p = (i, a, b) => {
    if (b === l) return at1(i, 1) * atPrev(a, l - 1) - at1(i, -1) * atPrev(a, -l + 1);
    if (b === -l) return at1(i, 1) * atPrev(a, -l + 1) + at1(i, -1) * atPrev(a, l - 1);
    return at1(i, 0) * atPrev(a, b);
  };
  const block = [];
  for (let m = -l; m <= l; m += 1) {
    const row = [];
    for (let n = -l; n <= l; n += 1) {
      const d = m === 0 ? 1 : 0;
      const denom = Math.abs(n) < l ? (l + n) * (l - n) : 2 * l * (2 * l - 1);
      const am = Math.abs(m);
      const u = Math.sqrt(((l + m) * (l - m)) / denom);
      const v = 0.5 * Math.sqrt(((1 + d) * (l + am - 1) * (l + am)) / denom) * (1 - 2 * d);
      const w = -0.5 * Math.sqrt(((l - am - 1) * (l - am)) / denom) * (1 - d);
      let value = 0;
      if (u !== 0) value += u * p(0, m, n);
      if (v !== 0) {
        let V;
        if (m === 0) V = p(1, 1, n) + p(-1, -1, n);
        else if (m === 1) V = p(1, 0, n) * Math.SQRT2;
        else if (m > 1) V = p(1, m - 1, n) - p(-1, -m + 1, n);
        else if (m === -1) V = p(-1, 0, n) * Math.SQRT2;
        else V = p(1, m + 1, n) + p(-1, -m - 1, n);
        value += v * V;
      }
      if (w !== 0) {
        const W = m > 0 ? p(1, m + 1, n) + p(-1, -m - 1, n) : p(1, m - 1, n) - p(-1, -m + 1, n);
        value += w * W;
      }
      row.push(value);
    }
    block.push(row);
  }
  return block;
}

/** Coefficients of f(R^T w): `coeffs` is an array of [r, g, b], one per flat index. */
export function rotateSH(coeffs, R) {
  const lmax = Math.round(Math.sqrt(coeffs.length)) - 1;
  const blocks = rotationBlocks(R, lmax);
  const out = coeffs.map(() => [0, 0, 0]);
  for (let l = 0; l <= lmax; l += 1) {
    const base = l * l;
    for (let i = 0; i <= 2 * l; i += 1) {
      for (let j = 0; j <= 2 * l; j += 1) {
        const b = blocks[l][i][j];
        for (let c = 0; c < 3; c += 1) out[base + i][c] += b * coeffs[base + j][c];
      }
    }
  }
  return out;
}
