// The GL variant (see gl_renderer.hpp and SPEC.md §7).
#include "gl_renderer.hpp"

#include "gl_shaders.hpp"
#include "raster_setup.hpp"

#define EGL_EGLEXT_PROTOTYPES
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <cstring>
#include <ctime>

namespace facetex::gl {

using namespace facetex::raster_detail;

struct Context::Impl {
    EGLDisplay dpy = EGL_NO_DISPLAY;
    EGLContext ctx = EGL_NO_CONTEXT;
    EGLSurface surf = EGL_NO_SURFACE;
    GLuint exact_prog = 0, native_prog = 0, vao = 0;
};

namespace {

std::string egl_error(const std::string& what) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(eglGetError()));
    return what + " failed (EGL error " + buf + ")";
}

bool has_ext(const char* list, const char* name) {
    if (!list) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

Result<GLuint> compile(GLenum type, std::vector<const char*> src, const char* name) {
    const GLuint s = glCreateShader(type);
    glShaderSource(s, static_cast<GLsizei>(src.size()), src.data(), nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = {0};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        return Error("gl", std::string(name) + " shader does not compile: " + log);
    }
    return s;
}

// Links the given shader stages (each a list of source strings) into a program.
Result<GLuint> link(std::vector<std::pair<GLenum, std::vector<const char*>>> stages, const char* name) {
    std::vector<GLuint> sh;
    for (auto& st : stages) {
        auto s = compile(st.first, st.second, name);
        if (!s) {
            for (GLuint x : sh) glDeleteShader(x);
            return s.error();
        }
        sh.push_back(*s);
    }
    const GLuint p = glCreateProgram();
    for (GLuint x : sh) glAttachShader(p, x);
    glLinkProgram(p);
    for (GLuint x : sh) glDeleteShader(x);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096] = {0};
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        glDeleteProgram(p);
        return Error("gl", std::string(name) + " program does not link: " + log);
    }
    return p;
}

// One set-up primitive for the exact fragment shader; std430 layout of `struct Prim` in gl_shaders.hpp.
struct GpuPrim {
    std::int32_t e[3][4];
    std::int32_t bias_tri[4];
    std::int32_t bbox[4];
    std::int32_t wire[3][2];
    std::int32_t pad[2];
    float zc[4];
    float q[4];
    float a[16];
    float gx[4];
    float gy[4];
};
static_assert(sizeof(GpuPrim) == 240, "GpuPrim must match the std430 layout of the shader's Prim");
static_assert(offsetof(GpuPrim, zc) == 112 && offsetof(GpuPrim, a) == 144 && offsetof(GpuPrim, gx) == 208,
              "std430 offsets");

void fill_gpu_prim(const Prim& p, const FragConsts& fc, GpuPrim& g) {
    std::memset(&g, 0, sizeof g);
    for (int k = 0; k < 3; ++k) {
        g.e[k][0] = fc.edge[k].dx;
        g.e[k][1] = fc.edge[k].dy;
        g.e[k][2] = fc.edge[k].ax;
        g.e[k][3] = fc.edge[k].ay;
        g.bias_tri[k] = static_cast<std::int32_t>(fc.edge[k].bias);
        const std::uint64_t t = static_cast<std::uint64_t>(fc.wire_thr[k]);
        g.wire[k][0] = static_cast<std::int32_t>(static_cast<std::uint32_t>(t >> 32));
        g.wire[k][1] = static_cast<std::int32_t>(static_cast<std::uint32_t>(t));
        g.zc[k] = fc.zc[k];
        g.q[k] = fc.q[k];
        for (int j = 0; j < kAttrs; ++j) g.a[k * kAttrs + j] = fc.a[k][j];
        g.gx[k] = fc.gx[k];
        g.gy[k] = fc.gy[k];
    }
    g.bias_tri[3] = static_cast<std::int32_t>(fc.tri);
    g.bbox[0] = p.bx0;
    g.bbox[1] = p.by0;
    g.bbox[2] = p.bx1;
    g.bbox[3] = p.by1;
}

