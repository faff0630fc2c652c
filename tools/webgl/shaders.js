// tools/webgl/shaders.js — GLSL ES 3.00 sources of the WebGL2 backend (SPEC.md §7.8), the port of
// tools/gl/gl_shaders.hpp to what WebGL2 offers: no shader storage buffers (primitives and tables are RGBA32UI /
// R32UI textures read with texelFetch), no `precise` (a contraction barrier instead), no imulExtended,
// umulExtended, usubBorrow, uaddCarry or findMSB (32-bit pieces written out), no int64, no texture barrier
// (blending reads a copy of the target, refreshed after every primitive).

// The prim texture: 15 RGBA32UI texels per primitive (the 240-byte record of SPEC.md §7.2 step 1, fields in
// the same order), 273 primitives per row of 4095 texels, so no primitive straddles two rows.
export const PRIM_TEXELS = 15;
export const PRIMS_PER_ROW = 273;
export const PRIM_ROW = PRIM_TEXELS * PRIMS_PER_ROW;

const head = `#version 300 es
precision highp float;
precision highp int;
precision highp usampler2D;
precision highp sampler2D;
`;

export const exactVertex = head + `
uniform usampler2D uPrims;
uniform vec2 uScale;  // 2/W, 2/H
flat out int vPrim;
// One cover quad per primitive, two triangles over exactly the inclusive pixel box [x0, x1+1] x [y0, y1+1]
// (window coordinates). The GL variant's single triangle with a 1-pixel margin (SPEC.md §7.2 step 2)
// shades 2(w+3)(h+3) pixels for a w x h box — 32 for a 1-pixel primitive, most of them discarded; the quad
// shades w·h. Every pixel centre of the box lies 1/2 px inside the quad's outline, far beyond any error of
// the NDC conversion, and a centre on the shared diagonal is produced by exactly one of the two triangles
// (GL ES 3.0 §3.6.1), so each pixel of the box is still shaded exactly once; the fragment shader keeps the
// box test as a guard.
void main() {
  int p = gl_VertexID / 6, k = gl_VertexID - 6 * (gl_VertexID / 6);
  int idx = p * ${PRIM_TEXELS} + 4;
  uvec4 b = texelFetch(uPrims, ivec2(idx % ${PRIM_ROW}, idx / ${PRIM_ROW}), 0);  // bbox: 0 <= x < 16384
  float x0 = float(b.x), y0 = float(b.y), x1 = float(b.z + 1u), y1 = float(b.w + 1u);
  vec2 c = k == 0 || k == 3 ? vec2(x0, y0) : (k == 1 ? vec2(x1, y0) : (k == 5 ? vec2(x0, y1) : vec2(x1, y1)));
  gl_Position = vec4(c * uScale - 1.0, 0.0, 1.0);
  vPrim = p;
}
`;

