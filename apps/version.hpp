#pragma once
// "version+commit" for --version and the pipeline's provenance; the commit is read at every
// build (scripts/git_hash.cmake).
#include "granstiff_git_hash.hpp"

#define GRANSTIFF_VERSION_STRING GRANSTIFF_VERSION "+" GRANSTIFF_GIT_HASH
