#include "datasets/texture.h"

#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace rovio {
namespace {

// Smooth noise in [0, 1] at `cells` cells across a size x size tile that repeats.
cv::Mat1f TileableNoise(std::mt19937_64& rng, int size, int cells) {
  cv::Mat1f coarse(cells, cells);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  for (int y = 0; y < cells; ++y) {
    for (int x = 0; x < cells; ++x) coarse(y, x) = uniform(rng);
  }
  // Wrap a border so the upsampled tile joins at its edges.
  cv::Mat1f padded;
  cv::copyMakeBorder(coarse, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  cv::Mat1f big;
  const double scale = static_cast<double>(size) / cells;
  cv::resize(padded, big, cv::Size(), scale, scale, cv::INTER_CUBIC);
  const int border = static_cast<int>(std::lround(2 * scale));
  return big(cv::Rect(border, border, size, size)).clone();
}

cv::Mat1f GaussianNoise(std::mt19937_64& rng, int rows, int cols, float sigma) {
  cv::Mat1f noise(rows, cols);
  std::normal_distribution<float> normal(0.0f, sigma);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) noise(y, x) = normal(rng);
  }
  return noise;
}

// Gaussian blur of a repeating tile (OpenCV's filters have no wrap-around border).
template <typename MatT>
void WrapBlur(MatT& image, cv::Size ksize, double sigma_x, double sigma_y) {
  const int bx = ksize.width / 2 + 1, by = ksize.height / 2 + 1;
  MatT padded;
  cv::copyMakeBorder(image, padded, by, by, bx, bx, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, padded, ksize, sigma_x, sigma_y);
  padded(cv::Rect(bx, by, image.cols, image.rows)).copyTo(image);
}

cv::Scalar ToScalar(const cv::Vec3f& c) { return cv::Scalar(c[0], c[1], c[2]); }

cv::Vec3f RandomColor(std::mt19937_64& rng, float min_value, float max_value) {
  std::uniform_real_distribution<float> u(min_value, max_value);
  return {u(rng), u(rng), u(rng)};
}

const std::array<const char*, 16> kWords = {
    "ROVIO", "LAB", "FRAGILE", "THIS SIDE UP", "CORNELL", "ROBOT", "MAP", "EXIT",
    "ROOM 212", "SLAM", "VISION", "NO FOOD", "CS 4758", "HANDLE WITH CARE", "42", "SEMINAR"};

void DrawText(cv::Mat3f& image, std::mt19937_64& rng, cv::Point origin, double scale,
              const cv::Vec3f& color) {
  std::uniform_int_distribution<int> pick(0, static_cast<int>(kWords.size()) - 1);
  const int thickness = std::max(1, static_cast<int>(scale * 2));
  cv::putText(image, kWords[pick(rng)], origin, cv::FONT_HERSHEY_SIMPLEX, scale, ToScalar(color),
              thickness, cv::LINE_AA);
}

// A poster: coloured ground with shapes and text; gives features to match.
void DrawPoster(cv::Mat3f& image, std::mt19937_64& rng, cv::Rect area) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  cv::rectangle(image, area, ToScalar(RandomColor(rng, 0.05f, 0.9f)), cv::FILLED);
  cv::rectangle(image, area, ToScalar(RandomColor(rng, 0.0f, 0.3f)), 2);
  const int shapes = 3 + static_cast<int>(u(rng) * 6);
  for (int i = 0; i < shapes; ++i) {
    const cv::Point c(area.x + static_cast<int>(u(rng) * area.width),
                      area.y + static_cast<int>(u(rng) * area.height));
    const int r = 4 + static_cast<int>(u(rng) * std::min(area.width, area.height) * 0.25f);
    const cv::Scalar color = ToScalar(RandomColor(rng, 0.0f, 1.0f));
    switch (i % 3) {
      case 0: cv::circle(image, c, r, color, cv::FILLED, cv::LINE_AA); break;
      case 1: cv::rectangle(image, cv::Rect(c.x - r, c.y - r / 2, 2 * r, r), color, cv::FILLED); break;
      default: cv::line(image, c, c + cv::Point(r * 2, r), color, 3, cv::LINE_AA); break;
    }
  }
  const double scale = std::max(0.4, area.width / 260.0);
  for (int line = 0; line < 2; ++line) {
    DrawText(image, rng, cv::Point(area.x + 6, area.y + area.height - 10 - line * static_cast<int>(28 * scale)),
             scale, RandomColor(rng, 0.0f, 1.0f));
  }
}

