// The .glb container (facetex/gltf.hpp, SPEC.md §1.8): the BIN buffer laid out view by view, the JSON that
// describes it, the two chunks behind the 12-byte header, written atomically.
#include "facetex/gltf.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"

#include <cstring>

namespace facetex {

namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67u;      // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534Au;     // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942u;      // "BIN\0"
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kLinear = 9729, kRepeat = 10497;

// Little-endian on every host (the file format's byte order, not the machine's).
void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
}
void put_f32(std::vector<std::uint8_t>& out, float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    put_u32(out, u);
}
void pad_to_4(std::vector<std::uint8_t>& out, std::uint8_t fill) {
    while (out.size() % 4 != 0) out.push_back(fill);
}

Json num(double v) { return Json::number(v); }

// The BIN buffer and its bufferViews: each view starts at a multiple of 4 (zero bytes between views).
struct BinBuilder {
    std::vector<std::uint8_t> bytes;
    Json views = Json::array();
    // Opens a view; `target` 0 = none. Returns its index.
    std::size_t begin_view() {
        pad_to_4(bytes, 0);
        return bytes.size();
    }
    int end_view(std::size_t start, int target) {
        Json v = Json::object();
        v.set("buffer", num(0));
        v.set("byteOffset", num(static_cast<double>(start)));
        v.set("byteLength", num(static_cast<double>(bytes.size() - start)));
        if (target != 0) v.set("target", num(target));
        views.push(v);
        return static_cast<int>(views.size() - 1);
    }
    int floats(const std::vector<float>& f, int target) {
        const std::size_t start = begin_view();
        for (float x : f) put_f32(bytes, x);
        return end_view(start, target);
    }
};

Json accessor(int view, int component, std::size_t count, const char* type) {
    Json a = Json::object();
    a.set("bufferView", num(view));
    a.set("componentType", num(component));
    a.set("count", num(static_cast<double>(count)));
    a.set("type", Json::string(type));
    return a;
}

Json vec3_json(const float v[3]) {
    Json a = Json::array();
    for (int i = 0; i < 3; ++i) a.push(num(static_cast<double>(v[i])));  // exact: binary32 ⊂ binary64
    return a;
}

// The JSON document of §1.8 for the laid-out buffer (accessors 0..3 = POSITION, NORMAL, TEXCOORD_0, indices).
Json glb_document(const GltfVertices& vx, const BinBuilder& bin, int index_type, int image_view) {
    Json doc = Json::object();
    Json asset = Json::object();
    asset.set("version", Json::string("2.0"));
    asset.set("generator", Json::string(std::string("facetex ") + version()));
    doc.set("asset", asset);
    doc.set("extensionsUsed", Json::array()).push(Json::string("KHR_materials_unlit"));
    doc.set("scene", num(0));
    Json scene = Json::object();
    scene.set("nodes", Json::array()).push(num(0));
    doc.set("scenes", Json::array()).push(scene);
    Json node = Json::object();
    node.set("mesh", num(0));
    doc.set("nodes", Json::array()).push(node);

    Json attributes = Json::object();
    attributes.set("POSITION", num(0));
    attributes.set("NORMAL", num(1));
    attributes.set("TEXCOORD_0", num(2));
    Json prim = Json::object();
    prim.set("attributes", attributes);
    prim.set("indices", num(3));
    prim.set("material", num(0));
    prim.set("mode", num(4));  // TRIANGLES
    Json mesh = Json::object();
    mesh.set("primitives", Json::array()).push(prim);
    doc.set("meshes", Json::array()).push(mesh);

    Json pbr = Json::object();
    Json base = Json::object();
    base.set("index", num(0));
    pbr.set("baseColorTexture", base);
    pbr.set("metallicFactor", num(0));
    pbr.set("roughnessFactor", num(1));
    Json material = Json::object();
    material.set("name", Json::string("facetex"));
    material.set("pbrMetallicRoughness", pbr);
    material.set("doubleSided", Json::boolean(true));
    material.set("extensions", Json::object()).set("KHR_materials_unlit", Json::object());
    doc.set("materials", Json::array()).push(material);

    Json texture = Json::object();
    texture.set("sampler", num(0));
    texture.set("source", num(0));
    doc.set("textures", Json::array()).push(texture);
    Json sampler = Json::object();
    sampler.set("magFilter", num(kLinear));
    sampler.set("minFilter", num(kLinear));
    sampler.set("wrapS", num(kRepeat));
    sampler.set("wrapT", num(kRepeat));
    doc.set("samplers", Json::array()).push(sampler);
    Json image = Json::object();
    image.set("bufferView", num(image_view));
    image.set("mimeType", Json::string("image/png"));
    doc.set("images", Json::array()).push(image);

    Json accessors = Json::array();
    Json& position = accessors.push(accessor(0, kFloat, vx.count(), "VEC3"));
    position.set("min", vec3_json(vx.min));
    position.set("max", vec3_json(vx.max));
    accessors.push(accessor(1, kFloat, vx.count(), "VEC3"));
    accessors.push(accessor(2, kFloat, vx.count(), "VEC2"));
    accessors.push(accessor(3, index_type, vx.indices.size(), "SCALAR"));
    doc.set("accessors", accessors);
    doc.set("bufferViews", bin.views);
    Json buffer = Json::object();
    buffer.set("byteLength", num(static_cast<double>(bin.bytes.size())));
    doc.set("buffers", Json::array()).push(buffer);
    return doc;
}

}  // namespace

