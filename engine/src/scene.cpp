// The scene model: the object transform, the enum spellings and the float text of messages.
// Reading and writing JSON live in scene_json.cpp, --set in scene_overrides.cpp, the rules every
// scene must meet in scene_validate.cpp.
#include <texview/scene.h>

#include <texview/model.h>

#include "scene_tables.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cstdio>
#include <cstdlib>

namespace texview {

using namespace detail;

glm::mat4 worldFromObject(const Object& object) {
    const glm::vec3 r = glm::radians(object.rotationDeg);
    glm::mat4 m = glm::translate(glm::mat4(1), object.position);
    m = glm::rotate(m, r.z, glm::vec3(0, 0, 1));
    m = glm::rotate(m, r.y, glm::vec3(0, 1, 0));
    m = glm::rotate(m, r.x, glm::vec3(1, 0, 0));
    m = glm::scale(m, object.scale);
    // A mesh's object space is its file, turned z-up as its "up" says when it was read, fitted into
    // [-1,1]^3 (texview/model.h): drawn where the file puts it. The turn is in the model itself.
    if (object.shape == Shape::Mesh && object.model) m = m * object.model->fileFromObject();
    return m;
}

const char* toString(Shape v) { return spell(kShapes, v); }
const char* toString(Shading v) { return spell(kShadings, v); }
const char* toString(TexCoordMode v) { return spell(kTexCoordModes, v); }
const char* toString(Filter v) { return spell(kFilters, v); }
const char* toString(DebugView v) { return spell(kDebugViews, v); }
const char* toString(Projection v) { return spell(kProjections, v); }
const char* toString(TextureType v) { return spell(kTextureTypes, v); }
const char* toString(ProceduralFunction v) { return spell(kFunctions, v); }
const char* toString(BumpMode v) { return spell(kBumpModes, v); }
const char* toString(ShadowFilter v) { return spell(kShadowFilters, v); }
const char* toString(HeightMode v) { return spell(kHeightModes, v); }

namespace detail {

std::string floatText(float f) {
    char buf[32];
    for (int precision = 6; precision <= 9; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, double(f));
        if (std::strtof(buf, nullptr) == f) break;
    }
    return buf;
}

}  // namespace detail

}  // namespace texview
