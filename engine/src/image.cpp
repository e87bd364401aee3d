#include <texview/image.h>

#include <texview/fileio.h>
#include <texview/scene.h>

#include <stb_image.h>
#include <stb_image_write.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace texview {

namespace {

// A compressed file can't sensibly be larger than the largest image it may decode to.
constexpr std::uintmax_t kMaxFileBytes = kMaxImageBytes + (std::uintmax_t(16) << 20);

std::string sizeText(long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); }

// stbi_info refuses some huge PNG headers without reporting their size (and its reason is then
// overwritten by the other formats' probes). Reading the IHDR ourselves keeps the message about
// the size, not about corruption.
bool peekPngSize(const std::vector<unsigned char>& bytes, long long& w, long long& h) {
    static const unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    if (bytes.size() < 24 || std::memcmp(bytes.data(), kSignature, 8) != 0 ||
        std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
        return false;
    auto be32 = [&](std::size_t at) {
        long long v = 0;
        for (int k = 0; k < 4; ++k) v = (v << 8) | bytes[at + std::size_t(k)];
        return v;
    };
    w = be32(16);
    h = be32(20);
    return true;
}

std::uint32_t le(const std::vector<unsigned char>& b, std::size_t at, int bytes) {
    std::uint32_t v = 0;
    for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | b[at + std::size_t(k)];
    return v;
}

bool startsWith(const std::vector<unsigned char>& b, const char* magic) {
    const std::size_t n = std::strlen(magic);
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
}

// stb_image reads past the end of a BMP or TGA as zeros and reports success, which would show a
// truncated file as a half-black image. Their pixel data has a size the header fixes, so check it.
bool rawDataTruncated(const std::vector<unsigned char>& b, int w, int h) {
    const std::size_t size = b.size();
    if (startsWith(b, "BM")) {
        if (size < 30) return true;
        const std::uint32_t dataOffset = le(b, 10, 4), headerSize = le(b, 14, 4);
        const std::uint32_t bitsPerPixel = headerSize == 12 ? le(b, 24, 2) : le(b, 28, 2);
        const std::uint32_t compression = headerSize >= 40 && size >= 34 ? le(b, 30, 4) : 0;
        if (compression != 0 && compression != 3) return false;  // not a fixed-size layout
        const std::uint64_t stride = ((std::uint64_t(w) * bitsPerPixel + 31) / 32) * 4;
        return std::uint64_t(dataOffset) + stride * std::uint64_t(h) > size;
    }
    // TGA has no signature: rule out the other formats stb_image knows by their magic first.
    static const char* const kOtherMagic[] = {"\x89PNG", "\xff\xd8", "GIF8", "8BPS", "#?", "P5", "P6",
                                              "\x53\x80\xf6\x34"};
    for (const char* magic : kOtherMagic)
        if (startsWith(b, magic)) return false;
    if (size < 18) return true;
    const unsigned type = b[2];
    const std::uint64_t pixelBytes = (std::uint64_t(b[16]) + 7) / 8;
    std::uint64_t at = 18 + std::uint64_t(b[0]);
    if (b[1] == 1) at += std::uint64_t(le(b, 5, 2)) * ((std::uint64_t(b[7]) + 7) / 8);  // colour map
    const std::uint64_t pixels = std::uint64_t(w) * std::uint64_t(h);
    if (type == 1 || type == 2 || type == 3) return at + pixels * pixelBytes > size;
    if (type == 9 || type == 10 || type == 11) {
        // Walk the run-length packets without decoding them.
        std::uint64_t covered = 0;
        while (covered < pixels) {
            if (at >= size) return true;
            const unsigned header = b[std::size_t(at++)];
            const std::uint64_t count = (header & 127u) + 1;
            at += (header & 128u) ? pixelBytes : count * pixelBytes;
            if (at > size) return true;
            covered += count;
        }
    }
    return false;
}

// stb_image also reads GIF, PSD, HDR, PIC and PNM. They are not formats a scene may use (SPEC §4:
// PNG, JPEG, BMP and TGA), and its GIF reader allocates and clears the whole canvas a header
// claims before it looks for the data (80 MB for a 22-byte file, found by tests/fuzz/image_fuzz.cpp).
// Name them by signature and refuse them before stb_image sees them.
const char* unsupportedFormat(const std::vector<unsigned char>& b) {
    static const struct { const char* magic; const char* name; } kUnsupported[] = {
        {"GIF8", "GIF"}, {"8BPS", "PSD"}, {"#?RADIANCE", "HDR"}, {"#?RGBE", "HDR"},
        {"\x53\x80\xf6\x34", "PIC"}, {"P5", "PGM"}, {"P6", "PPM"}};
    for (const auto& f : kUnsupported)
        if (startsWith(b, f.magic)) return f.name;
    return nullptr;
}

// Two flaws of stb_image 2.27 (Debian's libstb) in JPEG Huffman coding, both memory-safety bugs
// found by tests/fuzz/image_fuzz.cpp and both fixed upstream from 2.28:
// - it trusts the symbol counts of a table: tables of more than 256 symbols write past its
//   arrays, in stbi_info as in the decoder;
// - a scan may name a Huffman table no DHT segment has defined; stb_image then decodes with the
//   uninitialised table of its malloc'd decoder, whose offsets index its symbol array anywhere.
// Walk the markers as stb_image does and find either first. Bytes past the end read as 0, as in
// stb_image. Returns the reason, or nullptr.
const char* jpegHuffmanProblem(const std::vector<unsigned char>& b) {
    // stb_image takes any run of 0xff bytes before the SOI marker (d8) as fill.
    const std::size_t size = b.size();
    std::size_t i = 0;
    while (i < size && b[i] == 0xff) ++i;
    if (i == 0 || i == size || b[i] != 0xd8) return nullptr;
    ++i;
    auto at = [&](std::size_t k) -> unsigned { return k < size ? b[k] : 0u; };
    bool defined[2][4] = {};   // [DC, AC][table id]: a DHT segment has given it
    bool progressive = false;  // SOF2: scans code either DC or AC coefficients
    bool entropyData = false;  // after a scan header: skip coded bytes up to the next marker
    while (i + 1 < size) {
        const unsigned m = b[i + 1];
        if (b[i] != 0xff || m == 0xff) { ++i; continue; }                 // junk or fill bytes
        if (entropyData && (m == 0x00 || (m >= 0xd0 && m <= 0xd7))) { i += 2; continue; }  // stuffing, restarts
        if (m == 0xd9 || m == 0xd8 || (m >= 0xd0 && m <= 0xd7) || m == 0x01) { i += 2; continue; }  // no length
        const std::size_t length = (std::size_t(at(i + 2)) << 8) | at(i + 3);
        if (m == 0xc2) progressive = true;
        if (m == 0xc0 || m == 0xc1) progressive = false;
        if (m == 0xc4) {
            long remaining = long(length) - 2;
            std::size_t p = i + 4;
            while (remaining > 0) {
                const unsigned q = at(p);
                if ((q >> 4) > 1 || (q & 15) > 3) break;  // stb_image refuses the table itself
                unsigned symbols = 0;
                for (std::size_t k = 1; k <= 16; ++k) symbols += at(p + k);
                if (symbols > 256) return "JPEG Huffman table of more than 256 codes";
                defined[q >> 4][q & 15] = true;
                remaining -= long(17 + symbols);
                p += 17 + symbols;
            }
        }
        if (m == 0xda) {
            // Ns, then (component, Td << 4 | Ta) per component, then Ss, Se, Ah << 4 | Al.
            const unsigned components = at(i + 4);
            const unsigned ss = at(i + 5 + 2 * components), ah = at(i + 7 + 2 * components) >> 4;
            for (unsigned c = 0; c < components && c < 4; ++c) {
                const unsigned tables = at(i + 6 + 2 * c), dc = tables >> 4, ac = tables & 15;
                if (dc > 3 || ac > 3) break;  // stb_image refuses the scan itself
                // Baseline scans decode both; a progressive DC scan its DC table (only the first
                // pass; refinements read raw bits), a progressive AC scan its AC table.
                const bool needsDc = progressive ? ss == 0 && ah == 0 : true;
                const bool needsAc = progressive ? ss != 0 : true;
                if ((needsDc && !defined[0][dc]) || (needsAc && !defined[1][ac]))
                    return "JPEG scan uses a Huffman table that no DHT segment defines";
            }
        }
        entropyData = m == 0xda;
        i += 2 + length;
    }
    return nullptr;
}

std::string checkSize(const std::string& path, long long w, long long h) {
    if (w <= 0 || h <= 0) return path + ": corrupt or truncated image (" + sizeText(w, h) + " pixels)";
    if (w > kMaxImageSide || h > kMaxImageSide)
        return path + ": " + sizeText(w, h) + " is over the " + std::to_string(kMaxImageSide) + "-pixel limit";
    unsigned long long bytes = (unsigned long long)w * (unsigned long long)h * 4;
    if (bytes > kMaxImageBytes)
        return path + ": " + sizeText(w, h) + " decodes to " + std::to_string(bytes >> 20) + " MiB, over the " +
               std::to_string(kMaxImageBytes >> 20) + " MiB limit";
    return "";
}

// stb_image's reason may carry bytes of the file (the type of an unknown PNG chunk): escape what
// is not printable ASCII, so that the message stays one readable line (found by the image fuzzer).
std::string stbReason() {
    const char* r = stbi_failure_reason();
    if (!r) return "unknown error";
    std::string out;
    for (const unsigned char* p = reinterpret_cast<const unsigned char*>(r); *p; ++p) {
        if (*p >= 0x20 && *p < 0x7f) {
            out += char(*p);
        } else {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(*p));
            out += hex;
        }
    }
    return out;
}