cv::Mat3f Carpet(const Material& m, std::mt19937_64& rng) {
  const int size = 1024;  // 2 m at 2 mm texels
  // Tufts of the palette's colours (about 8 mm), a faint large-scale wear pattern
  // and per-texel fibre speckle: like the papers' multi-coloured lab carpet.
  const cv::Mat1f tufts = TileableNoise(rng, size, 256) * 0.75f + TileableNoise(rng, size, 48) * 0.25f;
  const cv::Mat1f wear = TileableNoise(rng, size, 8);
  const cv::Mat1f speckle = GaussianNoise(rng, size, size, 0.06f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = static_cast<int>(m.colors.size());
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float p = std::clamp((tufts(y, x) - 0.25f) / 0.5f, 0.0f, 0.999f);
      int index = static_cast<int>(p * n);
      if (u(rng) < 0.04f) index = static_cast<int>(u(rng) * n) % n;  // stray fibres of another colour
      const float shade = 1.0f + speckle(y, x) + 0.12f * (wear(y, x) - 0.5f);
      image(y, x) = m.colors[index] * std::max(0.2f, shade);
    }
  }
  WrapBlur(image, cv::Size(3, 3), 0.6, 0.6);
  return image;
}

cv::Mat3f Wall(const Material& m, std::mt19937_64& rng) {
  const int cols = 2048, rows = 512;  // 10.24 m x 2.56 m at 5 mm texels
  const float texel = static_cast<float>(m.texel_m);
  const cv::Vec3f paint = m.colors[0];
  const cv::Vec3f base = m.colors.size() > 1 ? m.colors[1] : paint * 0.4f;
  cv::Mat3f image(rows, cols, paint);
  const cv::Mat1f blotch = TileableNoise(rng, cols, 64)(cv::Rect(0, 0, cols, rows));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto row_of = [&](float z_m) { return rows - 1 - static_cast<int>(z_m / texel); };

  // A door, posters, outlets and a notice board give the walls features.
  const int posters = static_cast<int>(std::lround(14 * m.feature_density));
  for (int i = 0; i < posters; ++i) {
    const int w = static_cast<int>((0.25f + 0.6f * u(rng)) / texel);
    const int h = static_cast<int>((0.2f + 0.5f * u(rng)) / texel);
    const float bottom = 0.12f + 0.9f * u(rng);
    const int x = static_cast<int>(u(rng) * (cols - w));
    DrawPoster(image, rng, cv::Rect(x, row_of(bottom) - h, w, h));
  }
  for (int i = 0; i < static_cast<int>(6 * m.feature_density); ++i) {
    const int x = static_cast<int>(u(rng) * (cols - 30));
    const int y = row_of(0.3f);
    cv::rectangle(image, cv::Rect(x, y - 24, 16, 24), cv::Scalar(0.85, 0.85, 0.82), cv::FILLED);
    cv::rectangle(image, cv::Rect(x + 4, y - 18, 2, 6), cv::Scalar(0.05, 0.05, 0.05), cv::FILLED);
    cv::rectangle(image, cv::Rect(x + 10, y - 18, 2, 6), cv::Scalar(0.05, 0.05, 0.05), cv::FILLED);
  }
  if (m.feature_density > 0.0) {
    const int door_x = static_cast<int>(u(rng) * (cols - 200));
    const cv::Vec3f door = RandomColor(rng, 0.15f, 0.45f);
    cv::rectangle(image, cv::Rect(door_x, row_of(2.05f), 180, row_of(0.0f) - row_of(2.05f)), ToScalar(door),
                  cv::FILLED);
    cv::rectangle(image, cv::Rect(door_x, row_of(2.05f), 180, row_of(0.0f) - row_of(2.05f)),
                  ToScalar(door * 0.5f), 4);
    cv::circle(image, cv::Point(door_x + 160, row_of(1.0f)), 6, cv::Scalar(0.8, 0.75, 0.4), cv::FILLED,
               cv::LINE_AA);
  }
  // Scuffs near the floor.
  for (int i = 0; i < 30; ++i) {
    const cv::Point c(static_cast<int>(u(rng) * cols), row_of(0.09f + 0.1f * u(rng)));
    cv::ellipse(image, c, cv::Size(2 + static_cast<int>(u(rng) * 6), 1 + static_cast<int>(u(rng) * 2)), 0, 0,
                360, ToScalar(paint * (0.8f + 0.1f * u(rng))), cv::FILLED, cv::LINE_AA);
  }
  // Baseboard with a lighter lip (none when baseboard_m is 0: the paint meets the floor).
  if (m.baseboard_m > 0.0) {
    const int top = row_of(static_cast<float>(m.baseboard_m));
    const int lip = std::max(top, row_of(static_cast<float>(m.baseboard_m - std::min(0.005, m.baseboard_m / 4.0))));
    cv::rectangle(image, cv::Point(0, top), cv::Point(cols - 1, rows - 1), ToScalar(base), cv::FILLED);
    cv::rectangle(image, cv::Point(0, top), cv::Point(cols - 1, lip), ToScalar(base * 1.6f), cv::FILLED);
  }
  const cv::Mat1f fine = GaussianNoise(rng, rows, cols, 0.015f);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) image(y, x) *= 1.0f + 0.06f * (blotch(y, x) - 0.5f) + fine(y, x);
  }
  return image;
}

