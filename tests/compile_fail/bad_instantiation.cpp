// Instantiations the library must refuse at compile time; the CMake test picks one by macro.
#include <lookaround/lookaround.hpp>

int main() {
#if defined(LOOKAROUND_BAD_ZERO_ELEVATIONS)
  return lookaround::Geometry<0, 8, 32, 32, 3>::views;
#elif defined(LOOKAROUND_BAD_VIEW_SIZE)
  return lookaround::Geometry<4, 8, 24, 24, 3>::views;
#elif defined(LOOKAROUND_BAD_NON_SQUARE)
  return lookaround::Geometry<4, 8, 32, 16, 3>::views;
#elif defined(LOOKAROUND_BAD_EVEN_ACTIONS)
  return lookaround::ActionSpace<4, 5>::size;
#elif defined(LOOKAROUND_BAD_GEOMETRY_CONCEPT)
  struct NotAGeometry {};
  lookaround::ViewgridBatch<NotAGeometry, float> b;
  return static_cast<int>(b.size());
#elif defined(LOOKAROUND_BAD_COMPLETION_MODEL)
  struct NotAModel {};
  lookaround::rollout::Rollout<lookaround::Geometry<2, 4, 8, 8, 1>, lookaround::paper_actions,
                               float, NotAModel>
      r;
  return r.length;
#else
  return 0;
#endif
}
