// The diffusion schedule's params, declared once for every node whose Params derive from DiffusionSchedule.
#pragma once
#include <string>
#include <type_traits>

#include "framework/node_spec.h"
#include "nodes/denoise/diffusion.h"

namespace mf::nodes::denoise {

/// Adds alpha_mm2, beta_mm2, m, scheme, dt_mm2, max_time_mm2, max_iterations and tolerance (in this order,
/// which is part of the cache key) to a node whose Params derive from DiffusionSchedule: the schedule's
/// names, units, ranges and docs are written here and its defaults in DiffusionSchedule, once.
template <class In, class Out, class P>
NodeSpec<In, Out, P>& schedule_params(NodeSpec<In, Out, P>& spec) {
  static_assert(std::is_base_of_v<DiffusionSchedule, P>);
  using S = DiffusionSchedule;
  // &S::x is a pointer to a member of the base; the spec binds members of P.
  auto of = []<class M>(M S::*member) { return static_cast<M P::*>(member); };
  return spec
      .param("alpha_mm2", of(&S::alpha_mm2), "mm^2", in_range(0.0, 1e6), "lambda decay time; 0 = constant lambda")
      .param("beta_mm2", of(&S::beta_mm2), "mm^2", in_range(0.0, 1e6),
             "sigma ramp length; 0 = constant sigma0 (thesis: 10)")
      .param("m", of(&S::m), "", in_range(1, 6), "Weickert exponent: g ~ exp(-C_m (lambda/s)^(2m)) (thesis: 4)")
      .choice("scheme", of(&S::scheme), {"aos", "explicit"},
              "time stepping: semi-implicit AOS (any step) or explicit Euler (at most the stable step)")
      .param("dt_mm2", of(&S::dt_mm2), "mm^2", at_least(0.0),
             "time step; 0 = the scheme's default (aos: 5, explicit: the stable limit)")
      .param("max_time_mm2", of(&S::max_time_mm2), "mm^2", in_range(0.0, 1e6), "diffusion time cap")
      .param("max_iterations", of(&S::max_iterations), "", in_range(1, 1000000), "iteration cap")
      .param("tolerance", of(&S::tolerance), "", in_range(0.0, 1.0),
             "stop when mean |dI/dt| < tolerance * mean |I|; 0 = run to max_time_mm2");
}

}  // namespace mf::nodes::denoise
