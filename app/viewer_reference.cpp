#include "viewer_reference.h"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iterator>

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
    truthReadySamples_ = 0;
    truthShownSamples_ = 0;
    worker_ = std::thread([this, tiles] {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < tiles && !cancel_; ++i) {
            caster_->castTile(i, refFrame_);
            tileDone_[std::size_t(i)].store(true, std::memory_order_release);
            tilesDone_.fetch_add(1, std::memory_order_release);
        }
        castMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        refineTruth(tiles);
    });
}

// The ground truth, level after level, on the worker thread: a level shows only when it is whole.
void ReferenceView::refineTruth(int tiles) {
    const auto t0 = std::chrono::steady_clock::now();
    truthCast_.frame.resize(refFrame_.width, refFrame_.height);
    truthCast_.mixed.assign(std::size_t(refFrame_.width) * std::size_t(refFrame_.height), 0);
    for (int n : kTruthLevels) {
        for (int i = 0; i < tiles; ++i) {
            if (cancel_) return;
            caster_->castTile(i, truthCast_.frame, n, &truthCast_.mixed, &cancel_);
        }
        truthCast_.samplesPerAxis = n;
        truthMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const std::lock_guard<std::mutex> lock(truthMutex_);
        std::swap(truthCast_, truthReady_);
        truthCast_.frame.resize(refFrame_.width, refFrame_.height);
        truthCast_.mixed.resize(truthReady_.mixed.size());
        truthReadySamples_.store(n, std::memory_order_release);
    }
}

std::string ReferenceView::compose(const Scene& scene, const View& view, Framebuffer& frame) {
    std::string logLine;
    if (split_) {
        Scene b = scene;
        b.render.shading = right_.shading;
        b.render.texcoords = right_.texcoords;
        b.render.span = right_.span;
        b.render.filter = right_.filter;
        b.render.maxAnisotropy = right_.maxAnisotropy;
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
        error_ = measureError(frame, refFrame_);
        const int shownBefore = truthShownSamples_;
        if (const int n = truthReadySamples_.load(std::memory_order_acquire); n != truthShownSamples_) {
            const std::lock_guard<std::mutex> lock(truthMutex_);
            std::swap(truthReady_, truthShown_);
            truthShownSamples_ = n;
            truthReadySamples_.store(n, std::memory_order_release);
        }
        const bool newLevel = truthShownSamples_ != shownBefore;
        if (truthShownSamples_ > 0) seenError_ = measureError(frame, truthShown_);
        if (newLevel && truthShownSamples_ == kTruthLevels[std::size(kTruthLevels) - 1]) {
            char line[200];
            std::snprintf(line, sizeof line,
                          "ground truth: %d rays a pixel in %.0f ms; what the user sees: PSNR %.2f dB (%.2f dB without "
                          "silhouettes)",
                          truthShownSamples_ * truthShownSamples_, truthMs_.load(), seenError_.psnrAll,
                          seenError_.psnrInterior);
            logLine = line;
        }
        if (!done_) {
            done_ = true;
            referenceMs_ = castMs_;
            char line[160];
            std::snprintf(line, sizeof line, "reference view: cast in %.0f ms, PSNR %.2f dB (%.2f dB without silhouettes)",
                          referenceMs_, error_.psnrAll, error_.psnrInterior);
            logLine = line;
        }
    }
    // Finished tiles show the difference (or the reference); the rest still show the frame. Once
    // a level of the truth is whole, the truth takes the reference's place where chosen.
    const bool showTruth = finished && heatAgainstTruth_ && truthShownSamples_ > 0;
    const Framebuffer& against = showTruth ? truthShown_.frame : refFrame_;
    const Image heat = heatMap_ && finished ? errorHeatMap(frame, against) : Image();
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
                    frame.color[i] = against.color[i];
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
    ImGui::Checkbox("against the ground truth (else the one-ray reference)", &heatAgainstTruth_);
    ImGui::Checkbox("Split view (F6)", &split_);
    if (!split_) return;
    ImGui::SliderFloat("wiper ([ ])", &wiper_, 0.0f, 1.0f, "%.2f");
    ImGui::TextUnformatted("right of the wiper:");
    combo("shading##split", right_.shading, {Shading::Flat, Shading::Gouraud, Shading::Phong});
    combo("texcoords##split", right_.texcoords, {TexCoordMode::Affine, TexCoordMode::Subdivided, TexCoordMode::Perspective});
    if (right_.texcoords == TexCoordMode::Subdivided) ImGui::SliderInt("span##split", &right_.span, 1, 64);
    combo("filter##split", right_.filter, {Filter::Nearest, Filter::Bilinear, Filter::Trilinear, Filter::Anisotropic});
    if (right_.filter == Filter::Anisotropic) {
        ImGui::SliderInt("max anisotropy##split", &right_.maxAnisotropy, 1, kMaxAnisotropy, "%d probes", ImGuiSliderFlags_Logarithmic);
        right_.maxAnisotropy = std::clamp(right_.maxAnisotropy, 1, kMaxAnisotropy);
    }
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
    ImGui::TextWrapped("geometry error (against the one-ray reference): PSNR %.2f dB, %.2f dB without silhouettes",
                error_.psnrAll, error_.psnrInterior);
    ImGui::TextWrapped("off by > 8/255: %.2f%% of pixels (%.2f%% inside)", 100 * error_.overAll, 100 * error_.overInterior);
    const int n = truthShownSamples_;
    if (n == 0) {
        ImGui::TextWrapped("what the user sees (against the ground truth): casting 1 ray a pixel");
        return;
    }
    const bool last = n == kTruthLevels[std::size(kTruthLevels) - 1];
    ImGui::TextWrapped("what the user sees (against the ground truth, %d rays a pixel%s): PSNR %.2f dB, %.2f dB without "
                "silhouettes",
                n * n, last ? "" : ", refining", seenError_.psnrAll, seenError_.psnrInterior);
    ImGui::TextWrapped("off by > 8/255: %.2f%% of pixels (%.2f%% inside); truth %.0f ms so far", 100 * seenError_.overAll,
                100 * seenError_.overInterior, truthMs_.load());
}

}  // namespace texview::app
