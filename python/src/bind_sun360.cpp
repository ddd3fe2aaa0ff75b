// The sun360 geometry's classes (bind.hpp).
#include "bind.hpp"

namespace lookaround::python {
void bind_sun360(py::module_& m) {
  bind_geometry<sun360>(m, "sun360");
}
}  // namespace lookaround::python