cv::Mat3f Cardboard(const Material& m, std::mt19937_64& rng) {
  const int size = 512;  // 1.02 m at 2 mm
  const cv::Vec3f color = m.colors[0];
  cv::Mat1f fibres = GaussianNoise(rng, size, size, 0.06f);
  WrapBlur(fibres, cv::Size(31, 1), 8.0, 0.5);
  const cv::Mat1f blotch = TileableNoise(rng, size, 12);
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) image(y, x) = color * (1.0f + 2.0f * fibres(y, x) + 0.1f * (blotch(y, x) - 0.5f));
  }
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  // Tape, print and a barcode.
  const int tape_y = static_cast<int>(u(rng) * size * 0.6f);
  cv::rectangle(image, cv::Rect(0, tape_y, size, 24), ToScalar(color * 1.25f + cv::Vec3f(0.05f, 0.05f, 0.05f)),
                cv::FILLED);
  for (int i = 0; i < static_cast<int>(3 * m.feature_density) + 1; ++i) {
    const cv::Vec3f ink = u(rng) < 0.5f ? cv::Vec3f(0.03f, 0.03f, 0.03f) : cv::Vec3f(0.45f, 0.05f, 0.04f);
    DrawText(image, rng, cv::Point(static_cast<int>(u(rng) * size * 0.5f), 40 + static_cast<int>(u(rng) * (size - 60))),
             0.6 + 0.8 * u(rng), ink);
  }
  const int bx = static_cast<int>(u(rng) * (size - 80)), by = static_cast<int>(u(rng) * (size - 60));
  for (int x = 0; x < 70; x += 2 + static_cast<int>(u(rng) * 3)) {
    cv::line(image, cv::Point(bx + x, by), cv::Point(bx + x, by + 40), cv::Scalar(0.02, 0.02, 0.02), 1);
  }
  const cv::Point arrow(static_cast<int>(u(rng) * (size - 60)) + 30, static_cast<int>(u(rng) * (size - 90)) + 80);
  cv::arrowedLine(image, arrow, arrow - cv::Point(0, 60), cv::Scalar(0.03, 0.03, 0.03), 5, cv::LINE_AA, 0, 0.3);
  return image;
}

