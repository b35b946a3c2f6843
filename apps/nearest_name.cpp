#include "apps/nearest_name.hpp"

#include <algorithm>
#include <cctype>

namespace granstiff {

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // Optimal string alignment distance: a swapped pair of letters is one edit.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

}  // namespace

std::string nearest_name(const std::string& word, const std::vector<std::string>& names) {
  if (word.empty()) return "";
  std::vector<std::string> prefixed;
  for (const auto& n : names)
    if (n.compare(0, word.size(), word) == 0) prefixed.push_back(n);
  if (prefixed.size() == 1) return prefixed.front();
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& n : names) {
    const std::size_t dist = edit_distance(word, n);
    if (dist < best_d) best = n, best_d = dist;
  }
  return best;
}

}  // namespace granstiff
