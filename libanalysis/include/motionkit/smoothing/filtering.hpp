#pragma once
// Linear filtering shared by the FIR and Butterworth baselines, written to give the same
// numbers as SciPy: lfilter (direct form II transposed), lfilter_zi, filtfilt with odd
// extension, and numpy.gradient-style differences.

#include <Eigen/Core>

namespace motionkit {

// y = lfilter(b, a, x, zi): a(0) ≠ 0. zi has max(len a, len b) − 1 entries (empty = zeros).
Eigen::VectorXd lfilter(const Eigen::VectorXd& b, const Eigen::VectorXd& a, const Eigen::VectorXd& x,
                        const Eigen::VectorXd& zi = Eigen::VectorXd());

// The steady-state initial conditions of lfilter for a unit step (scipy.signal.lfilter_zi).
Eigen::VectorXd lfilter_zi(const Eigen::VectorXd& b, const Eigen::VectorXd& a);

// Zero-phase forward–backward filtering (scipy.signal.filtfilt, padtype "odd",
// padlen 3·max(len a, len b)): the signal is extended at both ends by its point reflection
// 2x(0) − x(k), filtered forward from the steady state of x(0), backward likewise, and cut.
// Applied to each column. Throws InputError when a column is not longer than padlen.
Eigen::MatrixXd filtfilt(const Eigen::VectorXd& b, const Eigen::VectorXd& a, const Eigen::MatrixXd& x);

// d/dt of each column sampled at t: second-order central differences inside (unequal steps
// allowed), first-order one-sided at the ends (numpy.gradient(x, t, edge_order=1)).
Eigen::MatrixXd gradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& t);

}  // namespace motionkit
