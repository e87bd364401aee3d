#pragma once
// Triangle setup: primitive assembly (back-face culling, flat terms, per-vertex texture
// coordinates, clipping), the perspective divide and viewport, snapping to the raster's fixed
// point, the barycentric gradients the shade stage reads, and binning into 64x64 tiles.
// Also the one definition of the per-pixel triangle-id format.
#include <texview/mesh.h>

#include "pipeline.h"
#include "raster.h"
#include "setup_simd.h"

#include <cstdint>
#include <vector>

namespace texview {

// The per-pixel triangle id: a batch of the frame's geometry in the top bits, the triangle's
// index in that batch below; kNoTriangle (all ones) is an uncovered pixel. The batch field is as
// wide as the frame's batch count needs, at least 4 bits: up to 15 batches the index keeps 28
// bits, up to 127 (batches by screen region to 64 threads, two a thread) 25. The all-ones batch
// is never used, so every index up to the field's size fits below kNoTriangle.
constexpr int kMaxBatches = 127;
inline int idShiftFor(std::size_t batches) {
    int bits = 4;
    while ((std::size_t(1) << bits) - 1 < batches) ++bits;
    return 32 - bits;
}
// The triangles one batch may hold under that shift.
inline std::size_t idCapacity(int shift) { return std::size_t(1) << shift; }
inline std::uint32_t triangleIdBase(std::size_t batch, int shift) { return std::uint32_t(batch) << shift; }
inline std::size_t batchOfId(std::uint32_t id, int shift) { return id >> shift; }
inline std::uint32_t localOfId(std::uint32_t id, int shift) { return id & ((1u << shift) - 1); }

// Per-object state fixed before the parallel geometry stage (texture lookups and the mesh cache
// are not thread-safe; everything after this is).
struct ObjectPrep {
    const Mesh* mesh = nullptr;
    glm::mat4 worldFromObj{1.0f};
    float det = 1;
    TexKind kind = TexKind::None;
    std::uint32_t state = 0;
    bool visible = false;
    // A two-sided mesh's second draw (drawsTwoSided): culled as if mirrored, so that only its back
    // faces stay, and lit with -N (its DrawState's backSide).
    bool backFaces = false;
};

// One tile's triangles from one batch, in submission order.
struct BinView {
    const std::uint32_t* ids;
    std::size_t count;
    const std::uint32_t* data() const { return ids; }
    std::size_t size() const { return count; }
    bool empty() const { return count == 0; }
};

// The geometry of a set of objects: its own vertices, triangles and tile bins, so sets run in
// parallel while the rasterizer still visits triangles in object order. Batches
// sit in one array and are filled by different threads at once: each starts on its own cache
// line, or a push_back in one batch would evict the next batch's vector headers from the other
// core (on cube50 the geometry stage took as long on two threads as on one).
struct alignas(64) Batch {
    // The vertices the batch's triangles read. The vertex stage resizes these by a whole
    // object's surviving vertices and writes each slot (resize() leaves them uninitialised).
    std::vector<ScreenVertex, NoInitAllocator<ScreenVertex>> screen;
    std::vector<Varyings, NoInitAllocator<Varyings>> varyings;
    std::vector<Triangle> triangles;
    std::vector<TriangleTexcoords> texcoords;  // by triangle index; only where a draw reads them
    std::vector<TriangleFlat> flats;           // the same, for flat shading
    std::vector<RasterTriangle> rasterTriangles;
    // Tile bins in one array: emitTriangle appends (tile, triangle) pairs, finishBins sorts them
    // by tile (a stable counting sort). 240 small vectors a batch, grown by whichever thread ran
    // it, had put different batches' bins side by side in memory.
    std::vector<std::uint64_t, NoInitAllocator<std::uint64_t>> binEntries;  // tile << 32 | triangle
    std::vector<std::uint32_t> binStart;    // tiles + 1 offsets into binIds
    std::vector<std::uint32_t> binIds;
    std::vector<std::uint32_t> binCursor;   // scratch for finishBins
    // Where each object's triangles begin, in the order drawn: the tile stage merges batches
    // whose objects are not consecutive back into submission order (renderer.cpp).
    struct ObjectRun {
        std::uint32_t firstTriangle;
        std::uint32_t state;  // the object's DrawState; states are made in object order
        std::uint32_t piece;  // which piece of the draw (a range of its clusters), in draw order
    };
    std::vector<ObjectRun> runs;
    // Scratch for one object at a time.
    std::vector<TransformedVertex> transformed;
    std::vector<unsigned> outcodes;
    std::vector<std::int32_t> fixedXY;      // the vertices' snapped screen positions (SnapTarget)
    std::vector<std::uint32_t> remap;       // mesh vertex -> its slot in screen and varyings
    std::vector<std::uint32_t> neededList;  // the vertices surviving triangles read, by slot
    std::vector<std::uint32_t> survivors;   // the object's triangles left after culling
    std::vector<std::uint32_t> clusterList; // its clusters left after cluster culling
    std::vector<glm::vec2> slotUvs;         // texture coordinates by slot of neededList (drawObject)