// The file's bytes, or the message naming it.
Result<std::string> readImageFile(const std::string& path) {
    const std::string name = oneLine(path);  // a newline in a file name cannot split the message
    // A folder, FIFO, device or link loop is refused by name before anything is opened.
    if (regularFileProblem(path) == "no such file") return Result<std::string>::failure(name + ": no such file");
    std::string file;
    if (std::string err = readFileBytes(path, file, std::size_t(kMaxFileBytes)); !err.empty()) {
        if (err.find("too large") != std::string::npos)
            return Result<std::string>::failure(name + ": file is over the " +
                                                std::to_string(kMaxFileBytes >> 20) + " MiB limit for an image");
        return Result<std::string>::failure(err);
    }
    return file;
}

// Every check before decoding: format, the Huffman flaws, the header's size, truncated raw data.
// Returns "" and the header's size and channels, or the message.
std::string checkEncoded(const std::vector<unsigned char>& bytes, const std::string& name, int& w, int& h,
                         int& channels) {
    if (bytes.empty()) return name + ": empty file";
    if (bytes.size() > kMaxFileBytes)
        return name + ": file is over the " + std::to_string(kMaxFileBytes >> 20) + " MiB limit for an image";
    if (const char* format = unsupportedFormat(bytes))
        return name + ": " + format + " images are not supported (use PNG, JPEG, BMP or TGA)";
    if (const char* problem = jpegHuffmanProblem(bytes)) return name + ": corrupt or truncated image (" + problem + ")";
    // Header first: refuse what is too big before allocating for it.
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels)) {
        const std::string reason = stbReason();
        long long pw = 0, ph = 0;
        if (peekPngSize(bytes, pw, ph)) {
            std::string sizeError = checkSize(name, pw, ph);
            if (!sizeError.empty()) return sizeError;
        }
        return name + ": corrupt or truncated image (" + reason + ")";
    }
    if (std::string sizeError = checkSize(name, w, h); !sizeError.empty()) return sizeError;
    if (rawDataTruncated(bytes, w, h)) return name + ": corrupt or truncated image (pixel data ends early)";
    return "";
}

}  // namespace

