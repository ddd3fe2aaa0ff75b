// What the bindings of every geometry share: conversions between numpy and the library's
// proprioception and LSTM state (bind_data.hpp, bind_envs.hpp).
#pragma once

#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <lookaround/agent/agent.hpp>
#include <lookaround/objects/object_dataset.hpp>
#include <lookaround/scenes/scene_dataset.hpp>

#include "holders.hpp"

namespace lookaround::python {

template <ViewgridGeometry G>
std::vector<py::ssize_t> grid_shape() {
  return {G::elevations, G::azimuths, G::channels, G::height, G::width};
}
template <ViewgridGeometry G>
std::vector<py::ssize_t> view_shape() {
  return {G::channels, G::height, G::width};
}

template <class T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(std::move(shape));
}

/// An uninitialised C-contiguous array straight from numpy's C API: no shape vectors, no
/// strides computed here (LookAroundEnv.step makes three per call; this halves their cost).
template <class T, int N>
py::array_t<T> fast_array(const Py_intptr_t (&dims)[N]) {
  auto& api = py::detail::npy_api::get();
  PyObject* descr = api.PyArray_DescrFromType_(py::detail::npy_format_descriptor<T>::value);
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, N, dims, nullptr, nullptr, 0,
                                          nullptr);  // steals descr
  if (!a) throw py::error_already_set();
  return py::reinterpret_steal<py::array_t<T>>(a);
}

/// Proprioception (d_elev, d_azim, elevation) from any sequence of three integral numbers.
inline Proprioception proprioception_from(py::handle obj) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    throw BadValue("proprioception must be 3 numbers (d_elevation, d_azimuth, elevation)");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f')
    throw BadValue("proprioception has dtype " + dtype_string(a) + ", expected numbers");
  const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  int v[3];
  for (int k = 0; k < 3; ++k) {
    const double x = d.at(k);
    if (!(x == std::floor(x)) || std::abs(x) > 1e6)
      throw BadValue("proprioception holds " + std::to_string(x) + ", not a grid step");
    v[k] = static_cast<int>(x);
  }
  return {v[0], v[1], v[2]};
}

template <ViewgridGeometry G>
py::tuple state_tuple(const typename model::LookAroundModel<G, Actions, float>::State& s) {
  const auto rows = static_cast<py::ssize_t>(s.h.rows()),
             cols = static_cast<py::ssize_t>(s.h.cols());
  auto h = new_array<float>({rows, cols}), c = new_array<float>({rows, cols});
  std::memcpy(h.mutable_data(), s.h.data(), sizeof(float) * static_cast<std::size_t>(s.h.size()));
  std::memcpy(c.mutable_data(), s.c.data(), sizeof(float) * static_cast<std::size_t>(s.c.size()));
  return py::make_tuple(h, c);
}

}  // namespace lookaround::python
