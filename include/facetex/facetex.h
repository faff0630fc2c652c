/* facetex/facetex.h — the C API of libfacetex (C99; SPEC.md section 8).
 *
 * A thin layer over the C++17 library (src/capi/): OBJ parsing from a memory buffer, the rasterizer, RGB -> HSV,
 * green-screen segmentation, pyramids and multi-band blending, with the same bytes as the C++ calls.
 *
 * Conventions shared by every function (SPEC.md 8.1-8.3 say the same with the exact messages):
 *   * Errors. Every function that can fail returns a facetex_status; FACETEX_OK (0) is success. No C++
 *     exception ever leaves a function of this header: the implementation catches everything at the boundary
 *     (std::bad_alloc becomes FACETEX_ERR_NO_MEMORY, anything else FACETEX_ERR_INTERNAL).
 *   * Messages. The last two parameters of a fallible function are `char* msg, size_t msg_size`, a buffer the
 *     caller owns. msg may be NULL (no message wanted; msg_size is then ignored). Otherwise, when msg_size > 0,
 *     the function always writes a NUL-terminated string into it: "" on success, the error text on failure,
 *     e.g. "facetex_render: rgba buffer too small: 4 bytes needed, 3 given". A text longer than msg_size - 1
 *     bytes is truncated, and a truncated text ends with "..." in its last three bytes before the NUL
 *     (when msg_size >= 4), so truncation is always visible. Messages are ASCII, at most one line.
 *   * Output buffers are the caller's: a pointer plus a capacity counted in ELEMENTS of the pointed-to type
 *     (bytes for uint8_t, floats for float, ...). A buffer smaller than the result gives
 *     FACETEX_ERR_BUFFER_TOO_SMALL and, when the `needed` pointer is not NULL, *needed = the elements required
 *     (nothing else is written). A NULL buffer with capacity 0 is a size query (FACETEX_ERR_BUFFER_TOO_SMALL
 *     and *needed, or FACETEX_OK when the result is empty); a NULL buffer with a capacity > 0 is
 *     FACETEX_ERR_NULL_ARGUMENT. On any error the output buffers are left unchanged, except where a function
 *     says otherwise.
 *   * Images (facetex_image) are 8-bit, row 0 = top, channels interleaved (R, G, B, A / grey), with a row
 *     stride in bytes (0 = tightly packed). Outputs are always tightly packed. Input images are limited to
 *     1..16384 pixels per side and 2^30 bytes (width * height * channels), the library's image limits; more is
 *     FACETEX_ERR_LIMIT.
 *   * Handles (facetex_mesh, facetex_texture) are opaque, created by a *_create / *_parse function, immutable
 *     afterwards and freed by the matching *_destroy (NULL is accepted and ignored). The library never keeps a
 *     pointer to a caller's buffer after a call returns.
 *   * Thread safety: there is no global state behind this API; every function may be called from several
 *     threads at once, and one handle may be used by several calls at once (it is only read), as long as it is
 *     not destroyed during them. The `threads` arguments (0 = the library default, $FACETEX_THREADS or the
 *     hardware threads) only change speed, never a byte.
 *   * Enumerations are passed in `int` fields and arguments with the fixed values below; any other value is
 *     FACETEX_ERR_INVALID_ARGUMENT.
 *
 * Linking: a C program links libfacetex and the C++ runtime (the library is C++17): `pkg-config --libs facetex`
 * lists it (-lstdc++ -lm) for a static libfacetex, and the CMake package's facetex::facetex target adds it when
 * the consumer links as C. See tools/example-c.
 */
#ifndef FACETEX_FACETEX_H
#define FACETEX_FACETEX_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this header's API (incremented when a function or struct changes). */
#define FACETEX_C_API_VERSION 1

/* ---------------------------------------------------------------------------------------------------------
 * Status codes
 * --------------------------------------------------------------------------------------------------------- */
typedef enum facetex_status {
    FACETEX_OK = 0,
    FACETEX_ERR_NULL_ARGUMENT = 1,    /* a required pointer argument (or struct member) is NULL */
    FACETEX_ERR_INVALID_ARGUMENT = 2, /* a value out of its domain: unknown enum value, bad size rule, ... */
    FACETEX_ERR_LIMIT = 3,            /* a size over the library's limits (image side, bytes, layer count) */
    FACETEX_ERR_BUFFER_TOO_SMALL = 4, /* an output buffer is too small; *needed says how large it must be */
    FACETEX_ERR_PARSE = 5,            /* malformed input data: the OBJ text (message "NAME:LINE:COL: error: ...") */
    FACETEX_ERR_FAILED = 6,           /* valid input, no result: e.g. no green background detected */
    FACETEX_ERR_NO_MEMORY = 7,        /* memory ran out (std::bad_alloc inside the library) */
    FACETEX_ERR_INTERNAL = 8          /* an unexpected C++ exception inside the library (a bug) */
} facetex_status;

