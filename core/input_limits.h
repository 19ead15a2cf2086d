#pragma once

// The limits on what the workbench reads and serves (docs/limits.md): every
// input a person or a robot hands over is refused with one InputError line
// (naming the file, what was found and the limit) before it can exhaust memory
// or the stack. The numbers are far above any real dataset of the project and
// far below what would make the machine swap or kill the process.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>

#include "core/error.h"

namespace rovio {

// ---- Images (datasets/photo_io, core/dataset, every cv::imread on user input) ----

// Widest or tallest image read: 16384 pixels a side (a Rovio frame is 640x480,
// a 50 Mpx phone photograph 8160x6120).
inline constexpr int kMaxImageSide = 16384;
// Most pixels in one image: 64 Mpx (8192x8192), 192 MB as 8-bit BGR. Checked
// from the PNG/JPEG header before decoding, and given to OpenCV as
// OPENCV_IO_MAX_IMAGE_PIXELS (its own default is 2^30) for every other reader.
inline constexpr int64_t kMaxImagePixels = int64_t{64} * 1024 * 1024;

// ---- JSON (core/json_fields ReadJsonFile/ParseJsonText: manifests, parameter files, COCO, scenes) ----

// Largest JSON input: 64 MiB (a 100,000-frame manifest is about 20 MB).
inline constexpr size_t kMaxJsonBytes = size_t{64} * 1024 * 1024;
// Deepest nesting of arrays and objects: 256 (the project's files nest < 10
// deep). nlohmann's parser and destructor are iterative, but copying,
// comparing and dumping a value recurse: 100,000 levels would overflow the stack.
inline constexpr int kMaxJsonDepth = 256;
// Most values (numbers, strings, arrays, objects...) in one JSON input: 4
// million; bounds the parsed document to a few hundred MB whatever its shape.
inline constexpr size_t kMaxJsonValues = 4'000'000;

// ---- Datasets (core/dataset LoadDataset) ----

// Most frames in one manifest: 100,000 (a 360-degree scan is 36 frames, a
// calibration session a few hundred).
inline constexpr size_t kMaxDatasetFrames = 100'000;

// ---- Tables (core/delimited_rows: points CSV, fit-curve x,y, calibration tables) ----

// Largest table file: 16 MiB.
inline constexpr size_t kMaxTableBytes = size_t{16} * 1024 * 1024;
// Most rows (lines that are not blank or comments): 100,000.
inline constexpr size_t kMaxTableRows = 100'000;
// Most fields on one row: 32 (the widest table has 5 columns).
inline constexpr size_t kMaxTableFields = 32;

// ---- The Rovio's HTTP API (robot/rovio_client, robot/sim_rovio) ----

// Largest reply the client accepts: 1 MiB (a 640x480 JPEG is < 100 kB, GetReport < 1 kB).
inline constexpr size_t kMaxRovioReplyBytes = size_t{1} * 1024 * 1024;
// The simulated Rovio: most bytes it reads for one request (request line,
// headers and body together): 256 KiB; a longer request is cut.
inline constexpr size_t kMaxSimRequestBytes = size_t{256} * 1024;
// The simulated Rovio: longest time a client may take to send one request
// (request line to the end of its body): 3 s; a slower one is cut.
inline constexpr double kMaxSimRequestSeconds = 3.0;
// The simulated Rovio: connections served at once (a real Rovio serves 20; the
// simulator serves more so that clients stuck sending cannot starve the others).
inline constexpr int kSimServerThreads = 64;

// ---- Image headers ----

struct ImageHeaderSize {
  int64_t width = 0;
  int64_t height = 0;
  const char* format = "";  // "PNG" or "JPEG"
};

namespace input_limits_detail {

inline uint32_t BigEndian(const unsigned char* p, int bytes) {
  uint32_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | p[i];
  return value;
}

}  // namespace input_limits_detail

// The width and height a PNG (IHDR) or JPEG (first SOFn marker) header
// claims, read without decoding; nullopt for other formats or a header that
// cannot be read (the decoder then reports the damage).
inline std::optional<ImageHeaderSize> ReadImageHeaderSize(const std::string& path) {
  using input_limits_detail::BigEndian;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const std::streamsize got = in.gcount();
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (got >= 24 && std::equal(kPng, kPng + 8, head.begin())) {
    if (head[12] != 'I' || head[13] != 'H' || head[14] != 'D' || head[15] != 'R') return std::nullopt;
    return ImageHeaderSize{BigEndian(&head[16], 4), BigEndian(&head[20], 4), "PNG"};
  }
  if (got < 4 || head[0] != 0xFF || head[1] != 0xD8) return std::nullopt;
  // JPEG: walk the marker segments (bounded: each step moves forward in the file).
  in.clear();
  std::streamoff at = 2;
  for (int segments = 0; segments < 100000; ++segments) {
    unsigned char marker[2];
    in.seekg(at);
    if (!in.read(reinterpret_cast<char*>(marker), 2) || marker[0] != 0xFF) return std::nullopt;
    if (marker[1] == 0xFF) {  // fill byte
      at += 1;
      continue;
    }
    const unsigned code = marker[1];
    if (code == 0xD8 || code == 0x01 || (code >= 0xD0 && code <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    if (code == 0xD9 || code == 0xDA) return std::nullopt;  // end of image, start of scan: no SOF before
    unsigned char segment[7];
    if (!in.read(reinterpret_cast<char*>(segment), 7)) return std::nullopt;
    const uint32_t length = BigEndian(segment, 2);
    if (length < 2) return std::nullopt;
    const bool sof = code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC;
    if (sof) return ImageHeaderSize{BigEndian(&segment[5], 2), BigEndian(&segment[3], 2), "JPEG"};
    at += 2 + static_cast<std::streamoff>(length);
  }
  return std::nullopt;
}

// Gives OpenCV the pixel limit (OPENCV_IO_MAX_IMAGE_PIXELS, unless the user set
// it) before its first decode, so that every cv::imread refuses a larger image
// instead of allocating it. Called by the readers of this header's limits.
inline void ApplyImageLimitToOpenCv() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), 0); });
}

