// The textured mesh drawn the way OBJ viewers show it (facetex/texture.hpp): unlit, bilinear, GL_REPEAT, no
// culling, depth LESS. The renders, figures, truth evaluation and synth all draw through it.
#include "facetex/texture.hpp"

#include "facetex/raster.hpp"

namespace facetex {

RenderParams textured_params(const Texture& tex, const Camera& cam, int threads) {
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.cull = Cull::none;
    rp.shade = Shade::unlit;
    rp.texture = &tex;
    rp.sampler.filter = Filter::bilinear;
    rp.sampler.wrap = Wrap::repeat;
    rp.threads = threads;
    return rp;
}

Status draw_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, Framebuffer& fb, int threads, bool wireframe) {
    RenderParams rp = textured_params(tex, cam, threads);
    rp.wireframe = wireframe;
    return render(mesh, rp, fb);
}

}  // namespace facetex
