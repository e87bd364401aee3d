#pragma once
// The enum spellings of the scene file (one table per enum, shared by toString, the reader and the
// writer), and the small text helpers every scene unit uses for its path-named messages.
#include <texview/scene.h>

#include "json_node.h"

#include <cstddef>
#include <string>
#include <string_view>

namespace texview::detail {

template <class E>
struct Spelling {
    E value;
    const char* name;
};

constexpr Spelling<Shape> kShapes[] = {
    {Shape::Cube, "cube"}, {Shape::Sphere, "sphere"}, {Shape::Cylinder, "cylinder"}, {Shape::Plane, "plane"},
    {Shape::Mesh, "mesh"}};
constexpr Spelling<Shading> kShadings[] = {
    {Shading::Flat, "flat"}, {Shading::Gouraud, "gouraud"}, {Shading::Phong, "phong"}};
constexpr Spelling<TexCoordMode> kTexCoordModes[] = {{TexCoordMode::Affine, "affine"},
                                                     {TexCoordMode::Subdivided, "subdivided"},
                                                     {TexCoordMode::Perspective, "perspective"}};
constexpr Spelling<Filter> kFilters[] = {
    {Filter::Nearest, "nearest"}, {Filter::Bilinear, "bilinear"}, {Filter::Trilinear, "trilinear"},
    {Filter::Anisotropic, "anisotropic"}};
constexpr Spelling<DebugView> kDebugViews[] = {{DebugView::None, "none"},
                                               {DebugView::Depth, "depth"},
                                               {DebugView::Normals, "normals"},
                                               {DebugView::Uv, "uv"},
                                               {DebugView::Overdraw, "overdraw"}};
constexpr Spelling<Projection> kProjections[] = {{Projection::Uv, "uv"},
                                                 {Projection::Planar, "planar"},
                                                 {Projection::Cylindrical, "cylindrical"},
                                                 {Projection::Spherical, "spherical"},
                                                 {Projection::Box, "box"}};
constexpr Spelling<TextureType> kTextureTypes[] = {
    {TextureType::None, "none"}, {TextureType::Image, "image"}, {TextureType::Procedural, "procedural"}};
constexpr Spelling<ProceduralFunction> kFunctions[] = {{ProceduralFunction::Checker, "checker"},
                                                       {ProceduralFunction::Stripes, "stripes"},
                                                       {ProceduralFunction::Marble, "marble"},
                                                       {ProceduralFunction::Wood, "wood"},
                                                       {ProceduralFunction::Noise, "noise"},
                                                       {ProceduralFunction::Dots, "dots"}};
constexpr Spelling<BumpMode> kBumpModes[] = {{BumpMode::Noise, "noise"}, {BumpMode::VertexRandom, "vertex-random"}};
constexpr Spelling<ShadowFilter> kShadowFilters[] = {{ShadowFilter::Pcf, "pcf"}, {ShadowFilter::Poisson, "poisson"}};
constexpr Spelling<HeightMode> kHeightModes[] = {
    {HeightMode::Bump, "bump"}, {HeightMode::Parallax, "parallax"}, {HeightMode::Displace, "displace"}};

template <class E, std::size_t N>
const char* spell(const Spelling<E> (&table)[N], E value) {
    for (const auto& s : table)
        if (s.value == value) return s.name;
    return "?";
}


using json::index;
using json::join;

// Shortest decimal rendering of a float that reads back to the same float ("0.1", not 0.100000001).
std::string floatText(float f);

constexpr int kMinOctaves = 1, kMaxOctaves = 12;  // procedural turbulence

// "must be in [1,1024] for a cube": the segments rule, worded once for the reader and validate().
std::string segmentsRule(Shape shape);

}  // namespace texview::detail
