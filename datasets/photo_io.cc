#include "datasets/photo_io.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

bool IsJpeg(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".jpg" || ext == ".jpeg";
}

unsigned Read16(const std::string& b, size_t at, bool big_endian) {
  const unsigned lo = static_cast<unsigned char>(b[at]), hi = static_cast<unsigned char>(b[at + 1]);
  return big_endian ? (lo << 8) | hi : (hi << 8) | lo;
}

uint32_t Read32(const std::string& b, size_t at, bool big_endian) {
  const uint32_t first = Read16(b, at, big_endian), second = Read16(b, at + 2, big_endian);
  return big_endian ? (first << 16) | second : (second << 16) | first;
}

// The orientation entry of an EXIF block ("Exif\0\0" then a TIFF header); 1 when absent.
int OrientationOfExif(const std::string& exif) {
  if (exif.size() < 14 || exif.compare(0, 6, std::string("Exif\0\0", 6)) != 0) return 1;
  const std::string tiff = exif.substr(6);
  const bool big = tiff.compare(0, 2, "MM") == 0;
  if (!big && tiff.compare(0, 2, "II") != 0) return 1;
  const uint32_t ifd = Read32(tiff, 4, big);
  if (ifd + 2 > tiff.size()) return 1;
  const unsigned entries = Read16(tiff, ifd, big);
  for (unsigned i = 0; i < entries; ++i) {
    const size_t entry = ifd + 2 + 12 * static_cast<size_t>(i);
    if (entry + 12 > tiff.size()) return 1;
    if (Read16(tiff, entry, big) != 0x0112) continue;
    const unsigned value = Read16(tiff, entry + 8, big);
    return value >= 1 && value <= 8 ? static_cast<int>(value) : 1;
  }
  return 1;
}

std::string DescribeDecoded(const cv::Mat& raw) {
  std::string what = raw.depth() == CV_16U ? "16-bit" : raw.depth() == CV_8U ? "8-bit" : "non-8-bit";
  what += raw.channels() == 1 ? " grey" : " colour";
  return what;
}

}  // namespace

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

int JpegExifOrientation(const std::string& bytes) {
  if (bytes.size() < 4 || static_cast<unsigned char>(bytes[0]) != 0xFF || static_cast<unsigned char>(bytes[1]) != 0xD8)
    return 1;
  size_t at = 2;
  while (at + 4 <= bytes.size() && static_cast<unsigned char>(bytes[at]) == 0xFF) {
    const unsigned marker = static_cast<unsigned char>(bytes[at + 1]);
    if (marker == 0xDA || marker == 0xD9) break;  // start of scan, end of image: no more metadata
    const unsigned length = Read16(bytes, at + 2, true);
    if (length < 2 || at + 2 + length > bytes.size()) break;
    if (marker == 0xE1) {
      const int orientation = OrientationOfExif(bytes.substr(at + 4, length - 2));
      if (orientation != 1) return orientation;
    }
    at += 2 + length;
  }
  return 1;
}

Photo ReadPhoto(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(path, "", "cannot read image: no such file");
  CheckImageSizeLimit(path);  // the header's size against core/input_limits.h, before decoding
  // ANYDEPTH|ANYCOLOR (not UNCHANGED) keeps the EXIF orientation, as IMREAD_COLOR does.
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty()) throw InputError(path, "", "cannot read image (not an image file, or damaged)");
  Photo photo;
  if (IsJpeg(path)) photo.orientation = JpegExifOrientation(ReadFileBytes(path));
  cv::Mat eight = raw;
  if (raw.depth() == CV_16U) {
    raw.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else if (raw.depth() != CV_8U) {
    throw InputError(path, "", "unsupported pixel depth (" + DescribeDecoded(raw) + "): expected 8- or 16-bit");
  }
  if (eight.channels() == 1) {
    cv::cvtColor(eight, photo.bgr, cv::COLOR_GRAY2BGR);
  } else {
    photo.bgr = eight;
  }
  if (raw.depth() != CV_8U || raw.channels() != 3) {
    photo.note = DescribeDecoded(raw) + " image converted to 8-bit colour";
  }
  return photo;
}

bool CopyableAsIs(const std::string& path, const Photo& photo) {
  const std::string ext = LowerExtension(path);
  return photo.note.empty() && photo.orientation == 1 && (IsJpeg(path) || ext == ".png");
}

MaskImage ReadMaskImage(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(path, "", "cannot read mask: no such file");
  CheckImageSizeLimit(path);  // the header's size against core/input_limits.h, before decoding
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty()) throw InputError(path, "", "cannot read mask (not an image file, or damaged)");
  if (raw.depth() != CV_8U) throw InputError(path, "", "mask must be an 8-bit image (0/255), found 16-bit or float");
  cv::Mat grey = raw;
  if (raw.channels() == 3) {
    std::vector<cv::Mat> planes;
    cv::split(raw, planes);
    if (!IsJpeg(path) &&
        (cv::countNonZero(planes[0] != planes[1]) > 0 || cv::countNonZero(planes[0] != planes[2]) > 0)) {
      throw InputError(path, "", "mask is a colour image: a mask must be grey 0/255");
    }
    cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
  }
  MaskImage out;
  double max_value = 0.0;
  cv::minMaxLoc(grey, nullptr, &max_value);
  const bool binary = cv::countNonZero((grey != 0) & (grey != max_value)) == 0;
  if (binary) {
    out.mask = grey != 0;  // 0/255, also from 0/1 masks
  } else {
    out.mask = grey >= 128;
    out.thresholded = true;
  }
  out.thresholded = out.thresholded || IsJpeg(path);
  return out;
}

void WriteImageFile(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  const std::string ext = LowerExtension(path);
  if (!cv::imencode(ext.empty() ? ".png" : ext, image, bytes)) throw InputError(path, "", "cannot encode the image");
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

std::string StorePhoto(const std::string& path, const Photo& photo, const std::string& out_dir,
                       const std::string& relative_stem) {
  const bool copy = CopyableAsIs(path, photo);
  const std::string relative = relative_stem + (copy ? LowerExtension(path) : ".png");
  const std::string target = (fs::path(out_dir) / relative).string();
  std::error_code error;
  fs::create_directories(fs::path(target).parent_path(), error);
  if (copy) {
    fs::copy_file(path, target, fs::copy_options::overwrite_existing, error);
    if (error) throw InputError(target, "", "cannot copy the image: " + error.message());
  } else {
    WriteImageFile(target, photo.bgr);
  }
  return relative;
}

}  // namespace rovio
