// Procedural object categories: 14 training categories and 10 disjoint held-out ones, mirroring
// the paper's split (train on ModelNet-40 minus ModelNet-10, test on ModelNet-10's unseen classes).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "lookaround/core/random.hpp"
#include "lookaround/objects/heldout_shapes.hpp"
#include "lookaround/objects/mesh.hpp"
#include "lookaround/objects/training_shapes.hpp"

namespace lookaround {

/// Which categories: the training group (ModelNet-40 minus ModelNet-10 analogues) or the
/// held-out group (ModelNet-10 analogues). The two share no category.
enum class ObjectGroup { training, heldout };

/// A named category and its generator: every call draws new random proportions.
struct ObjectCategory {
  const char* name;
  Mesh (*build)(Rng&);
};

/// The categories of a group, in label order (index = "category" label).
inline const std::vector<ObjectCategory>& object_categories(ObjectGroup group) {
  static const std::vector<ObjectCategory> training{
      {"airplane", shapes::airplane}, {"bench", shapes::bench}, {"bookshelf", shapes::bookshelf},
      {"bottle", shapes::bottle},     {"bowl", shapes::bowl},   {"car", shapes::car},
      {"cone", shapes::cone},         {"cup", shapes::cup},     {"flower_pot", shapes::flower_pot},
      {"guitar", shapes::guitar},     {"lamp", shapes::lamp},   {"stool", shapes::stool},
      {"tent", shapes::tent},         {"vase", shapes::vase}};
  static const std::vector<ObjectCategory> heldout{{"bathtub", shapes::bathtub},
                                                   {"bed", shapes::bed},
                                                   {"chair", shapes::chair},
                                                   {"desk", shapes::desk},
                                                   {"dresser", shapes::dresser},
                                                   {"monitor", shapes::monitor},
                                                   {"night_stand", shapes::night_stand},
                                                   {"sofa", shapes::sofa},
                                                   {"table", shapes::table},
                                                   {"toilet", shapes::toilet}};
  return group == ObjectGroup::training ? training : heldout;
}

/// The categories' names, in label order.
inline std::vector<std::string> object_category_names(ObjectGroup group) {
  std::vector<std::string> names;
  for (const auto& c : object_categories(group)) names.emplace_back(c.name);
  return names;
}

/// Index of a category by name within its group; throws when the group has no such category.
inline int object_category_index(ObjectGroup group, const std::string& name) {
  const auto& cats = object_categories(group);
  for (std::size_t k = 0; k < cats.size(); ++k)
    if (name == cats[k].name) return static_cast<int>(k);
  throw std::out_of_range("object_category_index: no category '" + name + "' in this group");
}

/// A new object of the category, centred and scaled to the unit sphere.
inline Mesh make_object(const ObjectCategory& category, Rng& rng) {
  Mesh m = category.build(rng);
  normalize_to_unit_sphere(m);
  return m;
}

}  // namespace lookaround