cv::Mat3f Ribbed(const Material& m, std::mt19937_64& rng) {
  const int size = 512;
  const cv::Mat1f noise = GaussianNoise(rng, size, size, 0.02f);
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float rib = 0.08f * std::sin(2.0f * 3.14159265f * x / 16.0f);
      image(y, x) = m.colors[0] * (1.0f + rib + noise(y, x));
    }
  }
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int band = size / 3 + static_cast<int>(u(rng) * size / 4);
  cv::rectangle(image, cv::Rect(size / 5, band, size / 3, 40), ToScalar(m.colors[0] * 2.2f), cv::FILLED);
  DrawText(image, rng, cv::Point(size / 5 + 6, band + 30), 0.7, cv::Vec3f(0.02f, 0.02f, 0.02f));
  return image;
}

cv::Mat3f Wood(const Material& m, std::mt19937_64& rng) {
  const int size = 512;
  cv::Mat1f grain = GaussianNoise(rng, size, size, 0.25f);
  WrapBlur(grain, cv::Size(1, 61), 0.5, 20.0);
  const cv::Vec3f a = m.colors[0], b = m.colors.size() > 1 ? m.colors[1] : m.colors[0] * 0.7f;
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float w = 0.5f + 0.5f * std::sin(x * 0.15f + 12.0f * grain(y, x));
      image(y, x) = a * w + b * (1.0f - w);
    }
  }
  return image;
}

cv::Mat3f Fabric(const Material& m, std::mt19937_64& rng) {
  const int size = 512;
  const cv::Mat1f noise = GaussianNoise(rng, size, size, 0.08f);
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float weave = ((x / 2 + y / 2) % 2) ? 0.05f : -0.05f;
      image(y, x) = m.colors[0] * (1.0f + weave + noise(y, x));
    }
  }
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 3; ++i) {
    const int y = static_cast<int>(u(rng) * size);
    cv::line(image, cv::Point(0, y), cv::Point(size - 1, y + static_cast<int>(40 * (u(rng) - 0.5f))),
             ToScalar(m.colors[0] * 0.5f), 3, cv::LINE_AA);
  }
  const int zx = static_cast<int>(u(rng) * size);
  cv::line(image, cv::Point(zx, 0), cv::Point(zx, size - 1), cv::Scalar(0.6, 0.6, 0.55), 4);
  return image;
}

cv::Mat3f Metal(const Material& m, std::mt19937_64& rng) {
  const int size = 256;
  cv::Mat1f streaks = GaussianNoise(rng, size, size, 0.08f);
  WrapBlur(streaks, cv::Size(1, 31), 0.5, 10.0);
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) image(y, x) = m.colors[0] * (1.0f + streaks(y, x));
  }
  return image;
}

// Fraction of the texel [x - texel/2, x + texel/2] covered by joints of width
// `joint` centred on the multiples of `pitch` (a box filter, so thin joints
// keep their average darkness instead of aliasing).
float JointCoverage(double x, double texel, double pitch, double joint) {
  if (joint <= 0.0) return 0.0f;
  const double nearest = std::round(x / pitch) * pitch;
  const double lo = std::max(x - texel / 2, nearest - joint / 2), hi = std::min(x + texel / 2, nearest + joint / 2);
  return static_cast<float>(std::clamp((hi - lo) / texel, 0.0, 1.0));
}

// Texel size that puts a whole number of `pitch` repeats in `texels` texels,
// nearest to the requested one: the joints then repeat seamlessly with the map.
double WholeRepeatTexel(double texel_m, double pitch, int texels) {
  const double repeats = std::max(1.0, std::round(texels * texel_m / pitch));
  return repeats * pitch / texels;
}

