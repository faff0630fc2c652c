// tools/gl/gl_shaders.hpp — GLSL 4.50 sources of the GL variant (SPEC.md §7). Private to tools/gl.
#pragma once

namespace facetex::gl::shaders {

// ---------------------------------------------------------------------------------------------------------
// exact mode. One "cover triangle" per set-up primitive: the vertex shader emits a triangle enclosing the
// primitive's inclusive pixel bounding box (plus a 1-pixel margin, so the float NDC conversion cannot lose a
// pixel); the fragment shader rejects pixels outside the box (so every pixel of the box is shaded exactly
// once, whatever the driver's own fill rule) and decides coverage itself with SPEC.md §5.5's integer edge
// functions. GL's primitive-order guarantee makes the depth test (GL_DEPTH_COMPONENT32F, the shader's
// gl_FragDepth) behave as the CPU's in-order loop.
// ---------------------------------------------------------------------------------------------------------

// std430 layout of one primitive; mirrors struct GpuPrim in gl_renderer.cpp (208 bytes).
#define FACETEX_GL_PRIM_STRUCT                                                                              \
    "struct Prim {\n"                                                                                        \
    "  ivec4 e[3];      // edge k: dx, dy, ax, ay (1/256 px), E_k = dx*(cy-ay) - dy*(cx-ax)\n"               \
    "  ivec4 bias_tri;  // x,y,z: 0 = top-left edge, -1 otherwise; w: mesh triangle\n"                       \
    "  ivec4 bbox;      // inclusive window pixel box x0, y0, x1, y1\n"                                      \
    "  ivec2 wire[3];   // wireframe threshold of edge k as int64 (hi, lo)\n"                                \
    "  ivec2 pad;\n"                                                                                         \
    "  vec4 zc;         // z_k / float(A)\n"                                                                 \
    "  vec4 q;          // 1 / w_k\n"                                                                        \
    "  float a[16];     // a[k*5 + j], attribute j of vertex k\n"                                            \
    "  vec4 gx;         // dW_k/dx = (float(-dy_k)*256)*q_k (LOD, SPEC.md 5.11)\n"                          \
    "  vec4 gy;         // dW_k/dy = (float(dx_k)*256)*q_k\n"                                               \
    "};\n"                                                                                                   \
    "layout(std430, binding = 0) readonly buffer Prims { Prim prims[]; };\n"

inline const char* kExactVertex =
    "#version 450 core\n" FACETEX_GL_PRIM_STRUCT
    "uniform vec2 uScale;  // 2/W, 2/H\n"
    "flat out int vPrim;\n"
    "void main() {\n"
    "  int p = gl_VertexID / 3, k = gl_VertexID - 3 * (gl_VertexID / 3);\n"
    "  ivec4 b = prims[p].bbox;\n"
    "  float x0 = float(b.x - 1), y0 = float(b.y - 1);\n"
    "  float w = float(b.z - b.x + 3), h = float(b.w - b.y + 3);\n"
    "  vec2 c = k == 0 ? vec2(x0, y0) : (k == 1 ? vec2(x0 + 2.0 * w, y0) : vec2(x0, y0 + 2.0 * h));\n"
    "  gl_Position = vec4(c * uScale - 1.0, 0.0, 1.0);\n"
    "  vPrim = p;\n"
    "}\n";

// The exact arithmetic helpers (no uniforms, no buffers): shared by the fragment shader and the self-test
// compute shader of facetex-gl --self-test.
inline const char* kExactArith = R"GLSL(
// ---- 64-bit signed integers as (int hi, uint lo) --------------------------------------------------------
void mul64(int a, int b, out int hi, out uint lo) {
  int l;
  imulExtended(a, b, hi, l);
  lo = uint(l);
}
void sub64(int ahi, uint alo, int bhi, uint blo, out int hi, out uint lo) {
  uint borrow;
  lo = usubBorrow(alo, blo, borrow);
  hi = ahi - bhi - int(borrow);
}
bool lt64(int ahi, uint alo, int bhi, uint blo) { return ahi < bhi || (ahi == bhi && alo < blo); }

// Exact binary32 of a 64-bit value n >= 0, rounded to nearest, ties to even (C++ static_cast<float>(int64)).
float u64_to_float(uint hi, uint lo) {
  if (hi == 0u && lo < 16777216u) return float(lo);
  int p = hi != 0u ? 32 + findMSB(hi) : findMSB(lo);  // leading bit, 24..62
  int s = p - 23;                                      // bits dropped, 1..39
  uint m;
  bool gt, eq;
  if (s < 32) {
    m = (lo >> uint(s)) | (hi << uint(32 - s));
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

// Correctly rounded 1/x for a positive normal x with 1/x normal (IEEE division; GLSL's '/' is only 2.5 ulp).
// x = mx·2^(E−150) with mx the 24-bit significand: 1/x = (2^47/mx)·2^(103−E); the quotient is found by
// 24 steps of binary long division and rounded to nearest (a tie would need mx | 2^48, i.e. mx = 2^23).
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

// Correctly rounded a / b for normal a (or 0) and positive normal b with a normal quotient. The 24-bit
// quotient of the significands comes from binary long division (23 or 24 steps after the first compare),
// rounded on the remainder (a quotient of two 24-bit significands is never exactly halfway).
float div_rn(float a, float b) {
  if (a == 0.0) return a;
  uint ab = floatBitsToUint(a), bb = floatBitsToUint(b);
  int Ea = int((ab >> 23) & 255u), Eb = int((bb >> 23) & 255u);
  uint ma = (ab & 0x7FFFFFu) | 0x800000u, mb = (bb & 0x7FFFFFu) | 0x800000u;
  bool ge = ma >= mb;
  uint q = 0u, rem = ma;
  if (ge) { rem -= mb; q = 1u; }
  int n = ge ? 23 : 24;
  for (int i = 0; i < n; ++i) {
    rem <<= 1;
    q <<= 1;
    if (rem >= mb) { rem -= mb; q |= 1u; }
  }
  if (2u * rem > mb) q += 1u;
  int be = Ea - Eb + (ge ? 127 : 126);
  if (q == 0x1000000u) { q = 0x800000u; be += 1; }
  return uintBitsToFloat((ab & 0x80000000u) | (uint(be) << 23) | (q & 0x7FFFFFu));
}

// Correctly rounded sqrt(x) for positive normal x: x = N·2^(2h) with N = m·2^23 or m·2^24 in [2^46, 2^48)
// (m the significand, the choice making the exponent even); s = isqrt(N) in [2^23, 2^24) from GLSL's sqrt
// (a few units off at most) corrected by exact 48-bit comparisons of s², then rounded up when N > s² + s
// (sqrt is never exactly halfway).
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
    umulExtended(s, s, hi, lo);
    if (gt48(hi, lo, nhi, nlo)) s -= 1u;
  }
  for (int i = 0; i < 8; ++i) {
    umulExtended(s + 1u, s + 1u, hi, lo);
    if (!gt48(hi, lo, nhi, nlo)) s += 1u;
  }
  umulExtended(s, s, hi, lo);
  uint carry;
  lo = uaddCarry(lo, s, carry);
  hi += carry;
  if (gt48(nhi, nlo, hi, lo)) s += 1u;
  if (s == 0x1000000u) { s = 0x800000u; h += 1; }
  return uintBitsToFloat((uint(h + 150) << 23) | (s & 0x7FFFFFu));
}

)GLSL";