Result<Image> loadImage(const std::string& path) {
    Result<std::string> file = readImageFile(path);
    if (!file) return Result<Image>::failure(file.error());
    return decodeImage(*file, path);
}

Result<Image> decodeImage(const std::string& file, const std::string& label) {
    const std::string name = oneLine(label);
    if (file.size() > kMaxFileBytes)
        return Result<Image>::failure(name + ": file is over the " + std::to_string(kMaxFileBytes >> 20) +
                                      " MiB limit for an image");
    std::vector<unsigned char> bytes(file.begin(), file.end());
    int w = 0, h = 0, channels = 0;
    if (std::string err = checkEncoded(bytes, name, w, h, channels); !err.empty()) return Result<Image>::failure(err);

    int dw = 0, dh = 0, decodedChannels = 0;
    stbi_uc* pixels = stbi_load_from_memory(bytes.data(), int(bytes.size()), &dw, &dh, &decodedChannels, 4);
    if (!pixels) return Result<Image>::failure(name + ": corrupt or truncated image (" + stbReason() + ")");
    if (dw != w || dh != h) {
        stbi_image_free(pixels);
        return Result<Image>::failure(name + ": corrupt or truncated image (header says " + sizeText(w, h) +
                                      ", data " + sizeText(dw, dh) + ")");
    }
    Image image(w, h);
    image.channels = channels;
    std::memcpy(image.rgba.data(), pixels, image.rgba.size());
    stbi_image_free(pixels);
    return image;
}

