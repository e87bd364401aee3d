#include "outputs.h"

#include <texview/fileio.h>
#include <texview/model.h>
#include <texview/texture.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include <sys/stat.h>

namespace texview::app {

std::vector<InputFile> sceneInputs(const Scene& scene, const std::string& scenePath) {
    std::vector<InputFile> inputs{{scenePath, "the scene file"}};
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const TextureDesc& t = scene.objects[i].texture;
        if (t.type != TextureType::Image) continue;
        const std::string resolved = TextureLibrary::resolve(t.image, scene.sourceDir);
        if (!resolved.empty()) inputs.push_back({resolved, "objects[" + std::to_string(i) + "].texture.image"});
    }
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {  // a mesh's OBJ file
        const Object& o = scene.objects[i];
        if (o.shape != Shape::Mesh || !o.model) continue;
        const std::string field = "objects[" + std::to_string(i) + "].file";
        inputs.push_back({o.model->path, field});
        // Its MTL files and their textures (issue 29 D2): inputs as much as the OBJ.
        for (const std::string& mtl : o.model->mtlFiles) inputs.push_back({mtl, field + "'s material library"});
        for (const ModelMaterial& m : o.model->materials)
            if (!m.mapKdPath.empty())
                inputs.push_back({m.mapKdPath, field + "'s texture (map_Kd of material " + oneLine(m.name) + ")"});
    }
    return inputs;
}

bool sameFile(const std::string& a, const std::string& b) {
    struct stat sa {}, sb {};
    if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    namespace fs = std::filesystem;
    std::error_code ea, eb;
    const fs::path pa = fs::weakly_canonical(fs::absolute(a, ea), ea), pb = fs::weakly_canonical(fs::absolute(b, eb), eb);
    return !ea && !eb && pa == pb;
}

std::string outputIsInput(const std::string& out, const std::vector<InputFile>& inputs) {
    if (out.empty() || out == "-") return "";
    for (const InputFile& in : inputs)
        if (!in.path.empty() && sameFile(out, in.path)) return "cannot write " + oneLine(out) + ": it is " + in.role;
    return "";
}

std::string pngOnly(const std::string& out, const char* who) {
    if (out == "-") return "";
    std::string ext = std::filesystem::path(out).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext.empty() || ext == ".png") return "";
    return "cannot write " + oneLine(out) + ": " + who + " writes PNG only (name it .png)";
}

}  // namespace texview::app