// The problem text for an image of `width` x `height` above the limits; "" within them.
inline std::string ImageSizeProblem(int64_t width, int64_t height, const std::string& how) {
  if (width <= kMaxImageSide && height <= kMaxImageSide && width * height <= kMaxImagePixels) return "";
  return "image is " + std::to_string(width) + "x" + std::to_string(height) + " pixels (" + how +
         "), above the limit of " + std::to_string(kMaxImageSide) + " pixels a side and " +
         std::to_string(kMaxImagePixels) + " pixels (core/input_limits.h)";
}

// InputError "FILE: image is WxH pixels (PNG header), above the limit of ..."
// when the header claims more than the limits; nothing is decoded.
inline void CheckImageSizeLimit(const std::string& path) {
  ApplyImageLimitToOpenCv();
  const std::optional<ImageHeaderSize> size = ReadImageHeaderSize(path);
  if (!size) return;
  const std::string problem = ImageSizeProblem(size->width, size->height, std::string(size->format) + " header");
  if (!problem.empty()) throw InputError(path, "", problem);
}

// InputError "FILE: file is N bytes, above the limit of M bytes for WHAT (core/input_limits.h)".
inline void CheckFileBytes(const std::string& path, uint64_t bytes, uint64_t limit, const std::string& what) {
  if (bytes <= limit) return;
  throw InputError(path, "",
                   "file is " + std::to_string(bytes) + " bytes, above the limit of " + std::to_string(limit) +
                       " bytes for " + what + " (core/input_limits.h)");
}

// The same for the file at `path`, by its size on disk, before it is read (no
// check when the size cannot be had: the reader then reports the file).
inline void CheckFileSizeLimit(const std::string& path, uint64_t limit, const std::string& what) {
  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  if (!error) CheckFileBytes(path, bytes, limit, what);
}

// Runs `read`, naming `file` in an InputError that names no file (the limits
// of core/delimited_rows, which sees only the text).
template <typename F>
auto NamingFile(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const InputError& e) {
    if (!e.file().empty() || file.empty()) throw;
    throw InputError(file, e.field(), e.problem());
  }
}

}  // namespace rovio
