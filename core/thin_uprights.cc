#include "core/thin_uprights.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "core/error.h"

namespace rovio {
namespace {

// A run of side pixels traced down the image: its length so far, the column
// it started in, the sign of its dx (0: no run).
struct Run {
  int length = 0;
  int start_u = 0;
  int sign = 0;
  // Sums over the run's pixels (row v, column u) for its straightness.
  double n = 0, sv = 0, su = 0, svv = 0, suu = 0, suv = 0;

  void Add(int v, int u) {
    n += 1, sv += v, su += u, svv += double(v) * v, suu += double(u) * u, suv += double(v) * u;
  }
  // RMS distance (columns) of its pixels from their least-squares line u(v).
  double LineResidualPx() const {
    const double cvv = svv - sv * sv / n, cuu = suu - su * su / n, cuv = suv - sv * su / n;
    if (!(cvv > 0.0)) return 0.0;
    return std::sqrt(std::max(0.0, cuu - cuv * cuv / cvv) / n);
  }
};

// The last pixel of a side: where no side pixel of its sign continues below.
struct SideEnd {
  int u = 0;
  int row = 0;
  int sign = 0;
};

void ValidateOptions(const ThinUprightOptions& o) {
  const auto fail = [](const std::string& field, const std::string& problem) {
    throw InputError("", "thin_uprights." + field, problem);
  };
  if (o.min_side_px < 2) fail("min_side_px", "must be at least 2");
  if (!(o.max_slope >= 0.0 && o.max_slope < 1.0)) fail("max_slope", "must be in [0, 1)");
  if (!(o.side_gradient_ratio >= 1.0)) fail("side_gradient_ratio", "must be at least 1");
  if (o.min_width_px < 1 || o.max_width_px < o.min_width_px) fail("max_width_px", "needs 1 <= min_width_px <= max_width_px");
  if (o.bottom_tolerance_px < 0) fail("bottom_tolerance_px", "must not be negative");
  if (o.floor_below_px < 1) fail("floor_below_px", "must be at least 1");
  if (o.max_gap_rows < 0 || o.max_gap_rows > 32) fail("max_gap_rows", "must be in [0, 32]");
  if (o.single_side_px < 0) fail("single_side_px", "must not be negative");
  if (!(o.max_line_residual_px > 0.0)) fail("max_line_residual_px", "must be positive");
}

// The sign of a side pixel's dx, 0 when (v, u) is no side pixel.
int SideSign(const uchar* edge_row, const short* dx_row, const short* dy_row, int u, double ratio) {
  if (edge_row[u] == 0) return 0;
  const int gx = dx_row[u], gy = dy_row[u];
  if (std::abs(gx) < ratio * std::abs(gy) || gx == 0) return 0;
  return gx > 0 ? 1 : -1;
}

// Whether the eight bytes at `p` are all 0.
bool SpanIsZero(const uchar* p) {
  std::uint64_t word;
  std::memcpy(&word, p, sizeof word);
  return word == 0;
}

// The runs that end in one row of the trace window: sparse (side pixels are a
// few per cent of a row), with a column index to find them by. Resetting only
// the columns a row used keeps the trace's cost in its side pixels, not in the
// image's area.
struct RowRuns {
  explicit RowRuns(int width) : at(width, -1) {}
  std::vector<int> at;          // per column: index into `runs`, -1 when none
  std::vector<Run> runs;        // in column order
  std::vector<int> u;           // the column of each run
  std::vector<char> continued;  // whether a later pixel continued each run

