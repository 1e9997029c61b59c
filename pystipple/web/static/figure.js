// pystipple figure: the multi-cube stippling of glsl120/, translated to GLSL ES 1.00 by
// pystipple.web.shaders, drawn per frame in the reader's browser.  The per-frame rules
// mirror the native renderer (pystipple.render): the camera (camera.py), inverse mapping
// with split and merge (cube_size.py), the pass order and blending (renderer.py), the
// uniforms (gl/stipple_program.py) and silhouettes (geometry/feature_lines.py).  All of
// it in float64 here, so positions far from the origin never reach float32.
// The data is read with JSON.parse and shown with textContent only: nothing in it runs.
"use strict";
(function () {
  const started = Math.round(performance.now());
  const data = JSON.parse(document.getElementById("figure-data").textContent);
  const bytes = unescapeBytes(document.getElementById("figure-bytes").textContent);
  const section = (s) => bytes.subarray(s.offset, s.offset + s.length);
  const W = data.width, H = data.height, C = data.constants;
  const stats = {frames: 0, mode: "starting", reason: "", errors: [], firstFrameMs: null,
                 states: [], plain: false, lines: [], timings: {}};
  window.pystippleFigure = stats;
  window.addEventListener("error", (e) => stats.errors.push(String(e.message)));
  let canvas = document.getElementById("view");
  sizeCanvas(canvas);
  // The picture at rest shows at once, over the canvas, until WebGL has drawn its first
  // frame (starting WebGL and compiling the shaders can take seconds in software GL).
  // Decoded from the bytes in place: no URL, so no request of any kind.
  const restImage = document.getElementById("rest");
  sizeCanvas(restImage);
  const restBitmap = data.bytes && data.bytes.rest.length   // none in view's page
    ? createImageBitmap(new Blob([section(data.bytes.rest)], {type: "image/png"})) : null;
  if (restBitmap) restBitmap.then((b) => { restImage.getContext("2d").drawImage(b, 0, 0); stats.restDecoded = true; });
  document.getElementById("title").textContent = data.title || "";
  // pystipple view's page: live.js (loaded first) talks to the server that sent it.
  // Without data to draw (view --server-render) the page shows the server's frames.
  const live = data.live ? window.pystippleLive : null;
  if (live && !data.actors) { live.fallback("drawn by the server (--server-render)", canvas); return; }

  function sizeCanvas(c) {
    c.width = W; c.height = H;
    c.style.width = W + "px"; c.style.height = H + "px";   // CSS pixels = image pixels
  }

  // -- float64 vectors and row-major 4x4 matrices -----------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => mul(a, 1 / norm(a));
  function rotate(axis, degrees, v) {   // Rodrigues, as camera.rotation
    const k = unit(axis), t = degrees * Math.PI / 180;
    return add(add(mul(v, Math.cos(t)), mul(cross(k, v), Math.sin(t))), mul(k, dot(k, v) * (1 - Math.cos(t))));
  }
  function matmul(a, b) {
    const m = new Array(16).fill(0);
    for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[r * 4 + k] * b[k * 4 + c];
      m[r * 4 + c] = s;
    }
    return m;
  }
  function columnMajor(m) {   // row-major float64 -> WebGL's column-major float32
    const out = new Float32Array(16);
    for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) out[c * 4 + r] = m[r * 4 + c];
    return out;
  }
  function normalMatrix(m) {   // inverse transpose of the upper 3x3, column-major
    const a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
    const A = e * i - f * h, B = -(d * i - f * g), Cc = d * h - e * g;
    const det = a * A + b * B + c * Cc;
    const inv = [A, -(b * i - c * h), b * f - c * e, B, a * i - c * g, -(a * f - c * d), Cc, -(a * h - b * g), a * e - b * d]
      .map((x) => x / det);   // inverse, row-major
    // transpose of the inverse, then column-major: the inverse's rows as columns
    return new Float32Array([inv[0], inv[1], inv[2], inv[3], inv[4], inv[5], inv[6], inv[7], inv[8]]);
  }
  function corners(b) {
    const out = [];
    for (const x of [0, 1]) for (const y of [0, 1]) for (const z of [0, 1]) out.push([b[x][0], b[y][1], b[z][2]]);
    return out;
  }

  // -- the camera (render/camera.py) --------------------------------------------------
  const cam = Object.assign({}, data.camera);
  const home = JSON.parse(JSON.stringify(data.camera));
  const dop = () => unit(sub(cam.focal_point, cam.position));
  function orthogonalUp() {
    const d = dop();
    let up = sub(cam.view_up, mul(d, dot(cam.view_up, d)));
    if (norm(up) < 1e-9) up = cross(d, Math.abs(d[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
    cam.view_up = unit(up);
  }
  function azimuth(deg) {
    cam.position = add(cam.focal_point, rotate(cam.view_up, deg, sub(cam.position, cam.focal_point)));
  }
  function elevation(deg) {
    const right = cross(dop(), cam.view_up);
    cam.position = add(cam.focal_point, rotate(right, -deg, sub(cam.position, cam.focal_point)));
    cam.view_up = rotate(right, -deg, cam.view_up);
    orthogonalUp();
  }
  function zoom(factor) {
    if (cam.orthographic) cam.parallel_scale /= factor;
    else {
      const half = cam.view_angle * Math.PI / 360;
      cam.view_angle = 2 * Math.atan(Math.tan(half) / factor) * 180 / Math.PI;
    }
  }
  function viewMatrix() {
    const f = dop(), s = unit(cross(f, cam.view_up)), u = cross(s, f), p = cam.position;
    return [s[0], s[1], s[2], -dot(s, p), u[0], u[1], u[2], -dot(u, p),
            -f[0], -f[1], -f[2], dot(f, p), 0, 0, 0, 1];
  }
  function projectionMatrix(aspect) {
    const n = cam.near, f = cam.far, m = new Array(16).fill(0);
    if (cam.orthographic) {
      const top = cam.parallel_scale, right = top * aspect;
      m[0] = 1 / right; m[5] = 1 / top; m[10] = -2 / (f - n); m[11] = -(f + n) / (f - n); m[15] = 1;
    } else {
      const t = 1 / Math.tan(cam.view_angle * Math.PI / 360);
      m[0] = t / aspect; m[5] = t; m[10] = -(f + n) / (f - n); m[11] = -2 * f * n / (f - n); m[14] = -1;
    }
    return m;
  }
  function worldPerPixel(point, height) {
    if (cam.orthographic) return 2 * cam.parallel_scale / height;
    let depth = dot(sub(point, cam.position), dop());
    depth = isFinite(depth) ? Math.max(depth, cam.near) : cam.near;
    return 2 * depth * Math.tan(cam.view_angle * Math.PI / 360) / height;
  }
  function resetClipping(bounds) {
    const d = dop(), depth = corners(bounds).map((c) => dot(sub(c, cam.position), d));
    const hi = Math.max(...depth), lo = Math.min(...depth);
    const span = Math.max(hi - lo, norm(sub(bounds[1], bounds[0])), 1e-12);
    const far = hi + 0.01 * span;
    const near = Math.max(lo - 0.01 * span, far * 1e-4, 1e-12);
    cam.near = near; cam.far = Math.max(far, near * 2);
  }

  // -- cube levels (render/cube_size.py) ------------------------------------------------
  const MAX_LEVEL = 1000;
  const smoothstep = (x) => { x = Math.min(Math.max(x, 0), 1); return x * x * (3 - 2 * x); };
  class CubeLevels {
    constructor(s) {
      Object.assign(this, s);
      this.base = s.start_cube_size; this.level = 0;
    }
    get size() { return this.fixed_cube_size !== null ? this.fixed_cube_size : this.base * Math.pow(2, -this.level); }
    update(wpp) {
      const usable = isFinite(wpp) && wpp > 0, T = this.texture_screen_size;
      if (this.fixed_cube_size !== null) {
        const ratio = usable ? this.fixed_cube_size / wpp / T : 1;
        return {cube_size: this.size, level: 0, ratio: ratio, blend_cube_size: this.size, blend_weight: 0};
      }
      if (this.base === null) this.base = T * wpp;
      if (!usable) return {cube_size: this.size, level: this.level, ratio: 1, blend_cube_size: this.size, blend_weight: 0};
      const logRatio = Math.log2(this.base) - this.level - Math.log2(wpp) - Math.log2(T);
      const split = Math.log2(this.split_ratio), merge = Math.log2(this.merge_ratio);
      if (logRatio > split) this.level += Math.ceil(logRatio - split);
      else if (logRatio <= merge) this.level -= Math.floor(merge - logRatio) + 1;
      const logBase = Math.log2(this.base);
      this.level = Math.trunc(Math.min(Math.max(this.level, logBase - MAX_LEVEL), logBase + MAX_LEVEL));
      const ratio = Math.pow(2, Math.log2(this.base) - this.level - Math.log2(wpp) - Math.log2(T));
      return this.octave ? this.octaveBlended(ratio) : this.blended(ratio);
    }
    blended(ratio) {
      const size = this.size, band = this.blend_band;
      const state = (other, w) => ({cube_size: size, level: this.level, ratio: ratio, blend_cube_size: other, blend_weight: w});
      if (band > 1) {
        const fineStart = this.split_ratio / band, coarseStart = this.merge_ratio * band;
        if (ratio > fineStart) return state(0.5 * size, smoothstep(Math.log(ratio / fineStart) / Math.log(band)));
        if (ratio < coarseStart) return state(2 * size, smoothstep(Math.log(coarseStart / ratio) / Math.log(band)));
      }
      return state(size, 0);
    }
    octaveBlended(ratio) {
      const size = this.size, low = 0.5 * this.split_ratio;
      const state = (other, w) => ({cube_size: size, level: this.level, ratio: ratio, blend_cube_size: other, blend_weight: Math.min(Math.max(w, 0), 1)});
      if (ratio >= low) return state(0.5 * size, ((ratio / low) ** 2 - 1) / 3);
      return state(2 * size, 1 - ((2 * ratio / low) ** 2 - 1) / 3);
    }
  }
  const cubeOffset = (shift, size) => shift.map((a) => a - size * Math.floor(a / size));

  // -- levels of detail per frame (render/lod.py) ---------------------------------------
  function nearestDistance(eye, b) {
    let s = 0;
    for (let k = 0; k < 3; k++) { const d = eye[k] - Math.min(Math.max(eye[k], b[0][k]), b[1][k]); s += d * d; }
    return Math.sqrt(s);
  }
  function projectedError(bounds, error) {
    if (error <= 0) return 0;
    if (!isFinite(error)) return Infinity;
    if (cam.orthographic) return error * H / (2 * cam.parallel_scale);
    const r = nearestDistance(cam.position, bounds);
    if (!(r > error)) return Infinity;
    const t = Math.tan(cam.view_angle * Math.PI / 360);
    const phi = Math.atan(t * Math.hypot(1, W / H)), alpha = Math.asin(error / r);
    if (phi + alpha >= 0.5 * Math.PI * (1 - 1e-12)) return Infinity;
    return H / (2 * t) * (Math.tan(phi + alpha) - Math.tan(phi));
  }
  function coarsestWithin(errors, bounds, limit) {
    let chosen = 0;
    for (let k = 0; k < errors.length; k++) { if (projectedError(bounds, errors[k]) <= limit) chosen = k; else break; }
    return chosen;
  }
  class LevelChoice {
    constructor(errors, hysteresis) { this.errors = errors; this.hysteresis = hysteresis; this.current = null; this.epsilon = null; }
    update(bounds, epsilon) {
      if (epsilon !== this.epsilon) { this.epsilon = epsilon; this.current = null; }
      const e = this.errors, c = this.current;
      let index;
      if (c !== null && projectedError(bounds, e[c]) <= epsilon)
        index = Math.max(c, coarsestWithin(e, bounds, epsilon / this.hysteresis));
      else index = coarsestWithin(e, bounds, epsilon);
      this.current = index;
      return {level: index, error_px: projectedError(bounds, e[index])};
    }
  }
  function coveredPixels(bounds) {   // lod.covered_pixels
    const m = matmul(projectionMatrix(W / H), viewMatrix());
    let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    for (const p of corners(bounds)) {
      const c = [0, 1, 3].map((r) => m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3]);
      if (c[2] <= 0) return W * H;
      for (let k = 0; k < 2; k++) { lo[k] = Math.min(lo[k], c[k] / c[2]); hi[k] = Math.max(hi[k], c[k] / c[2]); }
    }
    lo = lo.map((x) => Math.min(Math.max(x, -1), 1)); hi = hi.map((x) => Math.min(Math.max(x, -1), 1));
    return Math.max((hi[0] - lo[0]) * W / 2, 0) * Math.max((hi[1] - lo[1]) * H / 2, 0);
  }
  function chooseDetail(a) {   // Actor.choose_detail
    const d = a.data.detail;
    a.buffers = a.full; a.lod = null;
    if (!d || !a.detail) return;
    let epsilon = d.epsilon;
    if (epsilon === "auto")
      epsilon = d.faces[0] >= d.auto_faces_per_pixel * coveredPixels(a.data.bounds) ? d.auto_lod : null;
    if (epsilon === null) return;
    const pick = a.choice.update(a.data.bounds, epsilon);
    a.buffers = a.detail[pick.level];
    a.lod = {level: pick.level, faces: d.faces[pick.level], error_px: pick.error_px, epsilon_px: epsilon};
  }

  // -- geometry (pystipple/web/geometry.py) -----------------------------------------------
  function bytesOf(b64) {
    const text = atob(b64), out = new Uint8Array(text.length);
    for (let k = 0; k < text.length; k++) out[k] = text.charCodeAt(k);
    return out;
  }
  // Byte text (pystipple/web/page.py): one character a byte, read as windows-1252 (whose
  // bytes 0x80-0x9F decode to these characters), "=" escaping NUL, CR, "<" and itself.
  function unescapeBytes(text) {
    const HIGH = "\u20ac\x81\u201a\u0192\u201e\u2026\u2020\u2021\u02c6\u2030\u0160\u2039\u0152\x8d\u017d\x8f" +
                 "\x90\u2018\u2019\u201c\u201d\u2022\u2013\u2014\u02dc\u2122\u0161\u203a\u0153\x9d\u017e\u0178";
    const code = new Map();
    for (let k = 0; k < 32; k++) code.set(HIGH.charCodeAt(k), 0x80 + k);
    const out = new Uint8Array(text.length);
    let n = 0;
    for (let k = 0; k < text.length; k++) {
      let c = text.charCodeAt(k);
      if (c > 255) {
        c = code.get(c);
        if (c === undefined) throw new Error("the figure's bytes are damaged (a character outside windows-1252)");
      }
      if (c === 0x3D) {
        let d = text.charCodeAt(++k);
        if (d > 255) d = code.get(d);
        c = (d - 64) & 255;
      }
      out[n++] = c;
    }
    return out.subarray(0, n);
  }
  async function inflate(raw) {
    const stream = new Blob([raw]).stream().pipeThrough(new DecompressionStream("deflate-raw"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }
  const EDGES = 16, VERTICES = 16, NO_EDGE = 0xFF;
  function decodeTriangles(bytes, faces, vertices) {
    const index = new Uint32Array(faces * 3), predict = new Int32Array(vertices * 3).fill(-1);
    const edgeRing = new Int32Array(EDGES * 3), vertexRing = new Int32Array(VERTICES);
    let edges = 0, stamps = 0, next = 0, p = 0;
    const varint = () => { let z = 0, shift = 0, b; do { b = bytes[p++]; z += (b & 0x7F) * Math.pow(2, shift); shift += 7; } while (b & 0x80); return z; };
    const below = (z) => (z % 2 === 0 ? z / 2 : -(z + 1) / 2);
    const push = (v) => { vertexRing[stamps % VERTICES] = v; stamps++; };
    const recent = (v) => { for (let age = 0; age < Math.min(VERTICES - 2, stamps); age++) if (vertexRing[(stamps - 1 - age) % VERTICES] === v) return true; return false; };
    const pushEdge = (x, y, o) => { const at = (edges % EDGES) * 3; edgeRing[at] = x; edgeRing[at + 1] = y; edgeRing[at + 2] = o; edges++; };
    for (let t = 0; t < faces; t++) {
      const code = bytes[p++];
      let a, b, c;
      if (code !== NO_EDGE) {
        const at = ((edges - 1 - (code >> 4)) % EDGES) * 3, nibble = code & 15;
        b = edgeRing[at]; a = edgeRing[at + 1];
        const opposite = edgeRing[at + 2];
        if (nibble === 0) {
          c = next++; push(c);
          predict[3 * c] = a; predict[3 * c + 1] = b; predict[3 * c + 2] = opposite;
        } else if (nibble < 15) {
          c = vertexRing[(stamps - 1 - (nibble - 1)) % VERTICES];
        } else {
          c = next - below(varint()); push(c);
        }
        pushEdge(b, c, a); pushEdge(c, a, b);
      } else {
        const v = [0, 0, 0];
        for (let k = 0; k < 3; k++) {
          const x = next - below(varint());
          if (x === next) { next++; push(x); } else if (!recent(x)) push(x);
          v[k] = x;
        }
        [a, b, c] = v;
        pushEdge(a, b, c); pushEdge(b, c, a); pushEdge(c, a, b);
      }
      index[3 * t] = a; index[3 * t + 1] = b; index[3 * t + 2] = c;
    }
    return {index, predict};
  }
  function decodePositions(bytes, n, predict, low, step) {
    const codes = new Float64Array(n * 3), out = new Float64Array(n * 3);
    for (let v = 0; v < n; v++) {
      const a = predict[3 * v], b = predict[3 * v + 1], o = predict[3 * v + 2];
      const para = a >= 0 && Math.max(a, b, o) < v;
      for (let k = 0; k < 3; k++) {
        const z = bytes[k * n + v] | (bytes[(3 + k) * n + v] << 8) | (bytes[(6 + k) * n + v] << 16);
        const r = (z >>> 1) ^ -(z & 1);
        const guess = para ? codes[3 * a + k] + codes[3 * b + k] - codes[3 * o + k] : (v > 0 ? codes[3 * (v - 1) + k] : 0);
        codes[3 * v + k] = r + guess;
        out[3 * v + k] = low[k] + codes[3 * v + k] * step[k];
      }
    }
    return {positions: out, codes: codes};
  }
  function faceNormals(pos, index, n) {   // geometry.mesh.vertex_normals: area-weighted
    const acc = new Float64Array(n * 3);
    for (let t = 0; t < index.length; t += 3) {
      const i = index[t] * 3, j = index[t + 1] * 3, k = index[t + 2] * 3;
      const ux = pos[j] - pos[i], uy = pos[j + 1] - pos[i + 1], uz = pos[j + 2] - pos[i + 2];
      const vx = pos[k] - pos[i], vy = pos[k + 1] - pos[i + 1], vz = pos[k + 2] - pos[i + 2];
      const cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
      for (const q of [i, j, k]) { acc[q] += cx; acc[q + 1] += cy; acc[q + 2] += cz; }
    }
    for (let v = 0; v < n; v++) {
      const q = 3 * v, l = Math.hypot(acc[q], acc[q + 1], acc[q + 2]);
      if (l > 0 && isFinite(l)) { acc[q] /= l; acc[q + 1] /= l; acc[q + 2] /= l; } else { acc[q] = 0; acc[q + 1] = 0; acc[q + 2] = 1; }
    }
    return acc;
  }
  function octahedralNormals(bytes, n) {
    const s = new Int16Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + 4 * n)), out = new Float64Array(n * 3);
    for (let v = 0; v < n; v++) {
      let x = s[2 * v] / 32767, y = s[2 * v + 1] / 32767;
      const z = 1 - Math.abs(x) - Math.abs(y);
      if (z < 0) { const ox = x; x = (1 - Math.abs(y)) * (ox >= 0 ? 1 : -1); y = (1 - Math.abs(ox)) * (y >= 0 ? 1 : -1); }
      const l = Math.hypot(x, y, z);
      out[3 * v] = x / l; out[3 * v + 1] = y / l; out[3 * v + 2] = z / l;
    }
    return out;
  }
  function decodeActor(all, g) {
    const part = (s) => all.subarray(s.offset, s.offset + s.length);
    const tri = decodeTriangles(part(g.triangles), g.faces, g.vertices);
    let grid = decodePositions(part(g.positions), g.vertices, tri.predict, g.position_low, g.position_step);
    let index = tri.index, n = g.vertices;
    if (g.splits) {   // vertices sharing a position: which drawn vertex each corner is
      const codes = part(g.splits), made = new Map(), of = [];
      index = new Uint32Array(tri.index.length);
      for (let c = 0; c < index.length; c++) {
        const w = tri.index[c];
        let copies = made.get(w);
        if (!copies) { copies = []; made.set(w, copies); }
        if (codes[c] === 0) { copies.push(of.length); of.push(w); }
        index[c] = copies[codes[c] === 0 ? copies.length - 1 : codes[c] - 1];
      }
      n = of.length;
      const pos = new Float64Array(3 * n), q = new Float64Array(3 * n);
      for (let v = 0; v < n; v++) for (let k = 0; k < 3; k++) {
        pos[3 * v + k] = grid.positions[3 * of[v] + k]; q[3 * v + k] = grid.codes[3 * of[v] + k];
      }
      grid = {positions: pos, codes: q};
    }
    const pos = grid.positions;
    const normals = g.normals ? octahedralNormals(part(g.normals), n) : faceNormals(pos, index, n);
    let tone = null;
    if (g.tone) {
      const d = part(g.tone);
      tone = new Float32Array(n);
      let q = 0;
      for (let v = 0; v < n; v++) { q = (q + d[v]) & 255; tone[v] = g.tone.low + q * g.tone.step; }
    }
    return {index: index, positions: pos, codes: grid.codes, normals: normals, tone: tone, vertices: n};
  }

  // -- silhouettes and creases (geometry/feature_lines.py) --------------------------------
  // The lines' own mesh, as FeatureGeometry makes it: coincident vertices welded (their
  // normals summed), the normals turned outward and smoothed NORMAL_SMOOTHING times over
  // the edges.  Coincident vertices have the same grid codes, so welding is exact here.
  function lineMesh(mesh) {
    const n = mesh.vertices, codes = mesh.codes, first = new Map(), of = new Int32Array(n);
    const pos = [], acc = [];
    for (let v = 0; v < n; v++) {
      const key = (codes[3 * v] * 65536 + codes[3 * v + 1]) * 65536 + codes[3 * v + 2];   // < 2**48: exact
      let w = first.get(key);
      if (w === undefined) {
        w = pos.length / 3; first.set(key, w);
        pos.push(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
        acc.push(0, 0, 0);
      }
      of[v] = w;
      for (let k = 0; k < 3; k++) acc[3 * w + k] += mesh.normals[3 * v + k];
    }
    const m = pos.length / 3, index = new Uint32Array(mesh.index.length);
    for (let k = 0; k < index.length; k++) index[k] = of[mesh.index[k]];
    // undirected edges, each once; boundary or not
    const seen = new Set(), ei = [], ej = [];
    let closed = true;
    const count = new Map();
    for (let t = 0; t < index.length; t += 3) for (let e = 0; e < 3; e++) {
      let a = index[t + e], b = index[t + (e + 1) % 3];
      if (a > b) { const x = a; a = b; b = x; }
      const key = a * m + b;
      count.set(key, (count.get(key) || 0) + 1);
      if (!seen.has(key)) { seen.add(key); ei.push(a); ej.push(b); }
    }
    for (const c of count.values()) if (c !== 2) { closed = false; break; }
    let nrm = Float64Array.from(acc);
    if (closed) {   // _outward_normals: flip all if they disagree with the (outward) winding
      let agree = 0;
      for (let t = 0; t < index.length; t += 3) {
        const i = 3 * index[t], j = 3 * index[t + 1], k = 3 * index[t + 2];
        const c = cross([pos[j] - pos[i], pos[j + 1] - pos[i + 1], pos[j + 2] - pos[i + 2]],
                        [pos[k] - pos[i], pos[k + 1] - pos[i + 1], pos[k + 2] - pos[i + 2]]);
        for (const q of [i, j, k]) agree += c[0] * nrm[q] + c[1] * nrm[q + 1] + c[2] * nrm[q + 2];
      }
      if (agree < 0) nrm = nrm.map((x) => -x);
    }
    for (let round = 0; round < C.normal_smoothing; round++) {
      const sum = Float64Array.from(nrm);
      for (let e = 0; e < ei.length; e++) {
        const a = 3 * ei[e], b = 3 * ej[e];
        for (let k = 0; k < 3; k++) { sum[a + k] += nrm[b + k]; sum[b + k] += nrm[a + k]; }
      }
      for (let v = 0; v < m; v++) {
        const q = 3 * v, l = Math.hypot(sum[q], sum[q + 1], sum[q + 2]);
        if (l > 0) { nrm[q] = sum[q] / l; nrm[q + 1] = sum[q + 1] / l; nrm[q + 2] = sum[q + 2] / l; }
      }
    }
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let v = 0; v < m; v++) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], pos[3 * v + k]); hi[k] = Math.max(hi[k], pos[3 * v + k]); }
    const diagonal = m ? norm(sub(hi, lo)) : 0;
    return {positions: Float64Array.from(pos), normals: nrm, index: index, vertices: m, ei: ei, ej: ej,
            scale: diagonal > 0 ? diagonal : 1};
  }
  function silhouette(mesh, actor, perPixel) {   // g = n . (p - eye), or n . direction
    const pos = mesh.positions, nrm = mesh.normals, n = mesh.vertices;
    const g = new Float64Array(n);
    if (cam.orthographic) {
      const d = dop();
      for (let v = 0; v < n; v++) g[v] = nrm[3 * v] * d[0] + nrm[3 * v + 1] * d[1] + nrm[3 * v + 2] * d[2];
    } else {
      const e = sub(cam.position, actor.anchor);
      for (let v = 0; v < n; v++) g[v] = nrm[3 * v] * (pos[3 * v] - e[0]) + nrm[3 * v + 1] * (pos[3 * v + 1] - e[1]) + nrm[3 * v + 2] * (pos[3 * v + 2] - e[2]);
    }
    return zeroSet(mesh, g, null, actor.data.lines.min_length * perPixel);
  }
  // The zero set of per-vertex g, linear in each face (0 counts as positive), on the
  // faces keep allows (null: all), less the pieces shorter than shortest.
  function zeroSet(mesh, g, keep, shortest) {
    const pos = mesh.positions, n = mesh.vertices, idx = mesh.index;
    const pointOf = new Map(), points = [], segs = [];
    const crossing = (a, b) => {   // the same point from both faces of an edge
      if (a > b) { const t = a; a = b; b = t; }
      const key = a * n + b;
      let k = pointOf.get(key);
      if (k === undefined) {
        const t = g[a] / (g[a] - g[b]);
        k = points.length / 3;
        points.push(pos[3 * a] + t * (pos[3 * b] - pos[3 * a]), pos[3 * a + 1] + t * (pos[3 * b + 1] - pos[3 * a + 1]), pos[3 * a + 2] + t * (pos[3 * b + 2] - pos[3 * a + 2]));
        pointOf.set(key, k);
      }
      return k;
    };
    for (let t = 0; t < idx.length; t += 3) {
      if (keep && !keep[t / 3]) continue;
      const i = idx[t], j = idx[t + 1], k = idx[t + 2];
      const pi = g[i] >= 0, pj = g[j] >= 0, pk = g[k] >= 0;
      if (pi === pj && pj === pk) continue;
      const ends = [];
      if (pi !== pj) ends.push(crossing(i, j));
      if (pj !== pk) ends.push(crossing(j, k));
      if (pk !== pi) ends.push(crossing(k, i));
      segs.push(ends[0], ends[1]);
    }
    // Pieces (connected chains) shorter than min_length pixels are dropped, as natively.
    const parent = new Int32Array(points.length / 3).map((_, k) => k);
    const find = (x) => { while (parent[x] !== x) { parent[x] = parent[parent[x]]; x = parent[x]; } return x; };
    const segLength = (s) => { const a = 3 * segs[s], b = 3 * segs[s + 1]; return Math.hypot(points[a] - points[b], points[a + 1] - points[b + 1], points[a + 2] - points[b + 2]); };
    for (let s = 0; s < segs.length; s += 2) { const a = find(segs[s]), b = find(segs[s + 1]); if (a !== b) parent[a] = b; }
    const length = new Map();
    for (let s = 0; s < segs.length; s += 2) { const r = find(segs[s]); length.set(r, (length.get(r) || 0) + segLength(s)); }
    const out = [];
    for (let s = 0; s < segs.length; s += 2) {
      if (length.get(find(segs[s])) < shortest) continue;
      for (const e of [segs[s], segs[s + 1]]) out.push(points[3 * e], points[3 * e + 1], points[3 * e + 2]);
    }
    return new Float32Array(out);
  }
  // Curvature tensors (geometry/curvature.py): per vertex the least-squares shape operator
  // of how the normal turns along its edges, in a tangent basis, then smoothed.
  function tangentBasis(n) {
    const helper = Math.abs(n[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    let t1 = cross(n, helper);
    const l = norm(t1);
    t1 = l > 0 ? mul(t1, 1 / l) : [1, 0, 0];
    return [t1, cross(n, t1)];
  }
  function curvatureTensors(lm, rounds) {
    const m = lm.vertices, p = lm.positions, nr = lm.normals;
    const at = (a, v) => [a[3 * v], a[3 * v + 1], a[3 * v + 2]];
    const basis = [];
    for (let v = 0; v < m; v++) basis.push(tangentBasis(at(nr, v)));
    const ata = new Float64Array(6 * m), atb = new Float64Array(3 * m);   // ata: 00 01 11 12 22 (02 = 0), trace
    for (let e = 0; e < lm.ei.length; e++) for (const [s0, s1] of [[lm.ei[e], lm.ej[e]], [lm.ej[e], lm.ei[e]]]) {
      const d = sub(at(p, s1), at(p, s0)), dn = sub(at(nr, s1), at(nr, s0)), l2 = dot(d, d);
      if (!(l2 > 0)) continue;
      const w = 1 / l2, [t1, t2] = basis[s0];
      const e1 = dot(d, t1), e2 = dot(d, t2), d1 = dot(dn, t1), d2 = dot(dn, t2);
      const q = 6 * s0;
      ata[q] += w * e1 * e1; ata[q + 1] += w * e1 * e2; ata[q + 2] += w * (e1 * e1 + e2 * e2);
      ata[q + 3] += w * e1 * e2; ata[q + 4] += w * e2 * e2;
      atb[3 * s0] += w * e1 * d1; atb[3 * s0 + 1] += w * (e2 * d1 + e1 * d2); atb[3 * s0 + 2] += w * e2 * d2;
    }
    let flat = new Float64Array(9 * m);
    for (let v = 0; v < m; v++) {
      const q = 6 * v, ridge = 1e-9 * (ata[q] + ata[q + 2] + ata[q + 4]) + 1e-300;
      const A = [[ata[q] + ridge, ata[q + 1], 0], [ata[q + 1], ata[q + 2] + ridge, ata[q + 3]], [0, ata[q + 3], ata[q + 4] + ridge]];
      const x = solve3(A, [atb[3 * v], atb[3 * v + 1], atb[3 * v + 2]]);
      const [t1, t2] = basis[v];
      for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++)
        flat[9 * v + 3 * r + c] = x[0] * t1[r] * t1[c] + x[1] * (t1[r] * t2[c] + t2[r] * t1[c]) + x[2] * t2[r] * t2[c];
    }
    const degree = new Float64Array(m);
    for (let e = 0; e < lm.ei.length; e++) { degree[lm.ei[e]] += 1; degree[lm.ej[e]] += 1; }
    for (let round = 0; round < rounds; round++) {
      const sum = Float64Array.from(flat);
      for (let e = 0; e < lm.ei.length; e++) {
        const a = 9 * lm.ei[e], b = 9 * lm.ej[e];
        for (let k = 0; k < 9; k++) { sum[a + k] += flat[b + k]; sum[b + k] += flat[a + k]; }
      }
      for (let v = 0; v < m; v++) {   // averaged, then P T P with P = I - n n^T
        const n = at(nr, v), T = [], P = [];
        for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) {
          T.push(sum[9 * v + 3 * r + c] / (1 + degree[v]));
          P.push((r === c ? 1 : 0) - n[r] * n[c]);
        }
        const PT = mul33(P, T), out = mul33(PT, P);
        for (let k = 0; k < 9; k++) flat[9 * v + k] = out[k];
      }
    }
    return flat;
  }
  function mul33(a, b) {
    const o = new Array(9).fill(0);
    for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) for (let k = 0; k < 3; k++) o[3 * r + c] += a[3 * r + k] * b[3 * k + c];
    return o;
  }
  function solve3(A, b) {   // Gaussian elimination with partial pivoting
    const M = A.map((row, r) => row.concat([b[r]]));
    for (let c = 0; c < 3; c++) {
      let best = c;
      for (let r = c + 1; r < 3; r++) if (Math.abs(M[r][c]) > Math.abs(M[best][c])) best = r;
      [M[c], M[best]] = [M[best], M[c]];
      for (let r = c + 1; r < 3; r++) { const f = M[r][c] / M[c][c]; for (let k = c; k < 4; k++) M[r][k] -= f * M[c][k]; }
    }
    const x = [0, 0, 0];
    for (let r = 2; r >= 0; r--) { let t = M[r][3]; for (let k = r + 1; k < 3; k++) t -= M[r][k] * x[k]; x[r] = t / M[r][r]; }
    return x;
  }
  // Suggestive contours (feature_lines.suggestive_contours): zeros of the radial curvature
  // where it grows towards the viewer, on faces that face the viewer.
  function suggestive(lm, actor, perPixel) {
    if (!lm.tensors) lm.tensors = curvatureTensors(lm, C.curvature_smoothing);
    const m = lm.vertices, p = lm.positions, nr = lm.normals, T = lm.tensors, idx = lm.index;
    const kr = new Float64Array(m), w = new Float64Array(3 * m), view = new Float64Array(3 * m);
    const eye = sub(cam.position, actor.anchor), d = dop();
    for (let v = 0; v < m; v++) {
      const q = 3 * v;
      const vw = cam.orthographic ? [-d[0], -d[1], -d[2]] : [eye[0] - p[q], eye[1] - p[q + 1], eye[2] - p[q + 2]];
      const n = [nr[q], nr[q + 1], nr[q + 2]], along = dot(vw, n);
      const t = [vw[0] - along * n[0], vw[1] - along * n[1], vw[2] - along * n[2]], l2 = dot(t, t);
      let quad = 0;
      for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) quad += t[r] * T[9 * v + 3 * r + c] * t[c];
      kr[v] = l2 > 0 ? quad / l2 : 0;
      for (let k = 0; k < 3; k++) { w[q + k] = t[k]; view[q + k] = vw[k]; }
    }
    const faces = idx.length / 3, keep = new Uint8Array(faces);
    for (let f = 0; f < faces; f++) {
      const c = [idx[3 * f], idx[3 * f + 1], idx[3 * f + 2]];
      const sign = c.map((v) => kr[v] >= 0);
      if (sign[0] === sign[1] && sign[1] === sign[2]) continue;
      const P = c.map((v) => [p[3 * v], p[3 * v + 1], p[3 * v + 2]]);
      const normal = cross(sub(P[1], P[0]), sub(P[2], P[0])), n2 = dot(normal, normal);
      let grad = [0, 0, 0];
      if (n2 > 0) for (let k = 0; k < 3; k++) grad = add(grad, mul(cross(normal, sub(P[(k + 2) % 3], P[(k + 1) % 3])), kr[c[k]] / n2));
      const mean = (a) => [0, 1, 2].map((k) => (a[3 * c[0] + k] + a[3 * c[1] + k] + a[3 * c[2] + k]) / 3);
      const wf = mean(w), vf = mean(view), nf = mean(nr), wl = norm(wf);
      const cosine = dot(nf, vf) / Math.max(norm(nf) * norm(vf), 1e-300);
      const derivative = dot(grad, wf) / Math.max(wl, 1e-300);
      keep[f] = cosine > C.suggestive_min_cosine && derivative * lm.scale * lm.scale > 0 && wl > 0 ? 1 : 0;
    }
    return zeroSet(lm, kr, keep, actor.data.lines.min_length * perPixel);
  }
  function creases(mesh, angle) {
    const pos = mesh.positions, idx = mesh.index, n = mesh.vertices, faces = idx.length / 3;
    const fn = new Float64Array(faces * 3);
    for (let f = 0; f < faces; f++) {
      const i = 3 * idx[3 * f], j = 3 * idx[3 * f + 1], k = 3 * idx[3 * f + 2];
      const c = cross(sub([pos[j], pos[j + 1], pos[j + 2]], [pos[i], pos[i + 1], pos[i + 2]]), sub([pos[k], pos[k + 1], pos[k + 2]], [pos[i], pos[i + 1], pos[i + 2]]));
      const l = norm(c) || 1;
      fn[3 * f] = c[0] / l; fn[3 * f + 1] = c[1] / l; fn[3 * f + 2] = c[2] / l;
    }
    const first = new Map(), out = [], limit = Math.cos(angle * Math.PI / 180);
    for (let f = 0; f < faces; f++) for (let e = 0; e < 3; e++) {
      let a = idx[3 * f + e], b = idx[3 * f + (e + 1) % 3];
      if (a > b) { const t = a; a = b; b = t; }
      const key = a * n + b, other = first.get(key);
      if (other === undefined) { first.set(key, f); continue; }
      const c = fn[3 * f] * fn[3 * other] + fn[3 * f + 1] * fn[3 * other + 1] + fn[3 * f + 2] * fn[3 * other + 2];
      if (c < limit) out.push(pos[3 * a], pos[3 * a + 1], pos[3 * a + 2], pos[3 * b], pos[3 * b + 1], pos[3 * b + 2]);
    }
    return new Float32Array(out);
  }

  // -- WebGL ---------------------------------------------------------------------------
  let gl = null;
  const programs = new Map();
  function compile(key, sources) {
    if (programs.has(key)) return programs.get(key);
    const shader = (kind, text) => {
      const s = gl.createShader(kind);
      gl.shaderSource(s, text);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS) && !gl.isContextLost())
        throw new Error(`${key}: ${gl.getShaderInfoLog(s)}`);
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, sources.vertex));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, sources.fragment));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS) && !gl.isContextLost())
      throw new Error(`${key}: ${gl.getProgramInfoLog(p)}`);
    const uniforms = {};
    for (let k = 0; k < gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS); k++) {
      const u = gl.getActiveUniform(p, k);
      uniforms[u.name] = gl.getUniformLocation(p, u.name);
    }
    const program = {handle: p, uniforms: uniforms,
                     position: gl.getAttribLocation(p, "a_position"), normal: gl.getAttribLocation(p, "a_normal"),
                     tone: gl.getAttribLocation(p, C.tone_attribute)};
    programs.set(key, program);
    return program;
  }
  function set(program, values) {
    for (const [name, v] of Object.entries(values)) {
      const at = program.uniforms[name];
      if (at === undefined) continue;   // compiled out, as the native set_uniforms skips it
      if (typeof v === "number") gl.uniform1f(at, v);
      else if (v.length === 2) gl.uniform2fv(at, v);
      else if (v.length === 3) gl.uniform3fv(at, v);
      else if (v.length === 4) gl.uniform4fv(at, v);
      else if (v.length === 9) gl.uniformMatrix3fv(at, false, v);
      else gl.uniformMatrix4fv(at, false, v);
    }
  }
  function buffer(target, array) {
    const b = gl.createBuffer();
    gl.bindBuffer(target, b);
    gl.bufferData(target, array, gl.STATIC_DRAW);
    return b;
  }

  const actors = [];
  const textures = [];
  function upload(mesh, closed) {
    const big = mesh.vertices > 65535;
    return {closed: closed,
      position: buffer(gl.ARRAY_BUFFER, Float32Array.from(mesh.positions)),
      normal: buffer(gl.ARRAY_BUFFER, Float32Array.from(mesh.normals)),
      tone: mesh.tone ? buffer(gl.ARRAY_BUFFER, mesh.tone) : null,
      index: buffer(gl.ELEMENT_ARRAY_BUFFER, big ? mesh.index : Uint16Array.from(mesh.index)),
      type: big ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT, count: mesh.index.length,
    };
  }
  function bindMesh(program, b) {
    gl.bindBuffer(gl.ARRAY_BUFFER, b.position);
    gl.enableVertexAttribArray(program.position);
    gl.vertexAttribPointer(program.position, 3, gl.FLOAT, false, 0, 0);
    if (program.normal >= 0) {
      gl.bindBuffer(gl.ARRAY_BUFFER, b.normal);
      gl.enableVertexAttribArray(program.normal);
      gl.vertexAttribPointer(program.normal, 3, gl.FLOAT, false, 0, 0);
    }
    if (program.tone >= 0) {
      if (b.tone) {
        gl.bindBuffer(gl.ARRAY_BUFFER, b.tone);
        gl.enableVertexAttribArray(program.tone);
        gl.vertexAttribPointer(program.tone, 1, gl.FLOAT, false, 0, 0);
      } else { gl.disableVertexAttribArray(program.tone); gl.vertexAttrib1f(program.tone, 1.0); }
    }
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, b.index);
  }
  function unbindMesh(program) {
    for (const at of [program.position, program.normal, program.tone]) if (at >= 0) gl.disableVertexAttribArray(at);
  }

  // -- one frame (render/renderer.py plan + render/gl/drawer.py) ---------------------------
  function roundDots(a, state) {   // Property.round_dots
    const r = a.data.round_dots;
    if (r.shape !== "round") return false;
    let screen = r.texture_screen_size;
    if (screen === null) screen = a.data.texture_size * (r.fixed ? state.ratio : 1);
    return screen / a.data.texture_size >= C.round_dot_min_px;
  }
  const translucent = (a) => a.data.style === "shade" ? a.opacity < 1 : a.opacity < 1 || a.data.dot_opacity < 1;
  function visibleBounds() {
    const shown = actors.filter((a) => a.visible);
    if (!shown.length) return [[-1, -1, -1], [1, 1, 1]];
    const lo = [0, 1, 2].map((k) => Math.min(...shown.map((a) => a.data.bounds[0][k])));
    const hi = [0, 1, 2].map((k) => Math.max(...shown.map((a) => a.data.bounds[1][k])));
    return [lo, hi];
  }
  function modelview(view, a) {
    const m = [1, 0, 0, a.anchor[0], 0, 1, 0, a.anchor[1], 0, 0, 1, a.anchor[2], 0, 0, 0, 1];
    return matmul(view, m);
  }
  function drawSurface(a, frame, faces) {
    const state = a.state;
    const key = stats.plain ? a.data.programs.plain
      : a.data.programs[`${state.blend_weight > 0 ? 1 : 0}${roundDots(a, state) ? 1 : 0}`];
    const program = compile(key, data.programs[key]);
    gl.useProgram(program.handle);
    const mv = modelview(frame.view, a), m = a.data.material;
    const values = {u_modelview: columnMajor(mv), u_projection: frame.projection, u_normal_matrix: normalMatrix(mv),
                    light_direction: data.light, ambient: m.ambient, diffuse: m.diffuse,
                    specular: m.specular, shininess: m.shininess};
    if (a.data.tone && a.data.tone.depth > 0) {
      const v = frame.view, depth = corners(frame.bounds).map((c) => -(v[8] * c[0] + v[9] * c[1] + v[10] * c[2] + v[11]));
      const near = Math.min(...depth), far = Math.max(...depth);
      Object.assign(values, {depth_near: near, depth_scale: 1 / Math.max(far - near, 1e-12 * Math.max(Math.abs(near), Math.abs(far), 1e-30)),
                             depth_weight: a.data.tone.depth});
    }
    const style = stats.plain ? "shade" : a.data.style;
    if (style === "shade") values.surface_color = [...a.data.color, a.opacity];
    else {
      const shift = a.data.grid_origin ? sub(a.anchor, a.data.grid_origin) : [0, 0, 0];
      const other = state.blend_cube_size || state.cube_size;
      Object.assign(values, {cube_size: state.cube_size, cube_offset: cubeOffset(shift, state.cube_size),
                             dot_opacity: a.data.dot_opacity, blend_cube_size: other,
                             blend_cube_offset: cubeOffset(shift, other), blend_weight: state.blend_weight,
                             texture_size: a.data.texture_size, min_intensity: C.min_intensity, tone_tolerance: C.tone_tolerance});
      if (style === "color-stipple") values.paper_color = [...a.data.color, a.opacity];
      else values.paper_opacity = a.opacity;
      if (program.uniforms.tone_texture) {
        gl.activeTexture(gl.TEXTURE0);
        gl.bindTexture(gl.TEXTURE_2D, textures[a.data.texture]);
        gl.uniform1i(program.uniforms.tone_texture, 0);
      }
    }
    set(program, values);
    if (faces !== "all") { gl.enable(gl.CULL_FACE); gl.cullFace(faces === "front" ? gl.BACK : gl.FRONT); }
    bindMesh(program, a.buffers);
    gl.drawElements(gl.TRIANGLES, a.buffers.count, a.buffers.type, 0);
    unbindMesh(program);
    if (faces !== "all") gl.disable(gl.CULL_FACE);
  }
  function lineBias(a, kind, perPixel) {   // render/lines.py depth_bias
    const l = a.data.lines, radius = kind === "crease" ? 0 : l.radius;
    return (C.depth_bias_pixels + l.width + Math.sqrt(2 * (radius / perPixel) * (l.width + 1))) * perPixel;
  }
  function drawLines(a, frame, program) {
    const l = a.data.lines, perPixel = worldPerPixel(a.anchor, H);
    const kinds = [];
    if (!a.lineMesh) a.lineMesh = lineMesh(a.mesh);
    if (l.silhouette) kinds.push(["silhouette", silhouette(a.lineMesh, a, perPixel)]);
    if (l.suggestive) kinds.push(["suggestive", suggestive(a.lineMesh, a, perPixel)]);
    if (l.crease_angle !== null) {
      if (!a.creases) a.creases = creases(a.lineMesh, l.crease_angle);
      kinds.push(["crease", a.creases]);
    }
    const mv = modelview(frame.view, a);
    set(program, {u_modelview: columnMajor(mv), u_projection: frame.projection, line_color: [...l.color, 1],
                  near_plane: cam.near, u_point_size: l.width});
    for (const [kind, segs] of kinds) {
      stats.lines.push([a.data.name, kind, segs.length / 6]);
      if (!segs.length) continue;
      set(program, {depth_bias: lineBias(a, kind, perPixel)});
      gl.bindBuffer(gl.ARRAY_BUFFER, lineBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, segs, gl.STREAM_DRAW);
      gl.enableVertexAttribArray(program.position);
      gl.vertexAttribPointer(program.position, 3, gl.FLOAT, false, 0, 0);
      gl.drawArrays(gl.LINES, 0, segs.length / 3);
      gl.drawArrays(gl.POINTS, 0, segs.length / 3);   // WebGL lines are one pixel wide
      gl.disableVertexAttribArray(program.position);
    }
  }
  let lineBuffer = null;
  function linePass(frame, opaque, trans, through) {
    const lined = opaque.filter((a) => a.data.lines && a.data.lines.through === through);
    const after = trans.filter((a) => a.data.lines);
    if (!lined.length && !after.length) return;
    const program = compile("lines", data.line_program);
    gl.disable(gl.CULL_FACE); gl.disable(gl.BLEND); gl.depthMask(true); gl.depthFunc(gl.LEQUAL);
    gl.useProgram(program.handle);
    for (const a of lined) drawLines(a, frame, program);
    if (after.length) {
      gl.colorMask(false, false, false, false);
      set(program, {depth_bias: 0, near_plane: cam.near, u_projection: frame.projection});
      for (const a of trans) {
        set(program, {u_modelview: columnMajor(modelview(frame.view, a))});
        bindMesh(program, a.full);   // the full mesh's depth, as the native line pass
        gl.drawElements(gl.TRIANGLES, a.full.count, a.full.type, 0);
        unbindMesh(program);
      }
      gl.colorMask(true, true, true, true);
      for (const a of after) drawLines(a, frame, program);
    }
    gl.depthFunc(gl.LESS);
  }
  function drawFrame() {
    const bounds = visibleBounds();
    if (cam.auto_clipping) resetClipping(bounds);
    const view = viewMatrix();
    const frame = {view: view, projection: columnMajor(projectionMatrix(W / H)), bounds: bounds};
    const visible = actors.filter((a) => a.visible);
    for (const a of visible) {
      a.state = a.levels.update(worldPerPixel(a.anchor, H));
      chooseDetail(a);
    }
    stats.states = visible.map((a) => Object.assign({name: a.data.name, lod: a.lod}, a.state));
    stats.lines = [];
    gl.viewport(0, 0, W, H);
    gl.clearColor(data.background[0], data.background[1], data.background[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST); gl.depthFunc(gl.LESS); gl.disable(gl.BLEND); gl.disable(gl.CULL_FACE);
    gl.depthMask(true); gl.frontFace(gl.CCW);
    const opaque = visible.filter((a) => !translucent(a)), trans = visible.filter(translucent);
    for (const a of opaque) drawSurface(a, frame, a.buffers.closed ? "front" : "all");
    const lined = !stats.plain && visible.some((a) => a.data.lines);
    if (lined) linePass(frame, opaque, [], false);
    if (trans.length) {
      const distance = (a, pick) => pick(...corners(a.data.bounds).map((c) => norm(sub(c, cam.position))));
      const back = trans.slice().sort((p, q) => distance(q, Math.max) - distance(p, Math.max));
      const front = trans.slice().sort((p, q) => distance(q, Math.min) - distance(p, Math.min));
      gl.enable(gl.BLEND);
      gl.blendFuncSeparate(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA, gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
      gl.depthMask(false);
      for (const a of back) drawSurface(a, frame, "back");
      for (const a of front) drawSurface(a, frame, "front");
      gl.depthMask(true); gl.disable(gl.BLEND);
    }
    if (lined) linePass(frame, opaque, trans, true);
    stats.frames += 1;
    if (stats.firstFrameMs === null) { gl.finish(); stats.firstFrameMs = performance.now(); restImage.hidden = true; }
    drawLabels(view, frame.projection);
    window.dispatchEvent(new CustomEvent("pystipple:frame", {detail: stats.state()}));
  }
  let pending = false;
  function redraw() {
    if (pending || stats.mode !== "webgl") return;
    pending = true;
    requestAnimationFrame(() => { pending = false; try { drawFrame(); } catch (e) { fail(e); } });
  }
  function fail(e) { stats.errors.push(String(e && e.message || e)); fallback(`WebGL drawing failed (${e && e.message || e}); showing the picture at rest`); }

  // -- labels: an optional list in the data, drawn as text over the picture ---------------
  let labels = Array.isArray(data.labels) ? data.labels : [];
  function drawLabels(view, projection) {
    const layer = document.getElementById("labels");
    layer.textContent = "";
    if (!labels.length) return;
    const pm = projectionMatrix(W / H), m = matmul(pm, view);
    for (const label of labels) {
      const p = label.position, a = actors[label.actor];
      if (a && !a.visible) continue;
      if (!Array.isArray(p) || p.length !== 3) continue;
      const clip = [0, 1, 2, 3].map((r) => m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3]);
      if (clip[3] <= 0) continue;
      const span = document.createElement("span");
      span.textContent = String(label.text);
      span.style.left = ((clip[0] / clip[3] + 1) * W / 2) + "px";
      span.style.top = ((1 - clip[1] / clip[3]) * H / 2) + "px";
      layer.appendChild(span);
    }
  }
  stats.setLabels = (list) => { labels = Array.isArray(list) ? list : []; redraw(); };

  // -- the rest picture, where WebGL is missing or lost ---------------------------------------
  function fallback(reason) {
    if (stats.mode === "fallback") return;
    stats.mode = "fallback";
    stats.reason = reason;
    const note = document.getElementById("note");
    note.textContent = reason;
    note.hidden = false;
    const fresh = document.createElement("canvas");
    fresh.id = "view";
    fresh.tabIndex = 0;
    sizeCanvas(fresh);
    canvas.replaceWith(fresh);
    canvas = fresh;
    if (live) { status(reason); return live.fallback(reason, canvas); }   // the frame stream
    if (restBitmap) restBitmap.then((b) => { canvas.getContext("2d").drawImage(b, 0, 0); stats.restShown = true; });
    restImage.hidden = true;
    status("the picture at rest (no WebGL drawing)");
  }
  function status(text) { document.getElementById("status").textContent = text; }

  // -- the panel and the controls (as pystipple view's page) -----------------------------------
  const VIEW_KEYS = pystippleInput.VIEW_KEYS;
  function showView(name) {
    const v = data.views[name];
    const distance = norm(sub(cam.position, cam.focal_point)) || 1;
    cam.focal_point = home.focal_point.slice();
    cam.position = sub(cam.focal_point, mul(v.direction, distance));
    cam.view_up = v.view_up.slice();
    orthogonalUp();
    redraw();
  }
  function buildPanel() {
    const views = document.getElementById("views");
    for (const [key, name] of Object.entries(VIEW_KEYS)) {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = `${name} (${key})`;
      b.onclick = () => showView(name);
      views.appendChild(b);
    }
    const body = document.querySelector("#structures tbody");
    actors.forEach((a, k) => {
      const tr = document.createElement("tr");
      tr.dataset.index = String(k);
      const cell = (node) => { const td = document.createElement("td"); td.appendChild(node); tr.appendChild(td); return node; };
      const name = cell(document.createElement("span"));
      name.className = "name";
      name.textContent = a.data.name;
      const visible = cell(document.createElement("input"));
      Object.assign(visible, {type: "checkbox", className: "visible", checked: a.visible});
      visible.onchange = () => { a.visible = visible.checked; redraw(); };
      const opacity = cell(document.createElement("input"));
      Object.assign(opacity, {type: "range", min: 0, max: 1, step: 0.05, className: "opacity"});
      opacity.value = String(a.opacity);
      opacity.oninput = () => { a.opacity = parseFloat(opacity.value); redraw(); };
      body.appendChild(tr);
    });
    const link = document.getElementById("download");
    link.onclick = () => { link.href = canvas.toDataURL("image/png"); };
  }
  function controls() {   // input.js reads the pointer, wheel and keys
    pystippleInput.listen(canvas, {
      move(mode, dx, dy) {
        if (mode === "orbit") { azimuth(-0.4 * dx); elevation(0.4 * dy); }
        else {
          const step = worldPerPixel(cam.focal_point, H), f = dop(), s = unit(cross(f, cam.view_up)), u = cross(s, f);
          const shift = add(mul(s, -step * dx), mul(u, step * dy));
          cam.position = add(cam.position, shift); cam.focal_point = add(cam.focal_point, shift);
        }
        redraw();
      },
      end() {},
      wheel(delta) { zoom(Math.pow(2, Math.min(Math.max(-delta / 400, -64), 64))); redraw(); },
      view: showView,
    });
  }
  // What tests and the benchmark use: turn by degrees, draw now, read the camera.
  stats.turn = (deg) => { azimuth(deg); drawFrame(); gl.finish(); };
  stats.draw = () => { drawFrame(); gl.finish(); };
  stats.zoom = (factor) => { zoom(factor); drawFrame(); gl.finish(); };
  stats.camera = () => JSON.parse(JSON.stringify(cam));
  // The decoded geometry of structure k (tests hold it to the native mesh).
  stats.geometry = (k) => ({index: Array.from(actors[k].mesh.index), positions: Array.from(actors[k].mesh.positions),
                            normals: Array.from(actors[k].mesh.normals), tone: actors[k].mesh.tone ? Array.from(actors[k].mesh.tone) : null});
  // The view's page reads and sets what a saved scene keeps: the camera and, per
  // structure, visibility and opacity (pystipple.web's docstring has the contract).
  stats.state = () => ({camera: stats.camera(),
                        structures: actors.map((a) => ({name: a.data.name, visible: a.visible, opacity: a.opacity}))});
  stats.setState = (s) => {
    if (s && s.camera) for (const key of ["position", "focal_point", "view_up", "view_angle", "parallel_scale"])
      if (key in s.camera) cam[key] = Array.isArray(s.camera[key]) ? s.camera[key].slice() : Number(s.camera[key]);
    if (s && Array.isArray(s.structures)) s.structures.forEach((t, k) => {
      const a = actors[k];
      if (!a) return;
      if (typeof t.visible === "boolean") a.visible = t.visible;
      if (typeof t.opacity === "number") a.opacity = Math.min(Math.max(t.opacity, 0), 1);
      const row = document.querySelector(`#structures tbody tr[data-index="${k}"]`);
      if (row) { row.querySelector(".visible").checked = a.visible; row.querySelector(".opacity").value = String(a.opacity); }
    });
    redraw();
  };

  async function start() {
    for (const a of data.actors) actors.push({data: a, visible: a.visible, opacity: a.opacity, anchor: a.anchor,
                                              levels: new CubeLevels(a.levels)});
    if (!live) buildPanel();
    stats.timings.script = started;
    stats.timings.panel = Math.round(performance.now());
    if (typeof DecompressionStream === "undefined") return fallback("this browser cannot inflate the geometry (no DecompressionStream); showing the picture at rest");
    gl = canvas.getContext("webgl", {antialias: false, preserveDrawingBuffer: true, alpha: false, premultipliedAlpha: false});
    if (!gl) return fallback("WebGL is not available here; showing the picture at rest");
    canvas.addEventListener("webglcontextlost", (e) => { e.preventDefault(); fallback("the WebGL context was lost; showing the picture at rest"); });
    const big = data.actors.some((a) => (a.geometry.drawn || a.geometry.vertices) > 65535 ||
      (a.detail && a.detail.geometry.some((g) => g && (g.drawn || g.vertices) > 65535)));
    if (big && !gl.getExtension("OES_element_index_uint")) return fallback("WebGL here lacks 32-bit indices; showing the picture at rest");
    try {
      const mark = (name) => { stats.timings[name] = Math.round(performance.now()); };
      mark("start");
      const all = await inflate(live ? await live.geometry() : section(data.bytes.payload));
      mark("inflated");
      const texts = JSON.parse(new TextDecoder().decode(all.subarray(data.shaders.offset, data.shaders.offset + data.shaders.length)));
      data.programs = texts.programs; data.line_program = texts.line_program;
      actors.forEach((a) => {
        a.mesh = decodeActor(all, a.data.geometry);   // the full mesh: its lines, as natively
        a.full = a.buffers = upload(a.mesh, a.data.geometry.closed);
        const d = a.data.detail;
        if (d) {
          a.detail = [a.full].concat(d.geometry.slice(1).map((g) => upload(decodeActor(all, g), g.closed)));
          a.choice = new LevelChoice(d.errors, d.hysteresis);
        }
      });
      mark("decoded");
      for (const t of data.textures) {   // the tone textures, nearest texels, as natively
        const handle = gl.createTexture();
        gl.bindTexture(gl.TEXTURE_2D, handle);
        gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
        gl.texImage2D(gl.TEXTURE_2D, 0, gl.LUMINANCE, t.size, t.size, 0, gl.LUMINANCE, gl.UNSIGNED_BYTE, bytesOf(t.grey));
        for (const p of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER]) gl.texParameteri(gl.TEXTURE_2D, p, gl.NEAREST);
        for (const p of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T]) gl.texParameteri(gl.TEXTURE_2D, p, gl.CLAMP_TO_EDGE);
        textures.push(handle);
      }
      lineBuffer = gl.createBuffer();
      stats.mode = "webgl";
      if (live) live.ready(liveApi); else controls();
      drawFrame();
      mark("drawn");
      status("drawn in this browser with WebGL");
    } catch (e) { fail(e); }
  }
  // pystipple view (live.js): the camera and drawing settings the server sends, and the
  // rest, where each structure's levels restart from the edge they have (the server's
  // rebase, render/cube_size.py start_cube_size), so a saved view renders as shown.
  const sameLevels = (p, q) => Object.keys(p).every((k) => p[k] === q[k]);
  const liveApi = {
    setCamera(c) { Object.assign(cam, c); redraw(); },
    setActors(list, sources) {
      Object.assign(data.programs, sources);
      list.forEach((s, k) => {
        const a = actors[k];
        if (!sameLevels(s.levels, a.levelsFrom || a.data.levels)) { a.levels = new CubeLevels(s.levels); a.levelsFrom = s.levels; }
        if (JSON.stringify(s.lines) !== JSON.stringify(a.data.lines)) a.creases = null;
        // the geometry and the tone texture stay as sent first (figure_data numbers textures)
        a.data = Object.assign({}, s, {geometry: a.data.geometry, detail: a.data.detail, texture: a.data.texture});
        a.visible = s.visible; a.opacity = s.opacity;
      });
      redraw();
    },
    rest() {
      const cubes = {};
      for (const a of actors) {
        if (!a.visible || a.data.levels.fixed_cube_size !== null || a.levels.base === null) continue;
        const from = Object.assign({}, a.data.levels, {start_cube_size: a.levels.size});
        a.levels = new CubeLevels(from);
        a.levelsFrom = from;
        cubes[a.data.name] = from.start_cube_size;
      }
      drawFrame();
      gl.finish();
      return cubes;
    },
    canvas: () => canvas,
  };
  // The shader compile check of tests: every program of a list, compiled and linked.
  stats.compileAll = (list) => list.map((p) => { try { programs.delete(p.name); compile(p.name, p); return null; } catch (e) { return String(e.message); } });
  start();
})();
