// The anisotropic diffusion schemes (explicit and AOS) shared by denoise.anisotropic_diffusion, denoise.perona_malik
// and the parameter optimiser: div(g(|grad G_sigma * I|) grad I) with dynamic lambda and sigma (thesis 3.2).
#pragma once
#include <string>

#include "framework/context.h"
#include "nodes/types/image.h"

namespace mf::nodes::denoise {

enum class Diffusivity {
  weickert,               ///< 1 - exp(-C_m / (s/lambda)^(2m)) (Weickert 1998; thesis eq. 3.6)
  perona_malik_exp,       ///< exp(-(s/lambda)^2) (thesis eq. 3.3)
  perona_malik_rational,  ///< 1 / (1 + (s/lambda)^2) (thesis eq. 3.4)
};

/// AOS's default step, mm^2: six steps reach t = 30 (lambda down to 5%), as the thesis's scheme converged
/// "within 5 iterations" (Fig. 3.2b). Chosen on colin27 (bench/RESULTS.md: dt 1..10 compared).
inline constexpr double kAosDefaultStep = 5.0;

/// Every knob of one diffusion run, and the one place their defaults live: denoise.anisotropic_diffusion's
/// params are this struct, the optimiser's derive from it (lambda0 and sigma0_mm are what it searches), and
/// schedule_params (diffusion_spec.h) declares them once for both. Times are in mm^2 (the diffusion
/// equation with gradients in 1/mm), so on a 1 mm grid one unit of time is one unit of the thesis's pixel
/// time. The defaults are the measured ones (docs/denoising.md); the thesis's schedule is scheme
/// "explicit", m 4, beta_mm2 10.
struct DiffusionSchedule {
  double lambda0 = 10.0;     ///< contrast parameter at t = 0, intensity/mm
  double sigma0_mm = 1.0;    ///< Catte regularisation (Gaussian sd) at t = 0; 0 = none
  double alpha_mm2 = 10.0;   ///< lambda = lambda0 exp(-t/alpha) (thesis eq. 3.7); <= 0 keeps lambda constant
  double beta_mm2 = 0.0;     ///< sigma = max(0, sigma0 (1 - t/beta)) (eqs. 3.8-3.9; thesis 10); <= 0 keeps sigma0
  int m = 1;                 ///< Weickert's m: g falls off as exp(-C_m (lambda/s)^(2m)) (his advice: 4)
  /// How one time step is taken: "aos", additive operator splitting (Weickert, ter Haar Romeny & Viergever
  /// 1998), semi-implicit, unconditionally stable and monotone, so a few large steps cover the schedule;
  /// or "explicit", forward Euler, dt at most the stable limit (1/4 mm^2 in 2D, 1/6 in 3D at 1 mm). A name,
  /// as a node's choice param binds it.
  std::string scheme = "aos";
  double dt_mm2 = 0.0;         ///< time step; 0 = the scheme's default (explicit: stable limit; aos: kAosDefaultStep)
  double max_time_mm2 = 30.0;  ///< stop at this diffusion time (3 alpha: lambda is down to 5%)
  int max_iterations = 2000;
  /// Convergence: stop once the mean |dI/dt| falls below tolerance * mean |I0|; 0 = run to max_time_mm2.
  double tolerance = 1e-4;
  /// Not a node param of the anisotropic diffusion: the Perona-Malik rival sets its own.
  Diffusivity diffusivity = Diffusivity::weickert;
};

struct DiffusionStats {
  int iterations = 0;
  double time = 0.0;  ///< diffusion time reached, mm^2
  bool converged = false;
};

/// Runs the scheme on a 2D (dims[2] == 1) or 3D image: face conductances are the mean of the two voxels' g,
/// borders have no flux. Both schemes keep the maximum principle (explicit: for dt <= stable_time_step) and
/// the mean. Parallel over rows or lines; the result does not depend on the thread count.
Image diffuse(const Image& in, const DiffusionSchedule& schedule, const Context& ctx, DiffusionStats* stats = nullptr);

/// 1 / (2 sum_a 1/h_a^2) over the axes with more than one voxel: 1/4 in 2D and 1/6 in 3D at 1 mm.
double stable_time_step(const Grid& grid);

/// Weickert's C_m, the root of exp(C) = 1 + 2mC, which puts the flux maximum of s g(s) at s = lambda
/// (C_1 = 1.25643, C_2 = 2.33666, C_3 = 2.91830, C_4 = 3.31488).
double weickert_constant(int m);

/// g(s) for one gradient magnitude (reference form for tests and docs; the scheme uses a vectorised copy).
double diffusivity(Diffusivity kind, double s, double lambda, int m);

}  // namespace mf::nodes::denoise
