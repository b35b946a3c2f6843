#pragma once
// The number type of plain doubles for the contact law's templates (v3.hpp): one lane, a flag
// per lane is a bool, a select is a ternary. What the scalar callers (contact_law.hpp's
// HertzMindlin and tangential_update, libstiff) instantiate the law on. The SIMD kernels never
// use it: they run on their own packs (libdem/force/simd/pack_*.hpp), compiled per instruction
// set, and this one is compiled once, with the project's flags.
#include "libdem/contact/v3.hpp"

namespace dem {

struct Real {
  static constexpr int W = 1;
  using D = double;
  using M = bool;

  static D set1(double x) { return x; }
  static D load(const double* p) { return *p; }
  static void to_array(D x, double* out) { out[0] = x; }
  static D sqrt(D x) { return __builtin_sqrt(x); }
  static M gt(D a, D b) { return a > b; }
  static M lt(D a, D b) { return a < b; }
  static M ne(D a, D b) { return a != b; }
  static M both(M a, M b) { return a && b; }
  static M but_not(M a, M b) { return a && !b; }
  static bool any(M m) { return m; }
  static unsigned bits(M m) { return m ? 1u : 0u; }
  static D select(M m, D a, D b) { return m ? a : b; }
};

}  // namespace dem