// The vertex stage, clipping and set-up of SPEC.md §5.1–5.5 with the library's own code (the fast path's
// raster_setup.hpp / raster_setup.cpp, as render() does), collecting every primitive that reaches the fragment
// stage, in submission order.
std::vector<GpuPrim> setup_on_cpu(const Mesh& mesh, const DrawState& ds) {
    std::vector<GpuPrim> out;
    out.reserve(mesh.triangles.size());
    auto emit = [&](const Prim& p, const float* attrs) {
        FragConsts fc{};  // gx, gy stay 0 unless mipmapping (make_frag_consts sets them only then)
        make_frag_consts(ds, p, attrs, fc);
        out.emplace_back();
        fill_gpu_prim(p, fc, out.back());
    };
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const Triangle& t = mesh.triangles[i];
        ClipVert cv[3];
        std::uint32_t o[3];
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = mesh.positions[t.p[k]];
            const glm::vec4 cl = mat_mul_vec(ds.mvp, glm::vec4(p.x, p.y, p.z, 1.0f));
            cv[k].c[0] = cl.x;
            cv[k].c[1] = cl.y;
            cv[k].c[2] = cl.z;
            cv[k].c[3] = cl.w;
            corner_attrs(mesh, t, k, ds, cv[k].a);
            o[k] = outcode(cv[k].c);
        }
        if ((o[0] | o[1] | o[2]) & kBad) continue;
        if (o[0] & o[1] & o[2] & kRejectMask) continue;
        (void)clip_and_emit(ds, cv, (o[0] | o[1] | o[2]) & kClipMask, static_cast<std::uint32_t>(i), emit);
    }
    return out;
}

struct Target {
    GLuint fbo = 0, color = 0, depth = 0;
    GLuint color_tex = 0;  // exact mode: the RGBA8UI colour attachment is a texture (blending reads it)
    int w = 0, h = 0;
    ~Target() {
        if (fbo) glDeleteFramebuffers(1, &fbo);
        if (color) glDeleteRenderbuffers(1, &color);
        if (color_tex) glDeleteTextures(1, &color_tex);
        if (depth) glDeleteRenderbuffers(1, &depth);
    }
};

Status make_target(Target& t, int w, int h, bool integer, bool srgb = false) {
    t.w = w;
    t.h = h;
    glGenFramebuffers(1, &t.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    if (integer) {
        glGenTextures(1, &t.color_tex);
        glBindTexture(GL_TEXTURE_2D, t.color_tex);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8UI, w, h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color_tex, 0);
    } else {
        glGenRenderbuffers(1, &t.color);
        glBindRenderbuffer(GL_RENDERBUFFER, t.color);
        glRenderbufferStorage(GL_RENDERBUFFER, srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
    }
    glGenRenderbuffers(1, &t.depth);
    glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return Error("gl", "framebuffer " + std::to_string(w) + "x" + std::to_string(h) + " is incomplete");
    return Status::success();
}

struct Tex {
    GLuint id = 0;
    ~Tex() {
        if (id) glDeleteTextures(1, &id);
    }
};

// exact: RGBA8UI with texel row 0 = top image row (the shader flips), levels fetched with texelFetch. native:
// RGBA8 (SRGB8_ALPHA8 for an sRGB texture) uploaded bottom row first so that GL's t = OBJ v, with the sampler
// state of the port. Mip levels 1..q (the oracle's chain, SPEC.md §5.11) follow level 0 in both modes.
void upload_texture(Tex& t, const DrawState& ds, bool integer) {
    const Texture& tex = *ds.texture;
    const Sampler& s = ds.sampler;
    const GLsizei nlev = ds.levels.empty() ? 1 : static_cast<GLsizei>(ds.levels.size());
    glGenTextures(1, &t.id);
    glBindTexture(GL_TEXTURE_2D, t.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexStorage2D(GL_TEXTURE_2D, nlev, integer ? GL_RGBA8UI : (ds.srgb_texture ? GL_SRGB8_ALPHA8 : GL_RGBA8), tex.width,
                   tex.height);
    for (GLsizei d = 0; d < nlev; ++d) {
        const Texture& lv = d == 0 ? tex : *ds.levels[std::size_t(d)];
        std::vector<std::uint8_t> rows(std::size_t(lv.width) * std::size_t(lv.height) * 4);
        for (int j = 0; j < lv.height; ++j) {
            const int src = integer ? j : lv.height - 1 - j;
            for (int i = 0; i < lv.width; ++i) {
                const std::uint32_t c = lv.texels[std::size_t(src) * std::size_t(lv.width) + std::size_t(i)];
                std::uint8_t* o = &rows[(std::size_t(j) * std::size_t(lv.width) + std::size_t(i)) * 4];
                o[0] = static_cast<std::uint8_t>(c);
                o[1] = static_cast<std::uint8_t>(c >> 8);
                o[2] = static_cast<std::uint8_t>(c >> 16);
                o[3] = static_cast<std::uint8_t>(c >> 24);
            }
        }
        glTexSubImage2D(GL_TEXTURE_2D, d, 0, 0, lv.width, lv.height, integer ? GL_RGBA_INTEGER : GL_RGBA,
                        GL_UNSIGNED_BYTE, rows.data());
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, nlev - 1);
    if (integer) {
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, nlev > 1 ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    } else {
        const bool lin = s.filter == Filter::bilinear;
        GLint minf = lin ? GL_LINEAR : GL_NEAREST;
        if (ds.mip == MipFilter::nearest) minf = lin ? GL_LINEAR_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_NEAREST;
        if (ds.mip == MipFilter::linear) minf = lin ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_LINEAR;
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, minf);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, lin ? GL_LINEAR : GL_NEAREST);
        glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, s.lod_bias);
        glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MIN_LOD, s.min_lod);
        glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_LOD, s.max_lod);
    }
    const GLint w = s.wrap == Wrap::repeat ? GL_REPEAT : (s.wrap == Wrap::clamp ? GL_CLAMP_TO_EDGE : GL_MIRRORED_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, w);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, w);
}

