#include "viewer_reference.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstring>

namespace texview::app {
namespace {

// What the reference depends on: everything but the rasterizer's methods (shading model,
// texture-coordinate interpolation, tessellation), so switching those keeps the finished cast.
std::string referenceKey(Scene s, const View& view) {
    s.camera = view.camera;
    s.render.width = view.width;
    s.render.height = view.height;
    const RenderSettings d;
    s.render.shading = d.shading;
    s.render.texcoords = d.texcoords;
    s.render.span = d.span;
    s.render.threads = 0;
    s.render.lodTolerancePx = d.lodTolerancePx;
    for (Object& o : s.objects) o.segments = 3, o.autoSegments = false;
    return sceneToJson(s) + "\n" + s.sourceDir;
}

template <class E>
bool combo(const char* label, E& value, std::initializer_list<E> values) {
    bool changed = false;
    if (ImGui::BeginCombo(label, toString(value))) {
        for (E v : values)
            if (ImGui::Selectable(toString(v), v == value)) value = v, changed = true;
        ImGui::EndCombo();
    }
    return changed;
}

}  // namespace

ReferenceView::ReferenceView() {
    right_.shading = Shading::Gouraud;  // a first comparison worth seeing: Phong | Gouraud
}

ReferenceView::~ReferenceView() { stop(); }

void ReferenceView::stop() {
    cancel_ = true;
    if (worker_.joinable()) worker_.join();
    cancel_ = false;
}

void ReferenceView::setReference(bool on) {
    reference_ = on;
    if (!on) {
        stop();
        key_.clear();
        done_ = false;
    }
}

void ReferenceView::moveWiper(float delta) { wiper_ = std::clamp(wiper_ + delta, 0.0f, 1.0f); }

// One background thread casts the tiles in order; the viewer's own thread keeps drawing.
void ReferenceView::start(const Scene& scene, const View& view) {
    stop();
    caster_ = std::make_unique<ReferenceCaster>(scene, view);
    caster_->takeMessages();  // a missing texture is reported by the engine's own frame
    refFrame_.resize(view.width, view.height);
    const int tiles = caster_->tileCount();
    tileDone_ = std::make_unique<std::atomic<bool>[]>(std::size_t(tiles));
    for (int i = 0; i < tiles; ++i) tileDone_[std::size_t(i)] = false;
    tilesDone_ = 0;
    done_ = false;
    worker_ = std::thread([this, tiles] {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < tiles && !cancel_; ++i) {
            caster_->castTile(i, refFrame_);
            tileDone_[std::size_t(i)].store(true, std::memory_order_release);
            tilesDone_.fetch_add(1, std::memory_order_release);
        }
        castMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    });
}