/* The library version "MAJOR.MINOR.PATCH" (a static string; never NULL; thread-safe). */
const char* facetex_version(void);

/* The enumerator's name, e.g. "FACETEX_ERR_LIMIT"; "FACETEX_STATUS_UNKNOWN" for any other value. A static string. */
const char* facetex_status_name(int status);

/* ---------------------------------------------------------------------------------------------------------
 * Images (inputs)
 * --------------------------------------------------------------------------------------------------------- */
typedef struct facetex_image {
    const uint8_t* data; /* first byte of row 0 (the top row) */
    int width;           /* pixels, 1..16384 */
    int height;          /* pixels, 1..16384 */
    int channels;        /* 1..4 (each function says which it takes) */
    size_t stride;       /* bytes from one row to the next, >= width * channels; 0 = width * channels */
} facetex_image;

/* ---------------------------------------------------------------------------------------------------------
 * Meshes
 * --------------------------------------------------------------------------------------------------------- */
typedef struct facetex_mesh facetex_mesh;

/* Flags of facetex_mesh_parse_obj. */
#define FACETEX_OBJ_STRICT 1u /* strict mode (SPEC.md 1): lenient-mode warnings become FACETEX_ERR_PARSE */

/* Parses OBJ text (SPEC.md section 1) from text[0 .. size) — not NUL-terminated; size may be 0 (an empty mesh).
 * MTL libraries are never read (no file system access); 'mtllib' and 'usemtl' are recorded, not loaded.
 * name: used in messages ("NAME:LINE:COL: error: ..."); NULL = "<memory>". flags: 0 or FACETEX_OBJ_STRICT (other
 * bits: FACETEX_ERR_INVALID_ARGUMENT). On success *out receives a new handle the caller frees with
 * facetex_mesh_destroy; on error *out is set to NULL. Bad OBJ data (a malformed number, an index out of range, a
 * truncated buffer whose faces refer to vertices that were cut off) is FACETEX_ERR_PARSE with the C++ parser's
 * message. Errors: text or out NULL (FACETEX_ERR_NULL_ARGUMENT).
 * Mesh limits: counts up to 2^32 - 2 per kind (the parser's own limit, FACETEX_ERR_PARSE above). */
facetex_status facetex_mesh_parse_obj(const char* text, size_t size, const char* name, unsigned flags,
                                      facetex_mesh** out, char* msg, size_t msg_size);

/* Frees a mesh. NULL is ignored. Must not race with another call using the same handle. */
void facetex_mesh_destroy(facetex_mesh* mesh);

typedef struct facetex_mesh_info {
    size_t positions;      /* vertex positions ('v') */
    size_t texcoords;      /* texture coordinates ('vt') */
    size_t normals;        /* normals ('vn') */
    size_t triangles;      /* triangles after triangulation */
    int has_colors;        /* 1 when the 'v' lines carry RGB colours (used by FACETEX_SHADE_COLOR) */
    uint64_t warnings;     /* lenient-mode warnings while parsing (all of them counted) */
    float bbox_min[3];     /* component-wise minimum of the positions; 0 when there are none */
    float bbox_max[3];     /* component-wise maximum of the positions; 0 when there are none */
} facetex_mesh_info;

/* Counts and bounds of a mesh into *info. Errors: mesh or info NULL. */
facetex_status facetex_mesh_get_info(const facetex_mesh* mesh, facetex_mesh_info* info, char* msg, size_t msg_size);

/* Copy-out of the mesh's arrays into dst (capacity in elements, see the buffer rules above):
 *   positions: 3 floats (x, y, z) per position, in file order;
 *   texcoords: 2 floats (u, v) per texture coordinate (OBJ convention: v = 0 is the bottom row);
 *   normals:   3 floats per normal, as written (not normalised);
 *   indices:   3 uint32_t per triangle, corner order, of the kind asked for (FACETEX_INDEX_*): 0-based indices
 *              into the positions / texcoords / normals, FACETEX_NO_INDEX where a corner has no texcoord or
 *              normal. Errors: mesh NULL, kind unknown, buffer too small. */