void read_back(const Target& t, bool integer, GlImage& out) {
    const int W = t.w, H = t.h;
    std::vector<std::uint8_t> c(std::size_t(W) * std::size_t(H) * 4);
    std::vector<float> d(std::size_t(W) * std::size_t(H));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, t.fbo);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, W, H, integer ? GL_RGBA_INTEGER : GL_RGBA, GL_UNSIGNED_BYTE, c.data());
    glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, d.data());
    out.color = Image(W, H, 4);
    out.depth.assign(d.size(), 1.0f);
    const std::size_t row = std::size_t(W) * 4;
    for (int y = 0; y < H; ++y) {  // GL row y (bottom-up) → image row H − 1 − y
        std::memcpy(&out.color.data[std::size_t(H - 1 - y) * row], &c[std::size_t(y) * row], row);
        std::memcpy(&out.depth[std::size_t(H - 1 - y) * std::size_t(W)], &d[std::size_t(y) * std::size_t(W)],
                    std::size_t(W) * sizeof(float));
    }
}

void set_common_state(const RenderParams& p, const DrawState& ds, bool native_cull) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(ds.depth_func == DepthFunc::less ? GL_LESS : (ds.depth_func == DepthFunc::lequal ? GL_LEQUAL : GL_ALWAYS));
    glDepthMask(ds.depth_write ? GL_TRUE : GL_FALSE);
    if (native_cull && ds.blend == Blend::alpha) {  // native: fixed-function blending; exact: in the shader
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    } else {
        glDisable(GL_BLEND);
    }
    glDisable(GL_DITHER);
    glDisable(GL_MULTISAMPLE);
    if (native_cull && p.cull != Cull::none) {
        glEnable(GL_CULL_FACE);
        glFrontFace(GL_CCW);
        glCullFace(p.cull == Cull::back ? GL_BACK : GL_FRONT);
    } else {
        glDisable(GL_CULL_FACE);
    }
}

// Native-mode vertex data: positions and corner_attrs() per triangle corner (non-indexed, as OBJ corners
// index positions and texcoords separately).
struct NativeMesh {
    GLuint vbo = 0;
    GLsizei count = 0;
    ~NativeMesh() {
        if (vbo) glDeleteBuffers(1, &vbo);
    }
};

void upload_native(NativeMesh& nm, const Mesh& mesh, const DrawState& ds) {
    std::vector<float> v;
    v.reserve(mesh.triangles.size() * 3 * 8);
    for (const Triangle& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
            float a[kAttrs];
            corner_attrs(mesh, t, k, ds, a);
            const glm::vec3& p = mesh.positions[t.p[k]];
            const float vals[8] = {p.x, p.y, p.z, a[0], a[1], a[2], a[3], a[4]};
            v.insert(v.end(), vals, vals + 8);
        }
    }
    nm.count = static_cast<GLsizei>(mesh.triangles.size() * 3);
    glGenBuffers(1, &nm.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, nm.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
    const GLsizei stride = 8 * sizeof(float);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(5 * sizeof(float)));
}