// The exact arithmetic (no uniforms besides uNoFold, no textures): shared by the fragment shader and the
// self-test. Integers are uint bit patterns throughout (two's complement for signed values): GLSL ES 3.00
// wraps uint +, −, · modulo 2^32, and no int <-> uint conversion of a value >= 2^31 is needed.
export const exactArith = `
// Contraction barrier. GLSL ES 3.00 has no 'precise': a compiler may fuse a*b + c into an fma (SPIR-V and
// the GLSL ES spec allow it). Every product that feeds a sum goes through B(): an XOR with a uniform that is
// 0 at run time but unknown when the shader is compiled, so the sum's operand is no longer a product.
uniform uint uNoFold;
float B(float x) { return uintBitsToFloat(floatBitsToUint(x) ^ uNoFold); }

// ---- 64-bit integers as (uint hi, uint lo) --------------------------------------------------------------
// Unsigned 32 x 32 -> 64 product from 16-bit halves (each partial product < 2^32).
void umul64(uint a, uint b, out uint hi, out uint lo) {
  uint a0 = a & 0xFFFFu, a1 = a >> 16, b0 = b & 0xFFFFu, b1 = b >> 16;
  uint p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  uint mid = (p00 >> 16) + (p01 & 0xFFFFu) + (p10 & 0xFFFFu);  // < 3 * 2^16
  lo = (mid << 16) | (p00 & 0xFFFFu);
  hi = p11 + (p01 >> 16) + (p10 >> 16) + (mid >> 16);
}
// Signed product of two 32-bit two's complement patterns (magnitudes < 2^31), as a 64-bit pattern.
void mul64(uint a, uint b, out uint hi, out uint lo) {
  bool na = (a & 0x80000000u) != 0u, nb = (b & 0x80000000u) != 0u;
  uint h, l;
  umul64(na ? ~a + 1u : a, nb ? ~b + 1u : b, h, l);
  if (na != nb) {
    l = ~l + 1u;
    h = ~h + (l == 0u ? 1u : 0u);
  }
  hi = h;
  lo = l;
}
void sub64(uint ahi, uint alo, uint bhi, uint blo, out uint hi, out uint lo) {
  lo = alo - blo;
  hi = ahi - bhi - (alo < blo ? 1u : 0u);
}
// a < b for signed 64-bit patterns: flip the sign bit of the high words, then compare unsigned.
bool lt64(uint ahi, uint alo, uint bhi, uint blo) {
  uint a = ahi ^ 0x80000000u, b = bhi ^ 0x80000000u;
  return a < b || (a == b && alo < blo);
}
// Index of the leading one of x != 0 (findMSB is GLSL ES 3.10).
int msb(uint x) {
  int r = 0;
  if (x >= 0x10000u) { x >>= 16; r += 16; }
  if (x >= 0x100u) { x >>= 8; r += 8; }
  if (x >= 0x10u) { x >>= 4; r += 4; }
  if (x >= 0x4u) { x >>= 2; r += 2; }
  if (x >= 0x2u) r += 1;
  return r;
}

// Exact binary32 of a 64-bit value n >= 0, rounded to nearest, ties to even (C++ static_cast<float>(int64)):
// SPEC.md §7.2 step 4.
float u64_to_float(uint hi, uint lo) {
  if (hi == 0u && lo < 16777216u) return float(lo);
  int p = hi != 0u ? 32 + msb(hi) : msb(lo);  // leading bit, 24..62
  int s = p - 23;                              // bits dropped, 1..39
  uint m;
  bool gt, eq;
  if (s < 32) {
    m = (lo >> uint(s)) | (s == 0 ? 0u : (hi << uint(32 - s)));
    uint r = lo & ((1u << uint(s)) - 1u), hf = 1u << uint(s - 1);
    gt = r > hf;
    eq = r == hf;
  } else {
    m = hi >> uint(s - 32);
    uint rhi = s == 32 ? 0u : (hi & ((1u << uint(s - 32)) - 1u));
    uint hhi = s == 32 ? 0u : (1u << uint(s - 33)), hlo = s == 32 ? 0x80000000u : 0u;
    gt = rhi > hhi || (rhi == hhi && lo > hlo);
    eq = rhi == hhi && lo == hlo;
  }
  if (gt || (eq && (m & 1u) == 1u)) m += 1u;
  if (m == 16777216u) { m = 8388608u; s += 1; }
  return float(m) * uintBitsToFloat(uint(127 + s) << 23);  // exact: power-of-two scaling of a 24-bit integer
}

// Correctly rounded 1/x for a positive normal x with 1/x normal (SPEC.md §7.2 step 6; GLSL ES '/' is not
// correctly rounded): x = mx·2^(E−150), 1/x = (2^47/mx)·2^(103−E), 24 steps of binary long division.
float rcp_rn(float x) {
  uint b = floatBitsToUint(x);
  int E = int((b >> 23) & 255u);
  uint mx = (b & 0x7FFFFFu) | 0x800000u;
  if (mx == 0x800000u) return uintBitsToFloat(uint(254 - E) << 23);
  uint q = 0u, rem = 0x800000u;
  for (int i = 0; i < 24; ++i) {
    rem <<= 1;
    q <<= 1;
    if (rem >= mx) { rem -= mx; q |= 1u; }
  }
  if (2u * rem > mx) q += 1u;
  int be = 253 - E;
  if (q == 0x1000000u) { q = 0x800000u; be += 1; }
  return uintBitsToFloat((uint(be) << 23) | (q & 0x7FFFFFu));
}

// Correctly rounded a / b for normal a (or 0) and positive normal b with a normal quotient.
float div_rn(float a, float b) {
  if (a == 0.0) return a;
  uint ab = floatBitsToUint(a), bb = floatBitsToUint(b);
  int Ea = int((ab >> 23) & 255u), Eb = int((bb >> 23) & 255u);
  uint ma = (ab & 0x7FFFFFu) | 0x800000u, mb = (bb & 0x7FFFFFu) | 0x800000u;
  bool ge = ma >= mb;
  uint q = 0u, rem = ma;
  if (ge) { rem -= mb; q = 1u; }
  int n = ge ? 23 : 24;
  for (int i = 0; i < 24; ++i) {
    if (i >= n) break;
    rem <<= 1;
    q <<= 1;
    if (rem >= mb) { rem -= mb; q |= 1u; }
  }
  if (2u * rem > mb) q += 1u;
  int be = Ea - Eb + (ge ? 127 : 126);
  if (q == 0x1000000u) { q = 0x800000u; be += 1; }
  return uintBitsToFloat((ab & 0x80000000u) | (uint(be) << 23) | (q & 0x7FFFFFu));
}

// Correctly rounded sqrt(x) for positive normal x: x = N·2^(2h), N in [2^46, 2^48); s = isqrt(N) from the
// float sqrt as a first guess, corrected by exact 48-bit comparisons of s², rounded up when N > s² + s.
bool gt48(uint ahi, uint alo, uint bhi, uint blo) { return ahi > bhi || (ahi == bhi && alo > blo); }
float sqrt_rn(float x) {
  uint b = floatBitsToUint(x);
  int e = int((b >> 23) & 255u) - 127;
  uint m = (b & 0x7FFFFFu) | 0x800000u;
  bool odd = (e & 1) != 0;
  uint nhi = odd ? (m >> 8) : (m >> 9), nlo = odd ? (m << 24) : (m << 23);
  int h = odd ? (e - 47) / 2 : (e - 46) / 2;  // exact: the numerator is even
  uint s = uint(sqrt(float(m) * (odd ? 16777216.0 : 8388608.0)));
  uint hi, lo;
  for (int i = 0; i < 8; ++i) {
    umul64(s, s, hi, lo);
    if (gt48(hi, lo, nhi, nlo)) s -= 1u;
  }
  for (int i = 0; i < 8; ++i) {
    umul64(s + 1u, s + 1u, hi, lo);
    if (!gt48(hi, lo, nhi, nlo)) s += 1u;
  }
  umul64(s, s, hi, lo);
  uint lo2 = lo + s;
  hi += lo2 < lo ? 1u : 0u;
  if (gt48(nhi, nlo, hi, lo2)) s += 1u;
  if (s == 0x1000000u) { s = 0x800000u; h += 1; }
  return uintBitsToFloat((uint(h + 150) << 23) | (s & 0x7FFFFFu));
}
`;

