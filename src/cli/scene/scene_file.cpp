// Scene files (SPEC.md §7.6): the reader, the writer and the conversion from render arguments — the parts
// that decide nothing but the scene's description (no mesh, image or raster code), so the JSON fuzzer
// (tools/fuzz/fuzz_json.cpp) links this file alone.
#include "scene.hpp"

#include "facetex/charconv.hpp"
#include "facetex/path.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

namespace facetex::scene {
namespace {

Error at(const std::string& file, const Json& v, std::string msg) { return Error(file, v.line, v.column, "scene: " + std::move(msg)); }

constexpr const char* kTopMembers =
    "mesh, texture, model, draws, camera, view, orbit, size, filter, wrap, cull, shade, srgb, blend, lod_bias, "
    "min_lod, max_lod, light, color, background, depth_test, wireframe";

// A JSON number that is an integer in [lo, hi].
bool int_in(const Json& v, double lo, double hi) {
    return v.is_number() && v.as_number() >= lo && v.as_number() <= hi && v.as_number() == std::floor(v.as_number());
}

Result<std::string> string_member(const std::string& file, const Json& v, const std::string& name) {
    if (!v.is_string() || v.as_string().empty()) return at(file, v, "\"" + name + "\" must be a non-empty string");
    return v.as_string();
}

// "model": 16 finite numbers, column-major m[col*4 + row], each rounded once to binary32; the last row must
// be 0 0 0 1 (an affine transform: positions keep w = 1).
Result<glm::mat4> parse_model(const std::string& file, const Json& v) {
    const std::string what = "\"model\" must be an array of 16 numbers (column-major, as the camera files' matrices)";
    if (!v.is_array() || v.size() != 16) return at(file, v, what);
    glm::mat4 m(1.0f);
    for (int i = 0; i < 16; ++i) {
        const Json& e = v[std::size_t(i)];
        if (!e.is_number()) return at(file, e, what);
        const float f = static_cast<float>(e.as_number());
        if (!std::isfinite(f)) return at(file, e, "\"model\"[" + std::to_string(i) + "] is not finite in binary32");
        m[i / 4][i % 4] = f;
    }
    if (!(m[0][3] == 0.0f && m[1][3] == 0.0f && m[2][3] == 0.0f && m[3][3] == 1.0f))
        return at(file, v, "\"model\": the last row (entries 3, 7, 11, 15) must be 0 0 0 1 (an affine transform)");
    return m;
}

Result<DrawSpec> parse_draw(const std::string& file, const std::string& dir, const Json& d, bool top) {
    DrawSpec ds;
    const Json* mesh = d.find("mesh");
    if (!mesh) return at(file, d, top ? "give \"mesh\" or \"draws\"" : "a draw needs \"mesh\"");
    auto m = string_member(file, *mesh, "mesh");
    if (!m) return m.error();
    ds.mesh = join_path(dir, *m);
    if (const Json* t = d.find("texture")) {
        auto s = string_member(file, *t, "texture");
        if (!s) return s.error();
        ds.texture = join_path(dir, *s);
    }
    if (const Json* mm = d.find("model")) {
        auto r = parse_model(file, *mm);
        if (!r) return r.error();
        ds.model = *r;
        ds.has_model = true;
    }
    return ds;
}

// RGB or RGBA, integers 0..255; alpha 255 when only three are given (as --background and --color).
Result<Rgba8> parse_rgba(const std::string& file, const Json& v, const std::string& name, bool allow_alpha) {
    const std::string what = "\"" + name + "\" must be [R, G, B" + (allow_alpha ? "[, A]" : "") + "], integers 0..255";
    if (!v.is_array() || (v.size() != 3 && !(allow_alpha && v.size() == 4))) return at(file, v, what);
    std::uint8_t c[4] = {0, 0, 0, 255};
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!int_in(v[i], 0, 255)) return at(file, v[i], what);
        c[i] = static_cast<std::uint8_t>(v[i].as_number());
    }
    return Rgba8{c[0], c[1], c[2], c[3]};
}