cv::Mat3f Tiles(const Material& m, std::mt19937_64& rng, double texel) {
  const int size = 1024;
  const int per_side = static_cast<int>(std::lround(size * texel / m.tile_m));
  const cv::Vec3f tile = m.colors[0];
  const cv::Vec3f grout = m.colors.size() > 1 ? m.colors[1] : tile * 0.45f;
  // Each tile a little lighter or darker, and a little off in hue: fired tiles differ.
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<cv::Vec3f> tint(static_cast<size_t>(per_side) * per_side);
  for (cv::Vec3f& t : tint) {
    const float shade = 1.0f + 0.04f * normal(rng);
    for (int c = 0; c < 3; ++c) t[c] = shade * (1.0f + 0.012f * normal(rng));
  }
  const cv::Mat1f mottle = TileableNoise(rng, size, 64);
  const cv::Mat1f speckle = GaussianNoise(rng, size, size, 0.015f);
  cv::Mat3f image(size, size);
  for (int y = 0; y < size; ++y) {
    const double ty = (y + 0.5) * texel;
    const int j = static_cast<int>(ty / m.tile_m) % per_side;
    const float gy = JointCoverage(ty, texel, m.tile_m, m.grout_m);
    for (int x = 0; x < size; ++x) {
      const double tx = (x + 0.5) * texel;
      const int i = static_cast<int>(tx / m.tile_m) % per_side;
      const float gx = JointCoverage(tx, texel, m.tile_m, m.grout_m);
      const float joint = 1.0f - (1.0f - gx) * (1.0f - gy);
      const float grain = 1.0f + 0.04f * (mottle(y, x) - 0.5f) + speckle(y, x);
      const cv::Vec3f face = tile.mul(tint[static_cast<size_t>(j) * per_side + i]);
      image(y, x) = (face * (1.0f - joint) + grout * joint) * grain;
    }
  }
  return image;
}

// Planks along the map's x (s) axis, `plank_m` wide, in rows with staggered
// ends: grain between two colours, each plank its own tone, dark seams.
cv::Mat3f Planks(const Material& m, std::mt19937_64& rng, double texel) {
  const int cols = 2048, rows = 1024;
  const int per_column = static_cast<int>(std::lround(rows * texel / m.plank_m));
  const double length = cols * texel;
  const cv::Vec3f a = m.colors[0], b = m.colors.size() > 1 ? m.colors[1] : m.colors[0] * 0.7f;
  const cv::Vec3f seam = m.colors.size() > 2 ? m.colors[2] : cv::Vec3f(std::min(a[0], b[0]), std::min(a[1], b[1]),
                                                                        std::min(a[2], b[2])) * 0.3f;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  // Ends of the planks of each row: 3-4 m of floor in planks of random length, every row shifted.
  struct Row {
    std::vector<double> ends;  // increasing, the first at `offset`, all below offset + length
    std::vector<float> tone, phase;
  };
  std::vector<Row> plank_rows(per_column);
  const int pieces = std::max(2, static_cast<int>(std::lround(length / 1.1)));
  for (Row& row : plank_rows) {
    std::vector<double> weights(pieces);
    double total = 0.0;
    for (double& w : weights) total += (w = 0.6 + 0.8 * u(rng));
    double at = u(rng) * length;
    for (int k = 0; k < pieces; ++k) {
      row.ends.push_back(at);
      row.tone.push_back(static_cast<float>(u(rng)));
      row.phase.push_back(static_cast<float>(6.2832 * u(rng)));
      at += weights[k] / total * length;
    }
  }
  cv::Mat1f grain = GaussianNoise(rng, rows, cols, 0.25f);
  WrapBlur(grain, cv::Size(121, 1), 40.0, 0.5);  // streaks along the plank
  const cv::Mat1f speckle = GaussianNoise(rng, rows, cols, 0.02f);
  cv::Mat3f image(rows, cols);
  for (int y = 0; y < rows; ++y) {
    const double ty = (y + 0.5) * texel;
    const int j = static_cast<int>(ty / m.plank_m) % per_column;
    const Row& row = plank_rows[j];
    const float side = JointCoverage(ty, texel, m.plank_m, m.grout_m);
    const float across = static_cast<float>(ty / m.plank_m - std::floor(ty / m.plank_m));  // 0..1 over the width
    for (int x = 0; x < cols; ++x) {
      const double tx = (x + 0.5) * texel;
      // The plank this texel is on: the last end at or before it, cyclically.
      const double rel = tx - row.ends[0] - std::floor((tx - row.ends[0]) / length) * length;
      int k = 0;
      while (k + 1 < pieces && row.ends[k + 1] - row.ends[0] <= rel) ++k;
      float end = 0.0f;
      for (int e : {k, (k + 1) % pieces}) {
        const double d = std::remainder(tx - row.ends[e], length);
        end = std::max(end, JointCoverage(d, texel, 1e9, m.grout_m));
      }
      const float stripes = 0.5f + 0.5f * std::sin(row.phase[k] + 9.0f * across + 14.0f * grain(y, x));
      const float w = std::clamp(0.25f + 0.5f * row.tone[k] + 0.35f * (stripes - 0.5f), 0.0f, 1.0f);
      const float joint = 1.0f - (1.0f - side) * (1.0f - end);
      image(y, x) = (a * w + b * (1.0f - w)) * (1.0f + speckle(y, x)) * (1.0f - joint) + seam * joint;
    }
  }
  return image;
}

}  // namespace

