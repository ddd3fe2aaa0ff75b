// What every geometry's bindings share: the exceptions Python sees, and numpy in and out
// (read-only views of C++ buffers, checked inputs that are never reinterpreted).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace lookaround::python {

namespace py = pybind11;

/// Raised as FileNotFoundError.
struct FileNotFound : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Raised as ValueError (pybind11 maps std::invalid_argument so as well).
struct BadValue : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

inline void require_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FileNotFound(what + ": no such file: " + path.string());
}

/// A numpy array over `data` that Python cannot write, kept alive by `owner`.
template <class T>
py::array readonly_view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

inline std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}
inline std::string dtype_string(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

inline py::array as_array(py::handle obj, const std::string& what) {
  if (!py::isinstance<py::array>(obj))
    throw BadValue(what + " must be a numpy array, got " +
                   py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
  return py::reinterpret_borrow<py::array>(obj);
}

/// `obj` as a C-contiguous array of exactly T (a copy only when it is not contiguous); another
/// dtype is an error, never a cast.
template <class T>
py::array_t<T, py::array::c_style> exact(const py::array& a, const std::string& what) {
  if (!py::isinstance<py::array_t<T>>(a))
    throw BadValue(what + " has dtype " + dtype_string(a) + ", expected " +
                   py::str(py::dtype::of<T>()).cast<std::string>());
  return py::array_t<T, py::array::c_style>::ensure(a);
}

/// The trailing dimensions of `a` must be `tail`; returns the product of the leading ones.
inline py::ssize_t leading(const py::array& a, const std::vector<py::ssize_t>& tail,
                           int max_leading, const std::string& what, const std::string& expected) {
  const auto lead = a.ndim() - static_cast<py::ssize_t>(tail.size());
  bool ok = lead >= 0 && lead <= max_leading;
  for (std::size_t k = 0; ok && k < tail.size(); ++k)
    ok = a.shape(lead + static_cast<py::ssize_t>(k)) == tail[k];
  if (!ok) throw BadValue(what + " has shape " + shape_string(a) + ", expected " + expected);
  py::ssize_t n = 1;
  for (py::ssize_t k = 0; k < lead; ++k) n *= a.shape(k);
  return n;
}

}  // namespace lookaround::python
