#include "agents/local_map.h"

#include <cmath>


namespace swarmex {

LocalMap::LocalMap(const GridGeometry& geometry, std::size_t cell_log_keep)
    : geometry_(geometry),
      cells_(static_cast<std::size_t>(geometry.cell_count()), kUnknown),
      tiles_x_((geometry.width + kTileSize - 1) >> kTileShift),
      tiles_y_((geometry.height + kTileSize - 1) >> kTileShift),
      tile_version_(static_cast<std::size_t>(tiles_x_) * tiles_y_, 0),
      tile_known_(static_cast<std::size_t>(tiles_x_) * tiles_y_, 0),
      cell_log_keep_(cell_log_keep) {}

void LocalMap::note_change(std::int32_t cell, std::uint8_t before, std::uint8_t after) {
  const int tile = tile_of(cell);
  if (tile_version_[tile] != version_) {
    tile_version_[tile] = version_;
    if (cell_log_on_) change_log_.push_back({version_, tile});
  }
  if (after < before && (drop_log_.empty() || drop_log_.back().version != version_ ||
                         drop_log_.back().tile != tile)) {
    drop_log_.push_back({version_, tile});
  }
  if (cell_log_on_) cell_log_.push_back({version_, cell});
  if (before == kUnknown && tile_known_[tile]++ == 0) ++known_tiles_;
  if (before == kFrontier) ++frontier_dead_;
  if (after == kFrontier) {
    frontier_.push_back(cell);
    frontier_x_.push_back(geometry_.center_x(cell % geometry_.width));
    frontier_y_.push_back(geometry_.center_y(cell / geometry_.width));
  }
}

void LocalMap::trim_logs() {
  // the tile log needs only each tile's latest entry (older ones are
  // skipped when read), so it never holds more than about twice the tiles
  if (change_log_.size() > 2 * static_cast<std::size_t>(std::max(64, known_tiles_))) {
    std::size_t w = 0;
    for (const TileStamp& e : change_log_) {
      if (tile_version_[e.tile] == e.version) change_log_[w++] = e;
    }
    change_log_.resize(w);
  }
  if (cell_log_.size() <= 2 * cell_log_keep_) return;
  // keep the newest entries, cut at a version boundary
  std::size_t cut = cell_log_.size() - cell_log_keep_;
  while (cut > 0 && cell_log_[cut - 1].version == cell_log_[cut].version) --cut;
  if (cut == 0) return;
  cell_log_from_ = cell_log_[cut].version;
  cell_log_.erase(cell_log_.begin(), cell_log_.begin() + static_cast<std::ptrdiff_t>(cut));
}

void LocalMap::integrate(const Scan& scan, std::vector<CellChange>* changes) {
  trim_logs();
  ++version_;
  auto set = [&](std::int32_t cell, std::uint8_t value) {
    const std::uint8_t before = cells_[cell];
    if (before == value) return;
    cells_[cell] = value;
    note_change(cell, before, value);
    if (changes != nullptr) changes->push_back({cell, before, value});
  };
  const int beams = static_cast<int>(scan.hit.size());
  for (int k = 0; k < beams; ++k) {
    const int first = scan.begin_of(k);
    const int last = scan.end[k] - 1;
    if (last < first) continue;  // dropped
    for (int c = first; c < last; ++c) set(scan.cells[c], kFree);
    const std::int32_t end_cell = scan.cells[last];
    if (end_cell < 0) continue;  // the edge of the world
    if (scan.hit[k] == kHitWall) {
      set(end_cell, kWall);
    } else if (scan.hit[k] == kHitNone && cells_[end_cell] == kUnknown) {
      set(end_cell, kFrontier);
    }
  }
  if (frontier_dead_ > 64 && 2 * frontier_dead_ > frontier_.size()) compact_frontiers();
}

void LocalMap::apply(const CellUpdate* updates, std::size_t count,
                     std::vector<CellChange>* changes) {
  trim_logs();
  ++version_;
  for (std::size_t k = 0; k < count; ++k) {
    const CellUpdate u = updates[k];
    const std::uint8_t before = cells_[u.cell];
    if (u.value <= before) continue;
    cells_[u.cell] = u.value;
    note_change(u.cell, before, u.value);
    if (changes != nullptr) changes->push_back({u.cell, before, u.value});
  }
  if (frontier_dead_ > 64 && 2 * frontier_dead_ > frontier_.size()) compact_frontiers();
}

void LocalMap::compact_frontiers() {
  std::size_t w = 0;
  for (std::size_t k = 0; k < frontier_.size(); ++k) {
    if (cells_[frontier_[k]] != kFrontier) continue;
    frontier_[w] = frontier_[k];
    frontier_x_[w] = frontier_x_[k];
    frontier_y_[w] = frontier_y_[k];
    ++w;
  }
  frontier_.resize(w);
  frontier_x_.resize(w);
  frontier_y_.resize(w);
  frontier_dead_ = 0;
}

void LocalMap::collect_join(const LocalMap& other, int tile, std::vector<CellUpdate>& out) const {
  const int tx = tile % tiles_x_;
  const int ty = tile / tiles_x_;
  const int x0 = tx << kTileShift;
  const int y0 = ty << kTileShift;
  const int x1 = std::min(x0 + kTileSize, geometry_.width);
  const int y1 = std::min(y0 + kTileSize, geometry_.height);
  for (int iy = y0; iy < y1; ++iy) {
    const std::int32_t row = iy * geometry_.width;
    for (int ix = x0; ix < x1; ++ix) {
      const std::uint8_t theirs = other.cells_[row + ix];
      if (theirs > cells_[row + ix]) out.push_back({row + ix, theirs});
    }
  }
}

}  // namespace swarmex
