// Tangent frames (texview/tangents.h): the primitives' analytic dP/du, and MikkTSpace for meshes,
// written from Mikkelsen's thesis (2008, ch. 4 and its appendix); docs/scene-format.md lists the
// steps as implemented here.
#include <texview/tangents.h>

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace texview {

namespace {

// Any unit vector orthogonal to n (n unit).
glm::vec3 anyOrthogonal(glm::vec3 n) {
    const glm::vec3 a = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(a - n * glm::dot(n, a));
}

}  // namespace

void addAnalyticTangents(Shape shape, Mesh& m) {
    const std::size_t n = m.positions.size();
    m.tangents.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 nrm = m.normals[i];
        // dP/db of the angular shapes: b = 2 pi u, read from the vertex's own u so the poles and
        // the seam take the b they were built at.
        const float b = m.uvs[i].x * glm::two_pi<float>();
        const glm::vec3 around(-std::sin(b), std::cos(b), 0.0f);
        glm::vec4 t(1, 0, 0, 1);
        switch (shape) {
        case Shape::Sphere: t = glm::vec4(around, -1.0f); break;  // v = a / pi grows southward
        case Shape::Cylinder:
            if (std::fabs(nrm.z) > 0.5f) t = glm::vec4(1, 0, 0, nrm.z > 0 ? 1.0f : -1.0f);  // caps
            else t = glm::vec4(around, 1.0f);
            break;
        case Shape::Cube: {
            int k = 0;
            for (int a = 1; a < 3; ++a)
                if (std::fabs(nrm[a]) > std::fabs(nrm[k])) k = a;
            glm::vec3 e(0);
            e[(k + 1) % 3] = 1;
            t = glm::vec4(e, nrm[k] > 0 ? 1.0f : -1.0f);
            break;
        }
        case Shape::Plane:
        case Shape::Mesh: break;
        }
        m.tangents[i] = t;
    }
}

// ---------------------------------------------------------------------------------------------
// MikkTSpace

namespace {

// A vertex's data as MikkTSpace welds it: equal position, normal and texture coordinate are one
// vertex, whatever the index.
struct VertexKey {
    float v[8];
    bool operator==(const VertexKey& o) const { return std::memcmp(v, o.v, sizeof v) == 0; }
};
struct VertexKeyHash {
    std::size_t operator()(const VertexKey& k) const {
        std::uint64_t h = 1469598103934665603ull;
        const auto* b = reinterpret_cast<const unsigned char*>(k.v);
        for (std::size_t i = 0; i < sizeof k.v; ++i) h = (h ^ b[i]) * 1099511628211ull;
        return std::size_t(h);
    }
};

VertexKey keyOf(const Mesh& m, std::uint32_t i) {
    VertexKey k;
    const glm::vec3 p = m.positions[i] + 0.0f, n = m.normals[i] + 0.0f;  // -0 welds with +0
    const glm::vec2 t = m.uvs[i] + 0.0f;
    const float v[8] = {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y};
    std::memcpy(k.v, v, sizeof v);
    return k;
}

struct Face {
    glm::vec3 tangent{0};  // unit dP/ds, or 0 for a degenerate face
    bool preserving = true;  // signed uv area > 0
    bool degenerate = true;
};

// Union-find over the corners of the faces around one vertex.
int findRoot(std::vector<int>& parent, int i) {
    while (parent[std::size_t(i)] != i) i = parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    return i;
}

}  // namespace