  void Clear() {
    for (int column : u) at[column] = -1;
    runs.clear(), u.clear(), continued.clear();
  }
  void Put(int column, const Run& run) {
    at[column] = static_cast<int>(runs.size());
    runs.push_back(run);
    u.push_back(column);
    continued.push_back(0);
  }
  // The run at `column` if it has `sign`, else nullptr.
  int IndexOf(int column, int sign) const {
    const int i = at[column];
    return i >= 0 && runs[i].sign == sign ? i : -1;
  }
};

// Traces near-vertical runs of side pixels of one sign downwards, across gaps
// of up to max_gap_rows rows (where a horizontal edge crosses the side, e.g. a
// baseboard behind a leg, its gradient is not horizontal), and returns the
// ends of those long and straight enough to be an upright's side.
std::vector<SideEnd> SideEnds(const cv::Mat& edges, const cv::Mat& dx, const cv::Mat& dy, int last_row,
                              const ThinUprightOptions& o) {
  // The runs of the last `window` rows (row v in slot v % window: the rows a
  // gap can span and the current one).
  const int width = edges.cols, window = o.max_gap_rows + 2;
  std::vector<RowRuns> rows(window, RowRuns(width));
  std::vector<SideEnd> ends;
  const auto close_runs = [&](int row) {  // runs of `row` that nothing continued
    if (row > last_row) return;
    const RowRuns& r = rows[row % window];
    for (size_t i = 0; i < r.runs.size(); ++i) {
      const Run& run = r.runs[i];
      if (r.continued[i] || run.length < o.min_side_px) continue;
      if (std::abs(r.u[i] - run.start_u) > o.max_slope * run.length) continue;
      if (run.LineResidualPx() > o.max_line_residual_px) continue;  // a wandering texture edge
      ends.push_back({r.u[i], row, run.sign});
    }
  };
  for (int v = 0; v < edges.rows; ++v) {
    if (v >= window) close_runs(v - window);  // its last chance of a continuation has passed
    RowRuns& here = rows[v % window];
    here.Clear();
    const uchar* e = edges.ptr<uchar>(v);
    const short* gx = dx.ptr<short>(v);
    const short* gy = dy.ptr<short>(v);
    for (int u = 0; u < width; ++u) {
      if (e[u] == 0) {
        // Edge pixels are sparse: skip zero bytes eight at a time.
        while (u + 8 < width && SpanIsZero(e + u + 1)) u += 8;
        continue;
      }
      const int sign = SideSign(e, gx, gy, u, o.side_gradient_ratio);
      if (sign == 0) continue;
      // The nearest row above with a run of this sign within a column per row
      // of distance; in it the longest run, the same column winning a tie.
      int best_row = -1, best = -1;
      for (int d = 1; d < window && v - d >= 0 && best_row < 0; ++d) {
        const RowRuns& above = rows[(v - d) % window];
        if (above.runs.empty()) continue;
        for (int w : {u, u - 1, u + 1}) {
          if (w < 0 || w >= width) continue;
          const int i = above.IndexOf(w, sign);
          if (i < 0) continue;
          if (best < 0 || above.runs[i].length > rows[best_row % window].runs[best].length) best_row = v - d, best = i;
        }
      }
      if (best_row < 0) {
        Run run{1, u, sign};
        run.Add(v, u);
        here.Put(u, run);
        continue;
      }
      RowRuns& from = rows[best_row % window];
      Run run = from.runs[best];
      run.length += v - best_row;
      run.Add(v, u);
      here.Put(u, run);
      from.continued[best] = 1;
      if (v >= 1) {  // its other neighbours just above go on here too
        RowRuns& above = rows[(v - 1) % window];
        for (int w = std::max(0, u - 1); w <= std::min(width - 1, u + 1); ++w) {
          const int i = above.IndexOf(w, sign);
          if (i >= 0) above.continued[i] = 1;
        }
      }
    }
  }
  return ends;  // runs that reach the last rows end there: nothing below them to tell, left out
}

// Whether the floor model says floor at `row` under most of columns [left, right].
bool FloorBelow(const cv::Mat& mask, int s, int row, int left, int right) {
  const int r = row / s;
  if (r >= mask.rows) return false;
  const uchar* m = mask.ptr<uchar>(r);
  int floor = 0, total = 0;
  for (int c = left / s; c <= std::min(mask.cols - 1, right / s); ++c, ++total) floor += m[c] != 0;
  return total > 0 && 2 * floor >= total;
}

}  // namespace

std::vector<ThinUpright> FindThinUprights(const cv::Mat& edges, const cv::Mat& dx, const cv::Mat& dy,
                                          const cv::Mat& floor_mask, int mask_scale,
                                          const ThinUprightOptions& options) {
  ValidateOptions(options);
  if (!options.enabled || edges.empty()) return {};
  if (edges.type() != CV_8UC1 || dx.type() != CV_16SC1 || dy.type() != CV_16SC1 || dx.size() != edges.size() ||
      dy.size() != edges.size()) {
    throw InputError("", "edges", "thin uprights need an 8-bit edge map and 16-bit derivatives of its size");
  }
  if (mask_scale < 1 || floor_mask.empty() || floor_mask.type() != CV_8UC1) {
    throw InputError("", "floor_mask", "thin uprights need the floor model's 8-bit mask");
  }
  const int last_row = edges.rows - 1 - options.floor_below_px;
  std::vector<SideEnd> ends = SideEnds(edges, dx, dy, last_row, options);
  std::sort(ends.begin(), ends.end(), [](const SideEnd& a, const SideEnd& b) { return a.u < b.u; });
  std::vector<ThinUpright> uprights;
  std::vector<char> paired(ends.size(), 0);
  for (size_t i = 0; i < ends.size(); ++i) {
    const SideEnd& left = ends[i];
    // The nearest side to the right of the other sign that ends at about the same row.
    for (size_t j = i + 1; j < ends.size() && ends[j].u - left.u <= options.max_width_px; ++j) {
      const SideEnd& right = ends[j];
      if (right.u - left.u < options.min_width_px || right.sign == left.sign) continue;
      if (std::abs(right.row - left.row) > options.bottom_tolerance_px) continue;
      const int bottom = std::max(left.row, right.row);
      if (FloorBelow(floor_mask, mask_scale, bottom + options.floor_below_px, left.u, right.u)) {
        uprights.push_back({left.u, right.u, bottom});
        paired[i] = paired[j] = 1;
      }
      break;
    }
  }
  // A side whose other side the edge map lost (the leg's shaded side on the
  // carpet): the columns next to it.
  for (size_t i = 0; i < ends.size() && options.single_side_px > 0; ++i) {
    if (paired[i]) continue;
    const int left = ends[i].u - options.single_side_px, right = ends[i].u + options.single_side_px;
    if (FloorBelow(floor_mask, mask_scale, ends[i].row + options.floor_below_px, std::max(0, left), right)) {
      uprights.push_back({left, right, ends[i].row});
    }
  }
  return uprights;
}

std::vector<int> ThinUprightBottoms(const std::vector<ThinUpright>& uprights, int width) {
  std::vector<int> bottoms(width, -1);
  for (const ThinUpright& upright : uprights) {
    for (int u = std::max(0, upright.left_u); u <= std::min(width - 1, upright.right_u); ++u) {
      bottoms[u] = std::max(bottoms[u], upright.bottom_row);
    }
  }
  return bottoms;
}

}  // namespace rovio
