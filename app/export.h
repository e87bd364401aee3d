#pragma once
// Rendering a camera path to a video or an image sequence (docs/export.md): the frame loop
// shared by `texview render --path` and the viewer's Export dialog. No GL, no terminal: the
// caller gets progress through a callback and stops the export through a flag.
#include <texview/camera_path.h>
#include <texview/scene.h>

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace texview::app {

enum class ExportKind { Video, Sequence };
// Where the threads go: every frame's tiles (one renderer), or whole frames at once (a renderer
// a thread, each on one thread).
enum class ExportSplit { Tiles, Frames };

// Video quality: x264's constant rate factor and the chroma resolution. PSNR against the frames,
// default.json at 1280x720 (docs/export.md): standard 33-41 dB, high 41-50 dB (near view - far).
enum class VideoQuality {
    Standard,  // 4:2:0, crf 18: plays everywhere (browsers, phones, QuickTime)
    High,      // 4:4:4, crf 6: colour edges kept; plays in ffmpeg, VLC, mpv, not in browsers
};
int crfOf(VideoQuality q);

struct ExportJob {
    Scene scene;            // every override applied; the camera gives near and far
    std::string scenePath;  // names the scene in messages
    CameraPath path;
    double fps = 30;
    std::string out;        // NAME.mp4, NAME.mkv or a pattern such as frames/%05d.png
    VideoQuality quality = VideoQuality::Standard;
    std::optional<int> crf;  // 0-51 (lower is better) instead of the quality's own
    bool qualityGiven = false;  // --quality on the command line: refused for a PNG sequence, as --crf
    bool resume = false;    // image sequences: keep the frames whose files are complete
    ExportSplit split = ExportSplit::Tiles;
    // Inputs besides the scene's own (sceneInputs, outputs.h) as {file, what it is}: the --path
    // file. No frame may be one of them.
    std::vector<std::pair<std::string, std::string>> inputs;
};

struct ExportProgress {
    int done = 0;     // frames in the output, skipped ones included
    int skipped = 0;  // complete frames kept from before (--resume)
    int total = 0;
    double framesPerS = 0;   // frames rendered a second so far (skipped ones not counted)
    double secondsLeft = 0;  // at that rate
};

struct ExportResult {
    std::string error;  // "" or one line naming the file
    int frames = 0;     // frames the output holds (a stopped video: the first `frames`)
    int total = 0;
    int skipped = 0;
    bool stopped = false;  // by the cancel flag, before the last frame
    std::string backup;    // a stopped video that replaced a file: where the old one is kept (OUT.bak)
    double seconds = 0;
};

// The kind of output `out` names, or the reason it names none: a video ends in .mp4 or .mkv, an
// image sequence holds one printf integer conversion (%d, %05d) and ends in .png (any case).
Result<ExportKind> exportKindOf(const std::string& out);
// Frame k's file name from a sequence pattern (its one %d, %%s as %).
std::string sequenceFileName(const std::string& pattern, int frame);
// The frame number whose file name (no folder) `name` is under the pattern's file name, if any.
std::optional<int> frameOfName(const std::string& patternName, const std::string& name);
// The file is a regular file and a whole PNG of width x height (signature, size and its end
// chunk): --resume keeps it once it also decodes.
bool isCompletePng(const std::string& file, int width, int height);
// The record beside a sequence that --resume checks its frames against: FOLDER/.NAME.export.
std::string sequenceRecordName(const std::string& pattern);
// What the record holds for this export: a hash of the scene and the camera path, the size, the fps.
std::string sequenceRecord(const ExportJob& job);

// What can be refused before the first frame: fps, the output's name and size, ffmpeg, the
// folder, an output file that is a folder, a FIFO, write-protected or one of the inputs, and
// --resume over frames of another export. "" or the line.
std::string checkExport(const ExportJob& job);

// Renders the frames in order and writes them. `progress` is called after every frame, on one
// thread at a time, from whichever thread wrote it. Setting `cancel` stops after the frames being
// rendered: a video is closed (it plays, holding the frames done), a sequence keeps its files.
ExportResult runExport(const ExportJob& job, const std::atomic<bool>& cancel,
                       const std::function<void(const ExportProgress&)>& progress);

// `texview render --path P --fps F`: runExport with progress on stderr (rewritten in place on a
// terminal, else a line every few seconds) and a clean stop on SIGINT or SIGTERM (export_cli.cpp).
// Returns the exit status: 0, 2 for bad input or a failed write, 130/143 when stopped by a signal.
int runExportCommand(const ExportJob& job);

}  // namespace texview::app
