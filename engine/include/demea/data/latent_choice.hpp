#pragma once
// The latent size a dataset needs: how many principal components its meshes' coordinates have
// before 99% of their variance is explained, rounded up to a size the networks are tried with.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace demea {

class Dataset;

// Variances of the principal components of a set of samples, largest first.
struct VarianceSpectrum {
  std::vector<double> variances;

  double total() const;
  // The fewest leading components whose variances sum to at least `share` (0..1] of the total;
  // 0 when the total is 0 (every sample the same).
  int components_for(double share) const;
  // Share of the total the first `components` explain (1 when the total is 0).
  double explained_by(int components) const;
};

// The principal variances of `samples` (one sample per row, e.g. a mesh's 3 x vertices
// coordinates): the eigenvalues of the covariance of the centred rows, from the smaller of the
// two Gram matrices, so 1000 samples of 10k vertices cost a 1000 x 1000 eigenproblem. At least
// one row; rows beyond the rank give zero variances and are left out.
VarianceSpectrum principal_variances(const Eigen::MatrixXd& samples);

// 8, 16, 32 or 64: the smallest of them at least `components`; 64 for more.
int latent_size_for(int components);

struct LatentChoice {
  int latent = 8;
  int components = 0;          // needed for `share` of the variance
  double share = 0.99;
  double explained = 1.0;      // share the chosen latent's components explain
  int64_t samples = 0;         // training samples the spectrum was computed from
};

// The latent for `data`: latent_size_for(components for `share`) of the spectrum of its training
// samples (Dataset::training_indices, at most `max_samples` of them evenly spread).
LatentChoice choose_latent_size(const Dataset& data, double share = 0.99, int64_t max_samples = 1000);

}  // namespace demea
