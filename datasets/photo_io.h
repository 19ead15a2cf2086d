#pragma once

// Reading photographs and masks as real files come: any size, 16-bit or grey
// PNGs, JPEGs with an EXIF orientation. Used by the dataset imports and
// `rovio dataset check` (docs/dataset.md, "Importing").

#include <opencv2/core.hpp>
#include <string>

namespace rovio {

struct Photo {
  cv::Mat bgr;          // CV_8UC3, EXIF orientation applied
  int orientation = 1;  // the file's EXIF orientation (1: none or upright)
  std::string note;     // how the file was converted ("" when it was 8-bit colour already)
};

// The image at `path` as 8-bit BGR, the way cv::imread(IMREAD_COLOR) shows it
// (so the EXIF orientation is honoured): 16-bit images are scaled to 8 bits
// and grey ones expanded, with a note saying so. InputError naming the file
// when it is missing or not a readable image.
Photo ReadPhoto(const std::string& path);

// The EXIF orientation tag (1..8) of JPEG bytes; 1 when there is none.
int JpegExifOrientation(const std::string& bytes);

// True when the bytes of `path` can be copied into a dataset unchanged: the
// file is a JPEG or PNG that ReadPhoto reads without conversion or rotation.
bool CopyableAsIs(const std::string& path, const Photo& photo);

struct MaskImage {
  cv::Mat mask;              // CV_8UC1, 0/255
  bool thresholded = false;  // grey values were present and thresholded at 128
};

// A mask file as 0/255: grey, or colour with equal channels; a JPEG, or a PNG
// with grey values, is thresholded at 128 (`thresholded`); 0/1 masks become
// 0/255. InputError naming the file otherwise.
MaskImage ReadMaskImage(const std::string& path);

// The file's extension in lower case (".jpg").
std::string LowerExtension(const std::string& path);

// Writes an encoded image (the format from the extension) atomically.
void WriteImageFile(const std::string& path, const cv::Mat& image);

// Puts the photograph read from `path` into the folder `out_dir` as
// `relative_stem` plus an extension: the file itself when CopyableAsIs, else
// photo.bgr as a PNG (converted, turned upright). Returns the relative path.
std::string StorePhoto(const std::string& path, const Photo& photo, const std::string& out_dir,
                       const std::string& relative_stem);

}  // namespace rovio
