#pragma once
// A model read from an OBJ file (SPEC §5 "Added for meshes"): its triangles at full resolution,
// the materials of its MTL file, and the simplified levels "auto" draws (docs/scene-format.md).
//
// Object space of a model is the file's fitted into [-1,1]^3: p = (file - centre) / halfExtent,
// centre the bounding box's and halfExtent its largest half side, "file" meaning the file's
// coordinates turned into the scene's z-up (SPEC §1) first: a y-up file (`up` 'y', every OBJ by
// default, as Blender writes them) is read as (x, -z, y), as Blender imports it, so object space
// is z-up whatever the file's convention, as it is for a primitive. Every projection, solid
// texture, bump and level error reads that space, so they mean the same on a mesh as on a
// primitive; worldFromObject() of a mesh object multiplies in fileFromObject(), so the model is
// drawn at the size and place the file gives it.
#include <texview/mesh.h>
#include <texview/result.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace texview {

// One material of the MTL file, as the scene's Material and TextureDesc read it when the object
// gives none: color = Kd, ks = the largest component of Ks, shininess = Ns (ka and kd stay the
// scene defaults, 1 and 0.8, so a model is lit like a primitive of the same colour). `illum` 0
// and 1 and a highlight that Ns 0 or no Ns makes shapeless are read as docs/models.md says
// ("MTL files as other tools write them"); a material no MTL file defines is the light grey below.
struct ModelMaterial {
    std::string name;               // as in `usemtl`, outer spaces trimmed; "" for faces before any usemtl
    glm::vec3 kd{0.8f, 0.8f, 0.8f};
    glm::vec3 ks{0, 0, 0};
    float ns = 32;
    std::string mapKd;              // `map_Kd`'s file name as written (options removed)
    std::string mapKdPath;          // that found as docs/models.md says, or "" (none, or not found: the placeholder draws)
    glm::vec2 mapScale{1, 1};       // map_Kd's -s and -o as texture.scale and texture.offset read them
    glm::vec2 mapOffset{0, 0};      // (SPEC §4: v down the image, so -o's v is turned around)
    std::string mapKdWhere;         // "MTL:LINE" of the map_Kd, for messages about the image
    // Surface detail from the MTL file (SPEC §8, docs/models.md): found as map_Kd is, "" if none
    // (or not found: a warning). A scene's own normal_map or height_map replaces them.
    std::string normalMapPath;      // `norm`, or a `map_Bump` whose name says normal map
    float normalStrength = 1;       // its -bm
    std::string heightMapPath;      // `map_Bump`/`bump` (mode bump), else `disp` (mode displace)
    float heightScale = 0.05f;      // 0.05 * -bm for map_Bump; the default for disp
    HeightMode heightMode = HeightMode::Bump;
    bool missing = false;           // named by usemtl but defined by no MTL file read: draws light grey
    bool defined = false;           // read from an MTL file (else the default below draws)
};

// What a model's faces draw with where no MTL file defines their material (no mtllib, a missing
// MTL file, an undefined usemtl name, faces before any usemtl) and the scene gives none: a
// neutral light grey with a soft highlight, as Blender's default material.
constexpr float kModelDefaultGrey = 0.8f;
constexpr float kModelDefaultKs = 0.2f;
constexpr float kModelDefaultShininess = 16;

// One material's triangles of one level, with their own vertices (split at UV seams, creases and
// material boundaries), in vertex-cache and vertex-fetch order. Positions in object space.
struct ModelPart {
    Mesh mesh;
    std::uint32_t material = 0;     // index into Model::materials
};

struct ModelLevel {
    std::vector<ModelPart> parts;   // one per material that has triangles, in material order
    // Largest distance, object units, between this level's surface and the file's (meshopt's
    // error summed along the chain; 0 at level 0).
    float errorObject = 0;
    std::size_t triangles = 0;
};

struct Model {
    std::string path;               // the file as resolved and read
    std::string textureDir;         // the OBJ's folder, where map_Kd names resolve first
    std::vector<std::string> mtlFiles;  // the MTL files read, as found
    float creaseDeg = 60;           // computed normals are split where faces meet at more than this
    char up = 'z';                  // the up axis the file was read with ('y': turned into z-up)
    std::vector<ModelMaterial> materials;  // never empty: a default one when the file names none
    // levels[0] is the file as it is; each next one about half the triangles of the one before.
    std::vector<ModelLevel> levels;
    glm::vec3 centre{0, 0, 0};      // of the file's bounding box, file units turned z-up
    float halfExtent = 1;           // its largest half side, file units (1 for a flat point)
    bool hasUvs = false;            // every face had texture coordinates
    bool hasNormals = false;        // every face had vertex normals (else some were computed)
    // Some edge (between positions equal in value) has one triangle: a hole, a single sheet. Such
    // a model is drawn two-sided under "sides": "auto" (drawsTwoSided).
    bool open = false;
    // Problems that still let it draw, each "FILE:LINE: what" (a missing MTL file or texture),
    // at most kMaxModelWarnings and then one line that counts the rest.
    std::vector<std::string> warnings;