Result<HeightImage> loadHeightImage(const std::string& path) {
    Result<std::string> file = readImageFile(path);
    if (!file) return Result<HeightImage>::failure(file.error());
    return decodeHeightImage(*file, path);
}

Result<HeightImage> decodeHeightImage(const std::string& file, const std::string& label) {
    const std::string name = oneLine(label);
    if (file.size() > kMaxFileBytes)
        return Result<HeightImage>::failure(name + ": file is over the " + std::to_string(kMaxFileBytes >> 20) +
                                            " MiB limit for an image");
    std::vector<unsigned char> bytes(file.begin(), file.end());
    int w = 0, h = 0, channels = 0;
    if (std::string err = checkEncoded(bytes, name, w, h, channels); !err.empty())
        return Result<HeightImage>::failure(err);
    const int len = int(bytes.size());
    HeightImage out;
    out.width = w;
    out.height = h;
    out.g.resize(std::size_t(w) * std::size_t(h));
    int dw = 0, dh = 0, decodedChannels = 0;
    // The first channel alone: grey as it is, red of a colour image (stb_image's 1-channel
    // conversion would mix a luminance instead).
    const int keep = channels >= 3 ? 4 : (channels == 2 ? 2 : 1);
    const bool sixteen = stbi_is_16_bit_from_memory(bytes.data(), len) != 0;
    void* pixels = sixteen ? static_cast<void*>(stbi_load_16_from_memory(bytes.data(), len, &dw, &dh, &decodedChannels, keep))
                           : static_cast<void*>(stbi_load_from_memory(bytes.data(), len, &dw, &dh, &decodedChannels, keep));
    if (!pixels) return Result<HeightImage>::failure(name + ": corrupt or truncated image (" + stbReason() + ")");
    if (dw != w || dh != h) {
        stbi_image_free(pixels);
        return Result<HeightImage>::failure(name + ": corrupt or truncated image (header says " + sizeText(w, h) +
                                            ", data " + sizeText(dw, dh) + ")");
    }
    out.bits = sixteen ? 16 : 8;
    const std::size_t n = out.g.size();
    if (sixteen) {
        const auto* p = static_cast<const std::uint16_t*>(pixels);
        for (std::size_t i = 0; i < n; ++i) out.g[i] = float(p[i * std::size_t(keep)]) / 65535.0f;
    } else {
        const auto* p = static_cast<const std::uint8_t*>(pixels);
        for (std::size_t i = 0; i < n; ++i) out.g[i] = float(p[i * std::size_t(keep)]) / 255.0f;
    }
    stbi_image_free(pixels);
    return out;
}

Image placeholderImage(int size, int cell) {
    if (size < 1) size = 1;
    if (cell < 1) cell = 1;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            bool magenta = ((x / cell) + (y / cell)) % 2 == 0;
            std::uint8_t* t = image.texel(x, y);
            t[0] = magenta ? 255 : 0;
            t[1] = 0;
            t[2] = magenta ? 255 : 0;
            t[3] = 255;
        }
    return image;
}

