#pragma once
// Network pair relaxation: for every contact, the force and moment balance of its two particles
// alone, every other particle following the mean strain, with each contact's own tangent (sticking,
// or sliding in loading); A from the stress of the corrected contact forces. One small solve per
// contact, in parallel, summed in contact order (bitwise the same for any thread count). Between
// the affine estimate (nothing relaxes) and the static solve (everything does).
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/theory/estimate.hpp"
#include "libstiff/theory/pair_system.hpp"

namespace stiff {

// The affine estimate A^V of the same network and contact states, with its admissibility.
TheoryEstimate affine_estimate(const PairSystem& system, const SolveOptions& options);

// The pair estimate on a built system; floor left NaN.
TheoryEstimate pair_relaxation(const PairSystem& system, const SolveOptions& options);

// Builds the system (timed with the estimate) and, when contacts slide, the estimator's floor from
// the same network with every contact sticking.
TheoryEstimate network_pair_relaxation(const ContactNetwork& network, const SolveOptions& options);

}  // namespace stiff