facetex_status facetex_mesh_copy_positions(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size);
facetex_status facetex_mesh_copy_texcoords(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size);
facetex_status facetex_mesh_copy_normals(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                         char* msg, size_t msg_size);

#define FACETEX_NO_INDEX 0xFFFFFFFFu
typedef enum facetex_index_kind {
    FACETEX_INDEX_POSITION = 0,
    FACETEX_INDEX_TEXCOORD = 1,
    FACETEX_INDEX_NORMAL = 2
} facetex_index_kind;
facetex_status facetex_mesh_copy_indices(const facetex_mesh* mesh, int kind, uint32_t* dst, size_t capacity,
                                         size_t* needed, char* msg, size_t msg_size);

/* The procedural head of SPEC.md 3.5 (facetex/head.hpp) written as OBJ text by the library's writer (SPEC 1.7;
 * parsing it back gives the same mesh) into dst, without a NUL. columns, rows: its grid (0, 0 = the defaults
 * 128 x 64; else columns >= 8 a multiple of 4, rows >= 8 even, both <= 1024). Errors: bad grid
 * (FACETEX_ERR_INVALID_ARGUMENT), buffer too small (*needed = the text's bytes). */
facetex_status facetex_procedural_head_obj(int columns, int rows, char* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Textures
 * --------------------------------------------------------------------------------------------------------- */
typedef struct facetex_texture facetex_texture;

/* A texture from an 8-bit image of 1..4 channels (grey is replicated to R, G, B; missing alpha is 255), copied:
 * the image may be freed after the call. *out = a new handle (facetex_texture_destroy), NULL on error.
 * Errors: image, image->data or out NULL; channels outside 1..4, stride < width * channels; over the limits. */
facetex_status facetex_texture_create(const facetex_image* image, facetex_texture** out, char* msg, size_t msg_size);

/* The procedural head's skin texture (RGB, size x size texels; SPEC.md 3.5). size 16..4096; 0 = 1024.
 * seed: the noise seed (the library's default is 1). */
facetex_status facetex_texture_procedural_head(int size, uint32_t seed, facetex_texture** out, char* msg,
                                               size_t msg_size);

/* Frees a texture. NULL is ignored. */
void facetex_texture_destroy(facetex_texture* texture);

/* ---------------------------------------------------------------------------------------------------------
 * Cameras
 * --------------------------------------------------------------------------------------------------------- */
/* OpenGL view (world -> eye) and projection (eye -> clip) matrices in binary32, column-major: m[col * 4 + row]. */
typedef struct facetex_camera {
    float view[16];
    float proj[16];
} facetex_camera;

/* look_at + perspective (SPEC.md 5.10, make_camera): aspect = width / height. Errors (FACETEX_ERR_INVALID_ARGUMENT):
 * a non-finite value, eye == target, up parallel to the view direction, fovy_deg outside (0, 180), not
 * 0 < near < far, width or height outside 1..16384 (FACETEX_ERR_LIMIT above 16384). eye, target, up: 3 doubles. */
facetex_status facetex_camera_look_at(const double eye[3], const double target[3], const double up[3],
                                      double fovy_deg, double near_plane, double far_plane, int width, int height,
                                      facetex_camera* out, char* msg, size_t msg_size);

/* The orbit camera framing the box [bmin, bmax] (SPEC.md 5.10, orbit_camera): yaw/pitch in degrees (pitch in
 * [-89.9, 89.9]), distance <= 0 = frame the bounding sphere, fovy_deg in (0, 180). Errors as above, and
 * bmin > bmax in a component. */
facetex_status facetex_camera_orbit(const float bmin[3], const float bmax[3], double yaw_deg, double pitch_deg,
                                    double distance, double fovy_deg, int width, int height, facetex_camera* out,
                                    char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Rendering (SPEC.md section 5)
 * --------------------------------------------------------------------------------------------------------- */
/* The enumerations of RenderParams (facetex/raster.hpp), with fixed values. */
typedef enum facetex_cull { FACETEX_CULL_NONE = 0, FACETEX_CULL_BACK = 1, FACETEX_CULL_FRONT = 2 } facetex_cull;
typedef enum facetex_depth_func {
    FACETEX_DEPTH_LESS = 0,
    FACETEX_DEPTH_LEQUAL = 1,
    FACETEX_DEPTH_ALWAYS = 2
} facetex_depth_func;
typedef enum facetex_shade {
    FACETEX_SHADE_UNLIT = 0,  /* texture colour (flat_color without texture or texcoords) */
    FACETEX_SHADE_COLOR = 1,  /* interpolated vertex colour (white when the mesh has none) */
    FACETEX_SHADE_FLAT = 2,   /* flat_color */
    FACETEX_SHADE_LAMBERT = 3 /* (texture or flat_color) x (ambient + diffuse * max(n.l, 0)) */
} facetex_shade;
typedef enum facetex_filter { FACETEX_FILTER_NEAREST = 0, FACETEX_FILTER_BILINEAR = 1 } facetex_filter;
typedef enum facetex_wrap { FACETEX_WRAP_REPEAT = 0, FACETEX_WRAP_CLAMP = 1, FACETEX_WRAP_MIRROR = 2 } facetex_wrap;

/* The render state: RenderParams without the matrices (facetex_camera) and the texture (an argument).
 * facetex_render_state_default() fills RenderParams' defaults; start from it. */
typedef struct facetex_render_state {
    int viewport[4];         /* x, y, width, height in window coordinates (origin bottom-left); all 0 = the target */
    int cull;                /* facetex_cull, default NONE */
    int depth_func;          /* facetex_depth_func, default LESS */
    int depth_write;         /* 0 or 1, default 1 */
    int shade;               /* facetex_shade, default UNLIT */
    int filter;              /* facetex_filter, default BILINEAR */
    int wrap;                /* facetex_wrap, default REPEAT */
    uint8_t flat_color[4];   /* RGBA, default 200, 200, 200, 255 */
    float light_dir[3];      /* world direction toward the light, default (0, 0, 1) */
    float ambient;           /* default 0.3 */
    float diffuse;           /* default 0.7 */
    int wireframe;           /* 0 or 1, default 0 */
    uint8_t wire_color[4];   /* default 0, 0, 0, 255 */
    float wire_width;        /* pixels, (0, 1024], default 1 */
    int threads;             /* >= 0, 0 = the library default; never changes a byte */
    int clear;               /* 1 (default): clear colour to clear_color and depth to 1 before drawing;
                                0: draw over the buffers' contents (depth NULL: start from depth 1) */
    uint8_t clear_color[4];  /* RGBA, default 0, 0, 0, 0 */
} facetex_render_state;

/* Fills *state with the defaults above. NULL is ignored. */
void facetex_render_state_default(facetex_render_state* state);

/* The caller's framebuffer: width x height pixels, row 0 = TOP, tightly packed.
 *   rgba:  width * height * 4 bytes (R, G, B, A), required;
 *   depth: width * height floats (binary32 window depth in [0, 1], 1 = nothing drawn), or NULL;
 *   ids:   width * height uint32_t (index of the triangle drawn, FACETEX_NO_INDEX = none), or NULL (output
 *          only: with clear = 0 the ids start as FACETEX_NO_INDEX). */
typedef struct facetex_framebuffer {
    int width;               /* 1..16384 */
    int height;              /* 1..16384 */
    uint8_t* rgba;
    size_t rgba_capacity;    /* bytes */
    float* depth;
    size_t depth_capacity;   /* floats */
    uint32_t* ids;
    size_t ids_capacity;     /* uint32_t */
} facetex_framebuffer;

/* Draws the mesh with the camera, the state and (optionally, may be NULL) the texture into fb: the same bytes as
 * facetex::render (C++) with the same parameters, on every thread count. Errors: mesh, camera, state, fb or
 * fb->rgba NULL; fb size over 16384 (LIMIT) or < 1; an unknown enum value, depth_write / wireframe / clear not
 * 0 or 1, threads < 0; a buffer too small (*needed = the elements that buffer needs; rgba checked first, then
 * depth, then ids); and the rasterizer's own checks (viewport outside the limits, wire_width outside (0, 1024]:
 * FACETEX_ERR_INVALID_ARGUMENT). On error nothing is written. */
facetex_status facetex_render(const facetex_mesh* mesh, const facetex_texture* texture, const facetex_camera* camera,
                              const facetex_render_state* state, const facetex_framebuffer* fb, size_t* needed,
                              char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Colour: RGB -> HSV, 8 bit (SPEC.md 2.1, bit-exact with OpenCV 4.6 cv::cvtColor)
 * --------------------------------------------------------------------------------------------------------- */
typedef enum facetex_hue_range {
    FACETEX_HUE_180 = 0, /* H = hue / 2, 0..179 (COLOR_RGB2HSV) */
    FACETEX_HUE_256 = 1  /* H = hue * 256 / 360, 0..255 (COLOR_RGB2HSV_FULL) */
} facetex_hue_range;

/* src: 3 (RGB) or 4 (RGBA, alpha ignored) channels. dst: width * height * 3 bytes H, S, V, tightly packed.
 * Errors: src, src->data NULL; channels not 3 or 4; over the limits; unknown hue_range; threads < 0; dst too small. */
facetex_status facetex_rgb_to_hsv(const facetex_image* src, int hue_range, int threads, uint8_t* dst,
                                  size_t capacity, size_t* needed, char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Green-screen segmentation (SPEC.md 2.5; SegmentOptions in facetex/segment.hpp)
 * --------------------------------------------------------------------------------------------------------- */
typedef enum facetex_key_measure {
    FACETEX_KEY_HUE = 0,
    FACETEX_KEY_CHROMA = 1,
    FACETEX_KEY_DISTANCE = 2
} facetex_key_measure;
typedef enum facetex_threshold_method {
    FACETEX_THRESHOLD_OTSU = 0,
    FACETEX_THRESHOLD_BHT = 1,
    FACETEX_THRESHOLD_FIXED = 2
} facetex_threshold_method;

/* SegmentOptions with the same meaning and defaults (facetex_segment_options_default fills them). The library
 * checks the values itself ("invalid segment options: ..." is FACETEX_ERR_INVALID_ARGUMENT). */
typedef struct facetex_segment_options {
    int has_key;              /* 0 (default): estimate the key from the border; 1: use key */
    uint8_t key[3];           /* R, G, B */
    int border;               /* 0 = automatic */
    int measure;              /* facetex_key_measure, default CHROMA */
    int method;               /* facetex_threshold_method, default OTSU */
    int threshold;            /* with FIXED: 0..254 */
    int min_key_margin;       /* default 8 */
    int min_saturation;       /* default 48 */
    int min_value;            /* default 32 */
    int min_key_saturation;   /* default 64 */
    int min_border_key_permille; /* default 500 */
    int connectivity;         /* 4 or 8, default 8 */
    int keep_largest;         /* 0 or 1, default 1 */
    int fill_holes;           /* 0 or 1, default 1 */
    int open_radius;          /* default 0 */
    int close_radius;         /* default 0 */
    int soft_radius;          /* default 2 */
    int soft_width;           /* default 16 */
    int despill;              /* 0 or 1, default 0 */
    int threads;              /* >= 0, 0 = the library default */
} facetex_segment_options;

void facetex_segment_options_default(facetex_segment_options* options);

/* What the segmentation found (SegmentReport). */
typedef struct facetex_segment_report {
    uint8_t key[3];                /* key colour used, R, G, B */
    int key_estimated;             /* 1 when estimated from the border */
    int measure;                   /* facetex_key_measure used */
    int threshold;                 /* T: foreground is D > T */
    int components;                /* foreground components before keep-largest */
    int holes_filled;
    uint64_t foreground_pixels;    /* matte >= 128 */
    uint64_t soft_pixels;
} facetex_segment_report;

/* src: 3 or 4 channels. matte: width * height bytes (0 background .. 255 foreground), required. cutout: width *
 * height * 4 bytes RGBA (colour where alpha > 0, alpha = matte), or NULL (not computed). report: may be NULL.
 * options: NULL = the defaults. Errors: as rgb_to_hsv; the options' own checks; "no green background detected"
 * and "no foreground found" are FACETEX_ERR_FAILED with the library's message. */
facetex_status facetex_segment_green_screen(const facetex_image* src, const facetex_segment_options* options,
                                            uint8_t* matte, size_t matte_capacity, uint8_t* cutout,
                                            size_t cutout_capacity, facetex_segment_report* report, size_t* needed,
                                            char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Pyramids (SPEC.md 4.1, OpenCV 4.6 pyrDown / pyrUp exact), 8 bit, 1..4 channels
 * --------------------------------------------------------------------------------------------------------- */
/* pyr_down to dst_w x dst_h: 0, 0 = ((W + 1) / 2, (H + 1) / 2); else |2 dst_w - W| <= 2 and |2 dst_h - H| <= 2,
 * both >= 1 (one of them 0 and the other not: FACETEX_ERR_INVALID_ARGUMENT). dst: dst_w * dst_h * channels bytes.
 * out_w, out_h: may be NULL; receive the output size (also on FACETEX_ERR_BUFFER_TOO_SMALL). */
facetex_status facetex_pyr_down(const facetex_image* src, int dst_w, int dst_h, int threads, uint8_t* dst,
                                size_t capacity, size_t* needed, int* out_w, int* out_h, char* msg, size_t msg_size);
/* pyr_up to dst_w x dst_h: 0 = 2W (2H); else dst_w in {2W - 1, 2W, 2W + 1}, dst_h likewise. */
facetex_status facetex_pyr_up(const facetex_image* src, int dst_w, int dst_h, int threads, uint8_t* dst,
                              size_t capacity, size_t* needed, int* out_w, int* out_h, char* msg, size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * Multi-band blending (SPEC.md 4.2), no gains
 * --------------------------------------------------------------------------------------------------------- */
#define FACETEX_MAX_BLEND_LAYERS 64
#define FACETEX_MAX_BLEND_LEVELS 16

typedef struct facetex_blend_layer {
    facetex_image image;      /* 1..4 channels, the same for every layer */
    const uint8_t* mask8;     /* 1 channel, image size, weight = value * 257; or ... */
    const uint16_t* mask16;   /* ... 1 channel, weight = value. Exactly one of the two is set. */
    size_t mask_stride;       /* ELEMENTS between mask rows; 0 = image width */
    int x, y;                 /* top-left corner on the canvas; the image must lie inside it */
} facetex_blend_layer;

/* Blends `count` layers (1..64) on a canvas_w x canvas_h canvas (0, 0 = layer 0's size) with `levels` bands
 * (0 = the default for the canvas, else 1..16). dst: canvas_w * canvas_h * channels bytes; uncovered: canvas_w *
 * canvas_h bytes (255 = zero total weight) or NULL. out_w, out_h: may be NULL; the canvas size.
 * Errors: layers NULL, a layer's image data NULL, both or neither mask; count over 64 or levels over 16
 * (FACETEX_ERR_LIMIT); the library's checks (layer outside the canvas, mismatched channels:
 * FACETEX_ERR_INVALID_ARGUMENT); buffers too small. */
facetex_status facetex_blend_multiband(const facetex_blend_layer* layers, int count, int canvas_w, int canvas_h,
                                       int levels, int threads, uint8_t* dst, size_t capacity, uint8_t* uncovered,
                                       size_t uncovered_capacity, size_t* needed, int* out_w, int* out_h, char* msg,
                                       size_t msg_size);

/* ---------------------------------------------------------------------------------------------------------
 * The caller's arena: only in the core without an OS (a build with FACETEX_CORE_ONLY, SPEC.md 8.8), whose
 * library defines these two functions; the full library allocates from the heap and does not.
 * --------------------------------------------------------------------------------------------------------- */
/* Every allocation of a core build comes from buffer[0 .. size) (the start rounded up to 16 bytes): call this
 * once before any other function; calling it again forgets every handle made before (they must not be used or
 * destroyed afterwards). The core is single-threaded: one call at a time. A call that finds no free block large
 * enough returns FACETEX_ERR_NO_MEMORY ("FN: out of memory: the arena of N bytes has no free block for M more
 * bytes") and leaves the arena as it was before the call (what it had allocated is freed); a call made before
 * facetex_arena_init is FACETEX_ERR_NO_MEMORY too ("no arena: call facetex_arena_init first").
 * Errors: buffer NULL; fewer than 32 bytes after alignment (FACETEX_ERR_INVALID_ARGUMENT); over 64 GiB (LIMIT). */
facetex_status facetex_arena_init(void* buffer, size_t size, char* msg, size_t msg_size);

typedef struct facetex_arena_stats {
    size_t capacity; /* bytes the arena manages (after alignment) */
    size_t in_use;   /* bytes in blocks in use now, 16-byte headers included */
    size_t peak;     /* the most in_use has been since facetex_arena_init or the last reset_peak */
    size_t blocks;   /* blocks, used and free */
} facetex_arena_stats;

/* The arena's figures into *stats; reset_peak != 0 then sets peak = in_use. Errors: stats NULL. */
facetex_status facetex_arena_get_stats(facetex_arena_stats* stats, int reset_peak);

/* ---------------------------------------------------------------------------------------------------------
 * Utility
 * --------------------------------------------------------------------------------------------------------- */
/* SHA-256 of data[0 .. size) as 64 lower-case hex digits and a NUL into hex (65 bytes). data may be NULL when
 * size is 0. Errors: hex NULL, data NULL with size > 0. */
facetex_status facetex_sha256_hex(const void* data, size_t size, char hex[65], char* msg, size_t msg_size);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* FACETEX_FACETEX_H */