    // The file's triangles: level 0's, every part.
    std::size_t triangleCount() const { return levels.empty() ? 0 : levels[0].triangles; }
    // The file at full resolution, every material in one mesh: levels[0]'s parts concatenated
    // in part order (their vertices and triangles in that order, closed). Built on each call, a
    // copy for tests and tools: a model holds level 0 once, and the renderer, the reference, the
    // shadow map and the displacement read its parts (a stored copy was 32 MB of the 1 M-triangle
    // model, docs/performance.md).
    Mesh fullMesh() const;
    // The material of each triangle of fullMesh(), an index into materials.
    std::vector<std::uint32_t> triangleMaterials() const;
    // file (turned z-up) = centre + halfExtent * p
    glm::mat4 fileFromObject() const;
};

// The Object one part of a mesh object draws as: the object with the part's MTL material where
// the scene gives it none and an MTL file defines one (color = Kd, ks = max Ks, shininess = Ns;
// faces of no MTL material keep the object's, the scene default), and the part's map_Kd where
// the scene gives no texture (texture.image the resolved path; "" for a missing one, which
// draws the placeholder: it was warned about at load; scale and offset from map_Kd's -s and -o).
// Faces of no MTL material draw the light grey above where the scene gives no material. A model without texture coordinates
// draws the `uv` projection as `box`. The renderer and the reference both draw parts this way.
struct Object;
Object meshPartObject(const Object& object, const Model& model, const ModelPart& part);
// The same into `out`, reusing its storage (the renderer's steady frame allocates nothing).
void meshPartObject(const Object& object, const Model& model, const ModelPart& part, Object& out);

// Largest MTL file read (a file of 100 000 materials is about 10 MB).
constexpr std::size_t kMaxMtlFileBytes = std::size_t(64) << 20;

// Warnings kept per model: the rest are counted in one last line.
constexpr std::size_t kMaxModelWarnings = 20;

// Whether the rasterizer and the reference draw this mesh object's back faces (lit with the
// flipped normal): "sides" 2, or "auto" on an open model. Else back faces are culled.
bool drawsTwoSided(const Object& object);

// Largest OBJ file read (a 16 M triangle file is about 600 MB; 2 GB of faces is refused unread).
constexpr std::size_t kMaxModelFileBytes = std::size_t(1) << 30;

// "OBJ: MTL:LINE: map_Kd NAME" for the material whose texture is `resolvedImage`, or "OBJ" if
// none: what a message about that image names instead of the scene's texture field.
std::string modelTextureSource(const Model& model, const std::string& resolvedImage);

// Reads an OBJ file and the MTL files it names. Errors read "FILE:LINE: what is wrong", or
// "FILE: what" for the whole file: an index out of range, a NaN or infinite coordinate, a face of
// fewer than 3 vertices, binary data, an empty file, a FIFO or anything not a regular file (the
// OBJ or an MTL file it names; an MTL file over kMaxMtlFileBytes too), more
// triangles than a frame may hold (kMaxSceneTriangles, counted before anything is built).
// `up` is the file's up axis (an Object's "up"): 'y' turns its positions and normals +90 degrees
// about x, exactly ((x, y, z) -> (x, -z, y)), before anything is built from them; 'z' keeps them.
Result<Model> loadModel(const std::string& path, float creaseDeg = 60, char up = 'z');
// The same from text already in memory (`label` names it in messages; MTL files and textures
// resolve against `dir`). The fuzz target reads this way.
Result<Model> parseModel(const std::string& text, const std::string& label, const std::string& dir,
                         float creaseDeg = 60, char up = 'z');

// loadModel through a process-wide cache keyed by the path, the crease angle, the up axis and
// the file's modification time and size: while any scene holds a model, loading the same
// unchanged file again returns that same model. Thread-safe.
Result<std::shared_ptr<const Model>> loadModelCached(const std::string& path, float creaseDeg = 60, char up = 'z');

// The project's model folder: $TEXVIEW_ASSETS/models if set, else the source tree's assets/models.
std::string modelLibraryDir();
// `name` (a scene's "file") resolved as a texture image is: against sceneDir, then
// modelLibraryDir(); "" if neither has anything by that name.
std::string resolveModelPath(const std::string& name, const std::string& sceneDir);
// The up axis a mesh file is read with when its object gives no "up": 'y' for OBJ, which Blender
// and most exporters write y-up; 'z' for the formats whose loader turns their declared axis into
// the scene's (glTF, Collada, FBX, 3DS) and for PLY, STL and OFF (Blender's PLY and STL
// exporters and CAD tools write z-up).
char defaultUpAxis(const std::string& file);

// The level "auto" draws: the coarsest whose error, times `worldScale` (world units per object
// unit: the largest axis of worldFromObject, fit included) and seen from `distance` (world
// units), projects under tolerancePx at focalPx pixels per unit of depth.
std::size_t modelLevelFor(const Model& model, float worldScale, float distance, float focalPx, float tolerancePx);

}  // namespace texview
