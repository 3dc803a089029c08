#include "dem/system.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "dem/integrator.hpp"

namespace segflow::dem {

namespace {
using Clock = std::chrono::steady_clock;
// Below this many particles a step is a few microseconds: thread start-up and barriers would
// cost more than they save (and much more on a machine shared with other jobs).
constexpr std::size_t kParallelMin = 1024;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names = {"gravity", "contacts", "walls", "shear_stabilizer",
                                                 "restoring_spring"};
  return names;
}

Effects Effects::from_names(const std::vector<std::string>& names) {
  Effects e;
  for (const std::string& n : names) {
    if (n == "gravity") e.gravity = true;
    else if (n == "contacts") e.contacts = true;
    else if (n == "walls") e.walls = true;
    else if (n == "shear_stabilizer") e.shear_stabilizer = true;
    else if (n == "restoring_spring") e.restoring_spring = true;
    else throw std::invalid_argument("unknown DEM effect \"" + n + "\"");
  }
  return e;
}

std::vector<std::string> Effects::names() const {
  std::vector<std::string> out;
  if (gravity) out.push_back("gravity");
  if (contacts) out.push_back("contacts");
  if (walls) out.push_back("walls");
  if (shear_stabilizer) out.push_back("shear_stabilizer");
  if (restoring_spring) out.push_back("restoring_spring");
  return out;
}

System::System(Particles p, Box box, Effects effects, Physics phys, Numerics num)
    : p_(std::move(p)), box_(box), fx_(effects), phys_(phys), num_(num) {
  if (num_.steps_per_collision < 10)
    throw std::invalid_argument("dt = t_c/" + std::to_string(num_.steps_per_collision) +
                                " is larger than t_c/10: the contact would not be resolved");
  if (fx_.walls && !(phys_.lid_mass > 0.0)) throw std::invalid_argument("walls need a positive lid mass");
  law_ = contact_law(phys_.collision_time, phys_.restitution, phys_.friction,
                     phys_.collision_time / num_.steps_per_collision);
  nl_.skin = num_.skin;
  threads_ = std::max(1, omp_get_max_threads());
  double mass_l = 0.0, mass_s = 0.0;
  double top = 0.0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    if (p_.species[k] == kLarge) {
      ++n_l_;
      vol_l_ += p_.volume[k];
      mass_l += p_.mass[k];
    } else {
      ++n_s_;
      vol_s_ += p_.volume[k];
      mass_s += p_.mass[k];
    }
    top = std::max(top, p_.z[k] + p_.radius[k]);
  }
  double rmax = 0.0;
  for (double r : p_.radius) rmax = std::max(rmax, r);
  cut_max_ = 2.0 * rmax + num_.skin;
  mbar_l_ = n_l_ ? mass_l / static_cast<double>(n_l_) : 0.0;
  mbar_s_ = n_s_ ? mass_s / static_cast<double>(n_s_) : 0.0;
  lid_z_ = top * (1.0 + 1e-9);
  refresh();
}

void System::refresh() {
  if (accel_.p) {
    accel_.p->refresh(*this);
    accel_.stale = accel_.list_stale = true;
    return;
  }
  // Outside changes: the predicted velocities are the current ones.
  p_.pvx = p_.vx; p_.pvy = p_.vy; p_.pvz = p_.vz;
  p_.pwx = p_.wx; p_.pwy = p_.wy; p_.pwz = p_.wz;
  lid_pvz_ = lid_vz_;
  double zl = 0.0, zs = 0.0;
  for (std::size_t k = 0; k < p_.size(); ++k) (p_.species[k] == kLarge ? zl : zs) += p_.z[k] * p_.volume[k];
  Z_l_ = vol_l_ > 0.0 ? zl / vol_l_ : 0.0;
  Z_s_ = vol_s_ > 0.0 ? zs / vol_s_ : 0.0;
  if (fx_.contacts) {
    const auto t0 = Clock::now();
    build_neighbor_list(p_, box_, nl_);
    ++counters_.neighbor_builds;
    timers_.neighbor += seconds_since(t0);
    build_time_ = time_;
    build_shear_ = current_shear_rate();
  }
  compute_forces(false);
}