Result<std::vector<std::uint8_t>> gltf_texture_png(const std::string& texture_path) {
    auto bytes = read_file(texture_path);
    if (!bytes) return bytes.error();
    auto img = load_image_from_memory(bytes->data(), bytes->size(), texture_path);
    if (!img) return img.error();
    static const std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    if (bytes->size() >= 8 && std::memcmp(bytes->data(), kPngSignature, 8) == 0) return std::move(*bytes);
    return encode_png(img->view());
}

Result<std::vector<std::uint8_t>> encode_glb(const Mesh& mesh, const std::vector<std::uint8_t>& png,
                                             const std::string& name) {
    auto vx = gltf_vertices(mesh, name);
    if (!vx) return vx.error();
    BinBuilder bin;
    // Every view's bytes plus at most 3 bytes of alignment before each: the buffer never grows (the PNG is
    // most of it, and a reallocation would copy it again).
    bin.bytes.reserve(4 * (vx->positions.size() + vx->normals.size() + vx->texcoords.size() + vx->indices.size()) +
                      png.size() + 16);
    bin.floats(vx->positions, kArrayBuffer);
    bin.floats(vx->normals, kArrayBuffer);
    bin.floats(vx->texcoords, kArrayBuffer);
    // Every index < 65535 fits UNSIGNED_SHORT without using its primitive-restart value 65535.
    const bool short_indices = vx->count() <= 65535;
    const std::size_t start = bin.begin_view();
    for (std::uint32_t i : vx->indices) {
        bin.bytes.push_back(static_cast<std::uint8_t>(i));
        bin.bytes.push_back(static_cast<std::uint8_t>(i >> 8));
        if (!short_indices) {
            bin.bytes.push_back(static_cast<std::uint8_t>(i >> 16));
            bin.bytes.push_back(static_cast<std::uint8_t>(i >> 24));
        }
    }
    bin.end_view(start, kElementArrayBuffer);
    const std::size_t image_start = bin.begin_view();
    bin.bytes.insert(bin.bytes.end(), png.begin(), png.end());
    const int image_view = bin.end_view(image_start, 0);

    const Json doc = glb_document(*vx, bin, short_indices ? kUnsignedShort : kUnsignedInt, image_view);
    std::string json = doc.dump(-1);
    while (json.size() % 4 != 0) json.push_back(' ');
    const std::size_t bin_padded = (bin.bytes.size() + 3) / 4 * 4;
    const std::uint64_t total = 12 + 8 + std::uint64_t(json.size()) + 8 + bin_padded;
    if (total > 0xFFFFFFFFull)
        return Error(name, "the .glb would be " + std::to_string(total) +
                               " bytes: GLB lengths are 32-bit (at most 4294967295 bytes)");
    std::vector<std::uint8_t> out;
    out.reserve(static_cast<std::size_t>(total));
    put_u32(out, kGlbMagic);
    put_u32(out, 2);
    put_u32(out, static_cast<std::uint32_t>(total));
    put_u32(out, static_cast<std::uint32_t>(json.size()));
    put_u32(out, kChunkJson);
    out.insert(out.end(), json.begin(), json.end());
    put_u32(out, static_cast<std::uint32_t>(bin_padded));
    put_u32(out, kChunkBin);
    out.insert(out.end(), bin.bytes.begin(), bin.bytes.end());
    pad_to_4(out, 0);
    return out;
}

Status write_glb(const std::string& path, const Mesh& mesh, const std::vector<std::uint8_t>& png,
                 const std::string& name) {
    auto glb = encode_glb(mesh, png, name.empty() ? path : name);
    if (!glb) return glb.error();
    return write_file_atomic(path, glb->data(), glb->size());
}

Status write_glb(const std::string& path, const Mesh& mesh, const std::string& texture_path,
                 const std::string& name) {
    auto png = gltf_texture_png(texture_path);
    if (!png) return png.error();
    return write_glb(path, mesh, *png, name);
}

}  // namespace facetex
