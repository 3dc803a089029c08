#include "continuum/scene_timing.hpp"

#include <algorithm>
#include <limits>

#include "continuum/flows.hpp"
#include "continuum/prediction.hpp"
#include "continuum/scene_setup.hpp"

namespace segflow::continuum {

SceneTiming time_scene(const io::Scene& scene, const closures::Closure& closure, int repeats) {
  const ContinuumSetup setup = continuum_from_scene(scene);
  const Operator m(build_physics(setup.flow, closure), closure, setup.numerics.reconstruction);
  SceneTiming t;
  t.nx = m.physics().grid.nx;
  t.nz = m.physics().grid.nz;
  t.seconds = std::numeric_limits<double>::infinity();
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const Prediction p = predict(m, setup, closure, {}, MonteCarloPlan{});
    t.seconds = std::min(t.seconds, p.traj.wall_seconds);
    t.method = p.traj.method;
    t.steps = static_cast<int>(p.traj.stats.steps);
    t.segregation_index = scene_index(m, p.traj.fields.back());
  }
  return t;
}

}  // namespace segflow::continuum
