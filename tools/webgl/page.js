// tools/webgl/page.js — the WebGL2 page of the browser backend (SPEC.md §7.8). It is a GPU executor only:
// the driver (driver.mjs) serves job files made by facetex-webgl-pack (scene set-up with the oracle's own
// code), the page draws each and POSTs its pixels back. Protocol (all on the page's own origin):
//   GET  /jobs            -> JSON [{id, name}]
//   GET  /job/ID          -> the job file ("FTWJ", header length, JSON header, binary area)
//   POST /result/ID       <- "FTWR", W, H, W·H·4 colour bytes, W·H depth bit patterns (GL row order)
//   POST /error/ID        <- a message (the job failed in the page)
//   POST /done            <- JSON {renderer, version, glsl, self_test}
import * as S from './shaders.js';

const enc = new TextEncoder();

function post(path, body) {
  return fetch(path, { method: 'POST', body });
}

function compile(gl, type, src, name) {
  const s = gl.createShader(type);
  gl.shaderSource(s, src);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`${name} shader does not compile: ${gl.getShaderInfoLog(s)}`);
  return s;
}

function link(gl, vs, fs, name) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs, name));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs, name));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`${name} program does not link: ${gl.getProgramInfoLog(p)}`);
  const u = {};
  const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; ++i) {
    const info = gl.getActiveUniform(p, i);
    u[info.name] = gl.getUniformLocation(p, info.name);
  }
  return { p, u };
}

// Float32 from a bit pattern (the job carries every float as its bits: no decimal round trip).
const f32 = (() => {
  const b = new Uint32Array(1), f = new Float32Array(b.buffer);
  return (bits) => { b[0] = bits >>> 0; return f[0]; };
})();

function parseJob(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'FTWJ') throw new Error('not a job file');
  const n = dv.getUint32(4, true);
  const hdr = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 8, n)));
  return { hdr, base: 8 + n, buf };
}

function glCheck(gl, what) {
  const e = gl.getError();
  if (e !== gl.NO_ERROR) throw new Error(`GL error 0x${e.toString(16)} ${what}`);
}

// A 2-D integer texture of `w` x `h` texels holding `data` (internal format ifmt, format fmt, type ty).
function dataTexture(gl, ifmt, fmt, ty, w, h, data) {
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.texStorage2D(gl.TEXTURE_2D, 1, ifmt, w, h);
  gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, w, h, fmt, ty, data);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  return t;
}

// The draw's texture with its levels: exact RGBA8UI (texelFetch, row 0 = top), native RGBA8 or SRGB8_ALPHA8
// (uploaded bottom row first by the packer) with the port's sampler state.
function uploadTexture(gl, job, d, exact) {
  const lv = d.texture;
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const ifmt = exact ? gl.RGBA8UI : (d.srgb_texture ? gl.SRGB8_ALPHA8 : gl.RGBA8);
  gl.texStorage2D(gl.TEXTURE_2D, lv.length, ifmt, lv[0].w, lv[0].h);
  for (let k = 0; k < lv.length; ++k) {
    const bytes = new Uint8Array(job.buf, job.base + lv[k].offset, lv[k].w * lv[k].h * 4);
    gl.texSubImage2D(gl.TEXTURE_2D, k, 0, 0, lv[k].w, lv[k].h, exact ? gl.RGBA_INTEGER : gl.RGBA, gl.UNSIGNED_BYTE, bytes);
  }
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAX_LEVEL, lv.length - 1);
  if (exact) {
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, lv.length > 1 ? gl.NEAREST_MIPMAP_NEAREST : gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  } else {
    const lin = d.filter === 1;
    let minf = lin ? gl.LINEAR : gl.NEAREST;
    if (d.mip === 1) minf = lin ? gl.LINEAR_MIPMAP_NEAREST : gl.NEAREST_MIPMAP_NEAREST;
    if (d.mip === 2) minf = lin ? gl.LINEAR_MIPMAP_LINEAR : gl.NEAREST_MIPMAP_LINEAR;
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, minf);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, lin ? gl.LINEAR : gl.NEAREST);
    gl.texParameterf(gl.TEXTURE_2D, gl.TEXTURE_MIN_LOD, f32(d.lod_bits[1]));
    gl.texParameterf(gl.TEXTURE_2D, gl.TEXTURE_MAX_LOD, f32(d.lod_bits[2]));
  }
  const w = [gl.REPEAT, gl.CLAMP_TO_EDGE, gl.MIRRORED_REPEAT][d.wrap];
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, w);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, w);
  return t;
}

