#include "engine/doorways.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace swarmex {

DoorwayFinder::DoorwayFinder(std::vector<Doorway> doors, double radius_m, double world_w_m,
                             double world_h_m)
    : doors_(std::move(doors)), radius_(radius_m) {
  std::vector<double> mx, my;
  double half = 0;
  for (const Doorway& d : doors_) {
    mx.push_back(0.5 * (d.x0 + d.x1));
    my.push_back(0.5 * (d.y0 + d.y1));
    half = std::max(half, 0.5 * std::hypot(d.x1 - d.x0, d.y1 - d.y0));
  }
  reach_ = radius_ + half;
  index_.build(mx.data(), my.data(), static_cast<int>(doors_.size()), std::max(reach_, 0.1),
               world_w_m, world_h_m);
}

double DoorwayFinder::distance(int d, double x, double y) const {
  const Doorway& o = doors_[d];
  const double ux = o.x1 - o.x0;
  const double uy = o.y1 - o.y0;
  const double len2 = ux * ux + uy * uy;
  const double t = len2 > 0 ? std::clamp(((x - o.x0) * ux + (y - o.y0) * uy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(x - (o.x0 + t * ux), y - (o.y0 + t * uy));
}

int DoorwayFinder::at(double x, double y) const {
  if (doors_.empty()) return -1;
  int best = -1;
  double best_d = radius_;
  index_.for_each_candidate(x, y, reach_, [&](int d) {
    const double dist = distance(d, x, y);
    if (dist < best_d || (dist == best_d && (best < 0 || d < best))) {
      best = d;
      best_d = dist;
    }
  });
  return best;
}

double DoorwayFinder::offset(int d, double x, double y) const {
  const Doorway& o = doors_[d];
  const double ux = o.x1 - o.x0;
  const double uy = o.y1 - o.y0;
  return (ux * (y - o.y0) - uy * (x - o.x0)) / std::hypot(ux, uy);
}

}  // namespace swarmex
