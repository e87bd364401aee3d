// The viewer's shadow controls (SPEC §9, docs/scene-format.md "Shadows"): the toggle, the light's
// radius, the map's settings, and a window showing the cube map's six faces.
#include "viewer_gl.h"
#include "viewer_state.h"

#include <texview/image.h>

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace texview::app {

void Viewer::viewShadows(float sceneRadius) {
    Light& l = scene.light;
    if (ImGui::Checkbox("shadows", &l.shadows)) markDirty();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("the light casts shadows: a cube shadow map, drawn again only when the light or an object moves");
    if (!l.shadows) return;
    // The light's radius: 0 is a point (hard shadows), more softens them (PCSS).
    const float most = std::max(0.05f * sceneRadius, 0.5f);
    if (ImGui::SliderFloat("radius##light", &l.radius, 0, most, l.radius == 0 ? "0 (a point)" : "%.3f")) {
        l.radius = std::max(0.0f, l.radius);  // a typed value is not clamped
        markDirty();
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("the light's radius: 0 gives hard shadows, more a penumbra (PCSS)");
    if (!ImGui::TreeNodeEx("shadow map")) return;
    ShadowSettings& s = scene.render.shadow;
    {
        // "auto" first: the resolution fitted to the view (texview/shadow_fit.h), then the fixed ones.
        const int sizes[] = {256, 512, 1024, 2048, 4096};
        char label[48];
        if (s.autoResolution)
            std::snprintf(label, sizeof label, "auto (now %d)", renderer.shadowMapResolution());
        else
            std::snprintf(label, sizeof label, "%d", s.resolution);
        if (ImGui::BeginCombo("resolution", label)) {
            if (ImGui::Selectable("auto: fitted to the view (256 to 2048)", s.autoResolution)) {
                s.autoResolution = true;
                markDirty();
            }
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("a texel about a pixel at the shadowed surfaces nearest the camera; drawn again only when that changes 2x");
            for (int k = 0; k < 5; ++k) {
                char item[48];
                std::snprintf(item, sizeof item, "%d (%d MiB)", sizes[k], int(6ll * sizes[k] * sizes[k] * 4 >> 20));
                if (ImGui::Selectable(item, !s.autoResolution && sizes[k] == s.resolution)) {
                    s.resolution = sizes[k];
                    s.autoResolution = false;
                    markDirty();
                }
            }
            ImGui::EndCombo();
        }
    }
    int filter = int(s.filter);
    if (ImGui::Combo("filter##shadow", &filter, "pcf\0poisson\0")) {
        s.filter = ShadowFilter(std::clamp(filter, 0, 1));
        markDirty();
    }
    if (l.radius == 0) {
        int half = (s.kernel - 1) / 2;
        char kernelText[32];
        std::snprintf(kernelText, sizeof kernelText, "%d texels", s.kernel);
        if (ImGui::SliderInt("kernel", &half, 0, (kMaxShadowKernel - 1) / 2, kernelText)) {
            s.kernel = 2 * std::clamp(half, 0, (kMaxShadowKernel - 1) / 2) + 1;
            markDirty();
        }
    } else {
        ImGui::TextDisabled("kernel: sized by the penumbra (PCSS)");
    }
    const auto texels = [&](const char* label, float& v, const char* tip) {
        if (ImGui::SliderFloat(label, &v, 0, 8, "%.2f texels")) {
            v = std::clamp(v, 0.0f, kMaxShadowBias);
            markDirty();
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tip);
    };
    texels("bias", s.bias, "constant depth bias; 0 shows shadow acne");
    texels("slope bias", s.slopeBias, "bias times tan(angle between the normal and the light)");
    texels("normal offset", s.normalOffset, "the lookup moved along the surface normal; too much detaches shadows (peter-panning)");
    if (ImGui::Button("Defaults##shadow")) {
        s = ShadowSettings{};
        markDirty();
    }
    ImGui::SameLine();
    ImGui::Checkbox("show the map's faces", &showShadowFaces);
    ImGui::Text("map drawn %d times, %d texels a side", renderer.shadowMapRenders(), renderer.shadowMapResolution());
    ImGui::TreePop();
}

void Viewer::drawShadowFaces() {
    const int renders = renderer.shadowMapRenders();
    if (renders != shadowFacesRenders) {
        destroyTexture(shadowFacesTexture);
        const Image faces = renderer.shadowMapImage(1024);
        shadowFacesTexture = faces.width > 0 ? createTexture(faces) : 0;
        shadowFacesRenders = renders;
    }
    ImGui::SetNextWindowSize(ImVec2(520 * uiScale, 430 * uiScale), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Shadow map faces", &showShadowFaces)) {
        ImGui::End();
        return;
    }
    if (!scene.light.shadows || shadowFacesTexture == 0) {
        ImGui::TextDisabled("turn the light's shadows on to draw a map");
    } else {
        ImGui::TextDisabled("+Y above; -X +Z +X -Z; -Y below. White near the light, black far, red: nothing");
        const float w = ImGui::GetContentRegionAvail().x;
        ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(shadowFacesTexture)), ImVec2(w, w * 0.75f));
    }
    ImGui::End();
}

}  // namespace texview::app