Texture::Texture(const cv::Mat3f& base, double texel_m)
    : texel_m_(static_cast<float>(texel_m)), inv_texel_m_(static_cast<float>(1.0 / texel_m)) {
  levels_.push_back(base);
  while (levels_.back().cols > 4 && levels_.back().rows > 4 && levels_.size() < 12) {
    cv::Mat3f next;
    cv::pyrDown(levels_.back(), next);
    levels_.push_back(next);
  }
}

std::shared_ptr<const Texture> Texture::Generate(const Material& material, uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat3f base;
  double texel = material.texel_m;
  if (material.texture == "tiles") {
    texel = WholeRepeatTexel(material.texel_m, material.tile_m, 1024);
    base = Tiles(material, rng, texel);
  } else if (material.texture == "planks") {
    texel = WholeRepeatTexel(material.texel_m, material.plank_m, 1024);
    base = Planks(material, rng, texel);
  } else if (material.texture == "carpet") base = Carpet(material, rng);
  else if (material.texture == "wall") base = Wall(material, rng);
  else if (material.texture == "cardboard") base = Cardboard(material, rng);
  else if (material.texture == "ribbed") base = Ribbed(material, rng);
  else if (material.texture == "wood") base = Wood(material, rng);
  else if (material.texture == "fabric") base = Fabric(material, rng);
  else if (material.texture == "metal") base = Metal(material, rng);
  else return nullptr;
  // Drawn top-down (row 0 at the top, so text reads right); texture rows grow with t.
  cv::flip(base, base, 0);
  cv::max(base, 0.0, base);
  cv::min(base, 1.0, base);
  return std::shared_ptr<const Texture>(new Texture(base, texel));
}

cv::Vec3f Texture::Sample(float s_m, float t_m, float footprint_m) const {
  // Mip level whose texel is about the footprint; 2x2 supersampling does the rest.
  const float ratio = footprint_m * inv_texel_m_;
  int level = 0;
  if (ratio > 1.4142f) level = std::min(levels() - 1, std::ilogb(ratio * 0.7071f) + 1);
  const cv::Mat3f& map = levels_[level];
  const float scale = inv_texel_m_ / static_cast<float>(1 << level);
  const float x = s_m * scale - 0.5f;  // tiles are powers of two, so levels halve exactly
  const float y = t_m * scale - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  // Power-of-two tiles: wrap with a mask (also right for negative coordinates).
  const int mx = map.cols - 1, my = map.rows - 1;
  const int x0 = static_cast<int>(fx) & mx, y0 = static_cast<int>(fy) & my;
  const int x1 = (x0 + 1) & mx, y1 = (y0 + 1) & my;
  const cv::Vec3f* r0 = map.ptr<cv::Vec3f>(y0);
  const cv::Vec3f* r1 = map.ptr<cv::Vec3f>(y1);
  return (r0[x0] * (1.0f - ax) + r0[x1] * ax) * (1.0f - ay) + (r1[x0] * (1.0f - ax) + r1[x1] * ax) * ay;
}

}  // namespace rovio
