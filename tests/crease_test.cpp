// The crease angle of computed OBJ normals (engine/src/model.cpp, objects[].crease_deg in
// [0,180]): the whole range reaches the loader. Beside model_test.cpp, which others are changing.
#include <texview/model.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace texview;

TEST_CASE("crease_deg over 90 still smooths faces that meet at less than it", "[model]") {
    // A regular tetrahedron without normals: its face normals are 109.47 degrees apart
    // (180 - the 70.53 degree dihedral angle). Under that crease angle every corner is split (4
    // faces x 3 = 12 vertices, each with its face's normal); over it the faces are smoothed
    // together (4 vertices, each normal pointing away from the centre).
    const std::string tetra = "v 1 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\n"
                              "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    for (const auto& [crease, vertices] : {std::pair<float, std::size_t>{60, 12}, {100, 12}, {120, 4}, {180, 4}}) {
        Result<Model> m = parseModel(tetra, "tetra.obj", "", crease);
        REQUIRE(m.ok());
        INFO("crease_deg " << crease);
        const Mesh full = m->fullMesh();
        CHECK(full.positions.size() == vertices);
        if (vertices != 4) continue;
        for (std::size_t i = 0; i < full.positions.size(); ++i) {
            const glm::vec3 p = glm::normalize(full.positions[i]), n = full.normals[i];
            CHECK(glm::dot(p, n) == Approx(1).margin(1e-5));
        }
    }
}
