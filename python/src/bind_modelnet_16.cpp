// The modelnet_16 geometry's classes (bind.hpp).
#include "bind.hpp"

namespace lookaround::python {
void bind_modelnet_16(py::module_& m) {
  bind_geometry<modelnet_16>(m, "modelnet_16");
}
}  // namespace lookaround::python
