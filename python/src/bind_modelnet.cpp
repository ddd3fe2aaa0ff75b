// The modelnet geometry's classes (bind.hpp).
#include "bind.hpp"

namespace lookaround::python {
void bind_modelnet(py::module_& m) {
  bind_geometry<modelnet>(m, "modelnet");
}
}  // namespace lookaround::python
