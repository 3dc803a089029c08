// Neighbour search: cell list + half Verlet list with a skin (periodic in x and y, bounded in z).
//
// A pair (a, b) is listed when |x_a - x_b| < r_a + r_b + skin (minimum image in x, y). The
// list stays valid while no pair has closed by more than the skin since the build; System
// decides when to rebuild (its Verlet criterion with the imposed shear's affine displacement
// taken out, System::kick_drift). Every build sorts the particles by cell (z slowest) so neighbours sit close in
// memory, and carries the tangential springs of the open contacts over, keyed by the pair of
// particle ids (sorting changes indices, never ids).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "dem/particles.hpp"

namespace segflow::dem {

struct Box {
  double length = 0.0;  // periodic x extent L [m]
  double width = 0.0;   // periodic y extent W [m]
};

struct NeighborList {
  std::vector<std::int32_t> start;  // entries of particle a: start[a] .. start[a+1]
  std::vector<std::int32_t> j;      // partner b (> a in storage order)
  std::vector<double> m_eff;        // m_a m_b / (m_a + m_b) [kg], fixed per pair at the build
  std::vector<double> xi;           // tangential spring of a relative to b, 3 per entry [m]
  double skin = 0.0;                // [m]
  std::int64_t builds = 0;
  std::size_t bytes() const;
};

// Sorts `p` by cell and rebuilds `nl` (history carried over). Throws std::invalid_argument
// when a periodic extent is below twice the largest cutoff (a pair would see two images).
void build_neighbor_list(Particles& p, const Box& box, NeighborList& nl);


// Test helpers: id pairs (lo, hi) at centre distance below r_a + r_b + extra, by an O(N^2)
// search over minimum images; and the id pairs the list holds within the same distance.
std::vector<std::pair<std::int32_t, std::int32_t>> brute_force_pairs(const Particles& p, const Box& box,
                                                                      double extra);
std::vector<std::pair<std::int32_t, std::int32_t>> listed_pairs(const Particles& p, const Box& box,
                                                                 const NeighborList& nl, double extra);

}  // namespace segflow::dem