// The exact fragment shader = "#version 450 core" + FACETEX_GL_PRIM_STRUCT + kExactUniforms + kExactArith +
// kExactFragmentMain (passed to glShaderSource as separate strings).
inline const char* kExactUniforms = R"GLSL(
flat in int vPrim;
layout(location = 0) out uvec4 oColor;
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
// SPEC.md 5.11-5.13
uniform int uMip;        // 0 none, 1 nearest, 2 linear
uniform int uLevels;     // q = the last mip level
uniform ivec3 uLod;      // bias, min, max in 1/256 level
uniform bool uSrgbTex, uSrgbTarget, uBlend;
uniform usampler2D uDst; // the colour target itself (blending; one draw per primitive, glTextureBarrier between)
layout(std430, binding = 1) readonly buffer Tables { uint tdec[256]; uint tenc[256]; uint tlog[128]; };

)GLSL";

inline const char* kExactFragmentMain = R"GLSL(
// ---- sampler (SPEC.md §5.8) -------------------------------------------------------------------------------
int posmod(int i, int n) { return i >= 0 ? i - n * (i / n) : n - 1 - ((-(i + 1)) - n * ((-(i + 1)) / n)); }
int wrap_coord(int i, int n) {
  if (i >= 0 && i < n) return i;
  if (uWrap == 0) return posmod(i, n);
  if (uWrap == 1) return i < 0 ? 0 : n - 1;
  int m = posmod(i, 2 * n);
  return m < n ? m : 2 * n - 1 - m;
}
// The texel (i, j) of level d (j counted from the bottom) in the working precision: 8-bit, or 16-bit with
// RGB decoded from sRGB (uSrgbTex) or ·257 (a linear texture on a 16-bit draw).
bool gP16, gPromote;
uvec4 fetch(int i, int j, int d, ivec2 sz) {
  uvec4 c = texelFetch(uTex, ivec2(i, sz.y - 1 - j), d);
  if (uSrgbTex) return uvec4(tdec[c.r], tdec[c.g], tdec[c.b], c.a * 257u);
  return gPromote ? c * 257u : c;
}
uvec4 lerp8(uvec4 a, uvec4 b, uint w) { return (a * (256u - w) + b * w + 128u) >> 8u; }
float clamp30(float x) { return x < -1073741824.0 ? -1073741824.0 : (x > 1073741824.0 ? 1073741824.0 : x); }
int texel_fixed(float scaled) {
  float c = clamp30(scaled);
  return (uFilter == 0 ? int(floor(c)) : int(roundEven(c))) - 128;
}
uvec4 sample_level(float u, float v, int d) {
  // Level d is max(1, W >> d) × max(1, H >> d) (SPEC.md 5.11). Not textureSize(uTex, d): llvmpipe answers a
  // size query for the first lane's level only, and d varies between the pixels of one invocation group.
  ivec2 sz = max(uTexSize >> d, ivec2(1));
  precise float su = u * float(sz.x * 256);
  precise float sv = v * float(sz.y * 256);
  int S = texel_fixed(su);
  int T = texel_fixed(sv);
  if (uFilter == 0) return fetch(wrap_coord((S + 128) >> 8, sz.x), wrap_coord((T + 128) >> 8, sz.y), d, sz);
  int x0 = S >> 8, y0 = T >> 8;  // arithmetic shift = floor division by 256
  uint fx = uint(S & 255), fy = uint(T & 255);
  int i0 = wrap_coord(x0, sz.x), i1 = wrap_coord(x0 + 1, sz.x);
  int j0 = wrap_coord(y0, sz.y), j1 = wrap_coord(y0 + 1, sz.y);
  return lerp8(lerp8(fetch(i0, j0, d, sz), fetch(i1, j0, d, sz), fx), lerp8(fetch(i0, j1, d, sz), fetch(i1, j1, d, sz), fx), fy);
}
// floor(128*log2(x)) (SPEC.md 5.11): exponent and the count of table thresholds below the significand.
int log2_128(float x) {
  if (!(x > 0.0)) return -32768;
  uint b = floatBitsToUint(x);
  int E = int((b >> 23) & 255u);
  if (E == 255) return 16384;
  uint M = b & 0x7FFFFFu;
  int e;
  if (E == 0) { int p = findMSB(M); M <<= uint(23 - p); e = -126 - (23 - p); }
  else { M |= 0x800000u; e = E - 127; }
  int k = 0;
  for (int i = 1; i < 128; ++i) if (M >= tlog[i]) k = i;
  return 128 * e + k;
}
uvec4 sample_uv(float u, float v, float r) {
  if (uMip == 0) return sample_level(u, v, 0);
  vec4 gx = prims[vPrim].gx, gy = prims[vPrim].gy;
  float u0 = prims[vPrim].a[0], u1 = prims[vPrim].a[5], u2 = prims[vPrim].a[10];
  float v0 = prims[vPrim].a[1], v1 = prims[vPrim].a[6], v2 = prims[vPrim].a[11];
  precise float dux = (((gx.x * (u0 - u)) + (gx.y * (u1 - u))) + (gx.z * (u2 - u))) * r;
  precise float dvx = (((gx.x * (v0 - v)) + (gx.y * (v1 - v))) + (gx.z * (v2 - v))) * r;
  precise float duy = (((gy.x * (u0 - u)) + (gy.y * (u1 - u))) + (gy.z * (u2 - u))) * r;
  precise float dvy = (((gy.x * (v0 - v)) + (gy.y * (v1 - v))) + (gy.z * (v2 - v))) * r;
  precise float sx = dux * float(uTexSize.x), tx = dvx * float(uTexSize.y);
  precise float sy = duy * float(uTexSize.x), ty = dvy * float(uTexSize.y);
  precise float rx = (sx * sx) + (tx * tx), ry = (sy * sy) + (ty * ty);
  float rho2 = rx > ry ? rx : ry;
  int lam = log2_128(rho2) + uLod.x;
  lam = lam < uLod.y ? uLod.y : (lam > uLod.z ? uLod.z : lam);
  if (lam <= 0) return sample_level(u, v, 0);
  if (uMip == 1) return sample_level(u, v, min((lam + 127) >> 8, uLevels));
  int d1 = lam >> 8;
  if (d1 >= uLevels) return sample_level(u, v, uLevels);
  return lerp8(sample_level(u, v, d1), sample_level(u, v, d1 + 1), uint(lam & 255));
}
uint sat_round(float x, float m) {
  precise float y = x + 0.5;
  if (!(y >= 0.0)) return 0u;
  if (y >= m) return uint(m);
  return uint(y);
}
uint encode_srgb(uint x) {
  uint lo = 0u, hi = 255u;
  while (lo < hi) {
    uint mid = (lo + hi + 1u) / 2u;
    if (x >= tenc[mid]) lo = mid; else hi = mid - 1u;
  }
  return lo;
}
uint sat8_round(float x) {
  precise float y = x + 0.5;
  if (!(y >= 0.0)) return 0u;
  if (y >= 255.0) return 255u;
  return uint(y);
}

