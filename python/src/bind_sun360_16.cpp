// The sun360_16 geometry's classes (bind.hpp).
#include "bind.hpp"

namespace lookaround::python {
void bind_sun360_16(py::module_& m) {
  bind_geometry<sun360_16>(m, "sun360_16");
}
}  // namespace lookaround::python
