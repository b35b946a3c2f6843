#pragma once
// The name nearest to a mistyped word, for "did you mean ...?".
#include <string>
#include <vector>

namespace granstiff {

// The closest of `names` by edit distance (insertions, deletions, substitutions, transpositions),
// or "" when none is within a third of the word's length (at least 2 edits); a unique prefix wins.
std::string nearest_name(const std::string& word, const std::vector<std::string>& names);

}  // namespace granstiff