void System::kick_drift() {
  const std::size_t n = p_.size();
  const double h = law_.half_dt, dt = law_.dt, L = box_.length, W = box_.width;
  double* x = p_.x.data(); double* y = p_.y.data(); double* z = p_.z.data();
  double* vx = p_.vx.data(); double* vy = p_.vy.data(); double* vz = p_.vz.data();
  double* wx = p_.wx.data(); double* wy = p_.wy.data(); double* wz = p_.wz.data();
  const double* fx = p_.fx.data(); const double* fy = p_.fy.data(); const double* fz = p_.fz.data();
  const double* tx = p_.tx.data(); const double* ty = p_.ty.data(); const double* tz = p_.tz.data();
  const double* im = p_.inv_mass.data(); const double* ii = p_.inv_inertia.data();
  const double* vol = p_.volume.data(); const std::uint8_t* sp = p_.species.data();
  const double* x0 = p_.x0.data(); const double* y0 = p_.y0.data(); const double* z0 = p_.z0.data();
  double* pvx = p_.pvx.data(); double* pvy = p_.pvy.data(); double* pvz = p_.pvz.data();
  double* pwx = p_.pwx.data(); double* pwy = p_.pwy.data(); double* pwz = p_.pwz.data();
  const double hL = 0.5 * L, hW = 0.5 * W;
  const double t_since = time_ + dt - build_time_;
  const double shift = build_shear_ * t_since;
  double zl = 0.0, zs = 0.0, dmax2 = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : zl, zs) reduction(max : dmax2) if (n >= kParallelMin)
  for (std::size_t k = 0; k < n; ++k) {
    kick(vx[k], fx[k], im[k], h);
    kick(vy[k], fy[k], im[k], h);
    kick(vz[k], fz[k], im[k], h);
    kick(wx[k], tx[k], ii[k], h);
    kick(wy[k], ty[k], ii[k], h);
    kick(wz[k], tz[k], ii[k], h);
    pvx[k] = vx[k]; pvy[k] = vy[k]; pvz[k] = vz[k];
    pwx[k] = wx[k]; pwy[k] = wy[k]; pwz[k] = wz[k];
    kick(pvx[k], fx[k], im[k], h);
    kick(pvy[k], fy[k], im[k], h);
    kick(pvz[k], fz[k], im[k], h);
    kick(pwx[k], tx[k], ii[k], h);
    kick(pwy[k], ty[k], ii[k], h);
    kick(pwz[k], tz[k], ii[k], h);
    double xk = x[k], yk = y[k];
    drift(xk, vx[k], dt);
    drift(yk, vy[k], dt);
    drift(z[k], vz[k], dt);
    x[k] = wrap(xk, L);
    y[k] = wrap(yk, W);
    const double zv = z[k] * vol[k];
    if (sp[k] == kLarge) zl += zv;
    else zs += zv;
    // Non-affine displacement since the build: the imposed shear's own displacement
    // gammadot z0 (t - t_build) along x is taken out (see the rebuild criterion below).
    const double dx = min_image(x[k] - x0[k] - shift * z0[k], L, hL), dy = min_image(y[k] - y0[k], W, hW);
    const double dz = z[k] - z0[k];
    dmax2 = std::max(dmax2, dx * dx + dy * dy + dz * dz);
  }
  Z_l_ = vol_l_ > 0.0 ? zl / vol_l_ : 0.0;
  Z_s_ = vol_s_ > 0.0 ? zs / vol_s_ : 0.0;
  if (fx_.walls) {
    const double a = (lid_fz_ - phys_.P_wall * lid_area()) / phys_.lid_mass;
    lid_vz_ += h * a;
    lid_pvz_ = lid_vz_ + h * a;
    lid_z_ += dt * lid_vz_;
  }
  // Verlet criterion with the affine shear taken out. A pair's separation changes by at most
  // 2 a + gammadot t |z_a - z_b| (a: the largest non-affine displacement), and a pair that can
  // come into contact has |z_a - z_b| < cut + 2 a; the list stays valid while that is below
  // the skin. Without shear this is the usual max displacement > skin/2. In a stabilised shear
  // it rebuilds several times less often than the plain criterion (top particles move 0.5 m/s).
  const double a = std::sqrt(dmax2);
  rebuild_due_ = fx_.contacts && (current_shear_rate() != build_shear_ ||
                                  2.0 * a + build_shear_ * t_since * (cut_max_ + 2.0 * a) > nl_.skin);
}

