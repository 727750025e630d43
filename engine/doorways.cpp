#include "engine/doorways.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace swarmex {

DoorwayFinder::DoorwayFinder(std::vector<Doorway> doors, double radius_m, double world_w_m,
                             double world_h_m)
    : doors_(std::move(doors)), radius_(radius_m) {
  if (doors_.empty()) return;
  // square cells of at least kCellM and the radius (so a doorway lists in
  // a few cells), at most kMaxCells of them; each lists the doorways whose
  // opening, grown by the radius, overlaps it
  cell_ = std::max({kCellM, radius_, std::sqrt(world_w_m * world_h_m / kMaxCells)});
  nx_ = std::max(1, static_cast<int>(std::ceil(world_w_m / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(world_h_m / cell_)));
  // the cells a doorway's grown opening overlaps, each in turn
  auto for_each_cell = [&](const Doorway& o, auto&& f) {
    const int x0 = cell_x(std::min(o.x0, o.x1) - radius_), x1 = cell_x(std::max(o.x0, o.x1) + radius_);
    const int y0 = cell_y(std::min(o.y0, o.y1) - radius_), y1 = cell_y(std::max(o.y0, o.y1) + radius_);
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) f(static_cast<std::size_t>(cy) * nx_ + cx);
    }
  };
  // a counting sort: each cell's count, their offsets, then the ids in
  // doorway order (so ascending within a cell)
  start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (const Doorway& o : doors_) for_each_cell(o, [&](std::size_t c) { ++start_[c + 1]; });
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  ids_.resize(static_cast<std::size_t>(start_.back()));
  std::vector<std::int64_t> next(start_.begin(), start_.end() - 1);
  for (std::size_t d = 0; d < doors_.size(); ++d) {
    for_each_cell(doors_[d], [&](std::size_t c) { ids_[static_cast<std::size_t>(next[c]++)] = static_cast<std::int32_t>(d); });
  }
}

int DoorwayFinder::cell_x(double x) const { return std::clamp(static_cast<int>(std::floor(x / cell_)), 0, nx_ - 1); }
int DoorwayFinder::cell_y(double y) const { return std::clamp(static_cast<int>(std::floor(y / cell_)), 0, ny_ - 1); }

double DoorwayFinder::distance2(int d, double x, double y) const {
  const Doorway& o = doors_[d];
  const double ux = o.x1 - o.x0;
  const double uy = o.y1 - o.y0;
  const double len2 = ux * ux + uy * uy;
  const double t = len2 > 0 ? std::clamp(((x - o.x0) * ux + (y - o.y0) * uy) / len2, 0.0, 1.0) : 0.0;
  const double dx = x - (o.x0 + t * ux);
  const double dy = y - (o.y0 + t * uy);
  return dx * dx + dy * dy;
}

int DoorwayFinder::at(double x, double y) const {
  if (doors_.empty()) return -1;
  const std::size_t c = static_cast<std::size_t>(cell_y(y)) * nx_ + cell_x(x);
  int best = -1;
  double best_d2 = radius_ * radius_;
  for (std::int64_t k = start_[c]; k < start_[c + 1]; ++k) {  // (ascending ids: the first of equals stays)
    const int d = ids_[k];
    const double d2 = distance2(d, x, y);
    if (d2 < best_d2 || (d2 == best_d2 && best < 0)) {
      best = d;
      best_d2 = d2;
    }
  }
  return best;
}

double DoorwayFinder::offset(int d, double x, double y) const {
  const Doorway& o = doors_[d];
  const double ux = o.x1 - o.x0;
  const double uy = o.y1 - o.y0;
  return (ux * (y - o.y0) - uy * (x - o.x0)) / std::hypot(ux, uy);
}

}  // namespace swarmex
