#include <texview/texgen.h>

// stb_easy_font is header-only with static functions; not all of them are used here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop
#include <stb_perlin.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace texview {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Color = glm::vec3;

void put(Image& image, int x, int y, Color c) {
    std::uint8_t* t = image.texel(x, y);
    for (int k = 0; k < 3; ++k) t[k] = std::uint8_t(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
    t[3] = 255;
}

float smooth01(float e0, float e1, float x) {
    float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// A repeatable random number in [0,1) for integer coordinates (per brick, per tile).
float hash01(std::uint32_t a, std::uint32_t b, std::uint32_t seed) {
    std::uint32_t h = a * 0x9e3779b1u ^ (b + 0x7f4a7c15u) * 0x85ebca77u ^ seed * 0xc2b2ae3du;
    h ^= h >> 15;
    h *= 0x2c1b3c6du;
    h ^= h >> 12;
    h *= 0x297a2d39u;
    h ^= h >> 15;
    return float(h >> 8) / float(1u << 24);
}

// Noise that tiles over the unit square: (u,v) in [0,1) is scaled to `period` lattice cells
// (a power of two, at most 256 after the octaves) and the lattice wraps there.
float tileNoise(float u, float v, int period, int seed) {
    return stb_perlin_noise3_seed(u * float(period), v * float(period), 0.5f, period, period, 0, seed);
}

// As tileNoise with separate periods along u and v (grain, fibres).
float tileNoise2(float u, float v, int periodU, int periodV, int seed) {
    return stb_perlin_noise3_seed(u * float(periodU), v * float(periodV), 0.5f, periodU, periodV, 0, seed);
}

float tileFbm(float u, float v, int period, int octaves, int seed) {
    float sum = 0, amplitude = 1, norm = 0;
    for (int i = 0; i < octaves && period <= 256; ++i, period *= 2, amplitude *= 0.5f) {
        sum += amplitude * tileNoise(u, v, period, seed + i);
        norm += amplitude;
    }
    return sum / norm;
}

float tileTurbulence(float u, float v, int period, int octaves, int seed) {
    float sum = 0, amplitude = 1, norm = 0;
    for (int i = 0; i < octaves && period <= 256; ++i, period *= 2, amplitude *= 0.5f) {
        sum += amplitude * std::fabs(tileNoise(u, v, period, seed + i));
        norm += amplitude;
    }
    return sum / norm;
}

// Shortest offset on the unit torus, so features near an edge continue across it.
float wrapDelta(float d) { return d - std::round(d); }

// Text from stb_easy_font's quads, scaled by `scale` pixels per font unit, top-left at (x0, y0).
void drawText(Image& image, const char* text, float x0, float y0, float scale, Color color) {
    std::vector<char> buffer(64 * 1024);
    std::string copy(text);
    const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buffer.data(), int(buffer.size()));
    for (int q = 0; q < quads; ++q) {
        const float* v = reinterpret_cast<const float*>(buffer.data() + q * 4 * 16);
        float minX = v[0], maxX = v[0], minY = v[1], maxY = v[1];
        for (int k = 1; k < 4; ++k) {
            minX = std::min(minX, v[k * 4]);
            maxX = std::max(maxX, v[k * 4]);
            minY = std::min(minY, v[k * 4 + 1]);
            maxY = std::max(maxY, v[k * 4 + 1]);
        }
        const int xa = int(std::ceil(x0 + minX * scale - 0.5f)), xb = int(std::ceil(x0 + maxX * scale - 0.5f));
        const int ya = int(std::ceil(y0 + minY * scale - 0.5f)), yb = int(std::ceil(y0 + maxY * scale - 0.5f));
        for (int y = std::max(0, ya); y < std::min(image.height, yb); ++y)
            for (int x = std::max(0, xa); x < std::min(image.width, xb); ++x) put(image, x, y, color);
    }
}

// ---------------------------------------------------------------------------------------------
// uvgrid: 8x8 labelled cells, columns A..H along u, rows 1..8 along v (row 1 at v = 0, the top
// of the file). Red grows with u and green with v, so the direction of each axis shows.

Image uvGrid() {
    const int size = 1024, cells = 8, cell = size / cells;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            const int cx = x / cell, cy = y / cell;
            Color c(0.15f + 0.8f * u, 0.15f + 0.8f * v, 0.55f);
            if ((cx + cy) % 2) c *= 0.78f;
            const int lx = x % cell, ly = y % cell;
            const bool border = lx < 2 || lx >= cell - 2 || ly < 2 || ly >= cell - 2;
            const bool fine = (lx % 16 == 0) || (ly % 16 == 0);
            if (border) c = Color(0.08f);
            else if (fine) c = c * 0.8f + Color(0.2f);
            put(image, x, y, c);
        }
    const float scale = 5.0f;
    for (int cy = 0; cy < cells; ++cy)
        for (int cx = 0; cx < cells; ++cx) {
            char label[4] = {char('A' + cx), char('1' + cy), 0, 0};
            const float textW = float(stb_easy_font_width(label)) * scale;
            const float textH = 7.0f * scale;
            const float x0 = cx * cell + (cell - textW) * 0.5f, y0 = cy * cell + (cell - textH) * 0.5f;
            // A white plate behind black text: readable on every cell colour.
            for (int y = int(y0 - 10); y < int(y0 + textH + 8); ++y)
                for (int x = int(x0 - 12); x < int(x0 + textW + 8); ++x) put(image, x, y, Color(0.97f));
            drawText(image, label, x0, y0, scale, Color(0.05f));
            // A small marker in each cell's top-left corner fixes orientation under mirroring.
            for (int y = cy * cell + 6; y < cy * cell + 18; ++y)
                for (int x = cx * cell + 6; x < cx * cell + 18; ++x)
                    if ((x - cx * cell - 6) + (y - cy * cell - 6) < 12) put(image, x, y, Color(0.97f));
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// checker: SPEC §7's study texture, 512x512, 32-pixel cells, white and (64,128,192), top-left white.

Image checker() {
    const int size = 512, cell = 32;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            std::uint8_t* t = image.texel(x, y);
            const bool white = ((x / cell) + (y / cell)) % 2 == 0;
            t[0] = white ? 255 : 64;
            t[1] = white ? 255 : 128;
            t[2] = white ? 255 : 192;
            t[3] = 255;
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// bricks: running bond, 8 courses of 4 bricks, each brick its own shade, rough mortar joints.

Image bricks() {
    const int size = 512, courses = 8, perCourse = 4;
    const float courseH = float(size) / courses, brickW = float(size) / perCourse;
    const float mortar = 3.5f;  // half the joint width, pixels
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            const int course = int((y + 0.5f) / courseH);
            const float shift = (course % 2) ? brickW * 0.5f : 0.0f;
            float bx = std::fmod(x + 0.5f + shift, float(size));
            const int brick = int(bx / brickW);
            const float lx = bx - brick * brickW, ly = (y + 0.5f) - course * courseH;
            const float edge = std::min(std::min(lx, brickW - lx), std::min(ly, courseH - ly));
            const float rough = 1.6f * tileFbm(u, v, 32, 3, 11);
            const float inside = edge - mortar + rough;

            const float r1 = hash01(std::uint32_t(brick), std::uint32_t(course), 1);
            const float r2 = hash01(std::uint32_t(brick), std::uint32_t(course), 2);
            Color brickColor = Color(0.60f, 0.25f, 0.16f) * (0.78f + 0.4f * r1);
            brickColor = glm::mix(brickColor, Color(0.42f, 0.24f, 0.18f), r2 > 0.8f ? 0.6f : 0.0f);  // burnt
            brickColor = glm::mix(brickColor, Color(0.72f, 0.42f, 0.28f), r2 < 0.12f ? 0.5f : 0.0f);  // pale
            const float speckle = std::max(0.0f, tileNoise(u, v, 256, 25) - 0.25f);
            const float grain = 0.12f * tileFbm(u, v, 16, 4, 21) + 0.08f * tileNoise(u, v, 128, 23) - 0.9f * speckle;
            brickColor *= 1.0f + grain;
            brickColor *= 0.8f + 0.2f * smooth01(0.0f, 6.0f, inside);  // worn, darker arrises

            Color mortarColor = Color(0.70f, 0.68f, 0.63f) * (0.9f + 0.15f * tileFbm(u, v, 64, 3, 31));
            const float cover = smooth01(-0.6f, 0.6f, inside);
            put(image, x, y, glm::mix(mortarColor, brickColor, cover));
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// wood: a long-grain board. Growth rings seen from the side run along u as uneven bands, each
// darkening slowly and ending sharply; fine pores streak along the grain; one knot bends them.

Image wood() {
    const int size = 512;
    const float rings = 18.0f;  // bands per tile along v, an integer so the tile repeats
    const glm::vec2 knot(0.62f, 0.43f);
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            // Elliptical distance to the knot (stretched along the grain), on the torus.
            const float kx = wrapDelta(u - knot.x) * 3.0f, ky = wrapDelta(v - knot.y) * 9.0f;
            const float kd = std::sqrt(kx * kx + ky * ky);
            const float around = std::exp(-kx * kx * 1.2f - ky * ky * 0.15f);
            float phase = rings * v + 0.6f * tileFbm(u, v, 2, 4, 41) + 0.12f * tileNoise2(u, v, 8, 32, 43);
            phase += 1.6f * std::tanh(ky * 1.2f) * around;
            const float t = phase - std::floor(phase);
            const float late = 0.75f * t * t * t * t + 0.25f * smooth01(0.80f, 0.98f, t);
            const float pores = std::max(0.0f, tileNoise2(u, v, 4, 256, 47) - 0.15f);
            const float tone = tileFbm(u, v, 2, 3, 51);
            Color light(0.80f, 0.58f, 0.36f), dark(0.50f, 0.29f, 0.14f);
            Color c = glm::mix(light, dark, std::clamp(late, 0.0f, 1.0f));
            c *= (1.0f - 0.45f * pores) * (1.0f + 0.10f * tone);
            const float core = 1.0f - smooth01(0.18f, 0.32f, kd);
            const float coreRings = 0.5f + 0.5f * std::sin(kd * 60.0f);
            c = glm::mix(c, Color(0.36f, 0.20f, 0.09f) * (0.8f + 0.3f * coreRings), core);
            put(image, x, y, c);
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// marble: white stone with soft grey clouds and dark, branching veins (turbulence-bent sines).

Image marble() {
    const int size = 512;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            // Main veins: a diagonal sine (integer wave numbers, so it tiles) bent by fractal noise.
            const float phase = 2.0f * u + 1.0f * v + 1.1f * tileFbm(u, v, 2, 6, 61) +
                                0.25f * tileTurbulence(u, v, 8, 4, 63);
            const float wave = std::fabs(std::sin(float(kPi) * phase));
            const float vein = std::pow(1.0f - wave, 5.0f);
            const float halo = std::pow(1.0f - wave, 1.5f);
            // A second, thinner family of veins across the first.
            const float phase2 = 1.0f * u - 2.0f * v + 0.9f * tileFbm(u, v, 4, 5, 71);
            const float crack = std::pow(1.0f - std::fabs(std::sin(float(kPi) * phase2)), 14.0f);
            const float cloud = 0.5f + 0.5f * tileFbm(u, v, 4, 5, 81);
            Color c = glm::mix(Color(0.95f, 0.94f, 0.91f), Color(0.80f, 0.80f, 0.78f), 0.7f * cloud);
            c = glm::mix(c, Color(0.62f, 0.63f, 0.62f), 0.35f * halo);
            c = glm::mix(c, Color(0.28f, 0.31f, 0.30f), 0.9f * vein);
            c = glm::mix(c, Color(0.48f, 0.50f, 0.49f), 0.6f * crack);
            put(image, x, y, c);
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// world: an equirectangular planet for the spherical projection. Row r, column c is the unit
// direction SPEC §4's spherical mapping sends there, and the continents are 3-D noise on that
// sphere, so u = 0 and u = 1 meet without a seam and the poles do not pinch.

Image world() {
    const int w = 1024, h = 512;
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double u = (x + 0.5) / w, v = (y + 0.5) / h;
            const double lon = (u - 0.5) * 2.0 * kPi, polar = v * kPi;
            const glm::vec3 d(float(std::sin(polar) * std::cos(lon)), float(std::sin(polar) * std::sin(lon)),
                              float(std::cos(polar)));
            const glm::vec3 q = d * 1.7f + glm::vec3(3.1f, 1.7f, 5.3f);
            const float elevation = stb_perlin_fbm_noise3(q.x, q.y, q.z, 2.0f, 0.5f, 7) * 0.6f + 0.02f;
            const float moisture = stb_perlin_fbm_noise3(q.x * 1.3f + 9.0f, q.y * 1.3f, q.z * 1.3f, 2.0f, 0.5f, 4);
            const float latitude = float(std::fabs(90.0 - v * 180.0));  // degrees from the equator

            Color c;
            if (elevation < 0.0f) {
                const float depth = std::clamp(-elevation * 4.0f, 0.0f, 1.0f);
                c = glm::mix(Color(0.16f, 0.42f, 0.70f), Color(0.03f, 0.11f, 0.34f), std::sqrt(depth));
            } else {
                const float e = std::clamp(elevation * 3.0f, 0.0f, 1.0f);
                const float dry = smooth01(-0.1f, 0.25f, moisture) * (1.0f - smooth01(45.0f, 60.0f, latitude));
                Color lowland = glm::mix(Color(0.20f, 0.48f, 0.18f), Color(0.78f, 0.68f, 0.42f), dry);
                lowland = glm::mix(lowland, Color(0.35f, 0.42f, 0.30f), 0.6f * smooth01(50.0f, 62.0f, latitude));
                c = glm::mix(lowland, Color(0.45f, 0.36f, 0.26f), smooth01(0.35f, 0.7f, e));
                c = glm::mix(c, Color(0.95f), smooth01(0.88f, 0.98f, e));
            }
            // Ice caps with a ragged edge.
            const float ragged = stb_perlin_fbm_noise3(q.x * 4.0f, q.y * 4.0f, q.z * 4.0f, 2.0f, 0.5f, 4);
            const float ice = smooth01(69.0f, 71.0f, latitude + 9.0f * ragged + 4.0f * elevation);
            c = glm::mix(c, Color(0.96f, 0.97f, 1.0f), ice);
            // Faint graticule every 30 degrees.
            const double lonDeg = u * 360.0, latDeg = v * 180.0;
            const double gx = std::fabs(lonDeg - 30.0 * std::round(lonDeg / 30.0)) * w / 360.0;
            const double gy = std::fabs(latDeg - 30.0 * std::round(latDeg / 30.0)) * h / 180.0;
            if (gx < 0.5 || gy < 0.5) c = glm::mix(c, Color(1.0f), 0.25f);
            put(image, x, y, c);
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// tiles: glazed ceramic, 4x4 tiles with a blue motif whose corner quarter-circles join into
// rings across the grout, slight per-tile glaze variation.

Image tiles() {
    const int size = 512, count = 4, tile = size / count;
    const float grout = 3.0f;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            const int tx = x / tile, ty = y / tile;
            const float lx = (x % tile) + 0.5f, ly = (y % tile) + 0.5f;
            const float edge = std::min(std::min(lx, tile - lx), std::min(ly, tile - ly));
            // Motif coordinates in [-1,1] across the tile.
            const float mx = lx / tile * 2.0f - 1.0f, my = ly / tile * 2.0f - 1.0f;
            const float diamond = std::fabs(mx) + std::fabs(my);
            const float cornerX = 1.0f - std::fabs(mx), cornerY = 1.0f - std::fabs(my);
            const float corner = std::sqrt(cornerX * cornerX + cornerY * cornerY);
            const float centre = std::sqrt(mx * mx + my * my);
            float ink = 0.0f;
            ink = std::max(ink, 1.0f - smooth01(0.0f, 0.03f, std::fabs(diamond - 0.62f) - 0.035f));
            ink = std::max(ink, 1.0f - smooth01(0.0f, 0.03f, std::fabs(corner - 0.42f) - 0.05f));
            ink = std::max(ink, 1.0f - smooth01(0.0f, 0.03f, centre - 0.16f));
            const float petals = std::fabs(std::sin(std::atan2(my, mx) * 2.0f));
            ink = std::max(ink, (1.0f - smooth01(0.0f, 0.03f, centre - 0.22f - 0.18f * petals)) * 0.55f);

            const float glaze = hash01(std::uint32_t(tx), std::uint32_t(ty), 91);
            Color base = Color(0.93f, 0.90f, 0.82f) * (0.95f + 0.08f * glaze);
            Color blue = Color(0.10f, 0.25f, 0.62f) * (0.9f + 0.2f * glaze);
            Color c = glm::mix(base, blue, ink * (0.92f + 0.08f * tileNoise(u, v, 64, 93)));
            c *= 1.0f + 0.03f * tileFbm(u, v, 16, 3, 95);
            c *= 0.86f + 0.14f * smooth01(grout, grout + 5.0f, edge);  // rounded tile edge
            const Color groutColor = Color(0.55f, 0.53f, 0.50f) * (0.92f + 0.1f * tileNoise(u, v, 128, 97));
            put(image, x, y, glm::mix(groutColor, c, smooth01(grout - 0.7f, grout + 0.7f, edge)));
        }
    return image;
}

// ---------------------------------------------------------------------------------------------
// fabric: a 2/2 twill of round threads in a tartan sett (warp and weft share the colour
// sequence), with fibre noise along each thread.

Image fabric() {
    const int size = 512, thread = 8, threads = size / thread;  // 64 threads each way
    // Tartan sett in threads, summing to 64 so the tile repeats.
    const struct { int count; Color color; } sett[] = {
        {14, Color(0.10f, 0.16f, 0.35f)}, {2, Color(0.85f, 0.75f, 0.25f)}, {14, Color(0.10f, 0.16f, 0.35f)},
        {10, Color(0.12f, 0.35f, 0.20f)}, {4, Color(0.70f, 0.12f, 0.12f)}, {10, Color(0.12f, 0.35f, 0.20f)},
        {2, Color(0.90f, 0.90f, 0.88f)},  {8, Color(0.70f, 0.12f, 0.12f)},
    };
    auto threadColor = [&](int i) {
        for (const auto& s : sett) {
            if (i < s.count) return s.color;
            i -= s.count;
        }
        return sett[0].color;
    };
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            const int i = x / thread, j = y / thread;  // warp (column) and weft (row) indices
            const float fx = ((x % thread) + 0.5f) / thread, fy = ((y % thread) + 0.5f) / thread;
            const bool warpOnTop = ((i + threads - j) % 4) < 2;
            // Across a thread it is round (shade by its normal); along it, it dips where it goes under.
            const float across = warpOnTop ? fx : fy, along = warpOnTop ? fy : fx;
            const float round = std::sqrt(std::max(0.0f, 1.0f - (2.0f * across - 1.0f) * (2.0f * across - 1.0f)));
            const int phase = (i + threads - j) % 4;
            const int run = warpOnTop ? 1 - phase : phase - 2;  // which of the float's two cells
            const float pos = (run + along) / 2.0f;  // 0..1 along the float of two cells
            const float dip = 0.75f + 0.25f * std::sin(float(kPi) * pos);
            Color c = warpOnTop ? threadColor(i) : threadColor(j);
            const float fibre = warpOnTop ? tileNoise(u * 1.0f, v, 256, 101) : tileNoise(u, v * 1.0f, 256, 103);
            c *= (0.55f + 0.45f * round) * dip * (1.0f + 0.12f * fibre);
            c *= 1.0f + 0.05f * tileFbm(u, v, 8, 3, 105);
            put(image, x, y, c);
        }
    return image;
}

}  // namespace

std::vector<NamedImage> generateTextureLibrary() {
    std::vector<NamedImage> library;
    library.push_back({"uvgrid.png", uvGrid()});
    library.push_back({"checker.png", checker()});
    library.push_back({"bricks.png", bricks()});
    library.push_back({"wood.png", wood()});
    library.push_back({"marble.png", marble()});
    library.push_back({"world.png", world()});
    library.push_back({"tiles.png", tiles()});
    library.push_back({"fabric.png", fabric()});
    return library;
}

// ---------------------------------------------------------------------------------------------
// Surface detail: the bricks' and tiles' relief as height fields g(x, y) in [0, 1] with their
// gradients in closed form (pixels of the 512 image), baked to heights and normals.

namespace {

struct Relief {
    float g;
    glm::vec2 grad;  // dg/dx, dg/dy per pixel
};

// smooth01(0, w, t) and its derivative.
void smoothWithSlope(float w, float t, float& value, float& slope) {
    if (t <= 0 || t >= w) {
        value = t <= 0 ? 0.0f : 1.0f;
        slope = 0;
        return;
    }
    const float s = t / w;
    value = s * s * (3 - 2 * s);
    slope = 6 * s * (1 - s) / w;
}

// A raised cell of size (w, h) with a joint of half-width `joint` and a bevel `bevel` wide, at
// the point (lx, ly) inside it; `top` is the cell's own height.
Relief cellRelief(float lx, float ly, float w, float h, float joint, float bevel, float top) {
    const float d[4] = {lx, w - lx, ly, h - ly};
    const glm::vec2 dd[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    int k = 0;
    for (int i = 1; i < 4; ++i)
        if (d[i] < d[k]) k = i;
    float value, slope;
    smoothWithSlope(bevel, d[k] - joint, value, slope);
    return {top * value, dd[k] * (top * slope)};
}

Relief bricksRelief(int x, int y) {
    const int size = 512, courses = 8, perCourse = 4;
    const float courseH = float(size) / courses, brickW = float(size) / perCourse;
    const int course = int((y + 0.5f) / courseH);
    const float shift = (course % 2) ? brickW * 0.5f : 0.0f;
    const float bx = std::fmod(x + 0.5f + shift, float(size));
    const int brick = int(bx / brickW);
    const float lx = bx - brick * brickW, ly = (y + 0.5f) - course * courseH;
    const float top = 0.75f + 0.25f * hash01(std::uint32_t(brick), std::uint32_t(course), 1);  // the colour's shade
    return cellRelief(lx, ly, brickW, courseH, 3.5f, 6.0f, top);
}

Relief tilesRelief(int x, int y) {
    const int size = 512, count = 4, tile = size / count;
    const float lx = (x % tile) + 0.5f, ly = (y % tile) + 0.5f;
    return cellRelief(lx, ly, float(tile), float(tile), 3.0f, 5.0f, 1.0f);
}

template <class Field>
void bake(const char* stem, Field field, DetailMaps& out) {
    constexpr int size = 512;
    HeightImage h;
    h.width = h.height = size;
    h.bits = 16;
    h.g.resize(std::size_t(size) * size);
    Image n(size, size);
    // Normal of (u, v) -> (u, v, s g) over a surface `kDetailBakeSize` across: per unit of u the
    // surface runs kDetailBakeSize and rises s dg/du = s size dg/dx.
    const float k = kDetailBakeScale / kDetailBakeSize * float(size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const Relief r = field(x, y);
            h.g[std::size_t(y) * size + std::size_t(x)] = r.g;
            const glm::vec3 nrm = glm::normalize(glm::vec3(-k * r.grad.x, -k * r.grad.y, 1));
            std::uint8_t* t = n.texel(x, y);
            for (int c = 0; c < 3; ++c) t[c] = std::uint8_t(std::lround((nrm[c] * 0.5f + 0.5f) * 255));
            t[3] = 255;
        }
    out.normals.push_back({std::string(stem) + "_normal.png", std::move(n)});
    out.heights.push_back({std::string(stem) + "_height.png", std::move(h)});
}

}  // namespace

DetailMaps generateDetailMaps() {
    DetailMaps maps;
    bake("bricks", bricksRelief, maps);
    bake("tiles", tilesRelief, maps);
    return maps;
}

}  // namespace texview
