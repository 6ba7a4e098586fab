// Error-state covariance algebra in one place (after OpenVINS' StateHelper): a state made of blocks
// that know their columns, sequential measurement updates in Joseph form with a chi-square gate, and
// block insertion/removal (an ambiguity when a satellite rises, a LiDAR clone, ...).
//
// Memory: the covariance and the error vector live in buffers sized for `capacity` error states at
// construction; adding and removing blocks moves rows and columns inside them, so a running filter
// allocates nothing per step. Updaters hand over a small Jacobian row over the blocks it touches; the
// full-width H is never built.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace gilnav {

class ChiSquareGate;

// Identifies a block: a kind and an index within the kind (e.g. {Ambiguity, sat.index()}).
struct BlockKey {
  int kind = 0;
  int index = 0;
  bool operator==(const BlockKey& o) const { return kind == o.kind && index == o.index; }
};

struct StateBlock {
  BlockKey key;
  int start = 0;  // first column in the covariance
  int size = 0;
};

// One scalar measurement over a few blocks: z_residual = z - h(x), Jacobian entries per block.
struct ScalarMeasurement {
  double residual = 0.0;  // observed minus computed
  double variance = 0.0;  // measurement noise [unit^2], > 0
  // (column, value) pairs of the Jacobian row; columns from EkfState::column().
  std::vector<std::pair<int, double>> h;
  void clear() {
    residual = 0.0;
    variance = 0.0;
    h.clear();
  }
};

enum class UpdateOutcome { Applied, RejectedChiSquare, RejectedBadVariance, RejectedNumerics };

class EkfState {
 public:
  explicit EkfState(int capacity);

  int dim() const { return n_; }
  int capacity() const { return capacity_; }
  const std::vector<StateBlock>& blocks() const { return blocks_; }
  bool has(const BlockKey& key) const { return find(key) >= 0; }
  // First column of a block; -1 when absent.
  int column(const BlockKey& key) const;

  // Appends a block with the given initial covariance (uncorrelated with the rest). Throws Error when
  // the capacity would be exceeded or the key already exists.
  void add_block(const BlockKey& key, int size, const Eigen::MatrixXd& P0);
  void add_block(const BlockKey& key, double variance);  // size 1
  // Removes a block and its rows/columns (marginalisation of a Gaussian). No-op when absent.
  void remove_block(const BlockKey& key);
  // Resets the variance of a block (and zeroes its correlations), e.g. an ambiguity after a slip.
  void reset_block(const BlockKey& key, double variance);

  // Covariance of the active states (view into the buffer) and the accumulated error estimate dx.
  Eigen::Block<Eigen::MatrixXd> P() { return P_.topLeftCorner(n_, n_); }
  Eigen::Block<const Eigen::MatrixXd> P() const { return P_.topLeftCorner(n_, n_); }
  Eigen::VectorBlock<Eigen::VectorXd> dx() { return dx_.head(n_); }
  Eigen::VectorBlock<const Eigen::VectorXd> dx() const { return dx_.head(n_); }
  void clear_dx() { dx_.head(n_).setZero(); }

  // Sequential scalar update, Joseph form P' = (I-KH) P (I-KH)' + K R K' (expanded in O(n^2)):
  // innovation test v^2 / S against the gate (when given) before the state changes. Updates dx (the
  // caller folds it into its nominal state) and P. `nis` returns v^2 / S.
  UpdateOutcome update(const ScalarMeasurement& m, const ChiSquareGate* gate, double* nis = nullptr);

  // Propagation P <- F P F' + Q on the columns [start, start+size) when F is identity elsewhere:
  // add process noise to a diagonal block.
  void add_process_noise(int column, int size, double variance_per_state);
  // P <- F P F' + Q for a dense transition over the first `k` states (the navigation core), the rest
  // being constant: cross terms P[0:k, k:] are multiplied by F.
  void propagate_core(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q);

  // True when P is finite and symmetric with a non-negative diagonal.
  bool healthy(double symmetry_tol = 1e-6) const;
  void symmetrize();

 private:
  int find(const BlockKey& key) const;

  int capacity_;
  int n_ = 0;
  Eigen::MatrixXd P_;
  Eigen::VectorXd dx_;
  Eigen::VectorXd u_, k_;  // work vectors
  std::vector<StateBlock> blocks_;
};

}  // namespace gilnav
