// Labelled figures: text (stb_easy_font's glyph quads, drawn as integer rectangles), resampling and the
// contact sheet (facetex/texture.hpp). Integer arithmetic only.
#include "facetex/texture.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace facetex {

namespace {
struct Quad {
    int x0, y0, x1, y1;  // font units, [x0, x1) × [y0, y1)
};

std::vector<Quad> glyph_quads(const std::string& text) {
    std::string t = text;
    std::vector<char> buf(t.size() * 270 + 64);  // up to ~16 quads per char, 64 bytes per quad
    std::vector<char> s(t.begin(), t.end());
    s.push_back(0);
    const int n = stb_easy_font_print(0.0f, 0.0f, s.data(), nullptr, buf.data(), static_cast<int>(buf.size()));
    std::vector<Quad> q;
    q.reserve(static_cast<std::size_t>(n));
    const float* v = reinterpret_cast<const float*>(buf.data());
    for (int i = 0; i < n; ++i) {
        // 4 vertices × (x, y, z, rgba as one float slot) = 16 floats per quad.
        const float* p = v + 16 * i;
        float xs[4] = {p[0], p[4], p[8], p[12]}, ys[4] = {p[1], p[5], p[9], p[13]};
        Quad r;
        r.x0 = static_cast<int>(std::floor(*std::min_element(xs, xs + 4)));
        r.x1 = static_cast<int>(std::floor(*std::max_element(xs, xs + 4)));
        r.y0 = static_cast<int>(std::floor(*std::min_element(ys, ys + 4)));
        r.y1 = static_cast<int>(std::floor(*std::max_element(ys, ys + 4)));
        q.push_back(r);
    }
    return q;
}
}  // namespace

int text_width(const std::string& text, int scale) {
    std::vector<char> s(text.begin(), text.end());
    s.push_back(0);
    return stb_easy_font_width(s.data()) * scale;
}

int text_height(const std::string& text, int scale) {
    std::vector<char> s(text.begin(), text.end());
    s.push_back(0);
    return stb_easy_font_height(s.data()) * scale;
}

void draw_text(Image& img, int x, int y, const std::string& text, const std::uint8_t rgb[3], int scale) {
    assert(img.channels >= 3 && scale >= 1);
    for (const Quad& q : glyph_quads(text)) {
        const int x0 = std::max(0, x + q.x0 * scale), x1 = std::min(img.width, x + q.x1 * scale);
        const int y0 = std::max(0, y + q.y0 * scale), y1 = std::min(img.height, y + q.y1 * scale);
        for (int yy = y0; yy < y1; ++yy)
            for (int xx = x0; xx < x1; ++xx) {
                std::uint8_t* p = img.pixel(xx, yy);
                p[0] = rgb[0];
                p[1] = rgb[1];
                p[2] = rgb[2];
                if (img.channels == 4) p[3] = 255;
            }
    }
}

Image resize_fit(ConstImageView src, int w, int h) {
    assert(w > 0 && h > 0 && !src.empty());
    Image out(w, h, src.channels);
    const std::int64_t sw = src.width, sh = src.height;
    for (int y = 0; y < h; ++y) {
        const std::int64_t y0 = (y * sh) / h;
        const std::int64_t y1 = std::max(y0 + 1, ((y + 1) * sh) / h);
        for (int x = 0; x < w; ++x) {
            const std::int64_t x0 = (x * sw) / w;
            const std::int64_t x1 = std::max(x0 + 1, ((x + 1) * sw) / w);
            const std::int64_t n = (x1 - x0) * (y1 - y0);
            for (int k = 0; k < src.channels; ++k) {
                std::int64_t sum = 0;
                for (std::int64_t yy = y0; yy < y1; ++yy)
                    for (std::int64_t xx = x0; xx < x1; ++xx)
                        sum += src.pixel(static_cast<int>(xx), static_cast<int>(yy))[k];
                out.pixel(x, y)[k] = static_cast<std::uint8_t>((sum + n / 2) / n);
            }
        }
    }
    return out;
}

Image sheet_thumbnail(ConstImageView img, int cell_w, int cell_h) {
    assert(!img.empty() && cell_w >= 1 && cell_h >= 1);
    // The largest w×h inside the cell with the image's aspect, by integer division: the wider side fills it.
    int tw = cell_w, th = cell_h;
    const std::int64_t iw = img.width, ih = img.height;
    if (iw * cell_h > ih * cell_w) th = static_cast<int>(std::max<std::int64_t>(1, ih * cell_w / iw));
    else tw = static_cast<int>(std::max<std::int64_t>(1, iw * cell_h / ih));
    return resize_fit(img, tw, th);
}

Image contact_sheet(const std::vector<SheetPanel>& panels, int columns, int cell_w, int cell_h) {
    assert(columns >= 1 && cell_w >= 8 && cell_h >= 8);
    const int pad = 8, label_h = text_height("Ag", 2) + 6;
    const int n = static_cast<int>(panels.size());
    const int rows = std::max(1, (n + columns - 1) / columns);
    const int W = pad + columns * (cell_w + pad), H = pad + rows * (cell_h + label_h + pad);
    Image sheet(W, H, 3, 40);
    const std::uint8_t white[3] = {235, 235, 235};
    for (int i = 0; i < n; ++i) {
        const SheetPanel& p = panels[static_cast<std::size_t>(i)];
        const int cx = pad + (i % columns) * (cell_w + pad), cy = pad + (i / columns) * (cell_h + label_h + pad);
        if (!p.image.empty()) {
            const Image r = sheet_thumbnail(p.image.view(), cell_w, cell_h);
            const int tw = r.width, th = r.height;
            const int ox = cx + (cell_w - tw) / 2, oy = cy + (cell_h - th) / 2;
            for (int y = 0; y < th; ++y)
                for (int x = 0; x < tw; ++x) {
                    const std::uint8_t* s = r.pixel(x, y);
                    std::uint8_t* d = sheet.pixel(ox + x, oy + y);
                    std::uint8_t rgb[3];
                    if (r.channels <= 2) rgb[0] = rgb[1] = rgb[2] = s[0];
                    else { rgb[0] = s[0]; rgb[1] = s[1]; rgb[2] = s[2]; }
                    const int a = (r.channels == 2 || r.channels == 4) ? s[r.channels - 1] : 255;
                    for (int k = 0; k < 3; ++k) {
                        // over: (c·a + bg·(255−a) + 127) / 255
                        d[k] = static_cast<std::uint8_t>((rgb[k] * a + d[k] * (255 - a) + 127) / 255);
                    }
                }
        }
        draw_text(sheet, cx, cy + cell_h + 4, p.label, white, 2);
    }
    return sheet;
}

}  // namespace facetex
