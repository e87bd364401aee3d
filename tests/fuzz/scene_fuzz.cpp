// libFuzzer target: the scene loader, JSON text plus --set overrides (SPEC §5, §6).
//
// Input layout: the scene's JSON text, then any number of overrides, each introduced by a line
// "--set " (so a seed reads like a command line: `{...}\n--set render.shading=phong`).
// Properties checked beyond "no crash, no sanitizer report":
//   - a failure is one line that starts with the file's label;
//   - an accepted scene, saved with sceneToJson, loads again, and saving that gives the same text.
#include "fuzz_support.h"

#include <texview/scene.h>

#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string input(reinterpret_cast<const char*>(data), size);
    static const std::string kSet = "\n--set ";
    std::vector<std::string> overrides;
    std::size_t end = input.find(kSet);
    const std::string sceneText = input.substr(0, end);
    while (end != std::string::npos) {
        const std::size_t from = end + kSet.size();
        end = input.find(kSet, from);
        overrides.push_back(input.substr(from, end == std::string::npos ? std::string::npos : end - from));
    }

    const texview::Result<texview::Scene> scene = texview::parseScene(sceneText, "fuzz.json", "", overrides);
    if (!scene) {
        texview::fuzz::checkMessage(scene.error(), "fuzz.json: ");
        return 0;
    }
    const std::string saved = texview::sceneToJson(*scene);
    const texview::Result<texview::Scene> again = texview::parseScene(saved, "saved.json", "");
    if (!again) texview::fuzz::fail("a saved scene does not load again", again.error() + "\n" + saved);
    const std::string savedAgain = texview::sceneToJson(*again);
    if (savedAgain != saved) texview::fuzz::fail("saving a reloaded scene changes it", saved + "\n---\n" + savedAgain);
    for (const texview::Object& o : scene->objects) (void)texview::worldFromObject(o);
    return 0;
}
