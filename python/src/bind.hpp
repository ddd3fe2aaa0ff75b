// One geometry's Python classes and functions (Dataset_<g>, Model_<g>, Agent_<g>,
// LookAroundEnv_<g>, VecEnv_<g>, load_<g>, scenes_<g>, objects_<g>); lookaround/__init__.py
// picks the class of the data's or the file's geometry. Each geometry is its own translation
// unit (bind_<g>.cpp), so they compile in parallel.
#pragma once

#include "bind_data.hpp"
#include "bind_envs.hpp"

namespace lookaround::python {

template <ViewgridGeometry G>
void bind_geometry(py::module_& m, const std::string& g) {
  bind_data_model_agent<G>(m, g);
  bind_environments<G>(m, g);
  m.attr(("shape_" + g).c_str()) =
      py::make_tuple(G::elevations, G::azimuths, G::channels, G::height, G::width);
}

}  // namespace lookaround::python