void set_native_uniforms(GLuint prog, const RenderParams& p, const DrawState& ds) {
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "uMVP"), 1, GL_FALSE, &ds.mvp[0][0]);
    int shade = 0;
    switch (ds.shade) {
        case Shade::unlit: shade = ds.texture ? 0 : 2; break;
        case Shade::color: shade = 1; break;
        case Shade::flat: shade = 2; break;
        case Shade::lambert: shade = ds.texture ? 3 : 4; break;
    }
    glUniform1i(glGetUniformLocation(prog, "uShade"), shade);
    glUniform4f(glGetUniformLocation(prog, "uFlat"), float(p.flat_color.r) / 255.0f, float(p.flat_color.g) / 255.0f,
                float(p.flat_color.b) / 255.0f, float(p.flat_color.a) / 255.0f);
    glUniform1i(glGetUniformLocation(prog, "uBlend"), ds.blend == Blend::alpha ? 1 : 0);
    glUniform3f(glGetUniformLocation(prog, "uLight"), ds.lx, ds.ly, ds.lz);
    glUniform1f(glGetUniformLocation(prog, "uAmbient"), ds.ambient);
    glUniform1f(glGetUniformLocation(prog, "uDiffuse"), ds.diffuse);
    glUniform1i(glGetUniformLocation(prog, "uTex"), 0);
}

void set_viewport(const RenderParams& p, int W, int H) {
    Viewport vp = p.viewport;
    if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
    glViewport(vp.x, vp.y, vp.width, vp.height);
    glEnable(GL_SCISSOR_TEST);
    glScissor(vp.x, vp.y, vp.width, vp.height);
}

}  // namespace

Context::Context() : impl(new Impl) {}

Context::~Context() {
    if (impl->dpy != EGL_NO_DISPLAY) {
        if (impl->exact_prog) glDeleteProgram(impl->exact_prog);
        if (impl->native_prog) glDeleteProgram(impl->native_prog);
        if (impl->vao) glDeleteVertexArrays(1, &impl->vao);
        eglMakeCurrent(impl->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (impl->surf != EGL_NO_SURFACE) eglDestroySurface(impl->dpy, impl->surf);
        if (impl->ctx != EGL_NO_CONTEXT) eglDestroyContext(impl->dpy, impl->ctx);
        eglTerminate(impl->dpy);
    }
}

Result<std::unique_ptr<Context>> Context::create() {
    std::unique_ptr<Context> c(new Context);
    Impl& I = *c->impl;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (has_ext(client, "EGL_MESA_platform_surfaceless")) {
        auto get_platform_display =
            reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (get_platform_display) I.dpy = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (I.dpy == EGL_NO_DISPLAY) I.dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (I.dpy == EGL_NO_DISPLAY) return Error("egl", "no EGL display (neither surfaceless nor default)");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(I.dpy, &major, &minor)) {
        I.dpy = EGL_NO_DISPLAY;
        return Error("egl", egl_error("eglInitialize"));
    }
    if (!eglBindAPI(EGL_OPENGL_API)) return Error("egl", egl_error("eglBindAPI(EGL_OPENGL_API)"));
    const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint ncfg = 0;
    const bool have_cfg = eglChooseConfig(I.dpy, cfg_attr, &cfg, 1, &ncfg) && ncfg > 0;
    const char* dext = eglQueryString(I.dpy, EGL_EXTENSIONS);
    if (!have_cfg && !has_ext(dext, "EGL_KHR_no_config_context"))
        return Error("egl", "no EGL config with OpenGL and pbuffer support");
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    I.ctx = eglCreateContext(I.dpy, have_cfg ? cfg : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, ctx_attr);
    if (I.ctx == EGL_NO_CONTEXT) return Error("egl", egl_error("eglCreateContext(OpenGL 4.5 core)"));
    if (!has_ext(dext, "EGL_KHR_surfaceless_context")) {
        const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        I.surf = eglCreatePbufferSurface(I.dpy, cfg, pb);
        if (I.surf == EGL_NO_SURFACE) return Error("egl", egl_error("eglCreatePbufferSurface"));
    }
    if (!eglMakeCurrent(I.dpy, I.surf, I.surf, I.ctx)) return Error("egl", egl_error("eglMakeCurrent"));
    auto ex = link({{GL_VERTEX_SHADER, {shaders::kExactVertex}},
                    {GL_FRAGMENT_SHADER,
                     {shaders::kVersionAndPrims, shaders::kExactUniforms, shaders::kExactArith, shaders::kExactFragmentMain}}},
                   "exact");
    if (!ex) return ex.error();
    I.exact_prog = *ex;
    auto na = link({{GL_VERTEX_SHADER, {shaders::kNativeVertex}}, {GL_FRAGMENT_SHADER, {shaders::kNativeFragment}}}, "native");
    if (!na) return na.error();
    I.native_prog = *na;
    glGenVertexArrays(1, &I.vao);
    glBindVertexArray(I.vao);
    return c;
}

std::string Context::renderer() const { return reinterpret_cast<const char*>(glGetString(GL_RENDERER)); }
std::string Context::version() const { return reinterpret_cast<const char*>(glGetString(GL_VERSION)); }

namespace {

// The exact-mode tables buffer (binding 1): sRGB decode, encode thresholds, log2 thresholds (raster.hpp).
GLuint upload_tables() {
    std::vector<std::uint32_t> t;
    t.insert(t.end(), srgb_decode16_table(), srgb_decode16_table() + 256);
    t.insert(t.end(), srgb_encode16_thresholds(), srgb_encode16_thresholds() + 256);
    t.insert(t.end(), lod_log2_thresholds(), lod_log2_thresholds() + 128);
    GLuint b = 0;
    glGenBuffers(1, &b);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, b);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(t.size() * 4), t.data(), GL_STATIC_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, b);
    return b;
}

