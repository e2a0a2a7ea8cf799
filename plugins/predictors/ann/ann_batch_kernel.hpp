// One fully connected layer with the symmetric sigmoid, over many rows.
#pragma once

#include <cstddef>

namespace confgate::predictors::detail {

/// out[r][k] = f(sum_i in[r][i] w[i][k] + w[n_in][k]) for r < rows; w is
/// (n_in + 1) x n_out row-major with the bias last (cv::ml::ANN_MLP's layout).
void dense_layer(const double* in, std::size_t rows, std::size_t n_in, const double* weights, std::size_t n_out,
                 double alpha, double beta, double* out);

/// The same in single precision.
void dense_layer_f(const float* in, std::size_t rows, std::size_t n_in, const float* weights, std::size_t n_out,
                   float alpha, float beta, float* out);

}  // namespace confgate::predictors::detail
