// Inputs the fuzzers found (tests/fuzz/regressions/, docs/fuzzing.md), replayed as ordinary tests: each
// must be refused with a message that names the file and the reason.
#include <texview/image.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <string>

namespace {

std::string regression(const char* target, const char* name) {
    return std::string(TEXVIEW_SOURCE_DIR) + "/tests/fuzz/regressions/" + target + "/" + name;
}

}  // namespace

TEST_CASE("a JPEG Huffman table of more than 256 codes is refused before stb_image reads it", "[image][fuzz]") {
    for (const char* name : {"jpeg_dht_257_codes.jpg", "jpeg_dht_many_codes.jpg", "jpeg_dht_after_ff_fill.jpg"}) {
        const std::string path = regression("image", name);
        const texview::Result<texview::Image> image = texview::loadImage(path);
        REQUIRE_FALSE(image);
        REQUIRE(image.error() == path + ": corrupt or truncated image (JPEG Huffman table of more than 256 codes)");
    }
}

TEST_CASE("a valid progressive and a baseline JPEG still load past the Huffman table check", "[image][fuzz]") {
    for (const char* name : {"baseline.jpg", "progressive.jpg"}) {
        const std::string path = std::string(TEXVIEW_SOURCE_DIR) + "/tests/fuzz/corpus/image/" + name;
        const texview::Result<texview::Image> image = texview::loadImage(path);
        REQUIRE(image);
        REQUIRE(image->width == 16);
        REQUIRE(image->height == 8);
    }
}

TEST_CASE("bytes of the file in stb_image's reason are escaped, so the message is one printable line", "[image][fuzz]") {
    // An unknown PNG chunk whose type is 9c ba a6 0a: stb_image names the chunk in its reason.
    const std::string path = regression("image", "png_chunk_type_newline.png");
    const texview::Result<texview::Image> image = texview::loadImage(path);
    REQUIRE_FALSE(image);
    REQUIRE(image.error() == path + ": corrupt or truncated image (\\x9c\\xba\\xa6\\x0a PNG chunk not known)");
}

TEST_CASE("a JPEG scan that names a Huffman table no DHT segment defines is refused before stb_image decodes it", "[image][fuzz]") {
    // stb_image 2.27 decodes such a scan with its uninitialised table: an index far outside its
    // symbol array in one input, its bit count driven below zero (a shift by 32) in the other.
    for (const char* name : {"jpeg_prog_ac_undefined_table.jpg", "jpeg_prog_ac_code_bits_underflow.jpg"}) {
        const std::string path = regression("image", name);
        const texview::Result<texview::Image> image = texview::loadImage(path);
        REQUIRE_FALSE(image);
        REQUIRE(image.error() == path + ": corrupt or truncated image (JPEG scan uses a Huffman table that no DHT segment defines)");
    }
}

TEST_CASE("corrupt progressive AC data that outruns stb_image's bit reader still gives the declared image", "[image][fuzz]") {
    // The scan's end-of-band run asks for more bits than are left: stb_image 2.27 shifts by 33
    // (harmless, docs/fuzzing.md finding 9) and decodes garbage, as for any corrupt data. What
    // the user gets is well formed: the 16x8 image the header declares.
    const std::string path = regression("image", "jpeg_prog_ac_eob_run_past_data.jpg");
    const texview::Result<texview::Image> image = texview::loadImage(path);
    REQUIRE(image);
    CHECK(image->width == 16);
    CHECK(image->height == 8);
    CHECK(image->rgba.size() == 16u * 8u * 4u);
}

TEST_CASE("the Huffman table check's limit is exactly 256 codes", "[image][fuzz]") {
    // The regression files hold tables of hundreds of codes, so a limit off by one passed them.
    // A valid JPEG with one more DHT segment in front of its own: a table of `codes` codes (the
    // count of each code length, then the symbols).
    const std::string base = std::string(TEXVIEW_SOURCE_DIR) + "/tests/fuzz/corpus/image/baseline.jpg";
    std::ifstream in(base, std::ios::binary);
    const std::string jpeg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(jpeg.size() > 4);
    for (const int codes : {256, 257}) {
        std::string dht = "\xff\xc4";
        const int length = 2 + 1 + 16 + codes;
        dht += char(length >> 8);
        dht += char(length & 255);
        dht += char(0x00);  // class 0 (DC), table 0
        std::string counts(16, '\0');
        counts[15] = char(255);       // 255 codes of 16 bits
        counts[14] = char(codes - 255);  // and the rest of 15
        dht += counts;
        for (int k = 0; k < codes; ++k) dht += char(k & 255);
        const std::string path = texview::test::outPath("huffman_" + std::to_string(codes) + ".jpg");
        std::ofstream(path, std::ios::binary) << jpeg.substr(0, 2) + dht + jpeg.substr(2);
        const texview::Result<texview::Image> image = texview::loadImage(path);
        INFO(codes << " codes: " << (image ? std::string("loads") : image.error()));
        const bool refusedByTheCheck =
            !image && image.error() == path + ": corrupt or truncated image (JPEG Huffman table of more than 256 codes)";
        CHECK(refusedByTheCheck == (codes > 256));
    }
}