// One draw of the exact mode into the bound target.
void draw_exact(Context::Impl& I, const Mesh& mesh, const DrawState& ds, const Target& tgt) {
    // Primitives cover only pixels of the scissor (their boxes are clipped to it): no GL scissor needed.
    const std::vector<GpuPrim> prims = setup_on_cpu(mesh, ds);
    if (prims.empty()) return;
    GLuint ssbo = 0;
    glGenBuffers(1, &ssbo);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, ssbo);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(prims.size() * sizeof(GpuPrim)), prims.data(),
                 GL_STATIC_DRAW);
    const GLuint p = I.exact_prog;
    glUseProgram(p);
    glUniform2f(glGetUniformLocation(p, "uScale"), 2.0f / float(tgt.w), 2.0f / float(tgt.h));
    int shade = 0;
    switch (ds.shade) {
        case Shade::unlit: shade = ds.texture ? 0 : 2; break;
        case Shade::color: shade = 1; break;
        case Shade::flat: shade = 2; break;
        case Shade::lambert: shade = ds.texture ? 3 : 4; break;
    }
    glUniform3f(glGetUniformLocation(p, "uLight"), ds.lx, ds.ly, ds.lz);
    glUniform1f(glGetUniformLocation(p, "uAmbient"), ds.ambient);
    glUniform1f(glGetUniformLocation(p, "uDiffuse"), ds.diffuse);
    glUniform1i(glGetUniformLocation(p, "uShade"), shade);
    glUniform4ui(glGetUniformLocation(p, "uFlat"), ds.flat & 255u, (ds.flat >> 8) & 255u, (ds.flat >> 16) & 255u,
                 ds.flat_alpha);
    glUniform1i(glGetUniformLocation(p, "uFilter"), ds.sampler.filter == Filter::nearest ? 0 : 1);
    glUniform1i(glGetUniformLocation(p, "uWrap"),
                ds.sampler.wrap == Wrap::repeat ? 0 : (ds.sampler.wrap == Wrap::clamp ? 1 : 2));
    glUniform2i(glGetUniformLocation(p, "uTexSize"), ds.texture ? ds.texture->width : 1,
                ds.texture ? ds.texture->height : 1);
    glUniform1i(glGetUniformLocation(p, "uTex"), 0);
    glUniform1i(glGetUniformLocation(p, "uDst"), 1);
    glUniform1i(glGetUniformLocation(p, "uWire"), ds.wireframe ? 1 : 0);
    glUniform4ui(glGetUniformLocation(p, "uWireColor"), ds.wire & 255u, (ds.wire >> 8) & 255u, (ds.wire >> 16) & 255u,
                 ds.wire_alpha);
    glUniform1i(glGetUniformLocation(p, "uMip"), ds.mip == MipFilter::none ? 0 : (ds.mip == MipFilter::nearest ? 1 : 2));
    glUniform1i(glGetUniformLocation(p, "uLevels"), ds.levels.empty() ? 0 : int(ds.levels.size()) - 1);
    glUniform3i(glGetUniformLocation(p, "uLod"), ds.lod_bias_f, ds.min_lod_f, ds.max_lod_f);
    glUniform1i(glGetUniformLocation(p, "uSrgbTex"), ds.srgb_texture ? 1 : 0);
    glUniform1i(glGetUniformLocation(p, "uSrgbTarget"), ds.srgb_target ? 1 : 0);
    glUniform1i(glGetUniformLocation(p, "uBlend"), ds.blend == Blend::alpha ? 1 : 0);
    const bool blend = ds.blend == Blend::alpha;
    if (blend) {
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, tgt.color_tex);
        glActiveTexture(GL_TEXTURE0);
    }
    // Draws of at most 65,536 primitives, each binding its range of the buffer: a shader storage block may be
    // limited to 128 MiB (GL_MAX_SHADER_STORAGE_BLOCK_SIZE; the GL minimum is 16 MiB, 65,536 × 240 B = 15 MiB),
    // and 65,536 · 240 is a multiple of every offset alignment up to 4096. Successive draws keep primitive
    // order, so the result is the same as one draw. Blending reads the target in the shader: one draw per
    // primitive with glTextureBarrier before each (GL 4.5 §9.3: a texel written by an earlier draw may then
    // be read, and within one primitive every pixel is read and written once).
    constexpr std::size_t kChunk = 65536;
    for (std::size_t first = 0; first < prims.size(); first += kChunk) {
        const std::size_t count = std::min(kChunk, prims.size() - first);
        glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 0, ssbo, static_cast<GLintptr>(first * sizeof(GpuPrim)),
                          static_cast<GLsizeiptr>(count * sizeof(GpuPrim)));
        if (!blend) {
            glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(count * 3));
            continue;
        }
        for (std::size_t k = 0; k < count; ++k) {
            glTextureBarrier();
            glDrawArrays(GL_TRIANGLES, static_cast<GLint>(k * 3), 3);
        }
    }
    if (blend) {
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, 0);
        glActiveTexture(GL_TEXTURE0);
    }
    glDeleteBuffers(1, &ssbo);
}

}  // namespace