void main() {
  ivec2 pix = ivec2(gl_FragCoord.xy);
  ivec4 bb = prims[vPrim].bbox;
  if (pix.x < bb.x || pix.x > bb.z || pix.y < bb.y || pix.y > bb.w) discard;
  int cx = pix.x * 256 + 128, cy = pix.y * 256 + 128;
  int ehi[3];
  uint elo[3];
  for (int k = 0; k < 3; ++k) {
    ivec4 e = prims[vPrim].e[k];
    int h1, h2;
    uint l1, l2;
    mul64(e.x, cy - e.w, h1, l1);
    mul64(e.y, cx - e.z, h2, l2);
    sub64(h1, l1, h2, l2, ehi[k], elo[k]);
    bool pos = ehi[k] > 0 || (ehi[k] == 0 && elo[k] != 0u);
    bool zero = ehi[k] == 0 && elo[k] == 0u;
    if (!(pos || (zero && prims[vPrim].bias_tri[k] == 0))) discard;
  }
  precise float f0 = u64_to_float(uint(ehi[0]), elo[0]);
  precise float f1 = u64_to_float(uint(ehi[1]), elo[1]);
  precise float f2 = u64_to_float(uint(ehi[2]), elo[2]);
  vec4 zc = prims[vPrim].zc;
  precise float z = ((f0 * zc.x) + (f1 * zc.y)) + (f2 * zc.z);
  z = z < 0.0 ? 0.0 : (z > 1.0 ? 1.0 : z);
  gP16 = uSrgbTex || uSrgbTarget;
  gPromote = gP16 && !uSrgbTex;
  uint up = gP16 ? 257u : 1u, M = gP16 ? 65535u : 255u;
  float Mf = gP16 ? 65535.0 : 255.0;
  uvec4 c;
  if (uShade == 2) {
    c = uFlat * up;
  } else {
    vec4 q = prims[vPrim].q;
    precise float w0 = f0 * q.x, w1 = f1 * q.y, w2 = f2 * q.z;
    precise float r = rcp_rn((w0 + w1) + w2);
    precise float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
    precise float at[5];
    for (int j = 0; j < 5; ++j)
      at[j] = ((l0 * prims[vPrim].a[j]) + (l1 * prims[vPrim].a[5 + j])) + (l2 * prims[vPrim].a[10 + j]);
    precise float c0 = at[2] * Mf, c1 = at[3] * Mf, c2 = at[4] * Mf;
    if (uShade == 1) {
      c = uvec4(sat_round(c0, Mf), sat_round(c1, Mf), sat_round(c2, Mf), M);
    } else {
      c = uShade == 4 ? uFlat * up : sample_uv(at[0], at[1], r);
      if (uShade >= 3) {
        precise float len2 = ((at[2] * at[2]) + (at[3] * at[3])) + (at[4] * at[4]);
        precise float factor = uAmbient;
        if (len2 > 0.0) {
          precise float d = ((at[2] * uLight.x) + (at[3] * uLight.y)) + (at[4] * uLight.z);
          precise float nl = div_rn(d, sqrt_rn(len2));
          precise float dn = uDiffuse * (nl > 0.0 ? nl : 0.0);
          factor = uAmbient + dn;
        }
        precise float r0 = float(c.r) * factor, r1 = float(c.g) * factor, r2 = float(c.b) * factor;
        c.rgb = uvec3(sat_round(r0, Mf), sat_round(r1, Mf), sat_round(r2, Mf));
      }
    }
  }
  if (uWire) {
    for (int k = 0; k < 3; ++k) {
      ivec2 t = prims[vPrim].wire[k];
      if (lt64(ehi[k], elo[k], t.x, uint(t.y))) c = uWireColor * up;
    }
  }
  if (uBlend) {
    // SPEC.md 5.13: (s*a + d*(M - a) + (M - 1)/2) / M per channel, d the target's value in the working precision.
    uvec4 dst = texelFetch(uDst, pix, 0);
    uvec4 d = uSrgbTarget ? uvec4(tdec[dst.r], tdec[dst.g], tdec[dst.b], dst.a * 257u) : dst * up;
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
  gl_FragDepth = z;
}
)GLSL";