function setDepthState(gl, d) {
  gl.enable(gl.DEPTH_TEST);
  gl.depthFunc([gl.LESS, gl.LEQUAL, gl.ALWAYS][d.depth_func]);
  gl.depthMask(d.depth_write);
  // Depth writes off: the depth plane (attachment 1) must not be written either.
  gl.drawBuffers(d.depth_write ? [gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1] : [gl.COLOR_ATTACHMENT0, gl.NONE]);
}

class Renderer {
  constructor(gl) {
    this.gl = gl;
    this.exact = link(gl, S.exactVertex, S.exactFragment, 'exact');
    this.native = link(gl, S.nativeVertex, S.nativeFragment, 'native');
    this.vao = gl.createVertexArray();
  }

  // Renders one job; returns the result file's bytes.
  render(buf) {
    const gl = this.gl;
    const job = parseJob(buf);
    if (job.hdr.mode === 'selftest') return this.selfTest(job);
    const h = job.hdr, W = h.width, H = h.height, exact = h.mode === 'exact';
    const tables = new Uint32Array(buf, job.base + h.tables, 768);
    const made = { tex: [], fb: [], rb: [], buf: [] };
    try {
      // Target: colour (exact RGBA8UI texture; native RGBA8 or SRGB8_ALPHA8), depth plane R32UI, D32F.
      const fb = gl.createFramebuffer();
      made.fb.push(fb);
      gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
      const color = gl.createTexture();
      made.tex.push(color);
      gl.bindTexture(gl.TEXTURE_2D, color);
      gl.texStorage2D(gl.TEXTURE_2D, 1, exact ? gl.RGBA8UI : (h.srgb_target ? gl.SRGB8_ALPHA8 : gl.RGBA8), W, H);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, color, 0);
      const zplane = gl.createRenderbuffer();
      made.rb.push(zplane);
      gl.bindRenderbuffer(gl.RENDERBUFFER, zplane);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.R32UI, W, H);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT1, gl.RENDERBUFFER, zplane);
      const depth = gl.createRenderbuffer();
      made.rb.push(depth);
      gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
      gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, W, H);
      gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
      if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error(`framebuffer ${W}x${H} is incomplete`);
      gl.drawBuffers([gl.COLOR_ATTACHMENT0, gl.COLOR_ATTACHMENT1]);
      gl.disable(gl.SCISSOR_TEST);
      gl.disable(gl.DITHER);
      gl.disable(gl.BLEND);
      gl.viewport(0, 0, W, H);
      gl.depthMask(true);
      const bg = h.background;
      if (exact) {
        gl.clearBufferuiv(gl.COLOR, 0, new Uint32Array(bg));
      } else {
        // Native on an sRGB target: the clear value is linear and GL encodes it: D[c]/65535 (SPEC.md §5.12).
        const lin = (c) => (h.srgb_target ? tables[c] / 65535 : c / 255);
        gl.clearBufferfv(gl.COLOR, 0, new Float32Array([lin(bg[0]), lin(bg[1]), lin(bg[2]), bg[3] / 255]));
      }
      gl.clearBufferuiv(gl.COLOR, 1, new Uint32Array([0x3F800000, 0, 0, 0]));  // depth plane: 1.0
      gl.clearBufferfv(gl.DEPTH, 0, new Float32Array([1]));
      glCheck(gl, 'clearing the target');
      gl.bindVertexArray(this.vao);
      let tablesTex = null, dstCopy = null;
      if (exact) {
        tablesTex = dataTexture(gl, gl.R32UI, gl.RED_INTEGER, gl.UNSIGNED_INT, 256, 3, tables);
        made.tex.push(tablesTex);
      }
      for (const d of h.draws) {
        let tex = null;
        gl.activeTexture(gl.TEXTURE0);
        if (d.texture) {
          tex = uploadTexture(gl, job, d, exact);
          made.tex.push(tex);
        }
        setDepthState(gl, d);
        if (exact) {
          if (d.blend && !dstCopy) {
            dstCopy = gl.createTexture();
            made.tex.push(dstCopy);
            gl.bindTexture(gl.TEXTURE_2D, dstCopy);
            gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8UI, W, H);
            gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
            gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
          }
          this.drawExact(job, d, W, H, tex, tablesTex, dstCopy, fb, made);
        } else {
          this.drawNative(job, d, tex, made);
        }
        glCheck(gl, 'drawing');
      }
      // Read back: colour and depth plane, GL row order (the packer flips once).
      const n = W * H;
      const out = new Uint8Array(12 + n * 8);
      const dv = new DataView(out.buffer);
      out.set(enc.encode('FTWR'), 0);
      dv.setUint32(4, W, true);
      dv.setUint32(8, H, true);
      gl.bindFramebuffer(gl.READ_FRAMEBUFFER, fb);
      gl.pixelStorei(gl.PACK_ALIGNMENT, 1);
      gl.readBuffer(gl.COLOR_ATTACHMENT0);
      if (exact) {
        const c = new Uint32Array(n * 4);
        gl.readPixels(0, 0, W, H, gl.RGBA_INTEGER, gl.UNSIGNED_INT, c);
        for (let i = 0; i < n * 4; ++i) out[12 + i] = c[i];
      } else {
        gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, out.subarray(12, 12 + n * 4));
      }
      gl.readBuffer(gl.COLOR_ATTACHMENT1);
      const z = new Uint32Array(n * 4);
      gl.readPixels(0, 0, W, H, gl.RGBA_INTEGER, gl.UNSIGNED_INT, z);
      for (let i = 0; i < n; ++i) dv.setUint32(12 + n * 4 + i * 4, z[i * 4], true);
      glCheck(gl, 'reading back');
      return out;
    } finally {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      for (const t of made.tex) gl.deleteTexture(t);
      for (const f of made.fb) gl.deleteFramebuffer(f);
      for (const r of made.rb) gl.deleteRenderbuffer(r);
      for (const b of made.buf) gl.deleteBuffer(b);
    }
  }

  // The arithmetic self-test: one fragment per input pair (RGBA32UI in, RGBA32UI out), the four results of
  // each as bit patterns; facetex-webgl-pack selftest-check compares them with the CPU's IEEE operations.
  selfTest(job) {
    const gl = this.gl, h = job.hdr, W = h.width, H = h.height;
    if (!this.selftestProg) this.selftestProg = link(gl, S.selfTestVertex, S.selfTestFragment, 'self-test');
    const { p, u } = this.selftestProg;
    const items = dataTexture(gl, gl.RGBA32UI, gl.RGBA_INTEGER, gl.UNSIGNED_INT, W, H,
                              new Uint32Array(job.buf, job.base + h.items, W * H * 4));
    const target = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, target);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32UI, W, H);
    const fb = gl.createFramebuffer();
    try {
      gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, target, 0);
      gl.drawBuffers([gl.COLOR_ATTACHMENT0]);
      gl.disable(gl.DEPTH_TEST);
      gl.disable(gl.BLEND);
      gl.disable(gl.SCISSOR_TEST);
      gl.viewport(0, 0, W, H);
      gl.useProgram(p);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, items);
      gl.uniform1i(u.uItems, 0);
      gl.uniform1ui(u.uNoFold, 0);
      gl.bindVertexArray(this.vao);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      const res = new Uint32Array(W * H * 4);
      gl.readBuffer(gl.COLOR_ATTACHMENT0);
      gl.readPixels(0, 0, W, H, gl.RGBA_INTEGER, gl.UNSIGNED_INT, res);
      glCheck(gl, 'in the self-test');
      const out = new Uint8Array(8 + h.count * 16);
      out.set(enc.encode('FTWT'), 0);
      new DataView(out.buffer).setUint32(4, h.count, true);
      out.set(new Uint8Array(res.buffer, 0, h.count * 16), 8);
      return out;
    } finally {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.deleteFramebuffer(fb);
      gl.deleteTexture(target);
      gl.deleteTexture(items);
    }
  }

  // SPEC.md §7.2 in WebGL2: one cover quad per primitive (shaders.js), everything else in the fragment shader.
  drawExact(job, d, W, H, tex, tablesTex, dstCopy, fb, made) {
    const gl = this.gl;
    const n = d.prims.count;
    if (n === 0) return;
    const rows = Math.ceil(n / S.PRIMS_PER_ROW);
    const words = new Uint32Array(rows * S.PRIM_ROW * 4);
    words.set(new Uint32Array(job.buf, job.base + d.prims.offset, n * S.PRIM_TEXELS * 4));
    gl.activeTexture(gl.TEXTURE3);
    const primTex = dataTexture(gl, gl.RGBA32UI, gl.RGBA_INTEGER, gl.UNSIGNED_INT, S.PRIM_ROW, rows, words);
    made.tex.push(primTex);
    const { p, u } = this.exact;
    gl.useProgram(p);
    gl.uniform1i(u.uPrims, 3);
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, tablesTex);
    gl.uniform1i(u.uTables, 2);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, tex);
    if (u.uTex) gl.uniform1i(u.uTex, 0);
    gl.uniform1ui(u.uNoFold, 0);
    gl.uniform2f(u.uScale, 2 / W, 2 / H);
    const L = d.light_bits.map(f32);
    if (u.uLight) gl.uniform3f(u.uLight, L[0], L[1], L[2]);
    if (u.uAmbient) gl.uniform1f(u.uAmbient, f32(d.ambient_bits));
    if (u.uDiffuse) gl.uniform1f(u.uDiffuse, f32(d.diffuse_bits));
    gl.uniform1i(u.uShade, d.shade);
    gl.uniform4ui(u.uFlat, ...d.flat);
    if (u.uFilter) gl.uniform1i(u.uFilter, d.filter);
    if (u.uWrap) gl.uniform1i(u.uWrap, d.wrap);
    if (u.uTexSize) gl.uniform2i(u.uTexSize, d.texture ? d.texture[0].w : 1, d.texture ? d.texture[0].h : 1);
    gl.uniform1i(u.uWire, d.wire ? 1 : 0);
    if (u.uWireColor) gl.uniform4ui(u.uWireColor, ...d.wire_color);
    if (u.uMip) gl.uniform1i(u.uMip, d.mip);
    if (u.uLevels) gl.uniform1i(u.uLevels, d.texture ? d.texture.length - 1 : 0);
    if (u.uLod) gl.uniform3i(u.uLod, d.lod[0], d.lod[1], d.lod[2]);
    if (u.uSrgbTex) gl.uniform1i(u.uSrgbTex, d.srgb_texture ? 1 : 0);
    if (u.uSrgbTarget) gl.uniform1i(u.uSrgbTarget, this.srgbTarget ? 1 : 0);
    gl.uniform1i(u.uBlend, d.blend ? 1 : 0);
    if (u.uDst) gl.uniform1i(u.uDst, 1);
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_2D, d.blend ? dstCopy : null);
    gl.activeTexture(gl.TEXTURE0);
    if (!d.blend) {
      gl.drawArrays(gl.TRIANGLES, 0, n * 6);
      return;
    }
    // Blending reads the target: WebGL has no texture barrier and forbids sampling an attachment, so the
    // shader reads a copy; one draw per primitive, the copy refreshed over that primitive's box after it
    // (within one primitive every pixel is read and written once; later primitives see its result).
    const box = new Uint32Array(job.buf, job.base + d.prims.offset, n * S.PRIM_TEXELS * 4);
    gl.bindFramebuffer(gl.READ_FRAMEBUFFER, fb);
    gl.readBuffer(gl.COLOR_ATTACHMENT0);
    gl.activeTexture(gl.TEXTURE1);
    gl.copyTexSubImage2D(gl.TEXTURE_2D, 0, 0, 0, 0, 0, W, H);
    for (let k = 0; k < n; ++k) {
      gl.drawArrays(gl.TRIANGLES, k * 6, 6);
      const b = k * S.PRIM_TEXELS * 4 + 16;  // texel 4: bbox x0, y0, x1, y1
      const x0 = box[b], y0 = box[b + 1], x1 = box[b + 2], y1 = box[b + 3];
      gl.copyTexSubImage2D(gl.TEXTURE_2D, 0, x0, y0, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    }
    gl.activeTexture(gl.TEXTURE0);
  }

  drawNative(job, d, tex, made) {
    const gl = this.gl;
    const n = d.verts.count;
    if (n === 0) return;
    const { p, u } = this.native;
    gl.useProgram(p);
    const vbo = gl.createBuffer();
    made.buf.push(vbo);
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(job.buf, job.base + d.verts.offset, n * 8), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 32, 0);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 2, gl.FLOAT, false, 32, 12);
    gl.enableVertexAttribArray(2);
    gl.vertexAttribPointer(2, 3, gl.FLOAT, false, 32, 20);
    gl.uniformMatrix4fv(u.uMVP, false, new Float32Array(new Uint32Array(d.mvp_bits).buffer));
    gl.uniform1i(u.uShade, d.shade);
    gl.uniform4f(u.uFlat, d.flat[0] / 255, d.flat[1] / 255, d.flat[2] / 255, d.flat[3] / 255);
    if (u.uBias) gl.uniform1f(u.uBias, f32(d.lod_bits[0]));
    gl.uniform1i(u.uBlend, d.blend ? 1 : 0);
    const L = d.light_bits.map(f32);
    if (u.uLight) gl.uniform3f(u.uLight, L[0], L[1], L[2]);
    if (u.uAmbient) gl.uniform1f(u.uAmbient, f32(d.ambient_bits));
    if (u.uDiffuse) gl.uniform1f(u.uDiffuse, f32(d.diffuse_bits));
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, tex);
    if (u.uTex) gl.uniform1i(u.uTex, 0);
    if (d.blend) {
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    } else {
      gl.disable(gl.BLEND);
    }
    if (d.cull !== 0) {
      gl.enable(gl.CULL_FACE);
      gl.frontFace(gl.CCW);
      gl.cullFace(d.cull === 1 ? gl.BACK : gl.FRONT);
    } else {
      gl.disable(gl.CULL_FACE);
    }
    const vp = d.viewport;
    gl.viewport(vp[0], vp[1], vp[2], vp[3]);
    gl.enable(gl.SCISSOR_TEST);
    gl.scissor(vp[0], vp[1], vp[2], vp[3]);
    gl.drawArrays(gl.TRIANGLES, 0, n);
    gl.disable(gl.SCISSOR_TEST);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    for (let a = 0; a < 3; ++a) gl.disableVertexAttribArray(a);
  }
}

