#pragma once
// Models opened directly (issue 28): the formats the loaders take, the assimp reader's in-memory
// entry, and the scene made around a model for `texview MODEL` and `texview render MODEL`.
// docs/models.md says what each format brings and what is refused before assimp sees it.
#include <texview/model.h>
#include <texview/result.h>
#include <texview/scene.h>

#include <string>
#include <vector>

namespace texview {

// The extensions, lower case with the dot, that open as a model: ".obj" (tinyobjloader) and the
// formats read through assimp (".ply", ".stl", ".off", ".gltf", ".glb", ".dae", ".3ds", ".fbx").
const std::vector<std::string>& modelExtensions();
// path's extension is one of them, in any letter case.
bool isModelPath(const std::string& path);

// One of assimp's formats from bytes in memory: `ext` (".ply", ".glb", ...) names the format and
// `label` the file in messages. External buffers and textures are not read (a .gltf must embed
// its buffers as data URIs). The same checks and caps as loadModel; the fuzz target reads this way.
Result<Model> parseModelBytes(const std::string& bytes, const std::string& ext, const std::string& label,
                              float creaseDeg = 60);

// The scene made around a model: the model as a mesh object at the place its file gives it, a
// neutral ground under it, the camera framed on its bounds from a three-quarter view (Blender's
// default camera direction), the light beside and above the camera, a neutral grey background.
// `overrides` are --set strings, applied as to a scene file. Errors name the model file.
Result<Scene> sceneAroundModel(const std::string& path, const std::vector<std::string>& overrides = {});

// A model (isModelPath) through sceneAroundModel, anything else through loadScene; a file that is
// neither a scene nor a model says so ("x.bin: neither a scene file (JSON) nor a model (...)").
Result<Scene> openSceneOrModel(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace texview