void computeMikkTangents(Mesh& m) {
    m.tangents.clear();
    const std::size_t nv = m.positions.size(), nf = m.indices.size() / 3;
    if (m.uvs.size() != nv || m.normals.size() != nv || nv == 0) return;

    // 1. Weld by value.
    std::vector<std::uint32_t> weld(nv);
    {
        std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> first;
        first.reserve(nv);
        for (std::uint32_t i = 0; i < nv; ++i) weld[i] = first.emplace(keyOf(m, i), i).first->second;
    }
    auto corner = [&](std::size_t f, int c) { return weld[m.indices[3 * f + std::size_t(c)]]; };

    // 2. Each face's first-order frame and orientation.
    std::vector<Face> faces(nf);
    for (std::size_t f = 0; f < nf; ++f) {
        const std::uint32_t a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
        const glm::vec3 d1 = m.positions[b] - m.positions[a], d2 = m.positions[c] - m.positions[a];
        const glm::vec2 t1 = m.uvs[b] - m.uvs[a], t2 = m.uvs[c] - m.uvs[a];
        const float area = t1.x * t2.y - t1.y * t2.x;
        Face& face = faces[f];
        face.preserving = area > 0;
        const glm::vec3 os = (d1 * t2.y - d2 * t1.y) * (area > 0 ? 1.0f : -1.0f);  // along dP/ds
        const float geometric = glm::length(glm::cross(d1, d2));
        const float len = glm::length(os);
        if (area != 0 && geometric > 0 && len > 0 && std::isfinite(len)) {
            face.tangent = os / len;
            face.degenerate = false;
        }
    }

    // Faces by welded vertex (CSR), and the corner each is at.
    std::vector<std::uint32_t> start(nv + 1, 0), slot(3 * nf);
    for (std::size_t k = 0; k < 3 * nf; ++k) ++start[weld[m.indices[k]] + 1];
    for (std::size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t k = 0; k < 3 * nf; ++k) slot[fill[weld[m.indices[k]]]++] = std::uint32_t(k);
    }

    // 3-4. At each welded vertex, group its corners: faces that share an edge at the vertex and
    // have the same orientation. A group's tangent is the angle-weighted sum of its corners'
    // tangents, each projected onto the vertex normal's plane.
    std::vector<glm::vec4> cornerTangent(3 * nf, glm::vec4(0));
    std::vector<int> parent;
    struct Edge {
        std::uint64_t key;  // the other welded vertex << 1 | orientation
        int corner;
    };
    std::vector<Edge> edges;
    std::vector<glm::vec3> sum;
    for (std::size_t v = 0; v < nv; ++v) {
        const std::uint32_t s0 = start[v], s1 = start[v + 1];
        if (s0 == s1) continue;
        const int count = int(s1 - s0);
        parent.resize(std::size_t(count));
        std::iota(parent.begin(), parent.end(), 0);
        // Two corners are joined when their faces share the edge to some other welded vertex
        // and have the same orientation: sort the corners' (neighbour, orientation) pairs and
        // join equal neighbours, O(count log count) however many faces meet here.
        edges.clear();
        for (int i = 0; i < count; ++i) {
            const std::size_t k = slot[s0 + std::uint32_t(i)], f = k / 3;
            const int c = int(k % 3);
            const std::uint64_t o = faces[f].preserving ? 1 : 0;
            edges.push_back({(std::uint64_t(corner(f, (c + 1) % 3)) << 1 | o), i});
            edges.push_back({(std::uint64_t(corner(f, (c + 2) % 3)) << 1 | o), i});
        }
        std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
            return a.key != b.key ? a.key < b.key : a.corner < b.corner;
        });
        for (std::size_t e = 1; e < edges.size(); ++e)
            if (edges[e].key == edges[e - 1].key)
                parent[std::size_t(findRoot(parent, edges[e].corner))] = findRoot(parent, edges[e - 1].corner);
        const glm::vec3 n = m.normals[v];
        sum.assign(std::size_t(count), glm::vec3(0));
        for (int i = 0; i < count; ++i) {
            const std::size_t k = slot[s0 + std::uint32_t(i)], f = k / 3;
            if (faces[f].degenerate) continue;
            const int c = int(k % 3);
            glm::vec3 os = faces[f].tangent - n * glm::dot(n, faces[f].tangent);
            const float len = glm::length(os);
            if (!(len > 0)) continue;
            os /= len;
            // The corner's angle, measured in the tangent plane of the vertex normal.
            const glm::vec3 p0 = m.positions[corner(f, c)];
            glm::vec3 e1 = m.positions[corner(f, (c + 1) % 3)] - p0, e2 = m.positions[corner(f, (c + 2) % 3)] - p0;
            e1 -= n * glm::dot(n, e1);
            e2 -= n * glm::dot(n, e2);
            const float l1 = glm::length(e1), l2 = glm::length(e2);
            if (!(l1 > 0 && l2 > 0)) continue;
            const float angle = std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0f, 1.0f));
            sum[std::size_t(findRoot(parent, i))] += os * angle;
        }
        for (int i = 0; i < count; ++i) {
            const std::size_t k = slot[s0 + std::uint32_t(i)];
            const glm::vec3 g = sum[std::size_t(findRoot(parent, i))];
            const float len = glm::length(g);
            const glm::vec3 t = len > 0 ? g / len : anyOrthogonal(n);
            cornerTangent[k] = glm::vec4(t, faces[k / 3].preserving ? 1.0f : -1.0f);
        }
    }

    // 5. Per vertex: the tangent of its corners, a copy of the vertex for each further one.
    m.tangents.assign(nv, glm::vec4(0));
    std::vector<char> set(nv, 0);
    std::map<std::array<std::uint32_t, 5>, std::uint32_t> copies;  // (vertex, tangent bits) -> its copy
    for (std::size_t k = 0; k < 3 * nf; ++k) {
        const std::uint32_t i = m.indices[k];
        const glm::vec4 t = cornerTangent[k];
        if (!set[i]) {
            m.tangents[i] = t;
            set[i] = 1;
            continue;
        }
        if (m.tangents[i] == t) continue;
        // Another tangent space at the same vertex: find or make its copy.
        std::array<std::uint32_t, 5> key{i, 0, 0, 0, 0};
        std::memcpy(&key[1], &t, sizeof t);
        const auto found = copies.find(key);
        std::uint32_t copy = found == copies.end() ? ~0u : found->second;
        if (copy == ~0u) {
            copy = std::uint32_t(m.positions.size());
            m.positions.push_back(m.positions[i]);
            m.normals.push_back(m.normals[i]);
            m.uvs.push_back(m.uvs[i]);
            if (!m.colors.empty()) m.colors.push_back(m.colors[i]);
            m.tangents.push_back(t);
            copies.emplace(key, copy);
        }
        m.indices[k] = copy;
    }
    for (std::size_t i = 0; i < nv; ++i)
        if (!set[i]) m.tangents[i] = glm::vec4(anyOrthogonal(glm::normalize(m.normals[i])), 1.0f);
}

}  // namespace texview
