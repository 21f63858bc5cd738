// The knowledge gradient over a discrete set: the expected rise of the best posterior mean after one more noisy run,
// E[max_i (a_i + b_i Z)] - max_i a_i for Z ~ N(0, 1) (Frazier, Powell and Dayanik 2009). Pure function; thread-safe.
#pragma once

#include <vector>

namespace fieldtune {

// a_i: the posterior means of the settings that may become the best (maximisation); b_i: how far one run's outcome
// moves each, cov(i, run) / sqrt(var(run) + noise of the run). Exact, by the upper envelope of the lines a_i + b_i z
// (O(m log m)); 0 for an empty set or when the lines never cross. a and b must have the same size.
double DiscreteKnowledgeGradient(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace fieldtune