export const exactFragment = head + `
flat in int vPrim;
layout(location = 0) out uvec4 oColor;
layout(location = 1) out uvec4 oDepth;  // R32UI: the depth's bits (WebGL2 cannot read a depth buffer back)
uniform usampler2D uPrims;   // RGBA32UI, ${PRIM_TEXELS} texels per primitive
uniform usampler2D uTables;  // R32UI 256 x 3: sRGB decode D, encode thresholds T, log2 thresholds t_i
uniform int uShade;      // 0 texture (unlit), 1 vertex colour, 2 flat colour, 3 lambert on texture, 4 lambert on flat
uniform vec3 uLight;     // normalised light direction (computed on the CPU, SPEC.md §5.7)
uniform float uAmbient, uDiffuse;
uniform uvec4 uFlat;     // flat colour bytes
uniform int uFilter;     // 0 nearest, 1 bilinear
uniform int uWrap;       // 0 repeat, 1 clamp, 2 mirror
uniform ivec2 uTexSize;
uniform usampler2D uTex; // RGBA8UI, texel row 0 = top image row
uniform bool uWire;
uniform uvec4 uWireColor;
uniform int uMip;        // 0 none, 1 nearest, 2 linear
uniform int uLevels;     // q = the last mip level
uniform ivec3 uLod;      // bias, min, max in 1/256 level
uniform bool uSrgbTex, uSrgbTarget, uBlend;
uniform usampler2D uDst; // a copy of the colour target (blending; refreshed after every primitive)
` + exactArith + `
uvec4 P(int i) {
  int idx = vPrim * ${PRIM_TEXELS} + i;
  return texelFetch(uPrims, ivec2(idx % ${PRIM_ROW}, idx / ${PRIM_ROW}), 0);
}
float gA[16];  // the record's attributes a[5k + j] (texels 9..12), loaded once a pixel is covered
float A(int j) { return gA[j]; }
uint tdec(uint c) { return texelFetch(uTables, ivec2(int(c), 0), 0).r; }
uint tenc(uint c) { return texelFetch(uTables, ivec2(int(c), 1), 0).r; }
uint tlog(int i) { return texelFetch(uTables, ivec2(i, 2), 0).r; }

// ---- sampler (SPEC.md §5.8) -------------------------------------------------------------------------------
int posmod(int i, int n) { return i >= 0 ? i - n * (i / n) : n - 1 - ((-(i + 1)) - n * ((-(i + 1)) / n)); }
int wrap_coord(int i, int n) {
  if (i >= 0 && i < n) return i;
  if (uWrap == 0) return posmod(i, n);
  if (uWrap == 1) return i < 0 ? 0 : n - 1;
  int m = posmod(i, 2 * n);
  return m < n ? m : 2 * n - 1 - m;
}
bool gP16, gPromote;
uvec4 fetch(int i, int j, int d, ivec2 sz) {
  uvec4 c = texelFetch(uTex, ivec2(i, sz.y - 1 - j), d);
  if (uSrgbTex) return uvec4(tdec(c.r), tdec(c.g), tdec(c.b), c.a * 257u);
  return gPromote ? c * 257u : c;
}
uvec4 lerp8(uvec4 a, uvec4 b, uint w) { return (a * (256u - w) + b * w + 128u) >> 8u; }
float clamp30(float x) { return x < -1073741824.0 ? -1073741824.0 : (x > 1073741824.0 ? 1073741824.0 : x); }
int texel_fixed(float scaled) {
  float c = clamp30(scaled);
  return (uFilter == 0 ? int(floor(c)) : int(roundEven(c))) - 128;
}
uvec4 sample_level(float u, float v, int d) {
  ivec2 sz = max(uTexSize >> d, ivec2(1));  // level d is max(1, W >> d) x max(1, H >> d) (SPEC.md 5.11)
  float su = u * float(sz.x * 256);
  float sv = v * float(sz.y * 256);
  int S = texel_fixed(su);
  int T = texel_fixed(sv);
  if (uFilter == 0) return fetch(wrap_coord((S + 128) >> 8, sz.x), wrap_coord((T + 128) >> 8, sz.y), d, sz);
  int x0 = S >> 8, y0 = T >> 8;  // arithmetic shift = floor division by 256
  uint fx = uint(S & 255), fy = uint(T & 255);
  int i0 = wrap_coord(x0, sz.x), i1 = wrap_coord(x0 + 1, sz.x);
  int j0 = wrap_coord(y0, sz.y), j1 = wrap_coord(y0 + 1, sz.y);
  return lerp8(lerp8(fetch(i0, j0, d, sz), fetch(i1, j0, d, sz), fx), lerp8(fetch(i0, j1, d, sz), fetch(i1, j1, d, sz), fx), fy);
}
// floor(128*log2(x)) (SPEC.md 5.11): the exponent and the count of thresholds t_i (increasing) <= M.
int log2_128(float x) {
  if (!(x > 0.0)) return -32768;
  uint b = floatBitsToUint(x);
  int E = int((b >> 23) & 255u);
  if (E == 255) return 16384;
  uint M = b & 0x7FFFFFu;
  int e;
  if (E == 0) { int p = msb(M); M <<= uint(23 - p); e = -126 - (23 - p); }
  else { M |= 0x800000u; e = E - 127; }
  int lo = 0, hi = 127;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (M >= tlog(mid)) lo = mid; else hi = mid - 1;
  }
  return 128 * e + lo;
}
uvec4 sample_uv(float u, float v, float r) {
  if (uMip == 0) return sample_level(u, v, 0);
  vec4 gx = uintBitsToFloat(P(13)), gy = uintBitsToFloat(P(14));
  float u0 = A(0), u1 = A(5), u2 = A(10);
  float v0 = A(1), v1 = A(6), v2 = A(11);
  float dux = ((B(gx.x * (u0 - u)) + B(gx.y * (u1 - u))) + B(gx.z * (u2 - u))) * r;
  float dvx = ((B(gx.x * (v0 - v)) + B(gx.y * (v1 - v))) + B(gx.z * (v2 - v))) * r;
  float duy = ((B(gy.x * (u0 - u)) + B(gy.y * (u1 - u))) + B(gy.z * (u2 - u))) * r;
  float dvy = ((B(gy.x * (v0 - v)) + B(gy.y * (v1 - v))) + B(gy.z * (v2 - v))) * r;
  float sx = dux * float(uTexSize.x), tx = dvx * float(uTexSize.y);
  float sy = duy * float(uTexSize.x), ty = dvy * float(uTexSize.y);
  float rx = B(sx * sx) + B(tx * tx), ry = B(sy * sy) + B(ty * ty);
  float rho2 = rx > ry ? rx : ry;
  int lam = log2_128(rho2) + uLod.x;
  lam = lam < uLod.y ? uLod.y : (lam > uLod.z ? uLod.z : lam);
  if (lam <= 0) return sample_level(u, v, 0);
  if (uMip == 1) return sample_level(u, v, min((lam + 127) >> 8, uLevels));
  int d1 = lam >> 8;
  if (d1 >= uLevels) return sample_level(u, v, uLevels);
  return lerp8(sample_level(u, v, d1), sample_level(u, v, d1 + 1), uint(lam & 255));
}
uint sat_round(float x, float m) {  // x is B()-protected by the caller: x + 0.5 is not fused
  float y = x + 0.5;
  if (!(y >= 0.0)) return 0u;
  if (y >= m) return uint(m);
  return uint(y);
}
uint encode_srgb(uint x) {
  uint lo = 0u, hi = 255u;
  while (lo < hi) {
    uint mid = (lo + hi + 1u) / 2u;
    if (x >= tenc(mid)) lo = mid; else hi = mid - 1u;
  }
  return lo;
}

void main() {
  ivec2 pix = ivec2(gl_FragCoord.xy);
  ivec4 bb = ivec4(P(4));  // 0 <= box < 16384
  if (pix.x < bb.x || pix.x > bb.z || pix.y < bb.y || pix.y > bb.w) discard;
  uint cx = uint(pix.x * 256 + 128), cy = uint(pix.y * 256 + 128);
  uvec4 bias = P(3);
  uint ehi[3];
  uint elo[3];
  for (int k = 0; k < 3; ++k) {
    uvec4 e = P(k);  // dx, dy, Xa, Ya as two's complement patterns
    uint h1, h2, l1, l2;
    mul64(e.x, cy - e.w, h1, l1);
    mul64(e.y, cx - e.z, h2, l2);
    sub64(h1, l1, h2, l2, ehi[k], elo[k]);
    bool neg = (ehi[k] & 0x80000000u) != 0u;
    bool zero = ehi[k] == 0u && elo[k] == 0u;
    if (neg || (zero && bias[k] != 0u)) discard;
  }
  for (int t = 0; t < 4; ++t) {
    vec4 a4 = uintBitsToFloat(P(9 + t));
    gA[4 * t] = a4.x;
    gA[4 * t + 1] = a4.y;
    gA[4 * t + 2] = a4.z;
    gA[4 * t + 3] = a4.w;
  }
  float f0 = u64_to_float(ehi[0], elo[0]);
  float f1 = u64_to_float(ehi[1], elo[1]);
  float f2 = u64_to_float(ehi[2], elo[2]);
  vec4 zc = uintBitsToFloat(P(7));
  float z = (B(f0 * zc.x) + B(f1 * zc.y)) + B(f2 * zc.z);
  z = z < 0.0 ? 0.0 : (z > 1.0 ? 1.0 : z);
  gP16 = uSrgbTex || uSrgbTarget;
  gPromote = gP16 && !uSrgbTex;
  uint up = gP16 ? 257u : 1u, M = gP16 ? 65535u : 255u;
  float Mf = gP16 ? 65535.0 : 255.0;
  uvec4 c;
  if (uShade == 2) {
    c = uFlat * up;
  } else {
    vec4 q = uintBitsToFloat(P(8));
    float w0 = B(f0 * q.x), w1 = B(f1 * q.y), w2 = B(f2 * q.z);
    float r = rcp_rn((w0 + w1) + w2);
    float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
    float at[5];
    for (int j = 0; j < 5; ++j)
      at[j] = (B(l0 * A(j)) + B(l1 * A(5 + j))) + B(l2 * A(10 + j));
    float c0 = B(at[2] * Mf), c1 = B(at[3] * Mf), c2 = B(at[4] * Mf);
    if (uShade == 1) {
      c = uvec4(sat_round(c0, Mf), sat_round(c1, Mf), sat_round(c2, Mf), M);
    } else {
      c = uShade == 4 ? uFlat * up : sample_uv(at[0], at[1], r);
      if (uShade >= 3) {
        float len2 = (B(at[2] * at[2]) + B(at[3] * at[3])) + B(at[4] * at[4]);
        float factor = uAmbient;
        if (len2 > 0.0) {
          float d = (B(at[2] * uLight.x) + B(at[3] * uLight.y)) + B(at[4] * uLight.z);
          float nl = div_rn(d, sqrt_rn(len2));
          float dn = B(uDiffuse * (nl > 0.0 ? nl : 0.0));
          factor = uAmbient + dn;
        }
        float r0 = B(float(c.r) * factor), r1 = B(float(c.g) * factor), r2 = B(float(c.b) * factor);
        c.rgb = uvec3(sat_round(r0, Mf), sat_round(r1, Mf), sat_round(r2, Mf));
      }
    }
  }
  if (uWire) {
    uvec4 w01 = P(5), w2 = P(6);
    uvec2 t[3];
    t[0] = w01.xy;
    t[1] = w01.zw;
    t[2] = w2.xy;
    for (int k = 0; k < 3; ++k)
      if (lt64(ehi[k], elo[k], t[k].x, t[k].y)) c = uWireColor * up;
  }
  if (uBlend) {
    // SPEC.md 5.13: (s*a + d*(M - a) + (M - 1)/2) / M per channel, d the target's value in the working precision.
    uvec4 dst = texelFetch(uDst, pix, 0);
    uvec4 d = uSrgbTarget ? uvec4(tdec(dst.r), tdec(dst.g), tdec(dst.b), dst.a * 257u) : dst * up;
    uint a = c.a;
    c = (c * a + d * (M - a) + (M - 1u) / 2u) / M;
  } else {
    c.a = M;
  }
  if (gP16) {
    uvec4 o = (c + 128u) / 257u;
    if (uSrgbTarget) o.rgb = uvec3(encode_srgb(c.r), encode_srgb(c.g), encode_srgb(c.b));
    c = o;
  }
  oColor = c;
  oDepth = uvec4(floatBitsToUint(z), 0u, 0u, 0u);
  gl_FragDepth = z;
}
`;