    void reset(std::size_t tiles);
    // After the last emitTriangle: sorts the bins, which bin() then reads.
    void finishBins();
    BinView bin(std::size_t tile) const {
        return {binIds.data() + binStart[tile], std::size_t(binStart[tile + 1] - binStart[tile])};
    }
    // Vertex stage, then primitive assembly and setup for every triangle of the object; of a mesh
    // with clusters, the clusters [clusterBegin, clusterEnd), its piece number `piece`.
    void drawObject(const FrameConstants& fc, const Object& o, const ObjectPrep& prep, const DrawState& st,
                    std::uint32_t clusterBegin = 0, std::uint32_t clusterEnd = 0, std::uint32_t piece = 0);

    // Perspective divide and viewport of a vertex made by clipping; returns its index.
    std::uint32_t addVertex(const FrameConstants& fc, const ClipVertex& v);
    // Snaps, orients clockwise, sets up edges, depth plane and barycentric gradients, and bins.
    // g are screen-vertex indices, uv the triangle's texture coordinates (both may be reordered).
    // One triangle at a time: the reference for queueTriangle.
    void emitTriangle(const FrameConstants& fc, std::uint32_t g[3], glm::vec2 uv[3], const LightTerms& flat,
                      std::uint32_t state);
    // The same setup, many triangles at a time in vectors (setup_simd.h): queued, then set up and
    // stored in queue order by flushTriangles (called when the queue is full and after each
    // object), so the records equal emitTriangle's, in the same order.
    void queueTriangle(const FrameConstants& fc, const std::uint32_t g[3], const glm::vec2 uv[3], const LightTerms& flat,
                       std::uint32_t state);
    void flushTriangles(const FrameConstants& fc);
    // Whether the triangles queued from now on need their TriangleTexcoords and TriangleFlat
    // records (the draw's kernel reads them); called per object, with the queue empty.
    void readsSideRecords(bool texcoords, bool flat);

private:
    // Queues the screen-vertex indices and state of a triangle whose draw takes no side records
    // (what queueTriangle does besides); returns its place in the queue. The caller flushes a
    // full queue.
    int queueIndices(const std::uint32_t g[3], std::uint32_t state);
    // The side record of triangle `id`, the array grown to it (elements are not zeroed).
    template <class T>
    static T& sideRecord(std::vector<T>& records, std::size_t id) {
        if (records.size() <= id) records.resize(id + 1);
        return records[id];
    }
    bool queueTexcoords_ = true, queueFlat_ = true;
    bool trianglesUnderAPixel(const FrameConstants& fc, const glm::mat4& clipFromObject, const glm::mat4& worldFromObj,
                              const Mesh& m) const;
    // Bins the set-up triangles [begin, end).
    void binTriangles(const FrameConstants& fc, std::size_t begin, std::size_t end);
    SetupQueue queue_;
    LightTerms queuedFlat_[kSetupQueue];
    std::uint8_t kept_[kSetupQueue];
};

}  // namespace texview
