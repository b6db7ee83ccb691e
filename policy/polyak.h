#pragma once
// Polyak averaging of target networks (thesis Alg. 4): θ' ← τ θ + (1 − τ) θ'.

#include <type_traits>

#include "policy/matrix.h"

namespace perch::policy {

/// target ← tau · source + (1 − tau) · target; tau ∈ [0, 1] (Table A.1: 5e-3).
template <class S>
void polyak_update(const Vec<S>& source, S tau, std::type_identity_t<Eigen::Ref<Vec<S>>> target) {
  target = tau * source + (S(1) - tau) * target;
}

}  // namespace perch::policy
