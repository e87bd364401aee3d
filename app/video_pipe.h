#pragma once
// H.264 video through the `ffmpeg` program: raw RGBA frames down a pipe into its standard input
// (docs/export.md says why a pipe and not libavcodec). ffmpeg runs in its own process group, so
// a Ctrl+C at the terminal reaches texview alone, which then closes the pipe: ffmpeg encodes
// every frame it was sent and finishes the file. If texview dies instead, ffmpeg reads the end of
// the pipe all the same and finishes the file it was writing.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <sys/types.h>

namespace texview::app {

enum class VideoContainer { Mp4, Mkv };

struct VideoSettings {
    int width = 0, height = 0;  // even: H.264 at 4:2:0 halves both for the chroma (kept for 4:4:4 too)
    double fps = 30;
    int crf = 18;  // x264's constant rate factor, 0 (lossless in YUV) to 51
    // 4:4:4 (High 4:4:4 profile) instead of 4:2:0: colour at full resolution, but browsers,
    // QuickTime and hardware decoders play only 4:2:0.
    bool fullChroma = false;
    VideoContainer container = VideoContainer::Mp4;
};

// The program run: $TEXVIEW_FFMPEG where set, else `ffmpeg` on the PATH.
std::string ffmpegProgram();

class VideoPipe {
public:
    VideoPipe() = default;
    ~VideoPipe();
    VideoPipe(const VideoPipe&) = delete;
    VideoPipe& operator=(const VideoPipe&) = delete;

    // Starts ffmpeg writing `file` (replaced). `name` is what messages call the video (the user's
    // -o, where `file` is the temporary file beside it). Returns "" or the reason, naming `name`
    // or the program ("... needs the ffmpeg program ...: not found"). Once `cancel` is set, a
    // write that ffmpeg does not take returns at once (stopped() says so), and close() ends an
    // ffmpeg that makes no progress for kStallS.
    std::string open(const std::string& file, const std::string& name, const VideoSettings& settings,
                     const std::atomic<bool>* cancel = nullptr);
    // One frame of width x height x 4 bytes. "" or the reason (ffmpeg stopped: its own message).
    // "" with stopped() true when the cancel flag ended the write before ffmpeg took the frame.
    std::string write(const std::uint8_t* rgba);
    // Ends the input and waits for ffmpeg to finish the file. "" or the reason.
    std::string close();
    bool isOpen() const { return pid_ > 0; }
    bool stopped() const { return stopped_; }

    // After a stop, an ffmpeg that uses no CPU and writes nothing for this long is ended.
    static constexpr double kStallS = 3;

private:
    std::string failure(const std::string& what);
    std::string ffmpegSaid();
    std::string file_, name_;
    const std::atomic<bool>* cancel_ = nullptr;
    std::size_t frameBytes_ = 0;
    int fd_ = -1, logFd_ = -1;
    pid_t pid_ = -1;
    bool stopped_ = false;
};

}  // namespace texview::app