void System::final_kick() {
  const std::size_t n = p_.size();
  const double h = law_.half_dt;
  double* vx = p_.vx.data(); double* vy = p_.vy.data(); double* vz = p_.vz.data();
  double* wx = p_.wx.data(); double* wy = p_.wy.data(); double* wz = p_.wz.data();
  const double* fx = p_.fx.data(); const double* fy = p_.fy.data(); const double* fz = p_.fz.data();
  const double* tx = p_.tx.data(); const double* ty = p_.ty.data(); const double* tz = p_.tz.data();
  const double* im = p_.inv_mass.data(); const double* ii = p_.inv_inertia.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t k = 0; k < n; ++k) {
    kick(vx[k], fx[k], im[k], h);
    kick(vy[k], fy[k], im[k], h);
    kick(vz[k], fz[k], im[k], h);
    kick(wx[k], tx[k], ii[k], h);
    kick(wy[k], ty[k], ii[k], h);
    kick(wz[k], tz[k], ii[k], h);
  }
  if (fx_.walls) lid_vz_ += h * (lid_fz_ - phys_.P_wall * lid_area()) / phys_.lid_mass;
}

void System::body_and_walls(bool update_history) {
  const std::size_t n = p_.size();
  const bool grav = fx_.gravity, stab = fx_.shear_stabilizer, spring = fx_.restoring_spring, walls = fx_.walls;
  if (spring) {
    spring_ = restoring_spring(phys_.K_r, Z_l_, Z_s_, static_cast<double>(n_l_), static_cast<double>(n_s_));
    ++counters_.restoring_spring;
  } else {
    spring_ = SpringForces{0.0, 0.0, Z_l_ - Z_s_};
  }
  if (grav) ++counters_.gravity;
  if (stab) ++counters_.shear_stabilizer;
  if (walls) ++counters_.walls;
  const double gd = current_shear_rate();
  const BodyForces B =
      make_body_forces(grav, stab, spring, walls, phys_.gravity, phys_.K_s, gd, spring_, lid_z_, lid_vz_, lid_pvz_);
  const ContactLaw L = law_;
  double lid_f = 0.0;
  Particles& P = p_;
#pragma omp parallel for schedule(static) reduction(+ : lid_f) if (n >= kParallelMin)
  for (std::size_t k = 0; k < n; ++k) {
    const ParticleForce pf = body_and_wall_forces(
        L, B, P.species[k] == kLarge, P.mass[k], P.radius[k], P.z[k], Vec3{P.vx[k], P.vy[k], P.vz[k]},
        Vec3{P.wx[k], P.wy[k], P.wz[k]}, Vec3{P.pvx[k], P.pvy[k], P.pvz[k]}, Vec3{P.pwx[k], P.pwy[k], P.pwz[k]},
        P.xib_x[k], P.xib_y[k], P.xit_x[k], P.xit_y[k], update_history);
    P.fx[k] = pf.f.x; P.fy[k] = pf.f.y; P.fz[k] = pf.f.z;
    P.tx[k] = pf.t.x; P.ty[k] = pf.t.y; P.tz[k] = pf.t.z;
    lid_f += pf.lid_fz;
  }
  lid_fz_ = lid_f;
}