Status render(Context& ctx, const std::vector<Draw>& draws, int width, int height, Rgba8 background, Mode mode,
              GlImage& out) {
    if (width < 1 || height < 1 || width > raster_limits::kMaxTarget || height > raster_limits::kMaxTarget)
        return Error("framebuffer", "must be 1.." + std::to_string(raster_limits::kMaxTarget) + " pixels per side");
    const bool exact = mode == Mode::exact;
    std::vector<DrawState> states(draws.size());
    for (std::size_t i = 0; i < draws.size(); ++i) {
        const Framebuffer probe(width, height);  // prepare_draw validates against the target's size
        Status st = prepare_draw(*draws[i].mesh, draws[i].params, probe, states[i]);
        if (!st) return st;
        if (!exact && states[i].wireframe) return Error("gl", "--mode native does not implement --wireframe");
        if (states[i].srgb_target != states[0].srgb_target)
            return Error("gl", "every draw into one target must agree on srgb_target (it is the target's format)");
    }
    const bool srgb_target = !states.empty() && states[0].srgb_target;
    Context::Impl& I = *ctx.impl;
    glBindVertexArray(I.vao);
    Target tgt;
    Status st = make_target(tgt, width, height, exact, srgb_target);
    if (!st) return st;
    glDisable(GL_SCISSOR_TEST);
    glViewport(0, 0, width, height);
    glDepthMask(GL_TRUE);
    const GLuint bg[4] = {background.r, background.g, background.b, background.a};
    // Native on an sRGB target: the clear value is linear and GL encodes it; decode the background first.
    auto lin = [&](std::uint8_t c) {
        return srgb_target ? float(srgb_decode16(c)) / 65535.0f : float(c) / 255.0f;
    };
    const GLfloat bgf[4] = {lin(background.r), lin(background.g), lin(background.b), float(background.a) / 255.0f};
    if (!exact && srgb_target) glEnable(GL_FRAMEBUFFER_SRGB);
    else glDisable(GL_FRAMEBUFFER_SRGB);
    if (exact) glClearBufferuiv(GL_COLOR, 0, bg);
    else glClearBufferfv(GL_COLOR, 0, bgf);
    const GLfloat one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    GLuint tables = exact ? upload_tables() : 0;
    for (std::size_t i = 0; i < draws.size(); ++i) {
        const DrawState& ds = states[i];
        const RenderParams& params = draws[i].params;
        Tex tex;
        if (ds.texture) {
            glActiveTexture(GL_TEXTURE0);
            upload_texture(tex, ds, exact);
        }
        set_common_state(params, ds, !exact);
        if (exact) {
            draw_exact(I, *draws[i].mesh, ds, tgt);
        } else {
            set_viewport(params, width, height);
            NativeMesh nm;
            upload_native(nm, *draws[i].mesh, ds);
            set_native_uniforms(I.native_prog, params, ds);
            glDrawArrays(GL_TRIANGLES, 0, nm.count);
            glDisable(GL_SCISSOR_TEST);
        }
    }
    glDisable(GL_FRAMEBUFFER_SRGB);
    read_back(tgt, exact, out);
    if (tables) glDeleteBuffers(1, &tables);
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) return Error("gl", "GL error " + std::to_string(err) + " during the draw");
    return Status::success();
}