Result<OrbitSpec> parse_orbit(const std::string& file, const Json& v) {
    if (!v.is_object()) return at(file, v, "\"orbit\" must be an object {yaw, pitch, dist, fov}");
    OrbitSpec o;
    for (const auto& [k, x] : v.members()) {
        if (k != "yaw" && k != "pitch" && k != "dist" && k != "fov")
            return at(file, x, "unknown member \"orbit\".\"" + k + "\" (expected yaw, pitch, dist, fov)");
        if (!x.is_number()) return at(file, x, "\"orbit\".\"" + k + "\" must be a number");
        const double d = x.as_number();
        if (k == "yaw") o.yaw = d;
        if (k == "pitch") {
            if (!(d >= -89.9 && d <= 89.9)) return at(file, x, "\"orbit\".\"pitch\" must be in [-89.9, 89.9]");
            o.pitch = d;
        }
        if (k == "dist") {
            if (!(d > 0)) return at(file, x, "\"orbit\".\"dist\" must be > 0 (leave it out to frame the meshes)");
            o.dist = d;
        }
        if (k == "fov") {
            if (!(d > 0 && d < 180)) return at(file, x, "\"orbit\".\"fov\" must be in (0, 180)");
            o.fov = d;
        }
    }
    return o;
}

}  // namespace