void System::pair_contacts(bool update_history) {
  const std::size_t n = p_.size();
  ++counters_.contacts;
  const int T = n >= kParallelMin ? threads_ : 1;
  if (T > 1 && buffers_.size() != 6 * n * static_cast<std::size_t>(T)) buffers_.assign(6 * n * static_cast<std::size_t>(T), 0.0);
  const double L = box_.length, W = box_.width, hL = 0.5 * L, hW = 0.5 * W;
  const ContactLaw law = law_;
  const double* x = p_.x.data(); const double* y = p_.y.data(); const double* z = p_.z.data();
  const double* vx = p_.vx.data(); const double* vy = p_.vy.data(); const double* vz = p_.vz.data();
  const double* wx = p_.wx.data(); const double* wy = p_.wy.data(); const double* wz = p_.wz.data();
  const double* pvx = p_.pvx.data(); const double* pvy = p_.pvy.data(); const double* pvz = p_.pvz.data();
  const double* pwx = p_.pwx.data(); const double* pwy = p_.pwy.data(); const double* pwz = p_.pwz.data();
  const double* rad = p_.radius.data();
  const std::int32_t* start = nl_.start.data();
  const std::int32_t* nj = nl_.j.data();
  const double* meff = nl_.m_eff.data();
  double* xi = nl_.xi.data();
  double* Fx = p_.fx.data(); double* Fy = p_.fy.data(); double* Fz = p_.fz.data();
  double* Tx = p_.tx.data(); double* Ty = p_.ty.data(); double* Tz = p_.tz.data();
  double* buf = buffers_.data();
  std::int64_t touching = 0;
#pragma omp parallel num_threads(T) reduction(+ : touching)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    double *bx = Fx, *by = Fy, *bz = Fz, *btx = Tx, *bty = Ty, *btz = Tz;
    if (T > 1) {
      bx = buf + (6 * t + 0) * n; by = buf + (6 * t + 1) * n; bz = buf + (6 * t + 2) * n;
      btx = buf + (6 * t + 3) * n; bty = buf + (6 * t + 4) * n; btz = buf + (6 * t + 5) * n;
      std::fill(bx, bx + 6 * n, 0.0);
    }
#pragma omp for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      // Particle a's state in registers (the stores to partners could alias it otherwise).
      const double xa = x[a], ya = y[a], za = z[a], ra = rad[a];
      const SphereMotion ma{Vec3{vx[a], vy[a], vz[a]}, Vec3{wx[a], wy[a], wz[a]}, Vec3{pvx[a], pvy[a], pvz[a]},
                            Vec3{pwx[a], pwy[a], pwz[a]}};
      double fxa = 0.0, fya = 0.0, fza = 0.0, txa = 0.0, tya = 0.0, tza = 0.0;
      const std::int32_t e1 = start[a + 1];
      for (std::int32_t e = start[a]; e < e1; ++e) {
        const auto b = static_cast<std::size_t>(nj[e]);
        const double dx = min_image(xa - x[b], L, hL);
        const double dy = min_image(ya - y[b], W, hW);
        const double dz = za - z[b];
        const double rs = ra + rad[b];
        const double d2 = dx * dx + dy * dy + dz * dz;
        double* s = xi + 3 * static_cast<std::size_t>(e);
        if (d2 >= rs * rs) {
          if (update_history) s[0] = s[1] = s[2] = 0.0;  // the contact is open: forget its spring
          continue;
        }
        ++touching;
        Vec3 h{s[0], s[1], s[2]};
        const SphereMotion mb{Vec3{vx[b], vy[b], vz[b]}, Vec3{wx[b], wy[b], wz[b]}, Vec3{pvx[b], pvy[b], pvz[b]},
                              Vec3{pwx[b], pwy[b], pwz[b]}};
        const ContactResult c =
            sphere_contact(law, Vec3{dx, dy, dz}, std::sqrt(d2), ra, rad[b], ma, mb, meff[e], h, update_history);
        s[0] = h.x; s[1] = h.y; s[2] = h.z;
        fxa += c.force.x; fya += c.force.y; fza += c.force.z;
        txa += c.torque_a.x; tya += c.torque_a.y; tza += c.torque_a.z;
        bx[b] -= c.force.x; by[b] -= c.force.y; bz[b] -= c.force.z;
        btx[b] += c.torque_b.x; bty[b] += c.torque_b.y; btz[b] += c.torque_b.z;
      }
      bx[a] += fxa; by[a] += fya; bz[a] += fza;
      btx[a] += txa; bty[a] += tya; btz[a] += tza;
    }
    if (T > 1) {
#pragma omp barrier
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < n; ++k) {
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
        for (std::size_t q = 0; q < static_cast<std::size_t>(T); ++q) {
          const double* B = buf + 6 * q * n;
          s0 += B[k]; s1 += B[n + k]; s2 += B[2 * n + k];
          s3 += B[3 * n + k]; s4 += B[4 * n + k]; s5 += B[5 * n + k];
        }
        Fx[k] += s0; Fy[k] += s1; Fz[k] += s2;
        Tx[k] += s3; Ty[k] += s4; Tz[k] += s5;
      }
    }
  }
  counters_.touching = touching;
}

