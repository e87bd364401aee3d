#include "mesh_intersect.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace texview {

namespace {

// One Embree device for the process, made on first use and kept (it owns the worker threads its
// builds run on; making one costs milliseconds).
RTCDevice embreeDevice() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice("verbose=0");
        if (!d) throw std::runtime_error("Embree: cannot make a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
        return d;
    }();
    return device;
}

glm::dvec3 corner(const Mesh& m, std::uint32_t triangle, int k) { return glm::dvec3(m.positions[m.indices[3 * triangle + k]]); }

// Embree's filter: a hit on a triangle seen from behind (clockwise from the ray's origin) is
// refused, so the ray goes on to the next, as the rasterizer culls back faces.
void cullBackFaces(const RTCFilterFunctionNArguments* args) {
    const Mesh& m = *static_cast<const Mesh*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const std::uint32_t tri = RTCHitN_primID(args->hit, args->N, i);
        const glm::dvec3 a = corner(m, tri, 0), b = corner(m, tri, 1), c = corner(m, tri, 2);
        const glm::dvec3 d(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                           RTCRayN_dir_z(args->ray, args->N, i));
        if (glm::dot(glm::cross(b - a, c - a), d) >= 0) args->valid[i] = 0;
    }
}

}  // namespace

struct MeshBvh::Impl {
    RTCScene scene = nullptr;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
    }
};

MeshBvh::MeshBvh(const Mesh& mesh, bool cull) : mesh_(&mesh), impl_(std::make_unique<Impl>()) {
    RTCDevice device = embreeDevice();
    impl_->scene = rtcNewScene(device);
    // Robust: rays through shared edges and vertices never slip through (the truth of a closed
    // mesh has no holes); high quality: the truth casts thousands of rays a pixel.
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    const std::size_t triangles = mesh.triangleCount();
    if (triangles > 0) {
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), mesh.positions.size()));
        auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                        3 * sizeof(std::uint32_t), triangles));
        if (!v || !idx) {
            rtcReleaseGeometry(geom);
            throw std::runtime_error("Embree: cannot allocate the buffers of a mesh of " + std::to_string(triangles) +
                                     " triangles");
        }
        std::memcpy(v, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
        std::memcpy(idx, mesh.indices.data(), 3 * triangles * sizeof(std::uint32_t));
        rtcSetGeometryUserData(geom, const_cast<Mesh*>(&mesh));
        if (cull) rtcSetGeometryIntersectFilterFunction(geom, cullBackFaces);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(impl_->scene, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(impl_->scene);
    if (const RTCError e = rtcGetDeviceError(device); e != RTC_ERROR_NONE)
        throw std::runtime_error("Embree: cannot build the hierarchy of a mesh of " + std::to_string(triangles) +
                                 " triangles (error " + std::to_string(int(e)) + ")");
}

MeshBvh::~MeshBvh() = default;

bool MeshBvh::intersect(glm::dvec3 o, glm::dvec3 d, MeshHit& hit) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
    rh.ray.dir_x = float(d.x), rh.ray.dir_y = float(d.y), rh.ray.dir_z = float(d.z);
    rh.ray.tnear = 0;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || !(rh.ray.tfar > 0)) return false;
    hit.triangle = rh.hit.primID;
    hit.b1 = rh.hit.u;
    hit.b2 = rh.hit.v;
    // t again in double, from the plane of the triangle hit: Embree's float t is off by about
    // 1e-7 of the distance, and the reference cuts at near and far and compares depths in double.
    const glm::dvec3 a = corner(*mesh_, hit.triangle, 0), b = corner(*mesh_, hit.triangle, 1),
                     c = corner(*mesh_, hit.triangle, 2);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double dn = glm::dot(n, d);
    hit.t = dn != 0 ? glm::dot(n, a - o) / dn : double(rh.ray.tfar);
    return true;
}

glm::dvec2 barycentricAt(const Mesh& mesh, std::uint32_t triangle, glm::dvec3 q) {
    const glm::dvec3 a = corner(mesh, triangle, 0), e1 = corner(mesh, triangle, 1) - a, e2 = corner(mesh, triangle, 2) - a;
    const glm::dvec3 w = q - a;
    // Least squares in the triangle's plane: [e1 e2] (b1, b2) = w.
    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const double w1 = glm::dot(w, e1), w2 = glm::dot(w, e2);
    const double det = d11 * d22 - d12 * d12;
    if (det == 0) return {0, 0};
    return {(w1 * d22 - w2 * d12) / det, (w2 * d11 - w1 * d12) / det};
}

MeshPoint meshPointAt(const Mesh& mesh, std::uint32_t triangle, double b1, double b2) {
    const std::uint32_t i0 = mesh.indices[3 * triangle], i1 = mesh.indices[3 * triangle + 1],
                        i2 = mesh.indices[3 * triangle + 2];
    const double b0 = 1 - b1 - b2;
    MeshPoint s;
    const glm::dvec3 a(mesh.positions[i0]), b(mesh.positions[i1]), c(mesh.positions[i2]);
    s.position = b0 * a + b1 * b + b2 * c;
    const glm::dvec3 face = glm::cross(b - a, c - a);
    if (glm::dot(face, face) > 0) s.faceNormal = glm::vec3(glm::normalize(face));
    s.normal = s.faceNormal;
    if (!mesh.normals.empty()) {
        const glm::dvec3 n = b0 * glm::dvec3(mesh.normals[i0]) + b1 * glm::dvec3(mesh.normals[i1]) + b2 * glm::dvec3(mesh.normals[i2]);
        if (glm::dot(n, n) > 0) s.normal = glm::vec3(glm::normalize(n));
    }
    if (!mesh.colors.empty())
        s.color = glm::vec3(b0 * glm::dvec3(mesh.colors[i0]) + b1 * glm::dvec3(mesh.colors[i1]) + b2 * glm::dvec3(mesh.colors[i2]));
    if (!mesh.uvs.empty())
        s.uv = glm::vec2(b0 * glm::dvec2(mesh.uvs[i0]) + b1 * glm::dvec2(mesh.uvs[i1]) + b2 * glm::dvec2(mesh.uvs[i2]));
    return s;
}

}  // namespace texview
