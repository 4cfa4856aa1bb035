#include "vision/blob.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace lippmann::vision {
namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[std::size_t(i)] != i) {
    parent[std::size_t(i)] = parent[std::size_t(parent[std::size_t(i)])];
    i = parent[std::size_t(i)];
  }
  return i;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a == b) return;
  if (a < b)
    parent[std::size_t(b)] = a;
  else
    parent[std::size_t(a)] = b;
}

// Runs of one row; skips empty stretches eight bytes at a time (most of a frame
// is background).
void row_runs(const std::uint8_t* row, int width, int r, std::vector<Run>& runs) {
  int x = 0;
  while (x < width) {
    while (x + 8 <= width) {
      std::uint64_t word;
      std::memcpy(&word, row + x, 8);
      if (word != 0) break;
      x += 8;
    }
    while (x < width && row[x] == 0) ++x;
    if (x >= width) break;
    const int x0 = x;
    while (x < width && row[x] != 0) ++x;
    runs.push_back({r, x0, x, 0});
  }
}

}  // namespace

void largest_components(const Mask& mask, long long min_area_px, int max_count, BlobWorkspace& ws,
                        std::vector<Blob>& out) {
  out.clear();
  ws.runs.clear();
  ws.parent.clear();
  std::size_t prev_begin = 0, prev_end = 0;
  for (int r = 0; r < mask.height; ++r) {
    const std::size_t begin = ws.runs.size();
    row_runs(mask.row(r), mask.width, r, ws.runs);
    const std::size_t end = ws.runs.size();
    for (std::size_t i = begin; i < end; ++i) ws.parent.push_back(int(i));
    // Two-pointer sweep: runs of consecutive rows touch (8-connectivity) when
    // their column ranges overlap after widening by one pixel.
    std::size_t j = prev_begin;
    for (std::size_t i = begin; i < end; ++i) {
      const Run& a = ws.runs[i];
      while (j < prev_end && ws.runs[j].x1 < a.x0) ++j;
      for (std::size_t k = j; k < prev_end && ws.runs[k].x0 <= a.x1; ++k) unite(ws.parent, int(i), int(k));
    }
    prev_begin = begin;
    prev_end = end;
  }
  const std::size_t n = ws.runs.size();
  if (n == 0 || max_count <= 0) return;
  ws.area.assign(n, 0);
  ws.sum_x.assign(n, 0.0);
  ws.sum_y.assign(n, 0.0);
  ws.bbox.assign(n, PixelRect{});
  ws.first_run.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int root = find_root(ws.parent, int(i));
    const Run& run = ws.runs[i];
    const auto k = std::size_t(root);
    const long long len = run.x1 - run.x0;
    if (ws.first_run[k] < 0) {
      ws.first_run[k] = int(i);
      ws.bbox[k] = {run.x0, run.row, run.x1, run.row + 1};
    }
    ws.area[k] += len;
    // Sum of the columns x0..x1-1 and of the row over the run: the run's share of m10 and m01.
    ws.sum_x[k] += double(len) * (double(run.x0) + double(run.x1 - 1)) * 0.5;
    ws.sum_y[k] += double(len) * double(run.row);
    PixelRect& b = ws.bbox[k];
    b.x0 = std::min(b.x0, run.x0);
    b.x1 = std::max(b.x1, run.x1);
    b.y1 = std::max(b.y1, run.row + 1);
  }
  // Roots in raster order of their first run, then the largest max_count of them.
  ws.order.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (ws.first_run[k] >= 0 && ws.area[k] >= min_area_px) ws.order.push_back(int(k));
  const auto by_area = [&](int a, int b) {
    const auto i = std::size_t(a), j = std::size_t(b);
    return ws.area[i] != ws.area[j] ? ws.area[i] > ws.area[j] : ws.first_run[i] < ws.first_run[j];
  };
  const std::size_t count = std::min(ws.order.size(), std::size_t(max_count));
  std::partial_sort(ws.order.begin(), ws.order.begin() + std::ptrdiff_t(count), ws.order.end(), by_area);
  for (std::size_t r = 0; r < count; ++r) {
    const auto k = std::size_t(ws.order[r]);
    Blob blob;
    blob.area_px = ws.area[k];
    blob.centroid = {ws.sum_x[k] / double(blob.area_px), ws.sum_y[k] / double(blob.area_px)};
    blob.bbox = ws.bbox[k];
    const Run& first = ws.runs[std::size_t(ws.first_run[k])];
    blob.start = {double(first.x0), double(first.row)};
    out.push_back(blob);
  }
}

std::optional<Blob> largest_component(const Mask& mask, long long min_area_px, BlobWorkspace& ws) {
  largest_components(mask, min_area_px, 1, ws, ws.found);
  if (ws.found.empty()) return std::nullopt;
  return ws.found.front();
}

void trace_outer_contour(const Mask& mask, int start_x, int start_y, std::vector<Vec2>& contour) {
  // Clockwise on screen (rows grow downward): E, SE, S, SW, W, NW, N, NE.
  static constexpr int dx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  static constexpr int dy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
  auto set = [&](int x, int y) { return x >= 0 && y >= 0 && x < mask.width && y < mask.height && mask.row(y)[x] != 0; };
  auto dir_of = [](int ox, int oy) {
    for (int d = 0; d < 8; ++d)
      if (dx[d] == ox && dy[d] == oy) return d;
    return 0;
  };
  contour.clear();
  contour.push_back({double(start_x), double(start_y)});
  // Moore-neighbour tracing: from the current pixel, sweep its neighbours
  // clockwise starting just after the last background neighbour seen.
  int px = start_x, py = start_y;
  int back = 4;  // west of the top-left pixel is background
  int first_x = -1, first_y = -1;
  const std::size_t limit = std::size_t(mask.width) * std::size_t(mask.height) * 4 + 8;
  for (std::size_t step = 0; step < limit; ++step) {
    int found = -1;
    for (int i = 1; i <= 8; ++i) {
      const int d = (back + i) & 7;
      if (set(px + dx[d], py + dy[d])) {
        found = d;
        break;
      }
    }
    if (found < 0) return;  // an isolated pixel
    const int nx = px + dx[found], ny = py + dy[found];
    // The neighbour examined just before the found one is background and
    // adjacent to the new pixel: it becomes the new backtrack direction.
    const int pd = (found + 7) & 7;
    const int bx = px + dx[pd], by = py + dy[pd];
    if (px == start_x && py == start_y) {
      if (first_x < 0) {
        first_x = nx;
        first_y = ny;
      } else if (nx == first_x && ny == first_y) {
        contour.pop_back();  // the start was appended again on arrival
        return;
      }
    }
    back = dir_of(bx - nx, by - ny);
    px = nx;
    py = ny;
    contour.push_back({double(px), double(py)});
  }
}

}  // namespace lippmann::vision