inline const char* kVersionAndPrims = "#version 450 core\n" FACETEX_GL_PRIM_STRUCT;

// Self-test: item i of In holds (a, b) bit patterns; Out[i] = (float(int64(a << 32 | b)), rcp_rn(a),
// div_rn(a, b), sqrt_rn(a)) as bits.
inline const char* kSelfTestHead = R"GLSL(#version 450 core
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer In { uvec2 items[]; };
layout(std430, binding = 2) writeonly buffer Out { uvec4 results[]; };
uniform uint uCount;
)GLSL";

inline const char* kSelfTestMain = R"GLSL(
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= uCount) return;
  uvec2 v = items[i];
  float a = uintBitsToFloat(v.x), b = uintBitsToFloat(v.y);
  results[i] = uvec4(floatBitsToUint(u64_to_float(v.x, v.y)), floatBitsToUint(rcp_rn(a)),
                     floatBitsToUint(div_rn(a, b)), floatBitsToUint(sqrt_rn(a)));
}
)GLSL";

// ---------------------------------------------------------------------------------------------------------
// native mode: the ordinary pipeline. Attributes as corner_attrs() gives them (uv, colour or normal).
// ---------------------------------------------------------------------------------------------------------
inline const char* kNativeVertex = R"GLSL(#version 450 core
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
)GLSL";

inline const char* kNativeFragment = R"GLSL(#version 450 core
in vec2 vUV;
in vec3 vAttr;
layout(location = 0) out vec4 oColor;
uniform int uShade;    // 0 texture, 1 vertex colour, 2 flat, 3 lambert on texture, 4 lambert on flat
uniform vec4 uFlat;
uniform sampler2D uTex;  // uploaded bottom row first, so t = OBJ v
uniform vec3 uLight;
uniform float uAmbient, uDiffuse;
uniform bool uBlend;
void main() {
  vec3 c;
  float alpha = 1.0;
  if (uShade == 0 || uShade == 3) { vec4 t = texture(uTex, vUV); c = t.rgb; alpha = t.a; }
  else if (uShade == 1) c = vAttr;
  else { c = uFlat.rgb; alpha = uFlat.a; }
  if (uShade >= 3) {
    float len2 = dot(vAttr, vAttr);
    float f = uAmbient;
    if (len2 > 0.0) f = uAmbient + uDiffuse * max(dot(vAttr, uLight) / sqrt(len2), 0.0);
    c *= f;
  }
  oColor = vec4(c, uBlend ? alpha : 1.0);
}
)GLSL";

}  // namespace facetex::gl::shaders