std::string writePng(const std::string& path, int width, int height, const std::uint8_t* rgba) {
    if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
        return path + ": cannot write a " + sizeText(width, height) + " image";
    if (!rgba) return path + ": no pixel data";
    std::vector<unsigned char> png;
    auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<unsigned char>*>(context);
        const auto* p = static_cast<const unsigned char*>(data);
        out->insert(out->end(), p, p + size);
    };
    if (!stbi_write_png_to_func(append, &png, width, height, 4, rgba, width * 4) || png.empty())
        return path + ": PNG encoding failed";
    return writeFileAtomic(path, png.data(), png.size());
}

std::string writePng(const std::string& path, const Image& image) {
    if (image.rgba.size() != std::size_t(image.width) * std::size_t(image.height) * 4 || image.rgba.empty())
        return path + ": image has " + std::to_string(image.rgba.size()) + " bytes for " +
               sizeText(image.width, image.height) + " pixels";
    return writePng(path, image.width, image.height, image.rgba.data());
}

std::string writeHeightPng16(const std::string& path, const HeightImage& image) {
    const int w = image.width, h = image.height;
    if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)
        return path + ": cannot write a " + sizeText(w, h) + " image";
    if (image.g.size() != std::size_t(w) * std::size_t(h)) return path + ": height image has the wrong size";
    // stb_image_write has no 16-bit PNG: grey, 16 bits, each row filtered with Sub (a smooth
    // field compresses to its slopes), deflated by zlib.
    const std::size_t rowBytes = 1 + std::size_t(w) * 2;
    std::vector<unsigned char> raw(rowBytes * std::size_t(h));
    for (int y = 0; y < h; ++y) {
        unsigned char* row = &raw[std::size_t(y) * rowBytes];
        row[0] = 1;  // Sub
        for (int x = 0; x < w; ++x) {
            const float g = std::clamp(image.at(x, y), 0.0f, 1.0f);
            const unsigned v = unsigned(std::lround(g * 65535.0f));
            row[1 + 2 * std::size_t(x)] = (unsigned char)(v >> 8);
            row[2 + 2 * std::size_t(x)] = (unsigned char)(v & 255u);
        }
        // PNG's Sub is per byte: each byte minus the byte bpp (2) before it, mod 256. Backwards, so
        // the originals are still there to subtract.
        for (std::size_t i = rowBytes - 1; i >= 3; --i) row[i] = (unsigned char)(row[i] - row[i - 2]);
    }
    uLongf packedSize = compressBound(uLong(raw.size()));
    std::vector<unsigned char> packed(packedSize);
    if (compress2(packed.data(), &packedSize, raw.data(), uLong(raw.size()), 9) != Z_OK)
        return path + ": PNG compression failed";
    packed.resize(packedSize);

    std::vector<unsigned char> png = {137, 80, 78, 71, 13, 10, 26, 10};
    auto be32 = [&](std::uint32_t v) {
        for (int k = 3; k >= 0; --k) png.push_back((unsigned char)(v >> (8 * k)));
    };
    auto chunk = [&](const char* type, const unsigned char* data, std::size_t size) {
        be32(std::uint32_t(size));
        const std::size_t start = png.size();
        png.insert(png.end(), type, type + 4);
        png.insert(png.end(), data, data + size);
        be32(std::uint32_t(crc32(0, png.data() + start, uInt(size + 4))));
    };
    unsigned char ihdr[13];
    for (int k = 0; k < 4; ++k) ihdr[k] = (unsigned char)(std::uint32_t(w) >> (24 - 8 * k));
    for (int k = 0; k < 4; ++k) ihdr[4 + k] = (unsigned char)(std::uint32_t(h) >> (24 - 8 * k));
    ihdr[8] = 16, ihdr[9] = 0, ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0;  // 16-bit grey
    chunk("IHDR", ihdr, sizeof ihdr);
    chunk("IDAT", packed.data(), packed.size());
    chunk("IEND", nullptr, 0);
    return writeFileAtomic(path, png.data(), png.size());
}

}  // namespace texview
