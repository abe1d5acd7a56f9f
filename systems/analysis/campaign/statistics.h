#pragma once
/// The campaign summary's statistics, on plain vectors (NaN entries are the caller's to drop).
///
///   Quantile(x, q)      linear interpolation between order statistics (type 7, numpy's
///                       default): x sorted, h = (n − 1) q, x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋])
///   Ranks(x)            1-based ranks, ties get the mean of their ranks
///   Spearman(x, y)      Pearson correlation of the ranks; NaN when fewer than 3 pairs or either
///                       side is constant
///
/// Errors: Quantile of an empty vector or q ∉ [0, 1], Spearman of vectors of different sizes:
/// std::invalid_argument naming the sizes / q.

#include <vector>

namespace dac::campaign {

double Quantile(std::vector<double> x, double q);
std::vector<double> Ranks(const std::vector<double>& x);
double Spearman(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace dac::campaign