async function main() {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 1;
  const gl = canvas.getContext('webgl2', { antialias: false, depth: false, stencil: false, alpha: true });
  if (!gl) {
    await post('/done', JSON.stringify({ error: 'no WebGL2 context' }));
    return;
  }
  const info = { version: gl.getParameter(gl.VERSION), glsl: gl.getParameter(gl.SHADING_LANGUAGE_VERSION),
                 renderer: gl.getParameter(gl.RENDERER), subpixel_bits: gl.getParameter(gl.SUBPIXEL_BITS) };
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  if (dbg) info.renderer = gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL);
  let r;
  const t0 = performance.now();
  try {
    r = new Renderer(gl);
    info.link_ms = Math.round(performance.now() - t0);
  } catch (e) {
    info.error = String(e && e.message ? e.message : e);
    await post('/done', JSON.stringify(info));
    return;
  }
  const jobs = await (await fetch('/jobs')).json();
  info.times = [];
  for (const j of jobs) {
    const t1 = performance.now();
    try {
      const buf = await (await fetch(`/job/${j.id}`)).arrayBuffer();
      r.srgbTarget = !!parseJob(buf).hdr.srgb_target;
      const res = r.render(buf);
      await post(`/result/${j.id}`, res);
    } catch (e) {
      await post(`/error/${j.id}`, String(e && e.stack ? e.stack : e));
    }
    info.times.push([j.id, Math.round(performance.now() - t1)]);
  }
  await post('/done', JSON.stringify(info));
}

main().catch((e) => post('/done', JSON.stringify({ error: String(e && e.stack ? e.stack : e) })));