// Self-test: one fragment per item. uItems (RGBA32UI) holds (a, b) in .xy; the output is
// (float(int64(a << 32 | b)), rcp_rn(a), div_rn(a, b), sqrt_rn(a)) as bits.
export const selfTestVertex = head + `
void main() {
  int k = gl_VertexID;
  gl_Position = vec4(k == 1 ? 3.0 : -1.0, k == 2 ? 3.0 : -1.0, 0.0, 1.0);
}
`;
export const selfTestFragment = head + `
uniform usampler2D uItems;
layout(location = 0) out uvec4 oResult;
` + exactArith + `
void main() {
  uvec2 v = texelFetch(uItems, ivec2(gl_FragCoord.xy), 0).xy;
  float a = uintBitsToFloat(v.x), b = uintBitsToFloat(v.y);
  oResult = uvec4(floatBitsToUint(u64_to_float(v.x, v.y)), floatBitsToUint(rcp_rn(a)),
                  floatBitsToUint(div_rn(a, b)), floatBitsToUint(sqrt_rn(a)));
}
`;

// ---- native mode: the ordinary pipeline (attributes as corner_attrs gives them) -------------------------
export const nativeVertex = head + `
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec2 aUV;
layout(location = 2) in vec3 aAttr;
uniform mat4 uMVP;
out vec2 vUV;
out vec3 vAttr;
void main() {
  gl_Position = uMVP * vec4(aPos, 1.0);
  vUV = aUV;
  vAttr = aAttr;
}
`;