Result<SceneSpec> parse_scene(const Json& doc, const std::string& file) {
    SceneSpec s;
    s.file = file;
    const std::string dir = file == "<memory>" ? std::string() : dir_name(file);
    if (!doc.is_object()) return at(file, doc, "expected a JSON object");
    static const char* const known[] = {"mesh", "texture", "model", "draws", "camera", "view", "orbit", "size",
                                        "filter", "wrap", "cull", "shade", "srgb", "blend", "lod_bias", "min_lod",
                                        "max_lod", "light", "color", "background", "depth_test", "wireframe"};
    for (const auto& [k, v] : doc.members()) {
        bool ok = false;
        for (const char* n : known) ok = ok || k == n;
        if (!ok) return at(file, v, "unknown member \"" + k + "\" (expected " + kTopMembers + ")");
    }
    const Json* draws = doc.find("draws");
    if (draws) {
        for (const char* k : {"mesh", "texture", "model"})
            if (const Json* x = doc.find(k))
                return at(file, *x, std::string("\"") + k + "\" belongs inside each draw when \"draws\" is given");
        if (!draws->is_array() || draws->size() == 0)
            return at(file, *draws, "\"draws\" must be a non-empty array of {mesh, texture, model}");
        for (const Json& d : draws->items()) {
            if (!d.is_object()) return at(file, d, "a draw must be an object {mesh, texture, model}");
            for (const auto& [k, v] : d.members())
                if (k != "mesh" && k != "texture" && k != "model")
                    return at(file, v, "unknown member \"" + k + "\" in a draw (expected mesh, texture, model)");
            auto ds = parse_draw(file, dir, d, false);
            if (!ds) return ds.error();
            s.draws.push_back(std::move(*ds));
        }
    } else {
        auto ds = parse_draw(file, dir, doc, true);
        if (!ds) return ds.error();
        s.draws.push_back(std::move(*ds));
    }

    const Json* cam = doc.find("camera");
    const Json* orbit = doc.find("orbit");
    const Json* view = doc.find("view");
    if (cam && orbit) return at(file, *orbit, "give either \"camera\" or \"orbit\", not both");
    if (view && !cam) return at(file, *view, "\"view\" needs \"camera\" (a {\"views\": [...]} object)");
    if (cam) {
        if (!cam->is_object()) return at(file, *cam, "\"camera\" must be a camera object (SPEC.md 5.10)");
        auto cams = parse_cameras(*cam, file);
        if (!cams) return cams.error();
        if (view) {
            auto name = string_member(file, *view, "view");
            if (!name) return name.error();
            std::string names;
            for (const Camera& c : *cams) {
                if (c.name == *name) s.camera = c;
                names += (names.empty() ? "" : ", ") + c.name;
            }
            if (!s.camera) return at(file, *view, "no camera named \"" + *name + "\" (available: " + names + ")");
        } else {
            s.camera = (*cams)[0];
        }
    }
    if (orbit) {
        auto o = parse_orbit(file, *orbit);
        if (!o) return o.error();
        s.orbit = *o;
    }
    if (const Json* sz = doc.find("size")) {
        const double mx = raster_limits::kMaxTarget;
        if (!sz->is_array() || sz->size() != 2 || !int_in((*sz)[0], 1, mx) || !int_in((*sz)[1], 1, mx))
            return at(file, *sz, "\"size\" must be [width, height], integers 1.." + std::to_string(raster_limits::kMaxTarget));
        s.size = std::make_pair(int((*sz)[0].as_number()), int((*sz)[1].as_number()));
    }

    // The scene words, through the one table the command lines use (scene_words.hpp).
    struct WordMember {
        const char* name;
        std::string* word;
    };
    const WordMember words[] = {{"filter", &s.words.filter}, {"wrap", &s.words.wrap}, {"cull", &s.words.cull},
                                {"shade", &s.words.shade}, {"srgb", &s.words.srgb}, {"blend", &s.words.blend}};
    for (const WordMember& w : words)
        if (const Json* v = doc.find(w.name)) {
            if (!v->is_string()) return at(file, *v, std::string("\"") + w.name + "\" must be a string");
            *w.word = v->as_string();
        }
    // The LOD numbers (levels) are JSON numbers; the word table parses their shortest round-trip decimal text.
    const WordMember numbers[] = {{"lod_bias", &s.words.lod_bias}, {"min_lod", &s.words.min_lod},
                                  {"max_lod", &s.words.max_lod}};
    for (const WordMember& w : numbers)
        if (const Json* v = doc.find(w.name)) {
            if (!v->is_number()) return at(file, *v, std::string("\"") + w.name + "\" must be a number");
            *w.word = json_number(v->as_number());
        }
    if (Status st = cli::apply_scene_words(s.words, s.params); !st) {
        std::string member = st.error().file.substr(2);  // "--lod-bias" -> "lod_bias"
        std::replace(member.begin(), member.end(), '-', '_');
        const Json* at_member = doc.find(member);
        if (!at_member) at_member = doc.find("min_lod");  // "--max-lod: must not be below --min-lod", max_lod absent
        if (!at_member) return Error(file, "\"" + member + "\": " + st.error().message);
        return at(file, *at_member, "\"" + member + "\": " + st.error().message);
    }
    if (const Json* l = doc.find("light")) {
        if (!l->is_array() || l->size() != 3 || !(*l)[0].is_number() || !(*l)[1].is_number() || !(*l)[2].is_number())
            return at(file, *l, "\"light\" must be [x, y, z], the world direction toward the light");
        s.params.light_dir = glm::vec3(static_cast<float>((*l)[0].as_number()), static_cast<float>((*l)[1].as_number()),
                                       static_cast<float>((*l)[2].as_number()));
    }
    if (const Json* c = doc.find("color")) {
        auto r = parse_rgba(file, *c, "color", false);
        if (!r) return r.error();
        s.params.flat_color = *r;
    }
    if (const Json* b = doc.find("background")) {
        auto r = parse_rgba(file, *b, "background", true);
        if (!r) return r.error();
        s.background = *r;
    }
    if (const Json* d = doc.find("depth_test")) {
        const std::string w = d->is_string() ? d->as_string() : std::string();
        if (w == "less") s.params.depth_func = DepthFunc::less;
        else if (w == "lequal") s.params.depth_func = DepthFunc::lequal;
        else if (w == "always") s.params.depth_func = DepthFunc::always;
        else return at(file, *d, "\"depth_test\": expected less, lequal or always");
    }
    if (const Json* w = doc.find("wireframe")) {
        if (!w->is_bool()) return at(file, *w, "\"wireframe\" must be true or false");
        s.params.wireframe = w->as_bool();
    }
    return s;
}