void System::compute_forces(bool update_history) {
  auto t0 = Clock::now();
  body_and_walls(update_history);
  timers_.effects += seconds_since(t0);
  if (fx_.contacts) {
    t0 = Clock::now();
    pair_contacts(update_history);
    timers_.contacts += seconds_since(t0);
  }
}

void System::attach(std::unique_ptr<Accelerator> a) {
  sync_all();
  accel_.p = std::move(a);
  accel_.stale = accel_.list_stale = false;
}

void System::detach() {
  sync_all();
  accel_.p.reset();
}

void System::pull(bool with_list) {
  accel_.stale = false;
  if (with_list) accel_.list_stale = false;
  accel_.p->download(*this, with_list);
}

void System::step() {
  if (accel_.p) {
    accel_.p->step(*this);
    accel_.stale = accel_.list_stale = true;
    time_ += law_.dt;
    ++counters_.steps;
    return;
  }
  auto t0 = Clock::now();
  kick_drift();
  timers_.integrate += seconds_since(t0);
  if (rebuild_due_) {
    t0 = Clock::now();
    build_neighbor_list(p_, box_, nl_);
    ++counters_.neighbor_builds;
    timers_.neighbor += seconds_since(t0);
    build_time_ = time_ + law_.dt;
    build_shear_ = current_shear_rate();
  }
  compute_forces(true);
  t0 = Clock::now();
  final_kick();
  timers_.integrate += seconds_since(t0);
  time_ += law_.dt;
  ++counters_.steps;
}

double System::kinetic_energy() const {
  if (accel_.p) return accel_.p->kinetic_energy();
  double e = 0.0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    e += 0.5 * p_.mass[k] * (p_.vx[k] * p_.vx[k] + p_.vy[k] * p_.vy[k] + p_.vz[k] * p_.vz[k]);
    e += 0.5 / p_.inv_inertia[k] * (p_.wx[k] * p_.wx[k] + p_.wy[k] * p_.wy[k] + p_.wz[k] * p_.wz[k]);
  }
  return e;
}

Vec3 System::momentum() const {
  sync();
  Vec3 m{0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < p_.size(); ++k) m = m + p_.mass[k] * Vec3{p_.vx[k], p_.vy[k], p_.vz[k]};
  return m;
}

bool System::finite() const {
  sync();
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (!std::isfinite(p_.x[k] + p_.y[k] + p_.z[k] + p_.vx[k] + p_.vy[k] + p_.vz[k])) return false;
  return true;
}

}  // namespace segflow::dem
