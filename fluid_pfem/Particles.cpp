#include "fluid_pfem/Particles.hpp"

#include "common/Error.hpp"

namespace pfsi::fluid {

std::size_t Particles::add(const Vec2& pos, const Vec2& vel, double pressure, NodeKind k, int wall, int body,
                           double spacing, std::int64_t id) {
  x.push_back(pos);
  v.push_back(vel);
  vStep.push_back(vel);
  p.push_back(pressure);
  kind.push_back(k);
  wallId.push_back(wall);
  bodyId.push_back(body);
  h.push_back(spacing);
  tag.push_back(id);
  return x.size() - 1;
}

namespace {

/// Stable in-place compaction of one array: keeps the entries whose flag is false.
template <class T>
void compact(std::vector<T>& values, const std::vector<bool>& remove) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!remove[i]) values[out++] = values[i];
  values.resize(out);
}

}  // namespace

void Particles::erase(const std::vector<bool>& remove) {
  PFSI_REQUIRE_EQUAL(remove.size(), size());
  compact(x, remove);
  compact(v, remove);
  compact(vStep, remove);
  compact(p, remove);
  compact(kind, remove);
  compact(wallId, remove);
  compact(bodyId, remove);
  compact(h, remove);
  compact(tag, remove);
}

}  // namespace pfsi::fluid
