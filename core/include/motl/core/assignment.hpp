#pragma once
// Assignment of observations to tracks on a cost matrix (rows = tracks, columns = observations).
// Infeasible (gated-out) entries are +infinity. Pure.

#include <vector>

#include <Eigen/Core>

namespace motl {

// Entry i is the column assigned to row i, or -1.
using Assignment = std::vector<int>;

// Optimal assignment (Hungarian method, shortest augmenting paths with potentials as in
// Jonker–Volgenant; O(n² m)). It maximises the number of feasible pairs first and, among those,
// minimises the total cost: each infinite entry is replaced by a cost larger than any feasible
// assignment could reach, and pairs that land on such an entry are reported as unassigned.
// Rectangular matrices of any shape are accepted.
Assignment optimal_assignment(const Eigen::MatrixXd& cost);

// bayestracking computeNN: repeatedly take the smallest remaining finite entry, assign it and
// strike its row and column. Kept for comparison and as an option.
Assignment greedy_assignment(const Eigen::MatrixXd& cost);

// Sum of the costs of the assigned pairs.
double assignment_cost(const Eigen::MatrixXd& cost, const Assignment& assignment);

}  // namespace motl
