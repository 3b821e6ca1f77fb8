// Reader of tests/data/design_carex.txt and tests/data/design_place.txt (SciPy's own test cases
// for solve_continuous_are and place_poles, written by scripts/design_scipy_cases.py; the format
// is described there). Plain text, sparse triplets; needs nothing beyond Eigen.
// The data directory comes from the build (DOBC_TEST_DATA_DIR, tests/CMakeLists.txt).
#pragma once
#include <complex>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dobc_test {

struct ScipyCase {
  std::string name, expect;
  int n = 0, m = 0, min_decimal = -1;
  double scipy_digits = 0.0;
  std::map<std::string, Eigen::MatrixXd> mat;
  Eigen::VectorXcd poles;
};

inline std::string data_path(const std::string& file) {
#ifdef DOBC_TEST_DATA_DIR
  return std::string(DOBC_TEST_DATA_DIR) + "/" + file;
#else
  return "tests/data/" + file;
#endif
}

inline std::vector<ScipyCase> read_scipy_cases(const std::string& file) {
  std::ifstream in(data_path(file));
  if (!in) throw std::runtime_error("cannot open " + data_path(file));
  std::vector<ScipyCase> out;
  std::string tok;
  while (in >> tok) {
    if (tok[0] == '#') {
      std::getline(in, tok);
      continue;
    }
    if (tok == "case") {
      ScipyCase c;
      std::string dig;
      in >> c.name >> c.n >> c.m >> c.min_decimal >> dig >> c.expect;
      c.scipy_digits = (dig == "nan") ? std::nan("") : std::stod(dig);
      out.push_back(c);
    } else if (tok == "poles") {
      int k = 0;
      in >> k;
      Eigen::VectorXcd p(k);
      for (int i = 0; i < k; ++i) {
        double re = 0, im = 0;
        in >> re >> im;
        p(i) = std::complex<double>(re, im);
      }
      out.back().poles = p;
    } else {
      int r = 0, c = 0, nnz = 0;
      in >> r >> c >> nnz;
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(r, c);
      for (int k = 0; k < nnz; ++k) {
        int i = 0, j = 0;
        double v = 0;
        in >> i >> j >> v;
        M(i, j) = v;
      }
      out.back().mat[tok] = M;
    }
  }
  return out;
}

/// Largest |lambda_i - p_i| / (1 + |p_i|) over a greedy nearest matching of two spectra.
inline double worst_pole_error(const Eigen::VectorXcd& got, const Eigen::VectorXcd& want) {
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < want.size(); ++j) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index bi = -1;
    for (Eigen::Index i = 0; i < got.size(); ++i)
      if (!used[static_cast<std::size_t>(i)] && std::abs(got(i) - want(j)) < best) {
        best = std::abs(got(i) - want(j));
        bi = i;
      }
    if (bi < 0) return std::numeric_limits<double>::infinity();
    used[static_cast<std::size_t>(bi)] = true;
    worst = std::max(worst, best / (1.0 + std::abs(want(j))));
  }
  return worst;
}

}  // namespace dobc_test