Status render(Context& ctx, const Mesh& mesh, const RenderParams& params, int width, int height, Rgba8 background,
              Mode mode, GlImage& out) {
    return render(ctx, std::vector<Draw>{Draw{&mesh, params}}, width, height, background, mode, out);
}

Result<std::vector<double>> time_native(Context& ctx, const Mesh& mesh, const RenderParams& params, int width,
                                        int height, int frames, std::vector<double>* cpu_ms) {
    DrawState ds;
    Framebuffer probe(width, height);
    Status st = prepare_draw(mesh, params, probe, ds);
    if (!st) return st.error();
    Context::Impl& I = *ctx.impl;
    glBindVertexArray(I.vao);
    Target tgt;
    st = make_target(tgt, width, height, false);
    if (!st) return st.error();
    Tex tex;
    if (ds.texture) {
        glActiveTexture(GL_TEXTURE0);
        upload_texture(tex, ds, false);
    }
    NativeMesh nm;
    upload_native(nm, mesh, ds);
    set_native_uniforms(I.native_prog, params, ds);
    set_common_state(params, ds, true);
    set_viewport(params, width, height);
    std::vector<double> ms;
    for (int f = 0; f < frames; ++f) {
        timespec c0, c1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        const auto t0 = std::chrono::steady_clock::now();
        const GLfloat bg[4] = {0, 0, 0, 0};
        const GLfloat one = 1.0f;
        glClearBufferfv(GL_COLOR, 0, bg);
        glClearBufferfv(GL_DEPTH, 0, &one);
        glDrawArrays(GL_TRIANGLES, 0, nm.count);
        glFinish();
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        if (cpu_ms)
            cpu_ms->push_back(double(c1.tv_sec - c0.tv_sec) * 1e3 + double(c1.tv_nsec - c0.tv_nsec) / 1e6);
    }
    if (glGetError() != GL_NO_ERROR) return Error("gl", "GL error during the timed draws");
    return ms;
}

namespace {

// Reference results of the self-test on the CPU (IEEE binary32, round to nearest even, as SPEC.md §5).
void cpu_arith(std::uint32_t a, std::uint32_t b, std::uint32_t out[4]) {
    auto bits = [](float f) {
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        return u;
    };
    auto flt = [](std::uint32_t u) {
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    };
    out[0] = bits(static_cast<float>(static_cast<std::int64_t>((std::uint64_t(a) << 32) | b)));
    out[1] = bits(1.0f / flt(a));
    out[2] = bits(flt(a) / flt(b));
    out[3] = bits(std::sqrt(flt(a)));
}

// A float with biased exponent in [lo, hi] and a random significand (sign from the generator when signed).
std::uint32_t rand_float(std::uint64_t& s, int lo, int hi, bool sign) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;  // 64-bit LCG (Knuth's MMIX constants)
    const std::uint32_t r = static_cast<std::uint32_t>(s >> 32);
    const std::uint32_t e = static_cast<std::uint32_t>(lo) + (r >> 8) % static_cast<std::uint32_t>(hi - lo + 1);
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const std::uint32_t m = static_cast<std::uint32_t>(s >> 41);  // 23 bits
    return (sign && (r & 1u) ? 0x80000000u : 0u) | (e << 23) | m;
}

}  // namespace

