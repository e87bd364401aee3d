#include "mesh_intersect.h"

#include <algorithm>
#include <cmath>

namespace texview {

namespace {
constexpr std::uint32_t kLeafTriangles = 4;
}

MeshBvh::MeshBvh(const Mesh& mesh) : mesh_(&mesh) {
    const std::uint32_t n = std::uint32_t(mesh.triangleCount());
    order_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) order_[i] = i;
    nodes_.reserve(n / 2 + 2);
    if (n) build(0, n);
}

// Median split on the longest axis of the triangles' centroids. An inner node's left child is
// the node after it; `first` names the right one.
std::uint32_t MeshBvh::build(std::uint32_t begin, std::uint32_t end) {
    const Mesh& m = *mesh_;
    const auto centroid = [&](std::uint32_t t) {
        return m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]];
    };
    Node node{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max()), begin, end - begin};
    glm::vec3 clo(std::numeric_limits<float>::max()), chi(-std::numeric_limits<float>::max());
    for (std::uint32_t k = begin; k < end; ++k) {
        for (int i = 0; i < 3; ++i) {
            const glm::vec3 p = m.positions[m.indices[3 * order_[k] + std::uint32_t(i)]];
            node.lo = glm::min(node.lo, p);
            node.hi = glm::max(node.hi, p);
        }
        clo = glm::min(clo, centroid(order_[k]));
        chi = glm::max(chi, centroid(order_[k]));
    }
    const std::uint32_t self = std::uint32_t(nodes_.size());
    nodes_.push_back(node);
    if (end - begin <= kLeafTriangles) return self;
    const glm::vec3 ext = chi - clo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) { return centroid(a)[axis] < centroid(b)[axis]; });
    build(begin, mid);  // the left child is the next node
    const std::uint32_t right = build(mid, end);
    nodes_[self].first = right;
    nodes_[self].count = 0;
    return self;
}

bool MeshBvh::intersect(glm::dvec3 o, glm::dvec3 d, MeshHit& hit) const {
    if (nodes_.empty()) return false;
    const Mesh& m = *mesh_;
    const glm::dvec3 inv(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
    const auto boxEntry = [&](const Node& nd) {
        double t0 = 0, t1 = hit.t;
        for (int k = 0; k < 3; ++k) {
            double a = (double(nd.lo[k]) - o[k]) * inv[k], b = (double(nd.hi[k]) - o[k]) * inv[k];
            if (a > b) std::swap(a, b);
            if (std::isnan(a) || std::isnan(b)) {  // d[k] == 0 on the slab's plane
                if (o[k] < nd.lo[k] || o[k] > nd.hi[k]) return std::numeric_limits<double>::infinity();
                continue;
            }
            t0 = std::max(t0, a);
            t1 = std::min(t1, b * (1 + 1e-12));
        }
        return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
    };
    bool found = false;
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& nd = nodes_[stack[--top]];
        if (boxEntry(nd) == std::numeric_limits<double>::infinity()) continue;
        if (nd.count == 0) {
            const std::uint32_t self = std::uint32_t(&nd - nodes_.data());
            if (top + 2 <= 128) stack[top++] = nd.first, stack[top++] = self + 1;
            continue;
        }
        for (std::uint32_t k = nd.first; k < nd.first + nd.count; ++k) {
            const std::uint32_t t = order_[k];
            const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
                c(m.positions[m.indices[3 * t + 2]]);
            // Moller-Trumbore, front faces only: det = -dot(d, cross(b - a, c - a)) > 0.
            const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
            const double det = glm::dot(e1, pv);
            if (!(det > 0)) continue;
            const glm::dvec3 tv = o - a;
            const double u = glm::dot(tv, pv);
            if (u < 0 || u > det) continue;
            const glm::dvec3 qv = glm::cross(tv, e1);
            const double v = glm::dot(d, qv);
            if (v < 0 || u + v > det) continue;
            const double dist = glm::dot(e2, qv) / det;
            if (!(dist > 0) || !(dist < hit.t)) continue;
            hit.t = dist;
            hit.triangle = t;
            hit.b1 = u / det;
            hit.b2 = v / det;
            found = true;
        }
    }
    return found;
}

glm::dvec2 barycentricAt(const Mesh& m, std::uint32_t t, glm::dvec3 q) {
    const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
        c(m.positions[m.indices[3 * t + 2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, w = q - a;
    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const double w1 = glm::dot(w, e1), w2 = glm::dot(w, e2);
    const double den = d11 * d22 - d12 * d12;
    if (!(den != 0)) return {0, 0};
    return {(d22 * w1 - d12 * w2) / den, (d11 * w2 - d12 * w1) / den};
}

}  // namespace texview