Result<SceneSpec> load_scene(const std::string& path) {
    auto j = load_json(path);
    if (!j) return j.error();
    return parse_scene(*j, path);
}

namespace {

std::optional<std::vector<double>> numbers(const std::string& s) {
    std::vector<double> v;
    std::size_t pos = 0;
    for (;;) {
        const std::size_t c = s.find(',', pos);
        const std::string item = s.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
        double d = 0.0;
        const char* e = item.data() + item.size();
        if (item.empty() || facetex::real_from_chars(item.data(), e, d).ptr != e) return std::nullopt;
        v.push_back(d);
        if (c == std::string::npos) return v;
        pos = c + 1;
    }
}

Result<Rgba8> rgba_arg(const std::string& opt, const std::string& s) {
    auto v = numbers(s);
    if (!v || (v->size() != 3 && v->size() != 4)) return Error(opt, "expected R,G,B[,A] (0..255)");
    std::uint8_t c[4] = {0, 0, 0, 255};
    for (std::size_t i = 0; i < v->size(); ++i) {
        if (!((*v)[i] >= 0 && (*v)[i] <= 255 && (*v)[i] == std::floor((*v)[i])))
            return Error(opt, "components must be integers 0..255");
        c[i] = static_cast<std::uint8_t>((*v)[i]);
    }
    return Rgba8{c[0], c[1], c[2], c[3]};
}

std::string fnum(float v) {
    char buf[32];
    auto r = facetex::real_to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

Result<SceneSpec> scene_from_args(const std::vector<std::string>& args) {
    if (args.size() == 2 && args[0] == "--scene") return load_scene(args[1]);
    if (args.empty()) return Error("expected MESH.obj");
    SceneSpec s;
    s.file = args[0];
    DrawSpec d;
    d.mesh = args[0];
    std::string camera_json, view;
    for (std::size_t i = 1; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--lequal") {
            s.params.depth_func = DepthFunc::lequal;
            continue;
        }
        if (a == "--wireframe") {
            s.params.wireframe = true;
            continue;
        }
        if (i + 1 >= args.size()) return Error(a, "needs a value");
        const std::string& v = args[++i];
        if (a == "--texture") d.texture = v;
        else if (a == "--camera-json") camera_json = v;
        else if (a == "--view") view = v;
        else if (a == "--filter") s.words.filter = v;
        else if (a == "--wrap") s.words.wrap = v;
        else if (a == "--cull") s.words.cull = v;
        else if (a == "--shade") s.words.shade = v;
        else if (a == "--srgb") s.words.srgb = v;
        else if (a == "--blend") s.words.blend = v;
        else if (a == "--lod-bias") s.words.lod_bias = v;
        else if (a == "--min-lod") s.words.min_lod = v;
        else if (a == "--max-lod") s.words.max_lod = v;
        else if (a == "--camera") {
            auto o = parse_orbit_spec(v);
            if (!o) return Error(a, o.error().message);
            s.orbit = *o;
        } else if (a == "--size") {
            auto z = parse_target_size(v);
            if (!z) return Error(a, z.error().message);
            s.size = *z;
        } else if (a == "--light") {
            auto l = numbers(v);
            if (!l || l->size() != 3) return Error(a, "expected x,y,z");
            s.params.light_dir = glm::vec3(float((*l)[0]), float((*l)[1]), float((*l)[2]));
        } else if (a == "--color") {
            auto c = rgba_arg(a, v);
            if (!c) return c.error();
            s.params.flat_color = *c;
        } else if (a == "--background") {
            auto c = rgba_arg(a, v);
            if (!c) return c.error();
            s.background = *c;
        } else {
            return Error(a, "not a scene option");
        }
    }
    if (Status st = cli::apply_scene_words(s.words, s.params); !st) return st.error();
    if (!camera_json.empty()) {
        auto c = load_camera(camera_json, view);
        if (!c) return c.error();
        s.camera = *c;
    }
    s.draws.push_back(std::move(d));
    return s;
}

std::string scene_to_json(const SceneSpec& s, const std::vector<std::string>& mesh_names,
                          const std::vector<std::string>& texture_names) {
    auto draw_members = [&](std::size_t k, const std::string& ind) {
        std::string r = ind + "\"mesh\": " + json_quote(mesh_names[k]);
        if (!texture_names[k].empty()) r += ",\n" + ind + "\"texture\": " + json_quote(texture_names[k]);
        if (s.draws[k].has_model) {
            r += ",\n" + ind + "\"model\": [";
            for (int i = 0; i < 16; ++i) r += (i ? ", " : "") + fnum(s.draws[k].model[i / 4][i % 4]);
            r += "]";
        }
        return r;
    };
    std::string j = "{\n";
    if (s.draws.size() == 1) {
        j += draw_members(0, "  ") + ",\n";
    } else {
        j += "  \"draws\": [\n";
        for (std::size_t k = 0; k < s.draws.size(); ++k)
            j += "    {\n" + draw_members(k, "      ") + "\n    }" + (k + 1 < s.draws.size() ? ",\n" : "\n");
        j += "  ],\n";
    }
    if (s.camera) {
        // The camera object as camera files hold it, indented one level.
        std::string c = camera_to_json(*s.camera), ind;
        while (!c.empty() && c.back() == '\n') c.pop_back();
        for (std::size_t p = 0; (p = c.find('\n', p)) != std::string::npos; p += 3) c.replace(p, 1, "\n  ");
        j += "  \"camera\": " + c + ",\n";
    } else {
        j += "  \"orbit\": {\"yaw\": " + json_number(s.orbit.yaw) + ", \"pitch\": " + json_number(s.orbit.pitch);
        if (s.orbit.dist > 0) j += ", \"dist\": " + json_number(s.orbit.dist);
        j += ", \"fov\": " + json_number(s.orbit.fov) + "},\n";
    }
    if (s.size) j += "  \"size\": [" + std::to_string(s.size->first) + ", " + std::to_string(s.size->second) + "],\n";
    j += "  \"filter\": " + json_quote(s.words.filter) + ",\n  \"wrap\": " + json_quote(s.words.wrap) +
         ",\n  \"cull\": " + json_quote(s.words.cull) + ",\n  \"shade\": " + json_quote(s.words.shade) + ",\n";
    // The features of SPEC §5.11-5.13 only when not at their defaults (older scene files keep their bytes).
    const cli::SceneWords defaults;
    if (s.words.srgb != defaults.srgb) j += "  \"srgb\": " + json_quote(s.words.srgb) + ",\n";
    if (s.words.blend != defaults.blend) j += "  \"blend\": " + json_quote(s.words.blend) + ",\n";
    if (s.words.lod_bias != defaults.lod_bias) j += "  \"lod_bias\": " + json_number(s.params.sampler.lod_bias) + ",\n";
    if (s.words.min_lod != defaults.min_lod) j += "  \"min_lod\": " + json_number(s.params.sampler.min_lod) + ",\n";
    if (s.words.max_lod != defaults.max_lod) j += "  \"max_lod\": " + json_number(s.params.sampler.max_lod) + ",\n";
    const glm::vec3 l = s.params.light_dir;
    j += "  \"light\": [" + fnum(l.x) + ", " + fnum(l.y) + ", " + fnum(l.z) + "],\n";
    const Rgba8 c = s.params.flat_color, b = s.background;
    j += "  \"color\": [" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + "],\n";
    j += "  \"background\": [" + std::to_string(b.r) + ", " + std::to_string(b.g) + ", " + std::to_string(b.b) + ", " +
         std::to_string(b.a) + "],\n";
    const DepthFunc f = s.params.depth_func;
    j += std::string("  \"depth_test\": ") + (f == DepthFunc::less ? "\"less\"" : f == DepthFunc::lequal ? "\"lequal\"" : "\"always\"");
    if (s.params.wireframe) j += ",\n  \"wireframe\": true";
    return j + "\n}\n";
}

}  // namespace facetex::scene
