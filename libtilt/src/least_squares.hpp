// SPDX-License-Identifier: MIT
// Small dense linear least squares for the calibration fits (at most a handful of
// unknowns). The normal equations are equilibrated (unit-diagonal scaling) and
// solved through the Jacobi eigendecomposition of the symmetric normal matrix: it
// cannot fail numerically, and the eigenvalues give the exact condition number,
// so an ill-posed fit is refused instead of producing large nonsense.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>

namespace tilt::detail {

template <std::size_t N>
using square = std::array<std::array<double, N>, N>;

// Eigenvalues (d) and eigenvectors (columns of v) of the symmetric matrix a.
template <std::size_t N>
void jacobi_eigen(square<N> a, std::array<double, N> &d, square<N> &v)
{
	for (std::size_t i = 0; i < N; ++i)
		for (std::size_t j = 0; j < N; ++j)
			v[i][j] = i == j ? 1.0 : 0.0;
	for (int sweep = 0; sweep < 100; ++sweep) {
		double off = 0.0;
		for (std::size_t p = 0; p < N; ++p)
			for (std::size_t q = p + 1; q < N; ++q)
				off += a[p][q] * a[p][q];
		if (off < 1e-300)
			break;
		for (std::size_t p = 0; p < N; ++p) {
			for (std::size_t q = p + 1; q < N; ++q) {
				if (a[p][q] == 0.0)
					continue;
				const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
				const double t = (theta >= 0.0 ? 1.0 : -1.0) /
						 (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
				const double c = 1.0 / std::sqrt(t * t + 1.0);
				const double s = t * c;
				for (std::size_t k = 0; k < N; ++k) {
					const double akp = a[k][p];
					const double akq = a[k][q];
					a[k][p] = c * akp - s * akq;
					a[k][q] = s * akp + c * akq;
				}
				for (std::size_t k = 0; k < N; ++k) {
					const double apk = a[p][k];
					const double aqk = a[q][k];
					a[p][k] = c * apk - s * aqk;
					a[q][k] = s * apk + c * aqk;
				}
				for (std::size_t k = 0; k < N; ++k) {
					const double vkp = v[k][p];
					const double vkq = v[k][q];
					v[k][p] = c * vkp - s * vkq;
					v[k][q] = s * vkp + c * vkq;
				}
			}
		}
	}
	for (std::size_t i = 0; i < N; ++i)
		d[i] = a[i][i];
}

// Accumulates rows x (N regressors) with R right-hand sides y, then solves
// min Σ (y_r − x·β_r)² for every r.
template <std::size_t N, std::size_t R = 1>
class least_squares {
public:
	void add(const std::array<double, N> &x, const std::array<double, R> &y, double weight = 1.0)
	{
		for (std::size_t i = 0; i < N; ++i) {
			for (std::size_t j = 0; j < N; ++j)
				ata_[i][j] += weight * x[i] * x[j];
			for (std::size_t r = 0; r < R; ++r)
				aty_[r][i] += weight * x[i] * y[r];
		}
		++rows_;
	}

	[[nodiscard]] std::size_t rows() const { return rows_; }

	// The condition number of the equilibrated normal matrix (infinity when
	// singular). Valid after solve().
	[[nodiscard]] double condition() const { return condition_; }

	// std::nullopt when there are fewer rows than unknowns or the condition
	// number exceeds max_condition.
	std::optional<std::array<std::array<double, N>, R>> solve(double max_condition = 1e10)
	{
		condition_ = std::numeric_limits<double>::infinity();
		if (rows_ < N)
			return std::nullopt;
		std::array<double, N> scale{};
		for (std::size_t i = 0; i < N; ++i) {
			if (!(ata_[i][i] > 0.0))
				return std::nullopt;
			scale[i] = 1.0 / std::sqrt(ata_[i][i]);
		}
		square<N> m{};
		for (std::size_t i = 0; i < N; ++i)
			for (std::size_t j = 0; j < N; ++j)
				m[i][j] = ata_[i][j] * scale[i] * scale[j];
		std::array<double, N> d{};
		square<N> v{};
		jacobi_eigen<N>(m, d, v);
		double lo = d[0];
		double hi = d[0];
		for (double e : d) {
			lo = e < lo ? e : lo;
			hi = e > hi ? e : hi;
		}
		if (!(lo > 0.0))
			return std::nullopt;
		condition_ = hi / lo;
		if (!(condition_ <= max_condition))
			return std::nullopt;
		std::array<std::array<double, N>, R> beta{};
		for (std::size_t r = 0; r < R; ++r) {
			std::array<double, N> b{};
			for (std::size_t i = 0; i < N; ++i)
				b[i] = aty_[r][i] * scale[i];
			// z = V · diag(1/d) · Vᵀ · b
			std::array<double, N> z{};
			for (std::size_t k = 0; k < N; ++k) {
				double p = 0.0;
				for (std::size_t i = 0; i < N; ++i)
					p += v[i][k] * b[i];
				p /= d[k];
				for (std::size_t i = 0; i < N; ++i)
					z[i] += v[i][k] * p;
			}
			for (std::size_t i = 0; i < N; ++i)
				beta[r][i] = z[i] * scale[i];
		}
		return beta;
	}

private:
	square<N> ata_{};
	std::array<std::array<double, N>, R> aty_{};
	std::size_t rows_ = 0;
	double condition_ = std::numeric_limits<double>::infinity();
};

// Inverse of a 3×3 matrix by cofactors; std::nullopt when |det| ≤ min_det.
inline std::optional<square<3>> inverse3(const square<3> &m, double min_det = 1e-12)
{
	const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
			   m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
			   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
	if (!(std::fabs(det) > min_det))
		return std::nullopt;
	square<3> r{};
	for (std::size_t i = 0; i < 3; ++i)
		for (std::size_t j = 0; j < 3; ++j) {
			// Cyclic indices give the cofactor its sign.
			const std::size_t a = (j + 1) % 3, b = (j + 2) % 3;
			const std::size_t c = (i + 1) % 3, d = (i + 2) % 3;
			r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
		}
	return r;
}

} // namespace tilt::detail