export const nativeFragment = head + `
in vec2 vUV;
in vec3 vAttr;
layout(location = 0) out vec4 oColor;
layout(location = 1) out uvec4 oDepth;  // R32UI: gl_FragCoord.z's bits (reported, never judged: SPEC.md 7.7)
uniform int uShade;    // 0 texture, 1 vertex colour, 2 flat, 3 lambert on texture, 4 lambert on flat
uniform vec4 uFlat;
uniform sampler2D uTex;  // uploaded bottom row first, so t = OBJ v
uniform float uBias;     // LOD bias (GLSL ES has no TEXTURE_LOD_BIAS; the texture() bias adds the same way)
uniform vec3 uLight;
uniform float uAmbient, uDiffuse;
uniform bool uBlend;
void main() {
  vec3 c;
  float alpha = 1.0;
  if (uShade == 0 || uShade == 3) { vec4 t = texture(uTex, vUV, uBias); c = t.rgb; alpha = t.a; }
  else if (uShade == 1) c = vAttr;
  else { c = uFlat.rgb; alpha = uFlat.a; }
  if (uShade >= 3) {
    float len2 = dot(vAttr, vAttr);
    float f = uAmbient;
    if (len2 > 0.0) f = uAmbient + uDiffuse * max(dot(vAttr, uLight) / sqrt(len2), 0.0);
    c *= f;
  }
  oColor = vec4(c, uBlend ? alpha : 1.0);
  oDepth = uvec4(floatBitsToUint(gl_FragCoord.z), 0u, 0u, 0u);
}
`;