Result<std::string> self_test(Context& ctx, int count) {
    Context::Impl& I = *ctx.impl;
    auto prog = link({{GL_COMPUTE_SHADER, {shaders::kSelfTestHead, shaders::kExactArith, shaders::kSelfTestMain}}}, "self-test");
    if (!prog) return prog.error();
    (void)I;
    // Items: (a, b) pairs. The u64 check reads (a, b) as the 64-bit value a·2^32 + b with a < 2^30 (edge values
    // are below 2^60); rcp and sqrt read a as a positive float, div reads a (signed) / b (positive). Domains are
    // those of the shader functions: quotients and reciprocals stay normal.
    std::vector<std::uint32_t> in;
    std::vector<unsigned> mask;  // per item: bit f set = result f is checked
    std::uint64_t s = 0x0123456789abcdefull;
    auto push = [&](std::uint32_t a, std::uint32_t b, unsigned m) {
        in.push_back(a);
        in.push_back(b);
        mask.push_back(m | (a < (1u << 30) ? 1u : 0u));  // (a, b) as int64 is below 2^62 when a < 2^30
    };
    // Edge patterns: powers of two, all-ones significands, halfway int64 values (ties to even both ways).
    for (std::uint32_t e = 1; e < 230; e += 7) {
        push(e << 23, (127u << 23), 14u);
        push((e << 23) | 0x7FFFFFu, (126u << 23) | 0x7FFFFFu, 14u);
    }
    for (int k = 0; k < 36; ++k) {
        const std::uint64_t half = ((std::uint64_t(0x1000001) << 1) | 1u) << k;  // 25 significant bits, last one set
        const std::uint64_t tie = std::uint64_t(0x1000001) << (k + 1);         // 2^24 + 1 scaled: halfway, even below
        const std::uint64_t tie3 = std::uint64_t(0x1000003) << (k + 1);        // halfway, rounds up to even
        for (std::uint64_t v : {half, tie, tie3, (std::uint64_t(1) << (k + 24)) - 1})
            if (v < (std::uint64_t(1) << 62)) push(static_cast<std::uint32_t>(v >> 32), static_cast<std::uint32_t>(v), 0u);
    }
    while (in.size() / 2 < std::size_t(count)) {
        // Positive a in [2^-100, 2^101): rcp and sqrt; with a < 2^30 (about half) also int64 values up to 2^62.
        const std::uint32_t a = rand_float(s, 27, 227, false);
        const std::uint32_t b = rand_float(s, 27, 227, false);
        push(a, b, 10u);
        // Signed a over positive b for the division (exponents apart by at most 130: normal quotients).
        const std::uint32_t c = rand_float(s, 60, 190, true);
        const std::uint32_t d = rand_float(s, 60, 190, false);
        push(c, d, 4u);
    }
    const std::size_t n = in.size() / 2;
    GLuint buf[2];
    glGenBuffers(2, buf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[0]);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(in.size() * 4), in.data(), GL_STATIC_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buf[0]);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf[1]);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(n * 16), nullptr, GL_STATIC_READ);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, buf[1]);
    glUseProgram(*prog);
    glUniform1ui(glGetUniformLocation(*prog, "uCount"), static_cast<GLuint>(n));
    glDispatchCompute(static_cast<GLuint>((n + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<std::uint32_t> out(n * 4);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(out.size() * 4), out.data());
    glDeleteBuffers(2, buf);
    glDeleteProgram(*prog);
    if (glGetError() != GL_NO_ERROR) return Error("gl", "GL error during the self-test");
    static const char* names[4] = {"int64->float", "1/x", "a/b", "sqrt"};
    std::uint64_t bad[4] = {0, 0, 0, 0};
    std::string first;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t ref[4];
        cpu_arith(in[2 * i], in[2 * i + 1], ref);
        for (int f = 0; f < 4; ++f) {
            if (!((mask[i] >> f) & 1u)) continue;
            if (f == 2) {  // div only where the quotient is normal
                const std::uint32_t e = (ref[2] >> 23) & 255u;
                if (e == 0 || e == 255) continue;
            }
            if (out[i * 4 + std::size_t(f)] != ref[f]) {
                if (bad[f]++ == 0 && first.empty()) {
                    char b[160];
                    std::snprintf(b, sizeof b, "%s(0x%08x, 0x%08x): GPU 0x%08x, CPU 0x%08x", names[f], in[2 * i],
                                  in[2 * i + 1], out[i * 4 + std::size_t(f)], ref[f]);
                    first = b;
                }
            }
        }
    }
    std::string report = "self-test: " + std::to_string(n) + " inputs;";
    for (int f = 0; f < 4; ++f) report += std::string(" ") + names[f] + " " + std::to_string(bad[f]) + " wrong;";
    if (bad[0] + bad[1] + bad[2] + bad[3]) return Error("gl", report + " first: " + first);
    return report;
}

}  // namespace facetex::gl
