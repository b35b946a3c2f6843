#pragma once
// The network side of the pair theories: the static solve's backbone (rattlers out) and contact
// states, every active contact's element, and per particle the sums D_P (its 6x6 diagonal block of
// K) and L_P (its rows of the strain load). From these, the pair problem of a contact, its two
// particles' force and moment balance with every other particle following the strain, is the
// principal sub-matrix of the assembled K on those two particles, with their rows of L.
#include <sys/mman.h>

#include <array>
#include <cstdlib>
#include <new>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/theory/pair_element.hpp"

namespace stiff {

// An allocator whose value-less construct() default-initialises, so that resize() leaves elements
// to be written (and first touched) by the parallel loop that computes them. Arrays of several MB
// (a 10,000-sphere network's elements take 80 MB) ask for transparent huge pages: first touching
// 4 kB pages one fault at a time cost about a tenth of the estimate's time.
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  static constexpr std::size_t huge_page = std::size_t{1} << 21;
  static bool huge(std::size_t n) { return n * sizeof(T) >= 2 * huge_page; }
  T* allocate(std::size_t n) {
    if (!huge(n)) return std::allocator<T>::allocate(n);
    const std::size_t bytes = (n * sizeof(T) + huge_page - 1) / huge_page * huge_page;
    void* p = std::aligned_alloc(huge_page, bytes);
    if (!p) throw std::bad_alloc();
    ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) {
    if (!huge(n)) return std::allocator<T>::deallocate(p, n);
    std::free(p);
  }
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    std::allocator_traits<std::allocator<T>>::construct(static_cast<std::allocator<T>&>(*this), p,
                                                        std::forward<Args>(args)...);
  }
};

struct PairSystem {
  const ContactNetwork* network = nullptr;
  bool rotations = false;
  bool geometric = true;
  RattlerRemoval backbone;
  std::vector<ContactState> state;   // per contact, as the static solve assumes it
  std::vector<PairElement, DefaultInitAllocator<PairElement>> element;  // per contact; zero for inactive ones
  std::vector<Matrix6> diagonal;     // per particle: D_P, unknowns (u, theta)
  std::vector<Matrix6> load;         // per particle: L_P, (u, theta) x Voigt strain
  // Contacts joining the same two particles (several images in a small cell), in contact order:
  // contact c's group is group_members[group_start[group[c]] .. group_start[group[c] + 1]).
  std::vector<std::int32_t> group, group_start, group_members;
  Matrix6 affine = Matrix6::Zero();  // A^V: the stress of the strain with q = 0, as the assembly's
  Matrix6 volume_term = Matrix6::Zero();  // its part from the prestress and dV/V = tr(eps), of no contact
  std::size_t n_sliding = 0;
};

// Contact states and prestress terms follow `options` (contacts, direction, geometric) exactly as
// static_solve chooses them: in sliding loading, contacts at the cap with a tangential spring and
// force slide; otherwise every contact sticks.
PairSystem build_pair_system(const ContactNetwork& network, const SolveOptions& options);

// The pair problem of contact c: K_cc (the 12x12 principal sub-matrix of K on its particles'
// unknowns u_i, theta_i, u_j, theta_j) and L_cc (their rows of the load).
struct PairProblem {
  Matrix12 K = Matrix12::Zero();
  Matrix12x6 load = Matrix12x6::Zero();
};
PairProblem network_pair_problem(const PairSystem& system, std::size_t c);

// q = -K^-1 L on the unknowns that exist (no spins without rotational stiffness; one particle when
// a contact joins a particle to its own image, then u_j = u_i and theta_j = theta_i). LU on the
// diagonally scaled system, or the SVD pseudo-inverse (relative threshold 1e-12) when a scaled
// pivot is below 1e-12 of the largest (free spins, a free common translation).
struct PairSolution {
  Matrix12x6 q = Matrix12x6::Zero();
  bool pseudo_inverse = false;
};
PairSolution solve_pair(const PairProblem& problem, bool rotations, bool self_image);

// Strain columns (bit m) in which sliding contact c's plastic multiplier comes out negative for the
// pair solution q, in the sense column_sign[m] of each column: the contact would stick.
unsigned stop_sliding_columns(const PairSystem& system, std::size_t c, const Matrix12x6& q,
                              const std::array<double, 6>& column_sign);

}  // namespace stiff
