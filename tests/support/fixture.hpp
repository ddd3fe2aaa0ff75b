// Reader for the reference fixtures that tools/make_fixtures.py writes with PyTorch: a file of
// named float32 tensors (format in tools/fixtures/fixture_io.py). Tests only.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <lookaround/nn/tensor.hpp>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::testing {

struct FixtureTensor {
  std::vector<std::int64_t> shape;
  std::vector<float> values;

  std::int64_t dim(std::size_t k) const { return shape.at(k); }
  /// The values as a (rows x cols) tensor; rows * cols must equal the element count.
  template <class S>
  nn::Tensor<S> as(Eigen::Index rows, Eigen::Index cols) const {
    if (static_cast<std::size_t>(rows * cols) != values.size())
      throw std::invalid_argument("fixture tensor of " + std::to_string(values.size()) +
                                  " values viewed as " + std::to_string(rows) + "x" +
                                  std::to_string(cols));
    nn::Tensor<S> t(rows, cols);
    for (std::size_t k = 0; k < values.size(); ++k) t.data()[k] = static_cast<S>(values[k]);
    return t;
  }
  /// Leading dimension as rows, the rest flattened as columns (PyTorch's contiguous order).
  template <class S>
  nn::Tensor<S> as_batch() const {
    const Eigen::Index rows = shape.empty() ? 1 : shape[0];
    return as<S>(rows, static_cast<Eigen::Index>(values.size()) / std::max<Eigen::Index>(rows, 1));
  }
  /// All values as one row.
  template <class S>
  nn::Tensor<S> as_row() const {
    return as<S>(1, static_cast<Eigen::Index>(values.size()));
  }
};

class Fixture {
 public:
  explicit Fixture(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("fixture: cannot open " + path);
    char magic[4];
    read(in, magic, 4, path);
    if (std::memcmp(magic, "LKFX", 4) != 0)
      throw std::runtime_error("fixture: bad magic in " + path);
    const std::uint32_t version = get<std::uint32_t>(in, path);
    if (version != 1) throw std::runtime_error("fixture: unknown version in " + path);
    const std::uint32_t count = get<std::uint32_t>(in, path);
    for (std::uint32_t i = 0; i < count; ++i) {
      const std::uint32_t name_len = get<std::uint32_t>(in, path);
      if (name_len > 4096) throw std::runtime_error("fixture: absurd name length in " + path);
      std::string name(name_len, '\0');
      read(in, name.data(), name_len, path);
      FixtureTensor t;
      const std::uint32_t ndim = get<std::uint32_t>(in, path);
      if (ndim > 8) throw std::runtime_error("fixture: absurd rank in " + path);
      std::int64_t n = 1;
      for (std::uint32_t d = 0; d < ndim; ++d) {
        t.shape.push_back(get<std::int64_t>(in, path));
        if (t.shape.back() < 0 || t.shape.back() > (1 << 28))
          throw std::runtime_error("fixture: absurd dimension in " + path);
        n *= t.shape.back();
      }
      if (n > (1 << 28)) throw std::runtime_error("fixture: absurd size in " + path);
      t.values.resize(static_cast<std::size_t>(n));
      read(in, reinterpret_cast<char*>(t.values.data()), static_cast<std::size_t>(n) * 4, path);
      tensors_[name] = std::move(t);
    }
  }
  const FixtureTensor& operator[](const std::string& name) const {
    auto it = tensors_.find(name);
    if (it == tensors_.end()) throw std::out_of_range("fixture: no tensor named '" + name + "'");
    return it->second;
  }
  bool contains(const std::string& name) const { return tensors_.count(name) != 0; }

 private:
  static void read(std::ifstream& in, char* dst, std::size_t n, const std::string& path) {
    if (!in.read(dst, static_cast<std::streamsize>(n)))
      throw std::runtime_error("fixture: truncated file " + path);
  }
  template <class T>
  static T get(std::ifstream& in, const std::string& path) {
    T v;
    read(in, reinterpret_cast<char*>(&v), sizeof(T), path);
    return v;
  }
  std::map<std::string, FixtureTensor> tensors_;
};

/// Largest |a - b| elementwise, and whether every element is within the parity tolerance:
/// absolute error below `abs_tol` or relative error below `rel_tol`.
template <class S>
bool close(const nn::Tensor<S>& a, const nn::Tensor<S>& b, double abs_tol = 1e-5,
           double rel_tol = 1e-4) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double x = a.data()[k], y = b.data()[k];
    const double d = std::abs(x - y);
    if (!(d < abs_tol || d < rel_tol * std::max(std::abs(x), std::abs(y)))) return false;
  }
  return true;
}
template <class S>
double max_abs_diff(const nn::Tensor<S>& a, const nn::Tensor<S>& b) {
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

/// max |a - b| / max |b|: the largest error relative to the reference's scale (the parity
/// figure the transformer layers' tests hold to 1e-5). Infinite on a shape mismatch.
template <class S>
double max_relative_error(const nn::Tensor<S>& a, const nn::Tensor<S>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || b.size() == 0)
    return std::numeric_limits<double>::infinity();
  const double scale = std::max(static_cast<double>(b.cwiseAbs().maxCoeff()), 1e-30);
  return static_cast<double>((a - b).cwiseAbs().maxCoeff()) / scale;
}

inline std::string fixture_path(const std::string& name) {
  // Appended in place: GCC 12 at -O3 reports a false -Warray-bounds inside std::string's
  // operator+ on `string(dir) + "/" + name` once a unity build inlines this into a test program.
  std::string path = LOOKAROUND_FIXTURES_DIR;
  path += '/';
  path += name;
  return path;
}

}  // namespace lookaround::testing

namespace lookaround::testing {

/// C++ twin of fixture_io.formula_values: scale * sin(0.61803398875 k + offset), k the flat index.
template <class S>
nn::Tensor<S> formula_tensor(Eigen::Index rows, Eigen::Index cols, double offset = 0.0,
                             double scale = 0.05) {
  nn::Tensor<S> t(rows, cols);
  for (Eigen::Index k = 0; k < t.size(); ++k)
    t.data()[k] = static_cast<S>(
        static_cast<float>(scale * std::sin(0.61803398875 * static_cast<double>(k) + offset)));
  return t;
}

/// Every stride-th value of `t` (flat, row-major) as one row: compare against a fixture tensor
/// written with fixture_io.subsample, whose stride is stored as "<name>.stride".
template <class S>
nn::Tensor<S> subsample(const nn::Tensor<S>& t, const Fixture& f, const std::string& name) {
  const auto stride = static_cast<Eigen::Index>(f[name + ".stride"].values.at(0));
  const Eigen::Index n = (t.size() + stride - 1) / stride;
  nn::Tensor<S> out(1, n);
  for (Eigen::Index k = 0; k < n; ++k) out(0, k) = t.data()[k * stride];
  return out;
}

}  // namespace lookaround::testing
