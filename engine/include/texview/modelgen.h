#pragma once
// The generator of the model library in assets/models (as texgen.h is for assets/textures): plain
// functions that build polygon meshes and write them as OBJ and MTL text. Deterministic: the same
// bytes every run, so a test can compare the committed files with a fresh generation.
#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace texview {

// A polygon mesh as an OBJ file holds it. Faces wind counter-clockwise seen from outside and index
// `positions`; where the mesh has `uvs` or `normals` there is one per position, under the same index.
struct GenMesh {
    struct Group {
        std::string name;
        std::string material;    // the MTL's newmtl name, or "" for none
        std::size_t firstFace = 0, faceCount = 0;
    };
    std::vector<glm::vec3> positions;
    std::vector<glm::vec2> uvs;      // empty, or one per position
    std::vector<glm::vec3> normals;  // empty, or one per position
    std::vector<std::uint32_t> corners;   // every face's position indices, face after face
    std::vector<std::uint8_t> faceSizes;  // corners of each face (3 or more)
    std::vector<Group> groups;            // cover the faces in order; empty: one unnamed group

    std::size_t faceCount() const { return faceSizes.size(); }
    std::size_t triangleCount() const;  // after fan triangulation
};

// Newell's teapot (1975) from its 32 bicubic Bézier patches (306 control points, public domain),
// z up, standing on z = 0: each patch cut into cellsPerPatch² quads, vertices on shared patch
// edges welded, the quads that collapse at the lid's and the bottom's centres reduced to triangles.
// Positions only: no texture coordinates and no normals, as a scanned statue comes.
GenMesh utahTeapot(int cellsPerPatch);

// A (p,q) torus knot tube (p turns around the axis, q through the hole), of `along` × `around`
// quads with texture coordinates (u along the tube, repeated so that texels are about square; v
// once around it) and exact normals. The seams are vertex splits: the first ring and column are
// repeated with u or v = the end value.
GenMesh torusKnot(int p, int q, int along, int around);

// A unit sphere built from a cube of cellsPerEdge² quads a face (12·cellsPerEdge² triangles), its
// radius displaced by fractal noise (about ±8 %), welded, with area-weighted vertex normals.
GenMesh displacedSphere(int cellsPerEdge);
// cellsPerEdge for about `triangles` triangles (at least 1).
int displacedSphereCells(double triangles);

// A small house of boxes and a pentagonal prism, in five groups (walls, roof, chimney, door,
// windows) that carry two materials, "walls" and "roof". Polygons of 4 and 5 corners.
GenMesh twoMaterialHouse();

// The mesh as OBJ text: `header` as comment lines, `mtllib` when given, then v, vt, vn and the
// groups' g, usemtl and f lines. Numbers are written with at most 5 decimals. The meshes are built
// z-up (SPEC §1) and written y-up, as Blender exports an OBJ (its default "Y up, -Z forward"): a
// position or normal (x, y, z) is the line `v x z -y`, so an OBJ reader's default (y-up, texview's
// "up": "y" included) stands the model upright and reads back the very same numbers.
std::string objText(const GenMesh& mesh, const std::string& header, const std::string& mtllib);

struct NamedFile {
    std::string name;  // file name inside assets/models, e.g. "teapot.obj"
    std::string text;
};

// teapot.obj, knot.obj + knot.mtl, house.obj + house.mtl (docs/models.md describes each).
std::vector<NamedFile> generateModelLibrary();
// displaced_sphere.obj with about `triangles` triangles (not committed: 1 M triangles are ~70 MB).
NamedFile generateDisplacedSphere(double triangles);

}  // namespace texview