std::string ReferenceView::compose(const Scene& scene, const View& view, Framebuffer& frame) {
    std::string logLine;
    if (split_) {
        Scene b = scene;
        b.render.shading = right_.shading;
        b.render.texcoords = right_.texcoords;
        b.render.span = right_.span;
        b.render.filter = right_.filter;
        b.render.textures = right_.textures;
        rightRenderer_.render(b, view, rightFrame_);
        rightRenderer_.takeMessages();
        const int cut = int(std::lround(wiper_ * float(frame.width)));
        for (int y = 0; y < frame.height; ++y) {
            const std::size_t row = std::size_t(y) * std::size_t(frame.width);
            std::memcpy(&frame.color[row + std::size_t(cut)], &rightFrame_.color[row + std::size_t(cut)],
                        std::size_t(frame.width - cut) * sizeof(std::uint32_t));
            if (cut > 0 && cut < frame.width) frame.color[row + std::size_t(cut)] = 0xffffffffu;  // the wiper
        }
        frame.invalidateTiles();  // written outside render(): the next frame redraws every tile
    }
    if (!reference_) return logLine;

    const std::string key = referenceKey(scene, view);
    if (key != key_ || refFrame_.width != frame.width || refFrame_.height != frame.height) {
        key_ = key;
        start(scene, view);
    }
    const int tiles = caster_->tileCount();
    const bool finished = tilesDone_.load(std::memory_order_acquire) == tiles;
    if (finished) {
        if (worker_.joinable()) worker_.join();
        error_ = measureError(frame, refFrame_);
        if (!done_) {
            done_ = true;
            referenceMs_ = castMs_;
            char line[160];
            std::snprintf(line, sizeof line, "reference view: cast in %.0f ms, PSNR %.2f dB (%.2f dB without silhouettes)",
                          referenceMs_, error_.psnrAll, error_.psnrInterior);
            logLine = line;
        }
    }
    // Finished tiles show the difference (or the reference); the rest still show the frame.
    const Image heat = heatMap_ && finished ? errorHeatMap(frame, refFrame_) : Image();
    frame.invalidateTiles();  // the tiles below are written outside render()
    const int tilesX = (frame.width + ReferenceCaster::kTileSize - 1) / ReferenceCaster::kTileSize;
    for (int t = 0; t < tiles; ++t) {
        if (!tileDone_[std::size_t(t)].load(std::memory_order_acquire)) continue;
        const int x0 = (t % tilesX) * ReferenceCaster::kTileSize, y0 = (t / tilesX) * ReferenceCaster::kTileSize;
        const int x1 = std::min(x0 + ReferenceCaster::kTileSize, frame.width);
        const int y1 = std::min(y0 + ReferenceCaster::kTileSize, frame.height);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const std::size_t i = frame.index(x, y);
                if (!heatMap_) {
                    frame.color[i] = refFrame_.color[i];
                } else if (finished) {
                    std::memcpy(&frame.color[i], &heat.rgba[4 * i], 4);
                } else {  // still casting: the reference itself, so the progress is visible
                    frame.color[i] = refFrame_.color[i];
                }
            }
    }
    return logLine;
}

void ReferenceView::drawControls() {
    if (!ImGui::CollapsingHeader("Compare", ImGuiTreeNodeFlags_DefaultOpen)) return;
    bool ref = reference_;
    if (ImGui::Checkbox("Reference view (F5)", &ref)) setReference(ref);
    ImGui::SameLine();
    ImGui::Checkbox("heat map (F7)", &heatMap_);
    ImGui::Checkbox("Split view (F6)", &split_);
    if (!split_) return;
    ImGui::SliderFloat("wiper ([ ])", &wiper_, 0.0f, 1.0f, "%.2f");
    ImGui::TextUnformatted("right of the wiper:");
    combo("shading##split", right_.shading, {Shading::Flat, Shading::Gouraud, Shading::Phong});
    combo("texcoords##split", right_.texcoords, {TexCoordMode::Affine, TexCoordMode::Subdivided, TexCoordMode::Perspective});
    if (right_.texcoords == TexCoordMode::Subdivided) ImGui::SliderInt("span##split", &right_.span, 1, 64);
    combo("filter##split", right_.filter, {Filter::Nearest, Filter::Bilinear, Filter::Trilinear});
    ImGui::Checkbox("textures##split", &right_.textures);
}

void ReferenceView::drawStats(double engineMs) const {
    if (!reference_) return;
    if (!caster_) return;
    const int tiles = caster_->tileCount();
    const int doneTiles = tilesDone_.load(std::memory_order_acquire);
    if (doneTiles < tiles) {
        ImGui::Text("reference       casting %d%%", tiles ? 100 * doneTiles / tiles : 0);
        return;
    }
    ImGui::Text("reference       %7.0f ms   engine %.2f ms", referenceMs_, engineMs);
    ImGui::Text("PSNR %.2f dB, %.2f dB without silhouettes", error_.psnrAll, error_.psnrInterior);
    ImGui::Text("off by > 8/255: %.2f%% of pixels (%.2f%% inside)", 100 * error_.overAll, 100 * error_.overInterior);
}

}  // namespace texview::app
